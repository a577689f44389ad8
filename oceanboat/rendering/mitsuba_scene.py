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
from oceanboat.rendering.in_place import NotInPlace, update_boat_bsdfs
from oceanboat.rendering.jit_buffers import opaque
from oceanboat.rendering.mitsuba_boat import (  # noqa: F401 (the boats' meshes and BSDFs, re-exported)
    absorbing_medium,
    boat_attenuations,
    boat_bsdfs,
    has_absorbing_media,
    mesh_buffers,
    path_media,
    to_mi_mesh,
)
from oceanboat.rendering.mitsuba_fleet import fleet_dict, update_fleet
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
    shadow_threshold,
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
    params["sky.fold_above"] = fold_height(float(frame.positions[:, 1].max()))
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

    Both oceanboat integrators get the shadow rays' roulette threshold of ``light``
    (:func:`oceanboat.sky.lighting.shadow_threshold`).

    With ``atmosphere.aerial_perspective`` both get the Koschmieder extinction
    3.912 / V; under ``path`` that is oceanboat's ``hazy_path`` (stock ``path``
    cannot blend per segment toward the horizon sky).
    """
    r = scene.render
    extinction = air_extinction(scene)
    if r.integrator == "path":
        if extinction > 0.0:
            return {"type": "hazy_path", "max_depth": r.max_depth, "extinction": extinction,
                    "absorbing": has_absorbing_media(scene),
                    "shadow_threshold": shadow_threshold(light)}
        if has_absorbing_media(scene):  # absorbing interiors: stock path ignores media
            return {"type": "volpath", "max_depth": r.max_depth}
        return {"type": "path", "max_depth": r.max_depth}
    result = {"type": "whitted", "max_depth": r.max_depth, "consistent": r.consistent,
              "aovs": r.aovs, "ambient": light.ambient.tolist(),
              "shadow_threshold": shadow_threshold(light)}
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
    result["sky"]["fold_above"] = fold_height(float(result["water"].bbox().max.y))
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


#: Above the sea's highest vertex by this much [m] the sky's sampling folds the lower
#: hemisphere up (``sky_map``'s ``fold_above``): a margin for the float32 positions.
FOLD_MARGIN = 0.01


def fold_height(crest: float) -> float:
    """``sky_map``'s ``fold_above`` for a sea whose highest vertex is at ``crest`` [m]: that +
    :data:`FOLD_MARGIN`. From above it every direction below the horizon meets the sea."""
    return crest + FOLD_MARGIN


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
    # The wind trims the sails (its direction and, through the apparent wind, its speed); on the
    # spectral sea the pose also follows the waves and the camera (Earth's drop).
    def posed(s):  # sun.rotation turns the compass, so the heading's world direction
        return ((s.boat, s.wind, s.animation, s.sun.rotation) + (
            (s.water, s.camera.position) if s.water.model == "spectral" else ()))

    if posed(new) != posed(old):
        shapes = boat_shapes(new)
        for part in boat_parts(new):
            buffers = mesh_buffers(shapes[part])
            params[f"boat_{part}.vertex_positions"] = opaque(mi.Float, buffers["vertex_positions"])
            params[f"boat_{part}.vertex_normals"] = opaque(mi.Float, buffers["vertex_normals"])
    if new.boat != old.boat:
        update_boat_bsdfs(params, boat_bsdfs(old), boat_bsdfs(new))
    if new.fleet != old.fleet or (new.fleet and posed(new) != posed(old)):
        update_fleet(params, old, new, mi)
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
    write_integrator_light(params, mi, light)


def write_integrator_light(params, mi: ModuleType, light: Lighting, prefix: str = "integrator.") -> None:
    """Write what an oceanboat integrator takes from ``light`` (Whitted's ambient, the shadow
    roulette's threshold) into ``params``, its keys under ``prefix`` (call ``params.update()`` after)."""
    if f"{prefix}ambient.value" in params:
        params[f"{prefix}ambient.value"] = mi.Color3f(light.ambient.tolist())
    if f"{prefix}shadow_threshold" in params:  # the roulette follows the light's scale
        params[f"{prefix}shadow_threshold"] = shadow_threshold(light)


def _envmap_data(environment: np.ndarray, loaded_shape) -> np.ndarray:
    """The lat-long map as a loaded ``envmap`` holds it: wrapped by one column on each side.

    (``envmap`` pads its bitmap so that bilinear lookups wrap; written back unpadded,
    the map would lose a column at each edge and shift by one.)
    """
    if tuple(loaded_shape)[1] == environment.shape[1] + 2:
        return np.concatenate([environment[:, -1:], environment, environment[:, :1]], axis=1)
    return environment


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
