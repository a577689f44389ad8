"""The rendered whitecaps (the ``foam.Y`` AOV) against Monahan & O'Muircheartaigh (1980), one threshold.

Reference: E. C. Monahan and I. O'Muircheartaigh, "Optimal power-law description
of oceanic whitecap coverage dependence on wind speed", J. Phys. Oceanogr. 10
(1980) 2094–2099: W = 3.84·10⁻⁶ U₁₀^3.41 (0.1 % at 5 m/s, 1 % at 10, 3.9 % at 15,
10.5 % at 20), U₁₀ from ``wind.speed`` (at 12.5 m) by SPEC §15's log profile. The
threshold is the one constant oceanboat.sea.foam.THRESHOLD, fitted once at 10 m/s;
the foam fraction of a top-down render (the foam.Y mean over the water, pooled over
3 sea seeds, at steady state: t = 200 s) must be within ±30 % of W at 10, 15 and
20 m/s and below 0.05 % at 3 m/s. The kernel's cover equals the numpy model's.
"""

from __future__ import annotations

import numpy as np
import pytest

import oceanboat
from oceanboat.sea import foam, surface
from oceanboat.sea.spectrum import wind_at_height

#: The issue's tolerance at 15 and 20 m/s (and at the fit's 10 m/s: one render is not the fit's sample).
MONAHAN_TOLERANCE = 0.30
LIGHT_BREEZE_LIMIT = 5e-4
#: Kernel (float32 textures, float32 sums) against numpy (float64 sums of the same grids).
KERNEL_TOLERANCE = 2e-3
SEEDS = (0, 1, 2)
#: Nearly straight down (≤ 10° off the vertical, so a pixel is an area of the sea seen from
#: above), 1.4 km across: four to sixteen peak wavelengths between 20 and 10 m/s.
TOP_DOWN = [("water.model", "spectral"), ("water.time", 200.0), ("render.width", 192),
            ("render.height", 192), ("render.spp", 1), ("render.aovs", True),
            ("camera.position", [0.0, 4000.0, 0.0]), ("camera.direction", [0.0, -1.0, 0.0]),
            ("camera.fov", 20.0), ("boat.position", [-5.0e4, 5.0e4])]


def _scene(**overrides):
    scene = oceanboat.default_scene()
    for key, value in [*TOP_DOWN, *overrides.items()]:
        scene = scene.replace(key, value)
    return scene


def _coverage(wind: float, seed: int) -> float:
    layers = oceanboat.render(_scene(**{"wind.speed": wind, "water.seed": seed})).layers
    hit = layers["depth.Y"] > 0
    return float(np.mean(layers["foam.Y"][hit]))


def _monahan(wind: float) -> float:
    return 3.84e-6 * wind_at_height(wind, 12.5, 10.0) ** 3.41


@pytest.mark.parametrize("wind", [10.0, 15.0, 20.0])
def test_rendered_foam_fraction_follows_monahan(wind):
    measured = np.mean([_coverage(wind, seed) for seed in SEEDS])
    assert measured == pytest.approx(_monahan(wind), rel=MONAHAN_TOLERANCE)


def test_no_foam_in_a_light_breeze_or_when_switched_off():
    assert _coverage(3.0, 0) < LIGHT_BREEZE_LIMIT
    off = _scene(**{"wind.speed": 15.0, "water.foam": False, "render.width": 48, "render.height": 48})
    assert oceanboat.render(off).layers["foam.Y"].max() == 0.0
    none = _scene(**{"wind.speed": 15.0, "water.foam_persistence": 0.0, "render.width": 48,
                     "render.height": 48})
    assert oceanboat.render(none).layers["foam.Y"].max() == 0.0


def test_the_kernel_draws_the_numpy_model():
    """spectral_water's foam attribute at Lagrangian points = oceanboat.sea.foam.foam_coverage."""
    from oceanboat.rendering import mitsuba_scene as ms
    from oceanboat.rendering.runtime import load_mitsuba

    mi = load_mitsuba("llvm_ad_rgb")
    import drjit as dr

    scene = _scene(**{"wind.speed": 15.0, "water.time": 31.7})
    ocean, frame = ms._spectral_sea(scene)
    bsdf = mi.load_dict(ms.spectral_water_bsdf(mi, scene, ocean, frame))
    rng = np.random.default_rng(3)
    u, v = rng.uniform(-400.0, 400.0, (2, 20000))
    si = dr.zeros(mi.SurfaceInteraction3f, u.size)
    si.p = mi.Point3f((u + frame.origin[0]).astype(np.float32), 0.0, (v + frame.origin[1]).astype(np.float32))
    si.uv = mi.Point2f(u.astype(np.float32), v.astype(np.float32))
    si.n = mi.Normal3f(0.0, 1.0, 0.0)
    si.sh_frame = mi.Frame3f(mi.Vector3f(1.0, 0.0, 0.0), mi.Vector3f(0.0, 0.0, -1.0), mi.Vector3f(0.0, 1.0, 0.0))
    si.wi = mi.Vector3f(0.0, 0.0, 1.0)
    drawn = np.array(bsdf.eval_attribute_1("foam", si))
    model = foam.foam_coverage(ocean, u + frame.origin[0], v + frame.origin[1], 31.7,
                               memory=scene.water.foam_persistence)
    assert model.max() == 1.0 and 0.005 < model.mean() < 0.2
    np.testing.assert_allclose(drawn, model, atol=KERNEL_TOLERANCE * 1.5 / foam.EDGE)
    assert np.mean(np.abs(drawn - model)) < 1e-3


def test_the_same_scene_and_time_give_the_same_foam():
    scene = _scene(**{"wind.speed": 15.0, "render.width": 64, "render.height": 64})
    a = oceanboat.render(scene).layers["foam.Y"]
    b = oceanboat.render(scene).layers["foam.Y"]
    np.testing.assert_array_equal(a, b)
    assert a.max() > 0.5


def test_foam_is_bright_in_both_integrators():
    """Where foam.Y is full, the water is brighter than where there is none, under path and whitted."""
    for integrator in ("path", "whitted"):
        scene = _scene(**{"wind.speed": 20.0, "render.integrator": integrator, "render.width": 96,
                          "render.height": 96, "render.spp": 4, "camera.position": [0.0, 200.0, 0.0],
                          "camera.fov": 60.0})
        result = oceanboat.render(scene)
        luminance = result.image.mean(axis=-1)
        f = result.layers["foam.Y"]
        assert luminance[f > 0.9].mean() > 1.5 * luminance[f < 0.01].mean(), integrator


def test_the_frame_carries_the_memory_field():
    scene = _scene(**{"wind.speed": 15.0})
    ocean = surface.ocean_for(scene)
    frame = surface.sea_frame(ocean, scene.camera.position, 4.0, foam_memory=2.0)
    np.testing.assert_array_equal(frame.fields[0][..., 2], foam.memory_fields(ocean, 4.0, 2.0)[0])
    assert not frame.fields[-1][..., 2:].any()  # the short cascades make no whitecaps
    assert not surface.sea_frame(ocean, scene.camera.position, 4.0, foam_memory=0.0).fields[0][..., 2].any()
