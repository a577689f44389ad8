"""The spectral sea of a scene: its :class:`~oceanboat.sea.waves.Ocean`, mesh and BSDF data.

The domain adapter between the scene model and the sea: it reads the
scene's ``wind`` and ``water`` groups, builds (and caches) the ocean, and gives
the renderer what it draws — the displaced mesh around the camera
(:mod:`oceanboat.sea.mesh`) and the parameters of the ``spectral_water``
BSDF (the cascades' slope fields and the slope budget). Nothing here imports
Mitsuba; :mod:`oceanboat.rendering.mitsuba_scene` wraps the arrays.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from oceanboat.sea import foam
from oceanboat.sea import mesh as sea_mesh
from oceanboat.sea.spectrum import SeaState, cox_munk_slope_variance
from oceanboat.sea.waves import CASCADE_RATIO, Ocean, bilinear


def wind_toward(direction_from_deg: float, rotation_deg: float = 0.0) -> float:
    """World angle [rad] from +x toward +z of a compass direction something comes FROM, reversed."""
    return math.radians((direction_from_deg + 180.0 - rotation_deg) % 360.0)


def sea_state(scene) -> SeaState:
    """The :class:`SeaState` of a validated scene."""
    w = scene.water
    rotation = scene.sun.rotation
    return SeaState(
        wind_speed=scene.wind.speed,
        wind_toward=wind_toward(scene.wind.direction, rotation),
        spectrum=w.spectrum,
        omega_c=w.wave_age,
        fetch=w.fetch,
        depth=math.inf if w.depth is None else w.depth,
        swell_height=w.swell_height,
        swell_period=w.swell_period,
        swell_toward=wind_toward(w.swell_direction, rotation),
    )


@functools.lru_cache(maxsize=4)
def _ocean(state: SeaState, seed: int, resolution: int, cascades: int, tile: float | None,
           choppiness: float) -> Ocean:
    return Ocean(state, seed=seed, resolution=resolution, cascades=cascades, tile=tile,
                 choppiness=choppiness)


def ocean_for(scene) -> Ocean:
    """The scene's ocean (cached: an animation's frames share it)."""
    w = scene.water
    return _ocean(sea_state(scene), w.seed, w.resolution, w.cascades, w.tile, w.choppiness)


@functools.lru_cache(maxsize=8)
def _grid(camera_height_bucket: float) -> sea_mesh.PolarGrid:
    return sea_mesh.polar_grid(camera_height_bucket)


def grid_for(camera_height: float) -> sea_mesh.PolarGrid:
    """The polar grid for a camera height [m].

    Below ~14 m the grid reaches :data:`~oceanboat.sea.mesh.MIN_OUTER_RADIUS`
    whatever the height, so one topology serves every such camera (a camera
    riding the swell, an animation updating in place). Higher cameras get the
    grid of the next power of two of their height.
    """
    h = abs(float(camera_height))
    if sea_mesh.HORIZON_MARGIN * sea_mesh.horizon_distance(h) <= sea_mesh.MIN_OUTER_RADIUS:
        return _grid(0.0)
    return _grid(2.0 ** math.ceil(math.log2(h)))


@dataclass(frozen=True)
class SeaFrame:
    """What the renderer draws of the sea at one time.

    Attributes
    ----------
    positions : (V, 3) float32
        Displaced vertex positions [m] (world frame).
    texcoords : (V, 2) float32
        Undisplaced (x, z) relative to ``origin`` [m].
    faces : (F, 3) uint32
        Triangles (fixed for a camera height bucket).
    origin : (float, float)
        World (x, z) [m] of the texture coordinates' zero.
    fields : list of (N, N, 4) float32
        Per cascade: ∂η/∂x, ∂η/∂z, λ∇·D̃ (the whitecaps' past-averaged squeeze,
        :func:`oceanboat.sea.foam.memory_fields`; 0 on the cascades that make no whitecaps), 0.
    wake : (V, 3) float32
        The boat's wake slopes and foam trail (∂h/∂x, foam 0–1, ∂h/∂z) at the vertices (the
        BSDF's ``wake`` image, :func:`wake_image`: the BSDF adds the slopes to its normal
        map and the foam to its whitecaps); zeros without a wake.
    """

    positions: np.ndarray
    texcoords: np.ndarray
    faces: np.ndarray
    origin: tuple[float, float]
    fields: list
    wake: np.ndarray


def sea_frame(ocean: Ocean, camera_position, t: float,
              foam_memory: float = foam.DEFAULT_MEMORY) -> SeaFrame:
    """The displaced mesh and the slope and foam fields of ``ocean`` at time ``t`` [s] around a camera.

    ``foam_memory``: the whitecaps' memory T [s] (``water.foam_persistence``; 0: no foam field).
    Without the boat's wake (``wake`` all zeros): :func:`oceanboat.sea.wake.with_wake` adds it.
    """
    cx, cy, cz = (float(c) for c in camera_position)
    grid = grid_for(cy)
    fields = ocean.fields(t)
    k_mid = [_k_mid(c) for c in ocean.cascades]
    weights = sea_mesh.geometry_weights(grid.spacing, k_mid)
    x = grid.offsets[:, 0] + cx
    z = grid.offsets[:, 1] + cz
    displacement = np.zeros((len(x), 3))
    for i, (cascade, f) in enumerate(zip(ocean.cascades, fields, strict=True)):
        near = weights[:, i] > 0.0
        if not near.any():
            continue
        values = bilinear(f[..., [6, 5, 7]], x[near] / cascade.size, z[near] / cascade.size)
        displacement[near] += weights[near, i:i + 1] * values
    positions = np.column_stack([x + displacement[:, 0],
                                 displacement[:, 1] - sea_mesh.earth_drop(grid.radii),
                                 z + displacement[:, 2]])
    return SeaFrame(positions.astype(np.float32), grid.offsets.astype(np.float32), grid.faces,
                    (cx, cz), _texture_fields(ocean, fields, t, foam_memory),
                    np.zeros((len(x), 3), dtype=np.float32))


def _texture_fields(ocean: Ocean, fields, t: float, foam_memory: float) -> list[np.ndarray]:
    """The BSDF's textures: the slopes of ``fields`` and the whitecaps' squeeze (channel 2)."""
    squeeze = foam.memory_fields(ocean, float(t), foam_memory) if foam_memory > 0 else ()
    result = []
    for c, f in enumerate(fields):
        texture = np.zeros((*f.shape[:2], 4), dtype=np.float32)
        texture[..., :2] = f[..., :2]
        if c < len(squeeze):
            texture[..., 2] = squeeze[c]
        result.append(texture)
    return result


def wake_image(frame: SeaFrame, camera_height: float) -> np.ndarray:
    """``frame.wake`` as the BSDF's ``wake`` image (rings, spokes, 4) on the grid of ``camera_height`` [m].

    The BSDF reads it at each hit's undisplaced polar coordinates
    (:func:`oceanboat.sea.mesh.ring_coordinates`), bilinearly between the
    vertices' values, where a mesh attribute would cost a call through the shape.
    """
    return sea_mesh.ring_texture(grid_for(camera_height), frame.wake)


def _k_mid(cascade) -> float:
    """Mid-band wavenumber [rad/m] of a cascade (geometric mean; band 0 from its top)."""
    low = cascade.k_low if cascade.k_low > 0 else cascade.k_high / CASCADE_RATIO
    return math.sqrt(low * cascade.k_high)


def bsdf_parameters(scene, ocean: Ocean, origin) -> dict:
    """The scalar parameters of the ``spectral_water`` BSDF for ``scene`` (no bitmaps, no type)."""
    w = scene.water
    sigma_u2, sigma_c2 = cox_munk_slope_variance(scene.wind.speed)
    variances = ocean.band_slope_variance(w.time)
    result = {
        "int_ior": w.ior,
        "cascades": len(ocean.cascades),
        "roughness": w.roughness,
        "sigma_u2": float(sigma_u2),
        "sigma_c2": float(sigma_c2),
        "wind_angle": ocean.state.wind_toward,
        "footprint_per_metre": math.radians(scene.camera.fov) / scene.render.width,
        "camera_x": float(scene.camera.position[0]),
        "camera_y": float(scene.camera.position[1]),
        "camera_z": float(scene.camera.position[2]),
        # Foam where J_T = 1 + Σ channel 2 < 1 − A_thr/T (oceanboat.sea.foam: one threshold).
        "foam_threshold": (foam.jacobian_threshold(w.foam_persistence)
                           if w.foam and w.foam_persistence > 0 else -1.0e9),
        "foam_edge": foam.EDGE,
    }
    result["wake_inner"], result["wake_growth"] = sea_mesh.ring_growth(grid_for(scene.camera.position[1]))
    for c, cascade in enumerate(ocean.cascades):
        result[f"size_{c}"] = cascade.size
        result[f"k_mid_{c}"] = _k_mid(cascade)
        result[f"offset_u_{c}"] = (origin[0] / cascade.size) % 1.0
        result[f"offset_v_{c}"] = (origin[1] / cascade.size) % 1.0
        result[f"var_u_{c}"] = float(variances[c, 0])
        result[f"var_c_{c}"] = float(variances[c, 1])
    return result


__all__ = ["SeaFrame", "bsdf_parameters", "grid_for", "ocean_for", "sea_frame", "sea_state",
           "wake_image", "wind_toward"]
