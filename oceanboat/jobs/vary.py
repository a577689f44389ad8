"""Domain randomisation for datasets: scenes drawn from a vary spec (:mod:`oceanboat.jobs.vary_spec`).

:func:`draw_overrides` draws one image's values, :func:`apply_draws` applies
them to the base scene (the camera turned by its derived angles, boats placed
by range and bearing, clear of each other), :func:`default_vary` is the
randomisation used without a vary file. The vary file's format, its parsing
and checks are :mod:`oceanboat.jobs.vary_spec`'s; its names are handed out here too.

Draws are a pure function of (seed, index, parameter): each parameter has its
own random stream ``SeedSequence([seed, index, crc32(name)])``, so adding a
key to a vary file does not change the draws of the others.
"""

from __future__ import annotations

import datetime as _dt
import math
import zlib
from typing import Any

import numpy as np

from oceanboat.jobs.vary_spec import (
    BOAT_DERIVED,
    DERIVED,
    DISTRIBUTIONS,
    FLEET_COUNT,
    Distribution,
    VarySpec,
    drawn_around,
    load_vary,
    parameter_spec,
    parse_vary,
)
from oceanboat.rendering.mitsuba_scene import camera_frame
from oceanboat.scene.errors import ParameterError
from oceanboat.scene.model import apply_overrides
from oceanboat.scene.params import Param

#: A fleet boat placed by range and bearing keeps this many hull lengths (the larger) from earlier boats.
CLEARANCE = 1.5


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
            b = drawn_around(name, base)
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
            result[d.name] = _draw(d, _rng(seed, index, d.name), drawn_around(d.name, base))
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
