"""The sea surface y = 0 as a triangle mesh: a square and two square annuli around the camera.

The sea must reach the horizon, 10⁶ m and more away, while the waves near the
camera are centimetres wide. One rectangle of that size loses the hit point:
Mitsuba computes it from the rectangle's float32 uv, and for a square 2·10⁶ m
wide it was off by 7.5 cm (median; 99th percentile 21 cm) 14–20 m from the
camera in the default scene (measured), enough to smear every wave and move
the sun's glints. Here the sea is a central square of half-size 100 m (or 40
camera heights) and two square annuli out to 10⁴ m and 10⁶ m (or 4000 and
10⁵ camera heights): 18 triangles, sharing their vertices (watertight). A hit
point is then exact to 3.5·10⁻⁵ m within 60 m and to 10⁻⁴ of its distance
beyond (measured). Finer nestings were slower for nothing: with 20 annuli of
ratio ≤ 2 the hit points were exact to 2·10⁻⁶ m, but every ray descended
through the bounding boxes of all the annuli around it (flat boxes that all
contain the camera's surroundings): primary rays 28.6 against 41.8 Mrays/s
with these three pieces and 65 with the single rectangle (640×360, default
scene, ``benchmarks/bench_whitted.py``). The topology is fixed, so an
animation moves the mesh with the camera by rewriting its vertex positions.
"""

from __future__ import annotations

import numpy as np

#: Outer half-sizes of the central square and of the two annuli: at least the
#: first number [m], and at least the second times the camera height.
LEVELS = ((100.0, 40.0), (1.0e4, 4.0e3), (1.0e6, 1.0e5))


def sea_radii(camera_height: float) -> list[float]:
    """Outer half-sizes [m] of the central square and of the annuli (:data:`LEVELS`).

    ``camera_height`` in metres (either sign).
    """
    height = abs(float(camera_height))
    return [max(least, per_height * height) for least, per_height in LEVELS]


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
