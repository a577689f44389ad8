"""The default scene still renders as its committed reference pictures (with tolerances).

After a change that is meant to alter the picture, regenerate them, look at
them, and commit them:

    .venv/bin/python -m pytest tests/test_references.py --regenerate-references
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from oceanboat.rendering.renderer import render
from oceanboat.scene.model import apply_overrides, default_scene

#: The original's models, as the first wave's default scene drew them (its pictures).
ORIGINAL = {"water.model": "noise", "water.noise_roughness": False, "boat.model": "seed",
            "sky.model": "constant", "render.view": "standard", "atmosphere.aerial_perspective": False,
            "camera.position": [-1.05, 2.5, 30.0]}
#: The renders: file name → overrides of the built-in default scene.
REFERENCES = {
    "default_whitted.png": {"render.integrator": "whitted"},
    "default_path.png": {"render.integrator": "path"},
    "original_whitted.png": {**ORIGINAL, "render.integrator": "whitted"},
    "original_path.png": {**ORIGINAL, "render.integrator": "path"},
}
#: Size and sampling of every reference render (small: they are committed).
SETTINGS = {"render.width": 128, "render.height": 72, "render.spp": 16, "render.seed": 7}
FOLDER = Path(__file__).resolve().parent / "references"
#: Mean absolute difference allowed, in 8-bit sRGB levels: same seed, but other
#: CPUs and LLVM versions may round a few float operations differently.
MEAN_LEVELS = 1.0
#: Share of pixels allowed to differ by more than 24 levels: a sun-glitter pixel
#: can flip between hit and miss on a rounding difference.
OUTLIER_SHARE = 0.005


@pytest.mark.parametrize("name", sorted(REFERENCES))
def test_default_scene_matches_its_reference(mi, name, request):
    scene = apply_overrides(default_scene(), {**SETTINGS, **REFERENCES[name]})
    result = render(scene)
    if request.config.getoption("--regenerate-references"):
        result.save(FOLDER / name)
        pytest.skip(f"regenerated {name}: look at it, then commit it (never compared with itself)")
    picture = result.srgb().astype(float)
    with Image.open(FOLDER / name) as image:
        reference = np.asarray(image.convert("RGB"), dtype=float)
    assert picture.shape == reference.shape
    difference = np.abs(picture - reference)
    outliers = (difference.max(axis=-1) > 24).mean()
    if difference.mean() > MEAN_LEVELS or outliers > OUTLIER_SHARE:
        failures = FOLDER.parent / "failures"
        failures.mkdir(exist_ok=True)
        Image.fromarray(picture.astype(np.uint8)).save(failures / name)
    assert difference.mean() <= MEAN_LEVELS
    assert outliers <= OUTLIER_SHARE
