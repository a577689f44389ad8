"""Rendering: the scene translated for Mitsuba, the renderer, and what it writes.

* :mod:`oceanboat.rendering.mitsuba_scene` — a scene as a Mitsuba scene dict;
* :mod:`oceanboat.rendering.renderer` — :func:`render` and :class:`Renderer`;
* :mod:`oceanboat.rendering.sampling`, :mod:`oceanboat.rendering.memory`,
  :mod:`oceanboat.rendering.jit_buffers` — samples, memory bounds, buffers for Dr.Jit;
* :mod:`oceanboat.rendering.film`, :mod:`oceanboat.rendering.outputs` — exposure, PNG and EXR;
* :mod:`oceanboat.rendering.annotations` — a picture's ground truth;
* :mod:`oceanboat.rendering.runtime`, :mod:`oceanboat.rendering.llvm` — loading Mitsuba;
* :mod:`oceanboat.rendering.progress` — progress bars.

``oceanboat.rendering`` was the renderer's module before it was this package,
and still hands out its names: ``from oceanboat.rendering import Renderer, render``.
"""

from oceanboat._aliases import forward

__getattr__ = forward(__name__, "oceanboat.rendering.renderer")
