"""Domain randomisation for datasets: ``vary.toml``, distributions over scene parameters.

A vary file maps dotted scene parameters to distributions, one TOML table
each (``oceanboat params`` lists the parameters)::

    [vary."wind.speed"]                 # absolute: a draw replaces the value
    dist = "uniform"
    low = 1.0
    high = 12.0

    [vary."camera.position"]            # relative: a draw is added to the base value
    dist = "uniform"
    relative = true
    low = [0.0, -1.5, 0.0]              # per component of a vector or colour
    high = [0.0, 4.0, 0.0]

    [vary."sun.datetime"]
    dist = "uniform"
    relative = true                     # for a date and time: seconds
    low = -10800
    high = 10800

    [vary."boat.model"]
    dist = "choice"
    values = ["seed", "sloop"]
    weights = [0.5, 0.5]                # optional

    [vary."water.seed"]
    dist = "normal"                     # mean, std; draws clipped to [low, high] when
    mean = 100                          # given, and always to the parameter's range
    std = 20

Distributions: ``uniform`` (``low``, ``high``; an ``int`` parameter draws
integers low … high), ``normal`` (``mean``, ``std``, optional ``low``/``high``
clip), ``choice`` (``values``, optional ``weights``). ``relative = true`` adds
the draw to the base scene's value (numbers, vectors, colours; seconds for a
date and time). Besides the table's parameters three derived angles turn the
base camera (:data:`DERIVED`): ``camera.yaw`` (degrees, clockwise seen from
above), ``camera.pitch`` (degrees, + up) and ``camera.roll`` (degrees, + turns
the camera clockwise seen from behind, so the horizon in the picture turns
anticlockwise); they are always relative and replace ``camera.target`` by a direction.

**Several boats.** ``fleet.count`` (an integer 0 … 64) draws the number of
``[[fleet]]`` entries, the boats beside boat 1 (the ``boat`` group): an image
holds 1 + ``fleet.count`` boats. Entry i keeps the base scene's ``fleet[i]``,
or starts as a copy of its ``boat`` group when the base has fewer. A key
``fleet.<boat key>`` (``fleet.heading``, ``fleet.model``,
``fleet.sloop.hull_color`` …: any key of the ``boat`` group) is drawn for every
entry, each from its own stream (named ``fleet[i].<key>``), relative draws
around that entry's value. Two derived keys place a boat around the camera:
``boat.range``/``fleet.range`` (horizontal distance from the camera [m]) and
``boat.bearing``/``fleet.bearing`` (clockwise from the camera's view direction
seen from above [deg]); the one not drawn keeps the base position's. They are
absolute and exclude ``boat.position``/``fleet.position``. A fleet boat drawn
closer than :data:`CLEARANCE` hull lengths to an earlier boat is moved out
along its bearing.

Everything is checked against the parameter table before anything is
rendered: an unknown key, a distribution outside the parameter's range or a
value of the wrong type raises :class:`~oceanboat.scene.errors.ParameterError`
naming ``<parameter>.<field>`` (exit status 2 in the CLI).

Draws are a pure function of (seed, index, parameter): each parameter has its
own random stream ``SeedSequence([seed, index, crc32(name)])``, so adding a
key to a vary file does not change the draws of the others.
"""

from __future__ import annotations

import dataclasses
import datetime as _dt
import math
import zlib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from oceanboat.rendering.mitsuba_scene import camera_frame
from oceanboat.scene.errors import NO_VALUE, ParameterError
from oceanboat.scene.model import MAX_FLEET, Scene, apply_overrides
from oceanboat.scene.params import Param, check_value, plain_value
from oceanboat.scene.scene_file import read_scene_file
from oceanboat.scene.validation import renamed, unknown_key

#: Distributions and their fields (required, optional).
DISTRIBUTIONS = {
    "uniform": (("low", "high"), ("relative",)),
    "normal": (("mean", "std"), ("low", "high", "relative")),
    "choice": (("values",), ("weights",)),
}

#: Camera angles a vary file may draw though the scene has no such key [deg], always relative.
DERIVED = {
    "camera.yaw": Param("float", "turn of the view, clockwise seen from above", unit="deg",
                        low=-360.0, high=360.0),
    "camera.pitch": Param("float", "tilt of the view, + up", unit="deg", low=-89.0, high=89.0),
    "camera.roll": Param("float", "roll of the camera, + clockwise seen from behind", unit="deg",
                         low=-180.0, high=180.0),
}

#: Per-boat keys a vary file may draw for ``boat`` and for every ``[[fleet]]`` entry, absolute.
BOAT_DERIVED = {
    "range": Param("float", "horizontal distance of the boat from the camera", unit="m", low=0.0, high=1e5),
    "bearing": Param("float", "direction of the boat from the camera's view, clockwise seen from above",
                     unit="deg", low=-180.0, high=180.0),
}
#: ``fleet.count``: the number of ``[[fleet]]`` entries an image holds (boats beside boat 1).
FLEET_COUNT = Param("int", "number of [[fleet]] entries (boats beside boat 1)", low=0, high=MAX_FLEET)
#: A fleet boat placed by range and bearing keeps this many hull lengths (the larger) from earlier boats.
CLEARANCE = 1.5

#: Kinds a relative draw applies to.
_RELATIVE_KINDS = ("float", "int", "vector", "color", "datetime")


@dataclass(frozen=True)
class Distribution:
    """One parameter's distribution (validated).

    Attributes
    ----------
    name
        Dotted parameter name (or a :data:`DERIVED` angle).
    dist
        ``uniform``, ``normal`` or ``choice``.
    fields
        The distribution's fields, as plain values (``low``, ``high``, ...).
    relative
        The draw is added to the base value.
    spec
        The parameter's :class:`~oceanboat.scene.params.Param`.
    """

    name: str
    dist: str
    fields: dict
    relative: bool
    spec: Param


@dataclass(frozen=True)
class VarySpec:
    """A validated set of distributions, applied in order of name."""

    distributions: tuple[Distribution, ...]

    def to_dict(self) -> dict:
        """The spec as the TOML structure of a vary file (for the manifest)."""
        return {d.name: {"dist": d.dist, **({"relative": True} if d.relative else {}),
                         **{k: _json_value(v) for k, v in d.fields.items()}}
                for d in self.distributions}


def _json_value(value: Any) -> Any:
    if isinstance(value, _dt.datetime):
        return value.isoformat()
    if isinstance(value, (list, tuple)):
        return [_json_value(v) for v in value]
    return value


def parameter_spec(name: str) -> Param:
    """The :class:`Param` of the dotted scene parameter ``name`` (or a :data:`DERIVED` angle).

    Raises
    ------
    ParameterError
        ``unknown_key`` (with a suggestion) for a name that is not a parameter.
    """

    if name in DERIVED:
        return DERIVED[name]
    if not isinstance(name, str) or not name:
        raise ParameterError("vary", name, "string")
    if name == "fleet.count":
        return FLEET_COUNT
    head, _, leaf = name.partition(".")
    if head in ("boat", "fleet") and leaf in BOAT_DERIVED:
        return BOAT_DERIVED[leaf]
    if head == "fleet":  # a key of every fleet entry: the boat group's
        if not leaf:
            raise ParameterError(name, NO_VALUE, "table", group=name)
        try:
            return parameter_spec(f"boat.{leaf}")
        except ParameterError as error:
            if error.reason_key == "unknown_key":  # the suggestion, too, under fleet.
                prefix, _, key = error.parameter.rpartition(".")
                allowed = [a.strip() for a in str(error.fields["reason"].fields.get("allowed", "")).split(",")]
                raise unknown_key("fleet" + prefix[len("boat"):], key, [a for a in allowed if a]) from None
            raise renamed(error, "fleet.") from None
    cls: type = Scene
    parts = name.split(".")
    for depth, part in enumerate(parts):
        fields = {f.name: f for f in dataclasses.fields(cls) if f.metadata}
        prefix = ".".join(parts[:depth])
        allowed = list(fields) + ([d.split(".")[1] for d in DERIVED] if prefix == "camera" else []) + (
            list(BOAT_DERIVED) if prefix == "boat" else [])
        if part not in fields:
            raise unknown_key(prefix, part, allowed)
        f = fields[part]
        if "group" in f.metadata:
            if depth == len(parts) - 1:
                raise ParameterError(name, NO_VALUE, "table", group=name)
            cls = f.metadata["group"]
        elif depth != len(parts) - 1:
            raise unknown_key(".".join(parts[:depth + 1]), parts[depth + 1], [])
        else:
            return f.metadata["param"]
    raise ParameterError(name, NO_VALUE, "unknown_key", suggestion="", allowed="")


def _number(name: str, value: Any, *, low: float | None = None) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ParameterError(name, value, "number")
    if low is not None and value < low:
        raise ParameterError(name, value, "number_range", low=f"{low:g}", high="inf")
    return float(value)


def _relative_check(name: str, spec: Param, value: Any) -> Any:
    """A relative offset: a number, or one number per component of a vector or colour."""
    if spec.kind in ("vector", "color"):
        size = 3 if spec.kind == "color" else spec.size
        if not isinstance(value, (list, tuple)) or len(value) != size:
            raise ParameterError(name, value, "vector", n=size, example="[" + ", ".join(["0.0"] * size) + "]")
        return [_number(name, v) for v in value]
    if spec.kind == "int":
        if isinstance(value, bool) or not isinstance(value, int):
            raise ParameterError(name, value, "integer")
        return int(value)
    return _number(name, value)


def _check_distribution(name: str, table: Any, base) -> Distribution:
    spec = parameter_spec(name)
    if not isinstance(table, dict):
        raise ParameterError(name, table, "table", group=f'vary."{name}"')
    dist = table.get("dist", NO_VALUE)
    if dist is NO_VALUE:
        raise ParameterError(f"{name}.dist", NO_VALUE, "vary_missing", field="dist",
                             choices=", ".join(DISTRIBUTIONS))
    if dist not in DISTRIBUTIONS:
        raise ParameterError(f"{name}.dist", dist, "choice", choices=", ".join(DISTRIBUTIONS))
    required, optional = DISTRIBUTIONS[dist]
    allowed = ["dist", *required, *optional]

    for key in table:
        if key not in allowed:
            raise unknown_key(name, key, allowed)
    for key in required:
        if key not in table:
            raise ParameterError(f"{name}.{key}", NO_VALUE, "vary_missing", field=key, choices=dist)
    relative = table.get("relative", False)
    if not isinstance(relative, bool):
        raise ParameterError(f"{name}.relative", relative, "boolean")
    if name in DERIVED:
        relative = True
    if relative and spec in BOAT_DERIVED.values():
        raise ParameterError(f"{name}.relative", relative, "vary_absolute")
    if relative and spec.kind not in _RELATIVE_KINDS:
        raise ParameterError(f"{name}.relative", relative, "vary_relative", kind=spec.kind)
    fields: dict[str, Any] = {}
    if dist == "choice":
        values = plain_value(table["values"])
        if not isinstance(values, list) or not values:
            raise ParameterError(f"{name}.values", values, "vary_values")
        fields["values"] = [check_value(f"{name}.values", v, spec, _base_dir(base)) for v in values]
        if "weights" in table:
            weights = plain_value(table["weights"])
            if (not isinstance(weights, list) or len(weights) != len(values)
                    or any(isinstance(w, bool) or not isinstance(w, (int, float)) or not w >= 0
                           or not math.isfinite(w) for w in weights) or sum(weights) <= 0):
                raise ParameterError(f"{name}.weights", weights, "vary_weights", n=len(values))
            fields["weights"] = [float(w) for w in weights]
        return Distribution(name, dist, fields, False, spec)
    if spec.kind not in ("float", "int", "vector", "color", "datetime"):
        raise ParameterError(f"{name}.dist", dist, "choice", choices="choice")
    base_value = _base_value(name, base)
    for key in ("low", "high", "mean"):
        if key not in table:
            continue
        value = plain_value(table[key])
        if relative:
            offset = _relative_check(f"{name}.{key}", spec, value)
            _in_range(f"{name}.{key}", spec, _add(spec, base_value, offset), base)
            fields[key] = offset
        else:
            fields[key] = _in_range(f"{name}.{key}", spec, value, base)
    if "std" in table:
        std = plain_value(table["std"])
        if spec.kind in ("vector", "color"):
            std = _relative_check(f"{name}.std", spec, std)
            if any(s < 0 for s in std):
                raise ParameterError(f"{name}.std", std, "number_range", low=0, high="inf")
        else:
            std = _number(f"{name}.std", std, low=0.0)
        fields["std"] = std
    if "low" in fields and "high" in fields:
        lo, hi = fields["low"], fields["high"]
        lo_list = lo if isinstance(lo, (list, tuple)) else [lo]
        hi_list = hi if isinstance(hi, (list, tuple)) else [hi]
        if any(a > b for a, b in zip(lo_list, hi_list, strict=True)):
            raise ParameterError(f"{name}.low", _json_value(lo), "must_not_exceed",
                                 other=f"{name}.high", other_value=_json_value(hi))
    return Distribution(name, dist, fields, relative, spec)


def _base_dir(base) -> Path | None:
    return Path(base.source_dir) if base is not None and base.source_dir else None


def _base_value(name: str, base) -> Any:
    if name in DERIVED:
        return 0.0
    if base is None:
        return None
    if name == "fleet.count":
        return len(base.fleet)
    head, _, leaf = name.partition(".")
    if leaf in BOAT_DERIVED:
        return None
    if head == "fleet":  # checked around the boat group's value (entry i draws around its own)
        return base.get(f"boat.{leaf}")
    return base.get(name)


def _in_range(name: str, spec: Param, value: Any, base) -> Any:
    """``value`` checked against the parameter's kind and range (error naming ``name``)."""
    if spec.kind == "datetime" and isinstance(value, _dt.datetime):
        return check_value(name, value, spec)
    return check_value(name, plain_value(value), spec, _base_dir(base))


def _add(spec: Param, base_value: Any, offset: Any) -> Any:
    if base_value is None:
        raise ParameterError("vary", NO_VALUE, "vary_relative", kind="absent")
    if spec.kind == "datetime":
        return base_value + _dt.timedelta(seconds=float(offset))
    if spec.kind in ("vector", "color"):
        return [float(b) + float(o) for b, o in zip(base_value, offset, strict=True)]
    if spec.kind == "int":
        return int(base_value) + int(round(offset))
    return float(base_value) + float(offset)


def parse_vary(data: dict, base=None) -> VarySpec:
    """Validate the structure of a vary file (``{"vary": {name: table}}`` or ``{name: table}``).

    ``base`` (the base scene) is needed for relative distributions: their
    range is checked around its values.
    """
    if not isinstance(data, dict):
        raise ParameterError("vary", data, "table", group="vary")
    table = data.get("vary", data) if set(data) <= {"vary"} else data
    if not isinstance(table, dict):
        raise ParameterError("vary", table, "table", group="vary")
    flat = _flatten(table, "")
    for head in ("boat", "fleet"):
        placed = [f"{head}.{leaf}" for leaf in BOAT_DERIVED if f"{head}.{leaf}" in flat]
        if placed and f"{head}.position" in flat:
            raise ParameterError(placed[0], NO_VALUE, "vary_conflict", other=f"{head}.position")
    return VarySpec(tuple(_check_distribution(name, flat[name], base) for name in sorted(flat)))


def _flatten(table: dict, prefix: str) -> dict[str, Any]:
    """``{"wind": {"speed": {...}}}`` (TOML's ``[wind.speed]``) as ``{"wind.speed": {...}}``."""
    flat: dict[str, Any] = {}
    for key, value in table.items():
        name = f"{prefix}.{key}" if prefix else str(key)
        group = False
        if isinstance(value, dict) and "dist" not in value:
            try:
                parameter_spec(name)
            except ParameterError as error:
                group = error.reason_key == "table"
        flat.update(_flatten(value, name) if group else {name: value})
    return flat


def load_vary(path: str | Path, base=None) -> VarySpec:
    """Read and validate a vary file (TOML; the same file checks as a scene file)."""

    return parse_vary(read_scene_file(path), base)


def default_vary(base) -> VarySpec:
    """The default randomisation around ``base`` (see ``docs/dataset.md``).

    Sun time ±3 h, wind 1–12 m/s from any direction, visibility 8–60 km,
    camera height −1.5 … +4 m (at least 1 m above the sea), pitch ±4°, roll
    ±3°, field of view ±10°, boat position ±8 m across and from 8 m nearer to
    25 m farther along the view, any heading, hull and sail colours (both
    boat models'), the water's time and seed; 0–2 more boats (``fleet.count``)
    20–150 m from the camera within ±15° of the view, any heading, their own colours.
    Only parameters the table has are drawn; ranges are clipped to the table's.
    """
    height = base.camera.position[1]
    table: dict[str, dict] = {
        "sun.datetime": {"dist": "uniform", "relative": True, "low": -3 * 3600, "high": 3 * 3600},
        "wind.speed": {"dist": "uniform", "low": 1.0, "high": 12.0},
        "wind.direction": {"dist": "uniform", "low": 0.0, "high": 360.0},
        "atmosphere.visibility": {"dist": "uniform", "low": 8.0, "high": 60.0},
        "camera.position": {"dist": "uniform", "relative": True, "low": [0.0, max(-1.5, 1.0 - height), 0.0],
                            "high": [0.0, 4.0, 0.0]},
        "camera.pitch": {"dist": "uniform", "low": -4.0, "high": 4.0},
        "camera.roll": {"dist": "uniform", "low": -3.0, "high": 3.0},
        "camera.fov": {"dist": "uniform", "relative": True, "low": -10.0, "high": 10.0},
        "boat.heading": {"dist": "uniform", "low": 0.0, "high": 360.0},
        "water.time": {"dist": "uniform", "low": 0.0, "high": 600.0},
        "water.seed": {"dist": "uniform", "low": 0, "high": 100000},
    }
    # The boat across (±8 m) and along (8 m nearer … 25 m farther) the camera's view, in world x, z.
    _, _, forward = _view_frame(base)
    f = np.array([forward[0], forward[2]])
    f = f / (np.linalg.norm(f) or 1.0)
    across = np.array([-f[1], f[0]])
    corners = [a * across + b * f for a in (-8.0, 8.0) for b in (-8.0, 25.0)]
    table["boat.position"] = {"dist": "uniform", "relative": True,
                              "low": np.min(corners, axis=0).tolist(), "high": np.max(corners, axis=0).tolist()}
    # Up to two more boats, each 20–150 m away within ±15° of the view, any heading, their own colours.
    table["fleet.count"] = {"dist": "uniform", "low": 0, "high": 2}
    table["fleet.range"] = {"dist": "uniform", "low": 20.0, "high": 150.0}
    table["fleet.bearing"] = {"dist": "uniform", "low": -15.0, "high": 15.0}
    table["fleet.heading"] = {"dist": "uniform", "low": 0.0, "high": 360.0}
    for group in ("boat", "fleet"):
        for key in ("hull_color", "sail_color", "sloop.hull_color", "sloop.stripe_color", "sloop.sail_color"):
            table[f"{group}.{key}"] = {"dist": "uniform", "low": [0.02, 0.02, 0.02], "high": [0.9, 0.9, 0.9]}
    present = {}
    for name, dist in table.items():
        try:
            spec = parameter_spec(name)
        except ParameterError:
            continue  # a parameter this version of the table does not have
        present[name] = _clip_to_table(name, spec, dist, base)
    return parse_vary(present, base)


def _clip_to_table(name: str, spec: Param, dist: dict, base) -> dict:
    """A default distribution narrowed to the parameter's range (around the base when relative)."""
    if spec.low is None or spec.kind == "datetime":
        return dist
    dist = dict(dist)
    for key in ("low", "high"):
        value = dist[key]
        if dist.get("relative"):
            b = _base_value(name, base)
            b_list = list(b) if isinstance(b, (list, tuple)) else [b]
            v_list = list(value) if isinstance(value, (list, tuple)) else [value]
            clipped = [min(max(bv + v, spec.low), spec.high) - bv for bv, v in zip(b_list, v_list, strict=True)]
            dist[key] = clipped if isinstance(value, (list, tuple)) else clipped[0]
        elif isinstance(value, list):
            dist[key] = [min(max(v, spec.low), spec.high) for v in value]
        else:
            dist[key] = type(value)(min(max(value, spec.low), spec.high))
    return dist


def _rng(seed: int, index: int, name: str) -> np.random.Generator:
    return np.random.default_rng(np.random.SeedSequence([int(seed), int(index), zlib.crc32(name.encode())]))


def _draw(d: Distribution, rng: np.random.Generator, base_value: Any) -> Any:
    """One draw of ``d`` (the parameter's new value, before the scene's validation)."""
    spec = d.spec
    if d.dist == "choice":
        weights = d.fields.get("weights")
        p = None if weights is None else np.asarray(weights) / np.sum(weights)
        return d.fields["values"][int(rng.choice(len(d.fields["values"]), p=p))]
    vector = spec.kind in ("vector", "color")
    size = (3 if spec.kind == "color" else spec.size) if vector else 1

    def as_array(value):
        if isinstance(value, _dt.datetime):
            return np.array([value.timestamp()])
        return np.atleast_1d(np.asarray(value, dtype=float))

    if d.dist == "uniform":
        lo, hi = as_array(d.fields["low"]), as_array(d.fields["high"])
        if spec.kind == "int":
            x = np.array([float(rng.integers(int(lo[0]), int(hi[0]) + 1))])
        else:
            x = lo + (hi - lo) * rng.random(size)
    else:
        x = as_array(d.fields["mean"]) + as_array(d.fields["std"]) * rng.standard_normal(size)
        if "low" in d.fields:
            x = np.maximum(x, as_array(d.fields["low"]))
        if "high" in d.fields:
            x = np.minimum(x, as_array(d.fields["high"]))
        if spec.kind == "int":
            x = np.round(x)
    if d.relative:
        x = (np.asarray([base_value.timestamp()]) if spec.kind == "datetime"
             else np.atleast_1d(np.asarray(base_value, dtype=float))) + x
    if spec.low is not None and spec.kind != "datetime":
        x = np.clip(x, spec.low, spec.high)
    if spec.kind == "datetime":
        tz = (base_value if d.relative else d.fields["low" if "low" in d.fields else "mean"]).tzinfo
        return _dt.datetime.fromtimestamp(float(x[0]), tz)
    if spec.kind == "int":
        return int(x[0])
    return [float(v) for v in x] if vector else float(x[0])


def _view_frame(scene) -> tuple[np.ndarray, np.ndarray, np.ndarray]:

    return camera_frame(scene)


def _turn_camera(scene, yaw: float, pitch: float, roll: float) -> dict:
    """Overrides that turn the base camera by yaw, pitch and roll [deg] (a level base stays level at 0)."""
    left, up, forward = _view_frame(scene)
    world_up = np.array([0.0, 1.0, 0.0])

    def rotate(v, axis, angle_deg):
        a = math.radians(angle_deg)
        axis = axis / np.linalg.norm(axis)
        return v * math.cos(a) + np.cross(axis, v) * math.sin(a) + axis * np.dot(axis, v) * (1 - math.cos(a))

    # Yaw about the world vertical (clockwise from above is −angle about +y), pitch about the left axis
    # (+ up is a turn of forward toward up: about −left), roll about the view axis.
    forward, up, left = (rotate(v, world_up, -yaw) for v in (forward, up, left))
    forward, up = rotate(forward, -left, pitch), rotate(up, -left, pitch)
    up = rotate(up, forward, roll)
    return {"camera.direction": [float(c) for c in forward], "camera.up": [float(c) for c in up],
            "camera.target": None}


def _is_per_boat(name: str) -> bool:
    """A ``fleet.<key>`` distribution (drawn once per entry), not ``fleet.count``."""
    return name.startswith("fleet.") and name != "fleet.count"


def _entry_value(entry, key: str) -> Any:
    """The value of the boat key ``key`` (dotted under the boat group) of a fleet entry."""
    node: Any = entry
    for part in key.split("."):
        node = getattr(node, part)
    return node


def draw_overrides(spec: VarySpec, base, seed: int, index: int) -> dict[str, Any]:
    """The overrides of image ``index``: parameter name → drawn value (a pure function).

    ``fleet.<key>`` distributions give ``fleet[i].<key>`` for each entry i of the
    image (``fleet.count`` of them, drawn first, or the base's), each from the
    stream of that name.
    """
    result: dict[str, Any] = {}
    for d in spec.distributions:
        if not _is_per_boat(d.name):
            result[d.name] = _draw(d, _rng(seed, index, d.name), _base_value(d.name, base))
    per_boat = [d for d in spec.distributions if _is_per_boat(d.name)]
    if per_boat:
        for i in range(int(result.get("fleet.count", len(base.fleet)))):
            entry = base.fleet[i] if i < len(base.fleet) else base.boat
            for d in per_boat:
                key = d.name.removeprefix("fleet.")
                name = f"fleet[{i}].{key}"
                base_value = None if key in BOAT_DERIVED else _entry_value(entry, key)
                result[name] = _draw(d, _rng(seed, index, name), base_value)
    return result


def _set_nested(table: dict, key: str, value: Any) -> None:
    parts = key.split(".")
    for part in parts[:-1]:
        table = table.setdefault(part, {})
    table[parts[-1]] = value


def _fleet_tables(base, draws: dict[str, Any]) -> list[dict] | None:
    """The ``[[fleet]]`` tables of the draws (None: the base's fleet as it is)."""
    keyed = [k for k in draws if k.startswith("fleet[")]
    if "fleet.count" not in draws and not keyed:
        return None
    count = int(draws.get("fleet.count", len(base.fleet)))
    tables = [(base.fleet[i] if i < len(base.fleet) else base.boat) for i in range(count)]
    tables = [base.__class__(boat=entry).to_dict()["boat"] for entry in tables]
    for name in keyed:
        head, _, key = name.partition(".")
        i = int(head[len("fleet["):-1])
        if key not in BOAT_DERIVED and i < count:
            _set_nested(tables[i], key, draws[name])
    return tables


def _placed(scene, position, range_m, bearing_deg) -> np.ndarray:
    """The [x, z] of a boat at ``range_m`` and ``bearing_deg`` from the camera (None: ``position``'s)."""
    _, _, forward = _view_frame(scene)
    f = np.array([forward[0], forward[2]], dtype=float)
    f = f / np.linalg.norm(f) if np.linalg.norm(f) > 1e-9 else np.array([1.0, 0.0])
    foot = np.array([scene.camera.position[0], scene.camera.position[2]], dtype=float)
    offset = np.asarray(position, dtype=float) - foot
    if range_m is None:
        range_m = float(np.linalg.norm(offset))
    if bearing_deg is None:  # clockwise from the view, seen from above (x north, z east)
        bearing_deg = math.degrees(math.atan2(f[0] * offset[1] - f[1] * offset[0], float(f @ offset)))
    b = math.radians(bearing_deg)
    direction = np.array([f[0] * math.cos(b) - f[1] * math.sin(b), f[0] * math.sin(b) + f[1] * math.cos(b)])
    return foot + float(range_m) * direction


def _place_boats(scene, draws: dict[str, Any], tables: list[dict] | None) -> dict[str, Any]:
    """Overrides that put the boats drawn by range and bearing in their places, clear of earlier boats."""
    overrides: dict[str, Any] = {}
    boat = scene.boat
    if any(f"boat.{leaf}" in draws for leaf in BOAT_DERIVED):
        xz = _placed(scene, boat.position, draws.get("boat.range"), draws.get("boat.bearing"))
        overrides["boat.position"] = [float(c) for c in xz]
    placed = [(np.asarray(overrides.get("boat.position", boat.position), float), float(boat.length))]
    for i, table in enumerate(tables or []):
        length = float(table.get("length", boat.length))
        r, b = draws.get(f"fleet[{i}].range"), draws.get(f"fleet[{i}].bearing")
        if r is None and b is None:
            placed.append((np.asarray(table["position"], float), length))
            continue
        xz = _placed(scene, table["position"], r, b)
        foot = np.array([scene.camera.position[0], scene.camera.position[2]])
        for _ in range(64):  # out along the bearing until clear of every earlier boat
            if all(np.linalg.norm(xz - p) >= CLEARANCE * max(length, n) for p, n in placed):
                break
            xz = foot + (xz - foot) * (1.0 + CLEARANCE * length / max(float(np.linalg.norm(xz - foot)), 1.0))
        table["position"] = [float(c) for c in xz]
        placed.append((xz, length))
    if tables is not None:
        overrides["fleet"] = tables
    return overrides


def apply_draws(base, draws: dict[str, Any]):
    """``base`` with the drawn overrides applied and validated (a ParameterError names the parameter)."""

    def plain(name: str) -> bool:
        head, _, leaf = name.partition(".")
        return name not in DERIVED and not name.startswith("fleet") and not (head == "boat" and leaf in BOAT_DERIVED)

    overrides = {k: v for k, v in draws.items() if plain(k)}
    turn = [float(draws.get(k, 0.0)) for k in ("camera.yaw", "camera.pitch", "camera.roll")]
    scene = apply_overrides(base, overrides) if overrides else base
    if any(turn):
        scene = apply_overrides(scene, _turn_camera(scene, *turn))
    boats = _place_boats(scene, draws, _fleet_tables(base, draws))
    return apply_overrides(scene, boats) if boats else scene


__all__ = ["BOAT_DERIVED", "CLEARANCE", "DERIVED", "DISTRIBUTIONS", "FLEET_COUNT", "Distribution", "VarySpec",
           "apply_draws", "default_vary", "draw_overrides", "load_vary", "parameter_spec", "parse_vary"]
