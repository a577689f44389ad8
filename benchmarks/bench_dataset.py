"""Dataset throughput: images per hour in one process and on 2 local Dask workers (SPEC §19).

Run by hand::

    .venv/bin/python benchmarks/bench_dataset.py                      # 1280×720, 16 spp, 8 images
    .venv/bin/python benchmarks/bench_dataset.py --width 320 --height 180 --spp 4 -n 12

Each run renders the default scene under the default vary into a fresh
temporary folder. Reported per run: images per hour (wall clock, scene load
and, on Dask, the cluster's start included), the mean render time per image
and the per-image overhead beyond the render (drawing and updating the
scene, the pixel-centre label pass, writing PNG/EXR/JSON) as a fraction of
the render (the issue's target: ≤ 15 %), as the mean over the images and for
the median image (a long run's steady state: the first image of each boat
layout pays its scene load and kernel compiles).
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import tempfile
import time
from pathlib import Path


def cpu_seconds() -> float:
    """CPU time [s] of this process (all its threads) and of its reaped children (Dask's workers)."""
    own, children = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime


def run(scene, n: int, dask: str | None, workers: int | None) -> dict:
    from oceanboat.jobs.datasets import dataset, throughput

    with tempfile.TemporaryDirectory() as folder:
        start, cpu = time.perf_counter(), cpu_seconds()
        result = dataset(scene, n, Path(folder) / "set", seed=1, dask=dask, workers=workers, progress=False)
        wall = time.perf_counter() - start
        cpu = cpu_seconds() - cpu
    # The CPU share tells a shared machine's figures apart: wall clock waits on other jobs too.
    return {**throughput(result.timings, wall), "cpu_s": cpu, "cpu_per_image_s": cpu / n,
            "load_average": os.getloadavg()[0]}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--width", type=int, default=1280)
    parser.add_argument("--height", type=int, default=720)
    parser.add_argument("--spp", type=int, default=16)
    parser.add_argument("-n", type=int, default=8)
    parser.add_argument("--json", help="also write the figures to this file")
    args = parser.parse_args()

    import oceanboat

    scene = oceanboat.default_scene()
    for key, value in {"render.width": args.width, "render.height": args.height, "render.spp": args.spp}.items():
        scene = scene.replace(key, value)
    figures = {"size": [args.width, args.height], "spp": args.spp, "images": args.n,
               "one_process": run(scene, args.n, None, None),
               "dask_2_workers": run(scene, args.n, "local", 2)}
    for name in ("one_process", "dask_2_workers"):
        f = figures[name]
        print(f"{name:15s} {f['images_per_hour']:8.0f} images/h  render {f['render_s']:.2f} s/image  "
              f"overhead {f['overhead_s']:.3f} s/image = {100 * f['overhead_fraction']:.1f} % of the render "
              f"(labels {f['labels_s']:.3f} s, writing {f['write_s']:.3f} s, scene {f['prepare_s']:.3f} s); "
              f"median image: render {f['median_render_s']:.2f} s, overhead "
              f"{100 * f['median_overhead_fraction']:.1f} %; CPU {f['cpu_per_image_s']:.2f} s/image "
              f"(load average {f['load_average']:.1f})")
    if args.json:
        Path(args.json).write_text(json.dumps(figures, indent=1))


if __name__ == "__main__":
    main()
