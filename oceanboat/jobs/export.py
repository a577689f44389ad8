"""Export a scene to Mitsuba 3 XML that stock Mitsuba renders without oceanboat.

:func:`export_scene` writes into one folder (all paths in the XML relative):

* ``scene.xml`` (version 3.0.0): Mitsuba's ``path`` integrator (``volpath``
  when a boat material has an ``attenuation``: its shape then encloses an
  absorbing ``homogeneous`` medium, as under oceanboat's ``path``), the camera
  (``perspective``, ``multijitter`` or ``independent`` sampler, box-filtered
  float32 ``hdrfilm``), the sky (``envmap`` from ``sky.exr``), the sun
  (``sphere`` with an ``area`` emitter), the boat and the water;
* ``sky.exr``: the baked lat-long environment (sky above, deep water below);
* ``meshes/boat_hull.ply``, ``boat_mast.ply``, ``boat_sail.ply``: the boat
  (positions, normals, uv), and ``meshes/water_ring_K.ply``, ``water_far.ply``;
* ``textures/water_normal_K.exr``: the water's normals, baked (or
  ``water_height_K.exr``, its height, with ``water_map="bumpmap"``);
* copies of the hull and sail textures, if any; an imported glTF boat's texture
  maps (``boat.model = "mesh"``) as PNGs, ``textures/boat_meshK.png`` (colour,
  sRGB) and ``boat_meshK_roughness.png``, ``boat_meshK_metallic.png`` (raw).

**Water.** oceanboat's ``perlin_water`` evaluates its noise in the kernel at
the world position, over an unbounded sea, and fades out octaves finer than
the pixel footprint. A bitmap cannot cover an unbounded sea, so the export
bakes the height field a·H(x, z) (:mod:`oceanboat.sea.noise`, the same lattices,
drift and fading as the plugin) into square rings around the camera (level
of detail): ring 0 is a square of half-size R₀ = max(4·camera height, 4 m),
ring k the square annulus between R₀·2^(k−1) and R₀·2^k, each with its own
N×N bitmap over its outer square (texel 2R₀·2^k/N, so texels double with the
distance while the footprint grows with its square). Rings stop where the
plugin's far-field fading has removed every octave; beyond, out to the same
distance as oceanboat's sea mesh (:mod:`oceanboat.sea.flat_mesh`), the sea is flat (``water_far``),
which is what ``perlin_water`` shows there too. Tiling one bitmap
(``wrap_mode = repeat``) was rejected: the noise is not periodic and a
repeated tile shows as a grid, and one rectangle a million metres wide has
no float32 uv precision left for centimetre waves. Each ring is a mesh whose
uv maps its bitmap onto the world (u along +x, v along +z), so its shading
frame is (s, t, n) = (+x, −z, +y). By default (``water_map="normalmap"``)
the bitmap holds the plugin's own normal normalize(−Σ w_i ∂n_i/∂x, 1,
−Σ w_i ∂n_i/∂z) per texel (:func:`plugin_normals`, evaluated by the plugin's
kernel; stored in that frame, encoded (n + 1)/2) under stock ``normalmap`` around stock ``dielectric``
(``int_ior`` = water.ior, ``ext_ior`` = 1). ``water_map="bumpmap"`` bakes the
height a·H with fading (:func:`water_height`) for stock ``bumpmap`` instead;
bumpmap differentiates that height, so it adds the fade weights' own
gradient n_i·∇w_i, which the plugin (its weights are constants of a point's octave) lacks: 10–30 %
rms slope error 14–25 m from the camera in the default scene, 6× the noise
there at 128×72 (normalmap: 8–10 %, from bilinear interpolation). Both stock
adapters are given ``use_shadowing_function = false``: their default
bump-terminator term (Estevez et al. 2019) darkened the grazing reflections
14–50 m away by 1.7 %, which ``perlin_water`` does not do.

The plugin fades each point of the sea by the camera's pixel footprint there,
whichever ray meets it, so the bake holds exactly what every ray sees; both
mirror a normal that faces away from the viewer (stock
``flip_invalid_normals``). Limit: bilinear interpolation between texels
(capped at 2048² per ring, see :data:`TEXELS_PER_FOOTPRINT`).

**Boat materials.** The boat's BSDFs are those of ``render.boat_bsdf =
"microfacet"`` (:func:`oceanboat.boat.materials.stock_bsdf_dict`: stock ``diffuse``,
Beckmann ``roughconductor``, ``conductor``, ``dielectric`` in ``blendbsdf`` nodes,
with the lobe weights of the original's materials), written as XML element by
element, so oceanboat's ``path`` render with that setting has the same boat.
Colour textures are copied (a BMP that Mitsuba cannot read is written as PNG).

Stock Mitsuba on this machine needs ``DRJIT_LIBLLVM_PATH`` pointing to a
recent libLLVM (see :func:`oceanboat.rendering.llvm.find_llvm`).
"""

from __future__ import annotations

import math
import shutil
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from oceanboat._version import __version__
from oceanboat.boat.mount import world_scene
from oceanboat.boat.scene_boat import fleet_scenes
from oceanboat.jobs.frames import FolderLock
from oceanboat.rendering import mitsuba_scene as ms
from oceanboat.rendering import outputs
from oceanboat.rendering.progress import progress_bar
from oceanboat.rendering.renderer import _check_scene
from oceanboat.rendering.runtime import load_mitsuba
from oceanboat.rendering.sampling import multijitter_round_up
from oceanboat.scene.errors import ParameterError
from oceanboat.scene.model import Scene, portable_dict
from oceanboat.sea import flat_mesh as sea_mesh
from oceanboat.sea.noise import octave_lattices, octave_noise
from oceanboat.sea.water import FADE_END, FADE_START, MIN_COS, octave_drift

#: Stock adapters the water rings can use (see the module docstring).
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


# -- the water's height field -------------------------------------------------------------------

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


def spectral_maps(mi, water: dict, x: np.ndarray, z: np.ndarray, origin) -> tuple[np.ndarray, np.ndarray]:
    """``spectral_water``'s own normals (…, 3) [world] and isotropic roughness α (…) at world (x, z).

    Evaluated by the plugin's kernel at texture coordinates (x, z) − ``origin``, as the
    sea mesh carries them. Stock ``roughdielectric`` under ``normalmap`` aligns α_u with
    the ring's +x, not with the wind, so the export uses the isotropic
    α = √(σu² + σc²) of the unresolved slopes (a stated difference).
    """
    import drjit as dr

    bsdf = mi.load_dict(water)
    si = dr.zeros(mi.SurfaceInteraction3f, x.size)
    si.p = mi.Point3f(x.astype(np.float32).ravel(), 0.0, z.astype(np.float32).ravel())
    si.uv = mi.Point2f((x - origin[0]).astype(np.float32).ravel(), (z - origin[1]).astype(np.float32).ravel())
    si.n = mi.Normal3f(0.0, 1.0, 0.0)
    si.sh_frame = mi.Frame3f(mi.Vector3f(1.0, 0.0, 0.0), mi.Vector3f(0.0, 0.0, -1.0), mi.Vector3f(0.0, 1.0, 0.0))
    si.wi = mi.Vector3f(0.0, 0.0, 1.0)
    gx, gz, un_u, un_c = (np.array(g, dtype=np.float64).reshape(x.shape) for g in bsdf.slopes(si)[:4])
    normal = np.stack([-gx, np.ones_like(gx), -gz], axis=-1)
    return normal / np.linalg.norm(normal, axis=-1, keepdims=True), np.sqrt(un_u + un_c)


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


def ring_layout(scene: Scene, water: dict) -> tuple[list[float], int]:
    """Outer half-sizes [m] of the water rings and the texels per ring side."""
    height = abs(scene.camera.position[1])
    r0 = max(RING0_MIN, RING0_PER_HEIGHT * height)
    fpm = water["footprint_per_metre"]
    low, high = RING_RESOLUTION
    wanted = TEXELS_PER_FOOTPRINT / fpm if fpm > 0 else high
    n = int(min(high, max(low, 2 ** math.ceil(math.log2(max(wanted, 1.0))))))
    limit = fade_distance(water, height)
    radii = [r0]
    while len(radii) < MAX_RINGS and radii[-1] < limit:
        radii.append(radii[-1] * 2.0)
    return radii, n


# -- files ---------------------------------------------------------------------------------------

def _write_ply(path: Path, vertices: np.ndarray, faces: np.ndarray,
               uv: np.ndarray | None = None) -> None:
    """A binary little-endian PLY (trimesh's writer) with positions, optional uv (as float
    vertex properties ``u``, ``v``, which Mitsuba's ``ply`` reads), and triangles."""
    import trimesh

    attributes = {} if uv is None else {"u": np.asarray(uv[:, 0], dtype=np.float32),
                                        "v": np.asarray(uv[:, 1], dtype=np.float32)}
    mesh = trimesh.Trimesh(np.asarray(vertices, dtype=np.float32), np.asarray(faces),
                           process=False, vertex_attributes=attributes)
    outputs.atomic_write_bytes(path, mesh.export(file_type="ply", encoding="binary"))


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


#: XML tags of the plugin types in BSDF dicts that are not BSDFs (rgb is written apart).
_XML_TAGS = {"bitmap": "texture"}
#: Keys of colour textures: their files are named by the shape alone (``textures/boat_hull.png``).
_COLOR_KEYS = ("reflectance", "base_color", "color")


def _bsdf_xml(parent, value: dict, out: Path, file_stem: str, name: str | None = None) -> None:
    """Write a BSDF dict (nested BSDFs, textures, numbers, strings, transforms) as XML.

    A texture's ``filename`` is copied to ``textures/{file_stem}.suffix``, an
    in-memory ``bitmap`` written to ``textures/{file_stem}.png`` (a texture under
    another key than a colour's, e.g. an imported boat's ``roughness`` map, to
    ``textures/{file_stem}_{key}.png``); XML paths are relative.
    """
    import mitsuba as mi

    if value["type"] == "rgb":
        _rgb(parent, name, value["value"])
        return
    attributes = {"type": value["type"]} if name is None else {"type": value["type"], "name": name}
    element = _el(parent, _XML_TAGS.get(value["type"], "bsdf"), **attributes)
    for key, item in value.items():
        if key == "type":
            continue
        if isinstance(item, dict):
            stem = file_stem if key.startswith("bsdf") or key in _COLOR_KEYS else f"{file_stem}_{key}"
            _bsdf_xml(element, item, out, stem, None if key.startswith("bsdf") else key)
        elif key == "filename":
            _el(element, "string", name=key, value=_copy_texture(item, out, file_stem))
        elif isinstance(item, mi.Bitmap):
            target = f"textures/{file_stem}.png"
            outputs.atomic_write(out / target, lambda tmp, bitmap=item: bitmap.write(str(tmp)))
            _el(element, "string", name="filename", value=target)
        elif isinstance(item, bool):
            _el(element, "boolean", name=key, value=str(item).lower())
        elif isinstance(item, int):
            _el(element, "integer", name=key, value=item)
        elif isinstance(item, float):
            _el(element, "float", name=key, value=_num(item))
        elif isinstance(item, str):
            _el(element, "string", name=key, value=item)
        else:  # a ScalarTransform4f (to_uv)
            _matrix(element, key, item)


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
    # Stock multijitter rounds other counts up; write the count it will render.
    count = r.spp if s["type"] == "independent" else multijitter_round_up(r.spp)
    _el(sampler, "integer", name="sample_count", value=count)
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
    spectral = scene.water.model == "spectral"
    if spectral:
        from oceanboat.sea import surface

        ocean = surface.ocean_for(scene)
        frame = surface.sea_frame(ocean, scene.camera.position, scene.water.time)
        water = ms.spectral_water_bsdf(mi, scene, ocean, frame)
        water_map = "normalmap"
    else:
        water = ms.water_bsdf(scene)
    cx, cy, cz = (float(c) for c in scene.camera.position)
    radii, n = ring_layout(scene, water)
    inner = 0.0
    for k, outer in enumerate(radii):
        texel = 2.0 * outer / n
        centres = (np.arange(n) + 0.5) * texel - outer
        zz, xx = np.meshgrid(cz + centres, cx + centres, indexing="ij")  # row = v = z
        vertices, faces = sea_mesh.square_annulus(cx, cz, inner, outer)
        uv = np.column_stack([(vertices[:, 0] - (cx - outer)) / (2.0 * outer),
                              (vertices[:, 2] - (cz - outer)) / (2.0 * outer)])
        mesh_name = f"meshes/water_ring_{k}.ply"
        _write_ply(out / mesh_name, vertices, faces, uv)
        shape = _el(root, "shape", type="ply", id=f"water_ring_{k}")
        _el(shape, "string", name="filename", value=mesh_name)
        _el(shape, "boolean", name="face_normals", value="true")
        if water_map == "bumpmap":
            height = water_height(water, xx, zz)
            tex_name = f"textures/water_height_{k}.exr"
            _save_bitmap(mi, out / tex_name, height[..., None])
            adapter = _el(shape, "bsdf", type="bumpmap")
            tex = _el(adapter, "texture", type="bitmap", name="height")
        else:
            if spectral:
                normal, alpha = spectral_maps(mi, water, xx, zz, frame.origin)
                alpha_name = f"textures/water_alpha_{k}.exr"
                _save_bitmap(mi, out / alpha_name, alpha[..., None])
            else:
                normal = plugin_normals(mi, water, xx, zz)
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
        if spectral:
            _rough_dielectric(adapter, scene.water.ior, alpha_name)
        else:
            _dielectric(adapter, scene.water.ior)
        inner = outer
    # Annuli of ratio ≤ 2 out to oceanboat's own sea edge: one annulus from tens of
    # metres to 10⁶ m would be made of slivers whose float32 intersection is wrong
    # by tens of metres (measured: rays hit the hole).
    half = sea_mesh.sea_radii(cy)[-1]
    steps = max(1, math.ceil(math.log2(half / inner)))
    vertices, faces = sea_mesh.nested_annuli(cx, cz, list(np.geomspace(inner, half, steps + 1)))
    _write_ply(out / "meshes/water_far.ply", vertices, faces)
    shape = _el(root, "shape", type="ply", id="water_far")
    _el(shape, "string", name="filename", value="meshes/water_far.ply")
    _el(shape, "boolean", name="face_normals", value="true")
    if spectral:
        _rough_dielectric(shape, scene.water.ior, math.sqrt(water["sigma_u2"] + water["sigma_c2"]))
    else:
        _dielectric(shape, scene.water.ior)


def _rough_dielectric(parent, ior: float, alpha) -> None:
    """Stock ``roughdielectric`` (Beckmann) with α a number or a bitmap's file name."""
    bsdf = _el(parent, "bsdf", type="roughdielectric")
    _el(bsdf, "string", name="distribution", value="beckmann")
    _el(bsdf, "float", name="int_ior", value=_num(ior))
    _el(bsdf, "float", name="ext_ior", value="1.0")
    if isinstance(alpha, str):
        tex = _el(bsdf, "texture", type="bitmap", name="alpha")
        _el(tex, "string", name="filename", value=alpha)
        _el(tex, "boolean", name="raw", value="true")
        _el(tex, "string", name="filter_type", value="bilinear")
        _el(tex, "string", name="wrap_mode", value="clamp")
    else:
        _el(bsdf, "float", name="alpha", value=_num(alpha))


def _dielectric(parent, ior: float) -> None:
    bsdf = _el(parent, "bsdf", type="dielectric")
    _el(bsdf, "float", name="int_ior", value=_num(ior))
    _el(bsdf, "float", name="ext_ior", value="1.0")


def _copy_texture(path, out: Path, name: str) -> str:
    source = Path(path)
    target = f"textures/{name}{source.suffix.lower()}"
    outputs.atomic_write(out / target, lambda tmp: shutil.copyfile(source, tmp))
    return target


#: What an export folder holds: a folder of only these names is replaced whole.
EXPORT_NAMES = frozenset({"scene.xml", "sky.exr", "meshes", "textures", "manifest.json",
                          "render.sh"})

#: ``render.sh``: how to render an export with stock Mitsuba, as one command line. Dr.Jit's
#: CPU backend needs libLLVM ≥ 16 (Debian's 14 is refused, 15 aborts): the script takes the
#: one pip installs into the Python's prefix (``karellen-llvm-core``) unless
#: ``DRJIT_LIBLLVM_PATH`` is set.
RENDER_SCRIPT = (
    "#!/bin/sh\n"
    "# Render this export with stock Mitsuba 3, no oceanboat needed: sh render.sh [PYTHON]"
    " -> scene.exr\n"
    "# (PYTHON: an interpreter with mitsuba installed, default python3; Dr.Jit needs"
    " libLLVM >= 16.)\n"
    + " && ".join([
        'cd "$(dirname "$0")"',
        'PY="${1:-python3}"',
        'LLVM="${DRJIT_LIBLLVM_PATH:-$("$PY" -c \'import glob, sys; '
        'print(([""] + sorted(glob.glob(sys.prefix + "/lib/libLLVM*.so*")))[-1])\')}"',
        '{ [ -z "$LLVM" ] || export DRJIT_LIBLLVM_PATH="$LLVM"; }',
        '"$PY" -c "import mitsuba as mi; mi.set_variant(\'llvm_ad_rgb\'); '
        'mi.util.write_bitmap(\'scene.exr\', mi.render(mi.load_file(\'scene.xml\')))"',
    ]) + "\n")


def export_scene(scene: Scene, out_dir: str | Path, *, water_map: str = "normalmap",
                 progress: bool | None = False) -> Path:
    """Write ``scene`` as Mitsuba 3 XML that stock Mitsuba renders, all or nothing.

    Everything is written into a hidden folder next to ``out_dir`` and then
    swapped in, under a lock (:class:`oceanboat.jobs.frames.FolderLock`): a failed
    or interrupted export leaves an earlier one as it was, and two exports
    into one folder never mix. A folder holding only an earlier export is
    replaced whole; one holding other files too keeps them (the export's
    files are moved in, ``scene.xml`` last). Parameters and result as
    :func:`_export_into`; ``progress``: a bar on stderr over the export's
    steps (``None``: on a terminal; ``False``: never).
    """
    import os
    import tempfile


    _check_scene(scene)
    scene = world_scene(scene)  # a camera riding the boat or a buoy, in the world frame
    if water_map not in WATER_MAPS:
        raise ParameterError("export.water_map", water_map, "choice", choices=", ".join(WATER_MAPS))
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        from oceanboat.scene.errors import OceanboatError

        raise OceanboatError("not_a_folder", path=str(out))
    with FolderLock(out, beside=True):
        try:
            staging = Path(tempfile.mkdtemp(prefix=f".{out.resolve().name}.export-",
                                            dir=out.resolve().parent))
        except OSError as error:
            from oceanboat.scene.errors import OceanboatError

            raise OceanboatError("output_dir", path=str(out), detail=error.strerror) from None
        from oceanboat.jobs import cleanup

        cleanup.track(staging, "tree")
        try:
            umask = os.umask(0)
            os.umask(umask)
            os.chmod(staging, 0o777 & ~umask)  # mkdtemp makes it private
            _export_into(scene, staging, water_map=water_map, progress=progress)
            _swap_in(staging, out)
        finally:
            shutil.rmtree(staging, ignore_errors=True)
            cleanup.untrack(staging)
    return out / "scene.xml"


def _swap_in(staging: Path, out: Path) -> None:
    """Put the finished export ``staging`` in the place of ``out`` (see :func:`export_scene`)."""
    import os
    import uuid

    def aside(path: Path) -> Path:
        return path.parent / f".{path.name}.old-{uuid.uuid4().hex[:8]}"

    try:
        if not out.exists():
            os.rename(staging, out)
            return
        if set(os.listdir(out)) <= EXPORT_NAMES:
            old = aside(out)
            os.rename(out, old)
            os.rename(staging, out)
            shutil.rmtree(old, ignore_errors=True)
            return
        # Other files live there: move ours in one by one, the XML (which names the rest) last.
        for entry in sorted(staging.iterdir(), key=lambda p: p.name == "scene.xml"):
            target = out / entry.name
            if entry.is_dir() and target.exists():
                old = aside(target)
                os.rename(target, old)
                os.rename(entry, target)
                shutil.rmtree(old, ignore_errors=True)
            else:
                os.replace(entry, target)
    except OSError as error:
        from oceanboat.scene.errors import OceanboatError

        raise OceanboatError("output_dir", path=str(out), detail=error.strerror or str(error)) from None


def _export_into(scene: Scene, out_dir: str | Path, *, water_map: str = "normalmap",
                 progress: bool | None = False) -> Path:
    """Write ``scene`` as Mitsuba 3 XML with its meshes and bitmaps (see the module docstring).

    Parameters
    ----------
    scene
        A validated scene. Its integrator and boat-BSDF settings are ignored:
        the XML uses ``path`` with ``render.max_depth`` and the microfacet boat.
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
    if water_map not in WATER_MAPS:
        raise ParameterError("export.water_map", water_map, "choice", choices=", ".join(WATER_MAPS))
    with progress_bar(4, unit="step", desc="oceanboat export", enabled=progress) as bar:
        return _export_steps(scene, Path(out_dir), water_map, bar.update)


def _export_steps(scene: Scene, out: Path, water_map: str, step) -> Path:
    """:func:`_export_into`'s work: the sky, the water, the boat, the XML (``step()`` after each)."""

    mi = load_mitsuba(scene.render.variant)
    light = ms.lighting(scene, mi)
    root = ET.Element("scene", version="3.0.0")
    # Absorbing boat materials (attenuation > 0) need media: stock volpath.
    kind = "volpath" if ms.has_absorbing_media(_as_path(scene)) else "path"
    integrator = _el(root, "integrator", type=kind, id="integrator")
    _el(integrator, "integer", name="max_depth", value=scene.render.max_depth)
    _sensor_xml(root, mi, scene)

    _save_bitmap(mi, out / "sky.exr", light.environment)
    sky = _el(root, "emitter", type="envmap", id="sky")
    _el(sky, "string", name="filename", value="sky.exr")

    sun = _el(root, "shape", type="sphere", id="sun")
    _matrix(sun, "to_world", ms.sun_transform(mi, scene, light))
    emitter = _el(sun, "emitter", type="area")
    _rgb(emitter, "radiance", ms._visible_sun_radiance(light))

    step()
    _water_xml(root, mi, scene, out, water_map)
    step()

    _boat_xml(root, mi, scene, out, "boat_")

    for index, sub in enumerate(fleet_scenes(scene)):  # a fleet's boats as plain meshes, world frame
        _boat_xml(root, mi, sub, out, f"boat{ms.fleet_instance_id(index)}_")

    step()
    _write_manifest(out, scene)
    ET.indent(root)
    text = ('<?xml version="1.0" encoding="utf-8"?>\n'
            "<!-- Exported by oceanboat: renders in stock Mitsuba 3 (mi.load_file). -->\n"
            + haze_note(scene) + sky_note(scene) + ET.tostring(root, encoding="unicode") + "\n")
    path = out / "scene.xml"
    outputs.atomic_write_bytes(path, text.encode("utf-8"))
    step()
    return path


def _as_path(scene: Scene) -> Scene:
    """The scene as the export writes it: ``path`` (stock BSDFs, absorbing media)."""
    return scene.replace("render.integrator", "path")


def _boat_xml(root, mi, scene: Scene, out: Path, prefix: str) -> None:
    """The scene's boat: a PLY per render shape (``meshes/{prefix}{part}.ply``) with its stock BSDF."""
    meshes = ms.boat_shapes(scene)
    bsdfs = ms.boat_bsdfs(scene.replace("render.integrator", "path")
                          .replace("render.boat_bsdf", "microfacet"), stock_only=True)
    for part in ms.boat_parts(scene):
        mesh = ms.to_mi_mesh(mi, f"{prefix}{part}", meshes[part], {"type": "diffuse"})
        name = f"meshes/{prefix}{part}.ply"
        outputs.atomic_write(out / name, lambda tmp, m=mesh: m.write_ply(str(tmp)))
        shape = _el(root, "shape", type="ply", id=f"{prefix}{part}")
        _el(shape, "string", name="filename", value=name)
        _bsdf_xml(shape, bsdfs[part], out, f"{prefix}{part}")
        attenuation = ms.path_media(_as_path(scene)).get(part, 0.0)
        if attenuation > 0.0:  # Beer–Lambert inside: ms.absorbing_medium
            medium = _el(shape, "medium", type="homogeneous", name="interior")
            _el(medium, "float", name="sigma_t", value=_num(attenuation))
            _el(medium, "float", name="albedo", value="0")
            _el(medium, "boolean", name="sample_emitters", value="false")


def _write_manifest(out: Path, scene: Scene) -> None:
    """``manifest.json`` (what each file is, the scene and its seed) and ``render.sh``."""
    import json


    files = {"scene.xml": "the Mitsuba 3 scene (stock plugins only; paths relative)",
             "sky.exr": "the baked environment: sky above the horizon, deep water below",
             "render.sh": "how to render it with stock Mitsuba: sh render.sh [PYTHON]",
             "manifest.json": "this file"}
    for path in sorted(out.rglob("*")):
        name = path.relative_to(out).as_posix()
        if path.is_file() and name.startswith(("meshes/", "textures/")):
            files[name] = ("a mesh (binary PLY)" if name.startswith("meshes/")
                           else "a bitmap the scene reads")
    notes = [n.strip() for n in (haze_note(scene), sky_note(scene)) if n]
    manifest = {"what": "an oceanboat export of a scene to Mitsuba 3 XML",
                "oceanboat": __version__, "seed": scene.render.seed, "spp": scene.render.spp,
                "integrator": "volpath" if ms.has_absorbing_media(_as_path(scene)) else "path",
                "render": "sh render.sh",
                "differences": [n.removeprefix("<!-- ").removesuffix(" -->") for n in notes],
                "files": files, "scene": portable_dict(scene)}
    outputs.atomic_write_bytes(out / "manifest.json",
                               json.dumps(manifest, indent=1, default=str).encode("utf-8"))
    outputs.atomic_write_bytes(out / "render.sh", RENDER_SCRIPT.encode("utf-8"))
    (out / "render.sh").chmod(0o755)


def sky_note(scene: Scene) -> str:
    """An XML comment stating how the exported physical sky differs ("" for the constant sky).

    oceanboat's ``sky_map`` emitter adds a horizon band (0–2.8°, rows even in
    √(sin e)) to the map, where Hosek–Wilkie's radiance rises like √(sin e);
    stock ``envmap`` interpolates ``sky.exr`` bilinearly there (docs/sky.md).
    """
    if scene.sky.model != "sunsky":
        return ""
    return ("<!-- Difference from oceanboat: within 2.8 degrees of the horizon the sky is "
            "sky.exr interpolated bilinearly by stock envmap (up to about 9 % off sunsky in the "
            "first 0.35 degrees); oceanboat's sky_map emitter adds a horizon band there. -->\n")


def haze_note(scene: Scene) -> str:
    """An XML comment stating the aerial perspective the export leaves out ("" without it).

    Stock ``path`` cannot blend each segment toward the horizon sky
    (oceanboat renders it with ``hazy_path``): the exported scene is the same
    scene with the air clear. Fog's grey sky and dimmed sun are in the baked
    ``sky.exr`` and the sun's radiance, so they stay.
    """
    a = scene.atmosphere
    if not a.aerial_perspective:
        return ""
    return ("<!-- Difference from oceanboat: aerial perspective (atmosphere.visibility = "
            f"{a.visibility:g} km, Koschmieder T = exp(-3.912 d / V) per segment toward the "
            "horizon sky) is not expressed here; stock path renders this scene with clear "
            "air. oceanboat renders it with its hazy_path integrator. -->\n")
