"""The scene model: :class:`Scene`, built and validated from a dict or a file, and overridden.

A scene is data — a TOML file or the same structure as Python dataclasses —
and no code runs from it. :func:`load_scene` reads and validates a file,
:func:`scene_from_dict` validates a nested dict, :func:`apply_overrides` applies
``--set key=value`` overrides, :func:`save_scene` writes TOML back, and
:func:`describe_parameters` lists every parameter with its unit, range and
default. Frames and angles follow :mod:`oceanboat.scene.frame`.

The groups' dataclasses are :mod:`oceanboat.scene.groups`, the file's reading and
writing :mod:`oceanboat.scene.scene_file`, the cross-field checks
:mod:`oceanboat.scene.validation`; this module hands out their public names too.

Example
-------
>>> import oceanboat
>>> scene = oceanboat.default_scene()
>>> scene = scene.replace("wind.speed", 12.0)
>>> scene.wind.speed
12.0
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from oceanboat.scene.errors import NO_VALUE, ParameterError
from oceanboat.scene.groups import (
    ENERGY_TOLERANCE,
    Animation,
    Atmosphere,
    Boat,
    Camera,
    Material,
    RenderSettings,
    Sky,
    Sloop,
    Sun,
    Water,
    Wind,
)
from oceanboat.scene.params import Param, check_value, param, plain_value, to_toml_value
from oceanboat.scene.scene_file import (
    MAX_NESTING,
    MAX_SCENE_BYTES,
    SCENE_VERSION,
    nesting_depth,
    parse_override,
    read_scene_file,
    save_scene,
)
from oceanboat.scene.validation import SUN_ANGULAR_RADIUS_DEG, check_scene, scene_value, unknown_key

__all__ = [
    "ENERGY_TOLERANCE", "MAX_FLEET", "MAX_NESTING", "MAX_SCENE_BYTES", "SCENE_VERSION",
    "SUN_ANGULAR_RADIUS_DEG", "Animation", "Atmosphere", "Boat", "Camera", "Material",
    "RenderSettings", "Scene", "Sky", "Sloop", "Sun", "Water", "Wind", "apply_overrides",
    "default_scene", "describe_parameters", "fixed_changes", "load_scene", "parameter_table",
    "parse_override", "portable_dict", "read_scene_file", "save_scene", "scene_from_dict",
    "scene_value",
]


def _group(cls: type) -> Any:
    return dataclasses.field(default_factory=cls, metadata={"group": cls})


@dataclass(frozen=True)
class Scene:
    """A whole oceanboat scene. Immutable: change it with :meth:`replace`."""

    version: int = param(SCENE_VERSION, "int", "scene-file format version (as Mitsuba's XML has one): "
                         "a file without it is read as version 1", low=1, high=SCENE_VERSION,
                         updatable=False)
    render: RenderSettings = _group(RenderSettings)
    camera: Camera = _group(Camera)
    sun: Sun = _group(Sun)
    sky: Sky = _group(Sky)
    atmosphere: Atmosphere = _group(Atmosphere)
    wind: Wind = _group(Wind)
    water: Water = _group(Water)
    boat: Boat = _group(Boat)
    #: More boats (``[[fleet]]``): each entry a table of the ``boat`` keys, with their ranges.
    fleet: tuple = field(default=(), metadata={"fleet": Boat})
    animation: Animation = _group(Animation)
    #: Folder that relative paths in the scene were resolved against (not a parameter).
    source_dir: str | None = field(default=None, compare=False)

    def to_dict(self) -> dict:
        """The scene as a nested dict of TOML values (absent optionals left out)."""
        return _to_dict(self)

    def replace(self, name: str, value: Any) -> Scene:
        """A copy with the parameter ``name`` (dotted path) set to ``value``, validated."""
        return apply_overrides(self, {name: value})

    def get(self, name: str) -> Any:
        """The value of the parameter ``name`` (dotted path; ``fleet[0].heading`` for a fleet entry)."""
        node: Any = self
        for part in name.split("."):
            key, index = _indexed(part)
            node = getattr(node, key)
            if index is not None:
                node = node[index]
        return node


#: Most entries of ``[[fleet]]`` (boat 1 is the ``boat`` group; ids 2 … MAX_FLEET + 1).
MAX_FLEET = 64


def _indexed(part: str) -> tuple[str, int | None]:
    """``"fleet[3]"`` → ("fleet", 3); a plain key → (key, None)."""
    if part.endswith("]") and "[" in part:
        key, _, index = part[:-1].partition("[")
        if index.isdigit():
            return key, int(index)
    return part, None


def _to_dict(obj: Any) -> dict:
    result: dict[str, Any] = {}
    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name)
        if "group" in f.metadata:
            result[f.name] = _to_dict(value)
        elif "fleet" in f.metadata:
            if value:
                result[f.name] = [_to_dict(entry) for entry in value]
        elif "param" in f.metadata and value is not None:
            result[f.name] = to_toml_value(value)
    return result


def _build(cls: type, data: Any, prefix: str, base_dir: Path | None) -> Any:
    """Validate ``data`` (a dict for the group ``cls``) and build the dataclass."""
    if not isinstance(data, dict):
        raise ParameterError(prefix or "scene", data, "table", group=prefix)
    fields = {f.name: f for f in dataclasses.fields(cls) if f.metadata}
    for key in data:
        if key not in fields:
            raise unknown_key(prefix, key, list(fields))
    values = {}
    for name, f in fields.items():
        dotted = f"{prefix}.{name}" if prefix else name
        if "group" in f.metadata:
            default = f.default if f.default is not dataclasses.MISSING else f.default_factory()
            sub = data.get(name)
            values[name] = default if sub is None else _build(
                f.metadata["group"], {**_to_dict(default), **sub} if isinstance(sub, dict)
                else sub, dotted, base_dir)
        elif "fleet" in f.metadata:
            values[name] = _build_fleet(f.metadata["fleet"], data.get(name, []), dotted, base_dir)
        elif name in data:
            values[name] = check_value(dotted, data[name], f.metadata["param"], base_dir)
    return cls(**values)


def _build_fleet(cls: type, data: Any, name: str, base_dir: Path | None) -> tuple:
    """``[[fleet]]``: a list of tables, each checked as the ``boat`` group (errors name ``fleet[i].key``).

    An entry's absent keys take the table's defaults (not the ``boat`` group's values).
    """
    if isinstance(data, dict):
        data = [data]  # --set fleet={...}: one entry
    if not isinstance(data, list | tuple) or len(data) > MAX_FLEET:
        raise ParameterError(name, data, "fleet_entries", most=MAX_FLEET)
    return tuple(_build(cls, entry, f"{name}[{i}]", base_dir) for i, entry in enumerate(data))


def scene_from_dict(data: dict, base_dir: str | Path | None = None) -> Scene:
    """Validate a nested dict (the structure of a TOML scene file) into a :class:`Scene`.

    Parameters
    ----------
    data
        Groups ``render``, ``camera``, ``sun``, ... as dicts; absent parameters
        take their defaults.
    base_dir
        Folder that relative file paths (textures, polar) are resolved against.

    Raises
    ------
    ParameterError
        For the first parameter that is not allowed (unknown keys included).
    """
    if not isinstance(data, dict):
        raise TypeError(f"data must be a dict of parameter groups, not {type(data).__name__}")
    base = Path(base_dir) if base_dir is not None else None
    if nesting_depth(data) > MAX_NESTING:
        raise ParameterError("scene", "...", "too_deep", depth=MAX_NESTING)
    scene = _build(Scene, data, "", base)
    scene = dataclasses.replace(scene, source_dir=str(base) if base else None)
    check_scene(scene)
    return scene


def default_scene() -> Scene:
    """The built-in default scene: a sailing boat on a sunny afternoon sea."""
    return scene_from_dict({})


def load_scene(path: str | Path, overrides: dict[str, Any] | None = None) -> Scene:
    """Load, override and validate a TOML scene file.

    Relative paths inside the file are resolved against the file's folder.
    """
    data = read_scene_file(path)
    if overrides:
        data = _merge_overrides(data, overrides)
    return scene_from_dict(data, base_dir=Path(path).resolve().parent)


def _merge_overrides(data: dict, overrides: dict[str, Any]) -> dict:
    merged = _deep_copy(data)
    for name, value in overrides.items():
        parts = name.split(".")
        node = merged
        cls: type = Scene
        for depth, part in enumerate(parts):
            fields = {f.name: f for f in dataclasses.fields(cls) if f.metadata}
            prefix = ".".join(parts[:depth])
            part, index = _indexed(part)
            if part not in fields:
                raise unknown_key(prefix, part, list(fields))
            f = fields[part]
            last = depth == len(parts) - 1
            if "fleet" in f.metadata:
                if index is None or last:
                    if not last:
                        raise unknown_key(prefix, parts[depth], [f"{part}[0]"])
                    node = _fleet_entry(node, part, index, value, name)
                    continue
                cls, node = f.metadata["fleet"], _fleet_entry(node, part, index, None, name)
            elif "group" in f.metadata:
                if last:
                    raise ParameterError(name, value, "table", group=name)
                cls = f.metadata["group"]
                node = node.setdefault(part, {})
                if not isinstance(node, dict):
                    raise ParameterError(".".join(parts[:depth + 1]), node, "table",
                                         group=".".join(parts[:depth + 1]))
            elif not last:
                raise unknown_key(".".join(parts[:depth + 1]), parts[depth + 1], [])
            else:
                node[part] = _from_current_folder(value, f.metadata["param"])
    return merged


def _fleet_entry(node: dict, key: str, index: int | None, value: Any, name: str) -> dict:
    """The table ``node[key][index]`` of an override (a new last entry when ``index`` is the count).

    With ``value``: the whole list (``index`` None) or the whole entry is set to it.
    """
    if index is None:
        node[key] = value
        return node
    entries = node.setdefault(key, [])
    if not isinstance(entries, list):
        raise ParameterError(key, entries, "fleet_entries", most=MAX_FLEET)
    if index > len(entries):
        raise ParameterError(name, NO_VALUE, "fleet_index", index=index, count=len(entries))
    if index == len(entries):
        entries.append({})
    if value is not None:
        entries[index] = value
    if not isinstance(entries[index], dict):
        raise ParameterError(f"{key}[{index}]", entries[index], "table", group=f"{key}[{index}]")
    return entries[index]


def _from_current_folder(value: Any, spec: Param) -> Any:
    """A relative file path given as an override is meant from the current folder.

    (Paths written in a scene file are relative to the file's folder; a
    ``--set`` or ``Scene.replace`` value is typed where the user stands.)
    """
    if spec.kind == "path" and isinstance(value, str) and value.strip() and not (
            value.startswith("~") or Path(value).is_absolute()):
        return str(Path.cwd() / value)
    return value


def _deep_copy(data: dict) -> dict:
    return {k: _deep_copy(v) if isinstance(v, dict) else [_deep_copy(e) if isinstance(e, dict) else e
                                                           for e in v] if isinstance(v, list) else v
            for k, v in data.items()}


def apply_overrides(scene: Scene, overrides: dict[str, Any]) -> Scene:
    """A copy of ``scene`` with dotted-name overrides applied and validated."""
    if not isinstance(scene, Scene):
        raise TypeError(f"scene must be an oceanboat Scene, not {type(scene).__name__}")
    data = _merge_overrides(scene.to_dict(), {k: plain_value(v) for k, v in overrides.items()})
    return scene_from_dict(data, base_dir=scene.source_dir)


def portable_dict(scene: Scene) -> dict:
    """:meth:`Scene.to_dict` with file paths reduced to names, for metadata in shared outputs.

    A texture or polar inside the scene file's folder keeps its path relative
    to that folder; any other keeps only its file name: no absolute path (a
    user's home, a project's layout) leaves the machine inside an image.
    """
    data = scene.to_dict()
    base = Path(scene.source_dir).resolve() if scene.source_dir else None
    rows = [row["name"] for row in describe_parameters() if row["kind"] == "path"]
    # A fleet entry's paths are the boat's, under fleet[i].
    rows += [f"fleet[{i}].{n.removeprefix('boat.')}" for i in range(len(scene.fleet))
             for n in rows if n.startswith("boat.")]
    for dotted in rows:
        group, _, name = dotted.rpartition(".")
        node = data
        for part in group.split(".") if group else []:
            key, index = _indexed(part)
            node = node.get(key, {}) if index is None else node.get(key, [{}] * (index + 1))[index]
        if name in node:
            path = Path(node[name])
            try:
                node[name] = path.relative_to(base).as_posix() if base else path.name
            except ValueError:
                node[name] = path.name
    return data


def parameter_table() -> list[tuple[str, Param, Any]]:
    """Every parameter of the scene as (dotted name, :class:`~oceanboat.scene.params.Param`, default).

    The one place that types, units, ranges, defaults, choices and the
    "updatable in place" flag are written (SPEC §20); everything else reads them here.
    """
    rows: list[tuple[str, Param, Any]] = []

    def walk(cls: type, default: Any, prefix: str) -> None:
        for f in dataclasses.fields(cls):
            dotted = f"{prefix}.{f.name}" if prefix else f.name
            if "group" in f.metadata:
                walk(f.metadata["group"], getattr(default, f.name), dotted)
            elif "param" in f.metadata:
                rows.append((dotted, f.metadata["param"], getattr(default, f.name)))

    walk(Scene, Scene(), "")
    return rows


def describe_parameters() -> list[dict[str, Any]]:
    """Every parameter: dotted name, kind, unit, range or choices, default, doc, updatable in place."""
    return [{"name": dotted, "kind": spec.kind, "unit": spec.unit, "low": spec.low, "high": spec.high,
             "choices": list(spec.choices), "optional": spec.optional, "doc": spec.doc,
             "default": default, "updatable": bool(spec.updatable)}
            for dotted, spec, default in parameter_table()]


def fixed_changes(old: Scene, new: Scene) -> list[str]:
    """Dotted names of the parameters that differ between ``old`` and ``new`` and are not updatable in place."""
    changed = [dotted for dotted, spec, _ in parameter_table()
               if not spec.updatable and old.get(dotted) != new.get(dotted)]
    if len(old.fleet) != len(new.fleet):
        return [*changed, "fleet"]
    boat_rows = [(dotted.removeprefix("boat."), spec) for dotted, spec, _ in parameter_table()
                 if dotted.startswith("boat.")]
    for index, (a, b) in enumerate(zip(old.fleet, new.fleet, strict=True)):
        pair = (Scene(boat=a), Scene(boat=b))
        changed += [f"fleet[{index}].{name}" for name, spec in boat_rows
                    if not spec.updatable and pair[0].get(f"boat.{name}") != pair[1].get(f"boat.{name}")]
    return changed
