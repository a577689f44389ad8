"""The shipped scenes: valid, distinct, and each renders a finite picture with the boat in it."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from oceanboat.rendering.renderer import Renderer
from oceanboat.scene.model import apply_overrides, default_scene, load_scene

SCENES = sorted((Path(__file__).resolve().parents[1] / "scenes").glob("*.toml"))
SMALL = {"render.width": 64, "render.height": 36, "render.spp": 4, "render.aovs": True}


def test_default_toml_is_the_built_in_default():
    loaded = load_scene(SCENES[0].parent / "default.toml")
    assert loaded.to_dict() == default_scene().to_dict()


def test_scenes_are_distinct():
    dicts = [load_scene(path).to_dict() for path in SCENES]
    assert len(dicts) >= 3
    assert all(a != b for i, a in enumerate(dicts) for b in dicts[i + 1:])


@pytest.mark.parametrize("path", SCENES, ids=[p.stem for p in SCENES])
@pytest.mark.parametrize("integrator", ["whitted", "path"])
def test_scene_renders_a_finite_picture_with_the_boat(mi, path, integrator):
    scene = apply_overrides(load_scene(path), {**SMALL, "render.integrator": integrator})
    result = Renderer(scene).render()
    assert result.nonfinite_pixels == 0
    assert np.isfinite(result.image).all() and result.image.min() >= 0.0
    # Not a blank frame; relative, since a twilight scene is legitimately dim.
    assert result.image.std() > 0.05 * result.image.mean() > 0.0
    boat = result.layers["boat.Y"]
    assert 0.005 < boat.mean() < 0.6  # the boat is in the picture, not filling it
