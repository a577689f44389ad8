"""Rendering on Dask: the frames of an animation and the bands of a large picture.

:func:`open_client` connects to a Dask scheduler (``address``) or starts a
local cluster of worker processes (``"local"``). :func:`animate_frames` renders
frames on the workers, one task per frame; :func:`render_bands` renders a
picture as bands of rows, one task per band, and joins them.

Each worker process keeps the Mitsuba scene of the last scene it was given
(:func:`worker_renderer`), so a worker's further frames are in-place updates
(``Renderer.update``) and its compiled kernels are reused, as in one process.
Workers write frames themselves (atomically) into the output folder, which a
real cluster must share (the same path on every worker); texture paths must
also resolve on the workers. Frames and bands are deterministic: the result
does not depend on which worker renders what.

Without Dask (the default of ``oceanboat render`` and ``animate``), one
process renders everything: Dr.Jit already uses every core of the machine,
so on one computer a local cluster only adds its start-up (about 1 s and a
scene load per worker); it pays on a real cluster.
"""

from __future__ import annotations

import hashlib
import json
import time
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from oceanboat.jobs.frames import FrameTiming, write_frame
from oceanboat.rendering.renderer import Renderer, RenderResult, picture_bands
from oceanboat.scene.errors import OceanboatError, ParameterError
from oceanboat.scene.params import check_count

#: Seconds to wait for a scheduler before giving up.
CONNECT_TIMEOUT_S = 10.0
#: Most local worker processes.
MAX_LOCAL_WORKERS = 64

_CACHE: dict[str, object] = {}  # in each worker process: the scene key → its Renderer


def open_client(address: str = "local", workers: int | None = None):
    """A ``distributed.Client``: a local cluster (``"local"``) or the scheduler at ``address``.

    Parameters
    ----------
    address
        ``"local"``: start worker processes on this machine; else a scheduler
        address such as ``tcp://10.0.0.5:8786``.
    workers
        Local worker processes, 1–64 (default: one per two cores, at least 1);
        each uses cores / workers threads for Dr.Jit. Only with ``"local"``.

    Raises
    ------
    ParameterError
        ``--workers`` out of range or given with an address.
    OceanboatError
        ``dask_unreachable``: no scheduler answered at ``address``.
    """
    import os

    from distributed import Client, LocalCluster

    if address == "local":
        cores = os.cpu_count() or 1
        count = (max(1, cores // 2) if workers is None
                 else check_count(workers, "workers", 1, MAX_LOCAL_WORKERS))
        import logging

        # silence_logs: a task's error reaches the user once, as oceanboat's message,
        # not also as the workers' logged remote tracebacks.
        cluster = LocalCluster(n_workers=count, threads_per_worker=1, processes=True,
                               dashboard_address=None, silence_logs=logging.CRITICAL,
                               env={"OCEANBOAT_THREADS": str(max(1, cores // count))})
        return Client(cluster)
    if workers is not None:
        raise ParameterError("workers", workers, "workers_local_only")
    try:
        return Client(address, timeout=CONNECT_TIMEOUT_S)
    except (OSError, TimeoutError, ValueError) as error:
        raise OceanboatError("dask_unreachable", address=address, detail=str(error)) from None


def close_client(client) -> None:
    """Close ``client`` and, if it started one, its local cluster."""
    cluster = client.cluster
    client.close()
    if cluster is not None:
        cluster.close()


def _scene_key(scene) -> str:
    return hashlib.sha256(json.dumps(scene.to_dict(), sort_keys=True, default=str)
                          .encode("utf-8")).hexdigest()


def worker_renderer(base, scene):
    """The worker's Renderer for the animation or picture ``base``, set to ``scene``.

    The first call for a ``base`` loads its Mitsuba scene; later calls update
    it in place. One scene is kept per worker process.
    """
    import os


    key = _scene_key(base)
    renderer = _CACHE.get(key)
    if renderer is None:
        threads = os.environ.get("OCEANBOAT_THREADS")
        if threads:
            import drjit as dr

            dr.set_thread_count(int(threads))
        _CACHE.clear()
        renderer = _CACHE[key] = Renderer(scene)
    elif renderer.scene != scene:
        renderer.update(scene)
    return renderer


def _frame_task(base, scene, index: int, n_frames: int, out_dir: str, exposure: float,
                key: str | None = None):
    """Worker side of :func:`animate_frames`: render and write one frame."""

    t0 = time.perf_counter()
    renderer = worker_renderer(base, scene)
    t1 = time.perf_counter()
    image = renderer.render().image
    t2 = time.perf_counter()
    write_frame(Path(out_dir), index, n_frames, image, exposure, key=key)
    return FrameTiming(index, t1 - t0, t2 - t1, time.perf_counter() - t2)


def animate_frames(client, base, frame_scenes: Sequence[tuple[int, object]], n_frames: int,
                   out_dir: Path, on_done: Callable[[], None], key: str | None = None) -> list:
    """Render ``(index, scene)`` frames on the workers; their FrameTimings in index order.

    ``base`` is the animation's scene (the key of the workers' renderers);
    ``on_done`` is called as each frame completes (progress).
    """
    from distributed import as_completed

    futures = [client.submit(_frame_task, base, scene, index, n_frames, str(out_dir),
                             base.render.exposure, key, pure=False)
               for index, scene in frame_scenes]
    timings = []
    for future in as_completed(futures):
        timings.append(future.result())
        on_done()
    return sorted(timings, key=lambda t: t.index)


def _band_task(scene, first_row: int, rows: int, seed: int, spp: int):
    """Worker side of :func:`render_bands`: one band's RenderResult."""
    return worker_renderer(scene, scene).render_rows(first_row, rows, seed=seed, spp=spp)


def band_rows(height: int, bands: int) -> list[tuple[int, int]]:
    """(first row, row count) of ``bands`` near-equal bands of ``height`` rows."""
    bands = max(1, min(bands, height))
    edges = np.linspace(0, height, bands + 1).round().astype(int)
    return [(int(a), int(b - a)) for a, b in zip(edges[:-1], edges[1:], strict=True)]


def render_bands(client, scene, *, seed: int | None = None, spp: int | None = None,
                 bands: int | None = None):
    """Render ``scene`` as bands of rows on the workers and join them into one RenderResult.

    By default the bands are those one process renders
    (:func:`oceanboat.rendering.renderer.picture_bands`, fixed by the picture's size
    and samples, seeded by their first row), so the picture is byte for byte
    the one of ``oceanboat.render``, whatever the number of workers.
    ``bands`` (a count) splits it otherwise: the same picture for the same
    count, but another sample pattern than one process.
    """

    r = scene.render
    seed = r.seed if seed is None else seed
    spp = r.spp if spp is None else spp
    layout = picture_bands(scene, spp) if bands is None else band_rows(r.height, bands)
    futures = [client.submit(_band_task, scene, first, rows, seed, spp, pure=False)
               for first, rows in layout]
    parts = client.gather(futures)
    layers = {name: np.concatenate([p.layers[name] for p in parts], axis=0)
              for name in parts[0].layers}
    return RenderResult(np.concatenate([p.image for p in parts], axis=0), layers, scene,
                        nonfinite_pixels=sum(p.nonfinite_pixels for p in parts))
