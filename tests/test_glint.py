"""The spectral sea's rendered sun glint against Cox & Munk's glint formula (SPEC §15, issue 10).

Reference: C. Cox and W. Munk (1954), J. Opt. Soc. Am. 44, 838–850: the mean
glint radiance L = ρ_F(ω) E_sun p(z_u, z_c) / (4 cos θ_v cos⁴ β), with p the
Gaussian slope density of variances σu² = 3.16·10⁻³ U, σc² = 0.003 + 1.92·10⁻³ U.
The measurement is ``benchmarks/glint_cox_munk.py`` (its full table and plot
are in docs/water.md); here a small version of it, pixels looking down ≥ 15°,
binned by the mirroring facet's normalised slope r² over [0, 4].
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from oceanboat.sea.glint import fresnel_unpolarised, glint_radiance

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
from glint_cox_munk import measure  # noqa: E402


def test_fresnel_reference_values():
    # Water (n = 1.333): 2.04 % at normal incidence, 100 % at grazing; Brewster's
    # angle 53.1° where the p-polarised part vanishes (unpolarised: half of s).
    assert fresnel_unpolarised(1.0) == pytest.approx(((1.333 - 1) / (1.333 + 1)) ** 2, rel=1e-6)
    assert fresnel_unpolarised(0.0) == pytest.approx(1.0)
    cos_b = np.cos(np.arctan(1.333))
    sin_t = np.sin(np.arctan(1.333)) / 1.333
    rs = ((cos_b - 1.333 * np.sqrt(1 - sin_t ** 2)) / (cos_b + 1.333 * np.sqrt(1 - sin_t ** 2))) ** 2
    assert fresnel_unpolarised(cos_b) == pytest.approx(0.5 * rs, rel=1e-6)


def test_glint_formula_at_the_specular_point():
    # Looking straight down with the sun at the zenith: β = 0, θ_v = 0, ω = 0, so
    # L = ρ(0) E / (4 · 2π σu σc).
    su2, sc2 = 0.02, 0.01
    value, r2 = glint_radiance(np.array([[0.0, -1.0, 0.0]]), np.array([0.0, 1.0, 0.0]), 1.0, su2, sc2)
    assert r2[0] == pytest.approx(0.0, abs=1e-12)
    assert value[0] == pytest.approx(fresnel_unpolarised(1.0) / (4 * 2 * np.pi * np.sqrt(su2 * sc2)))


@pytest.mark.parametrize(("wind", "sun"), [(5.0, "high"), (12.0, "low"), (5.0, "low"), (12.0, "high")])
def test_rendered_glint_matches_cox_munk(wind, sun):
    """A camera 100 m up (most slopes are the roughness, the long waves the normal map and
    the geometry): every r² bin within 15 %, the total within 10 %, over 8 sea seeds
    (one sea is one sample: a single seed's bins scatter by ±15 % at 12 m/s)."""
    m = measure(wind, sun, 100.0, "path", spp=4, width=64, height=48, seeds=range(8))
    ratio = np.array(m["ratio"])
    assert abs(m["total"] - 1.0) <= 0.10, m
    assert np.all(np.abs(ratio - 1.0) <= 0.15), m


def test_whitted_glint_equals_path_glint():
    """Under whitted the water's local specular term is the same microfacet glint (light sampled)."""
    a = measure(7.0, "high", 100.0, "path", spp=16, width=96, height=72, seeds=(1,))
    b = measure(7.0, "high", 100.0, "whitted", spp=16, width=96, height=72, seeds=(1,))
    assert b["total"] == pytest.approx(a["total"], rel=0.03)
    np.testing.assert_allclose(b["ratio"], a["ratio"], rtol=0.06)


@pytest.mark.parametrize("wind", [5.0, 12.0])
def test_noise_water_hands_its_faded_octaves_to_the_roughness(wind):
    """The original's noise water gets the same hand-off: far from the camera its octaves
    fade and their slope variance becomes the roughness, so its glint follows Cox–Munk."""
    m = measure(wind, "high", 100.0, "path", spp=4, width=64, height=48, seeds=range(2), model="noise")
    assert abs(m["total"] - 1.0) <= 0.10, m
    assert np.all(np.abs(np.array(m["ratio"]) - 1.0) <= 0.15), m


def test_noise_water_without_the_hand_off_is_the_original():
    """water.noise_roughness = false gives the original's smooth Dirac water exactly."""
    import oceanboat
    from oceanboat.rendering.mitsuba_scene import water_bsdf

    scene = oceanboat.default_scene().replace("water.model", "noise")
    assert water_bsdf(scene)["roughness"] is True
    original = water_bsdf(scene.replace("water.noise_roughness", False))
    assert original["roughness"] is False
    size = {"render.width": 48, "render.height": 27, "render.spp": 4}
    plain = scene.replace("water.noise_roughness", False)
    for key, value in size.items():
        plain = plain.replace(key, value)
    # The plugin's own default (no roughness key) is the original's water.
    import mitsuba as mi

    oceanboat.Renderer(plain)  # sets the variant and registers the plugins
    without_key = {k: v for k, v in original.items() if k != "roughness"}
    flags = [mi.load_dict(d).flags() for d in (original, without_key)]
    assert flags[0] == flags[1]
    assert mi.has_flag(flags[0], mi.BSDFFlags.DeltaReflection)
