"""Regenerate the hull (wooden planks) and sail (canvas) textures in this folder.

    python scenes/textures/make_textures.py [OUTPUT_DIR]

Writes hull_planks.bmp/.png and sail_canvas.bmp/.png (128x128 RGB; the BMPs
have the plain 40-byte header, as Pillow writes them). Deterministic (seed 1980).
"""
import sys
from pathlib import Path

import numpy as np
from PIL import Image

out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).resolve().parent
rng = np.random.default_rng(1980)
n = 128
y, x = np.mgrid[0:n, 0:n].astype(float)
# Planks: 8 horizontal planks, each with its own tone, wavy grain lines and butt joints.
plank = (y // 16).astype(int)
tone = rng.uniform(0.85, 1.1, size=8)[plank]
offset = rng.uniform(0, n, size=8)[plank]
grain = 0.5 + 0.5 * np.sin((y + 3 * np.sin((x + offset) / 11.0)) * 1.7 + offset)
grain = 0.85 + 0.15 * grain ** 3
seam = np.where((y % 16) < 1, 0.45, 1.0)
joint = np.where(((x + offset) % 96) < 1.2, 0.55, 1.0)
noise = rng.normal(1.0, 0.03, size=(n, n))
base = np.array([0.55, 0.33, 0.17])
wood = base[None, None, :] * (tone * grain * seam * joint * noise)[..., None]
wood = np.clip(wood * 255, 0, 255).astype(np.uint8)
Image.fromarray(wood, "RGB").save(out / "hull_planks.bmp")
Image.fromarray(wood, "RGB").save(out / "hull_planks.png")
# Canvas: a plain weave (alternating warp/weft threads) with faint seams every 32 texels.
warp = 0.5 + 0.5 * np.cos(np.pi * x / 2.0)
weft = 0.5 + 0.5 * np.cos(np.pi * y / 2.0)
checker = ((x // 2 + y // 2) % 2)
weave = 0.88 + 0.08 * np.where(checker > 0, warp, weft)
seams = np.where((y % 32) < 1.5, 0.8, 1.0)
noise = rng.normal(1.0, 0.02, size=(n, n))
cloth = np.array([0.93, 0.9, 0.82])[None, None, :] * (weave * seams * noise)[..., None]
cloth = np.clip(cloth * 255, 0, 255).astype(np.uint8)
Image.fromarray(cloth, "RGB").save(out / "sail_canvas.png")
Image.fromarray(cloth, "RGB").save(out / "sail_canvas.bmp")
