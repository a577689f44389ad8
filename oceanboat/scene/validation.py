"""The scene's cross-field checks: what no one parameter's range can say.

The parameter table (:mod:`oceanboat.scene.groups`) checks each value alone;
:func:`check_scene` checks a built scene's values against each other and its
files (a boat's sizes, a mesh or texture that must be readable, a polar that
must parse, the camera's vectors, the sun disc's size, the picture's memory):
exactly what the render would refuse (``tests/test_table_walk.py``). Errors
are :class:`~oceanboat.scene.errors.ParameterError` naming the scene key.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
from typing import Any

from oceanboat.boat import mesh_boat, sloop
from oceanboat.boat.meshes import BoatDimensions, dimension_problems, most_mass
from oceanboat.boat.textures import check_texture
from oceanboat.boat.wind import PolarFileError, load_polar
from oceanboat.rendering import memory
from oceanboat.scene.errors import NO_VALUE, ParameterError, _Reason
from oceanboat.scene.groups import Boat, Sun

#: Sun discs render without overflow or float32 trouble between these angular radii [deg].
SUN_ANGULAR_RADIUS_DEG = (0.01, 20.0)


def unknown_key(prefix: str, key: str, allowed: list[str]) -> ParameterError:
    """The error for ``{prefix}.{key}``, not one of ``allowed``: with the closest allowed name if any."""
    dotted = f"{prefix}.{key}" if prefix else key
    close = difflib.get_close_matches(key, allowed, n=1, cutoff=0.6)
    suggestion = ""
    if close:
        suggestion = _Reason("did_you_mean", {"name": f"{prefix}.{close[0]}" if prefix
                                              else close[0]})
    return ParameterError(dotted, NO_VALUE, "unknown_key", suggestion=suggestion,
                          allowed=", ".join(allowed))


def check_scene(scene) -> None:
    """Cross-field constraints of a :class:`~oceanboat.scene.model.Scene` (the boat's sizes, the
    camera, the sun sphere).

    A key that belongs to one model (the seed boat's sizes, textures and
    materials; the noise water's octaves) is checked when that model is chosen:
    exactly what the render would refuse (``tests/test_table_walk.py``).
    """
    _check_boat(scene.boat)
    for index, entry in enumerate(scene.fleet):
        try:
            _check_boat(entry)
        except ParameterError as error:
            raise renamed(error, f"fleet[{index}].") from None
    cam = scene.camera
    # math.hypot scales: [1e-160, 0, 0] is a direction, only all zeros is none. A
    # view along the up vector is allowed (mitsuba_scene._look_at picks another up).
    if math.hypot(*cam.direction) == 0.0 and cam.target is None:
        raise ParameterError("camera.direction", cam.direction, "vector_nonzero", n=3)
    if math.hypot(*cam.up) == 0.0:
        raise ParameterError("camera.up", cam.up, "vector_nonzero", n=3)
    if cam.target is not None and math.hypot(
            *(t - p for t, p in zip(cam.target, cam.position, strict=True))) == 0.0:
        raise ParameterError("camera.target", cam.target, "target_at_camera")
    _check_sun_size(scene.sun)
    r = scene.render
    # The noise water's mip footprint is (fov in rad) / width per metre and must stay ≤ 1.
    noise = scene.water.model == "noise"
    if noise and math.radians(cam.fov) / r.width > 1.0:
        raise ParameterError("camera.fov", cam.fov, "fov_per_pixel", other="render.width",
                             other_value=r.width, high=f"{math.degrees(r.width):.4g}")
    if noise and scene.water.persistence <= 0.0:  # the octave sum needs persistence > 0
        raise ParameterError("water.persistence", scene.water.persistence, "number_above_range",
                             low=0, high=1)
    if scene.animation.polar is not None and scene.animation.motion == "polar":
        try:
            load_polar(scene.animation.polar)  # read and parsed now, not first when the boom is set
        except PolarFileError as error:
            raise ParameterError("animation.polar", error.shown, error.reason_key,
                                 **error.fields) from None
    if r.boat_bsdf == "microfacet" and r.integrator != "path":
        raise ParameterError("render.boat_bsdf", r.boat_bsdf, "microfacet_needs_path",
                             other="render.integrator", other_value="path")
    memory.check(r)  # the picture fits render.memory_limit, in memory or mapped from disk


def _check_boat(b: Boat) -> None:
    """One boat's relations between its keys (named ``boat.…``), for the model it is."""
    if b.model == "seed":
        _check_seed_boat(b)
    if b.model == "sloop":
        _check_sloop(b)
    elif b.model == "mesh":
        _check_mesh_boat(b)
    elif b.draft is None:
        most = most_mass(_seed_dimensions(b))
        if b.mass > most:  # the hull would be swamped
            raise ParameterError("boat.mass", b.mass, "number_range", low=0, high=f"{most:.4g}")
    elif b.draft > b.board_height:
        raise ParameterError("boat.draft", b.draft, "must_not_exceed",
                             other="boat.board_height", other_value=b.board_height)
    for name in ("hull_texture", "sail_texture") if b.model == "seed" else ():
        if getattr(b, name) is not None:
            check_texture(getattr(b, name), f"boat.{name}")
    for name in ("material", "sail_material", "mast_material") if b.model == "seed" else ():
        getattr(b, name).check(f"boat.{name}")


def _check_mesh_boat(b: Boat) -> None:
    """``boat.mesh`` given and a readable boat; a draft below its top; a mass it floats."""

    if b.mesh is None:
        raise ParameterError("boat.mesh", NO_VALUE, "mesh_needed")
    model = mesh_boat.check_mesh_file(b.mesh, "boat.mesh", b.length)
    if b.draft is not None and b.draft > model.height:
        raise ParameterError("boat.draft", b.draft, "number_range", low=0, high=f"{model.height:.4g}")
    most = mesh_boat.most_mass(model)
    if b.draft is None and b.mass > most:
        raise ParameterError("boat.mass", b.mass, "number_range", low=0, high=f"{most:.4g}")


def renamed(error: ParameterError, prefix: str) -> ParameterError:
    """``error`` with ``boat.`` in the names it gives replaced by ``prefix`` (a fleet entry)."""
    def rename(text: Any) -> Any:
        return prefix + text[len("boat."):] if isinstance(text, str) and text.startswith("boat.") else text

    fields = {k: rename(v) for k, v in error.fields["reason"].fields.items()}
    value = NO_VALUE if error.fields.get("value", NO_VALUE) is NO_VALUE and error.value is None else error.value
    return ParameterError(rename(error.parameter), value, error.reason_key, **fields)


def _seed_dimensions(b: Boat):

    return BoatDimensions(length=b.length, width=b.width, board_height=b.board_height,
                          nose_length=b.nose_length, mast_height=b.mast_height,
                          sail_width=b.sail_width, sail_height=b.sail_height)


#: The other key a seed-boat size is bounded by, per relation of :func:`oceanboat.boat.meshes.dimension_problems`.
_SEED_BOUNDS = {("nose_length", "<"): ("must_be_less", "boat.length"),
                ("board_height", "<="): ("must_not_exceed", "boat.length"),
                ("sail_height", "<="): ("must_not_exceed", "boat.mast_height")}


def _check_seed_boat(b: Boat) -> None:
    """The seed boat's sizes against each other (the boat's own relations, named by scene key).

    Checked for either model, as today: the seed keys keep values a hull can be built from.
    """

    sizes = {name: getattr(b, name) for name in ("length", "width", "board_height", "nose_length",
                                                   "mast_height", "sail_width", "sail_height")}
    for name, relation, bound in dimension_problems(**sizes):
        key, other = _SEED_BOUNDS.get((name, relation), ("number_range", None))
        if other is not None:
            raise ParameterError(f"boat.{name}", sizes[name], key, other=other,
                                 other_value=scene_value(b, other))
        table_low, table_high = _table_range(Boat, name)
        low, high = (bound, min(b.length, table_high)) if relation == ">=" else (table_low, bound)
        raise ParameterError(f"boat.{name}", sizes[name], "number_range", low=f"{low:.4g}",
                             high=f"{high:.4g}")


def scene_value(boat: Boat, dotted: str) -> Any:
    """The value of ``boat.<name>`` on a :class:`Boat`."""
    return getattr(boat, dotted.removeprefix("boat."))


def _table_range(cls: type, name: str) -> tuple[float, float]:
    spec = next(f.metadata["param"] for f in dataclasses.fields(cls) if f.name == name)
    return spec.low, spec.high


def _check_sloop(b: Boat) -> None:
    """The sloop's relations: beam 0.2–0.5 × length, rocker below the sheer, a mass it floats."""

    p = b.sloop
    low, high = 0.2 * p.length, 0.5 * p.length
    if not low <= p.beam <= high:
        raise ParameterError("boat.sloop.beam", p.beam, "number_range", low=f"{low:.4g}",
                             high=f"{high:.4g}")
    # The transom's bottom must stay below its sheer, with room for the boot stripe.
    highest = p.draft + p.freeboard * 0.5
    if p.rocker > highest:
        raise ParameterError("boat.sloop.rocker", p.rocker, "number_range", low=0,
                             high=f"{highest:.4g}")
    lowest_sheer = sloop.keel_bottom_depth(p) + p.freeboard
    if b.draft is not None and b.draft > lowest_sheer:
        raise ParameterError("boat.draft", b.draft, "number_range", low=0,
                             high=f"{lowest_sheer:.4g}")
    if b.draft is None:
        most = sloop.most_mass(p)
        if p.mass > most:
            raise ParameterError("boat.sloop.mass", p.mass, "number_range", low=0,
                                 high=f"{most:.4g}")


def _check_sun_size(sun: Sun) -> None:
    """The sun disc's angular radius asin(radius / distance) within :data:`SUN_ANGULAR_RADIUS_DEG`.

    Smaller, its solid angle underflows and its radiance E / Ω overflows
    float32; larger, the proxy sphere reaches the scene.
    """
    low, high = SUN_ANGULAR_RADIUS_DEG
    ratio = sun.radius / sun.distance
    angle = math.degrees(math.asin(min(ratio, 1.0)))
    if not low <= angle <= high:
        r_low = sun.distance * math.sin(math.radians(low))
        r_high = sun.distance * math.sin(math.radians(high))
        raise ParameterError("sun.radius", sun.radius, "sun_angular_radius",
                             angle=f"{angle:.3g}", other="sun.distance",
                             other_value=sun.distance, low=f"{r_low:.4g}",
                             high=f"{r_high:.4g}", angle_low=f"{low:g}", angle_high=f"{high:g}")
