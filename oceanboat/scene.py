"""The scene model: every parameter typed, with unit, range and default.

A scene is data — a TOML file or the same structure as Python dataclasses —
and no code runs from it. :func:`load_scene` reads and validates a file,
:func:`scene_from_dict` validates a nested dict, :func:`apply_overrides` applies
``--set key=value`` overrides, :func:`save_scene` writes TOML back, and
:func:`describe_parameters` lists every parameter with its unit, range and
default. Frames and angles follow :mod:`oceanboat.frame`.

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
import datetime as _dt
import difflib
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import tomli_w

from oceanboat.errors import ParameterError, SceneFileError
from oceanboat.params import Param, check_value, param, to_toml_value

_UTC3 = _dt.timezone(_dt.timedelta(hours=3))


@dataclass(frozen=True)
class RenderSettings:
    """[render]: image size, sampling and integrator."""

    width: int = param(1280, "int", "image width in pixels", low=1, high=16384)
    height: int = param(720, "int", "image height in pixels", low=1, high=16384)
    spp: int = param(16, "int", "samples per pixel", low=1, high=65536)
    max_depth: int = param(6, "int", "maximum ray depth (bounces)", low=0, high=32)
    seed: int = param(0, "int", "random seed: same scene + seed give the same image",
                      low=0, high=2**31 - 1)
    integrator: str = param("whitted", "choice", "integrator: the Whitted ray tracer or "
                            "Mitsuba's path tracer (physically based reference)",
                            choices=("whitted", "path"))
    variant: str = param("llvm_ad_rgb", "choice", "Mitsuba variant (CPU or CUDA)",
                         choices=("llvm_ad_rgb", "cuda_ad_rgb"))
    sampler: str = param("jittered", "choice", "pixel sampling: jittered (stochastic "
                         "supersampling), regular grid, or independent random",
                         choices=("jittered", "regular", "independent"))
    exposure: float = param(0.0, "float", "exposure of the PNG in stops (EV)",
                            unit="EV", low=-20.0, high=20.0)
    consistent: bool = param(False, "bool", "physically consistent Whitted mode (no ambient, "
                             "normalised lobes, Fresnel): matches the path tracer")
    aovs: bool = param(False, "bool", "add depth, normal and boat-mask layers to the EXR")
    boat_bsdf: str = param("phong", "choice", "boat materials: the original's Phong model, "
                           "or stock Mitsuba microfacet BSDFs with the same lobe weights "
                           "(path only; the reference of compare and export)",
                           choices=("phong", "microfacet"))


@dataclass(frozen=True)
class Camera:
    """[camera]: a pinhole camera in the world frame (+x north, +y up, +z east)."""

    position: tuple = param((-1.05, 2.5, 30.0), "vector", "camera position",
                            unit="m", low=-1e6, high=1e6)
    direction: tuple = param((0.035, 0.05, -1.0), "vector", "view direction (need not be unit)",
                             low=-1e6, high=1e6)
    target: tuple | None = param(None, "vector", "point to look at (overrides direction)",
                                 unit="m", low=-1e6, high=1e6, optional=True)
    fov: float = param(45.0, "float", "horizontal field of view", unit="deg",
                       low=0.1, high=170.0)
    up: tuple = param((0.0, 1.0, 0.0), "vector", "up vector", low=-1e6, high=1e6)
    follow_boat: bool = param(False, "bool", "in animations, keep the boat at the same "
                              "place in the frame")


@dataclass(frozen=True)
class Sun:
    """[sun]: where and when; the sun's position, size and brightness follow."""

    datetime: _dt.datetime = param(_dt.datetime(2024, 7, 15, 19, 0, tzinfo=_UTC3), "datetime",
                                   "local date and time, ISO 8601 with UTC offset")
    latitude: float = param(43.6, "float", "latitude, north positive", unit="deg",
                            low=-90.0, high=90.0)
    longitude: float = param(39.7, "float", "longitude, east positive", unit="deg",
                             low=-180.0, high=180.0)
    model: str = param("precise", "choice", "position model: precise (Meeus/NOAA, ~0.01°) "
                       "or simple (the original's formulas, errors of degrees)",
                       choices=("precise", "simple"))
    rotation: float = param(0.0, "float", "scene rotation: compass azimuth of the +x axis",
                            unit="deg", low=-360.0, high=360.0)
    refraction: bool = param(False, "bool", "use the apparent (refracted) elevation")
    distance: float = param(1.496e11, "float", "distance of the sun sphere", unit="m",
                            low=1.0, high=1e13)
    radius: float = param(6.957e8, "float", "radius of the sun sphere", unit="m",
                          low=1e-3, high=1e12)
    intensity: float = param(1.0, "float", "scale of the clear-sky direct irradiance",
                             low=0.0, high=1000.0)


@dataclass(frozen=True)
class Sky:
    """[sky]: the sky's colour and the ambient light."""

    model: str = param("constant", "choice", "constant colour with optional horizon gradient, "
                       "or Mitsuba's sunsky (Hosek-Wilkie)", choices=("constant", "sunsky"))
    color: tuple = param((0.22, 0.42, 0.85), "color", "sky colour at the zenith (linear RGB)",
                         low=0.0, high=1.0)
    horizon_color: tuple = param((0.72, 0.80, 0.90), "color", "sky colour at the horizon",
                                 low=0.0, high=1.0)
    gradient: bool = param(True, "bool", "blend from the horizon colour to the zenith colour")
    brightness: float = param(0.15, "float", "sky radiance at colour 1",
                              unit="kW m^-2 sr^-1", low=0.0, high=100.0)
    ambient: float = param(1.0, "float", "Whitted ambient light level, as a fraction of the "
                           "sky's mean radiance", low=0.0, high=100.0)
    turbidity: float = param(3.0, "float", "atmospheric turbidity of the sunsky model",
                             low=1.0, high=10.0)


@dataclass(frozen=True)
class Wind:
    """[wind]: drives the waves' slopes and the boat."""

    speed: float = param(5.0, "float", "wind speed at 12.5 m", unit="m/s", low=0.0, high=40.0)
    direction: float = param(300.0, "float", "compass direction the wind blows FROM",
                             unit="deg", low=0.0, high=360.0)


@dataclass(frozen=True)
class Water:
    """[water]: the sea surface: colour, index of refraction and noise."""

    color: tuple = param((0.03, 0.12, 0.16), "color", "body colour of deep water (reflectance "
                         "of the water column, linear RGB)", low=0.0, high=1.0)
    ior: float = param(1.333, "float", "index of refraction", low=1.0, high=3.0)
    noise: str = param("value", "choice", "noise: the original's value noise or Perlin's "
                       "gradient noise", choices=("value", "gradient"))
    octaves: int = param(6, "int", "noise octaves", low=1, high=12)
    persistence: float = param(0.5, "float", "amplitude ratio between octaves", low=0.0, high=1.0)
    frequency: float = param(0.35, "float", "frequency of the first octave",
                             unit="1/m", low=1e-4, high=100.0)
    smoothing: bool = param(True, "bool", "smooth the hash noise over its neighbours")
    amplitude: float | None = param(None, "float", "bump amplitude: height scale of the noise "
                                    "surface (absent: from the wind, calibrated to Cox-Munk)",
                                    unit="m", low=0.0, high=100.0, optional=True)
    time: float = param(0.0, "float", "time of the water pattern", unit="s",
                        low=0.0, high=1e7)


@dataclass(frozen=True)
class Material:
    """A Whitted material (the original's CSurface)."""

    ka: float = param(0.6, "float", "ambient coefficient", low=0.0, high=1.0)
    kd: float = param(0.6, "float", "diffuse coefficient", low=0.0, high=1.0)
    ks: float = param(0.2, "float", "Phong specular coefficient", low=0.0, high=1.0)
    phong_exponent: float = param(40.0, "float", "Phong exponent", low=0.0, high=10000.0)
    kr: float = param(0.05, "float", "mirror reflection coefficient", low=0.0, high=1.0)
    kt: float = param(0.0, "float", "transparency", low=0.0, high=1.0)
    ior: float = param(1.0, "float", "index of refraction (1: thin surface)", low=1.0, high=3.0)

    def check(self, prefix: str = "material") -> None:
        """Check the ranges and kd + ks + kr + kt ≤ 1, naming ``{prefix}.{name}`` in errors."""
        from oceanboat.materials import check_material

        check_material(self, prefix)


def _material(**changes: Any) -> Any:
    value = dataclasses.replace(Material(), **changes)
    return dataclasses.field(default=value, metadata={"group": Material})


@dataclass(frozen=True)
class Boat:
    """[boat]: sizes, pose and look of the sailing boat (SPEC §4)."""

    length: float = param(6.0, "float", "hull length", unit="m", low=0.5, high=200.0)
    width: float = param(2.0, "float", "hull width (beam)", unit="m", low=0.1, high=50.0)
    board_height: float = param(0.8, "float", "height of the board, keel to deck", unit="m",
                                low=0.05, high=30.0)
    nose_length: float = param(1.5, "float", "length over which the bow tapers", unit="m",
                               low=0.0, high=200.0)
    mast_height: float = param(7.0, "float", "mast height above the deck", unit="m",
                               low=0.1, high=300.0)
    sail_width: float = param(3.0, "float", "sail width (foot)", unit="m", low=0.05, high=200.0)
    sail_height: float = param(5.5, "float", "sail height (luff)", unit="m",
                               low=0.05, high=300.0)
    position: tuple = param((0.0, 0.0), "vector", "position [x, z] of the hull's centre",
                            unit="m", low=-1e5, high=1e5, size=2)
    heading: float = param(10.0, "float", "compass direction the bow points to", unit="deg",
                           low=0.0, high=360.0)
    draft: float | None = param(None, "float", "depth of the keel below the water (absent: "
                                "from buoyancy)", unit="m", low=0.0, high=30.0, optional=True)
    mass: float = param(650.0, "float", "mass of the boat, for its draft", unit="kg",
                        low=1.0, high=1e8)
    hull_color: tuple = param((0.75, 0.12, 0.08), "color", "hull colour (linear RGB)",
                              low=0.0, high=1.0)
    sail_color: tuple = param((0.92, 0.9, 0.84), "color", "sail colour (linear RGB)",
                              low=0.0, high=1.0)
    mast_color: tuple = param((0.55, 0.45, 0.32), "color", "mast colour (linear RGB)",
                              low=0.0, high=1.0)
    hull_texture: str | None = param(None, "path", "hull texture image (BMP, PNG, JPEG, EXR)",
                                     optional=True)
    sail_texture: str | None = param(None, "path", "sail texture image (BMP, PNG, JPEG, EXR)",
                                     optional=True)
    texture_repeat: tuple = param((1.0, 1.0), "vector", "texture repeat factors [u, v]",
                                  low=1e-3, high=1e4, size=2)
    material: Material = _material(ka=0.5, kd=0.65, ks=0.3, phong_exponent=60.0, kr=0.05)
    sail_material: Material = _material(ka=0.6, kd=0.85, ks=0.05, phong_exponent=8.0, kr=0.0)
    mast_material: Material = _material(ka=0.5, kd=0.6, ks=0.3, phong_exponent=30.0, kr=0.0)


@dataclass(frozen=True)
class Animation:
    """[animation]: frames, time step and motion model (SPEC §5)."""

    frames: int = param(48, "int", "number of frames", low=1, high=100000)
    dt: float = param(0.5, "float", "time between frames", unit="s", low=1e-4, high=86400.0)
    fps: float = param(24.0, "float", "frames per second of the video", low=1.0, high=240.0)
    motion: str = param("polar", "choice", "boat motion: a polar table, or the original's "
                        "v·t·cos α", choices=("polar", "seed"))
    polar: str | None = param(None, "path", "polar table CSV (absent: the generic polar)",
                              optional=True)
    sun_moves: bool = param(False, "bool", "move the sun with the clock")


def _group(cls: type) -> Any:
    return dataclasses.field(default_factory=cls, metadata={"group": cls})


@dataclass(frozen=True)
class Scene:
    """A whole oceanboat scene. Immutable: change it with :meth:`replace`."""

    render: RenderSettings = _group(RenderSettings)
    camera: Camera = _group(Camera)
    sun: Sun = _group(Sun)
    sky: Sky = _group(Sky)
    wind: Wind = _group(Wind)
    water: Water = _group(Water)
    boat: Boat = _group(Boat)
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
        """The value of the parameter ``name`` (dotted path)."""
        node: Any = self
        for part in name.split("."):
            node = getattr(node, part)
        return node


def _to_dict(obj: Any) -> dict:
    result: dict[str, Any] = {}
    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name)
        if "group" in f.metadata:
            result[f.name] = _to_dict(value)
        elif "param" in f.metadata and value is not None:
            result[f.name] = to_toml_value(value)
    return result


def _build(cls: type, data: Any, prefix: str, base_dir: Path | None) -> Any:
    """Validate ``data`` (a dict for the group ``cls``) and build the dataclass."""
    if not isinstance(data, dict):
        raise ParameterError(prefix, data, "table", parameter=prefix)
    fields = {f.name: f for f in dataclasses.fields(cls) if f.metadata}
    for key in data:
        if key not in fields:
            raise _unknown_key(prefix, key, list(fields))
    values = {}
    for name, f in fields.items():
        dotted = f"{prefix}.{name}" if prefix else name
        if "group" in f.metadata:
            default = f.default if f.default is not dataclasses.MISSING else f.default_factory()
            sub = data.get(name)
            values[name] = default if sub is None else _build(
                f.metadata["group"], {**_to_dict(default), **sub} if isinstance(sub, dict)
                else sub, dotted, base_dir)
        elif name in data:
            values[name] = check_value(dotted, data[name], f.metadata["param"], base_dir)
    return cls(**values)


def _unknown_key(prefix: str, key: str, allowed: list[str]) -> ParameterError:
    dotted = f"{prefix}.{key}" if prefix else key
    close = difflib.get_close_matches(key, allowed, n=1, cutoff=0.6)
    suggestion = ""
    if close:
        from oceanboat.errors import _Reason

        suggestion = _Reason("did_you_mean", {"name": f"{prefix}.{close[0]}" if prefix
                                              else close[0]})
    return ParameterError(dotted, key, "unknown_key", suggestion=suggestion,
                          allowed=", ".join(allowed))


def _check_constraints(scene: Scene) -> None:
    """Cross-field constraints (the boat's sizes, the camera, the sun sphere)."""
    from oceanboat.boat import BoatDimensions, buoyancy_draft

    b = scene.boat
    dims = BoatDimensions(length=b.length, width=b.width, board_height=b.board_height,
                          nose_length=b.nose_length, mast_height=b.mast_height,
                          sail_width=b.sail_width, sail_height=b.sail_height).check()
    if b.draft is None:
        buoyancy_draft(dims, b.mass)  # refuses a mass the hull cannot float
    elif b.draft > b.board_height:
        raise ParameterError("boat.draft", b.draft, "must_not_exceed",
                             other="boat.board_height", other_value=b.board_height)
    cam = scene.camera
    if sum(c * c for c in cam.direction) == 0.0 and cam.target is None:
        raise ParameterError("camera.direction", cam.direction, "vector_nonzero", n=3)
    if sum(c * c for c in cam.up) == 0.0:
        raise ParameterError("camera.up", cam.up, "vector_nonzero", n=3)
    if cam.target is not None and tuple(cam.target) == tuple(cam.position):
        raise ParameterError("camera.target", cam.target, "vector_nonzero", n=3)
    if scene.sun.radius >= scene.sun.distance:
        raise ParameterError("sun.radius", scene.sun.radius, "must_be_less",
                             other="sun.distance", other_value=scene.sun.distance)
    for name in ("material", "sail_material", "mast_material"):
        getattr(b, name).check(f"boat.{name}")
    r = scene.render
    if r.boat_bsdf == "microfacet" and r.integrator != "path":
        raise ParameterError("render.boat_bsdf", r.boat_bsdf, "microfacet_needs_path",
                             other="render.integrator", other_value="path")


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
    base = Path(base_dir) if base_dir is not None else None
    scene = _build(Scene, data, "", base)
    scene = dataclasses.replace(scene, source_dir=str(base) if base else None)
    _check_constraints(scene)
    return scene


def default_scene() -> Scene:
    """The built-in default scene: a sailing boat on a sunny afternoon sea."""
    return scene_from_dict({})


def read_scene_file(path: str | Path) -> dict:
    """Read a TOML scene file into a dict, with clear errors for unreadable files."""
    path = Path(path)
    if not path.is_file():
        raise SceneFileError("scene_missing", path=str(path))
    try:
        raw = path.read_bytes()
    except OSError as error:
        raise SceneFileError("scene_unreadable", path=str(path), detail=error.strerror) from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise SceneFileError("scene_not_text", path=str(path)) from None
    if "\x00" in text:
        raise SceneFileError("scene_not_text", path=str(path))
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise SceneFileError("scene_syntax", path=str(path), detail=str(error)) from None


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
            if part not in fields:
                raise _unknown_key(prefix, part, list(fields))
            f = fields[part]
            last = depth == len(parts) - 1
            if "group" in f.metadata:
                if last:
                    raise ParameterError(name, value, "table", parameter=name)
                cls = f.metadata["group"]
                node = node.setdefault(part, {})
                if not isinstance(node, dict):
                    raise ParameterError(".".join(parts[:depth + 1]), node, "table",
                                         parameter=".".join(parts[:depth + 1]))
            elif not last:
                raise _unknown_key(".".join(parts[:depth + 1]), parts[depth + 1], [])
            else:
                node[part] = value
    return merged


def _deep_copy(data: dict) -> dict:
    return {k: _deep_copy(v) if isinstance(v, dict) else v for k, v in data.items()}


def apply_overrides(scene: Scene, overrides: dict[str, Any]) -> Scene:
    """A copy of ``scene`` with dotted-name overrides applied and validated."""
    data = _merge_overrides(scene.to_dict(), overrides)
    return scene_from_dict(data, base_dir=scene.source_dir)


def parse_override(text: str) -> tuple[str, Any]:
    """Parse one ``--set key=value``; the value is a TOML value.

    Text that is not a TOML value (``render.integrator=path``, a mistyped
    date) is passed on as a string, so that the parameter's own check says
    what is allowed.
    """
    if "=" not in text:
        raise ParameterError("--set", text, "override_syntax", example="wind.speed=12")
    key, raw = text.split("=", 1)
    key, raw = key.strip(), raw.strip()
    if not key:
        raise ParameterError("--set", text, "override_syntax", example="wind.speed=12")
    try:
        return key, tomllib.loads(f"v = {raw}")["v"]
    except tomllib.TOMLDecodeError:
        return key, raw


def save_scene(scene: Scene, path: str | Path) -> None:
    """Write ``scene`` as TOML (atomically: a failed write leaves no file)."""
    from oceanboat.outputs import atomic_write_bytes

    atomic_write_bytes(Path(path), tomli_w.dumps(scene.to_dict()).encode("utf-8"))


def describe_parameters() -> list[dict[str, Any]]:
    """Every parameter: dotted name, kind, unit, range or choices, default, doc."""
    rows: list[dict[str, Any]] = []

    def walk(cls: type, default: Any, prefix: str) -> None:
        for f in dataclasses.fields(cls):
            dotted = f"{prefix}.{f.name}" if prefix else f.name
            if "group" in f.metadata:
                walk(f.metadata["group"], getattr(default, f.name), dotted)
            elif "param" in f.metadata:
                spec: Param = f.metadata["param"]
                rows.append({"name": dotted, "kind": spec.kind, "unit": spec.unit,
                             "low": spec.low, "high": spec.high, "choices": list(spec.choices),
                             "optional": spec.optional, "doc": spec.doc,
                             "default": getattr(default, f.name)})

    walk(Scene, Scene(), "")
    return rows
