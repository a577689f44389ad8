"""Peak memory of a huge render under two bounds, and that both give the same picture (issue 16).

Renders the default scene at SIZE × SIZE (16384 by default) at 1 spp twice,
each in a fresh ``oceanboat render`` process: once under the default bound
(``render.memory_limit = 0``: half of the machine's memory; the float picture
in memory) and once under ``--limit`` GB (the float picture memory-mapped
from a temporary file, :mod:`oceanboat.rendering.memory`). While each runs, its
``/proc/PID/status`` is read every 20 ms: the peak resident set (VmHWM), and
the peaks of its anonymous part (RssAnon: memory only the process holds) and
of its file-backed part (RssFile: pages the system may write out and drop).
The two PNGs must be byte-identical.

    python benchmarks/bench_memory.py [--size 16384] [--limit 4]

Before the bound (the same render on main of 2026-12-14): 24.4 GB peak resident
set (``/usr/bin/time -v``) on a machine of 25 GB — the float64 view transform
of the whole picture.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path


def _status(pid: int) -> dict[str, int]:
    values = {}
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            key, _, rest = line.partition(":")
            if key in ("VmRSS", "VmHWM", "RssAnon", "RssFile", "RssShmem"):
                values[key] = int(rest.split()[0]) * 1024
    except (OSError, ValueError):
        pass
    return values


def run(size: int, limit: float, output: Path) -> dict[str, float]:
    """One render in a child process; its peaks [bytes] and its wall time [s]."""
    argv = [sys.executable, "-m", "oceanboat", "render", "-o", str(output),
            "--set", f"render.width={size}", "--set", f"render.height={size}",
            "--set", "render.spp=1", "--set", f"render.memory_limit={limit}"]
    start = time.perf_counter()
    child = subprocess.Popen(argv)
    peaks = {"VmHWM": 0, "RssAnon": 0, "RssFile": 0}
    done = threading.Event()

    def watch() -> None:
        while not done.is_set():
            for key, value in _status(child.pid).items():
                if key in peaks:
                    peaks[key] = max(peaks[key], value)
            time.sleep(0.02)

    watcher = threading.Thread(target=watch, daemon=True)
    watcher.start()
    _, status, usage = os.wait4(child.pid, 0)
    done.set()
    watcher.join()
    child.returncode = os.waitstatus_to_exitcode(status)
    if child.returncode != 0:
        raise SystemExit(f"render failed with status {child.returncode}")
    return {**{k: float(v) for k, v in peaks.items()}, "maxrss": usage.ru_maxrss * 1024.0,
            "wall_s": time.perf_counter() - start}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=16384)
    parser.add_argument("--limit", type=float, default=4.0, help="the tight bound [GB]")
    args = parser.parse_args()
    from oceanboat.rendering import memory
    from oceanboat.scene.model import default_scene

    scene = default_scene().replace("render.width", args.size).replace(
        "render.height", args.size).replace("render.spp", 1)
    with tempfile.TemporaryDirectory() as folder:
        results = {}
        for label, limit in (("default bound", 0.0), (f"{args.limit:g} GB bound", args.limit)):
            plan = memory.plan(scene.replace("render.memory_limit", limit).render)
            print(f"{label}: limit {plan.limit / 1e9:.2f} GB, estimate {plan.in_memory / 1e9:.2f} GB "
                  f"in memory / {plan.on_disk / 1e9:.2f} GB mapped; picture "
                  f"{'mapped from disk' if plan.picture_on_disk else 'in memory'}", flush=True)
            results[label] = run(args.size, limit, Path(folder) / f"{limit:g}.png")
            r = results[label]
            print(f"  peak resident {r['maxrss'] / 1e9:.2f} GB (VmHWM {r['VmHWM'] / 1e9:.2f}), "
                  f"anonymous {r['RssAnon'] / 1e9:.2f} GB, file-backed {r['RssFile'] / 1e9:.2f} GB, "
                  f"{r['wall_s']:.0f} s", flush=True)
        first, second = (Path(folder) / f"{x:g}.png" for x in (0.0, args.limit))
        same = first.read_bytes() == second.read_bytes()
        print(f"PNGs byte-identical: {same}")
        if not same:
            raise SystemExit(1)


if __name__ == "__main__":
    main()
