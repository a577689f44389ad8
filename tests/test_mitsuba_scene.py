"""The Mitsuba translation: environment map convention, sun disc, horizon, determinism."""

from __future__ import annotations

import math

import numpy as np
import pytest

from oceanboat.rendering import mitsuba_scene as ms
from oceanboat.rendering.renderer import Renderer
from oceanboat.scene.model import apply_overrides, default_scene
from oceanboat.sky import envmap as sky

TINY = {"render.width": 40, "render.height": 24, "render.spp": 2}


def test_envmap_convention_matches_mitsuba(mi):
    """The baked map, evaluated by Mitsuba's envmap, gives our sky in each direction."""
    import drjit as dr

    directions = sky.envmap_directions(256, 128)
    radiance = sky.gradient_sky(directions, (0.1, 0.2, 0.9), (0.9, 0.8, 0.7))
    emitter = mi.load_dict({"type": "envmap", "bitmap": mi.Bitmap(radiance.astype(np.float32))})
    probes = np.array([[0.0, 1.0, 0.0], [0.6, 0.5, 0.62], [-0.7, 0.3, 0.2], [0.1, 0.05, -0.99]])
    probes /= np.linalg.norm(probes, axis=1, keepdims=True)
    si = dr.zeros(mi.SurfaceInteraction3f, len(probes))
    si.wi = -mi.Vector3f(probes[:, 0], probes[:, 1], probes[:, 2])
    values = emitter.eval(si)
    got = np.stack([np.array(values[i]) for i in range(3)], axis=-1)
    expected = sky.gradient_sky(probes, (0.1, 0.2, 0.9), (0.9, 0.8, 0.7))
    np.testing.assert_allclose(got, expected, rtol=0.03, atol=2e-3)


def test_hemisphere_irradiance_of_a_constant_sky_is_pi_l():
    directions = sky.envmap_directions(512, 256)
    radiance = np.ones(directions.shape)
    np.testing.assert_allclose(sky.hemisphere_irradiance(directions, np.where(
        directions[..., 1:2] >= 0, radiance, 0.0)), [math.pi] * 3, rtol=2e-3)


def test_sun_disc_has_the_sun_angular_size_and_irradiance(mi):
    scene = default_scene()
    light = ms.lighting(scene, mi)
    assert math.degrees(light.sun_angular_radius) == pytest.approx(0.2664, abs=2e-4)
    transform = np.array(ms.sun_transform(mi, scene, light).matrix)
    radius, centre = transform[0, 0], transform[:3, 3]
    distance = np.linalg.norm(centre - np.array(scene.camera.position))
    assert radius / distance == pytest.approx(math.tan(light.sun_angular_radius), rel=1e-6)
    solid_angle = 2 * math.pi * (1 - math.cos(light.sun_angular_radius))
    np.testing.assert_allclose(ms.sun_radiance(light.sun_irradiance, light.sun_angular_radius)
                               * solid_angle, light.sun_irradiance)


def test_sun_below_the_horizon_gives_no_light(mi):
    scene = default_scene().replace("sun.datetime", "2024-07-15T02:00:00+03:00")
    light = ms.lighting(scene, mi)
    assert light.sun_elevation_deg < -5 and not light.sun_visible
    assert np.all(light.sun_irradiance == 0.0)
    image = Renderer(apply_overrides(scene, TINY)).render().image
    assert np.isfinite(image).all() and image.max() < 1.0


@pytest.mark.parametrize("height", [1.5, 40.0, 2000.0])
def test_horizon_is_a_clean_line_at_any_camera_height(mi, height):
    """The noise water (a flat plane): below the horizon water (a finite depth), above it sky."""
    scene = apply_overrides(default_scene(), {
        "water.model": "noise",
        "camera.position": [0.0, height, 500.0], "camera.direction": [1.0, 0.0, 0.0],
        "camera.fov": 0.5, "render.width": 8, "render.height": 64, "render.spp": 1,
        "render.sampler": "regular", "render.aovs": True, "boat.position": [0.0, -400.0]})
    result = Renderer(scene).render()
    depth = result.layers["depth.Y"][:, 4]
    rows = np.arange(64)
    # Pixel row centres' elevation (rad); the true horizon of a flat sea is at 0.
    half = math.tan(math.radians(0.25)) * 64 / 8
    elevation = np.arctan(half * (1 - 2 * (rows + 0.5) / 64))
    water = depth > 0
    assert np.all(water[elevation < -1e-4]) and not np.any(water[elevation > 1e-4])
    assert np.isfinite(result.image).all()


def test_same_seed_same_image_and_another_seed_another(mi):
    renderer = Renderer(apply_overrides(default_scene(), TINY))
    first, again = renderer.render(seed=3).image, renderer.render(seed=3).image
    np.testing.assert_array_equal(first, again)
    assert not np.array_equal(first, renderer.render(seed=4).image)


@pytest.mark.parametrize("max_lanes", [40 * 16 * 6, 40 * 12],
                         ids=["bands of 6 rows", "one-row bands in passes of 12 + 4 spp"])
def test_passes_and_bands_render_the_same_picture(mi, monkeypatch, max_lanes):
    # Looking east, away from the low western sun: no glitter, so the means are stable.
    scene = apply_overrides(default_scene(), {**TINY, "render.spp": 16,
                                              "camera.direction": [0.0, -0.05, 1.0]})
    whole = Renderer(scene).render().image
    from oceanboat.rendering import memory

    monkeypatch.setattr(memory, "MAX_LANES", max_lanes)
    split = Renderer(scene).render().image
    assert split.shape == whole.shape
    # Independent samples: each row's mean agrees within noise (rows keep their place).
    np.testing.assert_allclose(split.mean(axis=(1, 2)), whole.mean(axis=(1, 2)), rtol=0.15)


@pytest.mark.parametrize("model", ["constant", "sunsky"])
def test_no_dark_band_at_the_horizon_of_the_environment(mi, model):
    """The texels just below the horizon (above the deep water) hold the horizon's sky colour."""
    light = ms.lighting(default_scene().replace("sky.model", model), mi)
    directions = sky.envmap_directions(*sky.ENVMAP_SIZE)
    y = directions[:, 0, 1]
    above = light.environment[(y > 0) & (y < 0.01)].mean(axis=(0, 1))
    band = light.environment[(y < 0) & (y > sky.DEEP_WATER_BELOW)].mean(axis=(0, 1))
    assert above.sum() > 0
    # The sky changes fast at the horizon (sunsky): within 20 %, and never black.
    assert np.all(band >= 0.8 * above) and np.all(band <= 1.2 * above)


@pytest.mark.parametrize("height", [0.5, 2.5, 40.0, 2000.0, 10000.0])
def test_round_earth_horizon_dips_by_its_formula(mi, height):
    """The spectral sea on a calm day: the horizon is a clean line at the dip
    arccos(R / (R + h)) ≈ √(2h/R) below the horizontal (R = 6371 km): every pixel
    more than half a pixel below it sees water, every one more than half a pixel above
    sees sky (0.5° field, 64 rows: 0.06° a pixel; dips 0.023° at 0.5 m to 3.2° at 10 km)."""
    from oceanboat.sea.mesh import horizon_dip

    dip = horizon_dip(height)
    scene = apply_overrides(default_scene(), {
        "water.model": "spectral", "wind.speed": 0.0, "atmosphere.aerial_perspective": False,
        "camera.position": [0.0, height, 500.0], "camera.direction": [1.0, -math.tan(dip), 0.0],
        "camera.fov": 0.5, "render.width": 8, "render.height": 64, "render.spp": 1,
        "render.sampler": "regular", "render.aovs": True, "boat.position": [0.0, -400.0]})
    result = Renderer(scene).render()
    depth = result.layers["depth.Y"][:, 4]
    rows = np.arange(64)
    half = math.tan(math.radians(0.25)) * 64 / 8
    # Elevation of each row centre relative to the horizontal.
    elevation = np.arctan(half * (1 - 2 * (rows + 0.5) / 64)) - dip
    pixel = 2 * math.atan(half) / 64
    water = depth > 0
    assert np.all(water[elevation < -dip - 0.5 * pixel])
    assert not np.any(water[elevation > -dip + 0.5 * pixel])
    assert np.isfinite(result.image).all()


@pytest.mark.parametrize("model", ["spectral", "noise"])
def test_the_sky_folds_its_sampling_above_the_seas_highest_crest(mi, model):
    """``sky.fold_above`` is the loaded sea's highest vertex + ``FOLD_MARGIN`` (the flat noise plane:
    0 + the margin), and an in-place update of the sea's clock writes what a fresh Renderer has."""
    scene = apply_overrides(default_scene(), {**TINY, "water.model": model, "render.integrator": "path"})
    renderer = Renderer(scene)
    positions = np.asarray(renderer.params["water.vertex_positions"]).reshape(-1, 3)
    fold = float(renderer.params["sky.fold_above"][0])
    assert fold == pytest.approx(positions[:, 1].max() + ms.FOLD_MARGIN, abs=1e-5)
    if model == "noise":
        assert fold == pytest.approx(ms.FOLD_MARGIN, abs=1e-6)
        return
    assert positions[:, 1].max() > 0.2  # waves: their crests are above the mean level
    later = scene.replace("water.time", scene.water.time + 3.0)
    renderer.update(later)
    fresh = Renderer(later)
    assert float(renderer.params["sky.fold_above"][0]) == pytest.approx(
        float(fresh.params["sky.fold_above"][0]), abs=1e-6)
    assert float(renderer.params["sky.fold_above"][0]) != pytest.approx(fold, abs=1e-4)
