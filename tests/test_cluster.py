"""oceanboat.jobs.cluster: frames and bands rendered on a local Dask cluster (SPEC §13)."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from oceanboat.jobs import cluster
from oceanboat.jobs.animation import animate
from oceanboat.scene.errors import OceanboatError, ParameterError
from oceanboat.scene.model import apply_overrides, default_scene

SMALL = {"render.width": 48, "render.height": 27, "render.spp": 4, "animation.frames": 4,
         "animation.dt": 0.5, "camera.follow_boat": True}


def test_band_rows_cover_the_picture_once():
    for height, bands in ((27, 4), (5, 8), (720, 3), (1, 1)):
        rows = cluster.band_rows(height, bands)
        assert rows[0][0] == 0 and sum(n for _, n in rows) == height
        assert all(a + n == b for (a, n), (b, _) in zip(rows[:-1], rows[1:], strict=True))
        assert all(n >= 1 for _, n in rows) and len(rows) == min(bands, height)


def test_animation_on_two_workers_is_the_animation_of_one_process(tmp_path):
    """Same frames, pixel for pixel: a frame does not depend on where it is rendered."""
    scene = apply_overrides(default_scene(), SMALL)
    here = animate(scene, tmp_path / "here", progress=False)
    there = animate(scene, tmp_path / "dask", progress=False, dask="local", workers=2)
    assert there.rendered == list(range(4)) and [t.index for t in there.timings] == [0, 1, 2, 3]
    for a, b in zip(here.frames, there.frames, strict=True):
        assert np.array_equal(np.asarray(Image.open(a)), np.asarray(Image.open(b))), b.name


def test_bands_on_two_workers_are_the_rows_of_one_process(mi):
    from oceanboat.rendering.renderer import Renderer

    scene = apply_overrides(default_scene(), {**SMALL, "render.aovs": True})
    client = cluster.open_client("local", 2)
    try:
        joined = cluster.render_bands(client, scene, bands=3)
    finally:
        cluster.close_client(client)
    renderer = Renderer(scene)
    parts = [renderer.render_rows(first, rows) for first, rows in cluster.band_rows(27, 3)]
    assert joined.image.shape == (27, 48, 3)
    assert np.array_equal(joined.image, np.concatenate([p.image for p in parts]))
    for name in ("depth.Y", "boat.Y", "normal.Y"):
        assert np.array_equal(joined.layers[name], np.concatenate([p.layers[name] for p in parts]))
    # Bands sample differently from one whole picture, but show the same thing.
    whole = renderer.render().image
    assert joined.image.mean() == pytest.approx(whole.mean(), rel=0.02)


def test_an_unreachable_scheduler_is_a_clear_error(monkeypatch):
    monkeypatch.setattr(cluster, "CONNECT_TIMEOUT_S", 1.0)
    with pytest.raises(OceanboatError) as error:
        cluster.open_client("tcp://127.0.0.1:9")
    assert error.value.key == "dask_unreachable"
    assert "tcp://127.0.0.1:9" in error.value.message("en")
    assert "--dask local" in error.value.message("ru")


@pytest.mark.parametrize("dask, workers", [(None, 2), ("tcp://127.0.0.1:9", 2)])
def test_workers_belong_to_a_local_cluster(tmp_path, dask, workers):
    scene = apply_overrides(default_scene(), SMALL)
    with pytest.raises(ParameterError) as error:
        animate(scene, tmp_path, progress=False, dask=dask, workers=workers)
    assert error.value.parameter == "workers"  # the library's keyword; the CLI says --workers
    assert not list(tmp_path.iterdir())


def test_a_scheduler_address_is_used(tmp_path):
    """--dask ADDRESS: the frames go to that scheduler's workers (here a local one, by address)."""
    from distributed import LocalCluster

    scene = apply_overrides(default_scene(), {**SMALL, "animation.frames": 2})
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                      dashboard_address=None) as scheduler:
        result = animate(scene, tmp_path, progress=False, dask=scheduler.scheduler_address)
        assert result.rendered == [0, 1] and all(p.is_file() for p in result.frames)
        assert len(scheduler.workers) == 1  # closing the client left the cluster running
