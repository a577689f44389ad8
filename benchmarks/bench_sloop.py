"""Benchmark: the default scene with the sloop against the same scene with the seed boat.

Target (issue 12): the default scene with ``boat.model = "sloop"`` (the
default) renders in ≤ 1.2 × the time of the same scene with ``boat.model =
"seed"``, at 1280×720×16 spp, under both integrators (``whitted`` and
``path``).

For each integrator and boat, in one run: the build time (scene model →
:class:`oceanboat.rendering.renderer.Renderer`, i.e. the meshes, BSDFs and
``mi.load_dict``; the first of the run also loads the plugins, so a throw-away
build runs first), one warm-up render (kernel compilation or the kernel
cache), then ``--repeat`` warm renders, interleaved sloop/seed so that the
shared machine's background load falls on both alike. Reported: the median
warm render time of each, and the ratio sloop / seed of the medians (and of
the fastest runs, and of the median and the least CPU times of the process,
which other work on a shared machine disturbs less). Also the boat's triangle counts.

Usage::

    python benchmarks/bench_sloop.py [--width 1280 --height 720 --spp 16 --repeat 3]
                                     [--integrator whitted path] [-o sloop_bench.json]
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import time

TARGET = 1.2


def _scene(model: str, integrator: str, width: int, height: int, spp: int):
    from oceanboat.scene.model import apply_overrides, default_scene

    return apply_overrides(default_scene(), {
        "boat.model": model, "render.integrator": integrator, "render.width": width,
        "render.height": height, "render.spp": spp})


def _build(scene):
    from oceanboat.rendering.renderer import Renderer

    start = time.perf_counter()
    renderer = Renderer(scene)
    return renderer, time.perf_counter() - start


def _render(renderer) -> tuple[float, float]:
    """(wall, CPU) seconds of one render; the CPU time (all of the process's threads) is
    the steadier figure on a shared machine, where other work takes cores away."""
    start, cpu = time.perf_counter(), time.process_time()
    renderer.render(seed=1)  # returns numpy arrays: the kernels have finished
    return time.perf_counter() - start, time.process_time() - cpu


def _face_counts(scene) -> dict[str, int]:
    from oceanboat.rendering.mitsuba_scene import boat_shapes

    return {name: int(len(mesh.faces)) for name, mesh in boat_shapes(scene).items()}


def bench(integrator: str, width: int, height: int, spp: int, repeat: int) -> dict:
    """Build and warm render times of the sloop and the seed boat under one integrator."""
    models = ("sloop", "seed")
    scenes = {m: _scene(m, integrator, width, height, spp) for m in models}
    _build(scenes["seed"])  # plugins, variant: not part of either build
    renderers, builds = {}, {}
    for m in models:
        renderers[m], builds[m] = _build(scenes[m])
        _render(renderers[m])  # warm-up
    times: dict[str, list[float]] = {m: [] for m in models}
    cpu: dict[str, list[float]] = {m: [] for m in models}
    for _ in range(repeat):
        for m in models:
            wall, used = _render(renderers[m])
            times[m].append(wall)
            cpu[m].append(used)
    median = {m: statistics.median(v) for m, v in times.items()}
    median_cpu = {m: statistics.median(v) for m, v in cpu.items()}
    return {
        "integrator": integrator, "build_s": builds, "render_s": times, "median_s": median,
        "cpu_s": cpu, "median_cpu_s": median_cpu,
        "ratio_median": median["sloop"] / median["seed"],
        "ratio_min": min(times["sloop"]) / min(times["seed"]),
        "ratio_cpu": median_cpu["sloop"] / median_cpu["seed"],
        "ratio_cpu_min": min(cpu["sloop"]) / min(cpu["seed"]),
        "faces": {m: _face_counts(scenes[m]) for m in models},
    }


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--width", type=int, default=1280)
    parser.add_argument("--height", type=int, default=720)
    parser.add_argument("--spp", type=int, default=16)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--integrator", nargs="+", default=["whitted", "path"],
                        choices=["whitted", "path"])
    parser.add_argument("-o", "--output", default=None)
    args = parser.parse_args(argv)
    results = {"machine": platform.processor() or platform.machine(),
               "size": [args.width, args.height, args.spp], "repeat": args.repeat,
               "target": TARGET, "runs": []}
    for integrator in args.integrator:
        run = bench(integrator, args.width, args.height, args.spp, args.repeat)
        results["runs"].append(run)
        print(f"{integrator:8s} sloop {run['median_s']['sloop']:.2f} s  "
              f"seed {run['median_s']['seed']:.2f} s  ratio {run['ratio_median']:.3f} "
              f"(fastest {run['ratio_min']:.3f}, CPU time {run['ratio_cpu']:.3f}, least CPU time "
              f"{run['ratio_cpu_min']:.3f}; target ≤ {TARGET})  "
              f"build sloop "
              f"{run['build_s']['sloop']:.2f} s, seed {run['build_s']['seed']:.2f} s", flush=True)
        print(f"         faces {run['faces']}", flush=True)
    if args.output:
        with open(args.output, "w", encoding="utf-8") as handle:
            json.dump(results, handle, indent=2)
    return results


if __name__ == "__main__":
    main()
