"""Figure docs/foam.png: whitecap coverage against Monahan & O'Muircheartaigh 1980 (SPEC §16).

Ours: :func:`oceanboat.sea.foam.coverage_fraction` (the mean cover of the water) on a
256² lattice of the largest tile at t = 123.4 s, seeds 100–103 (not the calibration's
sample), with the one threshold THRESHOLD fitted at 10 m/s. Run
``python docs/scripts/plot_foam.py [output.png]``; ``--fit`` re-fits the threshold
(seeds FIT_SEEDS at 10 m/s) and prints it. No renderer needed.
"""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from oceanboat.scene.model import default_scene  # noqa: E402
from oceanboat.sea import foam  # noqa: E402
from oceanboat.sea.surface import ocean_for  # noqa: E402

WINDS = (3.0, 5.0, 7.5, 10.0, 12.5, 15.0, 17.5, 20.0)
SEEDS = (100, 101, 102, 103)


def _ocean(wind: float, seed: int):
    return ocean_for(default_scene().replace("water.model", "spectral").replace("wind.speed", wind)
                     .replace("water.seed", seed))


def fit() -> float:
    """The one threshold A [s], fitted at 10 m/s on the seeds FIT_SEEDS."""
    return foam.fit_threshold([_ocean(10.0, seed) for seed in foam.FIT_SEEDS])


def main(out: Path) -> None:
    u10 = np.array([foam.u10_of(_ocean(u, SEEDS[0])) for u in WINDS])
    ours = np.array([np.mean([foam.coverage_fraction(_ocean(u, s), 123.4, grid=256) for s in SEEDS])
                     for u in WINDS])
    u = np.linspace(2.0, 22.0, 200)
    fig, ax = plt.subplots(figsize=(7, 5))
    ax.semilogy(u, 100 * foam.monahan_fraction(u), "k-", label="Monahan & O'Muircheartaigh 1980")
    ax.fill_between(u, 70 * foam.monahan_fraction(u), 130 * foam.monahan_fraction(u), color="grey", alpha=0.2,
                    label="±30 %")
    ax.semilogy(u10, 100 * np.maximum(ours, 1e-6), "s", color="C3",
                label=f"oceanboat, one threshold A = {foam.THRESHOLD} s, T = {foam.DEFAULT_MEMORY} s (fit at 10 m/s)")
    ax.set_xlabel("U10 [m/s]")
    ax.set_ylabel("whitecap coverage W [%]")
    ax.set_ylim(1e-3, 30)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(loc="lower right", fontsize=8)
    ax.set_title("Whitecaps: the remembered squeeze of the choppy sea, one threshold")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    for w, a in zip(u10, ours, strict=True):
        sys.stdout.write(f"U10 {w:5.2f} m/s  Monahan {100 * foam.monahan_fraction(w):7.4f} %  "
                         f"ours {100 * a:7.4f} %  ratio {a / foam.monahan_fraction(w):5.2f}\n")


if __name__ == "__main__":
    if "--fit" in sys.argv[1:]:
        sys.stdout.write(f"THRESHOLD = {fit():.4f}  # s, fitted at wind.speed 10 m/s\n")
    else:
        main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).resolve().parents[1] / "foam.png")
