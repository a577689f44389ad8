"""The boat: hull, mast and sail as trimesh meshes; draft from buoyancy; export.

This is the public face of the boat. The hull's lofting, normals and UVs are
in :mod:`oceanboat.boat.hull`; the mast, the sail, buoyancy, placement and export
are here.

Frames (see :mod:`oceanboat.scene.frame` for the world frame):

* **Boat frame**: metres, +x toward the bow, +y up, +z to starboard. The
  origin is on the keel line at the middle of the hull's length: the hull spans
  x ∈ [−length/2, length/2], and **y = 0 is the lowest point of the keel**.
* **World frame**: :func:`place_boat` turns the boat frame with
  :func:`oceanboat.scene.frame.heading_rotation` (bow to compass ``heading_deg``) and
  moves it so that the keel is ``draft`` metres below the water plane y = 0.

Every mesh has vertex normals (outward), UV coordinates in [0, 1] per part
(see ``docs/boat.md``) and its parameters in ``mesh.metadata``. Nothing here
imports Mitsuba: the renderer converts the meshes.
"""

from __future__ import annotations

import copy
import dataclasses
import functools
import math
from dataclasses import asdict, dataclass, fields
from pathlib import Path

import numpy as np
import trimesh

from oceanboat.boat.hull import build_hull, deck_height, keel_height, make_mesh, stations
from oceanboat.rendering.outputs import atomic_write_bytes
from oceanboat.scene.errors import ParameterError
from oceanboat.scene.frame import heading_rotation

#: Side of the mast's square cross-section as a fraction of the hull length
#: (SPEC §4: "a fixed fraction of the boat length"): 15 cm on a 6 m boat.
MAST_FRACTION = 1.0 / 40.0
#: Thickness of the sail slab (m). A closed slab with outward normals shades
#: correctly from both sides under any BSDF, one-sided or not.
SAIL_THICKNESS = 0.01
#: Density of sea water (kg m⁻³) used for the draft.
SEA_WATER_DENSITY = 1025.0
#: Default boat mass (kg): the default 6 m hull then floats at a draft of
#: about 0.214 m (boat plus crew of a small day-sailer).
DEFAULT_MASS_KG = 650.0

def _number(what: str, value, low: float = -math.inf, high: float = math.inf) -> float:
    """``value`` as a float in [low, high], or a plain ValueError about this module's contract.

    The scene's ranges are checked where the scene is read (:mod:`oceanboat.scene.model`);
    this guards the geometry only (a finite number where a size or angle must be one).
    """
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ValueError(f"{what} must be a number, not {value!r}")
    number = float(value)
    if not (math.isfinite(number) and low <= number <= high):
        raise ValueError(f"{what} must be a finite number in [{low:g}, {high:g}], not {value!r}")
    return number


def dimension_problems(*, length: float, width: float, board_height: float, nose_length: float,
                       mast_height: float, sail_width: float, sail_height: float) -> list[tuple[str, str, float]]:
    """The relations between the seed boat's sizes that are broken, as (size, relation, bound).

    ``relation`` is ``"<"`` or ``"<="`` or ``">="``; ``bound`` the value the
    size must keep to. Empty when the sizes make a hull (:meth:`BoatDimensions.check`).
    """
    problems = []
    if nose_length >= length:
        problems.append(("nose_length", "<", length))
    if board_height > length:
        problems.append(("board_height", "<=", length))
    if width < length / 20.0:
        problems.append(("width", ">=", length / 20.0))
    if width > length:
        problems.append(("width", "<=", length))
    if sail_height > mast_height:
        problems.append(("sail_height", "<=", mast_height))
    # The mast's aft face, at −sail_width/2 − side/2, must not overhang the stern.
    if sail_width > length * (1.0 - MAST_FRACTION):
        problems.append(("sail_width", "<=", length * (1.0 - MAST_FRACTION)))
    return problems


@dataclass(frozen=True)
class BoatDimensions:
    """Sizes of the boat (metres), the ``[boat]`` group of a scene.

    Parameters
    ----------
    length
        Hull length along x, stern to bow tip, 0.5–200 m.
    width
        Beam (largest width along z), from length/20 to length.
    board_height
        Height of the hull from the keel bottom to the sheer at the bow (its
        highest point), 0.05 m to length.
    nose_length
        Length of the bow taper, over which the hull narrows to a point;
        less than ``length``.
    mast_height
        Height of the mast's top above the deck at the mast, 0.1–500 m.
    sail_width
        Width of the sail along the boat, from the mast forward; at most
        length × (1 − :data:`MAST_FRACTION`) so that the mast, shifted back
        from the middle by sail_width/2, stands on the deck.
    sail_height
        Height of the sail, hanging from the mast's top; at most mast_height.
    """

    length: float = 6.0
    width: float = 2.0
    board_height: float = 0.8
    nose_length: float = 1.5
    mast_height: float = 7.0
    sail_width: float = 3.0
    sail_height: float = 5.5

    def check(self) -> BoatDimensions:
        """Check the geometry's own contract; return ``self``.

        Sizes finite and positive (``nose_length`` ≥ 0: 0 is a blunt bow);
        nose_length < length; board_height ≤ length; length/20 ≤ width ≤
        length (narrower is a plank, and the mast of side length/40 must stay
        inside the deck, docs/boat.md); sail_height ≤ mast_height;
        sail_width ≤ length × (1 − :data:`MAST_FRACTION`) (the mast, shifted
        back by sail_width/2, stands on the deck). The scene checks its keys
        against the same relations first (:mod:`oceanboat.scene.model`).

        Raises
        ------
        ValueError
            When a size or a relation is broken.
        """
        v = {f.name: _number(f.name, getattr(self, f.name), 0.0) for f in fields(self)}
        if min(v[name] for name in v if name != "nose_length") <= 0.0:
            raise ValueError(f"boat sizes must be positive: {v}")
        for problem in dimension_problems(**v):
            raise ValueError(f"boat dimensions: {problem[0]} {problem[1]} {problem[2]:g}")
        return self

    @property
    def mast_side(self) -> float:
        """Side of the mast's square cross-section (m): length × :data:`MAST_FRACTION`."""
        return self.length * MAST_FRACTION

    @property
    def mast_x(self) -> float:
        """x of the mast's axis in the boat frame (m): sail_width/2 aft of the middle."""
        return -0.5 * self.sail_width


@dataclass
class BoatMeshes:
    """The three parts of a boat, each a :class:`trimesh.Trimesh`.

    ``hull`` is watertight and consistently wound with outward normals; ``mast``
    and ``sail`` are closed boxes/slabs with split vertices per side (flat
    shading), watertight once their vertices are merged.
    """

    hull: trimesh.Trimesh
    mast: trimesh.Trimesh
    sail: trimesh.Trimesh

    def as_dict(self) -> dict[str, trimesh.Trimesh]:
        """``{"hull": ..., "mast": ..., "sail": ...}`` in that order."""
        return {"hull": self.hull, "mast": self.mast, "sail": self.sail}


# --------------------------------------------------------------------------
# Mast and sail

def _box(corners_lo, corners_hi, uv_faces) -> tuple[np.ndarray, ...]:
    """A box as six separate quads (24 vertices: flat normals, per-face UVs).

    ``uv_faces(axis, sign, p)`` gives the (4, 2) UVs of the face on ``axis``
    with outward ``sign`` and corner points ``p`` (4, 3).
    """
    lo, hi = np.asarray(corners_lo, float), np.asarray(corners_hi, float)
    verts, faces, normals, uvs = [], [], [], []
    for axis in range(3):
        a1, a2 = (axis + 1) % 3, (axis + 2) % 3
        for sign in (-1.0, 1.0):
            quad = np.zeros((4, 3))
            quad[:, axis] = hi[axis] if sign > 0 else lo[axis]
            # Counter-clockwise seen from outside: (a1, a2) is right-handed
            # with +axis, so reverse the order for the −axis face.
            corners = [(0, 0), (1, 0), (1, 1), (0, 1)]
            if sign < 0:
                corners = corners[::-1]
            for n, (c1, c2) in enumerate(corners):
                quad[n, a1] = hi[a1] if c1 else lo[a1]
                quad[n, a2] = hi[a2] if c2 else lo[a2]
            start = len(verts) * 4
            verts.append(quad)
            faces += [(start, start + 1, start + 2), (start, start + 2, start + 3)]
            normal = np.zeros(3)
            normal[axis] = sign
            normals.append(np.tile(normal, (4, 1)))
            uvs.append(uv_faces(axis, sign, quad))
    return (np.concatenate(verts), np.asarray(faces), np.concatenate(normals),
            np.concatenate(uvs))


def _build_mast(dims: BoatDimensions) -> trimesh.Trimesh:
    """Square mast on the deck at x = −sail_width/2, top mast_height above the deck."""
    side, x_m = dims.mast_side, dims.mast_x
    deck = float(deck_height(dims, x_m))
    # The sheer slopes under the mast's foot: sink the foot a little into the
    # hull so no gap shows on its low side.
    foot_depth = min(0.5 * side, 0.5 * (deck - float(keel_height(dims, x_m))))
    bottom, top = deck - foot_depth, deck + dims.mast_height
    lo = (x_m - side / 2, bottom, -side / 2)
    hi = (x_m + side / 2, top, side / 2)

    def uv(axis, sign, p):
        if axis == 1:  # ends: [0, 1]² over x, z
            return np.stack([(p[:, 0] - lo[0]) / side, (p[:, 2] - lo[2]) / side], axis=1)
        across = 2 if axis == 0 else 0
        a = (p[:, across] - lo[across]) / side
        return np.stack([a, (p[:, 1] - bottom) / (top - bottom)], axis=1)

    verts, faces, normals, uvs = _box(lo, hi, uv)
    return make_mesh(verts, faces, normals, uvs,
                      {"side_m": side, "foot_y_m": bottom, "deck_y_m": deck, "top_y_m": top,
                       "uv_size_m": [side, top - bottom]})


def _build_sail(dims: BoatDimensions, boom_angle_deg: float) -> trimesh.Trimesh:
    """Sail slab from the mast's axis forward, top at the mast's top, turned by
    ``boom_angle_deg`` about the mast's axis (positive: its free end toward
    starboard, clockwise seen from above)."""
    x_m = dims.mast_x
    top = float(deck_height(dims, x_m)) + dims.mast_height
    lo = (x_m, top - dims.sail_height, -SAIL_THICKNESS / 2)
    hi = (x_m + dims.sail_width, top, SAIL_THICKNESS / 2)

    def uv(axis, sign, p):
        u = (p[:, 0] - lo[0]) / dims.sail_width
        v = (p[:, 1] - lo[1]) / dims.sail_height
        if axis == 2 and sign < 0:
            u = 1.0 - u  # the port face reads unmirrored seen from port
        if axis == 0:  # luff and leech edges: v along the edge
            return np.stack([np.full_like(v, 0.0 if sign < 0 else 1.0), v], axis=1)
        return np.stack([np.clip(u, 0, 1), np.clip(v, 0, 1)], axis=1)

    verts, faces, normals, uvs = _box(lo, hi, uv)
    # Rotation about +y by −angle turns +x toward +z for a positive angle.
    a = math.radians(boom_angle_deg)
    rot = np.array([[math.cos(a), 0.0, -math.sin(a)], [0.0, 1.0, 0.0],
                    [math.sin(a), 0.0, math.cos(a)]])
    pivot = np.array([x_m, 0.0, 0.0])
    verts = (verts - pivot) @ rot.T + pivot
    normals = normals @ rot.T
    return make_mesh(verts, faces, normals, uvs,
                      {"boom_angle_deg": float(boom_angle_deg), "thickness_m": SAIL_THICKNESS,
                       "area_m2": dims.sail_width * dims.sail_height,
                       "uv_size_m": [dims.sail_width, dims.sail_height]})


@functools.lru_cache(maxsize=8)
def _hull(dims: BoatDimensions) -> trimesh.Trimesh:
    """The hull of ``dims``, built once (an animation poses the same hull every frame)."""
    return build_hull(dims)


def build_boat(dims: BoatDimensions, boom_angle_deg: float = 0.0) -> BoatMeshes:
    """Hull, mast and sail in the boat frame (+x bow, +y up, +z starboard, keel at y = 0).

    Parameters
    ----------
    dims
        Checked dimensions (call :meth:`BoatDimensions.check` first, or use
        :func:`boat_meshes`).
    boom_angle_deg
        Degrees the sail turns about the mast's axis; 0 = along the centre
        line (pointing forward from the mast), positive = its free end to
        starboard (clockwise seen from above). Any finite value.

    Returns
    -------
    BoatMeshes
        Each part's ``metadata`` holds ``name``, ``part``, ``frame`` ("boat"),
        the dimensions and part-specific values.
    """
    boom = _number("boom_angle_deg", boom_angle_deg, -1e6, 1e6)
    parts = {"hull": _hull(dims).copy(), "mast": _build_mast(dims), "sail": _build_sail(dims, boom)}
    for name, mesh in parts.items():
        mesh.metadata.update({"name": name, "part": name, "frame": "boat",
                              "dimensions": asdict(dims), "uv": "[0, 1] per part"})
    return BoatMeshes(**parts)


def mitsuba_texcoords(mesh: trimesh.Trimesh) -> np.ndarray:
    """UVs of ``mesh`` as ``mi.Mesh`` expects them: (u, 1 − v), float32 (n, 2).

    The meshes use the OBJ / OpenGL convention (v = 0 at the bottom row of an
    image, v up the sail); Mitsuba's ``vertex_texcoords`` put v = 0 at the top
    row (its OBJ and PLY loaders flip v on reading, ``flip_tex_coords``).
    Passing ``mesh.visual.uv`` unflipped shows textures upside down.
    """
    uv = np.asarray(mesh.visual.uv, dtype=np.float64)
    return np.stack([uv[:, 0], 1.0 - uv[:, 1]], axis=1).astype(np.float32)


# --------------------------------------------------------------------------
# Buoyancy

def submerged_volume(mesh: trimesh.Trimesh, level: float) -> float:
    """Volume (m³) of a closed mesh below the horizontal plane y = ``level``.

    Divergence theorem with F = (0, y − level, 0): the volume below the plane
    is ∮ (y − level) n_y dA over the part of the surface below it; the cap in
    the plane adds nothing, so no cap is built. Each triangle is clipped to
    y ≤ level exactly (0, 1 or 2 triangles remain). Needs outward normals.
    """
    tri = mesh.vertices[mesh.faces]
    below = tri[:, :, 1] <= level
    count = below.sum(axis=1)
    pieces = [tri[count == 3]]
    # Order each clipped triangle's corners so that the odd one out comes
    # first; rolling keeps the winding.
    for n_below in (1, 2):
        sel = tri[count == n_below]
        flags = below[count == n_below]
        odd = np.argmax(flags if n_below == 1 else ~flags, axis=1)
        roll = (np.arange(3)[None, :] + odd[:, None]) % 3
        p = np.take_along_axis(sel, roll[:, :, None], axis=1)
        a, b, c = p[:, 0], p[:, 1], p[:, 2]

        def cut(p0, p1):
            t = (level - p0[:, 1]) / (p1[:, 1] - p0[:, 1])
            return p0 + t[:, None] * (p1 - p0)

        ab, ac = cut(a, b), cut(a, c)
        if n_below == 1:  # a below: keep triangle (a, ab, ac)
            pieces.append(np.stack([a, ab, ac], axis=1))
        else:  # a above: keep quad (ab, b, c, ac)
            pieces.append(np.stack([ab, b, c], axis=1))
            pieces.append(np.stack([ab, c, ac], axis=1))
    p = np.concatenate(pieces)
    area_y = 0.5 * np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])[:, 1]
    return float(np.sum(area_y * (p[:, :, 1].mean(axis=1) - level)))


def buoyancy_draft(dims: BoatDimensions, mass_kg: float = DEFAULT_MASS_KG,
                   water_density: float = SEA_WATER_DENSITY) -> float:
    """Draft (m, keel depth below the water) at which the boat floats upright.

    Archimedes: the hull's volume below the waterline × ``water_density``
    (kg m⁻³) equals ``mass_kg``; found by bisection to 1e-9 of the board
    height. Mast and sail are not counted (they are above the water).

    Raises
    ------
    ValueError
        ``mass_kg`` not positive or more than the hull can carry with the
        water at the deck's lowest point (it would be swamped).
    """
    rho = _number("water density", water_density, 1.0, 1e5)
    return _floating_draft(dims, _number("mass", mass_kg), rho)


@functools.lru_cache(maxsize=64)
def most_mass(dims: BoatDimensions, water_density: float = SEA_WATER_DENSITY) -> float:
    """The most mass [kg] the hull floats, with the water at its deck's lowest point."""
    lowest_deck = float(np.min(deck_height(dims, stations(dims))))
    return float(water_density) * submerged_volume(build_hull(dims), lowest_deck)


@functools.lru_cache(maxsize=64)
def _floating_draft(dims: BoatDimensions, mass_kg: float, rho: float) -> float:
    """:func:`buoyancy_draft` after its checks; cached, as scenes and frames repeat boats."""
    hull = build_hull(dims)
    lowest_deck = float(np.min(deck_height(dims, stations(dims))))
    most = most_mass(dims, rho)
    if not 0.0 < float(mass_kg) <= most:
        raise ValueError(f"mass must be in (0, {most:.4g}] kg: the most this hull floats with the "
                         f"water at its deck's lowest point, not {mass_kg!r}")
    return draft_of_volume(hull, float(mass_kg) / rho, lowest_deck, 1e-9 * dims.board_height)


def draft_of_volume(hull, volume: float, top: float, tolerance: float) -> float:
    """The draft [m] in 0 … ``top`` at which ``hull`` displaces ``volume`` [m³] (bisection).

    ``tolerance`` [m] ends the bisection; ``volume`` must lie between 0 and the
    volume submerged at ``top`` (the callers check it).
    """
    return depth_of_volume(lambda depth: submerged_volume(hull, depth), volume, top, tolerance)


def depth_of_volume(volume_at, volume: float, top: float, tolerance: float) -> float:
    """The depth [m] in 0 … ``top`` at which ``volume_at(depth)`` [m³], growing with depth, is ``volume``.

    Bisection to ``tolerance`` [m]; ``volume`` must lie between ``volume_at(0)`` and
    ``volume_at(top)`` (the callers check it). Every hull's draft from buoyancy uses it.
    """
    lo, hi = 0.0, top
    while hi - lo > tolerance:
        mid = 0.5 * (lo + hi)
        if volume_at(mid) < volume:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


# --------------------------------------------------------------------------
# Placement and export

def attitude_rotation(heel_deg: float = 0.0, pitch_deg: float = 0.0) -> np.ndarray:
    """3×3 rotation of the boat frame: heel about its x axis (+: starboard down), then pitch about z (+: bow up)."""
    h, p = math.radians(heel_deg), math.radians(pitch_deg)
    ch, sh, cp, sp = math.cos(h), math.sin(h), math.cos(p), math.sin(p)
    heel = np.array([[1.0, 0.0, 0.0], [0.0, ch, -sh], [0.0, sh, ch]])
    pitch = np.array([[cp, -sp, 0.0], [sp, cp, 0.0], [0.0, 0.0, 1.0]])
    return pitch @ heel


def placement(position_xz=(0.0, 0.0), heading_deg: float = 0.0, draft: float = 0.0,
              rotation_deg: float = 0.0, *, heel_deg: float = 0.0, pitch_deg: float = 0.0,
              heave: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """(3×3 rotation R, shift t) that take the boat frame to the world frame: v ↦ R v + t.

    Parameters as :func:`place_boat` (which applies it to the vertices; a fleet's
    instances carry it as their ``to_world``).
    """
    rot = heading_rotation(heading_deg, rotation_deg)
    shift = np.array([position_xz[0], heave - draft, position_xz[1]], dtype=float)
    if heel_deg or pitch_deg:
        # Turn about the waterplane's centre: v ↦ R_heading R_attitude (v − p₀) + p₀ + shift.
        pivot = np.array([0.0, draft, 0.0])
        rot = rot @ attitude_rotation(heel_deg, pitch_deg)
        shift = shift + pivot - rot @ pivot
    return rot, shift


def place_boat(meshes: BoatMeshes, position_xz=(0.0, 0.0), heading_deg: float = 0.0,
               draft: float = 0.0, rotation_deg: float = 0.0, *, heel_deg: float = 0.0,
               pitch_deg: float = 0.0, heave: float = 0.0) -> BoatMeshes:
    """Move a boat from the boat frame to the world frame (new meshes).

    Parameters
    ----------
    meshes
        Parts in the boat frame (from :func:`build_boat`).
    position_xz
        World (x, z) in metres of the boat frame's origin (mid-length on the
        keel line): x north, z east.
    heading_deg
        Compass azimuth of the bow, degrees clockwise from north.
    draft
        Depth of the keel below the water plane y = 0 (m).
    rotation_deg
        Scene rotation (compass azimuth of +x), see :mod:`oceanboat.scene.frame`.
    heel_deg, pitch_deg
        Attitude [deg] (:func:`attitude_rotation`) about the centre of the
        waterplane, the boat-frame point (0, draft, 0) (:mod:`oceanboat.boat.pose`).
    heave
        Height [m] of that point above the water plane y = 0.
    """
    rot, shift = placement(position_xz, heading_deg, draft, rotation_deg, heel_deg=heel_deg,
                           pitch_deg=pitch_deg, heave=heave)
    placed = {}
    for name, mesh in meshes.as_dict().items():
        verts = mesh.vertices @ rot.T + shift
        normals = mesh.vertex_normals @ rot.T
        metadata = copy.deepcopy(mesh.metadata)
        metadata.update({"frame": "world", "position_xz": [float(position_xz[0]),
                                                          float(position_xz[1])],
                         "heading_deg": float(heading_deg), "draft_m": float(draft),
                         "rotation_deg": float(rotation_deg), "heel_deg": float(heel_deg),
                         "pitch_deg": float(pitch_deg), "heave_m": float(heave)})
        placed[name] = make_mesh(verts, mesh.faces, normals, mesh.visual.uv, metadata)
    # Any model's parts (BoatMeshes, oceanboat.boat.sloop.SloopMeshes) keep their other fields.
    return dataclasses.replace(meshes, **placed)


def boat_meshes(dims: BoatDimensions | None = None, *, position_xz=(0.0, 0.0),
                heading_deg: float = 0.0, draft: float | None = None,
                mass_kg: float = DEFAULT_MASS_KG, boom_angle_deg: float = 0.0,
                rotation_deg: float = 0.0, heel_deg: float = 0.0, pitch_deg: float = 0.0,
                heave: float = 0.0) -> BoatMeshes:
    """Check, build, float and place a boat: the meshes the renderer uses.

    Parameters
    ----------
    dims
        Boat dimensions (default :class:`BoatDimensions`); checked here.
    position_xz, heading_deg, rotation_deg
        See :func:`place_boat` (``boat.position``, ``boat.heading``,
        ``sun.rotation``).
    draft
        Keel depth below the water (m), 0 to board_height; ``None``: from
        :func:`buoyancy_draft` with ``mass_kg``.
    mass_kg
        Mass of the boat (kg), used only when ``draft`` is None.
    boom_angle_deg
        Sail angle, see :func:`build_boat`.
    heel_deg, pitch_deg, heave
        Attitude and heave on the waves, see :func:`place_boat` (:func:`oceanboat.boat.pose.boat_pose`).

    Raises
    ------
    ValueError
        A size, position, angle or draft the geometry cannot take.
    """
    dims = (dims or BoatDimensions()).check()
    pos = np.asarray(position_xz, dtype=object).reshape(-1) if np.ndim(position_xz) else None
    if pos is None or len(pos) != 2 or not all(
            isinstance(p, (int, float, np.integer, np.floating)) and not isinstance(p, bool)
            and math.isfinite(float(p)) for p in pos):
        raise ValueError(f"position_xz must be two finite numbers [x, z], not {position_xz!r}")
    heading = _number("heading_deg", heading_deg, -1e6, 1e6)
    rotation = _number("rotation_deg", rotation_deg, -1e6, 1e6)
    if draft is None:
        depth = buoyancy_draft(dims, mass_kg)
    else:
        depth = _number("draft", draft, 0.0, dims.board_height)
    meshes = build_boat(dims, boom_angle_deg)
    return place_boat(meshes, (float(pos[0]), float(pos[1])), heading, depth, rotation,
                      heel_deg=heel_deg, pitch_deg=pitch_deg, heave=heave)


EXPORT_EXTENSIONS = (".ply", ".obj", ".glb")


def _obj_text(parts: dict[str, trimesh.Trimesh]) -> str:
    """OBJ text with one named object per part, its normals and UVs, no MTL.

    Written here because trimesh's OBJ export of a Scene recomputes the vertex
    normals (losing the crease-aware ones) and refers to a material file.
    """
    lines = [f"# oceanboat boat: {', '.join(parts)} (metres, +y up)"]
    offset = 1  # OBJ indices are 1-based and global to the file
    for name, mesh in parts.items():
        lines.append(f"o {name}")
        lines += [f"v {x:.9g} {y:.9g} {z:.9g}" for x, y, z in mesh.vertices]
        lines += [f"vt {u:.9g} {v:.9g}" for u, v in np.asarray(mesh.visual.uv)]
        lines += [f"vn {x:.9g} {y:.9g} {z:.9g}" for x, y, z in mesh.vertex_normals]
        lines += ["f " + " ".join(f"{i}/{i}/{i}" for i in face + offset) for face in mesh.faces]
        offset += len(mesh.vertices)
    return "\n".join(lines) + "\n"


def export_boat(meshes: BoatMeshes, path) -> Path:
    """Write every part (seed: hull, mast, sail; sloop: :data:`oceanboat.boat.sloop.PARTS`)
    to one ``.ply``, ``.obj`` or ``.glb`` file, atomically.

    OBJ keeps the parts as named objects (``o hull`` ...) with normals and
    UVs and no material file; GLB keeps them as named nodes; PLY holds one
    mesh (the parts concatenated, normals and UVs kept). Every part is a
    closed (watertight) surface in every format. The file is written to a
    temporary file in the same folder and renamed over ``path``, so a failure
    never leaves a half-written file nor destroys an earlier one.

    Returns
    -------
    The path written.

    Raises
    ------
    ParameterError
        ``output`` with another extension.
    """
    path = Path(path)
    ext = path.suffix.lower()
    if ext not in EXPORT_EXTENSIONS:
        raise ParameterError("output", str(path), "file_extension",
                             choices=", ".join(EXPORT_EXTENSIONS))
    parts = {name: _welded(mesh) for name, mesh in meshes.as_dict().items()}
    scene = trimesh.Scene()
    for name, mesh in parts.items():
        scene.add_geometry(mesh, geom_name=name, node_name=name)
    if ext == ".ply":
        data = trimesh.util.concatenate(list(parts.values())).export(file_type="ply")
    elif ext == ".obj":
        data = _obj_text(parts)
    else:
        data = scene.export(file_type="glb")
    atomic_write_bytes(path, data.encode() if isinstance(data, str) else data)
    return path


def _welded(mesh: trimesh.Trimesh) -> trimesh.Trimesh:
    """The part with coincident vertices merged, so that each file's parts are closed.

    The mast and the sail split their vertices for flat shading; welded, they
    are watertight as the hull is (their normals are then averaged at the
    edges). The hull is already one closed surface and keeps its crease normals.
    """
    if mesh.is_watertight:
        return mesh
    welded = mesh.copy()
    welded.merge_vertices(merge_tex=True, merge_norm=True)
    return welded
