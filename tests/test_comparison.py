"""oceanboat.jobs.comparison: metrics on synthetic images, well-formed outputs, consistent mode vs path."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from oceanboat.jobs import comparison as cmp
from oceanboat.scene.errors import ParameterError
from oceanboat.scene.model import apply_overrides, default_scene
from oceanboat.scene.params import parse_count

#: Tiny scene of the output tests (48×27 pixels).
TINY = {"render.width": 48, "render.height": 27}


def test_identical_images_have_zero_error_and_unit_ssim(rng):
    image = rng.uniform(0.0, 0.3, (27, 48, 3))
    masks = {"all": np.ones((27, 48), bool)}
    m = cmp.image_metrics(image, image, masks)["all"]
    assert m["rmse"] == 0.0 and m["mae"] == 0.0 and m["relmse"] == 0.0
    assert m["ssim"] == pytest.approx(1.0, abs=1e-12)
    assert m["flip"] == pytest.approx(0.0, abs=1e-6)


def test_known_offset_gives_known_rmse_mae_and_relmse(rng):
    reference = rng.uniform(0.0, 1.0, (20, 30, 3))
    test = reference + 0.25
    assert cmp.rmse(test, reference) == pytest.approx(0.25)
    assert cmp.mae(test, reference) == pytest.approx(0.25)
    expected = np.mean(0.0625 / (reference ** 2 + cmp.RELMSE_EPSILON))
    assert cmp.relative_mse(test, reference) == pytest.approx(expected)
    mask = np.zeros((20, 30), bool)
    mask[:5] = True
    test2 = reference.copy()
    test2[:5] += 1.0  # error only inside the mask
    assert cmp.rmse(test2, reference, mask) == pytest.approx(1.0)
    assert cmp.rmse(test2, reference, ~mask) == 0.0


def test_ssim_falls_and_flip_rises_with_noise(rng):
    image = np.clip(rng.uniform(0.2, 0.8, (32, 32, 3)), 0, 1)
    noisy = np.clip(image + rng.normal(0, 0.2, image.shape), 0, 1)
    assert cmp.ssim_map(noisy, image).mean() < 0.9
    assert cmp.flip_map(noisy, image).mean() > 0.05


@pytest.mark.parametrize("spp_a, spp_b", [(8, 8), (4, 12)])
def test_reference_noise_estimator_recovers_the_true_noise(rng, spp_a, spp_b):
    """Halves of per-sample σ: the full reference's noise RMSE is σ/sqrt(n_a + n_b)."""
    sigma, shape = 0.5, (64, 64, 3)
    truth = np.full(shape, 1.0)
    a = truth + rng.normal(0, sigma / math.sqrt(spp_a), shape)
    b = truth + rng.normal(0, sigma / math.sqrt(spp_b), shape)
    noise = cmp.reference_noise(a, b, spp_a, spp_b, {"all": np.ones(shape[:2], bool)})
    assert noise["all"]["rmse"] == pytest.approx(sigma / math.sqrt(spp_a + spp_b), rel=0.03)
    assert noise["all"]["mae"] == pytest.approx(
        sigma / math.sqrt(spp_a + spp_b) * math.sqrt(2 / math.pi), rel=0.03)


@pytest.mark.parametrize("text, parameter", [("0", "--spp"), ("1.5", "--spp"), ("x", "--ref-spp"),
                                             ("1", "--ref-spp"), ("true", "--spp")])
def test_bad_counts_name_the_option(text, parameter):
    low, high = cmp.SPP_RANGE if parameter == "--spp" else cmp.REF_SPP_RANGE
    with pytest.raises(ParameterError) as error:
        parse_count(text, parameter, low, high)
    assert error.value.parameter == parameter


@pytest.fixture(scope="module")
def tiny_comparison(mi, tmp_path_factory):
    out = tmp_path_factory.mktemp("cmp")
    result = cmp.compare(apply_overrides(default_scene(), TINY), out, spp=4, ref_spp=8)
    return out, result


def test_compare_writes_well_formed_outputs(tiny_comparison):
    from PIL import Image

    from oceanboat.rendering.outputs import read_exr

    out, result = tiny_comparison
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["scene"]["ref_spp"] == 8 and metrics["scene"]["spp"] == 4
    for group in ("whitted", "consistent"):
        for region in cmp.REGIONS:
            values = metrics[group][region]
            for key in ("rmse", "relmse", "mae", "rmse_display", "ssim", "flip", "rmse_excess"):
                if region == "all":
                    assert math.isfinite(values[key]), (group, region, key)
    assert metrics["whitted"]["all"]["pixels"] == 48 * 27
    assert sum(metrics["whitted"][r]["pixels"] for r in ("boat", "water", "sky")) == 48 * 27
    for region in ("boat", "water", "sky"):
        assert metrics["whitted"][region]["pixels"] > 0
    for name in ("rmse", "ssim_halves", "flip_halves"):
        assert math.isfinite(metrics["reference_noise"]["all"][name])
    assert Image.open(out / "side_by_side.png").size == (3 * 48, 27)
    for name in ("difference.png", "flip.png", "difference_consistent.png"):
        with Image.open(out / name) as image:
            assert image.size[0] > 48 and image.size[1] > 27  # figure with a colour bar
    for name in ("whitted.exr", "consistent.exr", "reference.exr"):
        channels, _ = read_exr(out / name)
        assert channels["RGB"].shape == (27, 48, 3)
        assert np.all(np.isfinite(channels["RGB"]))
    assert "boat.Y" in read_exr(out / "whitted.exr")[0]
    report = (out / "report.md").read_text()
    assert "side_by_side.png" in report and "reference's own noise" in report
    assert not list(out.glob(".*"))  # no temporary files left


#: Waters whose lobes are Dirac deltas, the same under both integrators: the original's noise
#: water and the spectral sea with its roughness off. (With the roughness on, Whitted's
#: mirror ray sees the sky where path blurs it over the microfacet lobe: a difference by design.)
DIRAC_WATERS = [{"water.model": "noise", "water.noise_roughness": False},
                {"water.model": "spectral", "water.roughness": False}]


@pytest.mark.parametrize("water", DIRAC_WATERS, ids=["noise", "spectral"])
def test_consistent_whitted_matches_path_on_water_and_sky(mi, water):
    """Consistent Whitted vs path on a small scene where they should agree: water and sky.

    The boat is left out of the view (placed behind the camera): its diffuse
    surfaces get sky light under path only (by design). On the water (Fresnel
    Dirac lobes, the same in both) and the sky the image means agree within
    four standard errors of the two images plus 0.5 % (the tolerance style of
    tests/plugins/test_whitted.py).
    """
    from oceanboat.rendering.renderer import Renderer

    scene = apply_overrides(default_scene(), {
        "render.width": 64, "render.height": 36, "boat.position": [0.0, 200.0],
        "render.consistent": True, "render.aovs": True, "atmosphere.aerial_perspective": False,
        **water})
    whitted = Renderer(scene).render(spp=16)
    path = Renderer(scene.replace("render.integrator", "path").replace("render.aovs", False))
    half_a = path.render(seed=11, spp=32).image
    half_b = path.render(seed=12, spp=32).image
    reference = (half_a + half_b) / 2
    masks = cmp.region_masks(scene, whitted.layers, mi)
    assert masks["boat"].sum() == 0
    shown_w = cmp.outputs.display_rgb(whitted.image) @ cmp.LUMINANCE
    shown_r = cmp.outputs.display_rgb(reference) @ cmp.LUMINANCE
    spread = (cmp.outputs.display_rgb(half_a) - cmp.outputs.display_rgb(half_b)) @ cmp.LUMINANCE
    for region in ("water", "sky"):
        m = masks[region]
        assert m.sum() > 200
        # standard error of the reference mean from its halves, doubled for Whitted's own noise
        err = 2.0 * spread[m].std() / 2.0 / math.sqrt(m.sum())
        assert abs(shown_w[m].mean() - shown_r[m].mean()) <= 4 * err + 5e-3 * shown_r[m].mean()
