"""The sloop: a lofted yacht hull, fin keel, rudder, deck, rig and cambered sails.

``boat.model = "sloop"`` (SPEC §17). The hull is lofted from a few lines
(``docs/sloop.md`` draws them): length overall, beam, freeboard, canoe-body
draft, sheer, rocker, deadrise and flare; the fin keel, the rudder, the
coachroof and the rig are placed as fractions of the length, so the boat
scales. This module assembles the parts and floats them; the parts are built in

* :mod:`oceanboat.boat.sloop_lines` — the lines and the fractions they are drawn with;
* :mod:`oceanboat.boat.sloop_hull` — hull with deck and cockpit, keel, rudder, coachroof;
* :mod:`oceanboat.boat.sloop_rig` — mast, boom, rigging, mainsail and jib
  (the meshing tools are :mod:`oceanboat.boat.rig`'s);
* :mod:`oceanboat.boat.sloop_shapes` — the render shapes, with crease-aware normals.

Their public names are re-exported here (``oceanboat.boat.sloop.build_hull``,
``oceanboat.sloop.MAST`` keep working).

Frames (as :mod:`oceanboat.boat.meshes`): the **boat frame** is metres, +x bow, +y up,
+z starboard; x = 0 is the middle of the length overall and **y = 0 the lowest
point of the keel**, so :func:`oceanboat.boat.meshes.place_boat` floats the sloop at a
draft (keel depth below the water) exactly as it floats the seed boat. The
lines are written in the *design* frame, y = 0 at the design waterline (DWL),
and moved up by :func:`keel_bottom_depth` at the end.

Parameters come as one object with the attributes of the scene's
``boat.sloop`` group (:class:`oceanboat.scene.model.Sloop`), already checked; this
module raises plain ``ValueError`` about its own contract only.

Every watertight part (hull, keel, rudder, coachroof, mast, boom, rigging) is
checked where it is built when :data:`oceanboat.boat.sloop_lines.STRICT` is on
(the tests switch it on, as trimesh's ``tol.strict``): watertight, consistently
wound, positive volume.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass, field

import numpy as np
import trimesh

from oceanboat.boat import sloop_shapes
from oceanboat.boat.meshes import SEA_WATER_DENSITY, depth_of_volume, place_boat, placement, submerged_volume
from oceanboat.boat.sloop_hull import (  # noqa: F401  (re-exported)
    BOTTOM,
    DECK,
    REGION_NAMES,
    ROOF,
    STRIPE,
    TOPSIDES,
    TRANSOM,
    WINDOW,
    _appendage,
    _deck_columns,
    _naca_ring,
    _roof_range,
    _section,
    build_coachroof,
    build_hull,
    build_keel,
    build_rudder,
)
from oceanboat.boat.sloop_lines import (  # noqa: F401  (re-exported)
    _BANDS,
    _COCKPIT_WALL,
    _DECK_ZETA,
    _STATIONS,
    BILGE_ARMS,
    BOOT_STRIPE,
    BOOT_TOP,
    BOW_DEADRISE_DEG,
    COACHROOF_HEIGHT,
    COACHROOF_LENGTH,
    COACHROOF_SLOPE_DEG,
    COCKPIT,
    COCKPIT_DEPTH,
    COCKPIT_WIDTH,
    DECK_CAMBER,
    KEEL,
    LOW_KEEL_X,
    LOW_SHEER_X,
    MAX_BEAM_X,
    ROOT_EMBED,
    RUDDER,
    STEM_EXPONENT,
    STERN_DEADRISE_FRACTION,
    STERN_SHEER_FRACTION,
    TRANSOM_FRACTION,
    WINDOWS,
    _ramps,
    bottom_height,
    check_closed,
    deadrise_deg,
    half_breadth,
    keel_bottom_depth,
    keel_line,
    sheer_height,
    stations,
)
from oceanboat.boat.sloop_rig import (  # noqa: F401  (re-exported)
    _SAIL_ROWS,
    BOOM,
    HOUNDS,
    JIB,
    JIB_DRAFT_POSITION,
    LUFFING_CAMBER,
    MAIN,
    MAIN_DRAFT_POSITION,
    MAST,
    SAIL_CAMBER,
    SPREADER_SPAN,
    SPREADER_SWEEP_DEG,
    SPREADERS,
    WIRE_PIECE,
    WIRE_RADIUS,
    RigPoints,
    _wire_pieces,
    build_boom,
    build_jib,
    build_mainsail,
    build_mast,
    build_rigging,
    jib_angle_deg,
    rig_points,
)
from oceanboat.boat.sloop_shapes import (  # noqa: F401  (re-exported)
    CREASE_DEG,
    NARROW_FAN,
    RENDER_SHAPES,
    _cached,
    _corner_normals,
    _fixed_key,
    _render_piece,
    crease_normals,
    crease_weld,
    render_shapes,
    vertex_fans,
)

#: The old private name of :func:`oceanboat.boat.sloop_lines.check_closed`.
_check_closed = check_closed

#: The parts of a sloop, in export order (named nodes of the GLB, objects of the OBJ).
PARTS = ("hull", "keel", "rudder", "coachroof", "mast", "boom", "rigging", "mainsail", "jib")


@dataclass
class SloopMeshes:
    """The parts of a sloop (:data:`PARTS`), each a :class:`trimesh.Trimesh`.

    ``regions`` maps a part to its per-face region codes (hull: :data:`BOTTOM`
    … :data:`TRANSOM`; coachroof: :data:`ROOF`, :data:`WINDOW`). Every part but
    the two sails is watertight; the sails are open sheets.
    """

    hull: trimesh.Trimesh
    keel: trimesh.Trimesh
    rudder: trimesh.Trimesh
    coachroof: trimesh.Trimesh
    mast: trimesh.Trimesh
    boom: trimesh.Trimesh
    rigging: trimesh.Trimesh
    mainsail: trimesh.Trimesh
    jib: trimesh.Trimesh
    regions: dict = field(default_factory=dict)
    #: A placed (world-frame) set: (the boat-frame set it was placed from, its 3×3 rotation R:
    #: v ↦ R v + t); None in the boat frame. :func:`~oceanboat.boat.sloop_shapes.render_shapes`
    #: rotates the boat frame's crease normals instead of computing them again on the placed vertices.
    placed_from: tuple | None = field(default=None, repr=False, compare=False)

    def as_dict(self) -> dict[str, trimesh.Trimesh]:
        """The parts by name, in :data:`PARTS` order."""
        return {name: getattr(self, name) for name in PARTS}



# --------------------------------------------------------------------------
# Assembly and buoyancy

def shape_only(p):
    """``p`` with its colours at their defaults: the sloop's meshes and hydrostatics do not depend
    on them, so boats that differ in colour only share one cache entry."""
    if not dataclasses.is_dataclass(p):
        return p
    defaults = {f.name: f.default for f in dataclasses.fields(p)
                if f.name.endswith("_color") and f.default is not dataclasses.MISSING}
    return dataclasses.replace(p, **defaults) if defaults else p


#: The boat's colours, which change neither its hull nor its hydrostatics.
BOAT_COLOURS = ("hull_color", "sail_color", "mast_color")


def hull_only(boat):
    """The ``[boat]`` group ``boat`` reduced to what shapes its hull: at the origin, heading 0,
    its colours and the sloop's (:func:`shape_only`) at their defaults. Caches keyed on it hold
    one entry per hull (a fleet of identical boats), not one per place or paint."""
    default = type(boat)()
    return dataclasses.replace(boat, position=(0.0, 0.0), heading=0.0, sloop=shape_only(boat.sloop),
                               **{name: getattr(default, name) for name in BOAT_COLOURS})


def _fixed_parts(p):
    """The parts that do not move with the boom (cached per shape: frames pose the same boat)."""
    return _fixed_parts_of(shape_only(p))


@functools.lru_cache(maxsize=8)
def _fixed_parts_of(p):
    hull, hull_regions = build_hull(p)
    keel, keel_root = build_keel(p)
    rudder, rudder_root = build_rudder(p)
    roof, roof_regions = build_coachroof(p)
    pts = rig_points(p)
    return {"hull": hull, "keel": keel, "rudder": rudder, "coachroof": roof,
            "mast": build_mast(p, pts), "rigging": build_rigging(p, pts)}, {
        "hull": hull_regions, "coachroof": roof_regions}, keel_root + rudder_root, pts


def _clear_fixed_parts() -> None:
    """Forget the cached fixed parts and their crease normals (tests that build under ``STRICT``)."""
    _fixed_parts_of.cache_clear()
    sloop_shapes._FIXED_CREASES.clear()
    sloop_shapes._FIXED_WELDS.clear()


_fixed_parts.cache_clear = _clear_fixed_parts


def build_sloop(p, boom_angle_deg: float = 0.0) -> SloopMeshes:
    """All parts of the sloop in the boat frame, sails trimmed to ``boom_angle_deg``.

    Parameters
    ----------
    p
        Checked sloop parameters (the scene's ``boat.sloop``; hashable).
    boom_angle_deg
        Boom angle [deg], positive to starboard (:func:`oceanboat.boat.wind.boom_angle`);
        the jib follows (:func:`jib_angle_deg`). The topology does not depend on it.
    """
    if not math.isfinite(boom_angle_deg):
        raise ValueError(f"boom angle must be finite, got {boom_angle_deg!r}")
    fixed, regions, _, pts = _fixed_parts(p)
    parts = {name: mesh.copy() for name, mesh in fixed.items()}
    parts["boom"] = build_boom(p, pts, boom_angle_deg)
    parts["mainsail"] = build_mainsail(p, pts, boom_angle_deg)
    parts["jib"] = build_jib(p, pts, boom_angle_deg)
    params = {f.name: getattr(p, f.name) for f in dataclasses.fields(p)
              if isinstance(getattr(p, f.name), (int, float))}
    for name, mesh in parts.items():
        mesh.metadata.update({"name": name, "part": name, "frame": "boat", "model": "sloop",
                              "sloop": params})
    return SloopMeshes(**parts, regions=dict(regions))


def displaced_volume(p, level: float) -> float:
    """Volume [m³] of hull, keel and rudder below y = ``level`` (boat frame).

    The appendages' roots inside the hull are counted once (their embedded
    volume is subtracted when the water is above them).
    """
    fixed, _, embedded, _ = _fixed_parts(p)
    total = sum(submerged_volume(fixed[name], level) for name in ("hull", "keel", "rudder"))
    root_top = keel_bottom_depth(p) - p.draft + ROOT_EMBED * p.length
    return total - (embedded if level >= root_top else 0.0)


def floating_draft(p, mass_kg: float, water_density: float = SEA_WATER_DENSITY) -> float:
    """Depth of the keel's lowest point below the water [m] when the sloop floats upright
    (:func:`_floating_draft`, cached per shape)."""
    return _floating_draft(shape_only(p), mass_kg, water_density)


@functools.lru_cache(maxsize=64)
def _floating_draft(p, mass_kg: float, water_density: float = SEA_WATER_DENSITY) -> float:
    """Depth of the keel's lowest point below the water [m] when the sloop floats upright.

    Archimedes by bisection (to 1e-9 m): displaced volume × ``water_density``
    [kg m⁻³] = ``mass_kg``.

    Raises
    ------
    ValueError
        ``mass_kg`` not positive, or more than the hull carries with the water
        at the lowest point of the sheer (the message gives that limit in kg).
    """
    if not (mass_kg > 0.0 and math.isfinite(mass_kg)):
        raise ValueError(f"mass must be positive and finite, got {mass_kg!r}")
    lift = keel_bottom_depth(p)
    xs = stations(p)
    top = float(np.min(sheer_height(p, xs))) + lift
    most = water_density * displaced_volume(p, top)
    if mass_kg > most:
        raise ValueError(f"mass {mass_kg:g} kg sinks the sloop (at most {most:.4g} kg)")
    return depth_of_volume(lambda depth: displaced_volume(p, depth), mass_kg / water_density, top, 1e-9)


def most_mass(p, water_density: float = SEA_WATER_DENSITY) -> float:
    """The largest mass [kg] the sloop floats (water at the sheer's lowest point; cached per shape)."""
    return _most_mass(shape_only(p), water_density)


@functools.lru_cache(maxsize=64)
def _most_mass(p, water_density: float = SEA_WATER_DENSITY) -> float:
    top = float(np.min(sheer_height(p, stations(p)))) + keel_bottom_depth(p)
    return water_density * displaced_volume(p, top)



def sloop_meshes(p, *, position_xz=(0.0, 0.0), heading_deg: float = 0.0,
                 draft: float | None = None, mass_kg: float | None = None,
                 boom_angle_deg: float = 0.0, rotation_deg: float = 0.0, heel_deg: float = 0.0,
                 pitch_deg: float = 0.0, heave: float = 0.0) -> SloopMeshes:
    """Build, float and place a sloop (world frame), as :func:`oceanboat.boat.meshes.boat_meshes`.

    Parameters
    ----------
    p
        Checked sloop parameters (``boat.sloop``).
    position_xz, heading_deg, rotation_deg
        World (x, z) [m] of the boat frame's origin, compass heading of the bow
        [deg], scene rotation [deg] (:func:`oceanboat.boat.meshes.place_boat`).
    draft
        Depth of the keel's lowest point below the water [m]; None: from
        :func:`floating_draft` with ``mass_kg`` (default ``p.mass``).
    boom_angle_deg
        See :func:`build_sloop`.
    heel_deg, pitch_deg, heave
        Attitude and heave on the waves (:func:`oceanboat.boat.meshes.place_boat`).
    """

    depth = draft if draft is not None else floating_draft(
        p, float(p.mass if mass_kg is None else mass_kg))
    meshes = build_sloop(p, boom_angle_deg)
    placed = place_boat(meshes, position_xz, heading_deg, depth, rotation_deg, heel_deg=heel_deg,
                        pitch_deg=pitch_deg, heave=heave)
    rot, _ = placement(position_xz, heading_deg, depth, rotation_deg, heel_deg=heel_deg, pitch_deg=pitch_deg,
                       heave=heave)
    return dataclasses.replace(placed, placed_from=(meshes, rot))
