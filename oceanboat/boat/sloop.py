"""The sloop: a lofted yacht hull, fin keel, rudder, deck, rig and cambered sails.

``boat.model = "sloop"`` (SPEC §17). The hull is lofted from a few lines
(``docs/sloop.md`` draws them): length overall, beam, freeboard, canoe-body
draft, sheer, rocker, deadrise and flare; the fin keel, the rudder, the
coachroof and the rig are placed as fractions of the length, so the boat
scales. The rig and sail meshing is in :mod:`oceanboat.boat.rig`.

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
checked where it is built when :data:`STRICT` is on (the tests switch it on,
as trimesh's ``tol.strict``): watertight, consistently wound, positive volume.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass, field

import numpy as np
import trimesh

from oceanboat.boat import rig
from oceanboat.boat.hull import make_mesh
from oceanboat.boat.meshes import SEA_WATER_DENSITY, place_boat, placement, submerged_volume

#: Assert the invariants of every closed part where it is built (tests set it).
STRICT = False

# -- hull lines, as fractions of the length overall L (x from the middle) ---------------
#: x of the greatest beam, × L (a little aft of the middle, as modern yachts).
MAX_BEAM_X = -0.05
#: x of the sheer's lowest point, × L.
LOW_SHEER_X = -0.12
#: x of the canoe body's deepest point, × L.
LOW_KEEL_X = -0.02
#: Rise of the sheer at the transom, as a fraction of its rise at the bow (``sheer``).
STERN_SHEER_FRACTION = 0.35
#: Half-breadth at the transom, as a fraction of the half-beam.
TRANSOM_FRACTION = 0.80
#: Exponent of the keel line forward of its deepest point: y = −T + (T + H)·t^k
#: keeps the forefoot full and rakes the stem (~50° at the DWL, ~75° at the deck).
STEM_EXPONENT = 8.0
#: Deadrise at the stem [deg]; it grows as t² from the midship value.
BOW_DEADRISE_DEG = 55.0
#: Deadrise at the transom as a fraction of the midship value (flatter run aft).
STERN_DEADRISE_FRACTION = 0.5
#: Bezier arms of a section: bottom arm × half-breadth, topside arm × depth.
BILGE_ARMS = (0.55, 0.45)
#: Deck camber at the beam, × beam.
DECK_CAMBER = 0.02
#: Boot top (top of the antifouling) and the boot stripe's width above the DWL, × L.
BOOT_TOP = 0.006
BOOT_STRIPE = 0.008
# -- deck layout, × L from the transom -------------------------------------------------
#: Cockpit from / to (× L from the transom), its width (× the local half-breadth) and depth (× L).
COCKPIT = (0.06, 0.30)
COCKPIT_WIDTH = 0.62
COCKPIT_DEPTH = 0.05
#: Coachroof length (× L, from the cockpit forward), height (× L) and side slope [deg].
COACHROOF_LENGTH = 0.30
COACHROOF_HEIGHT = 0.045
COACHROOF_SLOPE_DEG = 15.0
#: Coachroof windows: x range (fraction of the coachroof length) and height band (of its side).
WINDOWS = ((0.12, 0.78), (0.35, 0.80))
# -- appendages, × L -----------------------------------------------------------------------
#: Keel: leading edge at the root (x × L), root and tip chords (× L), sweep of the
#: leading edge [deg] and thickness / chord (NACA 00xx).
KEEL = {"x_le": 0.07, "root": 0.14, "tip": 0.085, "sweep_deg": 22.0, "thickness": 0.12}
#: Rudder: leading edge x, root and tip chords (× L), depth (× keel depth), sweep, thickness.
RUDDER = {"x_le": -0.35, "root": 0.045, "tip": 0.03, "depth": 0.75, "sweep_deg": 8.0,
          "thickness": 0.12}
#: How deep appendage roots reach into the hull [m × L] (hidden, subtracted from buoyancy).
ROOT_EMBED = 0.004

# -- rig, × L --------------------------------------------------------------------------
#: Mast: x of its axis (× L), height above the deck (× L), section semi-axes (× L).
MAST = {"x": 0.15, "height": 1.30, "fore_aft": 0.0085, "athwart": 0.0055}
#: Fractional rig: forestay and spreaders at these fractions of the mast height.
HOUNDS = 0.88
SPREADERS = 0.48
#: Spreader length athwartships (× beam) and sweep aft [deg].
SPREADER_SPAN = 0.30
SPREADER_SWEEP_DEG = 18.0
#: Gooseneck height above the deck, boom length (foot E), boom section semi-axes (× L).
BOOM = {"height": 0.12, "length": 0.42, "vertical": 0.0070, "athwart": 0.0045}
#: Wire radius [× L]: 4 mm on 8 m (rod and wire are 5–6 mm across).
WIRE_RADIUS = 0.0005
#: Longest piece of a wire, × length: the rigging's tubes are cut into pieces this short.
WIRE_PIECE = 0.05
#: Mainsail: head below the masthead (× L), head width (× L), roach (× foot), twist [deg].
MAIN = {"head_drop": 0.03, "head": 0.018, "roach": 0.08, "twist_deg": 8.0}
#: Jib: tack above the stem head (× L), head at this fraction of the forestay,
#: foot (× the foretriangle base J), twist [deg], and sheeting (angle = a + b·|boom|, ≤ c).
JIB = {"tack": 0.05, "head": 0.90, "foot": 1.05, "twist_deg": 6.0, "sheet": (6.0, 0.45, 18.0)}
#: Camber (depth / chord) and the deepest point's position (× chord from the luff).
SAIL_CAMBER = 0.10
MAIN_DRAFT_POSITION = 0.46
JIB_DRAFT_POSITION = 0.42
#: Camber of a luffing sail (boom on the centre line, inside the no-go zone).
LUFFING_CAMBER = 0.03

# Mesh resolution.
_STATIONS = 64
_BANDS = (14, 2, 7)   # section points: bottom, boot stripe, topsides
_DECK_ZETA = (0.97, 0.88, 0.76, None, 0.45, 0.22, 0.0)  # × half-breadth; None: cockpit edge
_COCKPIT_WALL = 0.0025  # fore and aft walls of the cockpit: their run, × L
_SAIL_ROWS = 24

# Face regions of the hull.
BOTTOM, STRIPE, TOPSIDES, DECK, TRANSOM = range(5)
REGION_NAMES = ("bottom", "stripe", "topsides", "deck", "transom")
# Face regions of the coachroof.
ROOF, WINDOW = 0, 1

#: The parts of a sloop, in export order (named nodes of the GLB, objects of the OBJ).
PARTS = ("hull", "keel", "rudder", "coachroof", "mast", "boom", "rigging", "mainsail", "jib")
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
    #: v ↦ R v + t); None in the boat frame. :func:`render_shapes` rotates the boat frame's crease
    #: normals instead of computing them again on the placed vertices.
    placed_from: tuple | None = field(default=None, repr=False, compare=False)

    def as_dict(self) -> dict[str, trimesh.Trimesh]:
        """The parts by name, in :data:`PARTS` order."""
        return {name: getattr(self, name) for name in PARTS}


def _check_closed(mesh: trimesh.Trimesh, name: str) -> None:
    """Under :data:`STRICT`: watertight, consistently wound, positive volume."""
    if not STRICT:
        return
    if not (mesh.is_watertight and mesh.is_winding_consistent and mesh.volume > 0.0):
        raise AssertionError(f"sloop {name}: watertight={mesh.is_watertight}, winding "
                             f"consistent={mesh.is_winding_consistent}, volume={mesh.volume}")


# --------------------------------------------------------------------------
# Lines (design frame: y = 0 at the DWL), functions of x [m] from the middle.

def sheer_height(p, x):
    """Height of the sheer above the DWL [m] at x: ``freeboard`` at its lowest, +``sheer`` at the bow."""
    x = np.asarray(x, dtype=float)
    L = p.length
    xl = LOW_SHEER_X * L
    fore = np.clip((x - xl) / (0.5 * L - xl), 0.0, 1.0)
    aft = np.clip((xl - x) / (xl + 0.5 * L), 0.0, 1.0)
    return p.freeboard + p.sheer * (fore**2 + STERN_SHEER_FRACTION * aft**2)


def keel_line(p, x):
    """Height of the canoe body's centre line above the DWL [m] (negative below it).

    −``draft`` at its deepest point; aft it rises by ``rocker`` to the transom
    (a parabola); forward it rises as t^:data:`STEM_EXPONENT` to the stem head,
    where it meets the sheer (the bow's profile).
    """
    x = np.asarray(x, dtype=float)
    L = p.length
    xk = LOW_KEEL_X * L
    fore = np.clip((x - xk) / (0.5 * L - xk), 0.0, 1.0)
    aft = np.clip((xk - x) / (xk + 0.5 * L), 0.0, 1.0)
    head = sheer_height(p, 0.5 * L)
    return -p.draft + p.rocker * aft**2 + (p.draft + head) * fore**STEM_EXPONENT


def half_breadth(p, x):
    """Half-breadth of the sheer (deck edge) [m] at x: beam/2 at its widest, 0 at the stem."""
    x = np.asarray(x, dtype=float)
    L, half = p.length, 0.5 * p.beam
    xb = MAX_BEAM_X * L
    fore = np.clip((x - xb) / (0.5 * L - xb), 0.0, 1.0)
    aft = np.clip((xb - x) / (xb + 0.5 * L), 0.0, 1.0)
    return half * (1.0 - fore**2) * (1.0 - (1.0 - TRANSOM_FRACTION) * aft**2)


def deadrise_deg(p, x):
    """Deadrise of the bottom at the keel [deg] at x: ``deadrise`` amidships, a V forward."""
    x = np.asarray(x, dtype=float)
    L = p.length
    xk = LOW_KEEL_X * L
    fore = np.clip((x - xk) / (0.5 * L - xk), 0.0, 1.0)
    aft = np.clip((xk - x) / (xk + 0.5 * L), 0.0, 1.0)
    base = p.deadrise * (1.0 - (1.0 - STERN_DEADRISE_FRACTION) * aft)
    return base + (BOW_DEADRISE_DEG - base) * fore**2


def keel_bottom_depth(p) -> float:
    """Depth of the keel's lowest point below the DWL [m]: draft + keel_depth."""
    return float(p.draft + p.keel_depth)


def _section(p, x: float) -> tuple[np.ndarray, np.ndarray]:
    """Starboard section at x from the keel to the sheer: z, y (design frame) [m].

    A cubic Bezier from the keel (leaving at the deadrise angle) to the sheer
    (arriving at the flare angle from the vertical), sampled by arc length in
    three bands split exactly at the boot top and the top of the boot stripe.
    """
    b = float(half_breadth(p, x))
    yk, ys = float(keel_line(p, x)), float(sheer_height(p, x))
    depth = ys - yk
    beta, phi = math.radians(float(deadrise_deg(p, x))), math.radians(p.flare)
    arm_b, arm_s = BILGE_ARMS[0] * b, BILGE_ARMS[1] * depth
    arm_s = min(arm_s, 0.35 * b / max(math.sin(phi), 1e-9))  # narrow sections flare less
    arm_b = min(arm_b, 0.5 * depth / max(math.sin(beta), 1e-9))  # y stays monotone
    p0, p3 = np.array([0.0, yk]), np.array([b, ys])
    p1 = p0 + arm_b * np.array([math.cos(beta), math.sin(beta)])
    p2 = p3 - arm_s * np.array([math.sin(phi), math.cos(phi)])
    t = np.linspace(0.0, 1.0, 257)[:, None]
    curve = ((1 - t) ** 3 * p0 + 3 * (1 - t) ** 2 * t * p1 + 3 * (1 - t) * t**2 * p2
             + t**3 * p3)
    y = np.maximum.accumulate(curve[:, 1])
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(curve, axis=0), axis=1))])
    gap = 0.01 * depth
    level1 = min(max(BOOT_TOP * p.length, yk + gap), ys - 2 * gap)
    level2 = min(max(level1 + BOOT_STRIPE * p.length, level1 + gap), ys - gap)
    cuts = [0.0, float(np.interp(level1, y, arc)), float(np.interp(level2, y, arc)), arc[-1]]
    targets = [np.array([0.0])]
    for k, count in enumerate(_BANDS):
        targets.append(np.linspace(cuts[k], cuts[k + 1], count + 1)[1:])
    s = np.concatenate(targets)
    z_pts = np.interp(s, arc, curve[:, 0])
    y_pts = np.interp(s, arc, curve[:, 1])
    # The band ends lie exactly on the boot-top and stripe levels.
    y_pts[_BANDS[0]] = level1
    y_pts[_BANDS[0] + _BANDS[1]] = level2
    y_pts[-1], z_pts[-1] = ys, b
    return z_pts, y_pts


def _deck_columns(p, x: float, b: float, ys: float) -> tuple[np.ndarray, np.ndarray]:
    """Deck points across at x, starboard to port (the sheers excluded): z, y."""
    wall = 0.02  # the cockpit's side walls: from COCKPIT_WIDTH to this much inside
    zetas = [COCKPIT_WIDTH if z is None else z for z in _DECK_ZETA]
    half = sorted(set(zetas + [COCKPIT_WIDTH - wall]), reverse=True)
    zeta = np.array(half + [-z for z in half[::-1] if z > 0.0])
    camber = DECK_CAMBER * p.beam * (b / (0.5 * p.beam))
    y = ys + camber * (1.0 - zeta**2)
    L = p.length
    c0, c1 = (-0.5 * L + COCKPIT[0] * L, -0.5 * L + COCKPIT[1] * L)
    e = _COCKPIT_WALL * L
    if c0 + e - 1e-6 <= x <= c1 - e + 1e-6:
        floor = float(sheer_height(p, c1)) - COCKPIT_DEPTH * L
        y = np.where(np.abs(zeta) < COCKPIT_WIDTH - 1e-9, floor, y)
    return b * zeta, y


def stations(p) -> np.ndarray:
    """x of the hull's sections [m], transom to stem head, with the cockpit's walls."""
    L = p.length
    tau = np.linspace(0.0, 1.0, _STATIONS)
    xs = -0.5 * L + L * (1.0 - (1.0 - tau) ** 1.5)
    c0, c1 = (-0.5 * L + COCKPIT[0] * L, -0.5 * L + COCKPIT[1] * L)
    e = _COCKPIT_WALL * L
    xs = np.unique(np.round(np.concatenate([xs, [c0, c0 + e, c1 - e, c1]]), 9))
    # Drop stations that crowd the special ones (thin slivers).
    keep = np.concatenate([[True], np.diff(xs) > 0.2 * e])
    return xs[keep]


def build_hull(p) -> tuple[trimesh.Trimesh, np.ndarray]:
    """The hull with deck and cockpit as one closed body (boat frame), and its face regions.

    Returns
    -------
    hull : trimesh.Trimesh
        Watertight, outward wound; u = x along the length, v around the girth.
    regions : (faces,) int
        :data:`BOTTOM`, :data:`STRIPE`, :data:`TOPSIDES`, :data:`DECK`, :data:`TRANSOM`.
    """
    L = p.length
    lift = keel_bottom_depth(p)
    xs = stations(p)
    rings, n_side = [], sum(_BANDS)
    for x in xs[:-1]:
        z, y = _section(p, x)
        b, ys = z[-1], y[-1]
        dz, dy = _deck_columns(p, x, b, ys)
        star = np.stack([np.full_like(z, x), y, z], 1)
        deck = np.stack([np.full_like(dz, x), dy, dz], 1)
        port = star[1:][::-1] * [1.0, 1.0, -1.0]
        rings.append(np.concatenate([star, deck, port]))
    rings = np.stack(rings)
    n_st, ring = rings.shape[:2]
    n_deck = ring - 1 - 2 * n_side
    tip = np.array([0.5 * L, float(sheer_height(p, 0.5 * L)), 0.0])
    verts = [rings.reshape(-1, 3), tip[None]]
    tip_id = n_st * ring
    idx = np.arange(n_st * ring).reshape(n_st, ring)
    nxt = np.roll(idx, -1, axis=1)

    # Region of the edge from ring point j to j+1 (starboard keel → sheer → deck → port).
    j = np.arange(ring)
    q = np.where(j <= n_side, j, np.where(j < n_side + n_deck + 1, -1, ring - j))
    q_next = np.roll(q, -1)
    low = np.minimum(np.where(q < 0, 10**6, q), np.where(q_next < 0, 10**6, q_next))
    edge_region = np.where(low < _BANDS[0], BOTTOM,
                           np.where(low < _BANDS[0] + _BANDS[1], STRIPE,
                                    np.where(low < n_side, TOPSIDES, DECK)))
    edge_region = np.where((q < 0) | (q_next < 0), DECK, edge_region)

    a, b_, c, d = idx[:-1], nxt[:-1], nxt[1:], idx[1:]
    faces = [np.stack([a, b_, c], -1).reshape(-1, 3), np.stack([a, c, d], -1).reshape(-1, 3)]
    regions = [np.tile(edge_region, n_st - 1), np.tile(edge_region, n_st - 1)]
    # Bow: the last ring closes on the stem head.
    faces.append(np.stack([idx[-1], nxt[-1], np.full(ring, tip_id)], 1))
    regions.append(edge_region)
    # Transom: a fan to the centre of the stern ring.
    centre = rings[0].mean(axis=0)
    centre_id = tip_id + 1
    verts.append(centre[None])
    faces.append(np.stack([np.full(ring, centre_id), nxt[0], idx[0]], 1))
    regions.append(np.full(ring, TRANSOM))
    verts = np.concatenate(verts)
    faces = np.concatenate(faces).astype(np.int64)
    regions = np.concatenate(regions)
    if rig.signed_volume(verts, faces) < 0.0:
        faces = faces[:, ::-1]
    verts[:, 1] += lift
    # UV: u along the length; v around the girth (0.5 on the keel line, 0/1 at the sheers).
    u = (verts[:, 0] + 0.5 * L) / L
    v = np.full(len(verts), 0.5)
    girth = np.zeros(ring)
    girth[1:n_side + 1] = np.arange(1, n_side + 1) / n_side
    girth[n_side + 1:n_side + 1 + n_deck] = np.linspace(1.0, -1.0, n_deck + 2)[1:-1]
    girth[n_side + 1 + n_deck:] = -np.arange(n_side, 0, -1) / n_side
    v[:n_st * ring] = 0.5 + 0.5 * np.tile(girth, n_st)
    uv = np.stack([u, v], 1)
    normals = trimesh.Trimesh(vertices=verts, faces=faces, process=False).vertex_normals
    mesh = make_mesh(verts, faces, normals, uv, {"uv_size_m": [float(L), float(p.beam)]})
    _check_closed(mesh, "hull")
    return mesh, regions


def bottom_height(p, x, z):
    """Height of the hull's bottom near the centre line [m, design frame] (tangent at the keel)."""
    return keel_line(p, x) + np.abs(z) * np.tan(np.radians(deadrise_deg(p, x)))


def _naca_ring(points: int = 16, thickness: float = 0.12) -> np.ndarray:
    """Closed NACA 00xx section, chord 1 along +x from the leading edge: (2·points, 2) (x, z)."""
    beta = np.linspace(0.0, math.pi, points + 1)
    xc = 0.5 * (1.0 - np.cos(beta))
    yt = 5.0 * thickness * (0.2969 * np.sqrt(xc) - 0.1260 * xc - 0.3516 * xc**2
                            + 0.2843 * xc**3 - 0.1036 * xc**4)
    upper = np.stack([xc, yt], 1)[::-1]          # TE → LE
    lower = np.stack([xc, -yt], 1)[1:-1]         # LE → TE (ends shared)
    return np.concatenate([upper, lower])


def _appendage(p, x_le: float, root: float, tip: float, depth_below: float, sweep_deg: float,
               thickness: float, name: str) -> tuple[trimesh.Trimesh, float]:
    """A foil under the hull: root inside the bottom, tip ``depth_below`` under the DWL.

    The chord runs aft from the leading edge (the section is mirrored in x).
    Returns the mesh (boat frame) and the volume of its root inside the hull
    [m³] (the root's section area × the embedding depth), which buoyancy subtracts.
    """
    L = p.length
    section = _naca_ring(thickness=thickness)
    sigma = np.linspace(0.0, 1.0, 9)
    embed = ROOT_EMBED * L
    rings = []
    for s in sigma:
        chord = root + (tip - root) * s
        le = x_le - s * (depth_below) * math.tan(math.radians(sweep_deg))
        x = le - section[:, 0] * chord
        z = section[:, 1] * chord
        y_root = bottom_height(p, x, z) + embed
        y = (1.0 - s) * y_root + s * (-depth_below)
        rings.append(np.stack([x, y, z], 1))
    rings = np.stack(rings)
    verts, faces, uv = rig.loft(rings)
    verts[:, 1] += keel_bottom_depth(p)
    mesh = rig.mesh_from([(verts, faces, uv)], {})
    _check_closed(mesh, name)
    ring2 = rings[0][:, [0, 2]]
    area = 0.5 * abs(float(np.sum(ring2[:, 0] * np.roll(ring2[:, 1], -1)
                                  - np.roll(ring2[:, 0], -1) * ring2[:, 1])))
    return mesh, area * embed


def build_keel(p) -> tuple[trimesh.Trimesh, float]:
    """The fin keel: NACA section, swept, its tip at the boat frame's y = 0."""
    k, L = KEEL, p.length
    return _appendage(p, k["x_le"] * L, k["root"] * L, k["tip"] * L, keel_bottom_depth(p),
                      k["sweep_deg"], k["thickness"], "keel")


def build_rudder(p) -> tuple[trimesh.Trimesh, float]:
    """The spade rudder, :data:`RUDDER` × the keel's depth under the canoe body."""
    r, L = RUDDER, p.length
    depth = p.draft + r["depth"] * p.keel_depth
    return _appendage(p, r["x_le"] * L, r["root"] * L, r["tip"] * L, depth, r["sweep_deg"],
                      r["thickness"], "rudder")


def _roof_range(p) -> tuple[float, float]:
    L = p.length
    start = -0.5 * L + COCKPIT[1] * L + 0.002 * L  # clear of the cockpit's front wall
    return start, start + COACHROOF_LENGTH * L


def build_coachroof(p) -> tuple[trimesh.Trimesh, np.ndarray]:
    """The coachroof: a cambered cabin top with sloping sides and a raked front, and windows.

    Its sides stand on the cockpit's side lines (× :data:`COCKPIT_WIDTH` of the
    local half-breadth); its bottom is sunk into the deck (hidden).
    """
    L = p.length
    r0, r1 = _roof_range(p)
    height = COACHROOF_HEIGHT * L
    front = 0.25 * (r1 - r0)
    w0, w1 = WINDOWS[0]
    xs = np.unique(np.concatenate([np.linspace(r0, r1 - front, 6),
                                   r1 - front + front * np.linspace(0, 1, 7)[1:] ** 0.7,
                                   [r0 + w0 * (r1 - r0), r0 + w1 * (r1 - r0)]]))
    slope = math.tan(math.radians(COACHROOF_SLOPE_DEG))
    rings, lift = [], keel_bottom_depth(p)
    band = WINDOWS[1]
    for x in xs:
        b = float(half_breadth(p, x))
        ys = float(sheer_height(p, x))
        w = COCKPIT_WIDTH * b
        t = max(0.0, (x - (r1 - front)) / front)
        h = height * (1.0 - 0.85 * t**1.5)
        base = ys - 0.01 * L
        deck_top = ys + DECK_CAMBER * p.beam * (b / (0.5 * p.beam)) * (1 - COCKPIT_WIDTH**2)
        side = [(w + (deck_top - y) * slope, y) for y in
                (base, deck_top, deck_top + band[0] * h, deck_top + band[1] * h, deck_top + h)]
        wt = side[-1][0]
        top = [(wt * f, deck_top + h + 0.02 * L * (1 - f**2)) for f in (0.6, 0.0, -0.6)]
        pts = side + top + [(-z, y) for z, y in side[::-1]]
        rings.append(np.array([[x, y, z] for z, y in pts]))
    rings = np.stack(rings)
    verts, faces, uv = rig.loft(rings)
    verts[:, 1] += lift
    m = rings.shape[1]
    # Window faces: the side strips between side points 2 and 3 (and their port mirrors).
    n_faces_side = (len(xs) - 1) * m
    j = np.tile(np.arange(m), len(xs) - 1)
    i = np.repeat(np.arange(len(xs) - 1), m)
    xm = 0.5 * (xs[i] + xs[i + 1])
    strip = (j == 2) | (j == m - 4)
    in_x = (xm > r0 + w0 * (r1 - r0)) & (xm < r0 + w1 * (r1 - r0))
    side_region = np.where(strip & in_x, WINDOW, ROOF)
    regions = np.concatenate([side_region, side_region, np.full(len(faces) - 2 * n_faces_side,
                                                                ROOF)])
    mesh = rig.mesh_from([(verts, faces, uv)], {})
    _check_closed(mesh, "coachroof")
    return mesh, regions


# --------------------------------------------------------------------------
# Rig

@dataclass(frozen=True)
class RigPoints:
    """Key points of the rig in the boat frame [m] (see ``docs/sloop.md``)."""

    mast_foot: np.ndarray
    masthead: np.ndarray
    hounds: np.ndarray
    spreader_root: np.ndarray
    spreader_tip: np.ndarray       # starboard; port mirrors z
    chainplate: np.ndarray         # starboard
    stem_head: np.ndarray
    stern_head: np.ndarray
    gooseneck: np.ndarray
    mast_radius: tuple


def rig_points(p) -> RigPoints:
    """Where the spars and wires go, from the lines and the :data:`MAST` fractions."""
    L, lift = p.length, keel_bottom_depth(p)
    xm = MAST["x"] * L
    deck = float(sheer_height(p, xm)) + DECK_CAMBER * p.beam * float(half_breadth(p, xm)) / (
        0.5 * p.beam) + lift
    height = MAST["height"] * L
    spread_y = deck + SPREADERS * height
    sweep = math.tan(math.radians(SPREADER_SWEEP_DEG)) * SPREADER_SPAN * p.beam
    x_chain = xm - 0.02 * L
    chain_y = float(sheer_height(p, x_chain)) + lift
    x_stem = 0.5 * L - 0.01 * L
    x_stern = -0.5 * L + 0.01 * L
    return RigPoints(
        mast_foot=np.array([xm, deck - 0.01 * L, 0.0]),
        masthead=np.array([xm, deck + height, 0.0]),
        hounds=np.array([xm, deck + HOUNDS * height, 0.0]),
        spreader_root=np.array([xm, spread_y, 0.0]),
        spreader_tip=np.array([xm - sweep, spread_y, SPREADER_SPAN * p.beam]),
        chainplate=np.array([x_chain, chain_y, 0.92 * float(half_breadth(p, x_chain))]),
        stem_head=np.array([x_stem, float(sheer_height(p, x_stem)) + lift + 0.004 * L, 0.0]),
        stern_head=np.array([x_stern, float(sheer_height(p, x_stern)) + lift + 0.004 * L, 0.0]),
        gooseneck=np.array([xm - MAST["fore_aft"] * L, deck + BOOM["height"] * L, 0.0]),
        mast_radius=(MAST["fore_aft"] * L, MAST["athwart"] * L),
    )


def build_mast(p, pts: RigPoints) -> trimesh.Trimesh:
    """Mast (elliptic section, long axis fore and aft) and the spreaders."""
    L = p.length
    a, b = pts.mast_radius
    pieces = [rig.tube(pts.mast_foot, pts.masthead, a, b, sides=16)]
    for side in (1.0, -1.0):
        tip = pts.spreader_tip * [1.0, 1.0, side]
        pieces.append(rig.tube(pts.spreader_root, tip, 0.0025 * L, 0.0012 * L, sides=10))
    mesh = rig.mesh_from(pieces, {"height_m": float(pts.masthead[1] - pts.mast_foot[1])})
    _check_closed(mesh, "mast")
    return mesh


def build_boom(p, pts: RigPoints, angle_deg: float) -> trimesh.Trimesh:
    """The boom from the gooseneck along the trimmed chord (+ a little past the clew)."""
    L = p.length
    chord, _ = rig.trim_frame(angle_deg)
    start = pts.gooseneck
    end = start + chord[0] * (BOOM["length"] + 0.015) * L
    mesh = rig.mesh_from([rig.tube(start, end, BOOM["vertical"] * L, BOOM["athwart"] * L,
                                   sides=12, hint=(0.0, 1.0, 0.0))],
                         {"boom_angle_deg": float(angle_deg)})
    _check_closed(mesh, "boom")
    return mesh


def _wire_pieces(p, a, b) -> int:
    """Number of pieces a wire from ``a`` to ``b`` is cut into (:data:`WIRE_PIECE`)."""
    return max(1, math.ceil(float(np.linalg.norm(np.subtract(b, a))) / (WIRE_PIECE * p.length)))


def build_rigging(p, pts: RigPoints) -> trimesh.Trimesh:
    """Forestay, backstay, cap shrouds over the spreaders and lower shrouds, as thin tubes."""
    r = WIRE_RADIUS * p.length
    wires = [(pts.stem_head, pts.hounds), (pts.stern_head, pts.masthead)]
    for side in (1.0, -1.0):
        flip = np.array([1.0, 1.0, side])
        tip, chain = pts.spreader_tip * flip, pts.chainplate * flip
        wires += [(pts.hounds, tip), (tip, chain), (pts.spreader_root, chain)]
    # Pieces of at most WIRE_PIECE × L: short boxes for the BVH (benchmarks/bench_sloop.py).
    mesh = rig.mesh_from([rig.tube(a, b, r, sides=6, segments=_wire_pieces(p, a, b)) for a, b in wires],
                         {"wire_radius_m": float(r), "wires": len(wires)})
    _check_closed(mesh, "rigging")
    return mesh


def jib_angle_deg(boom_angle_deg: float) -> float:
    """The jib's trim angle [deg] for a boom angle: a + b·|boom|, at most c (:data:`JIB`)."""
    a, b, c = JIB["sheet"]
    if boom_angle_deg == 0.0:
        return 0.0
    return math.copysign(min(a + b * abs(boom_angle_deg), c), boom_angle_deg)


def build_mainsail(p, pts: RigPoints, angle_deg: float) -> trimesh.Trimesh:
    """The mainsail: luff on the mast's aft face, foot along the boom, a little roach.

    Chord at height η (0 foot, 1 head): E·(1 − η) + head·η + 4·roach·η(1 − η);
    twisted open by :data:`MAIN` ``twist_deg`` at the head.
    """
    L = p.length
    m = MAIN
    tack = pts.gooseneck + [0.0, 0.004 * L, 0.0]
    head = np.array([tack[0], pts.masthead[1] - m["head_drop"] * L, 0.0])
    eta = np.linspace(0.0, 1.0, _SAIL_ROWS + 1)
    luff = tack + eta[:, None] * (head - tack)
    foot = BOOM["length"] * L
    roach = m["roach"] * foot
    chords = foot * (1 - eta) + m["head"] * L * eta + 4.0 * roach * eta * (1 - eta)
    side = 1.0 if angle_deg >= 0.0 else -1.0
    trim = angle_deg + side * m["twist_deg"] * eta
    camber = SAIL_CAMBER if angle_deg != 0.0 else LUFFING_CAMBER
    luff_len = float(np.linalg.norm(head - tack))
    return rig.sail_sheet(luff, chords, trim, camber=camber, position=MAIN_DRAFT_POSITION,
                          metadata={"luff_m": luff_len, "foot_m": float(foot),
                                    "roach_m": float(roach), "head_m": float(m["head"] * L),
                                    "trim_deg": float(angle_deg)})


def build_jib(p, pts: RigPoints, boom_angle_deg: float) -> trimesh.Trimesh:
    """The jib: luff along the forestay from the tack to :data:`JIB` ``head`` of its length."""
    L = p.length
    stay = pts.hounds - pts.stem_head
    t0 = JIB["tack"] * L / stay[1]
    tack = pts.stem_head + t0 * stay
    head = pts.stem_head + JIB["head"] * stay
    eta = np.linspace(0.0, 1.0, _SAIL_ROWS + 1)
    luff = tack + eta[:, None] * (head - tack)
    j_base = pts.stem_head[0] - pts.mast_foot[0]
    foot = JIB["foot"] * j_base
    chords = foot * (1 - eta) + 0.004 * L * eta
    angle = jib_angle_deg(boom_angle_deg)
    side = 1.0 if angle >= 0.0 else -1.0
    trim = angle + side * JIB["twist_deg"] * eta
    camber = SAIL_CAMBER if angle != 0.0 else LUFFING_CAMBER
    return rig.sail_sheet(luff, chords, trim, camber=camber, position=JIB_DRAFT_POSITION,
                          metadata={"luff_m": float(np.linalg.norm(head - tack)),
                                    "foot_m": float(foot), "trim_deg": float(angle)})


# --------------------------------------------------------------------------
# Assembly and buoyancy

def shape_only(p):
    """``p`` with its colours at their defaults: the sloop's meshes and hydrostatics do not depend
    on them, so boats that differ in colour only share one cache entry."""
    import dataclasses

    if not dataclasses.is_dataclass(p):
        return p
    defaults = {f.name: f.default for f in dataclasses.fields(p)
                if f.name.endswith("_color") and f.default is not dataclasses.MISSING}
    return dataclasses.replace(p, **defaults) if defaults else p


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
    _FIXED_CREASES.clear()
    _FIXED_WELDS.clear()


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
    target = mass_kg / water_density
    lo, hi = 0.0, top
    while hi - lo > 1e-9:
        mid = 0.5 * (lo + hi)
        if displaced_volume(p, mid) < target:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def most_mass(p, water_density: float = SEA_WATER_DENSITY) -> float:
    """The largest mass [kg] the sloop floats (water at the sheer's lowest point; cached per shape)."""
    return _most_mass(shape_only(p), water_density)


@functools.lru_cache(maxsize=64)
def _most_mass(p, water_density: float = SEA_WATER_DENSITY) -> float:
    top = float(np.min(sheer_height(p, stations(p)))) + keel_bottom_depth(p)
    return water_density * displaced_volume(p, top)


# --------------------------------------------------------------------------
# Render shapes: crease-aware normals, regions grouped by finish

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


def _render_piece(meshes: SloopMeshes, part: str, region, fans: dict) -> trimesh.Trimesh:
    """One piece of a render shape: the part (its faces of ``region``) with crease normals."""
    mesh = getattr(meshes, part)
    faces = None if region is None else np.flatnonzero(meshes.regions[part] == region)
    key = _fixed_key(mesh, part, region)
    if key is not None:  # in the boat frame, not moving with the boom: the same every time
        return _cached(_FIXED_CREASES, key, lambda: crease_normals(mesh, faces))
    if meshes.placed_from is not None:
        source, rot = meshes.placed_from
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


def render_shapes(meshes: SloopMeshes) -> dict[str, trimesh.Trimesh]:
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
