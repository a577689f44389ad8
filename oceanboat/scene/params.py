"""Typed scene parameters: kind, unit, range, default, and how to check a value.

A :class:`Param` describes one scene parameter; :func:`param` attaches it to a
dataclass field. :func:`check_value` turns a raw value from a TOML file or a
``--set`` override into the field's Python value, or raises
:class:`~oceanboat.scene.errors.ParameterError` naming the parameter's dotted path,
the value given and what is allowed.
"""

from __future__ import annotations

import dataclasses
import datetime as _dt
import math
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from oceanboat.scene.errors import ParameterError

#: Example shown when a date and time is refused.
DATETIME_EXAMPLE = "2024-07-15T17:30:00+03:00"

KINDS = ("float", "int", "bool", "choice", "vector", "color", "datetime", "path")


@dataclass(frozen=True)
class Param:
    """Description of one scene parameter.

    Attributes
    ----------
    kind
        One of :data:`KINDS`.
    doc
        One line saying what it is, with the unit.
    unit
        Unit in words ("m", "deg", "m/s", ...), empty when dimensionless.
    low, high
        Inclusive range of a number, or of each component of a vector or colour.
    choices
        Allowed strings of a ``choice``.
    size
        Number of components of a ``vector`` (a ``color`` always has 3).
    optional
        The parameter may be absent (its value is then ``None``).
    updatable
        A loaded :class:`~oceanboat.rendering.renderer.Renderer` can change it in place
        (:meth:`~oceanboat.rendering.renderer.Renderer.update`); ``False``: a new
        Renderer is needed. ``None`` (not stated) counts as ``False``; every
        parameter of the scene states it (a test checks).
    """

    kind: str
    doc: str
    unit: str = ""
    low: float | None = None
    high: float | None = None
    choices: tuple[str, ...] = ()
    size: int = 3
    optional: bool = False
    updatable: bool | None = None


def param(default: Any, kind: str, doc: str, **options: Any) -> Any:
    """A dataclass field carrying its :class:`Param` in ``metadata['param']``."""
    spec = Param(kind, doc, **options)
    if isinstance(default, list):
        default = tuple(default)
    return dataclasses.field(default=default, metadata={"param": spec})


def _number_text(x: float) -> str:
    return f"{x:g}" if abs(x) < 1e6 else f"{x:.3g}"


def _check_number(name: str, value: Any, spec: Param, shown: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ParameterError(name, shown, "number")
    if not math.isfinite(value):
        raise ParameterError(name, shown, "finite_number")
    if (spec.low is not None and value < spec.low) or (spec.high is not None and value > spec.high):
        raise ParameterError(name, shown, "number_range",
                             low=_number_text(spec.low), high=_number_text(spec.high))
    return float(value)


def _check_int(name: str, value: Any, spec: Param) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or not (
            spec.low <= value <= spec.high):
        raise ParameterError(name, value, "integer_range",
                             low=_number_text(spec.low), high=_number_text(spec.high))
    return int(value)


def _check_vector(name: str, value: Any, spec: Param, size: int) -> tuple[float, ...]:
    if not isinstance(value, (list, tuple)) or len(value) != size:
        if spec.kind == "color":
            raise ParameterError(name, value, "color",
                                 low=_number_text(spec.low), high=_number_text(spec.high))
        example = "[" + ", ".join(["0.0"] * size) + "]"
        raise ParameterError(name, value, "vector", n=size, example=example)
    result = []
    for component in value:
        if isinstance(component, bool) or not isinstance(component, (int, float)):
            key = "color" if spec.kind == "color" else "vector"
            raise ParameterError(name, value, key, n=size, example="[0.0, 0.0, 0.0]",
                                 low=_number_text(spec.low or 0), high=_number_text(spec.high or 1))
        if not math.isfinite(component):
            raise ParameterError(name, value, "finite_number")
        if (spec.low is not None and component < spec.low) or (
                spec.high is not None and component > spec.high):
            key = "color" if spec.kind == "color" else "number_range"
            raise ParameterError(name, value, key,
                                 low=_number_text(spec.low), high=_number_text(spec.high))
        result.append(float(component))
    return tuple(result)


def _check_datetime(name: str, value: Any) -> _dt.datetime:
    if isinstance(value, str):
        try:
            value = _dt.datetime.fromisoformat(value.strip())
        except ValueError:
            raise ParameterError(name, value, "datetime", example=DATETIME_EXAMPLE) from None
    if isinstance(value, _dt.date) and not isinstance(value, _dt.datetime):
        raise ParameterError(name, value.isoformat(), "datetime", example=DATETIME_EXAMPLE)
    if not isinstance(value, _dt.datetime):
        raise ParameterError(name, value, "datetime", example=DATETIME_EXAMPLE)
    if value.tzinfo is None or value.utcoffset() is None:
        raise ParameterError(name, value.isoformat(), "datetime_naive", example=DATETIME_EXAMPLE)
    try:  # 9999-12-31T23:00-05:00 is past the end of the clock in UTC
        value.astimezone(_dt.UTC)
    except (OverflowError, ValueError):
        raise ParameterError(name, value.isoformat(), "datetime_range",
                             example=DATETIME_EXAMPLE) from None
    return value


def plain_value(value: Any) -> Any:
    """``value`` with numpy scalars and arrays turned into Python numbers and lists.

    Python API users pass ``np.float64(12)`` or ``np.array([0, 1, 0])``; the
    checks then see what a TOML file would give.
    """
    if isinstance(value, np.ndarray):
        return plain_value(value.tolist())
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, (list, tuple)):
        return [plain_value(v) for v in value]
    return value


def check_value(name: str, value: Any, spec: Param, base_dir: Path | None = None) -> Any:
    """Check ``value`` against ``spec`` and return it in its Python form.

    Parameters
    ----------
    name
        Dotted path of the parameter, used in the error message.
    value
        Raw value from TOML (or ``None`` for an absent optional parameter).
    spec
        The parameter's description.
    base_dir
        Folder that relative ``path`` values are resolved against (the scene
        file's folder); the current folder when ``None``.

    Raises
    ------
    ParameterError
        When the value is not allowed.
    """
    if value is None:
        if spec.optional:
            return None
        raise ParameterError(name, value, "number")
    value = plain_value(value)
    kind = spec.kind
    if kind == "float":
        return _check_number(name, value, spec, value)
    if kind == "int":
        return _check_int(name, value, spec)
    if kind == "bool":
        if not isinstance(value, bool):
            raise ParameterError(name, value, "boolean")
        return value
    if kind == "choice":
        if not isinstance(value, str) or value not in spec.choices:
            raise ParameterError(name, value, "choice", choices=", ".join(spec.choices))
        return value
    if kind in ("vector", "color"):
        return _check_vector(name, value, spec, 3 if kind == "color" else spec.size)
    if kind == "datetime":
        return _check_datetime(name, value)
    if kind == "path":
        return str(check_file_path(name, value, base_dir))
    raise ValueError(f"unknown parameter kind {kind!r} for {name}")


def check_file_path(name: str, value: Any, base_dir: Path | None = None) -> Path:
    """The absolute path of an existing regular file ``value`` (relative to ``base_dir``).

    Refuses, naming ``name``: a non-string or empty value, control characters,
    a path the system cannot use (a name too long, ``~nouser``), a folder or
    a device (``/dev/null``), a missing file.
    """
    if not isinstance(value, str) or not value.strip():
        raise ParameterError(name, value, "string")
    if any(ord(c) < 0x20 or ord(c) == 0x7F for c in value):
        raise ParameterError(name, value, "one_line")
    try:
        path = Path(value).expanduser()
    except RuntimeError:  # "~nouser": no such user; then it is a plain relative name
        path = Path(value)
    if not path.is_absolute():
        path = (base_dir or Path.cwd()) / path
    try:
        is_file = path.is_file()
        exists = is_file or path.exists()
    except (OSError, ValueError) as error:  # ENAMETOOLONG, ELOOP, EACCES ...
        raise ParameterError(name, value, "path_invalid",
                             detail=getattr(error, "strerror", None) or str(error)) from None
    if not is_file:
        raise ParameterError(name, value, "file_exists" if not exists else "not_a_file")
    return path


def to_toml_value(value: Any) -> Any:
    """The value as it is written back to a TOML file (tuples become arrays)."""
    return list(value) if isinstance(value, tuple) else value


def check_count(value: Any, parameter: str, low: int, high: int) -> int:
    """An integer ``low`` ≤ value ≤ ``high`` (a ParameterError naming ``parameter`` otherwise)."""
    if isinstance(value, bool | np.bool_) or not isinstance(value, (int, np.integer)):
        raise ParameterError(parameter, value, "integer")
    if not low <= value <= high:
        raise ParameterError(parameter, value, "integer_range", low=low, high=high)
    return int(value)


def parse_count(text: str | None, parameter: str, low: int, high: int) -> int | None:
    """A command-line count, read as a TOML integer (``None`` stays ``None``)."""
    if text is None:
        return None
    if any(ord(c) < 0x20 or ord(c) == 0x7F for c in text):
        raise ParameterError(parameter, text, "one_line")
    try:
        parsed = tomllib.loads(f"v = {text}")
    except (tomllib.TOMLDecodeError, RecursionError):
        raise ParameterError(parameter, text, "integer") from None
    if list(parsed) != ["v"]:
        raise ParameterError(parameter, text, "integer")
    return check_count(parsed["v"], parameter, low, high)
