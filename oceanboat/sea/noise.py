"""The water's noise, numpy reference (SPEC §6).

Everything here is a pure, deterministic function of its arguments and runs
without Mitsuba; :mod:`oceanboat.plugins.noise_kernel` evaluates the same
functions in Dr.Jit inside the render kernel, and the tests check that the two
agree.

* :func:`hash_noise` — the original's integer hash ("Perlin noise" after Hugo
  Elias), in wrapping 32-bit arithmetic, values in [−1, 1].
* :func:`smoothed_noise` — Elias's neighbour smoothing: corners/16 + sides/8 +
  centre/4.
* :func:`value_noise` — the hash on the integer lattice, cosine-interpolated,
  optionally smoothed; with its analytic gradient.
* :func:`gradient_noise` — Perlin's improved noise (Perlin 2002) on the plane
  z = 0, with its analytic gradient.
* :func:`octave_lattices` and :func:`fractal_noise` — the sum of octaves of
  frequency f·2^i and amplitude persistence^i. Each octave lives on its own
  rotated, (optionally) stretched and offset lattice: cosine interpolation has
  zero slope at every lattice point, and octaves on one shared lattice would
  all be flat at the same points, which shows as a grid on the water.

Coordinates: the noise plane (x, y) is the world's (x, z) plane in metres
(:mod:`oceanboat.scene.frame`): x north, y east. Angles in this plane are measured
from +x toward +y, i.e. they equal compass azimuths minus the scene rotation.

References: H. Elias, "Perlin Noise" (web article, 1998); K. Perlin,
"Improving Noise", SIGGRAPH 2002.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: Perlin's permutation of 0–255 (Perlin 2002, reference implementation).
PERLIN_PERMUTATION = np.array([
    151, 160, 137, 91, 90, 15, 131, 13, 201, 95, 96, 53, 194, 233, 7, 225, 140, 36, 103, 30,
    69, 142, 8, 99, 37, 240, 21, 10, 23, 190, 6, 148, 247, 120, 234, 75, 0, 26, 197, 62, 94,
    252, 219, 203, 117, 35, 11, 32, 57, 177, 33, 88, 237, 149, 56, 87, 174, 20, 125, 136, 171,
    168, 68, 175, 74, 165, 71, 134, 139, 48, 27, 166, 77, 146, 158, 231, 83, 111, 229, 122, 60,
    211, 133, 230, 220, 105, 92, 41, 55, 46, 245, 40, 244, 102, 143, 54, 65, 25, 63, 161, 1,
    216, 80, 73, 209, 76, 132, 187, 208, 89, 18, 169, 200, 196, 135, 130, 116, 188, 159, 86,
    164, 100, 109, 198, 173, 186, 3, 64, 52, 217, 226, 250, 124, 123, 5, 202, 38, 147, 118,
    126, 255, 82, 85, 212, 207, 206, 59, 227, 47, 16, 58, 17, 182, 189, 28, 42, 223, 183, 170,
    213, 119, 248, 152, 2, 44, 154, 163, 70, 221, 153, 101, 155, 167, 43, 172, 9, 129, 22, 39,
    253, 19, 98, 108, 110, 79, 113, 224, 232, 178, 185, 112, 104, 218, 246, 97, 228, 251, 34,
    242, 193, 238, 210, 144, 12, 191, 179, 162, 241, 81, 51, 145, 235, 249, 14, 239, 107, 49,
    192, 214, 31, 181, 199, 106, 157, 184, 84, 204, 176, 115, 121, 50, 45, 127, 4, 150, 254,
    138, 236, 205, 93, 222, 114, 67, 29, 24, 72, 243, 141, 128, 195, 78, 66, 215, 61, 156, 180,
], dtype=np.int64)

#: Largest lattice coordinate magnitude handed to the integer hash. Beyond it
#: float32 has no fractional bits left anyway, and the far-field fading has
#: switched such octaves off; the clamp keeps float → int32 conversion defined.
LATTICE_LIMIT = 2.0 ** 30

#: Largest rotation of an octave's lattice away from the base direction [deg].
OCTAVE_JITTER_DEG = 40.0

_GOLDEN = 0.6180339887498949


def hash_integer(ix, iy) -> np.ndarray:
    """The integer core of :func:`hash_noise`: the 31-bit value before scaling (uint32)."""
    # uint32 arithmetic wraps exactly like two's-complement int32 in every
    # operation used here (+, *, <<, ^, &).
    x = np.asarray(ix, dtype=np.int64).astype(np.uint32)
    y = np.asarray(iy, dtype=np.int64).astype(np.uint32)
    with np.errstate(over="ignore"):
        n = x + np.uint32(57) * y
        n = (n << np.uint32(13)) ^ n
        m = (n * (n * n * np.uint32(15731) + np.uint32(789221)) + np.uint32(1376312589))
    return m & np.uint32(0x7FFFFFFF)


def hash_noise(ix, iy) -> np.ndarray:
    """The original's integer hash noise, in [−1, 1].

    n = ix + 57·iy; n = (n << 13) ^ n;
    1 − ((n·(n²·15731 + 789221) + 1376312589) & 0x7fffffff) / 1073741824,
    all in wrapping 32-bit integer arithmetic (as the original's C ``int``).

    Parameters
    ----------
    ix, iy
        Integer lattice coordinates, arrays of any (broadcastable) shape.

    Returns
    -------
    float64 array of the broadcast shape, values in (−1, 1].
    """
    return 1.0 - hash_integer(ix, iy).astype(np.float64) / 1073741824.0


def smoothed_noise(ix, iy) -> np.ndarray:
    """Elias's smoothed hash: corners/16 + sides/8 + centre/4 (range [−1, 1])."""
    ix = np.asarray(ix, dtype=np.int64)
    iy = np.asarray(iy, dtype=np.int64)
    corners = (hash_noise(ix - 1, iy - 1) + hash_noise(ix + 1, iy - 1)
               + hash_noise(ix - 1, iy + 1) + hash_noise(ix + 1, iy + 1))
    sides = (hash_noise(ix - 1, iy) + hash_noise(ix + 1, iy)
             + hash_noise(ix, iy - 1) + hash_noise(ix, iy + 1))
    return corners / 16.0 + sides / 8.0 + hash_noise(ix, iy) / 4.0


def cosine_weight(t):
    """Cosine interpolation weight f(t) = (1 − cos πt)/2 and its derivative f'(t)."""
    t = np.asarray(t, dtype=float)
    return 0.5 - 0.5 * np.cos(np.pi * t), 0.5 * np.pi * np.sin(np.pi * t)


def _split(x):
    """floor (not truncation: negative coordinates) and the fraction in [0, 1)."""
    x = np.clip(np.asarray(x, dtype=float), -LATTICE_LIMIT, LATTICE_LIMIT)
    i = np.floor(x)
    return i.astype(np.int64), x - i


def value_noise(x, y, smoothing: bool = True, gradient: bool = False):
    """Cosine-interpolated value noise of the hash on the unit lattice.

    Parameters
    ----------
    x, y
        Lattice coordinates (lattice cell = 1), arrays of any shape.
    smoothing
        Interpolate :func:`smoothed_noise` (the original's option) instead of
        the raw hash.
    gradient
        Also return the analytic partial derivatives.

    Returns
    -------
    v, or (v, dv/dx, dv/dy); v in [−1, 1].
    """
    ix, fx = _split(x)
    iy, fy = _split(y)
    base = smoothed_noise if smoothing else hash_noise
    v00, v10 = base(ix, iy), base(ix + 1, iy)
    v01, v11 = base(ix, iy + 1), base(ix + 1, iy + 1)
    wx, dwx = cosine_weight(fx)
    wy, dwy = cosine_weight(fy)
    i0 = v00 + wx * (v10 - v00)
    i1 = v01 + wx * (v11 - v01)
    v = i0 + wy * (i1 - i0)
    if not gradient:
        return v
    dvdx = dwx * ((1.0 - wy) * (v10 - v00) + wy * (v11 - v01))
    dvdy = dwy * (i1 - i0)
    return v, dvdx, dvdy


def _perm(i):
    return PERLIN_PERMUTATION[np.asarray(i, dtype=np.int64) & 255]


def _grad_coefficients(h):
    """Perlin 2002's grad(hash, x, y, z) at z = 0 as coefficients (a, b): a·x + b·y."""
    h = np.asarray(h) & 15
    u_is_x = h < 8
    v_is_y = h < 4
    v_is_x = (h == 12) | (h == 14)
    su = np.where((h & 1) == 0, 1.0, -1.0)
    sv = np.where((h & 2) == 0, 1.0, -1.0)
    a = np.where(u_is_x, su, 0.0) + np.where(~v_is_y & v_is_x, sv, 0.0)
    b = np.where(u_is_x, 0.0, su) + np.where(v_is_y, sv, 0.0)
    return a, b


def fade_curve(t):
    """Perlin's quintic fade 6t⁵ − 15t⁴ + 10t³ and its derivative."""
    t = np.asarray(t, dtype=float)
    return t * t * t * (t * (t * 6.0 - 15.0) + 10.0), 30.0 * t * t * (t * (t - 2.0) + 1.0)


def gradient_noise(x, y, gradient: bool = False):
    """Perlin's improved gradient noise (Perlin 2002) on the plane z = 0.

    Exactly ``ImprovedNoise.noise(x, y, 0)`` of Perlin's reference code
    (permutation :data:`PERLIN_PERMUTATION`, period 256 lattice cells). It is
    zero at lattice points but its slope is not, so it has no flat spots.

    Parameters
    ----------
    x, y
        Lattice coordinates, arrays of any shape.
    gradient
        Also return the analytic partial derivatives.

    Returns
    -------
    v, or (v, dv/dx, dv/dy); v in about [−1, 1].
    """
    ix, fx = _split(x)
    iy, fy = _split(y)
    xi, yi = ix & 255, iy & 255
    a = _perm(xi) + yi
    b = _perm(xi + 1) + yi
    # z = 0: the lattice z is 0 and its weight is 0, so only the z = 0 corners count.
    h00, h01 = _perm(_perm(a)), _perm(_perm(a + 1))
    h10, h11 = _perm(_perm(b)), _perm(_perm(b + 1))
    corners = []
    for h, dx, dy in ((h00, 0.0, 0.0), (h10, 1.0, 0.0), (h01, 0.0, 1.0), (h11, 1.0, 1.0)):
        ca, cb = _grad_coefficients(h)
        corners.append((ca * (fx - dx) + cb * (fy - dy), ca, cb))
    (g00, a00, b00), (g10, a10, b10), (g01, a01, b01), (g11, a11, b11) = corners
    u, du = fade_curve(fx)
    w, dw = fade_curve(fy)
    i0 = g00 + u * (g10 - g00)
    i1 = g01 + u * (g11 - g01)
    v = i0 + w * (i1 - i0)
    if not gradient:
        return v
    di0x = a00 + u * (a10 - a00) + du * (g10 - g00)
    di1x = a01 + u * (a11 - a01) + du * (g11 - g01)
    di0y = b00 + u * (b10 - b00)
    di1y = b01 + u * (b11 - b01)
    dvdx = di0x + w * (di1x - di0x)
    dvdy = di0y + w * (di1y - di0y) + dw * (i1 - i0)
    return v, dvdx, dvdy


@dataclass(frozen=True)
class OctaveLattice:
    """Where one octave's lattice lies in the noise plane.

    Lattice coordinates of a point (x, y) [m] are
    ``(U, V) = matrix @ (x − origin_x, y − origin_y) + offset_frac + offset_int``
    where the integer part ``offset_int`` is added after ``floor`` (in integer
    arithmetic), so that large drifts and origins cost no float precision.
    """

    #: (2, 2) lattice cells per metre: frequency · stretch · rotation.
    matrix: np.ndarray
    #: (2,) integer part of the lattice offset.
    offset_int: np.ndarray
    #: (2,) fractional part of the lattice offset, in [0, 1).
    offset_frac: np.ndarray
    #: persistence^i.
    weight: float
    #: Largest lattice frequency along any direction [cells per metre]: the
    #: shortest wavelength of the octave is 1 / ``wavenumber`` metres.
    wavenumber: float


def octave_jitter_deg(i: int, seed: int = 0) -> float:
    """Rotation [deg] of octave i's lattice from the base direction, in ±OCTAVE_JITTER_DEG.

    A golden-ratio sequence shifted by the seed (octave 0 of seed 0 is not
    turned): successive octaves are turned far apart, and no two of the first
    dozen share a direction.
    """
    return ((i * _GOLDEN + seed * 0.3819660112501051 + 0.5) % 1.0 - 0.5) * 2.0 * OCTAVE_JITTER_DEG


def octave_lattices(*, octaves: int, persistence: float, frequency: float, seed: int = 0,
                    angle_deg: float = 0.0, stretch=(1.0, 1.0), drift=None,
                    origin=(0.0, 0.0)) -> list[OctaveLattice]:
    """The lattices of the octaves of :func:`fractal_noise`.

    Octave i has frequency ``frequency·2^i`` cells per metre and weight
    ``persistence^i``. Its lattice axes are turned by ``angle_deg`` plus a
    deterministic per-octave jitter within ±:data:`OCTAVE_JITTER_DEG`
    (golden-ratio sequence shifted by the seed) and offset by a hash of
    (seed, i), so that no two octaves share lattice points or lattice lines.

    Parameters
    ----------
    octaves
        Number of octaves, ≥ 1.
    persistence
        Amplitude ratio between successive octaves.
    frequency
        Base frequency [lattice cells per metre].
    seed
        Integer seed of the offsets and jitters.
    angle_deg
        Direction of the first lattice axis [deg from +x toward +y].
    stretch
        (along, across) factors multiplying the frequency along the lattice's
        first and second axis (anisotropy; (1, 1) = isotropic).
    drift
        Per-octave displacement along that octave's first axis [m] (e.g.
        phase speed × time), or None.
    origin
        (x, y) [m] subtracted from points before the float32 part of the
        transform (precision near that point); the pattern does not depend
        on it.
    """
    su, sc = float(stretch[0]), float(stretch[1])
    ox, oy = float(origin[0]), float(origin[1])
    result = []
    for i in range(octaves):
        phi = np.radians(angle_deg + octave_jitter_deg(i, seed))
        c, s = np.cos(phi), np.sin(phi)
        scale = frequency * 2.0 ** i
        matrix = scale * np.array([[su * c, su * s], [-sc * s, sc * c]])
        lattice_offset = 128.0 * (1.0 + np.array([hash_noise(i, 1000 + seed),
                                                  hash_noise(2000 + seed, i)]))
        d = 0.0 if drift is None else float(drift[i])
        # U = M·(p − drift) + L, written for p' = p − origin:
        # offset = L + M·(origin − drift).
        offset = lattice_offset + matrix @ np.array([ox - d * c, oy - d * s])
        offset_int = np.floor(offset)
        result.append(OctaveLattice(matrix=matrix, offset_int=offset_int.astype(np.int64),
                                    offset_frac=offset - offset_int,
                                    weight=float(persistence) ** i,
                                    wavenumber=scale * max(su, sc)))
    return result


def octave_noise(lat, x, y, *, kind: str = "value", smoothing: bool = True,
                 gradient: bool = False):
    """One octave's noise n_i(x, y), without its weight (see :func:`fractal_noise`).

    Parameters
    ----------
    lat
        The octave's lattice (one item of :func:`octave_lattices`).
    x, y
        Points [m] relative to the lattices' ``origin``, arrays of one shape.
    kind, smoothing
        As :func:`fractal_noise`.
    gradient
        Also return (∂n/∂x, ∂n/∂y) [per metre].
    """
    m = lat.matrix
    u = m[0, 0] * x + m[0, 1] * y + lat.offset_frac[0]
    v = m[1, 0] * x + m[1, 1] * y + lat.offset_frac[1]
    # Integer offsets are added to the lattice index, as in the kernel.
    iu, fu = _split(u)
    iv, fv = _split(v)
    pu, pv = iu + lat.offset_int[0] + fu, iv + lat.offset_int[1] + fv
    if kind == "value":
        result = value_noise(pu, pv, smoothing=smoothing, gradient=gradient)
    else:
        result = gradient_noise(pu, pv, gradient=gradient)
    if not gradient:
        return result
    n, du, dv = result
    return n, m[0, 0] * du + m[1, 0] * dv, m[0, 1] * du + m[1, 1] * dv


def fractal_noise(x, y, *, octaves: int, persistence: float, frequency: float,
                  kind: str = "value", smoothing: bool = True, seed: int = 0,
                  angle_deg: float = 0.0, stretch=(1.0, 1.0), drift=None,
                  origin=(0.0, 0.0), gradient: bool = False):
    """Sum of octaves H(x, y) = Σ_i persistence^i · noise(lattice_i(x, y)).

    Parameters
    ----------
    x, y
        Points of the noise plane [m] (world x and z), arrays of one shape.
    kind
        ``"value"`` (the original's, :func:`value_noise`) or ``"gradient"``
        (:func:`gradient_noise`).
    smoothing
        Elias's neighbour smoothing (value noise only).
    gradient
        Also return (∂H/∂x, ∂H/∂y) [per metre].
    octaves, persistence, frequency, seed, angle_deg, stretch, drift, origin
        See :func:`octave_lattices`.

    Returns
    -------
    H, or (H, ∂H/∂x, ∂H/∂y); H is dimensionless.
    """
    if kind not in ("value", "gradient"):
        raise ValueError(f"kind must be 'value' or 'gradient', not {kind!r}")
    x = np.asarray(x, dtype=float) - origin[0]
    y = np.asarray(y, dtype=float) - origin[1]
    total = np.zeros(np.broadcast(x, y).shape)
    gx = np.zeros_like(total)
    gy = np.zeros_like(total)
    for lat in octave_lattices(octaves=octaves, persistence=persistence, frequency=frequency,
                               seed=seed, angle_deg=angle_deg, stretch=stretch, drift=drift,
                               origin=origin):
        n, dx, dy = octave_noise(lat, x, y, kind=kind, smoothing=smoothing, gradient=True)
        total += lat.weight * n
        gx += lat.weight * dx
        gy += lat.weight * dy
    if gradient:
        return total, gx, gy
    return total


def central_difference_gradient(field, x, y, delta: float):
    """(∂/∂x, ∂/∂y) of ``field(x, y)`` by central differences of step ``delta`` [m].

    This is the SPEC §6 form: (h(x+δ, y) − h(x−δ, y)) / 2δ, etc.
    """
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    gx = (field(x + delta, y) - field(x - delta, y)) / (2.0 * delta)
    gy = (field(x, y + delta) - field(x, y - delta)) / (2.0 * delta)
    return gx, gy
