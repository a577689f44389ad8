"""oceanboat.sea.mesh.locate: the triangle of the polar grid under a point, and its barycentrics."""

from __future__ import annotations

import numpy as np
import pytest

from oceanboat.sea import mesh


@pytest.mark.parametrize("height", [2.5, 300.0])
def test_locate_finds_the_triangle_and_weights_that_rebuild_the_point(height):
    grid = mesh.polar_grid(height)
    rng = np.random.default_rng(7)
    r = np.exp(rng.uniform(np.log(1e-3), np.log(0.99 * grid.radii.max()), 50_000))
    phi = rng.uniform(0.0, 2.0 * np.pi, r.size)
    x, z = r * np.cos(phi), r * np.sin(phi)
    face, bary = mesh.locate(grid, x, z)
    assert np.all(face >= 0) and np.all(bary >= -1e-9)
    np.testing.assert_allclose(bary.sum(axis=1), 1.0, atol=1e-12)
    corners = grid.offsets[grid.faces[face].astype(np.int64)]
    rebuilt = np.einsum("ni,nij->nj", bary, corners)
    np.testing.assert_allclose(rebuilt, np.column_stack([x, z]), atol=1e-9 * grid.radii.max())
    # Points just inside a ring's circle but beyond the chord between two spokes lie in
    # the next cell out: the found triangle's outer corners reach past the point.
    assert np.all(grid.radii[grid.faces[face].astype(np.int64)].max(axis=1) >= r - 1e-9)


def test_a_point_beyond_the_mesh_has_no_triangle():
    grid = mesh.polar_grid(2.5)
    face, bary = mesh.locate(grid, np.array([2.0 * grid.radii.max()]), np.array([0.0]))
    assert face[0] == -1 and np.all(bary[0] == 0.0)
