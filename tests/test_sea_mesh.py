"""oceanboat.sea.flat_mesh: the sea as nested annuli, exact hit points near the camera."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from oceanboat.scene.model import apply_overrides, default_scene
from oceanboat.sea import flat_mesh as sea_mesh


@pytest.mark.parametrize("height", [0.0, 0.3, 2.5, 40.0, 2000.0])
def test_radii_grow_with_the_camera_height_and_reach_past_the_horizon(height):
    radii = np.array(sea_mesh.sea_radii(height))
    assert len(radii) == len(sea_mesh.LEVELS)
    assert radii[0] >= 40.0 * height and np.all(radii[1:] > radii[:-1])
    # The edge lies at most 10⁻⁵ rad below the horizon, far below a pixel.
    assert height / radii[-1] <= 1e-5


def test_mesh_tiles_the_square_once_facing_up():
    vertices, faces = sea_mesh.sea_mesh((3.0, 2.5, -7.0))
    mesh = trimesh.Trimesh(vertices, faces, process=False)
    half = sea_mesh.sea_radii(2.5)[-1]
    assert np.all(mesh.face_normals[:, 1] > 0.999)
    assert np.allclose(vertices[:, 1], 0.0)
    # No holes and no overlaps: the triangles' areas sum to the square's.
    assert mesh.area == pytest.approx((2.0 * half) ** 2, rel=1e-9)
    assert np.allclose(mesh.bounds[:, [0, 2]], [[3.0 - half, -7.0 - half], [3.0 + half, -7.0 + half]])
    # Watertight: every inner edge is shared by two triangles, only the rim is open.
    assert len(mesh.faces) == 2 + 8 * (len(sea_mesh.LEVELS) - 1)
    merged = trimesh.Trimesh(vertices, faces)  # merges the annuli's shared corners
    boundary = trimesh.grouping.group_rows(merged.edges_sorted, require_count=1)
    assert len(boundary) == 4


def test_hit_points_near_the_camera_are_exact(mi):
    """The water mesh's hit points agree with the analytic ray–plane intersection to 10⁻⁴ m.

    A single rectangle 2·10⁶ m wide was off by 7.5 cm (median) 14–20 m away.
    """
    from oceanboat.rendering.renderer import Renderer

    scene = apply_overrides(default_scene(), {"render.width": 64, "render.height": 36,
                                              "water.model": "noise"})
    mi_scene = Renderer(scene).mi_scene
    rng = np.random.default_rng(2)
    n = 20_000
    uv = mi.Point2f(rng.random(n).astype(np.float32), rng.uniform(0.6, 1.0, n).astype(np.float32))
    ray, _ = mi_scene.sensors()[0].sample_ray(0.0, 0.5, uv, mi.Point2f(0.5, 0.5))
    si = mi_scene.ray_intersect(ray)
    water = next(shape for shape in mi_scene.shapes() if shape.id() == "water")
    p = np.array(si.p)
    o, d = np.array(ray.o, dtype=np.float64), np.array(ray.d, dtype=np.float64)
    on_water = np.array(si.is_valid() & (si.shape == mi.ShapePtr(water)))
    exact = o - d * (o[1] / d[1])
    error = np.linalg.norm(p - exact, axis=0)[on_water]
    distance = np.linalg.norm(exact - o, axis=0)[on_water]
    assert on_water.sum() > 1000 and distance.min() < 20.0
    assert np.all(error[distance < 60.0] < 1e-4)
