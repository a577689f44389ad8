"""The ``perlin_water`` BSDF and its in-kernel noise, against numpy and stock Mitsuba."""

from __future__ import annotations

import math

import numpy as np
import pytest

from oceanboat.plugins.attributes import ATTRIBUTES

#: float32 kernel vs float64 numpy: values and gradients of one octave on the
from oceanboat.sea import noise, water

#: unit lattice (|coords| ≤ 300 → ulp ≈ 3·10⁻⁵ of the fraction).
KERNEL_TOLERANCE = 2e-5
#: Fractal sums (6 octaves, lattice coords up to ~10⁴), relative to the largest value.
FRACTAL_TOLERANCE = 2e-3
#: SPEC §6: the plugin's normals match Cox–Munk within 10 %.
COX_MUNK_TOLERANCE = 0.10

WATER = dict(color=[0.02, 0.08, 0.12], ior=1.333, noise="value", octaves=6, persistence=0.5,
             frequency=0.25, smoothing=True, wind_speed=7.0, wind_direction_deg=200.0)


# -- helpers --------------------------------------------------------------------------


def surface(mi, x, z, wi=(0.0, 0.0, 1.0), t=1.0):
    """Interactions on the plane y = 0 (normal +y) at world (x, z), wi in the local frame."""
    import drjit as dr

    si = dr.zeros(mi.SurfaceInteraction3f, len(x))
    si.p = mi.Point3f(mi.Float(np.asarray(x, np.float32)), 0.0,
                      mi.Float(np.asarray(z, np.float32)))
    si.n = mi.Normal3f(0.0, 1.0, 0.0)
    si.sh_frame = mi.Frame3f(si.n)
    si.wi = dr.normalize(mi.Vector3f(*wi))
    si.t = mi.Float(t)
    si.time = 0.0
    return si


def normals(bsdf, si):
    return np.array(bsdf.eval_attribute_3("normal", si)).reshape(3, -1)


def sky(mi):
    """A lat-long environment that varies with direction (above and below)."""
    rows, cols = 256, 512
    theta = (np.arange(rows) + 0.5) / rows * np.pi
    phi = (np.arange(cols) + 0.5) / cols * 2 * np.pi
    t, p = np.meshgrid(theta, phi, indexing="ij")
    # Stripes in elevation make small tilts of the normal show in the image.
    stripes = 0.5 + 0.45 * np.cos(24 * t)
    img = np.stack([(0.4 + 0.3 * np.sin(2 * p) * np.sin(t)) * stripes, 0.5 + 0.4 * np.cos(t),
                    (0.6 + 0.3 * np.cos(3 * p) * np.sin(t)) * (1.5 - stripes)], axis=-1)
    return {"type": "envmap", "bitmap": mi.Bitmap(img.astype(np.float32))}


def scene(mi, bsdf, *, eye, target, fov=40.0, width=48, height=48, spp=16,
          water_size=1e6, centre=(0.0, 0.0), up=(0.0, 1.0, 0.0)):
    return {
        "type": "scene",
        "integrator": {"type": "path", "max_depth": 6},
        "sensor": {"type": "perspective", "fov": fov,
                   "to_world": mi.ScalarTransform4f().look_at(origin=eye, target=target, up=up),
                   "film": {"type": "hdrfilm", "width": width, "height": height,
                            "rfilter": {"type": "box"}},
                   "sampler": {"type": "independent", "sample_count": spp}},
        "sky": sky(mi),
        "water": {"type": "rectangle", "bsdf": bsdf,
                  "to_world": mi.ScalarTransform4f().translate([centre[0], 0.0, centre[1]])
                  .rotate([1, 0, 0], -90).scale(water_size / 2)},
    }


def render(mi, sc, seed=0):
    return np.array(mi.render(sc, seed=seed))


def fresnel_textbook(cos_i, n):
    """Unpolarised Fresnel reflectance from outside (Hecht, Optics, eqs. 4.34, 4.40)."""
    sin_t = math.sqrt(max(0.0, 1 - cos_i ** 2)) / n
    cos_t = math.sqrt(1 - sin_t ** 2)
    rs = (cos_i - n * cos_t) / (cos_i + n * cos_t)
    rp = (n * cos_i - cos_t) / (n * cos_i + cos_t)
    return 0.5 * (rs * rs + rp * rp)


@pytest.fixture(scope="module")
def kernel(mi):
    from oceanboat.plugins import noise_kernel

    return noise_kernel


@pytest.fixture(scope="module")
def water_bsdf(mi):
    """One loaded BSDF per module; tests change its parameters through traverse."""
    return mi.load_dict(water.water_bsdf_dict(**WATER))


@pytest.fixture(scope="module")
def points():
    rng = np.random.default_rng(4)
    return rng.uniform(-600.0, 600.0, 200_000), rng.uniform(-600.0, 600.0, 200_000)


# -- kernel noise == numpy noise ----------------------------------------------------


def test_kernel_hash_bits_match_numpy(mi, kernel, rng):
    ix = rng.integers(-2**31, 2**31 - 1, 50_000)
    iy = rng.integers(-2**31, 2**31 - 1, 50_000)
    ix[:4], iy[:4] = [0, 1, 0, -1], [0, 0, 1, -1]
    bits = kernel.hash_integer(mi.Int32(ix.astype(np.int32)), mi.Int32(iy.astype(np.int32)))
    np.testing.assert_array_equal(np.array(bits), noise.hash_integer(ix, iy))
    values = np.array(kernel.hash_noise(mi.Int32([0, 1, 0]), mi.Int32([0, 0, 1])))
    np.testing.assert_allclose(values, [-0.2817909838631749, -0.2263730512931943,
                                        0.20434398483484983], atol=1e-7)


@pytest.mark.parametrize("kind", ["value-smooth", "value-raw", "gradient"])
def test_kernel_noise_matches_numpy(mi, kernel, kind, rng):
    x = rng.uniform(-300, 300, 50_000).astype(np.float32)
    y = rng.uniform(-300, 300, 50_000).astype(np.float32)
    x[:3], y[:3] = [-1.0, -0.25, 0.0], [-3.0, -0.75, 0.0]  # negative lattice points: floor
    if kind == "gradient":
        ref = noise.gradient_noise(x, y, gradient=True)
        got = kernel.gradient_noise(mi.Float(x), mi.Float(y), kernel.permutation_table())
    else:
        smooth = kind == "value-smooth"
        ref = noise.value_noise(x, y, smoothing=smooth, gradient=True)
        got = kernel.value_noise(mi.Float(x), mi.Float(y), smoothing=smooth)
    for r, g in zip(ref, got, strict=True):
        np.testing.assert_allclose(np.array(g), r, atol=KERNEL_TOLERANCE * max(1, np.abs(r).max()))


@pytest.mark.parametrize("kind", ["value", "gradient"])
def test_kernel_fractal_matches_numpy(mi, kernel, kind, rng):
    kw = dict(octaves=6, persistence=0.5, frequency=0.3, seed=5, angle_deg=-70.0,
              stretch=(1.1, 0.9), drift=[5e3, 40.0, 3.0, 2.0, 1.0, 0.5], origin=(2e3, -500.0))
    x = rng.uniform(-300, 300, 50_000) + kw["origin"][0]
    y = rng.uniform(-300, 300, 50_000) + kw["origin"][1]
    ref = noise.fractal_noise(x, y, kind=kind, smoothing=True, gradient=True, **kw)
    lattices = [kernel.KernelLattice.from_lattice(lat) for lat in noise.octave_lattices(**kw)]
    got = kernel.fractal_noise(mi.Float((x - kw["origin"][0]).astype(np.float32)),
                               mi.Float((y - kw["origin"][1]).astype(np.float32)), lattices,
                               kind=kind, smoothing=True, perm=kernel.permutation_table())
    for r, g in zip(ref, got, strict=True):
        np.testing.assert_allclose(np.array(g), r, atol=FRACTAL_TOLERANCE * np.abs(r).max())


# -- attributes -------------------------------------------------------------------------


def test_attributes(mi, water_bsdf):
    si = surface(mi, [0.0, 3.0], [0.0, -2.0])
    for name in ATTRIBUTES:
        assert bool(water_bsdf.has_attribute(name)), name
    assert not bool(water_bsdf.has_attribute("roughness"))
    expected = dict(ka=0.0, kd=0.0, ks=0.0, phong_exponent=0.0, kr=0.0, kt=0.0, ior=1.333,
                    fresnel=1.0)
    for name, value in expected.items():
        np.testing.assert_allclose(np.array(water_bsdf.eval_attribute_1(name, si)), value,
                                   rtol=1e-6, err_msg=name)
    color = np.array(water_bsdf.eval_attribute_3("color", si)).reshape(3, -1)
    np.testing.assert_allclose(color[:, 0], WATER["color"], rtol=1e-6)


def test_normal_attribute_is_the_reference_height_field_normal(mi, water_bsdf):
    """n' = normalize(−a·∂H/∂x, 1, −a·∂H/∂z) with H from the numpy reference."""
    d = water.water_bsdf_dict(**WATER)
    rng = np.random.default_rng(9)
    x, z = rng.uniform(-50, 50, 5000), rng.uniform(-50, 50, 5000)
    n = normals(water_bsdf, surface(mi, x, z))
    stretch = (d["stretch_along"], d["stretch_across"])
    _, gx, gz = noise.fractal_noise(x, z, octaves=6, persistence=0.5, frequency=0.25,
                                    smoothing=True, angle_deg=d["wind_angle"], stretch=stretch,
                                    drift=water.octave_drift(0.0, octaves=6, frequency=0.25,
                                                             stretch=stretch), gradient=True)
    ref = np.stack([-d["amplitude"] * gx, np.ones_like(gx), -d["amplitude"] * gz])
    ref /= np.linalg.norm(ref, axis=0)
    np.testing.assert_allclose(n, ref, atol=2e-4)
    np.testing.assert_allclose(np.linalg.norm(n, axis=0), 1.0, atol=1e-5)


def test_normal_stays_on_the_side_of_si_n(mi, water_bsdf):
    si = surface(mi, [1.0, 2.0, 3.0], [4.0, 5.0, 6.0])
    si.n = mi.Normal3f(0.0, -1.0, 0.0)
    si.sh_frame = mi.Frame3f(si.n)
    n = normals(water_bsdf, si)
    assert np.all(n[1] < 0)


def test_normals_face_the_viewer_at_grazing_angles(mi, water_bsdf, rng):
    """A bump seen from behind is mirrored about n (stock normalmap's flip): same tilt."""
    x, z = rng.uniform(-20, 20, 4000), rng.uniform(-20, 20, 4000)
    steep = normals(water_bsdf, surface(mi, x, z, wi=(0.0, 0.0, 1.0)))
    wi = np.array([0.999, 0.0, 0.0447])  # 2.6° above the plane, local (s, t, n)
    grazing = normals(water_bsdf, surface(mi, x, z, wi=tuple(float(c) for c in wi)))
    world_wi = np.array([wi[0], wi[2], -wi[1]])  # Frame3f(+y): s = +x, t = −z
    facing = world_wi @ grazing
    assert np.all(facing > 0.0)
    flipped = (world_wi @ steep) <= 0.0
    assert 0.01 < flipped.mean() < 0.5  # the flip happens, and not everywhere
    np.testing.assert_allclose(grazing[1], steep[1], atol=1e-6)  # n'·n unchanged
    np.testing.assert_allclose(grazing[:, ~flipped], steep[:, ~flipped], atol=1e-6)


# -- Cox–Munk from the plugin's own normals ------------------------------------------


def _set_wind(mi, bsdf, v, **config):
    stretch = water.wind_stretch(v, octaves=config.get("octaves", 6),
                                 persistence=config.get("persistence", 0.5))
    a = water.amplitude_from_wind(v, stretch=stretch, **{**dict(
        noise="value", octaves=6, persistence=0.5, frequency=0.25, smoothing=True), **config})
    params = mi.traverse(bsdf)
    params["amplitude"] = a
    params["stretch_along"], params["stretch_across"] = stretch
    params.update()


@pytest.mark.parametrize("v", [1.0, 2.0, 5.0, 10.0, 14.0, 20.0])
def test_plugin_normals_match_cox_munk(mi, water_bsdf, points, v):
    _set_wind(mi, water_bsdf, v)
    n = normals(water_bsdf, surface(mi, *points))
    mss = np.mean((n[0] ** 2 + n[2] ** 2) / n[1] ** 2)
    assert mss == pytest.approx(float(water.cox_munk_mss(v)), rel=COX_MUNK_TOLERANCE)


@pytest.mark.parametrize(("kind", "smoothing", "v"),
                         [("gradient", False, 5.0), ("gradient", False, 14.0),
                          ("value", False, 2.0), ("value", False, 20.0)])
def test_plugin_normals_match_cox_munk_other_noises(mi, points, kind, smoothing, v):
    bsdf = mi.load_dict(water.water_bsdf_dict(**{**WATER, "noise": kind, "smoothing": smoothing,
                                                 "wind_speed": v}))
    n = normals(bsdf, surface(mi, *points))
    mss = np.mean((n[0] ** 2 + n[2] ** 2) / n[1] ** 2)
    assert mss == pytest.approx(float(water.cox_munk_mss(v)), rel=COX_MUNK_TOLERANCE)


def test_wind_orients_the_slopes(mi, points):
    """Slopes along the wind exceed those across it in Cox–Munk's ratio (v = 10 m/s)."""
    v, wind_from = 10.0, 250.0
    bsdf = mi.load_dict(water.water_bsdf_dict(**{**WATER, "wind_speed": v,
                                                 "wind_direction_deg": wind_from}))
    n = normals(bsdf, surface(mi, *points))
    sx, sz = -n[0] / n[1], -n[2] / n[1]
    angle = math.radians(water.noise_angle(wind_from))
    along = sx * math.cos(angle) + sz * math.sin(angle)
    across = -sx * math.sin(angle) + sz * math.cos(angle)
    ratio = np.mean(along ** 2) / np.mean(across ** 2)
    expected = float(water.cox_munk_upwind(v) / water.cox_munk_crosswind(v))
    assert ratio == pytest.approx(expected, rel=0.15)


# -- sampling: deterministic checks of the delta lobes ---------------------------------


@pytest.fixture
def flat_bsdf(mi, water_bsdf):
    params = mi.traverse(water_bsdf)
    old = float(params["amplitude"][0])
    params["amplitude"] = 0.0
    params.update()
    yield water_bsdf
    params["amplitude"] = old
    params.update()


@pytest.mark.parametrize("cos_i", [1.0, 0.7, 0.3, 0.1, 0.02])
def test_fresnel_weight(mi, flat_bsdf, cos_i):
    ctx = mi.BSDFContext()
    sin_i = math.sqrt(1 - cos_i ** 2)
    si = surface(mi, [0.5], [0.5], wi=(sin_i, 0.0, cos_i))
    bs, weight = flat_bsdf.sample(ctx, si, mi.Float(0.0), mi.Point2f(0.5, 0.5))
    expected = fresnel_textbook(cos_i, 1.333)
    assert float(bs.pdf[0]) == pytest.approx(expected, rel=1e-4)
    assert float(bs.pdf[0]) == pytest.approx(float(mi.fresnel(mi.Float(cos_i), 1.333)[0][0]),
                                             rel=1e-5)
    if cos_i == 1.0:
        assert float(bs.pdf[0]) == pytest.approx(0.0204, abs=1e-4)
    np.testing.assert_allclose(np.array(weight)[:, 0], 1.0, rtol=1e-6)


def _perturbed(mi, bsdf, x, z):
    return normals(bsdf, surface(mi, [x], [z]))[:, 0]


@pytest.mark.parametrize("wi", [(0.0, 0.0, 1.0), (0.5, 0.2, 0.8), (-0.3, 0.6, 0.4)])
def test_sample_reflection_about_the_perturbed_normal(mi, water_bsdf, wi):
    ctx = mi.BSDFContext()
    x, z = 3.7, -12.2
    si = surface(mi, [x], [z], wi=wi)
    bs, weight = water_bsdf.sample(ctx, si, mi.Float(0.0), mi.Point2f(0.5, 0.5))
    n = _perturbed(mi, water_bsdf, x, z)
    # Local frame of the plane: Frame3f((0,1,0)); compare in world space.
    wi_world = np.array(si.to_world(si.wi))[:, 0]
    wo_world = np.array(si.to_world(bs.wo))[:, 0]
    np.testing.assert_allclose(wo_world, 2 * np.dot(wi_world, n) * n - wi_world, atol=1e-5)
    assert int(bs.sampled_type[0]) == int(mi.BSDFFlags.DeltaReflection)
    assert float(bs.eta[0]) == 1.0
    assert float(bs.pdf[0]) == pytest.approx(fresnel_textbook(np.dot(wi_world, n), 1.333),
                                             rel=1e-4)
    np.testing.assert_allclose(np.array(weight)[:, 0], 1.0, rtol=1e-6)


@pytest.mark.parametrize("wi", [(0.0, 0.0, 1.0), (0.5, 0.2, 0.8), (-0.3, 0.6, 0.4)])
def test_sample_refraction_obeys_snell(mi, water_bsdf, wi):
    ctx = mi.BSDFContext()
    x, z = 3.7, -12.2
    si = surface(mi, [x], [z], wi=wi)
    bs, weight = water_bsdf.sample(ctx, si, mi.Float(0.999), mi.Point2f(0.5, 0.5))
    n = _perturbed(mi, water_bsdf, x, z)
    assert n[1] < 0.9999  # the bump is really there
    wi_world = np.array(si.to_world(si.wi))[:, 0]
    wo_world = np.array(si.to_world(bs.wo))[:, 0]
    cos_i, cos_t = np.dot(wi_world, n), -np.dot(wo_world, n)
    assert cos_t > 0
    assert math.sqrt(1 - cos_i ** 2) == pytest.approx(1.333 * math.sqrt(1 - cos_t ** 2), rel=1e-4)
    # Coplanar with wi and n, on the other side of n from the tangential part of wi.
    assert abs(np.dot(np.cross(wi_world, n), wo_world)) < 1e-5
    assert np.dot(wo_world - np.dot(wo_world, n) * n, wi_world - cos_i * n) <= 1e-7
    assert int(bs.sampled_type[0]) == int(mi.BSDFFlags.DeltaTransmission)
    assert float(bs.eta[0]) == pytest.approx(1.333)
    # Radiance mode: transmission carries η_ti² = 1/1.333² (pdf = 1 − F cancels f).
    np.testing.assert_allclose(np.array(weight)[:, 0], 1 / 1.333 ** 2, rtol=1e-5)


def test_sample_from_inside_and_total_internal_reflection(mi, flat_bsdf):
    ctx = mi.BSDFContext()
    si = surface(mi, [0.0, 0.0], [0.0, 0.0], wi=(0.0, 0.0, -1.0))
    si.wi = mi.Vector3f([0.0, 0.9], [0.0, 0.0], [-1.0, -math.sqrt(1 - 0.81)])
    bs, weight = flat_bsdf.sample(ctx, si, mi.Float(0.5), mi.Point2f(0.5, 0.5))
    wo = np.array(bs.wo)
    assert wo[2, 0] > 0.99  # refracted out, upward
    assert float(bs.eta[0]) == pytest.approx(1 / 1.333, rel=1e-5)
    np.testing.assert_allclose(np.array(weight)[:, 0], 1.333 ** 2, rtol=1e-5)
    # sin θ = 0.9 > 1/1.333 from inside: total internal reflection, F = 1.
    assert int(bs.sampled_type[1]) == int(mi.BSDFFlags.DeltaReflection)
    assert float(bs.pdf[1]) == pytest.approx(1.0)
    assert wo[2, 1] < 0


def test_samples_never_change_hemisphere(mi, water_bsdf, rng):
    """With steep bumps and grazing wi, invalid samples get weight 0, never a wrong side."""
    params = mi.traverse(water_bsdf)
    old = float(params["amplitude"][0])
    params["amplitude"] = 8.0 * old
    params.update()
    count = 20_000
    theta = np.radians(rng.uniform(60, 89.5, count))
    phi = rng.uniform(0, 2 * np.pi, count)
    wi = (np.sin(theta) * np.cos(phi), np.sin(theta) * np.sin(phi), np.cos(theta))
    si = surface(mi, rng.uniform(-30, 30, count), rng.uniform(-30, 30, count), wi=wi)
    bs, weight = water_bsdf.sample(mi.BSDFContext(), si, mi.Float(rng.uniform(0, 1, count)),
                                   mi.Point2f(0.5, 0.5))
    params["amplitude"] = old
    params.update()
    w = np.array(weight)[0]
    wo_z = np.array(bs.wo)[2]
    reflected = np.array(bs.sampled_type) == int(mi.BSDFFlags.DeltaReflection)
    ok = w > 0
    assert np.all(np.isfinite(w))
    assert np.all(wo_z[ok & reflected] > 0) and np.all(wo_z[ok & ~reflected] < 0)
    assert 0.0 < np.mean(~ok) < 0.5  # some rejected, most kept


def test_eval_and_pdf_are_zero_for_delta_lobes(mi, water_bsdf):
    si = surface(mi, [0.0], [0.0], wi=(0.3, 0.0, 0.95))
    wo = mi.Vector3f(-0.3, 0.0, 0.95)
    ctx = mi.BSDFContext()
    assert np.all(np.array(water_bsdf.eval(ctx, si, wo)) == 0)
    assert float(water_bsdf.pdf(ctx, si, wo)[0]) == 0.0
    assert water_bsdf.flags() & int(mi.BSDFFlags.Delta)
    assert not water_bsdf.flags() & int(mi.BSDFFlags.Smooth)


# -- renders ---------------------------------------------------------------------------


@pytest.fixture(scope="module")
def top_view(mi):
    """A camera 1.5 m above a 2 m patch, looking straight down (slightly off-axis)."""
    return dict(eye=[0.03, 1.5, 0.02], target=[0.0, 0.0, 0.0], up=[1.0, 0.0, 0.0], fov=30.0)


def test_amplitude_zero_renders_like_stock_dielectric(mi, top_view):
    flat = mi.load_dict(scene(mi, water.water_bsdf_dict(**WATER, amplitude=0.0), **top_view))
    stock_bsdf = {"type": "dielectric", "int_ior": 1.333, "ext_ior": 1.0}
    stock = mi.load_dict(scene(mi, stock_bsdf, **top_view))
    a, b = render(mi, flat, seed=3), render(mi, stock, seed=3)
    assert np.all(np.isfinite(a))
    # Same seed, same random-number use: equal up to float rounding of the
    # frame (measured: max relative difference 5·10⁻⁵).
    np.testing.assert_allclose(a, b, rtol=2e-4, atol=2e-5)


@pytest.mark.parametrize("kind", ["value", "gradient"])
def test_matches_stock_bumpmap_on_a_baked_height_field(mi, top_view, kind):
    """Stock bumpmap + dielectric over a bitmap of H agrees with perlin_water.

    Patch 2 m × 2 m, 1024² texels (2 mm) against features ≥ 6 cm. The
    rectangle's uv: u along +x, v along −z, row 0 at v = 0; bumpmap's gradient
    is per uv, dp_du = 2 m per uv unit, so its scale is the amplitude a itself.
    Same seed, so the Monte Carlo noise mostly cancels. Tolerance: the mean
    absolute difference is < 1 % of the mean radiance (measured 0.05–0.09 %;
    independent seeds differ by 4.5 %), while the same comparison at 1.5×
    the amplitude differs by > 10× as much (measured 10–12 %).
    """
    size, texels = 2.0, 1024
    d = water.water_bsdf_dict(**{**WATER, "noise": kind, "frequency": 1.0, "octaves": 4,
                                 "wind_speed": 12.0})
    coords = (np.arange(texels) + 0.5) / texels * size - size / 2
    xx, zz = np.meshgrid(coords, -coords)
    stretch = (d["stretch_along"], d["stretch_across"])
    height = noise.fractal_noise(xx, zz, octaves=4, persistence=0.5, frequency=1.0, kind=kind,
                                 smoothing=True, angle_deg=d["wind_angle"], stretch=stretch,
                                 drift=water.octave_drift(0.0, octaves=4, frequency=1.0,
                                                          stretch=stretch))

    def stock(scale):
        return {"type": "bumpmap", "scale": scale,
                "texture": {"type": "bitmap", "raw": True, "filter_type": "bilinear",
                            "bitmap": mi.Bitmap(height.astype(np.float32)[..., None])},
                "bsdf": {"type": "dielectric", "int_ior": 1.333, "ext_ior": 1.0}}

    kw = dict(top_view, water_size=size, spp=64)
    ours = render(mi, mi.load_dict(scene(mi, d, **kw)), seed=5)
    theirs = render(mi, mi.load_dict(scene(mi, stock(d["amplitude"]), **kw)), seed=5)
    wrong = render(mi, mi.load_dict(scene(mi, stock(1.5 * d["amplitude"]), **kw)), seed=5)
    error = np.abs(ours - theirs).mean() / ours.mean()
    control = np.abs(ours - wrong).mean() / ours.mean()
    assert np.all(np.isfinite(ours))
    assert error < 0.01
    assert control > 10 * error


@pytest.fixture(scope="module")
def grazing(mi):
    """Camera 2 m above the sea looking at the horizon; fading from the pixel angle."""
    width = 96
    d = water.water_bsdf_dict(**WATER, footprint_per_metre=math.radians(50.0) / width,
                              camera=(0.0, 2.0, 0.0))
    view = dict(eye=[0.0, 2.0, 0.0], target=[100.0, 1.0, 30.0], fov=50.0, width=width,
                height=48, spp=4)
    return mi.load_dict(scene(mi, d, **view)), d


def test_grazing_view_has_no_nan_and_a_clean_horizon(mi, grazing):
    sc, _ = grazing
    img = render(mi, sc, seed=1)
    assert np.all(np.isfinite(img)) and img.min() >= 0
    # Horizon: the camera looks 0.57° up, the sea's edge is 10⁶/2 m away, far
    # below a pixel: every column turns from sky to water at the same row.
    sensor = sc.sensors()[0]
    rows = []
    for col in (5, 48, 90):
        hits = []
        for row in range(48):
            ray, _ = sensor.sample_ray(0.0, 0.5, mi.Point2f((col + 0.5) / 96, (row + 0.5) / 48),
                                       mi.Point2f(0.5, 0.5))
            hits.append(bool(sc.ray_intersect(ray).is_valid()[0]))
        rows.append(hits.index(True))
    assert len(set(rows)) == 1


def test_far_water_is_faded_flat(mi, grazing):
    """Octaves finer than the pixel footprint fade out: normals → up toward the horizon."""
    sc, d = grazing
    bsdf = sc.shapes()[0].bsdf()
    sensor = sc.sensors()[0]
    cols = np.repeat(np.linspace(0.01, 0.99, 200), 48)
    rows = np.tile((np.arange(48) + 0.5) / 48, 200)
    ray, _ = sensor.sample_ray(0.0, 0.5, mi.Point2f(cols, rows), mi.Point2f(0.5, 0.5))
    si = sc.ray_intersect(ray)
    valid = np.array(si.is_valid())
    n = normals(bsdf, si)[:, valid]
    t = np.array(si.t)[valid]
    assert np.all(np.isfinite(n))
    tan2 = (n[0] ** 2 + n[2] ** 2) / n[1] ** 2
    near, far = tan2[t < 10].mean(), tan2[t > 200].mean()
    assert near > 0.3 * float(water.cox_munk_mss(7.0))
    assert far < 0.01 * near


def test_fading_depends_on_the_position_only(mi, rng):
    """A point's normal is the camera's view of it, whichever ray meets it (t, wi).

    So the sea reflected in the hull is the sea the camera sees, and a baked map
    can hold it; the fade still grows with the distance from the camera.
    """
    d = water.water_bsdf_dict(**WATER, footprint_per_metre=2e-3, camera=(1.0, 2.5, -3.0))
    bsdf = mi.load_dict(d)
    x, z = 1.0 + rng.uniform(5, 40, 300), -3.0 + rng.uniform(-20, 20, 300)
    camera_ray = normals(bsdf, surface(mi, x, z, wi=(0.1, 0.2, 0.97), t=40.0))
    boat_ray = normals(bsdf, surface(mi, x, z, wi=(-0.2, 0.0, 0.98), t=1.5))
    np.testing.assert_array_equal(camera_ray, boat_ray)
    tilt = lambda n: np.mean((n[0] ** 2 + n[2] ** 2) / n[1] ** 2)  # noqa: E731
    near = normals(bsdf, surface(mi, 1.0 + rng.uniform(3, 6, 300), rng.uniform(-3, 3, 300)))
    far = normals(bsdf, surface(mi, 1.0 + rng.uniform(60, 80, 300), rng.uniform(-3, 3, 300)))
    assert tilt(far) < 0.5 * tilt(near)


def test_far_away_points_are_finite(mi):
    """No precision trouble at 10⁵–10⁶ m, fading on or off."""
    xs = np.array([1e5, -3e5, 7e5, 9.9e5])
    for footprint in (0.0, 1e-3):
        bsdf = mi.load_dict(water.water_bsdf_dict(**WATER, footprint_per_metre=footprint,
                                                  camera=(0.0, 2.0, 0.0)))
        n = normals(bsdf, surface(mi, xs, -xs[::-1], wi=(0.999, 0.0, 0.0447), t=np.abs(xs)))
        assert np.all(np.isfinite(n))
        np.testing.assert_allclose(np.linalg.norm(n, axis=0), 1.0, atol=1e-5)
        if footprint:
            np.testing.assert_allclose(n[1], 1.0, atol=1e-6)


def test_parameter_updates_change_the_image_without_recompiling(mi):
    import drjit as dr

    d = water.water_bsdf_dict(**WATER)
    view = dict(eye=[0.0, 3.0, 0.0], target=[10.0, 0.0, 2.0], fov=40.0)
    sc = mi.load_dict(scene(mi, d, **view, width=32, height=32, spp=4))
    params = mi.traverse(sc)
    assert "water.bsdf.time" in params and "water.bsdf.amplitude" in params
    first = render(mi, sc, seed=2)
    params["water.bsdf.time"] = 1.5
    params.update()
    moved = render(mi, sc, seed=2)
    assert np.abs(moved - first).mean() > 0.1 * first.mean()  # measured 0.34
    dr.set_flag(dr.JitFlag.KernelHistory, True)
    try:
        dr.kernel_history()  # clear
        params["water.bsdf.time"] = 0.0
        params["water.bsdf.amplitude"] = 0.5 * d["amplitude"]
        params.update()
        calmer = render(mi, sc, seed=2)
        history = dr.kernel_history()
    finally:
        dr.set_flag(dr.JitFlag.KernelHistory, False)
    launched = [k for k in history if k["type"] == dr.KernelType.JIT]
    assert launched and all(k.get("cache_hit") for k in launched)
    assert np.abs(calmer - first).mean() > 0.1 * first.mean()  # measured 0.22
    params["water.bsdf.amplitude"] = d["amplitude"]
    params.update()
    np.testing.assert_allclose(render(mi, sc, seed=2), first, atol=1e-6)
