"""Figure docs/sky.png: twilight and aerial perspective (SPEC §18, docs/sky.md).

Left: the mean radiance of oceanboat's sky (upper hemisphere, the sun's 1°
excluded, luminance) against the sun's elevation, ``sky.model = "sunsky"``,
beside the USNO sky-illuminance curve (Janiczek & DeYoung 1987) it follows
below the horizon. Right: Koschmieder's transmittance exp(−3.912 d / V)
against d / V, with the contrast that ``whitted`` and ``hazy_path`` render for
a black target at d / V = 0.1, 0.3, 1 (tests/test_atmosphere.py).

Run ``python docs/scripts/plot_sky.py [output.png]`` (needs Mitsuba).
"""

from __future__ import annotations

import math
import sys
from pathlib import Path
from unittest import mock

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from oceanboat.rendering import mitsuba_scene as ms  # noqa: E402
from oceanboat.rendering.runtime import load_mitsuba  # noqa: E402
from oceanboat.scene.model import default_scene  # noqa: E402
from oceanboat.sky import envmap as skymod  # noqa: E402
from oceanboat.sky import twilight  # noqa: E402

LUMINANCE = np.array([0.2126, 0.7152, 0.0722])


def _sun(h_deg: float) -> np.ndarray:
    h = math.radians(h_deg)
    return np.array([0.3 * math.cos(h), math.sin(h), 0.954 * math.cos(h)])


def mean_sky(mi, elevation: float) -> float:
    sun = _sun(elevation)
    sun /= np.linalg.norm(sun)

    class Position:
        direction = sun
        elevation_deg = elevation

    with mock.patch.object(ms, "sun_position", lambda s: Position):
        light = ms.lighting(default_scene().replace("sky.model", "sunsky"), mi)
    d = skymod.envmap_directions(*skymod.ENVMAP_SIZE)
    keep = (d[..., 1] > 0) & (d @ sun < math.cos(math.radians(1.0)))
    theta = np.pi * np.arange(d.shape[0]) / (d.shape[0] - 1)  # envmap rows (oceanboat.sky.envmap)
    w = np.broadcast_to(np.sin(theta)[:, None], d.shape[:2])[keep]
    return float((light.environment[keep] @ LUMINANCE * w).sum() / w.sum())


def black_target_contrast(mi, integrator: str, ratio: float) -> float:
    visibility = 2000.0
    distance = ratio * visibility
    half = distance / 10.0
    scene = mi.load_dict({
        "type": "scene",
        "integrator": {"type": integrator, "max_depth": 4, "extinction": 3.912 / visibility},
        "sensor": {"type": "perspective", "fov": 40.0,
                   "to_world": mi.ScalarTransform4f().look_at(origin=[0, 0, 0], target=[1, 0, 0],
                                                            up=[0, 1, 0]),
                   "film": {"type": "hdrfilm", "width": 33, "height": 17,
                            "rfilter": {"type": "box"}}},
        "sky": {"type": "constant", "radiance": {"type": "rgb", "value": [0.7] * 3}},
        "target": {"type": "rectangle", "bsdf": {"type": "diffuse", "reflectance": {
            "type": "rgb", "value": [0.0] * 3}},
            "to_world": mi.ScalarTransform4f().translate([distance, 0, 0])
            .rotate([0, 1, 0], -90).scale(half)}})
    image = np.array(mi.render(scene, spp=4))[..., :3].mean(axis=-1)
    return float((image[0, 0] - image[8, 16]) / image[0, 0])


def main(out: Path) -> None:
    mi = load_mitsuba()
    fig, (ax_t, ax_k) = plt.subplots(1, 2, figsize=(12, 4.8))

    elevations = np.concatenate([np.linspace(-20, -1, 39), np.linspace(-0.75, 10, 44)])
    means = np.array([mean_sky(mi, h) for h in elevations])
    base = mean_sky(mi, twilight.TWILIGHT_BASE_ELEVATION_DEG)
    usno = twilight.usno_illuminance(elevations)[1]
    usno_scaled = usno / twilight.usno_illuminance(twilight.TWILIGHT_BASE_ELEVATION_DEG)[1] * base
    ax_t.semilogy(elevations, means, "C0", label="oceanboat sky (sunsky, twilight below 0.5°)")
    ax_t.semilogy(elevations, usno_scaled, "C1--",
                  label="USNO sky illuminance (Janiczek & DeYoung 1987), scaled")
    for edge, name in ((-6, "civil"), (-12, "nautical"), (-18, "astronomical")):
        ax_t.axvline(edge, color="grey", lw=0.7, ls=":")
        ax_t.text(edge + 0.3, 3e-11, name, rotation=90, fontsize=8, color="grey")
    ax_t.set_xlabel("sun elevation [deg]")
    ax_t.set_ylabel("mean sky luminance [kW m⁻² sr⁻¹]")
    ax_t.set_title("Twilight: continuous at 0°, falling to the night floor")
    ax_t.legend(fontsize=8, loc="lower right")

    x = np.linspace(0, 1.5, 200)
    ax_k.plot(x, np.exp(-3.912 * x), "k", label="Koschmieder exp(−3.912 d/V)")
    ax_k.axhline(0.02, color="grey", lw=0.7, ls=":")
    ax_k.text(1.02, 0.04, "2 % at d = V", fontsize=8, color="grey")
    for integrator, marker in (("whitted", "o"), ("hazy_path", "x")):
        ratios = [0.1, 0.3, 1.0]
        ax_k.plot(ratios, [black_target_contrast(mi, integrator, r) for r in ratios], marker,
                  ms=8, mfc="none", label=f"black target, {integrator}")
    ax_k.set_xlabel("distance / visibility")
    ax_k.set_ylabel("apparent contrast against the horizon sky")
    ax_k.set_title("Aerial perspective")
    ax_k.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=110)


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).parents[1] / "sky.png")
