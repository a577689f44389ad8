"""The boats' Mitsuba meshes: trimesh geometry with BSDF dicts and absorbing media.

:func:`boat_bsdfs` translates a boat's materials (``render.boat_bsdf``, the
sloop's finishes, an imported boat's) into BSDF dicts
(:mod:`oceanboat.boat.materials`), :func:`to_mi_mesh` makes a ``mi.Mesh`` of a
part, with an absorbing interior where :func:`path_media` asks for one. The
geometry is :mod:`oceanboat.boat.posed_meshes`'s; the whole scene dict is
:mod:`oceanboat.rendering.mitsuba_scene`'s (which hands out these names too).
"""

from __future__ import annotations

from types import ModuleType

import numpy as np

from oceanboat.boat.materials import material_bsdf_dict, mesh_bsdf_dict, sloop_bsdf_dicts, stock_bsdf_dict
from oceanboat.boat.meshes import mitsuba_texcoords
from oceanboat.boat.scene_boat import boat_parts, fleet_scenes, mesh_model
from oceanboat.rendering.jit_buffers import opaque
from oceanboat.scene.model import Scene


def boat_bsdfs(scene: Scene, *, stock_only: bool = False) -> dict[str, dict]:
    """The BSDF dicts of the boat's parts, as ``render.boat_bsdf`` asks (see :mod:`~oceanboat.boat.materials`).

    ``stock_only``: only stock Mitsuba plugins (the sloop's sails as
    ``principledthin``), for ``oceanboat export``.
    """

    b = scene.boat
    if b.model == "mesh":
        physical = stock_only or scene.render.integrator == "path"
        return {name: mesh_bsdf_dict(part, physical=physical)
                for name, part in mesh_model(scene).parts.items()}
    if b.model == "sloop":
        return sloop_bsdf_dicts(b.sloop, boat_parts(scene),
                                physical=scene.render.boat_bsdf == "microfacet",
                                stock_only=stock_only)
    make = stock_bsdf_dict if scene.render.boat_bsdf == "microfacet" else material_bsdf_dict
    return {
        "hull": make(b.material, color=b.hull_color, texture=b.hull_texture,
                     texture_repeat=b.texture_repeat, texture_parameter="boat.hull_texture",
                     prefix="boat.material"),
        "mast": make(b.mast_material, color=b.mast_color, prefix="boat.mast_material"),
        "sail": make(b.sail_material, color=b.sail_color, texture=b.sail_texture,
                     texture_repeat=b.texture_repeat, texture_parameter="boat.sail_texture",
                     prefix="boat.sail_material"),
    }


def mesh_buffers(mesh) -> dict[str, np.ndarray]:
    """Flat float32/uint32 buffers of a trimesh mesh, as ``mi.Mesh`` parameters want."""

    return {
        "vertex_positions": np.asarray(mesh.vertices, dtype=np.float32).ravel(),
        "faces": np.asarray(mesh.faces, dtype=np.uint32).ravel(),
        "vertex_normals": np.asarray(mesh.vertex_normals, dtype=np.float32).ravel(),
        # Mitsuba's v = 0 is the image's top row, trimesh's its bottom row.
        "vertex_texcoords": mitsuba_texcoords(mesh).ravel(),
    }


def boat_attenuations(scene: Scene) -> dict[str, float]:
    """Beer–Lambert absorption (1/m) of each boat part with one > 0: the seed boat's materials'
    ``attenuation`` (the sloop's and an imported boat's finishes are opaque or thin: none)."""
    b = scene.boat
    if b.model != "seed":
        return {}
    values = {"hull": b.material.attenuation, "mast": b.mast_material.attenuation,
              "sail": b.sail_material.attenuation}
    return {part: float(a) for part, a in values.items() if a > 0.0}


def absorbing_medium(attenuation: float) -> dict:
    """A purely absorbing ``homogeneous`` medium (σ_t = ``attenuation`` 1/m, albedo 0)."""
    return {"type": "homogeneous", "sigma_t": float(attenuation), "albedo": 0.0,
            "sample_emitters": False}


def path_media(scene: Scene) -> dict[str, float]:
    """The boat parts that get an absorbing interior medium: those of :func:`boat_attenuations`
    under ``render.integrator = "path"`` (``whitted`` reads the BSDF's ``attenuation``)."""
    return boat_attenuations(scene) if scene.render.integrator == "path" else {}


def has_absorbing_media(scene: Scene) -> bool:
    """Whether the boat or a fleet entry gets an absorbing medium (:func:`path_media`)."""

    return bool(path_media(scene)) or any(path_media(sub) for sub in fleet_scenes(scene))


def to_mi_mesh(mi: ModuleType, name: str, mesh, bsdf: dict, attenuation: float = 0.0):
    """A ``mi.Mesh`` named ``name`` with the geometry of a trimesh mesh and a BSDF.

    ``attenuation`` > 0: the mesh encloses an absorbing medium (:func:`absorbing_medium`).
    """
    return buffers_mi_mesh(mi, name, mesh_buffers(mesh), bsdf, attenuation)


def merged_buffers(parts: list[dict[str, np.ndarray]]) -> dict[str, np.ndarray]:
    """:func:`mesh_buffers` of several meshes (``parts``) one after the other, as one mesh."""
    offsets = np.cumsum([0] + [len(p["vertex_positions"]) // 3 for p in parts[:-1]])
    buffers = {key: np.concatenate([p[key] for p in parts]) for key in parts[0]}
    buffers["faces"] = np.concatenate([p["faces"] + np.uint32(o) for p, o in zip(parts, offsets, strict=True)])
    return buffers


def buffers_mi_mesh(mi: ModuleType, name: str, buffers: dict, bsdf: dict, attenuation: float = 0.0):
    """A ``mi.Mesh`` named ``name`` from :func:`mesh_buffers` and a BSDF dict (``attenuation``
    as :func:`to_mi_mesh`'s)."""
    props = mi.Properties()
    props["bsdf"] = mi.load_dict(bsdf)
    if attenuation > 0.0:
        props["interior"] = mi.load_dict(absorbing_medium(attenuation))
    result = mi.Mesh(name, len(buffers["vertex_positions"]) // 3, len(buffers["faces"]) // 3, props=props,
                     has_vertex_normals=True, has_vertex_texcoords=True)
    params = mi.traverse(result)
    for key in ("vertex_positions", "vertex_normals", "vertex_texcoords"):
        params[key] = opaque(mi.Float, buffers[key])
    params["faces"] = mi.UInt32(buffers["faces"])
    params.update()
    return result
