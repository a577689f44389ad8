"""Translate a validated :class:`~oceanboat.scene.Scene` into a Mitsuba scene dict.

See ``docs/architecture.md`` ("How the Mitsuba scene is built") for the
design: a water mesh (a square and two annuli around the camera,
:mod:`oceanboat.sea_mesh`) reaching past the horizon, the sun as a far
emissive sphere of the right angular size, the sky and the deep water as one
baked environment map, and the boat's three meshes. The same dict renders
under ``whitted`` and under ``path``; only the integrator entry differs.

Shape ids (the dict keys) are fixed, so that animations can update the scene
in place through ``mi.traverse``: ``water``, ``sun``, ``boat_hull``,
``boat_mast``, ``boat_sail``, ``sky``, ``sensor``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import ModuleType

import numpy as np

from oceanboat import sea_mesh
from oceanboat import sky as skymod
from oceanboat.sampling import multijitter_counts
from oceanboat.scene import Scene

#: Distance of the sun sphere from the camera (m): far enough that its
#: parallax over the scene is negligible, near enough for float32.
SUN_PROXY_DISTANCE = 1.0e6
#: Ids of the boat's shapes (the boat mask AOV keys on the ``boat_`` prefix).
BOAT_PARTS = ("hull", "mast", "sail")


@dataclass(frozen=True)
class Lighting:
    """The light of a scene, computed without Mitsuba (except for ``sunsky``).

    Attributes
    ----------
    sun_direction
        Unit vector toward the sun (world frame).
    sun_elevation_deg
        Geometric (or apparent) elevation of the sun's centre.
    sun_irradiance
        RGB direct normal irradiance at the ground (kW m⁻²), 0 below the horizon.
    sun_angular_radius
        Angular radius of the sun disc (rad).
    environment
        The baked lat-long map (H×W×3, kW m⁻² sr⁻¹).
    deep_water
        RGB radiance coming up out of deep water (kW m⁻² sr⁻¹).
    ambient
        RGB ambient radiance I_a of the Whitted model (kW m⁻² sr⁻¹).
    """

    sun_direction: np.ndarray
    sun_elevation_deg: float
    sun_irradiance: np.ndarray
    sun_angular_radius: float
    environment: np.ndarray
    deep_water: np.ndarray
    ambient: np.ndarray

    @property
    def sun_visible(self) -> bool:
        """Whether any of the sun disc is above the horizon."""
        return self.sun_elevation_deg > -math.degrees(self.sun_angular_radius)


def sun_position(scene: Scene):
    """The sun's position for the scene's place and time (see :mod:`oceanboat.sun`)."""
    from oceanboat.sun import sun_position as compute

    s = scene.sun
    return compute(s.datetime, s.latitude, s.longitude, model=s.model,
                   rotation_deg=s.rotation, refraction=s.refraction)


def _to_sunsky_frame(d: np.ndarray) -> np.ndarray:
    """World directions (…, 3) in the frame of Mitsuba's ``sunsky``.

    Its axes are measured to be +X south, +Y west, +Z up (its docs say X
    north): a mirrored compass. The sky's radiance depends only on angles to
    the zenith and to the sun, so mapping both the sun and the view directions
    with this mirror gives the right sky.
    """
    return np.stack([-d[..., 0], -d[..., 2], d[..., 1]], axis=-1)


def _sunsky_radiance(scene: Scene, directions: np.ndarray, sun_direction: np.ndarray,
                     sun_rgb_radiance: np.ndarray, mi: ModuleType) -> np.ndarray:
    """Mitsuba's Hosek–Wilkie sky (without its sun disc) at ``directions``.

    sunsky has its own radiometric units; its sky is scaled by the ratio of
    oceanboat's sun radiance to sunsky's own sun radiance (luminance), so the
    sky keeps its physical brightness relative to the sun.
    """
    import drjit as dr

    sun_local = _to_sunsky_frame(sun_direction).tolist()
    common = {"type": "sunsky", "sun_direction": sun_local, "turbidity": scene.sky.turbidity}
    sky_only = mi.load_dict({**common, "sun_scale": 0.0})
    sun_only = mi.load_dict({**common, "sky_scale": 0.0})

    def evaluate(emitter, dirs: np.ndarray) -> np.ndarray:
        flat = _to_sunsky_frame(dirs.reshape(-1, 3))
        si = dr.zeros(mi.SurfaceInteraction3f, flat.shape[0])
        si.wi = -mi.Vector3f(flat[:, 0], flat[:, 1], flat[:, 2])
        values = emitter.eval(si)
        return np.stack([np.array(values[i]) for i in range(3)], axis=-1)

    luminance = np.array([0.2126, 0.7152, 0.0722])
    own_sun = float(luminance @ evaluate(sun_only, sun_direction[None, :])[0])
    scale = float(luminance @ sun_rgb_radiance) / own_sun if own_sun > 0.0 else 0.0
    # Below the horizon Hosek-Wilkie is black; the band the map keeps above the
    # deep water must show the horizon's colour, as the gradient sky does.
    above = directions.copy()
    above[..., 1] = np.maximum(above[..., 1], 1e-3)
    above /= np.linalg.norm(above, axis=-1, keepdims=True)
    return evaluate(sky_only, above).reshape(directions.shape) * scale


def lighting(scene: Scene, mi: ModuleType | None = None) -> Lighting:
    """Sun, sky and deep-water light of ``scene`` (``mi`` only needed for ``sunsky``)."""
    from oceanboat.sun import sun_angular_radius_deg, sun_rgb_irradiance

    position = sun_position(scene)
    direction = np.asarray(position.direction, dtype=float)
    elevation = float(position.elevation_deg)
    radius = math.radians(sun_angular_radius_deg(scene.sun.distance, scene.sun.radius))
    irradiance = np.asarray(sun_rgb_irradiance(elevation, scene.sun.intensity), dtype=float)

    width, height = skymod.ENVMAP_SIZE
    directions = skymod.envmap_directions(width, height)
    # sunsky fails to load with the sun below the horizon (mitsuba3 issue 1777):
    # the constant sky stands in for it then.
    if scene.sky.model == "sunsky" and elevation > 0.5 and mi is not None:
        sky_radiance = _sunsky_radiance(scene, directions, direction,
                                        sun_radiance(irradiance, radius), mi)
        sky_irradiance = skymod.hemisphere_irradiance(directions, np.where(
            directions[..., 1:2] >= 0.0, sky_radiance, 0.0))
    else:
        sky = scene.sky
        sky_radiance, sky_irradiance = skymod.gradient_sky_light(
            tuple(c * sky.brightness for c in sky.color),
            tuple(c * sky.brightness for c in sky.horizon_color), sky.gradient)
    sun_on_ground = irradiance * max(direction[1], 0.0)
    deep_water = np.asarray(scene.water.color) * (sun_on_ground + sky_irradiance) / math.pi
    environment = skymod.bake_environment(sky_radiance, directions, deep_water)
    ambient = scene.sky.ambient * sky_irradiance / math.pi
    return Lighting(direction, elevation, irradiance, radius, environment, deep_water, ambient)


def _look_at(mi: ModuleType, scene: Scene):
    cam = scene.camera
    origin = np.asarray(cam.position, dtype=float)
    target = np.asarray(cam.target, dtype=float) if cam.target is not None else (
        origin + np.asarray(cam.direction, dtype=float))
    return mi.ScalarTransform4f().look_at(origin=origin.tolist(), target=target.tolist(),
                                          up=list(cam.up))


def sensor_dict(mi: ModuleType, scene: Scene) -> dict:
    """The camera, its sampler and its film."""
    r = scene.render
    if r.sampler == "independent":
        sampler = {"type": "independent", "sample_count": r.spp, "seed": r.seed}
    else:
        # jitter off gives the regular grid of the original's supersampling. The
        # count is that of the first pass (oceanboat.sampling), so that loading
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


def water_mesh(mi: ModuleType, scene: Scene):
    """The sea y = 0 (:mod:`oceanboat.sea_mesh`) as a ``mi.Mesh`` ``water`` with its BSDF."""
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
    from oceanboat.water import water_bsdf_dict

    w = scene.water
    pixel_angle = math.radians(scene.camera.fov) / scene.render.width
    return water_bsdf_dict(color=w.color, ior=w.ior, noise=w.noise, octaves=w.octaves,
                           persistence=w.persistence, frequency=w.frequency,
                           smoothing=w.smoothing, amplitude=w.amplitude,
                           wind_speed=scene.wind.speed, wind_direction_deg=scene.wind.direction,
                           rotation_deg=scene.sun.rotation, time=w.time, seed=scene.render.seed,
                           footprint_per_metre=pixel_angle,
                           camera=tuple(scene.camera.position))


def sun_transform(mi: ModuleType, scene: Scene, light: Lighting):
    """to_world of the sun sphere: SUN_PROXY_DISTANCE from the camera, right angular size."""
    centre = np.asarray(scene.camera.position) + SUN_PROXY_DISTANCE * light.sun_direction
    radius = SUN_PROXY_DISTANCE * math.tan(light.sun_angular_radius)
    return mi.ScalarTransform4f().translate(centre.tolist()).scale(radius)


def sun_radiance(irradiance: np.ndarray, angular_radius: float) -> np.ndarray:
    """Radiance of a sun disc (kW m⁻² sr⁻¹) of ``irradiance`` (kW m⁻²): E / solid angle."""
    return np.asarray(irradiance) / (2.0 * math.pi * (1.0 - math.cos(angular_radius)))


def _visible_sun_radiance(light: Lighting) -> np.ndarray:
    if not light.sun_visible:
        return np.zeros(3)
    return sun_radiance(light.sun_irradiance, light.sun_angular_radius)


def boat_dimensions(scene: Scene):
    """The scene's :class:`oceanboat.boat.BoatDimensions`."""
    from oceanboat.boat import BoatDimensions

    b = scene.boat
    return BoatDimensions(length=b.length, width=b.width, board_height=b.board_height,
                          nose_length=b.nose_length, mast_height=b.mast_height,
                          sail_width=b.sail_width, sail_height=b.sail_height)


def boat_meshes(scene: Scene):
    """The boat's trimesh meshes in the world frame, posed by the scene.

    The sail's boom follows the wind (:func:`oceanboat.wind.boom_angle`).
    """
    from oceanboat.boat import boat_meshes as build
    from oceanboat.wind import NO_GO_DEG, boom_angle, generic_polar, load_polar

    b, a = scene.boat, scene.animation
    # The sail luffs inside the same no-go zone that stops the boat.
    no_go = NO_GO_DEG
    if a.motion == "polar":
        no_go = (load_polar(a.polar) if a.polar else generic_polar()).no_go_deg
    return build(boat_dimensions(scene), position_xz=tuple(b.position), heading_deg=b.heading,
                 draft=b.draft, mass_kg=b.mass,
                 boom_angle_deg=boom_angle(b.heading, scene.wind.direction, no_go),
                 rotation_deg=scene.sun.rotation)


def boat_bsdfs(scene: Scene) -> dict[str, dict]:
    """The BSDF dicts of the boat's parts, as ``render.boat_bsdf`` asks (see :mod:`~oceanboat.materials`)."""
    from oceanboat.materials import material_bsdf_dict, stock_bsdf_dict

    b = scene.boat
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
    from oceanboat.boat import mitsuba_texcoords

    return {
        "vertex_positions": np.asarray(mesh.vertices, dtype=np.float32).ravel(),
        "faces": np.asarray(mesh.faces, dtype=np.uint32).ravel(),
        "vertex_normals": np.asarray(mesh.vertex_normals, dtype=np.float32).ravel(),
        # Mitsuba's v = 0 is the image's top row, trimesh's its bottom row.
        "vertex_texcoords": mitsuba_texcoords(mesh).ravel(),
    }


def to_mi_mesh(mi: ModuleType, name: str, mesh, bsdf: dict):
    """A ``mi.Mesh`` named ``name`` with the geometry of a trimesh mesh and a BSDF."""
    props = mi.Properties()
    props["bsdf"] = mi.load_dict(bsdf)
    result = mi.Mesh(name, len(mesh.vertices), len(mesh.faces), props=props,
                     has_vertex_normals=True, has_vertex_texcoords=True)
    params = mi.traverse(result)
    buffers = mesh_buffers(mesh)
    params["vertex_positions"] = mi.Float(buffers["vertex_positions"])
    params["faces"] = mi.UInt32(buffers["faces"])
    params["vertex_normals"] = mi.Float(buffers["vertex_normals"])
    params["vertex_texcoords"] = mi.Float(buffers["vertex_texcoords"])
    params.update()
    return result


def integrator_dict(scene: Scene, light: Lighting) -> dict:
    """The integrator entry: ``whitted`` (default) or Mitsuba's ``path``."""
    r = scene.render
    if r.integrator == "path":
        return {"type": "path", "max_depth": r.max_depth}
    return {"type": "whitted", "max_depth": r.max_depth, "consistent": r.consistent,
            "aovs": r.aovs, "ambient": light.ambient.tolist()}


def to_mitsuba_dict(scene: Scene, mi: ModuleType, light: Lighting | None = None) -> dict:
    """The Mitsuba scene dict of ``scene`` (load it with ``mi.load_dict``).

    Parameters
    ----------
    scene
        A validated scene.
    mi
        The ``mitsuba`` module with a variant set (:func:`oceanboat.runtime.load_mitsuba`).
    light
        Precomputed :func:`lighting`, to avoid computing it twice.
    """
    light = light or lighting(scene, mi)
    result: dict = {
        "type": "scene",
        "integrator": integrator_dict(scene, light),
        "sensor": sensor_dict(mi, scene),
        "sky": {"type": "envmap", "bitmap": mi.Bitmap(light.environment)},
        "water": water_mesh(mi, scene),
    }
    # The sun is always there, black below the horizon, so that an animation can
    # take it through sunset without reloading the scene.
    result["sun"] = {"type": "sphere", "to_world": sun_transform(mi, scene, light),
                     "emitter": {"type": "area", "radiance": {
                         "type": "rgb", "value": _visible_sun_radiance(light).tolist()}}}
    meshes = boat_meshes(scene)
    bsdfs = boat_bsdfs(scene)
    for part in BOAT_PARTS:
        result[f"boat_{part}"] = to_mi_mesh(mi, f"boat_{part}", getattr(meshes, part), bsdfs[part])
    return result


def update_parameters(params, old: Scene, new: Scene, mi: ModuleType,
                      light: Lighting) -> Lighting:
    """Change a loaded scene's parameters (``mi.traverse``) from ``old`` to ``new``.

    Only what differs is written: the camera, the sun and sky, the boat's pose
    and the water's parameters. Sizes and materials must not change (the
    :class:`~oceanboat.rendering.Renderer` checks that). ``light`` is the lighting
    of ``old``; the lighting of ``new`` is returned (recomputed only when the
    sun, the sky or the water's colour changed).
    """
    relit = (new.sun, new.sky, new.water.color) != (old.sun, old.sky, old.water.color)
    if relit:
        light = lighting(new, mi)
    if new.camera != old.camera:
        params["sensor.to_world"] = _look_at(mi, new)
        params["water.vertex_positions"] = mi.Float(water_vertex_positions(new))
    if relit or new.camera.position != old.camera.position:
        params["sun.to_world"] = sun_transform(mi, new, light)
    if relit:
        params["sun.emitter.radiance.value"] = mi.Color3f(_visible_sun_radiance(light).tolist())
        params["sky.data"] = mi.TensorXf(light.environment)
        if "integrator.ambient.value" in params:
            params["integrator.ambient.value"] = mi.Color3f(light.ambient.tolist())
    if (new.boat, new.wind.direction, new.animation) != (
            old.boat, old.wind.direction, old.animation):
        meshes = boat_meshes(new)
        for part in BOAT_PARTS:
            buffers = mesh_buffers(getattr(meshes, part))
            params[f"boat_{part}.vertex_positions"] = mi.Float(buffers["vertex_positions"])
            params[f"boat_{part}.vertex_normals"] = mi.Float(buffers["vertex_normals"])
    _update_water(params, water_bsdf(old), water_bsdf(new), mi)
    params.update()
    return light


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
