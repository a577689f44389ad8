"""The Markdown report of a comparison (:func:`oceanboat.jobs.comparison.compare`).

It embeds the images of the comparison folder by relative path and explains,
with the measured numbers, where the Whitted image differs from the path-traced
reference by design and where the two should agree.
"""

from __future__ import annotations

import math


def _f(value, digits: int = 4) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "–"
    return f"{value:.{digits}g}"


def _bias(region: dict) -> str:
    mean, ref = region.get("mean_luminance"), region.get("reference_mean_luminance")
    if mean is None or ref is None or ref == 0:
        return "–"
    return f"{100.0 * (mean - ref) / ref:+.1f} %"


def _table(metrics: dict, noise: dict) -> list[str]:
    rows = ["| region | pixels | RMSE | RMSE − noise | rel. MSE | MAE | RMSE (sRGB) | SSIM | FLIP "
            "| mean lum. | ref. mean lum. | bias |",
            "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"]
    for name, m in metrics.items():
        rows.append(f"| {name} | {m['pixels']} | {_f(m['rmse'])} | {_f(m['rmse_excess'])} "
                    f"| {_f(m['relmse'])} | {_f(m['mae'])} | {_f(m['rmse_display'])} "
                    f"| {_f(m['ssim'])} | {_f(m['flip'])} | {_f(m['mean_luminance'])} "
                    f"| {_f(m['reference_mean_luminance'])} | {_bias(m)} |")
    return rows


def _noise_table(noise: dict) -> list[str]:
    rows = ["| region | RMSE | rel. MSE | MAE | SSIM (half vs half) | FLIP (half vs half) |",
            "| --- | ---: | ---: | ---: | ---: | ---: |"]
    for name, n in noise.items():
        rows.append(f"| {name} | {_f(n['rmse'])} | {_f(n['relmse'])} | {_f(n['mae'])} "
                    f"| {_f(n['ssim_halves'])} | {_f(n['flip_halves'])} |")
    return rows


def _verdict(m: dict, n: dict) -> str:
    if m["rmse"] is None or n["rmse"] is None:
        return "no pixels"
    return f"{m['rmse'] / max(n['rmse'], 1e-30):.1f}× the reference's noise RMSE"



def _design_notes(w: dict, c: dict, n: dict) -> list[str]:
    """The report's bullets on where Whitted and the reference differ by design."""
    return [
        f"* **Sky** (classic {_verdict(w['sky'], n['sky'])}, consistent "
        f"{_verdict(c['sky'], n['sky'])}): escaped rays return the same environment map under both integrators, "
        "so the sky should agree up to pixel noise at the horizon and the sun disc.",
        f"* **Water** (classic {_verdict(w['water'], n['water'])}, bias "
        f"{_bias(w['water'])}; consistent {_verdict(c['water'], n['water'])}, bias "
        f"{_bias(c['water'])}): with a smooth water (the noise water without its roughness, the spectral sea with "
        "`water.roughness = false`) the water BSDF is a pair of Dirac lobes (exact Fresnel in both), "
        "so both integrators follow the same reflected and refracted rays; Whitted evaluates the "
        "first branching exactly, `path` picks one branch per sample (noise, no bias). "
        "What differs: the boat's reflection in the water carries the boat's own "
        "differences (below), and the sun glitter is a tiny, very bright disc seen by "
        "reflection — the largest squared errors of the image sit there, which is why "
        "RMSE in radiance is dominated by the glitter while the relative MSE and FLIP "
        "are not. With the water's roughness on (the default), both light-sample the glint, "
        "but Whitted's mirror ray sees the sky where `path` blurs it over the microfacet lobe "
        "and loses light at grazing views: the far water differs by design.",
        f"* **Boat** (classic bias {_bias(w['boat'])}, consistent bias {_bias(c['boat'])}): "
        "here Whitted differs by design. (1) The classic **ambient term** ka·I_a·C stands "
        "in for all indirect light; the reference integrates the real sky light over the "
        "hemisphere and the light bounced off the water and off the other parts of the boat. "
        "The consistent mode drops the ambient term and keeps only direct sunlight, so "
        "surfaces facing away from the sun turn black there while the reference shows them "
        "lit by the sky: the consistent image is darker on the boat, the classic one may be "
        "brighter or darker depending on ka. (2) **No caustics**: the sun's light reflected "
        "or refracted by the water onto the hull exists only in the reference. (3) **Phong "
        "instead of microfacets**: Whitted shades the original's Phong lobe — the "
        "unnormalised ks·(R·V)^p in the classic mode, normalised Phong in the consistent "
        "mode — while the reference's boat is made of stock Mitsuba BSDFs with the same lobe "
        "weights (`render.boat_bsdf = \"microfacet\"`: Lambert, a Beckmann microfacet lobe "
        "of α = 1/√(2p + 1) with shadowing-masking, a near-perfect mirror of α = 10⁻³), the "
        "model `oceanboat export` writes too; highlights differ in shape and strength. (4) **Fresnel**: the "
        "boat's mirror term is a fixed kr in both; on the water both use the exact "
        "dielectric Fresnel term.",
        "",
        "Differences that remain in the consistent mode on smooth water and on the sky, beyond "
        "the noise, are not by design: their cause is worth finding.",
        "",
    ]

def markdown(result: dict) -> str:
    """The report of a comparison as Markdown (images by relative path)."""
    s = result["scene"]
    w, c, n = result["whitted"], result["consistent"], result["reference_noise"]
    files = result["files"]
    lines = [
        "# Whitted against the path-traced reference",
        "",
        f"Scene {s['width']}×{s['height']} pixels, Whitted {s['spp']} spp, reference "
        f"(Mitsuba `path`, max depth {s['max_depth']}) {s['ref_spp']} spp as two independent "
        f"halves of {s['ref_halves_spp'][0]} and {s['ref_halves_spp'][1]} spp, seed {s['seed']}. "
        "Radiance in kW m⁻² sr⁻¹; display-linear values are radiance · π · 2^exposure "
        "(a white Lambert surface under 1 kW m⁻² = 1).",
        "",
        f"![Whitted | consistent Whitted | reference]({files['side_by_side']})",
        "",
        "Left to right: classic Whitted (ambient term), physically consistent Whitted "
        "(`render.consistent = true`), path-traced reference.",
        "",
        f"![difference]({files['difference']}) ![FLIP]({files['flip']})",
        "",
        f"![consistent difference]({files['difference_consistent']})",
        "",
        "## Classic Whitted against the reference",
        "",
        *_table(w, n),
        "",
        "## Consistent Whitted against the reference",
        "",
        *_table(c, n),
        "",
        "## The reference's own noise",
        "",
        "Estimated from the difference of the two halves: the full reference's RMSE "
        "against the noise-free image is RMS(half₁ − half₂) · √(n₁n₂)/(n₁+n₂) (one half of "
        "the RMS for equal halves). \"RMSE − noise\" above is √(RMSE² − noise²). SSIM and FLIP "
        "of half against half are a floor for those metrics (each half is noisier than the "
        "full reference).",
        "",
        *_noise_table(n),
        "",
        "## Where they differ by design, and where they should agree",
        "",
        *_design_notes(w, c, n),
        "",
        f"Render times (s): {', '.join(f'{k} {v}' for k, v in result['seconds'].items())}.",
        "",
    ]
    return "\n".join(lines)
