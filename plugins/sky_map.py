"""The ``sky_map`` emitter: Mitsuba's ``envmap`` with a fine band at the horizon.

.. _emitter-sky_map:

Lat-long sky with a horizon band (:monosp:`sky_map`)
----------------------------------------------------

.. pluginparameters::

 * - bitmap
   - |bitmap|
   - The lat-long map (H×W RGB, linear, kW m⁻² sr⁻¹), in ``envmap``'s
     convention (row j at the polar angle π j / (H − 1) from +y, column i at the
     azimuth 2π (i + ½) / W). Required.
 * - band
   - |bitmap|
   - The horizon band (R×B RGB): row r holds the radiance at the elevation e
     with sin e = ``band_top`` · (r / (R − 1))², column i the azimuth
     2π (i + ½) / B (B may differ from the map's W). Required.
 * - band_top
   - |float|
   - Sine of the band's top elevation (0–1). The bake makes it a row of the
     map, so that the band meets the map without a step. (Default: 0.0491,
     4 rows of a 257-row map)
 * - fold_above
   - |float|
   - Height y [m] above which a point's sampled directions are folded into the
     upper hemisphere (below). oceanboat passes the sea's highest crest: from
     above it every direction below the horizon meets the sea. (Default: +∞, off)

Every direction of elevation e with 0 ≤ sin e < ``band_top`` takes its
radiance from the band — looked up at √(sin e / ``band_top``), so that the
band's rows crowd toward the horizon — and every other direction from the
map, bilinearly, exactly as ``envmap`` looks it up. The reason is
Hosek–Wilkie's horizon (Mitsuba's ``sunsky``): its radiance grows like
√(sin e) above the horizon, up to 46 % within the first 0.35° for some
channels, which a bilinear lat-long map cannot follow (at best 8.8 % of that
rise off in the first texel, whatever its values); in √(sin e) the same
growth is linear.

:meth:`SkyMapEmitter.horizon_radiance` returns what ``eval`` gives at the
elevation asin(:data:`HORIZON_LIFT`), from a table of that row: the airlight
of ``whitted``'s and ``hazy_path``'s aerial perspective, one 1-D lookup.

Directions are sampled by an inner ``envmap`` of the map (its luminance
importance sampling, and its density); the radiance a sample carries is this
emitter's, so estimates stay unbiased whatever map the sampling was built
from. From a point above ``fold_above`` a direction drawn below the horizon is
mirrored up, d → (d_x, −d_y, d_z), and the density becomes the folded one,
p(d) + p(d_x, −d_y, d_z) on the upper hemisphere and 0 below: next-event
estimation from the boat then spends no sample on the deep water's glow behind
the sea (18 % of the sky's samples from the default scene's boat), and the
lower hemisphere's share spreads over the sky as a defensive term. Directions
below the horizon are still found by BSDF sampling, whose MIS weight is then 1,
so the estimate is unbiased whatever ``fold_above`` is; it only decides where
the folding pays. Rebuilding that sampling costs more than the rest of an update, so a
new ``data`` rebuilds it only when the map's luminance, normalised, has moved
by more than :data:`RESAMPLE_CHANGE` (L1) from the map it was built from: in an
animation whose sun moves, every few frames.

.. tabs::

    .. code-tab:: python

        'type': 'sky_map',
        'bitmap': mi.Bitmap(lat_long),     # H×W×3
        'band': mi.Bitmap(band),           # R×B×3
        'band_top': math.sin(math.radians(2.8125)),
"""

from __future__ import annotations

import math

import drjit as dr
import mitsuba as mi
import numpy as np

#: Distance [m] at which a sampled sky direction's point is placed (its shadow ray's
#: length): beyond the sun proxy (1e6 m) and the sea mesh.
SKY_DISTANCE = 1.0e8
#: Sine of the elevation at which the horizon sky's airlight is read (0.3°): just
#: above the horizon, where the baked map holds sky, not the deep water.
HORIZON_LIFT = 0.005
#: Change (L1) of the map's normalised luminance that rebuilds the sampling (0.05: 5 %);
#: a sky that only darkens (twilight) keeps its sampling.
RESAMPLE_CHANGE = 0.05


def _texture(tensor, dimension: int = 2):
    """A bilinear, clamped texture of ``tensor`` (its wrap in azimuth comes from the halo columns)."""
    cls = mi.Texture2f if dimension == 2 else mi.Texture1f
    return cls(tensor, use_accel=False, filter_mode=dr.FilterMode.Linear,
               wrap_mode=dr.WrapMode.Clamp)


def _distribution(tensor):
    """Luminance of each texel of a (…, 3) tensor over their sum, flat: what importance sampling follows."""
    flat = tensor.array
    index = dr.arange(mi.UInt32, dr.width(flat) // 3) * 3
    luminance = (0.2126 * dr.gather(mi.Float, flat, index)
                 + 0.7152 * dr.gather(mi.Float, flat, index + 1)
                 + 0.0722 * dr.gather(mi.Float, flat, index + 2))
    return luminance / dr.maximum(dr.sum(luminance), 1e-30)


def _padded(tensor):
    """A (rows, W, 3) tensor with one wrapped column on each side (W + 2), as ``envmap`` stores it."""
    width = tensor.shape[1]
    data = tensor.numpy()
    return mi.TensorXf(np.ascontiguousarray(np.concatenate(
        [data[:, width - 1:], data, data[:, :1]], axis=1)))


class SkyMapEmitter(mi.Emitter):
    """The ``sky_map`` emitter (see the module docstring)."""

    def __init__(self, props):
        mi.Emitter.__init__(self, props)
        self.inner = mi.load_dict({"type": "envmap", "bitmap": props["bitmap"]})
        self.inner_params = mi.traverse(self.inner)
        self.m_data = mi.TensorXf(self.inner_params["data"])
        self._sampled = _distribution(self.m_data)  # what the inner envmap samples
        self._map = _texture(self.m_data)
        self.band_top = float(props.get("band_top", 0.0491))
        if not 0.0 < self.band_top < 1.0:
            raise ValueError(f"sky_map: band_top = {self.band_top}: must be in (0, 1)")
        band = mi.TensorXf(props["band"])
        if band.ndim != 3 or band.shape[0] < 2 or band.shape[2] != 3:
            raise ValueError(f"sky_map: band of shape {band.shape}: must be R×B×3, R ≥ 2")
        self.m_band = _padded(band)
        self._texture = _texture(self.m_band)
        self._horizon = _texture(self._horizon_row(), 1)
        self.m_fold_above = mi.Float(float(props.get("fold_above", math.inf)))
        dr.make_opaque(self.m_fold_above)
        self.m_flags = mi.EmitterFlags.Infinite | mi.EmitterFlags.SpatiallyVarying

    def _horizon_row(self):
        """The band at sin e = :data:`HORIZON_LIFT`, (B + 2, 3): its two rows there, blended."""
        band = self.m_band.numpy()
        rows = band.shape[0]
        x = min(max(HORIZON_LIFT / self.band_top, 0.0), 1.0) ** 0.5 * (rows - 1)
        r = min(int(x), rows - 2)
        f = x - r
        return mi.TensorXf(np.ascontiguousarray((1.0 - f) * band[r] + f * band[r + 1]))

    def traverse(self, cb):
        # ``data``: the map as ``envmap`` holds it (W + 2 columns); ``band`` likewise (B + 2).
        cb.put("data", self.m_data, mi.ParamFlags.NonDifferentiable)
        cb.put("band", self.m_band, mi.ParamFlags.NonDifferentiable)
        cb.put("fold_above", self.m_fold_above, mi.ParamFlags.NonDifferentiable)

    def parameters_changed(self, keys=None):
        dr.make_opaque(self.m_fold_above)
        keys = keys or ["data", "band"]
        if "data" in keys:
            self._map.set_tensor(self.m_data)
            distribution = _distribution(self.m_data)
            if (dr.width(distribution) != dr.width(self._sampled)
                    or dr.sum(dr.abs(distribution - self._sampled))[0] > RESAMPLE_CHANGE):
                self.inner_params["data"] = self.m_data
                self.inner_params.update()
                self._sampled = distribution
        if "band" in keys:
            self._texture.set_tensor(self.m_band)
            self._horizon.set_tensor(self._horizon_row())

    # -- the band ---------------------------------------------------------------

    def _in_band(self, d):
        return (d.y >= 0.0) & (d.y < self.band_top)

    @staticmethod
    def _column(u, padded_width: int):
        """Texture coordinate of the azimuth fraction ``u`` (0–1) in ``padded_width`` columns (a halo each side)."""
        return dr.fma(u, padded_width - 2.0, 1.0) / padded_width

    @staticmethod
    def _azimuth(d):
        """Azimuth of ``d`` as a fraction of a turn (0–1), as ``envmap`` measures it."""
        u = dr.atan2(d.x, -d.z) * dr.inv_two_pi
        return u - dr.floor(u)

    def _band(self, u, up, active):
        """Radiance of the band at the azimuth fraction ``u`` and the sine of elevation ``up``."""
        rows = self.m_band.shape[0]
        s = dr.sqrt(dr.maximum(up, 0.0) / self.band_top)
        pos = mi.Point2f(self._column(u, self.m_band.shape[1]),
                         dr.fma(dr.minimum(s, 1.0), rows - 1.0, 0.5) / rows)
        return mi.Color3f(self._texture.eval(pos, active))

    def horizon_radiance(self, d, active=True):
        """The sky at the elevation asin(:data:`HORIZON_LIFT`) in the azimuth of ``d`` (any length).

        What ``eval`` returns there, from a table of that elevation's row: one
        azimuth and a 1-D lookup. The airlight of aerial perspective (Koschmieder's
        L_h) for ``whitted`` and ``hazy_path``.
        """
        return mi.Color3f(self._horizon.eval(
            mi.Point1f(self._column(self._azimuth(d), self.m_band.shape[1])), active))

    def _radiance(self, d, active):
        """The sky toward the world direction ``d`` (unit): the band near the horizon, else the map."""
        rows = self.m_data.shape[0]
        u = self._azimuth(d)
        v = dr.safe_acos(d.y) * dr.inv_pi
        pos = mi.Point2f(self._column(u, self.m_data.shape[1]),
                         dr.fma(v, rows - 1.0, 0.5) / rows)  # as envmap's
        band = self._in_band(d) & active
        value = mi.Color3f(self._map.eval(pos, active & ~band))
        return dr.select(band, self._band(u, d.y, band), value)

    # -- the Emitter interface ----------------------------------------------------

    def eval(self, si, active=True):
        return self._radiance(-si.wi, active)

    def eval_direction(self, it, ds, active=True):
        return self._radiance(ds.d, active)

    # -- folding the lower hemisphere up (``fold_above``) ---------------------------

    def _folds(self, it, active, width):
        """The lanes (``width`` of them, whatever the widths of ``it``) whose sampling folds."""
        return dr.full(mi.Bool, True, width) & active & (it.p.y > self.m_fold_above)

    def _folded_pdf(self, it, d, active):
        """The inner sampling's density at the direction ``d`` plus at its mirror image below the horizon."""
        ds = dr.zeros(mi.DirectionSample3f, dr.width(d))
        ds.d = d
        pdf = self.inner.pdf_direction(it, ds, active)
        ds.d = mi.Vector3f(d.x, -d.y, d.z)
        return pdf + self.inner.pdf_direction(it, ds, active)

    def sample_direction(self, it, sample, active=True):
        ds, _ = self.inner.sample_direction(it, sample, active)
        fold = self._folds(it, active, max(dr.width(ds.d), dr.width(it.p)))

        def folded(d, pdf, fold):
            d = dr.select(fold & (d.y < 0.0), mi.Vector3f(d.x, -d.y, d.z), d)
            return d, dr.select(fold, self._folded_pdf(it, d, fold), pdf)

        # A SIMD packet without such lanes (the sea's own vertices) branches over the folding.
        ds.d, ds.pdf = dr.if_stmt((mi.Vector3f(ds.d), mi.Float(ds.pdf), fold), fold, folded,
                                  lambda d, pdf, fold: (mi.Vector3f(d), mi.Float(pdf)),
                                  label="sky_map_fold")
        ds.dist = mi.Float(SKY_DISTANCE)
        ds.p = it.p + ds.d * SKY_DISTANCE
        ds.emitter = mi.EmitterPtr(self)
        live = active & (ds.pdf > 0.0)
        weight = dr.select(live, self._radiance(ds.d, live) / dr.maximum(ds.pdf, 1e-30), 0.0)
        return ds, weight

    def pdf_direction(self, it, ds, active=True):
        fold = self._folds(it, active, max(dr.width(ds.d), dr.width(it.p)))
        plain = self.inner.pdf_direction(it, ds, active & ~fold)
        return dr.if_stmt(
            (mi.Vector3f(ds.d), fold, plain), fold,
            lambda d, fold, plain: dr.select(
                fold, dr.select(d.y < 0.0, 0.0, self._folded_pdf(it, d, fold)), plain),
            lambda d, fold, plain: mi.Float(plain), label="sky_map_fold_pdf")

    def sample_ray(self, time, sample1, sample2, sample3, active=True):
        return self.inner.sample_ray(time, sample1, sample2, sample3, active)

    def sample_position(self, time, sample, active=True):
        return self.inner.sample_position(time, sample, active)

    def pdf_position(self, ps, active=True):
        return self.inner.pdf_position(ps, active)

    def sample_wavelengths(self, si, sample, active=True):
        return self.inner.sample_wavelengths(si, sample, active)

    def bbox(self):
        return self.inner.bbox()

    def to_string(self):
        return (f"SkyMapEmitter[map={self.m_data.shape[0]}x{self.m_data.shape[1] - 2}, "
                f"band={self.m_band.shape[0]} rows, band_top={self.band_top}]")


def register() -> None:
    """Register ``sky_map`` for the current Mitsuba variant."""
    mi.register_emitter("sky_map", lambda props: SkyMapEmitter(props))
