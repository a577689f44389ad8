"""The sloop's render shapes: its parts' regions grouped by finish, with crease-aware normals.

:data:`RENDER_SHAPES` says which (part, region) pieces make each ``boat_<name>``
shape of the scene (one finish each); :func:`render_shapes` joins them, their
vertex normals split where faces meet at more than :data:`CREASE_DEG`
(:func:`crease_normals`, also used for imported meshes).
"""

from __future__ import annotations

import math

import numpy as np
import trimesh

from oceanboat.boat.hull import make_mesh
from oceanboat.boat.sloop_hull import BOTTOM, DECK, ROOF, STRIPE, TOPSIDES, TRANSOM, WINDOW

#: Render shapes (``boat_<name>``): each is made of (part, region) pieces and has one finish.
RENDER_SHAPES = {
    "hull": (("hull", TOPSIDES), ("hull", TRANSOM), ("coachroof", ROOF)),
    "bottom": (("hull", BOTTOM), ("keel", None), ("rudder", None)),
    "stripe": (("hull", STRIPE),),
    "deck": (("hull", DECK),),
    "windows": (("coachroof", WINDOW),),
    "spars": (("mast", None), ("boom", None)),
    "rigging": (("rigging", None),),
    "sails": (("mainsail", None), ("jib", None)),
}
#: Dihedral angle [deg] above which render normals split (a crease).
CREASE_DEG = 40.0


def vertex_fans(mesh: trimesh.Trimesh) -> tuple[np.ndarray, np.ndarray]:
    """(faces around each vertex, −1 padded to the largest valence (V, valence); the angle of each
    of those faces' corners at the vertex (V, valence)): what :func:`crease_normals` weighs."""
    verts = np.asarray(mesh.vertices)
    all_faces = np.asarray(mesh.faces)
    corners = verts[all_faces]
    angles = np.empty((len(all_faces), 3))
    for k in range(3):
        e1 = corners[:, (k + 1) % 3] - corners[:, k]
        e2 = corners[:, (k + 2) % 3] - corners[:, k]
        cos = np.einsum("ij,ij->i", e1, e2) / np.maximum(
            np.linalg.norm(e1, axis=1) * np.linalg.norm(e2, axis=1), 1e-30)
        angles[:, k] = np.arccos(np.clip(cos, -1.0, 1.0))
    # Faces around each vertex, padded to the largest valence.
    flat_v = all_faces.ravel()
    order = np.argsort(flat_v, kind="stable")
    counts = np.bincount(flat_v, minlength=len(verts))
    valence = int(counts.max())
    starts = np.concatenate([[0], np.cumsum(counts)[:-1]])
    rank = np.arange(len(flat_v)) - np.repeat(starts, counts)
    around = np.full((len(verts), valence), -1)
    around[flat_v[order], rank] = order // 3
    weight = np.zeros((len(verts), valence))
    weight[flat_v[order], rank] = angles.ravel()[order]
    return around, weight


#: Corners whose vertex has at most this many faces around it (most of a mesh: 6) are weighed in
#: arrays this wide; the few of higher valence (a stem's head: 60) in arrays as wide as theirs.
NARROW_FAN = 8


def _corner_normals(fn, around, weight, sub, own, cos_crease: float) -> tuple[np.ndarray, np.ndarray]:
    """(normal sums (3k, 3), weights (3k, valence)) of the corners ``sub`` (k, 3) of faces ``own``: each
    corner's angle-weighted sum of the normals ``fn`` of the faces around its vertex within the crease.

    In two groups of corners, each padded only to its own largest valence: the sums are the
    same, term by term in the same order (padding adds zeros after the last face).
    """
    corner, face = sub.ravel(), np.repeat(own, 3)
    wide = (around >= 0).sum(axis=1)[corner] > NARROW_FAN
    normals = np.empty((corner.size, 3))
    w = np.zeros((corner.size, around.shape[1]))
    for group, width in ((~wide, min(NARROW_FAN, around.shape[1])), (wide, around.shape[1])):
        if not group.any():
            continue
        nbr = around[corner[group], :width]
        fans = fn[np.maximum(nbr, 0)]                  # (corners, width, 3)
        dots = np.einsum("kd,kvd->kv", fn[face[group]], fans)
        chosen = np.where((nbr >= 0) & (dots >= cos_crease), weight[corner[group], :width], 0.0)
        w[group, :width] = chosen
        normals[group] = np.einsum("kv,kvd->kd", chosen, fans)
    return normals, w


def crease_normals(mesh: trimesh.Trimesh, faces: np.ndarray | None = None,
                   crease_deg: float = CREASE_DEG, fans: tuple[np.ndarray, np.ndarray] | None = None,
                   ) -> trimesh.Trimesh:
    """A copy of ``mesh`` (or of its ``faces``) whose vertices split at creases.

    Each face corner's normal is the angle-weighted mean of the normals of the
    faces around its vertex that turn less than ``crease_deg`` from its own
    face; corners with equal position and normal share one vertex again. The
    hull's sheer, transom edge and stem stay sharp, its bilge smooth. The
    whole mesh decides the normals, so pieces of it meet without a seam.
    ``fans``: the mesh's :func:`vertex_fans`, when several pieces of it are made.
    """
    src, new_faces, normals = crease_weld(mesh, faces, crease_deg, fans)
    return make_mesh(np.asarray(mesh.vertices)[src], new_faces, normals, np.asarray(mesh.visual.uv)[src],
                     dict(mesh.metadata))


def crease_weld(mesh: trimesh.Trimesh, faces: np.ndarray | None = None, crease_deg: float = CREASE_DEG,
                fans: tuple[np.ndarray, np.ndarray] | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """What :func:`crease_normals` makes of ``mesh``: (its vertices' indices in ``mesh`` (n,), its faces
    (m, 3) on them, their unit normals (n, 3))."""
    all_faces = np.asarray(mesh.faces)
    fn = np.asarray(mesh.face_normals)
    around, weight = vertex_fans(mesh) if fans is None else fans
    chosen = np.arange(len(all_faces)) if faces is None else np.asarray(faces)
    cos_crease = math.cos(math.radians(crease_deg))
    sub = all_faces[chosen]                          # (k, 3)
    nbr = around[sub]                                # (k, 3, valence)
    normals, w = _corner_normals(fn, around, weight, sub, chosen, cos_crease)
    w = w.reshape(nbr.shape)
    normals /= np.maximum(np.linalg.norm(normals, axis=-1, keepdims=True), 1e-30)
    # Weld corners of one vertex that chose the same faces (a key that does not
    # depend on the pose, so a moved part keeps its vertex count).
    picked = (w > 0.0)
    ids = np.where(picked, nbr, 0).astype(np.float64)
    key = np.stack([sub, picked.sum(-1), ids.sum(-1), (ids**2).sum(-1)], -1).reshape(-1, 4)
    _, first, inverse = np.unique(key, axis=0, return_index=True, return_inverse=True)
    return sub.ravel()[first], inverse.reshape(-1, 3), normals.reshape(-1, 3)[first]


#: Crease-normal meshes of the boat-frame parts that do not move with the boom (a fleet's shapegroups).
_FIXED_CREASES: dict = {}
#: Their welds (:func:`crease_weld`), which a placed boat's parts rotate.
_FIXED_WELDS: dict = {}
#: Entries each of those caches keeps.
FIXED_CACHED = 64


def _cached(cache: dict, key, make):
    if key not in cache:
        while len(cache) >= FIXED_CACHED:
            cache.pop(next(iter(cache)))
        cache[key] = make()
    return cache[key]


def _fixed_key(mesh: trimesh.Trimesh, part: str, region) -> tuple | None:
    """The cache key of a boat-frame part that does not move with the boom; None for any other."""
    if part != "boom" and mesh.metadata.get("frame") == "boat" and "sloop" in mesh.metadata:
        return (tuple(sorted(mesh.metadata["sloop"].items())), part, region)
    return None


def _render_piece(meshes, part: str, region, fans: dict) -> trimesh.Trimesh:
    """One piece of a render shape: the part (its faces of ``region``) with crease normals."""
    mesh = getattr(meshes, part)
    faces = None if region is None else np.flatnonzero(meshes.regions[part] == region)
    key = _fixed_key(mesh, part, region)
    if key is not None:  # in the boat frame, not moving with the boom: the same every time
        return _cached(_FIXED_CREASES, key, lambda: crease_normals(mesh, faces))
    placed_from = getattr(meshes, "placed_from", None)
    if placed_from is not None:
        source, rot = placed_from
        bmesh = getattr(source, part)
        key = _fixed_key(bmesh, part, region)
        if key is not None:
            # Placed: the boat frame's weld, its normals turned by R (the vertices are the placed ones,
            # the same corners weld whatever the pose). Equal to computing them on the placed vertices
            # to rounding (~1e-16, then float32).
            src, new_faces, normals = _cached(_FIXED_WELDS, key, lambda: crease_weld(bmesh, faces))
            return make_mesh(np.asarray(mesh.vertices)[src], new_faces, normals @ rot.T,
                             np.asarray(mesh.visual.uv)[src], dict(mesh.metadata))
    if part not in fans:  # a part in several shapes (the hull's finishes): its fans once
        fans[part] = vertex_fans(mesh)
    return crease_normals(mesh, faces, fans=fans[part])


def render_shapes(meshes) -> dict[str, trimesh.Trimesh]:
    """The meshes of the render shapes (:data:`RENDER_SHAPES`), crease-aware normals.

    Sails keep their smooth normals (open sheets, no creases). The vertex and
    face counts depend on the parameters only, not on the pose or the boom.
    """
    shapes, fans = {}, {}
    for shape, pieces in RENDER_SHAPES.items():
        parts = [getattr(meshes, part) if part in ("mainsail", "jib") else _render_piece(meshes, part, region, fans)
                 for part, region in pieces]
        verts = np.concatenate([m.vertices for m in parts])
        offsets = np.cumsum([0] + [len(m.vertices) for m in parts[:-1]])
        faces = np.concatenate([m.faces + o for m, o in zip(parts, offsets, strict=True)])
        normals = np.concatenate([m.vertex_normals for m in parts])
        uv = np.concatenate([np.asarray(m.visual.uv) for m in parts])
        shapes[shape] = make_mesh(verts, faces, normals, uv, {"name": shape, "model": "sloop"})
    return shapes
