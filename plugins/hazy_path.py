"""The ``hazy_path`` integrator: Mitsuba's path tracer with Koschmieder's aerial perspective.

.. _integrator-hazy_path:

Path tracer with aerial perspective (:monosp:`hazy_path`)
---------------------------------------------------------

.. pluginparameters::

 * - max_depth
   - |int|
   - Longest path depth (−1: unbounded; 1: emitters only). (Default: 6)
 * - rr_depth
   - |int|
   - Depth at which Russian roulette starts. (Default: 5)
 * - hide_emitters
   - |bool|
   - Hide directly visible emitters. (Default: false)
 * - extinction
   - |float|
   - Koschmieder extinction coefficient β = 3.912 / V (m⁻¹). Every path
     segment that ends on a surface other than an emitter carries
     T = exp(−β t) of the radiance from that surface and adds (1 − T)·L_h,
     L_h the environment at the horizon in the segment's azimuth
     (:func:`oceanboat.plugins.airlight.horizon_radiance`), exactly as
     ``whitted`` does. Segments that escape or end on an emitter (the sun
     sphere) and shadow rays are not attenuated: the sky and the sun's
     irradiance already hold the air above. 0: off. (Default: 0)
 * - shadow_threshold
   - |float|
   - Russian roulette on the next-event shadow rays, as ``whitted``'s: an
     emitter sample whose unshadowed contribution to the pixel c (largest RGB
     component of β·w·f, kW m⁻² sr⁻¹) is below this value traces its shadow ray
     with probability c / threshold and counts c divided by it if traced
     (unbiased). 0 traces every one, as ``path.cpp``. oceanboat's scenes pass
     0.1 × the radiance of a white plane under their sun and sky
     (:func:`oceanboat.sky.lighting.shadow_threshold`).
     (Default: 0.005)

**Absorbing interiors.** A shape with a ``homogeneous`` interior medium of
albedo 0 (oceanboat's boat materials with ``attenuation`` > 0, the original's
attenuation coefficient) absorbs: a path segment inside it carries
exp(−σ_t·t). The medium is entered and left by BSDF transmission, as in
``volpath`` (``si.target_medium``); scattering media are not supported (their
albedo is ignored) — oceanboat makes only absorbing ones. The integrator
tracks media when a top-level shape has one, or when ``absorbing`` (|bool|,
default false) is set (media inside instanced shapegroups).

**Footprint after a diffuse bounce.** A path that left a diffuse surface (a
sail, a hull) carries the width of the cone it stands for, ``DIFFUSE_SPREAD``
(1 rad) times the distance since that bounce, and hands it to the BSDF at each
later hit as ``si.duv_dx`` = (width, 0) [m] (a hit's uv partials are otherwise
0: no differentials are traced). The spectral sea filters its normal map to
that footprint as it does to a camera pixel's (its unresolved slopes go to
the roughness, Cox & Munk's total kept), so a sail lit by the sun's glitter
gathers it from a smoother sea: fewer fireflies (on the default scene's sails,
0.43 → 0.30 % of the pixels at 64 spp), not none — the glitter's light on a
sail is a caustic. Other BSDFs ignore it.

**Bounces aimed at the glitter.** The sun mirrored in the sea lights whatever
stands on it — the sails, the hull — from below; a bounce drawn from a sail's
Lambert lobe rarely meets that small bright patch, and the few that do carried
most of its light (on the default scene's sails 0.1 % of the samples held 8 % of
the energy: the fireflies). So where the scene has a sun sphere (id ``sun``) and
a spectral sea (id ``water``, whose BSDF carries Cox & Munk's ``sigma_u2``,
``sigma_c2`` and ``wind_angle``), a share q = ``GLITTER_SHARE`` (0.25) of the
bounces off any smooth surface above the sea level is aimed at it instead: a
facet normal h is drawn from the sea's slopes (Beckmann, α = √(2σ²) along and
across the wind, around the vertical) and the bounce goes along
d = s − 2(h·s)h (s the sun's direction), toward the sea point whose facet
mirrors the sun back up along −d; its solid-angle pdf is
D(h)·cos θ_h / (4 |s·h|). Both techniques are one mixture, weighted by the
balance heuristic: a smooth sample's weight is f·cos θ / ((1 − q)·pdf_BSDF +
q·pdf_glitter), a delta one's its BSDF weight / (1 − q), and next-event
estimation weighs its emitter sample against the same mixture pdf. Unbiased
(``tests/plugins/test_hazy_path.py``: a wall lit by a rough mirror's glitter,
the same mean within 0.3–0.7 standard errors at 131 072 samples, a tenth of the
variance; ``tests/test_atmosphere.py``: the default scene equals stock ``path``'s
within its seed-to-seed noise). On the default scene's boat at 480×270×32 spp
no pixel is brighter than three times the boat's median any more (128 of its 9680
were), the brightest 3× instead of 12×; the render costs 3–6 % more.

Off a surface that lets no light through (no diffuse or glossy transmission in its
flags: a hull, ``whitted_material`` with kdt = 0) the glitter may lie behind it, and
then every aimed bounce goes into the surface and ends its path (a quarter of the
seed boat's paths ended so at its first vertex). There q tapers with the cosine c
between the glitter's centre (the sun mirrored by a level sea) and the normal on the
side of ω_i: q = ``GLITTER_SHARE``·clamp((c + m) / 2m, 0, 1), m = ``GLITTER_TAPER``
(0.5); q is a function of the point, so the mixture stays unbiased. On the default
scene at 480×270×16 (8 seeds) the seed boat's relative per-pixel noise went from 0.199
to 0.152 on its sail and from 0.256 to 0.222 on its hull, the sloop's opaque parts from
0.239 to 0.204 (its translucent sails are unchanged), the means within 1 %.

With ``extinction = 0`` and ``shadow_threshold = 0`` (and no spectral sea, or ``GLITTER_SHARE``
0) it is Mitsuba's ``path`` (``src/integrators/path.cpp``) step by step — next-event
estimation for smooth BSDFs, multiple importance sampling against BSDF sampling (power heuristic), Russian roulette on
max(β)·η² capped at 0.95 from ``rr_depth`` on — written in Python after
Mitsuba's own ``prb.py`` (primal part); tests check that the two render the
same picture within noise. Stock ``path`` cannot apply a per-segment blend
toward a direction-dependent horizon radiance (a homogeneous ``medium`` would
need a phase function and the sun's in-scattering, and in a scene with an
unbounded sea no medium boundary), hence this plugin.

.. tabs::

    .. code-tab:: python

        'type': 'hazy_path',
        'max_depth': 6,
        'extinction': 3.912 / 25e3,   # 25 km visibility

Reference: H. Koschmieder, "Theorie der horizontalen Sichtweite", Beiträge zur
Physik der freien Atmosphäre 12, 1924.
"""

from __future__ import annotations

import drjit as dr
import mitsuba as mi

from .airlight import horizon_radiance
from .rough_water import wind_frame
from .scene_reads import sea_shapes

#: Angular width [rad] of the cone a path stands for after a diffuse bounce (a Lambert
#: lobe's half-power width is ±60°): the footprint per metre travelled since.
DIFFUSE_SPREAD = 1.0
#: Share q of the bounces off a smooth surface above the sea (a sail, a hull) that are aimed
#: at the sun's glitter instead of drawn from the BSDF (see the module docstring).
GLITTER_SHARE = 0.25
#: Where a surface lets no light through, the share tapers with the cosine c between the
#: glitter's centre and the surface's normal on the side of ω_i: q = GLITTER_SHARE·w,
#: w = clamp((c + m) / 2m, 0, 1) with m = GLITTER_TAPER (0.5, ±30°: about the spread of the
#: aimed directions), so that the bounces aimed into the surface, which end their paths, go
#: to the BSDF instead where the glitter lies behind it.
GLITTER_TAPER = 0.5


def glitter_proposal(scene):
    """(the sun's centre, Beckmann α along and across the wind, the wind's angle) for aiming
    bounces at the sun's glitter, or None: no sun sphere, or no spectral sea (its Cox–Munk
    ``sigma_u2``, ``sigma_c2`` and ``wind_angle``), or :data:`GLITTER_SHARE` 0."""
    if GLITTER_SHARE <= 0.0:
        return None
    suns = [s for s in scene.shapes() if s.id() == "sun" and s.is_emitter()]
    seas = [s.bsdf() for s in scene.shapes() if s.id() == "water"]
    if not suns or not seas or not all(hasattr(b, "sigma_u2") for b in seas):
        return None
    sea = seas[0]
    centre = mi.Point3f(suns[0].bbox().center())
    alpha_u, alpha_v = dr.sqrt(2.0 * sea.sigma_u2), dr.sqrt(2.0 * sea.sigma_c2)
    dr.make_opaque(centre, alpha_u, alpha_v)
    return centre, alpha_u, alpha_v, mi.Float(sea.wind_angle)


def _glitter_pdf(proposal, sun, eligible, d):
    """Solid-angle pdf of the world direction ``d`` (toward the sea) under the glitter proposal
    from points whose sun direction is ``sun``: the facet h = normalize(sun − d) that mirrors the
    sun into −d, drawn from the Beckmann slopes, D(h)·cos θ_h / (4 |sun·h|); 0 for ``d`` not
    below the horizontal, and off the ``eligible`` lanes."""
    _, alpha_u, alpha_v, wind_angle = proposal
    frame = wind_frame(mi.Vector3f(0.0, 1.0, 0.0), wind_angle)
    h = dr.normalize(sun - d)
    h_local = frame.to_local(h)
    distr = mi.MicrofacetDistribution(mi.MicrofacetType.Beckmann, alpha_u, alpha_v, False)
    pdf = distr.eval(h_local) * h_local.z / (4.0 * dr.abs(dr.dot(sun, h)))
    ok = eligible & (d.y < 0.0) & (h_local.z > 0.0) & (dr.dot(sun, h) > 0.0)
    return dr.select(ok & dr.isfinite(pdf), pdf, 0.0)


def _absorbed(medium, si, β, active):
    """β after the segment to ``si`` inside ``medium`` (purely absorbing: exp(−σ_t·t)); as is outside."""
    inside = active & (medium != None)  # noqa: E711 (pointer comparison, per lane)
    mei = dr.zeros(mi.MediumInteraction3f)
    mei.p = si.p  # a homogeneous medium's σ_t is the same everywhere
    sigma_t = mi.Spectrum(medium.get_majorant(mei, inside))
    # exp(−σ_t·∞) = 0 for a ray that escapes from inside; no 0·∞ outside.
    return dr.select(inside & (sigma_t > 0), β * dr.exp(-sigma_t * si.t), β)


def _coherent(depth, prev_si, seas):
    """Whether a ray asks for Embree's coherent packet traversal: the camera rays and the
    bounces off the sea, a near mirror; the others (diffuse) do not: all coherent cost 15 %
    more. (A packet, one pixel's samples, traverses coherently if all its lanes ask.)"""
    coherent = depth == 0
    for sea in seas:
        coherent |= prev_si.shape == sea
    return coherent


def _mis_weight(pdf_a, pdf_b):
    """Power heuristic (β = 2), as Mitsuba's ``mis_weight``; 0 where both are 0."""
    a2 = dr.square(pdf_a)
    return dr.detach(dr.select(pdf_a > 0, a2 / dr.fma(pdf_b, pdf_b, a2), 0.0))


class HazyPathIntegrator(mi.SamplingIntegrator):
    """The ``hazy_path`` integrator (see the module docstring)."""

    def __init__(self, props):
        super().__init__(props)
        max_depth = int(props.get("max_depth", 6))
        if max_depth < -1:
            raise ValueError(f"hazy_path: max_depth = {max_depth}: allowed −1 or more")
        # -1 means unbounded, as in path.cpp.
        self.max_depth = max_depth if max_depth >= 0 else 2**31 - 1
        self.rr_depth = int(props.get("rr_depth", 5))
        self.hide_emitters = bool(props.get("hide_emitters", False))
        self.extinction = float(props.get("extinction", 0.0))
        # Track absorbing media even where no top-level shape has one (a fleet's shapegroups).
        self.absorbing = bool(props.get("absorbing", False))
        self.shadow_threshold = float(props.get("shadow_threshold", 0.005))
        if not self.shadow_threshold >= 0.0:
            raise ValueError(f"hazy_path: shadow_threshold = {self.shadow_threshold}: must be ≥ 0")
        # Opaque, so that a new sky (an animation's sunset) reuses the compiled kernels.
        self.m_shadow_threshold = mi.Float(self.shadow_threshold)
        dr.make_opaque(self.m_shadow_threshold)
        if not self.extinction >= 0.0:
            raise ValueError(f"hazy_path: extinction = {self.extinction}: must be ≥ 0")
        # Opaque, so that a new visibility (Renderer.update) reuses the compiled kernels.
        self.m_extinction = mi.Float(self.extinction)
        dr.make_opaque(self.m_extinction)

    def traverse(self, cb):
        cb.put("extinction", self.m_extinction, mi.ParamFlags.NonDifferentiable)
        cb.put("shadow_threshold", self.m_shadow_threshold, mi.ParamFlags.NonDifferentiable)

    def parameters_changed(self, keys=None):
        dr.make_opaque(self.m_extinction)
        self.extinction = float(self.m_extinction[0])
        dr.make_opaque(self.m_shadow_threshold)
        self.shadow_threshold = float(self.m_shadow_threshold[0])

    def aov_names(self):
        return []

    def to_string(self):
        return (f"HazyPathIntegrator[max_depth={self.max_depth}, rr_depth={self.rr_depth}, "
                f"extinction={self.extinction}, shadow_threshold={self.shadow_threshold}]")

    def _next_event(self, scene, sampler, si, bsdf, bsdf_ctx, β, active_next, glitter=None):
        """The emitter sample's MIS-weighted radiance at ``si``, and the BSDF sample.

        Returns (β·mis·f·w where the shadow ray is clear, 0 elsewhere; the BSDF sample;
        its weight). Below ``shadow_threshold`` the shadow ray is Russian-rouletted.
        ``glitter``: (proposal, sun direction, share q per lane) where the next bounce is drawn
        from the mixture of the BSDF and the glitter proposal (:meth:`_aim_at_glitter`): the
        emitter sample's MIS weight is then taken against the mixture's pdf.
        """
        active_em = active_next & mi.has_flag(bsdf.flags(), mi.BSDFFlags.Smooth)
        # Visibility is tested below, after the value is known (the shadow roulette).
        ds, em_weight = scene.sample_emitter_direction(si, sampler.next_2d(), False, active_em)
        active_em &= ds.pdf != 0.0
        wo = si.to_local(ds.d)
        # One call for the emitter sample's value and the BSDF sample (as path.cpp):
        # a BSDF that shades from costly lookups does them once.
        bsdf_value_em, bsdf_pdf_em, bs, bsdf_weight = bsdf.eval_pdf_sample(
            bsdf_ctx, si, wo, sampler.next_1d(), sampler.next_2d(), active_next)
        if glitter is not None:
            proposal, sun, share = glitter
            eligible = share > 0.0
            mixed = ((1.0 - share) * bsdf_pdf_em
                     + share * _glitter_pdf(proposal, sun, eligible, ds.d))
            bsdf_pdf_em = dr.select(eligible, mixed, bsdf_pdf_em)
        mis_em = dr.select(ds.delta, 1.0, _mis_weight(ds.pdf, bsdf_pdf_em))
        contribution = β * mis_em * bsdf_value_em * em_weight
        active_em &= dr.max(contribution) > 0.0
        if self.shadow_threshold > 0.0:
            keep = dr.minimum(dr.max(contribution) / self.m_shadow_threshold, 1.0)
            active_em &= sampler.next_1d() < keep
            contribution /= dr.select(active_em, keep, 1.0)
        # A packet whose samples were all dropped skips the shadow ray.
        blocked = dr.if_stmt((si, ds, active_em), active_em,
                             lambda si, ds, on: scene.ray_test(si.spawn_ray_to(ds.p), on),
                             lambda si, ds, on: mi.Bool(False), label="hazy_path_shadow")
        return dr.select(active_em & ~blocked, contribution, 0.0), bs, bsdf_weight

    def _vertex(self, scene, sampler, si, bsdf, bsdf_ctx, β, active_next, seas, proposal):
        """Next-event estimation and the next bounce at ``si`` (:meth:`_next_event`), the bounce
        aimed at the glitter on the eligible lanes where there is a ``proposal``."""
        if proposal is None:
            return self._next_event(scene, sampler, si, bsdf, bsdf_ctx, β, active_next)
        sun, share = self._glitter_lanes(proposal, si, seas, bsdf, active_next)
        # Drawn outside the conditional below, on every live lane: a packet without eligible
        # lanes (the sea, the sky) branches over the proposal's work.
        u_choice, u_facet = sampler.next_1d(active_next), sampler.next_2d(active_next)
        direct, bs, bsdf_weight = self._next_event(scene, sampler, si, bsdf, bsdf_ctx, β,
                                                   active_next, (proposal, sun, share))
        bs, bsdf_weight = dr.if_stmt(
            (si, bsdf, sun, share, u_choice, u_facet, bs, bsdf_weight), share > 0.0,
            lambda *args: self._aim_at_glitter(proposal, bsdf_ctx, *args),
            lambda si, bsdf, sun, share, u_choice, u_facet, bs, weight: (mi.BSDFSample3f(bs),
                                                                        mi.Spectrum(weight)),
            label="hazy_path_glitter")
        return direct, bs, bsdf_weight

    @staticmethod
    def _glitter_lanes(proposal, si, seas, bsdf, active):
        """(the sun's direction from ``si``, the share q of the next bounce aimed at the glitter:
        :data:`GLITTER_SHARE` off a smooth BSDF that is not the sea's, above the sea's mean level,
        the sun up; tapered by :data:`GLITTER_TAPER` on surfaces without diffuse or glossy
        transmission; 0 elsewhere)."""
        sun = dr.normalize(proposal[0] - si.p)
        on_sea = mi.Bool(False)
        for sea in seas:
            on_sea |= si.shape == sea
        flags = bsdf.flags()
        eligible = (active & ~on_sea & (si.p.y > 0.0) & (sun.y > 0.0)
                    & mi.has_flag(flags, mi.BSDFFlags.Smooth))
        through = (mi.has_flag(flags, mi.BSDFFlags.DiffuseTransmission)
                   | mi.has_flag(flags, mi.BSDFFlags.GlossyTransmission))
        # The glitter's centre: the sun mirrored by a level sea.
        centre = mi.Vector3f(sun.x, -sun.y, sun.z)
        facing = dr.dot(centre, si.sh_frame.n) * dr.sign(mi.Frame3f.cos_theta(si.wi))
        taper = dr.clip((facing + GLITTER_TAPER) / (2.0 * GLITTER_TAPER), 0.0, 1.0)
        return sun, dr.select(eligible, GLITTER_SHARE * dr.select(through, 1.0, taper), 0.0)

    @staticmethod
    def _aim_at_glitter(proposal, bsdf_ctx, si, bsdf, sun, share, u_choice, u_facet, bs, bsdf_weight):
        """The next bounce drawn from the mixture (1 − q)·BSDF + q·glitter (q = ``share``, per lane)
        on the lanes where q > 0: a one-sample balance-heuristic MIS estimate, unbiased.

        The glitter proposal draws a facet normal h from the sea's Cox–Munk slopes (Beckmann,
        the spectral sea's total ``sigma_u2``, ``sigma_c2`` along and across the wind, around
        the vertical) and the direction d = sun − 2(h·sun)h toward the sea point whose facet
        mirrors the sun back along −d. A smooth BSDF sample's weight becomes f·cos / pdf_mix,
        a delta one's its weight / (1 − q). Returns the new (sample, weight).
        """
        _, alpha_u, alpha_v, wind_angle = proposal
        eligible = share > 0.0
        choose = eligible & (u_choice < share)
        frame = wind_frame(mi.Vector3f(0.0, 1.0, 0.0), wind_angle)
        distr = mi.MicrofacetDistribution(mi.MicrofacetType.Beckmann, alpha_u, alpha_v, False)
        h_local, _ = distr.sample(mi.Vector3f(0.0, 0.0, 1.0), u_facet)
        h = frame.to_world(h_local)
        d = sun - 2.0 * dr.dot(h, sun) * h
        wo_g = si.to_local(d)
        value_g, pdf_b_g = bsdf.eval_pdf(bsdf_ctx, si, wo_g, choose)
        pdf_g = _glitter_pdf(proposal, sun, eligible, d)
        mix_g = (1.0 - share) * pdf_b_g + share * pdf_g
        weight_g = dr.select(choose & (pdf_g > 0.0) & (mix_g > 0.0), value_g / mix_g, 0.0)

        delta = mi.has_flag(bs.sampled_type, mi.BSDFFlags.Delta)
        mix_b = ((1.0 - share) * bs.pdf
                 + share * _glitter_pdf(proposal, sun, eligible, si.to_world(bs.wo)))
        weight_b = dr.select(delta, bsdf_weight / (1.0 - share),
                             dr.select(mix_b > 0.0, bsdf_weight * bs.pdf / mix_b, 0.0))
        keep = eligible & ~choose
        result = mi.BSDFSample3f(bs)
        result.pdf = dr.select(keep & ~delta, mix_b, dr.select(choose, mix_g, bs.pdf))
        result.wo = dr.select(choose, wo_g, bs.wo)
        result.eta = dr.select(choose, 1.0, bs.eta)
        through = mi.Frame3f.cos_theta(wo_g) * mi.Frame3f.cos_theta(si.wi) < 0.0
        result.sampled_type = dr.select(
            choose, dr.select(through, mi.UInt32(+mi.BSDFFlags.DiffuseTransmission),
                              mi.UInt32(+mi.BSDFFlags.DiffuseReflection)), bs.sampled_type)
        result.sampled_component = dr.select(choose, mi.UInt32(0), bs.sampled_component)
        weight = dr.select(choose, weight_g, dr.select(keep, weight_b, bsdf_weight))
        return result, weight

    @dr.syntax
    def sample(self, scene, sampler, ray, medium=None, active=True):
        env = scene.environment()
        bsdf_ctx = mi.BSDFContext()

        ray = mi.Ray3f(ray)                      # current ray
        depth = mi.UInt32(0)                     # depth of the current vertex
        L = mi.Spectrum(0.0)                     # radiance accumulator
        β = mi.Spectrum(1.0)                     # path throughput weight
        η = mi.Float(1.0)                        # index of refraction along the path
        active = mi.Bool(active)                 # active SIMD lanes
        prev_si = dr.zeros(mi.SurfaceInteraction3f)
        prev_bsdf_pdf = mi.Float(1.0)            # pdf of the BSDF sample that made `ray`
        prev_bsdf_delta = mi.Bool(True)          # whether it was a delta lobe
        absorbing = self.absorbing or any(s.interior_medium() is not None for s in scene.shapes())
        medium = mi.MediumPtr(medium)            # the absorbing medium the ray is in
        spread = mi.Float(0.0)                   # cone width per metre (after a diffuse bounce)
        width = mi.Float(0.0)                    # cone width [m] at the ray's origin
        seas = sea_shapes(scene)
        proposal = glitter_proposal(scene)

        while dr.hint(active, max_iterations=self.max_depth, label="hazy_path"):
            si = scene.ray_intersect(ray, ray_flags=mi.RayFlags.All,
                                     coherent=_coherent(depth, prev_si, seas), active=active)
            if absorbing:
                β = _absorbed(medium, si, β, active)

            if self.extinction > 0.0:
                # Koschmieder per segment, on surfaces that are not emitters.
                hazy = active & si.is_valid() & (si.emitter(scene) == None)  # noqa: E711
                t_air = dr.exp(-self.m_extinction * si.t)
                L += dr.select(hazy, β * (1.0 - t_air) * horizon_radiance(env, si, ray.d, hazy),
                               0.0)
                β = dr.select(hazy, β * t_air, β)

            # Emitters hit by the BSDF sample (or the camera ray), MIS-weighted.
            ds = mi.DirectionSample3f(scene, si=si, ref=prev_si)
            show = active & (prev_bsdf_pdf > 0.0)
            if self.hide_emitters:
                show &= depth > 0
            em_pdf = scene.pdf_emitter_direction(prev_si, ds, active & ~prev_bsdf_delta)
            mis = _mis_weight(prev_bsdf_pdf, em_pdf)  # 1 after a delta lobe (em_pdf = 0)
            L += dr.select(show, β * mis * ds.emitter.eval(si, show), 0.0)

            active_next = active & (depth + 1 < self.max_depth) & si.is_valid()
            # The footprint the BSDF filters to (see the module docstring).
            width = dr.fma(spread, si.t, width)
            si.duv_dx = mi.Vector2f(dr.select(si.is_valid(), width, 0.0), 0.0)
            bsdf = si.bsdf(ray)

            # Next-event estimation, and the BSDF sample that continues the path.
            direct, bs, bsdf_weight = self._vertex(scene, sampler, si, bsdf, bsdf_ctx, β,
                                                   active_next, seas, proposal)
            L += direct
            ray = si.spawn_ray(si.to_world(bs.wo))
            if absorbing:
                crossed = active_next & mi.has_flag(bs.sampled_type, mi.BSDFFlags.Transmission)
                medium = dr.select(crossed, si.target_medium(ray.d), medium)
            η *= bs.eta
            β *= bsdf_weight
            diffuse = mi.has_flag(bs.sampled_type, mi.BSDFFlags.Diffuse)
            spread = dr.select(diffuse, DIFFUSE_SPREAD, spread)
            width = dr.select(diffuse, 0.0, width)
            prev_si = mi.SurfaceInteraction3f(si)
            prev_bsdf_pdf = bs.pdf
            prev_bsdf_delta = mi.has_flag(bs.sampled_type, mi.BSDFFlags.Delta)

            # Russian roulette (path.cpp counts the vertex first).
            depth[si.is_valid()] += 1
            β_max = dr.max(β)
            active_next &= β_max != 0.0
            rr_prob = dr.minimum(β_max * dr.square(η), 0.95)
            rr_active = depth >= self.rr_depth
            β = dr.select(rr_active, β * dr.rcp(rr_prob), β)
            rr_continue = sampler.next_1d() < rr_prob
            active_next &= ~rr_active | rr_continue
            active = active_next

        return L, mi.Bool(True), []


def register() -> None:
    """Register ``hazy_path`` for the current Mitsuba variant."""
    mi.register_integrator("hazy_path", lambda props: HazyPathIntegrator(props))
