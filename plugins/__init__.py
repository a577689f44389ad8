"""oceanboat's Mitsuba plugins, installed as ``oceanboat.plugins``.

Call :func:`register` after ``mi.set_variant(...)`` (or use
:func:`oceanboat.rendering.runtime.load_mitsuba`, which does both). It registers, for the
current variant:

* ``whitted`` — the Whitted ray-tracing integrator (:mod:`.whitted`);
* ``whitted_material`` — the original's CSurface material (:mod:`.whitted_material`);
* ``perlin_water`` — the bump-mapped water dielectric (:mod:`.perlin_water`);
* ``spectral_water`` — the spectral sea's rough, normal-mapped dielectric (:mod:`.spectral_water`).
* ``hazy_path`` — Mitsuba's path tracer with aerial perspective (:mod:`.hazy_path`).
* ``sailcloth`` — a thin sheet with diffuse reflection and transmission (:mod:`.sailcloth`).
* ``sky_map`` — the baked sky: ``envmap`` with a fine band at the horizon (:mod:`.sky_map`).

Registration is per variant and safe to call twice.
"""

from __future__ import annotations

import importlib

_PLUGIN_MODULES = ("whitted", "whitted_material", "perlin_water", "spectral_water",
                   "hazy_path", "sailcloth", "sky_map")
_registered: set[str] = set()


def register() -> None:
    """Register every oceanboat plugin with Mitsuba's current variant."""
    import mitsuba as mi

    variant = mi.variant()
    if variant is None or variant in _registered:
        return
    for name in _PLUGIN_MODULES:
        importlib.import_module(f"{__name__}.{name}").register()
    _registered.add(variant)
