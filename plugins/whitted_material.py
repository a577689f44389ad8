"""The ``whitted_material`` BSDF: the original program's CSurface.

.. _bsdf-whitted_material:

Whitted material (:monosp:`whitted_material`)
---------------------------------------------

.. pluginparameters::

 * - ka
   - |float|
   - Ambient coefficient, 0–1; only the ``whitted`` integrator uses it
     (multiplies its ``ambient`` radiance). (Default: 0.1)
 * - kd
   - |float|
   - Diffuse coefficient, 0–1. (Default: 0.6)
 * - ks
   - |float|
   - Phong specular coefficient, 0–1. (Default: 0.2)
 * - phong_exponent
   - |float|
   - Phong exponent p, 0–10000. (Default: 40)
 * - kr
   - |float|
   - Mirror (delta) reflection coefficient, 0–1. (Default: 0)
 * - kt
   - |float|
   - Delta transmission coefficient, 0–1; also the shadow transparency seen
     by ``whitted``. (Default: 0)
 * - kdt
   - |float|
   - Diffuse (Lambert) transmission coefficient, 0–1: kdt·C/π toward the
     other side of the sheet, as cloth lets light through (a backlit sail
     glows). Not a shadow transparency: ``whitted`` lights the far side with it
     and traces no ray through. (Default: 0)
 * - ior
   - |float|
   - Relative index of refraction n_inside / n_outside (inside = against
     the geometric normal), 1–3. 1 = a thin sheet: transmission goes straight
     through. (Default: 1)
 * - attenuation
   - |float|
   - Beer–Lambert absorption coefficient a (1/m) inside the object, the
     original's attenuation coefficient, 0–1000. Only read by the
     integrators: ``whitted`` multiplies a refracted ray's weight by
     exp(−a·t) over the distance t to its next hit; under ``path`` the scene
     gives the shape an absorbing interior medium of σ_t = a. (Default: 0)
 * - fresnel
   - |bool|
   - If true, the delta lobes follow the exact dielectric Fresnel equations
     for ``ior``: reflection (1 − kd − ks − kdt)·F, transmission
     (1 − kd − ks − kdt)·(1 − F); ``kr`` and ``kt`` are then ignored (glass, water).
     (Default: false)
 * - color
   - |spectrum| or |texture|
   - Base colour C (linear RGB), e.g. a ``bitmap`` with a ``to_uv`` scale
     for repeat factors. (Default: 0.5)
 * - bump
   - |texture|
   - Optional height map (a scalar texture, e.g. ``bitmap`` with
     ``raw=true``) that perturbs the shading frame like stock ``bumpmap``.
 * - bump_scale
   - |float|
   - Height-map scale in uv units (as stock ``bumpmap``'s ``scale``).
     (Default: 1)

The model of Whitted (1980) and of the original program, made a proper BSDF:

* Lambert: kd·C/π (two-sided: a thin sail shades on both faces);
* Lambert transmission: kdt·C/π for ω_o on the other side of the surface from
  ω_i (a translucent sheet: cloth), sampled cosine-weighted on that side;
* normalised Phong (Lafortune & Willems 1994): ks·(p+2)/(2π)·cos^p α, α the
  angle between ω_o and the mirror direction of ω_i; sampled exactly from
  (p+1)/(2π)·cos^p α, directions below the surface are rejected;
* delta reflection with weight kr, delta transmission with weight kt (straight
  through for ior = 1, refracted by Snell's law otherwise; under total internal
  reflection kt is added to the reflection). Transmitted radiance is scaled by
  η_ti² in radiance mode, as stock ``dielectric`` does.

Energy: kd + ks + kr + kt + kdt ≤ 1 is required (a ``ValueError`` names the
parameter otherwise), so the albedo never exceeds 1. Lobes are sampled with
probabilities proportional to their weights.

The material answers every attribute of :mod:`oceanboat.plugins.attributes`
for the ``whitted`` integrator (``normal`` is the bumped world-space shading
normal, on the side of the geometric normal; with ``fresnel`` true, ``kt``
reports 1 − kd − ks − kdt, the surface's shadow transparency).

Out-of-range values raise ``ValueError`` naming ``whitted_material.<name>``, as
every oceanboat plugin does; ``mi.load_dict`` re-raises it as a
``RuntimeError`` with that text, so scene code validates first
(:func:`oceanboat.boat.materials.check_material`, which names the scene key).

.. tabs::

    .. code-tab:: python

        'type': 'whitted_material',
        'kd': 0.6, 'ks': 0.2, 'phong_exponent': 40, 'kr': 0.1,
        'color': {'type': 'rgb', 'value': [0.8, 0.1, 0.1]}
"""

from __future__ import annotations

import drjit as dr
import mitsuba as mi

from .attribute_bsdf import AttributeBSDF

#: Allowed ranges of the scalar parameters (inclusive); the scene model checks the same.
RANGES = {"ka": (0.0, 1.0), "kd": (0.0, 1.0), "ks": (0.0, 1.0), "phong_exponent": (0.0, 10000.0),
          "kr": (0.0, 1.0), "kt": (0.0, 1.0), "kdt": (0.0, 1.0), "ior": (1.0, 3.0),
          "attenuation": (0.0, 1000.0)}
DEFAULTS = {"ka": 0.1, "kd": 0.6, "ks": 0.2, "phong_exponent": 40.0, "kr": 0.0, "kt": 0.0,
            "kdt": 0.0, "ior": 1.0, "attenuation": 0.0}
#: Slack on kd + ks + kr + kt + kdt ≤ 1, so that values written with a few decimals pass.
ENERGY_TOLERANCE = 1e-6


def _reflect_local(w):
    return mi.Vector3f(-w.x, -w.y, w.z)


class WhittedMaterial(AttributeBSDF):
    """The ``whitted_material`` BSDF (see the module docstring)."""

    def __init__(self, props):
        super().__init__(props)
        values = {}
        for name, default in DEFAULTS.items():
            value = float(props.get(name, default))
            low, high = RANGES[name]
            if not (low <= value <= high):  # also rejects NaN
                raise ValueError(f"whitted_material.{name} = {value}: allowed {low} to {high}")
            values[name] = value
        self.m_fresnel_mode = bool(props.get("fresnel", False))
        total = values["kd"] + values["ks"] + values["kr"] + values["kt"] + values["kdt"]
        if not self.m_fresnel_mode and total > 1.0 + ENERGY_TOLERANCE:
            raise ValueError(f"whitted_material.kd = {values['kd']}: kd + ks + kr + kt + kdt = "
                             f"{round(total, 6)}, allowed up to 1")
        smooth_total = values["kd"] + values["ks"] + values["kdt"]
        if self.m_fresnel_mode and smooth_total > 1.0 + ENERGY_TOLERANCE:
            raise ValueError(f"whitted_material.kd = {values['kd']}: kd + ks + kdt = "
                             f"{round(smooth_total, 6)}, allowed up to 1")
        self.m_ka = mi.Float(values["ka"])
        self.m_kd = mi.Float(values["kd"])
        self.m_ks = mi.Float(values["ks"])
        self.m_p = mi.Float(values["phong_exponent"])
        self.m_kr = mi.Float(values["kr"])
        self.m_kt = mi.Float(values["kt"])
        self.m_kdt = mi.Float(values["kdt"])
        self.m_ior = mi.Float(values["ior"])
        self.m_attenuation = mi.Float(values["attenuation"])
        self.m_color = props.get_texture("color", 0.5)
        self.m_bump = props.get_texture("bump") if "bump" in props else None
        self.m_bump_scale = mi.Float(float(props.get("bump_scale", 1.0)))
        self._make_opaque()

        sides = mi.BSDFFlags.FrontSide | mi.BSDFFlags.BackSide
        self.m_components = [mi.BSDFFlags.DiffuseReflection | sides,
                             mi.BSDFFlags.GlossyReflection | sides,
                             mi.BSDFFlags.DeltaReflection | sides,
                             mi.BSDFFlags.DeltaTransmission | sides | mi.BSDFFlags.NonSymmetric,
                             mi.BSDFFlags.DiffuseTransmission | sides]
        self._set_flags()

    # -- parameters --------------------------------------------------------

    def _set_flags(self):
        """The BSDF's flags: every component's, but the diffuse transmission only where
        kdt > 0, so that an integrator can tell a translucent sheet from an opaque surface
        (``hazy_path`` aims bounces at the sun's glitter behind the first only)."""
        flags = mi.BSDFFlags.Empty
        for index, component in enumerate(self.m_components):
            if index != 4 or float(self.m_kdt[0]) > 0.0:
                flags |= component
        self.m_flags = flags

    def _make_opaque(self):
        # Opaque scalars are kernel inputs, not literals: editing them does not recompile.
        dr.make_opaque(self.m_ka, self.m_kd, self.m_ks, self.m_p, self.m_kr, self.m_kt,
                       self.m_kdt, self.m_ior, self.m_attenuation, self.m_bump_scale)

    def traverse(self, cb):
        flags = mi.ParamFlags.NonDifferentiable
        for name in ("ka", "kd", "ks", "kr", "kt", "kdt", "ior", "attenuation", "bump_scale"):
            cb.put(name, getattr(self, "m_" + name), flags)
        cb.put("phong_exponent", self.m_p, flags)
        cb.put("color", self.m_color, mi.ParamFlags.Differentiable)
        if self.m_bump is not None:
            cb.put("bump", self.m_bump, flags)

    def parameters_changed(self, keys=None):
        self._make_opaque()
        self._set_flags()

    def to_string(self):
        return (f"WhittedMaterial[ka={self.m_ka}, kd={self.m_kd}, ks={self.m_ks}, "
                f"phong_exponent={self.m_p}, kr={self.m_kr}, kt={self.m_kt}, kdt={self.m_kdt}, ior={self.m_ior}, "
                f"attenuation={self.m_attenuation}, fresnel={self.m_fresnel_mode}, "
                f"color={self.m_color}, bump={self.m_bump}]")

    # -- shared maths ------------------------------------------------------

    def _delta_weights(self, cos_i):
        """Weights of the delta reflection and transmission lobes at ``cos_i``.

        Returns (w_r, w_t, cos_theta_t, eta_ti); w_t excludes the η² factor.
        """
        f, cos_t, _, eta_ti = mi.fresnel(cos_i, self.m_ior)
        if self.m_fresnel_mode:
            s = dr.maximum(1.0 - self.m_kd - self.m_ks - self.m_kdt, 0.0)
            return s * f, s * (1.0 - f), cos_t, eta_ti
        tir = f >= 1.0
        w_r = self.m_kr + dr.select(tir, self.m_kt, 0.0)
        w_t = dr.select(tir, 0.0, self.m_kt)
        return w_r, w_t, cos_t, eta_ti

    def _probabilities(self, ctx, cos_i):
        """Lobe selection probabilities (diffuse, phong, diffuse transmission, reflect,
        transmit) and delta data."""
        w_r, w_t, cos_t, eta_ti = self._delta_weights(cos_i)
        p_d = self.m_kd if ctx.is_enabled(mi.BSDFFlags.DiffuseReflection, 0) else mi.Float(0)
        p_s = self.m_ks if ctx.is_enabled(mi.BSDFFlags.GlossyReflection, 1) else mi.Float(0)
        p_r = w_r if ctx.is_enabled(mi.BSDFFlags.DeltaReflection, 2) else mi.Float(0)
        p_t = w_t if ctx.is_enabled(mi.BSDFFlags.DeltaTransmission, 3) else mi.Float(0)
        p_dt = self.m_kdt if ctx.is_enabled(mi.BSDFFlags.DiffuseTransmission, 4) else mi.Float(0)
        total = p_d + p_s + p_dt + p_r + p_t
        inv = dr.select(total > 0, dr.rcp(total), 0.0)
        return (p_d * inv, p_s * inv, p_dt * inv, p_r * inv, p_t * inv, w_r, w_t, cos_t,
                eta_ti)

    def _smooth_eval_pdf(self, si, wi, wo, p_d, p_s, p_dt, active, ctx=None):
        """Value (f·|cos θ_o|) and pdf of the diffuse + Phong lobes (two-sided) and of the
        diffuse transmission (ω_o on the other side)."""
        same_side = active & (wi.z * wo.z > 0)
        other_side = active & (wi.z * wo.z < 0)
        flip = dr.select(wi.z < 0, -1.0, 1.0)
        wi_u = mi.Vector3f(wi.x, wi.y, wi.z * flip)
        wo_u = mi.Vector3f(wo.x, wo.y, wo.z * flip)
        cos_o = wo_u.z
        cos_a = dr.maximum(dr.dot(_reflect_local(wi_u), wo_u), 0.0)
        # select: 0^0 would be NaN in Dr.Jit's exp2/log2 power
        lobe = dr.select(cos_a > 0, dr.power(cos_a, self.m_p), 0.0)
        color = self.m_color.eval(si, same_side | other_side)
        kd, ks, kdt = self.m_kd, self.m_ks, self.m_kdt
        if ctx is not None:  # a context may select lobes (component index or flags)
            kd = kd if ctx.is_enabled(mi.BSDFFlags.DiffuseReflection, 0) else mi.Float(0)
            ks = ks if ctx.is_enabled(mi.BSDFFlags.GlossyReflection, 1) else mi.Float(0)
            kdt = kdt if ctx.is_enabled(mi.BSDFFlags.DiffuseTransmission, 4) else mi.Float(0)
        value = (kd * dr.inv_pi * color
                 + ks * (self.m_p + 2.0) * (0.5 * dr.inv_pi) * lobe) * cos_o
        pdf = (p_d * dr.inv_pi * cos_o
               + p_s * (self.m_p + 1.0) * (0.5 * dr.inv_pi) * lobe)
        cos_through = -cos_o  # > 0 on the other side
        value_t = kdt * dr.inv_pi * color * cos_through
        pdf_t = p_dt * dr.inv_pi * cos_through
        return (dr.select(same_side, value, dr.select(other_side, value_t, 0.0)),
                dr.select(same_side, pdf, dr.select(other_side, pdf_t, 0.0)))

    # -- bump mapping (as stock bumpmap: the BSDF works in a perturbed frame) --

    def _bump_frame(self, si, active):
        grad = self.m_bump.eval_1_grad(si, active) * self.m_bump_scale
        n0 = si.sh_frame.n
        dp_du = dr.fma(n0, grad.x - dr.dot(n0, si.dp_du), si.dp_du)
        dp_dv = dr.fma(n0, grad.y - dr.dot(n0, si.dp_dv), si.dp_dv)
        n = dr.normalize(dr.cross(dp_du, dp_dv))
        n = dr.select(dr.dot(n, si.n) < 0, -n, n)
        # Degenerate uv parametrisations (zero dp_du) fall back to the unperturbed frame.
        ok = dr.all(dr.isfinite(n)) & (dr.squared_norm(dp_du) > 0)
        n = dr.select(ok, n, n0)
        s = dr.normalize(dr.fma(-n, dr.dot(n, si.dp_du), si.dp_du))
        frame = mi.Frame3f(n)
        frame_s = mi.Frame3f(s, dr.cross(n, s), n)
        ok_s = ok & dr.all(dr.isfinite(s))
        frame.s = dr.select(ok_s, frame_s.s, frame.s)
        frame.t = dr.select(ok_s, frame_s.t, frame.t)
        return frame

    def _to_bumped(self, si, frame, w):
        return frame.to_local(si.sh_frame.to_world(w))

    def _from_bumped(self, si, frame, w):
        return si.sh_frame.to_local(frame.to_world(w))

    # -- BSDF interface ------------------------------------------------------

    def sample(self, ctx, si, sample1, sample2, active=True):
        wi = si.wi
        if self.m_bump is not None:
            frame = self._bump_frame(si, active)
            wi = self._to_bumped(si, frame, wi)
        p_d, p_s, p_dt, p_r, p_t, w_r, w_t, cos_t, eta_ti = self._probabilities(ctx, wi.z)
        flip = dr.select(wi.z < 0, -1.0, 1.0)
        wi_u = mi.Vector3f(wi.x, wi.y, wi.z * flip)

        pick_d = sample1 < p_d
        pick_s = ~pick_d & (sample1 < p_d + p_s)
        pick_dt = ~pick_d & ~pick_s & (sample1 < p_d + p_s + p_dt)
        pick_r = ~pick_d & ~pick_s & ~pick_dt & (sample1 < p_d + p_s + p_dt + p_r)
        pick_t = ~pick_d & ~pick_s & ~pick_dt & ~pick_r & (p_t > 0)

        # Diffuse: cosine-weighted; Phong: cos^p around the mirror direction.
        wo_d = mi.warp.square_to_cosine_hemisphere(sample2)
        cos_a = dr.select(sample2.x > 0, dr.power(sample2.x, dr.rcp(self.m_p + 1.0)), 0.0)
        sin_a = dr.safe_sqrt(1.0 - cos_a * cos_a)
        phi = dr.two_pi * sample2.y
        sp, cp = dr.sincos(phi)
        wo_s = mi.Frame3f(_reflect_local(wi_u)).to_world(
            mi.Vector3f(sin_a * cp, sin_a * sp, cos_a))
        wo_u = dr.select(pick_d | pick_dt, wo_d, wo_s)
        # The diffuse transmission leaves on the other side of the sheet.
        wo_smooth = mi.Vector3f(wo_u.x, wo_u.y, wo_u.z * dr.select(pick_dt, -flip, flip))

        wo_r = _reflect_local(wi)
        wo_t = mi.refract(wi, cos_t, eta_ti)

        bs = dr.zeros(mi.BSDFSample3f)
        smooth = pick_d | pick_s | pick_dt
        bs.wo = dr.select(smooth, wo_smooth, dr.select(pick_r, wo_r, wo_t))
        value, pdf = self._smooth_eval_pdf(si, wi, wo_smooth, p_d, p_s, p_dt, active & smooth,
                                           ctx)
        radiance = ctx.mode == mi.TransportMode.Radiance
        factor_t = dr.square(eta_ti) if radiance else mi.Float(1.0)
        bs.pdf = dr.select(smooth, pdf, dr.select(pick_r, p_r, p_t))
        bs.eta = dr.select(pick_t, dr.rcp(eta_ti), 1.0)
        bs.sampled_component = dr.select(pick_d, 0, dr.select(pick_s, 1, dr.select(
            pick_dt, 4, dr.select(pick_r, 2, 3))))
        bs.sampled_type = dr.select(
            pick_d, mi.UInt32(+mi.BSDFFlags.DiffuseReflection),
            dr.select(pick_s, mi.UInt32(+mi.BSDFFlags.GlossyReflection),
                      dr.select(pick_dt, mi.UInt32(+mi.BSDFFlags.DiffuseTransmission),
                                dr.select(pick_r, mi.UInt32(+mi.BSDFFlags.DeltaReflection),
                                          mi.UInt32(+mi.BSDFFlags.DeltaTransmission)))))
        weight_smooth = dr.select(pdf > 0, value / pdf, 0.0)
        weight_r = dr.select(p_r > 0, w_r / p_r, 0.0)
        weight_t = dr.select(p_t > 0, w_t * factor_t / p_t, 0.0)
        weight = dr.select(smooth, weight_smooth,
                           mi.Color3f(dr.select(pick_r, weight_r, weight_t)))
        valid = active & (pick_d | pick_s | pick_dt | pick_r | pick_t) & (bs.pdf > 0)
        if self.m_bump is not None:
            wo_world_local = self._from_bumped(si, frame, bs.wo)
            # Reject samples whose side differs between the two frames (as stock bumpmap).
            valid &= (wo_world_local.z * bs.wo.z > 0) & (si.wi.z * wi.z > 0)
            bs.wo = wo_world_local
        bs.pdf = dr.select(valid, bs.pdf, 0.0)
        return bs, dr.select(valid, weight, 0.0)

    def _eval_pdf(self, ctx, si, wo, active):
        wi = si.wi
        valid = mi.Bool(active)
        if self.m_bump is not None:
            frame = self._bump_frame(si, active)
            wi_b = self._to_bumped(si, frame, wi)
            wo_b = self._to_bumped(si, frame, wo)
            valid &= (wi_b.z * wi.z > 0) & (wo_b.z * wo.z > 0)
            wi, wo = wi_b, wo_b
        p_d, p_s, p_dt, _, _, _, _, _, _ = self._probabilities(ctx, wi.z)
        return self._smooth_eval_pdf(si, wi, wo, p_d, p_s, p_dt, valid, ctx)

    def eval_pdf(self, ctx, si, wo, active=True):
        return self._eval_pdf(ctx, si, wo, active)

    def eval_diffuse_reflectance(self, si, active=True):
        return self.m_color.eval(si, active) * self.m_kd

    # -- attributes for the Whitted integrator ------------------------------

    def eval_attribute_1(self, name, si, active=True):
        if name == "phong_exponent":
            return mi.Float(self.m_p)
        if name == "fresnel":
            return mi.Float(1.0 if self.m_fresnel_mode else 0.0)
        if name == "kt" and self.m_fresnel_mode:
            # Shadow transparency of a Fresnel surface: its transmitted share at normal
            # incidence is about this (Whitted's straight-through shadows, no caustics).
            return mi.Float(dr.maximum(1.0 - self.m_kd - self.m_ks - self.m_kdt, 0.0))
        if name in ("ka", "kd", "ks", "kr", "kt", "kdt", "ior", "attenuation"):
            return mi.Float(getattr(self, "m_" + name))
        if name == "color":
            return dr.mean(self.m_color.eval(si, active))
        return mi.Float(0.0)

    def eval_attribute_3(self, name, si, active=True):
        def normal():
            return self._bump_frame(si, active).n if self.m_bump is not None else si.sh_frame.n

        return self.surface_attribute_3(name, si, active, lambda: self.m_color.eval(si, active), normal)



def register() -> None:
    """Register ``whitted_material`` for the current Mitsuba variant."""
    mi.register_bsdf("whitted_material", lambda props: WhittedMaterial(props))
