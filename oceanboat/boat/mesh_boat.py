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
``metallicFactor``, ``roughnessFactor``; textures are not read) become one render
shape. OBJ materials give their diffuse colour, PLY vertex colours their mean;
a part without any is :data:`DEFAULT_COLOR` grey, metallic 0, roughness 0.5.
:mod:`oceanboat.boat.materials` maps them to Mitsuba's ``principled`` (``path``) and to
a Phong fit (``whitted``).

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
import math
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh

from oceanboat.boat.meshes import SEA_WATER_DENSITY, draft_of_volume, submerged_volume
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


@dataclass(frozen=True)
class MeshPart:
    """One render shape of an imported boat: its triangles (boat frame) and PBR factors."""

    mesh: trimesh.Trimesh
    base_color: tuple[float, float, float]
    metallic: float
    roughness: float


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


def _read_parts(path: str, parameter: str) -> list[tuple[np.ndarray, np.ndarray, tuple]]:
    """(vertices in the file's frame, faces, (colour, metallic, roughness)) of each primitive."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            loaded = trimesh.load(path, force="scene", process=False)  # NaN vertices kept, to refuse
    except Exception as error:  # trimesh raises ValueError, KeyError, IndexError, struct.error, ...
        raise _refuse(parameter, path, "mesh_unreadable",
                      detail=(str(error) or type(error).__name__)[:200]) from None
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
        parts.append((vertices, np.asarray(geometry.faces, dtype=np.int64), _material(geometry)))
    return parts


def _srgb_to_linear(c: np.ndarray) -> np.ndarray:
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def _material(geometry: trimesh.Trimesh) -> tuple:
    """(base colour linear RGB, metallic, roughness) of a primitive (see the module docstring)."""
    visual = geometry.visual
    material = getattr(visual, "material", None)
    color, metallic, roughness = np.asarray(DEFAULT_COLOR), 0.0, 0.5
    if material is not None and getattr(material, "baseColorFactor", None) is not None:
        color = np.asarray(material.baseColorFactor, dtype=float)[:3] / 255.0  # linear, as glTF's
        metallic = 0.0 if material.metallicFactor is None else float(material.metallicFactor)
        roughness = 1.0 if material.roughnessFactor is None else float(material.roughnessFactor)
    elif material is not None and getattr(material, "diffuse", None) is not None:
        color = _srgb_to_linear(np.asarray(material.diffuse, dtype=float)[:3] / 255.0)
    elif getattr(visual, "kind", None) == "vertex":
        color = _srgb_to_linear(np.asarray(visual.vertex_colors, dtype=float)[:, :3].mean(0) / 255.0)
    clean = np.clip(np.nan_to_num(color, nan=0.6), 0.0, 1.0)
    return (tuple(round(float(c), 6) for c in clean), float(np.clip(np.nan_to_num(metallic), 0, 1)),
            float(np.clip(np.nan_to_num(roughness, nan=0.5), 0, 1)))


def _checked_geometry(parts, path: str, parameter: str, length: float):
    """All the parts' vertices in the boat frame, scaled to ``length`` and placed; the extents."""
    if not parts:
        raise _refuse(parameter, path, "mesh_empty")
    if sum(len(f) for _, f, _ in parts) > MAX_MESH_FACES:
        raise _refuse(parameter, path, "mesh_too_many_faces", limit=MAX_MESH_FACES)
    every = np.concatenate([v for v, _, _ in parts])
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
    from oceanboat.boat.sloop import crease_normals

    parts = _read_parts(path, parameter)
    scale, offset, extent = _checked_geometry(parts, path, parameter, length)
    groups: dict[tuple, list] = {}
    for vertices, faces, material in parts:
        groups.setdefault(material, []).append(((vertices @ FILE_TO_BOAT.T + offset) * scale, faces))
    shapes = {}
    for index, (material, pieces) in enumerate(groups.items()):
        offsets = np.cumsum([0] + [len(v) for v, _ in pieces[:-1]])
        mesh = trimesh.Trimesh(np.concatenate([v for v, _ in pieces]),
                               np.concatenate([f + o for (_, f), o in zip(pieces, offsets, strict=True)]),
                               process=False)
        mesh.merge_vertices(merge_tex=True, merge_norm=True)
        mesh.update_faces(mesh.nondegenerate_faces())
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
