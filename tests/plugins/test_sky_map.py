"""The ``sky_map`` emitter: the map as ``envmap`` shows it, the band at the horizon, consistent sampling."""

from __future__ import annotations

import math

import numpy as np
import pytest

from oceanboat.sky import envmap as skymod


def _sky(mi, width=64, height=33, rows=16):
    """A sky_map of a smooth test sky: the map's and the band's radiance are analytic functions."""
    top_row = (height - 1) // 2 - 4
    band_top = math.sin(4 * math.pi / (height - 1))
    grid = skymod.envmap_directions(width, height)
    color = np.stack([0.2 + 0.1 * grid[..., 0], 0.3 + 0.2 * np.abs(grid[..., 1]),
                      0.4 + 0.1 * grid[..., 2]], axis=-1).astype(np.float32)
    s = np.arange(rows) / (rows - 1)
    band = np.zeros((rows, 2 * width, 3), np.float32)
    band[...] = (0.5 + 0.5 * s)[:, None, None]  # linear in √(sin e)
    band[..., 1] += np.linspace(0.0, 0.1, 2 * width)[None, :]
    emitter = mi.load_dict({"type": "sky_map", "bitmap": mi.Bitmap(color),
                            "band": mi.Bitmap(band), "band_top": band_top})
    return emitter, color, band, band_top, top_row


def _eval(mi, emitter, d):
    import drjit as dr

    si = dr.zeros(mi.SurfaceInteraction3f, len(d))
    si.wi = -mi.Vector3f(d[:, 0], d[:, 1], d[:, 2])
    values = emitter.eval(si)
    return np.stack([np.array(values[i]) for i in range(3)], axis=-1)


def _directions(rng, n, low, high):
    e = np.radians(rng.uniform(low, high, n))
    az = rng.uniform(0.0, 2.0 * np.pi, n)
    return np.stack([np.cos(e) * np.sin(az), np.sin(e), np.cos(e) * np.cos(az)], axis=1)


def test_map_is_looked_up_as_envmap_does(mi, rng):
    emitter, color, _, band_top, _ = _sky(mi)
    envmap = mi.load_dict({"type": "envmap", "bitmap": mi.Bitmap(color)})
    d = np.concatenate([_directions(rng, 2000, math.degrees(math.asin(band_top)) + 0.01, 90.0),
                        _directions(rng, 2000, -90.0, -0.01)])
    np.testing.assert_allclose(_eval(mi, emitter, d), _eval(mi, envmap, d), rtol=1e-5, atol=1e-6)


def test_band_is_read_in_sqrt_of_sine_elevation(mi, rng):
    """Between the horizon and the band's top the radiance is the band's, interpolated in √(sin e)."""
    emitter, _, _, band_top, _ = _sky(mi)
    d = _directions(rng, 2000, 0.0, math.degrees(math.asin(band_top)) - 1e-3)
    s = np.sqrt(np.clip(d[:, 1], 0.0, None) / band_top)
    got = _eval(mi, emitter, d)
    np.testing.assert_allclose(got[:, 0], 0.5 + 0.5 * s, rtol=1e-4, atol=1e-5)
    np.testing.assert_allclose(got[:, 2], 0.5 + 0.5 * s, rtol=1e-4, atol=1e-5)


def test_horizon_radiance_is_eval_at_the_lift(mi, rng):
    from oceanboat.plugins.sky_map import HORIZON_LIFT

    emitter, *_ = _sky(mi)
    az = rng.uniform(0.0, 2.0 * np.pi, 1000)
    flat = np.stack([np.sin(az), np.zeros_like(az), np.cos(az)], axis=1)
    lifted = flat + np.array([0.0, HORIZON_LIFT, 0.0])
    lifted /= np.linalg.norm(lifted, axis=1, keepdims=True)
    got = emitter.horizon_radiance(mi.Vector3f(3 * flat[:, 0], -0.4 + 0 * flat[:, 1], 3 * flat[:, 2]))
    got = np.stack([np.array(got[i]) for i in range(3)], axis=-1)
    np.testing.assert_allclose(got, _eval(mi, emitter, lifted), rtol=1e-4, atol=1e-6)


def test_sampled_weight_is_radiance_over_density(mi, rng):
    """sample_direction's weight = eval(d) / pdf(d), with the pdf that pdf_direction gives."""
    import drjit as dr

    emitter, *_ = _sky(mi)
    n = 4000
    it = dr.zeros(mi.Interaction3f, n)
    sample = mi.Point2f(rng.uniform(size=n), rng.uniform(size=n))
    ds, weight = emitter.sample_direction(it, sample)
    pdf = emitter.pdf_direction(it, ds)
    d = np.stack([np.array(ds.d[i]) for i in range(3)], axis=-1)
    w = np.stack([np.array(weight[i]) for i in range(3)], axis=-1)
    np.testing.assert_allclose(np.array(ds.pdf), np.array(pdf), rtol=1e-4)
    np.testing.assert_allclose(w * np.array(pdf)[:, None], _eval(mi, emitter, d), rtol=1e-3,
                               atol=1e-6)
    assert float(np.array(ds.dist).min()) > 1e7  # shadow rays reach past the sun proxy


@pytest.mark.parametrize("integrator", ["path", "direct"])
def test_renders_as_envmap_away_from_the_horizon(mi, integrator):
    """A diffuse plane lit by sky_map and by envmap of the same map: the same picture, within noise."""
    emitter, color, band, band_top, _ = _sky(mi)

    def scene(sky):
        t = mi.ScalarTransform4f()
        return mi.load_dict({
            "type": "scene", "integrator": {"type": integrator},
            "sensor": {"type": "perspective", "fov": 40,
                       "to_world": t.look_at(origin=[0, 3, -3], target=[0, 0, 0], up=[0, 1, 0]),
                       "film": {"type": "hdrfilm", "width": 24, "height": 16},
                       "sampler": {"type": "independent", "sample_count": 256}},
            "sky": sky,
            "floor": {"type": "rectangle", "to_world": t.rotate([1, 0, 0], -90).scale(2),
                      "bsdf": {"type": "diffuse"}}})

    flat_band = np.repeat(np.repeat(color[16:17], 2, axis=1), band.shape[0], axis=0)  # band = horizon row
    ours = scene({"type": "sky_map", "bitmap": mi.Bitmap(color), "band": mi.Bitmap(flat_band),
                  "band_top": band_top})
    stock = scene({"type": "envmap", "bitmap": mi.Bitmap(color)})
    a, b = np.array(mi.render(ours, seed=1)), np.array(mi.render(stock, seed=2))
    assert abs(a.mean() / b.mean() - 1.0) < 0.03


def _folding_sky(mi, fold_above):
    emitter, color, band, band_top, _ = _sky(mi)
    return mi.load_dict({"type": "sky_map", "bitmap": mi.Bitmap(color), "band": mi.Bitmap(band),
                         "band_top": band_top, "fold_above": fold_above})


def test_above_fold_the_sampling_keeps_to_the_upper_hemisphere_and_stays_consistent(mi, rng):
    """From points above ``fold_above`` every sampled direction is above the horizon; the density
    that sample_direction reports is pdf_direction's (0 below the horizon) and integrates to 1
    over the upper hemisphere (E[1/p] = 2π); the weight is radiance / density; and the weights'
    mean is ∫ L dω over the upper hemisphere (quadrature of the emitter's own radiance). Below
    ``fold_above`` nothing changes."""
    import drjit as dr

    emitter = _folding_sky(mi, 1.0)
    n = 1 << 16
    it = dr.zeros(mi.Interaction3f, n)
    it.p = mi.Point3f(0.0, 2.0, 0.0)
    sample = mi.Point2f(rng.uniform(size=n), rng.uniform(size=n))
    ds, weight = emitter.sample_direction(it, sample)
    d = np.stack([np.array(ds.d[i]) for i in range(3)], axis=-1)
    assert d[:, 1].min() >= 0.0
    pdf = np.array(emitter.pdf_direction(it, ds))
    np.testing.assert_allclose(np.array(ds.pdf), pdf, rtol=1e-5)
    w = np.stack([np.array(weight[i]) for i in range(3)], axis=-1)
    radiance = _eval(mi, emitter, d)
    np.testing.assert_allclose(w * pdf[:, None], radiance, rtol=1e-3, atol=1e-6)
    assert np.mean(1.0 / pdf) == pytest.approx(2.0 * math.pi, rel=0.02)
    # ∫ L dω over the upper hemisphere by the midpoint rule (elevation × azimuth, 400 × 400).
    e = (np.arange(400) + 0.5) / 400 * 0.5 * math.pi
    az = (np.arange(400) + 0.5) / 400 * 2.0 * math.pi
    E, AZ = np.meshgrid(e, az, indexing="ij")
    grid = np.stack([np.cos(E) * np.sin(AZ), np.sin(E), np.cos(E) * np.cos(AZ)], axis=-1).reshape(-1, 3)
    cell = (0.5 * math.pi / 400) * (2.0 * math.pi / 400) * np.cos(E).ravel()
    expected = (_eval(mi, emitter, grid) * cell[:, None]).sum(axis=0)
    np.testing.assert_allclose(w.mean(axis=0), expected, rtol=0.02)
    below = mi.DirectionSample3f(ds)
    below.d = mi.Vector3f(d[:, 0], -np.maximum(d[:, 1], 1e-3), d[:, 2])
    assert np.array(emitter.pdf_direction(it, below)).max() == 0.0
    # Below fold_above: the inner envmap's sampling, lower hemisphere included.
    it.p = mi.Point3f(0.0, 0.5, 0.0)
    ds_low, _ = emitter.sample_direction(it, sample)
    plain, _ = _folding_sky(mi, math.inf).sample_direction(it, sample)
    np.testing.assert_allclose(np.array(ds_low.pdf), np.array(plain.pdf), rtol=1e-6)
    assert np.array(ds_low.d[1]).min() < -0.5


@pytest.mark.parametrize("integrator", ["path", "hazy_path"])
def test_folding_keeps_the_picture(mi, integrator):
    """A Lambert cube standing on a black ground (the sea's stand-in, which blocks the sky below
    the horizon), lit by the test sky: the same mean with the sampling folded above the ground as
    without, within 4 standard errors of the difference (64 spp, 6 seeds each)."""
    def scene(fold_above):
        t = mi.ScalarTransform4f()
        return mi.load_dict({
            "type": "scene", "integrator": {"type": integrator, "max_depth": 3},
            "sensor": {"type": "perspective", "fov": 30,
                       "to_world": t.look_at(origin=[3, 2, -3], target=[0, 0.8, 0], up=[0, 1, 0]),
                       "film": {"type": "hdrfilm", "width": 16, "height": 12},
                       "sampler": {"type": "independent", "sample_count": 64}},
            "sky": {"type": "sky_map", "bitmap": mi.Bitmap(_sky(mi)[1]), "band": mi.Bitmap(_sky(mi)[2]),
                    "band_top": _sky(mi)[3], "fold_above": fold_above},
            "cube": {"type": "cube", "to_world": t.translate([0, 1.0, 0]).scale(0.6),
                     "bsdf": {"type": "diffuse", "reflectance": {"type": "rgb", "value": 0.7}}},
            "ground": {"type": "rectangle", "to_world": t.rotate([1, 0, 0], -90).scale(1000),
                       "bsdf": {"type": "diffuse", "reflectance": {"type": "rgb", "value": 0.0}}}})

    folded, plain = scene(0.05), scene(math.inf)
    a = np.array([np.array(mi.render(folded, seed=s))[..., :3].mean() for s in range(6)])
    b = np.array([np.array(mi.render(plain, seed=s + 10))[..., :3].mean() for s in range(6)])
    error = math.sqrt(a.var(ddof=1) / a.size + b.var(ddof=1) / b.size)
    assert abs(a.mean() - b.mean()) < 4.0 * error
