"""Your own boat: a glTF/GLB, OBJ or PLY mesh as ``boat.model = "mesh"`` (SPEC §17).

:func:`load_mesh_boat` reads the file with trimesh, checks it and turns it into
the **boat frame** of :mod:`oceanboat.boat.meshes` (+x bow, +y up, +z starboard,
x = 0 at mid-length, z = 0 on the centre line of its bounding box, y = 0 at its
lowest point), scaled so that its length along the bow axis is ``boat.length``.

**Axes of the file.** glTF's own convention: **+Y up, +Z forward** (the bow
points along +Z), so +X is the boat's port side; metres or any unit (the scale
is set by ``boat.length``). OBJ and PLY files are read with the same axes.
The map to the boat frame is (x, y, z)_file ↦ (z, y, −x)_boat, a rotation.

**Materials.** Each glTF primitive's PBR factors (``baseColorFactor`` linear RGB,
``metallicFactor``, ``roughnessFactor``) become one render shape. OBJ materials
give their diffuse colour, PLY vertex colours their mean; a part without any is
:data:`DEFAULT_COLOR` grey, metallic 0, roughness 0.5. :mod:`oceanboat.boat.materials`
maps them to Mitsuba's ``principled`` (``path``) and to a Phong fit (``whitted``).

**Textures.** A glTF ``baseColorTexture`` (sRGB) and ``metallicRoughnessTexture``
(linear: roughness in G, metallic in B) are read with the primitive's
``TEXCOORD_0`` (:class:`MeshTextures`): the factors are baked into the 8-bit
pixels (colour multiplied in linear light, then back to sRGB), so that stock
Mitsuba ``bitmap`` textures carry them (``principled``'s ``base_color``,
``roughness``, ``metallic``; ``whitted_material``'s ``color``, its Phong fit from
the maps' means). The mesh keeps its UVs (trimesh's, v up; Mitsuba's are flipped
by :func:`oceanboat.boat.meshes.mitsuba_texcoords`), and ``oceanboat export`` writes
the maps as PNGs next to the XML. Texture transforms (``KHR_texture_transform``),
``TEXCOORD_1`` and alpha are not read; a textured primitive without UVs takes
the texture's mean colour. A texture that cannot be decoded (trimesh cannot
open it, Pillow cannot decode it, or it exceeds
:data:`oceanboat.boat.textures.MAX_TEXTURE_PIXELS`) refuses the file: a
:class:`~oceanboat.scene.errors.ParameterError` naming the parameter
(``mesh_unreadable``), no silent fallback to the factor colour. The one stated
fallback: a KTX2 image (``KHR_texture_basisu``), which trimesh does not read, is
left out with a :class:`MeshTextureSkipped` warning, and its material takes its
factors alone.

**Draft.** Watertight (after merging coincident vertices): the draft from
buoyancy, displaced volume × 1025 kg m⁻³ = ``boat.mass``, by bisection
(:func:`oceanboat.boat.meshes.submerged_volume`, as the sloop's). Otherwise the stated
fallback: draft = :data:`FALLBACK_DRAFT_FRACTION` × the model's height, with a
warning that says so. ``boat.draft`` overrides both.

The file is checked at the scene's boundary (:func:`check_mesh_file`): a bad one
is a :class:`~oceanboat.scene.errors.ParameterError` naming the parameter.
"""

from __future__ import annotations

import functools
import hashlib
import logging
import math
import re
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh

from oceanboat.boat.meshes import SEA_WATER_DENSITY, draft_of_volume, submerged_volume
from oceanboat.boat.sloop import crease_normals
from oceanboat.boat.textures import MAX_TEXTURE_PIXELS
from oceanboat.scene.errors import ParameterError

#: File name endings read (through trimesh).
MESH_SUFFIXES = (".glb", ".gltf", ".obj", ".ply")
#: Largest mesh file read [bytes].
MAX_MESH_BYTES = 256 << 20
#: Most triangles accepted (a boat in a sea picture needs far fewer).
MAX_MESH_FACES = 2_000_000
#: Largest extent of the file's model in its own units; beyond it (or at zero) the size is absurd.
MESH_EXTENT_LIMITS = (1e-6, 1e7)
#: Beam and height of the model, as fractions of its length, outside which it is no boat.
MESH_PROPORTIONS = {"beam": (0.02, 2.0), "height": (0.02, 5.0)}
#: Draft of a model that is not watertight, as a fraction of its height (stated in a warning).
FALLBACK_DRAFT_FRACTION = 0.2
#: Base colour (linear RGB) of a part without a material.
DEFAULT_COLOR = (0.6, 0.6, 0.6)
#: The file's axes (glTF: +Y up, +Z forward, +X port) → the boat frame (+x bow, +y up, +z starboard).
FILE_TO_BOAT = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])


class MeshNotWatertight(UserWarning):
    """The imported boat is not watertight: its draft is the stated fallback."""


class MeshTextureSkipped(UserWarning):
    """A texture of the imported boat is in a format not read (KTX2): the factors alone colour it."""


@dataclass(frozen=True, eq=False)
class MeshTextures:
    """A glTF primitive's texture maps, its factors baked in; equal when their pixels are.

    Row 0 of each array is the image's top row (glTF's and Mitsuba's v = 0).

    Attributes
    ----------
    base_color
        (h, w, 3) uint8 sRGB: ``baseColorTexture`` × ``baseColorFactor``, or None.
    roughness, metallic
        (h, w, 1) uint8 linear: G and B of ``metallicRoughnessTexture`` × their
        factors, or None.
    """

    base_color: np.ndarray | None
    roughness: np.ndarray | None
    metallic: np.ndarray | None

    @functools.cached_property
    def digest(self) -> str:
        """A hash of the maps' pixels (what equality and grouping use)."""
        h = hashlib.blake2b(digest_size=16)
        for pixels in (self.base_color, self.roughness, self.metallic):
            h.update(b"-" if pixels is None else repr(pixels.shape).encode() + pixels.tobytes())
        return h.hexdigest()

    def __eq__(self, other) -> bool:
        return isinstance(other, MeshTextures) and other.digest == self.digest

    def __hash__(self) -> int:
        return hash(self.digest)


@dataclass(frozen=True)
class MeshPart:
    """One render shape of an imported boat: its triangles (boat frame, with UVs) and PBR factors.

    With ``textures``, ``base_color`` is the factor (the texture holds it baked in) and
    ``metallic``, ``roughness`` are the means of their maps (the Phong fit's).
    """

    mesh: trimesh.Trimesh
    base_color: tuple[float, float, float]
    metallic: float
    roughness: float
    textures: MeshTextures | None = None


@dataclass(frozen=True)
class MeshBoat:
    """An imported boat in the boat frame, scaled to its length.

    Attributes
    ----------
    parts
        Render shapes by name (``mesh0``, ``mesh1``, …; one per material).
    hull
        All the parts as one mesh (the buoyancy, the pose's waterline, the export).
    watertight
        Whether ``hull`` is closed (then the draft comes from buoyancy).
    length, beam, height
        Its extents [m] along x, z and y.
    """

    parts: dict
    hull: trimesh.Trimesh
    watertight: bool
    length: float
    beam: float
    height: float

    @property
    def volume(self) -> float:
        """Enclosed volume [m³] (0 when not watertight)."""
        return float(self.hull.volume) if self.watertight else 0.0


@dataclass
class MeshBoatMeshes:
    """The imported boat's parts as :func:`oceanboat.boat.scene_boat.boat_export_meshes` gives them."""

    hull: trimesh.Trimesh

    def as_dict(self) -> dict[str, trimesh.Trimesh]:
        """The one part, ``hull`` (all the file's parts)."""
        return {"hull": self.hull}


def _refuse(parameter: str, path, key: str, **fields) -> ParameterError:
    return ParameterError(parameter, str(path), key, **fields)


def check_mesh_file(path: str | Path, parameter: str, length: float) -> MeshBoat:
    """Read and check the mesh file ``path`` for a boat of ``length`` [m], or refuse it.

    Cached by path, size and time stamp (as textures are).

    Raises
    ------
    ParameterError
        ``parameter``: an unknown suffix, a missing, huge or unreadable file,
        no triangles, non-finite vertices, an absurd size or shape.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in MESH_SUFFIXES:
        raise _refuse(parameter, path, "file_extension", choices=", ".join(MESH_SUFFIXES))
    try:
        info = path.stat()
    except OSError as error:
        raise _refuse(parameter, path, "file_exists" if isinstance(error, FileNotFoundError)
                      else "path_invalid", detail=error.strerror) from None
    if info.st_size > MAX_MESH_BYTES:
        raise _refuse(parameter, path, "file_too_large", size=info.st_size, limit=MAX_MESH_BYTES)
    return _loaded(str(path), info.st_size, info.st_mtime_ns, parameter, float(length))


class _ImageFailures(logging.Handler):
    """trimesh's notes (debug level) that it could not open an image of the file (it drops
    them): ``failures``; images of a format it does not read (KTX2): ``skipped``.

    Records at or above the level trimesh's logger had go on to its parents as before.
    """

    def __init__(self, logger: logging.Logger) -> None:
        super().__init__(logging.DEBUG)
        self.logger, self.failures, self.skipped = logger, [], []
        self.before = (logger.level, logger.propagate, logger.getEffectiveLevel())

    def __enter__(self) -> _ImageFailures:
        self.logger.setLevel(logging.DEBUG)
        self.logger.propagate = False
        self.logger.addHandler(self)
        return self

    def __exit__(self, *exc) -> None:
        self.logger.removeHandler(self)
        self.logger.setLevel(self.before[0])
        self.logger.propagate = self.before[1]

    def emit(self, record: logging.LogRecord) -> None:
        message = record.getMessage()
        if "image" in message and "unsupported" in message:
            self.skipped.append(message)
        elif "image" in message and any(w in message for w in ("fail", "unable")):
            error = record.exc_info[1] if record.exc_info else None
            detail = re.sub(r" ?<[\w.]+ object at 0x[0-9a-f]+>", "", str(error or "")).strip()
            self.failures.append(detail or message)
        if record.levelno >= self.before[2] and self.before[1] and self.logger.parent:
            self.logger.parent.handle(record)


def _read_parts(path: str, parameter: str) -> list[tuple]:
    """(vertices in the file's frame, faces, (colour, metallic, roughness, textures), uv) of each primitive."""
    try:
        with warnings.catch_warnings(), _ImageFailures(logging.getLogger("trimesh")) as images:
            warnings.simplefilter("ignore")
            loaded = trimesh.load(path, force="scene", process=False)  # NaN vertices kept, to refuse
    except Exception as error:  # trimesh raises ValueError, KeyError, IndexError, struct.error, ...
        raise _refuse(parameter, path, "mesh_unreadable",
                      detail=(str(error) or type(error).__name__)[:200]) from None
    if images.failures:
        raise _refuse(parameter, path, "mesh_unreadable",
                      detail=f"a texture image cannot be decoded: {images.failures[0]}"[:200])
    if images.skipped:
        warnings.warn(f"{parameter} = {path}: a texture in a format trimesh does not read (KTX2) "
                      f"is left out; its material takes its factors alone", MeshTextureSkipped, stacklevel=2)
    parts = []
    for node in loaded.graph.nodes_geometry:
        transform, name = loaded.graph[node]
        geometry = loaded.geometry.get(name)
        if not isinstance(geometry, trimesh.Trimesh) or len(geometry.faces) == 0:
            continue  # points, lines, empty primitives
        vertices = np.asarray(geometry.vertices, dtype=np.float64)
        if not np.isfinite(vertices).all():
            raise _refuse(parameter, path, "mesh_nonfinite")
        vertices = vertices @ np.asarray(transform)[:3, :3].T + np.asarray(transform)[:3, 3]
        material, uv = _material(geometry, path, parameter)
        parts.append((vertices, np.asarray(geometry.faces, dtype=np.int64), material, uv))
    return parts


def _srgb_to_linear(c: np.ndarray) -> np.ndarray:
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def _linear_to_srgb(c: np.ndarray) -> np.ndarray:
    return np.where(c <= 0.0031308, 12.92 * c, 1.055 * np.maximum(c, 0.0031308) ** (1.0 / 2.4) - 0.055)


def _has_maps(material) -> bool:
    return any(getattr(material, key, None) is not None
               for key in ("baseColorTexture", "metallicRoughnessTexture"))


def _factors(geometry: trimesh.Trimesh) -> tuple[np.ndarray, float, float]:
    """(base colour linear RGB, metallic, roughness) of a primitive's factors (see the module docstring)."""
    visual = geometry.visual
    material = getattr(visual, "material", None)
    color, metallic, roughness = np.asarray(DEFAULT_COLOR), 0.0, 0.5
    if material is not None and (getattr(material, "baseColorFactor", None) is not None
                                 or _has_maps(material)):
        factor = material.baseColorFactor  # glTF's default: white
        color = np.ones(3) if factor is None else np.asarray(factor, dtype=float)[:3] / 255.0  # linear
        metallic = 0.0 if material.metallicFactor is None else float(material.metallicFactor)
        roughness = 1.0 if material.roughnessFactor is None else float(material.roughnessFactor)
    elif material is not None and getattr(material, "diffuse", None) is not None:
        color = _srgb_to_linear(np.asarray(material.diffuse, dtype=float)[:3] / 255.0)
    elif getattr(visual, "kind", None) == "vertex":
        color = _srgb_to_linear(np.asarray(visual.vertex_colors, dtype=float)[:, :3].mean(0) / 255.0)
    return (np.clip(np.nan_to_num(color, nan=0.6), 0.0, 1.0), float(np.clip(np.nan_to_num(metallic), 0, 1)),
            float(np.clip(np.nan_to_num(roughness, nan=0.5), 0, 1)))


def _material(geometry: trimesh.Trimesh, path: str, parameter: str) -> tuple[tuple, np.ndarray | None]:
    """((base colour, metallic, roughness, textures), uv or None) of a primitive (the module docstring)."""
    color, metallic, roughness = _factors(geometry)
    material = getattr(geometry.visual, "material", None)
    uv = getattr(geometry.visual, "uv", None)
    textures = _textures(material, color, path, parameter) if _has_maps(material) else None
    if textures is not None and (uv is None or len(uv) != len(geometry.vertices)
                                 or not np.isfinite(np.asarray(uv, dtype=float)).all()):
        textures, color = None, _mean_color(textures, color)  # no UVs: the texture's mean colour
    if textures is not None:
        if textures.roughness is not None:  # the Phong fit's finish: the maps' means
            roughness = round(float(textures.roughness.mean() / 255.0), 6)
        if textures.metallic is not None:
            metallic = round(float(textures.metallic.mean() / 255.0), 6)
    key = (tuple(round(float(c), 6) for c in color), metallic, roughness, textures)
    return key, None if textures is None else np.asarray(uv, dtype=np.float64)


def _mean_color(textures: MeshTextures, color: np.ndarray) -> np.ndarray:
    if textures.base_color is None:
        return color
    return _srgb_to_linear(textures.base_color.reshape(-1, 3) / 255.0).mean(0)


def _pixels(image, mode: str, path: str, parameter: str) -> np.ndarray:
    """The 8-bit pixels of a (lazily decoded) PIL image, or the file refused."""

    try:
        width, height = image.size
        if width * height > MAX_TEXTURE_PIXELS:
            raise ValueError(f"{width}×{height} pixels, more than {MAX_TEXTURE_PIXELS}")
        return np.array(image.convert(mode), dtype=np.uint8).reshape(height, width, len(mode))
    except Exception as error:  # Pillow raises OSError, ValueError, SyntaxError, zlib.error, ...
        raise _refuse(parameter, path, "mesh_unreadable",
                      detail=f"a texture image cannot be decoded: {error or type(error).__name__}"[:200]
                      ) from None


def _textures(material, color: np.ndarray, path: str, parameter: str) -> MeshTextures:
    """The maps of a glTF PBR material with its factors baked in."""
    base = getattr(material, "baseColorTexture", None)
    finish = getattr(material, "metallicRoughnessTexture", None)
    base_pixels = roughness = metallic = None
    if base is not None:
        base_pixels = _pixels(base, "RGB", path, parameter)
        if not np.allclose(color, 1.0):  # × the factor, in linear light
            linear = _srgb_to_linear(base_pixels / 255.0) * color
            base_pixels = np.rint(255.0 * np.clip(_linear_to_srgb(linear), 0, 1)).astype(np.uint8)
    if finish is not None:
        pixels = _pixels(finish, "RGB", path, parameter).astype(np.float64)
        # With a map, an absent factor is glTF's 1 (without one, metallic stays 0: see _factors).
        factors = [1.0 if f is None else float(np.clip(np.nan_to_num(f), 0, 1))
                   for f in (material.roughnessFactor, material.metallicFactor)]
        roughness, metallic = (np.rint(pixels[..., [channel]] * f).astype(np.uint8)
                               for channel, f in zip((1, 2), factors, strict=True))
    return MeshTextures(base_pixels, roughness, metallic)


def _checked_geometry(parts, path: str, parameter: str, length: float):
    """All the parts' vertices in the boat frame, scaled to ``length`` and placed; the extents."""
    if not parts:
        raise _refuse(parameter, path, "mesh_empty")
    if sum(len(part[1]) for part in parts) > MAX_MESH_FACES:
        raise _refuse(parameter, path, "mesh_too_many_faces", limit=MAX_MESH_FACES)
    every = np.concatenate([part[0] for part in parts])
    if not np.isfinite(every).all():
        raise _refuse(parameter, path, "mesh_nonfinite")
    every = every @ FILE_TO_BOAT.T
    lo, hi = every.min(axis=0), every.max(axis=0)
    extent = hi - lo
    low, high = MESH_EXTENT_LIMITS
    if not (extent[0] >= low and extent.max() <= high):
        raise _refuse(parameter, path, "mesh_absurd_size", size=f"{extent.max():.3g}",
                      low=f"{low:g}", high=f"{high:g}")
    scale = length / extent[0]
    for name, axis in (("beam", 2), ("height", 1)):
        least, most = MESH_PROPORTIONS[name]
        if not least <= extent[axis] / extent[0] <= most:
            raise _refuse(parameter, path, "mesh_proportions", what=name,
                          ratio=f"{extent[axis] / extent[0]:.3g}", low=f"{least:g}", high=f"{most:g}")
    offset = -np.array([0.5 * (lo[0] + hi[0]), lo[1], 0.5 * (lo[2] + hi[2])])
    return scale, offset, extent * scale


@functools.lru_cache(maxsize=16)
def _loaded(path: str, size: int, mtime_ns: int, parameter: str, length: float) -> MeshBoat:

    parts = _read_parts(path, parameter)
    scale, offset, extent = _checked_geometry(parts, path, parameter, length)
    groups: dict[tuple, list] = {}
    for vertices, faces, material, uv in parts:
        groups.setdefault(material, []).append(((vertices @ FILE_TO_BOAT.T + offset) * scale, faces,
                                                np.zeros((len(vertices), 2)) if uv is None else uv))
    shapes = {}
    for index, (material, pieces) in enumerate(groups.items()):
        offsets = np.cumsum([0] + [len(piece[0]) for piece in pieces[:-1]])
        mesh = trimesh.Trimesh(np.concatenate([piece[0] for piece in pieces]),
                               np.concatenate([p[1] + o for p, o in zip(pieces, offsets, strict=True)]),
                               visual=trimesh.visual.TextureVisuals(uv=np.concatenate([p[2] for p in pieces])),
                               process=False)
        textured = material[3] is not None
        mesh.merge_vertices(merge_tex=not textured, merge_norm=True)  # textured: UV seams stay split
        mesh.update_faces(mesh.nondegenerate_faces())
        if not textured:
            mesh.visual = trimesh.visual.TextureVisuals(uv=np.zeros((len(mesh.vertices), 2)))
        shapes[f"mesh{index}"] = MeshPart(crease_normals(mesh), *material)
    hull = trimesh.util.concatenate([p.mesh for p in shapes.values()])
    hull = trimesh.Trimesh(hull.vertices, hull.faces, process=False)
    hull.merge_vertices(merge_tex=True, merge_norm=True)
    watertight = bool(hull.is_watertight and hull.is_winding_consistent and abs(hull.volume) > 0)
    if watertight and hull.volume < 0:
        hull.invert()
    return MeshBoat(shapes, hull, watertight, float(extent[0]), float(extent[2]), float(extent[1]))


def mesh_draft(boat: MeshBoat, mass_kg: float, water_density: float = SEA_WATER_DENSITY) -> float:
    """Depth [m] of the model's lowest point below the water: buoyancy, or the fallback (a warning).

    Raises
    ------
    ValueError
        A watertight model that ``mass_kg`` sinks (the message gives the most it floats).
    """
    if not boat.watertight:
        draft = FALLBACK_DRAFT_FRACTION * boat.height
        warnings.warn(f"boat.mesh is not watertight, so its draft is not from buoyancy: draft = "
                      f"{FALLBACK_DRAFT_FRACTION:g} × its height {boat.height:.3g} m = {draft:.3g} m "
                      f"(set boat.draft to choose it)", MeshNotWatertight, stacklevel=2)
        return draft
    key = (float(mass_kg), float(water_density))
    known = _DRAFTS.setdefault(id(boat.hull), (boat.hull, {}))[1]
    if key not in known:
        known[key] = _buoyancy_draft(boat.hull, *key, boat.height)
    return known[key]


#: Drafts found, by the hull (kept alive here, so its id is not reused) and (mass, density).
_DRAFTS: dict[int, tuple] = {}


def most_mass(boat: MeshBoat, water_density: float = SEA_WATER_DENSITY) -> float:
    """The most mass [kg] a watertight model floats (water at its top); inf for the fallback."""
    return water_density * boat.volume if boat.watertight else math.inf


def _buoyancy_draft(hull: trimesh.Trimesh, mass_kg: float, rho: float, height: float) -> float:
    target = mass_kg / rho
    if not 0.0 < target <= submerged_volume(hull, height):
        raise ValueError(f"mass {mass_kg:g} kg must be in (0, {rho * submerged_volume(hull, height):.4g}] kg")
    return draft_of_volume(hull, target, height, 1e-9 * height)
