"""``oceanboat bench``: the fit, and a tiny run that writes the JSON and the plot."""

from __future__ import annotations

import json

import numpy as np
import pytest

from oceanboat.jobs import bench


def test_linear_fit_recovers_a_line():
    pixels = np.array([1e5, 4e5, 9e5, 2e6])
    fit = bench.linear_fit(pixels, 0.3 + 2.5e-6 * pixels)
    assert fit["slope_s_per_megapixel"] == pytest.approx(2.5)
    assert fit["intercept_s"] == pytest.approx(0.3) and fit["r2"] == pytest.approx(1.0)


def test_tiny_bench_writes_json_and_plot(mi, tmp_path, monkeypatch):
    from PIL import Image

    monkeypatch.setattr(bench, "QUICK_SIZES", ((32, 18), (64, 36), (96, 54)))
    result = bench.run_bench(tmp_path, quick=True, progress=False)
    saved = json.loads((tmp_path / "bench.json").read_text())
    assert len(saved["rows"]) == 6 and saved["spp"] == 8
    assert {r["textured"] for r in saved["rows"]} == {False, True}
    assert all(r["seconds"] > 0 for r in saved["rows"])
    assert np.isfinite(result["texture_overhead"])
    with Image.open(tmp_path / "bench.png") as plot:
        assert plot.size[0] > 300
