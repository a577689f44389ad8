"""Render cost of ``perlin_water`` against stock ``bumpmap`` + ``dielectric``.

Same scene (a camera 3 m above the sea looking toward the horizon, a sky
envmap with a dark lower hemisphere, a sun sphere), same run, Mitsuba's
``path`` integrator (max depth 6). The stock version bumps the dielectric with
a bitmap of the same height field (1024² texels over a 64 m tile, repeated).
Kernels are warm: each scene is rendered once to compile, then the two are
timed in turn ``--repeats`` times; the ratio is the median of the per-round
ratios (robust to load from other processes), medians of each are reported too. Writes JSON to ``--out`` (or
stdout).

Usage::

    python benchmarks/bench_water.py --width 320 --height 180 --spp 16 --out bench.json
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import sys
import time

import numpy as np

from oceanboat.rendering.runtime import load_mitsuba
from oceanboat.sea.noise import fractal_noise
from oceanboat.sea.water import water_bsdf_dict

TILE_M = 64.0
TEXELS = 1024


def _sky(mi):
    rows, cols = 64, 128
    t = (np.arange(rows) + 0.5) / rows
    sky = np.zeros((rows, cols, 3), np.float32)
    up = t < 0.5
    sky[up] = (np.array([0.35, 0.5, 0.9]) * (0.6 + 0.8 * t[up, None]))[:, None, :]
    sky[~up] = [0.01, 0.04, 0.06]
    return {"type": "envmap", "bitmap": mi.Bitmap(sky)}


def scene_dict(mi, water_bsdf, width, height, spp):
    eye = [0.0, 3.0, 0.0]
    return {
        "type": "scene",
        "integrator": {"type": "path", "max_depth": 6},
        "sensor": {
            "type": "perspective", "fov": 60.0,
            "to_world": mi.ScalarTransform4f().look_at(origin=eye, target=[30.0, 0.0, 8.0],
                                                       up=[0.0, 1.0, 0.0]),
            "film": {"type": "hdrfilm", "width": width, "height": height,
                     "rfilter": {"type": "box"}},
            "sampler": {"type": "independent", "sample_count": spp},
        },
        "sky": _sky(mi),
        "sun": {"type": "sphere", "center": [9.9e4, 1.4e4, 0.0], "radius": 500.0,
                "emitter": {"type": "area",
                            "radiance": {"type": "rgb", "value": [300.0, 280.0, 250.0]}}},
        "water": {"type": "rectangle", "bsdf": water_bsdf,
                  "to_world": mi.ScalarTransform4f().rotate([1, 0, 0], -90).scale(1e6)},
    }


def stock_water(mi, params):
    """``bumpmap`` + ``dielectric`` with the height field baked over a tile.

    The same noise (kind, octaves, orientation) as ``params``, baked over one
    TILE_M tile and repeated; bumpmap's ``scale`` is the amplitude a, as its
    gradient is taken per surface uv (checked: the two renders have the same
    mean radiance within noise).
    """
    # Rectangle uv: u = (x/1e6 + 1)/2 along world x, v = (1 − z/1e6)/2 (local y = −z).
    coords = (np.arange(TEXELS) + 0.5) / TEXELS * TILE_M
    xx, zz = np.meshgrid(coords, -coords)  # rows: v increases ↔ z decreases
    height = fractal_noise(xx, zz, octaves=params["octaves"], persistence=params["persistence"],
                           frequency=params["frequency"], kind=params["noise"],
                           smoothing=params["smoothing"], angle_deg=params["wind_angle"],
                           stretch=(params["stretch_along"], params["stretch_across"]))
    texture = {"type": "bitmap", "bitmap": mi.Bitmap(height.astype(np.float32)[..., None]),
               "raw": True, "filter_type": "bilinear", "wrap_mode": "repeat",
               "to_uv": mi.ScalarTransform4f().scale([2e6 / TILE_M, 2e6 / TILE_M, 1.0])}
    # bumpmap's gradient is per unit uv: with the to_uv repeat, one tile = 1 uv
    # unit over TILE_M metres along dp_du (2e6 m per uv unit of the surface).
    return {"type": "bumpmap", "texture": texture, "scale": params["amplitude"],
            "bsdf": {"type": "dielectric", "int_ior": params["int_ior"], "ext_ior": 1.0}}


def time_render(mi, scene, seed):
    import drjit as dr

    start = time.perf_counter()
    dr.eval(mi.render(scene, seed=seed))
    dr.sync_thread()
    return time.perf_counter() - start


def time_interleaved(mi, scenes, repeats):
    """Warm every scene, then time them in turn, so that load changes hit both alike."""
    for scene in scenes.values():
        time_render(mi, scene, 0)  # compile: warm kernels from here on
    times = {name: [] for name in scenes}
    for i in range(repeats):
        for name, scene in scenes.items():
            times[name].append(time_render(mi, scene, i + 1))
    return times


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--width", type=int, default=320)
    parser.add_argument("--height", type=int, default=180)
    parser.add_argument("--spp", type=int, default=16)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--variant", default="llvm_ad_rgb")
    parser.add_argument("--noise", default="value", choices=("value", "gradient"))
    parser.add_argument("--octaves", type=int, default=6)
    parser.add_argument("--out", default=None)
    args = parser.parse_args(argv)

    mi = load_mitsuba(args.variant)
    water = water_bsdf_dict(color=[0.02, 0.08, 0.12], noise=args.noise, octaves=args.octaves,
                            wind_speed=7.0, wind_direction_deg=200.0, anisotropic=False,
                            footprint_per_metre=np.radians(60.0) / args.width)
    stock = stock_water(mi, water)
    scenes = {name: mi.load_dict(scene_dict(mi, bsdf, args.width, args.height, args.spp))
              for name, bsdf in (("perlin_water", water), ("bumpmap_dielectric", stock))}
    times = time_interleaved(mi, scenes, args.repeats)
    results = {name: {"median_s": statistics.median(t), "times_s": t} for name, t in times.items()}
    # Median of the per-round ratios: robust to other processes' load.
    ratio = statistics.median(a / b for a, b in zip(times["perlin_water"],
                                                    times["bumpmap_dielectric"], strict=True))
    report = {
        "benchmark": "water render cost, path, warm kernels",
        "variant": args.variant, "width": args.width, "height": args.height, "spp": args.spp,
        "noise": args.noise, "octaves": args.octaves, "smoothing": water["smoothing"],
        "machine": platform.machine(), "processor": platform.processor(),
        "results": results, "ratio": ratio, "target_ratio": 1.2,
        "samples_per_second": {k: args.width * args.height * args.spp / v["median_s"]
                               for k, v in results.items()},
    }
    text = json.dumps(report, indent=2)
    if args.out:
        with open(args.out, "w", encoding="utf-8") as handle:
            handle.write(text + "\n")
    print(text)
    print(f"ratio perlin_water / bumpmap+dielectric = {ratio:.2f} "
          f"({args.width}x{args.height}, {args.spp} spp)", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
