"""No NaN or Inf pixel for any valid scene: random valid scenes, both integrators (SPEC §12)."""

from __future__ import annotations

import datetime as dt

import numpy as np
import pytest

from oceanboat.rendering.renderer import Renderer
from oceanboat.scene.errors import ParameterError
from oceanboat.scene.model import apply_overrides, default_scene, describe_parameters

#: Parameters drawn at random over their whole range (the rest keep their defaults).
DRAWN = ("camera.fov", "sun.latitude", "sun.longitude", "sun.rotation", "sun.intensity",
         "sky.brightness", "sky.ambient", "sky.turbidity", "wind.speed", "wind.direction",
         "water.ior", "water.octaves", "water.persistence", "water.frequency", "water.time",
         "boat.heading", "boat.length", "render.max_depth")
SCENES = 10


def _random_overrides(rng: np.random.Generator) -> dict:
    rows = {row["name"]: row for row in describe_parameters()}
    overrides: dict = {"render.width": 24, "render.height": 16, "render.spp": 2,
                       "render.seed": int(rng.integers(0, 1000))}
    for name in DRAWN:
        row = rows[name]
        low, high = row["low"], row["high"]
        if name == "water.frequency":  # log-uniform over its range
            overrides[name] = float(np.exp(rng.uniform(np.log(low), np.log(high))))
        elif row["kind"] == "int":
            overrides[name] = int(rng.integers(low, min(high, 12) + 1))
        else:
            overrides[name] = float(rng.uniform(low, high))
    overrides["boat.nose_length"] = overrides["boat.length"] * float(rng.uniform(0.05, 0.4))
    overrides["boat.width"] = overrides["boat.length"] * float(rng.uniform(0.1, 0.5))
    overrides["boat.board_height"] = overrides["boat.length"] * float(rng.uniform(0.05, 0.2))
    for name in ("mast_height", "sail_height", "sail_width"):
        overrides[f"boat.{name}"] = overrides["boat.length"] * float(rng.uniform(0.3, 0.8))
    overrides["boat.sail_height"] = min(overrides["boat.sail_height"], overrides["boat.mast_height"])
    # A mass the hull floats: a fraction of its bounding box full of sea water.
    box = overrides["boat.length"] * overrides["boat.width"] * overrides["boat.board_height"]
    overrides["boat.mass"] = 1025.0 * box * float(rng.uniform(0.02, 0.2))
    height = float(10 ** rng.uniform(-0.5, 4))  # 0.3 m to 10 km above the sea
    overrides["camera.position"] = [float(rng.uniform(-200, 200)), height,
                                    float(rng.uniform(-200, 200))]
    overrides["camera.direction"] = [float(rng.normal()), float(rng.uniform(-1, 0.3)),
                                     float(rng.normal())]
    day = dt.datetime(2024, 1, 1, tzinfo=dt.UTC) + dt.timedelta(
        minutes=float(rng.uniform(0, 366 * 24 * 60)))
    overrides["sun.datetime"] = day
    return overrides


@pytest.mark.parametrize("index", range(SCENES))
def test_random_valid_scene_renders_finite_pixels(mi, index):
    rng = np.random.default_rng(1000 + index)
    scene = None
    while scene is None:  # redraw the rare combination the boat's constraints refuse
        try:
            scene = apply_overrides(default_scene(), _random_overrides(rng))
        except ParameterError:
            scene = None
    for integrator in ("whitted", "path"):
        result = Renderer(scene.replace("render.integrator", integrator)).render()
        assert result.nonfinite_pixels == 0, (integrator, scene.to_dict())
        assert np.isfinite(result.image).all() and result.image.min() >= 0.0
