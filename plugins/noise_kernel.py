"""The water's noise in Dr.Jit, evaluated inside the render kernel.

The same functions as the numpy reference :mod:`oceanboat.sea.noise` (read its
docstring for the maths), written with ``mi.Float`` / ``mi.Int32`` /
``mi.UInt32`` arithmetic so that they trace into the kernel: no loop over
lanes; the loop over octaves is unrolled in Python at trace time. Integer
arithmetic wraps in 32 bits exactly like the original's C ``int`` (tests
compare bit for bit with numpy).

All functions work in the current Mitsuba variant (types are looked up at
call time), so importing this module needs no variant.
"""

from __future__ import annotations

from dataclasses import dataclass

import drjit as dr
import mitsuba as mi
import numpy as np

from oceanboat.sea.noise import LATTICE_LIMIT, PERLIN_PERMUTATION


def _hash_core(n):
    """The original's integer hash of the combined coordinate n = x + 57·y (``mi.UInt32``)."""
    n = (n << 13) ^ n
    return (n * (n * n * 15731 + 789221) + 1376312589) & 0x7FFFFFFF


def hash_integer(ix, iy):
    """The integer core of the hash (``mi.UInt32``, 31 bits) of ``mi.Int32`` lattice coordinates."""
    # UInt32 arithmetic wraps like two's-complement int32 in +, *, <<, ^, &.
    x = dr.reinterpret_array(mi.UInt32, mi.Int32(ix))
    y = dr.reinterpret_array(mi.UInt32, mi.Int32(iy))
    return _hash_core(x + y * 57)


def hash_noise(ix, iy):
    """The original's hash of ``mi.Int32`` lattice coordinates → ``mi.Float`` in [−1, 1]."""
    return 1.0 - mi.Float(hash_integer(ix, iy)) * (1.0 / 1073741824.0)


def smoothed_noise(ix, iy):
    """Elias's smoothed hash at one lattice point: corners/16 + sides/8 + centre/4."""
    h = hash_noise
    corners = h(ix - 1, iy - 1) + h(ix + 1, iy - 1) + h(ix - 1, iy + 1) + h(ix + 1, iy + 1)
    sides = h(ix - 1, iy) + h(ix + 1, iy) + h(ix, iy - 1) + h(ix, iy + 1)
    return corners * (1.0 / 16.0) + sides * 0.125 + h(ix, iy) * 0.25


def _smoothed_block(ix, iy):
    """Smoothed noise at the 4 cell corners, from the 4×4 hashes they share (16, not 36).

    Bit-identical hashes with less work: the combined coordinate of (ix + i, iy + j)
    is that of (ix, iy) plus the constant i + 57·j (both wrap modulo 2³²). Elias's
    weights (corners/16 + sides/8 + centre/4) are the separable [1, 2, 1] ⊗ [1, 2, 1] / 16,
    applied to the raw hash integers (as floats) and mapped to [−1, 1] once per
    corner: h = 1 − n/2³⁰ and the weights sum to 1. The float32 sums differ from the
    direct form by rounding only (≲ 1e-6).
    """
    x = dr.reinterpret_array(mi.UInt32, mi.Int32(ix))
    y = dr.reinterpret_array(mi.UInt32, mi.Int32(iy))
    base = x + y * 57
    h = [[mi.Float(_hash_core(base + ((i + 57 * j) & 0xFFFFFFFF))) for j in range(-1, 3)]
         for i in range(-1, 3)]
    # [1, 2, 1] along j for every row i, at the two inner columns.
    rows = [[dr.fma(2.0, h[a][b], h[a][b - 1] + h[a][b + 1]) for b in (1, 2)] for a in range(4)]
    scale = -1.0 / (16.0 * 1073741824.0)

    def at(i, j):  # i, j in {0, 1}: the corner (ix + i, iy + j)
        a = i + 1
        total = dr.fma(2.0, rows[a][j], rows[a - 1][j] + rows[a + 1][j])
        return dr.fma(scale, total, 1.0)

    return at(0, 0), at(1, 0), at(0, 1), at(1, 1)


def _cosine_weights(f):
    """w = ½ − ½·cos(πf) and dw/df = (π/2)·sin(πf) for fractions f in [0, 1).

    A polynomial instead of ``dr.sincos`` (no range reduction needed): with
    x = π(f − ½) ∈ [−π/2, π/2), cos(πf) = −sin x and sin(πf) = cos x, and the
    Taylor series to x¹¹ and x¹² are exact there to 6e-8, below float32's
    resolution of w.
    """
    x = dr.pi * (mi.Float(f) - 0.5)
    x2 = x * x
    sin_poly = mi.Float(-1.0 / 39916800.0)
    for c in (1.0 / 362880.0, -1.0 / 5040.0, 1.0 / 120.0, -1.0 / 6.0, 1.0):
        sin_poly = dr.fma(sin_poly, x2, c)
    cos_poly = mi.Float(1.0 / 479001600.0)
    for c in (-1.0 / 3628800.0, 1.0 / 40320.0, -1.0 / 720.0, 1.0 / 24.0, -0.5, 1.0):
        cos_poly = dr.fma(cos_poly, x2, c)
    return dr.fma(0.5 * x, sin_poly, 0.5), (0.5 * dr.pi) * cos_poly


def split(x):
    """floor (not truncation) as ``mi.Int32`` and the fraction in [0, 1)."""
    x = dr.clip(mi.Float(x), -LATTICE_LIMIT, LATTICE_LIMIT)
    fl = dr.floor(x)
    return mi.Int32(fl), x - fl


def value_noise_cell(ix, iy, fx, fy, smoothing: bool = True):
    """Value noise and its gradient from lattice cell (ix, iy) and fractions (fx, fy).

    Returns
    -------
    (v, dv/dx, dv/dy) as ``mi.Float``.
    """
    if smoothing:
        v00, v10, v01, v11 = _smoothed_block(ix, iy)
    else:
        v00, v10 = hash_noise(ix, iy), hash_noise(ix + 1, iy)
        v01, v11 = hash_noise(ix, iy + 1), hash_noise(ix + 1, iy + 1)
    wx, dwx = _cosine_weights(fx)
    wy, dwy = _cosine_weights(fy)
    d0, d1 = v10 - v00, v11 - v01
    i0 = dr.fma(wx, d0, v00)
    i1 = dr.fma(wx, d1, v01)
    v = dr.fma(wy, i1 - i0, i0)
    dvdx = dwx * dr.fma(wy, d1 - d0, d0)
    dvdy = dwy * (i1 - i0)
    return v, dvdx, dvdy


def value_noise(x, y, smoothing: bool = True):
    """Cosine-interpolated value noise at lattice coordinates (x, y): (v, dv/dx, dv/dy)."""
    ix, fx = split(x)
    iy, fy = split(y)
    return value_noise_cell(ix, iy, fx, fy, smoothing)


def permutation_table():
    """Perlin's permutation as a ``mi.UInt32`` array of 256 entries (build once per plugin)."""
    return mi.UInt32(PERLIN_PERMUTATION.astype(np.uint32))


def _grad(h, x, y):
    """Perlin 2002's grad(hash, x, y, 0) → (value, d/dx, d/dy)."""
    h = h & 15
    u_is_x = h < 8
    v_is_y = h < 4
    v_is_x = (h == 12) | (h == 14)
    su = dr.select((h & 1) == 0, mi.Float(1.0), mi.Float(-1.0))
    sv = dr.select((h & 2) == 0, mi.Float(1.0), mi.Float(-1.0))
    a = dr.select(u_is_x, su, mi.Float(0.0)) + dr.select(~v_is_y & v_is_x, sv, mi.Float(0.0))
    b = dr.select(u_is_x, mi.Float(0.0), su) + dr.select(v_is_y, sv, mi.Float(0.0))
    return a * x + b * y, a, b


def gradient_noise_cell(ix, iy, fx, fy, perm):
    """Perlin's improved noise at z = 0 from cell and fractions: (v, dv/dx, dv/dy)."""
    def p(i):
        return dr.gather(mi.UInt32, perm, dr.reinterpret_array(mi.UInt32, i) & 255)

    xi = dr.reinterpret_array(mi.UInt32, mi.Int32(ix)) & 255
    yi = dr.reinterpret_array(mi.UInt32, mi.Int32(iy)) & 255
    a = dr.gather(mi.UInt32, perm, xi) + yi
    b = dr.gather(mi.UInt32, perm, (xi + 1) & 255) + yi
    h00, h01 = p(p(a)), p(p(a + 1))
    h10, h11 = p(p(b)), p(p(b + 1))
    g00, a00, b00 = _grad(h00, fx, fy)
    g10, a10, b10 = _grad(h10, fx - 1.0, fy)
    g01, a01, b01 = _grad(h01, fx, fy - 1.0)
    g11, a11, b11 = _grad(h11, fx - 1.0, fy - 1.0)
    u = fx * fx * fx * dr.fma(fx, dr.fma(fx, 6.0, -15.0), 10.0)
    du = 30.0 * fx * fx * dr.fma(fx, fx - 2.0, 1.0)
    w = fy * fy * fy * dr.fma(fy, dr.fma(fy, 6.0, -15.0), 10.0)
    dw = 30.0 * fy * fy * dr.fma(fy, fy - 2.0, 1.0)
    i0 = dr.fma(u, g10 - g00, g00)
    i1 = dr.fma(u, g11 - g01, g01)
    v = dr.fma(w, i1 - i0, i0)
    di0x = dr.fma(u, a10 - a00, a00) + du * (g10 - g00)
    di1x = dr.fma(u, a11 - a01, a01) + du * (g11 - g01)
    di0y = dr.fma(u, b10 - b00, b00)
    di1y = dr.fma(u, b11 - b01, b01)
    dvdx = dr.fma(w, di1x - di0x, di0x)
    dvdy = dr.fma(w, di1y - di0y, di0y) + dw * (i1 - i0)
    return v, dvdx, dvdy


def gradient_noise(x, y, perm):
    """Perlin's improved noise at lattice coordinates (x, y), z = 0: (v, dv/dx, dv/dy)."""
    ix, fx = split(x)
    iy, fy = split(y)
    return gradient_noise_cell(ix, iy, fx, fy, perm)


@dataclass
class KernelLattice:
    """An :class:`oceanboat.sea.noise.OctaveLattice` as opaque Dr.Jit scalars.

    Opaque, so that new values (wind, time) change memory, not the kernel.
    """

    m00: object
    m01: object
    m10: object
    m11: object
    int_u: object
    int_v: object
    frac_u: object
    frac_v: object
    weight: object
    wavenumber: object

    @classmethod
    def from_lattice(cls, lat) -> KernelLattice:
        values = dict(m00=mi.Float(lat.matrix[0, 0]), m01=mi.Float(lat.matrix[0, 1]),
                      m10=mi.Float(lat.matrix[1, 0]), m11=mi.Float(lat.matrix[1, 1]),
                      int_u=mi.Int32(int(lat.offset_int[0])),
                      int_v=mi.Int32(int(lat.offset_int[1])),
                      frac_u=mi.Float(lat.offset_frac[0]), frac_v=mi.Float(lat.offset_frac[1]),
                      weight=mi.Float(lat.weight), wavenumber=mi.Float(lat.wavenumber))
        for value in values.values():
            dr.make_opaque(value)
        return cls(**values)


def fractal_noise(x, y, lattices, *, kind: str = "value", smoothing: bool = True, perm=None,
                  weights=None):
    """Sum of octaves on the given lattices, with its gradient.

    Parameters
    ----------
    x, y
        ``mi.Float`` points of the noise plane [m], relative to the lattices'
        origin.
    lattices
        List of :class:`KernelLattice`.
    kind, smoothing
        As :func:`oceanboat.sea.noise.fractal_noise`.
    perm
        :func:`permutation_table` (gradient noise only).
    weights
        Optional per-octave ``mi.Float`` factors multiplying the lattice
        weights (e.g. amplitude × far-field fade).

    Returns
    -------
    (H, ∂H/∂x, ∂H/∂y) as ``mi.Float``.
    """
    x, y = mi.Float(x), mi.Float(y)
    total, gx, gy = mi.Float(0.0), mi.Float(0.0), mi.Float(0.0)
    for i, lat in enumerate(lattices):
        u = dr.fma(lat.m00, x, dr.fma(lat.m01, y, lat.frac_u))
        v = dr.fma(lat.m10, x, dr.fma(lat.m11, y, lat.frac_v))
        iu, fu = split(u)
        iv, fv = split(v)
        iu, iv = iu + lat.int_u, iv + lat.int_v
        if kind == "value":
            n, du, dv = value_noise_cell(iu, iv, fu, fv, smoothing)
        else:
            n, du, dv = gradient_noise_cell(iu, iv, fu, fv, perm)
        w = lat.weight if weights is None else lat.weight * weights[i]
        total = dr.fma(w, n, total)
        gx = dr.fma(w, dr.fma(lat.m00, du, lat.m10 * dv), gx)
        gy = dr.fma(w, dr.fma(lat.m01, du, lat.m11 * dv), gy)
    return total, gx, gy
