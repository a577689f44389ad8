"""The flat module paths of before the layout of SPEC §21, still importable.

``oceanboat`` was 40 flat modules; they now live in subpackages by concept
(:mod:`oceanboat.scene`, :mod:`oceanboat.sky`, :mod:`oceanboat.sea`,
:mod:`oceanboat.boat`, :mod:`oceanboat.rendering`, :mod:`oceanboat.jobs`). The
paths the docs, the SPEC and the issues name (``oceanboat.noise.hash_noise``,
``oceanboat.sun``, ``oceanboat.mitsuba_scene``, …) keep working through one
table, :data:`ALIASES`: a finder on :data:`sys.meta_path` answers an old name by
importing the new module (on first use only) and registering that very module
under the old name too, so ``import oceanboat.noise`` and
``from oceanboat.sea.noise import hash_noise`` see one module object (one set of
globals: patching either patches both). Pickles name the new paths.

The four old modules whose names are now packages (``oceanboat.scene``,
``oceanboat.sky``, ``oceanboat.rendering``, ``oceanboat.boat``) need no alias:
each package hands out its main module's names (:func:`forward`).
"""

from __future__ import annotations

import importlib
import importlib.machinery
import os
import sys

#: Old module path → new module path.
ALIASES: dict[str, str] = {
    # the scene model: parameters, validation, messages, errors, the world frame
    "oceanboat.params": "oceanboat.scene.params",
    "oceanboat.errors": "oceanboat.scene.errors",
    "oceanboat.i18n": "oceanboat.scene.i18n",
    "oceanboat.frame": "oceanboat.scene.frame",
    "oceanboat.starter": "oceanboat.scene.starter",
    # the sky: sun, atmosphere, twilight, the baked environment
    "oceanboat.sun": "oceanboat.sky.sun",
    "oceanboat.atmosphere": "oceanboat.sky.atmosphere",
    "oceanboat.twilight": "oceanboat.sky.twilight",
    "oceanboat.sky_bake": "oceanboat.sky.bake",
    # the sea: the noise water next to the spectral sea
    "oceanboat.noise": "oceanboat.sea.noise",
    "oceanboat.water": "oceanboat.sea.water",
    "oceanboat.sea_mesh": "oceanboat.sea.flat_mesh",
    # the boat: geometry, motion, pose, camera mounts, materials
    "oceanboat.hull": "oceanboat.boat.hull",
    "oceanboat.sloop": "oceanboat.boat.sloop",
    "oceanboat.rig": "oceanboat.boat.rig",
    "oceanboat.scene_boat": "oceanboat.boat.scene_boat",
    "oceanboat.mesh_boat": "oceanboat.boat.mesh_boat",
    "oceanboat.pose": "oceanboat.boat.pose",
    "oceanboat.mount": "oceanboat.boat.mount",
    "oceanboat.wind": "oceanboat.boat.wind",
    "oceanboat.materials": "oceanboat.boat.materials",
    "oceanboat.textures": "oceanboat.boat.textures",
    # rendering: the Mitsuba translation, the renderer and what it writes
    "oceanboat.mitsuba_scene": "oceanboat.rendering.mitsuba_scene",
    "oceanboat.sampling": "oceanboat.rendering.sampling",
    "oceanboat.outputs": "oceanboat.rendering.outputs",
    "oceanboat.film": "oceanboat.rendering.film",
    "oceanboat.memory": "oceanboat.rendering.memory",
    "oceanboat.jit_buffers": "oceanboat.rendering.jit_buffers",
    "oceanboat.progress": "oceanboat.rendering.progress",
    "oceanboat.runtime": "oceanboat.rendering.runtime",
    "oceanboat.llvm": "oceanboat.rendering.llvm",
    "oceanboat.annotations": "oceanboat.rendering.annotations",
    # jobs: many renders, and what is made of them
    "oceanboat.animation": "oceanboat.jobs.animation",
    "oceanboat.frames": "oceanboat.jobs.frames",
    "oceanboat.video": "oceanboat.jobs.video",
    "oceanboat.cluster": "oceanboat.jobs.cluster",
    "oceanboat.datasets": "oceanboat.jobs.datasets",
    "oceanboat.vary": "oceanboat.jobs.vary",
    "oceanboat.comparison": "oceanboat.jobs.comparison",
    "oceanboat.report": "oceanboat.jobs.report",
    "oceanboat.export": "oceanboat.jobs.export",
    "oceanboat.bench": "oceanboat.jobs.bench",
    "oceanboat.cleanup": "oceanboat.jobs.cleanup",
}


class _AliasLoader:
    """Hands out the new module itself: nothing is executed twice. (Not an ``importlib.abc``
    class: importing ``importlib.abc`` would cost ``oceanboat --help`` a tenth of its time.)"""

    def __init__(self, target: str):
        self.target = target

    def create_module(self, spec):
        return importlib.import_module(self.target)

    def exec_module(self, module) -> None:
        pass


class AliasFinder:
    """Finds the old names of :data:`ALIASES`, and nothing else."""

    @classmethod
    def find_spec(cls, fullname, path=None, target=None):
        new = ALIASES.get(fullname)
        if new is None:
            return None
        return importlib.machinery.ModuleSpec(fullname, _AliasLoader(new))


def install() -> None:
    """Put the finder first on :data:`sys.meta_path` (once): before the path finders, which
    must not find an old file left in another checkout."""
    if AliasFinder not in sys.meta_path:
        sys.meta_path.insert(0, AliasFinder)


def forward(package: str, module: str):
    """A package's ``__getattr__`` (PEP 562) that hands out the names of its main module.

    ``oceanboat.scene`` was a module before it was a package: its names
    (``Scene``, ``default_scene``, …) are those of :mod:`oceanboat.scene.model`,
    imported on first use so that importing a light sibling (``errors``)
    imports no more than it. A name that is a submodule of the package stays
    the submodule.
    """
    folder = os.path.dirname(sys.modules[package].__file__)

    def __getattr__(name: str):
        here = os.path.join(folder, name)
        if os.path.isfile(f"{here}.py") or os.path.isfile(os.path.join(here, "__init__.py")):
            return importlib.import_module(f"{package}.{name}")
        if name.startswith("__"):
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        try:
            return getattr(importlib.import_module(module), name)
        except AttributeError:
            raise AttributeError(f"module {package!r} has no attribute {name!r}") from None

    return __getattr__
