"""Cox–Munk statistics, the wind → amplitude calibration and the BSDF dict (no Mitsuba)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from oceanboat.scene.errors import ParameterError
from oceanboat.sea import noise, water

#: SPEC §6 table: v [m/s] → σ² (Cox & Munk 1954, isotropic fit), 3 significant digits.
COX_MUNK_TABLE = [(2.0, 0.0132), (5.0, 0.0286), (10.0, 0.0542), (14.0, 0.0747)]

#: Calibration check on the numpy noise: SPEC demands 10 % (the plugin test);
#: the reference alone, over 4·10⁵ points, gets within 4 %.
REFERENCE_SLOPE_TOLERANCE = 0.04

CONFIGS = [("value", True), ("value", False), ("gradient", False)]

BASE = dict(color=[0.02, 0.08, 0.12], ior=1.333, noise="value", octaves=6, persistence=0.5,
            frequency=0.25, smoothing=True, amplitude=None, wind_speed=7.0,
            wind_direction_deg=200.0)


@pytest.mark.parametrize(("v", "expected"), COX_MUNK_TABLE)
def test_cox_munk_table(v, expected):
    assert float(water.cox_munk_mss(v)) == pytest.approx(expected, abs=5e-5)


def test_anisotropic_parts_sum_to_about_isotropic():
    v = np.linspace(1, 20, 20)
    total = water.cox_munk_upwind(v) + water.cox_munk_crosswind(v)
    np.testing.assert_allclose(total, water.cox_munk_mss(v), rtol=0.02)


@pytest.mark.parametrize(("kind", "smoothing"), CONFIGS)
def test_unit_slope_variance_constants(kind, smoothing):
    measured = water.measure_unit_slope_variance(kind, smoothing, samples=300_000, seed=7)
    assert measured == pytest.approx(water.UNIT_SLOPE_VARIANCE[(kind, smoothing)], rel=0.02)


def test_unsmoothed_constant_matches_theory():
    # i.i.d. uniform lattice values (variance 1/3): E|∇v|² = 2 · (π²/8)(2σ²)(3/4) = π²/8.
    assert water.UNIT_SLOPE_VARIANCE[("value", False)] == pytest.approx(math.pi ** 2 / 8, rel=0.01)


@pytest.mark.parametrize(("kind", "smoothing"), CONFIGS)
@pytest.mark.parametrize("v", [1.0, 10.0, 20.0])
def test_calibrated_reference_slopes_match_cox_munk(kind, smoothing, v, rng):
    octaves, persistence, frequency = 5, 0.55, 0.3
    stretch = water.wind_stretch(v, octaves=octaves, persistence=persistence)
    a = water.amplitude_from_wind(v, noise=kind, octaves=octaves, persistence=persistence,
                                  frequency=frequency, smoothing=smoothing, stretch=stretch)
    x, y = rng.uniform(-800, 800, 400_000), rng.uniform(-800, 800, 400_000)
    _, gx, gy = noise.fractal_noise(x, y, octaves=octaves, persistence=persistence,
                                    frequency=frequency, kind=kind, smoothing=smoothing,
                                    stretch=stretch, angle_deg=30.0, gradient=True)
    mss = np.mean(a * a * (gx * gx + gy * gy))
    assert mss == pytest.approx(float(water.cox_munk_mss(v)), rel=REFERENCE_SLOPE_TOLERANCE)


@pytest.mark.parametrize("v", [1.0, 5.0, 10.0, 20.0])
def test_wind_stretch_gives_cox_munk_anisotropy(v, rng):
    octaves, persistence = 6, 0.5
    ku, kc = water.wind_stretch(v, octaves=octaves, persistence=persistence)
    assert (ku * ku + kc * kc) / 2 == pytest.approx(1.0)
    x, y = rng.uniform(-600, 600, 300_000), rng.uniform(-600, 600, 300_000)
    angle = 30.0
    _, gx, gy = noise.fractal_noise(x, y, octaves=octaves, persistence=persistence,
                                    frequency=0.3, stretch=(ku, kc), angle_deg=angle,
                                    gradient=True)
    c, s = math.cos(math.radians(angle)), math.sin(math.radians(angle))
    along, across = gx * c + gy * s, -gx * s + gy * c
    ratio = np.mean(along ** 2) / np.mean(across ** 2)
    expected = float(water.cox_munk_upwind(v) / water.cox_munk_crosswind(v))
    assert ratio == pytest.approx(expected, rel=0.1)


def test_phase_speed_and_drift():
    # Deep water: a 10 m wave runs at sqrt(9.81·10/2π) ≈ 3.95 m/s.
    assert float(water.phase_speed(10.0)) == pytest.approx(3.951, abs=1e-3)
    drift = water.octave_drift(2.0, octaves=3, frequency=0.1)
    assert drift == pytest.approx([2 * 3.951, 2 * 3.951 / math.sqrt(2), 2 * 3.951 / 2], rel=1e-3)


def test_time_evolution_is_continuous(rng):
    x, y = rng.uniform(-50, 50, 2000), rng.uniform(-50, 50, 2000)

    def field(t):
        return noise.fractal_noise(x, y, octaves=6, persistence=0.5, frequency=0.25,
                                   drift=water.octave_drift(t, octaves=6, frequency=0.25))

    h0, h1, h10 = field(100.0), field(100.001), field(110.0)
    assert np.abs(h1 - h0).max() < 1e-2 * np.abs(h0).max()
    assert np.abs(h10 - h0).mean() > 0.3 * np.abs(h0).mean()  # and it does evolve


@pytest.mark.parametrize(("wind_from", "rotation", "expected"),
                         [(0.0, 0.0, 180.0), (270.0, 0.0, 90.0), (90.0, 90.0, 180.0)])
def test_noise_angle_is_downwind(wind_from, rotation, expected):
    # A north wind (from 0°) blows toward the south = −x = 180° from +x.
    assert water.noise_angle(wind_from, rotation) == pytest.approx(expected)


def test_bsdf_dict_from_wind():
    d = water.water_bsdf_dict(**BASE)
    assert d["type"] == "perlin_water"
    ku, kc = d["stretch_along"], d["stretch_across"]
    expected = water.amplitude_from_wind(7.0, noise="value", octaves=6, persistence=0.5,
                                         frequency=0.25, smoothing=True, stretch=(ku, kc))
    assert d["amplitude"] == pytest.approx(expected)
    assert d["wind_angle"] == pytest.approx(20.0)
    assert d["color"] == {"type": "rgb", "value": [0.02, 0.08, 0.12]}
    assert d["int_ior"] == 1.333


def test_bsdf_dict_explicit_amplitude_and_isotropic():
    d = water.water_bsdf_dict(**{**BASE, "amplitude": 0.3}, anisotropic=False)
    assert d["amplitude"] == 0.3
    assert (d["stretch_along"], d["stretch_across"]) == (1.0, 1.0)


@pytest.mark.parametrize(("key", "value", "path"), [
    ("ior", 0.5, "water.ior"),
    ("noise", "perlin", "water.noise"),
    ("octaves", 0, "water.octaves"),
    ("octaves", 2.5, "water.octaves"),
    ("persistence", 0.0, "water.persistence"),
    ("frequency", -1.0, "water.frequency"),
    ("smoothing", "yes", "water.smoothing"),
    ("amplitude", -0.1, "water.amplitude"),
    ("wind_speed", -1.0, "wind.speed"),
    ("wind_speed", float("nan"), "wind.speed"),
    ("color", [0.1, 0.2], "water.color"),
    ("color", [0.1, 0.2, 1.5], "water.color"),
    ("time", float("inf"), "water.time"),
])
def test_bsdf_dict_rejects_bad_values(key, value, path):
    # A lower layer: a plain ValueError about its own argument, never the scene key (SPEC §20).
    with pytest.raises(ValueError) as info:
        water.water_bsdf_dict(**{**BASE, key: value})
    assert not isinstance(info.value, ParameterError)
    assert key in str(info.value) and path not in str(info.value)
