"""The memory bound (issue 16): where the picture is held never changes a pixel.

``render.memory_limit`` decides whether the float picture is held in memory
or memory-mapped from a temporary file (:mod:`oceanboat.rendering.memory`); the bands a
picture is rendered in depend on its size alone. The peak memory of a
16384×16384 render under both bounds is measured by
``benchmarks/bench_memory.py`` (a benchmark, not a timed test).
"""

from __future__ import annotations

import numpy as np
import pytest

from oceanboat.rendering import memory, outputs
from oceanboat.rendering.renderer import Renderer, picture_bands
from oceanboat.scene.errors import ParameterError
from oceanboat.scene.model import default_scene


def _small(**changes):
    scene = default_scene()
    for name, value in {"render.width": 64, "render.height": 36, "render.spp": 2, **changes}.items():
        scene = scene.replace(name, value)
    return scene


def _limit_between(scene) -> float:
    """A bound [GB] that the memory-mapped render fits and the in-memory one does not."""
    p = memory.plan(scene.render)
    return (p.on_disk + p.picture / 2) / 1e9


def test_the_plan_of_a_16384_square_picture():
    render = _small(**{"render.width": 16384, "render.height": 16384, "render.spp": 1}).render
    p = memory.plan(render)
    assert p.picture == 16384 * 16384 * 3 * 4
    assert p.on_disk == p.in_memory - p.picture
    assert p.limit == memory.machine_memory() // 2  # the default: half of the machine's memory
    tight = memory.plan(_small(**{"render.width": 16384, "render.height": 16384,
                                  "render.spp": 1, "render.memory_limit": 4.0}).render)
    assert tight.picture_on_disk and tight.fits


def test_a_bound_below_what_one_band_needs_is_refused():
    with pytest.raises(ParameterError) as error:  # at the scene's boundary, before any render
        _small(**{"render.memory_limit": 0.05})
    assert error.value.parameter == "render.memory_limit"
    assert "needs at least" in str(error.value)


def test_the_bound_never_changes_a_pixel(tmp_path):
    scene = _small()
    mapped = scene.replace("render.memory_limit", _limit_between(scene))
    assert memory.plan(mapped.render).picture_on_disk
    assert not memory.plan(scene.render).picture_on_disk
    assert picture_bands(scene) == picture_bands(mapped)  # the bands follow the size alone
    in_memory, on_disk = Renderer(scene).render(), Renderer(mapped).render()
    assert isinstance(on_disk.image, np.memmap) and not isinstance(in_memory.image, np.memmap)
    assert np.array_equal(in_memory.image, on_disk.image)
    first, second = in_memory.save(tmp_path / "a.png"), on_disk.save(tmp_path / "b.png")
    assert first.read_bytes() == second.read_bytes()


def test_a_mapped_picture_leaves_no_file_behind(tmp_path, monkeypatch):
    monkeypatch.setenv("TMPDIR", str(tmp_path))
    monkeypatch.setattr(memory.tempfile, "tempdir", None)  # re-read TMPDIR
    array = memory.picture_array((300, 200, 3), on_disk=True)
    array[:] = 2.0
    assert list(tmp_path.iterdir()) == []  # unlinked as soon as it is mapped
    memory.release_rows(array, slice(0, 300))  # written out and dropped from memory ...
    assert float(array.sum()) == 2.0 * array.size  # ... and read back from the file


def _resident_file_bytes() -> int:
    text = open("/proc/self/status").read()
    return int(text.split("RssFile:")[1].split()[0]) * 1024


def test_rows_read_through_a_plain_view_are_dropped_too():
    """np.asarray of a memmap is a plain ndarray: its rows must still leave memory."""
    array = memory.picture_array((1024, 1024, 4), on_disk=True)
    array[:] = 1.0
    view = np.asarray(array)[..., :3]
    assert not isinstance(view, np.memmap)
    before = _resident_file_bytes()
    memory.release_rows(view, slice(0, 1024))
    assert before - _resident_file_bytes() > 0.9 * array.nbytes


def test_display_conversion_in_chunks_equals_the_whole(monkeypatch):
    radiance = np.random.default_rng(3).gamma(0.5, 0.05, size=(97, 61, 3)).astype(np.float32)
    whole = outputs._srgb8_of(radiance, 0.7, "agx")
    monkeypatch.setattr(memory, "CHUNK_PIXELS", 61 * 5 + 7)  # chunks of 5 rows
    assert len(memory.row_chunks(97, 61)) == 20
    assert np.array_equal(outputs.to_srgb8(radiance, 0.7, "agx"), whole)
