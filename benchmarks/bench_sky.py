"""Per-frame cost of re-baking the sky when the sun moves (issue 13, target 2).

In an animation whose sun moves with the clock, every frame bakes the sky map
again (``oceanboat.rendering.mitsuba_scene.lighting``) and writes it into the loaded
scene (``Renderer.update`` → ``update_parameters``: the environment map's data,
the sun sphere, the Whitted ambient). This script measures that cost on a warm
:class:`oceanboat.rendering.renderer.Renderer`: the renderer renders once (so every
kernel is compiled), then updates through ``--frames`` frames in which only the
clock moves (``--dt`` seconds apart; the water, the boat and the camera stay,
so the update is the sky's alone). The first ``--warmup`` updates compile the
bake's own kernels and are not counted. Reported per case: the median and the
largest per-frame time of the sky's rebake (``lighting``, then
``mitsuba_scene.write_sky`` and ``params.update()``), wall clock and the
process's CPU time (the machine may be shared: CPU time varies less with its
load), the median of ``lighting`` alone, and the median of the whole
``Renderer.update``, which also moves the sun sphere (a rebuild of the scene's
BVH, as a moving sea costs at every frame anyway).

Cases: the default scene (sun at about 10°, the physical sky), the same at
sunset (the sun crossing the horizon: the twilight branch), and in fog
(visibility 0.8 km under a 200 m layer: the fog branch).

Target (issue 13): ≤ 20 ms per frame.

Usage::

    python benchmarks/bench_sky.py [--frames 40 --dt 60 --repeats 1] [--out bench_sky.json]
"""

from __future__ import annotations

import argparse
import dataclasses
import datetime as dt
import platform
import statistics
import sys
import time

from json_report import emit  # benchmarks/json_report.py (run as scripts from benchmarks/)

#: Per-frame budget of the sky's rebake (s), issue 13.
TARGET_S = 0.020


def _cases():
    """(name, scene) of each case, at a small picture: the render size does not enter the bake."""
    from oceanboat.scene.model import apply_overrides, default_scene

    small = {"render.width": 64, "render.height": 36, "render.spp": 1}
    base = apply_overrides(default_scene(), small)
    sunset = apply_overrides(base, {"sun.datetime": "2024-07-15T19:45:00+03:00"})
    fog = apply_overrides(base, {"atmosphere.visibility": 0.8,
                                 "atmosphere.layer_height": 200.0})
    return [("default", base), ("sunset", sunset), ("fog", fog)]


def _moved(scene, seconds: float):
    """``scene`` with its sun's clock ``seconds`` later (nothing else changes)."""
    when = scene.sun.datetime + dt.timedelta(seconds=seconds)
    return dataclasses.replace(scene, sun=dataclasses.replace(scene.sun, datetime=when))


def run_case(name: str, scene, args) -> dict:
    """Time ``args.frames`` sun moves of a warm renderer of ``scene``."""
    import drjit as dr

    from oceanboat.rendering import mitsuba_scene as ms
    from oceanboat.rendering.renderer import Renderer
    from oceanboat.sky.sun import scene_sun_position

    renderer = Renderer(scene)
    renderer.render()
    frames = [_moved(scene, i * args.dt) for i in range(1, args.frames + 1)]
    sky_s, sky_cpu_s, lighting_s, update_s = [], [], [], []
    for i, frame in enumerate(frames):
        # The sky's rebake: the lighting, and the sky written into the loaded scene.
        cpu, t = time.process_time(), time.perf_counter()
        light = ms.lighting(frame, renderer.mi)
        lit = time.perf_counter() - t
        ms.write_sky(renderer.params, renderer.mi, light)
        renderer.params.update()
        dr.sync_thread()
        sky, sky_cpu = time.perf_counter() - t, time.process_time() - cpu
        # The whole update (the same sky again, and the sun sphere moved: the scene's BVH).
        t = time.perf_counter()
        renderer.update(frame)
        dr.sync_thread()
        upd = time.perf_counter() - t
        if i >= args.warmup:
            sky_s.append(sky)
            sky_cpu_s.append(sky_cpu)
            lighting_s.append(lit)
            update_s.append(upd)
    renderer.render()  # the updated scene still renders
    elevations = [scene_sun_position(f).elevation_deg for f in (frames[0], frames[-1])]
    return {"case": name, "frames": len(sky_s), "dt_s": args.dt,
            "sun_elevation_deg": [round(float(e), 3) for e in elevations],
            "median_sky_s": statistics.median(sky_s), "mean_sky_s": statistics.fmean(sky_s),
            "max_sky_s": max(sky_s), "median_sky_cpu_s": statistics.median(sky_cpu_s),
            "median_lighting_s": statistics.median(lighting_s),
            "median_update_s": statistics.median(update_s),
            "sky_s": sky_s, "update_s": update_s}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--frames", type=int, default=40)
    parser.add_argument("--warmup", type=int, default=3,
                        help="first updates not counted (they compile the bake's kernels)")
    parser.add_argument("--dt", type=float, default=60.0, help="clock step per frame (s)")
    parser.add_argument("--variant", default="llvm_ad_rgb")
    parser.add_argument("--out", help="JSON file (default: stdout only)")
    args = parser.parse_args(argv)
    if args.frames <= args.warmup:
        parser.error("--frames must exceed --warmup")

    from oceanboat.rendering.runtime import load_mitsuba

    load_mitsuba(args.variant)
    cases = [run_case(name, scene, args) for name, scene in _cases()]
    report = {"benchmark": "sky rebake per frame (sun moving)", "target_s": TARGET_S,
              "variant": args.variant, "machine": platform.processor() or platform.machine(),
              "python": platform.python_version(), "cases": cases}
    print(f"{'case':<8} {'sun elevation':>17} {'frames':>6} {'sky median':>10} {'mean':>7} "
          f"{'max':>7} {'sky CPU':>8} {'lighting':>8} {'update':>8}")
    for c in cases:
        lo, hi = c["sun_elevation_deg"]
        print(f"{c['case']:<8} {lo:>7.2f}° → {hi:>6.2f}° {c['frames']:>6} "
              f"{1e3 * c['median_sky_s']:>7.1f} ms {1e3 * c['mean_sky_s']:>4.1f} ms "
              f"{1e3 * c['max_sky_s']:>4.1f} ms {1e3 * c['median_sky_cpu_s']:>5.1f} ms "
              f"{1e3 * c['median_lighting_s']:>5.1f} ms "
              f"{1e3 * c['median_update_s']:>5.1f} ms")
    print(f"target: sky rebake (lighting + writing it into the scene) <= {1e3 * TARGET_S:.0f} ms "
          "per frame (median); 'update': the whole Renderer.update, which also moves the sun "
          "sphere (a rebuild of the scene's BVH, which a moving sea costs every frame anyway)")
    return emit(report, args.out)


if __name__ == "__main__":
    sys.exit(main())
