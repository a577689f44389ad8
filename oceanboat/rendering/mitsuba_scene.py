"""Translate a validated :class:`~oceanboat.scene.model.Scene` into a Mitsuba scene dict.

See ``docs/architecture.md`` ("How the Mitsuba scene is built") for the
design: a water mesh (a square and two annuli around the camera,
:mod:`oceanboat.sea.flat_mesh`) reaching past the horizon, the sun as a far
emissive sphere of the right angular size, the sky and the deep water as one
baked environment map, and the boat's three meshes. The same dict renders
under ``whitted`` and under ``path``; only the integrator entry differs. The
light it translates (sun, sky, deep water) is computed by
:mod:`oceanboat.sky.lighting`; the boat's dimensions, pose and posed meshes by
:mod:`oceanboat.boat.scene_boat`, :mod:`oceanboat.boat.pose` and
:mod:`oceanboat.boat.posed_meshes`; the boats' Mitsuba meshes and BSDFs by
:mod:`oceanboat.rendering.mitsuba_boat`. (This module still hands out the
names that lived here.)

Shape ids (the dict keys) are fixed, so that animations can update the scene
in place through ``mi.traverse``: ``water``, ``sun``, ``boat_hull``,
``boat_mast``, ``boat_sail``, ``sky``, ``sensor``.
"""

from __future__ import annotations

import dataclasses
import math
from types import ModuleType

import numpy as np

from oceanboat.boat.posed_meshes import (  # noqa: F401 (domain adapters that lived here, re-exported)
    boat_attitude,
    boat_frame_shapes,
    boat_meshes,
    boat_placement,
    boat_shapes,
)
from oceanboat.boat.scene_boat import (  # noqa: F401 (domain adapters that lived here, re-exported)
    BOAT_PARTS,
    boat_dimensions,
    boat_draft,
    boat_export_meshes,
    boat_parts,
    fleet_scenes,
    mesh_model,
)
from oceanboat.boat.scene_boat import boom_angle as _boom_angle
from oceanboat.plugins.boat_ids import MERGED_PREFIX, merged_shape_id
from oceanboat.rendering.jit_buffers import opaque
from oceanboat.rendering.mitsuba_boat import (  # noqa: F401 (the boats' meshes and BSDFs, re-exported)
    absorbing_medium,
    boat_attenuations,
    boat_bsdfs,
    buffers_mi_mesh,
    has_absorbing_media,
    merged_buffers,
    mesh_buffers,
    path_media,
    to_mi_mesh,
)
from oceanboat.rendering.sampling import multijitter_counts
from oceanboat.scene.errors import ParameterError
from oceanboat.scene.model import Scene
from oceanboat.sea import flat_mesh as sea_mesh
from oceanboat.sea import surface
from oceanboat.sea.wake import tracks_for, with_wake
from oceanboat.sea.water import water_bsdf_dict
from oceanboat.sea.waterline import dry_cockpits
from oceanboat.sky import envmap as skymod
from oceanboat.sky.atmosphere import extinction_per_metre
from oceanboat.sky.lighting import (  # noqa: F401 (the translation's inputs, re-exported)
    Lighting,
    lighting,
    sky_turbidity,
    sun_radiance,
    sunsky_eval,
    sunsky_scale,
)

#: Distance of the sun sphere from the camera (m): far enough that its
#: parallax over the scene is negligible, near enough for float32.
SUN_PROXY_DISTANCE = 1.0e6


#: Least sine of the angle between the view direction and ``camera.up`` that keeps ``up``.
PARALLEL_UP_SINE = 1e-6


def _unit(v: np.ndarray) -> np.ndarray:
    """``v`` / |v| in float64, exact for tiny vectors such as [1e-160, 0, 0]."""
    v = v / np.max(np.abs(v))
    return v / np.linalg.norm(v)


def camera_frame(scene: Scene) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The camera's (left, up, forward) unit vectors in the world frame (float64).

    ``forward`` is ``camera.target − camera.position`` or ``camera.direction``;
    ``up`` is ``camera.up`` made perpendicular to it. When the view is along
    ``camera.up`` (a drone looking straight down, a camera looking at the
    zenith), the picture's up is north (+x) instead, or east (+z) when the
    view is along the x axis: a top-down view has north at the top.
    """
    cam = scene.camera
    origin = np.asarray(cam.position, dtype=float)
    forward = (np.asarray(cam.target, dtype=float) - origin if cam.target is not None
               else np.asarray(cam.direction, dtype=float))
    forward = _unit(forward)
    up = _unit(np.asarray(cam.up, dtype=float))
    left = np.cross(up, forward)
    if np.linalg.norm(left) < PARALLEL_UP_SINE:
        for fallback in ((1.0, 0.0, 0.0), (0.0, 0.0, 1.0)):
            left = np.cross(np.asarray(fallback), forward)
            if np.linalg.norm(left) >= 0.5:
                break
    left = _unit(left)
    return left, np.cross(forward, left), forward


def _look_at(mi: ModuleType, scene: Scene):
    """The camera's to_world: Mitsuba's look_at, built in float64 (see :func:`camera_frame`)."""
    left, up, forward = camera_frame(scene)
    matrix = np.eye(4)
    matrix[:3, 0], matrix[:3, 1], matrix[:3, 2] = left, up, forward
    matrix[:3, 3] = np.asarray(scene.camera.position, dtype=float)
    return mi.ScalarTransform4f(mi.ScalarMatrix4f(matrix.tolist()))


def sensor_dict(mi: ModuleType, scene: Scene) -> dict:
    """The camera, its sampler and its film."""
    r = scene.render
    if r.sampler == "independent":
        sampler = {"type": "independent", "sample_count": r.spp, "seed": r.seed}
    else:
        # jitter off gives the regular grid of the original's supersampling. The
        # count is that of the first pass (oceanboat.rendering.sampling), so that loading
        # does not warn of a rounding that rendering avoids.
        sampler = {"type": "multijitter", "sample_count": multijitter_counts(r.spp)[0],
                   "seed": r.seed, "jitter": r.sampler == "jittered"}
    return {
        "type": "perspective", "fov": scene.camera.fov, "fov_axis": "x",
        "near_clip": 0.01, "far_clip": 1.0e8, "to_world": _look_at(mi, scene),
        "sampler": sampler,
        "film": {"type": "hdrfilm", "width": r.width, "height": r.height,
                 "rfilter": {"type": "box"}, "pixel_format": "rgb",
                 "component_format": "float32"},
    }


def water_vertex_positions(scene: Scene) -> np.ndarray:
    """Flat float32 vertex positions [m] of the water mesh under the camera."""
    vertices, _ = sea_mesh.sea_mesh(scene.camera.position)
    return vertices.astype(np.float32).ravel()


def _spectral_sea(scene: Scene):
    """The scene's ocean and its :class:`~oceanboat.sea.surface.SeaFrame` at ``water.time``."""

    ocean = surface.ocean_for(scene)
    frame = surface.sea_frame(ocean, scene.camera.position, scene.water.time,
                              scene.water.foam_persistence if scene.water.foam else 0.0)
    if scene.water.wake:
        for track in tracks_for(scene):  # every sailing boat of the fleet leaves its wake
            frame = with_wake(frame, scene.water.time, track, foam=scene.water.foam)

    return ocean, dry_cockpits(frame, scene)  # no sea in an open cockpit well


def spectral_water_bsdf(mi: ModuleType, scene: Scene, ocean, frame) -> dict:
    """The ``spectral_water`` BSDF dict of the scene's spectral sea."""

    result = {"type": "spectral_water",
              "color": {"type": "rgb", "value": [float(c) for c in scene.water.color]},
              **surface.bsdf_parameters(scene, ocean, frame.origin)}
    for c, fields in enumerate(frame.fields):
        result[f"fields_{c}"] = mi.Bitmap(fields)
    result["wake"] = mi.Bitmap(surface.wake_image(frame, scene.camera.position[1]))
    return result


def spectral_water_mesh(mi: ModuleType, scene: Scene):
    """The spectral sea (:mod:`oceanboat.sea`) as a displaced ``mi.Mesh`` ``water``."""
    ocean, frame = _spectral_sea(scene)
    props = mi.Properties()
    props["bsdf"] = mi.load_dict(spectral_water_bsdf(mi, scene, ocean, frame))
    result = mi.Mesh("water", len(frame.positions), len(frame.faces), props=props,
                     has_vertex_normals=False, has_vertex_texcoords=True)
    params = mi.traverse(result)
    params["vertex_positions"] = opaque(mi.Float, frame.positions.ravel())
    params["vertex_texcoords"] = opaque(mi.Float, frame.texcoords.ravel())
    params["faces"] = mi.UInt32(frame.faces.ravel())
    params.update()
    return result


def _update_spectral_water(params, old: Scene, new: Scene, mi: ModuleType) -> None:
    """Rewrite the spectral sea's mesh and textures in place for ``new``."""

    def watched(s):  # the boats' place and pose shape the sea too: the wake, the dry cockpit wells
        return ((s.water, s.wind, s.camera.position, s.camera.fov, s.sun.rotation, s.boat, s.fleet)
                + ((s.animation,) if s.water.wake else ()))
    if watched(old) == watched(new):
        return
    if surface.grid_for(old.camera.position[1]) is not surface.grid_for(new.camera.position[1]):
        raise ParameterError("camera.position", list(new.camera.position), "fixed_in_place")
    ocean, frame = _spectral_sea(new)
    # Aligned and evaluated now, or the next render kernel changes at every frame
    # (oceanboat.rendering.jit_buffers).
    params["water.vertex_positions"] = opaque(mi.Float, frame.positions.ravel())
    params["water.vertex_texcoords"] = opaque(mi.Float, frame.texcoords.ravel())
    params["water.bsdf.wake"] = opaque(mi.TensorXf, surface.wake_image(frame, new.camera.position[1]))
    for key, value in surface.bsdf_parameters(new, ocean, frame.origin).items():
        if key in ("cascades", "roughness"):
            continue
        params[f"water.bsdf.{key}"] = value
    for c, fields in enumerate(frame.fields):
        params[f"water.bsdf.fields_{c}"] = opaque(mi.TensorXf, fields)
    params["water.bsdf.color.value"] = mi.Color3f([float(c) for c in new.water.color])


def water_mesh(mi: ModuleType, scene: Scene):
    """The sea as a ``mi.Mesh`` ``water`` with its BSDF: the spectral sea or the noise plane.

    The noise plane is y = 0 (:mod:`oceanboat.sea.flat_mesh`)."""
    if scene.water.model == "spectral":
        return spectral_water_mesh(mi, scene)
    vertices, faces = sea_mesh.sea_mesh(scene.camera.position)
    props = mi.Properties()
    props["bsdf"] = mi.load_dict(water_bsdf(scene))
    result = mi.Mesh("water", len(vertices), len(faces), props=props,
                     has_vertex_normals=False, has_vertex_texcoords=False)
    params = mi.traverse(result)
    params["vertex_positions"] = mi.Float(vertices.astype(np.float32).ravel())
    params["faces"] = mi.UInt32(faces.astype(np.uint32).ravel())
    params.update()
    return result


def water_bsdf(scene: Scene) -> dict:
    """The water's BSDF dict (``perlin_water``)."""

    w = scene.water
    pixel_angle = math.radians(scene.camera.fov) / scene.render.width
    return water_bsdf_dict(color=w.color, ior=w.ior, noise=w.noise, octaves=w.octaves,
                           persistence=w.persistence, frequency=w.frequency,
                           smoothing=w.smoothing, amplitude=w.amplitude,
                           wind_speed=scene.wind.speed, wind_direction_deg=scene.wind.direction,
                           rotation_deg=scene.sun.rotation, time=w.time, seed=scene.render.seed,
                           footprint_per_metre=pixel_angle,
                           camera=tuple(scene.camera.position), roughness=w.noise_roughness)


def sun_transform(mi: ModuleType, scene: Scene, light: Lighting):
    """to_world of the sun sphere: SUN_PROXY_DISTANCE from the camera, right angular size."""
    centre = np.asarray(scene.camera.position) + SUN_PROXY_DISTANCE * light.sun_direction
    radius = SUN_PROXY_DISTANCE * math.tan(light.sun_angular_radius)
    return mi.ScalarTransform4f().translate(centre.tolist()).scale(radius)


def _visible_sun_radiance(light: Lighting) -> np.ndarray:
    if not light.sun_visible:
        return np.zeros(3)
    return sun_radiance(light.sun_irradiance, light.sun_angular_radius)


def integrator_dict(scene: Scene, light: Lighting) -> dict:
    """The integrator entry: ``whitted`` (default) or Mitsuba's ``path``.

    With ``atmosphere.aerial_perspective`` both get the Koschmieder extinction
    3.912 / V; under ``path`` that is oceanboat's ``hazy_path`` (stock ``path``
    cannot blend per segment toward the horizon sky).
    """
    r = scene.render
    extinction = air_extinction(scene)
    if r.integrator == "path":
        if extinction > 0.0:
            return {"type": "hazy_path", "max_depth": r.max_depth, "extinction": extinction,
                    "absorbing": has_absorbing_media(scene)}
        if has_absorbing_media(scene):  # absorbing interiors: stock path ignores media
            return {"type": "volpath", "max_depth": r.max_depth}
        return {"type": "path", "max_depth": r.max_depth}
    result = {"type": "whitted", "max_depth": r.max_depth, "consistent": r.consistent,
              "aovs": r.aovs, "ambient": light.ambient.tolist()}
    if extinction > 0.0:
        result["extinction"] = extinction
    return result


def air_extinction(scene: Scene) -> float:
    """Koschmieder β = 3.912 / V [m⁻¹] when aerial perspective is on, else 0."""

    a = scene.atmosphere
    return extinction_per_metre(a.visibility) if a.aerial_perspective else 0.0


def to_mitsuba_dict(scene: Scene, mi: ModuleType, light: Lighting | None = None) -> dict:
    """The Mitsuba scene dict of ``scene`` (load it with ``mi.load_dict``).

    Parameters
    ----------
    scene
        A validated scene.
    mi
        The ``mitsuba`` module with a variant set (:func:`oceanboat.rendering.runtime.load_mitsuba`).
    light
        Precomputed :func:`lighting`, to avoid computing it twice.
    """
    light = light or lighting(scene, mi)
    result: dict = {
        "type": "scene",
        "integrator": integrator_dict(scene, light),
        "sensor": sensor_dict(mi, scene),
        "sky": sky_dict(mi, light),
        "water": water_mesh(mi, scene),
    }
    # The sun is always there, black below the horizon, so that an animation can
    # take it through sunset without reloading the scene.
    result["sun"] = {"type": "sphere", "to_world": sun_transform(mi, scene, light),
                     "emitter": {"type": "area", "radiance": {
                         "type": "rgb", "value": _visible_sun_radiance(light).tolist()}}}
    shapes = boat_shapes(scene)
    bsdfs = boat_bsdfs(scene)
    media = path_media(scene)
    for part in boat_parts(scene):
        result[f"boat_{part}"] = to_mi_mesh(mi, f"boat_{part}", shapes[part], bsdfs[part],
                                            media.get(part, 0.0))
    result.update(fleet_dict(mi, scene))
    return result


# -- the fleet: its entries' parts merged into a mesh per part and finish, or a shapegroup per
# -- distinct boat and an instance per entry

#: Keys of a fleet entry that move or float it but leave its shapes and BSDFs as they are.
_POSE_KEYS = ("position", "heading", "draft", "mass", "gm", "heel_cap", "propulsion", "motor_speed")
#: Identical fleet boats share one instanced shapegroup only when their meshes would hold more
#: than this many triangles in all (memory: 64 imported ships of 10⁶ triangles each); below it
#: every entry's parts are copied into the world frame, which Embree traverses faster than
#: instances, whose boxes (mast to keel, boom out) overlap and hold mostly air. Measured with
#: ``benchmarks/bench_fleet.py``'s 20 sloops (16 436 triangles each) at 1280×720×16, whitted,
#: least of 3: world-frame meshes 4.68 s CPU against instances 5.53 s (the one boat 3.16–3.19 s).
INSTANCE_TRIANGLES = 2_000_000


def fleet_groups(scene: Scene) -> list[tuple[Scene, list[int]]]:
    """The fleet's entries that share one instanced shapegroup: (the first one's scene, their indices).

    Entries share when their model, sizes, colours and materials and their boom angle
    agree (:data:`_POSE_KEYS` aside) and their meshes together pass
    :data:`INSTANCE_TRIANGLES`: 64 identical big ships are one mesh set, instanced 64
    times. The other entries (:func:`own_mesh_entries`) are world-frame meshes (:func:`merged_parts`).
    """
    return [(sub, members) for _, sub, members in _instanced_keys(scene)]


def own_mesh_entries(scene: Scene) -> list[int]:
    """The fleet entries (indices) whose parts are world-frame meshes (:func:`merged_parts`), not instances."""
    return _layout(scene)[1]


def merged_parts(scene: Scene) -> list[tuple[str, str, list[int]]]:
    """The world-frame meshes of the fleet's :func:`own_mesh_entries`: (shape id, the part, the
    entries it holds, in order).

    One mesh holds one part of every such entry with the same finish (BSDF and absorbing
    medium) and the same vertex and face counts, one entry's after the other's: the 19
    identical sloops of ``benchmarks/bench_fleet.py`` are 8 meshes, not 152. The id names the
    boats (:func:`oceanboat.plugins.boat_ids.merged_shape_id`: ``boats2-20_hull``), which is
    how ``boat_id.Y`` and Whitted's boxes per boat find them. Fewer, larger meshes render
    faster (1280×720×16, whitted: 1.9–2.0 s against 2.3 s with a mesh per entry and part;
    the one boat 1.3 s). Not a face attribute for the numbers: a mesh attribute alone made
    the fleet's render 0.2 s slower.
    """
    subs = fleet_scenes(scene)
    own = _layout(scene)[1]
    return _merged_parts(subs, own, {index: _frame_buffers(subs[index]) for index in own})


def _merged_parts(subs: list[Scene], own: list[int], buffers: dict) -> list[tuple[str, str, list[int]]]:
    """:func:`merged_parts` of the entries ``own`` of ``subs`` (:func:`fleet_scenes`), whose
    parts' buffers (:func:`_frame_buffers` or placed) are ``buffers[index]``."""
    groups: dict = {}
    for index in own:
        bsdfs, media = boat_bsdfs(subs[index]), path_media(subs[index])
        for part in boat_parts(subs[index]):
            mesh = buffers[index][part]
            key = (part, _finish_key(bsdfs[part], subs[index]), media.get(part, 0.0),
                   len(mesh["vertex_positions"]), len(mesh["faces"]))
            groups.setdefault(key, (part, []))[1].append(index)
    return [(merged_shape_id([fleet_instance_id(i) for i in members], part), part, members)
            for part, members in groups.values()]


def _finish_key(bsdf: dict, sub: Scene):
    """What makes two entries' BSDF dicts of a part one finish: the dict's text, or, where it
    holds pixels in memory (an ``mi.Bitmap``, whose text names only its size), the entry's boat
    group but its pose (:func:`_boat_key`: the same colours, textures and model files)."""
    def has_pixels(value) -> bool:
        if isinstance(value, dict):
            return any(has_pixels(v) for v in value.values())
        return isinstance(value, np.ndarray) or type(value).__name__ == "Bitmap"

    return ("pixels", _boat_key(sub)[0]) if has_pixels(bsdf) else repr(bsdf)


def _layout(scene: Scene) -> tuple[list[tuple], list[int]]:
    """(the instanced groups, as :func:`_instanced_keys`; the entries in world-frame meshes), in one
    pass (its callers take it once per scene: each pass costs the entries' boom angles)."""
    groups = _instanced_keys(scene)
    instanced = {i for _, _, members in groups for i in members}
    return groups, [i for i in range(len(scene.fleet)) if i not in instanced]


def _instanced_keys(scene: Scene) -> list[tuple]:
    return [group for group in _fleet_keys(scene)
            if len(group[2]) > 1 and len(group[2]) * _triangles(*group[:2]) > INSTANCE_TRIANGLES]


#: The boat-frame mesh buffers of the fleet's distinct boats (:func:`_frame_buffers`), the last 64 kept.
_FRAME_BUFFERS: dict = {}


def _boat_key(sub: Scene) -> tuple:
    """What a fleet boat's meshes in the boat frame depend on: its boat group but the pose keys, its boom angle."""
    neutral = dataclasses.replace(sub.boat, **{k: getattr(Scene().boat, k) for k in _POSE_KEYS})
    return neutral, round(_boom_angle(sub), 9)


def _frame_buffers(sub: Scene, key: tuple | None = None) -> dict[str, dict[str, np.ndarray]]:
    """The :func:`mesh_buffers` of the fleet boat ``sub``'s render shapes in the boat frame
    (:func:`boat_frame_shapes`), per part: built once per distinct boat (``key``, default its
    :func:`_boat_key`), not once per entry and frame (a sloop's, ~20 ms)."""
    key = _boat_key(sub) if key is None else key
    if key not in _FRAME_BUFFERS:
        _FRAME_BUFFERS[key] = {part: mesh_buffers(mesh) for part, mesh in boat_frame_shapes(sub).items()}
        while len(_FRAME_BUFFERS) > 64:
            _FRAME_BUFFERS.pop(next(iter(_FRAME_BUFFERS)))
    return _FRAME_BUFFERS[key]


def _placed_buffers(sub: Scene) -> dict[str, dict[str, np.ndarray]]:
    """:func:`_frame_buffers` of ``sub`` placed in the world frame (:func:`boat_placement`: its
    heading, draft, heave, heel and pitch), as its instance's ``to_world`` would place them."""
    rot, shift = boat_placement(sub)
    result = {}
    for part, buffers in _frame_buffers(sub).items():
        v = buffers["vertex_positions"].reshape(-1, 3).astype(np.float64) @ rot.T + shift
        n = buffers["vertex_normals"].reshape(-1, 3).astype(np.float64) @ rot.T
        result[part] = {**buffers, "vertex_positions": v.astype(np.float32).ravel(),
                        "vertex_normals": n.astype(np.float32).ravel()}
    return result


def _triangles(key: tuple, sub: Scene) -> int:
    """The triangles of the boat ``sub`` whose :func:`_boat_key` is ``key``."""
    return sum(len(buffers["faces"]) // 3 for buffers in _frame_buffers(sub, key).values())


def _fleet_keys(scene: Scene) -> list[tuple]:
    groups: dict = {}
    for index, sub in enumerate(fleet_scenes(scene)):
        key = _boat_key(sub)
        groups.setdefault(key, (key, sub, []))[2].append(index)
    return list(groups.values())


def fleet_instance_id(index: int) -> int:
    """The instance id (``boat_id.Y``) of fleet entry ``index``: 2, 3, … (1 is the ``boat`` group)."""
    return index + 2


def _instance_transform(mi: ModuleType, sub: Scene):
    rot, shift = boat_placement(sub)
    matrix = np.eye(4)
    matrix[:3, :3], matrix[:3, 3] = rot, shift
    return mi.ScalarTransform4f(mi.ScalarMatrix4f(matrix.tolist()))


def _merged_mesh(mi: ModuleType, shape_id: str, part: str, subs: list[Scene], placed: dict,
                 members: list[int]):
    """The ``mi.Mesh`` ``shape_id`` of one :func:`merged_parts` entry (``placed``: the entries'
    :func:`_placed_buffers`, by index)."""
    first = subs[members[0]]
    return buffers_mi_mesh(mi, shape_id, merged_buffers([placed[i][part] for i in members]),
                           boat_bsdfs(first)[part], path_media(first).get(part, 0.0))


def fleet_dict(mi: ModuleType, scene: Scene) -> dict:
    """Scene-dict entries of the fleet: ``boats{k}_{part}`` world-frame meshes (:func:`merged_parts`),
    ``fleet_group{k}`` shapegroups and their ``boat{id}`` instances (:func:`fleet_groups`)."""

    subs = fleet_scenes(scene)
    groups, own = _layout(scene)
    placed = {index: _placed_buffers(subs[index]) for index in own}
    result: dict = {shape_id: _merged_mesh(mi, shape_id, part, subs, placed, members)
                    for shape_id, part, members in _merged_parts(subs, own, placed)}
    for k, (_, sub, members) in enumerate(groups):
        shapes, bsdfs, media = boat_frame_shapes(sub), boat_bsdfs(sub), path_media(sub)
        result[f"fleet_group{k}"] = {"type": "shapegroup", **{
            part: to_mi_mesh(mi, f"fleet{k}_{part}", shapes[part], bsdfs[part], media.get(part, 0.0))
            for part in boat_parts(sub)}}
        for index in members:
            result[f"boat{fleet_instance_id(index)}"] = {
                "type": "instance", "shapegroup": {"type": "ref", "id": f"fleet_group{k}"},
                "to_world": _instance_transform(mi, subs[index])}
    return result


def settle_fleet(params, scene: Scene) -> None:
    """Write each loaded fleet instance's ``to_world`` back once (a copy of itself).

    Mitsuba keeps a loaded instance's transform slightly differently from one written
    in place (the last bits of a few shading results differ): settled, a scene renders
    bit for bit the same whether it was loaded or reached by :func:`update_parameters`.
    """
    instanced = [i for _, members in fleet_groups(scene) for i in members]
    if not instanced:
        return
    for index in instanced:
        key = f"boat{fleet_instance_id(index)}.to_world"
        value = params[key]
        params[key] = type(value)(value.matrix)
    params.update()


def _update_fleet(params, old: Scene, new: Scene, mi: ModuleType) -> None:
    """Move the fleet to ``new``'s poses: its world-frame meshes rewritten (and their finishes'
    values), its instances moved (its shapegroups must stay as they are)."""

    (before, _), (after, own_new) = _layout(old), _layout(new)
    subs, subs_new = fleet_scenes(old), fleet_scenes(new)
    placed = {index: _placed_buffers(subs_new[index]) for index in own_new}
    merged_new = _merged_parts(subs_new, own_new, placed)
    loaded = {key.removesuffix(".vertex_positions") for key in params.keys()
              if key.startswith(MERGED_PREFIX) and key.endswith(".vertex_positions")}
    if loaded != {shape_id for shape_id, _, _ in merged_new}:
        raise Repartition()  # the entries' parts or the sharing of finishes changed
    for shape_id, part, members in merged_new:
        _update_mesh(params, shape_id, merged_buffers([placed[i][part] for i in members]), mi)
        _update_boat_bsdfs(params, {part: boat_bsdfs(subs[members[0]])[part]},
                           {part: boat_bsdfs(subs_new[members[0]])[part]}, prefix=shape_id.removesuffix(part))
    if [members for *_, members in before] != [members for *_, members in after]:
        raise Repartition()
    # The same entries share each shapegroup: a group whose boat changed (its boom angle
    # with the heading, its colours) gets its meshes and BSDF values written in place.
    for k, ((key_a, sub_a, _), (key_b, sub_b, _)) in enumerate(zip(before, after, strict=True)):
        if key_a == key_b:
            continue
        if boat_parts(sub_a) != boat_parts(sub_b):
            raise NotInPlace("fleet", ("fleet",))
        if key_a[1] != key_b[1] or sub_a.boat.model != sub_b.boat.model:
            _update_meshes(params, f"fleet_group{k}.", boat_frame_shapes(sub_b), boat_parts(sub_b), mi)
        _update_boat_bsdfs(params, boat_bsdfs(sub_a), boat_bsdfs(sub_b), prefix=f"fleet_group{k}.")
    for *_, members in after:
        for index in members:
            params[f"boat{fleet_instance_id(index)}.to_world"] = _instance_transform(mi, subs_new[index])


def sky_dict(mi: ModuleType, light: Lighting) -> dict:
    """The ``sky`` entry: the baked map and its horizon band (``plugins/sky_map.py``)."""
    return {"type": "sky_map", "bitmap": mi.Bitmap(light.environment),
            "band": mi.Bitmap(np.array(light.horizon_band, dtype=np.float32)),  # a writable copy
            "band_top": skymod.band_top_sine(light.environment.shape[0])}


def update_parameters(params, old: Scene, new: Scene, mi: ModuleType,
                      light: Lighting) -> Lighting:
    """Change a loaded scene's parameters (``mi.traverse``) from ``old`` to ``new``.

    Only what differs is written: the camera, the sun and sky, the boat's pose
    and the water's parameters. Sizes and materials must not change (the
    :class:`~oceanboat.rendering.renderer.Renderer` checks that). ``light`` is the lighting
    of ``old``; the lighting of ``new`` is returned (recomputed only when the
    sun, the sky or the water's colour changed).
    """
    relit = (new.sun, new.sky, new.water.color, new.atmosphere) != (old.sun, old.sky, old.water.color,
                                                                    old.atmosphere)
    if relit:
        light = lighting(new, mi)
    spectral = new.water.model == "spectral"
    if new.camera != old.camera:
        params["sensor.to_world"] = _look_at(mi, new)
        if not spectral:
            params["water.vertex_positions"] = opaque(mi.Float, water_vertex_positions(new))
    if new.camera.fov != old.camera.fov:
        params["sensor.x_fov"] = float(new.camera.fov)
    if relit or new.camera.position != old.camera.position:
        params["sun.to_world"] = sun_transform(mi, new, light)
    if relit:
        write_sky(params, mi, light)
    if air_extinction(new) != air_extinction(old):  # the visibility: the integrator's aerial perspective
        if "integrator.extinction" not in params:
            raise NotInPlace("atmosphere.visibility", ("atmosphere.visibility",))
        params["integrator.extinction"] = float(air_extinction(new))
    # On the spectral sea the pose also follows the waves, the wind and the camera (Earth's drop).
    def posed(s):  # sun.rotation turns the compass, so the heading's world direction
        return ((s.boat, s.wind.direction, s.animation, s.sun.rotation) + (
            (s.water, s.wind, s.camera.position) if s.water.model == "spectral" else ()))

    if posed(new) != posed(old):
        shapes = boat_shapes(new)
        for part in boat_parts(new):
            buffers = mesh_buffers(shapes[part])
            params[f"boat_{part}.vertex_positions"] = opaque(mi.Float, buffers["vertex_positions"])
            params[f"boat_{part}.vertex_normals"] = opaque(mi.Float, buffers["vertex_normals"])
    if new.boat != old.boat:
        _update_boat_bsdfs(params, boat_bsdfs(old), boat_bsdfs(new))
    if new.fleet != old.fleet or (new.fleet and posed(new) != posed(old)):
        _update_fleet(params, old, new, mi)
    if spectral:
        _update_spectral_water(params, old, new, mi)
    else:
        _update_water(params, water_bsdf(old), water_bsdf(new), mi)
    params.update()
    return light


def write_sky(params, mi: ModuleType, light: Lighting) -> None:
    """Write ``light``'s sky and sun radiance into a loaded scene's ``params`` (call ``params.update()`` after)."""
    params["sun.emitter.radiance.value"] = mi.Color3f(_visible_sun_radiance(light).tolist())
    params["sky.data"] = opaque(mi.TensorXf, _envmap_data(light.environment, params["sky.data"].shape))
    params["sky.band"] = opaque(mi.TensorXf, _envmap_data(light.horizon_band, params["sky.band"].shape))
    if "integrator.ambient.value" in params:
        params["integrator.ambient.value"] = mi.Color3f(light.ambient.tolist())


def _envmap_data(environment: np.ndarray, loaded_shape) -> np.ndarray:
    """The lat-long map as a loaded ``envmap`` holds it: wrapped by one column on each side.

    (``envmap`` pads its bitmap so that bilinear lookups wrap; written back unpadded,
    the map would lose a column at each edge and shift by one.)
    """
    if tuple(loaded_shape)[1] == environment.shape[1] + 2:
        return np.concatenate([environment[:, -1:], environment, environment[:, :1]], axis=1)
    return environment


class NotInPlace(ValueError):
    """A change the loaded Mitsuba scene cannot take in place; ``candidates``: the scene keys it may come from."""

    def __init__(self, what: str, candidates: tuple[str, ...]) -> None:
        super().__init__(f"{what} cannot change in place")
        self.candidates = candidates


class Repartition(NotInPlace):
    """The fleet's entries now share their merged meshes or shapegroups differently (a colour
    made two finishes equal, or different): the scene is loaded again
    (:meth:`oceanboat.rendering.renderer.Renderer.update` does so; the kernels are reused)."""

    def __init__(self) -> None:
        super().__init__("the fleet's sharing of meshes", ("fleet",))


def _flat(value, prefix: str = "") -> dict:
    """A nested BSDF dict as {"color.value": ..., "kd": ...} (``type`` entries left out)."""
    if not isinstance(value, dict):
        return {prefix: value}
    out: dict = {}
    for key, item in value.items():
        if key != "type":
            out.update(_flat(item, f"{prefix}.{key}" if prefix else key))
    return out


def _update_meshes(params, prefix: str, shapes: dict, parts, mi: ModuleType) -> None:
    """Write a fleet shapegroup's meshes (``prefix``: ``fleet_group{k}.``, in the boat frame) in place."""
    for part in parts:
        _update_mesh(params, f"{prefix}{part}", mesh_buffers(shapes[part]), mi)


def _update_mesh(params, key: str, buffers: dict, mi: ModuleType) -> None:
    """Write the vertices and normals of the loaded mesh ``key`` in place: the same vertex and
    face counts only."""
    import drjit as dr  # only once Mitsuba is loaded: drjit needs the LLVM path that runtime.load_mitsuba sets

    for name in ("vertex_positions", "vertex_normals"):
        if f"{key}.{name}" not in params or dr.width(params[f"{key}.{name}"]) != len(buffers[name]) or \
                dr.width(params[f"{key}.faces"]) != len(buffers["faces"]):
            raise NotInPlace("fleet", ("fleet",))
        params[f"{key}.{name}"] = opaque(mi.Float, buffers[name])


def _update_boat_bsdfs(params, old: dict, new: dict, prefix: str = "boat_") -> None:
    """Write the boat BSDFs' changed values (colours) into the loaded scene (``prefix``: a fleet group's)."""
    for part, bsdf in new.items():
        before = _flat(old.get(part, {}))
        for path, value in _flat(bsdf).items():
            if before.get(path) == value:
                continue
            key = f"{prefix}{part}.bsdf.{path}"
            if key not in params:
                raise NotInPlace(key, ("boat.hull_color", "boat.sail_color", "boat.mast_color"))
            params[key] = value


def _update_water(params, old: dict, new: dict, mi: ModuleType) -> None:
    for key, value in new.items():
        if key == "type" or old.get(key) == value:
            continue
        if isinstance(value, dict) and f"water.bsdf.{key}.value" in params:
            params[f"water.bsdf.{key}.value"] = value["value"]
        elif f"water.bsdf.{key}" in params:
            params[f"water.bsdf.{key}"] = value
        else:
            raise ValueError(f"water parameter {key!r} cannot change in place")
