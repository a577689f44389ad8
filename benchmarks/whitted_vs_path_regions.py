"""Whitted against path on the default scene: mean luminance per region and per distance of the water.

Renders the default scene (or one given with ``--set key=value``) with ``whitted``
(``--spp``, default 16) and with ``path`` (``--ref-spp``, default 256) at
``--width`` × ``--height`` (default 320×180), and prints the mean linear luminance
(Rec. 709 weights, kW m⁻² sr⁻¹) of each under both, and their ratio: the sky, the
boat (``boat.Y``), the water left of the glitter by distance from the camera
(the ``depth.Y`` AOV), and the glitter column. ``oceanboat compare`` gives the full
metrics; this is the per-distance view of the water.

Usage::

    python benchmarks/whitted_vs_path_regions.py [--width 320 --height 180 --spp 16 --ref-spp 256]
                                                 [--set key=value ...]
"""

from __future__ import annotations

import argparse

import numpy as np

#: Distance bands [m] of the water.
BANDS = ((0, 20), (20, 50), (50, 100), (100, 300), (300, 1000), (1000, 3000))
LUMINANCE = np.array([0.2126, 0.7152, 0.0722])


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--width", type=int, default=320)
    parser.add_argument("--height", type=int, default=180)
    parser.add_argument("--spp", type=int, default=16)
    parser.add_argument("--ref-spp", type=int, default=256)
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    args = parser.parse_args(argv)

    from oceanboat.rendering.renderer import Renderer
    from oceanboat.scene.model import apply_overrides, default_scene
    from oceanboat.scene.scene_file import parse_override

    overrides = dict(parse_override(text) for text in args.set)
    results = {}
    for integrator, spp in (("whitted", args.spp), ("path", args.ref_spp)):
        scene = apply_overrides(default_scene(), {
            **overrides, "render.integrator": integrator, "render.width": args.width,
            "render.height": args.height, "render.spp": spp, "render.aovs": True})
        results[integrator] = Renderer(scene).render(seed=1)
    whitted, path = results["whitted"], results["path"]
    lum_w, lum_p = whitted.image @ LUMINANCE, path.image @ LUMINANCE
    layers = whitted.layers
    boat = layers["boat.Y"] > 0.5
    depth = layers["depth.Y"]
    h, w = lum_w.shape
    cols = np.broadcast_to(np.arange(w)[None, :], (h, w))
    water = ~boat & np.isfinite(depth) & (depth > 0) & (layers["normal.Y"] > 0.0)
    regions = {"sky": ~boat & ~(np.isfinite(depth) & (depth > 0)), "boat": boat,
               "glitter column (right 20 %)": water & (cols > 0.8 * w)}
    left = water & (cols < 0.7 * w)
    for low, high in BANDS:
        regions[f"water {low}–{high} m (left 70 %)"] = left & (depth >= low) & (depth < high)
    report = {}
    print(f"{args.width}×{args.height}: whitted {args.spp} spp, path {args.ref_spp} spp; "
          "mean linear luminance")
    for name, mask in regions.items():
        if not mask.any():
            continue
        a, b = float(lum_w[mask].mean()), float(lum_p[mask].mean())
        report[name] = {"pixels": int(mask.sum()), "whitted": a, "path": b, "ratio": a / b}
        print(f"  {name:32s} {int(mask.sum()):6d} px  whitted {a:.4f}  path {b:.4f}  ratio {a / b:.3f}")
    return report


if __name__ == "__main__":
    main()
