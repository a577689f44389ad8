"""Where a sloop picture's render time goes: the integrator's kernel time per region of the picture.

``benchmarks/bench_sloop.py`` times whole pictures (sloop against seed boat).
This script splits that time by what the camera ray through each pixel meets
first — sky, water or boat — in the default scene with the sloop and with the
seed boat (``boat.model = "seed"``), under one integrator, and times the
integrator on the pixels of each region alone.

For each set of pixels the wavefront is theirs only, ``spp`` samples each,
pixel-major as Mitsuba's render orders it (so one SIMD packet of 16 lanes is
one pixel's samples); the time is the CPU time (all threads) of evaluating the
traced ``integrator.sample`` (warm kernel cache), the least of ``--repeat``,
interleaved between the two scenes. Reported per region: pixels, seconds and
µs per pixel; and for the sets that the two boats change: pixels that are boat
in both pictures, the sloop's pixels that are sky or water in the seed boat's,
and the pixels that are water in both (the boat's reflection, shadow and wake
land there). A region's time is not the whole picture's share to the last per
cent (each set pays its own kernel launch), but their sum is within a few per
cent of a render's.

Usage::

    python benchmarks/sloop_cost_regions.py [--integrator whitted] [--width 640 --height 360
                                             --spp 16 --repeat 3]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

#: Region codes of a pixel (what its centre's camera ray meets first).
SKY, WATER, BOAT = 0, 1, 2
REGION_NAMES = ("sky", "water", "boat")


def _renderer(model: str, integrator: str, width: int, height: int, spp: int):
    from oceanboat.rendering.renderer import Renderer
    from oceanboat.scene.model import apply_overrides, default_scene

    return Renderer(apply_overrides(default_scene(), {
        "boat.model": model, "render.integrator": integrator, "render.width": width,
        "render.height": height, "render.spp": spp}))


def pixel_regions(renderer) -> np.ndarray:
    """(height·width,) int: :data:`SKY`, :data:`WATER` or :data:`BOAT` at each pixel centre."""
    from oceanboat.rendering.annotations import pixel_centre_rays

    mi = renderer.mi
    scene = renderer.mi_scene
    w, h = renderer.scene.render.width, renderer.scene.render.height
    si = scene.ray_intersect(pixel_centre_rays(renderer))
    region = np.full(w * h, SKY)
    for shape in scene.shapes():
        hit = np.asarray(si.shape == mi.ShapePtr(shape))
        if shape.id().startswith("boat"):
            region[hit] = BOAT
        elif shape.id() == "water":
            region[hit] = WATER
    return region


def kernel_seconds(renderer, pixels: np.ndarray, spp: int) -> float:
    """CPU time [s] of the scene's integrator on ``pixels`` (flat indices), ``spp`` samples each."""
    import drjit as dr

    mi = renderer.mi
    scene = renderer.mi_scene
    w, h = renderer.scene.render.width, renderer.scene.render.height
    n = len(pixels) * spp
    sampler = mi.load_dict({"type": "independent"})
    sampler.seed(1, n)
    pixel = mi.UInt32(np.repeat(pixels, spp).astype(np.uint32))
    position = mi.Point2f((mi.Float(pixel % w) + sampler.next_1d()) / w,
                          (mi.Float(pixel // w) + sampler.next_1d()) / h)
    ray, _ = scene.sensors()[0].sample_ray(0.0, 0.5, position, mi.Point2f(0.5, 0.5))
    dr.eval(ray)
    dr.sync_thread()
    radiance, _, aovs = scene.integrator().sample(scene, sampler, ray, None, True)
    start = time.process_time()
    dr.eval(radiance, aovs)
    dr.sync_thread()
    return time.process_time() - start


def pixel_sets(seed_region: np.ndarray, sloop_region: np.ndarray) -> dict[str, tuple]:
    """Name → (pixels of the seed boat's picture, pixels of the sloop's) of each timed set."""
    sets = {name: (np.flatnonzero(seed_region == code), np.flatnonzero(sloop_region == code))
            for code, name in enumerate(REGION_NAMES)}
    for name, mask in {
            "boat in both": (seed_region == BOAT) & (sloop_region == BOAT),
            "sloop over the seed's sky": (seed_region == SKY) & (sloop_region == BOAT),
            "sloop over the seed's water": (seed_region == WATER) & (sloop_region == BOAT),
            "water in both": (seed_region == WATER) & (sloop_region == WATER)}.items():
        both = np.flatnonzero(mask)
        sets[name] = (both, both)
    return sets


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--integrator", default="whitted", choices=["whitted", "path"])
    parser.add_argument("--width", type=int, default=640)
    parser.add_argument("--height", type=int, default=360)
    parser.add_argument("--spp", type=int, default=16)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args(argv)
    renderers = {m: _renderer(m, args.integrator, args.width, args.height, args.spp)
                 for m in ("seed", "sloop")}
    sets = pixel_sets(pixel_regions(renderers["seed"]), pixel_regions(renderers["sloop"]))
    best = {name: {"seed": float("inf"), "sloop": float("inf")} for name in sets}
    for round_ in range(args.repeat + 1):  # round 0 compiles (or loads) the kernels
        for name, pixels in sets.items():
            for k, model in enumerate(("seed", "sloop")):
                if len(pixels[k]) == 0:
                    best[name][model] = 0.0
                    continue
                seconds = kernel_seconds(renderers[model], pixels[k], args.spp)
                if round_:
                    best[name][model] = min(best[name][model], seconds)
    total = {m: sum(best[name][m] for name in REGION_NAMES) for m in ("seed", "sloop")}
    print(f"{args.integrator}, {args.width}×{args.height}×{args.spp}: regions' kernel CPU time "
          f"seed {total['seed']:.3f} s, sloop {total['sloop']:.3f} s, "
          f"ratio {total['sloop'] / total['seed']:.3f}")
    for name, pixels in sets.items():
        cells = []
        for k, model in enumerate(("seed", "sloop")):
            count = len(pixels[k])
            per = 1e6 * best[name][model] / count if count else 0.0
            cells.append(f"{model} {count:6d} px {best[name][model]:.3f} s {per:5.1f} µs/px")
        print(f"  {name:28s} " + "   ".join(cells), flush=True)
    return {"total_s": total, "sets_s": best,
            "pixels": {name: [len(p) for p in pixels] for name, pixels in sets.items()}}


if __name__ == "__main__":
    main()
