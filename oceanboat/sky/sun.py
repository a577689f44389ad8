"""The sun: its position from date, time and place, and its clear-sky light.

Two position models (SPEC §3, details and measured accuracy in docs/sun.md):

``"precise"`` (default)
    Meeus's solar coordinates (*Astronomical Algorithms*, 2nd ed., 1998,
    ch. 25, the series behind NOAA's solar calculator) with the perturbations
    by Venus, Jupiter and the Moon and the long-period term of Meeus's
    *Astronomical Formulae for Calculators* (4th ed., 1988, ch. 18), the four
    main nutation terms and aberration (ch. 22/25), ΔT (Espenak & Meeus
    polynomials), apparent sidereal time (ch. 12) and topocentric parallax
    (ch. 40) for an observer at sea level. Against NREL SPA (Reda & Andreas
    2004, pvlib's ``nrel_numpy``) over 1990–2050, |latitude| ≤ 66°, sun above
    the horizon, the largest angular separation measured is 0.005°.
``"simple"``
    The original program's formulas, kept for comparison: no longitude, no
    equation of time, the clock time taken as solar time. Errors of several
    degrees (17° at Madrid) are expected; docs/sun.md has the table.

Directions are unit vectors toward the sun in the world frame of
:mod:`oceanboat.scene.frame` (+x north, +y up, +z east, turned by the scene
rotation ``rotation_deg``). Azimuths are degrees clockwise from north in
[0, 360); elevations are degrees above the horizon.

Light: Kasten & Young (1989) air mass, Meinel & Meinel (1976) clear-sky
direct normal irradiance, and a Rayleigh-reddened linear RGB colour
(Rec. 709 primaries) whose luminance is that irradiance.

Everything here is numpy and the standard library: ``oceanboat sun`` answers
without loading Mitsuba.
"""

from __future__ import annotations

import datetime as _dt
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from oceanboat.scene.frame import compass_to_world
from oceanboat.scene.params import DATETIME_EXAMPLE

# --------------------------------------------------------------------------
# Constants (the one place for them)
# --------------------------------------------------------------------------

#: Position models accepted by :func:`sun_position` (``sun.model``).
MODELS = ("precise", "simple")

#: Mean Earth–sun distance [m] (1 au, rounded as in SPEC §2's default).
SUN_DISTANCE_M = 1.496e11
#: Nominal solar radius [m] (IAU 2015 Resolution B3).
SUN_RADIUS_M = 6.957e8

#: Meinel's extraterrestrial irradiance [W m⁻²] and the constants of his
#: clear-sky model DNI = S · 0.7^(AM^0.678) (Meinel & Meinel 1976).
MEINEL_SOLAR_CONSTANT_W_M2 = 1353.0
MEINEL_TRANSMITTANCE = 0.7
MEINEL_EXPONENT = 0.678

#: Luminance weights of linear Rec. 709 RGB (Mitsuba's rgb variants).
REC709_LUMINANCE = (0.2126, 0.7152, 0.0722)
#: Dominant wavelengths [µm] of the Rec. 709 red, green and blue primaries,
#: at which the Rayleigh optical depth of each channel is taken.
RGB_WAVELENGTHS_UM = (0.611, 0.549, 0.464)

#: Refraction (Sæmundsson 1986, as in NREL SPA) is applied down to this
#: geometric elevation [deg]: the sun's upper limb (0.26667°) plus the
#: refraction at the horizon (0.5667°), SPA's cut-off.
REFRACTION_LIMIT_DEG = -(0.26667 + 0.5667)
#: Reference conditions of Sæmundsson's formula [hPa, °C].
STANDARD_PRESSURE_HPA = 1010.0
STANDARD_TEMPERATURE_C = 10.0


_J2000 = 2451545.0  # Julian day of 2000-01-01 12:00 TT
_UNIX_EPOCH_JD = 2440587.5  # Julian day of 1970-01-01 00:00 UTC
_EARTH_FLATTENING_RATIO = 0.99664719  # b/a of the Earth ellipsoid (Meeus ch. 11)
_SOLAR_PARALLAX_DEG = 8.794 / 3600.0  # equatorial horizontal parallax at 1 au


@dataclass(frozen=True)
class SunPosition:
    """Where the sun is, for one time and place.

    Attributes
    ----------
    elevation_deg
        Degrees above the horizon, −90 to 90 (apparent, with refraction, when
        it was asked for; geometric otherwise).
    azimuth_deg
        Compass azimuth, degrees clockwise from north, in [0, 360).
    zenith_deg
        90° − ``elevation_deg``.
    direction
        Unit vector (x, y, z) toward the sun in the world frame
        (:mod:`oceanboat.scene.frame`), turned by ``rotation_deg``.
    model
        ``"precise"`` or ``"simple"``.
    datetime
        The aware datetime given.
    latitude_deg, longitude_deg
        The place: degrees north, degrees east.
    rotation_deg
        The scene rotation used for ``direction``.
    refraction
        Whether ``elevation_deg`` includes atmospheric refraction.
    """

    elevation_deg: float
    azimuth_deg: float
    zenith_deg: float
    direction: tuple[float, float, float]
    model: str
    datetime: _dt.datetime
    latitude_deg: float
    longitude_deg: float
    rotation_deg: float = 0.0
    refraction: bool = False

    @property
    def above_horizon(self) -> bool:
        """True when the sun's centre is above the horizon (elevation > 0)."""
        return self.elevation_deg > 0.0

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready values (floats, strings, lists; the datetime in ISO 8601)."""
        return {
            "datetime": self.datetime.isoformat(),
            "latitude": self.latitude_deg,
            "longitude": self.longitude_deg,
            "model": self.model,
            "refraction": self.refraction,
            "rotation": self.rotation_deg,
            "elevation_deg": self.elevation_deg,
            "azimuth_deg": self.azimuth_deg,
            "zenith_deg": self.zenith_deg,
            "direction": list(self.direction),
            "above_horizon": self.above_horizon,
        }


# --------------------------------------------------------------------------
# Validation at the boundary
# --------------------------------------------------------------------------

def _number(argument: str, value: Any, low: float | None = None,
            high: float | None = None) -> float:
    """``value`` as a float, or a ValueError naming the function's ``argument``.

    The sun's functions are a lower layer (SPEC §20): they state their own
    contract; the scene's parameter table and its messages name the scene keys.
    """
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ValueError(f"{argument} must be a number, not {value!r}")
    number = float(value)
    if low is not None and high is not None:
        if not low <= number <= high:  # also refuses NaN
            raise ValueError(f"{argument} must be from {low:g} to {high:g}, not {value!r}")
    elif not math.isfinite(number):
        raise ValueError(f"{argument} must be finite, not {value!r}")
    return number


def _aware(when: Any) -> _dt.datetime:
    """``when`` if it is a time-zone-aware datetime, else a ValueError."""
    if not isinstance(when, _dt.datetime):
        raise ValueError(f"when must be a datetime with its UTC offset, e.g. {DATETIME_EXAMPLE}, "
                         f"not {when!r}")
    if when.tzinfo is None or when.utcoffset() is None:
        # As pvlib does: a naive time could be UTC or local, a 1–14 h ambiguity.
        raise ValueError(f"when = {when.isoformat()} has no UTC offset (it could be UTC or local "
                         f"time); give one, e.g. {DATETIME_EXAMPLE}")
    return when


def _model(model: Any) -> str:
    if model not in MODELS:
        raise ValueError(f"model must be one of {', '.join(MODELS)}, not {model!r}")
    return model


# --------------------------------------------------------------------------
# The two models (vectorised over times; angles in degrees)
# --------------------------------------------------------------------------

def delta_t_seconds(year) -> np.ndarray:
    """ΔT = TT − UT [s] for decimal ``year`` (scalar or array).

    Espenak & Meeus (NASA, *Five Millennium Canon of Solar Eclipses*, 2006)
    polynomials for 1986–2150, their long-term parabola outside. One minute
    of ΔT moves the sun by 0.0007°, so the spread of predictions after today
    does not matter here.
    """
    y = np.asarray(year, dtype=float)
    t = y - 2000.0
    u = (y - 1820.0) / 100.0
    long_term = -20.0 + 32.0 * u * u
    return np.select(
        [(y >= 1986) & (y < 2005), (y >= 2005) & (y < 2050), (y >= 2050) & (y < 2150)],
        [63.86 + t * (0.3345 + t * (-0.060374 + t * (0.0017275 + t * (0.000651814
                                                                    + t * 0.00002373599)))),
         62.92 + t * (0.32217 + t * 0.005589),
         long_term - 0.5628 * (2150.0 - y)],
        long_term)


def _precise_angles(jd_ut, latitude_deg, longitude_deg):
    """Geometric topocentric (elevation, azimuth) [deg] for Julian days (UT)."""
    jd_ut = np.asarray(jd_ut, dtype=float)
    sin, cos, rad = np.sin, np.cos, np.radians
    jde = jd_ut + delta_t_seconds(2000.0 + (jd_ut - _J2000) / 365.25) / 86400.0
    t = (jde - _J2000) / 36525.0  # Julian centuries of TT from J2000

    # Geometric longitude of the sun, mean equinox of date (Meeus eq. 25.2–25.4).
    l0 = 280.46646 + t * (36000.76983 + t * 0.0003032)
    m = rad(357.52911 + t * (35999.05029 - t * 0.0001537))
    e = 0.016708634 - t * (0.000042037 + t * 0.0000001267)
    c = ((1.914602 - t * (0.004817 + t * 0.000014)) * sin(m)
         + (0.019993 - t * 0.000101) * sin(2 * m) + 0.000289 * sin(3 * m))
    longitude = l0 + c
    radius_au = 1.000001018 * (1 - e * e) / (1 + e * cos(m + rad(c)))

    # Perturbations by Venus (a, b), Jupiter (c), the Moon (d) and the
    # long-period inequality (e); Meeus 1988 ch. 18, time from J1900. They
    # halve the error left by the unperturbed series (0.008° → 0.005°).
    t1 = (jde - 2415020.0) / 36525.0
    pa = rad(153.23 + 22518.7541 * t1)
    pb = rad(216.57 + 45037.5082 * t1)
    pc = rad(312.69 + 32964.3577 * t1)
    pd = rad(350.74 + 445267.1142 * t1 - 0.00144 * t1 * t1)
    pe = rad(231.19 + 20.20 * t1)
    ph = rad(353.40 + 65928.7155 * t1)
    longitude = (longitude + 0.00134 * cos(pa) + 0.00154 * cos(pb) + 0.00200 * cos(pc)
                 + 0.00179 * sin(pd) + 0.00178 * sin(pe))
    radius_au = (radius_au + 0.00000543 * sin(pa) + 0.00001575 * sin(pb)
                 + 0.00001627 * sin(pc) + 0.00003076 * cos(pd) + 0.00000927 * sin(ph))

    # Nutation, main terms (Meeus ch. 22, ~0.5" accuracy), and aberration.
    omega = rad(125.04452 - 1934.136261 * t)
    l_sun = rad(280.4665 + 36000.7698 * t)
    l_moon = rad(218.3165 + 481267.8813 * t)
    dpsi = (-17.20 * sin(omega) - 1.32 * sin(2 * l_sun) - 0.23 * sin(2 * l_moon)
            + 0.21 * sin(2 * omega)) / 3600.0
    deps = (9.20 * cos(omega) + 0.57 * cos(2 * l_sun) + 0.10 * cos(2 * l_moon)
            - 0.09 * cos(2 * omega)) / 3600.0
    apparent = rad(longitude + dpsi - 20.4898 / 3600.0 / radius_au)
    eps = rad(23.0 + 26.0 / 60.0 + 21.448 / 3600.0
              - t * (46.8150 + t * (0.00059 - t * 0.001813)) / 3600.0 + deps)

    right_ascension = np.arctan2(cos(eps) * sin(apparent), cos(apparent))
    declination = np.arcsin(sin(eps) * sin(apparent))

    # Apparent sidereal time at Greenwich (Meeus eq. 12.4, UT) → hour angle.
    tu = (jd_ut - _J2000) / 36525.0
    gmst = (280.46061837 + 360.98564736629 * (jd_ut - _J2000)
            + tu * tu * (0.000387933 - tu / 38710000.0))
    hour_angle = rad(gmst + dpsi * cos(eps) + longitude_deg) - right_ascension

    # Topocentric parallax for an observer at sea level (Meeus ch. 40):
    # up to 0.0024°, the same order as what is left of the error.
    phi = rad(latitude_deg)
    xi = rad(_SOLAR_PARALLAX_DEG / radius_au)
    u = np.arctan(_EARTH_FLATTENING_RATIO * np.tan(phi))
    rho_cos, rho_sin = cos(u), _EARTH_FLATTENING_RATIO * sin(u)
    denominator = cos(declination) - rho_cos * sin(xi) * cos(hour_angle)
    d_ra = np.arctan2(-rho_cos * sin(xi) * sin(hour_angle), denominator)
    declination = np.arctan2((sin(declination) - rho_sin * sin(xi)) * cos(d_ra), denominator)
    hour_angle = hour_angle - d_ra

    return _horizontal(phi, declination, hour_angle)


def _horizontal(phi, declination, hour_angle):
    """(elevation, azimuth) [deg] from latitude, declination, hour angle [rad]."""
    sin, cos = np.sin, np.cos
    up = sin(phi) * sin(declination) + cos(phi) * cos(declination) * cos(hour_angle)
    east = -cos(declination) * sin(hour_angle)
    north = cos(phi) * sin(declination) - sin(phi) * cos(declination) * cos(hour_angle)
    elevation = np.degrees(np.arcsin(np.clip(up, -1.0, 1.0)))
    azimuth = np.degrees(np.arctan2(east, north)) % 360.0
    return elevation, azimuth


def _simple_angles(days_since_march_21, clock_hours, latitude_deg):
    """The original's model: (elevation, azimuth) [deg] (SPEC §3, verbatim)."""
    declination = np.radians(23.44) * np.sin(2 * np.pi * np.asarray(days_since_march_21)
                                             / 365.25)
    hour_angle = np.radians(15.0 * (np.asarray(clock_hours) - 12.0))
    return _horizontal(np.radians(latitude_deg), declination, hour_angle)


def _simple_time(when: _dt.datetime) -> tuple[float, float]:
    """(days since 21 March 00:00, clock hours), both on ``when``'s own clock.

    "Local time" of the simple model is the wall-clock time written in the
    datetime, in its own UTC offset (so with summer time in summer).
    """
    clock = when.replace(tzinfo=None)
    march = _dt.datetime(clock.year, 3, 21)
    days = (clock - march).total_seconds() / 86400.0
    hours = clock.hour + clock.minute / 60.0 + (clock.second + clock.microsecond * 1e-6) / 3600.0
    return days, hours


# --------------------------------------------------------------------------
# Public position API
# --------------------------------------------------------------------------

def refraction_deg(elevation_deg, pressure_hpa: float = STANDARD_PRESSURE_HPA,
                   temperature_c: float = STANDARD_TEMPERATURE_C):
    """Atmospheric refraction [deg] to add to a geometric elevation.

    Sæmundsson's (1986) inverse of Bennett's formula, scaled by pressure and
    temperature, exactly as NREL SPA (Reda & Andreas 2004, eq. 42) uses it:
    R = (P/1010)(283/(273+T)) · 1.02′ / tan(h + 10.3/(h + 5.11)). Zero below
    :data:`REFRACTION_LIMIT_DEG` (the sun is then set even to the eye).

    Parameters
    ----------
    elevation_deg
        Geometric elevation [deg], scalar or array.
    pressure_hpa, temperature_c
        Air pressure [hPa] and temperature [°C] at the observer; the defaults
        are the formula's reference conditions.
    """
    h = np.asarray(elevation_deg, dtype=float)
    safe = np.where(h >= REFRACTION_LIMIT_DEG, h, 90.0)
    r = ((pressure_hpa / 1010.0) * (283.0 / (273.0 + temperature_c))
         * 1.02 / (60.0 * np.tan(np.radians(safe + 10.3 / (safe + 5.11)))))
    r = np.where(h >= REFRACTION_LIMIT_DEG, r, 0.0)
    return float(r) if r.ndim == 0 else r


def sun_angles(times: Sequence[_dt.datetime], latitude_deg: float, longitude_deg: float, *,
               model: str = "precise", refraction: bool = False
               ) -> tuple[np.ndarray, np.ndarray]:
    """Sun (elevation, azimuth) [deg] for many times at one place.

    The vectorised form of :func:`sun_position` (e.g. every frame of an
    animation at once); same parameters, same checks.

    Returns
    -------
    elevation_deg, azimuth_deg
        Arrays of shape (len(times),): degrees above the horizon, and degrees
        clockwise from north in [0, 360).
    """
    latitude = _number("latitude_deg", latitude_deg, -90.0, 90.0)
    longitude = _number("longitude_deg", longitude_deg, -180.0, 180.0)
    model = _model(model)
    times = [_aware(when) for when in times]
    if model == "precise":
        # timestamp() of an aware datetime is UTC seconds whatever its zone;
        # leap seconds are ignored, as in pvlib (1 s ≈ 0.004°).
        jd = _UNIX_EPOCH_JD + np.array([when.timestamp() for when in times], float) / 86400.0
        elevation, azimuth = _precise_angles(jd, latitude, longitude)
    else:
        days, hours = np.array([_simple_time(when) for when in times], float).reshape(-1, 2).T
        elevation, azimuth = _simple_angles(days, hours, latitude)
    if refraction:
        elevation = elevation + refraction_deg(elevation)
    return np.asarray(elevation, float), np.asarray(azimuth, float)


def sun_position(when: _dt.datetime, latitude_deg: float, longitude_deg: float, *,
                 model: str = "precise", rotation_deg: float = 0.0,
                 refraction: bool = False) -> SunPosition:
    """The sun's position seen from a place on the Earth at a given time.

    Parameters
    ----------
    when
        Time-zone-aware datetime (``sun.datetime``); naive ones are refused.
        The ``precise`` model converts it to UTC through its offset; the
        ``simple`` model reads its wall-clock time as solar time.
    latitude_deg
        Degrees north, −90 to 90 (``sun.latitude``).
    longitude_deg
        Degrees east, −180 to 180 (``sun.longitude``); unused by ``simple``.
    model
        ``"precise"`` (default) or ``"simple"`` (``sun.model``).
    rotation_deg
        Scene rotation [deg] (``sun.rotation``): compass azimuth of the world
        +x axis, see :mod:`oceanboat.scene.frame`. Changes only ``direction``.
    refraction
        If true, ``elevation_deg`` and ``direction`` are apparent (refracted
        with :func:`refraction_deg` at standard conditions), else geometric.

    Returns
    -------
    SunPosition

    Raises
    ------
    ValueError
        For a naive or non-datetime ``when``, a latitude or longitude out of
        range, an unknown model, or a non-finite rotation (naming the argument).
    """
    rotation = _number("rotation_deg", rotation_deg)
    elevation, azimuth = sun_angles([when], latitude_deg, longitude_deg, model=model,
                                    refraction=refraction)
    elevation, azimuth = float(elevation[0]), float(azimuth[0])
    direction = compass_to_world(azimuth, elevation, rotation)
    return SunPosition(
        elevation_deg=elevation, azimuth_deg=azimuth, zenith_deg=90.0 - elevation,
        direction=tuple(float(c) for c in direction / np.linalg.norm(direction)),
        model=model, datetime=when, latitude_deg=float(latitude_deg),
        longitude_deg=float(longitude_deg), rotation_deg=rotation,
        refraction=bool(refraction))


def sunsky_direction_to_world(v_sunsky, rotation_deg: float = 0.0) -> np.ndarray:
    """World direction for a sun direction that Mitsuba's ``sunsky`` computed.

    ``sunsky`` (Mitsuba 3.9.1, identity ``to_world``) reports
    ``mi.traverse(emitter)['sun_direction']`` in a frame measured to be
    +X south, +Y west, +Z up (a mirrored compass, whatever its docs say):
    north = −X, east = −Y, up = +Z. This returns the same direction in
    oceanboat's world frame (+x north, +y up, +z east) turned by
    ``rotation_deg`` as :func:`oceanboat.scene.frame.compass_to_world` does.

    Parameters
    ----------
    v_sunsky
        Vector of shape (3,) (any length > 0) from a ``sunsky`` emitter
        loaded with the default (identity) ``to_world``.
    rotation_deg
        Scene rotation [deg], see :mod:`oceanboat.scene.frame`.

    Returns
    -------
    Unit vector of shape (3,) in the world frame.
    """
    v = np.asarray(v_sunsky, dtype=float).reshape(3)
    norm = np.linalg.norm(v)
    if not norm > 0.0:
        raise ValueError("the sunsky direction must be a non-zero vector")
    north, east, up = -v[0] / norm, -v[1] / norm, v[2] / norm
    azimuth = math.degrees(math.atan2(east, north))
    elevation = math.degrees(math.asin(max(-1.0, min(1.0, up))))
    return compass_to_world(azimuth, elevation, rotation_deg)


# --------------------------------------------------------------------------
# Light
# --------------------------------------------------------------------------

def _elevation(elevation_deg: Any) -> float:
    h = float(elevation_deg)
    if not -90.0 <= h <= 90.0:  # also refuses NaN
        raise ValueError(f"elevation must be from -90 to 90 degrees, not {elevation_deg!r}")
    return h


def air_mass(elevation_deg: float) -> float:
    """Relative optical air mass (Kasten & Young 1989), 1 at the zenith.

    AM = 1 / (sin h + 0.50572 (h + 6.07995°)^−1.6364), h the elevation in
    degrees (geometric or apparent; the formula was fitted to apparent).
    About 38 at the horizon.

    Parameters
    ----------
    elevation_deg
        Sun elevation [deg], −90 to 90.

    Returns
    -------
    float
        Finite and ≥ 0.9997 for elevation ≥ 0; ``math.inf`` below the
        horizon, meaning "no direct light" (callers may test ``isinf``).

    Raises
    ------
    ValueError
        For an elevation outside [−90, 90] or NaN.
    """
    h = _elevation(elevation_deg)
    if h < 0.0:
        return math.inf
    return 1.0 / (math.sin(math.radians(h)) + 0.50572 * (h + 6.07995) ** -1.6364)


def direct_normal_irradiance(elevation_deg: float) -> float:
    """Clear-sky direct normal irradiance [W m⁻²] (Meinel & Meinel 1976).

    DNI = 1353 · 0.7^(AM^0.678) with AM from :func:`air_mass`: 947 W m⁻² at
    the zenith, 431 at 10°, 94 at 2°; 0 below the horizon.

    Parameters
    ----------
    elevation_deg
        Sun elevation [deg], −90 to 90.
    """
    am = air_mass(elevation_deg)
    if math.isinf(am):
        return 0.0
    return MEINEL_SOLAR_CONSTANT_W_M2 * MEINEL_TRANSMITTANCE ** (am ** MEINEL_EXPONENT)


def rayleigh_optical_depth(wavelength_um) -> np.ndarray:
    """Rayleigh optical depth of the whole atmosphere at sea level.

    Hansen & Travis (1974, eq. 2.29): τ = 0.008569 λ⁻⁴ (1 + 0.0113 λ⁻² +
    0.00013 λ⁻⁴), λ in µm (0.098 at 0.549 µm).
    """
    lam = np.asarray(wavelength_um, dtype=float)
    return 0.008569 * lam ** -4 * (1.0 + 0.0113 * lam ** -2 + 0.00013 * lam ** -4)


def sun_rgb_irradiance(elevation_deg: float, intensity: float = 1.0) -> np.ndarray:
    """Direct sun irradiance [kW m⁻²] as linear Rec. 709 RGB, reddened with air mass.

    Each channel c is attenuated by exp(−τ_c (AM − 1)), τ_c the Rayleigh
    optical depth at the channel's dominant wavelength
    (:data:`RGB_WAVELENGTHS_UM`): white at the zenith, since Meinel's model
    already holds the zenith extinction, and warmer as the path lengthens
    (about (1, 0.85, 0.55) at 10°, (1, 0.53, 0.09) at 2°). The colour is then
    scaled so that its luminance (:data:`REC709_LUMINANCE`) equals
    :func:`direct_normal_irradiance` / 1000 × ``intensity``.

    Limits: only the Rayleigh part of the extinction is chromatic (aerosols
    are taken as grey, ozone is ignored), so deep sunsets are less red than
    real ones; a clear, dry, sea-level atmosphere.

    Parameters
    ----------
    elevation_deg
        Sun elevation [deg], −90 to 90.
    intensity
        Scale factor (``sun.intensity``), ≥ 0.

    Returns
    -------
    numpy.ndarray of shape (3,)
        kW m⁻² on a surface facing the sun; zeros below the horizon.
    """
    scale = _number("intensity", intensity)
    if scale < 0.0:
        raise ValueError(f"intensity must be ≥ 0, not {intensity!r}")
    dni = direct_normal_irradiance(elevation_deg)
    if dni <= 0.0:
        return np.zeros(3)
    tau = rayleigh_optical_depth(RGB_WAVELENGTHS_UM)
    colour = np.exp(-tau * (air_mass(elevation_deg) - 1.0))
    luminance = float(np.dot(REC709_LUMINANCE, colour))
    return colour * (dni / 1000.0 * scale / luminance)


def sun_angular_radius_deg(distance_m: float = SUN_DISTANCE_M,
                           radius_m: float = SUN_RADIUS_M) -> float:
    """Angular radius [deg] of a sphere of ``radius_m`` seen from ``distance_m``.

    asin(radius / distance): ≈ 0.2664° for the defaults (the real sun's
    0.2666° mean semi-diameter).

    Raises
    ------
    ValueError
        ``radius_m`` not positive, or ``distance_m`` not larger than it.
    """
    radius = _number("radius_m", radius_m)
    distance = _number("distance_m", distance_m)
    if radius <= 0.0:
        raise ValueError(f"radius_m must be > 0, not {radius_m!r}")
    if distance <= radius:
        raise ValueError(f"radius_m = {radius_m!r} must be less than distance_m = {distance_m!r}")
    return math.degrees(math.asin(radius / distance))


def scene_sun_position(scene):
    """The sun's :func:`sun_position` for a scene's ``[sun]`` place, time and model."""
    s = scene.sun
    return sun_position(s.datetime, s.latitude, s.longitude, model=s.model,
                        rotation_deg=s.rotation, refraction=s.refraction)
