"""Motion models (oceanboat.boat.wind): hand-computed cases for ``seed`` and ``polar``."""

from __future__ import annotations

import math

import pytest

from oceanboat.boat.wind import (
    KNOT_MPS,
    BoatState,
    PolarFileError,
    boat_speed,
    boom_angle,
    generic_polar,
    hull_speed_mps,
    initial_state,
    load_polar,
    step,
    trajectory,
    true_wind_angle,
)
from oceanboat.scene.errors import ParameterError
from oceanboat.scene.i18n import MESSAGES
from oceanboat.scene.model import apply_overrides, default_scene

# Hand-written test polar (m/s): TWA 50 and 100 deg × TWS 2 and 4 m/s.
SMALL_POLAR = """\
# a comment line, then a blank line

twa_deg/tws_mps, 2, 4
50, 1, 3
100, 2, 6
"""


@pytest.fixture
def small_polar(tmp_path):
    path = tmp_path / "small.csv"
    path.write_text(SMALL_POLAR, encoding="utf-8")
    return load_polar(path)


def write(tmp_path, text, name="polar.csv"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


# ------------------------------------------------------------- conventions

@pytest.mark.parametrize("heading, wind_from, expected", [
    (0, 0, 0.0),        # head to wind
    (180, 0, 180.0),    # wind FROM north, heading south: dead downwind
    (90, 0, 90.0),      # beam reach
    (270, 0, 90.0),
    (350, 10, 20.0),    # across north
    (10, 350, 20.0),
    (45, 270, 135.0),
    (-90, 90, 180.0),
    (720, 30, 30.0),
])
def test_true_wind_angle(heading, wind_from, expected):
    assert true_wind_angle(heading, wind_from) == pytest.approx(expected, abs=1e-12)


# -------------------------------------------------------------- seed model

@pytest.mark.parametrize("heading, expected_d", [
    (180.0, 10.0),   # downwind: cos 0 = 1
    (120.0, 5.0),    # 60° off downwind: cos 60° = 1/2
    (240.0, 5.0),
    (90.0, 0.0),     # beam reach: cos 90° = 0
    (45.0, 0.0),     # upwind (cos α < 0): stands still
    (0.0, 0.0),      # head to wind
])
def test_seed_displacement(heading, expected_d):
    # v = 10 m/s from north, t = 1 s.
    start = BoatState((0.0, 0.0), heading)
    end = step(start, wind_speed=10.0, wind_from_deg=0.0, dt=1.0, model="seed")
    d = math.hypot(*end.position_xz)
    assert d == pytest.approx(expected_d, abs=1e-9)
    assert end.speed_mps == pytest.approx(expected_d, abs=1e-9)
    assert end.time_s == 1.0


def test_seed_is_not_capped_at_hull_speed():
    # The original's model moves at the wind's own speed dead downwind: 30 m/s.
    speed = boat_speed(180, wind_speed=30.0, wind_from_deg=0, model="seed", boat_length=6.0)
    assert speed == pytest.approx(30.0)
    assert speed > hull_speed_mps(6.0)


def test_seed_upwind_position_unchanged():
    start = BoatState((3.0, -2.0), 10.0)
    end = step(start, wind_speed=20.0, wind_from_deg=0.0, dt=5.0, model="seed")
    assert end.position_xz == (3.0, -2.0)
    assert end.speed_mps == 0.0


# ------------------------------------------------------------- polar model

@pytest.mark.parametrize("twa, tws, expected", [
    (50, 2, 1.0), (50, 4, 3.0), (100, 2, 2.0), (100, 4, 6.0),   # nodes
    (75, 3, (1 + 3 + 2 + 6) / 4),                                 # centre: mean of 4
    (75, 2, 1.5), (50, 3, 2.0),                                   # edge midpoints
    (62.5, 2.5, 0.75 * 0.75 * 1 + 0.75 * 0.25 * 3 + 0.25 * 0.75 * 2 + 0.25 * 0.25 * 6),
    (50, 1, 0.5),       # below the first TWS: linear down to 0 at TWS 0
    (50, 0, 0.0),
    (100, 10, 6.0),     # above the last TWS: held
    (180, 4, 6.0),      # above the last TWA: held
    (49.9, 4, 0.0),     # no-go zone
    (0, 4, 0.0),
])
def test_polar_bilinear(small_polar, twa, tws, expected):
    assert small_polar.speed(twa, tws) == pytest.approx(expected, abs=1e-12)


def test_polar_vectorised(small_polar):
    values = small_polar.speed([50, 75, 20], [4, 3, 4])
    assert values.tolist() == pytest.approx([3.0, 3.0, 0.0])


@pytest.mark.parametrize("heading", [0, 30, 320, 44.9])
def test_polar_no_go_stands_still(heading):
    # Generic polar: no-go below 45°; wind from north.
    start = BoatState((1.0, 2.0), heading)
    end = step(start, wind_speed=8.0, wind_from_deg=0.0, dt=2.0)
    assert end.speed_mps == 0.0
    assert end.position_xz == (1.0, 2.0)
    assert end.boom_angle_deg == 0.0


@pytest.mark.parametrize("heading, tws_kn, expected_kn", [
    (90, 10, 5.6),    # beam reach, from the CSV: row 90, column 10 kn
    (45, 4, 2.2),     # heading 45 with wind from north: TWA 45, the first row
    (180, 8, 3.5),    # dead downwind, row 180, column 8 kn
    (240, 6, 4.1),    # TWA 120, column 6 kn
])
def test_generic_polar_nodes(heading, tws_kn, expected_kn):
    speed = boat_speed(heading, wind_speed=tws_kn * KNOT_MPS, wind_from_deg=0.0)
    assert speed == pytest.approx(expected_kn * KNOT_MPS, rel=1e-12)


def test_generic_polar_beam_reach_beats_run():
    # What the seed model gets wrong: a real boat is faster on a reach than running.
    reach = boat_speed(90, wind_speed=5.0, wind_from_deg=0.0)
    run = boat_speed(180, wind_speed=5.0, wind_from_deg=0.0)
    assert reach > run > 0


def test_hull_speed_value():
    # 2.43·√4 = 4.86 kn = 4.86·1852/3600 m/s.
    assert hull_speed_mps(4.0) == pytest.approx(4.86 * 1852 / 3600)
    assert hull_speed_mps(4.0) == pytest.approx(2.5002, abs=1e-4)


def test_hull_speed_cap(tmp_path):
    fast = load_polar(write(tmp_path, "twa_deg/tws_kn, 5, 30\n40, 100, 100\n180, 100, 100\n"))
    speed = boat_speed(90, wind_speed=10.0, wind_from_deg=0.0, polar=fast, boat_length=4.0)
    assert speed == pytest.approx(2.43 * 2.0 * KNOT_MPS)
    # A given waterline length overrides the boat length: 2.43·√9 = 7.29 kn.
    speed = boat_speed(90, wind_speed=10.0, wind_from_deg=0.0, polar=fast, boat_length=4.0,
                       waterline_length=9.0)
    assert speed == pytest.approx(7.29 * KNOT_MPS)


def test_generic_polar_capped_in_strong_wind():
    # Row 135 at 25 kn says 7.1 kn, above the 6 m boat's hull speed 5.95 kn.
    speed = boat_speed(45 + 90, wind_speed=25 * KNOT_MPS, wind_from_deg=0.0, boat_length=6.0)
    assert speed == pytest.approx(2.43 * math.sqrt(6.0) * KNOT_MPS)


def test_polar_units_knots_equal_mps(tmp_path):
    in_kn = load_polar(write(tmp_path, "twa_deg/tws_kn, 10, 20\n45, 4, 6\n180, 5, 8\n", "a.csv"))
    k = KNOT_MPS
    in_mps = load_polar(write(
        tmp_path, f"twa_deg/tws_mps, {10 * k!r}, {20 * k!r}\n45, {4 * k!r}, {6 * k!r}\n"
                  f"180, {5 * k!r}, {8 * k!r}\n", "b.csv"))
    for twa, tws in [(45, 10 * k), (100, 15 * k), (180, 20 * k)]:
        assert in_kn.speed(twa, tws) == pytest.approx(in_mps.speed(twa, tws), rel=1e-12)


def test_polar_path_accepted(tmp_path):
    path = write(tmp_path, SMALL_POLAR)
    assert boat_speed(50, wind_speed=4.0, wind_from_deg=0.0, polar=str(path),
                      boat_length=100.0) == pytest.approx(3.0)


# ------------------------------------------------------ malformed polar CSV

@pytest.mark.parametrize("text, reason", [
    ("", "polar_header"),
    ("twa,4,6\n45,1,2\n180,2,3\n", "polar_header"),
    ("twa_deg/tws_kn, 4, six\n45,1,2\n180,2,3\n", "polar_not_number"),
    ("twa_deg/tws_kn, 6, 4\n45,1,2\n180,2,3\n", "polar_axis"),          # TWS decreasing
    ("twa_deg/tws_kn, 0, 4\n45,1,2\n180,2,3\n", "polar_axis"),          # TWS 0
    ("twa_deg/tws_kn, 4, 6\n90,1,2\n45,2,3\n", "polar_axis"),           # TWA decreasing
    ("twa_deg/tws_kn, 4, 6\n45,1,2\n190,2,3\n", "polar_axis"),          # TWA > 180
    ("twa_deg/tws_kn, 4, 6\n45,1\n180,2,3\n", "polar_row_length"),
    ("twa_deg/tws_kn, 4, 6\n45,1,-2\n180,2,3\n", "polar_speed"),
    ("twa_deg/tws_kn, 4, 6\n45,1,nan\n180,2,3\n", "polar_speed"),
    ("twa_deg/tws_kn, 4, 6\n45,1,inf\n180,2,3\n", "polar_speed"),
    ("twa_deg/tws_kn, 4, 6\n45,1,2\n", "polar_size"),
    ("twa_deg/tws_kn, 4\n45,1\n180,2\n", "polar_size"),
])
def test_malformed_polar(tmp_path, text, reason):
    # The lower layer raises a plain ValueError about its file (no scene key) ...
    path = write(tmp_path, text)
    with pytest.raises(PolarFileError) as caught:
        load_polar(path)
    assert caught.value.reason_key == reason and caught.value.shown == str(path)
    assert "animation.polar" not in str(caught.value)
    # ... and the scene's validation names the parameter, in both languages.
    with pytest.raises(ParameterError) as named:
        apply_overrides(default_scene(), {"animation.motion": "polar", "animation.polar": str(path)})
    assert named.value.parameter == "animation.polar"
    assert named.value.reason_key == reason
    assert str(named.value).startswith("animation.polar = ")
    assert named.value.message("ru") != str(named.value)


def test_polar_missing_and_binary(tmp_path):
    with pytest.raises(PolarFileError) as caught:
        load_polar(tmp_path / "nope.csv")
    assert caught.value.reason_key == "file_exists"
    binary = tmp_path / "bin.csv"
    binary.write_bytes(b"\xff\xfe\x00\x81")
    with pytest.raises(PolarFileError) as caught:
        load_polar(binary)
    assert caught.value.reason_key == "polar_unreadable"


def test_malformed_polar_names_line(tmp_path):
    path = write(tmp_path, "# c\ntwa_deg/tws_kn, 4, 6\n45,1,2\n60,1,x\n180,2,3\n")
    with pytest.raises(PolarFileError) as caught:
        load_polar(path)
    assert caught.value.fields["line"] == 4
    with pytest.raises(ParameterError, match="line 4"):
        apply_overrides(default_scene(), {"animation.motion": "polar", "animation.polar": str(path)})


def test_new_message_keys_have_both_languages():
    for key in ("positive_number", "polar_header", "polar_not_number", "polar_axis",
                "polar_row_length", "polar_speed", "polar_size", "polar_unreadable",
                "polar_type"):
        assert set(MESSAGES[key]) == {"en", "ru"}


# ---------------------------------------------------- positions in the world

@pytest.mark.parametrize("heading, rotation, direction", [
    (0, 0, (1.0, 0.0)),      # north = +x
    (90, 0, (0.0, 1.0)),     # east = +z
    (180, 0, (-1.0, 0.0)),
    (270, 0, (0.0, -1.0)),
    (90, 90, (1.0, 0.0)),    # rotation 90: +x points east
    (0, 90, (0.0, -1.0)),    # ... and north is −z
])
def test_moves_along_heading_in_world(heading, rotation, direction):
    # Seed model, wind from dead astern: speed = wind speed = 2 m/s, 3 s → 6 m.
    start = BoatState((10.0, 20.0), heading)
    end = step(start, wind_speed=2.0, wind_from_deg=(heading + 180) % 360, dt=3.0,
               model="seed", rotation_deg=rotation)
    assert end.position_xz[0] == pytest.approx(10.0 + 6.0 * direction[0], abs=1e-12)
    assert end.position_xz[1] == pytest.approx(20.0 + 6.0 * direction[1], abs=1e-12)
    assert end.heading_deg == start.heading_deg


def test_polar_step_distance():
    start = BoatState((0.0, 0.0), 90.0)
    end = step(start, wind_speed=10 * KNOT_MPS, wind_from_deg=0.0, dt=4.0)
    assert end.position_xz[1] == pytest.approx(4.0 * 5.6 * KNOT_MPS)
    assert end.position_xz[0] == pytest.approx(0.0, abs=1e-12)


# ------------------------------------------------------------------- boom

@pytest.mark.parametrize("heading, wind_from, expected", [
    (0, 0, 0.0),        # head to wind: luffs on the centre line
    (30, 0, 0.0),       # inside no-go
    (45, 0, 5.0),       # close-hauled, wind (north) over port → boom to starboard
    (315, 0, -5.0),     # close-hauled, wind over starboard → boom to port
    (90, 0, 30.0),      # beam reach, wind over port: 5 + 75·45/135
    (270, 0, -30.0),
    (135, 0, 55.0),     # broad reach: 5 + 75·90/135
    (180, 0, 80.0),     # dead run: fully out, to starboard by convention
])
def test_boom_angle(heading, wind_from, expected):
    assert boom_angle(heading, wind_from) == pytest.approx(expected, abs=1e-9)


def test_boom_in_state_and_no_wind():
    moving = step(BoatState((0.0, 0.0), 90.0), wind_speed=5.0, wind_from_deg=0.0, dt=1.0)
    assert moving.boom_angle_deg == pytest.approx(30.0)
    calm = step(BoatState((0.0, 0.0), 90.0), wind_speed=0.0, wind_from_deg=0.0, dt=1.0)
    assert calm.boom_angle_deg == 0.0
    assert calm.speed_mps == 0.0


# ------------------------------------------------------------- trajectory

def test_trajectory_length_and_determinism():
    init = initial_state((0.0, 0.0), 100.0, wind_speed=6.0, wind_from_deg=20.0)
    kwargs = dict(wind_speed=6.0, wind_from_deg=20.0, boat_length=6.0)
    first = trajectory(init, 25, 0.5, **kwargs)
    second = trajectory(init, 25, 0.5, **kwargs)
    assert len(first) == 25
    assert first[0] is init
    assert first == second
    assert first[-1].time_s == pytest.approx(12.0)
    # Constant speed in a steady wind: distance = speed · 24 · 0.5.
    dist = math.hypot(first[-1].position_xz[0], first[-1].position_xz[1])
    assert dist == pytest.approx(init.speed_mps * 12.0)


def test_initial_state_sets_speed_and_boom():
    init = initial_state([1.0, 2.0], 90.0, wind_speed=10 * KNOT_MPS, wind_from_deg=0.0)
    assert init.position_xz == (1.0, 2.0)
    assert init.speed_mps == pytest.approx(5.6 * KNOT_MPS)
    assert init.boom_angle_deg == pytest.approx(30.0)
    assert init.time_s == 0.0


def test_trajectory_one_frame():
    init = BoatState((0.0, 0.0), 0.0)
    assert trajectory(init, 1, 1.0, wind_speed=5.0, wind_from_deg=0.0) == [init]


# ------------------------------------------------------------- validation

# The motion functions are a lower layer (SPEC §20): they raise plain ValueError naming
# their own arguments; the scene's boundary names the scene keys.

@pytest.mark.parametrize("dt", [0.0, -1.0, float("nan"), float("inf"), "1", True])
def test_bad_dt(dt):
    with pytest.raises(ValueError, match="^dt must be") as caught:
        step(BoatState((0.0, 0.0), 0.0), wind_speed=5.0, wind_from_deg=0.0, dt=dt)
    assert not isinstance(caught.value, ParameterError)


@pytest.mark.parametrize("frames", [0, -3, 2.5, 3.0, "10", True, None])
def test_bad_frames(frames):
    with pytest.raises(ValueError, match="^n_frames must be an integer"):
        trajectory(BoatState((0.0, 0.0), 0.0), frames, 1.0, wind_speed=5.0, wind_from_deg=0.0)


@pytest.mark.parametrize("model", ["Polar", "vpp", "", None])
def test_bad_model(model):
    with pytest.raises(ValueError, match="^model must be one of"):
        step(BoatState((0.0, 0.0), 0.0), wind_speed=5.0, wind_from_deg=0.0, dt=1.0, model=model)


@pytest.mark.parametrize("kwargs, argument", [
    (dict(wind_speed=-1.0), "wind_speed"),
    (dict(wind_speed=float("nan")), "wind_speed"),
    (dict(wind_from_deg=float("inf")), "wind_from_deg"),
    (dict(boat_length=0.0), "boat_length"),
    (dict(polar=42), "polar"),
])
def test_bad_inputs_named(kwargs, argument):
    args = dict(wind_speed=5.0, wind_from_deg=0.0, boat_length=6.0)
    args.update(kwargs)
    with pytest.raises(ValueError, match=f"^{argument} must") as caught:
        boat_speed(90.0, **args)
    assert not isinstance(caught.value, ParameterError)


def test_the_table_not_the_motion_model_caps_the_wind():
    """41 m/s is past the scene's range (the table refuses it) but not the model's contract."""
    assert boat_speed(90.0, wind_speed=41.0, wind_from_deg=0.0, boat_length=6.0) > 0.0


def test_generic_polar_shape():
    polar = generic_polar()
    assert polar.no_go_deg == 45.0
    assert polar.twa_deg[-1] == 180.0
    assert polar.speed_mps.shape == (len(polar.twa_deg), len(polar.tws_mps))
    assert (polar.speed_mps > 0).all()
