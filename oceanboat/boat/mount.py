"""A camera that rides the sea: on the boat or on a buoy (``camera.mount``, SPEC §16 / issue 11).

:func:`world_camera` turns a scene's camera into the world-frame camera of one
instant of the sea's clock; :func:`world_scene` is the scene with that camera
(``camera.mount = "none"``), which is what the renderer, the export and the
annotations draw. Both are pure functions of (scene, t): no state, so a frame
of an animation is the same whoever renders it.

Mounts
------
``none``
    ``camera.position``, ``direction``, ``target`` and ``up`` are in the world
    frame (:mod:`oceanboat.scene.frame`: +x north, +y up, +z east).
``boat``
    They are in the **mount frame of the boat**: the axes of the boat frame
    (:mod:`oceanboat.boat.meshes`: +x toward the bow, +y up the mast, +z to starboard),
    its origin at the centre of the waterplane (midships, on the waterline of
    the boat at rest: the point :attr:`oceanboat.boat.pose.BoatPose.position`
    follows). A camera on the stern pulpit of the 8 m sloop is about
    ``position = [-3.75, 1.9, 0]`` (3.75 m aft of midships, 1.9 m above the
    water), looking forward ``direction = [1, -0.2, 0]``. Every instant the
    camera takes the boat's pose (:func:`oceanboat.boat.pose.boat_pose`): position,
    heading, heel + roll, pitch and heave, exactly as the hull's vertices do
    (:func:`oceanboat.boat.meshes.placement`), so the boat stays still in the picture.
``buoy``
    A small spar buoy of diameter ``camera.buoy_diameter`` floats at
    ``camera.position``'s (x, z); ``camera.position[1]`` is the height of the
    lens above the buoy's waterline. The buoy heaves with the sea's height
    there and tilts with its slope, both low-pass filtered over its diameter
    by the hull's waterplane filter (:func:`oceanboat.boat.pose.waterplane_fit` on a
    circle of that diameter: the least-squares plane through the heights over
    its waterplane), quasi-static as the boat. It does not turn about the
    vertical: ``direction``, ``target`` and ``up`` are world-frame vectors
    (the target a world point seen from the untilted lens), tilted with it.

On the noise water (a flat plane y = 0) the boat keeps its heading and
position only, and a buoy stays level at y = 0.

The boat's pose depends on the camera through the round Earth's drop d²/2R
(:func:`oceanboat.boat.pose.boat_pose`); the mounted camera takes the pose of the
boat seen from right above it (no drop), and the picture's boat sits d²/2R
lower with d the lens's distance from the waterplane's centre: 1.3 µm at 4 m.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from oceanboat.boat.meshes import placement
from oceanboat.boat.pose import boat_pose, sea_height, waterplane_fit
from oceanboat.boat.scene_boat import boat_draft
from oceanboat.sea.surface import ocean_for

#: What the camera can ride (``camera.mount``).
MOUNTS = ("none", "boat", "buoy")


def _rotation_between(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """3×3 rotation taking unit vector ``a`` to unit vector ``b`` about ``a × b`` (identity when parallel)."""
    axis = np.cross(a, b)
    s, c = float(np.linalg.norm(axis)), float(np.dot(a, b))
    if s < 1e-15:
        return np.eye(3)
    k = axis / s
    kx = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + s * kx + (1.0 - c) * (kx @ kx)


def buoy_attitude(height, x: float, z: float, diameter: float,
                  rotation_deg: float = 0.0) -> tuple[float, np.ndarray]:
    """Heave [m] and tilt (3×3 rotation, world frame) of a buoy of ``diameter`` [m] at world (x, z) [m].

    Parameters
    ----------
    height : callable
        ``height(x, z)`` → sea heights [m] at world points (arrays (n,)).
    x, z : float
        World position of the buoy [m].
    diameter : float
        Its waterplane's diameter [m] (> 0): waves shorter than it are averaged out.
    rotation_deg : float
        Scene rotation (``sun.rotation``) [deg]; the result does not depend on it.

    Returns
    -------
    heave : the least-squares plane's height at (x, z) [m]; tilt : the rotation
    taking +y to the plane's normal (about the horizontal axis, no turn about the vertical).
    """
    if not diameter > 0:
        raise ValueError(f"buoy diameter must be > 0 m, not {diameter!r}")

    # Heading = the scene rotation puts the "bow" along world +x and "starboard" along +z.
    heave, pitch, roll = waterplane_fit(height, (float(x), float(z)), rotation_deg, diameter, diameter,
                                        rotation_deg)
    sx, sz = math.tan(math.radians(pitch)), -math.tan(math.radians(roll))  # ∂η/∂x, ∂η/∂z
    normal = np.array([-sx, 1.0, -sz]) / math.sqrt(1.0 + sx * sx + sz * sz)
    return heave, _rotation_between(np.array([0.0, 1.0, 0.0]), normal)


def boat_mount_frame(scene, t: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(R, origin): the boat's mount frame in the world frame at the sea's clock ``t`` [s].

    A point p of the mount frame (see the module docstring) is at R p + origin
    in the world; a vector v is R v. ``t`` defaults to ``water.time``.
    """

    return waterline_frame(scene, boat_pose(_above_boat(scene), t))


def waterline_frame(scene, pose) -> tuple[np.ndarray, np.ndarray]:
    """(R, origin) of the scene's boat frame, its origin moved up to the waterplane's centre, at ``pose``.

    The hull's placement (:func:`oceanboat.boat.meshes.placement`, as the renderer places
    it) for a :class:`oceanboat.boat.pose.BoatPose`; a point p of that frame is at R p + origin.
    """

    draft = boat_draft(scene)
    attitude = ({"heel_deg": pose.total_heel, "pitch_deg": pose.pitch, "heave": pose.position[1]}
                if scene.water.model == "spectral" else {})
    rot, shift = placement((pose.position[0], pose.position[2]), pose.heading, draft, scene.sun.rotation,
                           **attitude)
    return rot, rot @ np.array([0.0, draft, 0.0]) + shift


def _above_boat(scene):
    """``scene`` with an unmounted camera right above the boat (the pose's Earth drop is then 0)."""
    cam, b = scene.camera, scene.boat
    camera = dataclasses.replace(cam, mount="none", target=None,
                                 position=(float(b.position[0]), cam.position[1], float(b.position[1])))
    return dataclasses.replace(scene, camera=camera)


def buoy_frame(scene, t: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(R, origin): the buoy's frame in the world frame at ``t`` [s]: origin on its waterline, R its tilt."""
    cam = scene.camera
    x, z = float(cam.position[0]), float(cam.position[2])
    if scene.water.model != "spectral":
        return np.eye(3), np.array([x, 0.0, z])

    t = float(scene.water.time if t is None else t)
    ocean = ocean_for(scene)
    heave, tilt = buoy_attitude(lambda px, pz: sea_height(ocean, px, pz, t), x, z, cam.buoy_diameter,
                                scene.sun.rotation)
    return tilt, np.array([x, heave, z])  # at the camera's foot: no Earth drop


def world_camera(scene, t: float | None = None):
    """The scene's camera in the world frame (``mount = "none"``) at the sea's clock ``t`` [s].

    ``t`` defaults to ``water.time`` (a still, or an animation frame's scene). An
    unmounted camera comes back as it is.
    """
    cam = scene.camera
    if cam.mount == "none":
        return cam
    if cam.mount == "boat":
        rot, origin = boat_mount_frame(scene, t)
        lens = np.asarray(cam.position, dtype=float)
    else:
        rot, origin = buoy_frame(scene, t)
        lens = np.array([0.0, cam.position[1], 0.0])
    forward = np.asarray(cam.direction, dtype=float)
    if cam.target is not None:  # boat: a point of the mount frame; buoy: a world point
        seen_from = lens if cam.mount == "boat" else origin + lens
        forward = np.asarray(cam.target, dtype=float) - seen_from
    return dataclasses.replace(
        cam, mount="none", target=None, position=_tuple(rot @ lens + origin),
        direction=_tuple(rot @ forward), up=_tuple(rot @ np.asarray(cam.up, dtype=float)))


def _tuple(v: np.ndarray) -> tuple[float, float, float]:
    return tuple(float(c) for c in v)


def world_scene(scene):
    """``scene`` with its camera in the world frame at ``water.time`` (:func:`world_camera`).

    The same object when the camera is unmounted. This is the scene the renderer loads.
    """
    if scene.camera.mount == "none":
        return scene
    return dataclasses.replace(scene, camera=world_camera(scene))


__all__ = ["MOUNTS", "boat_mount_frame", "buoy_attitude", "buoy_frame", "waterline_frame", "world_camera",
           "world_scene"]
