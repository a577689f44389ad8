"""The FFT synthesis of the spectral sea (oceanboat.sea.waves) against its spectrum and Tessendorf.

References: J. Tessendorf, "Simulating Ocean Water" (2001): η = Σ h(k, t) e^{ik·x}
with h(k, t) = h₀(k) e^{−iωt} + conj(h₀(−k)) e^{iωt} and E|h₀|² = ½ Ψ Δk², so
that Var η = m₀ = ∫Ψ dk; Hs = 4√m₀ (the spectral significant wave height).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from oceanboat.sea.spectrum import SeaState, Spectrum, dispersion
from oceanboat.sea.waves import CASCADE_RATIO, Ocean, bilinear, cascade_sizes

SEEDS = range(8)


@pytest.mark.parametrize("wind", [3.0, 7.0, 12.0])
def test_hs_of_the_synthesised_surface_is_the_spectrum_s(wind):
    # Hs = 4 std(η) of the grids, averaged over 8 sea seeds, vs 4√m₀ of the
    # spectrum over the cascades' bands (≤ 5 %, issue 10).
    state = SeaState(wind_speed=wind, wind_toward=0.4)
    variances = []
    for seed in SEEDS:
        ocean = Ocean(state, seed=seed, resolution=128)
        variances.append(sum(float(np.var(f[..., 5])) for f in ocean.fields(0.0)))
    ocean = Ocean(state, seed=0, resolution=128)
    band_m0 = ocean.hs ** 2 / 16.0
    hs_grid = 4.0 * math.sqrt(np.mean(variances))
    assert hs_grid == pytest.approx(4.0 * math.sqrt(band_m0), rel=0.05)


def test_peak_period_of_the_synthesised_heights():
    # The peak of the surface's frequency spectrum (the energy of its grid modes,
    # binned by ω and averaged over 8 sea seeds) within 10 % of the spectrum's Tp.
    state = SeaState(wind_speed=8.0)
    edges = np.geomspace(0.3, 6.0, 50)
    density = np.zeros(len(edges) - 1)
    for seed in SEEDS:
        ocean = Ocean(state, seed=seed, resolution=128, cascades=2)
        for c, h in enumerate(ocean.spectra(0.0)):
            k = ocean.modes(c)["k"]
            hist, _ = np.histogram(dispersion(k).ravel(), edges, weights=np.abs(h).ravel() ** 2)
            density += hist / np.diff(edges)
    centres = np.sqrt(edges[1:] * edges[:-1])
    peak = centres[np.argmax(np.convolve(density, np.ones(3) / 3, mode="same"))]
    assert 2.0 * math.pi / peak == pytest.approx(ocean.peak_period, rel=0.10)


def test_the_surface_is_real_and_its_waves_travel_downwind():
    # A spectrum that is zero upwind: the crests move along the wind, at the phase speed.
    state = SeaState(wind_speed=6.0, wind_toward=0.0, spectrum="jonswap")
    ocean = Ocean(state, seed=1, resolution=64, cascades=1)
    h = ocean.spectra(1.0)[0]
    n = h.shape[0]
    conj_minus = np.conj(np.roll(np.flip(h, axis=(0, 1)), 1, axis=(0, 1)))
    assert np.allclose(h, conj_minus)  # Hermitian: η real
    # Cross-correlate η(t) with η(t + dt) along x: the shift is +x (downwind).
    f0 = ocean.fields(0.0)[0][..., 5]
    f1 = ocean.fields(0.5)[0][..., 5]
    spec = np.fft.fft(f1, axis=1) * np.conj(np.fft.fft(f0, axis=1))
    corr = np.fft.ifft(spec.sum(axis=0)).real
    shift = np.argmax(corr)
    shift = shift if shift < n // 2 else shift - n
    assert shift > 0


def test_displacement_sharpens_the_crests():
    # Gerstner: with λ > 0 the surface is compressed under the crests (J < 1) and
    # stretched under the troughs, so the mean Jacobian is 1 and its minimum falls with λ.
    state = SeaState(wind_speed=10.0)
    soft = Ocean(state, seed=2, resolution=128, cascades=2, choppiness=0.5)
    hard = Ocean(state, seed=2, resolution=128, cascades=2, choppiness=1.5)
    x, z = np.meshgrid(np.linspace(0, 50, 200), np.linspace(0, 50, 200))
    j_soft = soft.jacobian(x, z)
    j_hard = hard.jacobian(x, z)
    assert j_hard.min() < j_soft.min() < 1.0
    eta = soft.height(x, z)
    crest = eta > np.percentile(eta, 95)
    assert np.mean(j_soft[crest]) < 1.0 < np.mean(j_soft[eta < np.percentile(eta, 5)])


def test_point_queries_are_the_grids_bilinear_lookups():
    ocean = Ocean(SeaState(wind_speed=5.0), seed=4, resolution=32, cascades=2)
    fields = ocean.fields(2.0)
    size = ocean.cascades[0].size
    # At a grid point only that cascade's value and the other cascade's lookup remain.
    i, j = 5, 7
    x, z = i * size / 32, j * size / 32
    other = bilinear(fields[1][..., [5]], x / ocean.cascades[1].size, z / ocean.cascades[1].size)[0]
    assert ocean.height(x, z, 2.0) == pytest.approx(fields[0][j, i, 5] + other, abs=1e-5)
    # Periodic: one tile further on, the same value.
    assert bilinear(fields[0], 0.3, 0.7) == pytest.approx(bilinear(fields[0], 1.3, -0.3), abs=1e-6)


def test_slopes_are_the_height_s_derivatives():
    ocean = Ocean(SeaState(wind_speed=4.0), seed=5, resolution=256, cascades=1)
    h = 1e-3
    x = np.array([1.3, 7.7, 20.1])
    z = np.array([2.2, 9.9, 3.4])
    numeric = (ocean.height(x + h, z) - ocean.height(x - h, z)) / (2 * h)
    # Bilinear lookups of the exact slopes vs central differences of bilinear heights:
    # equal to the interpolation error (a few % of the slope's scale).
    scale = math.sqrt(ocean.band_slope_variance().sum())
    assert np.allclose(ocean.slope(x, z)[:, 0], numeric, atol=0.15 * scale)


def test_band_slope_variance_is_the_grids_mean_square_slope():
    ocean = Ocean(SeaState(wind_speed=7.0, wind_toward=0.0), seed=6, resolution=64, cascades=3)
    measured = ocean.band_slope_variance(0.0)
    for fields, (along, across) in zip(ocean.fields(0.0), measured, strict=True):
        assert np.mean(fields[..., 0] ** 2) == pytest.approx(along, rel=1e-4)
        assert np.mean(fields[..., 1] ** 2) == pytest.approx(across, rel=1e-4)


def test_resolved_slopes_stay_under_cox_munk_on_average():
    # The renderer's roughness takes Cox–Munk minus the resolved part: the
    # cascades must not hold more than Cox–Munk per axis (averaged over seeds).
    for wind in (3.0, 7.0, 12.0):
        state = SeaState(wind_speed=wind, wind_toward=1.0)
        total = np.mean([Ocean(state, seed=s, resolution=128).band_slope_variance().sum(axis=0)
                         for s in SEEDS], axis=0)
        cm = Spectrum(state).total_slope_variance()
        assert total[0] <= 1.05 * cm[0] and total[1] <= 1.05 * cm[1]


def test_tiles_are_not_commensurate():
    sizes = cascade_sizes(100.0, 4)
    for a in sizes:
        for b in sizes:
            if a > b:
                ratio = a / b
                # No small-integer ratio: repeats of one tile never line up with another's.
                assert min(abs(ratio - round(ratio)), 1.0) > 0.05
    assert sizes[0] / sizes[1] == pytest.approx(CASCADE_RATIO)


def test_same_seed_same_sea_other_seed_other_sea():
    state = SeaState(wind_speed=5.0)
    a = Ocean(state, seed=11, resolution=32).fields(0.0)[0]
    b = Ocean(state, seed=11, resolution=32).fields(0.0)[0]
    c = Ocean(state, seed=12, resolution=32).fields(0.0)[0]
    assert np.array_equal(a, b)
    assert not np.allclose(a, c)


@pytest.mark.parametrize("kwargs", [{"resolution": 8}, {"cascades": 0}, {"cascades": 7},
                                    {"choppiness": -0.1}, {"choppiness": 2.5}, {"tile": 0.0}])
def test_contract_errors_are_plain_value_errors(kwargs):
    with pytest.raises(ValueError):
        Ocean(SeaState(wind_speed=5.0), **kwargs)


def test_the_kept_spectra_are_the_ones_computed_afresh_and_read_only():
    # Ocean.spectra keeps the last few (t, memory): a kept one is the same array bit for bit as a
    # fresh ocean's (Tessendorf's h₀ e^{−iωt} + conj(h₀(−k)) e^{iωt}), and cannot be written.
    state = SeaState(wind_speed=8.0, wind_toward=0.3, swell_height=1.0, swell_period=9.0)
    ocean = Ocean(state, seed=3, resolution=64)
    times = [(12.5, 0.0), (12.5, 4.0), (30.0, 0.0), (12.5, 0.0), (0.0, 0.0), (1.0, 2.0), (30.0, 0.0)]
    for t, memory in times:
        kept = ocean.spectra(t, memory=memory)
        fresh = Ocean(state, seed=3, resolution=64).spectra(t, memory=memory)
        for c, (h, g) in enumerate(zip(kept, fresh, strict=True)):
            h0, omega = ocean.modes(c)["h0"], ocean.modes(c)["omega"]
            assert h.tobytes() == g.tobytes()
            assert not h.flags.writeable
            minus = np.conj(np.roll(np.flip(h0, axis=(0, 1)), 1, axis=(0, 1)))
            if memory == 0.0:
                np.testing.assert_allclose(h, h0 * np.exp(-1j * omega * t) + minus * np.exp(1j * omega * t),
                                           rtol=1e-12, atol=1e-15)
    # The spectrum and dispersion are evaluated on each cascade's band only: zero elsewhere.
    for c, cascade in enumerate(ocean.cascades):
        h0, omega, k = (ocean.modes(c)[key] for key in ("h0", "omega", "k"))
        outside = (k < cascade.k_low) | (k >= cascade.k_high)
        assert np.all(h0[outside] == 0) and np.all(omega[outside] == 0)
        inside = ~outside & (omega > 0)
        np.testing.assert_allclose(omega[inside], dispersion(k[inside], state.depth), rtol=1e-15)
