"""Export a scene to Mitsuba 3 XML that stock Mitsuba renders without oceanboat.

:func:`export_scene` writes into one folder (all paths in the XML relative):

* ``scene.xml`` (version 3.0.0): Mitsuba's ``path`` integrator, the camera
  (``perspective``, ``multijitter`` or ``independent`` sampler, box-filtered
  float32 ``hdrfilm``), the sky (``envmap`` from ``sky.exr``), the sun
  (``sphere`` with an ``area`` emitter), the boat and the water;
* ``sky.exr``: the baked lat-long environment (sky above, deep water below);
* ``meshes/boat_hull.ply``, ``boat_mast.ply``, ``boat_sail.ply``: the boat
  (positions, normals, uv), and ``meshes/water_ring_K.ply``, ``water_far.ply``;
* ``textures/water_height_K.exr``: the water's height field, baked;
* copies of the hull and sail textures, if any.

**Water.** oceanboat's ``perlin_water`` evaluates its noise in the kernel at
the world position, over an unbounded sea, and fades out octaves finer than
the pixel footprint. A bitmap cannot cover an unbounded sea, so the export
bakes the height field a·H(x, z) (:mod:`oceanboat.noise`, the same lattices,
drift and fading as the plugin) into square rings around the camera (level
of detail): ring 0 is a square of half-size R₀ = max(4·camera height, 4 m),
ring k the square annulus between R₀·2^(k−1) and R₀·2^k, each with its own
N×N bitmap over its outer square (texel 2R₀·2^k/N, so texels double with the
distance while the footprint grows with its square). Rings stop where the
plugin's far-field fading has removed every octave; beyond, out to the same
distance as oceanboat's water rectangle, the sea is flat (``water_far``),
which is what ``perlin_water`` shows there too. Tiling one bitmap
(``wrap_mode = repeat``) was rejected: the noise is not periodic and a
repeated tile shows as a grid, and one rectangle a million metres wide has
no float32 uv precision left for centimetre waves. Each ring is a mesh whose
uv maps its bitmap onto the world (u along +x, v along +z), so its shading
frame is (s, t, n) = (+x, −z, +y). By default (``water_map="normalmap"``)
the bitmap holds the plugin's own normal normalize(−Σ w_i ∂n_i/∂x, 1,
−Σ w_i ∂n_i/∂z) per texel (:func:`water_slope`, in that frame, encoded
(n + 1)/2) under stock ``normalmap`` around stock ``dielectric``
(``int_ior`` = water.ior, ``ext_ior`` = 1). ``water_map="bumpmap"`` bakes the
height a·H with fading (:func:`water_height`) for stock ``bumpmap`` instead;
bumpmap differentiates that height, so it adds the fade weights' own
gradient n_i·∇w_i, which the plugin (weights constant per ray) lacks: 10–30 %
rms slope error 14–25 m from the camera in the default scene, 6× the noise
there at 128×72 (normalmap: 8–10 %, from bilinear interpolation). Both stock
adapters are given ``use_shadowing_function = false``: their default
bump-terminator term (Estevez et al. 2019) darkened the grazing reflections
14–50 m away by 1.7 %, which ``perlin_water`` does not do.

Limits: bilinear interpolation between texels; the fading is baked for
camera rays (rays reflected off the boat see the camera's fading); stock
``normalmap``/``bumpmap`` lack the plugin's extra rejection of samples whose
wi lies below the perturbed normal (measured: 0.1 % of camera rays 14–25 m).

**Boat materials.** ``whitted_material`` (kd Lambert, ks normalised Phong
lobe, kr mirror, kt transmission) becomes nested stock ``blendbsdf``\\ s of
``diffuse`` (kd·C), ``roughconductor`` (material ``none``, Beckmann,
α = 1/sqrt(2p + 1)), ``conductor`` (``none``: a perfect mirror, kr) and, for
kt > 0, ``dielectric`` (transmission only), wrapped in ``twosided`` when
there is no transmission. The lobe weights are exact; what differs is the
shape of the glossy lobe: a Beckmann microfacet lobe with shadowing-masking
instead of Phong's cos^p around the mirror direction. A Phong lobe
(R·V)^p matches a Blinn lobe (N·H)^(4p) near its peak (the angle to the
mirror direction is twice the half-vector's), and a Blinn exponent q
matches Beckmann α = sqrt(2/(q + 2)) (Walter et al. 2007), hence α above.
The ambient coefficient ka has no meaning under ``path`` and is dropped.

Stock Mitsuba on this machine needs ``DRJIT_LIBLLVM_PATH`` pointing to a
recent libLLVM (see :func:`oceanboat.llvm.find_llvm`).
"""

from __future__ import annotations

import math
import shutil
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from oceanboat import mitsuba_scene as ms
from oceanboat import outputs
from oceanboat.errors import ParameterError
from oceanboat.noise import octave_lattices, octave_noise
from oceanboat.scene import Scene
from oceanboat.water import FADE_END, FADE_START, octave_drift

#: Stock adapters the water rings can use (see the module docstring).
WATER_MAPS = ("normalmap", "bumpmap")
#: Texels per side of a ring bitmap: limits.
RING_RESOLUTION = (64, 2048)
#: Most rings (the last ends at R₀·2^(MAX_RINGS−1)).
MAX_RINGS = 10
#: Smallest half-size of ring 0 [m], and its ratio to the camera height.
RING0_MIN, RING0_PER_HEIGHT = 4.0, 4.0


# -- the water's height field -------------------------------------------------------------------

def _octave_terms(water: dict, x, z, camera):
    """(lattices, origin, x, z, per-octave weights a·p^i·fade_i) as the plugin has them."""
    stretch = (water["stretch_along"], water["stretch_across"])
    drift = octave_drift(water["time"], octaves=water["octaves"], frequency=water["frequency"],
                         stretch=stretch)
    origin = (water["origin_x"], water["origin_z"])
    lattices = octave_lattices(octaves=water["octaves"], persistence=water["persistence"],
                               frequency=water["frequency"], seed=water["seed"],
                               angle_deg=water["wind_angle"], stretch=stretch, drift=drift,
                               origin=origin)
    x = np.asarray(x, dtype=np.float64)
    z = np.asarray(z, dtype=np.float64)
    footprint = np.zeros(np.broadcast(x, z).shape)
    if camera is not None and water["footprint_per_metre"] > 0.0:
        cx, cy, cz = (float(c) for c in camera)
        dist = np.sqrt((x - cx) ** 2 + cy * cy + (z - cz) ** 2)
        # As the plugin: si.t · footprint_per_metre / max(|cos θ|, MIN_COS), cos θ = |y_cam|/t.
        footprint = dist * water["footprint_per_metre"] / np.maximum(abs(cy) / dist, 1e-4)
    weights = []
    for lat in lattices:
        t = np.clip((footprint * lat.wavenumber - FADE_START) / (FADE_END - FADE_START), 0, 1)
        weights.append(water["amplitude"] * lat.weight * (1.0 - t * t * (3.0 - 2.0 * t)))
    return lattices, origin, x, z, weights


def water_height(water: dict, x: np.ndarray, z: np.ndarray, camera=None) -> np.ndarray:
    """The height [m] y = Σ_i a·p^i·fade_i·n_i(x, z) of ``perlin_water`` at world (x, z).

    Parameters
    ----------
    water
        The ``perlin_water`` dict (:func:`oceanboat.mitsuba_scene.water_bsdf`).
    x, z
        World coordinates [m] (north, east), arrays of one shape.
    camera
        Camera position (x, y, z) [m] for the far-field fading of camera rays
        (footprint = distance² · footprint_per_metre / |camera height|); None:
        no fading.
    """
    lattices, origin, x, z, weights = _octave_terms(water, x, z, camera)
    total = np.zeros_like(weights[0])
    for lat, weight in zip(lattices, weights, strict=True):
        if np.any(weight > 0):
            total += weight * octave_noise(lat, x - origin[0], z - origin[1], kind=water["noise"],
                                           smoothing=water["smoothing"])
    return total


def water_slope(water: dict, x: np.ndarray, z: np.ndarray, camera=None):
    """The plugin's slope (Σ_i w_i ∂n_i/∂x, Σ_i w_i ∂n_i/∂z) (dimensionless) at world (x, z).

    Unlike the gradient of :func:`water_height` with fading, this leaves out
    the fade weights' own gradient n_i·∇w_i, as ``perlin_water`` does (its
    weights are per-ray constants). Parameters as :func:`water_height`.
    """
    lattices, origin, x, z, weights = _octave_terms(water, x, z, camera)
    gx, gz = np.zeros_like(weights[0]), np.zeros_like(weights[0])
    for lat, weight in zip(lattices, weights, strict=True):
        if np.any(weight > 0):
            _, dx, dz = octave_noise(lat, x - origin[0], z - origin[1], kind=water["noise"],
                                     smoothing=water["smoothing"], gradient=True)
            gx += weight * dx
            gz += weight * dz
    return gx, gz


def fade_distance(water: dict, camera_height: float) -> float:
    """Distance [m] beyond which the plugin's fading has removed every octave (camera rays)."""
    fpm = water["footprint_per_metre"]
    if fpm <= 0.0:
        return math.inf
    slowest = water["frequency"] * min(water["stretch_along"], water["stretch_across"])
    # The fade uses each octave's largest wavenumber ≥ this; footprint·k ≥ FADE_END kills it.
    return math.sqrt(FADE_END * max(abs(camera_height), 1e-3) / (fpm * slowest))


def ring_layout(scene: Scene, water: dict) -> tuple[list[float], int]:
    """Outer half-sizes [m] of the water rings and the texels per ring side."""
    height = abs(scene.camera.position[1])
    r0 = max(RING0_MIN, RING0_PER_HEIGHT * height)
    fpm = water["footprint_per_metre"]
    low, high = RING_RESOLUTION
    # About 1.5 texels per pixel footprint at ring 1's inner edge (see the module docstring).
    wanted = 1.5 / fpm if fpm > 0 else high
    n = int(min(high, max(low, 2 ** math.ceil(math.log2(max(wanted, 1.0))))))
    limit = fade_distance(water, height)
    radii = [r0]
    while len(radii) < MAX_RINGS and radii[-1] < limit:
        radii.append(radii[-1] * 2.0)
    return radii, n


# -- files ---------------------------------------------------------------------------------------

def _write_ply(path: Path, vertices: np.ndarray, faces: np.ndarray,
               uv: np.ndarray | None = None) -> None:
    """A binary little-endian PLY with positions, optional uv, and triangles."""
    fields = [("x", "<f4"), ("y", "<f4"), ("z", "<f4")]
    if uv is not None:
        fields += [("u", "<f4"), ("v", "<f4")]
    data = np.zeros(len(vertices), dtype=fields)
    data["x"], data["y"], data["z"] = vertices.T.astype(np.float32)
    if uv is not None:
        data["u"], data["v"] = uv.T.astype(np.float32)
    head = ["ply", "format binary_little_endian 1.0", f"element vertex {len(vertices)}"]
    head += [f"property float {name}" for name, _ in fields]
    head += [f"element face {len(faces)}", "property list uchar int vertex_indices",
             "end_header"]
    tris = np.zeros(len(faces), dtype=[("n", "u1"), ("i", "<i4", (3,))])
    tris["n"] = 3
    tris["i"] = faces
    blob = ("\n".join(head) + "\n").encode("ascii") + data.tobytes() + tris.tobytes()
    outputs.atomic_write_bytes(path, blob)


def _square_ring(cx: float, cz: float, inner: float, outer: float):
    """Vertices (x, 0, z) and upward-facing triangles of a square annulus (inner 0: a square)."""
    corners = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]], dtype=np.float64)
    outer_v = np.column_stack([cx + outer * corners[:, 0], np.zeros(4), cz + outer * corners[:, 1]])
    if inner <= 0.0:
        return outer_v, _face_up(outer_v, np.array([[0, 1, 2], [0, 2, 3]]))
    inner_v = np.column_stack([cx + inner * corners[:, 0], np.zeros(4), cz + inner * corners[:, 1]])
    vertices = np.vstack([outer_v, inner_v])
    faces = []
    for i in range(4):
        j = (i + 1) % 4
        faces += [[i, j, 4 + j], [i, 4 + j, 4 + i]]
    return vertices, _face_up(vertices, np.array(faces))


def _far_field(cx: float, cz: float, inner: float, outer: float):
    """Nested square annuli, each twice the size of the previous, from ``inner`` to ``outer``.

    One annulus from tens of metres to 10⁶ m would be made of slivers whose
    float32 ray intersection is wrong by tens of metres (measured: rays hit
    the hole); annuli of ratio 2 keep every triangle well shaped.
    """
    vertices, faces, r = [], [], inner
    while r < outer:
        nxt = min(2.0 * r, outer)
        v, f = _square_ring(cx, cz, r, nxt)
        faces.append(f + sum(len(x) for x in vertices))
        vertices.append(v)
        r = nxt
    return np.vstack(vertices), np.vstack(faces)


def _face_up(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Reorder triangles so that their geometric normals point to +y (up)."""
    a, b, c = (vertices[faces[:, k]] for k in range(3))
    up = np.cross(b - a, c - a)[:, 1] > 0
    return np.where(up[:, None], faces, faces[:, [0, 2, 1]])


def _save_bitmap(mi, path: Path, pixels: np.ndarray) -> None:
    bitmap = mi.Bitmap(np.ascontiguousarray(pixels, dtype=np.float32))
    outputs.atomic_write(path, lambda tmp: bitmap.write(str(tmp)))


# -- XML helpers ---------------------------------------------------------------------------------

def _el(parent, tag: str, **attributes) -> ET.Element:
    return ET.SubElement(parent, tag, {k: str(v) for k, v in attributes.items()})


def _num(value: float) -> str:
    return repr(float(value))


def _rgb(parent, name: str, value) -> None:
    _el(parent, "rgb", name=name, value=" ".join(_num(v) for v in value))


def _matrix(parent, name: str, transform) -> None:
    m = np.array(transform.matrix, dtype=np.float64).reshape(4, 4)
    element = _el(parent, "transform", name=name)
    _el(element, "matrix", value=" ".join(_num(v) for v in m.ravel()))


def phong_to_beckmann(exponent: float) -> float:
    """Beckmann α of the lobe that matches a Phong (R·V)^p lobe near its peak: 1/sqrt(2p + 1)."""
    return 1.0 / math.sqrt(2.0 * float(exponent) + 1.0)


def _leaf(parent, kind: str, scale: float, material, color_el=None) -> None:
    if kind == "diffuse":
        bsdf = _el(parent, "bsdf", type="diffuse")
        color_el(bsdf)
    elif kind == "phong":
        bsdf = _el(parent, "bsdf", type="roughconductor")
        _el(bsdf, "string", name="material", value="none")
        _el(bsdf, "string", name="distribution", value="beckmann")
        _el(bsdf, "float", name="alpha", value=_num(phong_to_beckmann(material.phong_exponent)))
        _el(bsdf, "float", name="specular_reflectance", value=_num(scale))
    elif kind == "mirror":
        bsdf = _el(parent, "bsdf", type="conductor")
        _el(bsdf, "string", name="material", value="none")
        _el(bsdf, "float", name="specular_reflectance", value=_num(scale))
    elif kind == "transmit":
        bsdf = _el(parent, "bsdf", type="dielectric")
        _el(bsdf, "float", name="int_ior", value=_num(max(material.ior, 1.0 + 1e-4)))
        _el(bsdf, "float", name="ext_ior", value="1.0")
        _el(bsdf, "float", name="specular_reflectance", value="0.0")
        _el(bsdf, "float", name="specular_transmittance", value=_num(scale))
    else:  # black: the absorbed share
        bsdf = _el(parent, "bsdf", type="diffuse")
        _rgb(bsdf, "reflectance", (0.0, 0.0, 0.0))


def _blend(parent, weight: float, first, second) -> None:
    """blendbsdf (1 − weight)·first + weight·second; ``first``/``second`` add their child."""
    bsdf = _el(parent, "bsdf", type="blendbsdf")
    _el(bsdf, "float", name="weight", value=_num(weight))
    first(bsdf)
    second(bsdf)


def material_xml(parent, material, color_el) -> None:
    """Stock BSDFs for a whitted_material of ``material`` (see the module docstring).

    f = kd·diffuse(C) + ks·phong + kr·mirror + kt·transmission, as
    blend(1 − kd; diffuse(C), c·[(ks·P + kr·M + kt·T)/Σ]) with Σ = ks + kr + kt and
    c = Σ/(1 − kd): only scalar lobes are scaled, so a colour texture stays as it is.
    """
    kd = material.kd
    rest = [(k, kind) for k, kind in ((material.ks, "phong"), (material.kr, "mirror"),
                                      (material.kt, "transmit")) if k > 0.0]
    sigma = sum(k for k, _ in rest)
    outer = parent if material.kt > 0.0 else _el(parent, "bsdf", type="twosided")

    def chain(node, lobes, scale):
        if not lobes:
            _leaf(node, "black", 0.0, material)
            return
        if len(lobes) == 1:
            _leaf(node, lobes[0][1], scale, material)
            return
        total = sum(k for k, _ in lobes)
        first_k, first_kind = lobes[0]
        _blend(node, 1.0 - first_k / total,
               lambda p: _leaf(p, first_kind, scale, material),
               lambda p: chain(p, lobes[1:], scale))

    if kd >= 1.0 - 1e-9:
        _leaf(outer, "diffuse", 1.0, material, color_el)
    elif kd <= 0.0:
        chain(outer, rest, sigma)
    else:
        _blend(outer, 1.0 - kd, lambda p: _leaf(p, "diffuse", 1.0, material, color_el),
               lambda p: chain(p, rest, sigma / (1.0 - kd)))


def _color_element(color, texture_name: str | None, repeat):
    def add(bsdf):
        if texture_name is None:
            _rgb(bsdf, "reflectance", color)
            return
        tex = _el(bsdf, "texture", type="bitmap", name="reflectance")
        _el(tex, "string", name="filename", value=texture_name)
        _el(tex, "string", name="wrap_mode", value="repeat")
        to_uv = _el(tex, "transform", name="to_uv")
        _el(to_uv, "scale", x=_num(repeat[0]), y=_num(repeat[1]))
    return add


# -- the export ----------------------------------------------------------------------------------

def _sensor_xml(root, mi, scene: Scene) -> None:
    r = scene.render
    sensor_dict = ms.sensor_dict(mi, scene)
    sensor = _el(root, "sensor", type="perspective", id="sensor")
    _el(sensor, "float", name="fov", value=_num(scene.camera.fov))
    _el(sensor, "string", name="fov_axis", value="x")
    _el(sensor, "float", name="near_clip", value=_num(sensor_dict["near_clip"]))
    _el(sensor, "float", name="far_clip", value=_num(sensor_dict["far_clip"]))
    _matrix(sensor, "to_world", sensor_dict["to_world"])
    s = sensor_dict["sampler"]
    sampler = _el(sensor, "sampler", type=s["type"])
    _el(sampler, "integer", name="sample_count", value=s["sample_count"])
    _el(sampler, "integer", name="seed", value=s["seed"])
    if "jitter" in s:
        _el(sampler, "boolean", name="jitter", value=str(bool(s["jitter"])).lower())
    film = _el(sensor, "film", type="hdrfilm")
    _el(film, "integer", name="width", value=r.width)
    _el(film, "integer", name="height", value=r.height)
    _el(film, "string", name="pixel_format", value="rgb")
    _el(film, "string", name="component_format", value="float32")
    _el(film, "rfilter", type="box")


def _water_xml(root, mi, scene: Scene, out: Path, water_map: str) -> None:
    water = ms.water_bsdf(scene)
    cx, cy, cz = (float(c) for c in scene.camera.position)
    radii, n = ring_layout(scene, water)
    inner = 0.0
    for k, outer in enumerate(radii):
        texel = 2.0 * outer / n
        centres = (np.arange(n) + 0.5) * texel - outer
        zz, xx = np.meshgrid(cz + centres, cx + centres, indexing="ij")  # row = v = z
        vertices, faces = _square_ring(cx, cz, inner, outer)
        uv = np.column_stack([(vertices[:, 0] - (cx - outer)) / (2.0 * outer),
                              (vertices[:, 2] - (cz - outer)) / (2.0 * outer)])
        mesh_name = f"meshes/water_ring_{k}.ply"
        _write_ply(out / mesh_name, vertices, faces, uv)
        shape = _el(root, "shape", type="ply", id=f"water_ring_{k}")
        _el(shape, "string", name="filename", value=mesh_name)
        _el(shape, "boolean", name="face_normals", value="true")
        if water_map == "bumpmap":
            height = water_height(water, xx, zz, camera=(cx, cy, cz))
            tex_name = f"textures/water_height_{k}.exr"
            _save_bitmap(mi, out / tex_name, height[..., None])
            adapter = _el(shape, "bsdf", type="bumpmap")
            tex = _el(adapter, "texture", type="bitmap", name="height")
        else:
            gx, gz = water_slope(water, xx, zz, camera=(cx, cy, cz))
            normal = np.stack([-gx, np.ones_like(gx), -gz], axis=-1)
            normal /= np.linalg.norm(normal, axis=-1, keepdims=True)
            # normalmap's values are in the ring's shading frame: s = dp_du = +x,
            # t = n × s = −z, n = +y (measured on these meshes), encoded (n + 1)/2.
            local = np.stack([normal[..., 0], -normal[..., 2], normal[..., 1]], axis=-1)
            tex_name = f"textures/water_normal_{k}.exr"
            _save_bitmap(mi, out / tex_name, 0.5 * (local + 1.0))
            adapter = _el(shape, "bsdf", type="normalmap")
            tex = _el(adapter, "texture", type="bitmap", name="normalmap")
        _el(tex, "string", name="filename", value=tex_name)
        _el(tex, "boolean", name="raw", value="true")
        _el(tex, "string", name="filter_type", value="bilinear")
        _el(tex, "string", name="wrap_mode", value="clamp")
        if water_map == "bumpmap":
            _el(adapter, "float", name="scale", value="1.0")
        # Both adapters (3.9.1) by default multiply every sample by the bump-
        # terminator shadowing term of Estevez et al. (2019), 2/(1 + sqrt(1 +
        # α²tan²θ_o)) with α² = tan²θ_n/8: 1.7 % darker grazing reflections at
        # 14–50 m here, which perlin_water does not have.
        _el(adapter, "boolean", name="use_shadowing_function", value="false")
        _dielectric(adapter, scene.water.ior)
        inner = outer
    half = max(ms.WATER_MIN_HALF_SIZE, ms.WATER_SIZE_PER_HEIGHT * abs(cy))
    vertices, faces = _far_field(cx, cz, inner, half)
    _write_ply(out / "meshes/water_far.ply", vertices, faces)
    shape = _el(root, "shape", type="ply", id="water_far")
    _el(shape, "string", name="filename", value="meshes/water_far.ply")
    _el(shape, "boolean", name="face_normals", value="true")
    _dielectric(shape, scene.water.ior)


def _dielectric(parent, ior: float) -> None:
    bsdf = _el(parent, "bsdf", type="dielectric")
    _el(bsdf, "float", name="int_ior", value=_num(ior))
    _el(bsdf, "float", name="ext_ior", value="1.0")


def _copy_texture(path, out: Path, name: str) -> str:
    source = Path(path)
    target = f"textures/{name}{source.suffix.lower()}"
    outputs.atomic_write(out / target, lambda tmp: shutil.copyfile(source, tmp))
    return target


def export_scene(scene: Scene, out_dir: str | Path, *, water_map: str = "normalmap") -> Path:
    """Write ``scene`` as Mitsuba 3 XML with its meshes and bitmaps (see the module docstring).

    Parameters
    ----------
    scene
        A validated scene. Its integrator setting is ignored: the XML uses
        ``path`` with ``render.max_depth``.
    out_dir
        Output folder (created); every file is written atomically, the XML
        last, so a ``scene.xml`` always refers to complete files.
    water_map
        ``"normalmap"`` (default): the rings carry the plugin's normals, baked,
        under stock ``normalmap``; ``"bumpmap"``: the baked height a·H under
        stock ``bumpmap`` (differs near the camera, see the module docstring).

    Returns
    -------
    Path of ``scene.xml``.
    """
    from oceanboat.runtime import load_mitsuba

    if water_map not in WATER_MAPS:
        raise ParameterError("export.water_map", water_map, "choice", choices=", ".join(WATER_MAPS))
    mi = load_mitsuba(scene.render.variant)
    out = Path(out_dir)
    light = ms.lighting(scene, mi)
    root = ET.Element("scene", version="3.0.0")
    integrator = _el(root, "integrator", type="path", id="integrator")
    _el(integrator, "integer", name="max_depth", value=scene.render.max_depth)
    _sensor_xml(root, mi, scene)

    _save_bitmap(mi, out / "sky.exr", light.environment)
    sky = _el(root, "emitter", type="envmap", id="sky")
    _el(sky, "string", name="filename", value="sky.exr")

    sun = _el(root, "shape", type="sphere", id="sun")
    _matrix(sun, "to_world", ms.sun_transform(mi, scene, light))
    emitter = _el(sun, "emitter", type="area")
    _rgb(emitter, "radiance", ms._visible_sun_radiance(light))

    _water_xml(root, mi, scene, out, water_map)

    b = scene.boat
    meshes = ms.boat_meshes(scene)
    looks = {"hull": (b.material, b.hull_color, b.hull_texture),
             "mast": (b.mast_material, b.mast_color, None),
             "sail": (b.sail_material, b.sail_color, b.sail_texture)}
    for part in ms.BOAT_PARTS:
        material, color, texture = looks[part]
        mesh = ms.to_mi_mesh(mi, f"boat_{part}", getattr(meshes, part),
                             {"type": "diffuse"})
        name = f"meshes/boat_{part}.ply"
        outputs.atomic_write(out / name, lambda tmp, m=mesh: m.write_ply(str(tmp)))
        shape = _el(root, "shape", type="ply", id=f"boat_{part}")
        _el(shape, "string", name="filename", value=name)
        texture_name = _copy_texture(texture, out, f"boat_{part}") if texture else None
        material_xml(shape, material, _color_element(color, texture_name, b.texture_repeat))

    ET.indent(root)
    text = ('<?xml version="1.0" encoding="utf-8"?>\n'
            "<!-- Exported by oceanboat: renders in stock Mitsuba 3 (mi.load_file). -->\n"
            + ET.tostring(root, encoding="unicode") + "\n")
    path = out / "scene.xml"
    outputs.atomic_write_bytes(path, text.encode("utf-8"))
    return path
