"""The scene model: defaults, TOML round trip, overrides and validation messages."""

from __future__ import annotations

import datetime as dt
import math

import pytest

from oceanboat.scene.errors import ParameterError, SceneFileError
from oceanboat.scene.model import (
    apply_overrides,
    default_scene,
    describe_parameters,
    load_scene,
    parse_override,
    save_scene,
    scene_from_dict,
)

FIXED_NAMES = [
    "render.width", "render.height", "render.spp", "render.seed", "render.integrator",
    "camera.position", "camera.direction", "camera.fov", "sun.datetime", "sun.latitude",
    "sun.longitude", "wind.speed", "wind.direction", "boat.length", "boat.width",
    "boat.board_height", "boat.nose_length", "boat.mast_height", "boat.sail_width",
    "boat.sail_height", "boat.position", "boat.heading", "water.color", "sky.color",
]


def test_fixed_parameter_names_exist():
    names = {row["name"] for row in describe_parameters()}
    assert set(FIXED_NAMES) <= names


def test_every_parameter_is_documented_with_a_range_or_choices():
    for row in describe_parameters():
        assert row["doc"], row["name"]
        if row["kind"] in ("float", "int"):
            assert row["low"] is not None and row["high"] is not None, row["name"]
            if row["default"] is not None:
                assert row["low"] <= row["default"] <= row["high"], row["name"]
        if row["kind"] == "choice":
            assert row["default"] in row["choices"], row["name"]


def test_defaults_are_valid_and_round_trip(tmp_path):
    scene = default_scene()
    path = tmp_path / "scene.toml"
    save_scene(scene, path)
    again = load_scene(path)
    assert again == scene
    assert again.sun.datetime.utcoffset() == scene.sun.datetime.utcoffset()


def test_partial_tables_keep_other_defaults():
    scene = scene_from_dict({"boat": {"material": {"kd": 0.5}}, "wind": {"speed": 9}})
    assert scene.boat.material.kd == 0.5
    assert scene.boat.material.ks == default_scene().boat.material.ks
    assert scene.wind.speed == 9.0 and isinstance(scene.wind.speed, float)


def test_replace_and_get():
    scene = default_scene().replace("boat.heading", 120)
    assert scene.get("boat.heading") == 120.0
    assert default_scene().boat.heading != 120.0


@pytest.mark.parametrize("text, expected", [
    ("wind.speed=12", ("wind.speed", 12)),
    ("render.integrator=path", ("render.integrator", "path")),
    ('render.integrator="path"', ("render.integrator", "path")),
    ("camera.position=[1, 2, 3]", ("camera.position", [1, 2, 3])),
    ("render.aovs=true", ("render.aovs", True)),
    ("sun.datetime=2024-06-21T12:00:00+02:00",
     ("sun.datetime", dt.datetime(2024, 6, 21, 12, tzinfo=dt.timezone(dt.timedelta(hours=2))))),
])
def test_parse_override(text, expected):
    assert parse_override(text) == expected


@pytest.mark.parametrize("overrides, parameter, key", [
    ({"render.width": 0}, "render.width", "integer_range"),
    ({"render.width": 1.5}, "render.width", "integer_range"),
    ({"render.width": "big"}, "render.width", "integer_range"),
    ({"render.spp": 70000}, "render.spp", "integer_range"),
    ({"wind.speed": 41}, "wind.speed", "number_range"),
    ({"wind.speed": "fast"}, "wind.speed", "number"),
    ({"wind.speed": math.nan}, "wind.speed", "finite_number"),
    ({"wind.speed": math.inf}, "wind.speed", "finite_number"),
    ({"render.integrator": "raytrace"}, "render.integrator", "choice"),
    ({"render.aovs": 1}, "render.aovs", "boolean"),
    ({"camera.position": [1, 2]}, "camera.position", "vector"),
    ({"camera.position": [1, 2, math.nan]}, "camera.position", "finite_number"),
    ({"camera.direction": [0, 0, 0]}, "camera.direction", "vector_nonzero"),
    ({"water.color": [0.1, 2.0, 0.1]}, "water.color", "color"),
    ({"sky.color": "blue"}, "sky.color", "color"),
    ({"sun.datetime": "yesterday"}, "sun.datetime", "datetime"),
    ({"sun.datetime": "2024-06-21T12:00:00"}, "sun.datetime", "datetime_naive"),
    ({"sun.datetime": dt.datetime(2024, 6, 21, 12)}, "sun.datetime", "datetime_naive"),
    ({"sun.latitude": 91}, "sun.latitude", "number_range"),
    ({"boat.nose_length": 7.0}, "boat.nose_length", "must_be_less"),
    ({"boat.sail_height": 8.0}, "boat.sail_height", "must_not_exceed"),
    ({"boat.hull_texture": "no-such-file.png"}, "boat.hull_texture", "file_exists"),
    ({"boat.mass": 1e6}, "boat.mass", "number_range"),
    ({"boat.draft": 0.9}, "boat.draft", "must_not_exceed"),
    ({"boat.material.kd": 0.9, "boat.material.ks": 0.3}, "boat.material.kd", "energy_sum"),
    ({"boat.lenght": 5}, "boat.lenght", "unknown_key"),
    ({"render.width.x": 5}, "render.width.x", "unknown_key"),
])
def test_bad_values_name_the_parameter(overrides, parameter, key):
    if any(k.startswith("boat.") for k in overrides):  # the seed boat's keys are checked on the seed boat
        overrides = {"boat.model": "seed", **overrides}
    with pytest.raises(ParameterError) as caught:
        apply_overrides(default_scene(), overrides)
    assert caught.value.parameter == parameter
    assert caught.value.reason_key == key
    assert parameter in str(caught.value)


def test_unknown_key_suggests_the_right_name():
    with pytest.raises(ParameterError, match=r"did you mean boat\.length\?"):
        scene_from_dict({"boat": {"lenght": 5}})
    with pytest.raises(ParameterError, match=r"did you mean render\?"):
        scene_from_dict({"rendr": {"width": 5}})


def test_messages_in_russian():
    with pytest.raises(ParameterError) as caught:
        apply_overrides(default_scene(), {"wind.speed": 99})
    text = caught.value.message("ru")
    assert "wind.speed = 99" in text and "введите число от 0 до 40" in text
    assert "please enter a number from 0 to 40" in caught.value.message("en")


@pytest.mark.parametrize("content, key", [
    (b"[render\nwidth = 3", "scene_syntax"),
    (b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR\xff\xfe", "scene_not_text"),
    (b"[render]\nwidth = 3\x00", "scene_not_text"),
])
def test_bad_files(tmp_path, content, key):
    path = tmp_path / "bad.toml"
    path.write_bytes(content)
    with pytest.raises(SceneFileError) as caught:
        load_scene(path)
    assert caught.value.key == key
    assert str(path) in str(caught.value)


def test_missing_file(tmp_path):
    with pytest.raises(SceneFileError, match="does not exist"):
        load_scene(tmp_path / "nope.toml")


def test_nan_in_toml_file_is_refused(tmp_path):
    path = tmp_path / "nan.toml"
    path.write_text("[wind]\nspeed = nan\n")
    with pytest.raises(ParameterError, match="wind.speed = nan"):
        load_scene(path)


def test_relative_texture_paths_resolve_against_the_scene_folder(tmp_path):
    (tmp_path / "tex").mkdir()
    from PIL import Image

    Image.new("RGB", (4, 4)).save(tmp_path / "tex" / "hull.png")  # decoded at validation
    path = tmp_path / "scene.toml"
    path.write_text('[boat]\nhull_texture = "tex/hull.png"\n')
    scene = load_scene(path)
    assert scene.boat.hull_texture == str(tmp_path / "tex" / "hull.png")
