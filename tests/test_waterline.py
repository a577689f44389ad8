"""Where the sea meets the hull (:mod:`oceanboat.sea.waterline`): no sea in the cockpit well, nothing else moved."""

from __future__ import annotations

import numpy as np
import pytest

from oceanboat.boat.mount import waterline_frame, world_scene
from oceanboat.boat.pose import boat_pose
from oceanboat.scene.model import default_scene
from oceanboat.sea.waterline import SOLE_CLEARANCE, cockpit_well

#: Vertices of the sea mesh over the well with the camera on the stern pulpit (its mesh is fine there).
LEAST_WELL_VERTICES = 20


def _heeled_onboard():
    """The sloop at 28° of heel on a beam reach in 14 m/s, the camera on its stern pulpit: the lee side
    of the cockpit's sole is under the sea's surface (measured: the case that showed a puddle of sea)."""
    scene = default_scene().replace("water.model", "spectral").replace("boat.model", "sloop")
    for key, value in {"wind.speed": 14.0, "wind.direction": 100.0, "boat.heading": 10.0,
                       "camera.mount": "boat", "camera.position": [-3.6, 1.9, 0.0],
                       "camera.direction": [1.0, -0.3, 0.0]}.items():
        scene = scene.replace(key, value)
    return world_scene(scene)


def _local(scene, positions):
    rot, origin = waterline_frame(scene, boat_pose(scene))
    return (np.asarray(positions, dtype=float) - origin) @ rot


def _over_well(local, well):
    x, z = local[:, 0], local[:, 2]
    return (x > well.x0) & (x < well.x1) & (np.abs(z) < well.half_width(x))


def test_sloop_well_is_measured():
    well = cockpit_well(_heeled_onboard())
    assert 0.3 < well.sole < 0.6 and -3.6 < well.x0 < well.x1 < -1.4  # the 8 m sloop's well, aft
    assert cockpit_well(default_scene().replace("boat.model", "seed")) is None


def test_no_sea_in_the_cockpit_well():
    """The sea mesh the renderer draws stays below the cockpit's sole (it rose 0.1 m above it before)."""
    from oceanboat.rendering import mitsuba_scene as ms
    from oceanboat.sea import surface
    from oceanboat.sea.wake import track_for, with_wake

    scene = _heeled_onboard()
    well = cockpit_well(scene)
    ocean, frame = ms._spectral_sea(scene)
    raw = with_wake(surface.sea_frame(ocean, scene.camera.position, scene.water.time,
                                      scene.water.foam_persistence), scene.water.time, track_for(scene))
    before, after = _local(scene, raw.positions), _local(scene, frame.positions)
    over = _over_well(before, well)
    assert over.sum() >= LEAST_WELL_VERTICES
    assert before[over, 1].max() > well.sole  # the case does put the sea over the sole
    assert after[over, 1].max() <= well.sole - SOLE_CLEARANCE + 1e-3
    # Nothing else moved: the water outside the well is the sea's own, to the float.
    np.testing.assert_array_equal(frame.positions[~over], raw.positions[~over])


@pytest.mark.parametrize("wind", [0.0, 5.0])
def test_upright_sea_is_untouched(wind):
    """Upright in light air the sea stays under the sole: the mesh is exactly the sea's."""
    from oceanboat.rendering import mitsuba_scene as ms
    from oceanboat.sea import surface

    scene = default_scene().replace("water.model", "spectral").replace("boat.model", "sloop") \
        .replace("wind.speed", wind).replace("water.wake", False)
    _, frame = ms._spectral_sea(scene)
    raw = surface.sea_frame(surface.ocean_for(scene), scene.camera.position, scene.water.time,
                            scene.water.foam_persistence)
    np.testing.assert_array_equal(frame.positions, raw.positions)
