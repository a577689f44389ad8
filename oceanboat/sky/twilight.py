"""Twilight and night: how bright the sky is with the sun below the horizon.

Mitsuba's ``sunsky`` (Hosek–Wilkie) is fitted for the sun above the horizon
only, and fails to load below it (mitsuba3 issue 1777). oceanboat's twilight
sky is that sky evaluated with the sun at :data:`TWILIGHT_BASE_ELEVATION_DEG`
(same azimuth), scaled by the measured fall of the sky's illuminance with the
sun's depression, turning bluer, plus a constant dark-blue night sky:

    L(h) = s(h)·[(1 − w(h))·L₀ + w(h)·Y(L₀)·c_blue] + L_night,
    s(h) = E_sky(h) / E_sky(h₀),

where L₀ is the sunsky at h₀, Y its luminance, c_blue a blue chromaticity of
luminance 1 (the ozone Chappuis band colours the sky blue once the direct
sunlight has gone, Hulburt 1953), w(h) rises smoothly from 0 at the horizon
to 1 at −8° (times √(sin e / sin 20°) of each direction's elevation e, so the
twilight arch over the horizon keeps its warm glow), and L_night has the illuminance :data:`NIGHT_SKY_LUX` relative to
E_sky(h₀).

**The curve** E_sky(h) is the twilight (sky) term of the U.S. Naval
Observatory's illuminance model: P. M. Janiczek and J. A. DeYoung, "Computer
programs for sun and moon illuminance with contingent tables and diagrams",
U.S. Naval Observatory Circular 171 (1987) — the routine also published in the
*Almanac for Computers*:

    E = 133775 lx · [e^(−0.21 m) sin h + 0.0289 e^(−0.042 m) (1 + (h + 90°) sin h / 57.3°)]
    m = X (cos s − sin h) + cos s,  s = asin(X cos h / (X + 1)),  X = 753.66,

h the apparent altitude (their refraction correction above −5/6°). The first
term is the direct sun, the second the sky; with a clear moonless night sky of
0.0005 lx. It gives 983 lx at 0°, 3.0 lx at −6° (the end of civil twilight;
the usual 3.4 lx), 0.0044 lx at −12° and 6.6·10⁻⁶ lx at −18°, falling
monotonically: the sky reaches the night floor during astronomical twilight.
"""

from __future__ import annotations

import math

import numpy as np

#: Elevation [deg] at which sunsky stands in for the twilight sky: above it the
#: sky is sunsky itself, below it sunsky there, scaled by the USNO curve.
TWILIGHT_BASE_ELEVATION_DEG = 0.5
#: Illuminance of a clear moonless night sky [lx] (Janiczek & DeYoung 1987).
NIGHT_SKY_LUX = 0.0005
#: Depression [deg] by which the twilight sky has turned fully blue.
BLUE_BY_DEPRESSION_DEG = 8.0
#: Elevation [deg] from which the sky takes the full blue shift; the band below
#: it keeps more of sunsky's warm horizon glow (the twilight arch).
BLUE_FROM_ELEVATION_DEG = 20.0
#: Chromaticity of the deep-twilight and night sky (linear Rec. 709), luminance 1.
NIGHT_BLUE = np.array([0.30, 0.45, 1.0]) / float(np.dot([0.2126, 0.7152, 0.0722],
                                                      [0.30, 0.45, 1.0]))
#: USNO constants: the extraterrestrial illuminance [lx] and the Earth-radius
#: ratio X of the air-mass expression.
USNO_ILLUMINANCE_LX = 133775.0
_X = 753.66156


def _apparent_altitude(h: np.ndarray) -> np.ndarray:
    """USNO's refraction correction, applied above −5/6° (degrees in, degrees out)."""
    corrected = h + 1.0 / np.tan(np.radians(h + 8.6 / (h + 4.42))) / 60.0
    return np.where(h < -5.0 / 6.0, h, corrected)


def usno_illuminance(elevation_deg) -> tuple[np.ndarray, np.ndarray]:
    """(direct sun, sky) horizontal illuminance [lx] of the USNO model at elevation h [deg].

    The sky term is what the twilight model follows; the direct term is 0
    (clamped) below the horizon. Defined for −90° ≤ h ≤ 90°; finite and ≥ 0.
    """
    h = np.clip(np.asarray(elevation_deg, dtype=float), -90.0, 90.0)
    ha = _apparent_altitude(h)
    u = np.sin(np.radians(ha))
    s = np.arcsin(np.clip(_X * np.cos(np.radians(ha)) / (_X + 1.0), -1.0, 1.0))
    m = _X * (np.cos(s) - u) + np.cos(s)
    direct = USNO_ILLUMINANCE_LX * np.maximum(np.exp(-0.21 * m) * u, 0.0)
    sky = USNO_ILLUMINANCE_LX * 0.0289 * np.exp(-0.042 * m) * (1.0 + (ha + 90.0) * u / 57.29577951)
    return direct, np.maximum(sky, 0.0)


def twilight_scale(elevation_deg: float) -> float:
    """s(h) = E_sky(h) / E_sky(h₀) for h < h₀, else 1 (continuous at h₀, falling below it)."""
    h = float(elevation_deg)
    if h >= TWILIGHT_BASE_ELEVATION_DEG:
        return 1.0
    return float(usno_illuminance(h)[1] / usno_illuminance(TWILIGHT_BASE_ELEVATION_DEG)[1])


def night_fraction() -> float:
    """Night-sky illuminance relative to E_sky(h₀)."""
    return NIGHT_SKY_LUX / float(usno_illuminance(TWILIGHT_BASE_ELEVATION_DEG)[1])


def blueness(elevation_deg: float) -> float:
    """w(h): 0 at and above the horizon, smoothly 1 at :data:`BLUE_BY_DEPRESSION_DEG` below."""
    x = min(max(-float(elevation_deg) / BLUE_BY_DEPRESSION_DEG, 0.0), 1.0)
    return x * x * (3.0 - 2.0 * x)


def twilight_sky(base_radiance: np.ndarray, base_irradiance, elevation_deg: float,
                 view_up=None) -> np.ndarray:
    """The twilight sky from sunsky's sky at h₀ (``base_radiance`` (..., 3)).

    Parameters
    ----------
    base_radiance : (..., 3) float
        sunsky (sky only) with the sun at h₀ and the real sun's azimuth.
    base_irradiance : (3,) float
        Its irradiance on the ground (sets the night sky's level).
    elevation_deg
        The real sun's elevation [deg], below h₀.
    view_up : (...) float, optional
        Sine of each direction's elevation (or of each row's, shaped to
        broadcast against ``base_radiance[..., 0]``): the blue shift then grows from 0
        at the horizon (whose glow keeps sunsky's warm colour) to full at
        :data:`BLUE_FROM_ELEVATION_DEG` and above.
    """
    dtype = np.result_type(base_radiance, np.float32)  # float32 in, float32 out (the bake's)
    lum = np.array([0.2126, 0.7152, 0.0722], dtype)
    blue = NIGHT_BLUE.astype(dtype)
    s, w = twilight_scale(elevation_deg), blueness(elevation_deg)
    y = base_radiance @ lum
    if view_up is not None:
        up = np.clip(np.asarray(view_up, dtype=dtype) / math.sin(math.radians(
            BLUE_FROM_ELEVATION_DEG)), 0.0, 1.0)
        w = w * np.sqrt(up)[..., None]
    night = blue * (night_fraction() * float(np.dot(lum, base_irradiance)) / math.pi)
    # s·[(1 − w)·L₀ + w·Y·blue] + night, in as few passes as the arrays allow.
    result = (s * (1.0 - w)) * base_radiance
    result += ((s * w) * y[..., None]) * blue
    result += night
    return result
