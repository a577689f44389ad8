"""Build ``scenes/motor_vessel.glb``: a simple 12 m motor vessel, for ``boat.model = "mesh"``.

Run ``python scenes/make_motor_vessel.py`` (it writes next to itself). No downloaded
asset: a lofted, watertight hull, a deckhouse, a wheelhouse with windows, a mast and a
funnel, each a closed body, in glTF's axes (+Y up, +Z forward: the bow, +X port) and
metres; PBR materials with baseColorFactor, metallicFactor and roughnessFactor. The
hull's paint is a baseColorTexture (:func:`hull_paint`: navy topsides, a white sheer
stripe and boot-top, a red bottom) on UVs projected from the side.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import trimesh

from oceanboat.boat.rig import loft

LENGTH, BEAM, DEPTH = 12.0, 3.8, 2.0  # m: overall, at the sheer, keel to sheer amidships
SHEER_RISE = 0.5  # m: the sheer's rise at the bow
#: glTF materials (linear RGB base colour, metallic, roughness).
MATERIALS = {
    "hull": ((1.0, 1.0, 1.0), 0.0, 0.25),        # painted: the colours are hull_paint's
    "house": ((0.80, 0.80, 0.78), 0.0, 0.35),    # white superstructure
    "windows": ((0.01, 0.012, 0.015), 0.0, 0.05),  # dark glass
    "funnel": ((0.55, 0.05, 0.03), 0.0, 0.4),    # red
    "mast": ((0.75, 0.76, 0.78), 1.0, 0.3),      # aluminium
}


def hull_rings(stations: int = 40, points: int = 9) -> np.ndarray:
    """Cross-sections from the transom to the bow: keel, starboard side, deck, port side."""
    z = np.linspace(-LENGTH / 2, LENGTH / 2, stations)
    t = (z + LENGTH / 2) / LENGTH                          # 0 transom … 1 bow
    half = 0.5 * BEAM * np.where(t < 0.55, 0.92 + 0.08 * np.sin(np.pi * t / 1.1),
                                 np.cos(0.5 * np.pi * np.clip((t - 0.55) / 0.45, 0.0, 1.0)) ** 0.8)
    half = np.maximum(half, 0.01)
    keel = 0.35 * np.clip((t - 0.75) / 0.25, 0.0, 1.0) ** 1.5 * DEPTH  # the forefoot rises
    sheer = DEPTH + SHEER_RISE * t ** 2
    rings = []
    angles = np.linspace(0.0, 1.0, points)
    for k in range(stations):
        # One side, keel to sheer: a rounded V (deadrise) bottom and flared topsides.
        x = half[k] * np.sin(0.5 * np.pi * angles) ** 0.6
        y = keel[k] + (sheer[k] - keel[k]) * (1.0 - np.cos(0.5 * np.pi * angles) ** 1.4)
        side = np.stack([-x, y, np.full(points, z[k])], 1)  # starboard is −X in glTF
        other = side[::-1].copy()
        other[:, 0] *= -1.0
        rings.append(np.concatenate([side, other[1:-1]]))  # the deck: the edge sheer to sheer
    return np.asarray(rings)


#: The hull's paint by height above the keel [m]: (from, to, sRGB); navy gelcoat elsewhere.
PAINT = ((0.0, 0.72, (150, 30, 25)),     # red antifouling, below the waterline at 15 t
         (0.72, 0.84, (235, 235, 230)),  # white boot-top
         (1.50, 1.62, (235, 235, 230)))  # white sheer stripe
NAVY = (39, 63, 111)                     # sRGB of linear (0.02, 0.05, 0.16)
#: Rows of the paint texture (its top row at the sheer's highest point).
PAINT_ROWS = 64


def hull_paint() -> np.ndarray:
    """The hull's baseColorTexture: (PAINT_ROWS, 2, 3) uint8 sRGB, row 0 at the top."""
    top = DEPTH + SHEER_RISE
    y = top * (1.0 - (np.arange(PAINT_ROWS) + 0.5) / PAINT_ROWS)
    image = np.tile(np.array(NAVY, np.uint8), (PAINT_ROWS, 2, 1))
    for low, high, color in PAINT:
        image[(y >= low) & (y < high)] = color
    return image


def paint_uv(vertices: np.ndarray) -> np.ndarray:
    """UVs projected from the side, in trimesh's convention (v up): u along the length, v up."""
    return np.stack([vertices[:, 2] / LENGTH + 0.5, vertices[:, 1] / (DEPTH + SHEER_RISE)], 1)


def box(lo, hi) -> trimesh.Trimesh:
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    return trimesh.creation.box(extents=hi - lo, transform=trimesh.transformations.translation_matrix(
        (lo + hi) / 2))


def parts() -> dict[str, trimesh.Trimesh]:
    verts, faces, _ = loft(hull_rings())
    hull = trimesh.Trimesh(verts, faces, process=True)
    deck = DEPTH + SHEER_RISE * 0.3 ** 2
    house = box((-1.45, deck - 0.2, -3.6), (1.45, deck + 0.9, 1.6))
    wheel = box((-1.25, deck + 0.9, -1.2), (1.25, deck + 1.9, 1.3))
    windows = trimesh.util.concatenate([
        box((-1.1, deck + 1.3, 1.28), (1.1, deck + 1.75, 1.34)),      # front
        box((-1.28, deck + 1.3, -0.9), (-1.22, deck + 1.75, 1.0)),    # starboard
        box((1.22, deck + 1.3, -0.9), (1.28, deck + 1.75, 1.0)),      # port
        box((-1.48, deck + 0.35, -3.2), (-1.42, deck + 0.65, 1.2)),   # deckhouse, starboard
        box((1.42, deck + 0.35, -3.2), (1.48, deck + 0.65, 1.2))])    # deckhouse, port
    funnel = box((-0.35, deck + 0.9, -2.9), (0.35, deck + 2.0, -2.1))
    mast = trimesh.util.concatenate([box((-0.06, deck + 1.9, 0.0), (0.06, deck + 3.6, 0.12)),
                                     box((-0.7, deck + 3.0, 0.0), (0.7, deck + 3.08, 0.12))])
    return {"hull": hull, "house": trimesh.util.concatenate([house, wheel]), "windows": windows,
            "funnel": funnel, "mast": mast}


def build(path: Path) -> Path:
    scene = trimesh.Scene()
    from PIL import Image

    for name, mesh in parts().items():
        color, metallic, roughness = MATERIALS[name]
        paint = Image.fromarray(hull_paint()) if name == "hull" else None
        mesh.visual = trimesh.visual.TextureVisuals(
            uv=paint_uv(mesh.vertices) if name == "hull" else None,
            material=trimesh.visual.material.PBRMaterial(
                name=name, baseColorFactor=[*color, 1.0], metallicFactor=metallic,
                roughnessFactor=roughness, baseColorTexture=paint))
        scene.add_geometry(mesh, geom_name=name, node_name=name)
    path.write_bytes(scene.export(file_type="glb"))
    return path


if __name__ == "__main__":
    out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).with_name("motor_vessel.glb")
    sys.stdout.write(f"{build(out)}: {out.stat().st_size} bytes\n")
