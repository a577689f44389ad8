"""The red-team suite: every promise of the README kept under hostile input (issue 16).

The promise: bad input never gives a traceback; the message names the
parameter (and shows no raw control character); the command exits with
status 2; nothing is created or changed in the output folder. Each case here
is one distinct bad input, run through the command's ``main(argv)`` in this
process (fast: no Mitsuba is loaded before the input is refused);
``tests/test_redteam_faults.py`` runs a sample as real subprocesses and adds
the faults (a full disk, signals, locks, damaged files, the Python API,
Dask). Count the cases with ``pytest --collect-only -q tests/test_redteam*.py``.

The suite is the promise: a new parameter gets its bad values here by
itself (they are generated from the parameter table).
"""

from __future__ import annotations

import math
import os
import struct
import zlib
from pathlib import Path

import pytest

from oceanboat.cli import main
from oceanboat.scene.model import describe_parameters

TINY = ["--set", "render.width=16", "--set", "render.height=9", "--set", "render.spp=1"]


def snapshot(folder: Path) -> dict:
    """Every file under ``folder`` with its size, time stamp and bytes (hidden ones too)."""
    if not folder.exists():
        return {}
    return {str(p.relative_to(folder)): (p.stat().st_size, p.stat().st_mtime_ns, p.read_bytes())
            if p.is_file() else "folder" for p in sorted(folder.rglob("*"))}


def run_main(argv: list[str], capsys) -> tuple[int, str]:
    try:
        status = main(argv)
    except SystemExit as exit_:  # argparse's own refusals
        status = exit_.code
    return status, capsys.readouterr().err


def assert_held(argv: list[str], needles, capsys, out: Path, *, one_line: bool = True) -> str:
    """Run ``argv``: exit 2, every needle in the message, no traceback, ``out`` untouched."""
    before = snapshot(out)
    status, err = run_main(argv, capsys)
    assert status == 2, (argv, err)
    for needle in needles:
        assert needle in err, (needle, err)
    assert "Traceback" not in err
    assert not any(c in err for c in "\x00\x1b\r\x07"), repr(err)
    if one_line:
        assert len(err.strip().splitlines()) == 1, err
    assert snapshot(out) == before
    return err


@pytest.fixture
def out(tmp_path, monkeypatch):
    """An output folder with an earlier result in it, the current folder being tmp_path."""
    monkeypatch.chdir(tmp_path)
    folder = tmp_path / "out"
    folder.mkdir()
    (folder / "earlier.png").write_bytes(b"earlier work")
    return folder


# ------------------------------------------------ bad values of every parameter

def _above(high: float) -> float:
    return high * 2 + 1 if high > 0 else high + 1


def _below(low: float) -> float:
    return low - abs(low) - 1


def _bad_values(row: dict) -> list[str]:
    kind, low, high = row["kind"], row["low"], row["high"]
    if kind == "float":
        return ["nan", "inf", '"text"', "true", "[1.0]", repr(_above(high)), repr(_below(low))]
    if kind == "int":
        return ["1.5", str(int(_below(low))), str(int(_above(high))), '"seven"', "false"]
    if kind == "bool":
        return ["2", '"yes"', "[true]"]
    if kind == "choice":
        return ['"no-such-choice"', "3", "[1]"]
    if kind == "vector":
        n = 3 if row["name"] != "boat.position" and "repeat" not in row["name"] else 2
        return ["[1.0]", "[" + ", ".join(["nan"] * n) + "]", '"up"',
                "[" + ", ".join([repr(_above(high))] * n) + "]"]
    if kind == "color":
        return ["[2.0, 0.0, 0.0]", "[0.5, 0.5]", '"red"', "[-1.0, 0.0, 0.0]"]
    if kind == "datetime":
        return ['"noon"', '"2024-07-15T17:30:00"', "2024-07-15", "5",
                "9999-12-31T23:00:00-05:00", "0001-01-01T00:30:00+01:00"]
    if kind == "path":
        return ['"no-such-file.png"', "5", '""', '"~nouser/x.png"', '"' + "a" * 300 + '.png"',
                '"out"', '"/dev/null"']
    raise AssertionError(f"no bad values for the kind {kind} of {row['name']}: add them here")


PARAMETER_CASES = [pytest.param(row["name"], value, id=f"{row['name']}={value[:24]}")
                   for row in describe_parameters() for value in _bad_values(row)]


@pytest.mark.parametrize("name, value", PARAMETER_CASES)
def test_every_bad_parameter_value_is_refused(name, value, capsys, out):
    assert_held(["validate", "--set", f"{name}={value}"], [name], capsys, out)


# ---------------------------------------------- structure, keys and messages

@pytest.mark.parametrize("override, needles", [
    ("wind=1", ["wind = 1", "table"]),                                     # item 1
    ("wind=5.0", ["wind", "table"]),
    ("render=[1, 2]", ["render", "table"]),
    ("boat.material=5", ["boat.material", "table"]),
    ("sun={ latitude = 5 }", ["sun", "table"]),
    ("boat.headng=3", ["boat.headng: unknown parameter", "did you mean boat.heading"]),  # item 5
    ("rendr.width=10", ["rendr: unknown parameter", "did you mean render"]),
    ("render.width.x=1", ["render.width.x", "unknown parameter"]),
    ("boat.material.kdd=0.1", ["boat.material.kdd: unknown parameter", "boat.material.kd"]),
    ("x=1", ["x: unknown parameter"]),
    ("wind.speed", ["--set", "key=value"]),
    ("=5", ["--set", "key=value"]),
    ("wind.speed=5\nrender.width=0", ["wind.speed", "one line"]),          # item 9
    ("wind.speed=5\rrender.width=0", ["wind.speed", "one line"]),
    ("wind.speed=5\x00", ["wind.speed", "one line"]),
    ("boat.hull_texture=\"x\x1b[31m.png\"", ["boat.hull_texture", "one line", "\\x1b"]),
    ("wind.\nspeed=5", ["--set", "one line"]),
    ("render.width=" + "[" * 3000 + "]" * 3000, ["render.width", "nested too deeply"]),   # item 8
    ("render.width=" + "{a=" * 300 + "1" + "}" * 300, ["render.width"]),
    ("render.width=" + "[" * 40 + "1" + "]" * 40, ["render.width", "nested too deeply"]),
    # Keys of one model are checked when that model is chosen (as render would use them).
    ("water.model=noise;water.persistence=0", ["water.persistence = 0.0", "greater than 0"]),  # item 5
    ("camera.direction=[0, 0, 0]", ["camera.direction", "non-zero"]),
    ("camera.direction=[0.0, -0.0, 0.0]", ["camera.direction", "non-zero"]),
    ("camera.up=[0, 0, 0]", ["camera.up", "non-zero"]),
    ("camera.target=[-1.05, 2.5, 36.0]", ["camera.target", "camera's own position"]),
    ("sun.radius=1000", ["sun.radius = 1000.0", "angular radius"]),        # item 4
    ("sun.radius=1e-3", ["sun.radius", "angular radius"]),
    ("sun.radius=1.4e11", ["sun.radius"]),
    ("boat.draft=5", ["boat.draft", "0 to 2.36"]),   # the sloop's hull depth
    ("boat.model=seed;boat.material.kd=0.9", ["boat.material.kd", "kd + ks + kr + kt"]),
    ("render.boat_bsdf=microfacet", ["render.boat_bsdf", "render.integrator"]),
    ("boat.model=seed;boat.nose_length=9.0", ["boat.nose_length"]),
    ("boat.model=seed;boat.sail_height=99", ["boat.sail_height"]),
    ("boat.sloop.mass=40000", ["boat.sloop.mass", "1.315e+04"]),   # more than the hull can float
    ("sun.datetime=\"2024-07-15T17:30:00+25:00\"", ["sun.datetime"]),
    ("sun.datetime=\"2024-02-30T17:30:00+03:00\"", ["sun.datetime"]),
    # A bound the picture cannot fit, even memory-mapped from disk (oceanboat.rendering.memory).
    ("render.memory_limit=0.1", ["render.memory_limit = 0.1", "needs at least"]),
    ("render.width=16384;render.height=16384;render.memory_limit=1", ["render.memory_limit = 1.0",
                                                                      "16384×16384"]),
    ("render.width=1e400", ["render.width"]),
    # A fleet's entries are checked as the boat group, named fleet[i].… (0: the first [[fleet]]).
    ("fleet=[{heading=1.0}, {heading=2.0}, {heading=400.0}]", ["fleet[2].heading = 400.0", "0 to 360"]),
    ("fleet=[{model=\"yacht\"}]", ["fleet[0].model", "seed, sloop, mesh"]),
    ("fleet=[{hull_colour=[1, 0, 0]}]", ["fleet[0].hull_colour: unknown parameter", "fleet[0].hull_color"]),
    ("fleet=5", ["fleet = 5", "at most 64 tables"]),
    ("fleet=[5]", ["fleet[0] = 5", "table"]),
    ("fleet=[" + ", ".join(["{}"] * 65) + "]", ["fleet", "at most 64"]),
    ("fleet[0].sloop.beam=14.0", ["fleet[0].sloop.beam = 14.0", "1.6 to 4"]),
    ("fleet[0].sloop.mass=40000", ["fleet[0].sloop.mass", "1.315e+04"]),
    ("fleet[0].model=mesh", ["fleet[0].mesh", "needs a mesh file"]),
    ("fleet[1].heading=5", ["fleet[1].heading", "no fleet entry 1", "fleet[0]"]),
    ("fleet.heading=5", ["fleet: unknown parameter", "did you mean fleet[0]"]),
    ("boat.model=mesh", ["boat.mesh", "needs a mesh file"]),
    ("boat.motor_speed=31", ["boat.motor_speed", "0 to 30"]),
    ("render.width=99999999999999999999999", ["render.width"]),
])
def test_structure_and_constraints_are_refused(override, needles, capsys, out):
    argv = ["validate"]
    for part in override.split(";"):
        argv += ["--set", part]
    assert_held(argv, needles, capsys, out)


def test_the_fov_message_names_the_real_constraint(capsys, out):
    err = assert_held(["validate", "--set", "water.model=noise", "--set", "render.width=2", "--set", "render.height=2",
                       "--set", "camera.fov=120"], ["camera.fov = 120.0", "render.width = 2"],
                      capsys, out)
    assert "1.047" not in err and "0.0 to 1.0" not in err  # no derived value in radians


def test_the_persistence_message_names_the_real_range(capsys, out):
    err = assert_held(["validate", "--set", "water.model=noise", "--set", "water.persistence=0"],
                      ["water.persistence"], capsys, out)
    assert "from 0.0 to 1.0" not in err and "from 0 to 1" not in err


@pytest.mark.parametrize("value", ["-0.5", "31", "nan", "inf", "true", '"2 s"'])
def test_a_bad_foam_memory_is_refused(value, capsys, out):
    """water.foam_persistence (the whitecaps' memory, s, 0–30) refuses what is not a time in range."""
    assert_held(["validate", "--set", "water.model=spectral", "--set", f"water.foam_persistence={value}"],
                ["water.foam_persistence"], capsys, out)


def test_unknown_key_is_not_shown_as_its_own_value(capsys, out):
    err = assert_held(["validate", "--set", "boat.headng=3"], ["boat.headng"], capsys, out)
    assert '"headng"' not in err


# ------------------------------------------------------------ scene files

def _file(tmp_path: Path, name: str, content: bytes) -> str:
    path = tmp_path / "inputs" / name
    path.parent.mkdir(exist_ok=True)
    path.write_bytes(content)
    return str(path)


SCENE_FILES = [
    ("group_scalar.toml", b"wind = 5\n", ["wind = 5", "table"]),
    ("material_scalar.toml", b"[boat]\nmaterial = 5\n", ["boat.material", "table"]),
    ("render_array.toml", b"render = [1, 2]\n", ["render", "table"]),
    ("array_of_tables.toml", b"[[render]]\nwidth = 5\n", ["render", "table"]),
    ("unknown_group.toml", b"[rendr]\nwidth = 5\n", ["rendr: unknown parameter"]),
    ("unknown_key.toml", b"[boat]\nlenght = 5\n", ["did you mean boat.length"]),
    ("bad_syntax.toml", b"[render\nwidth = 3", ["is not valid TOML"]),
    ("binary.toml", bytes(range(256)) * 4, ["is not UTF-8 text"]),
    ("latin1.toml", "[boat]\n# Größe\n".encode("latin-1"), ["is not UTF-8 text"]),
    ("nul.toml", b"[boat]\nlength = 5\x00\n", ["is not UTF-8 text"]),
    ("esc_value.toml", b'[render]\nintegrator = "\\u001b[31mred"\n', ["render.integrator", "\\x1b"]),
    ("nul_value.toml", b'[render]\nintegrator = "a\\u0000b"\n', ["render.integrator", "\\x00"]),
    ("bidi_value.toml", '[render]\nintegrator = "a\u202eb"\n'.encode(), ["render.integrator"]),
    ("newline_value.toml", b'[render]\nintegrator = """a\nb"""\n', ["render.integrator", "\\n"]),
    ("deep_arrays.toml", b"[render]\nwidth = " + b"[" * 3000 + b"]" * 3000 + b"\n", ["nested too deeply"]),
    ("deep_tables.toml", b"x = " + b"{a=" * 200 + b"1" + b"}" * 200 + b"\n", ["nested too deeply"]),
    ("deep_dotted.toml", b"x" + b".a" * 100 + b" = 1\n", ["nested too deeply"]),
    ("inf.toml", b"[wind]\nspeed = inf\n", ["wind.speed = inf"]),
    ("string_width.toml", b'[render]\nwidth = "wide"\n', ["render.width"]),
    ("bom_then_bad.toml", b"\xef\xbb\xbf[wind]\nspeed = 100\n", ["wind.speed = 100"]),  # BOM read
    ("empty_key.toml", b'[boat]\n"" = 5\n', ["unknown parameter"]),
    ("persistence.toml", b"[water]\nmodel = \"noise\"\npersistence = 0.0\n", ["water.persistence"]),
    ("datetime_overflow.toml", b"[sun]\ndatetime = 9999-12-31T23:59:59-01:00\n", ["sun.datetime"]),
]


@pytest.mark.parametrize("name, content, needles", SCENE_FILES, ids=[c[0] for c in SCENE_FILES])
def test_bad_scene_files_are_refused(name, content, needles, capsys, out, tmp_path):
    path = _file(tmp_path, name, content)
    assert_held(["validate", path], needles, capsys, out)


@pytest.mark.parametrize("kind", ["folder", "dev_null", "missing", "long_name", "sparse_30gb",
                                  "fifo", "dangling_link", "link_loop", "control_name"])
def test_scene_paths_that_are_not_scene_files(kind, capsys, out, tmp_path):
    inputs = tmp_path / "inputs"
    inputs.mkdir()
    if kind == "folder":
        path, needle = str(inputs), "is a folder"
    elif kind == "dev_null":
        path, needle = "/dev/null", "not a regular file"
    elif kind == "missing":
        path, needle = str(inputs / "missing.toml"), "does not exist"
    elif kind == "long_name":
        path, needle = str(inputs / ("s" * 300 + ".toml")), "cannot be read"
    elif kind == "sparse_30gb":
        path = str(inputs / "huge.toml")
        with open(path, "wb") as handle:
            handle.truncate(30 * 2**30)  # sparse: no disk used, but no MemoryError either
        needle = "at most"
    elif kind == "fifo":
        path = str(inputs / "pipe.toml")
        os.mkfifo(path)
        needle = "not a regular file"
    elif kind == "dangling_link":
        path = str(inputs / "link.toml")
        os.symlink(inputs / "nowhere.toml", path)
        needle = "does not exist"
    elif kind == "link_loop":
        path = str(inputs / "loop.toml")
        os.symlink(path, path)
        needle = "cannot be read"
    else:
        path, needle = str(inputs / "a\x1bb.toml"), "\\x1b"
    assert_held(["validate", path], [needle], capsys, out)


def test_a_byte_order_mark_is_accepted(capsys, tmp_path):
    path = _file(tmp_path, "bom.toml", b"\xef\xbb\xbf[wind]\nspeed = 9\n")
    assert main(["validate", path]) == 0


# ------------------------------------------------------------ counts

@pytest.mark.parametrize("option, value, parameter", [
    ("--frames", "2\nx=1", "animation.frames"),                            # item 9
    ("--frames", "2\n", "animation.frames"),
    ("--frames", "0", "animation.frames"),
    ("--frames", "1e3", "animation.frames"),
    ("--frames", "[2]", "animation.frames"),
    ("--frames", "100001", "animation.frames"),
    ("--frames", "true", "animation.frames"),
    ("--dt", "1\n2", "animation.dt"),
    ("--dt", "inf", "animation.dt"),
    ("--dt", "-0.0", "animation.dt"),
    ("--fps", "241", "animation.fps"),
    ("--fps", "nan", "animation.fps"),
    ("--fps", "x\x1b", "animation.fps"),
    ("--workers", "0", "--workers"),
    ("--workers", "x", "--workers"),
    ("--workers", "1\n2", "--workers"),
    ("--workers", "65", "--workers"),
    ("--workers", "2.0", "--workers"),
])
def test_bad_counts_of_animate(option, value, parameter, capsys, out):
    args = ["animate", *TINY, "--frames", "2", option, value, "-o", str(out / "frames")]
    if option == "--workers":
        args += ["--dask", "local"]
    assert_held(args, [parameter], capsys, out)


@pytest.mark.parametrize("option, value", [
    ("--spp", "0"), ("--spp", "x"), ("--spp", "1\n2"), ("--ref-spp", "0"), ("--ref-spp", "-5"),
    ("--ref-spp", "[1]"),
])
def test_bad_counts_of_compare(option, value, capsys, out):
    assert_held(["compare", *TINY, option, value, "-o", str(out / "cmp")], [option], capsys, out)


@pytest.mark.parametrize("args, needle", [
    (["--datetime", "2024-06-21T12:00:00", "--lat", "10", "--lon", "10"], "UTC offset"),
    (["--datetime", "2024-06-21T12:00:00+00:00", "--lat", "95", "--lon", "10"], "--lat"),
    (["--datetime", "2024-06-21T12:00:00+00:00", "--lat", "nan", "--lon", "10"], "--lat"),
    (["--datetime", "2024-06-21T12:00:00+00:00", "--lat", "10", "--lon", "inf"], "--lon"),
    (["--datetime", "noon", "--lat", "10", "--lon", "10"], "--datetime"),
    (["--datetime", "9999-12-31T23:59:59-05:00", "--lat", "10", "--lon", "10"], "--datetime"),
])
def test_bad_sun_arguments(args, needle, capsys, out):
    assert_held(["sun", *args, "--json"], [needle], capsys, out)


# ------------------------------------------------------------ outputs

@pytest.mark.parametrize("case", [
    "render_folder_png", "render_folder_exr", "render_bmp", "render_no_suffix",
    "render_parent_is_file", "render_long_name", "render_long_folder", "render_control_name",
    "aovs_foreign_exr", "aovs_exr_is_folder", "aovs_exr_folder", "boat_folder", "boat_stl", "boat_parent_is_file",
    "save_folder", "save_parent_is_file", "animate_out_is_file", "animate_video_folder",
    "animate_video_avi", "animate_long_folder", "export_out_is_file", "compare_out_is_file",
    "bench_out_is_file", "animate_video_gif_fast",
])
def test_unwritable_outputs_are_found_before_any_work(case, capsys, out):
    (out / "d.png").mkdir()
    (out / "d.exr").mkdir()
    (out / "d.ply").mkdir()
    (out / "d.toml").mkdir()
    (out / "d.mp4").mkdir()
    (out / "q.exr").mkdir()
    (out / "file").write_bytes(b"a file, not a folder")
    (out / "x.exr").write_bytes(b"someone else's EXR")
    long = "n" * 300
    command, needle = {
        "render_folder_png": (["render", "-o", str(out / "d.png")], "--output"),
        "render_folder_exr": (["render", "-o", str(out / "d.exr")], "--output"),
        "render_bmp": (["render", "-o", str(out / "x.bmp")], "--output"),
        "render_no_suffix": (["render", "-o", str(out / "x")], "--output"),
        "render_parent_is_file": (["render", "-o", str(out / "file" / "x.png")], "--output"),
        "render_long_name": (["render", "-o", str(out / f"{long}.png")], "--output"),
        "render_long_folder": (["render", "-o", str(out / long / "x.png")], "--output"),
        "render_control_name": (["render", "-o", str(out / "a\nb.png")], "--output"),
        "aovs_foreign_exr": (["render", "--aovs", "-o", str(out / "x.png")], "--aovs"),
        "aovs_exr_is_folder": (["render", "--aovs", "-o", str(out / "d.png")], "--output"),
        "aovs_exr_folder": (["render", "--aovs", "-o", str(out / "q.png")], "--aovs"),
        "boat_folder": (["boat", "-o", str(out / "d.ply")], "--output"),
        "boat_stl": (["boat", "-o", str(out / "b.stl")], ".ply, .obj, .glb"),
        "boat_parent_is_file": (["boat", "-o", str(out / "file" / "b.ply")], "--output"),
        "save_folder": (["validate", "--save", str(out / "d.toml")], "--save"),
        "save_parent_is_file": (["validate", "--save", str(out / "file" / "s.toml")], "--save"),
        "animate_out_is_file": (["animate", "--frames", "2", "-o", str(out / "file")], "--output"),
        "animate_video_folder": (["animate", "--frames", "2", "-o", str(out / "f"), "--video",
                                  str(out / "d.mp4")], "--video"),
        "animate_video_avi": (["animate", "--frames", "2", "-o", str(out / "f"), "--video",
                               str(out / "v.avi")], "--video"),
        "animate_long_folder": (["animate", "--frames", "2", "-o", str(out / long)], "--output"),
        "export_out_is_file": (["export", "-o", str(out / "file")], "--output"),
        "compare_out_is_file": (["compare", "-o", str(out / "file")], "--output"),
        "bench_out_is_file": (["bench", "--quick", "-o", str(out / "file")], "--output"),
        "animate_video_gif_fast": (["animate", "--frames", "2", "--fps", "60", "-o", str(out / "f"),
                                    "--video", str(out / "v.gif")], "animation.fps"),
    }[case]
    assert_held(command, [needle], capsys, out)


# ------------------------------------------------------------ damaged inputs

def _png_chunk(kind: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))


def _png(width: int, height: int, idat: bytes) -> bytes:
    header = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + _png_chunk(b"IHDR", header) + _png_chunk(b"IDAT", idat)
            + _png_chunk(b"IEND", b""))


def _good_png() -> bytes:
    import io

    from PIL import Image

    buffer = io.BytesIO()
    Image.new("RGB", (8, 8), (200, 30, 30)).save(buffer, format="PNG")
    return buffer.getvalue()


def _good_exr(tmp_path: Path, values: float = 0.5) -> bytes:
    import numpy as np

    from oceanboat.rendering.outputs import save_exr

    path = tmp_path / "inputs" / f"_good_{values}.exr"
    path.parent.mkdir(exist_ok=True)
    save_exr(path, np.full((8, 8, 3), values, np.float32))
    data = path.read_bytes()
    path.unlink()
    return data


def _noise(n: int) -> bytes:
    import numpy as np

    return np.random.default_rng(16).integers(0, 256, n, dtype=np.uint8).tobytes()


def _damaged(kind: str, tmp_path: Path) -> tuple[str, bytes]:
    if kind == "exr_magic_only":
        return "t.exr", b"\x76\x2f\x31\x01"
    if kind == "exr_truncated":
        data = _good_exr(tmp_path)
        return "t.exr", data[: len(data) // 2]
    if kind == "exr_garbage":
        return "t.exr", b"\x76\x2f\x31\x01" + _noise(500)
    if kind == "exr_nan":
        return "t.exr", _good_exr(tmp_path, math.nan)
    if kind == "exr_not_exr":
        return "t.exr", b"plain text"
    if kind == "png_broken_stream":  # valid checksums, but the zlib stream is garbage
        return "t.png", _png(8, 8, b"\x78\x9c" + bytes(range(40)))
    if kind == "png_short_stream":  # valid zlib, too few pixels
        return "t.png", _png(8, 8, zlib.compress(b"\x00" * 10))
    if kind == "png_truncated":
        data = _good_png()
        return "t.png", data[: len(data) // 2]
    if kind == "png_bad_crc":
        data = bytearray(_good_png())
        data[40] ^= 0xFF
        return "t.png", bytes(data)
    if kind == "png_bomb":  # 60000² declared: Pillow's DecompressionBombError
        return "t.png", _png(60000, 60000, zlib.compress(b"\x00" * 100))
    if kind == "png_too_large":  # 9000², under Pillow's bomb limit, over oceanboat's
        return "t.png", _png(9000, 9000, zlib.compress(b"\x00" * 100))
    if kind == "png_empty":
        return "t.png", b""
    if kind == "png_text":
        return "t.png", b"this is not an image"
    if kind == "jpeg_garbage":
        return "t.jpg", b"\xff\xd8\xff\xe0" + _noise(300)
    if kind == "jpeg_truncated":
        import io

        from PIL import Image

        buffer = io.BytesIO()
        Image.new("RGB", (64, 64), (1, 2, 3)).save(buffer, format="JPEG")
        return "t.jpg", buffer.getvalue()[:200]
    if kind == "bmp_garbage":
        return "t.bmp", b"BM" + _noise(60)
    if kind == "gif_suffix":
        return "t.gif", _good_png()
    if kind == "png_named_exr":
        return "t.exr", _good_png()
    raise AssertionError(kind)


DAMAGED = ["exr_magic_only", "exr_truncated", "exr_garbage", "exr_nan", "exr_not_exr",
           "png_broken_stream", "png_short_stream", "png_truncated", "png_bad_crc", "png_bomb",
           "png_too_large", "png_empty", "png_text", "jpeg_garbage", "jpeg_truncated",
           "bmp_garbage", "gif_suffix", "png_named_exr"]


@pytest.mark.parametrize("parameter", ["boat.hull_texture", "boat.sail_texture"])
@pytest.mark.parametrize("kind", DAMAGED)
def test_damaged_textures_are_refused_at_validation(kind, parameter, capsys, out, tmp_path):
    name, content = _damaged(kind, tmp_path)
    path = _file(tmp_path, name, content)
    # The textures are the seed boat's (the sloop has its own finishes).
    assert_held(["validate", "--set", "boat.model=seed", "--set", f'{parameter}="{path}"'], [parameter],
                capsys, out)


def _bad_mesh(kind: str, tmp_path: Path) -> tuple[str, bytes]:
    """A mesh file that is no boat: (name, bytes)."""
    import numpy as np
    import trimesh

    box = trimesh.creation.box((1.2, 1.0, 4.0))
    if kind == "glb_garbage":
        return "m.glb", b"glTF" + _noise(300)
    if kind == "obj_text":
        return "m.obj", b"no mesh here\n"
    if kind == "ply_empty":
        return "m.ply", trimesh.Trimesh(box.vertices, np.zeros((0, 3), int)).export(file_type="ply")
    if kind == "obj_nan":
        v = box.vertices.copy()
        v[3, 1] = np.inf
        return "m.obj", trimesh.Trimesh(v, box.faces, process=False).export(file_type="obj").encode()
    if kind == "glb_huge":
        return "m.glb", trimesh.Scene(trimesh.Trimesh(box.vertices * 1e9, box.faces)).export(file_type="glb")
    if kind == "glb_flat":
        return "m.glb", trimesh.Scene(trimesh.creation.box((1.2, 1.0, 1e-4))).export(file_type="glb")
    if kind == "stl_suffix":
        return "m.stl", box.export(file_type="stl")
    if kind == "glb_empty_file":
        return "m.glb", b""
    raise AssertionError(kind)


@pytest.mark.parametrize("where", ["boat", "fleet[0]"])
@pytest.mark.parametrize("kind", ["glb_garbage", "obj_text", "ply_empty", "obj_nan", "glb_huge", "glb_flat",
                                  "stl_suffix", "glb_empty_file"])
def test_bad_mesh_files_are_refused_at_validation(kind, where, capsys, out, tmp_path):
    name, content = _bad_mesh(kind, tmp_path)
    path = _file(tmp_path, name, content)
    assert_held(["validate", "--set", f"{where}.model=mesh", "--set", f'{where}.mesh="{path}"'],
                [f"{where}.mesh"], capsys, out)


@pytest.mark.parametrize("kind, content, needle", [
    ("missing", None, "file not found"),
    ("folder", "folder", "not a file"),
    ("header", b"speed,1,2\n0,1,2\n", "animation.polar"),
    ("garbage", bytes(range(256)), "animation.polar"),
    ("not_numbers", b"twa_deg/tws_kn,6,10\n45,x,5\n90,5,6\n", "animation.polar"),
    ("long_name", "long", "animation.polar"),
    ("sparse_huge", "sparse", "at most"),
    ("bom_bad", b"\xef\xbb\xbftwa_deg/tws_kn,6\n", "animation.polar"),
])
def test_bad_polar_files_are_refused(kind, content, needle, capsys, out, tmp_path):
    inputs = tmp_path / "inputs"
    inputs.mkdir(exist_ok=True)
    path = inputs / "polar.csv"
    if content == "folder":
        path.mkdir()
    elif content == "long":
        path = inputs / ("p" * 300 + ".csv")
    elif content == "sparse":
        with open(path, "wb") as handle:
            handle.truncate(30 * 2**30)
    elif content is not None:
        path.write_bytes(content)
    # The polar is read when the boat's pose is made: the animation refuses it up front.
    assert_held(["animate", *TINY, "--frames", "2", "--set", f'animation.polar="{path}"',
                 "-o", str(out / "frames")], [needle], capsys, out)


# ------------------------------------------------------------ animation refusals

@pytest.mark.parametrize("overrides, needle", [
    (["sun.datetime=9999-12-31T23:59:59+00:00", "animation.sun_moves=true"], "sun.datetime"),  # 2
    (["sun.datetime=9999-12-31T00:00:00+00:00", "animation.sun_moves=true",
      "animation.dt=86400"], "sun.datetime"),
    (["wind.direction=0", "boat.heading=90", "animation.dt=86400"], "boat.position"),
])
def test_animations_that_leave_their_ranges(overrides, needle, capsys, out):
    sets = [arg for o in overrides for arg in ("--set", o)]
    assert_held(["animate", *TINY, *sets, "--frames", "10", "-o", str(out / "frames")],
                [needle], capsys, out)


def test_resume_refuses_frames_of_another_scene(capsys, out):
    from PIL import Image

    frames = out / "frames"
    frames.mkdir()
    Image.new("RGB", (16, 9)).save(frames / "frame_0000.png")  # right size, not ours
    assert_held(["animate", *TINY, "--frames", "2", "-o", str(frames), "--resume"],
                ["frame 0"], capsys, out)


def test_a_locked_folder_is_refused_and_untouched(capsys, out):
    from oceanboat.jobs.frames import FolderLock

    frames = out / "frames"
    frames.mkdir()
    (frames / ".frame_0001.png.abc123.png").write_bytes(b"the other run's temporary file")
    with FolderLock(frames):
        assert_held(["animate", *TINY, "--frames", "2", "-o", str(frames)],
                    ["in use by another oceanboat run", str(os.getpid())], capsys, out)
        assert_held(["animate", *TINY, "--frames", "2", "-o", str(frames), "--resume"],
                    ["in use"], capsys, out)
