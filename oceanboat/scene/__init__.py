"""The scene: the parameter table, the scene model, its TOML, validation, messages and errors.

* :mod:`oceanboat.scene.params` — typed parameters (kind, unit, range, default);
* :mod:`oceanboat.scene.groups` — the parameter groups (``[render]``, ``[camera]``, …) as dataclasses;
* :mod:`oceanboat.scene.model` — :class:`Scene`, built from a dict or a file, overrides (it also
  hands out the names of groups, scene_file and validation);
* :mod:`oceanboat.scene.scene_file` — the TOML file read and written, its format version, ``--set``;
* :mod:`oceanboat.scene.validation` — the cross-field and file checks of a built scene;
* :mod:`oceanboat.scene.errors`, :mod:`oceanboat.scene.i18n` — errors and their messages (en, ru);
* :mod:`oceanboat.scene.frame` — the world frame (+x north, +y up, +z east);
* :mod:`oceanboat.scene.starter` — a commented starter scene file.

``oceanboat.scene`` was the model's module before it was this package, and
still hands out its names: ``from oceanboat.scene import Scene, default_scene``.
"""

from oceanboat._aliases import forward

__getattr__ = forward(__name__, "oceanboat.scene.model")
