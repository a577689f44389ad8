"""The spectral sea's costs and its glitter's noise (issue 10's targets), all ratios in one run.

Cases (each a ratio against a reference measured in the same run, on the same scene):

* **cost**: the default scene at 1280×720×16 spp (``--width/--height/--spp``)
  with ``water.model = "spectral"`` against the same scene with
  ``water.model = "noise"`` (target ≤ 1.5), and ``whitted`` against ``path``
  samples per second on the spectral sea (target ≥ 1.0). Warm renders: the
  median of ``--repeats`` after one compiling render each, the four scenes
  interleaved (wall and process CPU time).
* **animation**: frames 2..N of a water-time animation through
  ``Renderer.update`` (the sea's FFTs, the mesh rewrite, the BVH rebuild and
  the texture upload included) against a warm single render (target ≤ 1.4),
  at the given size and at half of it; the update alone is timed too.
* **glitter noise**: a glint-only scene (black sky and deep water, no boat,
  the sun low ahead), B = the 8×8-pixel block means of luminance; over the
  blocks where the 1024-spp B exceeds 5 % of its maximum,
  RMS(B₁₆ − B₁₀₂₄) / mean(B₁₀₂₄) for two sampler seeds, one sea (target ≤ 0.15).
* **memory**: peak resident memory of a 3840×2160×64 spp render in a fresh
  process (``--memory``; target ≤ 4 GB).

Usage::

    python benchmarks/bench_spectral.py [--quick] [--memory] [--out bench_spectral.json]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time

import numpy as np

LUMINANCE = np.array([0.2126, 0.7152, 0.0722])


def _scene(**settings):
    import oceanboat

    scene = oceanboat.default_scene()
    for key, value in settings.items():
        scene = scene.replace(key.replace("__", "."), value)
    return scene


def _warm(renderer, repeats: int) -> float:
    renderer.render(seed=99)
    times = []
    for i in range(repeats):
        t = time.perf_counter()
        renderer.render(seed=i + 1)
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def cost(width: int, height: int, spp: int, repeats: int) -> dict:
    """The four renderers (noise/spectral × whitted/path), each warmed, then ``repeats``
    rounds of one render each, interleaved so that a shared machine's load falls on all
    alike. Reported: the median wall time and process CPU time of each, and the ratios of
    the medians."""
    import oceanboat

    size = dict(render__width=width, render__height=height, render__spp=spp)
    renderers = {}
    for model in ("noise", "spectral"):
        for integrator in ("whitted", "path"):
            renderer = oceanboat.Renderer(_scene(water__model=model, render__integrator=integrator,
                                                 **size))
            renderer.render(seed=99)  # compiles, or reads the kernel cache
            renderers[f"{model}/{integrator}"] = renderer
    wall = {key: [] for key in renderers}
    cpu = {key: [] for key in renderers}
    for i in range(repeats):
        for key, renderer in renderers.items():
            t, c = time.perf_counter(), _cpu_seconds()
            renderer.render(seed=i + 1)
            wall[key].append(time.perf_counter() - t)
            cpu[key].append(_cpu_seconds() - c)
    times = {key: statistics.median(v) for key, v in wall.items()}
    cpu_times = {key: statistics.median(v) for key, v in cpu.items()}
    return {"seconds": times, "cpu_seconds": cpu_times,
            "spectral_over_noise_whitted": times["spectral/whitted"] / times["noise/whitted"],
            "spectral_over_noise_whitted_cpu": cpu_times["spectral/whitted"] / cpu_times["noise/whitted"],
            "spectral_over_noise_path": times["spectral/path"] / times["noise/path"],
            "whitted_over_path_samples_per_s": times["spectral/path"] / times["spectral/whitted"]}


def _cpu_seconds() -> float:
    """User + system CPU time of this process so far [s]."""
    t = os.times()
    return t.user + t.system


def animation(width: int, height: int, spp: int, frames: int, repeats: int) -> dict:
    import oceanboat

    scene = _scene(water__model="spectral", render__width=width, render__height=height, render__spp=spp)
    renderer = oceanboat.Renderer(scene)
    single = _warm(renderer, repeats)
    totals, updates = [], []
    for frame in range(1, frames):
        new = scene.replace("water.time", 0.5 * frame)
        t0 = time.perf_counter()
        renderer.update(new)
        t1 = time.perf_counter()
        renderer.render(seed=frame)
        t2 = time.perf_counter()
        updates.append(t1 - t0)
        totals.append(t2 - t0)
    return {"width": width, "height": height, "single_render_s": single,
            "frame_s": statistics.median(totals), "update_s": statistics.median(updates),
            "ratio": statistics.median(totals) / single}


def glint_only(width: int, height: int, spp: int, seed: int):
    return _scene(water__model="spectral", water__color=[0.0, 0.0, 0.0], water__foam=False,
                  atmosphere__aerial_perspective=False, sky__model="constant",
                  sky__brightness=0.0, sky__ambient=0.0, boat__position=[-5.0e4, 5.0e4],
                  sun__datetime="2024-07-15T18:00:00+03:00", camera__position=[0.0, 10.0, 0.0],
                  camera__target=[-60.0, 0.0, -60.0], render__width=width, render__height=height,
                  render__spp=spp, render__seed=seed)


def _blocks(image: np.ndarray, size: int = 8) -> np.ndarray:
    lum = image.astype(float) @ LUMINANCE
    h, w = (lum.shape[0] // size) * size, (lum.shape[1] // size) * size
    return lum[:h, :w].reshape(h // size, size, w // size, size).mean(axis=(1, 3))


def glitter_noise(width: int, height: int, reference_spp: int) -> dict:
    import oceanboat
    from oceanboat.sky.sun import scene_sun_position as sun_position

    scene = glint_only(width, height, reference_spp, 0)
    sun = np.asarray(sun_position(scene).direction)
    # Aim at the sun's mirror point, 10 m below the camera.
    distance = 10.0 * np.hypot(sun[0], sun[2]) / sun[1]
    target = np.array([sun[0], 0.0, sun[2]]) / np.hypot(sun[0], sun[2]) * distance
    scene = scene.replace("camera.target", target.tolist())
    reference = _blocks(oceanboat.render(scene).image)
    mask = reference > 0.05 * reference.max()
    result = {"reference_spp": reference_spp, "blocks": int(mask.sum())}
    for seed in (1, 2):
        low = scene.replace("render.spp", 16).replace("render.seed", seed)
        blocks = _blocks(oceanboat.render(low).image)
        result[f"seed_{seed}"] = float(np.sqrt(np.mean((blocks - reference)[mask] ** 2))
                                       / reference[mask].mean())
    return result


def memory() -> dict:
    code = ("import resource, oceanboat\n"
            "s = oceanboat.default_scene()\n"
            "for k, v in [('water.model', 'spectral'), ('render.width', 3840), ('render.height', 2160),"
            " ('render.spp', 64)]:\n    s = s.replace(k, v)\n"
            "oceanboat.render(s)\n"
            "print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)\n")
    t = time.perf_counter()
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return {"peak_rss_gb": int(out.stdout.split()[-1]) / 1024 ** 2, "seconds": time.perf_counter() - t}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--width", type=int, default=1280)
    parser.add_argument("--height", type=int, default=720)
    parser.add_argument("--spp", type=int, default=16)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--frames", type=int, default=8)
    parser.add_argument("--quick", action="store_true", help="640×360, 1 repeat, 4 frames")
    parser.add_argument("--memory", action="store_true", help="also the 3840×2160×64 spp peak memory")
    parser.add_argument("--out")
    args = parser.parse_args()
    if args.quick:
        args.width, args.height, args.repeats, args.frames = 640, 360, 1, 4
    result = {"cost": cost(args.width, args.height, args.spp, args.repeats)}
    print("cost", json.dumps(result["cost"], indent=1))
    result["animation"] = [animation(args.width, args.height, args.spp, args.frames, args.repeats),
                           animation(args.width // 2, args.height // 2, args.spp, args.frames, args.repeats)]
    print("animation", json.dumps(result["animation"], indent=1))
    result["glitter_noise"] = glitter_noise(320, 180, 256 if args.quick else 1024)
    print("glitter", json.dumps(result["glitter_noise"], indent=1))
    if args.memory:
        result["memory"] = memory()
        print("memory", json.dumps(result["memory"], indent=1))
    if args.out:
        with open(args.out, "w") as f:
            json.dump(result, f, indent=1)


if __name__ == "__main__":
    main()
