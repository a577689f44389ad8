"""Tests of oceanboat.sky.sun against references written elsewhere.

References: NREL SPA (Reda & Andreas 2004) through pvlib's ``nrel_numpy``
(a test-only dependency), the SPA paper's worked example, Kasten & Young's
(1989) table, SPEC §3's Meinel figures, and Mitsuba's ``sunsky`` emitter.
"""

from __future__ import annotations

import datetime as dt
import json
import math
import subprocess
import sys
import zoneinfo

import numpy as np
import pandas as pd
import pvlib
import pytest

from oceanboat.scene.errors import ParameterError
from oceanboat.scene.frame import compass_to_world
from oceanboat.scene.params import DATETIME_EXAMPLE
from oceanboat.sky.sun import (
    REC709_LUMINANCE,
    air_mass,
    direct_normal_irradiance,
    refraction_deg,
    sun_angles,
    sun_angular_radius_deg,
    sun_position,
    sun_rgb_irradiance,
    sunsky_direction_to_world,
)

# Tolerances [deg], with their reasons.
#: SPEC §3: the precise model against SPA, 1990–2050, |lat| ≤ 66°. Measured
#: 0.005° (angular separation); azimuth errors are weighted by cos(elevation),
#: their length on the sky, since near the zenith azimuth is ill-defined.
SPA_TOLERANCE = 0.02
#: One hand-picked published case, measured 0.0003°.
SPA_EXAMPLE_TOLERANCE = 0.002
#: The simple model's error table in docs/sun.md is reproduced to this margin
#: (10-minute steps here, 1-minute steps for the doc).
SIMPLE_TABLE_MARGIN = 0.3
#: sunsky runs PSA (good to 0.0083° in double precision) in float32 in
#: Mitsuba 3.9.1: measured up to 0.043° from SPA over 1999–2015, while this
#: module is within 0.0005° of SPA at the same points. A mirrored or rotated
#: compass would be off by degrees.
SUNSKY_TOLERANCE = 0.06


def _separation_deg(elevation_a, azimuth_a, elevation_b, azimuth_b):
    a = compass_to_world(azimuth_a, elevation_a)
    b = compass_to_world(azimuth_b, elevation_b)
    return np.degrees(np.arccos(np.clip(np.sum(a * b, axis=-1), -1.0, 1.0)))


def _azimuth_difference(a, b):
    return np.abs((np.asarray(a) - np.asarray(b) + 180.0) % 360.0 - 180.0)


def _spa(times: pd.DatetimeIndex, latitude, longitude, **kwargs):
    return pvlib.solarposition.get_solarposition(times, latitude, longitude,
                                                 method="nrel_numpy", **kwargs)


# ---------------------------------------------------------------------------
# The precise model against SPA
# ---------------------------------------------------------------------------

def _random_cases(seed: int, first_year: int, last_year: int, places: int = 25,
                  times_per_place: int = 20):
    """Random places (|lat| ≤ 66°) and random UTC times; SPA at each."""
    rng = np.random.default_rng(seed)
    start = pd.Timestamp(f"{first_year}-01-01", tz="UTC").value / 1e9
    stop = pd.Timestamp(f"{last_year + 1}-01-01", tz="UTC").value / 1e9
    for _ in range(places):
        latitude = rng.uniform(-66.0, 66.0)
        longitude = rng.uniform(-180.0, 180.0)
        seconds = np.sort(rng.uniform(start, stop, times_per_place)).round()
        # Each time in a zone of its own (whole hours), to exercise the offset.
        offset = dt.timezone(dt.timedelta(hours=int(rng.integers(-12, 15))))
        times = pd.to_datetime(seconds, unit="s", utc=True)
        yield latitude, longitude, times, [t.astimezone(offset) for t in times.to_pydatetime()]


PERIODS = [(1990, 2004), (2005, 2019), (2020, 2034), (2035, 2050)]


@pytest.mark.parametrize(("first_year", "last_year"), PERIODS)
def test_precise_agrees_with_spa(first_year, last_year):
    errors_elevation, errors_azimuth, separations = [], [], []
    for latitude, longitude, times, aware in _random_cases(first_year, first_year, last_year):
        spa = _spa(times, latitude, longitude)
        elevation, azimuth = sun_angles(aware, latitude, longitude)
        up = spa["elevation"].to_numpy() > 0.0
        errors_elevation.append(np.abs(elevation - spa["elevation"].to_numpy())[up])
        errors_azimuth.append((_azimuth_difference(azimuth, spa["azimuth"].to_numpy())
                               * np.cos(np.radians(spa["elevation"].to_numpy())))[up])
        separations.append(_separation_deg(elevation, azimuth, spa["elevation"].to_numpy(),
                                           spa["azimuth"].to_numpy())[up])
    errors_elevation = np.concatenate(errors_elevation)
    assert errors_elevation.size > 150  # about half of the 500 samples are by day
    assert errors_elevation.max() < SPA_TOLERANCE
    assert np.concatenate(errors_azimuth).max() < SPA_TOLERANCE
    assert np.concatenate(separations).max() < SPA_TOLERANCE


def test_apparent_elevation_agrees_with_spa():
    """Refraction: Sæmundsson at 1010 hPa, 10 °C, the same formula as SPA's."""
    for latitude, longitude, times, aware in _random_cases(7, 1990, 2050, places=10):
        spa = _spa(times, latitude, longitude, pressure=101000.0, temperature=10.0)
        elevation, _ = sun_angles(aware, latitude, longitude, refraction=True)
        up = spa["elevation"].to_numpy() > 0.0
        error = np.abs(elevation - spa["apparent_elevation"].to_numpy())[up]
        assert error.max() < SPA_TOLERANCE


def test_spa_paper_example():
    """Reda & Andreas (2004), Table A4.1: Golden, Colorado."""
    when = dt.datetime(2003, 10, 17, 12, 30, 30, tzinfo=dt.timezone(dt.timedelta(hours=-7)))
    sun = sun_position(when, 39.742476, -105.1786)
    # The paper's topocentric zenith 50.11162° is refracted at 820 mbar, 11 °C.
    apparent_zenith = 90.0 - (sun.elevation_deg + refraction_deg(sun.elevation_deg, 820.0, 11.0))
    assert apparent_zenith == pytest.approx(50.11162, abs=SPA_EXAMPLE_TOLERANCE)
    assert sun.azimuth_deg == pytest.approx(194.34024, abs=SPA_EXAMPLE_TOLERANCE)
    # Geometric zenith from SPA itself for the same inputs (ΔT = 67 s as in the paper).
    spa = _spa(pd.DatetimeIndex([pd.Timestamp(when)]), 39.742476, -105.1786,
               altitude=1830.14, pressure=82000.0, temperature=11.0, delta_t=67.0)
    assert sun.zenith_deg == pytest.approx(spa["zenith"].iloc[0], abs=SPA_EXAMPLE_TOLERANCE)
    assert sun.zenith_deg - apparent_zenith == pytest.approx(0.0167, abs=0.0005)


# ---------------------------------------------------------------------------
# The simple model: formula and its error table (docs/sun.md)
# ---------------------------------------------------------------------------

CET = dt.timezone(dt.timedelta(hours=1))

#: (city, latitude, longitude, clock zone, max elevation error, max azimuth
#: error) over 2024, sun above 5°; the same figures as docs/sun.md.
SIMPLE_TABLE = [
    ("Vienna", 48.21, 16.37, CET, 4.2, 6.1),
    ("Madrid", 40.42, -3.70, CET, 16.7, 57.1),
    ("Vienna", 48.21, 16.37, zoneinfo.ZoneInfo("Europe/Vienna"), 10.3, 31.2),
    ("Madrid", 40.42, -3.70, zoneinfo.ZoneInfo("Europe/Madrid"), 26.9, 91.0),
]


@pytest.mark.parametrize(("city", "latitude", "longitude", "zone", "max_elevation",
                          "max_azimuth"), SIMPLE_TABLE,
                         ids=[f"{row[0]}-{row[3]}" for row in SIMPLE_TABLE])
def test_simple_model_error_table(city, latitude, longitude, zone, max_elevation,
                                  max_azimuth):
    times = pd.date_range("2024-01-01", "2025-01-01", freq="10min", tz="UTC",
                          inclusive="left")
    spa = _spa(times, latitude, longitude)
    up = spa["elevation"].to_numpy() > 5.0
    aware = [t.astimezone(zone) for t in times[up].to_pydatetime()]
    elevation, azimuth = sun_angles(aware, latitude, longitude, model="simple")
    error_elevation = np.abs(elevation - spa["elevation"].to_numpy()[up]).max()
    error_azimuth = _azimuth_difference(azimuth, spa["azimuth"].to_numpy()[up]).max()
    assert error_elevation == pytest.approx(max_elevation, abs=SIMPLE_TABLE_MARGIN)
    assert error_azimuth == pytest.approx(max_azimuth, abs=SIMPLE_TABLE_MARGIN)


def test_simple_model_formula_at_noon():
    """SPEC §3: at 12:00 on the clock ω = 0: h = 90° − φ + δ, sun due south."""
    when = dt.datetime(2024, 6, 1, 12, 0, tzinfo=CET)
    days = (dt.datetime(2024, 6, 1, 12) - dt.datetime(2024, 3, 21)).total_seconds() / 86400.0
    declination = 23.44 * math.sin(2.0 * math.pi * days / 365.25)
    sun = sun_position(when, 48.21, 16.37, model="simple")
    assert sun.elevation_deg == pytest.approx(90.0 - 48.21 + declination, abs=1e-9)
    assert sun.azimuth_deg == pytest.approx(180.0, abs=1e-9)


def test_simple_model_reads_the_clock_and_ignores_longitude():
    here = sun_position(dt.datetime(2024, 5, 2, 9, 30, tzinfo=CET), 40.0, -3.7, model="simple")
    there = sun_position(dt.datetime(2024, 5, 2, 9, 30, tzinfo=dt.timezone(dt.timedelta(hours=9))),
                         40.0, 140.0, model="simple")
    assert here.elevation_deg == pytest.approx(there.elevation_deg, abs=1e-12)
    assert here.azimuth_deg == pytest.approx(there.azimuth_deg, abs=1e-12)
    assert here.azimuth_deg < 180.0  # morning: the sun is in the east


# ---------------------------------------------------------------------------
# Frame, rotation, output
# ---------------------------------------------------------------------------

# March equinox 2024: 03:06 UTC. On the equator at Greenwich the sun rises due
# east at 12:00 − 6 h − equation of time (−7.5 min) ≈ 06:07.5 UTC and climbs
# vertically at 15°/h: at 06:30 it is 5.6° up, due east.
EQUINOX_SUNRISE = dt.datetime(2024, 3, 20, 6, 30, tzinfo=dt.UTC)


@pytest.mark.parametrize(("rotation", "expected"), [
    (0.0, (0.0, 0.0, 1.0)),     # east is +z
    (90.0, (1.0, 0.0, 0.0)),    # +x points east
    (180.0, (0.0, 0.0, -1.0)),  # +x points south, east is −z
])
def test_east_sun_direction(rotation, expected):
    sun = sun_position(EQUINOX_SUNRISE, 0.0, 0.0, rotation_deg=rotation)
    assert sun.azimuth_deg == pytest.approx(90.0, abs=0.5)
    assert sun.elevation_deg == pytest.approx(5.6, abs=0.2)
    assert np.degrees(np.arccos(np.dot(sun.direction, expected))) == pytest.approx(
        sun.elevation_deg, abs=0.5)


@pytest.mark.parametrize("rotation", [0.0, 37.5, -120.0])
@pytest.mark.parametrize("model", ["precise", "simple"])
def test_direction_matches_angles(model, rotation):
    when = dt.datetime(2030, 7, 4, 15, 20, tzinfo=zoneinfo.ZoneInfo("America/New_York"))
    sun = sun_position(when, 40.7, -74.0, model=model, rotation_deg=rotation)
    direction = np.array(sun.direction)
    assert np.linalg.norm(direction) == pytest.approx(1.0, abs=1e-12)
    assert direction[1] == pytest.approx(math.sin(math.radians(sun.elevation_deg)), abs=1e-12)
    # frame.py: compass azimuth A lies at world angle A − rotation from +x toward +z.
    world_angle = math.degrees(math.atan2(direction[2], direction[0]))
    assert (world_angle + rotation - sun.azimuth_deg + 180.0) % 360.0 - 180.0 == pytest.approx(
        0.0, abs=1e-9)
    assert sun.zenith_deg == pytest.approx(90.0 - sun.elevation_deg, abs=1e-12)
    assert 0.0 <= sun.azimuth_deg < 360.0


def test_noon_sun_is_south_in_the_north():
    sun = sun_position(dt.datetime(2024, 12, 21, 12, 0, tzinfo=CET), 52.0, 15.0)
    assert sun.direction[0] < -0.5 and abs(sun.direction[2]) < 0.1  # −x is south


def test_refraction_raises_the_sun():
    when = dt.datetime(2024, 6, 21, 20, 30, tzinfo=zoneinfo.ZoneInfo("Europe/Vienna"))
    geometric = sun_position(when, 48.21, 16.37)
    apparent = sun_position(when, 48.21, 16.37, refraction=True)
    assert 0.0 < geometric.elevation_deg < 5.0
    assert apparent.elevation_deg - geometric.elevation_deg == pytest.approx(
        refraction_deg(geometric.elevation_deg), abs=1e-12)
    assert 0.15 < apparent.elevation_deg - geometric.elevation_deg < 0.5
    assert apparent.azimuth_deg == geometric.azimuth_deg


def test_to_dict_is_json():
    when = dt.datetime(2024, 6, 21, 12, 0, tzinfo=dt.timezone(dt.timedelta(hours=2)))
    data = json.loads(json.dumps(sun_position(when, 48.21, 16.37).to_dict()))
    assert {"elevation_deg", "azimuth_deg", "zenith_deg", "direction", "model", "datetime",
            "latitude", "longitude"} <= set(data)
    assert data["datetime"] == "2024-06-21T12:00:00+02:00"
    assert data["model"] == "precise" and len(data["direction"]) == 3


def test_no_mitsuba_import():
    code = "import sys, oceanboat.sky.sun; sys.exit('mitsuba' in sys.modules or 'drjit' in sys.modules)"
    assert subprocess.run([sys.executable, "-c", code], check=False).returncode == 0


# ---------------------------------------------------------------------------
# Bad input
# ---------------------------------------------------------------------------

GOOD_TIME = dt.datetime(2024, 6, 21, 12, 0, tzinfo=dt.UTC)


# The sun's functions are a lower layer (SPEC §20): a plain ValueError naming their own
# argument; `oceanboat sun` and the scene's boundary name the parameters (tests/test_redteam.py).
@pytest.mark.parametrize(("when", "latitude", "longitude", "kwargs", "argument"), [
    (dt.datetime(2024, 6, 21, 12, 0), 48.0, 16.0, {}, "when"),
    ("2024-06-21T12:00:00+02:00", 48.0, 16.0, {}, "when"),
    (GOOD_TIME, 90.5, 16.0, {}, "latitude_deg"),
    (GOOD_TIME, float("nan"), 16.0, {}, "latitude_deg"),
    (GOOD_TIME, 48.0, -180.01, {}, "longitude_deg"),
    (GOOD_TIME, 48.0, "east", {}, "longitude_deg"),
    (GOOD_TIME, 48.0, 16.0, {"model": "noaa"}, "model"),
    (GOOD_TIME, 48.0, 16.0, {"rotation_deg": float("inf")}, "rotation_deg"),
])
def test_bad_input_is_refused(when, latitude, longitude, kwargs, argument):
    with pytest.raises(ValueError) as caught:
        sun_position(when, latitude, longitude, **kwargs)
    assert not isinstance(caught.value, ParameterError)
    assert str(caught.value).startswith(argument)


def test_naive_datetime_message_gives_an_example():
    with pytest.raises(ValueError) as caught:
        sun_position(dt.datetime(2024, 6, 21, 12, 0), 48.0, 16.0)
    assert DATETIME_EXAMPLE in str(caught.value) and "UTC offset" in str(caught.value)


# ---------------------------------------------------------------------------
# Air mass, irradiance, colour, angular size
# ---------------------------------------------------------------------------

@pytest.mark.parametrize(("elevation", "expected", "tolerance"), [
    (90.0, 1.0, 0.001),
    (30.0, 2.0, 0.01),       # high sun: the plane-parallel secant law 1/sin h
    (0.0, 37.920, 0.01),     # Kasten & Young (1989): 37.920 at zenith angle 90°
])
def test_air_mass_kasten_young(elevation, expected, tolerance):
    assert air_mass(elevation) == pytest.approx(expected, abs=tolerance)


def test_air_mass_below_horizon_is_infinite_and_bad_input_refused():
    assert air_mass(-0.01) == math.inf
    assert all(math.isfinite(air_mass(h)) for h in np.linspace(0.0, 90.0, 181))
    for bad in (float("nan"), 90.5, -91.0):
        with pytest.raises(ValueError):
            air_mass(bad)


@pytest.mark.parametrize(("elevation", "expected"), [(90.0, 947.0), (10.0, 431.0),
                                                     (2.0, 94.0), (-0.5, 0.0)])
def test_meinel_direct_normal_irradiance(elevation, expected):
    """SPEC §3 figures, to a watt."""
    assert direct_normal_irradiance(elevation) == pytest.approx(expected, abs=1.0)


@pytest.mark.parametrize("elevation", [90.0, 45.0, 10.0, 2.0, 0.0])
def test_rgb_luminance_is_the_meinel_irradiance(elevation):
    rgb = sun_rgb_irradiance(elevation, intensity=2.5)
    assert rgb.shape == (3,) and np.all(rgb > 0.0)
    assert float(np.dot(REC709_LUMINANCE, rgb)) == pytest.approx(
        2.5 * direct_normal_irradiance(elevation) / 1000.0, rel=1e-12)


def test_rgb_white_at_zenith_and_redder_when_low():
    zenith = sun_rgb_irradiance(90.0)
    assert zenith.max() / zenith.min() < 1.001
    ratios = [sun_rgb_irradiance(h)[2] / sun_rgb_irradiance(h)[0] for h in (60.0, 20.0, 5.0, 1.0)]
    assert all(a > b for a, b in zip(ratios, ratios[1:], strict=False))
    assert ratios[-1] < 0.1  # a low sun is orange-red
    assert np.all(sun_rgb_irradiance(-2.0) == 0.0)
    with pytest.raises(ValueError, match="^intensity"):
        sun_rgb_irradiance(30.0, intensity=-1.0)


def test_angular_radius():
    assert sun_angular_radius_deg() == pytest.approx(0.2664, abs=1e-4)
    # The sun's mean semi-diameter, 959.63″ (Astronomical Almanac), to 1″.
    assert sun_angular_radius_deg() * 3600.0 == pytest.approx(959.63, abs=1.0)
    assert sun_angular_radius_deg(10.0, 1.0) == pytest.approx(math.degrees(math.asin(0.1)))
    with pytest.raises(ValueError, match="^radius_m"):
        sun_angular_radius_deg(1.0, 2.0)
    with pytest.raises(ValueError, match="^radius_m"):
        sun_angular_radius_deg(1.0e11, 0.0)


# ---------------------------------------------------------------------------
# Mitsuba's sunsky computes the same direction
# ---------------------------------------------------------------------------

SUNSKY_CASES = [
    # latitude, longitude, local time (standard time, no DST, as sunsky wants)
    (48.21, 16.37, dt.datetime(2010, 6, 21, 9, 0, 0, tzinfo=CET)),
    (48.21, 16.37, dt.datetime(2010, 6, 21, 17, 45, 30, tzinfo=CET)),
    (-33.87, 151.21, dt.datetime(2005, 1, 10, 8, 30, 0,
                                 tzinfo=dt.timezone(dt.timedelta(hours=10)))),
    (64.15, -21.94, dt.datetime(2014, 3, 1, 13, 10, 0, tzinfo=dt.UTC)),
    (1.29, 103.85, dt.datetime(1999, 9, 23, 12, 5, 0,
                               tzinfo=dt.timezone(dt.timedelta(hours=8)))),
]


def _sunsky(mi, latitude, longitude, when):
    return mi.load_dict({
        "type": "sunsky", "latitude": latitude, "longitude": longitude,
        "timezone": when.utcoffset().total_seconds() / 3600.0,
        "year": when.year, "month": when.month, "day": when.day,
        "hour": when.hour, "minute": when.minute, "second": when.second})


@pytest.mark.parametrize(("latitude", "longitude", "when"), SUNSKY_CASES)
@pytest.mark.parametrize("rotation", [0.0, 75.0])
def test_sunsky_agrees(mi, latitude, longitude, when, rotation):
    emitter = _sunsky(mi, latitude, longitude, when)
    reported = np.array(mi.traverse(emitter)["sun_direction"], dtype=float).reshape(3)
    ours = sun_position(when, latitude, longitude, rotation_deg=rotation)
    assert ours.elevation_deg > 1.0  # sunsky refuses to load below the horizon
    theirs = sunsky_direction_to_world(reported, rotation)
    separation = math.degrees(math.acos(min(1.0, float(np.dot(theirs, ours.direction)))))
    assert separation < SUNSKY_TOLERANCE


def test_sunsky_with_our_direction_puts_its_sun_there(mi):
    """The lead's recipe: to_world turns sunsky's +Z to world +y; pass our vector."""
    sun = sun_position(dt.datetime(2010, 6, 21, 9, 0, tzinfo=CET), 48.21, 16.37)
    emitter = mi.load_dict({"type": "sunsky", "sun_direction": list(sun.direction),
                            "to_world": mi.ScalarTransform4f().rotate([1, 0, 0], -90)})

    def radiance(direction):
        si = mi.SurfaceInteraction3f()
        si.wi = mi.Vector3f(*[-float(c) for c in direction])
        return float(np.mean(np.array(emitter.eval(si))))

    mirrored = np.array(sun.direction) * np.array([-1.0, 1.0, 1.0])
    assert radiance(sun.direction) > 1000.0 * radiance(mirrored)
    assert radiance([0.0, 1.0, 0.0]) > radiance([0.0, -0.2, 0.98])  # zenith lit, not below
