"""Per-frame cost of an animation against a warm single render (issue 5, item 3).

The Mitsuba scene is loaded once per animation and every later frame is an
in-place parameter update (``Renderer.update``), so frames after the first
should cost about what a single warm render of one frame costs. This script
measures, in one run, at one size and spp:

* **warm single render**: a renderer built for frame 0, rendered once to
  compile (cold), then ``--repeats`` times before and ``--repeats`` times
  after the animation; the median of those;
* **frames 2..N** of :func:`oceanboat.jobs.animation.animate` on the same scene
  (into a temporary folder): the median of their whole cost (scene update +
  render + atomic PNG write) and of each part;
* **kernels**: with Dr.Jit's kernel history on, the render kernels (the
  integrator's megakernel, ≥ 1000 IR operations) launched during the
  animation: how many distinct ones and how many had to be compiled (found
  neither in memory nor in the disk cache). One distinct render kernel for
  N launches means every frame reused it; a parameter baked into the kernel
  as a literal would give a new one every frame. (The animation's own
  renderer may get a render kernel of another hash than the warm renderer's
  once — Dr.Jit numbers the plugin instances of each loaded scene — and with
  the sun moving, the first update of the environment map changes the render
  kernel once; both are one-off.)

Target: median(frames 2..N) / warm single render ≤ 1.2. Cases: the sun fixed
(default) and, with ``--sun-moves``, the sun moving with the clock (a new
environment map per frame). Prints a table and writes JSON.

Usage::

    python benchmarks/bench_animation.py --width 320 --height 180 --spp 16 \\
        --frames 12 --out bench_animation.json
"""

from __future__ import annotations

import argparse
import platform
import statistics
import sys
import tempfile
import time

from json_report import emit  # benchmarks/json_report.py (run as scripts from benchmarks/)

TARGET_RATIO = 1.2


def _scene(args, sun_moves: bool):
    from oceanboat.scene.model import apply_overrides, default_scene, load_scene

    overrides = {"render.width": args.width, "render.height": args.height,
                 "render.spp": args.spp, "animation.frames": args.frames,
                 "animation.dt": args.dt, "animation.sun_moves": sun_moves}
    if args.scene:
        return load_scene(args.scene, overrides)
    return apply_overrides(default_scene(), overrides)


#: Kernels with at least this many IR operations are render kernels (the
#: megakernel of the integrator has thousands; parameter updates have ~10-20).
RENDER_KERNEL_OPS = 1000


def _history(dr) -> list[tuple[str, bool, bool]]:
    """(hash, compiled here, render kernel) of the kernels launched since the last call.

    "Compiled here" means found neither in memory nor in the on-disk cache.
    """
    return [(k["hash"], not (k["cache_hit"] or k["cache_disk"]),
             k.get("operation_count", 0) >= RENDER_KERNEL_OPS)
            for k in dr.kernel_history() if "hash" in k]


def _time_renders(renderer, repeats: int) -> list[float]:
    seconds = []
    for _ in range(repeats):
        t = time.perf_counter()
        renderer.render()
        seconds.append(time.perf_counter() - t)
    return seconds


def run_case(args, sun_moves: bool) -> dict:
    import drjit as dr

    from oceanboat.jobs.animation import animate, frame_poses, frame_scene
    from oceanboat.rendering.renderer import Renderer

    scene = _scene(args, sun_moves)
    first = frame_scene(scene, frame_poses(scene)[0])

    dr.kernel_history()  # clear
    t = time.perf_counter()
    renderer = Renderer(first)
    load_s = time.perf_counter() - t
    t = time.perf_counter()
    renderer.render()
    cold_s = time.perf_counter() - t
    warm = _time_renders(renderer, args.repeats)
    known = {h for h, _, _ in _history(dr)}

    with tempfile.TemporaryDirectory(prefix="bench_animation_") as folder:
        result = animate(scene, folder, progress=False)
    history = _history(dr)
    # Timed again after the animation, so a change of the machine's load
    # during the run (it is shared) weighs on both sides alike.
    warm += _time_renders(renderer, args.repeats)
    del renderer
    later = result.timings[1:]  # frames 2..N (index 1..N-1)
    new_kernels = sorted({h for h, _, _ in history if h not in known})
    render_kernels = [(h, c) for h, c, big in history if big]
    warm_s = statistics.median(warm)
    frame_s = statistics.median(t.total_s for t in later)
    return {
        "case": "sun moves" if sun_moves else "sun fixed",
        "width": args.width, "height": args.height, "spp": args.spp, "frames": args.frames,
        "scene_load_s": load_s, "cold_render_s": cold_s, "warm_render_s": warm_s,
        "warm_render_all_s": warm,
        "animation_build_s": result.build_s,
        "frame1_s": result.timings[0].total_s,
        "median_frame_s": frame_s,
        "median_update_s": statistics.median(t.update_s for t in later),
        "median_render_s": statistics.median(t.render_s for t in later),
        "median_write_s": statistics.median(t.write_s for t in later),
        "ratio": frame_s / warm_s,
        "render_only_ratio": statistics.median(t.render_s for t in later) / warm_s,
        "kernels_launched": len(history),
        "kernels_compiled_in_animation": sum(1 for _, c, _ in history if c),
        "new_kernel_hashes": len(new_kernels),
        "render_kernel_launches": len(render_kernels),
        "render_kernel_hashes": len({h for h, _ in render_kernels}),
        "render_kernels_compiled": sum(1 for _, c in render_kernels if c),
        "frames_detail": [{"index": t.index, "update_s": t.update_s, "render_s": t.render_s,
                           "write_s": t.write_s} for t in result.timings],
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--scene", help="scene file (default: the built-in scene)")
    parser.add_argument("--width", type=int, default=320)
    parser.add_argument("--height", type=int, default=180)
    parser.add_argument("--spp", type=int, default=16)
    parser.add_argument("--frames", type=int, default=12)
    parser.add_argument("--dt", type=float, default=0.5)
    parser.add_argument("--repeats", type=int, default=4,
                        help="warm single renders timed before and after the animation")
    parser.add_argument("--sun-moves", action="store_true",
                        help="also time the case with the sun moving with the clock")
    parser.add_argument("--variant", default="llvm_ad_rgb")
    parser.add_argument("--out", help="JSON file (default: stdout only)")
    args = parser.parse_args(argv)
    if args.frames < 3:
        parser.error("--frames must be at least 3")

    from oceanboat.rendering.runtime import load_mitsuba

    load_mitsuba(args.variant)
    import drjit as dr

    dr.set_flag(dr.JitFlag.KernelHistory, True)
    cases = [run_case(args, False)] + ([run_case(args, True)] if args.sun_moves else [])
    report = {"benchmark": "animation per-frame cost", "target_ratio": TARGET_RATIO,
              "variant": args.variant, "machine": platform.processor() or platform.machine(),
              "python": platform.python_version(), "cases": cases}

    header = (f"{'case':<10} {'size':>9} {'spp':>4} {'warm 1 frame':>12} {'frames 2..N':>11} "
              f"{'update':>7} {'render':>7} {'write':>6} {'ratio':>6} {'kernels d/l/c':>13}")
    print(header)
    for c in cases:
        print(f"{c['case']:<10} {c['width']:>4}x{c['height']:<4} {c['spp']:>4} "
              f"{c['warm_render_s']:>11.3f}s {c['median_frame_s']:>10.3f}s "
              f"{c['median_update_s']:>6.3f}s {c['median_render_s']:>6.3f}s "
              f"{c['median_write_s']:>5.3f}s {c['ratio']:>6.2f} "
              f"{c['render_kernel_hashes']:>5}/{c['render_kernel_launches']}/"
              f"{c['render_kernels_compiled']}")
    print(f"target: ratio <= {TARGET_RATIO} (median of frames 2..N / warm single render); "
          "kernels d/l/c: distinct render kernels / launches / compiled in the animation")
    return emit(report, args.out)


if __name__ == "__main__":
    sys.exit(main())
