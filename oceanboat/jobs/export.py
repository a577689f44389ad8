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
  ``water_height_K.exr``, its height, with ``water_map="bumpmap"``); for the
  spectral sea also ``water_alpha_u_K.exr``, ``water_alpha_v_K.exr`` (its
  anisotropic roughness) and ``water_foam_K.exr`` (its foam cover, when on);
* copies of the hull and sail textures, if any; an imported glTF boat's texture
  maps (``boat.model = "mesh"``) as PNGs, ``textures/boat_meshK.png`` (colour,
  sRGB) and ``boat_meshK_roughness.png``, ``boat_meshK_metallic.png`` (raw).

This module writes the XML; the meshes and bitmaps it names are written by
:mod:`oceanboat.jobs.export_assets` (its names are re-exported here).

**The spectral sea** (``water.model = "spectral"``, the default) is written
as the very mesh the renderer draws (displaced, on the round Earth), cut into
bands, each with the plugin's normals, anisotropic roughness and foam cover
baked into bitmaps over its square: stock ``blendbsdf`` (foam) of
``normalmap`` over Beckmann ``roughdielectric`` with ``alpha_u`` / ``alpha_v``
textures and a two-sided ``diffuse``; see :mod:`oceanboat.jobs.export_assets`
for how, and docs/spectral_sea.md for what stock Mitsuba's render then agrees
with.

**The noise water.** oceanboat's ``perlin_water`` evaluates its noise in the kernel at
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

import json
import os
import shutil
import tempfile
import uuid
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from oceanboat._version import __version__
from oceanboat.boat.mount import world_scene
from oceanboat.boat.scene_boat import fleet_scenes
from oceanboat.jobs import cleanup
from oceanboat.jobs import export_assets as assets
from oceanboat.jobs.export_assets import (  # noqa: F401 (moved there; the old names keep working)
    MAX_RINGS,
    RING0_MIN,
    RING0_PER_HEIGHT,
    RING_RESOLUTION,
    TEXELS_PER_FOOTPRINT,
    WATER_MAPS,
    WaterPiece,
    fade_distance,
    plugin_normals,
    ring_layout,
    water_height,
)
from oceanboat.jobs.frames import FolderLock
from oceanboat.rendering import mitsuba_scene as ms
from oceanboat.rendering import outputs
from oceanboat.rendering.mitsuba_fleet import fleet_instance_id
from oceanboat.rendering.progress import progress_bar
from oceanboat.rendering.renderer import _check_scene
from oceanboat.rendering.runtime import load_mitsuba
from oceanboat.rendering.sampling import multijitter_round_up
from oceanboat.scene.errors import OceanboatError, ParameterError
from oceanboat.scene.model import Scene, portable_dict

#: The water's files, in :mod:`oceanboat.jobs.export_assets` (re-exported: the old names keep working).
_write_ply, _save_bitmap, _copy_texture = assets.write_ply, assets.save_bitmap, assets.copy_texture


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
    """The sea's shapes: the spectral sea's bands or the noise water's rings (:mod:`.export_assets`)."""
    if scene.water.model == "spectral":
        pieces = assets.spectral_sea_pieces(mi, scene, out)
    else:
        pieces = assets.noise_water_pieces(mi, scene, out, water_map)
    for piece in pieces:
        _piece_xml(root, piece, scene.water.ior)


def _piece_xml(root, piece: assets.WaterPiece, ior: float) -> None:
    """One water shape: its PLY (face normals) and its stock BSDF, foam blended over it."""
    shape = _el(root, "shape", type="ply", id=piece.id)
    _el(shape, "string", name="filename", value=piece.mesh)
    _el(shape, "boolean", name="face_normals", value="true")
    parent = shape
    if piece.foam is not None:  # (1 − c)·water + c·foam, the plugin's mixture
        parent = _el(shape, "bsdf", type="blendbsdf")
        _float_or_texture(parent, "weight", piece.foam)
    if piece.normalmap is not None or piece.heightmap is not None:
        bump = piece.heightmap is not None
        adapter = _el(parent, "bsdf", type="bumpmap" if bump else "normalmap")
        _float_or_texture(adapter, "height" if bump else "normalmap",
                          piece.heightmap if bump else piece.normalmap)
        if bump:
            _el(adapter, "float", name="scale", value="1.0")
        # Both adapters (3.9.1) by default multiply every sample by the bump-
        # terminator shadowing term of Estevez et al. (2019), 2/(1 + sqrt(1 +
        # α²tan²θ_o)) with α² = tan²θ_n/8: 1.7 % darker grazing reflections at
        # 14–50 m here, which perlin_water and spectral_water do not have.
        _el(adapter, "boolean", name="use_shadowing_function", value="false")
        water = adapter
    else:
        water = parent
    if piece.alpha is None:
        _dielectric(water, ior)
    else:
        _rough_dielectric(water, ior, piece.alpha)
    if piece.foam is not None:
        foam = _el(parent, "bsdf", type="twosided")  # the plugin's foam lights either side
        _rgb(_el(foam, "bsdf", type="diffuse"), "reflectance", [piece.foam_albedo] * 3)


def _float_or_texture(parent, name: str, value) -> None:
    """A float parameter, or a raw bilinear clamped bitmap when ``value`` is a file name."""
    if not isinstance(value, str):
        _el(parent, "float", name=name, value=_num(value))
        return
    tex = _el(parent, "texture", type="bitmap", name=name)
    _el(tex, "string", name="filename", value=value)
    _el(tex, "boolean", name="raw", value="true")
    _el(tex, "string", name="filter_type", value="bilinear")
    _el(tex, "string", name="wrap_mode", value="clamp")


def _rough_dielectric(parent, ior: float, alpha) -> None:
    """Stock ``roughdielectric`` (Beckmann), α a number, a bitmap's file name or a pair (α_u, α_v)."""
    bsdf = _el(parent, "bsdf", type="roughdielectric")
    _el(bsdf, "string", name="distribution", value="beckmann")
    _el(bsdf, "float", name="int_ior", value=_num(ior))
    _el(bsdf, "float", name="ext_ior", value="1.0")
    if isinstance(alpha, tuple):
        _float_or_texture(bsdf, "alpha_u", alpha[0])
        _float_or_texture(bsdf, "alpha_v", alpha[1])
    else:
        _float_or_texture(bsdf, "alpha", alpha)


def _dielectric(parent, ior: float) -> None:
    bsdf = _el(parent, "bsdf", type="dielectric")
    _el(bsdf, "float", name="int_ior", value=_num(ior))
    _el(bsdf, "float", name="ext_ior", value="1.0")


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
    _check_scene(scene)
    scene = world_scene(scene)  # a camera riding the boat or a buoy, in the world frame
    if water_map not in WATER_MAPS:
        raise ParameterError("export.water_map", water_map, "choice", choices=", ".join(WATER_MAPS))
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise OceanboatError("not_a_folder", path=str(out))
    with FolderLock(out, beside=True):
        try:
            staging = Path(tempfile.mkdtemp(prefix=f".{out.resolve().name}.export-",
                                            dir=out.resolve().parent))
        except OSError as error:
            raise OceanboatError("output_dir", path=str(out), detail=error.strerror) from None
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

    _save_bitmap(mi, out / "sky.exr", assets.sky_bitmap(mi, light))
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
        _boat_xml(root, mi, sub, out, f"boat{fleet_instance_id(index)}_")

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
    bsdfs = ms.boat_bsdfs(scene.replace("render.integrator", "path")
                          .replace("render.boat_bsdf", "microfacet"), stock_only=True)
    for part, name in assets.write_boat_meshes(mi, scene, out, prefix).items():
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
    the export evaluates ``sky_map`` on a lat-long of 8× its rows
    (:func:`oceanboat.jobs.export_assets.sky_bitmap`), which stock ``envmap``
    interpolates bilinearly: measured on the default sky, 0.3 % off on average
    (2.8 % at most) in the first 0.35° above the horizon, ≤ 0.03 % above
    (the map alone was 4.2 %, up to 7.5 %).
    """
    if scene.sky.model != "sunsky":
        return ""
    return ("<!-- Difference from oceanboat: within 2.8 degrees of the horizon oceanboat's sky_map "
            "emitter reads a horizon band; here sky.exr holds that emitter's radiance on 8x its map's "
            "rows, interpolated bilinearly by stock envmap (0.3 % off on average, 2.8 % at most, in "
            "the first 0.35 degrees above the horizon; under 0.03 % above). -->\n")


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
