"""Every value the parameter table allows is accepted by every layer (SPEC §20), and
``validate`` refuses exactly what ``render`` would.

The table walk: for each parameter, its low, high and default value (each
choice, both booleans) set on the default scene. Where the scene refuses the
value, it must be for a relation to another key (the refusal names a bound
other than the table's own); where it accepts it, the Mitsuba scene dict
(meshes, BSDFs, lighting) must build without error.
"""

from __future__ import annotations

import dataclasses

import pytest

from oceanboat.scene.errors import ParameterError
from oceanboat.scene.model import Scene, apply_overrides, default_scene, parameter_table, scene_from_dict

SMALL = {"render.width": 16, "render.height": 9, "boat.model": "seed", "water.model": "noise"}
#: The seed boat on the noise water: the models whose keys most of the cases are about.
SEED_NOISE = {"boat": {"model": "seed"}, "water": {"model": "noise"}}
#: The spectral sea, small, for the keys only it reads.
SPECTRAL = {**SMALL, "water.model": "spectral", "water.resolution": 16, "water.cascades": 1}
#: Keys the spectral-sea engineers' modules read (their walk uses the spectral base).
SPECTRAL_KEYS = {"water.spectrum", "water.seed", "water.wave_age", "water.fetch", "water.depth",
                 "water.choppiness", "water.swell_height", "water.swell_period", "water.swell_direction",
                 "water.tile", "water.roughness", "water.foam", "water.foam_persistence", "water.wake"}
#: Heavy at the table's top (a 1024² FFT on 6 tiles): walked at the low end and the default only.
HEAVY_HIGH = {"water.resolution", "water.cascades", "render.width", "render.height", "render.spp"}


def _values(name, spec, default):
    if spec.kind == "bool":
        return [False, True]
    if spec.kind == "choice":
        return list(spec.choices)
    if spec.kind in ("path", "datetime"):
        return [default] if default is not None else []
    size = 3 if spec.kind == "color" else spec.size
    ends = [spec.low] if name in HEAVY_HIGH else [spec.low, spec.high]
    values = [[end] * size if spec.kind in ("vector", "color") else end for end in ends]
    if spec.kind == "int":
        values = [int(v) for v in values]
    return values + ([default] if default is not None else [])


CASES = [(name, value) for name, spec, default in parameter_table()
         for value in _values(name, spec, default)]


def _is_cross_field(error: ParameterError, spec) -> bool:
    """A refusal for a relation to another key, not for the value's own range."""
    if error.reason_key in ("number", "integer", "integer_range", "finite_number", "choice", "boolean"):
        return False
    if error.reason_key == "number_range":
        fields = error.fields
        return (str(fields.get("low")), str(fields.get("high"))) != (f"{spec.low:g}", f"{spec.high:g}")
    return True


@pytest.mark.parametrize(("name", "value"), CASES, ids=[f"{n}={v}" for n, v in CASES])
def test_every_allowed_value_is_accepted_by_every_layer(mi, name, value):
    from oceanboat.rendering import mitsuba_scene as ms

    spec = next(s for n, s, _ in parameter_table() if n == name)
    base = SPECTRAL if name in SPECTRAL_KEYS else SMALL
    if name in base:
        base = {k: v for k, v in base.items() if k != name}
    try:
        scene = apply_overrides(default_scene(), {**base, name: value})
    except ParameterError as error:
        assert error.parameter != name or _is_cross_field(error, spec), error.message()
        return
    ms.to_mitsuba_dict(scene, mi)
    ms.boat_export_meshes(scene)


# -- validate ≡ render ---------------------------------------------------------------------------

def _raw(scene: Scene, **groups) -> Scene:
    """``scene`` with group fields replaced, unchecked (as a buggy caller could build it)."""
    for group, changes in groups.items():
        scene = dataclasses.replace(scene, **{group: dataclasses.replace(getattr(scene, group), **changes)})
    return scene


def _files(tmp_path):
    polar = tmp_path / "garbage.csv"
    polar.write_text("this,is\nnot,a polar\n")
    texture = tmp_path / "notes.png"
    texture.write_text("not an image")
    return {"polar": str(polar), "texture": str(texture)}


VALIDATE_RENDER_CASES = {
    "nose_length_0": lambda f: {"boat": {"nose_length": 0.0}},
    "garbage_polar": lambda f: {"animation": {"polar": f["polar"]}},
    "non_image_texture": lambda f: {"boat": {"hull_texture": f["texture"]}},
    "width_1_fov_170": lambda f: {"render": {"width": 1, "height": 1}, "camera": {"fov": 170.0}},
    "straight_down": lambda f: {"camera": {"direction": (0.0, -1.0, 0.0)}},
    "straight_up": lambda f: {"camera": {"direction": (0.0, 1.0, 0.0)}},
    "persistence_0": lambda f: {"water": {"persistence": 0.0}},
    "mass_swamps_hull": lambda f: {"boat": {"mass": 1e7}},
    "blunt_long_boat": lambda f: {"boat": {"length": 200.0, "width": 50.0, "nose_length": 0.0}},
    "sail_higher_than_mast": lambda f: {"boat": {"sail_height": 8.0}},
    # A key of one model is not checked under the other, as the render does not read it.
    "sloop_ignores_seed_sizes": lambda f: {"boat": {"model": "sloop", "sail_height": 8.0}},
    "spectral_sea_ignores_persistence": lambda f: {"water": {"model": "spectral", "resolution": 16,
                                                             "cascades": 1, "persistence": 0.0}},
}


@pytest.mark.parametrize("case", list(VALIDATE_RENDER_CASES))
def test_validate_refuses_exactly_what_render_would(mi, tmp_path, case):
    from oceanboat.rendering.renderer import Renderer

    groups = VALIDATE_RENDER_CASES[case](_files(tmp_path))
    for group, fields in SEED_NOISE.items():
        groups[group] = {**fields, **groups.get(group, {})}
    groups.setdefault("render", {}).update({"width": groups["render"].get("width", 16),
                                            "height": groups["render"].get("height", 9), "spp": 1})
    raw = _raw(default_scene(), **groups)
    try:
        scene_from_dict(raw.to_dict())
        valid = True
    except ParameterError:
        valid = False
    try:
        result = Renderer(raw).render()
        rendered = result.nonfinite_pixels == 0
    except Exception:  # any refusal or failure of the render
        rendered = False
    assert valid == rendered, f"validate says {valid}, render says {rendered}"
