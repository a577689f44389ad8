"""The whitecap model (oceanboat.sea.foam) against Monahan & O'Muircheartaigh (1980), one threshold.

Reference: E. C. Monahan and I. O'Muircheartaigh, J. Phys. Oceanogr. 10, 2094–2099 (1980):
W = 3.84·10⁻⁶ U₁₀^3.41 — 0.1 % at 5 m/s, 1 % at 10, 3.9 % at 15, 10.5 % at 20 (U at 10 m;
``wind.speed`` is at 12.5 m and converted by the log profile of SPEC §15).
"""

from __future__ import annotations

import numpy as np
import pytest

from oceanboat.scene.model import default_scene
from oceanboat.sea import foam
from oceanboat.sea.spectrum import wind_at_height
from oceanboat.sea.surface import ocean_for

#: The issue's tolerance on the foam fraction at 15 and 20 m/s, the one threshold fitted at 10.
MONAHAN_TOLERANCE = 0.30
#: At 3 m/s: below 0.05 %.
LIGHT_BREEZE_LIMIT = 5e-4
#: Seeds of the check (not the fit's FIT_SEEDS), and its time [s] (not a fit time).
SEEDS = (100, 101, 102)
TIME = 123.4


def _ocean(wind, seed=0):
    return ocean_for(default_scene().replace("water.model", "spectral").replace("wind.speed", float(wind))
                     .replace("water.seed", seed))


def _monahan(wind):
    return 3.84e-6 * wind_at_height(wind, 12.5, 10.0) ** 3.41


def test_monahan_formula():
    assert foam.monahan_fraction(10.0) == pytest.approx(3.84e-6 * 10 ** 3.41)
    np.testing.assert_allclose(foam.monahan_fraction([5, 10, 15, 20]), [0.001, 0.01, 0.039, 0.105], rtol=0.1)


def test_the_threshold_is_one_constant_fitted_at_10_m_s():
    """Re-fitting at 10 m/s on a smaller sample gives the constant back (to the sample's noise)."""
    oceans = [_ocean(10.0, seed) for seed in foam.FIT_SEEDS[:4]]
    assert foam.fit_threshold(oceans, times=foam.FIT_TIMES[:2], grid=192) == pytest.approx(foam.THRESHOLD, rel=0.05)
    assert foam.jacobian_threshold() == pytest.approx(1.0 - foam.THRESHOLD / foam.DEFAULT_MEMORY)


@pytest.mark.parametrize("wind", [10.0, 15.0, 20.0])
def test_foam_fraction_follows_monahan_with_one_threshold(wind):
    measured = np.mean([foam.coverage_fraction(_ocean(wind, s), TIME, grid=256) for s in SEEDS])
    assert measured == pytest.approx(_monahan(wind), rel=MONAHAN_TOLERANCE)


def test_no_foam_in_a_light_breeze():
    assert max(foam.coverage_fraction(_ocean(3.0, s), TIME, grid=256) for s in SEEDS) < LIGHT_BREEZE_LIMIT
    assert foam.monahan_fraction(0.0) == 0.0


def test_memory_zero_gives_no_foam_and_bad_memory_is_refused():
    ocean = _ocean(15.0)
    assert not foam.foam_coverage(ocean, np.arange(10.0), 0.0, 0.0, memory=0.0).any()
    for bad in (-1.0, float("nan"), float("inf")):
        with pytest.raises(ValueError, match="foam memory"):
            foam.foam_coverage(ocean, 0.0, 0.0, 0.0, memory=bad)


def test_memory_field_is_the_past_average_of_the_squeeze():
    """J_T − 1 = ∫₀^∞ (J − 1)(t − s) e^{−s/T} ds/T, the closed form against a quadrature of past frames."""
    ocean = _ocean(15.0)
    x, z = np.meshgrid(np.linspace(0, 400, 40), np.linspace(0, 400, 40))
    t, memory, step = 50.0, 2.0, 0.02
    s = np.arange(0.0, 12.0 * memory, step) + step / 2
    past = [foam.memory_jacobian(ocean, x, z, t - si, memory=1e-9) - 1.0 for si in s]
    quadrature = np.tensordot(np.exp(-s / memory) * step / memory, past, axes=1)
    closed = foam.memory_jacobian(ocean, x, z, t, memory) - 1.0
    np.testing.assert_allclose(closed, quadrature / (1 - np.exp(-12.0)), atol=2e-3 * np.abs(closed).max())


def test_cover_is_bounded_and_pure():
    ocean = _ocean(15.0)
    x, z = np.meshgrid(np.linspace(0, 600, 128), np.linspace(0, 600, 128))
    a = foam.foam_coverage(ocean, x, z, 10.0)
    assert a.min() >= 0.0 and a.max() == 1.0
    np.testing.assert_array_equal(a, foam.foam_coverage(_ocean(15.0), x, z, 10.0))


def test_foam_changes_smoothly_frame_to_frame():
    """Frames 1/30 s apart: a point's cover moves by < 0.5 and the foam area by < 3 % of itself.

    The instantaneous squeeze J (a threshold at the same cover) jumps from none to full at a point
    between two frames, and moves its points three times as much on average.
    """
    ocean = _ocean(15.0)
    x, z = np.meshgrid(np.linspace(0, 300, 300), np.linspace(0, 300, 300))
    times = 10.0 + np.arange(16) / 30
    frames = np.array([foam.foam_coverage(ocean, x, z, t) for t in times])
    steps = np.abs(np.diff(frames, axis=0))
    assert steps.max() < 0.5
    area = frames.mean(axis=(1, 2))
    assert np.abs(np.diff(area)).max() < 0.03 * area.mean()
    jacobians = np.array([ocean.jacobian(x, z, t) for t in times])
    limit = np.quantile(jacobians[0], area[0])
    instantaneous = np.clip((limit - jacobians) / foam.EDGE + 0.5, 0.0, 1.0)
    jumps = np.abs(np.diff(instantaneous, axis=0))
    assert jumps.max() > 0.9 and jumps.mean() > 3.0 * steps.mean()
