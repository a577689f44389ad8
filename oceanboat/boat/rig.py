"""The sloop's rig and sails, and the small meshing tools the sloop is made of.

Everything here works in the **boat frame** of :mod:`oceanboat.boat.meshes` (metres,
+x bow, +y up, +z starboard) and imports neither Mitsuba nor the scene: the
callers pass checked numbers. Lengths are metres, angles degrees.

* :func:`loft` closes a stack of rings into a watertight body (keel, rudder,
  coachroof, spars); :func:`tube` is a loft of two ellipses (mast, boom,
  stays, shrouds).
* :func:`camber_line` and :func:`sail_sheet` make a sail: horizontal chords
  from the luff, each bent to a camber of ``camber`` × chord at ``position``
  × chord aft of the luff, bellied to leeward. A sail is one open sheet (not
  a slab): its BSDF is two-sided and lets light through one surface.
"""

from __future__ import annotations

import math

import numpy as np
import trimesh

from oceanboat.boat.hull import make_mesh


def signed_volume(verts: np.ndarray, faces: np.ndarray) -> float:
    """Signed volume [m³] of a closed triangle mesh (positive for outward winding)."""
    tri = verts[faces]
    return float(np.einsum("ij,ij->i", tri[:, 0], np.cross(tri[:, 1], tri[:, 2])).sum() / 6.0)


def loft(rings: np.ndarray, *, uv_v: np.ndarray | None = None) -> tuple[np.ndarray, ...]:
    """A closed body through ``rings`` with flat caps at both ends.

    Parameters
    ----------
    rings : (n, m, 3) float
        n ≥ 2 closed polygons of m ≥ 3 points each, in order along the body
        [m]; ring k's point j joins ring k+1's point j.
    uv_v : (n,) float, optional
        v coordinate of each ring (default: k / (n − 1)).

    Returns
    -------
    verts : (n·m + 2, 3) float
    faces : (2·m·(n − 1) + 2·m, 3) int
        Wound outward whatever the rings' orientation (the signed volume decides).
    uv : (n·m + 2, 2) float
        u = j / m around the ring, v along the body; the cap centres take the
        centre of their ring's range.
    """
    rings = np.asarray(rings, dtype=float)
    n, m, _ = rings.shape
    idx = np.arange(n * m).reshape(n, m)
    nxt = np.roll(idx, -1, axis=1)
    a, b = idx[:-1].ravel(), nxt[:-1].ravel()
    c, d = nxt[1:].ravel(), idx[1:].ravel()
    sides = np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)])
    start, end = n * m, n * m + 1
    cap0 = np.stack([np.full(m, start), nxt[0], idx[0]], 1)
    cap1 = np.stack([np.full(m, end), idx[-1], nxt[-1]], 1)
    faces = np.concatenate([sides, cap0, cap1])
    verts = np.concatenate([rings.reshape(-1, 3), rings[0].mean(0)[None], rings[-1].mean(0)[None]])
    if signed_volume(verts, faces) < 0.0:
        faces = faces[:, ::-1]
    v = np.linspace(0.0, 1.0, n) if uv_v is None else np.asarray(uv_v, dtype=float)
    u = np.tile(np.arange(m) / m, n)
    uv = np.concatenate([np.stack([u, np.repeat(v, m)], 1), [[0.5, v[0]], [0.5, v[-1]]]])
    return verts, faces.astype(np.int64), uv


def _perpendicular_frame(axis: np.ndarray, hint: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors perpendicular to ``axis`` and each other, the first near ``hint``."""
    axis = axis / np.linalg.norm(axis)
    e1 = hint - axis * float(hint @ axis)
    if np.linalg.norm(e1) < 1e-9:
        e1 = np.cross(axis, [0.0, 1.0, 0.0])
        if np.linalg.norm(e1) < 1e-9:
            e1 = np.cross(axis, [1.0, 0.0, 0.0])
    e1 = e1 / np.linalg.norm(e1)
    return e1, np.cross(axis, e1)


def tube(p0, p1, radius: float, radius2: float | None = None, *, sides: int = 12,
         hint=(1.0, 0.0, 0.0), segments: int = 1) -> tuple[np.ndarray, ...]:
    """A closed straight tube of elliptic section from ``p0`` to ``p1`` [m].

    ``radius`` is the semi-axis along ``hint`` (projected perpendicular to the
    axis), ``radius2`` (default ``radius``) the other. ``segments`` rings-to-ring
    pieces along the axis: the same shape, but a long slanted wire cut into short
    pieces has small bounding boxes, which the ray tracer's BVH needs (one piece
    spanning a stay's whole length boxes metres of empty air). Returns (verts,
    faces, uv) as :func:`loft`.
    """
    p0, p1 = np.asarray(p0, dtype=float), np.asarray(p1, dtype=float)
    e1, e2 = _perpendicular_frame(p1 - p0, np.asarray(hint, dtype=float))
    r2 = radius if radius2 is None else radius2
    phi = 2.0 * math.pi * np.arange(sides) / sides
    ring = radius * np.cos(phi)[:, None] * e1 + r2 * np.sin(phi)[:, None] * e2
    t = np.linspace(0.0, 1.0, int(segments) + 1)
    return loft(p0 + t[:, None, None] * (p1 - p0) + ring[None])


def merge(pieces) -> tuple[np.ndarray, ...]:
    """Concatenate (verts, faces, uv) pieces into one (faces re-indexed)."""
    verts, faces, uvs, offset = [], [], [], 0
    for v, f, uv in pieces:
        verts.append(v)
        faces.append(f + offset)
        uvs.append(uv)
        offset += len(v)
    return np.concatenate(verts), np.concatenate(faces), np.concatenate(uvs)


def mesh_from(pieces, metadata: dict) -> trimesh.Trimesh:
    """A Trimesh of merged pieces, with trimesh's angle-weighted vertex normals."""
    verts, faces, uv = merge(pieces)
    normals = trimesh.Trimesh(vertices=verts, faces=faces, process=False).vertex_normals
    return make_mesh(verts, faces, normals, uv, metadata)


# --------------------------------------------------------------------------
# Sails

def camber_line(s, position: float):
    """Normalised camber shape f(s), s ∈ [0, 1] along the chord from the luff.

    Two parabolas that meet with zero slope at s = ``position`` (f = 1, the
    deepest point, 0 < position < 1) and are 0 at the luff and the leech.
    """
    s = np.asarray(s, dtype=float)
    fore = 1.0 - ((s - position) / position) ** 2
    aft = 1.0 - ((s - position) / (1.0 - position)) ** 2
    return np.where(s <= position, fore, aft)


def trim_frame(angle_deg):
    """Chord direction and leeward normal of a sail trimmed ``angle_deg`` off the centre line.

    The chord runs aft from the luff: (−cos θ, 0, sin θ), so a positive angle
    puts the leech to starboard, as :func:`oceanboat.boat.wind.boom_angle` does. The
    normal is horizontal, perpendicular to the chord, toward the side the sail
    is trimmed to (starboard for θ ≥ 0): the sail bellies to leeward.

    Returns
    -------
    (chord, normal) : ((n, 3) float, (n, 3) float) for an array of angles.
    """
    a = np.radians(np.atleast_1d(np.asarray(angle_deg, dtype=float)))
    chord = np.stack([-np.cos(a), np.zeros_like(a), np.sin(a)], axis=1)
    side = np.where(a >= 0.0, 1.0, -1.0)[:, None]
    normal = side * np.stack([np.sin(a), np.zeros_like(a), np.cos(a)], axis=1)
    return chord, normal


def sail_sheet(luff: np.ndarray, chords: np.ndarray, trim_deg: np.ndarray, *, camber: float,
               position: float, chord_points: int = 50, metadata: dict | None = None
               ) -> trimesh.Trimesh:
    """A cambered sail: one open sheet of horizontal chords from the luff.

    Parameters
    ----------
    luff : (n, 3) float
        Luff points, foot to head [m].
    chords : (n,) float
        Chord length at each luff point [m], > 0.
    trim_deg : (n,) float
        Trim angle of each chord (see :func:`trim_frame`; twist = its change up the sail).
    camber
        Depth of the camber line / chord (0.10 for 10 %).
    position
        Where the deepest point lies, as a fraction of the chord from the luff.
    chord_points
        Segments along each chord.

    Returns
    -------
    trimesh.Trimesh
        (n × (chord_points + 1)) vertices, UV (s along the chord, η up the
        luff), smooth normals; ``metadata`` gets ``camber``, ``camber_position``
        and the per-chord ``chord_m``.
    """
    luff = np.asarray(luff, dtype=float)
    n = len(luff)
    chord_dir, normal = trim_frame(trim_deg)
    s = np.linspace(0.0, 1.0, chord_points + 1)
    f = camber_line(s, position)
    c = np.asarray(chords, dtype=float)[:, None, None]
    pts = (luff[:, None, :] + c * s[None, :, None] * chord_dir[:, None, :]
           + camber * c * f[None, :, None] * normal[:, None, :])
    k = chord_points + 1
    idx = np.arange(n * k).reshape(n, k)
    a, b = idx[:-1, :-1].ravel(), idx[:-1, 1:].ravel()
    cc, d = idx[1:, 1:].ravel(), idx[1:, :-1].ravel()
    faces = np.concatenate([np.stack([a, b, cc], 1), np.stack([a, cc, d], 1)])
    eta = np.linspace(0.0, 1.0, n)
    uv = np.stack(np.meshgrid(s, eta), axis=-1).reshape(-1, 2)
    verts = pts.reshape(-1, 3)
    normals = trimesh.Trimesh(vertices=verts, faces=faces, process=False).vertex_normals
    meta = {"camber": float(camber), "camber_position": float(position),
            "chord_m": [float(x) for x in np.ravel(chords)], "chord_points": int(chord_points)}
    meta.update(metadata or {})
    return make_mesh(verts, faces, normals, uv, meta)
