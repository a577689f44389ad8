"""Animations (oceanboat.jobs.animation): poses, resumable frame files, renders, videos, the CLI.

The rendering tests use tiny frames (32×18 px, 2 spp) so the file stays
under a minute; the kill-and-resume test runs the real command in a
subprocess and kills it with SIGKILL.
"""

from __future__ import annotations

import dataclasses
import datetime as dt
import math
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from PIL import Image

from oceanboat.jobs.animation import animate, frame_poses, frame_scene
from oceanboat.jobs.frames import (
    complete_frames,
    frame_digits,
    frame_path,
    is_complete_frame,
    pending_frames,
    remove_stale_temporaries,
    write_frame,
)
from oceanboat.jobs.video import write_video
from oceanboat.scene.errors import OceanboatError, ParameterError
from oceanboat.scene.model import Animation, Boat, Camera, Scene, Sun, Water, Wind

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


# --------------------------------------------------------- frame scenes

def test_frame_scene_applies_only_the_pose():
    start = dt.datetime(2024, 6, 21, 12, 0, tzinfo=dt.UTC)
    s = scene(sun=Sun(datetime=start), wind=Wind(speed=6.0, direction=0.0),
              boat=Boat(heading=90.0),
              camera=Camera(position=(-10.0, 3.0, 0.0), target=(0.0, 1.0, 0.0), follow_boat=True),
              water=Water(time=5.0), animation=Animation(frames=3, dt=2.0, sun_moves=True))
    pose = frame_poses(s)[2]
    f = frame_scene(s, pose, draft=0.25)
    assert f.boat.position == pose.boat.position_xz and f.boat.draft == 0.25
    assert f.water.time == 9.0
    assert f.sun.datetime == start + dt.timedelta(seconds=4)
    assert f.camera.position == pose.camera_position and f.camera.target == pose.camera_target
    # Everything else is the animation scene's.
    assert dataclasses.replace(f, boat=s.boat, water=s.water, sun=s.sun, camera=s.camera) == s
    assert f.boat.length == s.boat.length and f.camera.fov == s.camera.fov


# --------------------------------------------------- renders and videos

TINY = {"render.width": 32, "render.height": 18, "render.spp": 2, "animation.dt": 0.5}


def tiny_scene(**overrides):
    from oceanboat.scene.model import apply_overrides, default_scene

    return apply_overrides(default_scene(), {**TINY, **overrides})


def pixels(path):
    with Image.open(path) as image:
        return np.asarray(image.convert("RGB"), dtype=np.int16)


def test_update_gives_the_image_of_a_fresh_renderer(mi):
    # What Renderer.update changes (boat, water time, moving sun, following
    # camera) must be all that differs: frame 3 reached by updates equals frame
    # 3 loaded directly. This is what makes resumed frames match.
    from oceanboat.rendering.renderer import Renderer

    s = tiny_scene(**{"animation.frames": 4, "animation.sun_moves": True,
                      "animation.dt": 60.0, "camera.follow_boat": True})
    scenes = [frame_scene(s, pose) for pose in frame_poses(s)]
    renderer = Renderer(scenes[0])
    first = renderer.render().image
    for later in scenes[1:]:
        renderer.update(later)
    updated = renderer.render().image
    fresh = Renderer(scenes[3]).render().image
    assert np.abs(updated - fresh).max() <= 1e-5 * max(1.0, float(fresh.max()))
    assert np.abs(updated - first).max() > 1e-3  # and the frames do differ


def test_later_frames_reuse_one_render_kernel(mi):
    # Frames 2..N of the spectral sea (waves, boat pose, foam, wake) must launch the render
    # kernel the first update compiled: a value baked in as a literal, or a buffer whose
    # alignment changes from frame to frame (oceanboat.rendering.jit_buffers), gives a new kernel and a
    # compile at every frame (measured before the fix: 4 distinct kernels in 5 frames).
    import drjit as dr

    from oceanboat.rendering.renderer import Renderer

    s = tiny_scene(**{"animation.frames": 5, "animation.dt": 0.5})
    assert s.water.model == "spectral" and s.water.wake
    scenes = [frame_scene(s, pose) for pose in frame_poses(s)]
    renderer = Renderer(scenes[0])
    renderer.render()
    renderer.update(scenes[1])
    renderer.render()
    dr.set_flag(dr.JitFlag.KernelHistory, True)
    try:
        dr.kernel_history()  # clear
        for later in scenes[2:]:
            renderer.update(later)
            renderer.render()
        history = dr.kernel_history()
    finally:
        dr.set_flag(dr.JitFlag.KernelHistory, False)
    render_kernels = [k for k in history if k.get("operation_count", 0) >= 1000]
    assert len(render_kernels) == 3
    assert len({k["hash"] for k in render_kernels}) == 1
    assert all(k.get("cache_hit") for k in render_kernels)


def test_jit_buffers_are_64_byte_aligned_copies():
    from oceanboat.rendering.jit_buffers import ALIGNMENT, aligned

    for offset in range(4):  # numpy's own buffers start at 16-byte boundaries
        values = np.arange(40, dtype=np.float32)[offset:offset + 36].reshape(3, 3, 4)
        result = aligned(values)
        assert result.ctypes.data % ALIGNMENT == 0
        assert result.flags.c_contiguous and result.dtype == values.dtype
        np.testing.assert_array_equal(result, values)


def test_animate_gif_and_odd_sized_mp4_then_resume_only_assembles(mi, tmp_path):
    import imageio_ffmpeg

    s = tiny_scene(**{"render.width": 33, "render.height": 19, "animation.frames": 4})
    result = animate(s, tmp_path / "frames", video=tmp_path / "anim.gif", progress=False)
    assert result.rendered == [0, 1, 2, 3] and result.kept == []
    assert [t.index for t in result.timings] == [0, 1, 2, 3]
    assert complete_frames(tmp_path / "frames", 4, (33, 19)) == [0, 1, 2, 3]
    with Image.open(tmp_path / "anim.gif") as gif:
        assert gif.format == "GIF" and gif.size == (33, 19) and gif.n_frames == 4
    # H.264 needs an even size: padded by one repeated row and column.
    mp4 = write_video(result.frames, tmp_path / "anim.mp4", fps=24)
    count, _ = imageio_ffmpeg.count_frames_and_secs(str(mp4))
    reader = imageio_ffmpeg.read_frames(str(mp4))
    meta = next(reader)
    reader.close()
    assert count == 4 and tuple(meta["size"]) == (34, 20)
    # Resume with everything complete: nothing rendered, the video rebuilt.
    (tmp_path / "anim.gif").unlink()
    again = animate(s, tmp_path / "frames", video=tmp_path / "anim.gif", resume=True,
                    progress=False)
    assert again.rendered == [] and again.kept == [0, 1, 2, 3] and again.timings == []
    assert (tmp_path / "anim.gif").is_file()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["anim.gif", "anim.mp4", "frames"]


def test_write_video_refuses_missing_frames_and_bad_paths(tmp_path):
    save(tmp_path / "a.png")
    with pytest.raises(OceanboatError) as caught:
        write_video([tmp_path / "a.png", tmp_path / "missing.png"], tmp_path / "v.gif", fps=10)
    assert caught.value.key == "video_failed"
    with pytest.raises(ParameterError) as caught:
        write_video([tmp_path / "a.png"], tmp_path / "v.avi", fps=10)
    assert caught.value.parameter == "--video"
    with pytest.raises(ParameterError) as caught:
        write_video([tmp_path / "a.png"], tmp_path / "v.gif", fps=60)
    assert caught.value.parameter == "animation.fps"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.png"]


# ---------------------------------------------------------- the command

SETS = [arg for key, value in TINY.items() if key != "animation.dt"
        for arg in ("--set", f"{key}={value}")]


def command(*args):
    return [sys.executable, "-m", "oceanboat", "animate", *SETS, "--dt", "0.5", *args]


def test_cli_writes_n_frames_and_the_mp4(tmp_path):
    import imageio_ffmpeg

    out = tmp_path / "frames"
    done = subprocess.run(command("--frames", "6", "-o", str(out), "--video",
                                  str(tmp_path / "anim.mp4")),
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert complete_frames(out, 6, (32, 18)) == list(range(6))
    assert sorted(p.name for p in out.iterdir()) == ["animation.json", *(f"frame_{i:04d}.png" for i in range(6))]
    count, _ = imageio_ffmpeg.count_frames_and_secs(str(tmp_path / "anim.mp4"))
    assert count == 6
    assert "6 frame(s) rendered" in done.stdout


def test_kill_then_resume_finishes_without_touching_complete_frames(mi, tmp_path):
    n = 8
    out = tmp_path / "frames"
    run = subprocess.Popen(command("--frames", str(n), "-o", str(out)),
                           stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and run.poll() is None:
        if out.is_dir() and len(list(out.glob("frame_*.png"))) >= 3:
            break
        time.sleep(0.005)
    assert run.poll() is None, "the run ended before it could be killed"
    os.kill(run.pid, signal.SIGKILL)
    run.wait()
    run.stderr.close()
    done_before = complete_frames(out, n, (32, 18))
    assert 3 <= len(done_before) < n
    before = {i: (frame_path(out, i).read_bytes(), frame_path(out, i).stat().st_mtime_ns)
              for i in done_before}

    time.sleep(0.05)  # so a rewritten frame would get a later time stamp
    resumed = subprocess.run(command("--frames", str(n), "-o", str(out), "--resume"),
                             capture_output=True, text=True, timeout=120)
    assert resumed.returncode == 0, resumed.stderr
    assert f"{n - len(done_before)} frame(s) rendered, {len(done_before)} already" in resumed.stdout
    assert complete_frames(out, n, (32, 18)) == list(range(n))
    assert sorted(p.name for p in out.iterdir()) == ["animation.json", *(f"frame_{i:04d}.png" for i in range(n))]
    for i, (data, mtime) in before.items():
        assert frame_path(out, i).read_bytes() == data
        assert frame_path(out, i).stat().st_mtime_ns == mtime
    # The finished sequence is the one an uninterrupted run renders.
    reference = animate(tiny_scene(**{"animation.frames": n}), tmp_path / "ref", progress=False)
    for i in range(n):
        assert np.abs(pixels(frame_path(out, i)) - pixels(reference.frames[i])).max() <= 1


@pytest.mark.parametrize("option, value, parameter", [
    ("--frames", "0", "animation.frames"), ("--frames", "-1", "animation.frames"),
    ("--frames", "1.5", "animation.frames"), ("--frames", "nan", "animation.frames"),
    ("--frames", "x", "animation.frames"), ("--dt", "0", "animation.dt"),
    ("--dt", "-1", "animation.dt"), ("--dt", "nan", "animation.dt"), ("--dt", "x", "animation.dt"),
    ("--fps", "0", "animation.fps"),
])
def test_cli_bad_values_exit_2_and_write_nothing(tmp_path, capsys, option, value, parameter):
    from oceanboat.cli import main

    out = tmp_path / "frames"
    args = ["animate", "--frames", "2", option, value, "-o", str(out),
            "--video", str(tmp_path / "v.mp4")]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert parameter in err and "Traceback" not in err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("video", ["v.avi", "v.png"])
def test_cli_bad_video_suffix_exit_2(tmp_path, capsys, video):
    from oceanboat.cli import main

    assert main(["animate", "--frames", "2", "-o", str(tmp_path / "f"),
                 "--video", str(tmp_path / video)]) == 2
    assert "--video" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_cli_refuses_a_folder_with_frames_without_resume(tmp_path, capsys):
    from oceanboat.cli import main

    save(frame_path(tmp_path, 0), size=(32, 18))
    data = frame_path(tmp_path, 0).read_bytes()
    assert main(["animate", *SETS, "--frames", "3", "-o", str(tmp_path)]) == 2
    assert "--resume" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["frame_0000.png"]
    assert frame_path(tmp_path, 0).read_bytes() == data


def test_a_boat_sailing_out_of_range_is_refused_before_anything_is_written(tmp_path):
    # 2.85 m/s for 9 days: ~2200 km, past boat.position's ±100 km.
    s = tiny_scene(**{"wind.direction": 0.0, "boat.heading": 90.0, "animation.frames": 10,
                      "animation.dt": 86400.0})
    with pytest.raises(ParameterError) as caught:
        animate(s, tmp_path / "frames", progress=False)
    assert caught.value.parameter == "boat.position"
    assert list(tmp_path.iterdir()) == []
