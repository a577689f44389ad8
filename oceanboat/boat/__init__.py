"""The boat: its geometry, its motion with the wind, its pose on the waves, its materials.

* :mod:`oceanboat.boat.meshes` — the original's boat, buoyancy, placement and export;
* :mod:`oceanboat.boat.hull` — the original's hull;
* :mod:`oceanboat.boat.sloop` (assembly, buoyancy) with :mod:`oceanboat.boat.sloop_lines`,
  :mod:`oceanboat.boat.sloop_hull`, :mod:`oceanboat.boat.sloop_rig`,
  :mod:`oceanboat.boat.sloop_shapes` and the meshing tools of :mod:`oceanboat.boat.rig` — the sloop;
* :mod:`oceanboat.boat.mesh_boat` — a boat of your own mesh;
* :mod:`oceanboat.boat.scene_boat` — the boat a scene describes;
* :mod:`oceanboat.boat.wind` — speed, heel and boom from the wind;
* :mod:`oceanboat.boat.pose`, :mod:`oceanboat.boat.mount` — the pose on the sea, cameras riding it;
* :mod:`oceanboat.boat.materials`, :mod:`oceanboat.boat.textures` — what it is painted with.

``oceanboat.boat`` was :mod:`oceanboat.boat.meshes` before it was this package,
and still hands out its names (``oceanboat.boat.submerged_volume``).
"""

from oceanboat._aliases import forward

__getattr__ = forward(__name__, "oceanboat.boat.meshes")
