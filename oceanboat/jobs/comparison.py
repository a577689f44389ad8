"""Whitted against a path-traced reference: images, metrics, noise and a report.

:func:`compare` renders one scene three times — ``whitted`` (classic, with
its ambient term), ``whitted`` in the physically consistent mode
(``render.consistent``) and Mitsuba's ``path`` (the reference, its boat in
stock microfacet BSDFs: ``render.boat_bsdf = "microfacet"``, the same as
``oceanboat export`` writes) — and writes,
into one folder (every file atomically, :mod:`oceanboat.rendering.outputs`):

* ``whitted.exr``, ``consistent.exr``, ``reference.exr``: linear radiance
  (kW m⁻² sr⁻¹); ``whitted.exr`` carries the AOVs (depth, normal, boat mask);
* ``difference.png``: heat map of |Δ| of the displayed luminance
  (:func:`oceanboat.rendering.outputs.display_rgb`, linear, 1 = white), Whitted vs
  reference, with a colour bar; ``difference_consistent.png`` the same for
  the consistent mode; ``flip.png``: the FLIP error map;
* ``side_by_side.png``: Whitted | consistent Whitted | reference, each W×H;
* ``metrics.json`` and ``report.md`` (:mod:`oceanboat.jobs.report`).

Metrics (whole image and per region ``boat``, ``water``, ``sky``):

* ``rmse``, ``mae``: on linear radiance [kW m⁻² sr⁻¹], all channels;
* ``relmse``: mean of (a − b)² / (b² + ε) (Rousselle et al. 2011) on the
  displayed linear values (:func:`oceanboat.rendering.outputs.display_rgb`: radiance ·
  π · 2^exposure, a white Lambert surface under 1 kW m⁻² = 1, highlights
  compressed into [0, 1]), ε = :data:`RELMSE_EPSILON`. On raw radiance one
  sun-glitter pixel (10⁴ times the sky) would outweigh the whole image;
* ``rmse_display``: RMSE of the displayed sRGB values in [0, 1];
* ``ssim``: scikit-image ``structural_similarity`` on the displayed sRGB
  images (data range 1, 7×7 Gaussian-free window, per channel);
* ``flip``: NVIDIA's FLIP (``flip_evaluator``, LDR mode, sRGB input, 67
  pixels per degree) on the displayed images;
* ``mean_luminance``: mean display-linear luminance of each image.

The reference's own noise comes from its two independent halves (see
:func:`reference_noise`).
"""

from __future__ import annotations

import json
import math
import time
from pathlib import Path

import numpy as np

from oceanboat.jobs import report
from oceanboat.rendering import mitsuba_scene as ms
from oceanboat.rendering import outputs
from oceanboat.rendering.progress import progress_bar
from oceanboat.rendering.renderer import Renderer, _check_scene
from oceanboat.scene.model import Scene, portable_dict
from oceanboat.scene.params import check_count

#: ε of the relative MSE, in display-linear units (white Lambert under 1 kW m⁻² = 1).
RELMSE_EPSILON = 1e-2
#: Rec. 709 luminance weights of linear sRGB.
LUMINANCE = np.array([0.2126, 0.7152, 0.0722])
#: Region names of the per-region metrics.
REGIONS = ("all", "boat", "water", "sky")
#: Range of --spp and --ref-spp (the reference is split in two halves: at least 2).
SPP_RANGE = (1, 65536)
REF_SPP_RANGE = (2, 65536)
#: Default reference samples per pixel (at least the Whitted spp).
DEFAULT_REF_SPP = 256
#: Seed offsets of the two reference halves, so that no render shares a sample
#: sequence with another (correlated jitter would hide part of the difference).
HALF_SEED_OFFSETS = (1_000_003, 2_000_003)


# -- metrics -----------------------------------------------------------------------------------

def display_linear(radiance: np.ndarray, exposure: float = 0.0) -> np.ndarray:
    """Radiance → display-linear values: radiance · π · 2^exposure, not tone-mapped."""
    return np.asarray(radiance, dtype=np.float64) * (math.pi * 2.0 ** exposure)


def display_srgb(radiance: np.ndarray, exposure: float = 0.0) -> np.ndarray:
    """Radiance → the displayed sRGB values in [0, 1] (as the PNGs show them)."""
    return outputs.srgb_encode(outputs.display_rgb(radiance, exposure)[..., :3])


def _mask(shape: tuple[int, ...], mask: np.ndarray | None) -> np.ndarray:
    return np.ones(shape[:2], dtype=bool) if mask is None else np.asarray(mask, dtype=bool)


def rmse(test: np.ndarray, reference: np.ndarray, mask: np.ndarray | None = None) -> float:
    """Root mean square error over the pixels of ``mask`` (H×W) and all channels."""
    m = _mask(test.shape, mask)
    if not m.any():
        return float("nan")
    d = np.asarray(test, dtype=np.float64)[m] - np.asarray(reference, dtype=np.float64)[m]
    return float(np.sqrt(np.mean(d * d)))


def mae(test: np.ndarray, reference: np.ndarray, mask: np.ndarray | None = None) -> float:
    """Mean absolute error over the pixels of ``mask`` and all channels."""
    m = _mask(test.shape, mask)
    if not m.any():
        return float("nan")
    d = np.asarray(test, dtype=np.float64)[m] - np.asarray(reference, dtype=np.float64)[m]
    return float(np.mean(np.abs(d)))


def relative_mse(test: np.ndarray, reference: np.ndarray, mask: np.ndarray | None = None,
                 epsilon: float = RELMSE_EPSILON) -> float:
    """Mean of (test − reference)² / (reference² + ε) over ``mask`` and channels."""
    m = _mask(test.shape, mask)
    if not m.any():
        return float("nan")
    t = np.asarray(test, dtype=np.float64)[m]
    r = np.asarray(reference, dtype=np.float64)[m]
    return float(np.mean((t - r) ** 2 / (r * r + epsilon)))


def ssim_map(test: np.ndarray, reference: np.ndarray) -> np.ndarray:
    """Per-pixel SSIM (H×W, mean over channels) of two images with values in [0, 1]."""
    from skimage.metrics import structural_similarity

    h, w = test.shape[:2]
    # skimage's default 7×7 window needs images at least that large.
    win = min(7, h, w)
    win -= 1 - win % 2
    _, full = structural_similarity(np.asarray(test, dtype=np.float64),
                                    np.asarray(reference, dtype=np.float64), data_range=1.0,
                                    channel_axis=2, win_size=max(win, 3), full=True)
    return full.mean(axis=2)


def flip_map(test: np.ndarray, reference: np.ndarray, ppd: float | None = None) -> np.ndarray:
    """Per-pixel LDR-FLIP error (H×W, in [0, 1]) of two sRGB images with values in [0, 1]."""
    import flip_evaluator

    parameters = {} if ppd is None else {"ppd": float(ppd)}
    error, _, _ = flip_evaluator.evaluate(
        np.ascontiguousarray(reference, dtype=np.float32),
        np.ascontiguousarray(test, dtype=np.float32), "LDR", inputsRGB=True,
        applyMagma=False, computeMeanError=False, parameters=parameters)
    return np.asarray(error, dtype=np.float64)[..., 0]


def _masked_mean(values: np.ndarray, mask: np.ndarray) -> float:
    return float(values[mask].mean()) if mask.any() else float("nan")


def image_metrics(test: np.ndarray, reference: np.ndarray, masks: dict[str, np.ndarray],
                  exposure: float = 0.0) -> dict[str, dict[str, float]]:
    """All metrics of ``test`` against ``reference`` (H×W×3 radiance), per region.

    Returns ``{region: {metric: value}}`` with the regions of ``masks``
    (boolean H×W each) and the keys listed in the module docstring, plus
    ``pixels`` (the region's pixel count).
    """
    t_lin, r_lin = display_linear(test, exposure), display_linear(reference, exposure)
    t_disp = outputs.display_rgb(test, exposure)
    r_disp = outputs.display_rgb(reference, exposure)
    t_srgb, r_srgb = display_srgb(test, exposure), display_srgb(reference, exposure)
    ssim = ssim_map(t_srgb, r_srgb)
    flip = flip_map(t_srgb, r_srgb)
    result = {}
    for name, mask in masks.items():
        result[name] = {
            "pixels": int(mask.sum()),
            "rmse": rmse(test, reference, mask),
            "relmse": relative_mse(t_disp, r_disp, mask),
            "mae": mae(test, reference, mask),
            "rmse_display": rmse(t_srgb, r_srgb, mask),
            "ssim": _masked_mean(ssim, mask),
            "flip": _masked_mean(flip, mask),
            "mean_luminance": _masked_mean(t_lin @ LUMINANCE, mask),
            "reference_mean_luminance": _masked_mean(r_lin @ LUMINANCE, mask),
        }
    return result


def reference_noise(half_a: np.ndarray, half_b: np.ndarray, spp_a: int, spp_b: int,
                    masks: dict[str, np.ndarray], exposure: float = 0.0) -> dict:
    """The noise of the full reference, estimated from two independent halves.

    The reference is R = (n_a R_a + n_b R_b)/(n_a + n_b). Per pixel, with σ²
    the variance of one sample, Var(R_a − R_b) = σ²(1/n_a + 1/n_b) and
    Var(R) = σ²/(n_a + n_b), so

        Var(R) = Var(R_a − R_b) · n_a n_b / (n_a + n_b)²   (= ¼ for equal halves),

    and the expected mean square error of R against the noise-free image is
    E[(R_a − R_b)²] · n_a n_b / (n_a + n_b)². Hence ``rmse`` = RMS(R_a − R_b) ·
    sqrt(n_a n_b)/(n_a + n_b) (RMS/2 for equal halves), the RMSE the
    reference itself has; ``relmse`` likewise. ``mae`` is the mean of
    |R_a − R_b| · sqrt(n_a n_b)/(n_a + n_b), which equals E|R − truth| for
    noise of one symmetric shape at every sample count (exact for Gaussian
    noise; approximate for the heavy-tailed noise of the sun glitter). A Whitted image that equals the
    noise-free reference still shows RMSE ≈ sqrt(rmse_ref² + its own noise²).
    SSIM and FLIP are not additive: ``ssim_halves``/``flip_halves`` compare
    the two halves with each other, a floor for the metric (half-spp
    against half-spp: noisier than the full reference).
    """
    factor = math.sqrt(spp_a * spp_b) / (spp_a + spp_b)
    diff = (np.asarray(half_a, np.float64) - np.asarray(half_b, np.float64)) * factor
    full = (spp_a * np.asarray(half_a, np.float64) + spp_b * np.asarray(half_b, np.float64)) / (
        spp_a + spp_b)
    zero = np.zeros_like(diff)
    # The noise of the displayed values: each half mapped, their difference scaled.
    d_disp = (outputs.display_rgb(half_a, exposure) - outputs.display_rgb(half_b, exposure)) * factor
    r_disp = outputs.display_rgb(full, exposure)
    a_srgb, b_srgb = display_srgb(half_a, exposure), display_srgb(half_b, exposure)
    ssim = ssim_map(a_srgb, b_srgb)
    flip = flip_map(a_srgb, b_srgb)
    result = {}
    for name, mask in masks.items():
        result[name] = {
            "rmse": rmse(diff, zero, mask),
            "relmse": float(np.mean((d_disp[mask] ** 2) / (r_disp[mask] ** 2 + RELMSE_EPSILON)))
            if mask.any() else float("nan"),
            "mae": mae(diff, zero, mask),
            "ssim_halves": _masked_mean(ssim, mask),
            "flip_halves": _masked_mean(flip, mask),
        }
    return result


def excess_rmse(measured: float, noise: float) -> float:
    """sqrt(max(0, measured² − noise²)): the RMSE left once the reference's noise is removed."""
    return math.sqrt(max(0.0, measured * measured - noise * noise))


# -- regions -----------------------------------------------------------------------------------

def region_masks(scene: Scene, layers: dict[str, np.ndarray], mi) -> dict[str, np.ndarray]:
    """Boolean H×W masks ``all``, ``boat``, ``water``, ``sky`` of a rendered scene.

    ``boat``: the ``boat.Y`` AOV (pixel coverage by the boat, averaged over
    the samples) above one half. ``water`` / ``sky``: the rest, split by
    whether the camera ray through the pixel centre meets the plane y = 0
    in front of the camera (for a camera above the water: it points below the
    horizon). This is exact geometry, independent of the AOVs' values on the
    sky and of the bump map, and the sun disc counts as sky.
    """
    r = scene.render
    boat = np.asarray(layers["boat.Y"]) > 0.5

    sensor = mi.load_dict(ms.sensor_dict(mi, scene))
    ys, xs = np.meshgrid(np.arange(r.height), np.arange(r.width), indexing="ij")
    uv = mi.Point2f(((xs.ravel() + 0.5) / r.width).astype(np.float32),
                    ((ys.ravel() + 0.5) / r.height).astype(np.float32))
    ray, _ = sensor.sample_ray(0.0, 0.5, uv, mi.Point2f(0.5, 0.5))
    dy = np.array(ray.d.y).reshape(r.height, r.width)
    cam_y = float(scene.camera.position[1])
    hits_water = (dy < 0.0) if cam_y >= 0.0 else (dy > 0.0)
    return {"all": np.ones_like(boat), "boat": boat,
            "water": hits_water & ~boat, "sky": ~hits_water & ~boat}


# -- pictures ----------------------------------------------------------------------------------

def _save_pil(path: Path, pixels: np.ndarray) -> None:
    from PIL import Image

    outputs.atomic_write(path, lambda tmp: Image.fromarray(pixels, "RGB").save(tmp, format="PNG"))


def save_side_by_side(path: Path, images: list[np.ndarray], exposure: float) -> Path:
    """Images (H×W×3 radiance) next to each other as one sRGB PNG of (n·W)×H."""
    _save_pil(Path(path), np.concatenate([outputs.to_srgb8(im, exposure) for im in images],
                                         axis=1))
    return Path(path)


def save_heat_map(path: Path, values: np.ndarray, label: str, title: str,
                  vmax: float | None = None) -> Path:
    """A heat map (magma) of ``values`` (H×W) with a colour bar, as a PNG (matplotlib, Agg)."""
    import io

    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    h, w = values.shape
    scale = max(1.0, 640.0 / w)
    figure = Figure(figsize=(w * scale / 100.0 + 1.6, h * scale / 100.0 + 0.7), dpi=100)
    FigureCanvasAgg(figure)
    axes = figure.add_axes([0.02, 0.04, 0.78 * 1.0, 0.86])
    # The 99th percentile: a few glitter pixels would otherwise flatten the scale.
    top = float(vmax) if vmax is not None else float(np.percentile(values, 99.0) or 1e-6)
    shown = axes.imshow(values, cmap="magma", vmin=0.0, vmax=max(top, 1e-6),
                        interpolation="nearest")
    axes.set_axis_off()
    axes.set_title(title, fontsize=9)
    bar = figure.colorbar(shown, ax=axes, fraction=0.046, pad=0.02)
    bar.set_label(label, fontsize=8)
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png")
    outputs.atomic_write_bytes(Path(path), buffer.getvalue())
    return Path(path)


# -- the comparison ----------------------------------------------------------------------------

def _finite(data):
    """Replace non-finite floats by None so that metrics.json is strict JSON."""
    if isinstance(data, dict):
        return {k: _finite(v) for k, v in data.items()}
    if isinstance(data, float) and not math.isfinite(data):
        return None
    return data


def compare(scene: Scene, out_dir: str | Path, *, spp: int | None = None,
            ref_spp: int | None = None, progress: bool | None = None) -> dict:
    """Render ``scene`` with ``whitted`` (classic and consistent) and ``path``; write the results.

    Parameters
    ----------
    scene
        A validated scene; its integrator, consistency and boat-BSDF settings
        are replaced, everything else (geometry, material coefficients,
        emitters, size, max depth, sampler) is shared by the three renders.
    out_dir
        Output folder (created if needed); earlier files are replaced
        atomically, one by one.
    spp
        Samples per pixel of the Whitted renders, 1–65536 (default ``render.spp``).
    ref_spp
        Samples per pixel of the reference, 2–65536 (default: max(256, spp)),
        rendered as two independent halves.
    progress
        A progress bar on stderr over the four renders (default: only on a terminal).

    Returns
    -------
    dict
        The contents of ``metrics.json``.

    Raises
    ------
    ParameterError
        ``spp`` / ``ref_spp`` out of range.
    """

    _check_scene(scene)
    spp = check_count(scene.render.spp if spp is None else spp, "spp", *SPP_RANGE)
    ref_spp = check_count(max(DEFAULT_REF_SPP, spp) if ref_spp is None else ref_spp,
                          "ref_spp", *REF_SPP_RANGE)
    out = Path(out_dir)
    with progress_bar(4, unit="render", desc="oceanboat compare", enabled=progress) as bar:
        renders = _comparison_renders(scene, spp, ref_spp, bar)
    result = _comparison_metrics(scene, renders, spp, ref_spp)
    result["files"] = _comparison_files(scene, out, renders)
    outputs.atomic_write_bytes(out / "metrics.json",
                               (json.dumps(result, indent=1) + "\n").encode("utf-8"))
    outputs.atomic_write_bytes(out / "report.md", report.markdown(result).encode("utf-8"))
    return result


def _comparison_renders(scene: Scene, spp: int, ref_spp: int, bar) -> dict:
    """The Whitted, consistent-Whitted and two path-traced half renders, with their timings."""

    seed = scene.render.seed
    timings = {}

    def timed(name, scene_, **kwargs):
        start = time.perf_counter()
        result = Renderer(scene_).render(**kwargs)
        timings[name] = round(time.perf_counter() - start, 3)
        bar.update(1)
        return result

    phong = scene.replace("render.boat_bsdf", "phong").replace("render.integrator", "whitted")
    whitted = timed("whitted", phong.replace("render.consistent", False)
                    .replace("render.aovs", True), spp=spp)
    consistent = timed("consistent", phong.replace("render.consistent", True)
                       .replace("render.aovs", False), spp=spp)
    path_scene = (scene.replace("render.integrator", "path").replace("render.aovs", False)
                  .replace("render.boat_bsdf", "microfacet"))
    spp_a = ref_spp // 2
    spp_b = ref_spp - spp_a
    renderer = Renderer(path_scene)
    start = time.perf_counter()
    half_a = renderer.render(seed=(seed + HALF_SEED_OFFSETS[0]) % 2**31, spp=spp_a).image
    bar.update(1)
    half_b = renderer.render(seed=(seed + HALF_SEED_OFFSETS[1]) % 2**31, spp=spp_b).image
    bar.update(1)
    timings["reference"] = round(time.perf_counter() - start, 3)
    reference = ((spp_a * half_a.astype(np.float64) + spp_b * half_b.astype(np.float64))
                 / ref_spp).astype(np.float32)
    return {"whitted": whitted, "consistent": consistent, "half_a": half_a, "half_b": half_b,
            "halves_spp": (spp_a, spp_b), "reference": reference, "timings": timings,
            "mi": renderer.mi}


def _comparison_metrics(scene: Scene, renders: dict, spp: int, ref_spp: int) -> dict:
    """``metrics.json`` without its file list: per-region metrics, the reference's noise, timings."""
    exposure = scene.render.exposure
    whitted, consistent, reference = renders["whitted"], renders["consistent"], renders["reference"]
    spp_a, spp_b = renders["halves_spp"]
    masks = region_masks(scene, whitted.layers, renders["mi"])
    noise = reference_noise(renders["half_a"], renders["half_b"], spp_a, spp_b, masks, exposure)
    metrics_w = image_metrics(whitted.image, reference, masks, exposure)
    metrics_c = image_metrics(consistent.image, reference, masks, exposure)
    for metrics in (metrics_w, metrics_c):
        for name, values in metrics.items():
            values["rmse_excess"] = excess_rmse(values["rmse"], noise[name]["rmse"])
    r = scene.render
    return _finite({
        "scene": {"width": r.width, "height": r.height, "spp": spp, "ref_spp": ref_spp,
                  "ref_halves_spp": [spp_a, spp_b], "seed": r.seed, "max_depth": r.max_depth,
                  "exposure": exposure},
        "units": {"rmse": "kW m^-2 sr^-1", "mae": "kW m^-2 sr^-1",
                  "relmse": f"display_rgb [0, 1], epsilon = {RELMSE_EPSILON:g}",
                  "rmse_display": "sRGB [0, 1]", "ssim": "sRGB [0, 1], scikit-image",
                  "flip": "LDR-FLIP, flip-evaluator"},
        "whitted": metrics_w,
        "consistent": metrics_c,
        "reference_noise": noise,
        "seconds": renders["timings"],
        "files": {},
    })


def _comparison_files(scene: Scene, out: Path, renders: dict) -> dict[str, str]:
    """Write the EXRs, the side-by-side and the heat maps; their names by kind."""

    exposure = scene.render.exposure
    whitted, consistent, reference = renders["whitted"], renders["consistent"], renders["reference"]
    metadata = {"oceanboat_scene": portable_dict(scene)}
    files = {
        "whitted": outputs.save_exr(out / "whitted.exr", whitted.image, whitted.layers, metadata),
        "consistent": outputs.save_exr(out / "consistent.exr", consistent.image, None, metadata),
        "reference": outputs.save_exr(out / "reference.exr", reference, None, metadata),
        "side_by_side": save_side_by_side(out / "side_by_side.png",
                                          [whitted.image, consistent.image, reference], exposure),
    }
    shown_ref = outputs.display_rgb(reference, exposure) @ LUMINANCE
    diff = np.abs(outputs.display_rgb(whitted.image, exposure) @ LUMINANCE - shown_ref)
    files["difference"] = save_heat_map(
        out / "difference.png", diff, "|Δ displayed luminance| (linear, 1 = white)",
        "Whitted − reference")
    files["flip"] = save_heat_map(
        out / "flip.png", flip_map(display_srgb(whitted.image, exposure),
                                   display_srgb(reference, exposure)),
        "FLIP error", "FLIP: Whitted vs reference", vmax=1.0)
    cdiff = np.abs(outputs.display_rgb(consistent.image, exposure) @ LUMINANCE - shown_ref)
    files["difference_consistent"] = save_heat_map(
        out / "difference_consistent.png", cdiff, "|Δ displayed luminance| (linear, 1 = white)",
        "consistent Whitted − reference")
    names = {k: p.name for k, p in files.items()}
    names["metrics"] = "metrics.json"
    names["report"] = "report.md"
    return names
