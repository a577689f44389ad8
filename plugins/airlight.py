"""The airlight of aerial perspective, shared by the ``whitted`` and ``hazy_path`` integrators.

Koschmieder (1924): a path of length t through air of extinction β lets
T = exp(−β t) of the radiance behind it through and adds (1 − T)·L_h, L_h the
radiance of the sky at the horizon in the path's azimuth (an infinite
horizontal path's own brightness). :func:`horizon_radiance` is that L_h.
"""

from __future__ import annotations

import drjit as dr
import mitsuba as mi

from .sky_map import HORIZON_LIFT  # the airlight's elevation (0.3°), shared with sky_map


def horizon_radiance(env, si, d, active):
    """Radiance of the environment at the horizon, in the azimuth of ``d`` (0 without one).

    The airlight of an infinite horizontal path (Koschmieder's L_h), read
    :data:`~oceanboat.plugins.sky_map.HORIZON_LIFT` above the horizontal.
    """
    if env is None:
        return mi.Color3f(0.0)
    if hasattr(env, "horizon_radiance"):  # oceanboat's sky_map: a table of that row, cheaper
        return env.horizon_radiance(d, active)
    h = mi.Vector3f(d.x, 0.0, d.z)
    norm = dr.norm(h)
    h = dr.select(norm > 1e-6, h / dr.maximum(norm, 1e-6), mi.Vector3f(1.0, 0.0, 0.0))
    h = dr.normalize(h + mi.Vector3f(0.0, HORIZON_LIFT, 0.0))
    si_h = mi.SurfaceInteraction3f(si)
    si_h.wi = -h
    return mi.Color3f(env.eval(si_h, active))


__all__ = ["horizon_radiance"]
