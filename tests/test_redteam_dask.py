"""Same scene + seed ⇒ the same picture, on Dask too, whatever the number of workers (issue 16).

The bands of a picture are fixed by its size and samples per pixel
(:func:`oceanboat.rendering.renderer.picture_bands`) and each is seeded by its first
row (:func:`oceanboat.rendering.renderer.band_seed`), so ``--dask --workers 1``,
``--workers 2`` and one process write byte-identical files.
"""

from __future__ import annotations

import pytest

from oceanboat.cli import main
from oceanboat.rendering import memory
from oceanboat.rendering import renderer as rendering

SETS = ["--set", "render.width=48", "--set", "render.height=27", "--set", "render.spp=2"]


@pytest.fixture
def four_bands(monkeypatch):
    # Bands of 7 rows (48 × 2 samples each), so the picture has four of them; the
    # workers render each band whole, as this process does.
    monkeypatch.setattr(memory, "MAX_LANES", 48 * 2 * 7)
    return 4


def test_dask_and_one_process_give_identical_pictures(mi, tmp_path, capsys, four_bands):
    assert len(rendering._bands(48, 27, 2)) == four_bands
    outputs = {}
    for name, extra in [("one", []), ("w1", ["--dask", "local", "--workers", "1"]),
                        ("w2", ["--dask", "local", "--workers", "2"])]:
        path = tmp_path / f"{name}.png"
        assert main(["render", *SETS, "-o", str(path), *extra]) == 0, capsys.readouterr().err
        outputs[name] = path.read_bytes()
    assert outputs["one"] == outputs["w1"] == outputs["w2"]


def test_bands_do_not_repeat_one_sample_pattern():
    seeds = {rendering.band_seed(0, row) for row in range(0, 4096, 7)}
    assert len(seeds) == len(range(0, 4096, 7))
    assert rendering.band_seed(5, 0) == 5  # a one-band picture keeps its seed
