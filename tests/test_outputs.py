"""Image outputs: sRGB encoding, atomic writes, EXR channels and metadata."""

from __future__ import annotations

import numpy as np
import pytest

from oceanboat.rendering import outputs
from oceanboat.scene.errors import ParameterError


def test_srgb_transfer_function_reference_values():
    # IEC 61966-2-1: linear 0.0031308 → 0.04045; 0.5 → 0.7353569; 1 → 1.
    values = outputs.srgb_encode(np.array([0.0, 0.0031308, 0.5, 1.0]))
    np.testing.assert_allclose(values, [0.0, 0.04045, 0.7353569, 1.0], atol=2e-5)


def test_display_is_monotonic_and_bounded():
    x = np.linspace(0.0, 1e4, 10001)[:, None]
    shown = outputs.display_rgb(x / np.pi)
    assert np.all(np.diff(shown[:, 0]) >= 0.0) and shown.max() <= 1.0
    # Below the knee the scale is exactly π · 2^EV.
    assert outputs.display_rgb(np.array([0.1 / np.pi]), exposure=1.0)[0] == pytest.approx(0.2)


def test_png_and_exr_round_trip(tmp_path):
    from PIL import Image

    radiance = np.random.default_rng(1).random((6, 10, 3)).astype(np.float32) * 0.2
    outputs.save_png(tmp_path / "a.png", radiance)
    with Image.open(tmp_path / "a.png") as image:
        assert image.size == (10, 6) and image.mode == "RGB"
    layers = {"depth.Y": np.full((6, 10), 3.5), "boat.Y": np.zeros((6, 10))}
    outputs.save_exr(tmp_path / "a.exr", radiance, layers, {"oceanboat_scene": {"k": 1}})
    channels, header = outputs.read_exr(tmp_path / "a.exr")
    np.testing.assert_array_equal(channels["RGB"], radiance)
    assert channels["depth.Y"][0, 0] == 3.5 and header["oceanboat_scene"] == '{"k": 1}'


def test_failed_write_keeps_the_old_file_and_leaves_no_temporary(tmp_path):
    target = tmp_path / "out.png"
    target.write_bytes(b"old")

    def broken(path):
        path.write_bytes(b"half")
        raise RuntimeError("disk full")

    with pytest.raises(RuntimeError):
        outputs.atomic_write(target, broken)
    assert target.read_bytes() == b"old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.png"]


def test_written_files_get_the_umask_mode_not_0600(tmp_path):
    import os

    umask = os.umask(0o022)
    try:
        outputs.atomic_write_bytes(tmp_path / "a.bin", b"x")
    finally:
        os.umask(umask)
    assert (tmp_path / "a.bin").stat().st_mode & 0o777 == 0o644


def test_image_suffix_is_checked():
    with pytest.raises(ParameterError, match=r"\.png, \.exr"):
        outputs.check_image_path("picture.jpg")
