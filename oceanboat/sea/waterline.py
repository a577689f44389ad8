"""Where the sea meets the hull: no water in the sloop's cockpit well (SPEC §16, issue 11).

The sea mesh is one surface through everything: it runs on under the hull, and
the opaque, watertight hull hides it there. It is never flattened or cut
around the boat, so the hull meets the moving surface without a gap or a flat
ring. What the hull does not hide is the cockpit: a well open to the sky whose
sole is only ~0.4 m above the waterline of the 8 m sloop. Heeled (or in a
crest) the sea's surface under the boat rises above the sole, and was drawn
in the well as a puddle of sea (measured: at 17° of heel the surface reaches
0.45 m at the lee side of the well; at 28°, 0.05 m² of the well's floor is
under it), which a real, self-draining, watertight cockpit never holds.

:func:`dry_cockpits` moves the sea-mesh vertices that lie over a sloop's
well (boat frame: the well's length, within its side walls) down to
:data:`SOLE_CLEARANCE` below its sole, inside the hull, where nothing sees
them. It moves a vertex only where every mesh edge from it is shorter than
its distance to the deck edge, so no triangle that is moved reaches past the
hull's side, where it would dent the visible water (a far camera's coarse
mesh therefore keeps its few pixels of well untouched).
"""

from __future__ import annotations

import dataclasses
import functools

import numpy as np

from oceanboat.boat import sloop
from oceanboat.boat.mount import waterline_frame
from oceanboat.boat.pose import boat_pose
from oceanboat.boat.scene_boat import boat_export_meshes, fleet_scenes
from oceanboat.scene.model import Scene

#: The sea inside a cockpit well is put this far [m] below the sole: inside the hull's solid.
SOLE_CLEARANCE = 0.05


@dataclasses.dataclass(frozen=True)
class Well:
    """A cockpit well in the boat's waterline frame (+x bow, +y up, +z starboard, origin midships on the waterline).

    Attributes
    ----------
    x0, x1 : float
        Its aft and forward ends [m].
    half_width : callable
        ``half_width(x)`` → half-width [m] of its floor at x (arrays).
    deck_half_width : callable
        ``deck_half_width(x)`` → half-breadth [m] of the deck edge at x.
    sole : float
        Height of its floor above the waterline [m].
    """

    x0: float
    x1: float
    half_width: object
    deck_half_width: object
    sole: float


@functools.lru_cache(maxsize=8)
def _sloop_well(boat) -> Well:

    p = boat.sloop
    L = p.length
    e = sloop._COCKPIT_WALL * L
    x0, x1 = -0.5 * L + sloop.COCKPIT[0] * L + e, -0.5 * L + sloop.COCKPIT[1] * L - e
    hull = boat_export_meshes(Scene(boat=boat)).hull  # the waterline frame (y = 0 on the water)
    v = np.asarray(hull.vertices)
    centre = (v[:, 0] > x0) & (v[:, 0] < x1) & (np.abs(v[:, 2]) < 0.25 * sloop.half_breadth(p, v[:, 0]))
    return Well(x0, x1, lambda x: sloop.COCKPIT_WIDTH * sloop.half_breadth(p, x),
                lambda x: sloop.half_breadth(p, x), float(v[centre, 1].max()))


def cockpit_well(scene) -> Well | None:
    """The :class:`Well` of the scene's boat (a sloop), None for a boat without one.

    Cached per hull: where the boat is, where it heads and its colours do not change the well.
    """
    if scene.boat.model != "sloop":
        return None
    return _sloop_well(sloop.hull_only(scene.boat))


def _longest_edge(positions: np.ndarray, faces: np.ndarray, only: np.ndarray | None = None) -> np.ndarray:
    """(V,) length [m] of each vertex's longest mesh edge.

    ``only`` (V,) bool: the vertices wanted; the others get the longest edge of the faces
    that hold a wanted vertex, if any (0 otherwise).
    """
    longest = np.zeros(len(positions))
    if only is not None:
        faces = faces[only[faces].any(axis=1)]
    for a, b in ((0, 1), (1, 2), (2, 0)):
        i, j = faces[:, a], faces[:, b]
        length = np.linalg.norm(positions[i] - positions[j], axis=1)
        np.maximum.at(longest, i, length)
        np.maximum.at(longest, j, length)
    return longest


def dry_well(positions: np.ndarray, faces: np.ndarray, well: Well, rot: np.ndarray,
             origin: np.ndarray) -> np.ndarray:
    """``positions`` (V, 3) [m, world] with the vertices over ``well`` put below its sole.

    ``rot``, ``origin``: the waterline frame in the world (:func:`oceanboat.boat.mount.waterline_frame`).
    """
    p = np.asarray(positions, dtype=np.float64)
    local = (p - origin) @ rot  # world → waterline frame
    x, y, z = local[:, 0], local[:, 1], local[:, 2]
    over = (x > well.x0) & (x < well.x1) & (np.abs(z) < well.half_width(x)) & (y > well.sole - SOLE_CLEARANCE)
    if not over.any():
        return positions
    # Only where every edge from the vertex stays inside the deck edge: nothing visible moves.
    margin = well.deck_half_width(x) - np.abs(z)
    over &= _longest_edge(p, np.asarray(faces, dtype=np.int64), over) < margin
    if not over.any():
        return positions
    local[over, 1] = well.sole - SOLE_CLEARANCE
    result = local @ rot.T + origin
    return result.astype(positions.dtype)


def dry_cockpits(frame, scene):
    """``frame`` (:class:`oceanboat.sea.surface.SeaFrame`) with no sea in the cockpit wells of the scene's boats."""

    positions = frame.positions
    for boat_scene in (scene, *fleet_scenes(scene)):
        well = cockpit_well(boat_scene)
        if well is None:
            continue
        rot, origin = waterline_frame(boat_scene, boat_pose(boat_scene))
        positions = dry_well(positions, frame.faces, well, rot, origin)
    if positions is frame.positions:
        return frame
    return dataclasses.replace(frame, positions=positions)


__all__ = ["SOLE_CLEARANCE", "Well", "cockpit_well", "dry_cockpits", "dry_well"]
