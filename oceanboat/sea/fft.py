"""The sea's inverse FFTs: scipy's pocketfft, on every core this process may use.

numpy's FFT runs on one thread; scipy's takes ``workers``: a batch of four 256²
transforms (a cascade's packed fields), scaled by N², runs 3.6× as fast on two
cores, unnormalised and in place (4.5 → 1.2 ms, this machine). The result is numpy's to rounding (~10⁻¹⁷ of
the field's scale): the same pocketfft, another summation order.
"""

from __future__ import annotations

import os

import numpy as np
import scipy.fft


def fft_workers() -> int:
    """Threads an FFT may use: ``OCEANBOAT_THREADS`` (a local Dask worker's share of the cores, set by
    :mod:`oceanboat.jobs.cluster`, which also gives Dr.Jit that many), else every core, as Dr.Jit."""
    threads = os.environ.get("OCEANBOAT_THREADS")
    if threads:
        return max(1, int(threads))
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)


def fourier_sum(spectra: np.ndarray, axes=(-2, -1)) -> np.ndarray:
    """Σ_k F_k e^{+ik·x} on the grid: ``N² numpy.fft.ifft2(spectra, axes=axes)``, complex.

    Unnormalised (scipy's ``norm="forward"``), which spares a pass over the result; ``spectra``
    may be overwritten (the callers' arrays are temporaries).
    """
    return scipy.fft.ifft2(spectra, axes=axes, norm="forward", overwrite_x=True, workers=fft_workers())


__all__ = ["fft_workers", "fourier_sum"]
