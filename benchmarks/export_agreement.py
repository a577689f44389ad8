"""How closely stock Mitsuba's render of ``oceanboat export`` matches oceanboat's ``path``.

Exports a scene (default: the default scene at 128×72), renders the XML in a
fresh interpreter that never imports oceanboat, renders the same scene with
oceanboat (``render.integrator = "path"``, ``render.boat_bsdf = "microfacet"``)
with two seeds, and reports per region (:func:`oceanboat.jobs.export_agreement.regions`:
boat, water, near water, far water, the horizon band, sky) the mean
|stock − ours₁| of the displayed values against the noise floor mean
|ours₁ − ours₂|, and the region means with their z-score
(:mod:`oceanboat.jobs.export_agreement`, the definition the tests use). For
renders that agree, the ratio is 1 up to its own noise; a ratio above 1 that
grows with the spp is a real difference. Writes JSON to ``--out`` (or stdout).

Usage::

    python benchmarks/export_agreement.py --width 128 --height 72 --spp 4096 --out agree.json
    python benchmarks/export_agreement.py --set boat.model=seed --set water.foam=false --spp 256
"""

from __future__ import annotations

import argparse
import json
import tempfile
from pathlib import Path

from oceanboat.jobs import export_agreement as check
from oceanboat.jobs.export import export_scene
from oceanboat.rendering.outputs import display_rgb
from oceanboat.rendering.renderer import Renderer
from oceanboat.scene.model import apply_overrides, default_scene, load_scene, parse_override


def agreement(scene, spp: int) -> dict:
    """Per-region agreement of stock Mitsuba's render of the export with oceanboat's (two seeds)."""
    scene = (scene.replace("render.integrator", "path").replace("render.boat_bsdf", "microfacet")
             .replace("render.aovs", True))
    with tempfile.TemporaryDirectory() as tmp:
        xml = export_scene(scene, Path(tmp) / "export")
        stock = check.stock_render(xml, spp, 77, Path(tmp))
    renderer = Renderer(scene)
    first = renderer.render(seed=1, spp=spp)
    second = renderer.render(seed=2, spp=spp)
    masks = check.regions(scene, first.layers, renderer.mi)
    result = check.measure(display_rgb(stock), display_rgb(first.image), display_rgb(second.image), masks)
    for entry in result.values():
        entry["agrees"] = check.agrees(entry)
    return result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scene", nargs="?", help="scene TOML (default: the default scene)")
    parser.add_argument("--width", type=int, default=128)
    parser.add_argument("--height", type=int, default=72)
    parser.add_argument("--spp", type=int, default=1024)
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="a scene override, as the CLI's --set (repeatable)")
    parser.add_argument("--out", help="JSON file (default: stdout)")
    args = parser.parse_args()
    scene = load_scene(args.scene) if args.scene else default_scene()
    overrides = dict(parse_override(item) for item in args.set)
    scene = apply_overrides(scene, {**overrides, "render.width": args.width, "render.height": args.height})
    report = {"scene": args.scene or "default", "width": args.width, "height": args.height,
              "spp": args.spp, "overrides": args.set, "regions": agreement(scene, args.spp)}
    text = json.dumps(report, indent=1)
    if args.out:
        Path(args.out).write_text(text + "\n", encoding="utf-8")
    else:
        print(text)


if __name__ == "__main__":
    main()
