"""A camera that rides the sea (``camera.mount``, :mod:`oceanboat.boat.mount`): on the boat, on a buoy."""

from __future__ import annotations

import math

import numpy as np
import pytest

from oceanboat.boat.mount import buoy_attitude, world_camera, world_scene
from oceanboat.scene.model import default_scene

#: A regular swell much longer than the buoy (50 m against 1 m) is followed within 1 % of its height.
BUOY_FOLLOW = 0.01
#: The mounted camera agrees with the hull's placement to this [m] (the round Earth's d²/2R over a
#: few metres between the lens and the waterplane's centre, 1e-6 m, and float64 round-off).
MOUNT_TOLERANCE = 1e-4
#: The boat-mounted camera sees the boat at the same pixel: its mask's centroid moves < 1 px.
CENTROID_PX = 1.0

STERN = (-3.6, 1.9, 0.0)


def _sloop(**changes):
    scene = default_scene().replace("water.model", "spectral").replace("boat.model", "sloop")
    for key, value in changes.items():
        scene = scene.replace(key.replace("__", "."), value)
    return scene


def _regular_swell(amplitude=1.0, wavelength=50.0, period=6.0):
    """``sea_height(ocean, x, z, t)`` of one regular wave travelling along +x."""
    k, w = 2.0 * math.pi / wavelength, 2.0 * math.pi / period

    def height(ocean, x, z, t, steps=None):
        return amplitude * np.cos(k * np.asarray(x, dtype=float) - w * t) + 0.0 * np.asarray(z, dtype=float)

    return k, w, height


def test_unmounted_camera_is_unchanged():
    scene = _sloop()
    assert world_camera(scene) is scene.camera and world_scene(scene) is scene


def test_buoy_attitude_on_a_regular_swell():
    """Heave = the surface height at the buoy, tilt = its slope (the waterplane filter, 1 m wide)."""
    amp, wavelength = 1.0, 50.0
    k = 2.0 * math.pi / wavelength
    for phase in (0.0, 0.8, 2.0, 3.5):
        def eta(x, z, phase=phase):
            return amp * np.cos(k * x - phase) + 0.0 * z
        heave, tilt = buoy_attitude(eta, 3.0, -2.0, 1.0)
        assert heave == pytest.approx(amp * math.cos(3.0 * k - phase), abs=BUOY_FOLLOW * amp)
        slope = -amp * k * math.sin(3.0 * k - phase)  # ∂η/∂x
        normal = tilt @ np.array([0.0, 1.0, 0.0])
        assert -normal[0] / normal[1] == pytest.approx(slope, abs=BUOY_FOLLOW * amp * k)
        assert abs(normal[2]) < 1e-9
        np.testing.assert_allclose(tilt @ tilt.T, np.eye(3), atol=1e-12)


def test_buoy_camera_height_follows_the_swell(monkeypatch):
    """On a regular swell, the buoy camera's height is the surface height at its point plus the lens height."""
    import oceanboat.boat.mount
    import oceanboat.boat.pose

    _, _, height = _regular_swell()
    monkeypatch.setattr(oceanboat.boat.pose, "sea_height", height)
    monkeypatch.setattr(oceanboat.boat.mount, "sea_height", height)  # the buoy reads it too
    lens = 1.5
    scene = _sloop(camera__mount="buoy", camera__position=[4.0, lens, 30.0], camera__buoy_diameter=1.0)
    heights = []
    for t in np.arange(0.0, 6.0, 0.75):
        cam = world_camera(scene, float(t))
        surface = float(height(None, 4.0, 30.0, float(t)))
        # The lens sits lens·cos(tilt) above the buoy's waterline (slope ≤ 0.13: ≤ 1.2 cm less).
        assert cam.position[1] == pytest.approx(surface + lens, abs=BUOY_FOLLOW + 0.02)
        heights.append(cam.position[1])
    assert np.ptp(heights) > 1.8  # it rides the 2 m swell, crest to trough


def test_buoy_camera_looks_along_the_tilt(monkeypatch):
    import oceanboat.boat.mount
    import oceanboat.boat.pose

    k, w, height = _regular_swell()
    monkeypatch.setattr(oceanboat.boat.pose, "sea_height", height)
    monkeypatch.setattr(oceanboat.boat.mount, "sea_height", height)  # the buoy reads it too
    scene = _sloop(camera__mount="buoy", camera__position=[0.0, 1.5, 0.0], camera__direction=[1.0, 0.0, 0.0])
    t = 0.25 * 2.0 * math.pi / w  # ∂η/∂x = −a k sin(−ωt) > 0: the surface rises toward +x
    cam = world_camera(scene, t)
    assert cam.direction[1] > 0.5 * k  # the buoy leans back: the lens looks up the slope
    assert np.linalg.norm(cam.up) == pytest.approx(1.0)


def _boat_frame_position(frame, cam):
    """The world camera's position in the mount frame of the boat as the renderer places the hull."""
    from oceanboat.boat.scene_boat import boat_draft
    from oceanboat.rendering.mitsuba_scene import boat_placement

    rot, shift = boat_placement(frame)
    body = rot.T @ (np.asarray(cam.position) - shift)
    return body - np.array([0.0, boat_draft(frame), 0.0]), rot.T @ np.asarray(cam.direction)


def test_boat_camera_is_fixed_in_the_boat_frame():
    """Over an animation the camera stays at camera.position in the hull's frame, wherever the hull goes."""
    from oceanboat.jobs.animation import frame_poses, frame_scene

    scene = _sloop(wind__speed=10.0, wind__direction=100.0, boat__heading=10.0, animation__frames=5,
                   animation__dt=0.7, camera__mount="boat", camera__position=list(STERN),
                   camera__direction=[1.0, -0.1, 0.0])
    seen = []
    for pose in frame_poses(scene):
        frame = frame_scene(scene, pose)
        cam = world_scene(frame).camera
        body, forward = _boat_frame_position(frame, cam)
        np.testing.assert_allclose(body, STERN, atol=MOUNT_TOLERANCE)
        np.testing.assert_allclose(forward / np.linalg.norm(forward),
                                   np.array([1.0, -0.1, 0.0]) / math.hypot(1.0, 0.1), atol=1e-9)
        seen.append(cam.position)
    assert np.ptp(np.asarray(seen), axis=0).max() > 1.0  # the world camera moved with the boat


@pytest.mark.slow
def test_boat_camera_sees_the_boat_at_the_same_pixel(tmp_path):
    """Four frames of an animation from the stern pulpit: the boat mask's centroid moves < 1 px."""
    from oceanboat.jobs.animation import frame_poses, frame_scene
    from oceanboat.rendering.renderer import Renderer

    scene = _sloop(wind__speed=10.0, wind__direction=100.0, boat__heading=10.0, animation__frames=4,
                   animation__dt=0.8, camera__mount="boat", camera__position=list(STERN),
                   camera__direction=[1.0, -0.12, 0.0], camera__fov=70.0, render__width=96,
                   render__height=54, render__spp=1, render__aovs=True, render__sampler="regular")
    poses = frame_poses(scene)
    renderer = Renderer(frame_scene(scene, poses[0]))
    centroids, cams = [], []
    for pose in poses:
        renderer.update(frame_scene(scene, pose))
        mask = renderer.render().layers["boat.Y"]
        rows, cols = np.indices(mask.shape)
        centroids.append((float((mask * cols).sum() / mask.sum()), float((mask * rows).sum() / mask.sum())))
        cams.append(renderer.scene.camera.position)
    assert np.ptp(np.asarray(cams), axis=0).max() > 1.0  # the camera did move through the world
    assert np.ptp(np.asarray(centroids), axis=0).max() < CENTROID_PX
