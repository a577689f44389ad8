"""What the integrators read of the scene and of its hits.

* The shapes that are the sea (id ``water``), as pointers a kernel compares a hit's shape
  with (:func:`sea_shapes`); the boats' numbers (``boat_id.Y``, read from the shape ids) as
  tables a kernel looks a hit up in (:mod:`.boat_ids`); and each boat's bounding box
  (:func:`boat_boxes`).
* For ``whitted``: a hit's shading attributes from any BSDF in one dispatch
  (:func:`fetch_attributes`; oceanboat's BSDFs answer them, stock ones shade as
  Lambert), a shadow blocker's transparency (:func:`fetch_kt`), and the AOVs at the
  primary hit (:func:`primary_aovs`).
"""

from __future__ import annotations

import drjit as dr
import mitsuba as mi
import numpy as np

from .attributes import SCALAR_ATTRIBUTES
from .boat_ids import boat_number, boat_number_at, merged_runs


def sea_shapes(scene) -> list:
    """The sea's shapes (id ``water``) of the loaded ``scene``, as ``mi.ShapePtr``."""
    return [mi.ShapePtr(s) for s in scene.shapes() if s.id() == "water"]


def fetch_attributes(bsdf, si, wos, active):
    """All shading attributes of one BSDF and its glint toward the light samples ``wos``
    (local directions), in a single dispatch (one virtual call).

    A BSDF whose ``oceanboat_glint`` is true (the water's glossy glint) answers
    ``eval`` toward each ``wo`` in the same call as its attributes, so the
    shading frame they share (the spectral sea's cascade lookups, its wake and
    foam) is traced once; the others answer 0. Stock Mitsuba BSDFs do not
    answer the attribute names: they shade as Lambert with their diffuse
    reflectance, opaque.
    """
    glints = [mi.Color3f(0.0) for _ in wos]
    if getattr(bsdf, "oceanboat_attributes", False):  # plugins.attributes.AttributeBSDF
        scalars = [mi.Float(bsdf.eval_attribute_1(name, si, active)) for name in SCALAR_ATTRIBUTES]
        color = mi.Color3f(bsdf.eval_attribute_3("color", si, active))
        normal = mi.Vector3f(bsdf.eval_attribute_3("normal", si, active))
        if getattr(bsdf, "oceanboat_glint", False):
            ctx = mi.BSDFContext()
            glints = [mi.Color3f(bsdf.eval(ctx, si, wo, active)) for wo in wos]
    else:
        zero = mi.Float(0.0)
        scalars = [dict(ka=zero, kd=mi.Float(1.0), ior=mi.Float(1.0)).get(name, zero)
                   for name in SCALAR_ATTRIBUTES]
        color = mi.Color3f(bsdf.eval_diffuse_reflectance(si, active))
        n = si.sh_frame.n
        normal = mi.Vector3f(dr.select(dr.dot(n, si.n) < 0, -n, n))
    return (*scalars, color, normal, *glints)


def _slope_variance(bsdf, si, active):
    """The unresolved slope variance (σu², 0, σc²) a BSDF hands to its roughness (0 for others)."""
    if getattr(bsdf, "oceanboat_attributes", False):  # plugins.attributes.AttributeBSDF
        return mi.Vector3f(bsdf.eval_attribute_3("slope_variance", si, active))
    return mi.Vector3f(0.0)


def _foam(bsdf, si, active):
    """The whitecap cover 0–1 of the spectral sea at ``si`` (0 for every other BSDF)."""
    if getattr(bsdf, "oceanboat_attributes", False):  # plugins.attributes.AttributeBSDF
        return mi.Float(bsdf.eval_attribute_1("foam", si, active))
    return mi.Float(0.0)


def fetch_kt(bsdf, si, active):
    """The shadow transparency and the absorption (1/m) of one BSDF (0, 0 for stock BSDFs)."""
    if getattr(bsdf, "oceanboat_attributes", False):  # plugins.attributes.AttributeBSDF
        return (mi.Float(bsdf.eval_attribute_1("kt", si, active)),
                mi.Float(bsdf.eval_attribute_1("attenuation", si, active)))
    return mi.Float(0.0), mi.Float(0.0)


def primary_aovs(si, nf, first, boat_numbers, depth, n, boat, slope, foam):
    """The AOVs (depth, normal, boat mask, slope variance, foam) updated at the primary hits ``first``.

    ``boat_numbers``: the scene's :func:`~.boat_ids.boat_number_table`.
    """
    is_boat = boat_number_at(boat_numbers, si, first) > 0
    bsdf = dr.select(first, si.bsdf(), mi.BSDFPtr(None))
    return (dr.select(first, si.t, depth), dr.select(first, nf, n),
            dr.select(first & is_boat, 1.0, boat),
            dr.select(first, dr.dispatch(bsdf, _slope_variance, si, first), slope),
            dr.select(first, dr.dispatch(bsdf, _foam, si, first), foam))


def boat_boxes(scene):
    """One world bounding box per boat (its parts' union: ``boat_hull``, ``boat_sails`` → boat 1;
    a fleet's merged meshes split into their boats' runs of vertices).

    Opaque: the render kernel takes the corners as inputs, so a boat that moves between
    frames does not change the kernel (as literals they did: a recompile per frame).
    None when a boat is an instance (a fleet's): Mitsuba 3.9 keeps an instance's box of
    the transform it was loaded with after its ``to_world`` is updated in place (measured
    on a dataset's fleet boat, 1.7 m off), so it cannot bound the boat.
    """
    low: dict = {}
    high: dict = {}

    def expand(number, lo, hi):
        low[number] = np.minimum(low.get(number, lo), lo)
        high[number] = np.maximum(high.get(number, hi), hi)

    for shape in scene.shapes():
        if not shape.id().startswith("boat"):
            continue
        if shape.class_name() == "Instance":
            return None
        runs = merged_runs(shape)
        if runs is None:
            box = shape.bbox()
            expand(boat_number(shape.id()), np.array(box.min), np.array(box.max))
            continue
        numbers, per_boat, _ = runs
        vertices = np.asarray(shape.vertex_positions_buffer(), dtype=np.float32).reshape(len(numbers), per_boat, 3)
        for number, lo, hi in zip(numbers, vertices.min(axis=1), vertices.max(axis=1), strict=True):
            expand(number, lo, hi)
    result = []
    for number in low:
        lo, hi = (mi.Point3f(*(float(c) for c in corner)) for corner in (low[number], high[number]))
        dr.make_opaque(lo, hi)
        result.append(mi.BoundingBox3f(lo, hi))
    return result


__all__ = ["boat_boxes", "fetch_attributes", "fetch_kt", "primary_aovs", "sea_shapes"]
