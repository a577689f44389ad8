"""The film: AgX and the standard view, automatic exposure, EXR linear.

References: AgX's published definition (Troy Sobotka's AgX; Blender 4's
``AgXBasesRGB.py`` by Eary Chow): log2 encoding over −10 … +6.5 EV around
middle grey 0.18, a sigmoid through (10/16.5, 0.18^(1/2.4)) with slope 2.4
that meets (0, 0) and (1, 1), so middle grey stays 0.18 on the display; and
Reinhard et al. 2002 (key 0.18 for the log-average luminance).
"""

from __future__ import annotations

import colorsys
import math

import numpy as np
import pytest

from oceanboat.rendering import film, outputs
from oceanboat.rendering.renderer import RenderResult
from oceanboat.scene.model import apply_overrides, default_scene

#: An orange (a low sun on a sail), linear Rec. 709.
ORANGE = np.array([1.0, 0.35, 0.05])


def _hue_deg(rgb) -> float:
    return colorsys.rgb_to_hsv(*outputs.srgb_encode(np.asarray(rgb, dtype=float)))[0] * 360.0


def test_sigmoid_meets_its_end_points_and_pivot():
    y = film.agx_sigmoid(np.array([0.0, 10.0 / 16.5, 1.0]))
    np.testing.assert_allclose(y, [0.0, 0.18 ** (1 / 2.4), 1.0], atol=1e-12)
    x = np.linspace(0, 1, 1001)
    assert np.all(np.diff(film.agx_sigmoid(x)) > 0)


def test_middle_grey_stays_middle_grey():
    np.testing.assert_allclose(film.agx(np.full(3, 0.18)), 0.18, rtol=1e-3)


@pytest.mark.parametrize("stops", [-4, -2, 0, 1, 2, 3, 4])
def test_an_orange_stays_orange_and_never_clips_below_the_shoulder(stops):
    """Up to 4 stops over middle grey: hue within 5°, every channel under 255."""
    c = ORANGE * 0.18 / (ORANGE @ film.LUMINANCE) * 2.0 ** stops
    shown = film.agx(c)
    assert _hue_deg(shown) == pytest.approx(_hue_deg(ORANGE), abs=5.0)
    assert np.all(np.round(outputs.srgb_encode(shown) * 255) < 255)
    assert shown[0] > shown[1] > shown[2]


def test_the_standard_curve_turns_a_bright_orange_yellow():
    """Why AgX: the standard curve clips red first, so the hue moves toward yellow."""
    c = ORANGE * 2.0
    standard = outputs.display_rgb(c / math.pi)
    assert _hue_deg(standard) - _hue_deg(ORANGE) > 8.0
    assert abs(_hue_deg(film.agx(c)) - _hue_deg(ORANGE)) < 5.0


def test_standard_view_is_the_first_waves_curve(rng):
    radiance = rng.uniform(0, 2, size=(8, 9, 3)).astype(np.float32)
    shown = outputs.display_rgb(radiance, 0.5)
    table = outputs._srgb8_table()
    expected = table[np.rint(shown * np.float32(outputs.LUT_SIZE - 1)).astype(np.int32)]
    np.testing.assert_array_equal(outputs.to_srgb8(radiance, 0.5), expected)
    np.testing.assert_array_equal(outputs.to_srgb8(radiance, 0.5, "standard"), expected)


def test_auto_exposure_puts_the_log_average_at_middle_grey():
    luminance = 0.003  # kW m⁻² sr⁻¹
    image = np.full((4, 5, 3), luminance)
    ev = film.auto_exposure(image)
    assert math.pi * luminance * 2 ** ev == pytest.approx(0.18, rel=1e-3)
    # Twice as bright: one stop less.
    assert film.auto_exposure(2 * image) == pytest.approx(ev - 1, abs=1e-3)
    assert film.auto_exposure(np.zeros((2, 2, 3))) == pytest.approx(math.log2(0.18 / 1e-6))


def test_exr_stays_linear_and_png_follows_the_view(tmp_path):
    scene = apply_overrides(default_scene(), {"render.view": "agx", "render.auto_exposure": True,
                                              "render.width": 5, "render.height": 4})
    image = np.linspace(0.0, 1.0, 60, dtype=np.float32).reshape(4, 5, 3)
    result = RenderResult(image, {}, scene)
    channels, _ = outputs.read_exr(result.save(tmp_path / "a.exr"))
    np.testing.assert_array_equal(channels["RGB"], image)
    exposure, view = result.display()
    assert view == "agx" and exposure == pytest.approx(film.auto_exposure(image))
    from PIL import Image

    png = np.asarray(Image.open(result.save(tmp_path / "a.png")))
    np.testing.assert_array_equal(png, outputs.to_srgb8(image, exposure, "agx"))
