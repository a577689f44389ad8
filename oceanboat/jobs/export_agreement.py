"""Whether stock Mitsuba's render of an export agrees with oceanboat's ``path`` within noise, per region.

One definition for the tests (tests/test_export.py) and the benchmark
(benchmarks/export_agreement.py). The stock render runs in a fresh
interpreter that never imports oceanboat (:func:`stock_render`); oceanboat
renders the same scene with two sampler seeds. Per region (:func:`regions`),
on the displayed values (:func:`oceanboat.rendering.outputs.display_rgb`, all
channels):

* ``difference`` = mean |stock − ours₁|, ``noise`` = mean |ours₁ − ours₂|: for
  renders that agree the ratio is 1 up to its own noise, and a ratio above 1
  that grows with the spp is a real difference;
* the region's mean of each, and ``z`` = (mean stock − mean ours₁) / σ, with σ
  the standard deviation of the pixels' (ours₁ − ours₂) (channel-averaged) over
  √pixels: the difference of two independent region means in units of its own
  noise.

A region **agrees** (:func:`agrees`) when difference ≤ :data:`NOISE_FACTOR` ·
noise + :data:`SLACK` · mean and the means agree within :data:`MEAN_RTOL`.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np

from oceanboat.jobs.comparison import region_masks
from oceanboat.rendering.llvm import find_llvm
from oceanboat.scene.model import Scene

#: Allowed ratio of the stock-vs-oceanboat mean |Δ| to the seed-to-seed one.
NOISE_FACTOR = 1.2
#: Plus this share of the region's mean: the sky is nearly noise-free (at 36 spp, mean
#: |Δ| ~1e-4 of 0.43), and two renderers' float rounding of one sky differs by more.
SLACK = 1e-3
#: Tolerance on each region's mean displayed value (relative).
MEAN_RTOL = 0.02

#: Renders the exported XML without oceanboat: argv = scene.xml, out.npy, spp, seed.
STOCK = ("import sys, numpy as np, mitsuba as mi; mi.set_variant('llvm_ad_rgb'); "
         "s = mi.load_file(sys.argv[1]); "
         "np.save(sys.argv[2], np.array(mi.render(s, spp=int(sys.argv[3]), seed=int(sys.argv[4])))); "
         "print('IMPORTED', sorted(m for m in sys.modules if m.startswith('oceanboat')))")


def stock_render(xml: Path, spp: int, seed: int, workdir: Path, timeout: float = 600.0) -> np.ndarray:
    """Render ``xml`` with stock Mitsuba in a fresh interpreter that never imports oceanboat.

    Returns the (H, W, 3) linear radiance. Raises ``RuntimeError`` with the
    interpreter's stderr when it fails or when oceanboat entered it.
    """
    out = Path(workdir) / f"stock_{seed}.npy"
    env = {**os.environ, "DRJIT_LIBLLVM_PATH": str(find_llvm())}
    env.pop("PYTHONPATH", None)
    run = subprocess.run([sys.executable, "-c", STOCK, str(xml), str(out), str(spp), str(seed)],
                         cwd=workdir, env=env, capture_output=True, text=True, timeout=timeout)
    if run.returncode != 0:
        raise RuntimeError(f"stock Mitsuba failed: {run.stderr[-2000:]}")
    if "IMPORTED []" not in run.stdout:
        raise RuntimeError(f"oceanboat entered the stock interpreter: {run.stdout[-500:]}")
    return np.load(out)[..., :3]


def regions(scene: Scene, layers: dict, mi) -> dict[str, np.ndarray]:
    """Boolean H×W masks: ``all``, ``boat``, ``water``, ``near water``, ``far water``, ``horizon``, ``sky``.

    ``boat``, ``water``, ``sky`` as :func:`oceanboat.jobs.comparison.region_masks`;
    ``horizon``: the pixels (not the boat's) within one row of the edge between
    water (or boat) and sky in their column, on either side (the horizon band);
    ``near water``: the water of the bottom sixth of the image; ``far water``: the
    rest of the water, less the horizon band; ``sky`` here is the sky less the band.
    """
    masks = region_masks(scene, layers, mi)
    below = masks["water"] | masks["boat"]
    edge = np.zeros_like(below)
    change = below[1:] != below[:-1]
    edge[1:] |= change
    edge[:-1] |= change
    band = edge & ~masks["boat"]
    near = np.zeros_like(below)
    near[5 * scene.render.height // 6:] = True
    return {"all": masks["all"], "boat": masks["boat"], "water": masks["water"],
            "near water": masks["water"] & near, "far water": masks["water"] & ~near & ~band,
            "horizon": band, "sky": masks["sky"] & ~band}


def measure(stock: np.ndarray, first: np.ndarray, second: np.ndarray,
            masks: dict[str, np.ndarray]) -> dict[str, dict]:
    """Per region: pixels, difference, noise, ratio, the means, σ of the mean and z (module docstring).

    ``stock``, ``first``, ``second``: displayed values (H, W, 3) of the stock render and
    of oceanboat's with two seeds.
    """
    result = {}
    for name, mask in masks.items():
        difference = float(np.abs(stock - first)[mask].mean())
        noise = float(np.abs(first - second)[mask].mean())
        sigma = float(np.std((first - second).mean(axis=-1)[mask]) / np.sqrt(mask.sum()))
        mean_stock, mean_ours = float(stock[mask].mean()), float(first[mask].mean())
        result[name] = {"pixels": int(mask.sum()), "difference": difference, "noise": noise,
                        "ratio": difference / noise if noise > 0 else None,
                        "mean_stock": mean_stock, "mean_ours": mean_ours, "sigma_mean": sigma,
                        "z": (mean_stock - mean_ours) / sigma if sigma > 0 else None}
    return result


def agrees(entry: dict) -> bool:
    """Whether one region of :func:`measure` agrees within noise (module docstring)."""
    within = entry["difference"] <= NOISE_FACTOR * entry["noise"] + SLACK * entry["mean_ours"]
    close = abs(entry["mean_stock"] - entry["mean_ours"]) <= MEAN_RTOL * abs(entry["mean_ours"])
    return within and close


__all__ = ["MEAN_RTOL", "NOISE_FACTOR", "SLACK", "STOCK", "agrees", "measure", "regions", "stock_render"]
