"""The spectral sea as a displaced radial triangle mesh around the camera, on a round Earth.

The mesh is a polar grid centred under the camera: :data:`SEGMENTS` spokes
and rings whose radii grow geometrically (each ring :data:`RADIAL_ASPECT`
times as far from the last as the spokes are apart there), from
:data:`INNER_RADIUS` to past the horizon, plus a centre vertex. So the cells
are dense near the camera and grow in proportion to their distance, as the
pixels' footprints do, and a few tens of thousands of vertices reach from
under the camera to the horizon at any camera height.

**Displacement.** Every vertex carries the waves of the cascades it can
resolve: cascade c is weighted by w_c = 1 − smoothstep over s·k_c ∈
[:data:`GEOMETRY_FADE`] (s the vertex spacing, k_c the cascade's mid-band
wavenumber), so a wave is geometry where the mesh has at least ~6 vertices per
wavelength and fades out smoothly beyond, leaving its slopes to the normal
map. The vertex of undisplaced position x sits at x + Σ w_c (λD_x, η, λD_z)_c.

**Round Earth.** The sea is a sphere of radius :data:`EARTH_RADIUS`: a
point at horizontal distance r from the camera's foot lies r²/2R below the
tangent plane y = 0 (to 10⁻⁶ relative within 10³ km). The horizon then dips by
√(2h/R) below the horizontal and lies √(2hR) away (h the camera height); the
mesh reaches :data:`HORIZON_MARGIN` times beyond it, so every ray below the
horizon meets the sea and every ray above it escapes to the sky.

**Texture coordinates** hold the undisplaced position relative to the
``origin`` (x, z) [m]: the BSDF looks up its slope textures there, so the
shading follows each wave wherever the displacement moved it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: Mean radius of the Earth [m].
EARTH_RADIUS = 6.371e6
#: Number of spokes of the polar grid.
SEGMENTS = 256
#: Radial spacing / angular spacing of the cells.
RADIAL_ASPECT = 2.0
#: Radius of the first ring [m].
INNER_RADIUS = 0.05
#: The mesh ends this many horizon distances away (and at least MIN_OUTER_RADIUS).
HORIZON_MARGIN = 1.5
MIN_OUTER_RADIUS = 2.0e4
#: s·k range over which a cascade fades out of the geometry (s: vertex spacing).
GEOMETRY_FADE = (0.5, 1.0)


def horizon_distance(camera_height: float) -> float:
    """Distance [m] to the geometric horizon √(2hR) from ``camera_height`` [m] (its magnitude)."""
    return math.sqrt(2.0 * abs(camera_height) * EARTH_RADIUS)


def horizon_dip(camera_height: float) -> float:
    """Dip of the geometric horizon below the horizontal [rad]: arccos(R / (R + h))."""
    h = abs(camera_height)
    return math.acos(EARTH_RADIUS / (EARTH_RADIUS + h))


def earth_drop(r):
    """Depth [m] of the sea below the tangent plane at horizontal distance ``r`` [m]: R − √(R² − r²)."""
    r = np.asarray(r, dtype=float)
    return r * r / (EARTH_RADIUS + np.sqrt(np.maximum(EARTH_RADIUS ** 2 - r * r, 0.0)))


@dataclass(frozen=True)
class PolarGrid:
    """The topology of the sea mesh and its undisplaced vertices.

    Attributes
    ----------
    offsets : (V, 2) float
        Undisplaced (x, z) of each vertex relative to the grid's centre [m].
    radii : (V,) float
        Distance of each vertex from the centre [m].
    spacing : (V,) float
        Vertex spacing there (the larger of the radial and angular ones) [m].
    faces : (F, 3) uint32
        Triangles, counter-clockwise seen from above (normals +y).
    """

    offsets: np.ndarray
    radii: np.ndarray
    spacing: np.ndarray
    faces: np.ndarray


def ring_radii(outer: float, segments: int = SEGMENTS, aspect: float = RADIAL_ASPECT,
               inner: float = INNER_RADIUS) -> np.ndarray:
    """Radii [m] of the rings, geometric from ``inner`` to at least ``outer``."""
    if not 0 < inner < outer:
        raise ValueError(f"need 0 < inner < outer radius, not {inner!r}, {outer!r}")
    growth = 1.0 + aspect * 2.0 * math.pi / segments
    count = int(math.ceil(math.log(outer / inner) / math.log(growth))) + 1
    return inner * growth ** np.arange(count)


def polar_grid(camera_height: float, segments: int = SEGMENTS) -> PolarGrid:
    """The polar grid for a camera ``camera_height`` [m] above (or below) the sea."""
    outer = max(HORIZON_MARGIN * horizon_distance(camera_height), MIN_OUTER_RADIUS)
    radii = ring_radii(outer, segments)
    angles = 2.0 * np.pi * np.arange(segments) / segments
    ring_r = np.repeat(radii, segments)
    ring_a = np.tile(angles, len(radii))
    offsets = np.vstack([[0.0, 0.0], np.column_stack([ring_r * np.cos(ring_a), ring_r * np.sin(ring_a)])])
    all_r = np.concatenate([[0.0], ring_r])
    growth = radii[1] / radii[0] - 1.0
    spacing = np.concatenate([[radii[0]], ring_r * max(growth, 2.0 * np.pi / segments)])
    faces = []
    s = np.arange(segments)
    s1 = (s + 1) % segments
    # The centre fan: vertex 0 and the first ring.
    faces.append(np.column_stack([np.zeros(segments, dtype=np.int64), 1 + s1, 1 + s]))
    for j in range(len(radii) - 1):
        a = 1 + j * segments + s
        b = 1 + j * segments + s1
        c = 1 + (j + 1) * segments + s1
        d = 1 + (j + 1) * segments + s
        faces.append(np.column_stack([a, b, c]))
        faces.append(np.column_stack([a, c, d]))
    # Angles grow from +x toward +z, so (a, b, c) winds to normals along +y.
    faces = np.vstack(faces)
    return PolarGrid(offsets, all_r, spacing, faces.astype(np.uint32))


def ring_texture(grid: PolarGrid, values: np.ndarray) -> np.ndarray:
    """Per-vertex ``values`` (V, C ≤ 4) of ``grid`` laid out as a (rings, spokes, 4) float32 image.

    Row j holds ring j, column s spoke s (angle 2πs/spokes from +x toward +z); the
    centre vertex is left out (:func:`ring_coordinates` reads ring 0 inside the first
    ring). Unused channels are 0.
    """
    segments, rings = grid_shape(grid)
    values = np.asarray(values, dtype=np.float32)
    if values.ndim != 2 or values.shape[0] != len(grid.offsets) or values.shape[1] > 4:
        raise ValueError(f"need one row of at most 4 values per vertex, not shape {values.shape}")
    image = np.zeros((rings, segments, 4), dtype=np.float32)
    image[..., :values.shape[1]] = values[1:].reshape(rings, segments, -1)
    return image


def grid_shape(grid: PolarGrid) -> tuple[int, int]:
    """(spokes, rings) of ``grid``."""
    segments = int(np.count_nonzero(grid.faces[:, 0] == 0))  # the centre fan: one face per spoke
    return segments, (len(grid.offsets) - 1) // segments


def ring_growth(grid: PolarGrid) -> tuple[float, float]:
    """(radius of ring 0 [m], ratio of consecutive rings' radii) of ``grid``."""
    segments, _ = grid_shape(grid)
    return float(grid.radii[1]), float(grid.radii[1 + segments] / grid.radii[1])


def ring_coordinates(x, z, inner: float, growth: float, segments: int, rings: int):
    """Texture coordinates (u, v) in [0, 1] of :func:`ring_texture` at undisplaced (x, z) [m].

    The numpy twin of what ``spectral_water`` computes per hit: ring index
    j = log(r / inner) / log(growth) (clamped to the rings), spoke index θ·spokes/2π,
    each + ½ for the texel centres.
    """
    r = np.maximum(np.hypot(x, z), inner)
    ring = np.minimum(np.log(r / inner) / math.log(growth), rings - 1)
    u = (np.arctan2(z, x) / (2.0 * math.pi) + 1.0 + 0.5 / segments) % 1.0
    return u, (ring + 0.5) / rings


def geometry_weights(spacing: np.ndarray, k_mid) -> np.ndarray:
    """Per-vertex weights (V, C) of the cascades in the geometry (see the module docstring)."""
    lo, hi = GEOMETRY_FADE
    t = np.clip((spacing[:, None] * np.asarray(k_mid)[None, :] - lo) / (hi - lo), 0.0, 1.0)
    return 1.0 - t * t * (3.0 - 2.0 * t)


def locate(grid: PolarGrid, x, z) -> tuple[np.ndarray, np.ndarray]:
    """The triangle of ``grid`` under each undisplaced offset (x, z) [m] and its barycentrics.

    Parameters
    ----------
    grid
        A :func:`polar_grid`.
    x, z
        Offsets from the grid's centre [m], arrays of one shape (…).

    Returns
    -------
    face : (…) int64
        Index into ``grid.faces`` (−1 outside the grid).
    barycentric : (…, 3) float
        Weights of the face's three vertices (they sum to 1), so that a per-vertex
        quantity q at the point is Σ_i b_i q[faces[face, i]] — the linear interpolation
        Mitsuba applies to vertex attributes over that triangle.

    The cells' outer edges are chords, not arcs: a point just inside a ring's circle
    may lie in the next cell out, so the cells one ring in and out are tried too.
    """
    x, z = np.asarray(x, dtype=float), np.asarray(z, dtype=float)
    segments, _ = grid_shape(grid)
    rings = grid.radii[1::segments]
    r = np.hypot(x, z).ravel()
    spoke = (np.floor(np.mod(np.arctan2(z, x).ravel(), 2.0 * np.pi) / (2.0 * np.pi / segments))
             .astype(np.int64) % segments)
    ring = np.searchsorted(rings, r, side="right") - 1  # −1 inside the first ring (the fan)
    face = np.full(r.shape, -1, dtype=np.int64)
    bary = np.zeros(r.shape + (3,))
    px, pz = x.ravel(), z.ravel()
    for dj in (0, -1, 1):
        j = ring + dj
        for half in (0, 1):
            todo = (face < 0) & (j >= -1) & (j < len(rings) - 1) & ((j >= 0) | (half == 0))
            if not todo.any():
                continue
            jj, ss = j[todo], spoke[todo]
            index = np.where(jj < 0, ss, segments + jj * 2 * segments + half * segments + ss)
            corners = grid.offsets[grid.faces[index].astype(np.int64)]  # (n, 3, 2)
            b = _barycentric(corners, px[todo], pz[todo])
            inside = b.min(axis=1) >= -1e-9
            hit = np.flatnonzero(todo)[inside]
            face[hit] = index[inside]
            bary[hit] = b[inside]
    return face.reshape(x.shape), bary.reshape(x.shape + (3,))


def _barycentric(corners: np.ndarray, x: np.ndarray, z: np.ndarray) -> np.ndarray:
    """Barycentric coordinates (n, 3) of points (x, z) in triangles ``corners`` (n, 3, 2)."""
    a, b, c = corners[:, 0], corners[:, 1], corners[:, 2]
    e1, e2 = b - a, c - a
    d = np.stack([x - a[:, 0], z - a[:, 1]], axis=1)
    det = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
    b1 = (d[:, 0] * e2[:, 1] - d[:, 1] * e2[:, 0]) / det
    b2 = (e1[:, 0] * d[:, 1] - e1[:, 1] * d[:, 0]) / det
    return np.stack([1.0 - b1 - b2, b1, b2], axis=1)


__all__ = ["EARTH_RADIUS", "PolarGrid", "earth_drop", "geometry_weights", "grid_shape", "horizon_dip",
           "horizon_distance", "locate", "polar_grid", "ring_coordinates", "ring_growth", "ring_radii",
           "ring_texture"]
