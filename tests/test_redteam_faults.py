"""The red-team suite, part two: real subprocesses, faults, the Python API (issue 16).

See ``tests/test_redteam.py`` for the promise. Here: a sample of bad inputs
through ``python -m oceanboat`` (exit status and no traceback from a fresh
interpreter), a full disk (a file size limit), Ctrl-C and SIGTERM, locks,
resume, the all-or-nothing export, metadata without paths, cameras looking
straight up or down, and the same errors from the Python API.
"""

from __future__ import annotations

import contextlib
import json
import os
import resource
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from oceanboat.scene.errors import OceanboatError, ParameterError
from oceanboat.scene.model import apply_overrides, default_scene


def snapshot(folder: Path) -> dict:
    """Every file under ``folder`` with its size, time stamp and bytes (hidden ones too)."""
    if not folder.exists():
        return {}
    return {str(p.relative_to(folder)): (p.stat().st_size, p.stat().st_mtime_ns, p.read_bytes())
            if p.is_file() else "folder" for p in sorted(folder.rglob("*"))}

TINY = ["--set", "render.width=16", "--set", "render.height=9", "--set", "render.spp=1"]
SMALL = {"render.width": 32, "render.height": 18, "render.spp": 2}


def run_cli(*args, cwd=None, env=None, limit_bytes=None, timeout=300):
    def limit():
        if limit_bytes is not None:  # a "full disk": writes past it fail with EFBIG
            signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
            resource.setrlimit(resource.RLIMIT_FSIZE, (limit_bytes, limit_bytes))

    return subprocess.run([sys.executable, "-m", "oceanboat", *args], capture_output=True,
                          text=True, cwd=cwd, env={**os.environ, **(env or {})},
                          preexec_fn=limit, timeout=timeout)


def assert_refused(result, needles, out: Path, before: dict) -> None:
    assert result.returncode == 2, result.stderr
    for needle in needles:
        assert needle in result.stderr, (needle, result.stderr)
    assert "Traceback" not in result.stderr
    assert snapshot(out) == before


@pytest.fixture
def out(tmp_path):
    folder = tmp_path / "out"
    folder.mkdir()
    (folder / "earlier.png").write_bytes(b"earlier work")
    return folder


# ---------------------------------------------- a sample, as real processes

@pytest.mark.parametrize("args, needles", [
    (["validate", "--set", "wind=1"], ["wind", "table"]),
    (["validate", "--set", "boat.headng=3"], ["boat.headng: unknown parameter"]),
    (["validate", "/dev/null"], ["not a regular file"]),
    (["validate", "--set", "wind.speed=5\nrender.width=0"], ["wind.speed", "one line"]),
    (["validate", "--set", "render.width=" + "[" * 3000 + "]" * 3000], ["render.width"]),
    (["animate", *TINY, "--set", "sun.datetime=9999-12-31T23:59:59+00:00", "--set",
      "animation.sun_moves=true", "--frames", "3", "--dt", "10", "-o", "OUT/a"], ["sun.datetime"]),
    (["render", "-o", "OUT"], ["--output"]),
    (["boat", "-o", "OUT"], ["--output"]),
    (["animate", "--frames", "2\nx=1", "-o", "OUT/f"], ["animation.frames"]),
    (["render", *TINY, "--set", "camera.up=[0, 0, 0]", "-o", "OUT/x.png"], ["camera.up"]),
])
def test_a_sample_in_real_processes(args, needles, out):
    args = [a.replace("OUT", str(out)) for a in args]
    before = snapshot(out)
    assert_refused(run_cli(*args), needles, out, before)


def test_language_from_the_language_variable(out):
    before = snapshot(out)
    result = run_cli("validate", "--set", "render.width=0",
                     env={"LANGUAGE": "ru", "LANG": "en_US.UTF-8", "LC_ALL": ""})
    assert_refused(result, ["введите целое число", "render.width"], out, before)


# ---------------------------------------------------------- a full disk

@pytest.mark.parametrize("command", ["boat", "validate", "render"])
def test_a_full_disk_is_a_clear_error_and_keeps_the_earlier_output(command, out):
    target = {"boat": out / "b.ply", "validate": out / "s.toml", "render": out / "x.png"}[command]
    target.write_bytes(b"earlier")
    args = {"boat": ["boat", "-o", str(target)],
            "validate": ["validate", "--save", str(target)],
            "render": ["render", *TINY, "-o", str(target)]}[command]
    before = snapshot(out)
    result = run_cli(*args, limit_bytes=64)
    assert_refused(result, ["cannot write", str(target)], out, before)


# ---------------------------------------------------------- signals

def _wait_until_caught(pid: int, number: int, timeout: float = 60.0) -> None:
    """Wait until process ``pid`` catches signal ``number`` (its handler is installed)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            status = Path(f"/proc/{pid}/status").read_text()
        except OSError:
            return
        caught = int(next(line.split()[1] for line in status.splitlines()
                          if line.startswith("SigCgt:")), 16)
        if caught >> (number - 1) & 1 and "oceanboat" in Path(f"/proc/{pid}/cmdline").read_text():
            return
        time.sleep(0.01)


@pytest.mark.parametrize("number, status", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_a_signal_during_a_render_exits_with_one_line_and_no_temporary(number, status, out):
    run = subprocess.Popen([sys.executable, "-m", "oceanboat", "render", *TINY, "-o",
                            str(out / "x.png")], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                           text=True)
    _wait_until_caught(run.pid, signal.SIGTERM)  # oceanboat's handlers: both are set together
    time.sleep(0.3)
    run.send_signal(number)
    _, err = run.communicate(timeout=120)
    if run.returncode == 0:
        pytest.skip("the render finished before the signal")
    assert run.returncode == status, err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert sorted(p.name for p in out.iterdir()) == ["earlier.png"]


# ---------------------------------------------------------- locks and resume

def test_a_lock_of_a_dead_run_does_not_block(tmp_path):
    from oceanboat.jobs.frames import FolderLock

    (tmp_path / ".oceanboat.lock").write_text("999999")  # left by a killed run: not locked
    with FolderLock(tmp_path) as lock:
        assert lock.path.read_text() == str(os.getpid())
    assert not (tmp_path / ".oceanboat.lock").exists()


#: A process id above Linux's largest (pid_max ≤ 2²²): never a running process.
DEAD_PID = 2**22 + 17


@pytest.mark.parametrize("name", ["big.exr", "vk.mp4", "frame_0003.png"])
def test_temporaries_of_killed_runs_are_removed_by_the_next_write(name, tmp_path):
    """A SIGKILL leaves ``.<name>.<pid>.<random><suffix>``: the next write of that file removes it."""
    from oceanboat.rendering.outputs import atomic_write_bytes

    suffix = Path(name).suffix
    stale = tmp_path / f".{name}.{DEAD_PID}.k3j2{suffix}"
    live = tmp_path / f".{name}.{os.getpid()}.q9w8{suffix}"   # another writer, still running
    unrelated = tmp_path / f".{name}.notes{suffix}"
    for path in (stale, live, unrelated):
        path.write_bytes(b"partial")
    atomic_write_bytes(tmp_path / name, b"complete")
    assert not stale.exists() and live.exists() and unrelated.exists()
    assert (tmp_path / name).read_bytes() == b"complete"


def test_ffmpeg_ends_when_its_parent_is_killed(tmp_path):
    """SIGKILL gives the parent no chance to end ffmpeg: the kernel does (PR_SET_PDEATHSIG).

    A second process holds ffmpeg's input pipe open (as a worker forked by the
    parent would), so ffmpeg sees no end of input: only the parent's death
    can stop it.
    """
    script = ("import subprocess, sys, time\n"
              "from pathlib import Path\n"
              "from oceanboat.jobs.video import _start_ffmpeg\n"
              "encoder = _start_ffmpeg(Path(sys.argv[1]), 32, 18, 24)\n"
              "holder = subprocess.Popen(['sleep', '60'], pass_fds=(encoder.stdin.fileno(),))\n"
              "print(encoder.pid, holder.pid, flush=True)\n"
              "time.sleep(120)\n")
    parent = subprocess.Popen([sys.executable, "-c", script, str(tmp_path / ".v.mp4.tmp.mp4")],
                              stdout=subprocess.PIPE, text=True)
    ffmpeg, holder = map(int, parent.stdout.readline().split())
    try:
        assert _alive(ffmpeg)
        parent.kill()
        parent.wait()
        deadline = time.monotonic() + 10
        while time.monotonic() < deadline and _alive(ffmpeg):
            time.sleep(0.05)
        assert not _alive(ffmpeg)
    finally:
        for pid in (holder, ffmpeg):
            with contextlib.suppress(OSError):
                os.kill(pid, signal.SIGKILL)


def _alive(pid: int) -> bool:
    """True while ``pid`` runs (a zombie waiting for its reaper counts as ended)."""
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[-1].split()[0]
    except OSError:
        return False
    return state != "Z"


def test_a_second_lock_is_refused(tmp_path):
    from oceanboat.jobs.frames import FolderLock

    with FolderLock(tmp_path), pytest.raises(OceanboatError) as caught, FolderLock(tmp_path):
        pass
    assert caught.value.key == "folder_locked"


@pytest.mark.parametrize("mode", ["RGBA", "L", "I;16", "P", "LA", "1"])
def test_frames_of_another_mode_are_not_complete(mode, tmp_path):
    from PIL import Image

    from oceanboat.jobs.frames import is_complete_frame

    path = tmp_path / "frame_0000.png"
    Image.new(mode, (16, 9)).save(path)
    assert not is_complete_frame(path, (16, 9))


def test_resume_refuses_a_changed_scene(tmp_path):
    from oceanboat.jobs.frames import pending_frames, scene_key, write_frame

    scene = apply_overrides(default_scene(), {**SMALL, "animation.frames": 3})
    write_frame(tmp_path, 0, 3, np.zeros((18, 32, 3), np.float32), key=scene_key(scene))
    assert pending_frames(tmp_path, 3, (32, 18), resume=True, key=scene_key(scene)) == [1, 2]
    other = scene.replace("wind.speed", 9.0)
    with pytest.raises(OceanboatError) as caught:
        pending_frames(tmp_path, 3, (32, 18), resume=True, key=scene_key(other))
    assert caught.value.key == "resume_other_scene"
    # More frames of the same animation are the same animation.
    assert scene_key(scene.replace("animation.frames", 9)) == scene_key(scene)


def test_resume_refuses_another_scene_even_before_its_first_frame(tmp_path):
    """A run killed before any frame was complete leaves its manifest: it still decides."""
    import json

    from oceanboat.jobs.frames import MANIFEST, pending_frames, scene_key, write_manifest

    scene = apply_overrides(default_scene(), {**SMALL, "animation.frames": 3})
    write_manifest(tmp_path, scene, scene_key(scene))
    manifest = json.loads((tmp_path / MANIFEST).read_text())
    assert manifest["seed"] == scene.render.seed and manifest["frames"] == 3
    assert manifest["scene"]["wind"]["speed"] == scene.wind.speed
    assert pending_frames(tmp_path, 3, (32, 18), resume=True, key=scene_key(scene)) == [0, 1, 2]
    other = scene.replace("render.seed", 5)
    with pytest.raises(OceanboatError) as caught:
        pending_frames(tmp_path, 3, (32, 18), resume=True, key=scene_key(other))
    assert caught.value.key == "resume_other_scene"


# ---------------------------------------------------------- export, metadata

def test_a_failed_export_leaves_the_earlier_one(mi, tmp_path, monkeypatch):
    from oceanboat.jobs import export

    scene = apply_overrides(default_scene(), SMALL)
    target = tmp_path / "stock"
    export.export_scene(scene, target)
    before = snapshot(target)

    def fail(*args, **kwargs):
        raise OceanboatError("output_dir", path="x", detail="injected fault")

    monkeypatch.setattr(export, "_water_xml", fail)
    with pytest.raises(OceanboatError):
        export.export_scene(scene.replace("wind.speed", 12.0), target)
    assert snapshot(target) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["stock"]  # no staging, no lock


def test_exr_metadata_holds_file_names_only(tmp_path, monkeypatch):
    from PIL import Image

    from oceanboat.rendering.outputs import read_exr
    from oceanboat.rendering.renderer import RenderResult

    secret = tmp_path / "home" / "alice" / "private"
    secret.mkdir(parents=True)
    Image.new("RGB", (4, 4)).save(secret / "hull.png")
    scene = default_scene().replace("boat.hull_texture", str(secret / "hull.png"))
    RenderResult(np.zeros((2, 2, 3), np.float32), {}, scene).save(tmp_path / "x.exr")
    _, header = read_exr(tmp_path / "x.exr")
    assert "alice" not in header["oceanboat_scene"]
    assert json.loads(header["oceanboat_scene"])["boat"]["hull_texture"] == "hull.png"


# ---------------------------------------------------------- cameras, sun

@pytest.mark.parametrize("overrides", [
    {"camera.direction": [0.0, -1.0, 0.0], "camera.position": [0.0, 30.0, 0.0]},  # a drone
    {"camera.direction": [0.0, 1.0, 0.0]},
    {"camera.direction": [1e-160, 0.0, 0.0]},
    {"camera.up": [0.0, 1e-160, 0.0]},
    {"camera.target": [-1.05, 2.5, 30.0 - 1e-12]},
])
def test_degenerate_but_valid_cameras_render(mi, overrides):
    from oceanboat.rendering.renderer import render

    result = render(apply_overrides(default_scene(), {**SMALL, **overrides}))
    assert result.nonfinite_pixels == 0
    assert np.isfinite(result.image).all() and result.image.max() > 0.0


@pytest.mark.parametrize("radius", [2.62e7, 5.1e10])  # the sun disc's angular radius 0.01° and 20°
def test_the_sun_size_range_renders_finite(mi, radius):
    from oceanboat.rendering.renderer import render

    scene = apply_overrides(default_scene(), {**SMALL, "sun.radius": radius,
                                              "render.integrator": "path"})
    assert render(scene).nonfinite_pixels == 0


# ---------------------------------------------------------- the Python API

@pytest.mark.parametrize("call", ["render", "animate", "export_scene", "Renderer", "compare"])
def test_the_api_refuses_none_with_a_type_error(call, tmp_path):
    import oceanboat

    function = getattr(oceanboat, call)
    with pytest.raises(TypeError, match="scene"):
        function(None) if call in ("render", "Renderer") else function(None, tmp_path / "x")
    assert list(tmp_path.iterdir()) == []


def test_renderer_arguments_and_refused_updates(mi):
    from oceanboat.rendering.renderer import Renderer

    scene = apply_overrides(default_scene(), SMALL)
    renderer = Renderer(scene)
    for kwargs, parameter in [({"spp": 0}, "spp"), ({"spp": -1}, "spp"), ({"spp": 1.5}, "spp"),
                              ({"seed": -1}, "seed"), ({"seed": "x"}, "seed"),
                              ({"spp": True}, "spp")]:
        with pytest.raises(ParameterError) as caught:
            renderer.render(**kwargs)
        assert caught.value.parameter == parameter
    assert renderer.render(spp=np.int64(1)).image.shape == (18, 32, 3)
    with pytest.raises(ParameterError) as caught:
        renderer.update(scene.replace("render.width", 40))
    assert caught.value.parameter == "render.width"  # the table's key, not its group
    assert renderer.scene is scene
    with pytest.raises(TypeError):
        renderer.update(None)
    assert renderer.scene is scene
    renderer.update(scene.replace("wind.speed", 7.0))  # a good update still works
    assert renderer.scene.wind.speed == 7.0


def test_numpy_values_are_accepted():
    scene = apply_overrides(default_scene(), {"render.width": np.int64(64),
                                              "wind.speed": np.float32(12.0),
                                              "camera.up": np.array([0.0, 1.0, 0.0]),
                                              "render.aovs": np.bool_(True)})
    assert scene.render.width == 64 and scene.wind.speed == 12.0 and scene.render.aovs is True
    assert type(scene.render.width) is int


def test_relative_set_paths_are_from_the_current_folder(tmp_path, monkeypatch):
    from PIL import Image

    from oceanboat.scene.model import load_scene

    (tmp_path / "scenes").mkdir()
    (tmp_path / "scenes" / "s.toml").write_text("[wind]\nspeed = 3\n")
    (tmp_path / "work").mkdir()
    Image.new("RGB", (4, 4)).save(tmp_path / "work" / "hull.png")
    monkeypatch.chdir(tmp_path / "work")
    scene = load_scene(tmp_path / "scenes" / "s.toml", {"boat.hull_texture": "hull.png"})
    assert scene.boat.hull_texture == str(tmp_path / "work" / "hull.png")


def test_language_variable_comes_first(monkeypatch):
    from oceanboat.scene.i18n import detect_language

    monkeypatch.setenv("LANGUAGE", "ru:en")
    monkeypatch.setenv("LANG", "en_US.UTF-8")
    assert detect_language() == "ru"
