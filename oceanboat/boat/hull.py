"""The hull: lofted cross-sections, crease-aware vertex normals and UVs.

Builds the boat's hull as one watertight, consistently wound
:class:`trimesh.Trimesh` with outward vertex normals and UV coordinates, from
a :class:`oceanboat.boat.meshes.BoatDimensions`. The hull is lofted through
cross-sections ("stations") along x; each section is a closed ring from the
keel up the starboard side, across the deck and down the port side. Narrow
fillet strips along the creases (gunwale, transom edge, stem, keel) carry the
turn of the vertex normals, so the flat patches keep their own normals and the
creases shade as rounded edges. ``docs/boat.md`` draws the lines and explains
the choices.

Frame
-----
The **boat frame**, in metres: +x toward the bow, +y up, +z to starboard
(right-handed). The origin is on the keel line at the middle of the hull's
length: the hull spans x ∈ [−length/2, length/2], z ∈ [−width/2, width/2] and
y ∈ [0, board_height], **y = 0 being the lowest point of the keel**.
:func:`oceanboat.boat.meshes.place_boat` moves it to the world frame.

Notes
-----
The line functions (:func:`half_breadth`, :func:`deck_height`,
:func:`keel_height`) take x in metres (a scalar or an array) and return metres.
Every function takes the dimensions as an argument (checked by
:meth:`oceanboat.boat.meshes.BoatDimensions.check`); this module imports nothing from
:mod:`oceanboat.boat.meshes`, which builds on it. Nothing here imports Mitsuba.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np
import trimesh


class BoatDimensions(Protocol):
    """What the hull reads of :class:`oceanboat.boat.meshes.BoatDimensions` (sizes in metres).

    A protocol, so that this module needs nothing from :mod:`oceanboat.boat.meshes` (no import cycle).
    """

    length: float
    width: float
    board_height: float
    nose_length: float

# Hull shape, as fractions, so the hull scales with its dimensions
# (docs/boat.md draws them):
#: Half-breadth of the transom as a fraction of the half-beam.
TRANSOM_FRACTION = 0.75
#: Dip of the sheer line amidships below its height at the bow, × board height.
SHEER_FRACTION = 0.12
#: Rise of the keel at the stern (rocker), × board height.
STERN_RISE_FRACTION = 0.25
#: Rise of the keel at the bow (forefoot, where the stem starts), × board height.
BOW_RISE_FRACTION = 0.45
#: x of the lowest sheer point and the aft end of the flat keel, × length.
LOW_POINT_FRACTION = -0.1
#: Exponent of the section shape z = b·(1 − (1 − η)^k): k > 1 gives a V near
#: the keel (deadrise) flaring to vertical topsides at the sheer.
SECTION_EXPONENT = 3.0
#: Width of the rounded edges (gunwale, transom, stem) as a fraction of the
#: length, of the beam and of the board height: the smallest of the three.
FILLET_FRACTIONS = (0.004, 0.015, 0.04)

# Mesh resolution: stations aft of the bow taper, stations in the taper, and
# points on each side of a section (from keel to sheer).
_AFT_STATIONS = 24
_NOSE_STATIONS = 16
_SIDE_POINTS = 12


# --------------------------------------------------------------------------
# Hull lines: functions of x (boat frame) for given dimensions.

def half_breadth(dims: BoatDimensions, x):
    """Half-breadth of the deck (m, along +z) at x.

    Quadratic from the transom (:data:`TRANSOM_FRACTION` of the half-beam),
    full beam, then a cubic taper to a point over the nose length (zero slope
    where it starts, entry half-angle atan(width/2 / nose_length) at the tip).

    Parameters
    ----------
    dims
        Checked boat dimensions.
    x
        x in the boat frame (m), scalar or array, in [−length/2, length/2].

    Returns
    -------
    numpy.ndarray
        Half-breadth (m), in [0, width/2], the shape of ``x``.
    """
    x = np.asarray(x, dtype=float)
    half, length, nose = 0.5 * dims.width, dims.length, nose_length(dims)
    x_taper = 0.5 * length - nose
    x_full = min(0.0, x_taper)
    s = np.clip((x_full - x) / (x_full + 0.5 * length), 0.0, 1.0)
    aft = half * (1.0 - (1.0 - TRANSOM_FRACTION) * s**2)
    t = np.clip((x - x_taper) / nose, 0.0, 1.0)
    taper = t**3 - 2.0 * t**2 + 1.0  # Hermite: 1 → 0, slope 0 → −1
    return np.where(x > x_taper, half * taper, aft)


#: Shortest bow taper drawn, as a fraction of the length: a ``nose_length`` of 0 (a blunt
#: bow) is drawn with this taper, 1.2 cm on a 6 m hull, so that the bow has no zero-width faces.
SHORTEST_NOSE_FRACTION = 0.002


def nose_length(dims: BoatDimensions) -> float:
    """The bow taper drawn [m]: ``dims.nose_length``, at least :data:`SHORTEST_NOSE_FRACTION` × length."""
    return max(float(dims.nose_length), SHORTEST_NOSE_FRACTION * float(dims.length))


def deck_height(dims: BoatDimensions, x):
    """Height of the sheer (deck edge) above the keel bottom (m, boat-frame y) at x.

    A parabola, lowest at :data:`LOW_POINT_FRACTION` × length
    (:data:`SHEER_FRACTION` × board_height below the bow), equal to
    board_height at the bow tip.

    Parameters
    ----------
    dims
        Checked boat dimensions.
    x
        x in the boat frame (m), scalar or array, in [−length/2, length/2].

    Returns
    -------
    numpy.ndarray
        y of the sheer (m), in (0, board_height], the shape of ``x``.
    """
    x = np.asarray(x, dtype=float)
    x_low = LOW_POINT_FRACTION * dims.length
    dip = SHEER_FRACTION * dims.board_height
    c = dip / (0.5 * dims.length - x_low) ** 2
    return dims.board_height - dip + c * (x - x_low) ** 2


def keel_height(dims: BoatDimensions, x):
    """Height of the keel line above its lowest point (m, boat-frame y) at x.

    Flat at y = 0 amidships; rocker toward the stern
    (:data:`STERN_RISE_FRACTION` × board_height at the transom), forefoot
    rising over the nose to the foot of the stem
    (:data:`BOW_RISE_FRACTION` × board_height at the tip).

    Parameters
    ----------
    dims
        Checked boat dimensions.
    x
        x in the boat frame (m), scalar or array, in [−length/2, length/2].

    Returns
    -------
    numpy.ndarray
        y of the keel (m), ≥ 0, the shape of ``x``.
    """
    x = np.asarray(x, dtype=float)
    x_low = LOW_POINT_FRACTION * dims.length
    s = np.clip((x_low - x) / (x_low + 0.5 * dims.length), 0.0, 1.0)
    # The forefoot starts at the taper, or at the low point for a long nose,
    # so that the keel touches y = 0 at least at x_low.
    x_rise = max(0.5 * dims.length - nose_length(dims), x_low)
    t = np.clip((x - x_rise) / (0.5 * dims.length - x_rise), 0.0, 1.0)
    return np.maximum(STERN_RISE_FRACTION * dims.board_height * s**2,
                      BOW_RISE_FRACTION * dims.board_height * t**3)


def _fillet(dims: BoatDimensions) -> float:
    """Width of the rounded edges (m), see :data:`FILLET_FRACTIONS`."""
    fractions = FILLET_FRACTIONS
    return min(fractions[0] * dims.length, fractions[1] * dims.width,
               fractions[2] * dims.board_height)


def stations(dims: BoatDimensions) -> np.ndarray:
    """x of the hull's cross-sections (m, boat frame), stern to bow tip.

    Includes the extra sections one fillet width from the transom and from the
    tip (the rounded edges) and one at the keel's lowest point.

    Returns
    -------
    numpy.ndarray
        Sorted, unique x values (n,), from −length/2 to length/2 inclusive.
    """
    length, nose = dims.length, nose_length(dims)
    fillet = _fillet(dims)
    x0, x_taper = -0.5 * length, 0.5 * length - nose
    aft = np.linspace(x0 + fillet, x_taper, _AFT_STATIONS)
    # Sections crowd toward the tip, where the taper curves most.
    tau = np.linspace(0.0, 1.0, _NOSE_STATIONS + 1)[1:-1]
    nose_x = x_taper + nose * (1.0 - (1.0 - tau) ** 1.5)
    tip = 0.5 * length
    x_low = LOW_POINT_FRACTION * length  # the keel's lowest point is a section
    xs = np.concatenate([[x0], aft, nose_x, [x_low],
                         [tip - min(fillet, 0.25 * (tip - nose_x[-1])), tip]])
    return np.unique(xs)


def build_hull(dims: BoatDimensions) -> trimesh.Trimesh:
    """The watertight hull in the boat frame (see the module docstring).

    Parameters
    ----------
    dims
        Checked boat dimensions (:meth:`oceanboat.boat.meshes.BoatDimensions.check`).

    Returns
    -------
    trimesh.Trimesh
        Watertight, consistently wound, outward vertex normals
        (:func:`_patch_normals`), UVs with u along the boat and v around the
        girth (``docs/boat.md``); ``metadata["uv_size_m"]`` = [length, total
        girth] in metres.
    """
    fillet = _fillet(dims)
    verts, girth = _section_rings(dims, fillet)
    ids = _ring_ids(*verts.shape[:2])
    hull_faces = _HullFaces(_SIDE_POINTS)
    hull_faces.strips(ids)
    inset_ring, centre, shrink, radius = hull_faces.transom(verts[0], ids, fillet)
    all_verts = np.concatenate([verts.reshape(-1, 3), inset_ring, centre[None]])
    uv, g_max = _hull_uv(all_verts, girth, dims.length, shrink, radius)
    faces, fillet_face = np.asarray(hull_faces.faces, dtype=np.int64), np.asarray(hull_faces.fillet)
    used = np.unique(faces)
    remap = np.full(len(all_verts), -1, dtype=np.int64)
    remap[used] = np.arange(len(used))
    mesh_verts, mesh_faces, mesh_uv = all_verts[used], remap[faces], uv[used]
    normals = _patch_normals(mesh_verts, mesh_faces, fillet_face)
    return make_mesh(mesh_verts, mesh_faces, normals, mesh_uv,
                     {"uv_size_m": [float(dims.length), float(2.0 * g_max)]})


def _section_rings(dims: BoatDimensions, fillet: float) -> tuple[np.ndarray, np.ndarray]:
    """The sections' rings (stations × ring × 3, m) and their signed girth (stations × ring, m).

    Ring of one section, starboard keel → sheer, deck, port sheer → keel:
    index 0 keel, 1..n_side starboard (n_side = sheer), n_side+1 and
    n_side+2 the deck's fillet points, then the port side back down.
    """
    half_beam = 0.5 * dims.width
    xs = stations(dims)
    b = half_breadth(dims, xs)
    b[-1] = 0.0
    h = deck_height(dims, xs)
    k = keel_height(dims, xs)
    n_st, n_side = len(xs), _SIDE_POINTS
    depth = h - k
    ring = 2 * n_side + 3
    verts = np.zeros((n_st, ring, 3))
    eta_edge = np.minimum(fillet / depth, 0.5 / n_side)  # side fillet height / depth
    girth = np.zeros((n_st, ring))  # signed arc length, for v
    for i in range(n_st):
        e = eta_edge[i]
        eta = np.concatenate([[0.0], np.linspace(e, 1.0 - e, n_side - 1), [1.0]])
        z = b[i] * (1.0 - (1.0 - eta) ** SECTION_EXPONENT)
        y = k[i] + eta * depth[i]
        inset = b[i] * max(1.0 - fillet / half_beam, 0.0)
        star = np.stack([np.full_like(z, xs[i]), y, z], axis=1)           # keel..sheer
        deck = np.array([[xs[i], h[i], inset], [xs[i], h[i], -inset]])
        port = star[1:][::-1] * [1.0, 1.0, -1.0]                          # sheer..η_1
        verts[i] = np.concatenate([star, deck, port])
        arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(star[:, 1:], axis=0),
                                                                axis=1))])
        g = arc[-1]
        deck_v = g * np.array([inset, -inset]) / b[i] if b[i] > 0 else np.zeros(2)
        girth[i] = np.concatenate([arc, deck_v, -arc[1:][::-1]])
    return verts, girth


def _ring_ids(n_st: int, ring: int) -> np.ndarray:
    """Vertex ids (stations × ring). The tip section lies in the centre plane, so its port
    points and deck points are the starboard points (shared: a sharp stem)."""
    n_side = _SIDE_POINTS
    ids = np.arange(n_st * ring).reshape(n_st, ring)
    tip = ids[-1]
    tip[n_side + 1:n_side + 3] = tip[n_side]
    tip[n_side + 3:] = tip[1:n_side + 1][::-1]
    return ids


class _HullFaces:
    """The hull's triangles, each with a flag: a face of a rounded edge (fillet faces do
    not set the vertex normals of the flat patches beside them)."""

    def __init__(self, n_side: int) -> None:
        self.n_side = n_side
        self.faces: list[tuple] = []
        self.fillet: list[bool] = []

    def quad(self, j, a, b_, c, d, is_fillet) -> None:
        # Port quads take the mirror image of the starboard diagonal, so the
        # mesh is symmetric and no triangle at the stem lies flat in z = 0.
        tris = ((a, b_, d), (b_, c, d)) if j <= self.n_side + 1 else ((a, b_, c), (a, c, d))
        for tri in tris:
            if len(set(tri)) == 3:
                self.faces.append(tri)
                self.fillet.append(is_fillet)

    def strips(self, ids: np.ndarray) -> None:
        """The quads between consecutive sections.

        Fillet strips (rounded edges), by the ring index where they start: the
        keel (0 and ring−1), the sides' tops (n_side−1 and n_side+3) and the
        deck's edges (n_side and n_side+2).
        """
        n_st, ring = ids.shape
        n_side = self.n_side
        fillet_j = {0, n_side - 1, n_side, n_side + 2, n_side + 3, ring - 1}
        for i in range(n_st - 1):
            strip_fillet = i == 0 or i == n_st - 2
            for j in range(ring):
                jn = (j + 1) % ring
                # Winding: (i, j) → (i, j+1) → (i+1, j+1) gives outward normals
                # for a ring ordered keel → starboard → deck → port (checked in tests).
                self.quad(j, ids[i, j], ids[i + 1, j], ids[i + 1, jn], ids[i, jn],
                          strip_fillet or j in fillet_j)

    def transom(self, stern: np.ndarray, ids: np.ndarray, fillet: float):
        """An inset copy of the stern ring, then a fan to its centre.

        Returns the inset ring, the centre, the shrink factor and the ring's radius [m].
        """
        n_st, ring = ids.shape
        centre = stern.mean(axis=0)
        radius = np.min(np.linalg.norm(stern[:, 1:] - centre[1:], axis=1))
        shrink = max(1.0 - fillet / radius, 0.5)
        inset_ring = centre + (stern - centre) * shrink
        base = n_st * ring
        inset_ids = base + np.arange(ring)
        centre_id = base + ring
        for j in range(ring):
            jn = (j + 1) % ring
            self.quad(j, ids[0, j], ids[0, jn], inset_ids[jn], inset_ids[j], True)
            self.faces.append((inset_ids[j], inset_ids[jn], centre_id))
            self.fillet.append(False)
        return inset_ring, centre, shrink, radius


def _hull_uv(all_verts: np.ndarray, girth: np.ndarray, length: float, shrink: float,
             radius: float) -> tuple[np.ndarray, float]:
    """UVs of every vertex (u along the boat, v around the girth) and the largest girth [m]."""
    ring = girth.shape[1]
    base = girth.size
    u_all = (all_verts[:, 0] + 0.5 * length) / length
    g_max = np.max(np.abs(girth))
    v_side = 0.5 + 0.5 * girth.reshape(-1) / g_max
    v_transom = np.concatenate([v_side[:ring], [0.5]])
    uv = np.stack([u_all, np.concatenate([v_side, v_transom])], axis=1)
    # The transom's interior gets u slightly below 0 (its distance from the
    # edge): the texture continues over the stern edge instead of smearing.
    uv[base:base + ring, 0] = -(1.0 - shrink) * radius / length
    uv[base + ring, 0] = -radius / length
    return uv, g_max


def _patch_normals(verts, faces, fillet_face) -> np.ndarray:
    """Angle-weighted vertex normals that keep flat patches flat.

    A vertex touching any non-fillet face averages only those; a vertex on a
    crease (all its faces in a fillet strip) averages all of them. The
    interpolated normal then turns only across the narrow fillet strips, which
    shade as rounded edges, while the deck, the sides and the transom keep
    their own normals. Angle weights make a crease normal bisect the patches
    whatever the size of the fillet triangles.
    """
    corners = verts[faces]
    cross = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    unit = cross / np.linalg.norm(cross, axis=1, keepdims=True)
    sums = {flag: np.zeros_like(verts) for flag in (False, True)}
    for corner in range(3):
        e1 = corners[:, (corner + 1) % 3] - corners[:, corner]
        e2 = corners[:, (corner + 2) % 3] - corners[:, corner]
        cos = np.einsum("ij,ij->i", e1, e2) / (np.linalg.norm(e1, axis=1)
                                                * np.linalg.norm(e2, axis=1))
        weighted = unit * np.arccos(np.clip(cos, -1.0, 1.0))[:, None]
        for flag in (False, True):
            chosen = fillet_face == flag
            np.add.at(sums[flag], faces[chosen, corner], weighted[chosen])
    flat = np.linalg.norm(sums[False], axis=1) > 0.0
    normals = np.where(flat[:, None], sums[False], sums[False] + sums[True])
    return normals / np.linalg.norm(normals, axis=1, keepdims=True)


def make_mesh(verts, faces, normals, uv, metadata) -> trimesh.Trimesh:
    """A Trimesh kept exactly as built (no merging), with normals and UVs.

    Shared with :mod:`oceanboat.boat.meshes` (mast, sail, placed parts): ``verts``
    (n, 3) and ``normals`` (n, 3) in the mesh's frame, ``faces`` (m, 3) vertex
    ids, ``uv`` (n, 2); ``metadata`` is copied into ``mesh.metadata``.
    """
    mesh = trimesh.Trimesh(vertices=verts, faces=faces, vertex_normals=normals,
                           visual=trimesh.visual.TextureVisuals(uv=uv), process=False,
                           metadata=dict(metadata))
    return mesh
