"""The light of a scene: the sun's direction and irradiance, the baked sky, the deep water.

:func:`lighting` computes a scene's :class:`Lighting` without Mitsuba for the gradient
and constant skies, and with Mitsuba's ``sunsky`` (evaluated here, scaled to the
sun's irradiance) for ``sky.model = "sunsky"``. :mod:`oceanboat.rendering.mitsuba_scene`
translates it into the scene dict's sun and ``sky_map`` emitter.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import ModuleType

import numpy as np

from oceanboat.scene.model import Scene
from oceanboat.sky import atmosphere as air
from oceanboat.sky import bake as sky_bake
from oceanboat.sky import envmap as skymod
from oceanboat.sky import twilight
from oceanboat.sky.atmosphere import turbidity_from_visibility
from oceanboat.sky.sun import scene_sun_position as sun_position
from oceanboat.sky.sun import sun_angular_radius_deg, sun_rgb_irradiance

#: World directions in sunsky's frame (:func:`oceanboat.sky.bake.to_sunsky_frame`).
_to_sunsky_frame = sky_bake.to_sunsky_frame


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
    white_plane
        RGB radiance of a white Lambertian plane facing up, lit by the sun and the sky:
        (E_sun·sin e + E_sky) / π (kW m⁻² sr⁻¹); the scale of the scene's light
        (:func:`shadow_threshold`).
    sun_transmittance
        Fraction of the sun's clear-sky beam that passes the fog layer (1 without fog).
    horizon_band
        The sky's horizon band (:func:`oceanboat.sky.envmap.band_directions`, R×B×3,
        kW m⁻² sr⁻¹), which the ``sky_map`` emitter shows next to the map.
    """

    sun_direction: np.ndarray
    sun_elevation_deg: float
    sun_irradiance: np.ndarray
    sun_angular_radius: float
    environment: np.ndarray
    deep_water: np.ndarray
    ambient: np.ndarray
    white_plane: np.ndarray
    sun_transmittance: float = 1.0
    horizon_band: np.ndarray | None = None

    @property
    def sun_visible(self) -> bool:
        """Whether any of the sun disc is above the horizon."""
        return self.sun_elevation_deg > -math.degrees(self.sun_angular_radius)


def sky_turbidity(scene: Scene) -> float:
    """``sky.turbidity``, or the turbidity that ``atmosphere.visibility`` implies."""

    if scene.sky.turbidity is not None:
        return scene.sky.turbidity
    return turbidity_from_visibility(scene.atmosphere.visibility)


def _sunsky_emitters(mi: ModuleType, sun_direction: np.ndarray, turbidity: float):
    """sunsky's sky alone and its sun alone, for a sun above the horizon."""
    sun_local = _to_sunsky_frame(np.asarray(sun_direction, dtype=float)).tolist()
    common = {"type": "sunsky", "sun_direction": sun_local, "turbidity": float(turbidity)}
    return mi.load_dict({**common, "sun_scale": 0.0}), mi.load_dict({**common, "sky_scale": 0.0})


def sunsky_eval(mi: ModuleType, emitter, directions: np.ndarray) -> np.ndarray:
    """Radiance of a ``sunsky`` emitter toward world ``directions`` (…, 3), RGB (…, 3)."""
    import drjit as dr

    flat = _to_sunsky_frame(np.asarray(directions, dtype=float).reshape(-1, 3))
    si = dr.zeros(mi.SurfaceInteraction3f, flat.shape[0])
    si.wi = -mi.Vector3f(flat[:, 0], flat[:, 1], flat[:, 2])
    values = emitter.eval(si)
    rgb = np.stack([np.array(values[i]) for i in range(3)], axis=-1)
    return rgb.reshape(np.shape(directions))


def sunsky_scale(mi: ModuleType, sun_only, sun_direction: np.ndarray,
                 sun_rgb_radiance: np.ndarray) -> float:
    """oceanboat's sun radiance over sunsky's own (luminance): sunsky's units → kW m⁻² sr⁻¹."""
    luminance = np.array([0.2126, 0.7152, 0.0722])
    own_sun = float(luminance @ sunsky_eval(mi, sun_only, sun_direction[None, :])[0])
    return float(luminance @ sun_rgb_radiance) / own_sun if own_sun > 0.0 else 0.0


def _sunsky_radiance(scene: Scene, sun_direction: np.ndarray,
                     sun_rgb_radiance: np.ndarray, mi: ModuleType) -> np.ndarray:
    """Mitsuba's Hosek–Wilkie sky (without its sun disc) at :func:`oceanboat.sky.envmap.sky_directions`, (N, 3).

    Scaled to oceanboat's sun (:meth:`oceanboat.sky.bake.SunskyBaker.radiance`).
    The sun must be above the horizon (sunsky fails to load below it, mitsuba3
    issue 1777): :func:`lighting` passes the twilight model's base elevation then.
    """
    baker = sky_bake.sunsky_baker(mi, *skymod.ENVMAP_SIZE)
    return baker.radiance(sun_direction, sky_turbidity(scene), sun_rgb_radiance)


def _raised_sun(direction: np.ndarray, elevation_deg: float) -> np.ndarray:
    """The unit vector of the sun's azimuth at ``elevation_deg`` (straight up if at the zenith)."""
    horizontal = np.array([direction[0], 0.0, direction[2]])
    norm = np.linalg.norm(horizontal)
    horizontal = horizontal / norm if norm > 1e-12 else np.array([1.0, 0.0, 0.0])
    h = math.radians(elevation_deg)
    return horizontal * math.cos(h) + np.array([0.0, math.sin(h), 0.0])


def _by_rows(sky: np.ndarray, rows: tuple, fn) -> np.ndarray:
    """``fn(part, per_row)`` on the map's and the band's parts of a sky at :func:`oceanboat.sky.envmap.sky_directions`.

    ``rows``: a value per row of each part, shaped (rows, 1) (:func:`oceanboat.sky.envmap.sky_row_up`):
    a function of elevation is then evaluated once per row, not per direction.
    """
    width, height = skymod.ENVMAP_SIZE
    out = np.empty_like(sky, dtype=np.float32)
    for part, row, target in zip(skymod.split_sky(sky, width, height), rows,
                                 skymod.split_sky(out, width, height), strict=True):
        target[...] = fn(part, row)
    return out


def _upper_irradiance(radiance: np.ndarray) -> np.ndarray:
    """Irradiance on y = 0 of a sky at :func:`oceanboat.sky.envmap.sky_directions` (RGB, kW m⁻²)."""
    return skymod.sky_irradiance(radiance, *skymod.ENVMAP_SIZE)


def _sky_map(scene: Scene, mi: ModuleType | None, direction: np.ndarray, elevation: float,
             radius: float):
    """The sky at :func:`oceanboat.sky.envmap.sky_directions` ((N, 3)) and its irradiance on y = 0, before any fog."""

    sky = scene.sky
    if sky.model == "sunsky" and mi is not None:
        base = twilight.TWILIGHT_BASE_ELEVATION_DEG
        if elevation >= base:
            radiance = _sunsky_radiance(scene, direction, sun_radiance(
                sun_rgb_irradiance(elevation, scene.sun.intensity), radius), mi)
        else:
            # Twilight: sunsky with the sun raised to the base elevation (at its
            # azimuth), darkened and turned blue by the USNO curve (oceanboat.sky.twilight).
            raised = _raised_sun(direction, base)
            radiance = _sunsky_radiance(scene, raised, sun_radiance(
                sun_rgb_irradiance(base, scene.sun.intensity), radius), mi)
            base_irradiance = _upper_irradiance(radiance)
            radiance = _by_rows(radiance, skymod.sky_row_up(*skymod.ENVMAP_SIZE),
                                lambda part, up: twilight.twilight_sky(part, base_irradiance,
                                                                       elevation, up))
        return radiance, _upper_irradiance(radiance)
    return skymod.gradient_sky_light(
        tuple(c * sky.brightness for c in sky.color),
        tuple(c * sky.brightness for c in sky.horizon_color), sky.gradient)


def lighting(scene: Scene, mi: ModuleType | None = None) -> Lighting:
    """Sun, sky and deep-water light of ``scene`` (``mi`` only needed for ``sunsky``).

    With ``sky.model = "sunsky"`` and the sun below
    :data:`oceanboat.sky.twilight.TWILIGHT_BASE_ELEVATION_DEG`, the sky is the
    twilight model (:mod:`oceanboat.sky.twilight`). A visibility below the haze
    that the sky model holds (:func:`oceanboat.sky.atmosphere.fog_excess_extinction`)
    greys the sky and dims the sun along its slant path through
    ``atmosphere.layer_height`` (:func:`oceanboat.sky.atmosphere.fog_sky`).
    """

    position = sun_position(scene)
    direction = np.asarray(position.direction, dtype=float)
    elevation = float(position.elevation_deg)
    radius = math.radians(sun_angular_radius_deg(scene.sun.distance, scene.sun.radius))
    irradiance = np.asarray(sun_rgb_irradiance(elevation, scene.sun.intensity), dtype=float)

    width, height = skymod.ENVMAP_SIZE
    sky_radiance, sky_irradiance = _sky_map(scene, mi, direction, elevation, radius)
    excess = air.fog_excess_extinction(scene.atmosphere.visibility)
    t_sun = 1.0
    if excess > 0.0:
        def fogged(part, elevations):
            return air.fog_sky(part, elevations, irradiance, elevation, sky_irradiance, excess,
                               scene.atmosphere.layer_height)

        sky_radiance = _by_rows(sky_radiance, skymod.sky_row_elevations_deg(width, height),
                                lambda part, elevations: fogged(part, elevations)[0])
        t_sun = fogged(sky_radiance[:1], np.zeros(1))[1]
        irradiance = irradiance * t_sun
        sky_irradiance = _upper_irradiance(sky_radiance)
    sun_on_ground = irradiance * max(direction[1], 0.0)
    white_plane = (sun_on_ground + sky_irradiance) / math.pi
    deep_water = np.asarray(scene.water.color) * white_plane
    deep_below = (skymod.DEEP_WATER_BELOW_SPECTRAL if scene.water.model == "spectral"
                  else skymod.DEEP_WATER_BELOW)
    environment = skymod.bake_environment(sky_radiance, skymod.envmap_directions(width, height),
                                          deep_water, deep_below)
    band = skymod.split_sky(sky_radiance, width, height)[1]
    ambient = scene.sky.ambient * sky_irradiance / math.pi
    return Lighting(direction, elevation, irradiance, radius, environment, deep_water, ambient,
                    white_plane, t_sun, band)


#: The shadow rays' Russian roulette starts below this fraction of the scene's white plane
#: (:attr:`Lighting.white_plane`, brightest channel): an emitter sample whose contribution is
#: smaller traces its shadow ray with a probability in proportion (``shadow_threshold`` of
#: ``whitted`` and ``hazy_path``; unbiased). 0.1 gives the default scene's 0.0045 kW m⁻² sr⁻¹
#: (the first wave's fixed 0.005, chosen there for speed); a fixed value rouletted nearly
#: every shadow ray of a twilight sky some 600 times darker.
SHADOW_ROULETTE_SHARE = 0.1


def shadow_threshold(light: Lighting) -> float:
    """The integrators' ``shadow_threshold`` [kW m⁻² sr⁻¹] for ``light``:
    :data:`SHADOW_ROULETTE_SHARE` of its white plane's brightest channel (0 in a black scene)."""
    return SHADOW_ROULETTE_SHARE * float(np.max(light.white_plane))



def sun_radiance(irradiance: np.ndarray, angular_radius: float) -> np.ndarray:
    """Radiance of a sun disc (kW m⁻² sr⁻¹) of ``irradiance`` (kW m⁻²): E / solid angle."""
    return np.asarray(irradiance) / (2.0 * math.pi * (1.0 - math.cos(angular_radius)))


__all__ = ["Lighting", "SHADOW_ROULETTE_SHARE", "lighting", "shadow_threshold", "sky_turbidity", "sun_radiance",
           "sunsky_eval", "sunsky_scale"]
