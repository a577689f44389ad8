"""Animations without a renderer (oceanboat.animate): poses and resumable frame files."""

from __future__ import annotations

import dataclasses
import datetime as dt
import math

import numpy as np
import pytest
from PIL import Image

from oceanboat.animate import (
    complete_frames,
    frame_digits,
    frame_path,
    frame_poses,
    is_complete_frame,
    pending_frames,
    remove_stale_temporaries,
    write_frame,
)
from oceanboat.errors import OceanboatError
from oceanboat.scene import Animation, Boat, Camera, Scene, Sun, Water, Wind

SIZE = (16, 12)  # (width, height) of the test frames


def scene(**groups):
    """A Scene built from group dataclasses directly (no file, no cross checks)."""
    return dataclasses.replace(Scene(), **groups)


def save(path, size=SIZE, value=128):
    Image.fromarray(np.full((size[1], size[0], 3), value, np.uint8), "RGB").save(path, "PNG")


# ----------------------------------------------------------------- poses

def test_poses_seed_downwind():
    # Seed model, wind 4 m/s from north, heading south: 4 m/s toward −x; dt 0.5 s.
    s = scene(wind=Wind(speed=4.0, direction=0.0),
              boat=Boat(heading=180.0, position=(1.0, 2.0)),
              animation=Animation(frames=5, dt=0.5, motion="seed"))
    poses = frame_poses(s)
    assert [p.index for p in poses] == [0, 1, 2, 3, 4]
    assert [p.time_s for p in poses] == [0.0, 0.5, 1.0, 1.5, 2.0]
    assert poses[0].boat.position_xz == (1.0, 2.0)
    assert poses[4].boat.position_xz[0] == pytest.approx(1.0 - 4.0 * 2.0)
    assert poses[4].boat.position_xz[1] == pytest.approx(2.0, abs=1e-12)
    assert poses[4].boat.boom_angle_deg == pytest.approx(80.0)


def test_poses_water_and_fixed_sun_and_camera():
    s = scene(water=Water(time=10.0), animation=Animation(frames=3, dt=2.0))
    poses = frame_poses(s)
    assert [p.water_time_s for p in poses] == [10.0, 12.0, 14.0]
    assert all(p.sun_datetime == s.sun.datetime for p in poses)
    assert all(p.camera_position == tuple(s.camera.position) for p in poses)
    assert all(p.camera_target is None for p in poses)


def test_poses_sun_moves():
    start = dt.datetime(2024, 6, 21, 12, 0, tzinfo=dt.timezone(dt.timedelta(hours=2)))
    s = scene(sun=Sun(datetime=start), animation=Animation(frames=3, dt=90.0, sun_moves=True))
    times = [p.sun_datetime for p in frame_poses(s)]
    assert times == [start, start + dt.timedelta(minutes=1.5), start + dt.timedelta(minutes=3)]


def test_poses_camera_follows_boat():
    # Beam reach east in a north wind; the camera and its target move with the boat.
    s = scene(wind=Wind(speed=6.0, direction=0.0), boat=Boat(heading=90.0),
              camera=Camera(position=(-10.0, 3.0, 0.0), target=(0.0, 1.0, 0.0),
                            follow_boat=True),
              animation=Animation(frames=4, dt=1.0))
    poses = frame_poses(s)
    for p in poses:
        bx, bz = p.boat.position_xz
        assert p.camera_position == pytest.approx((-10.0 + bx, 3.0, bz))
        assert p.camera_target == pytest.approx((bx, 1.0, bz))
    assert poses[-1].boat.position_xz[1] > 0.0  # it did move east (+z)


def test_poses_deterministic_and_polar_default():
    s = scene(animation=Animation(frames=6, dt=0.25))
    first, second = frame_poses(s), frame_poses(s)
    assert first == second
    speed = first[0].boat.speed_mps
    assert 0.0 < speed <= 2.43 * math.sqrt(s.boat.length) * 1852 / 3600


# ---------------------------------------------------------- frame names

@pytest.mark.parametrize("n, digits", [(1, 4), (10, 4), (10000, 4), (10001, 5), (123456, 6)])
def test_frame_digits(n, digits):
    assert frame_digits(n) == digits


def test_frame_path(tmp_path):
    assert frame_path(tmp_path, 1) == tmp_path / "frame_0001.png"
    assert frame_path(tmp_path, 12, ext=".exr", digits=5) == tmp_path / "frame_00012.exr"
    with pytest.raises(ValueError):
        frame_path(tmp_path, -1)


# ------------------------------------------------------ complete frames

def test_complete_frames_detects_bad_files(tmp_path):
    n = 6
    save(frame_path(tmp_path, 0))
    save(frame_path(tmp_path, 1))
    save(frame_path(tmp_path, 2), size=(8, 8))                     # wrong size
    good = frame_path(tmp_path, 1).read_bytes()
    frame_path(tmp_path, 3).write_bytes(good[: len(good) // 2])    # truncated (killed)
    damaged = bytearray(good)
    damaged[len(good) // 2] ^= 0xFF                                # bad checksum
    frame_path(tmp_path, 4).write_bytes(bytes(damaged))
    Image.new("RGB", SIZE).save(frame_path(tmp_path, 5), "JPEG")   # not a PNG
    assert complete_frames(tmp_path, n, SIZE) == [0, 1]
    assert not is_complete_frame(tmp_path / "frame_0009.png", SIZE)


def test_pending_frames_resume(tmp_path):
    for i in (0, 2):
        save(frame_path(tmp_path, i))
    assert pending_frames(tmp_path, 4, SIZE, resume=True) == [1, 3]
    with pytest.raises(OceanboatError) as caught:
        pending_frames(tmp_path, 4, SIZE, resume=False)
    assert caught.value.key == "frames_exist"
    assert pending_frames(tmp_path, 4, SIZE, resume=False, overwrite=True) == [0, 1, 2, 3]
    assert pending_frames(tmp_path / "new", 4, SIZE, resume=False) == [0, 1, 2, 3]


def test_remove_stale_temporaries(tmp_path):
    stale = tmp_path / ".frame_0003.png.k2j4h1.png"
    stale.write_bytes(b"half a png")
    keep = [tmp_path / "frame_0003.png", tmp_path / ".hidden_user_file.png",
            tmp_path / "notes.txt"]
    for path in keep:
        path.write_bytes(b"x")
    assert remove_stale_temporaries(tmp_path) == [stale]
    assert not stale.exists()
    assert all(path.exists() for path in keep)
    assert remove_stale_temporaries(tmp_path / "absent") == []


def test_write_frame_is_complete_and_leaves_no_temporary(tmp_path):
    radiance = np.full((SIZE[1], SIZE[0], 3), 0.1, np.float32)
    path = write_frame(tmp_path, 2, 10, radiance)
    assert path == tmp_path / "frame_0002.png"
    assert is_complete_frame(path, SIZE)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["frame_0002.png"]
    assert complete_frames(tmp_path, 10, SIZE) == [2]
