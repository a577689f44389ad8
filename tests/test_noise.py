"""The numpy reference of the water noise (oceanboat.sea.noise), without Mitsuba."""

from __future__ import annotations

import numpy as np
import pytest

from oceanboat.sea import noise

#: SPEC §6 reference values of the original's hash (computed from its C code).
HASH_REFERENCE = [((0, 0), -0.2817909838631749), ((1, 0), -0.2263730512931943),
                  ((0, 1), 0.20434398483484983)]

#: Analytic vs central-difference gradients: δ = 1e-5 m, float64 → O(δ²) + rounding.
GRADIENT_TOLERANCE = 1e-5

FRACTAL = dict(octaves=5, persistence=0.5, frequency=0.4, seed=3, angle_deg=25.0,
               stretch=(1.1, 0.9))


@pytest.mark.parametrize(("point", "expected"), HASH_REFERENCE)
def test_hash_reference_values(point, expected):
    assert noise.hash_noise(*point) == expected


def test_hash_wraps_like_int32(rng):
    # Recompute in Python integers with an explicit two's-complement wrap.
    def reference(x, y):
        def wrap(v):
            return (v + 2**31) % 2**32 - 2**31
        n = wrap(x + 57 * y)
        n = wrap(wrap(n << 13) ^ n)
        m = wrap(n * wrap(wrap(n * n) * 15731 + 789221) + 1376312589) & 0x7FFFFFFF
        return 1.0 - m / 1073741824.0

    ix = rng.integers(-2**31, 2**31 - 1, 200)
    iy = rng.integers(-2**31, 2**31 - 1, 200)
    expected = [reference(int(a), int(b)) for a, b in zip(ix, iy, strict=True)]
    np.testing.assert_array_equal(noise.hash_noise(ix, iy), expected)


def test_hash_range_and_spread(rng):
    v = noise.hash_noise(rng.integers(-10**6, 10**6, 100_000), rng.integers(-10**6, 10**6, 100_000))
    assert v.min() >= -1.0 and v.max() <= 1.0
    # Roughly uniform on [−1, 1]: mean 0, variance 1/3.
    assert abs(v.mean()) < 0.01 and abs(v.var() - 1 / 3) < 0.01


def test_smoothing_is_elias_weights():
    ix, iy = 5, -7
    h = noise.hash_noise
    corners = h(4, -8) + h(6, -8) + h(4, -6) + h(6, -6)
    sides = h(4, -7) + h(6, -7) + h(5, -8) + h(5, -6)
    assert noise.smoothed_noise(ix, iy) == pytest.approx(corners / 16 + sides / 8 + h(5, -7) / 4)


@pytest.mark.parametrize("smoothing", [True, False])
def test_value_noise_interpolates_lattice_values_with_floor(smoothing):
    base = noise.smoothed_noise if smoothing else noise.hash_noise
    # At lattice points (negative ones included) it is the lattice value: floor, not truncation.
    for ix, iy in [(0, 0), (-1, 0), (-3, -2), (4, -5)]:
        assert noise.value_noise(float(ix), float(iy), smoothing) == pytest.approx(base(ix, iy))
    # Midway between two lattice points the cosine weight is 1/2.
    mid = noise.value_noise(-2.5, -4.0, smoothing)
    assert mid == pytest.approx(0.5 * (base(-3, -4) + base(-2, -4)))
    # Cosine interpolation at a quarter: f = (1 − cos(π/4))/2.
    f = (1 - np.cos(np.pi / 4)) / 2
    q = noise.value_noise(-2.75, -4.0, smoothing)
    assert q == pytest.approx(base(-3, -4) * (1 - f) + base(-2, -4) * f)


@pytest.mark.parametrize("x0", [-1.0, 0.0, 2.0])
def test_value_noise_continuous_across_cells(x0):
    eps = 1e-9
    assert noise.value_noise(x0 - eps, 0.3) == pytest.approx(noise.value_noise(x0 + eps, 0.3),
                                                             abs=1e-7)


def test_gradient_noise_zero_on_lattice_with_nonzero_slope():
    x = np.arange(-20, 20, dtype=float)
    v, gx, gy = noise.gradient_noise(x, 3.0 * np.ones_like(x), gradient=True)
    np.testing.assert_allclose(v, 0.0, atol=1e-12)
    # Perlin's gradients have unit components: the slope at a lattice point is never 0.
    assert np.all(np.abs(gx) + np.abs(gy) >= 1.0 - 1e-12)


def test_gradient_noise_period_256(rng):
    x, y = rng.uniform(-50, 50, 1000), rng.uniform(-50, 50, 1000)
    np.testing.assert_allclose(noise.gradient_noise(x + 256, y - 512), noise.gradient_noise(x, y),
                               atol=1e-9)


def test_perlin_permutation_is_a_permutation():
    assert sorted(noise.PERLIN_PERMUTATION.tolist()) == list(range(256))
    assert noise.PERLIN_PERMUTATION[:4].tolist() == [151, 160, 137, 91]


@pytest.mark.parametrize("kind", ["value-smooth", "value-raw", "gradient"])
def test_analytic_gradient_matches_central_differences(kind, rng):
    """The analytic gradient equals the SPEC §6 central differences (δ → 0)."""
    x, y = rng.uniform(-40, 40, 2000), rng.uniform(-40, 40, 2000)
    kw = dict(FRACTAL, kind=kind.split("-")[0], smoothing=kind != "value-raw",
              drift=[3.0, 1.0, 0.5, 0.2, 0.1], origin=(-7.0, 11.0))

    def field(a, b):
        return noise.fractal_noise(a, b, **kw)

    _, gx, gy = noise.fractal_noise(x, y, gradient=True, **kw)
    cx, cy = noise.central_difference_gradient(field, x, y, 1e-5)
    scale = np.abs(gx).max()
    np.testing.assert_allclose(gx, cx, atol=GRADIENT_TOLERANCE * scale)
    np.testing.assert_allclose(gy, cy, atol=GRADIENT_TOLERANCE * scale)


def test_octaves_have_frequency_2_pow_i_and_weight_persistence_pow_i():
    lattices = noise.octave_lattices(octaves=6, persistence=0.6, frequency=0.3, stretch=(1, 1))
    for i, lat in enumerate(lattices):
        assert lat.weight == pytest.approx(0.6 ** i)
        # Rotation × scale: the singular values are both f·2^i.
        np.testing.assert_allclose(np.linalg.svd(lat.matrix, compute_uv=False), 0.3 * 2 ** i)
        assert lat.wavenumber == pytest.approx(0.3 * 2 ** i)


def test_two_octaves_sum(rng):
    x, y = rng.uniform(-20, 20, 100), rng.uniform(-20, 20, 100)
    one = noise.fractal_noise(x, y, octaves=1, persistence=0.5, frequency=0.5)
    two = noise.fractal_noise(x, y, octaves=2, persistence=0.5, frequency=0.5)
    lat = noise.octave_lattices(octaves=2, persistence=0.5, frequency=0.5)[1]
    u = lat.matrix[0, 0] * x + lat.matrix[0, 1] * y + lat.offset_frac[0] + lat.offset_int[0]
    v = lat.matrix[1, 0] * x + lat.matrix[1, 1] * y + lat.offset_frac[1] + lat.offset_int[1]
    np.testing.assert_allclose(two, one + 0.5 * noise.value_noise(u, v), atol=1e-12)


def test_origin_does_not_change_the_pattern(rng):
    x, y = rng.uniform(-500, 500, 1000), rng.uniform(-500, 500, 1000)
    a = noise.fractal_noise(x, y, **FRACTAL)
    b = noise.fractal_noise(x, y, origin=(1234.5, -987.25), **FRACTAL)
    np.testing.assert_allclose(a, b, atol=1e-9)


def test_drift_translates_each_octave_along_its_axis(rng):
    x, y = rng.uniform(-30, 30, 500), rng.uniform(-30, 30, 500)
    kw = dict(FRACTAL, octaves=1)
    lat = noise.octave_lattices(**kw)[0]
    axis = lat.matrix[0] / np.linalg.norm(lat.matrix[0])
    moved = noise.fractal_noise(x + 2.0 * axis[0], y + 2.0 * axis[1], drift=[2.0], **kw)
    np.testing.assert_allclose(moved, noise.fractal_noise(x, y, **kw), atol=1e-9)


def test_jitters_separate_octave_directions():
    angles = [noise.octave_jitter_deg(i) for i in range(12)]
    assert angles[0] == 0.0
    assert max(abs(a) for a in angles) <= noise.OCTAVE_JITTER_DEG
    gaps = [abs(a - b) for i, a in enumerate(angles) for b in angles[:i]]
    assert min(gaps) > 1.0


def _aligned_fractal_gradient(x, y, octaves, persistence, frequency):
    """The naive sum on one shared lattice (no rotation, no offset): the SPEC pitfall."""
    gx = np.zeros_like(x)
    gy = np.zeros_like(y)
    for i in range(octaves):
        s = frequency * 2 ** i
        _, du, dv = noise.value_noise(s * x, s * y, smoothing=True, gradient=True)
        gx += persistence ** i * s * du
        gy += persistence ** i * s * dv
    return gx, gy


def test_no_flat_spots_on_the_base_lattice(rng):
    """Cosine interpolation is flat at lattice points; summed octaves must not be.

    At the lattice points of octave 0 the naive aligned sum has zero slope (all
    octaves share those points); on rotated, offset lattices the slope there is
    as large as anywhere else, minus octave 0's share.
    """
    kw = dict(octaves=6, persistence=0.5, frequency=0.5)
    lat0 = noise.octave_lattices(**kw)[0]
    # Points whose octave-0 lattice coordinates are integers.
    iu, iv = np.meshgrid(np.arange(-20, 20), np.arange(-20, 20))
    uv = np.stack([iu.ravel(), iv.ravel()]) - (lat0.offset_frac + lat0.offset_int)[:, None]
    px, py = np.linalg.solve(lat0.matrix, uv)
    rx, ry = rng.uniform(-40, 40, 5000), rng.uniform(-40, 40, 5000)

    def mean_square(gx, gy):
        return np.mean(gx * gx + gy * gy)

    _, gx, gy = noise.fractal_noise(px, py, gradient=True, **kw)
    _, hx, hy = noise.fractal_noise(rx, ry, gradient=True, **kw)
    assert mean_square(gx, gy) > 0.6 * mean_square(hx, hy)
    # The check catches the pitfall: the aligned sum is flat there.
    ax, ay = _aligned_fractal_gradient(np.repeat(np.arange(-20, 20) / 0.5, 40),
                                       np.tile(np.arange(-20, 20) / 0.5, 40), **kw)
    bx, by = _aligned_fractal_gradient(rx, ry, **kw)
    assert mean_square(ax, ay) < 1e-20 * mean_square(bx, by) + 1e-20


def test_no_spike_at_zero_slope(rng):
    """The slope-magnitude histogram has no excess at 0 (a Rayleigh-like start)."""
    x, y = rng.uniform(-300, 300, 200_000), rng.uniform(-300, 300, 200_000)
    _, gx, gy = noise.fractal_noise(x, y, octaves=6, persistence=0.5, frequency=0.5,
                                    gradient=True)
    g = np.hypot(gx, gy)
    rms = np.sqrt(np.mean(g * g))
    # For a 2-D Gaussian slope field P(|g| < ε) ≈ ε²/rms²; flat spots would add mass ∝ ε.
    frac = np.mean(g < 0.05 * rms)
    assert frac < 3 * 0.05 ** 2


def test_fractal_noise_rejects_unknown_kind():
    with pytest.raises(ValueError, match="kind"):
        noise.fractal_noise(0.0, 0.0, octaves=1, persistence=0.5, frequency=1.0, kind="perlin")
