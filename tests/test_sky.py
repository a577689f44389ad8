"""The physical sky: the baked sunsky map against Mitsuba's sunsky, and twilight.

References no one here wrote:

* Mitsuba's own ``sunsky`` plugin (Hosek & Wilkie 2012), evaluated directly
  in each direction, against the baked sky as the renderer returns it (the
  ``sky_map`` emitter: the map and its horizon band).
* The U.S. Naval Observatory's illuminance model (Janiczek & DeYoung 1987,
  USNO Circular 171): the sky term, and the commonly quoted 3.4 lx at the end
  of civil twilight (sun at −6°).
"""

from __future__ import annotations

import math
from unittest import mock

import numpy as np
import pytest

from oceanboat.rendering import mitsuba_scene as ms
from oceanboat.scene.model import default_scene
from oceanboat.sky import envmap as skymod
from oceanboat.sky import lighting as lighting_module
from oceanboat.sky import twilight
from oceanboat.sky.sun import sun_rgb_irradiance

LUMINANCE = np.array([0.2126, 0.7152, 0.0722])
#: Largest relative difference, per direction and channel, of the baked map from sunsky.
MAP_TOLERANCE = 0.02
#: A channel weaker than this fraction of its direction's brightest is held to
#: MAP_TOLERANCE of that fraction of the brightest instead (an absolute floor,
#: 0.2 % of the brightest channel): with the sun at 1°, sunsky's blue crosses
#: zero a few hundredths of a degree above the horizon (below that it is
#: negative, which the map clamps to 0), where no relative bound can hold.
WEAK_CHANNEL = 0.1


def _sun(elevation_deg: float) -> np.ndarray:
    h = math.radians(elevation_deg)
    return np.array([0.3 * math.cos(h), math.sin(h), 0.954 * math.cos(h)]) / math.hypot(
        math.cos(h) * math.hypot(0.3, 0.954), math.sin(h))


def _lighting_with_sun_at(mi, scene, elevation_deg):
    class Position:
        direction = _sun(elevation_deg)

    Position.elevation_deg = elevation_deg
    with mock.patch.object(lighting_module, "sun_position", lambda s: Position):
        return ms.lighting(scene, mi)


def _eval(mi, emitter, d):
    import drjit as dr

    si = dr.zeros(mi.SurfaceInteraction3f, len(d))
    si.wi = -mi.Vector3f(d[:, 0], d[:, 1], d[:, 2])
    values = emitter.eval(si)
    return np.stack([np.array(values[i]) for i in range(3)], axis=-1)


def _upper_hemisphere(rng, n=40000):
    """Random directions 0° to 90° up: half uniform on the hemisphere, half within 2° of the horizon."""
    d = rng.normal(size=(n // 2, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    d[:, 1] = np.abs(d[:, 1])
    e = np.radians(rng.uniform(0.0, 2.0, n // 2))
    e[: n // 8] = np.radians(10.0 ** rng.uniform(-6.0, -1.0, n // 8))  # down to 1e-6° up
    az = rng.uniform(0.0, 2.0 * np.pi, n // 2)
    near = np.stack([np.cos(e) * np.sin(az), np.sin(e), np.cos(e) * np.cos(az)], axis=1)
    return np.concatenate([d, near])


@pytest.mark.parametrize("elevation", [1.0, 10.0, 45.0, 80.0])
def test_baked_map_agrees_with_sunsky_in_every_direction(mi, rng, elevation):
    """The sky as the renderer sees it (``sky_map``: the map and its horizon band) vs sunsky.eval · scale.

    40 000 random directions from the horizon (1e-6° up) to the zenith, half of
    them within 2° of the horizon, the sun's disc (0.3°) left out.
    """
    scene = default_scene().replace("sky.model", "sunsky")
    light = _lighting_with_sun_at(mi, scene, elevation)
    env = mi.load_dict(ms.sky_dict(mi, light))
    sun = _sun(elevation)
    d = _upper_hemisphere(rng)
    d = d[(d[:, 1] > 0.0) & (d @ sun < math.cos(math.radians(0.3)))]
    sky_only, sun_only = lighting_module._sunsky_emitters(mi, sun, ms.sky_turbidity(scene))
    radiance = ms.sun_radiance(sun_rgb_irradiance(elevation), light.sun_angular_radius)
    reference = _eval(mi, sky_only, lighting_module._to_sunsky_frame(d)) * ms.sunsky_scale(
        mi, sun_only, sun, radiance)
    reference = np.maximum(reference, 0.0)  # the map holds no negative radiance
    baked = _eval(mi, env, d)
    floor = WEAK_CHANNEL * reference.max(axis=1, keepdims=True)
    assert np.all(np.abs(baked - reference) <= MAP_TOLERANCE * np.maximum(reference, floor))


def _mean_sky(light, sun):
    """Mean upper-hemisphere radiance (solid-angle weighted), the sun's 1° excluded."""
    d = skymod.envmap_directions(*skymod.ENVMAP_SIZE)
    keep = (d[..., 1] > 0) & (d @ sun < math.cos(math.radians(1.0)))
    theta = np.pi * np.arange(d.shape[0]) / (d.shape[0] - 1)  # envmap rows (oceanboat.sky.envmap)
    w = np.broadcast_to(np.sin(theta)[:, None], d.shape[:2])[keep]
    return float((light.environment[keep] @ LUMINANCE * w).sum() / w.sum())


def test_twilight_is_continuous_at_the_horizon(mi):
    """Mean sky at −0.5° within a factor 2 of +0.5° (issue 13)."""
    scene = default_scene().replace("sky.model", "sunsky")
    above = _mean_sky(_lighting_with_sun_at(mi, scene, 0.5), _sun(0.5))
    below = _mean_sky(_lighting_with_sun_at(mi, scene, -0.5), _sun(-0.5))
    assert 0.5 < below / above < 2.0


def test_twilight_darkens_monotonically_to_night(mi):
    scene = default_scene().replace("sky.model", "sunsky")
    elevations = [2.0, 0.5, 0.0, -1.0, -3.0, -6.0, -9.0, -12.0, -15.0, -18.0]
    means = [_mean_sky(_lighting_with_sun_at(mi, scene, h), _sun(h)) for h in elevations]
    assert all(a > b for a, b in zip(means, means[1:], strict=False))
    night = _lighting_with_sun_at(mi, scene, -30.0)
    sky = night.environment[: night.environment.shape[0] // 4].mean(axis=(0, 1))
    assert sky.min() > 0 and sky[2] > 1.5 * sky[0]  # dark blue, not black
    constant = default_scene().replace("sky.model", "constant")
    assert not np.allclose(sky, _lighting_with_sun_at(mi, constant, -30).environment[
        : night.environment.shape[0] // 4].mean(axis=(0, 1)))  # not the constant sky


@pytest.mark.parametrize("elevation", np.linspace(-90.0, 90.0, 19))
def test_sky_is_finite_for_every_sun_elevation(mi, elevation):
    light = _lighting_with_sun_at(mi, default_scene().replace("sky.model", "sunsky"), elevation)
    assert np.isfinite(light.environment).all() and np.isfinite(light.ambient).all()
    assert light.environment.min() >= 0.0


def test_usno_curve_published_values():
    """USNO Circular 171 (Janiczek & DeYoung 1987): its sky term, from the published formula."""
    def published(h):  # E = 133775 · 0.0289 e^(−0.042 m) (1 + (h + 90) sin h / 57.3), h < −5/6°
        x = 753.66156
        s = math.asin(x * math.cos(math.radians(h)) / (x + 1))
        m = x * (math.cos(s) - math.sin(math.radians(h))) + math.cos(s)
        return 133775 * 0.0289 * math.exp(-0.042 * m) * (
            1 + (h + 90) * math.sin(math.radians(h)) / 57.29577951)

    for h in (-1.0, -6.0, -12.0, -18.0):
        assert twilight.usno_illuminance(h)[1] == pytest.approx(published(h), rel=1e-9)
    # The end of civil twilight, usually quoted as 3.4 lx.
    assert twilight.usno_illuminance(-6.0)[1] == pytest.approx(3.4, rel=0.15)
    # Sunset, sun and sky: about 10³ lx.
    assert 500 < sum(twilight.usno_illuminance(0.0)) < 2000


def test_twilight_scale_is_continuous_and_monotonic():
    h = np.linspace(-40.0, 5.0, 451)
    s = np.array([twilight.twilight_scale(x) for x in h])
    assert np.all(np.diff(s) >= 0) and s[-1] == 1.0
    assert twilight.twilight_scale(twilight.TWILIGHT_BASE_ELEVATION_DEG - 1e-9) == pytest.approx(
        1.0, rel=1e-6)
