"""The default scene still renders as its committed reference pictures (with tolerances).

Regenerate them with ``python tests/make_references.py`` after a change meant to
alter the picture, and look at them before committing.
"""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from make_references import FOLDER, REFERENCES, reference_scene
from oceanboat.render import render

#: Mean absolute difference allowed, in 8-bit sRGB levels: same seed, but other
#: CPUs and LLVM versions may round a few float operations differently.
MEAN_LEVELS = 2.0
#: Share of pixels allowed to differ by more than 24 levels: a sun-glitter pixel
#: can flip between hit and miss on a rounding difference.
OUTLIER_SHARE = 0.01


@pytest.mark.parametrize("name", sorted(REFERENCES))
def test_default_scene_matches_its_reference(mi, name, tmp_path):
    picture = render(reference_scene(name)).srgb().astype(float)
    with Image.open(FOLDER / name) as image:
        reference = np.asarray(image.convert("RGB"), dtype=float)
    assert picture.shape == reference.shape
    difference = np.abs(picture - reference)
    if difference.mean() > MEAN_LEVELS or (difference.max(axis=-1) > 24).mean() > OUTLIER_SHARE:
        failures = FOLDER.parent / "failures"
        failures.mkdir(exist_ok=True)
        Image.fromarray(picture.astype(np.uint8)).save(failures / name)
    assert difference.mean() <= MEAN_LEVELS
    assert (difference.max(axis=-1) > 24).mean() <= OUTLIER_SHARE
