"""Mitsuba's ``sunsky`` evaluated at the sky's directions, fast enough for every frame.

:func:`sunsky_baker` keeps, per Mitsuba variant and map size, the directions of
:func:`oceanboat.sky.envmap.sky_directions` in ``sunsky``'s frame as an opaque Dr.Jit
array and two ``sunsky`` emitters (its sky alone, its sun alone). A new sun or
turbidity is written into them through ``mi.traverse`` rather than loading new
ones, and the sky is one kernel over those directions: in an animation whose
sun moves, each frame's sky costs that kernel and one copy out.
"""

from __future__ import annotations

import functools
import threading
from types import ModuleType

import numpy as np

from oceanboat.sky import envmap as skymod

#: Rec. 709 luminance weights.
LUMINANCE = np.array([0.2126, 0.7152, 0.0722])


def to_sunsky_frame(d: np.ndarray) -> np.ndarray:
    """World directions (…, 3) in the frame of Mitsuba's ``sunsky``.

    Its axes are measured to be +X south, +Y west, +Z up (its docs say X
    north): a mirrored compass. The sky's radiance depends only on angles to
    the zenith and to the sun, so mapping both the sun and the view directions
    with this mirror gives the right sky.
    """
    return np.stack([-d[..., 0], -d[..., 2], d[..., 1]], axis=-1)


class SunskyBaker:
    """``sunsky``'s sky at :func:`oceanboat.sky.envmap.sky_directions`, scaled to oceanboat's sun.

    Parameters
    ----------
    mi
        The ``mitsuba`` module with a variant set.
    width, height
        Size of the lat-long map (:data:`oceanboat.sky.envmap.ENVMAP_SIZE`).
    """

    def __init__(self, mi: ModuleType, width: int, height: int) -> None:
        import drjit as dr

        self.mi = mi
        local = to_sunsky_frame(skymod.sky_directions(width, height))
        wi = -mi.Vector3f(local[:, 0], local[:, 1], local[:, 2])
        dr.make_opaque(wi)
        self._si = dr.zeros(mi.SurfaceInteraction3f, local.shape[0])
        self._si.wi = wi
        self._sun_si = dr.zeros(mi.SurfaceInteraction3f, 1)
        self._emitters: tuple | None = None
        self._turbidity: float | None = None
        self._lock = threading.Lock()  # one baker per variant: its emitters are moved per call

    def _set_sun(self, sun_local: list[float], turbidity: float):
        """The (sky-only, sun-only) emitters for this sun and turbidity, updated in place."""
        mi = self.mi
        if self._emitters is None:
            common = {"type": "sunsky", "sun_direction": sun_local, "turbidity": float(turbidity)}
            emitters = (mi.load_dict({**common, "sun_scale": 0.0}),
                        mi.load_dict({**common, "sky_scale": 0.0}))
            self._emitters = tuple((e, mi.traverse(e)) for e in emitters)
            self._turbidity = float(turbidity)
        for _, params in self._emitters:
            params["sun_direction"] = mi.Vector3f(sun_local)
            if float(turbidity) != self._turbidity:  # a write recomputes sunsky's tables
                params["turbidity"] = mi.Float(float(turbidity))
            params.update()
        self._turbidity = float(turbidity)
        return self._emitters[0][0], self._emitters[1][0]

    def radiance(self, sun_direction: np.ndarray, turbidity: float,
                 sun_rgb_radiance: np.ndarray) -> np.ndarray:
        """The sky (without its sun disc), (N, 3) float32 [kW m⁻² sr⁻¹], ≥ 0.

        sunsky has its own radiometric units; its sky is scaled by the ratio of
        oceanboat's sun radiance ``sun_rgb_radiance`` to sunsky's own sun
        radiance (luminance), so the sky keeps its physical brightness relative
        to the sun. The sun (world frame, unit) must be above the horizon.
        """
        with self._lock:
            return self._radiance(sun_direction, turbidity, sun_rgb_radiance)

    def _radiance(self, sun_direction, turbidity: float, sun_rgb_radiance) -> np.ndarray:
        import drjit as dr

        mi = self.mi
        sun_local = to_sunsky_frame(np.asarray(sun_direction, dtype=float))
        sky_only, sun_only = self._set_sun([float(c) for c in sun_local], turbidity)
        # Opaque: literals would make a new kernel (a compile) for every sun.
        wi = -mi.Vector3f(*[float(c) for c in sun_local])
        dr.make_opaque(wi)
        self._sun_si.wi = wi
        own = np.array(sun_only.eval(self._sun_si), dtype=float).reshape(3)
        own_sun = float(LUMINANCE @ own)
        scale = mi.Float(float(LUMINANCE @ sun_rgb_radiance) / own_sun if own_sun > 0.0 else 0.0)
        dr.make_opaque(scale)
        # Its spectral-to-RGB step can leave a channel slightly negative near the horizon.
        sky = dr.maximum(sky_only.eval(self._si) * scale, 0.0)
        return np.asarray(dr.ravel(mi.Vector3f(sky)), dtype=np.float32).reshape(-1, 3)


@functools.lru_cache(maxsize=2)
def _baker(mi: ModuleType, variant: str, width: int, height: int) -> SunskyBaker:
    return SunskyBaker(mi, width, height)


def sunsky_baker(mi: ModuleType, width: int, height: int) -> SunskyBaker:
    """The :class:`SunskyBaker` of ``mi``'s current variant and this map size (made once)."""
    return _baker(mi, mi.variant(), width, height)
