"""vary.toml (oceanboat.jobs.vary): parsing against the parameter table, draws, the derived camera angles, errors."""

from __future__ import annotations

import datetime as dt
import math
import subprocess
import sys

import numpy as np
import pytest

from oceanboat.jobs.vary import apply_draws, default_vary, draw_overrides, load_vary, parse_vary
from oceanboat.scene.errors import ParameterError
from oceanboat.scene.model import default_scene, describe_parameters

GOOD = {
    "wind.speed": {"dist": "uniform", "low": 2.0, "high": 9.0},
    "boat.heading": {"dist": "normal", "mean": 90.0, "std": 30.0},
    "water.seed": {"dist": "uniform", "low": 0, "high": 10},
    "sun.datetime": {"dist": "uniform", "relative": True, "low": -3600, "high": 3600},
    "camera.position": {"dist": "uniform", "relative": True, "low": [0.0, 0.0, 0.0], "high": [0.0, 3.0, 0.0]},
    "boat.hull_color": {"dist": "uniform", "low": [0.0, 0.0, 0.0], "high": [1.0, 1.0, 1.0]},
    "boat.model": {"dist": "choice", "values": ["seed", "sloop"], "weights": [1, 3]},
    "camera.roll": {"dist": "uniform", "low": -5.0, "high": 5.0},
}


@pytest.fixture(scope="module")
def base():
    return default_scene()


def test_draws_are_in_range_and_a_pure_function_of_seed_and_index(base):
    spec = parse_vary(GOOD, base)
    a = draw_overrides(spec, base, 7, 3)
    assert a == draw_overrides(spec, base, 7, 3)
    assert a != draw_overrides(spec, base, 7, 4) and a != draw_overrides(spec, base, 8, 3)
    for index in range(20):
        d = draw_overrides(spec, base, 1, index)
        assert 2.0 <= d["wind.speed"] <= 9.0 and 0.0 <= d["boat.heading"] <= 360.0
        assert isinstance(d["water.seed"], int) and 0 <= d["water.seed"] <= 10
        assert abs((d["sun.datetime"] - base.sun.datetime).total_seconds()) <= 3600
        assert d["camera.position"][0] == base.camera.position[0]
        assert base.camera.position[1] <= d["camera.position"][1] <= base.camera.position[1] + 3
        assert d["boat.model"] in ("seed", "sloop")
        apply_draws(base, d)  # the scene accepts every draw


def test_each_parameter_has_its_own_stream(base):
    one = draw_overrides(parse_vary({"wind.speed": GOOD["wind.speed"]}, base), base, 3, 5)
    two = draw_overrides(parse_vary(GOOD, base), base, 3, 5)
    assert one["wind.speed"] == two["wind.speed"]


def test_nested_tables_and_the_vary_table_read_alike(tmp_path, base):
    (tmp_path / "a.toml").write_text('[wind.speed]\ndist = "uniform"\nlow = 1\nhigh = 2\n')
    (tmp_path / "b.toml").write_text('[vary."wind.speed"]\ndist = "uniform"\nlow = 1\nhigh = 2\n')
    assert load_vary(tmp_path / "a.toml", base).to_dict() == load_vary(tmp_path / "b.toml", base).to_dict()


def test_choice_weights_are_followed(base):
    spec = parse_vary({"boat.model": GOOD["boat.model"]}, base)
    models = [draw_overrides(spec, base, 0, i)["boat.model"] for i in range(400)]
    assert 0.65 < models.count("sloop") / 400 < 0.85


def test_default_vary_names_only_table_parameters_and_its_draws_validate(base):
    names = {row["name"] for row in describe_parameters()} | {"camera.pitch", "camera.roll", "camera.yaw"}
    names |= {"fleet." + n.removeprefix("boat.") for n in names if n.startswith("boat.")}
    names |= {"fleet.count", "fleet.range", "fleet.bearing", "boat.range", "boat.bearing"}
    spec = default_vary(base)
    assert {d.name for d in spec.distributions} <= names
    assert {"wind.speed", "camera.fov", "camera.pitch", "camera.roll", "boat.position", "boat.heading",
            "sun.datetime"} <= {d.name for d in spec.distributions}
    for index in range(10):
        scene = apply_draws(base, draw_overrides(spec, base, 0, index))
        assert scene.camera.position[1] >= 1.0


@pytest.mark.parametrize("pitch, roll", [(5.0, 0.0), (-3.0, 0.0), (0.0, 10.0), (4.0, -7.0)])
def test_camera_pitch_and_roll_turn_the_view(base, pitch, roll):
    from oceanboat.rendering.mitsuba_scene import camera_frame

    level = base.replace("camera.direction", [0.0, 0.0, -1.0])
    turned = apply_draws(level, {"camera.pitch": pitch, "camera.roll": roll})
    left, up, forward = camera_frame(turned)
    assert math.degrees(math.asin(forward[1])) == pytest.approx(pitch, abs=1e-6)
    # Roll + turns the camera clockwise seen from behind: its left axis rises by sin(roll) cos(pitch).
    assert left[1] == pytest.approx(math.sin(math.radians(roll)) * math.cos(math.radians(pitch)), abs=1e-9)


@pytest.mark.parametrize("table, parameter, words", [
    ({"wind.sped": {"dist": "uniform", "low": 1, "high": 2}}, "wind.sped", "did you mean wind.speed"),
    ({"wind": {"dist": "uniform", "low": 1, "high": 2}}, "wind", "table"),
    ({"wind.speed": {"dist": "uniform", "low": 1, "high": 300}}, "wind.speed.high", "from 0 to 40"),
    ({"wind.speed": {"dist": "uniform", "low": -1, "high": 3}}, "wind.speed.low", "from 0 to 40"),
    ({"camera.fov": {"dist": "normal", "mean": "wide", "std": 3}}, "camera.fov.mean", "number"),
    ({"camera.fov": {"dist": "normal", "mean": 40, "std": -3}}, "camera.fov.std", "number"),
    ({"boat.model": {"dist": "choice", "values": ["seed", "yacht"]}}, "boat.model.values", "seed, sloop"),
    ({"boat.model": {"dist": "choice", "values": []}}, "boat.model.values", "non-empty"),
    ({"boat.model": {"dist": "choice", "values": ["seed"], "weights": [-1]}}, "boat.model.weights", "weights"),
    ({"wind.speed": {"dist": "gaussian", "mean": 3, "std": 1}}, "wind.speed.dist", "uniform, normal, choice"),
    ({"wind.speed": {"low": 1, "high": 2}}, "wind.speed.dist", "missing"),
    ({"wind.speed": {"dist": "uniform", "low": 1}}, "wind.speed.high", "missing"),
    ({"wind.speed": {"dist": "uniform", "low": 1, "high": 2, "hihg": 3}}, "wind.speed.hihg", "unknown"),
    ({"wind.speed": {"dist": "uniform", "low": 5, "high": 2}}, "wind.speed.low", "must not exceed"),
    ({"boat.model": {"dist": "uniform", "low": 1, "high": 2}}, "boat.model.dist", "choice"),
    ({"camera.position": {"dist": "uniform", "low": [0, 1], "high": [0, 2, 0]}}, "camera.position.low", "3"),
    ({"camera.position": {"dist": "uniform", "relative": True, "low": [0, 0, 0], "high": [0, 2e6, 0]}},
     "camera.position.high", "from"),
    ({"camera.pitch": {"dist": "uniform", "low": -95, "high": 0}}, "camera.pitch.low", "from -89 to 89"),
    ({"sun.datetime": {"dist": "uniform", "low": "noon", "high": "evening"}}, "sun.datetime.low", "ISO 8601"),
    # Several boats: fleet.count, fleet.<boat key>, the derived range and bearing.
    ({"fleet.hedding": {"dist": "uniform", "low": 0, "high": 1}}, "fleet.hedding", "did you mean fleet.heading"),
    ({"fleet.sloop.hul_color": {"dist": "uniform", "low": [0, 0, 0], "high": [1, 1, 1]}},
     "fleet.sloop.hul_color", "did you mean fleet.sloop.hull_color"),
    ({"fleet.heading": {"dist": "uniform", "low": 0, "high": 400}}, "fleet.heading.high", "from 0 to 360"),
    ({"fleet.count": {"dist": "uniform", "low": 0, "high": 65}}, "fleet.count.high", "from 0 to 64"),
    ({"fleet.count": {"dist": "uniform", "low": 3, "high": 1}}, "fleet.count.low", "must not exceed"),
    ({"fleet.count": {"dist": "choice", "values": [1, 2.5]}}, "fleet.count.values", "integer"),
    ({"fleet.count": {"dist": "uniform", "low": 1}}, "fleet.count.high", "missing"),
    ({"fleet.range": {"dist": "uniform", "relative": True, "low": 0, "high": 5}}, "fleet.range.relative",
     "leave out relative"),
    ({"fleet.range": {"dist": "uniform", "low": 10, "high": 50},
      "fleet.position": {"dist": "uniform", "low": [0, 0], "high": [1, 1]}}, "fleet.range", "not both"),
    ({"boat.bearing": {"dist": "uniform", "low": -5, "high": 5},
      "boat.position": {"dist": "uniform", "low": [0, 0], "high": [1, 1]}}, "boat.bearing", "not both"),
    ({"fleet.bearing": {"dist": "uniform", "low": -200, "high": 5}}, "fleet.bearing.low", "from -180 to 180"),
    ({"fleet.range": {"dist": "normal", "mean": 30, "std": -1}}, "fleet.range.std", "number"),
    ({"fleet.model": {"dist": "choice", "values": ["yacht"]}}, "fleet.model.values", "seed, sloop"),
    ({"fleet": {"dist": "uniform", "low": 0, "high": 5}}, "fleet", "table"),
    ({"fleet.sloop": {"dist": "uniform", "low": 0, "high": 5}}, "fleet.sloop", "table"),
])
def test_bad_vary_names_the_key(base, table, parameter, words):
    with pytest.raises(ParameterError) as error:
        parse_vary(table, base)
    assert error.value.parameter == parameter
    assert words in str(error.value)


def test_absolute_datetimes_draw_between_them(base):
    low = dt.datetime(2024, 6, 1, 6, 0, tzinfo=dt.timezone(dt.timedelta(hours=2)))
    spec = parse_vary({"sun.datetime": {"dist": "uniform", "low": low, "high": low + dt.timedelta(hours=12)}}, base)
    draws = [draw_overrides(spec, base, 0, i)["sun.datetime"] for i in range(20)]
    assert all(low <= d <= low + dt.timedelta(hours=12) for d in draws)
    assert np.std([d.timestamp() for d in draws]) > 3600


def test_cli_bad_vary_exit_2_names_the_key_and_writes_nothing(tmp_path):
    vary = tmp_path / "vary.toml"
    vary.write_text('[vary."boat.heading"]\ndist = "uniform"\nlow = 0\nhigh = 400\n')
    out = tmp_path / "ds"
    done = subprocess.run([sys.executable, "-m", "oceanboat", "dataset", "-n", "2", "-o", str(out),
                           "--vary", str(vary)], capture_output=True, text=True, timeout=120)
    assert done.returncode == 2
    assert "boat.heading.high = 400" in done.stderr and "Traceback" not in done.stderr
    assert not out.exists()


FLEET = {"fleet.count": {"dist": "uniform", "low": 1, "high": 3},
         "fleet.range": {"dist": "uniform", "low": 30.0, "high": 90.0},
         "fleet.bearing": {"dist": "uniform", "low": -10.0, "high": 10.0},
         "fleet.heading": {"dist": "uniform", "low": 0.0, "high": 360.0},
         "fleet.model": {"dist": "choice", "values": ["seed", "sloop"]},
         "fleet.sloop.hull_color": {"dist": "uniform", "low": [0.0, 0.0, 0.0], "high": [1.0, 1.0, 1.0]}}


def _bearing(scene, position):
    """Bearing [deg] of a boat at ``position`` [x, z] from the camera's view, clockwise seen from above."""
    from oceanboat.rendering.mitsuba_scene import camera_frame

    _, _, forward = camera_frame(scene)
    f = np.array([forward[0], forward[2]]) / np.hypot(forward[0], forward[2])
    d = np.asarray(position) - np.array([scene.camera.position[0], scene.camera.position[2]])
    return math.degrees(math.atan2(f[0] * d[1] - f[1] * d[0], f @ d)), float(np.hypot(*d))


def test_fleet_draws_count_models_places_and_streams(base):
    spec = parse_vary(FLEET, base)
    counts = set()
    for index in range(24):
        draws = draw_overrides(spec, base, 2, index)
        assert draws == draw_overrides(spec, base, 2, index)
        scene = apply_draws(base, draws)
        assert len(scene.fleet) == draws["fleet.count"] and 1 <= len(scene.fleet) <= 3
        counts.add(len(scene.fleet))
        boats = [scene.boat, *scene.fleet]
        for i, entry in enumerate(scene.fleet):
            assert entry.model == draws[f"fleet[{i}].model"] and entry.heading == draws[f"fleet[{i}].heading"]
            assert list(entry.sloop.hull_color) == draws[f"fleet[{i}].sloop.hull_color"]
            bearing, distance = _bearing(scene, entry.position)
            assert bearing == pytest.approx(draws[f"fleet[{i}].bearing"], abs=1e-6)
            assert distance >= draws[f"fleet[{i}].range"] - 1e-6  # moved out only to keep clear
            for other in boats[: i + 1]:  # clear of the earlier boats
                gap = np.hypot(*(np.subtract(entry.position, other.position)))
                assert gap >= 1.5 * max(entry.length, other.length) - 1e-6
    assert counts == {1, 2, 3}
    # Each entry has its own stream: fewer boats leave the others' draws as they were.
    fewer = parse_vary({**FLEET, "fleet.count": {"dist": "choice", "values": [1]}}, base)
    assert draw_overrides(fewer, base, 2, 5)["fleet[0].heading"] == draw_overrides(spec, base, 2, 5)["fleet[0].heading"]


def test_the_default_vary_can_yield_several_boats_in_view(base):
    spec = default_vary(base)
    counts = []
    for index in range(20):
        scene = apply_draws(base, draw_overrides(spec, base, 0, index))
        counts.append(len(scene.fleet))
        for entry in scene.fleet:
            bearing, distance = _bearing(scene, entry.position)
            assert abs(bearing) <= 15.0 + 1e-6 and distance >= 20.0 - 1e-6
    assert max(counts) == 2 and min(counts) == 0


def test_cli_bad_fleet_vary_exit_2_and_writes_nothing(tmp_path):
    vary = tmp_path / "vary.toml"
    vary.write_text('[fleet.count]\ndist = "uniform"\nlow = 0\nhigh = 99\n')
    out = tmp_path / "ds"
    done = subprocess.run([sys.executable, "-m", "oceanboat", "dataset", "-n", "2", "-o", str(out),
                           "--vary", str(vary)], capture_output=True, text=True, timeout=120)
    assert done.returncode == 2
    assert "fleet.count.high = 99" in done.stderr and "Traceback" not in done.stderr
    assert not out.exists()
