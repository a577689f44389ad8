"""The rendered sun glint of the spectral sea against Cox & Munk's formula (SPEC §15).

A glint-only scene — black sky, black deep water, no whitecaps, no boat in view, a camera
looking down at the sun's mirror point — is rendered; every pixel looking
down at least 15° is binned by the normalised slope r² = z_u²/σu² + z_c²/σc²
of the facet that mirrors it into the sun (0–4 in 8 bins), and the mean
rendered luminance of each bin is divided by the mean of Cox & Munk's
L = ρ_F E p / (4 cos θ_v cos⁴ β) over the same pixels
(:func:`oceanboat.sea.glint.glint_radiance`).

Run: ``python benchmarks/glint_cox_munk.py [--integrator whitted|path] [--spp N]``;
prints a table (and ``--json FILE``, ``--plot FILE.png``). The test
``tests/test_glint.py`` runs one small case of the same measurement.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np

import oceanboat
from oceanboat.sea.glint import glint_radiance

LUMINANCE = np.array([0.2126, 0.7152, 0.0722])
#: Local times (UTC+3, 15 July, 43.6 N 39.7 E) and the sun elevations they give.
SUN_TIMES = {"high": "2024-07-15T15:00:00+03:00", "low": "2024-07-15T18:00:00+03:00"}


def glint_scene(wind: float, sun_time: str, camera_height: float, width: int, height: int,
                spp: int, integrator: str, seed: int = 0, water_seed: int = 0, model: str = "spectral"):
    """The glint-only scene: camera aimed at the sun's mirror point on the flat sea.

    ``model = "noise"`` is the original's noise water with its roughness hand-off
    (its sea seed is the sampler's: the original had one seed)."""
    scene = oceanboat.default_scene()
    settings = {
        "water.model": model, "water.color": [0.0, 0.0, 0.0], "water.seed": water_seed,
        "water.foam": False,  # whitecaps are no glint (tests/test_whitecaps.py measures them)
        "atmosphere.aerial_perspective": False,  # Cox & Munk's formula has no air
        "sky.model": "constant", "sky.brightness": 0.0, "sky.ambient": 0.0,
        "wind.speed": wind, "sun.datetime": sun_time,
        "render.width": width, "render.height": height, "render.spp": spp,
        "render.integrator": integrator, "render.seed": water_seed if model == "noise" else seed,
        "render.max_depth": 2,
        "boat.position": [-5.0e4, 5.0e4],
    }
    for key, value in settings.items():
        scene = scene.replace(key, value)
    from oceanboat.sky.sun import scene_sun_position as sun_position

    sun = np.asarray(sun_position(scene).direction, dtype=float)
    horizontal = np.array([sun[0], 0.0, sun[2]]) / math.hypot(sun[0], sun[2])
    distance = camera_height * math.hypot(sun[0], sun[2]) / sun[1]
    target = horizontal * distance
    scene = scene.replace("camera.position", [0.0, camera_height, 0.0])
    scene = scene.replace("camera.target", target.tolist())
    scene = scene.replace("camera.fov", 60.0)
    return scene


def pixel_directions(renderer) -> np.ndarray:
    """World directions (H, W, 3) of the rays through the pixel centres."""
    mi = renderer.mi
    import drjit as dr

    sensor = renderer.mi_scene.sensors()[0]
    r = renderer.scene.render
    j, i = np.meshgrid(np.arange(r.height), np.arange(r.width), indexing="ij")
    film = mi.Point2f(((i.ravel() + 0.5) / r.width).astype(np.float32),
                      ((j.ravel() + 0.5) / r.height).astype(np.float32))
    ray, _ = sensor.sample_ray(mi.Float(0.0), mi.Float(0.5), film, mi.Point2f(0.5, 0.5))
    dr.eval(ray)
    d = np.stack([np.array(ray.d.x), np.array(ray.d.y), np.array(ray.d.z)], axis=-1)
    return d.reshape(r.height, r.width, 3)


def measure(wind: float, sun: str, camera_height: float, integrator: str = "path", spp: int = 64,
            width: int = 320, height: int = 240, seeds=(0,), bins: int = 8, model: str = "spectral") -> dict:
    """Rendered / Cox–Munk mean glint per r² bin, averaged over the sea seeds ``seeds``."""
    from oceanboat.rendering.mitsuba_scene import lighting
    from oceanboat.sea.spectrum import cox_munk_slope_variance
    from oceanboat.sea.surface import wind_toward

    edges = np.linspace(0.0, 4.0, bins + 1)
    rendered = np.zeros(bins)
    predicted = np.zeros(bins)
    counts = np.zeros(bins)
    for water_seed in seeds:
        scene = glint_scene(wind, SUN_TIMES[sun], camera_height, width, height, spp, integrator,
                            water_seed=water_seed, model=model)
        renderer = oceanboat.Renderer(scene)
        image = renderer.render().image.astype(float) @ LUMINANCE
        directions = pixel_directions(renderer).reshape(-1, 3)
        light = lighting(scene, renderer.mi)
        su2, sc2 = cox_munk_slope_variance(wind)
        expected, r2 = glint_radiance(directions, light.sun_direction,
                                   float(LUMINANCE @ light.sun_irradiance), su2, sc2,
                                   wind_toward(scene.wind.direction, scene.sun.rotation), scene.water.ior)
        down = -directions[:, 1] / np.linalg.norm(directions, axis=-1) >= math.sin(math.radians(15.0))
        which = np.digitize(r2, edges) - 1
        for b in range(bins):
            mask = down & (which == b)
            rendered[b] += image.ravel()[mask].sum()
            predicted[b] += expected[mask].sum()
            counts[b] += mask.sum()
    ratio = np.where(predicted > 0, rendered / np.maximum(predicted, 1e-30), np.nan)
    total = rendered.sum() / predicted.sum()
    return {"model": model, "wind": wind, "sun": sun, "camera_height": camera_height, "integrator": integrator,
            "spp": spp, "seeds": list(seeds), "r2_edges": edges.tolist(), "pixels": counts.tolist(),
            "ratio": ratio.tolist(), "total": float(total),
            "sun_elevation_deg": float(math.degrees(math.asin(light.sun_direction[1])))}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--integrator", default="path", choices=("path", "whitted"))
    parser.add_argument("--spp", type=int, default=64)
    parser.add_argument("--seeds", type=int, default=8)
    parser.add_argument("--near-seeds", type=int, default=48,
                        help="sea seeds for the 5 m camera, which sees less than one long wave")
    parser.add_argument("--json", type=Path)
    parser.add_argument("--plot", type=Path)
    args = parser.parse_args()
    results = []
    for wind in (5.0, 12.0):
        for sun in ("high", "low"):
            for height in (5.0, 100.0):
                if height < 10:
                    m = measure(wind, sun, height, args.integrator, args.spp, width=64, height=48,
                                seeds=range(args.near_seeds))
                else:
                    m = measure(wind, sun, height, args.integrator, args.spp, seeds=range(args.seeds))
                results.append(m)
                ratios = " ".join(f"{r:5.2f}" for r in m["ratio"])
                print(f"U={wind:4.1f} sun {sun:4s} ({m['sun_elevation_deg']:4.1f}°) h={height:5.0f} m "
                      f"{args.integrator}: total {m['total']:.3f}  bins {ratios}")
    if args.json:
        args.json.write_text(json.dumps(results, indent=1))
    if args.plot:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(7, 4))
        for m in results:
            centres = 0.5 * (np.array(m["r2_edges"][1:]) + np.array(m["r2_edges"][:-1]))
            ax.plot(centres, m["ratio"], marker="o",
                    label=f"U {m['wind']:.0f} m/s, sun {m['sun_elevation_deg']:.0f}°, h {m['camera_height']:.0f} m")
        ax.axhspan(0.85, 1.15, color="0.9", zorder=0)
        ax.axhline(1.0, color="k", lw=0.8)
        ax.set_xlabel("normalised facet slope r² = z_u²/σ_u² + z_c²/σ_c²")
        ax.set_ylabel("rendered / Cox–Munk mean glint")
        ax.set_title(f"Sun glint of the spectral sea vs Cox & Munk (1954), {args.integrator}")
        ax.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(args.plot, dpi=110)


if __name__ == "__main__":
    main()
