"""The files of an export that are not XML: the water's meshes and maps, the boat's meshes, textures.

:mod:`oceanboat.jobs.export` writes ``scene.xml`` from what these functions
write and return. The water is a list of :class:`WaterPiece` (a PLY and the
maps its stock BSDF reads); how each piece is built is in
:func:`noise_water_pieces` (the noise water: flat rings, see
:mod:`oceanboat.jobs.export`) and :func:`spectral_sea_pieces` (the spectral
sea: the renderer's own displaced mesh, cut into bands, with baked maps).

**The spectral sea.** The export writes the very mesh oceanboat draws
(:func:`oceanboat.rendering.mitsuba_scene._spectral_sea`: the displaced polar
grid with the round-Earth drop, the wake's heights and the dry cockpit wells;
the same float32 vertices and triangles, face normals as in the renderer), cut
along its rings into bands: band k holds the triangles within the square of
half-size R_k of :func:`ring_layout` (R₀ = max(4 h, 4 m), doubling), the last band
the rest out to the mesh's edge past the horizon. Each band's uv are its
vertices' undisplaced (Lagrangian) offsets from the camera, rotated so that u
runs along the wind and scaled into the band's square, and each band has
N×N bitmaps over that square holding, per texel, what ``spectral_water``
computes at the point of the mesh there (:func:`spectral_texels`, evaluated by
the plugin's own kernel at the texel's Lagrangian offset and at its displaced
position, which sets the cascades' footprint weights):

* ``water_normal_K.exr``: the plugin's normal normalize(−∂η/∂x, 1, −∂η/∂z) (the
  weighted cascades plus the wake's slopes) expressed in the shading frame of
  the triangle under the texel (stock ``normalmap`` perturbs the triangle's
  frame: n the face normal, s the Gram–Schmidt of ∂p/∂u), encoded (n + 1)/2;
* ``water_alpha_u_K.exr``, ``water_alpha_v_K.exr``: α = √(2σ²) of the
  unresolved slopes along and across the wind, for stock Beckmann
  ``roughdielectric``'s ``alpha_u`` / ``alpha_v`` (its α_u axis is the perturbed
  frame's s: ∂p/∂u, the wind, as the plugin's);
* ``water_foam_K.exr`` (whitecaps or the wake's foam on): the foam cover, the
  weight of a stock ``blendbsdf`` between the water and a two-sided Lambertian
  of albedo :data:`~oceanboat.sea.foam.FOAM_ALBEDO`.

The last band's bitmaps are coarse (the sea there is flat, its normal the
vertical in the slightly curved triangles' frames, its α the whole Cox–Munk
budget); its foam, whose patches are far below a pixel there, is their mean
cover (:func:`mean_foam_cover`), a constant.

What differs from ``spectral_water`` (measured in docs/spectral_sea.md, "Known
limits"): bilinear texels, which within one texel of a triangle's edge blend the
normal stored in that triangle's frame with its neighbour's (where the wave
geometry folds the triangles against each other, up to 0.09 rad; rms 6·10⁻³ rad
over the camera's hits at 128×72, 7·10⁻⁴ rad away from the edges); α_u along
∂p/∂u, which the choppy displacement shears off the wind by a few degrees; the
far whitecaps' mean cover. The side tests (which hemisphere ``wo`` lies in), the
mirroring of a normal facing away from the viewer and the foam's Lambertian are
those of the plugin: both shade with the triangle's face normal.
"""

from __future__ import annotations

import math
import shutil
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from oceanboat.rendering import mitsuba_scene as ms
from oceanboat.rendering import outputs
from oceanboat.scene.model import Scene
from oceanboat.sea import flat_mesh as sea_mesh
from oceanboat.sea import mesh as polar_mesh
from oceanboat.sea import surface
from oceanboat.sea.foam import FOAM_ALBEDO, cover
from oceanboat.sea.noise import octave_lattices, octave_noise
from oceanboat.sea.water import FADE_END, FADE_START, MIN_COS, octave_drift
from oceanboat.sky import envmap as skymod

#: Stock adapters the noise water's rings can use (see :mod:`oceanboat.jobs.export`).
WATER_MAPS = ("normalmap", "bumpmap")
#: Texels per side of a ring bitmap: limits.
RING_RESOLUTION = (64, 2048)
#: Texels per camera pixel footprint at ring 1's inner edge (there, footprint / texel =
#: footprint_per_metre · N). With 1.5 the bilinear normals left the near water 1.4× the
#: noise from oceanboat's path render at 128×72, 4096 spp; with 6, within it (1.05×).
TEXELS_PER_FOOTPRINT = 6.0
#: Most rings (the last ends at R₀·2^(MAX_RINGS−1)).
MAX_RINGS = 10
#: Smallest half-size of ring 0 [m], and its ratio to the camera height.
RING0_MIN, RING0_PER_HEIGHT = 4.0, 4.0
#: Texels per side of the spectral sea's last (far, flat) band's bitmaps.
FAR_RESOLUTION = 256
#: Texel rows baked at a time (bounds the memory of a 2048² bake).
BAKE_ROWS = 256
#: ``sky.exr`` has this many times the rows of oceanboat's map (columns unchanged): see
#: :func:`sky_bitmap`. 8: 2049 × 512 texels (12 MB), 0.09° rows.
SKY_ROW_FACTOR = 8
#: Points drawn to estimate the far sea's mean foam cover.
FOAM_SAMPLES = 1 << 16


@dataclass(frozen=True)
class WaterPiece:
    """One water shape of the export: a PLY and what its stock BSDF reads.

    Attributes
    ----------
    id : str
        The shape's XML id.
    mesh : str
        Its PLY file (relative to the export folder).
    normalmap, heightmap : str or None
        A bitmap for stock ``normalmap`` (normals in the shading frame, (n + 1)/2)
        or ``bumpmap`` (height [m]); neither: the bare BSDF.
    alpha : (number or str, number or str) or None
        Beckmann (α_u, α_v) of stock ``roughdielectric``, numbers or bitmap files
        (raw); ``None``: stock smooth ``dielectric``.
    foam : number, str or None
        Foam cover 0–1 (a number or a bitmap file): the weight of a ``blendbsdf``
        with a two-sided Lambertian of albedo ``foam_albedo``; ``None``: no foam.
    """

    id: str
    mesh: str
    normalmap: str | None = None
    heightmap: str | None = None
    alpha: tuple | None = None
    foam: float | str | None = None
    foam_albedo: float = FOAM_ALBEDO


# -- the noise water's height field -------------------------------------------------------------

def water_height(water: dict, x: np.ndarray, z: np.ndarray) -> np.ndarray:
    """The height [m] y = Σ_i a·p^i·fade_i·n_i(x, z) of ``perlin_water`` at world (x, z).

    Parameters
    ----------
    water
        The ``perlin_water`` dict (:func:`oceanboat.rendering.mitsuba_scene.water_bsdf`).
        Its camera and ``footprint_per_metre`` (0: none) set the far-field fading,
        as in the plugin: the footprint d·fpm / max(|y_cam|/d, MIN_COS) at distance d.
    x, z
        World coordinates [m] (north, east), arrays of one shape.
    """
    stretch = (water["stretch_along"], water["stretch_across"])
    drift = octave_drift(water["time"], octaves=water["octaves"], frequency=water["frequency"],
                         stretch=stretch)
    origin = (water["camera_x"], water["camera_z"])
    lattices = octave_lattices(octaves=water["octaves"], persistence=water["persistence"],
                               frequency=water["frequency"], seed=water["seed"],
                               angle_deg=water["wind_angle"], stretch=stretch, drift=drift,
                               origin=origin)
    dx = np.asarray(x, dtype=np.float64) - origin[0]
    dz = np.asarray(z, dtype=np.float64) - origin[1]
    footprint = np.zeros(np.broadcast(dx, dz).shape)
    if water["footprint_per_metre"] > 0.0:
        height = abs(water["camera_y"])
        dist = np.maximum(np.sqrt(dx ** 2 + height ** 2 + dz ** 2), 1e-6)
        footprint = dist * water["footprint_per_metre"] / np.maximum(height / dist, MIN_COS)
    total = np.zeros_like(footprint)
    for lat in lattices:
        t = np.clip((footprint * lat.wavenumber - FADE_START) / (FADE_END - FADE_START), 0, 1)
        weight = water["amplitude"] * lat.weight * (1.0 - t * t * (3.0 - 2.0 * t))
        if np.any(weight > 0):
            total += weight * octave_noise(lat, dx, dz, kind=water["noise"],
                                           smoothing=water["smoothing"])
    return total


def plugin_normals(mi, water: dict, x: np.ndarray, z: np.ndarray) -> np.ndarray:
    """``perlin_water``'s own normals [unit, world (x, y, z), last axis] at world (x, z) [m].

    Evaluated by the plugin's kernel (its ``height_gradient``, with the far-field
    fading of each point), so the bake is exactly what oceanboat renders. These
    are the normals before the view-dependent flip of a normal facing away from
    the viewer, which stock ``normalmap`` (``flip_invalid_normals``) and the
    plugin both apply at render time.
    ``mi`` has a variant set and oceanboat's plugins registered.
    """
    import drjit as dr

    bsdf = mi.load_dict(water)
    si = dr.zeros(mi.SurfaceInteraction3f, x.size)
    si.p = mi.Point3f(x.astype(np.float32).ravel(), 0.0, z.astype(np.float32).ravel())
    gx, gz = (np.array(g, dtype=np.float64).reshape(x.shape) for g in bsdf.height_gradient(si))
    normal = np.stack([-gx, np.ones_like(gx), -gz], axis=-1)
    return normal / np.linalg.norm(normal, axis=-1, keepdims=True)


def fade_distance(water: dict, camera_height: float) -> float:
    """Distance [m] beyond which the plugin's fading has removed every octave (camera rays)."""
    fpm = water["footprint_per_metre"]
    if fpm <= 0.0:
        return math.inf
    if water["type"] == "spectral_water":
        # The longest band fades out at footprint·k_mid/2π = FADE_END.
        slowest = water["k_mid_0"] / (2.0 * math.pi)
        return math.sqrt(FADE_END * max(abs(camera_height), 1e-3) / (fpm * slowest))
    slowest = water["frequency"] * min(water["stretch_along"], water["stretch_across"])
    # The fade uses each octave's largest wavenumber ≥ this; footprint·k ≥ FADE_END kills it.
    return math.sqrt(FADE_END * max(abs(camera_height), 1e-3) / (fpm * slowest))


def ring_layout(scene: Scene, water: dict, reach: float = 0.0) -> tuple[list[float], int]:
    """Outer half-sizes [m] of the water rings and the texels per ring side.

    The rings double until the plugin's fading has removed every octave
    (:func:`fade_distance`) and they reach ``reach`` [m] (e.g. the wake's extent).
    """
    height = abs(scene.camera.position[1])
    r0 = max(RING0_MIN, RING0_PER_HEIGHT * height)
    fpm = water["footprint_per_metre"]
    low, high = RING_RESOLUTION
    wanted = TEXELS_PER_FOOTPRINT / fpm if fpm > 0 else high
    n = int(min(high, max(low, 2 ** math.ceil(math.log2(max(wanted, 1.0))))))
    limit = max(fade_distance(water, height), reach)
    radii = [r0]
    while len(radii) < MAX_RINGS and radii[-1] < limit:
        radii.append(radii[-1] * 2.0)
    return radii, n


# -- files ---------------------------------------------------------------------------------------

def write_ply(path: Path, vertices: np.ndarray, faces: np.ndarray,
              uv: np.ndarray | None = None) -> None:
    """A binary little-endian PLY (trimesh's writer) with positions, optional uv (as float
    vertex properties ``u``, ``v``, which Mitsuba's ``ply`` reads), and triangles."""
    import trimesh

    attributes = {} if uv is None else {"u": np.asarray(uv[:, 0], dtype=np.float32),
                                        "v": np.asarray(uv[:, 1], dtype=np.float32)}
    mesh = trimesh.Trimesh(np.asarray(vertices, dtype=np.float32), np.asarray(faces),
                           process=False, vertex_attributes=attributes)
    outputs.atomic_write_bytes(path, mesh.export(file_type="ply", encoding="binary"))


def save_bitmap(mi, path: Path, pixels: np.ndarray) -> None:
    """``pixels`` (H, W, C) as a float32 bitmap (EXR), written atomically."""
    bitmap = mi.Bitmap(np.ascontiguousarray(pixels, dtype=np.float32))
    outputs.atomic_write(path, lambda tmp: bitmap.write(str(tmp)))


def copy_texture(path, out: Path, name: str) -> str:
    """Copy a texture file to ``textures/{name}.suffix`` in ``out``; its relative path."""
    source = Path(path)
    target = f"textures/{name}{source.suffix.lower()}"
    outputs.atomic_write(out / target, lambda tmp: shutil.copyfile(source, tmp))
    return target


def write_boat_meshes(mi, scene: Scene, out: Path, prefix: str) -> dict[str, str]:
    """The scene's boat, a PLY per render shape (``meshes/{prefix}{part}.ply``): part → file."""
    meshes = ms.boat_shapes(scene)
    files = {}
    for part in ms.boat_parts(scene):
        mesh = ms.to_mi_mesh(mi, f"{prefix}{part}", meshes[part], {"type": "diffuse"})
        name = f"meshes/{prefix}{part}.ply"
        outputs.atomic_write(out / name, lambda tmp, m=mesh: m.write_ply(str(tmp)))
        files[part] = name
    return files


def sky_bitmap(mi, light) -> np.ndarray:
    """The environment for stock ``envmap``: oceanboat's ``sky_map`` evaluated on a finer lat-long.

    ``sky_map`` shows the baked map bilinearly, except within 2.8° above the
    horizon, where it reads a band whose rows crowd toward the horizon
    (Hosek–Wilkie's radiance rises like √(sin e) there, which the map's 0.7°
    rows cannot follow). Stock ``envmap`` has only the map: this returns
    ``sky_map``'s own radiance (its kernel) at the texels of a map with
    :data:`SKY_ROW_FACTOR` times the rows, (rows − 1)·k + 1 × the same columns.
    Outside the band the finer map's bilinear interpolation is the coarse map's
    exactly (its rows include the coarse rows); in the band it follows the
    band's curve in 0.09° steps. Returns (H', W, 3) float32, linear.
    """
    import drjit as dr

    height, width = light.environment.shape[:2]
    rows = (height - 1) * SKY_ROW_FACTOR + 1
    emitter = mi.load_dict(ms.sky_dict(mi, light))
    d = skymod.envmap_directions(width, rows).reshape(-1, 3).astype(np.float32)
    radiance = emitter._radiance(mi.Vector3f(d[:, 0], d[:, 1], d[:, 2]), mi.Bool(True))
    dr.eval(radiance)
    return np.stack([np.array(c) for c in radiance], axis=-1).reshape(rows, width, 3).astype(np.float32)


# -- the noise water -----------------------------------------------------------------------------

def noise_water_pieces(mi, scene: Scene, out: Path, water_map: str) -> list[WaterPiece]:
    """The noise water as flat square rings with baked maps, and the flat far sea."""
    water = ms.water_bsdf(scene)
    cx, cy, cz = (float(c) for c in scene.camera.position)
    radii, n = ring_layout(scene, water)
    pieces, inner = [], 0.0
    for k, outer in enumerate(radii):
        texel = 2.0 * outer / n
        centres = (np.arange(n) + 0.5) * texel - outer
        zz, xx = np.meshgrid(cz + centres, cx + centres, indexing="ij")  # row = v = z
        vertices, faces = sea_mesh.square_annulus(cx, cz, inner, outer)
        uv = np.column_stack([(vertices[:, 0] - (cx - outer)) / (2.0 * outer),
                              (vertices[:, 2] - (cz - outer)) / (2.0 * outer)])
        mesh_name = f"meshes/water_ring_{k}.ply"
        write_ply(out / mesh_name, vertices, faces, uv)
        if water_map == "bumpmap":
            tex_name = f"textures/water_height_{k}.exr"
            save_bitmap(mi, out / tex_name, water_height(water, xx, zz)[..., None])
            pieces.append(WaterPiece(f"water_ring_{k}", mesh_name, heightmap=tex_name))
        else:
            normal = plugin_normals(mi, water, xx, zz)
            # normalmap's values are in the ring's shading frame: s = dp_du = +x,
            # t = n × s = −z, n = +y (measured on these meshes), encoded (n + 1)/2.
            local = np.stack([normal[..., 0], -normal[..., 2], normal[..., 1]], axis=-1)
            tex_name = f"textures/water_normal_{k}.exr"
            save_bitmap(mi, out / tex_name, 0.5 * (local + 1.0))
            pieces.append(WaterPiece(f"water_ring_{k}", mesh_name, normalmap=tex_name))
        inner = outer
    # Annuli of ratio ≤ 2 out to oceanboat's own sea edge: one annulus from tens of
    # metres to 10⁶ m would be made of slivers whose float32 intersection is wrong
    # by tens of metres (measured: rays hit the hole).
    half = sea_mesh.sea_radii(cy)[-1]
    steps = max(1, math.ceil(math.log2(half / inner)))
    vertices, faces = sea_mesh.nested_annuli(cx, cz, list(np.geomspace(inner, half, steps + 1)))
    write_ply(out / "meshes/water_far.ply", vertices, faces)
    return pieces + [WaterPiece("water_far", "meshes/water_far.ply")]


# -- the spectral sea ----------------------------------------------------------------------------

def _face_frames(positions: np.ndarray, uv: np.ndarray, faces: np.ndarray):
    """Per triangle: Mitsuba's shading frame (s, t, n) (each (F, 3)) of a face-normal mesh.

    n = normalize((p1 − p0) × (p2 − p0)); s = the Gram–Schmidt of ∂p/∂u against n
    (Mitsuba's mesh intersection and ``SurfaceInteraction.initialize_sh_frame``); t = n × s.
    """
    p = positions[faces].astype(np.float64)
    w = uv[faces].astype(np.float64)
    dp0, dp1 = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
    duv0, duv1 = w[:, 1] - w[:, 0], w[:, 2] - w[:, 0]
    n = np.cross(dp0, dp1)
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    det = duv0[:, 0] * duv1[:, 1] - duv0[:, 1] * duv1[:, 0]
    dp_du = (duv1[:, 1:2] * dp0 - duv0[:, 1:2] * dp1) / det[:, None]
    s = dp_du - n * np.sum(n * dp_du, axis=1, keepdims=True)
    s /= np.linalg.norm(s, axis=1, keepdims=True)
    return s, np.cross(n, s), n


@dataclass(frozen=True)
class _Sea:
    """What the spectral bake needs: the plugin, the renderer's mesh and the wind axes."""

    bsdf: object
    frame: surface.SeaFrame
    grid: polar_mesh.PolarGrid
    along: np.ndarray   # (2,): the wind's (x, z) direction: u
    across: np.ndarray  # (2,): (sin θ, −cos θ): v, horizontal part of t = y × s
    foam_on: bool
    threshold: float
    edge: float


def spectral_texels(mi, sea: _Sea, a: np.ndarray, b: np.ndarray, frames) -> dict[str, np.ndarray]:
    """What ``spectral_water`` computes at the mesh points of Lagrangian offsets a·along + b·across.

    ``a``, ``b`` [m]: arrays of one shape (…); ``frames``: :func:`_face_frames` of the
    mesh (with the bake's uv). Returns ``normal`` (…, 3): the plugin's normal in the
    shading frame of the triangle under each point, ``alpha_u``, ``alpha_v`` (…), and
    ``foam`` (…): the cover (zeros without foam).
    """
    import drjit as dr

    ox = a * sea.along[0] + b * sea.across[0]
    oz = a * sea.along[1] + b * sea.across[1]
    face, bary = polar_mesh.locate(sea.grid, ox, oz)
    outside = face < 0  # the far square's corners, beyond the mesh's disc: never looked up
    face = np.where(outside, 0, face)
    corners = sea.grid.faces[face].astype(np.int64)
    p = np.einsum("...i,...ij->...j", bary, sea.frame.positions[corners].astype(np.float64))
    si = dr.zeros(mi.SurfaceInteraction3f, ox.size)
    si.p = mi.Point3f(*(p[..., i].astype(np.float32).ravel() for i in range(3)))
    si.uv = mi.Point2f(ox.astype(np.float32).ravel(), oz.astype(np.float32).ravel())
    # The plugin's slopes hold the wake's (its ``wake`` image at si.uv), the last its foam trail.
    gx, gz, un_u, un_c, jacobian, trail = (np.array(v, dtype=np.float64).reshape(ox.shape)
                                           for v in sea.bsdf.slopes(si))
    world = np.stack([-gx, np.ones_like(gx), -gz], axis=-1)
    world /= np.linalg.norm(world, axis=-1, keepdims=True)
    s, t, n = (f[face] for f in frames)
    local = np.stack([np.sum(world * s, -1), np.sum(world * t, -1), np.sum(world * n, -1)], -1)
    local[outside] = (0.0, 0.0, 1.0)
    foam = np.zeros_like(gx)
    if sea.foam_on:
        foam = np.maximum(cover(jacobian, sea.threshold, max(sea.edge, 1e-6)), np.clip(trail, 0.0, 1.0))
    foam[outside] = 0.0
    return {"normal": local, "alpha_u": np.sqrt(2.0 * un_u), "alpha_v": np.sqrt(2.0 * un_c),
            "foam": foam}


def mean_foam_cover(mi, sea: _Sea, radius: float, seed: int = 0) -> float:
    """Mean foam cover of the whitecaps over the disc of ``radius`` [m] (points drawn at random)."""
    if not sea.foam_on:
        return 0.0
    rng = np.random.default_rng(seed)
    r = radius * np.sqrt(rng.uniform(0.0, 1.0, FOAM_SAMPLES))
    phi = rng.uniform(0.0, 2.0 * np.pi, FOAM_SAMPLES)
    frames = _face_frames(sea.frame.positions, sea.frame.texcoords, sea.grid.faces)
    return float(spectral_texels(mi, sea, r * np.cos(phi), r * np.sin(phi), frames)["foam"].mean())


def _bake_square(mi, sea: _Sea, half: float, n: int, frames) -> dict[str, np.ndarray]:
    """:func:`spectral_texels` at the N×N texel centres of the square of half-size ``half`` [m]
    (row = v = across, column = u = along)."""
    centres = (np.arange(n) + 0.5) * (2.0 * half / n) - half
    parts = []
    for start in range(0, n, BAKE_ROWS):
        b, a = np.meshgrid(centres[start:start + BAKE_ROWS], centres, indexing="ij")
        parts.append(spectral_texels(mi, sea, a, b, frames))
    return {key: np.concatenate([p[key] for p in parts]) for key in parts[0]}


def spectral_sea_pieces(mi, scene: Scene, out: Path) -> list[WaterPiece]:
    """The spectral sea as the renderer's displaced mesh in bands, with baked maps (module docstring)."""
    ocean, frame = ms._spectral_sea(scene)
    water = ms.spectral_water_bsdf(mi, scene, ocean, frame)
    theta = water["wind_angle"]
    foam_on = bool(water["roughness"]) and (water["foam_threshold"] > -1e8
                                            or bool(np.any(frame.wake[:, 1] > 0.0)))
    sea = _Sea(mi.load_dict(water), frame, surface.grid_for(scene.camera.position[1]),
               np.array([math.cos(theta), math.sin(theta)]),
               np.array([math.sin(theta), -math.cos(theta)]), foam_on,
               water["foam_threshold"], water["foam_edge"])
    offsets = frame.texcoords.astype(np.float64)
    radius = np.hypot(offsets[:, 0], offsets[:, 1])
    waking = np.any(frame.wake != 0.0, axis=1)
    reach = float(radius[waking].max()) if waking.any() else 0.0
    radii, n = ring_layout(scene, water, reach)
    outer = radius[sea.grid.faces.astype(np.int64)].max(axis=1)  # each face's outer radius
    band = np.searchsorted(np.array(radii), outer * (1.0 - 1e-12), side="left")
    edge = float(radius.max())
    halves = [*radii, edge]
    pieces = []
    for k, half in enumerate(halves):
        chosen = np.flatnonzero(band == k)
        if chosen.size == 0:
            continue
        last = k == len(radii)
        name = "water_far" if last else f"water_ring_{k}"
        pieces.append(_spectral_piece(mi, sea, out, name, chosen, half,
                                      FAR_RESOLUTION if last else n, edge if last else None))
    return pieces


def _spectral_piece(mi, sea: _Sea, out: Path, name: str, chosen: np.ndarray, half: float, n: int,
                    far: float | None) -> WaterPiece:
    """Write one band (the faces ``chosen``) of the spectral sea: its PLY and its maps."""
    offsets = sea.frame.texcoords.astype(np.float64)
    uv_all = np.column_stack([(offsets @ sea.along + half) / (2.0 * half),
                              (offsets @ sea.across + half) / (2.0 * half)])
    faces = sea.grid.faces[chosen].astype(np.int64)
    used, inverse = np.unique(faces, return_inverse=True)
    mesh_name = f"meshes/{name}.ply"
    write_ply(out / mesh_name, sea.frame.positions[used], inverse.reshape(-1, 3), uv_all[used])
    frames = _face_frames(sea.frame.positions, uv_all, sea.grid.faces)
    maps = _bake_square(mi, sea, half, n, frames)
    suffix = name.removeprefix("water_")
    files = {}
    for key in ("normal", "alpha_u", "alpha_v", "foam"):
        if key == "foam" and (not sea.foam_on or far is not None):
            continue
        pixels = 0.5 * (maps[key] + 1.0) if key == "normal" else maps[key][..., None]
        files[key] = f"textures/water_{key}_{suffix}.exr"
        save_bitmap(mi, out / files[key], pixels)
    foam = files.get("foam")
    if sea.foam_on and far is not None:
        foam = mean_foam_cover(mi, sea, far)
    return WaterPiece(name, mesh_name, normalmap=files["normal"],
                      alpha=(files["alpha_u"], files["alpha_v"]), foam=foam)


__all__ = ["FAR_RESOLUTION", "FOAM_ALBEDO", "MAX_RINGS", "RING0_MIN", "RING0_PER_HEIGHT",
           "RING_RESOLUTION", "SKY_ROW_FACTOR", "TEXELS_PER_FOOTPRINT", "WATER_MAPS", "WaterPiece",
           "copy_texture", "fade_distance", "mean_foam_cover", "noise_water_pieces", "plugin_normals",
           "ring_layout", "save_bitmap", "sky_bitmap", "spectral_sea_pieces",
           "spectral_texels", "water_height", "write_boat_meshes", "write_ply"]
