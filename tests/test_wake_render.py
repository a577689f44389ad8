"""The boat's wake on the rendered spectral sea: its heights and slopes on the mesh, its foam trail.

The wake itself (Kelvin's 19.47°, 2πU²/g) is tested on the field in tests/test_wake.py;
here, that the renderer draws that field: behind a sailing boat the sea mesh carries the
wake's slopes and foam (the BSDF's ``wake`` image on the mesh's polar grid), ahead of it and for a boat that
stands, nothing, and the ``foam.Y`` AOV shows the trail.
"""

from __future__ import annotations

import numpy as np

import oceanboat
from oceanboat.sea import surface
from oceanboat.sea.wake import track_for, with_wake


def _scene(**settings):
    scene = oceanboat.default_scene()
    for key, value in {"wind.speed": 8.0, **settings}.items():
        scene = scene.replace(key, value)
    return scene


def test_the_mesh_carries_the_wake_behind_the_boat_only():
    scene = _scene()
    track = track_for(scene)
    assert track.speed > 1.0
    ocean = surface.ocean_for(scene)
    without = surface.sea_frame(ocean, scene.camera.position, 0.0)
    waked = with_wake(without, 0.0, track)
    rel = waked.positions[:, [0, 2]].astype(float) - np.array(track.position)
    along = rel @ np.array(track.direction)
    ahead = along > 3.0 * track.length
    behind = (along < -track.length) & (along > -10 * track.length) & (np.abs(
        rel @ np.array([-track.direction[1], track.direction[0]])) < track.length)
    assert behind.sum() > 20
    assert waked.wake[behind, 1].max() > 0.2          # the foam trail
    assert np.abs(waked.wake[behind][:, [0, 2]]).max() > 1e-3
    assert np.all(waked.wake[ahead] == 0.0)
    assert not np.any(without.wake)
    dy = waked.positions[:, 1] - without.positions[:, 1]
    assert np.abs(dy[behind]).max() > 1e-3 and np.all(dy[ahead] == 0.0)


def _waked_frame(scene):
    ocean = surface.ocean_for(scene)
    return with_wake(surface.sea_frame(ocean, scene.camera.position, 0.0), 0.0, track_for(scene))


def test_the_bsdf_reads_the_vertices_wake_at_the_vertices(mi):
    """The ``wake`` image read by ``spectral_water`` at each vertex's undisplaced (x, z) is its value."""
    import drjit as dr

    from oceanboat.rendering.mitsuba_scene import spectral_water_bsdf

    scene = _scene()
    frame = _waked_frame(scene)
    bsdf = mi.load_dict(spectral_water_bsdf(mi, scene, surface.ocean_for(scene), frame))
    grid = surface.grid_for(scene.camera.position[1])
    # The vertices with a wake, and beyond ring 0 (the centre fan reads ring 0 flat).
    chosen = np.flatnonzero(np.any(frame.wake != 0.0, axis=1) & (grid.radii > grid.radii[1]))
    assert len(chosen) > 100
    si = dr.zeros(mi.SurfaceInteraction3f, len(chosen))
    si.uv = mi.Point2f(frame.texcoords[chosen, 0], frame.texcoords[chosen, 1])
    got = bsdf._wake(si)
    dr.eval(got)
    np.testing.assert_allclose(np.column_stack([got.x.numpy(), got.y.numpy(), got.z.numpy()]),
                               frame.wake[chosen], atol=2e-4 * np.abs(frame.wake).max())


def test_the_wake_image_is_the_vertices_on_their_rings(mi):
    """Row j, column s of the image is vertex 1 + j·spokes + s; between vertices the read is bilinear."""
    from oceanboat.sea import mesh as sea_mesh

    scene = _scene()
    frame = _waked_frame(scene)
    grid = surface.grid_for(scene.camera.position[1])
    image = surface.wake_image(frame, scene.camera.position[1])
    spokes, rings = sea_mesh.grid_shape(grid)
    assert image.shape == (rings, spokes, 4) and spokes == sea_mesh.SEGMENTS
    j, s = 40, 17
    np.testing.assert_array_equal(image[j, s, :3], frame.wake[1 + j * spokes + s])
    assert not image[..., 3].any()
    inner, growth = sea_mesh.ring_growth(grid)
    np.testing.assert_allclose(inner * growth ** np.arange(rings), grid.radii[1::spokes], rtol=1e-9)
    x, z = frame.texcoords[1 + j * spokes + s]
    u, v = sea_mesh.ring_coordinates(x, z, inner, growth, spokes, rings)
    np.testing.assert_allclose([u * spokes - 0.5, v * rings - 0.5], [s, j], atol=1e-3)


def test_a_standing_boat_leaves_no_wake():
    scene = _scene(**{"wind.speed": 0.0})
    track = track_for(scene)
    frame = with_wake(surface.sea_frame(surface.ocean_for(scene), scene.camera.position, 0.0), 0.0, track)
    assert track.speed == 0.0 and not np.any(frame.wake)


def test_the_foam_trail_shows_in_the_foam_layer():
    settings = {"render.width": 96, "render.height": 54, "render.spp": 1, "render.aovs": True,
                "camera.position": [-45.0, 12.0, 8.0], "camera.target": [-10.0, 0.0, 0.0],
                "camera.fov": 50.0}
    on = oceanboat.render(_scene(**settings)).layers["foam.Y"]
    off = oceanboat.render(_scene(**settings, **{"water.wake": False})).layers["foam.Y"]
    assert on.sum() > off.sum() + 5.0


def test_every_boat_of_a_fleet_leaves_its_wake():
    """Two boats far apart: each one's water behind it carries a foam trail; wakes add."""
    from oceanboat.sea.wake import tracks_for

    scene = oceanboat.default_scene().replace("wind.speed", 8.0)
    scene = oceanboat.scene.model.scene_from_dict({**scene.to_dict(), "fleet": [
        {"model": "sloop", "position": [-60.0, -40.0], "heading": 200.0}]})
    tracks = tracks_for(scene)
    assert len(tracks) == 2 and all(t.speed > 1.0 for t in tracks)
    frame = surface.sea_frame(surface.ocean_for(scene), scene.camera.position, 0.0)
    for track in tracks:
        frame = with_wake(frame, 0.0, track)
    for track in tracks:
        rel = frame.positions[:, [0, 2]].astype(float) - np.array(track.position)
        along = rel @ np.array(track.direction)
        across = rel @ np.array([-track.direction[1], track.direction[0]])
        behind = (along < -track.length) & (along > -6 * track.length) & (np.abs(across) < 0.5 * track.length)
        assert behind.sum() > 5 and frame.wake[behind, 1].max() > 0.2, track.position
