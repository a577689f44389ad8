"""The sky and the deep water, baked into a lat-long environment map.

The environment emitter's upper hemisphere is the sky — a constant colour with
an optional horizon gradient (the original's sky colour), or Mitsuba's
``sunsky`` (Hosek–Wilkie) — and its lower hemisphere is the light that comes up
out of deep water. A ray refracted into the sea escapes downwards and returns
that colour, the same way under the Whitted integrator and under ``path``.

The map uses Mitsuba's ``envmap`` convention (3.9, measured): row j of H holds
the polar angle θ = π j / (H − 1) from +y (up) — the first row is the zenith,
the last the nadir — and column i of W the azimuth φ = 2π (i + ½) / W, with
direction (sin θ sin φ, cos θ, −sin θ cos φ) in the world frame.

Next to the map, a horizon band (:func:`band_directions`) holds the sky
between the horizon and :data:`BAND_TOP_ROWS` rows above it, in rows spaced
evenly in √(sin e) (e the elevation) and at twice the map's columns: the
``sky_map`` emitter (``plugins/sky_map.py``) reads it there, where sunsky's
radiance rises like √(sin e) and the map's bilinear rows cannot follow it.
"""

from __future__ import annotations

import functools
import math

import numpy as np

#: Size of the baked map (columns, rows): 0.70° per texel; the row count is odd,
#: so that the horizon is a row. Bilinear at 0.70°, the sky above the band stays
#: within 0.5 % of sunsky (tests/test_sky.py).
ENVMAP_SIZE = (512, 257)
#: Columns of the horizon band (0.70°, as the map: finer measured no better).
BAND_WIDTH = 512
#: Rows of the horizon band, evenly spaced in √(sin e) from the horizon up.
BAND_ROWS = 64
#: Height of the band's top above the horizon, in map rows (2.8°): on a row, so
#: that the band meets the map without a step, and above the √(sin e) rise that
#: the map's rows could not follow.
BAND_TOP_ROWS = 4
#: Least sine of elevation at which the sky is evaluated: sunsky is black at 0.
HORIZON_SINE = 1e-7


def _directions(theta: np.ndarray, width: int) -> np.ndarray:
    """(len(theta), width, 3) world directions at polar angles ``theta`` [rad], texel-centre azimuths."""
    phi = 2.0 * np.pi * (np.arange(width) + 0.5)[None, :] / width
    theta = theta[:, None]
    return np.stack(np.broadcast_arrays(np.sin(theta) * np.sin(phi), np.cos(theta),
                                        -np.sin(theta) * np.cos(phi)), axis=-1)


@functools.lru_cache(maxsize=4)
def envmap_directions(width: int, height: int) -> np.ndarray:
    """World directions of the texels, shape (height, width, 3), read-only (see the module docstring)."""
    directions = _directions(np.pi * np.arange(height) / (height - 1), width)
    directions.flags.writeable = False  # shared by every caller through the cache
    return directions


def band_top_sine(height: int) -> float:
    """Sine of the band's top elevation for a map of ``height`` rows."""
    return math.sin(BAND_TOP_ROWS * math.pi / (height - 1))


def band_top_row(height: int) -> int:
    """Index of the map row on which the band's top lies (the horizon is row (height − 1) / 2)."""
    if height % 2 == 0:
        raise ValueError(f"a map of {height} rows has no row on the horizon: the band needs one")
    return (height - 1) // 2 - BAND_TOP_ROWS


@functools.lru_cache(maxsize=4)
def band_directions(height: int) -> np.ndarray:
    """World directions of the horizon band, (:data:`BAND_ROWS`, :data:`BAND_WIDTH`, 3), read-only.

    Row r is at sin e = top · (r / (R − 1))² (top: :func:`band_top_sine` of a
    map of ``height`` rows), row 0 at :data:`HORIZON_SINE`; column i at the
    azimuth 2π (i + ½) / BAND_WIDTH.
    """
    s = np.arange(BAND_ROWS) / (BAND_ROWS - 1)
    up = np.maximum(band_top_sine(height) * s * s, HORIZON_SINE)
    directions = _directions(np.arccos(up), BAND_WIDTH)
    directions.flags.writeable = False
    return directions


@functools.lru_cache(maxsize=4)
def sky_directions(width: int, height: int) -> np.ndarray:
    """Where the sky is evaluated, (N, 3) float32, read-only: the map's rows down to the band's top, then the band.

    :func:`split_sky` takes values at these directions apart.
    """
    upper = envmap_directions(width, height)[: band_top_row(height) + 1]
    directions = np.concatenate([upper.reshape(-1, 3),
                                 band_directions(height).reshape(-1, 3)]).astype(np.float32)
    directions.flags.writeable = False
    return directions


@functools.lru_cache(maxsize=4)
def sky_row_up(width: int, height: int) -> tuple[np.ndarray, np.ndarray]:
    """Sine of the elevation of each row of the two parts of :func:`split_sky`: ((rows, 1), (BAND_ROWS, 1)) float32."""
    upper, band = split_sky(sky_directions(width, height)[:, 1:2], width, height)
    rows = tuple(np.ascontiguousarray(part[:, 0]) for part in (upper, band))
    for part in rows:
        part.flags.writeable = False
    return rows


@functools.lru_cache(maxsize=4)
def sky_row_elevations_deg(width: int, height: int) -> tuple[np.ndarray, np.ndarray]:
    """Elevation [deg] of each row of the two parts of :func:`split_sky`, shaped as :func:`sky_row_up`."""
    rows = tuple(np.degrees(np.arcsin(np.clip(up, -1.0, 1.0))) for up in sky_row_up(width, height))
    for part in rows:
        part.flags.writeable = False
    return rows


def split_sky(values: np.ndarray, width: int, height: int) -> tuple[np.ndarray, np.ndarray]:
    """(the map's rows 0 … band top (rows, width, …), the band (BAND_ROWS, BAND_WIDTH, …)).

    Of ``values`` (N, …) given at :func:`sky_directions`; views, not copies.
    """
    n = (band_top_row(height) + 1) * width
    tail = values.shape[1:]
    return (values[:n].reshape((-1, width) + tail),
            values[n:].reshape((BAND_ROWS, BAND_WIDTH) + tail))


def band_to_map_columns(rows: np.ndarray, width: int) -> np.ndarray:
    """Band rows (…, BAND_WIDTH, 3) at the map's ``width`` columns: the mean of the band's columns in each."""
    k = BAND_WIDTH // width
    return rows.reshape(rows.shape[:-2] + (width, k, 3)).mean(axis=-2)


def gradient_sky(directions: np.ndarray, zenith_rgb, horizon_rgb, gradient: bool = True) -> np.ndarray:
    """Sky radiance for ``directions`` (…, 3): the zenith colour, blended to the horizon's.

    The blend weight of the zenith colour is (sin elevation)^0.4, so the
    horizon band is narrow and bright as in a clear sky.
    """
    zenith = np.asarray(zenith_rgb, dtype=float)
    if not gradient:
        return np.broadcast_to(zenith, directions.shape).copy()
    horizon = np.asarray(horizon_rgb, dtype=float)
    t = np.clip(directions[..., 1], 0.0, 1.0)[..., None] ** 0.4
    return horizon * (1.0 - t) + zenith * t


@functools.lru_cache(maxsize=4)
def gradient_sky_light(zenith_rgb: tuple, horizon_rgb: tuple, gradient: bool):
    """The gradient sky at :func:`sky_directions` (:data:`ENVMAP_SIZE`; read-only) and its irradiance on y = 0.

    Cached: in an animation whose sun moves, the sky's colours stay the same.
    """
    width, height = ENVMAP_SIZE
    radiance = gradient_sky(sky_directions(width, height), zenith_rgb, horizon_rgb,
                            gradient).astype(np.float32)
    radiance.flags.writeable = False  # shared by every caller through the cache
    irradiance = sky_irradiance(radiance, width, height)
    irradiance.flags.writeable = False
    return radiance, irradiance


@functools.lru_cache(maxsize=4)
def _row_weights(width: int, height: int) -> np.ndarray:
    """cos θ · solid angle of each texel of a row, for the rows of a map of ``height`` (sr)."""
    theta = np.pi * np.arange(height) / (height - 1)
    weights = (np.pi / (height - 1)) * (2.0 * np.pi / width) * np.sin(theta) * np.cos(theta)
    weights[0] *= 0.5  # the end rows cover half a row (the trapezoid rule; sin θ = 0 there anyway)
    weights[-1] *= 0.5
    weights.flags.writeable = False
    return weights


def hemisphere_irradiance(directions: np.ndarray, radiance: np.ndarray) -> np.ndarray:
    """Irradiance on an upward-facing plane from the upper half of a lat-long map (RGB).

    ``directions``: the map's (H, W, 3) (:func:`envmap_directions`); ``radiance``:
    (H, W, 3), or its first rows only (the upper hemisphere's, H/2 of them).
    """
    height, width = directions.shape[:2]
    weights = np.clip(_row_weights(width, height), 0.0, None)[: radiance.shape[0]]
    # einsum's own loop: one pass, no BLAS threads (they fight Dr.Jit's for the cores).
    return np.einsum("i,ijc->c", weights.astype(radiance.dtype), radiance).astype(float)


@functools.lru_cache(maxsize=4)
def _sample_weights(width: int, height: int) -> np.ndarray:
    """cos θ · solid angle [sr] of each of :func:`sky_directions` (trapezoid rule in θ), read-only."""
    upper = np.pi * np.arange(band_top_row(height) + 1) / (height - 1)
    s = np.arange(BAND_ROWS - 2, -1, -1) / (BAND_ROWS - 1)  # the band below its top, going down
    band = np.arccos(np.maximum(band_top_sine(height) * s * s, 0.0))
    theta = np.concatenate([upper, band, [np.pi / 2]])
    step = 0.5 * (np.diff(theta, prepend=0.0) + np.diff(theta, append=np.pi / 2))[:-1]
    per_row = step * np.sin(theta[:-1]) * np.cos(theta[:-1])
    columns = np.r_[np.full(upper.size, width), np.full(band.size, BAND_WIDTH)]
    per_row = per_row * 2.0 * np.pi / columns
    # The band's top row is the map's last row here: it is counted there, not in the band.
    rows = np.r_[per_row[: upper.size], per_row[upper.size:][::-1], [0.0]]
    counts = np.r_[np.full(upper.size, width), np.full(BAND_ROWS, BAND_WIDTH)]
    weights = np.repeat(rows, counts).astype(np.float32)
    weights.flags.writeable = False
    return weights


def sky_irradiance(radiance: np.ndarray, width: int, height: int) -> np.ndarray:
    """Irradiance on an upward-facing plane [kW m⁻², RGB] of a sky given at :func:`sky_directions`."""
    # einsum's own loop: one pass, no BLAS threads (they fight Dr.Jit's for the cores).
    return np.einsum("n,nc->c", _sample_weights(width, height), radiance).astype(float)


def mean_sky_radiance(directions: np.ndarray, radiance: np.ndarray) -> np.ndarray:
    """Cosine-weighted mean radiance of the upper hemisphere (E / π), RGB."""
    return hemisphere_irradiance(directions, radiance) / np.pi


#: Sine of the depression below which the map holds the deep water. Keeping the
#: sky's horizon colour three texels below the horizon stops the map's bilinear
#: filter from darkening a band above it; below that, rays refracted into the sea
#: (at least 41° down) and rays that a steep wave reflects downwards (which in
#: the sea would meet the next wave) see the deep water.
DEEP_WATER_BELOW = -0.02


#: The same for the spectral sea: the sky's horizon colour down to 14.5° below the
#: horizontal. The sea is a round Earth whose horizon dips up to 3.2° (a camera
#: 10 km up), so rays between the horizontal and the dip escape past the sea and
#: must see sky; and the rough water reflects rays a little below the horizontal,
#: which in the sea meet the next wave at grazing incidence and mirror the sky
#: there (Fresnel near 1). Rays refracted into the sea go at least 41° down and
#: still see the deep water.
DEEP_WATER_BELOW_SPECTRAL = -0.25


def bake_environment(sky: np.ndarray, directions: np.ndarray, deep_water_radiance,
                     deep_below: float = DEEP_WATER_BELOW) -> np.ndarray:
    """The whole map (H, W, 3) float32 from the sky at :func:`sky_directions`.

    Down to the band's top, the sky as evaluated; in the band's rows above the
    horizon (which the ``sky_map`` emitter shows from the band, and whose map
    rows only steer its sampling) the band's nearest row; from the horizon down
    the horizon's colour down to ``deep_below`` (a sine of elevation), the
    deep-water radiance below that.
    """
    height, width = directions.shape[:2]
    upper, band = split_sky(sky, width, height)
    top = band_top_row(height)
    horizon = (height - 1) // 2
    result = np.empty((height, width, 3), np.float32)
    result[: top + 1] = upper
    up = directions[top + 1: horizon, 0, 1]
    nearest = np.rint(np.sqrt(np.clip(up / band_top_sine(height), 0.0, 1.0)) * (BAND_ROWS - 1))
    result[top + 1: horizon] = band_to_map_columns(band[nearest.astype(int)], width)
    # The rows go down in elevation: slices, not masks (this runs at every frame of a moving sun).
    deep = horizon + int(np.count_nonzero(directions[horizon:, 0, 1] >= deep_below))
    result[horizon:deep] = band_to_map_columns(band[0], width)
    result[deep:] = np.asarray(deep_water_radiance, np.float32)
    return result
