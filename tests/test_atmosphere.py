"""Aerial perspective: Koschmieder's law, turbidity from visibility, fog, and the integrators.

References no one here wrote:

* Koschmieder (1924): the contrast of a black object against the horizon sky
  at distance d is C = exp(−3.912 d / V); at d = V it is the eye's 2 %
  threshold (the definition of the meteorological visibility V).
* Mitsuba's own ``path`` integrator (``src/integrators/path.cpp``):
  ``hazy_path`` with the air clear must render the same picture.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from oceanboat.rendering import mitsuba_scene as ms
from oceanboat.rendering.renderer import Renderer
from oceanboat.scene.model import apply_overrides, default_scene
from oceanboat.sky import atmosphere as air


def test_koschmieder_contrast_at_the_visibility_is_two_percent():
    # C(V) = exp(−3.912) = 0.0200 (Koschmieder 1924; WMO's definition of visibility).
    assert air.transmittance(25_000.0, 25.0) == pytest.approx(0.02, rel=1e-3)
    black = air.airlight_blend([0.0, 0.0, 0.0], [1.0, 1.0, 1.0], 5_000.0, 5.0)
    assert 1.0 - black[0] == pytest.approx(0.02, rel=1e-3)


@pytest.mark.parametrize("visibility, turbidity", [(25.0, 2.78), (10.0, 5.66), (50.0, 1.82)])
def test_turbidity_from_visibility(visibility, turbidity):
    # T = 1 + (3.912 / V − 0.0116 km⁻¹) · 1.2 km / 0.0977 (Preetham et al. 1999's definition).
    expected = 1 + (3.912 / visibility - 0.0116) * 1.2 / 0.0977
    assert expected == pytest.approx(turbidity, abs=0.01)
    assert air.turbidity_from_visibility(visibility) == pytest.approx(expected, rel=1e-9)
    assert air.visibility_from_turbidity(expected) == pytest.approx(visibility, rel=1e-9)


def test_turbidity_is_clamped_to_sunskys_range():
    assert air.turbidity_from_visibility(0.05) == 10.0
    assert air.turbidity_from_visibility(300.0) >= 1.0


def test_sky_turbidity_follows_visibility_unless_given():
    scene = default_scene()
    assert ms.sky_turbidity(scene) == pytest.approx(air.turbidity_from_visibility(25.0))
    assert ms.sky_turbidity(scene.replace("atmosphere.visibility", 8.0)) == pytest.approx(
        air.turbidity_from_visibility(8.0))
    given = apply_overrides(scene, {"atmosphere.visibility": 8.0, "sky.turbidity": 2.0})
    assert ms.sky_turbidity(given) == 2.0


def test_haze_never_greys_a_clear_sky():
    """Above the visibility the sky model holds (turbidity 10, ≈ 5.3 km) no fog is added."""
    for v in (5.3, 10.0, 25.0, 300.0):
        assert air.fog_excess_extinction(v) == 0.0
    assert air.fog_excess_extinction(0.2) > 0.0


def test_fog_greys_the_sky_and_dims_the_sun(mi):
    clear = ms.lighting(default_scene().replace("sky.model", "sunsky"), mi)
    fog = ms.lighting(apply_overrides(default_scene(), {
        "sky.model": "sunsky", "atmosphere.visibility": 0.2, "atmosphere.layer_height": 150.0}),
        mi)
    # The sun at 9° through 150 m of 200 m fog: T = exp(−(3.912/0.2 − 3.912/5.26 km⁻¹)
    # · 0.15 km · AM(9°)).
    am = float(air.slant_air_mass(clear.sun_elevation_deg))
    expected = math.exp(-(3.912 / 0.2 - 3.912 / air.visibility_from_turbidity(10.0)) * 0.15 * am)
    assert fog.sun_transmittance == pytest.approx(expected, rel=1e-6)
    np.testing.assert_allclose(fog.sun_irradiance, clear.sun_irradiance * expected)
    # Grey: the zenith's blue excess over red mostly gone.
    top_clear, top_fog = clear.environment[0].mean(axis=0), fog.environment[0].mean(axis=0)
    assert (top_fog[2] - top_fog[0]) / top_fog.mean() < 0.5 * (
        (top_clear[2] - top_clear[0]) / top_clear.mean())
    assert np.isfinite(fog.environment).all()


def test_constant_sky_is_unchanged_at_the_default_visibility(mi):
    scene = apply_overrides(default_scene(), {"sky.model": "constant",
                                              "atmosphere.aerial_perspective": False})
    light = ms.lighting(scene, mi)
    again = ms.lighting(scene.replace("atmosphere.visibility", 6.0), mi)
    np.testing.assert_array_equal(light.environment, again.environment)
    assert ms.integrator_dict(scene, light) == ms.integrator_dict(
        scene.replace("atmosphere.visibility", 6.0), light)


# -- the integrators ---------------------------------------------------------------

def _black_target_scene(mi, integrator: dict, distance: float, sky: float = 0.7) -> dict:
    """A black square (side distance/5) `distance` metres ahead of a camera, under a constant sky."""
    half = distance / 10.0
    return {
        "type": "scene", "integrator": integrator,
        "sensor": {"type": "perspective", "fov": 40.0,
                   "to_world": mi.ScalarTransform4f().look_at(origin=[0, 0, 0],
                                                            target=[1, 0, 0], up=[0, 1, 0]),
                   "sampler": {"type": "independent", "sample_count": 4},
                   "film": {"type": "hdrfilm", "width": 33, "height": 17,
                            "rfilter": {"type": "box"}}},
        "sky": {"type": "constant", "radiance": {"type": "rgb", "value": [sky, sky, sky]}},
        "target": {"type": "rectangle", "bsdf": {"type": "diffuse", "reflectance": {
            "type": "rgb", "value": [0.0, 0.0, 0.0]}},
            "to_world": mi.ScalarTransform4f().translate([distance, 0, 0])
            .rotate([0, 1, 0], -90).scale(half)},
    }


@pytest.mark.parametrize("integrator", ["whitted", "hazy_path"])
@pytest.mark.parametrize("ratio", [0.1, 0.3, 1.0])
def test_koschmieder_contrast_of_a_black_target(mi, integrator, ratio):
    """Contrast (L_sky − L_target) / L_sky = exp(−3.912 d / V) within 10 % (issue 13)."""
    visibility_m = 2000.0
    distance = ratio * visibility_m
    scene = mi.load_dict(_black_target_scene(mi, {"type": integrator, "max_depth": 4,
                                                  "extinction": 3.912 / visibility_m},
                                             distance))
    image = np.array(mi.render(scene, spp=4))[..., :3].mean(axis=-1)
    target, sky = image[8, 16], image[0, 0]
    contrast = (sky - target) / sky
    assert contrast == pytest.approx(math.exp(-3.912 * ratio), rel=0.10)


def test_hazy_path_with_clear_air_is_mitsubas_path(mi, monkeypatch):
    """extinction = 0, no shadow roulette, no bounces aimed at the glitter: the same picture as
    stock ``path`` (same sampler sequence)."""
    from oceanboat.plugins import hazy_path

    monkeypatch.setattr(hazy_path, "GLITTER_SHARE", 0.0)  # read when sample() is traced
    scene = apply_overrides(default_scene(), {
        "render.width": 48, "render.height": 27, "render.spp": 8, "render.integrator": "path",
        "camera.direction": [0.0, -0.05, 1.0], "atmosphere.aerial_perspective": False})
    renderer = Renderer(scene)
    ours = mi.load_dict({"type": "hazy_path", "max_depth": scene.render.max_depth,
                         "shadow_threshold": 0.0})
    stock = np.array(mi.render(renderer.mi_scene, seed=1, spp=8))
    hazy = np.array(mi.render(renderer.mi_scene, integrator=ours, seed=1, spp=8))
    np.testing.assert_allclose(hazy, stock, rtol=1e-5, atol=1e-7)


def test_bounces_aimed_at_the_glitter_keep_mitsubas_picture(mi, agree_within_noise):
    """With a share of the bounces off the sloop aimed at the sun's glitter (``GLITTER_SHARE``, a
    one-sample MIS mixture), clear air and no shadow roulette: stock ``path``'s picture within
    its seed-to-seed noise, per block and over the dim pixels."""
    from oceanboat.plugins import hazy_path

    assert hazy_path.GLITTER_SHARE > 0.0
    scene = apply_overrides(default_scene(), {
        "render.width": 64, "render.height": 36, "render.spp": 16, "render.integrator": "path",
        "atmosphere.aerial_perspective": False})
    renderer = Renderer(scene)
    assert hazy_path.glitter_proposal(renderer.mi_scene) is not None
    ours = mi.load_dict({"type": "hazy_path", "max_depth": scene.render.max_depth, "shadow_threshold": 0.0})
    aimed = np.array(mi.render(renderer.mi_scene, integrator=ours, seed=3, spp=16))[..., :3]
    stock = [np.array(mi.render(renderer.mi_scene, seed=seed, spp=16))[..., :3] for seed in (1, 2)]
    agree_within_noise(aimed, *stock)


def test_the_shadow_roulette_keeps_the_picture(mi, agree_within_noise):
    """Shadow rays traced with probability c / threshold below the threshold: the same mean.

    Russian roulette is unbiased (each sample counts c / p with probability p): the
    picture with it equals the one without it within the noise, per 8×8 block, and
    the sun's glitter on the sea (contributions far above the threshold) is untouched.
    """
    scene = apply_overrides(default_scene(), {
        "render.width": 64, "render.height": 36, "render.spp": 16, "render.integrator": "path",
        "atmosphere.aerial_perspective": False})
    renderer = Renderer(scene)

    def picture(threshold, seed):
        ours = mi.load_dict({"type": "hazy_path", "max_depth": scene.render.max_depth,
                             "shadow_threshold": threshold})
        return np.array(mi.render(renderer.mi_scene, integrator=ours, seed=seed, spp=16))[..., :3]

    agree_within_noise(picture(0.005, 3), picture(0.0, 1), picture(0.0, 2))


def _twilight(**overrides):
    """The default scene at civil twilight off Sochi (``scenes/twilight.toml``'s sun and air: the
    sun 4.6° below the horizon, a sky some 600 times darker than the default's evening)."""
    return apply_overrides(default_scene(), {
        "sun.datetime": "2024-07-15T20:25:00+03:00", "sun.latitude": 43.6, "sun.longitude": 39.7,
        "atmosphere.visibility": 20.0, **overrides})


def test_the_shadow_roulette_scales_with_the_scenes_light(mi):
    """The roulette's threshold is a share of the radiance of a white Lambertian plane under the
    scene's sun and sky, L = (E_sun·sin e + E_sky) / π (Lambert): the same share at noon, in the
    evening and at twilight, and an animation that takes the sun down writes the new one."""
    from oceanboat.sky.lighting import SHADOW_ROULETTE_SHARE

    noon = apply_overrides(default_scene(), {"sun.datetime": "2024-07-15T13:00:00+03:00"})
    scenes = {"evening": default_scene(), "noon": noon, "twilight": _twilight()}
    thresholds = {}
    for name, scene in scenes.items():
        light = ms.lighting(scene, mi)
        sun_on_plane = light.sun_irradiance * max(light.sun_direction[1], 0.0)
        # E_sky = ∫ L cos θ dω over the upper half of the sky map the renderer shows (row j at
        # the polar angle πj/(H − 1), midpoint sums over rows and columns).
        sky = light.environment
        theta = np.pi * np.arange(sky.shape[0]) / (sky.shape[0] - 1)
        upper = theta < 0.5 * np.pi
        d_omega = (np.pi / (sky.shape[0] - 1)) * (2.0 * np.pi / sky.shape[1]) * np.sin(theta[upper])
        sky_on_plane = np.einsum("i,ijc->c", d_omega * np.cos(theta[upper]), sky[upper])
        assert (sky_on_plane > 0.0).all()
        white = (sun_on_plane + sky_on_plane) / np.pi
        thresholds[name] = ms.integrator_dict(scene, light)["shadow_threshold"]
        assert thresholds[name] == pytest.approx(SHADOW_ROULETTE_SHARE * white.max(), rel=0.01), name
    assert thresholds["noon"] > 3.0 * thresholds["evening"] > 300.0 * thresholds["twilight"]
    small = {"render.width": 16, "render.height": 9, "render.spp": 1, "render.integrator": "path"}
    renderer = Renderer(apply_overrides(default_scene(), small))
    renderer.update(_twilight(**small))
    fresh = Renderer(_twilight(**small))
    for r in (renderer, fresh):
        assert r.params["integrator.shadow_threshold"][0] == pytest.approx(thresholds["twilight"], rel=1e-5)
    # The Whitted pass that gives the AOVs under `path` follows the light as well.
    aovs = {**small, "render.aovs": True}
    renderer = Renderer(apply_overrides(default_scene(), aovs))
    renderer.update(_twilight(**aovs))
    for r in (renderer, Renderer(_twilight(**aovs))):
        aov = mi.traverse(r._aov_integrator)
        assert aov["shadow_threshold"][0] == pytest.approx(thresholds["twilight"], rel=1e-5)
        ambient = np.array([float(c) for c in np.ravel(np.asarray(aov["ambient.value"]))])
        assert ambient == pytest.approx(ms.lighting(_twilight(**aovs), mi).ambient, rel=1e-5)


def test_a_twilight_picture_is_not_noisier_for_the_roulette(mi):
    """At twilight the roulette, scaled to the scene's light, leaves the seed-to-seed noise where
    tracing every shadow ray leaves it (within 10 %); the first wave's fixed 0.005 kW m⁻² sr⁻¹
    rouletted nearly every shadow ray of that dark sky (54 % more noise: this test fails with it)."""
    scene = _twilight(**{"render.width": 64, "render.height": 36, "render.spp": 16, "render.integrator": "path"})
    renderer = Renderer(scene)
    params = renderer.params

    def relative_noise(threshold):
        params["integrator.shadow_threshold"] = threshold
        params.update()
        images = np.array([renderer.render(seed=seed).image.mean(axis=-1) for seed in range(1, 7)])
        return images.std(axis=0, ddof=1).mean() / images.mean()

    scaled = relative_noise(float(ms.shadow_threshold(ms.lighting(scene, mi))))
    every = relative_noise(0.0)
    assert scaled < 1.1 * every


def test_aerial_perspective_picks_the_integrators(mi):
    scene = default_scene().replace("atmosphere.aerial_perspective", True)
    light = ms.lighting(scene, mi)
    beta = 3.912 / 25_000.0
    assert ms.integrator_dict(scene, light)["extinction"] == pytest.approx(beta)
    path = ms.integrator_dict(scene.replace("render.integrator", "path"), light)
    assert path == {"type": "hazy_path", "max_depth": 6, "extinction": pytest.approx(beta),
                    "absorbing": False,  # no material with Beer–Lambert attenuation
                    "shadow_threshold": pytest.approx(ms.shadow_threshold(light))}
    clear = default_scene().replace("atmosphere.aerial_perspective", False)
    assert ms.integrator_dict(clear.replace("render.integrator", "path"), light)["type"] == "path"


@pytest.mark.parametrize("integrator", ["whitted", "path"])
def test_a_far_boat_fades_into_the_horizon(mi, integrator):
    """The boat at 400 m in 300 m fog keeps T = exp(−3.912·0.4/0.3) ≈ 0.5 % of its contrast."""
    scene = apply_overrides(default_scene(), {
        "render.width": 64, "render.height": 36, "render.spp": 4, "render.aovs": True,
        "render.integrator": integrator, "camera.direction": [0.0, 0.0, -1.0],
        "camera.fov": 6.0, "boat.position": [-1.05, -370.0],
        "atmosphere.visibility": 0.3, "atmosphere.aerial_perspective": True})
    result = Renderer(scene).render()
    boat = result.layers["boat.Y"] > 0.5
    assert boat.any()
    clear = Renderer(scene.replace("atmosphere.aerial_perspective", False)).render()
    sky_row = result.image[2].mean(axis=0)
    contrast = np.abs(result.image[boat] - sky_row).mean() / np.abs(
        clear.image[boat] - clear.image[2].mean(axis=0)).mean()
    assert contrast < 0.1
    assert np.isfinite(result.image).all()


def test_export_states_the_haze_as_a_difference():
    from oceanboat.jobs.export import haze_note

    assert haze_note(default_scene().replace("atmosphere.aerial_perspective", False)) == ""
    note = haze_note(apply_overrides(default_scene(), {"atmosphere.aerial_perspective": True,
                                                       "atmosphere.visibility": 0.8}))
    assert note.startswith("<!--") and "0.8 km" in note and "hazy_path" in note


def test_export_states_the_skys_horizon_band_as_a_difference(tmp_path):
    """The exported sunsky is the map alone: the XML and the manifest say so; the constant sky has no note."""
    import json

    from oceanboat.jobs.export import export_scene, sky_note

    assert sky_note(default_scene().replace("sky.model", "constant")) == ""
    scene = apply_overrides(default_scene(), {"render.width": 16, "render.height": 9, "render.spp": 1})
    xml = export_scene(scene, tmp_path / "ex")
    assert "horizon band" in xml.read_text()
    differences = json.loads((xml.parent / "manifest.json").read_text())["differences"]
    assert len(differences) == 2 and any("horizon band" in d for d in differences)
