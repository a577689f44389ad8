"""The ``whitted`` integrator: the original program's recursive ray tracer.

.. _integrator-whitted:

Whitted ray tracer (:monosp:`whitted`)
--------------------------------------

.. pluginparameters::

 * - max_depth
   - |int|
   - Maximum recursion depth of the reflection/refraction tree (0 = local
     shading of the primary hit only), 0–32. (Default: 6)
 * - weight_threshold
   - |float|
   - A child ray is not traced when the largest component of its accumulated
     weight falls below this value (Whitted's adaptive tree depth). (Default: 0.01)
 * - ambient
   - |color|
   - Ambient radiance I_a (linear RGB, kW m⁻² sr⁻¹), multiplied by ka·C at
     every hit; ignored in consistent mode. (Default: 0)
 * - consistent
   - |bool|
   - Physically consistent mode: no ambient term, Lambert kd·C/π, normalised
     Phong ks·(p+2)/(2π)·cos^p·cos θ_L, and children that change side of the
     geometric surface under a bumped normal are dropped (as stock ``bumpmap``
     does). The image then equals Mitsuba's ``path`` on scenes without
     diffuse interreflection. (Default: false)
 * - max_blockers
   - |int|
   - Number of transparent surfaces a shadow ray may pass through before it
     counts as blocked. (Default: 4)
 * - aovs
   - |bool|
   - Add the AOVs ``depth.Y`` (distance from the camera to the primary hit,
     m; 0 on the sky), ``normal.X/Y/Z`` (world-space shading normal after bump
     mapping, facing the camera), ``boat.Y`` (1 where the primary hit's
     shape, or the instance it belongs to, has an id starting with ``boat``) and ``slope_var.X/Z`` (the
     unresolved slope variance along and across the wind that the water hands
     to its roughness; 0 elsewhere) and ``foam.Y`` (the spectral sea's whitecap
     cover, 0–1). (Default: false)
 * - count_rays
   - |bool|
   - Add an AOV ``rays.Y``: the number of rays traced per sample (camera,
     shadow, reflected, refracted), for benchmarks. (Default: false)
 * - hide_emitters
   - |bool|
   - Hide directly visible emitters (sky and sun disc) from camera rays.
     (Default: false)
 * - deep_water
   - |bool|
   - Read the environment for a child refracted down into the sea (the shape
     ``water``), or a mirror child that the normal map tilted down into it,
     whose line misses every boat's bounding box, instead of tracing it: it
     could only escape (a quarter of the rays on the spectral sea). False
     traces every child, for tests. (Default: true)
 * - box_grid
   - |bool|
   - With ``deep_water``: test only the children near a boat (a grid of the sea
     plane around the boxes, :func:`~.scene_reads.near_a_box`) against the
     boats' boxes; the others miss them all. The same picture; false tests
     every such child, for tests. (Default: true)
 * - shadow_threshold
   - |float|
   - Russian roulette on shadow rays: a light sample whose unshadowed
     contribution c to the pixel (largest RGB component, kW m⁻² sr⁻¹: the
     ray's weight times the sample's value, as ``hazy_path``'s) is below this
     value traces its shadow ray with probability c / threshold and, if traced,
     counts c divided by that probability — unbiased, and it spares the shadow
     rays of the sea away from the sun's glitter, where the glint lobe gives
     almost nothing, and of the weak children (the boat seen in the water). 0
     traces every shadow ray (and draws no random number for it).
     oceanboat's scenes pass 0.1 × the radiance of a white plane
     under their sun and sky (:func:`oceanboat.sky.lighting.shadow_threshold`).
     (Default: 0.005)
 * - extinction
   - |float|
   - Aerial perspective: Koschmieder extinction coefficient β = 3.912 / V
     (m⁻¹, V the visibility). Every traced segment that ends on a surface
     becomes T·L + (1 − T)·L_h with T = exp(−β t), L_h the environment at the
     horizon in the segment's azimuth; camera, reflected and refracted rays
     alike. Rays that escape (the sky already holds its air) and shadow rays
     are not attenuated. 0 turns it off. (Default: 0)

At each hit, with N the bumped shading normal (read from the BSDF's
``normal`` attribute), V the direction to the eye, L_j the direction to
light j and R_j the mirror of L_j about N (Whitted 1980, SPEC §8):

    I = ka·I_a·C + Σ_j S_j·I_j·(kd·C·max(0, N·L_j) + ks·max(0, R_j·V)^p
                               + kdt·C·max(0, −N·L_j)) + kr·I_r + kt·I_t

(N turned toward the eye). The kdt term is a translucent sheet's diffuse
transmission (``whitted_material``'s ``kdt``: sailcloth): light j behind the
surface, its shadow ray leaving from the far side, lights the near side — a
backlit sail glows, and shows nothing of what is behind it.

The lights are the scene's emitters except the environment (the sky enters
through the ambient term and through escaped rays); each is sampled once per
hit with ``emitter.sample_direction``, so an area sun gives soft shadows like
``path``. I_j is that sample's irradiance estimate divided by π (the radiance
a white Lambert surface facing the light would have), so kd = 1 looks the same
in both modes. S_j multiplies the ``kt`` of every blocker along the shadow ray
(an opaque one gives 0); surfaces with kd = ks = 0 (mirrors, water) trace
no shadow rays. kr and kt are the BSDF's attributes, or, where its
``fresnel`` attribute is 1, s·F and s·(1 − F) with s = 1 − kd − ks − kdt, from the
exact dielectric Fresnel term for its ``ior`` (water); under total internal
reflection the transmitted energy goes to reflection. Transmitted radiance is
scaled by η_ti² as in stock ``dielectric``, so ``path`` agrees. **Absorption**
(the original's attenuation coefficient): a ray refracted into an object
(against its geometric normal) whose BSDF's ``attenuation`` attribute is a > 0
carries exp(−a·t) over the distance t to its next hit (0 if it escapes: the
object should be closed); reflections inside keep it, a refraction out ends
it. Shadow rays leaving such an object multiply by exp(−a·t) of their segment
inside. ``path`` renders the same with an absorbing interior medium
(``volpath``). A ray that
escapes returns the environment emitter (sky colour or gradient, and the deep
water colour below the horizon); a ray that hits an emissive shape (the sun
sphere) returns its emission.

**Tree traversal.** Each hit has up to two children (reflected, refracted).
The wavefront keeps one lane per camera sample and one *pending slot* per
lane: at the first hit with two live children, the lane follows the heavier
one and parks the other in the slot; when the followed branch ends (escape,
emitter, depth or weight cut), the lane resumes with the parked ray. So the
first branching — the water surface: Fresnel reflection versus the deep-water
colour — is evaluated exactly, without noise. At any later branching while the
slot is taken, the lane picks one child at random with probability
proportional to its weight and divides by that probability: an unbiased
estimate of the full tree, with variance only where a second two-child
branching happens (e.g. glass seen in water), averaged out by the pixel
samples. All of it is one symbolic loop of at most 2·(max_depth + 1)
iterations, so the kernel size does not grow with the depth. The weight
cut-off is Whitted's own bias (it drops contributions below the threshold).

.. warning::

   Whitted ray tracing has no indirect diffuse light: a surface is lit only by
   the emitters directly (and by the constant ambient term in classic mode),
   never by light bounced off other diffuse surfaces. Compare with ``path``.

Reference: T. Whitted, "An improved illumination model for shaded display",
Communications of the ACM 23(6), 343–349, 1980.

.. tabs::

    .. code-tab:: python

        'type': 'whitted',
        'max_depth': 6,
        'ambient': [0.01, 0.01, 0.012],
        'aovs': True
"""

from __future__ import annotations

import drjit as dr
import mitsuba as mi

from .airlight import horizon_radiance
from .boat_ids import boat_number_table
from .scene_reads import boat_boxes, fetch_attributes, fetch_kt, near_a_box, primary_aovs, sea_shapes


def _missing_every_box(boxes, ray, down):
    """``down`` without the lanes whose ``ray`` meets one of the bounding ``boxes`` ahead."""
    for box in boxes:
        hit, _, far = box.ray_intersect(ray)
        down &= ~(hit & (far > 0.0))
    return down


def _ambient_value(value):
    """The ambient property as an RGB triple: a number, three numbers or an rgb texture."""
    if isinstance(value, (int, float)):
        return (float(value),) * 3
    if isinstance(value, mi.Texture):
        # A constant texture: its value anywhere (evaluated once, outside any kernel).
        c = value.eval(dr.zeros(mi.SurfaceInteraction3f))
        return (c.x[0], c.y[0], c.z[0])
    return (float(value[0]), float(value[1]), float(value[2]))


def _max3(c):
    return dr.maximum(dr.maximum(c.x, c.y), c.z)


class WhittedIntegrator(mi.SamplingIntegrator):
    """The ``whitted`` integrator (see the module docstring)."""

    def __init__(self, props):
        super().__init__(props)
        self.max_depth = int(props.get("max_depth", 6))
        if not 0 <= self.max_depth <= 32:
            raise ValueError(f"whitted: max_depth = {self.max_depth}: allowed 0 to 32")
        self.weight_threshold = float(props.get("weight_threshold", 0.01))
        self.max_blockers = int(props.get("max_blockers", 4))
        self.shadow_threshold = float(props.get("shadow_threshold", 0.005))
        if not self.shadow_threshold >= 0.0:
            raise ValueError(f"whitted: shadow_threshold = {self.shadow_threshold}: must be ≥ 0")
        # Opaque, so that a new sky (an animation's sunset) reuses the compiled kernels.
        self.m_shadow_threshold = mi.Float(self.shadow_threshold)
        dr.make_opaque(self.m_shadow_threshold)
        self.m_ambient = mi.Color3f(_ambient_value(props.get("ambient", 0.0)))
        dr.make_opaque(self.m_ambient)
        self.consistent = bool(props.get("consistent", False))
        self.aovs = bool(props.get("aovs", False))
        self.count_rays = bool(props.get("count_rays", False))
        self.deep_water = bool(props.get("deep_water", True))
        self.box_grid = bool(props.get("box_grid", True))
        self.hide_emitters = bool(props.get("hide_emitters", False))
        # Koschmieder extinction 3.912 / V [m⁻¹] of the air; 0: no aerial perspective.
        self.extinction = float(props.get("extinction", 0.0))
        if not self.extinction >= 0.0:
            raise ValueError(f"whitted: extinction = {self.extinction}: must be ≥ 0")
        # Opaque, so that a new visibility (Renderer.update) reuses the compiled kernels.
        self.m_extinction = mi.Float(self.extinction)
        dr.make_opaque(self.m_extinction)

    def traverse(self, cb):
        # Named like a nested rgb texture's value, so scene code can update
        # ``integrator.ambient.value`` whichever way the ambient was given.
        cb.put("ambient.value", self.m_ambient, mi.ParamFlags.NonDifferentiable)
        cb.put("extinction", self.m_extinction, mi.ParamFlags.NonDifferentiable)
        cb.put("shadow_threshold", self.m_shadow_threshold, mi.ParamFlags.NonDifferentiable)

    def parameters_changed(self, keys=None):
        dr.make_opaque(self.m_ambient)
        dr.make_opaque(self.m_extinction)
        self.extinction = float(self.m_extinction[0])
        dr.make_opaque(self.m_shadow_threshold)
        self.shadow_threshold = float(self.m_shadow_threshold[0])

    def aov_names(self):
        names = []
        if self.aovs:
            names += ["depth.Y", "normal.X", "normal.Y", "normal.Z", "boat.Y", "slope_var.X", "slope_var.Z",
                      "foam.Y"]
        if self.count_rays:
            names += ["rays.Y"]
        return names

    def to_string(self):
        return (f"WhittedIntegrator[max_depth={self.max_depth}, "
                f"weight_threshold={self.weight_threshold}, shadow_threshold={self.shadow_threshold}, "
                f"ambient={self.m_ambient}, "
                f"consistent={self.consistent}, aovs={self.aovs}]")

    # -- shadow rays ----------------------------------------------------------

    @dr.syntax
    def _transmittance(self, scene, si, target, active):
        """Shadow coefficient S from ``si`` to the point ``target``, and the rays traced.

        Opaque blockers give 0; transparent ones multiply by their kt, and by
        exp(−a·t) where the ray leaves an object of attenuation a after t inside it. Rays
        that first pass an any-hit test (the common case) cost one ray_test.
        """
        ray = si.spawn_ray_to(target)
        blocked = scene.ray_test(ray, True, active)  # coherent: see sample()
        rays = dr.select(active, 1.0, 0.0)
        s = dr.select(active, 1.0, 0.0)
        loop = mi.Bool(blocked)
        count = mi.UInt32(0)
        while dr.hint(loop, max_iterations=self.max_blockers + 1, label="whitted_shadow"):
            hit = scene.ray_intersect(ray, mi.RayFlags.All, True, loop)
            if self.count_rays:
                rays += dr.select(loop, 1.0, 0.0)
            valid = loop & hit.is_valid()
            kt, a = dr.dispatch(dr.select(valid, hit.bsdf(), mi.BSDFPtr(None)), fetch_kt, hit,
                                valid)
            # Leaving an absorbing object: Beer–Lambert over the segment inside it.
            leave = valid & (a > 0) & (dr.dot(ray.d, hit.n) > 0)
            s = dr.select(valid, s * kt * dr.select(leave, dr.exp(-a * hit.t), 1.0), s)
            count += 1
            # Too many blockers: count the ray as blocked.
            s = dr.select(valid & (count > self.max_blockers), 0.0, s)
            loop = valid & (s > 0) & (count <= self.max_blockers)
            ray = hit.spawn_ray_to(target)
        return s, rays

    # -- one hit ------------------------------------------------------------------

    def _direct(self, scene, si, nf, v, kd, ks, kdt, p, color, glint, glossy, light_samples,
                glints, roulette, beta):
        """Σ_j S_j·I_j·(diffuse + Phong + diffuse transmission) at the hits ``glossy``, and
        the shadow rays traced.

        ``light_samples``: (direction sample, weight) per light; ``glints``: the BSDF's
        value toward each. Where the BSDF's ``glint`` attribute is 1 (the spectral sea),
        the local term is that value, f(wi, wo)·cos θ_o: the microfacet glint of Cox &
        Munk's slopes, estimated by light sampling. ``roulette``: a uniform number per
        light for the shadow rays' Russian roulette (``shadow_threshold``; empty when off),
        played on the sample's contribution to the pixel: its value times the ray's weight ``beta``.
        """
        local = mi.Color3f(0.0)
        rays = mi.Float(0.0)
        is_glint = glossy & (glint > 0.5)
        for j, ((ds, w_light), f_glint) in enumerate(zip(light_samples, glints, strict=True)):
            cos_l = dr.dot(nf, ds.d)
            # The glint lobe is evaluated by the BSDF, which checks its own sides; a light
            # behind a translucent surface (kdt) shines through it.
            front = cos_l > 0
            lit = (glossy & (ds.pdf > 0) & (front | is_glint | ((kdt > 0) & (cos_l < 0)))
                   & (dr.max(w_light) > 0))
            r_l = 2.0 * cos_l * nf - ds.d
            cos_rv = dr.dot(r_l, v)
            # select: 0^0 would be NaN in Dr.Jit's exp2/log2 power
            phong = dr.select(front & (cos_rv > 0), dr.power(cos_rv, p), 0.0)
            reflected = dr.select(front, kd * cos_l, -kdt * cos_l)
            if self.consistent:
                f = (reflected * dr.inv_pi * color
                     + ks * (p + 2.0) * (0.5 * dr.inv_pi) * phong * cos_l)
            else:
                f = (reflected * color + ks * phong) * dr.inv_pi
            f = dr.select(is_glint, f_glint, f)
            value = w_light * f
            if roulette:
                keep = dr.minimum(_max3(value * beta) / self.m_shadow_threshold, 1.0)
                lit &= roulette[j] < keep
                value /= dr.select(lit, keep, 1.0)
            s, n_rays = dr.if_stmt((si, ds.p, lit), lit,
                                   lambda si, target, lit: self._transmittance(scene, si, target, lit),
                                   lambda si, target, lit: (mi.Float(0.0), mi.Float(0.0)),
                                   label="whitted_shadow_ray")
            rays += n_rays
            local += dr.select(lit, s * value, 0.0)
        return local, rays

    def _into_the_deep(self, env, seas, boxes, si, d_t, live_t):
        """The children ``live_t`` (direction ``d_t``) that go down into the sea and can meet nothing there.

        Under the sea surface there is only the deep water (the environment's lower
        hemisphere) and the boats' hulls: a child refracted down at a point of the sea
        (or a mirror child tilted into it) whose line misses every boat's bounding box
        would only escape, so its radiance is read from the environment here instead of
        traced (a quarter of the rays on the spectral sea). ``seas``: the sea shapes;
        ``boxes``: the boats' bounding boxes and their grid (:func:`~.scene_reads.boat_boxes`;
        None: unknown, every child is traced).
        Returns (that radiance, 0 elsewhere; the children still to trace).
        """
        if env is None or not seas or boxes is None or not self.deep_water:
            return mi.Color3f(0.0), live_t
        at_sea = mi.Bool(False)
        for sea in seas:
            at_sea |= si.shape == sea
        down = live_t & at_sea & (d_t.y < 0.0)
        boxes, grid = boxes
        # Only the children near a boat (the grid's cells around each box) need the slab tests,
        # in a symbolic conditional: a SIMD packet with none skips them.
        near = near_a_box(grid, si.p, d_t, down) if self.box_grid else down
        down = dr.if_stmt((boxes, mi.Ray3f(si.p, d_t), down), near, _missing_every_box,
                          lambda boxes, ray, down: down, label="whitted_deep_boxes")
        escaped = mi.SurfaceInteraction3f(si)
        escaped.wi = -d_t  # the environment reads the direction as of a ray that met nothing
        radiance = env.eval(escaped, down)
        return dr.select(down, radiance, 0.0), live_t & ~down

    def _shade(self, scene, lights, env, seas, boxes, si, ray, beta, depth, shade, samples, roulette):
        """Local shading and the two children of the hits ``shade``.

        Returns (local radiance, shadow rays traced, facing normal, reflected ray,
        refracted ray, their accumulated weights, whether each is traced, whether the
        reflection hides emitters, the absorption 1/m along the refracted ray).
        """
        # The lights are sampled before the attributes are read: the glint toward each
        # sample comes from the same dispatch (see fetch_attributes).
        light_samples = [light.sample_direction(si, u, shade)
                         for light, u in zip(lights, samples, strict=True)]
        wos = [si.to_local(ds.d) for ds, _ in light_samples]
        (ka, kd, ks, p, kr, kt, kdt, ior, fresnel, glint, att, color, n, *glints) = dr.dispatch(
            dr.select(shade, si.bsdf(), mi.BSDFPtr(None)), fetch_attributes, si, wos, shade)
        v = -ray.d
        nf = dr.select(dr.dot(n, v) < 0, -n, n)  # two-sided shading

        local = mi.Color3f(0.0)
        if not self.consistent:
            local += ka * self.m_ambient * color
        # Pure mirrors and dielectrics (the water) have no direct term: no shadow ray,
        # and a packet without such hits skips the light sampling altogether.
        glossy = shade & ((kd + ks + kdt > 0) | (glint > 0.5))
        direct, n_rays = dr.if_stmt(
            (si, nf, v, kd, ks, kdt, p, color, glint, glossy, light_samples, glints, roulette, beta),
            glossy,
            lambda *args: self._direct(scene, *args),
            lambda *args: (mi.Color3f(0.0), mi.Float(0.0)),
            label="whitted_direct")
        local = dr.select(shade, local + direct, 0.0)

        # Children: reflection and refraction (Snell; TIR sends kt to reflection).
        cos_i = dr.dot(v, n)
        f_r, cos_t, _, eta_ti = mi.fresnel(cos_i, ior)
        use_fresnel = fresnel > 0.5
        spec = dr.maximum(1.0 - kd - ks - kdt, 0.0)
        tir = f_r >= 1.0
        w_r = dr.select(use_fresnel, spec * f_r, kr + dr.select(tir, kt, 0.0))
        w_t = dr.select(use_fresnel, spec * (1.0 - f_r), dr.select(tir, 0.0, kt))
        w_t *= dr.square(eta_ti)
        d_r = ray.d - 2.0 * dr.dot(n, ray.d) * n
        d_t = dr.normalize(n * (cos_i * eta_ti + cos_t) - v * eta_ti)
        beta_r = beta * w_r
        beta_t = beta * w_t
        deeper = shade & (depth < self.max_depth)
        live_r = deeper & (_max3(beta_r) >= self.weight_threshold)
        live_t = deeper & (_max3(beta_t) >= self.weight_threshold) & ~tir
        if self.consistent:
            # As stock bumpmap (and perlin_water) do under path: a child whose side of
            # the geometric surface disagrees with its kind (a reflection into the
            # surface, a refraction out of it) is dropped.
            side_v = dr.dot(v, si.n)
            live_r &= dr.dot(d_r, si.n) * side_v > 0
            live_t &= dr.dot(d_t, si.n) * side_v < 0
        deep_water, live_t = self._into_the_deep(env, seas, boxes, si, d_t, live_t)
        local += w_t * deep_water
        # A mirror child that the normal map tilted into the surface goes down into the
        # sea as well: read the deep water for it too, as the flat noise water's mesh lets
        # it escape there (on the displaced sea it would be traced under the waves).
        into = live_r & (dr.dot(d_r, si.n) * dr.dot(v, si.n) < 0)
        deep_mirror, traced = self._into_the_deep(env, seas, boxes, si, d_r, into)
        live_r &= ~into | traced
        local += w_r * deep_mirror
        # The glint's mirror child must not see the sun again (light sampling found it).
        hide_r = shade & (glint > 0.5)
        # Beer–Lambert: a refracted ray that enters the object (against its geometric
        # normal) is absorbed at its ``attenuation`` until its next hit; one that leaves is not.
        att_t = dr.select(dr.dot(d_t, si.n) < 0, att, 0.0)
        return (local, n_rays, nf, si.spawn_ray(d_r), si.spawn_ray(d_t), beta_r, beta_t,
                live_r, live_t, hide_r, att_t)

    def _no_shade(self, si, ray, beta, depth, shade, samples, roulette):
        """What :meth:`_shade` returns where nothing is shaded (no children)."""
        zero = mi.Color3f(0.0)
        no = mi.Bool(False)
        return (zero, mi.Float(0.0), mi.Vector3f(0.0), mi.Ray3f(ray), mi.Ray3f(ray), zero, zero,
                no, no, no, mi.Float(0.0))

    # -- the tree ---------------------------------------------------------------

    def _arrive(self, scene, env, ray, si, active, primary, hide, att, beta):
        """What a ray segment brings before its hit is shaded.

        The sky where it escapes, an emitter it meets (unless light sampling
        already counted it), Beer–Lambert absorption inside an object and the air's
        extinction and airlight (Koschmieder) up to a surface hit. Returns (the
        radiance gathered, the new weight, the hits to shade).
        """
        hit = active & si.is_valid()
        escaped = active & ~si.is_valid()
        gathered = mi.Color3f(0.0)
        # Inside an absorbing object: exp(−a·t) to the next hit (0 if the ray escapes).
        beta = dr.select(active & (att > 0), beta * dr.exp(-att * si.t), beta)
        show = mi.Bool(True) if not self.hide_emitters else ~primary
        if env is not None:
            # Conditional, not masked: packets without escaped rays skip the lookup.
            sky = escaped & show
            gathered += dr.if_stmt((si, sky, beta), sky,
                                   lambda si, sky, beta: beta * env.eval(si, sky),
                                   lambda si, sky, beta: mi.Color3f(0.0),
                                   label="whitted_sky")
        emitter = si.emitter(scene, hit)
        emissive = hit & (emitter != None)  # noqa: E711 (pointer comparison, per lane)
        seen = emissive & show & ~hide
        gathered += dr.select(seen, beta * emitter.eval(si, seen), 0.0)
        shade = hit & ~emissive
        if self.extinction > 0.0:
            # The segment to a surface hit lets T = exp(-β t) of that surface through and
            # adds (1 - T) of the horizon sky's airlight; rays that escape, or meet the
            # sun, already see the sky.
            t_air = dr.exp(-self.m_extinction * si.t)
            gathered += dr.select(shade, beta * (1.0 - t_air) * horizon_radiance(env, si, ray.d, shade),
                                  0.0)
            beta = dr.select(shade, beta * t_air, beta)
        return gathered, beta, shade

    @staticmethod
    def _follow(sampler, children, current, pending):
        """The next ray of each lane: a child of this hit, or the parked one.

        Follow the heavier child and park the other in the lane's one pending slot,
        or choose between them at random (weight divided by its probability) if the
        slot is taken; a lane without children resumes its parked ray.
        ``children``: (ray_r, ray_t, beta_r, beta_t, live_r, live_t, hide_r, att_t);
        ``current``: (active, ray, beta, depth, hide, att); ``pending``: (origin,
        direction, weight, depth, valid, hide, att) of the parked rays. Returns the
        new ``current`` and ``pending``.
        """
        ray_r, ray_t, beta_r, beta_t, live_r, live_t, hide_r, att_t = children
        active, ray, beta, depth, hide, att = current
        pend_o, pend_d, pend_w, pend_depth, pend_valid, pend_hide, pend_att = pending
        m_r = _max3(beta_r)
        m_t = _max3(beta_t)
        both = live_r & live_t
        park = both & ~pend_valid
        choose = both & pend_valid
        p_r = m_r / dr.maximum(m_r + m_t, 1e-30)
        u = sampler.next_1d(choose)
        follow_r = dr.select(choose, u < p_r, dr.select(both, m_r >= m_t, live_r))
        scale = dr.select(choose, dr.select(follow_r, dr.rcp(p_r), dr.rcp(1.0 - p_r)), 1.0)
        pend_o = dr.select(park, dr.select(follow_r, ray_t.o, ray_r.o), pend_o)
        pend_d = dr.select(park, dr.select(follow_r, ray_t.d, ray_r.d), pend_d)
        pend_w = dr.select(park, dr.select(follow_r, beta_t, beta_r), pend_w)
        pend_depth = dr.select(park, depth + 1, pend_depth)
        pend_hide = dr.select(park, ~follow_r & hide_r, pend_hide)
        pend_att = dr.select(park, dr.select(follow_r, att_t, att), pend_att)
        pend_valid |= park

        go_on = live_r | live_t
        resume = active & ~go_on & pend_valid
        next_ray = dr.select(follow_r, ray_r, ray_t)
        beta = dr.select(go_on, dr.select(follow_r, beta_r, beta_t) * scale,
                         dr.select(resume, pend_w, beta))
        ray = dr.select(go_on, next_ray, dr.select(resume, mi.Ray3f(pend_o, pend_d), ray))
        depth = dr.select(go_on, depth + 1, dr.select(resume, pend_depth, depth))
        hide = dr.select(go_on, follow_r & hide_r, dr.select(resume, pend_hide, hide))
        att = dr.select(go_on, dr.select(follow_r, att, att_t), dr.select(resume, pend_att, att))
        pend_valid &= ~resume
        return ((go_on | resume, ray, beta, depth, hide, att),
                (pend_o, pend_d, pend_w, pend_depth, pend_valid, pend_hide, pend_att))

    @dr.syntax
    def sample(self, scene, sampler, ray, medium=None, active=True):
        env = scene.environment()
        lights = [e for e in scene.emitters() if env is None or e is not env]
        boats = boat_number_table(scene)
        # For _into_the_deep. (Not in a tuple with ``env``: a container read inside the loop
        # joins its state, and the environment's map with it.)
        seas = sea_shapes(scene)
        boxes = boat_boxes(scene)
        want_aovs = self.aovs
        max_depth = self.max_depth

        ray = mi.Ray3f(ray)
        active = mi.Bool(active)
        beta = mi.Color3f(1.0)
        result = mi.Color3f(0.0)
        depth = mi.UInt32(0)
        primary = mi.Bool(True)
        rays = mi.Float(0.0)
        hide = mi.Bool(False)  # this ray left a glint surface: emitters were light-sampled
        att = mi.Float(0.0)  # Beer–Lambert absorption (1/m) of the object this ray is inside
        # The pending slot: one parked child ray per lane (see _follow).
        pending = (mi.Point3f(0.0), mi.Vector3f(0.0, 0.0, 1.0), mi.Color3f(0.0), mi.UInt32(0),
                   mi.Bool(False), mi.Bool(False), mi.Float(0.0))
        # AOVs at the primary hit: depth, normal, boat mask, unresolved slope variance, foam.
        aov = (mi.Float(0.0), mi.Vector3f(0.0), mi.Float(0.0), mi.Vector3f(0.0), mi.Float(0.0))

        while dr.hint(active, max_iterations=2 * (max_depth + 1), label="whitted"):
            # Coherent (Embree's packet traversal): a SIMD packet holds one pixel's samples,
            # and Whitted's rays from them (mirror and refraction children, shadow rays
            # toward the sun) stay together. 1280×720×16, default scene: 2.56 → 1.52 s
            # (spectral sea), 1.27 → 0.94 s (noise water); the same hits, the same picture.
            si = scene.ray_intersect(ray, mi.RayFlags.All, True, active)
            if self.count_rays:
                rays += dr.select(active, 1.0, 0.0)
            gathered, beta, shade = self._arrive(scene, env, ray, si, active, primary, hide, att, beta)
            result += gathered

            # The shading of the hits runs inside a symbolic conditional: in the LLVM
            # backend a SIMD packet whose lanes all escaped (the sky, the refracted rays
            # that leave the water downwards) branches over it instead of executing it
            # masked. The light samples are drawn here, outside it, in the original order.
            samples = [sampler.next_2d(shade) for _ in lights]
            roulette = [sampler.next_1d(shade) for _ in lights] if self.shadow_threshold > 0 else []
            (local, n_rays, nf, *children) = dr.if_stmt(
                (si, ray, beta, depth, shade, samples, roulette), shade,
                lambda *args: self._shade(scene, lights, env, seas, boxes, *args),
                lambda *args: self._no_shade(*args),
                label="whitted_shade")
            result += beta * local
            if self.count_rays:
                rays += n_rays
            if want_aovs:
                aov = primary_aovs(si, nf, primary & active & si.is_valid(), boats, *aov)

            (active, ray, beta, depth, hide, att), pending = self._follow(
                sampler, children, (active, ray, beta, depth, hide, att), pending)
            primary = mi.Bool(False)

        aovs = []
        if want_aovs:
            aov_depth, aov_n, aov_boat, aov_slope, aov_foam = aov
            aovs = [aov_depth, aov_n.x, aov_n.y, aov_n.z, aov_boat, aov_slope.x, aov_slope.z, aov_foam]
        if self.count_rays:
            aovs.append(rays)
        return mi.Spectrum(result), mi.Bool(True), aovs


def register() -> None:
    """Register ``whitted`` for the current Mitsuba variant."""
    mi.register_integrator("whitted", lambda props: WhittedIntegrator(props))
