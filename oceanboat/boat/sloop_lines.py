"""The sloop's lines: sheer, keel line, half-breadth and deadrise along the length.

The functions of x [m] from the middle of the length overall that the hull of
:mod:`oceanboat.boat.sloop_hull` is lofted through, in the *design* frame
(y = 0 at the design waterline, DWL), the fractions of the length they and the
deck layout are drawn with (``docs/sloop.md`` draws them), and the check every
closed part of the sloop passes where it is built (:data:`STRICT`).
Parameters ``p`` have the attributes of the scene's ``boat.sloop`` group
(:class:`oceanboat.scene.model.Sloop`), already checked.
"""

from __future__ import annotations

import numpy as np
import trimesh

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

# Mesh resolution of the hull.
_STATIONS = 64
_BANDS = (14, 2, 7)   # section points: bottom, boot stripe, topsides
_DECK_ZETA = (0.97, 0.88, 0.76, None, 0.45, 0.22, 0.0)  # × half-breadth; None: cockpit edge
_COCKPIT_WALL = 0.0025  # fore and aft walls of the cockpit: their run, × L


def check_closed(mesh: trimesh.Trimesh, name: str) -> None:
    """Under :data:`STRICT`: watertight, consistently wound, positive volume."""
    if not STRICT:
        return
    if not (mesh.is_watertight and mesh.is_winding_consistent and mesh.volume > 0.0):
        raise AssertionError(f"sloop {name}: watertight={mesh.is_watertight}, winding "
                             f"consistent={mesh.is_winding_consistent}, volume={mesh.volume}")



# --------------------------------------------------------------------------
# Lines (design frame: y = 0 at the DWL), functions of x [m] from the middle.

def _ramps(x, low, L):
    """(fore, aft): 0 at ``low`` [m] rising linearly to 1 at the bow (x = L/2) and at the stern (x = −L/2)."""
    fore = np.clip((x - low) / (0.5 * L - low), 0.0, 1.0)
    aft = np.clip((low - x) / (low + 0.5 * L), 0.0, 1.0)
    return fore, aft


def sheer_height(p, x):
    """Height of the sheer above the DWL [m] at x: ``freeboard`` at its lowest, +``sheer`` at the bow."""
    x = np.asarray(x, dtype=float)
    L = p.length
    fore, aft = _ramps(x, LOW_SHEER_X * L, L)
    return p.freeboard + p.sheer * (fore**2 + STERN_SHEER_FRACTION * aft**2)


def keel_line(p, x):
    """Height of the canoe body's centre line above the DWL [m] (negative below it).

    −``draft`` at its deepest point; aft it rises by ``rocker`` to the transom
    (a parabola); forward it rises as t^:data:`STEM_EXPONENT` to the stem head,
    where it meets the sheer (the bow's profile).
    """
    x = np.asarray(x, dtype=float)
    L = p.length
    fore, aft = _ramps(x, LOW_KEEL_X * L, L)
    head = sheer_height(p, 0.5 * L)
    return -p.draft + p.rocker * aft**2 + (p.draft + head) * fore**STEM_EXPONENT


def half_breadth(p, x):
    """Half-breadth of the sheer (deck edge) [m] at x: beam/2 at its widest, 0 at the stem."""
    x = np.asarray(x, dtype=float)
    L, half = p.length, 0.5 * p.beam
    fore, aft = _ramps(x, MAX_BEAM_X * L, L)
    return half * (1.0 - fore**2) * (1.0 - (1.0 - TRANSOM_FRACTION) * aft**2)


def deadrise_deg(p, x):
    """Deadrise of the bottom at the keel [deg] at x: ``deadrise`` amidships, a V forward."""
    x = np.asarray(x, dtype=float)
    L = p.length
    fore, aft = _ramps(x, LOW_KEEL_X * L, L)
    base = p.deadrise * (1.0 - (1.0 - STERN_DEADRISE_FRACTION) * aft)
    return base + (BOW_DEADRISE_DEG - base) * fore**2


def keel_bottom_depth(p) -> float:
    """Depth of the keel's lowest point below the DWL [m]: draft + keel_depth."""
    return float(p.draft + p.keel_depth)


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



def bottom_height(p, x, z):
    """Height of the hull's bottom near the centre line [m, design frame] (tangent at the keel)."""
    return keel_line(p, x) + np.abs(z) * np.tan(np.radians(deadrise_deg(p, x)))

