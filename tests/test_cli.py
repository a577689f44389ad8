"""The ``oceanboat`` command: exit status, messages, languages, no clobbering."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from oceanboat.cli import main

SCENES = Path(__file__).resolve().parents[1] / "scenes"
TINY = ["--set", "render.width=48", "--set", "render.height=27", "--set", "render.spp=2"]


def run_cli(*args: str, env: dict | None = None) -> subprocess.CompletedProcess:
    """Run ``python -m oceanboat`` in a fresh interpreter (exit status, stderr)."""
    environment = {**os.environ, **(env or {})}
    return subprocess.run([sys.executable, "-m", "oceanboat", *args], capture_output=True,
                          text=True, env=environment, timeout=600)


@pytest.mark.parametrize("content, needle", [
    (b"[render\nwidth = 3", "is not valid TOML"),
    (bytes(range(256)) * 4, "is not UTF-8 text"),
    (b"[boat]\nlenght = 5\n", "did you mean boat.length"),
    (b"[wind]\nspeed = inf\n", "wind.speed = inf"),
    (b"[render]\nwidth = \"wide\"\n", "render.width"),
    (b"[boat]\nmodel = \"seed\"\nnose_length = 9.0\n", "boat.nose_length"),
])
def test_validate_bad_files_exit_2_without_traceback(tmp_path, capsys, content, needle):
    path = tmp_path / "bad.toml"
    path.write_bytes(content)
    assert main(["validate", str(path)]) == 2
    err = capsys.readouterr().err
    assert needle in err
    assert "Traceback" not in err


def test_validate_good_file_and_save(tmp_path, capsys):
    saved = tmp_path / "out.toml"
    assert main(["validate", str(SCENES / "default.toml"), "--set", "wind.speed=9",
                 "--save", str(saved)]) == 0
    assert "wind" in saved.read_text() and "speed = 9.0" in saved.read_text()


def test_missing_scene_file(capsys, tmp_path):
    assert main(["validate", str(tmp_path / "missing.toml")]) == 2
    assert "does not exist" in capsys.readouterr().err


@pytest.mark.parametrize("override, needle", [
    ("wind.speed=100", "wind.speed = 100: please enter a number from 0 to 40"),
    ("wind.speed", "please write key=value"),
    ("render.spp=[1,", "render.spp"),
    ("camera.fov=nan", "camera.fov = nan"),
    ("rendr.width=10", "did you mean render"),
])
def test_bad_overrides_exit_2_and_write_nothing(tmp_path, capsys, override, needle):
    output = tmp_path / "picture.png"
    assert main(["render", "-o", str(output), "--set", override]) == 2
    assert needle in capsys.readouterr().err
    assert not output.exists() and list(tmp_path.iterdir()) == []


def test_failed_run_keeps_an_existing_output(tmp_path, capsys):
    output = tmp_path / "picture.png"
    output.write_bytes(b"earlier work")
    assert main(["render", "-o", str(output), "--set", "boat.model=seed", "--set", "boat.sail_height=99"]) == 2
    assert output.read_bytes() == b"earlier work"


def test_bad_output_suffix(tmp_path, capsys):
    assert main(["render", "-o", str(tmp_path / "picture.bmp")]) == 2
    assert ".png, .exr" in capsys.readouterr().err


def test_russian_messages_with_lang_and_locale(tmp_path, capsys):
    assert main(["--lang", "ru", "render", "--set", "wind.speed=100"]) == 2
    err = capsys.readouterr().err
    assert "ошибка" in err and "введите число от 0 до 40" in err
    result = run_cli("validate", "--set", "render.width=0", env={"LANG": "ru_RU.UTF-8",
                                                                 "LC_ALL": ""})
    assert result.returncode == 2
    assert "введите целое число от 1 до 16384" in result.stderr
    assert "Traceback" not in result.stderr


def test_russian_help():
    result = run_cli("--lang", "ru", "render", "--help")
    assert result.returncode == 0 and "файл сцены" in result.stdout
    # argparse's own words too, not only oceanboat's.
    assert "использование:" in result.stdout and "показать эту справку" in result.stdout
    assert "usage:" not in result.stdout and "show this help" not in result.stdout


def test_argparse_errors_in_russian_and_english_after(capsys):
    from oceanboat.cli import main

    with pytest.raises(SystemExit) as exit_:
        main(["--lang", "ru", "animate"])
    assert exit_.value.code == 2
    err = capsys.readouterr().err
    assert "не хватает обязательных аргументов: -o/--output" in err and "ошибка" in err
    with pytest.raises(SystemExit):
        main(["--lang", "en", "animate"])  # argparse is English again
    assert "the following arguments are required" in capsys.readouterr().err


def test_sun_json_is_fast_and_does_not_load_mitsuba():
    code = ("import sys, json, io, contextlib; from oceanboat.cli import main; buf = io.StringIO()\n"
            "with contextlib.redirect_stdout(buf): status = main(['sun', '--datetime', "
            "'2003-10-17T12:30:30-07:00', '--lat', '39.742476', '--lon', '-105.1786', '--json'])\n"
            "print(json.dumps({'status': status, 'out': json.loads(buf.getvalue()), "
            "'mitsuba': 'mitsuba' in sys.modules, 'drjit': 'drjit' in sys.modules}))")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            timeout=60)
    report = json.loads(result.stdout)
    assert report["status"] == 0
    assert not report["mitsuba"] and not report["drjit"]
    sun = report["out"]
    assert {"elevation_deg", "azimuth_deg", "direction"} <= set(sun)
    # NREL SPA paper example: topocentric azimuth 194.34024° (Reda & Andreas 2004).
    assert abs(sun["azimuth_deg"] - 194.34024) < 0.02


@pytest.mark.parametrize("args, needle", [
    (["--datetime", "2024-06-21T12:00:00", "--lat", "10", "--lon", "10"], "UTC offset"),
    (["--datetime", "2024-06-21T12:00:00+00:00", "--lat", "95", "--lon", "10"], "--lat = 95.0"),
    (["--datetime", "noon", "--lat", "10", "--lon", "10"], "ISO 8601"),
])
def test_sun_bad_input(capsys, args, needle):
    assert main(["sun", *args, "--json"]) == 2
    assert needle in capsys.readouterr().err


def test_params_lists_every_fixed_name(capsys):
    assert main(["params", "--json"]) == 0
    names = {row["name"] for row in json.loads(capsys.readouterr().out)}
    assert {"render.width", "boat.sail_height", "sun.datetime", "water.color"} <= names


@pytest.mark.parametrize("suffix", [".ply", ".obj", ".glb"])
def test_boat_export(tmp_path, capsys, suffix):
    import trimesh

    output = tmp_path / f"boat{suffix}"
    assert main(["boat", "-o", str(output), "--set", "boat.model=seed", "--set", "boat.length=7.5"]) == 0
    loaded = trimesh.load(output, force="mesh")
    assert loaded.extents[0] == pytest.approx(7.5, rel=1e-4)
    if suffix != ".ply":  # OBJ and GLB keep the parts apart: the hull alone is checked
        hull = trimesh.load(output, force="scene", split_objects=True,
                            group_material=False).geometry["hull"]
        assert hull.is_watertight and hull.extents[0] == pytest.approx(7.5, rel=1e-4)


def test_boat_export_bad_suffix(tmp_path, capsys):
    assert main(["boat", "-o", str(tmp_path / "boat.stl")]) == 2
    assert ".ply, .obj, .glb" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_render_png_and_exr_with_aovs(tmp_path):
    from oceanboat.rendering.outputs import read_exr

    output = tmp_path / "tiny.png"
    result = run_cli("render", "-o", str(output), "--aovs", *TINY)
    assert result.returncode == 0, result.stderr
    from PIL import Image

    with Image.open(output) as image:
        assert image.size == (48, 27)
    channels, header = read_exr(output.with_suffix(".exr"))
    assert {"depth.Y", "normal.X", "normal.Y", "normal.Z", "boat.Y"} <= set(channels)
    assert channels["boat.Y"].max() == 1.0 and channels["boat.Y"].min() == 0.0
    assert json.loads(header["oceanboat_scene"])["render"]["width"] == 48
