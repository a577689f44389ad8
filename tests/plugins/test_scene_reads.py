"""What the integrators read of the scene: the boats' boxes and the grid that culls them.

Reference no one here wrote: Mitsuba's own ``BoundingBox3f.ray_intersect`` (slab test). The
grid (:func:`oceanboat.plugins.scene_reads.near_a_box`) may only leave out a child that
meets no box: every lane the slab test finds a box for must be kept.
"""

from __future__ import annotations

import numpy as np
import pytest


def _fleet_boxes(rng, boats: int):
    """Boat-like boxes: 3–12 m long, 1–4 m wide, keel 1–3 m down, masthead 8–16 m up, over 200 m."""
    centre = rng.uniform(-100.0, 100.0, (boats, 2))
    half = np.column_stack([rng.uniform(1.5, 6.0, boats), rng.uniform(0.5, 2.0, boats)])
    low = np.column_stack([centre[:, 0] - half[:, 0], -rng.uniform(1.0, 3.0, boats), centre[:, 1] - half[:, 1]])
    high = np.column_stack([centre[:, 0] + half[:, 0], rng.uniform(8.0, 16.0, boats), centre[:, 1] + half[:, 1]])
    return low, high


@pytest.mark.parametrize("boats", [1, 5, 40])
def test_the_grid_keeps_every_child_that_meets_a_box(mi, boats):
    import drjit as dr

    from oceanboat.plugins.scene_reads import GRID_REACH, box_grid, near_a_box

    rng = np.random.default_rng(boats)
    low, high = _fleet_boxes(rng, boats)
    n = 400_000
    # Children leaving the sea (y from -1 to 1.5 m) downwards: most steep (refracted), some
    # grazing (mirror children the normal map tilted into the sea), from all over the fleet.
    p = np.column_stack([rng.uniform(-130.0, 130.0, n), rng.uniform(-1.0, 1.5, n), rng.uniform(-130.0, 130.0, n)])
    d = rng.normal(size=(n, 3))
    d[:, 1] = -np.abs(d[:, 1]) * np.where(rng.random(n) < 0.8, 3.0, 0.05)
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    ray = mi.Ray3f(mi.Point3f(*p.T.astype(np.float32)), mi.Vector3f(*d.T.astype(np.float32)))
    meets = mi.Bool(False)
    for lo, hi in zip(low, high, strict=True):
        hit, _, far = mi.BoundingBox3f(mi.Point3f(*lo.tolist()), mi.Point3f(*hi.tolist())).ray_intersect(ray)
        meets |= hit & (far > 0.0)
    near = near_a_box(box_grid(low, high), ray.o, ray.d, mi.Bool(True))
    meets, near = np.asarray(meets), np.asarray(near)
    assert meets.sum() > 100
    assert not (meets & ~near).any()  # conservative: never a child that meets a box
    # And it culls: the children far from every box (and not grazing) are left out.
    reach = (p[:, 1] - low[:, 1].min()) * np.hypot(d[:, 0], d[:, 2]) / -d[:, 1]
    # Over 200 m × 200 m, 40 boats' widened footprints cover 11 % of the children that stay
    # near their start (1 boat: 0.3 %), and the grazing ones (20 %) are all kept.
    assert (~near[reach <= GRID_REACH]).mean() > 0.8 and near.mean() < 0.6
    dr.eval()


def test_without_boats_the_grid_keeps_nothing(mi):
    from oceanboat.plugins.scene_reads import box_grid, near_a_box

    grid = box_grid(np.zeros((0, 3)), np.zeros((0, 3)))
    near = near_a_box(grid, mi.Point3f(0.0, 0.0, 0.0), mi.Vector3f(0.0, -1.0, 0.0), mi.Bool(True))
    assert not np.asarray(near).any()


def test_the_grid_changes_no_pixel_of_a_fleet(mi):
    """Whitted with and without the grid: the same picture, bit for bit (the grid only spares
    slab tests that would have missed)."""
    from oceanboat.plugins.scene_reads import boat_boxes
    from oceanboat.rendering import mitsuba_scene as ms
    from oceanboat.rendering.renderer import Renderer
    from oceanboat.scene.model import scene_from_dict

    twin = {"model": "sloop", "heading": 40.0}
    scene = scene_from_dict({
        "render": {"width": 160, "height": 90, "spp": 4},
        "camera": {"position": [-30.0, 2.0, 0.0], "target": [0.0, -1.0, 0.0], "fov": 50.0},
        "boat": {"model": "sloop", "heading": 10.0, "position": [0.0, -6.0]},
        "fleet": [{**twin, "position": [5.0, 8.0]}, {**twin, "position": [30.0, 2.0]},
                  {"model": "seed", "position": [25.0, -12.0]}]})
    renderer = Renderer(scene)
    # The twins share merged meshes (boats2-3_…): their boxes come apart, one per boat.
    assert any(s.id().startswith("boats2-3_") for s in renderer.mi_scene.shapes())
    boxes, _ = boat_boxes(renderer.mi_scene)
    centres = sorted(round(float((b.min.x[0] + b.max.x[0]) / 2)) for b in boxes)
    assert len(boxes) == 4 and all(abs(c - x) < 6 for c, x in zip(centres, [0, 5, 25, 30], strict=True))
    props = ms.integrator_dict(scene, ms.lighting(scene, mi))
    images = [np.asarray(mi.render(renderer.mi_scene, integrator=mi.load_dict({**props, "box_grid": grid}),
                                   seed=3, spp=4)) for grid in (True, False)]
    np.testing.assert_array_equal(images[0], images[1])
