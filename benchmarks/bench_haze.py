"""Render time with aerial perspective on against off (issue 13, target 3).

The default scene at 1280×720×16 spp, under each integrator (``whitted``, and
``path``, which becomes oceanboat's ``hazy_path`` with the haze on), rendered by
two warm :class:`oceanboat.rendering.renderer.Renderer` objects in one run: one with
``atmosphere.aerial_perspective = true`` (the default), one with it off. Each
renders once to compile, then the two alternate ``--repeats`` times (on, off,
on, off, …) so that a change of the shared machine's load weighs on both
alike. Reported: the median of each (wall clock), their ratio, the ratio of
each adjacent on/off pair (its median too), and the ratio of the medians of
the process's CPU time (all threads), which varies less with the load of a
shared machine.

Target (issue 13): on / off ≤ 1.1 under both integrators.

Usage::

    python benchmarks/bench_haze.py [--width 1280 --height 720 --spp 16 --repeats 5]
                                    [--integrators whitted path] [--out bench_haze.json]
"""

from __future__ import annotations

import argparse
import platform
import statistics
import sys
import time

from json_report import emit  # benchmarks/json_report.py (run as scripts from benchmarks/)

#: Largest allowed render time with the haze on over the time with it off.
TARGET_RATIO = 1.1


def _renderers(integrator: str, args):
    from oceanboat.rendering.renderer import Renderer
    from oceanboat.scene.model import apply_overrides, default_scene

    base = apply_overrides(default_scene(), {
        "render.width": args.width, "render.height": args.height, "render.spp": args.spp,
        "render.integrator": integrator})
    return {on: Renderer(apply_overrides(base, {"atmosphere.aerial_perspective": on}))
            for on in (True, False)}


def _timed(renderer) -> tuple[float, float]:
    """(wall-clock, CPU) seconds of one render: the CPU time varies less with a shared machine's load."""
    cpu, t = time.process_time(), time.perf_counter()
    renderer.render()
    return time.perf_counter() - t, time.process_time() - cpu


def run_case(integrator: str, args) -> dict:
    """Warm renders of ``integrator`` with the haze on and off, alternating."""
    renderers = _renderers(integrator, args)
    for r in renderers.values():
        r.render()  # compile
    on, off = [], []
    for _ in range(args.repeats):
        on.append(_timed(renderers[True]))
        off.append(_timed(renderers[False]))
    pairs = [a[0] / b[0] for a, b in zip(on, off, strict=True)]
    cpu_on, cpu_off = [c for _, c in on], [c for _, c in off]
    on, off = [w for w, _ in on], [w for w, _ in off]
    return {"integrator": integrator, "on_s": on, "off_s": off, "cpu_on_s": cpu_on,
            "cpu_off_s": cpu_off,
            "median_on_s": statistics.median(on), "median_off_s": statistics.median(off),
            "ratio": statistics.median(on) / statistics.median(off),
            "cpu_ratio": statistics.median(cpu_on) / statistics.median(cpu_off),
            "pair_ratios": pairs, "median_pair_ratio": statistics.median(pairs)}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--width", type=int, default=1280)
    parser.add_argument("--height", type=int, default=720)
    parser.add_argument("--spp", type=int, default=16)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--integrators", nargs="+", default=["whitted", "path"],
                        choices=["whitted", "path"])
    parser.add_argument("--out", help="JSON file (default: stdout only)")
    args = parser.parse_args(argv)

    cases = [run_case(name, args) for name in args.integrators]
    report = {"benchmark": "aerial perspective on / off", "target_ratio": TARGET_RATIO,
              "size": [args.width, args.height, args.spp],
              "machine": platform.processor() or platform.machine(),
              "python": platform.python_version(), "cases": cases}
    print(f"{'integrator':<10} {'haze on':>9} {'haze off':>9} {'ratio':>6} {'pairs (median)':>15} "
          f"{'CPU ratio':>9}")
    for c in cases:
        print(f"{c['integrator']:<10} {c['median_on_s']:>8.2f}s {c['median_off_s']:>8.2f}s "
              f"{c['ratio']:>6.3f} {c['median_pair_ratio']:>15.3f} {c['cpu_ratio']:>9.3f}")
    print(f"target: ratio <= {TARGET_RATIO} ({args.width}x{args.height}x{args.spp} spp, warm)")
    return emit(report, args.out)


if __name__ == "__main__":
    sys.exit(main())
