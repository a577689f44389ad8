"""The spectral sea's tiled bilinear lookup against Dr.Jit's own ``Texture2f`` (linear, repeat).

Reference no one here wrote: ``mi.Texture2f(tensor, filter_mode=Linear,
wrap_mode=Repeat).eval(((u + ½)/columns, (v + ½)/rows))``, Dr.Jit's texture,
whose texel centres sit half a texel in.
"""

from __future__ import annotations

import numpy as np
import pytest


@pytest.mark.parametrize(("rows", "columns"), [(16, 16), (256, 256), (24, 40), (7, 5)])
def test_bilinear_repeat_is_drjit_texture(mi, rows, columns):
    import drjit as dr

    from oceanboat.plugins.tile_lookup import bilinear_repeat

    rng = np.random.default_rng(rows * 1000 + columns)
    image = rng.normal(size=(rows, columns, 4)).astype(np.float32)
    tensor = mi.TensorXf(image)
    texture = mi.Texture2f(tensor, use_accel=False, filter_mode=dr.FilterMode.Linear,
                           wrap_mode=dr.WrapMode.Repeat)
    # Points in and far outside the first tile, negative ones, and exact grid points
    # (where the wrap of a size that is not a power of two can be one texel off).
    u = np.concatenate([rng.uniform(-3.0 * columns, 5.0 * columns, 4000),
                        np.arange(-2 * columns, 2 * columns + 1, dtype=float)])
    v = np.concatenate([rng.uniform(-5.0 * rows, 3.0 * rows, 4000),
                        np.resize(np.arange(-2 * rows, 2 * rows + 1, dtype=float), 4 * columns + 1)])
    ours = bilinear_repeat(tensor.array, rows, columns, mi.Float(u), mi.Float(v))
    theirs = texture.eval(mi.Point2f(mi.Float((u + 0.5) / columns), mi.Float((v + 0.5) / rows)))
    # The texture's own coordinate, (u + ½)/columns scaled back by columns in float32, is
    # rounded to ~1e-4 texel at |u| ~ 1000: values ~N(0, 1) then differ by up to ~1e-4.
    # A texel off (a wrong wrap) would differ by ~1.
    for channel in range(4):
        np.testing.assert_allclose(np.array(ours[channel]), np.array(theirs[channel]),
                                   rtol=0, atol=2e-4)


def test_bilinear_repeat_reads_the_grid_points(mi):
    """At grid point (row j, column i) the value is the image's texel there, in every tile."""
    from oceanboat.plugins.tile_lookup import bilinear_repeat

    image = np.arange(6 * 10 * 4, dtype=np.float32).reshape(6, 10, 4)
    tensor = mi.TensorXf(image)
    j, i = np.meshgrid(np.arange(6), np.arange(10), indexing="ij")
    for tile_u, tile_v in [(0, 0), (3, -2), (-7, 5)]:
        got = bilinear_repeat(tensor.array, 6, 10, mi.Float((i + 10 * tile_u).ravel().astype(float)),
                              mi.Float((j + 6 * tile_v).ravel().astype(float)))
        for channel in range(4):
            assert np.array(got[channel]).tolist() == image[..., channel].ravel().tolist()
