"""Bilinear lookups in an image that tiles the plane, for the spectral sea's cascades.

Dr.Jit's ``Texture2f`` (linear filter, repeat) computes the same value, but in
the LLVM backend it wraps each corner's integer index by a division and reads
through its general N-dimensional path. The sea reads up to four such images
and the wake at every water hit; with this lookup the default scene's whitted
render (1280×720×16) went from 1.63 to 1.56 s (interleaved runs). Here the wrap
is done once per axis in floating point, exactly for any size, and each corner
is one packet gather of its four channels.
"""

from __future__ import annotations

import drjit as dr
import mitsuba as mi


def _wrapped(corner, size: int):
    """``corner`` (a whole number of texels, as a Float) modulo ``size``, as UInt32 in [0, size)."""
    # Exact where ``corner`` is: the floor of corner/size may be one off for a size that is
    # not a power of two, and the two selects mend that.
    index = corner - size * dr.floor(corner * (1.0 / size))
    index = dr.select(index >= size, index - size, index)
    index = dr.select(index < 0.0, index + size, index)
    # A lane with no finite coordinate (one no lookup is made for) still reads in bounds.
    return mi.UInt32(dr.clip(index, 0.0, size - 1.0))


def bilinear_repeat(texels, rows: int, columns: int, u, v, active=True):
    """The bilinear value of a rows × columns × 4 image repeated over the plane.

    Parameters
    ----------
    texels : mi.Float
        The image's values, flat: row, column, channel (a ``TensorXf``'s ``.array``).
    rows, columns : int
        Its shape.
    u, v : mi.Float
        The point in texels along the columns and the rows: grid point (row j,
        column i) lies at (u, v) = (i, j), and (u + columns, v) is the same point.
    active : mi.Bool
        The lanes to read; the others get 0 (and load nothing).

    Returns
    -------
    mi.Vector4f
        The four channels, interpolated as ``Texture2f(..., Linear, Repeat)`` reads
        them at ((u + ½)/columns, (v + ½)/rows).
    """
    fu, fv = dr.floor(u), dr.floor(v)
    tu, tv = u - fu, v - fv
    iu = _wrapped(fu, columns)
    iv = _wrapped(fv, rows)
    iu1 = dr.select(iu == columns - 1, 0, iu + 1)
    row0 = iv * columns
    row1 = dr.select(iv == rows - 1, 0, row0 + columns)
    q00 = dr.gather(mi.Vector4f, texels, row0 + iu, active)
    q01 = dr.gather(mi.Vector4f, texels, row0 + iu1, active)
    q10 = dr.gather(mi.Vector4f, texels, row1 + iu, active)
    q11 = dr.gather(mi.Vector4f, texels, row1 + iu1, active)
    return dr.lerp(dr.lerp(q00, q01, tu), dr.lerp(q10, q11, tu), tv)
