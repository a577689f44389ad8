"""A linear random-phase sea synthesised by FFT on cascades of tiles (Tessendorf 2001).

The height of the sea at the horizontal point x = (x, z) [m] and time t [s] is

    η(x, t) = Σ_k h(k, t) e^{i k·x},
    h(k, t) = h₀(k) e^{−iω(k)t} + conj(h₀(−k)) e^{+iω(k)t},
    h₀(k)   = ½ (ξ₁ + iξ₂) √(Ψ(k) Δk_x Δk_z),

with ξ standard Gaussian numbers drawn from the sea's own seed, Ψ the
one-sided directional spectrum of :mod:`oceanboat.sea.spectrum` and ω the
dispersion relation ω² = g k (1 + (k/k_m)²) tanh(k d). (The sign of ω t is
the one that makes the waves of Ψ travel along k, i.e. downwind, with numpy's
``e^{+ik·x}`` inverse FFT.) h is Hermitian, so η is real, and
E η² = Σ ½ (Ψ(k) + Ψ(−k)) Δk² = ∫Ψ dk = m₀: the two-term h(k, t) carries
both halves of the variance, each h₀ only half of it.

Choppy waves (Tessendorf's horizontal displacement): the surface point of
the undisplaced ("Lagrangian") coordinate x sits at x + λ D(x, t), with
D = Σ i (k/|k|) h e^{ik·x} and λ = ``choppiness``: a cosine wave η = A cos kx
becomes the Gerstner (trochoidal) wave x − λA sin kx, sharp at its crests.
The Jacobian of that map, J = (1 + λ ∂D_x/∂x)(1 + λ ∂D_z/∂z) − λ² (∂D_x/∂z)²,
falls below 1 where the surface is squeezed and below 0 where it folds (the
whitecap criterion).

**Cascades.** One tile can hold neither the 100 m swell nor the 1 cm
ripples. The spectrum is split into wavenumber bands, each synthesised on its
own periodic tile of size L_i = L₀ / r^i (r = :data:`CASCADE_RATIO`, an
irrational-looking 7.31 so that no two tiles share a period and no tiling
shows): band i holds the wavenumbers kb_i ≤ |k| < kb_{i+1} with
kb_i = :data:`BAND_CYCLES` · 2π / L_i (at least that many wave periods per
tile), kb_0 = 0 and the finest band's top r·kb at its own tile. With N = 256
every band's top is 0.34 of its tile's Nyquist wavenumber π N / L_i (six grid
points per wavelength), so a bilinear lookup of the grid (as the renderer's
textures do) reproduces it. The sum over the cascades is the whole field; what lies above
the finest band is left to the renderer's microfacet roughness
(:meth:`Ocean.unresolved_slope_variance`).

Every quantity here is the field the renderer draws: the renderer uploads
:meth:`Ocean.fields` as its textures and :func:`bilinear` here is the same
lookup, so a buoy put at (x, z) with :meth:`Ocean.height` sees the rendered
sea.

Reference: J. Tessendorf, "Simulating Ocean Water", SIGGRAPH 2001 course
notes (revised 2004).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from oceanboat.sea.fft import fourier_sum
from oceanboat.sea.spectrum import SeaState, Spectrum, cox_munk_slope_variance

#: Ratio of the tile sizes of successive cascades.
CASCADE_RATIO = 7.31
#: The lowest wavenumber of band i > 0 is BAND_CYCLES wave periods per tile.
BAND_CYCLES = 6.0
#: Channels of :meth:`Ocean.fields`: the height's slopes and the displacement's gradient.
FIELD_CHANNELS = ("slope_x", "slope_z", "ddx_dx", "ddz_dz", "ddx_dz", "height", "disp_x", "disp_z")


@dataclass(frozen=True)
class Cascade:
    """One tile of the synthesis.

    Attributes
    ----------
    size : float
        Tile size L [m] (the tile is periodic in x and z with this period).
    k_low, k_high : float
        The band of wavenumbers |k| it holds [rad/m].
    """

    size: float
    k_low: float
    k_high: float


def cascade_sizes(largest: float, count: int) -> tuple[float, ...]:
    """Tile sizes [m] L_i = largest / CASCADE_RATIO**i, i < count."""
    if not (largest > 0 and math.isfinite(largest)):
        raise ValueError(f"largest tile must be a positive finite size, not {largest!r}")
    if count < 1:
        raise ValueError(f"need at least one cascade, not {count!r}")
    return tuple(largest / CASCADE_RATIO ** i for i in range(count))


def default_tile(spectrum: Spectrum) -> float:
    """The largest tile [m]: 8 peak wavelengths of the wind sea (and 3 of the swell), 20–5000 m."""
    state = spectrum.state
    k_peak = spectrum.peak_wavenumber
    # A calm (no wind sea below ~0.5 m/s) has no peak: a small tile for the ripples.
    tile = 8.0 * 2.0 * math.pi / k_peak if math.isfinite(k_peak) and k_peak > 0 else 20.0
    if state.swell_height > 0:
        omega = 2.0 * math.pi / state.swell_period
        k_swell = _wavenumber_of(omega, spectrum)
        tile = max(tile, 3.0 * 2.0 * math.pi / k_swell)
    return float(min(max(tile, 20.0), 5000.0))


def _wavenumber_of(omega: float, spectrum: Spectrum) -> float:
    """The wavenumber [rad/m] of angular frequency ``omega`` (bisection on the dispersion)."""
    lo, hi = 1e-6, 1e4
    for _ in range(100):
        mid = math.sqrt(lo * hi)
        if float(spectrum.omega(mid)) < omega:
            lo = mid
        else:
            hi = mid
    return math.sqrt(lo * hi)


def _wavenumbers(size: float, n: int) -> tuple[np.ndarray, np.ndarray]:
    k = 2.0 * np.pi * np.fft.fftfreq(n, d=size / n)
    kx, kz = np.meshgrid(k, k, indexing="xy")  # rows: z, columns: x
    return kx, kz


class Ocean:
    """The sea's height field: a spectrum, a seed and its cascades.

    Parameters
    ----------
    state : SeaState
        Wind, spectrum model, fetch, depth and swell.
    seed : int
        The sea's own seed (``water.seed``): the same seed gives the same sea.
    resolution : int
        Grid points N per side of every tile, 16–2048 (FFTs are fastest for powers of two).
    cascades : int
        Number of tiles, 1–6.
    tile : float, optional
        Size [m] of the largest tile (default: :func:`default_tile`).
    choppiness : float
        λ of the horizontal displacement, 0–2.

    Grids are indexed [row, column] = [z, x]: grid point (j, i) of cascade c
    is at x = i L_c / N, z = j L_c / N.
    """

    def __init__(self, state: SeaState, seed: int = 0, resolution: int = 256, cascades: int = 4,
                 tile: float | None = None, choppiness: float = 1.0):
        if not 16 <= resolution <= 2048:
            raise ValueError(f"resolution must be 16 to 2048 grid points, not {resolution!r}")
        if not 1 <= cascades <= 6:
            raise ValueError(f"cascades must be 1 to 6, not {cascades!r}")
        if not 0.0 <= choppiness <= 2.0:
            raise ValueError(f"choppiness must be 0 to 2, not {choppiness!r}")
        self.state = state
        self.spectrum = Spectrum(state)
        self.seed = int(seed)
        self.resolution = int(resolution)
        self.choppiness = float(choppiness)
        sizes = cascade_sizes(tile if tile is not None else default_tile(self.spectrum), cascades)
        bounds = [0.0] + [BAND_CYCLES * 2.0 * math.pi / s for s in sizes[1:]]
        bounds.append(BAND_CYCLES * 2.0 * math.pi * CASCADE_RATIO / sizes[-1])
        self.cascades = tuple(Cascade(s, lo, hi) for s, lo, hi in zip(sizes, bounds[:-1], bounds[1:],
                                                                         strict=True))
        # Per cascade, on its band only (h is 0 elsewhere; the band is its own mirror k → −k):
        self._band: list[np.ndarray] = []  # (N, N) bool
        self._h0: list[np.ndarray] = []  # h₀(k) (n_band,) complex
        self._minus: list[np.ndarray] = []  # conj(h₀(−k)) (n_band,) complex
        self._omega: list[np.ndarray] = []  # ω(k) (n_band,) [rad/s]
        self._k: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []  # kx, kz, |k| (n_band,) [rad/m]
        self._phases: tuple[float, list] = (math.nan, [])
        self._spectra: dict[tuple[float, float], list[np.ndarray]] = {}
        self._fields: dict[float, tuple[list[np.ndarray], tuple[np.ndarray, ...]]] = {}
        rng = np.random.default_rng(np.random.SeedSequence([self.seed, 0x5EA]))
        n = self.resolution
        for cascade in self.cascades:
            kx, kz = _wavenumbers(cascade.size, n)
            k = np.hypot(kx, kz)
            dk = 2.0 * np.pi / cascade.size
            band = (k >= cascade.k_low) & (k < cascade.k_high) & (k > 0)
            if n % 2 == 0:
                # The Nyquist row and column have no conjugate partner: leave them out.
                band[n // 2, :] = False
                band[:, n // 2] = False
            # The spectrum and the dispersion are pointwise: evaluated on the band only (~9 % of the grid).
            psi = self.spectrum.density(kx[band], kz[band])
            xi = rng.standard_normal((2, n, n))
            h0 = np.zeros((n, n), dtype=complex)
            h0[band] = 0.5 * (xi[0][band] + 1j * xi[1][band]) * np.sqrt(psi * dk * dk)
            minus = np.conj(np.roll(np.flip(h0, axis=(0, 1)), 1, axis=(0, 1)))
            self._band.append(band)
            self._h0.append(_frozen(h0[band]))
            self._minus.append(_frozen(minus[band]))
            self._omega.append(_frozen(self.spectrum.omega(k[band])))  # k > 0 on the band
            self._k.append((kx[band], kz[band], k[band]))

    # -- the spectrum's figures ------------------------------------------------

    @property
    def hs(self) -> float:
        """Significant wave height 4√m₀ [m] of the spectrum."""
        return self.spectrum.hs

    @property
    def peak_period(self) -> float:
        """Peak period Tp [s] of the spectrum."""
        return self.spectrum.peak_period

    def slope_variance(self) -> tuple[float, float]:
        """Total (σu², σc²) the water shows: Cox & Munk's, which the roughness completes."""
        return cox_munk_slope_variance(self.state.wind_speed)

    # -- synthesis ---------------------------------------------------------------

    def spectra(self, t: float, memory: float = 0.0) -> list[np.ndarray]:
        """h(k, t) of every cascade, (N, N) complex, in numpy's FFT order.

        With ``memory`` T > 0 [s], the field's past average ∫₀^∞ h(k, t − s) e^{−s/T} ds/T
        instead, in closed form: the wave travelling as e^{∓iωt} is divided by 1 ∓ iωT.
        """
        return [_frozen(self._on_grid(c, h)) for c, h in enumerate(self._band_spectra(t, memory))]

    def modes(self, cascade: int) -> dict[str, np.ndarray]:
        """The wave modes of cascade ``cascade`` on its (N, N) grid, in numpy's FFT order.

        ``kx``, ``kz``, ``k`` [rad/m] (the grid's wavenumbers), ``h0`` (h₀(k), complex),
        ``omega`` [rad/s] (ω(k)) and ``band`` (bool); h₀ and ω are 0 off the band.
        """
        n = self.resolution
        kx, kz = _wavenumbers(self.cascades[cascade].size, n)
        return {"kx": kx, "kz": kz, "k": np.hypot(kx, kz), "band": self._band[cascade].copy(),
                "h0": self._on_grid(cascade, self._h0[cascade]),
                "omega": self._on_grid(cascade, self._omega[cascade]).real}

    def _on_grid(self, cascade: int, values: np.ndarray) -> np.ndarray:
        """Band values (n_band,) of cascade ``cascade`` on its (N, N) complex grid, 0 off the band."""
        full = np.zeros((self.resolution, self.resolution), dtype=complex)
        full[self._band[cascade]] = values
        return full

    def _band_spectra(self, t: float, memory: float = 0.0) -> list[np.ndarray]:
        """:meth:`spectra` on each cascade's band: (n_band,) complex (read-only)."""
        key = (float(t), float(memory))
        cached = self._spectra.get(key)
        if cached is not None:
            return cached
        if self._phases[0] != float(t):
            self._phases = (float(t), [_frozen(np.exp(-1j * omega * t)) for omega in self._omega])
        result = []
        for h0, minus, omega, phase in zip(self._h0, self._minus, self._omega, self._phases[1], strict=True):
            if memory > 0.0:
                h = (h0 * phase / (1.0 - 1j * omega * memory)
                     + minus * np.conj(phase) / (1.0 + 1j * omega * memory))
            else:
                h = h0 * phase + minus * np.conj(phase)
            result.append(_frozen(h))
        # The sea frame, the boat's pose, the slope budget and the whitecaps ask for the same
        # times: the last SPECTRA_CACHED (t, memory) are kept.
        self._spectra[key] = result
        while len(self._spectra) > SPECTRA_CACHED:
            del self._spectra[next(iter(self._spectra))]
        return result

    def fields(self, t: float = 0.0) -> list[np.ndarray]:
        """The cascades' fields at time ``t`` [s]: a list of (N, N, 8) float32 arrays (read-only).

        Channels (:data:`FIELD_CHANNELS`): ∂η/∂x, ∂η/∂z (slopes, dimensionless),
        λ∂D_x/∂x, λ∂D_z/∂z, λ∂D_x/∂z (the displacement's gradient with the
        choppiness applied), η [m], λD_x, λD_z [m].
        """
        return list(self._synthesised(t)[0])

    def surface_grids(self, t: float = 0.0) -> tuple[np.ndarray, ...]:
        """Per cascade, the (N, N, 3) float64 grids (η, λD_x, λD_z) [m] at time ``t`` [s] (read-only).

        The channels 5, 6, 7 of :meth:`fields` before their rounding to float32: the
        boat's pose (:func:`oceanboat.boat.pose.sea_height`) reads the sea it rides in double precision.
        """
        return self._synthesised(t)[1]

    def _synthesised(self, t: float) -> tuple[list[np.ndarray], tuple[np.ndarray, ...]]:
        key = float(t)
        cached = self._fields.get(key)
        if cached is not None:
            return cached
        n = self.resolution
        lam = self.choppiness
        out, surface = [], []
        for band, h, (kx, kz, k) in zip(self._band, self._band_spectra(key), self._k, strict=True):
            # Every field is real (its spectrum Hermitian): two fields share one complex FFT as
            # its real and imaginary parts, halving the transforms. The pairs' spectra, on the band:
            # (∂x, ∂z) η, λ(∂x D_x, ∂z D_z), (λ∂z D_x, η), λ(D_x, D_z).
            packed = np.zeros((4, n, n), dtype=complex)
            packed[0][band] = (1j * kx - kz) * h
            packed[1][band] = (-lam / k) * (kx * kx + 1j * kz * kz) * h
            packed[2][band] = (-lam * kx * kz / k + 1j) * h
            packed[3][band] = (lam / k) * (1j * kx - kz) * h
            both = fourier_sum(packed, axes=(1, 2))
            grid = np.empty((n, n, 8), dtype=np.float32)
            grid[..., 0::2] = np.moveaxis(both.real, 0, -1)
            grid[..., 1::2] = np.moveaxis(both.imag, 0, -1)
            out.append(_frozen(grid))
            surface.append(_frozen(np.stack([both[2].imag, both[3].real, both[3].imag], axis=-1)))
        # A frame's sea, the boats' pose on it and the point queries ask for the same time:
        # the fields of the last FIELDS_CACHED times are kept.
        self._fields[key] = result = (out, tuple(surface))
        while len(self._fields) > FIELDS_CACHED:
            del self._fields[next(iter(self._fields))]
        return result

    def band_slope_variance(self, t: float = 0.0) -> np.ndarray:
        """Mean-square slopes of each cascade of this sea, (cascades, 2): along and across the wind.

        Measured on the synthesised grids (not the spectrum's expectation), so the
        renderer's budget balances for this very sea.
        """
        c, s = math.cos(self.state.wind_toward), math.sin(self.state.wind_toward)
        result = []
        # Parseval: the grid mean of (Σ F_k e^{ik·x})² is Σ |F_k|².
        for h, (kx, kz, _) in zip(self._band_spectra(t), self._k, strict=True):  # h is 0 off the band
            power = np.abs(h) ** 2
            result.append((float(np.sum((kx * c + kz * s) ** 2 * power)),
                           float(np.sum((-kx * s + kz * c) ** 2 * power))))
        return np.asarray(result)

    # -- point queries (the renderer's lookup) -----------------------------------------

    def _sample(self, x, z, t: float, channels, weights=None) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        z = np.asarray(z, dtype=float)
        total = np.zeros((*np.broadcast(x, z).shape, len(channels)))
        for i, (cascade, f) in enumerate(zip(self.cascades, self.fields(t), strict=True)):
            w = 1.0 if weights is None else weights[i]
            total += w * bilinear(f[..., list(channels)], x / cascade.size, z / cascade.size)
        return total

    def height(self, x, z, t: float = 0.0) -> np.ndarray:
        """η [m] at the undisplaced points (x, z) [m] (arrays broadcast)."""
        return self._sample(x, z, t, [5])[..., 0]

    def displacement(self, x, z, t: float = 0.0) -> np.ndarray:
        """The displacement (λD_x, η, λD_z) [m], shape (..., 3), of the undisplaced points (x, z)."""
        s = self._sample(x, z, t, [6, 5, 7])
        return s

    def slope(self, x, z, t: float = 0.0) -> np.ndarray:
        """(∂η/∂x, ∂η/∂z), shape (..., 2), at the undisplaced points (x, z)."""
        return self._sample(x, z, t, [0, 1])

    def jacobian(self, x, z, t: float = 0.0) -> np.ndarray:
        """The Jacobian J of the choppy map at the undisplaced points (x, z)."""
        g = self._sample(x, z, t, [2, 3, 4])
        return (1.0 + g[..., 0]) * (1.0 + g[..., 1]) - g[..., 2] ** 2


#: (t, memory) pairs whose spectra an :class:`Ocean` keeps.
SPECTRA_CACHED = 4
#: Times whose fields (:meth:`Ocean.fields`, 14 MB a time at 4 cascades of 256²) an :class:`Ocean` keeps.
FIELDS_CACHED = 2


def _frozen(array: np.ndarray) -> np.ndarray:
    array.flags.writeable = False
    return array


def bilinear(grid: np.ndarray, u, v) -> np.ndarray:
    """Periodic bilinear lookup of ``grid`` (N, N, C) at texture coordinates (u, v) (cycles).

    Texel (j, i) sits at u = i / N, v = j / N (as the grid's sample points, not
    texel centres; the renderer's :func:`oceanboat.plugins.tile_lookup.bilinear_repeat`
    reads its cascades the same way).
    Returns (..., C).
    """
    n = grid.shape[0]
    fu = np.asarray(u, dtype=float) * n
    fv = np.asarray(v, dtype=float) * n
    i0 = np.floor(fu)
    j0 = np.floor(fv)
    a = (fu - i0)[..., None]
    b = (fv - j0)[..., None]
    i0 = i0.astype(np.int64) % n
    j0 = j0.astype(np.int64) % n
    i1 = (i0 + 1) % n
    j1 = (j0 + 1) % n
    return ((1 - a) * (1 - b) * grid[j0, i0] + a * (1 - b) * grid[j0, i1]
            + (1 - a) * b * grid[j1, i0] + a * b * grid[j1, i1])


__all__ = ["Cascade", "Ocean", "bilinear", "cascade_sizes", "default_tile", "SeaState"]
