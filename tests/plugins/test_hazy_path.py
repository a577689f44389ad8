"""``hazy_path``'s shadow roulette against a closed form, and the footprint it hands on after a
diffuse bounce (the rest: tests/test_atmosphere.py).

A Lambertian plane of albedo ρ under a sphere sun of irradiance E at elevation θ,
nothing else in the scene: L = ρ·E·sin θ / π (one bounce; the sun is found both
by next-event estimation and by the BSDF sample, combined by MIS).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

#: The sun's elevation [rad] and the plane's albedo.
ELEVATION, ALBEDO = math.radians(35.0), 0.7


def _scene(mi, threshold, elevation=ELEVATION, albedo=ALBEDO):
    distance, radius = 1.0e4, 50.0
    radiance = 1.0 / (math.pi * (radius / distance) ** 2)  # irradiance 1 at normal incidence
    t = mi.ScalarTransform4f()
    sun = [math.cos(elevation) * distance, math.sin(elevation) * distance, 0.0]
    return mi.load_dict({
        "type": "scene",
        "integrator": {"type": "hazy_path", "max_depth": 2, "shadow_threshold": threshold},
        "sensor": {"type": "orthographic",
                   "to_world": t.look_at(origin=[0, 1, 0], target=[0, 0, 0], up=[1, 0, 0])
                   @ t.scale([0.5, 0.5, 1]),
                   "film": {"type": "hdrfilm", "width": 8, "height": 8, "rfilter": {"type": "box"}},
                   "sampler": {"type": "independent", "sample_count": 1024}},
        "sun": {"type": "sphere", "center": sun, "radius": radius,
                "emitter": {"type": "area", "radiance": {"type": "rgb", "value": radiance}}},
        "ground": {"type": "rectangle", "to_world": t.rotate([1, 0, 0], -90).scale(100.0),
                   "bsdf": {"type": "diffuse", "reflectance": {"type": "rgb", "value": albedo}}},
    })


@pytest.mark.parametrize("threshold_over_value", [0.0, 10.0])
def test_shadow_roulette_is_unbiased_on_a_sunlit_lambert_plane(mi, threshold_over_value):
    # Threshold 10× the next-event samples' value: one shadow ray in 10 is traced and
    # counts 10× (their share of the MIS sum); the mean stays ρ·E·sin θ/π within 5 %
    # (about 4σ of the roulette's noise over 64 pixels × 1024 samples).
    expected = ALBEDO * math.sin(ELEVATION) / math.pi
    image = np.asarray(mi.render(_scene(mi, threshold_over_value * expected), seed=1))[..., :3]
    assert np.isfinite(image).all()
    assert image.mean() == pytest.approx(expected, rel=0.05)


def test_shadow_threshold_must_not_be_negative(mi):
    with pytest.raises((ValueError, RuntimeError), match="shadow_threshold"):
        mi.load_dict({"type": "hazy_path", "shadow_threshold": -1.0})


# -- the footprint after a diffuse bounce ---------------------------------------------

def _footprint_probe(mi):
    """A Lambert BSDF whose albedo is the footprint [m] ``hazy_path`` hands it in ``si.duv_dx.x``
    (clipped to 0–1): black where no footprint comes (camera rays), white after a far bounce."""
    import drjit as dr

    class FootprintProbe(mi.BSDF):
        def __init__(self, props):
            super().__init__(props)
            self.m_flags = mi.BSDFFlags.DiffuseReflection | mi.BSDFFlags.FrontSide
            self.m_components = [self.m_flags]

        def _albedo(self, si):
            return mi.Color3f(dr.clip(si.duv_dx.x, 0.0, 1.0))

        def sample(self, ctx, si, sample1, sample2, active=True):
            bs = dr.zeros(mi.BSDFSample3f)
            bs.wo = mi.warp.square_to_cosine_hemisphere(sample2)
            bs.pdf = mi.warp.square_to_cosine_hemisphere_pdf(bs.wo)
            bs.eta = 1.0
            bs.sampled_type = +mi.BSDFFlags.DiffuseReflection
            up = active & (mi.Frame3f.cos_theta(si.wi) > 0)
            return bs, dr.select(up, self._albedo(si), 0.0)

        def eval(self, ctx, si, wo, active=True):
            up = active & (mi.Frame3f.cos_theta(si.wi) > 0) & (mi.Frame3f.cos_theta(wo) > 0)
            return dr.select(up, self._albedo(si) * dr.inv_pi * mi.Frame3f.cos_theta(wo), 0.0)

        def pdf(self, ctx, si, wo, active=True):
            up = active & (mi.Frame3f.cos_theta(si.wi) > 0) & (mi.Frame3f.cos_theta(wo) > 0)
            return dr.select(up, mi.warp.square_to_cosine_hemisphere_pdf(wo), 0.0)

        def eval_pdf(self, ctx, si, wo, active=True):
            return self.eval(ctx, si, wo, active), self.pdf(ctx, si, wo, active)

        def to_string(self):
            return "FootprintProbe[]"

    mi.register_bsdf("footprint_probe", lambda props: FootprintProbe(props))


def _probe_scene(mi, target):
    """A white wall (x = 0, facing −x) over a probe floor (y = 0) under a white sky; the camera
    at (−3, 1.5, 0) looks at ``target``."""
    t = mi.ScalarTransform4f()
    return mi.load_dict({
        "type": "scene",
        "integrator": {"type": "hazy_path", "max_depth": 3, "shadow_threshold": 0.0},
        "sensor": {"type": "perspective", "fov": 10.0,
                   "to_world": t.look_at(origin=[-3, 1.5, 0], target=target, up=[0, 1, 0]),
                   "film": {"type": "hdrfilm", "width": 8, "height": 8, "rfilter": {"type": "box"}},
                   "sampler": {"type": "independent", "sample_count": 256}},
        "sky": {"type": "constant", "radiance": {"type": "rgb", "value": 1.0}},
        "wall": {"type": "rectangle", "to_world": t.translate([0, 1.5, 0]).rotate([0, 1, 0], -90),
                 "bsdf": {"type": "diffuse", "reflectance": {"type": "rgb", "value": 0.8}}},
        "floor": {"type": "rectangle", "to_world": t.rotate([1, 0, 0], -90).scale(1000.0),
                  "bsdf": {"type": "footprint_probe"}},
    })


def test_a_diffuse_bounce_hands_its_cone_footprint_to_the_next_hit(mi):
    """Camera rays bring no footprint (the floor seen directly is black); a path that left the
    wall's diffuse surface brings DIFFUSE_SPREAD × its length (≈ 1–3 m here: the floor lit by
    the sky lights the wall from below); with the spread at 0 the floor stays black for it too."""
    from oceanboat.plugins import hazy_path

    _footprint_probe(mi)
    floor = np.array(mi.render(_probe_scene(mi, [0.0, 0.0, 0.0]))).mean()
    assert floor == 0.0
    lit = np.array(mi.render(_probe_scene(mi, [0.0, 1.5, 0.0]))).mean()
    spread = hazy_path.DIFFUSE_SPREAD
    try:
        hazy_path.DIFFUSE_SPREAD = 0.0  # read when sample() is traced, at each render
        unlit = np.array(mi.render(_probe_scene(mi, [0.0, 1.5, 0.0]))).mean()
    finally:
        hazy_path.DIFFUSE_SPREAD = spread
    # The wall sees half a sky (0.8·0.5 = 0.4) and, with the probe white, a white floor below.
    assert unlit == pytest.approx(0.4, rel=0.05)
    assert lit > unlit * 1.3


# -- bounces aimed at the sun's glitter ------------------------------------------------

#: The stub sea's mean-square slopes along and across its wind (Cox & Munk's at about 6 m/s).
SEA_SLOPES = (0.02, 0.015)


def _glitter_sea(mi):
    """A rough mirror (stock ``roughconductor``, Beckmann α = √(2σ²)) that carries the spectral
    sea's Cox–Munk attributes ``sigma_u2``, ``sigma_c2`` and ``wind_angle``, as ``hazy_path``'s
    glitter proposal reads them."""

    class GlitterSea(mi.BSDF):
        def __init__(self, props):
            super().__init__(props)
            self.sigma_u2, self.sigma_c2 = (mi.Float(v) for v in SEA_SLOPES)
            self.wind_angle = mi.Float(0.3)
            self.inner = mi.load_dict({"type": "roughconductor", "material": "none", "distribution": "beckmann",
                                       "alpha_u": math.sqrt(2 * SEA_SLOPES[0]),
                                       "alpha_v": math.sqrt(2 * SEA_SLOPES[1])})
            self.m_flags = self.inner.flags()
            self.m_components = [self.inner.flags()]

        def sample(self, ctx, si, sample1, sample2, active=True):
            return self.inner.sample(ctx, si, sample1, sample2, active)

        def eval(self, ctx, si, wo, active=True):
            return self.inner.eval(ctx, si, wo, active)

        def pdf(self, ctx, si, wo, active=True):
            return self.inner.pdf(ctx, si, wo, active)

        def eval_pdf(self, ctx, si, wo, active=True):
            return self.inner.eval_pdf(ctx, si, wo, active)

        def to_string(self):
            return "GlitterSea[]"

    mi.register_bsdf("glitter_sea", lambda props: GlitterSea(props))


def _wall_normal(turn_deg):
    """The camera-side normal of the wall turned by ``turn_deg`` about the vertical from facing −x."""
    turn = math.radians(turn_deg)
    return np.array([-math.cos(turn), 0.0, math.sin(turn)])


def _glitter_scene(mi, turn_deg=0.0):
    """A white Lambert wall (through (0, 1.5, 0), facing −x, or turned by ``turn_deg`` about the
    vertical) standing on the stub sea (y = 0), a sun 10° up in −x: the sea mirrors it onto the
    wall, whose own sunlit face the camera 3 m in front of it sees."""
    distance, radius, elevation = 1.0e4, 50.0, math.radians(10.0)
    radiance = 1.0 / (math.pi * (radius / distance) ** 2)
    t = mi.ScalarTransform4f()
    camera = np.array([0.0, 1.5, 0.0]) + 3.0 * _wall_normal(turn_deg)
    return mi.load_dict({
        "type": "scene",
        "integrator": {"type": "hazy_path", "max_depth": 3, "shadow_threshold": 0.0},
        "sensor": {"type": "perspective", "fov": 10.0,
                   "to_world": t.look_at(origin=camera.tolist(), target=[0, 1.5, 0], up=[0, 1, 0]),
                   "film": {"type": "hdrfilm", "width": 4, "height": 4}},
        "sun": {"type": "sphere", "radius": radius,
                "center": [-math.cos(elevation) * distance, math.sin(elevation) * distance, 0.0],
                "emitter": {"type": "area", "radiance": {"type": "rgb", "value": radiance}}},
        "water": {"type": "rectangle", "to_world": t.rotate([1, 0, 0], -90).scale(1000.0),
                  "bsdf": {"type": "glitter_sea"}},
        "wall": {"type": "rectangle",
                 "to_world": t.translate([0, 1.5, 0]).rotate([0, 1, 0], -90 + turn_deg).scale(1.5),
                 "bsdf": {"type": "diffuse", "reflectance": {"type": "rgb", "value": 0.8}}},
    })


def _wall_samples(mi, scene, n=1 << 17, turn_deg=0.0):
    """``n`` estimates of the radiance of the wall's centre (the same camera ray, independent samples)."""
    sampler = mi.load_dict({"type": "independent"})
    sampler.seed(3, n)
    normal = _wall_normal(turn_deg)
    origin = [float(c) for c in np.array([0.0, 1.5, 0.0]) + 3.0 * normal]
    ray = mi.Ray3f(mi.Point3f(*origin), mi.Vector3f(*[float(c) for c in -normal]))
    ray = mi.Ray3f(ray.o + 0.0 * sampler.next_1d(), ray.d)  # n lanes
    radiance, _, _ = scene.integrator().sample(scene, sampler, ray, None, True)
    return np.asarray(radiance.y, dtype=float)


def test_bounces_aimed_at_the_glitter_keep_the_mean_and_cut_the_noise(mi):
    """The wall's radiance, estimated with the glitter proposal (``GLITTER_SHARE`` of the bounces
    aimed at the sun mirrored in the sea) and without it: the same mean within 4 standard errors
    (the one-sample MIS estimate is unbiased), with under half the variance — without it a
    few bounces that happen to meet the glitter carry most of its light (the sails' fireflies)."""
    from oceanboat.plugins import hazy_path

    _glitter_sea(mi)
    share = hazy_path.GLITTER_SHARE
    assert share > 0.0
    scene = _glitter_scene(mi)
    assert hazy_path.glitter_proposal(scene) is not None
    aimed = _wall_samples(mi, scene)
    try:
        hazy_path.GLITTER_SHARE = 0.0  # read when sample() is traced
        assert hazy_path.glitter_proposal(scene) is None
        plain = _wall_samples(mi, scene)
    finally:
        hazy_path.GLITTER_SHARE = share
    assert np.isfinite(aimed).all() and np.isfinite(plain).all()
    direct = 0.8 * math.cos(math.radians(10.0)) / math.pi  # the sun on the wall alone
    assert plain.mean() > 1.05 * direct  # the glitter adds a visible share
    error = math.sqrt(aimed.var() / aimed.size + plain.var() / plain.size)
    assert abs(aimed.mean() - plain.mean()) < 4.0 * error
    assert aimed.var() < 0.5 * plain.var()


def test_the_share_aimed_at_the_glitter_tapers_off_where_it_lies_behind_an_opaque_surface(mi):
    """The share q of the bounces aimed at the glitter: ``GLITTER_SHARE`` off a surface facing the
    glitter's centre (the sun mirrored by a level sea) and off a translucent one whatever its side;
    half of it edge-on; none off an opaque surface turned away from it (every aimed bounce would
    go into the surface and end its path), nor off the sea. The wall test above checks that the
    tapered mixture stays unbiased."""
    from oceanboat.plugins import hazy_path

    share = hazy_path.GLITTER_SHARE
    elevation = math.radians(10.0)
    sun = [-math.cos(elevation) * 1.0e4, math.sin(elevation) * 1.0e4, 0.0]
    proposal = (mi.Point3f(*sun), mi.Float(0.2), mi.Float(0.17), mi.Float(0.3))
    glitter = np.array([-math.cos(elevation), -math.sin(elevation), 0.0])  # its centre, from the origin
    side = np.cross(glitter, [0.0, 1.0, 0.0])
    side /= np.linalg.norm(side)
    opaque = mi.load_dict({"type": "whitted_material", "kd": 0.6, "ks": 0.2})
    sheet = mi.load_dict({"type": "whitted_material", "kd": 0.6, "ks": 0.02, "kdt": 0.2})
    cloth = mi.load_dict({"type": "sailcloth"})
    cases = [(opaque, glitter, share), (opaque, -glitter, 0.0), (opaque, side, 0.5 * share),
             (sheet, -glitter, share), (cloth, -glitter, share), (sheet, glitter, share)]
    for bsdf, normal, expected in cases:
        si = dr_interaction(mi, normal)
        _, q = hazy_path.HazyPathIntegrator._glitter_lanes(proposal, si, [], mi.BSDFPtr(bsdf), mi.Bool(True))
        assert float(q[0]) == pytest.approx(expected, abs=1e-6), (bsdf, normal)


def dr_interaction(mi, normal):
    """A surface interaction at (0, 1, 0) with the shading normal ``normal``, seen along it."""
    si = mi.SurfaceInteraction3f()
    si.p = mi.Point3f(0.0, 1.0, 0.0)
    normal = [float(c) for c in normal]
    si.n = mi.Normal3f(*normal)
    si.sh_frame = mi.Frame3f(mi.Vector3f(*normal))
    si.wi = mi.Vector3f(0.0, 0.0, 1.0)
    return si


def test_a_wall_edge_on_to_the_glitter_keeps_the_mean(mi):
    """A wall turned 80° from the glitter (a tapered share q ≈ 0.17 at its centre): its radiance the
    same with the proposal as without, within 4 standard errors, so the sampled bounce's mixture
    weight uses the tapered q (with the untapered share in it the means differ by 8 standard
    errors). Next-event estimation's use of q is not seen here: the sun is above the horizon,
    where the proposal's pdf is 0."""
    from oceanboat.plugins import hazy_path

    _glitter_sea(mi)
    share = hazy_path.GLITTER_SHARE
    scene = _glitter_scene(mi, turn_deg=80.0)
    assert hazy_path.glitter_proposal(scene) is not None
    aimed = _wall_samples(mi, scene, turn_deg=80.0)
    try:
        hazy_path.GLITTER_SHARE = 0.0  # read when sample() is traced
        plain = _wall_samples(mi, scene, turn_deg=80.0)
    finally:
        hazy_path.GLITTER_SHARE = share
    assert plain.mean() > 0.0
    error = math.sqrt(aimed.var() / aimed.size + plain.var() / plain.size)
    assert abs(aimed.mean() - plain.mean()) < 4.0 * error
