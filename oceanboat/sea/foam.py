"""Whitecaps: foam where the choppy sea has folded, one threshold, Monahan & O'Muircheartaigh (1980).

The choppy displacement x ↦ x + λD(x, t) of :mod:`oceanboat.sea.waves`
squeezes the surface under steep crests: its Jacobian J = det(I + λ∇D) falls
below 1 there and below 0 where the crest folds (Tessendorf 2001; the usual
whitecap criterion of FFT oceans). Foam is the memory of that squeeze.

**The model.** A water particle (its undisplaced, Lagrangian position x)
remembers the squeeze it went through with an e-folding memory T
(``water.foam_persistence``, default :data:`DEFAULT_MEMORY` s): its
remembered compression, in seconds, is

    A(x, t) = ∫₀^∞ (1 − J(x, t − s)) e^{−s/T} ds = T (1 − J_T(x, t)),

with J to first order in the displacement's gradient, J ≈ 1 + λ∇·D, and
J_T = 1 + λ∇·D̃ the Jacobian of the past-averaged displacement
D̃ = ∫₀^∞ D(x, t − s) e^{−s/T} ds/T. The field is a sum of waves, so D̃ is
too, in closed form: the wave travelling as e^{∓iωt} is divided by 1 ∓ iωT
(:meth:`oceanboat.sea.waves.Ocean.spectra` with ``memory``). Foam covers the
particle where A exceeds the threshold :data:`THRESHOLD` (seconds), i.e.
where J_T < 1 − THRESHOLD/T, with a soft edge of width :data:`EDGE` in J_T.
So foam forms where the surface has been squeezed hard, persists after the
crest has passed and fades as the memory relaxes (over seconds: no popping,
the waves faster than 1/T barely move it), and each frame is a pure function
of (scene, t) — no state from frame to frame.

**Why a memory, and why one threshold suffices.** The sea of a full wind is
self-similar: the squeeze J of its waves has the same statistics at every
wind (its variance is the slope variance of the waves the cascades hold,
which scale with the peak). What grows with the wind is time: the dominant
waves' periods grow as U, so over a fixed memory T the squeeze of the long
waves is remembered more and that of the short, fast waves averages out; the
variance of J_T grows about as U^1.6 between 10 and 20 m/s (std 0.028, 0.040,
0.049 at 10, 15, 20 m/s, where J's own is 0.15 at each), and a fixed
threshold in the tail of that Gaussian field gives a coverage steep in U as
Monahan's. T is of the order of the decay time of whitecap foam (an e-folding
time of about 3.5 s for oceanic whitecaps, Monahan 1971; 1–4 s for laboratory
breakers, Callaghan et al. 2012); 2 s is the memory at which the one threshold
fitted at 10 m/s holds Monahan best at 15 and 20 m/s (1.5 s: +5 %/−30 %;
2.5 s: +30 %/−7 %, numpy model) — a second constant, fitted with the first.
The patch of foam rides with the crest that squeezed it, lagging behind it,
and fades as the squeeze is forgotten; foam left behind static on the water
(Monahan's decaying stage B) is not modelled.

**Calibration: one constant.** :data:`THRESHOLD` was fitted once, by
:func:`fit_threshold` (``python docs/scripts/plot_foam.py --fit``), so that
the foam fraction of the water — the mean cover of the water particles, as
a top-down render's ``foam.Y`` measures it — equals
Monahan & O'Muircheartaigh's W = 3.84·10⁻⁶ U₁₀^3.41 at ``wind.speed`` = 10 m/s
(U₁₀ = 9.80 m/s by SPEC §15's log profile) with the default sea (256², 4
cascades, choppiness 0.8, T = 2 s), pooled over 8 seeds and 3 times. It is
not a function of the wind: at 3, 15 and 20 m/s the coverage is a prediction
(docs/foam.png; tests/test_foam.py, tests/test_whitecaps.py).

The renderer draws exactly this: :func:`memory_fields` are the
``spectral_water`` textures' channel 2 (:func:`oceanboat.sea.surface.sea_frame`),
the kernel sums them as :func:`memory_jacobian` does and applies
:func:`coverage` with the same threshold and edge.

References: E. C. Monahan and I. O'Muircheartaigh, "Optimal power-law
description of oceanic whitecap coverage dependence on wind speed", J. Phys.
Oceanogr. 10, 2094–2099 (1980). E. C. Monahan, "Oceanic whitecaps", J. Phys.
Oceanogr. 1, 139–144 (1971). A. H. Callaghan, G. B. Deane, M. D. Stokes,
"Laboratory air-entraining breaking waves: imaging visible foam signatures to
estimate energy dissipation", Geophys. Res. Lett. 39 (2012).
"""

from __future__ import annotations

import functools
import math

import numpy as np

from oceanboat.sea.fft import fourier_sum
from oceanboat.sea.spectrum import wind_at_height
from oceanboat.sea.waves import bilinear

#: Monahan & O'Muircheartaigh (1980): W = MONAHAN_A · U₁₀^MONAHAN_B (a fraction).
MONAHAN_A = 3.84e-6
MONAHAN_B = 3.41
#: Height [m] of ``wind.speed``.
WIND_HEIGHT = 12.5
#: The memory T [s] the threshold was fitted with (``water.foam_persistence``'s default).
DEFAULT_MEMORY = 2.0
#: The remembered compression A [s] above which a particle is foam; fitted once at 10 m/s
#: (see the module docstring): at T = 2 s, foam where J_T < 1 − THRESHOLD/T = 0.934.
THRESHOLD = 0.1315
#: Only the longest cascades make whitecaps: the dominant waves, up to 40 peak wavenumbers (with the
#: default tiles). They hold 96–99 % of J_T's variance; the shorter, faster waves would only add a
#: flicker (their J_T is ~1/(ωT) of their J, its rate of change ~1/T of it).
FOAM_CASCADES = 2
#: Width of the soft edge in J_T, from no foam (J_T = J_thr + EDGE/2) to full (J_thr − EDGE/2).
EDGE = 0.02
#: Albedo of fresh foam (Whitlock et al. 1982: 0.5–0.6 in the visible): ``spectral_water``'s
#: Lambertian foam layer and the export's.
FOAM_ALBEDO = 0.55
#: The calibration's sample: seeds of the sea, times [s], lattice points per side.
FIT_SEEDS = tuple(range(8))
FIT_TIMES = (0.0, 37.3, 81.1)
FIT_GRID = 384


def monahan_fraction(u10) -> np.ndarray:
    """Whitecap coverage W (a fraction, 0–1) for the wind ``u10`` [m/s] at 10 m: 3.84·10⁻⁶ U₁₀^3.41."""
    u = np.maximum(np.asarray(u10, dtype=float), 0.0)
    return np.minimum(MONAHAN_A * u ** MONAHAN_B, 1.0)


def u10_of(ocean) -> float:
    """U₁₀ [m/s] of the ocean's wind (given at 12.5 m)."""

    speed = ocean.state.wind_speed
    return wind_at_height(speed, WIND_HEIGHT, 10.0) if speed > 0 else 0.0


def _check_memory(memory: float) -> float:
    memory = float(memory)
    if not (memory >= 0.0 and math.isfinite(memory)):
        raise ValueError(f"foam memory must be a finite time >= 0 s, not {memory!r}")
    return memory


def jacobian_threshold(memory: float = DEFAULT_MEMORY, threshold: float = THRESHOLD) -> float:
    """J_thr = 1 − A_thr/T: foam where J_T is below it (−inf with no memory: no foam)."""
    memory = _check_memory(memory)
    return 1.0 - threshold / memory if memory > 0.0 else -math.inf


@functools.lru_cache(maxsize=32)
def memory_fields(ocean, t: float, memory: float = DEFAULT_MEMORY) -> tuple[np.ndarray, ...]:
    """Per foam cascade (the first :data:`FOAM_CASCADES`), the (N, N) float32 grid of λ∇·D̃ at ``t`` [s].

    Memory T = ``memory`` [s]. J_T = 1 + Σ_c (these, looked up bilinearly as
    :func:`oceanboat.sea.waves.bilinear`).
    One complex FFT per pair of cascades (two real fields share it). Cached: an
    animation's frames and its AOV pass reuse them.
    """
    memory = _check_memory(memory)
    lam = ocean.choppiness
    cascades = ocean.cascades[:FOAM_CASCADES]
    spectra = ocean.spectra(float(t), memory=memory)[:FOAM_CASCADES]
    # ∇·D of D = Σ i (k/|k|) h e^{ik·x} is −|k| h.
    divergence = [-lam * np.hypot(kx, kz) * h for h, (kx, kz) in
                  zip(spectra, (_wavenumbers(ocean, c) for c in cascades), strict=True)]
    grids = []
    for i in range(0, len(divergence), 2):
        pair = divergence[i] + (1j * divergence[i + 1] if i + 1 < len(divergence) else 0.0)
        field = fourier_sum(pair)
        grids.append(np.ascontiguousarray(field.real, dtype=np.float32))
        if i + 1 < len(divergence):
            grids.append(np.ascontiguousarray(field.imag, dtype=np.float32))
    return tuple(grids)


def _wavenumbers(ocean, cascade) -> tuple[np.ndarray, np.ndarray]:
    k = 2.0 * np.pi * np.fft.fftfreq(ocean.resolution, d=cascade.size / ocean.resolution)
    kx, kz = np.meshgrid(k, k, indexing="xy")
    return kx, kz


def memory_jacobian(ocean, x, z, t: float, memory: float = DEFAULT_MEMORY) -> np.ndarray:
    """J_T, the Jacobian of the past-averaged displacement, at the undisplaced points (x, z) [m]."""
    x = np.asarray(x, dtype=float)
    z = np.asarray(z, dtype=float)
    total = np.ones(np.broadcast(x, z).shape)
    grids = memory_fields(ocean, float(t), memory)
    for cascade, grid in zip(ocean.cascades[:len(grids)], grids, strict=True):
        total += bilinear(grid[..., None], x / cascade.size, z / cascade.size)[..., 0]
    return total


def cover(jacobian, limit: float, edge: float = EDGE) -> np.ndarray:
    """Foam cover 0–1 of J_T values: a smoothstep over ``edge`` around ``limit`` (foam below it)."""
    s = np.clip((limit - np.asarray(jacobian, dtype=float)) / edge + 0.5, 0.0, 1.0)
    return s * s * (3.0 - 2.0 * s)


def coverage(jacobian, memory: float = DEFAULT_MEMORY, threshold: float = THRESHOLD) -> np.ndarray:
    """Foam cover 0–1 of J_T values: :func:`cover` over :data:`EDGE` around 1 − ``threshold``/``memory``."""
    return cover(jacobian, jacobian_threshold(memory, threshold))


def foam_coverage(ocean, x, z, t: float, memory: float = DEFAULT_MEMORY,
                  threshold: float = THRESHOLD) -> np.ndarray:
    """Whitecap cover 0–1 at the undisplaced points (x, z) [m] at time ``t`` [s]: what the renderer draws.

    Parameters
    ----------
    ocean : oceanboat.sea.waves.Ocean
        The sea (:func:`oceanboat.sea.surface.ocean_for`).
    x, z : array_like
        Undisplaced (Lagrangian) world coordinates [m], as the sea mesh's texture
        coordinates plus its origin; broadcast together.
    t : float
        The sea's clock [s].
    memory : float
        T [s] (``water.foam_persistence``), ≥ 0; 0 gives no foam.
    threshold : float
        A_thr [s], default :data:`THRESHOLD`.
    """
    x = np.asarray(x, dtype=float)
    z = np.asarray(z, dtype=float)
    if _check_memory(memory) == 0.0:
        return np.zeros(np.broadcast(x, z).shape)
    return coverage(memory_jacobian(ocean, x, z, t, memory), memory, threshold)


def _lattice(ocean, grid: int) -> tuple[np.ndarray, np.ndarray]:
    u = (np.arange(grid) + 0.37) * ocean.cascades[0].size / grid
    return np.meshgrid(u, u, indexing="xy")


def coverage_fraction(ocean, t: float, memory: float = DEFAULT_MEMORY, grid: int = 512,
                      threshold: float = THRESHOLD) -> float:
    """The foam fraction of the water at ``t``: the mean cover over a ``grid`` × ``grid`` lattice of the largest tile.

    The mean over water particles (undisplaced points), as a top-down render whose mesh
    does not resolve the squeeze measures it; weighted by the displaced area |J| it is
    ~8 % lower (the squeezed crests, where foam is, are smaller seen from above).
    """
    x, z = _lattice(ocean, grid)
    return float(np.mean(foam_coverage(ocean, x, z, t, memory, threshold)))


def fit_threshold(oceans, times=FIT_TIMES, grid: int = FIT_GRID, memory: float = DEFAULT_MEMORY) -> float:
    """A_thr [s] that makes the pooled foam fraction of ``oceans`` Monahan's W at their wind.

    ``oceans`` share one wind (the calibration: 10 m/s, seeds :data:`FIT_SEEDS`).
    Bisection to 10⁻⁶ s on the mean cover of :func:`coverage_fraction`'s lattice.
    """
    oceans = list(oceans)
    target = float(monahan_fraction(u10_of(oceans[0])))
    j = np.concatenate([memory_jacobian(ocean, *_lattice(ocean, grid), t, memory).ravel()
                        for ocean in oceans for t in times])
    lo, hi = 0.0, memory  # the cover falls as A_thr grows
    while hi - lo > 1e-6:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if float(np.mean(coverage(j, memory, mid))) > target else (lo, mid)
    return 0.5 * (lo + hi)


__all__ = ["DEFAULT_MEMORY", "EDGE", "THRESHOLD", "coverage", "coverage_fraction", "fit_threshold",
           "foam_coverage", "jacobian_threshold", "memory_fields", "memory_jacobian", "monahan_fraction",
           "u10_of"]
