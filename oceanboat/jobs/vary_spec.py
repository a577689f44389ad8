"""The vary file (``vary.toml``) read and validated: distributions over scene parameters.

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
closer than :data:`oceanboat.jobs.vary.CLEARANCE` hull lengths to an earlier boat is moved out
along its bearing.

Everything is checked against the parameter table before anything is
rendered: an unknown key, a distribution outside the parameter's range or a
value of the wrong type raises :class:`~oceanboat.scene.errors.ParameterError`
naming ``<parameter>.<field>`` (exit status 2 in the CLI). Drawing scenes from a
:class:`VarySpec` is :mod:`oceanboat.jobs.vary`'s.
"""

from __future__ import annotations

import dataclasses
import datetime as _dt
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from oceanboat.scene.errors import NO_VALUE, ParameterError
from oceanboat.scene.model import MAX_FLEET, Scene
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
    base_value = drawn_around(name, base)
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


def drawn_around(name: str, base) -> Any:
    """The base scene's value that a relative draw of ``name`` is added to (None: none)."""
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
