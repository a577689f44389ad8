"""The sloop's body: the lofted hull with deck and cockpit, fin keel, rudder and coachroof.

Each part is built in the boat frame of :mod:`oceanboat.boat.sloop` (metres, +x
bow, +y up, +z starboard, y = 0 the keel's lowest point) from the lines of
:mod:`oceanboat.boat.sloop_lines`, and checked closed there
(:func:`oceanboat.boat.sloop_lines.check_closed`). The hull and the coachroof
come with per-face region codes (:data:`BOTTOM` … :data:`TRANSOM`;
:data:`ROOF`, :data:`WINDOW`) that the render shapes group by finish.
"""

from __future__ import annotations

import math

import numpy as np
import trimesh

from oceanboat.boat import rig
from oceanboat.boat.hull import make_mesh
from oceanboat.boat.sloop_lines import (
    _BANDS,
    _COCKPIT_WALL,
    _DECK_ZETA,
    BILGE_ARMS,
    BOOT_STRIPE,
    BOOT_TOP,
    COACHROOF_HEIGHT,
    COACHROOF_LENGTH,
    COACHROOF_SLOPE_DEG,
    COCKPIT,
    COCKPIT_DEPTH,
    COCKPIT_WIDTH,
    DECK_CAMBER,
    KEEL,
    ROOT_EMBED,
    RUDDER,
    WINDOWS,
    bottom_height,
    check_closed,
    deadrise_deg,
    half_breadth,
    keel_bottom_depth,
    keel_line,
    sheer_height,
    stations,
)

# Face regions of the hull.
BOTTOM, STRIPE, TOPSIDES, DECK, TRANSOM = range(5)
REGION_NAMES = ("bottom", "stripe", "topsides", "deck", "transom")
# Face regions of the coachroof.
ROOF, WINDOW = 0, 1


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
    check_closed(mesh, "hull")
    return mesh, regions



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
    check_closed(mesh, name)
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
    check_closed(mesh, "coachroof")
    return mesh, regions

