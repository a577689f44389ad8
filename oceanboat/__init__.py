"""oceanboat: realistic images and animations of the sea with a sailing boat, on Mitsuba 3.

Public names (importing them loads no Mitsuba; rendering does):

* scenes — :class:`Scene`, :func:`default_scene`, :func:`load_scene`,
  :func:`scene_from_dict`, :func:`save_scene`, :func:`describe_parameters`;
* rendering — :func:`render`, :class:`Renderer`, :class:`RenderResult`;
* animation — :func:`animate`;
* comparison and export — :func:`compare`, :func:`export_scene`;
* physics — :func:`sun_position`, :func:`boat_meshes`, :func:`boat_speed`, :func:`boat_pose`;
* errors — :class:`OceanboatError`, :class:`ParameterError`.

The package is laid out by concept (SPEC §21): :mod:`oceanboat.scene`,
:mod:`oceanboat.sky`, :mod:`oceanboat.sea`, :mod:`oceanboat.boat`,
:mod:`oceanboat.rendering`, :mod:`oceanboat.jobs` and the command, :mod:`oceanboat.cli`.

The world frame is +x north, +y up, +z east, in metres (:mod:`oceanboat.scene.frame`).

Example
-------
>>> import oceanboat
>>> scene = oceanboat.default_scene().replace("wind.speed", 10)
>>> picture = oceanboat.render(scene)          # doctest: +SKIP
>>> picture.save("windy.png")                  # doctest: +SKIP
"""

from importlib import import_module

from oceanboat import _aliases
from oceanboat._version import __version__
from oceanboat.rendering.llvm import prepare_environment

# The flat module paths of before SPEC §21 (``oceanboat.noise``, ``oceanboat.sun``, …)
# stay importable: one table, oceanboat._aliases.ALIASES.
_aliases.install()

# Dr.Jit picks its libLLVM as it is imported, and may pick one that aborts the
# process (LLVM 15); pointing it at a working one now lets `import mitsuba`
# come after `import oceanboat`. Only an environment variable is set; nothing
# else happens at import.
prepare_environment()

# Public name → module. Loaded on first use (PEP 562), so that `import oceanboat`
# and `oceanboat sun` stay fast and nothing heavy (trimesh, Mitsuba) loads early.
_PUBLIC = {
    "Scene": "oceanboat.scene.model", "default_scene": "oceanboat.scene.model",
    "load_scene": "oceanboat.scene.model", "scene_from_dict": "oceanboat.scene.model",
    "save_scene": "oceanboat.scene.model", "describe_parameters": "oceanboat.scene.model",
    "render": "oceanboat.rendering.renderer", "Renderer": "oceanboat.rendering.renderer",
    "RenderResult": "oceanboat.rendering.renderer", "animate": "oceanboat.jobs.animation",
    "compare": "oceanboat.jobs.comparison", "export_scene": "oceanboat.jobs.export",
    "dataset": "oceanboat.jobs.datasets",
    "sun_position": "oceanboat.sky.sun", "boat_meshes": "oceanboat.boat.meshes",
    "boat_speed": "oceanboat.boat.wind", "boat_pose": "oceanboat.boat.pose",
    "OceanboatError": "oceanboat.scene.errors",
    "ParameterError": "oceanboat.scene.errors",
}

__all__ = ["__version__", *_PUBLIC]


def __getattr__(name: str):
    if name == "scenes":  # the shipped scene files: usable after a plain `import oceanboat`
        return import_module("oceanboat.scenes")
    if name in _PUBLIC:
        return getattr(import_module(_PUBLIC[name]), name)
    if f"oceanboat.{name}" in _aliases.ALIASES:  # an old flat module: oceanboat.sun
        return import_module(f"oceanboat.{name}")
    raise AttributeError(f"module 'oceanboat' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(__all__)
