"""``hazy_path``'s shadow roulette against a closed form (the rest: tests/test_atmosphere.py).

A Lambertian plane of albedo ρ under a sphere sun of irradiance E at elevation θ,
nothing else in the scene: L = ρ·E·sin θ / π (one bounce; the sun is found both
by next-event estimation and by the BSDF sample, combined by MIS).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

#: The sun's elevation [rad] and the plane's albedo.
ELEVATION, ALBEDO = math.radians(35.0), 0.7


def _scene(mi, threshold, elevation=ELEVATION, albedo=ALBEDO):
    distance, radius = 1.0e4, 50.0
    radiance = 1.0 / (math.pi * (radius / distance) ** 2)  # irradiance 1 at normal incidence
    t = mi.ScalarTransform4f()
    sun = [math.cos(elevation) * distance, math.sin(elevation) * distance, 0.0]
    return mi.load_dict({
        "type": "scene",
        "integrator": {"type": "hazy_path", "max_depth": 2, "shadow_threshold": threshold},
        "sensor": {"type": "orthographic",
                   "to_world": t.look_at(origin=[0, 1, 0], target=[0, 0, 0], up=[1, 0, 0])
                   @ t.scale([0.5, 0.5, 1]),
                   "film": {"type": "hdrfilm", "width": 8, "height": 8, "rfilter": {"type": "box"}},
                   "sampler": {"type": "independent", "sample_count": 1024}},
        "sun": {"type": "sphere", "center": sun, "radius": radius,
                "emitter": {"type": "area", "radiance": {"type": "rgb", "value": radiance}}},
        "ground": {"type": "rectangle", "to_world": t.rotate([1, 0, 0], -90).scale(100.0),
                   "bsdf": {"type": "diffuse", "reflectance": {"type": "rgb", "value": albedo}}},
    })


@pytest.mark.parametrize("threshold_over_value", [0.0, 10.0])
def test_shadow_roulette_is_unbiased_on_a_sunlit_lambert_plane(mi, threshold_over_value):
    # Threshold 10× the next-event samples' value: one shadow ray in 10 is traced and
    # counts 10× (their share of the MIS sum); the mean stays ρ·E·sin θ/π within 5 %
    # (about 4σ of the roulette's noise over 64 pixels × 1024 samples).
    expected = ALBEDO * math.sin(ELEVATION) / math.pi
    image = np.asarray(mi.render(_scene(mi, threshold_over_value * expected), seed=1))[..., :3]
    assert np.isfinite(image).all()
    assert image.mean() == pytest.approx(expected, rel=0.05)


def test_shadow_threshold_must_not_be_negative(mi):
    with pytest.raises((ValueError, RuntimeError), match="shadow_threshold"):
        mi.load_dict({"type": "hazy_path", "shadow_threshold": -1.0})
