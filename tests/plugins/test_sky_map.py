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
