"""The parameter table is the one source of truth (SPEC §20).

* every parameter states whether a loaded Renderer can change it in place;
* :meth:`Renderer.update` changes exactly the updatable ones, and the loaded
  scene is then the one a fresh Renderer builds (nothing silently dropped);
* a change of any other parameter is refused, naming it (``fixed_in_place``).
"""

from __future__ import annotations

import datetime as dt

import numpy as np
import pytest

from oceanboat.scene.errors import ParameterError
from oceanboat.scene.model import apply_overrides, default_scene, parameter_table

#: Small pictures: what is compared is the loaded scene's parameters, not pixels. The seed boat on
#: the noise water (stated: the default models are changing while the spectral sea is written).
SMALL = {"render.width": 16, "render.height": 9, "boat.model": "seed", "water.model": "noise"}

UPDATABLE = [name for name, spec, _ in parameter_table() if spec.updatable]
FIXED = [name for name, spec, _ in parameter_table() if not spec.updatable]


def _base():
    return apply_overrides(default_scene(), SMALL)


def _candidates(spec, default):
    """Other values the table allows, nearest the default first."""
    kind = spec.kind
    if kind == "bool":
        return [not default]
    if kind == "choice":
        return [c for c in spec.choices if c != default]
    if kind == "datetime":
        return [default + dt.timedelta(hours=1)]
    if kind in ("float", "int"):
        low, high = spec.low, spec.high
        start = default if default is not None else low
        values = [start + (high - start) * f for f in (0.01, 0.1, 0.5)]
        values += [start - (start - low) * f for f in (0.01, 0.1, 0.5)]
        if kind == "int":
            values = [round(v) for v in values]
        return [v for v in values if v != default]
    if kind in ("vector", "color"):
        base = default if default is not None else tuple([spec.low + 1.0] * spec.size)
        shift = 0.05 if kind == "color" else 0.5
        return [tuple(min(spec.high, c + shift) if i == 0 else c for i, c in enumerate(base)),
                tuple(max(spec.low, c - shift) if i == 0 else c for i, c in enumerate(base))]
    return []


def _changed(scene, name):
    """``scene`` with ``name`` set to another allowed value (None when none is accepted)."""
    spec = next(s for n, s, _ in parameter_table() if n == name)
    for value in _candidates(spec, scene.get(name)):
        try:
            changed = scene.replace(name, list(value) if isinstance(value, tuple) else value)
        except ParameterError:
            continue
        if changed != scene:
            return changed
    return None


def _array(value):
    if hasattr(value, "matrix"):
        value = value.matrix
    try:
        return np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        return None


def test_every_parameter_states_whether_it_is_updatable():
    unstated = [name for name, spec, _ in parameter_table() if spec.updatable is None]
    assert unstated == []


def test_update_derives_from_the_table_not_a_list():
    import inspect

    from oceanboat.rendering.renderer import Renderer

    source = inspect.getsource(Renderer.update)
    assert "boat.length" not in source and "fixed_changes" in source


@pytest.fixture(scope="module")
def loaded(mi):
    from oceanboat.rendering.renderer import Renderer

    return Renderer(_base())


@pytest.mark.parametrize("name", UPDATABLE)
def test_update_gives_the_scene_a_fresh_renderer_loads(mi, loaded, name):
    from oceanboat.rendering.renderer import Renderer

    base = _base()
    new = _changed(base, name)
    if new is None:
        pytest.skip(f"no other allowed value of {name} in the default scene")
    try:
        loaded.update(new)
        fresh = Renderer(new)
        for key in fresh.params.keys():
            want, got = _array(fresh.params[key]), _array(loaded.params[key])
            if want is None:
                continue
            assert got.shape == want.shape, key
            np.testing.assert_allclose(got, want, rtol=2e-5, atol=1e-6, err_msg=f"{name}: {key}")
    finally:
        loaded.update(base)


@pytest.mark.parametrize("name", FIXED)
def test_a_fixed_parameter_is_refused_by_name(mi, loaded, name):
    base = _base()
    new = _changed(base, name)
    if new is None:
        pytest.skip(f"no other allowed value of {name} in the default scene")
    with pytest.raises(ParameterError) as caught:
        loaded.update(new)
    assert caught.value.parameter == name
    assert caught.value.reason_key == "fixed_in_place"
    assert loaded.scene == base
