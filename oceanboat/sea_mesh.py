"""The sea surface y = 0 as a triangle mesh of nested square annuli around the camera.

The sea must reach the horizon, 10⁶ m and more away, while the waves near the
camera are centimetres wide. One rectangle of that size loses the hit point:
Mitsuba computes it from the rectangle's float32 local coordinates, and for a
square 2·10⁶ m wide it was off by 7.5 cm (median; 99th percentile 21 cm) 14–20 m
from the camera in the default scene (measured), enough to move the sun's
glints and to shift every wave. Here the sea is a central square around the
camera and square annuli whose size grows geometrically with the distance, so
each triangle is about as large as its distance and a hit point is exact to
about 10⁻⁶ of its distance. The topology is fixed (:data:`ANNULI`), so an
animation moves the mesh with the camera by rewriting its vertex positions.
"""

from __future__ import annotations

import numpy as np

#: Half-size [m] of the central square: at least this, and this many camera heights.
CENTRE_MIN_HALF_SIZE, CENTRE_PER_HEIGHT = 4.0, 4.0
#: Half-size [m] of the whole sea: at least this, and this many camera heights
#: (the horizon stays covered at any camera height).
SEA_MIN_HALF_SIZE, SEA_PER_HEIGHT = 1.0e6, 1.0e5
#: Annuli between the central square and the edge (each at most twice as wide as its hole).
ANNULI = 20


def sea_radii(camera_height: float) -> list[float]:
    """Outer half-sizes [m] of the central square and of the annuli, growing geometrically.

    ``camera_height`` in metres (either sign); always 1 + :data:`ANNULI` values.
    """
    height = abs(float(camera_height))
    inner = max(CENTRE_MIN_HALF_SIZE, CENTRE_PER_HEIGHT * height)
    outer = max(SEA_MIN_HALF_SIZE, SEA_PER_HEIGHT * height)
    return list(np.geomspace(inner, outer, ANNULI + 1))


def face_up(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Reorder triangles so that their geometric normals point to +y (up)."""
    a, b, c = (vertices[faces[:, k]] for k in range(3))
    up = np.cross(b - a, c - a)[:, 1] > 0
    return np.where(up[:, None], faces, faces[:, [0, 2, 1]])


def square_annulus(cx: float, cz: float, inner: float, outer: float):
    """Vertices (x, 0, z) and upward-facing triangles of a square annulus (inner 0: a square).

    Centred on (cx, cz); ``inner`` and ``outer`` are half-sizes in metres.
    """
    corners = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]], dtype=np.float64)
    outer_v = np.column_stack([cx + outer * corners[:, 0], np.zeros(4), cz + outer * corners[:, 1]])
    if inner <= 0.0:
        return outer_v, face_up(outer_v, np.array([[0, 1, 2], [0, 2, 3]]))
    inner_v = np.column_stack([cx + inner * corners[:, 0], np.zeros(4), cz + inner * corners[:, 1]])
    vertices = np.vstack([outer_v, inner_v])
    faces = []
    for i in range(4):
        j = (i + 1) % 4
        faces += [[i, j, 4 + j], [i, 4 + j, 4 + i]]
    return vertices, face_up(vertices, np.array(faces))


def nested_annuli(cx: float, cz: float, radii) -> tuple[np.ndarray, np.ndarray]:
    """One mesh of the square annuli between consecutive half-sizes in ``radii`` [m].

    A first value of 0 makes the first piece a full square.
    """
    vertices, faces, count = [], [], 0
    for inner, outer in zip(radii[:-1], radii[1:], strict=True):
        v, f = square_annulus(cx, cz, inner, outer)
        faces.append(f + count)
        vertices.append(v)
        count += len(v)
    return np.vstack(vertices), np.vstack(faces)


def sea_mesh(camera_position) -> tuple[np.ndarray, np.ndarray]:
    """Vertices [m] (float64, V×3) and faces (F×3) of the sea under ``camera_position``."""
    x, y, z = (float(c) for c in camera_position)
    return nested_annuli(x, z, [0.0, *sea_radii(y)])
