"""The world frame, once for the whole package.

oceanboat uses Mitsuba's right-handed frame in metres:

* **+x north, +y up, +z east** (the original program used z west, a
  left-handed frame that mirrors images);
* the water surface is the plane y = 0;
* compass angles (sun azimuth, boat heading, wind direction) are degrees
  clockwise from north seen from above: azimuth 90° is east (+z);
* the *scene rotation* ``rotation_deg`` (the original's θ) turns the compass
  relative to the scene: it is the compass azimuth that the scene's +x axis
  points to. With the default 0, +x is north; with 90, +x is east and north is
  −z. The original's θ, "the angle between the X axis and the direction to
  the south", is 180° − ``rotation_deg``.

A direction of compass azimuth A and elevation h is, in the world frame,
``(cos h cos(A − ρ), sin h, cos h sin(A − ρ))`` with ρ = ``rotation_deg``.
"""

from __future__ import annotations

import numpy as np


def compass_to_world(azimuth_deg, elevation_deg=0.0, rotation_deg=0.0) -> np.ndarray:
    """Unit vector(s) in the world frame for compass azimuth and elevation.

    Parameters
    ----------
    azimuth_deg
        Degrees clockwise from north; scalar or array of shape (n,).
    elevation_deg
        Degrees above the horizontal plane, −90 to 90.
    rotation_deg
        Scene rotation: compass azimuth of the +x axis (see module docstring).

    Returns
    -------
    Array of shape (3,) or (n, 3): (x, y, z) world components.
    """
    a = np.radians(np.asarray(azimuth_deg, dtype=float) - rotation_deg)
    h = np.radians(np.asarray(elevation_deg, dtype=float))
    a, h = np.broadcast_arrays(a, h)
    return np.stack([np.cos(h) * np.cos(a), np.sin(h), np.cos(h) * np.sin(a)], axis=-1)


def world_to_compass(direction, rotation_deg=0.0) -> tuple[np.ndarray, np.ndarray]:
    """Inverse of :func:`compass_to_world`: (azimuth_deg in [0, 360), elevation_deg)."""
    d = np.asarray(direction, dtype=float)
    d = d / np.linalg.norm(d, axis=-1, keepdims=True)
    elevation = np.degrees(np.arcsin(np.clip(d[..., 1], -1.0, 1.0)))
    azimuth = (np.degrees(np.arctan2(d[..., 2], d[..., 0])) + rotation_deg) % 360.0
    return azimuth, elevation


def heading_rotation(heading_deg: float, rotation_deg: float = 0.0) -> np.ndarray:
    """3×3 rotation taking a boat frame (+x bow, +y up, +z starboard) to the world.

    The bow then points to compass azimuth ``heading_deg`` and starboard 90°
    clockwise of it.
    """
    a = np.radians(heading_deg - rotation_deg)
    c, s = np.cos(a), np.sin(a)
    # Columns: images of the boat's x (bow), y (up) and z (starboard) axes.
    return np.array([[c, 0.0, -s], [0.0, 1.0, 0.0], [s, 0.0, c]])
