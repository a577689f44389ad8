"""How closely stock Mitsuba's render of ``oceanboat export`` matches oceanboat's ``path``.

Exports a scene (default: the default scene at 128×72), renders the XML in a
fresh interpreter that never imports oceanboat, renders the same scene with
oceanboat (``render.integrator = "path"``, ``render.boat_bsdf = "microfacet"``)
with two seeds, and reports per region (boat, water, sky, and the near water
of the bottom sixth of the image) the mean |stock − ours₁| of the displayed
values against the noise floor mean |ours₁ − ours₂|. For renders that agree,
the ratio is 1 up to its own noise; a ratio above 1 that grows with the spp
is a real difference. Writes JSON to ``--out`` (or stdout).

Usage::

    python benchmarks/export_agreement.py --width 128 --height 72 --spp 4096 --out agree.json
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

from oceanboat.jobs.comparison import region_masks
from oceanboat.jobs.export import export_scene
from oceanboat.rendering.llvm import find_llvm
from oceanboat.rendering.outputs import display_rgb
from oceanboat.rendering.renderer import Renderer
from oceanboat.scene.model import apply_overrides, default_scene, load_scene

#: Renders the exported XML without oceanboat: argv = scene.xml, out.npy, spp, seed.
STOCK = ("import sys, numpy as np, mitsuba as mi; mi.set_variant('llvm_ad_rgb'); "
         "s = mi.load_file(sys.argv[1]); "
         "np.save(sys.argv[2], np.array(mi.render(s, spp=int(sys.argv[3]), seed=int(sys.argv[4])))); "
         "assert not any(m.startswith('oceanboat') for m in sys.modules)")


def stock_render(xml: Path, spp: int, seed: int, workdir: Path) -> np.ndarray:
    """Render ``xml`` in a fresh interpreter that never imports oceanboat."""
    out = workdir / f"stock_{seed}.npy"
    env = {**os.environ, "DRJIT_LIBLLVM_PATH": str(find_llvm())}
    env.pop("PYTHONPATH", None)
    subprocess.run([sys.executable, "-c", STOCK, str(xml), str(out), str(spp), str(seed)],
                   cwd=workdir, env=env, check=True)
    return np.load(out)[..., :3]


def agreement(scene, spp: int) -> dict:
    """Per-region mean |stock − ours₁|, the noise floor mean |ours₁ − ours₂|, and their ratio."""
    scene = (scene.replace("render.integrator", "path").replace("render.boat_bsdf", "microfacet")
             .replace("render.aovs", True))
    with tempfile.TemporaryDirectory() as tmp:
        xml = export_scene(scene, Path(tmp) / "export")
        stock = stock_render(xml, spp, 77, Path(tmp))
    renderer = Renderer(scene)
    first = renderer.render(seed=1, spp=spp)
    second = renderer.render(seed=2, spp=spp)
    masks = region_masks(scene, first.layers, renderer.mi)
    near = np.zeros_like(masks["water"])
    near[5 * scene.render.height // 6:] = True
    masks["near water"] = masks["water"] & near
    shown = {name: display_rgb(image) for name, image in
             (("stock", stock), ("a", first.image), ("b", second.image))}
    result = {}
    for name, mask in masks.items():
        difference = float(np.abs(shown["stock"] - shown["a"])[mask].mean())
        noise = float(np.abs(shown["a"] - shown["b"])[mask].mean())
        result[name] = {"pixels": int(mask.sum()), "difference": difference, "noise": noise,
                        "ratio": difference / noise if noise > 0 else None,
                        "mean_stock": float(shown["stock"][mask].mean()),
                        "mean_ours": float(shown["a"][mask].mean())}
    return result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scene", nargs="?", help="scene TOML (default: the default scene)")
    parser.add_argument("--width", type=int, default=128)
    parser.add_argument("--height", type=int, default=72)
    parser.add_argument("--spp", type=int, default=1024)
    parser.add_argument("--out", help="JSON file (default: stdout)")
    args = parser.parse_args()
    scene = load_scene(args.scene) if args.scene else default_scene()
    scene = apply_overrides(scene, {"render.width": args.width, "render.height": args.height})
    report = {"scene": args.scene or "default", "width": args.width, "height": args.height,
              "spp": args.spp, "regions": agreement(scene, args.spp)}
    text = json.dumps(report, indent=1)
    if args.out:
        Path(args.out).write_text(text + "\n", encoding="utf-8")
    else:
        print(text)


if __name__ == "__main__":
    main()
