"""Benchmark: the ``whitted`` integrator against Mitsuba's ``path`` and ``direct``.

On the default boat-on-water scene (``oceanboat.scene.model.default_scene()``), at equal
samples per pixel, all kernels warm (each integrator renders once before it is
timed), in one run:

* samples/s of ``whitted`` (classic mode, as the scene sets it up), ``whitted``
  consistent mode, ``path`` (max_depth 6) and ``direct``;
* rays/s of ``whitted`` — camera + shadow + reflected + refracted rays, counted
  per sample by the integrator's ``count_rays`` AOV in a separate render —
  against a kernel that only intersects the camera rays with the scene
  (``scene.ray_intersect`` on precomputed camera rays).

Targets (issue 3): whitted samples/s ≥ 1.0 × path's; whitted rays/s ≥ 0.6 × the
primary-ray throughput.

Usage::

    python benchmarks/bench_whitted.py [--width 640 --height 360 --spp 16 --repeat 3]
                                       [-o whitted_bench.json]
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import platform
import time

import numpy as np


def _scene_dict(mi, width, height, spp):
    """The default scene's Mitsuba dict at the requested size, or a small stand-in."""
    try:
        from oceanboat.rendering.mitsuba_scene import to_mitsuba_dict
        from oceanboat.scene.model import default_scene
    except ImportError:
        return _fallback_scene(mi, width, height, spp), "fallback"
    scene = default_scene()
    render = dataclasses.replace(scene.render, width=width, height=height, spp=spp)
    return to_mitsuba_dict(dataclasses.replace(scene, render=render), mi), "default_scene"


def _fallback_scene(mi, width, height, spp):
    t = mi.ScalarTransform4f()
    return {
        "type": "scene",
        "integrator": {"type": "whitted", "ambient": [0.05, 0.07, 0.1]},
        "sensor": {"type": "perspective", "fov": 50,
                   "to_world": t.look_at(origin=[-12, 2.5, 0], target=[0, 1.5, 0], up=[0, 1, 0]),
                   "film": {"type": "hdrfilm", "width": width, "height": height,
                            "rfilter": {"type": "box"}},
                   "sampler": {"type": "stratified", "sample_count": spp}},
        "sky": {"type": "constant", "radiance": {"type": "rgb", "value": [0.3, 0.4, 0.6]}},
        "sun": {"type": "sphere", "center": [3e5, 6e5, 4e5], "radius": 4000,
                "emitter": {"type": "area", "radiance": {"type": "rgb", "value": [50, 48, 45]}}},
        "water": {"type": "rectangle", "to_world": t.rotate([1, 0, 0], -90).scale(1e5),
                  "bsdf": {"type": "whitted_material", "kd": 0.0, "ks": 0.0, "fresnel": True,
                           "ior": 1.333}},
        "boat_hull": {"type": "cube", "to_world": t.translate([0, 0.2, 0]).scale([3, 0.5, 1]),
                      "bsdf": {"type": "whitted_material", "color":
                               {"type": "rgb", "value": [0.7, 0.1, 0.05]}}},
        "boat_sail": {"type": "rectangle",
                      "to_world": t.translate([0, 3.5, 0]).scale([2, 2.5, 1]),
                      "bsdf": {"type": "whitted_material", "kd": 0.8, "ks": 0.05}},
    }


def _time_all(kernels, repeat):
    """Fastest of ``repeat`` warm runs of each kernel, interleaved round-robin.

    The machine is shared: interleaving spreads background load over all
    kernels alike, and the minimum is the least disturbed run.
    """
    for fn in kernels.values():
        fn()  # warm: compiles (or loads from the kernel cache)
    times = {name: [] for name in kernels}
    for _ in range(repeat):
        for name, fn in kernels.items():
            start = time.perf_counter()
            fn()
            times[name].append(time.perf_counter() - start)
    return {name: min(values) for name, values in times.items()}


def _render_sync(mi, dr, scene, integrator):
    # Dr.Jit's LLVM backend launches kernels asynchronously: wait for the result.
    dr.eval(mi.render(scene, integrator=integrator, seed=1))
    dr.sync_thread()


def _primary_kernel(mi, dr, scene, width, height, spp):
    """A kernel that intersects the camera rays of every sample with the scene, and no more.

    The rays are computed beforehand; only ``si.t`` is evaluated, so the kernel is
    the ray traversal (Embree) plus the hit record.
    """
    samples = width * height * spp
    sensor = scene.sensors()[0]
    sampler = sensor.sampler().fork()
    sampler.seed(1, samples)
    index = dr.arange(mi.UInt32, samples) // spp
    pixel = mi.Vector2f(mi.Float(index % width), mi.Float(index // width))
    uv = (pixel + sampler.next_2d()) / mi.ScalarVector2f(width, height)
    rays, _ = sensor.sample_ray(0.0, 0.5, uv, mi.Point2f(0.5))
    dr.eval(rays)

    def primary():
        si = scene.ray_intersect(rays)
        dr.eval(si.t)
        dr.sync_thread()

    return primary


def _primary_integrator(mi):
    """An integrator that intersects the camera ray and returns the hit distance."""

    class PrimaryOnly(mi.SamplingIntegrator):
        def __init__(self, props):
            super().__init__(props)

        def sample(self, scene, sampler, ray, medium=None, active=True):
            si = scene.ray_intersect(ray, active)
            return mi.Spectrum(dr_select(si)), mi.Bool(True), []

        def to_string(self):
            return "PrimaryOnly[]"

    def dr_select(si):
        import drjit as dr

        return dr.select(si.is_valid(), si.t, 0.0)

    return PrimaryOnly(mi.Properties())


def run(width=640, height=360, spp=16, repeat=5):
    """Measure; returns the result dict (also what the JSON file holds)."""
    from oceanboat.rendering.runtime import load_mitsuba

    mi = load_mitsuba("llvm_ad_rgb")
    import drjit as dr

    scene_dict, source = _scene_dict(mi, width, height, spp)
    whitted_props = dict(scene_dict["integrator"])
    scene = mi.load_dict(scene_dict)
    samples = width * height * spp
    integrators = {
        "whitted": whitted_props,
        "whitted_consistent": {**whitted_props, "consistent": True},
        "path": {"type": "path", "max_depth": 6},
        "direct": {"type": "direct"},
    }
    results = {"scene": source, "width": width, "height": height, "spp": spp,
               "samples": samples, "repeat": repeat, "machine": platform.processor() or
               platform.machine(), "llvm": dr.detail.llvm_version()
               if hasattr(dr.detail, "llvm_version") else None, "integrators": {}}
    kernels = {}
    for name, props in integrators.items():
        integrator = mi.load_dict(props)
        kernels[name] = lambda i=integrator: _render_sync(mi, dr, scene, i)
    kernels["primary_rays"] = _primary_kernel(mi, dr, scene, width, height, spp)
    # The same intersections inside mi.render (sampler, camera rays, film splatting):
    # the fixed cost every integrator pays per sample.
    render_only = _primary_integrator(mi)
    kernels["primary_via_render"] = lambda: _render_sync(mi, dr, scene, render_only)
    seconds = _time_all(kernels, repeat)
    for name in integrators:
        results["integrators"][name] = {"seconds": seconds[name],
                                        "samples_per_s": samples / seconds[name]}
    results["primary_rays"] = {"seconds": seconds["primary_rays"],
                               "rays_per_s": samples / seconds["primary_rays"]}
    results["primary_via_render"] = {"seconds": seconds["primary_via_render"],
                                     "rays_per_s": samples / seconds["primary_via_render"]}

    # Rays per sample of whitted, counted by the integrator itself.
    counter = mi.load_dict({**whitted_props, "count_rays": True})
    image = mi.render(scene, integrator=counter, seed=1)
    rays_per_sample = float(np.asarray(image)[..., -1].mean())
    whitted = results["integrators"]["whitted"]
    whitted["rays_per_sample"] = rays_per_sample
    whitted["rays_per_s"] = whitted["samples_per_s"] * rays_per_sample
    counter = mi.load_dict({**whitted_props, "consistent": True, "count_rays": True})
    image = mi.render(scene, integrator=counter, seed=1)
    consistent = results["integrators"]["whitted_consistent"]
    consistent["rays_per_sample"] = float(np.asarray(image)[..., -1].mean())
    consistent["rays_per_s"] = consistent["samples_per_s"] * consistent["rays_per_sample"]

    path_rate = results["integrators"]["path"]["samples_per_s"]
    results["ratios"] = {
        "whitted_vs_path_samples": whitted["samples_per_s"] / path_rate,
        "whitted_vs_direct_samples": whitted["samples_per_s"]
        / results["integrators"]["direct"]["samples_per_s"],
        "whitted_consistent_vs_path_samples": consistent["samples_per_s"] / path_rate,
        "whitted_rays_vs_primary_rays": whitted["rays_per_s"]
        / results["primary_rays"]["rays_per_s"],
        "whitted_rays_vs_primary_in_render": whitted["rays_per_s"]
        / results["primary_via_render"]["rays_per_s"],
    }
    results["targets_met"] = {
        "samples_ge_1.0x_path": results["ratios"]["whitted_vs_path_samples"] >= 1.0,
        "rays_ge_0.6x_primary": results["ratios"]["whitted_rays_vs_primary_rays"] >= 0.6,
    }
    return results


def _table(results):
    lines = [f"scene {results['scene']}, {results['width']}x{results['height']}, "
             f"{results['spp']} spp, fastest of {results['repeat']} warm runs (interleaved)",
             f"{'integrator':<20}{'time [s]':>10}{'Msamples/s':>12}{'rays/sample':>13}"
             f"{'Mrays/s':>10}"]
    for name, r in results["integrators"].items():
        rays = r.get("rays_per_sample")
        per_sample = f"{rays:.2f}" if rays else "-"
        rate = f"{r['rays_per_s'] / 1e6:.2f}" if rays else "-"
        lines.append(f"{name:<20}{r['seconds']:>10.3f}{r['samples_per_s'] / 1e6:>12.2f}"
                     f"{per_sample:>13}{rate:>10}")
    p = results["primary_rays"]
    lines.append(f"{'primary rays only':<20}{p['seconds']:>10.3f}{'':>12}{'1.00':>13}"
                 f"{p['rays_per_s'] / 1e6:>10.2f}")
    p = results["primary_via_render"]
    lines.append(f"{'primary in render':<20}{p['seconds']:>10.3f}"
                 f"{p['rays_per_s'] / 1e6:>12.2f}{'1.00':>13}{p['rays_per_s'] / 1e6:>10.2f}")
    for name, value in results["ratios"].items():
        lines.append(f"{name:<36}{value:>8.2f}")
    return "\n".join(lines)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--width", type=int, default=640)
    parser.add_argument("--height", type=int, default=360)
    parser.add_argument("--spp", type=int, default=16)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("-o", "--output", default=None, help="JSON file to write")
    args = parser.parse_args(argv)
    results = run(args.width, args.height, args.spp, args.repeat)
    print(_table(results))
    if args.output:
        with open(args.output, "w", encoding="utf-8") as handle:
            json.dump(results, handle, indent=2)
        print(f"wrote {args.output}")


if __name__ == "__main__":
    main()
