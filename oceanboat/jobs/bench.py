"""``oceanboat bench``: render time against pixel count, with and without textures.

The original program's only experiment: its finding was that the time grows
linearly with the number of pixels and that textures cost little. This
benchmark repeats it on the default scene with the Whitted integrator: for each
image size it loads the scene, renders once to compile (and warm) the kernels,
then times :data:`REPEATS` renders and keeps the median. It writes
``bench.json`` (every timing, the least-squares line t = a + b·pixels and its
R², the texture overhead) and ``bench.png`` (the plot).
"""

from __future__ import annotations

import json
import statistics
import time
from pathlib import Path

import numpy as np

from oceanboat.rendering.outputs import atomic_write_bytes
from oceanboat.rendering.renderer import Renderer
from oceanboat.scene.model import apply_overrides, default_scene
from oceanboat.scenes import FOLDER

#: Image sizes of the full run (the largest is 4.2 megapixels).
SIZES = ((320, 180), (640, 360), (960, 540), (1280, 720), (1920, 1080), (2560, 1440),
         (2732, 1536))
#: Image sizes of ``--quick`` (under two minutes on two cores).
QUICK_SIZES = ((320, 180), (640, 360), (960, 540), (1280, 720), (1920, 1080), (2732, 1536))
#: Timed renders per size (the median is kept).
REPEATS = 3


def _textures_dir() -> Path:
    """The shipped textures (``scenes/textures``, installed as ``oceanboat.scenes``)."""

    return FOLDER / "textures"


def _scene(width: int, height: int, spp: int, textured: bool):

    overrides = {"render.width": width, "render.height": height, "render.spp": spp}
    if textured:
        folder = _textures_dir()
        overrides["boat.hull_texture"] = str(folder / "hull_planks.png")
        overrides["boat.sail_texture"] = str(folder / "sail_canvas.png")
    return apply_overrides(default_scene(), overrides)


def time_render(width: int, height: int, spp: int, textured: bool,
                repeats: int = REPEATS) -> dict:
    """Median wall time (s) of warm renders of the default scene at one size."""

    renderer = Renderer(_scene(width, height, spp, textured))
    renderer.render()  # compiles, or loads the kernels from Dr.Jit's cache
    times = []
    for repeat in range(repeats):
        start = time.perf_counter()
        renderer.render(seed=repeat + 1)
        times.append(time.perf_counter() - start)
    return {"width": width, "height": height, "pixels": width * height, "spp": spp,
            "textured": textured, "seconds": statistics.median(times), "all_seconds": times}


def linear_fit(pixels: np.ndarray, seconds: np.ndarray) -> dict:
    """Least-squares line seconds = intercept + slope·pixels, and its R²."""
    slope, intercept = np.polyfit(pixels, seconds, 1)
    predicted = intercept + slope * pixels
    residual = float(np.sum((seconds - predicted) ** 2))
    total = float(np.sum((seconds - seconds.mean()) ** 2))
    return {"intercept_s": float(intercept), "slope_s_per_megapixel": float(slope * 1e6),
            "r2": 1.0 - residual / total if total > 0 else 1.0}


def run_bench(out_dir: str | Path, quick: bool = False, progress: bool = True) -> dict:
    """Run the benchmark and write ``bench.json`` and ``bench.png`` into ``out_dir``."""
    from tqdm import tqdm


    sizes = QUICK_SIZES if quick else SIZES
    spp = 8 if quick else 16
    jobs = [(w, h, textured) for textured in (False, True) for (w, h) in sizes]
    rows = [time_render(w, h, spp, textured)
            for w, h, textured in tqdm(jobs, desc="bench", disable=not progress)]
    result: dict = {"integrator": "whitted", "spp": spp, "quick": quick, "rows": rows}
    for textured in (False, True):
        subset = [r for r in rows if r["textured"] == textured]
        pixels = np.array([r["pixels"] for r in subset], dtype=float)
        seconds = np.array([r["seconds"] for r in subset])
        result["fit_textured" if textured else "fit_plain"] = linear_fit(pixels, seconds)
    plain = {r["pixels"]: r["seconds"] for r in rows if not r["textured"]}
    textured_rows = [r for r in rows if r["textured"]]
    result["texture_overhead"] = float(np.median(
        [r["seconds"] / plain[r["pixels"]] - 1.0 for r in textured_rows]))
    out = Path(out_dir)
    atomic_write_bytes(out / "bench.json", json.dumps(result, indent=2).encode())
    atomic_write_bytes(out / "bench.png", _plot(result))
    return result


def _plot(result: dict) -> bytes:
    import io

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(figsize=(7, 4.5), dpi=110)
    for textured, colour in ((False, "tab:blue"), (True, "tab:orange")):
        rows = [r for r in result["rows"] if r["textured"] == textured]
        mp = np.array([r["pixels"] for r in rows]) / 1e6
        seconds = np.array([r["seconds"] for r in rows])
        fit = result["fit_textured" if textured else "fit_plain"]
        label = "with textures" if textured else "without textures"
        axes.plot(mp, seconds, "o", color=colour, label=label)
        line = np.linspace(0.0, mp.max() * 1.05, 50)
        axes.plot(line, fit["intercept_s"] + fit["slope_s_per_megapixel"] * line, "-",
                  color=colour, alpha=0.7,
                  label=f"fit: {fit['slope_s_per_megapixel']:.3f} s/MP, R² = {fit['r2']:.4f}")
    axes.set_xlabel("pixels (megapixels)")
    axes.set_ylabel("render time (s, median of warm renders)")
    axes.set_title(f"oceanboat whitted, default scene, {result['spp']} spp")
    axes.grid(alpha=0.3)
    axes.legend()
    buffer = io.BytesIO()
    figure.tight_layout()
    figure.savefig(buffer, format="png")
    plt.close(figure)
    return buffer.getvalue()
