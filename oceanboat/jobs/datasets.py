"""Synthetic datasets for maritime computer vision (SPEC §19): :func:`dataset`.

N images of randomised scenes, each a pure function of (seed, index): its
scene is the base scene with the draws of a vary spec (:mod:`oceanboat.jobs.vary`,
random streams seeded from (seed, index) only) and its render seed comes from
(seed, index), so rerunning one index, in any process, on any worker, in any
order, gives the same files bit for bit. What is written (``docs/dataset.md``;
``manifest.json`` says it too)::

    DIR/images/000007.png      the picture (sRGB, the scene's exposure and view)
    DIR/depth/000007.exr       linear radiance (R, G, B) and depth.Y [m] (with ``exr``)
    DIR/semantic/000007.png    8-bit LaRS classes: 0 ignore, 1 obstacle (boats), 2 water, 3 sky
    DIR/labels/000007.json     everything about image 7: COCO image and annotations, horizon,
                               K and pose, sun, wind and sea state, the draws, the scene
    DIR/instances.json         COCO instances of the whole set (from labels/, at the end)
    DIR/manifest.json          what each file is, the conventions, the seed and the vary spec

Every file is written atomically (write, then rename), the label file of an
image last: an image is complete when its label file is there and names the
dataset's key, so a killed run resumes (``resume``) with every written image
valid; ``instances.json`` and ``manifest.json`` are rebuilt atomically at the
end. One process keeps its loaded scenes (:class:`RendererPool`: one
:class:`~oceanboat.rendering.renderer.Renderer` per boat layout met) and updates them in
place from image to image; on Dask (:mod:`oceanboat.jobs.cluster`) each worker keeps
its own. Every boat (1 the ``boat`` group, i + 2 ``fleet[i]``) is one annotation.
The folder's file names, completeness, COCO file and manifest: :mod:`oceanboat.jobs.dataset_files`;
an image's label record: :mod:`oceanboat.jobs.dataset_labels`.
"""

from __future__ import annotations

import contextlib
import dataclasses
import hashlib
import json
import math
import os
import time
from collections.abc import Mapping
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from oceanboat.jobs import cluster
from oceanboat.jobs.dataset_files import (
    DIGITS,
    FOLDERS,
    FORMAT_VERSION,
    build_coco,
    file_paths,
    is_complete,
    manifest,
    read_labels,
    remove_temporaries,
)
from oceanboat.jobs.dataset_labels import boat_scenes, label_record
from oceanboat.jobs.frames import FolderLock
from oceanboat.jobs.vary import VarySpec, apply_draws, default_vary, draw_overrides, load_vary, parse_vary
from oceanboat.rendering import annotations as an
from oceanboat.rendering.outputs import atomic_write, atomic_write_bytes, save_exr, save_png
from oceanboat.rendering.progress import progress_bar
from oceanboat.rendering.renderer import Renderer
from oceanboat.scene.errors import OceanboatError, ParameterError
from oceanboat.scene.model import Scene, default_scene, portable_dict, scene_from_dict
from oceanboat.scene.params import check_count

#: Most images in one dataset.
MAX_IMAGES = 10**DIGITS
#: Stream of the render seeds in SeedSequence([seed, index, RENDER_STREAM]) (vary streams use crc32 of names).
RENDER_STREAM = 0x5EED
_WORKER: dict[str, Any] = {}  # in a Dask worker process: the dataset key → its RendererPool


@dataclass(frozen=True)
class ImageTiming:
    """Wall-clock seconds of one image: scene draw and update, render, labels (ray pass), writing.

    ``write_s`` is the time the image's call spent on writing files: its own
    (annotations, PNGs, EXR, label file), or, with the files written in the
    background (:func:`render_image`), the wait for the previous image's before
    the render and the hand-over of its own. Either way the four add up to the
    wall clock of the loop.
    """

    index: int
    prepare_s: float
    render_s: float
    labels_s: float
    write_s: float

    @property
    def overhead_s(self) -> float:
        """Everything but the render."""
        return self.prepare_s + self.labels_s + self.write_s


@dataclass
class DatasetResult:
    """What :func:`dataset` did: the folder, indices rendered and kept, timings, the COCO file."""

    out_dir: Path
    rendered: list[int]
    kept: list[int]
    timings: list[ImageTiming] = field(default_factory=list)
    instances: Path | None = None
    manifest: Path | None = None
    build_s: float = 0.0


def render_seed(seed: int, index: int) -> int:
    """The sampler seed of image ``index`` (0 … 2³¹ − 1), from (seed, index) only."""
    state = np.random.SeedSequence([int(seed), int(index), RENDER_STREAM]).generate_state(1)
    return int(state[0] % (2**31))


def image_scene(base, spec, seed: int, index: int):
    """(scene, draws) of image ``index``: ``base`` with its draws applied and validated."""

    draws = draw_overrides(spec, base, seed, index)
    return apply_draws(base, draws), draws


def dataset_key(base, spec, seed: int, exr: bool) -> str:
    """A digest of everything that decides the images (the count left out: more images extend a set)."""

    text = json.dumps({"scene": portable_dict(base), "vary": spec.to_dict(), "seed": int(seed),
                       "exr": bool(exr), "format": FORMAT_VERSION}, sort_keys=True, default=str)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:32]


# -- keeping loaded scenes, updated in place -------------------------------------------------------

#: Loaded scenes a process keeps: one per boat layout met (the number of boats and their models),
#: the most recently used first. Each holds its sea mesh and kernels (about 0.1–0.3 GB at 1280×720).
POOL_SIZE = 3


def _layout(scene) -> tuple:
    """What decides which loaded scene an image can reuse: the boats' count and models."""
    return (scene.boat.model, tuple(entry.model for entry in scene.fleet))


class RendererPool:
    """The loaded scenes of one process (:data:`POOL_SIZE` at most), each changed in place from image to image.

    :meth:`prepared` gives a renderer showing ``scene``: one with the same boat layout
    updated in place (:meth:`~oceanboat.rendering.renderer.Renderer.update`), or a new one when
    none fits or the change cannot be made in place. The image is then the one a fresh
    Renderer gives: the dataset's images do not depend on what the process rendered before.
    """

    def __init__(self) -> None:
        self.renderers: list = []
        self.builds = 0  # Renderers built (a new layout, or a change that cannot be made in place)
        self._writing: list = []  # the Futures of the files the writer thread is writing
        self._writer: ThreadPoolExecutor | None = None

    def prepared(self, scene):
        key = _layout(scene)
        for k, renderer in enumerate(self.renderers):
            if _layout(renderer.scene) != key:
                continue
            del self.renderers[k]
            reused, renderer = renderer, prepared_renderer(renderer, scene)
            self.builds += renderer is not reused
            break
        else:
            renderer = prepared_renderer(None, scene)
            self.builds += 1
        self.renderers.insert(0, renderer)
        del self.renderers[POOL_SIZE:]
        return renderer

    def write_later(self, write, *args):
        """Call ``write(*args)`` in the writer thread, after what was handed to it before; its Future."""
        if self._writer is None:
            self._writer = ThreadPoolExecutor(max_workers=1, thread_name_prefix="oceanboat-dataset-writer")
        future = self._writer.submit(write, *args)
        self._writing.append(future)
        return future

    def finish_writes(self, close: bool = False) -> None:
        """Wait until what was handed to :meth:`write_later` is written; the first error, if any, raised here.

        ``close``: also end the writer thread (a later :meth:`write_later` starts another).
        """
        writing, self._writing = self._writing, []
        try:
            for future in writing:
                future.result()
        finally:
            if close and self._writer is not None:
                self._writer.shutdown(wait=True)
                self._writer = None


def prepared_renderer(renderer, scene):
    """``renderer`` changed in place to ``scene``, or a new Renderer when that cannot be done in place.

    The image is then the same as from a Renderer built for ``scene``.
    """

    if renderer is None:
        return Renderer(scene)
    if renderer.scene == scene:
        return renderer
    try:
        renderer.update(scene)
    except ParameterError as error:
        if error.reason_key != "fixed_in_place":
            raise
        return Renderer(scene)
    return renderer


# -- one image ------------------------------------------------------------------------------------

def _amodal_region(boxes: dict, width: int, height: int) -> list[list[float]] | None:
    """Boxes [x, y, w, h] holding each boat's whole projection (with a pixel's margin), those that meet
    the picture; None (look everywhere) when a boat reaches behind the camera."""
    whole = [b[1] for b in boxes.values()]
    if any(b is None for b in whole):
        return None
    region = []
    for x, y, w, h in whole:
        x0, y0 = max(x - 1.0, 0.0), max(y - 1.0, 0.0)
        x1, y1 = min(x + w + 1.0, float(width)), min(y + h + 1.0, float(height))
        region.append([x0, y0, x1 - x0, y1 - y0] if x1 > x0 and y1 > y0 else [0.0, 0.0, -1.0, -1.0])
    return region


def render_image(pool, base, spec, seed: int, index: int, out_dir, key: str, exr: bool = True, *,
                 background: bool = False):
    """Render image ``index`` and write its files; (pool, ImageTiming).

    ``pool`` is the process's :class:`RendererPool` (or None, or one Renderer); the
    pool returned is to be passed to the next call. With ``background`` the files
    are written in the pool's writer thread — the picture's PNG during this image's
    label pass, the others while the next call draws and updates its scene — and are
    all written before that call's render starts (or by
    :meth:`RendererPool.finish_writes`), the label file last; without it they are
    written when this returns. The files are the same either way.
    """

    t0 = time.perf_counter()
    scene, draws = image_scene(base, spec, seed, index)
    if not isinstance(pool, RendererPool):
        pool, first = RendererPool(), pool
        if first is not None:
            pool.renderers.append(first)
    renderer = pool.prepared(scene)
    r_seed = render_seed(seed, index)
    t1 = time.perf_counter()
    pool.finish_writes()  # the previous image's files (their errors raised here), before the render
    t2 = time.perf_counter()
    result = renderer.render(seed=r_seed)
    t3 = time.perf_counter()
    paths = file_paths(out_dir, index, exr)
    # In the background the picture's PNG is made while the label pass below runs (its kernels
    # leave the GIL and a core to it); its Future is waited for before the label file is written.
    picture = pool.write_later(write_picture, paths["image"], result) if background else None
    camera = an.camera_model(scene)
    boxes = an.loaded_boat_boxes(renderer, camera)  # the amodal pass looks through the sea only in region
    labels = an.pixel_centre_pass(renderer, _amodal_region(boxes, scene.render.width, scene.render.height))
    round_sea = an.sea_is_round(renderer)
    t4 = time.perf_counter()
    job = ImageJob(scene, draws, seed, index, r_seed, key, exr, Path(out_dir), result, labels, camera, boxes,
                   round_sea, picture)
    if background:
        pool.write_later(write_image, job)
    else:
        write_image(job)
    t5 = time.perf_counter()
    return pool, ImageTiming(index, t1 - t0, t3 - t2, t4 - t3, (t2 - t1) + (t5 - t4))


@dataclass(frozen=True)
class ImageJob:
    """What :func:`write_image` writes of one rendered image (numpy arrays only: no Mitsuba object)."""

    scene: Any
    draws: dict
    seed: int
    index: int
    render_seed: int
    key: str
    exr: bool
    out_dir: Path
    result: Any  # the RenderResult
    labels: Any  # the PixelLabels
    camera: Any
    boxes: dict
    round_sea: bool
    picture: Any = None  # the Future of the picture's PNG when it is written apart (write_picture)


def write_picture(path: Path, result) -> None:
    """Write the picture's PNG (``result``: the RenderResult) through the scene's exposure and view."""
    exposure, view = result.display()
    save_png(path, result.image, exposure, compress_level=1, view=view)


def write_image(job: ImageJob) -> None:
    """Write an image's files (picture, semantic mask, EXR, then its label file last), each atomically."""

    index, out_dir, labels = job.index, job.out_dir, job.labels
    paths = file_paths(out_dir, index, job.exr)
    # The EXR's compression runs in a thread (OpenEXR releases the GIL) while this one makes the
    # annotations and the PNGs; it is done before the labels file, the image's last, is written.
    writer = ThreadPoolExecutor(max_workers=1)
    depth = (writer.submit(save_exr, paths["depth"], job.result.image, {"depth.Y": labels.depth})
             if job.exr else None)
    writer.shutdown(wait=False)
    try:
        if job.picture is None:
            write_picture(paths["image"], job.result)

        def write_semantic(tmp: Path) -> None:
            from PIL import Image

            Image.fromarray(labels.semantic, "L").save(tmp, format="PNG", compress_level=1)

        atomic_write(paths["semantic"], write_semantic)
        record = label_record(job, paths)
    finally:
        if depth is not None:
            depth.result()  # its error, if any, raised here
        if job.picture is not None:
            job.picture.result()  # (done: the writer thread wrote it before this)
    # Last: its presence says the image is complete.
    atomic_write_bytes(paths["labels"], json.dumps(record, indent=1, default=str).encode("utf-8"))


def _image_task(base, spec, seed: int, index: int, out_dir: str, key: str, exr: bool) -> ImageTiming:
    """Dask worker side: render one image with the worker's renderer for this dataset."""
    threads = os.environ.get("OCEANBOAT_THREADS")
    if key not in _WORKER:
        if threads:
            import drjit as dr

            dr.set_thread_count(int(threads))
        _WORKER.clear()
        _WORKER[key] = None
    pool, timing = render_image(_WORKER[key], base, spec, seed, index, Path(out_dir), key, exr)
    _WORKER[key] = pool
    return timing


def _resolve_vary(vary, base):

    if vary is None:
        return default_vary(base)
    if isinstance(vary, VarySpec):
        return vary
    if isinstance(vary, Mapping):
        return parse_vary(dict(vary), base)
    if isinstance(vary, str | Path):
        return load_vary(vary, base)
    raise TypeError(f"vary must be a VarySpec, a dict or a vary.toml path, not {type(vary).__name__}")


#: Draws checked up front (before anything is written): the first images'.
CHECK_AHEAD = 8


def dataset(scene=None, n: int = 10, out_dir="dataset", *, seed: int = 0, vary=None, resume: bool = False,
            overwrite: bool = False, exr: bool = True, dask: str | None = None, workers: int | None = None,
            progress: bool = True) -> DatasetResult:
    """Render a dataset of ``n`` randomised images with COCO annotations, masks, depth and horizon.

    Parameters
    ----------
    scene
        The base scene (a :class:`~oceanboat.scene.model.Scene` or a nested mapping;
        default: :func:`~oceanboat.scene.model.default_scene`).
    n
        Number of images, 1 … 10⁶.
    out_dir
        Output folder (created): layout in the module docstring.
    seed
        Dataset seed, 0 … 2³¹ − 1: image ``index`` is a pure function of (seed, index).
    vary
        A :class:`~oceanboat.jobs.vary.VarySpec`, a vary dict, a ``vary.toml`` path,
        or None for :func:`~oceanboat.jobs.vary.default_vary`.
    resume
        Keep the complete images of this dataset in ``out_dir`` and render the others.
        Without it a folder holding images of a dataset is refused unless ``overwrite``.
    exr
        Also write ``depth/NNNNNN.exr`` (linear radiance and depth).
    dask, workers
        Render on Dask: ``"local"`` (``workers`` processes) or a scheduler address
        (the workers must see ``out_dir`` at the same path).
    progress
        A progress bar on stderr when it is a terminal.

    Raises
    ------
    ParameterError
        A bad count or seed, or a vary spec that names an unknown parameter,
        leaves a parameter's range or gives a value of the wrong type —
        before anything is written.
    OceanboatError
        ``dataset_exists``, ``not_a_folder``, ``folder_locked``, ``dask_unreachable``.
    """

    if scene is None:
        scene = default_scene()
    elif isinstance(scene, Mapping):
        scene = scene_from_dict(dict(scene))
    if not isinstance(scene, Scene):
        raise TypeError(f"scene must be an oceanboat Scene or a mapping, not {type(scene).__name__}")
    # The library's keywords in its errors; the CLI checks the command line's flags first.
    n = check_count(n, "n", 1, MAX_IMAGES)
    seed = check_count(seed, "seed", 0, 2**31 - 1)
    if workers is not None and dask != "local":
        raise ParameterError("workers", workers, "workers_local_only")
    spec = _resolve_vary(vary, scene)
    for index in sorted({*range(min(n, CHECK_AHEAD)), n - 1}):
        image_scene(scene, spec, seed, index)  # a draw the scene refuses names its parameter now
    if not isinstance(out_dir, str | Path):
        raise TypeError(f"out_dir must be a path, not {type(out_dir).__name__}")
    out_dir = Path(out_dir)
    if out_dir.exists() and not out_dir.is_dir():
        raise OceanboatError("not_a_folder", path=str(out_dir))
    key = dataset_key(scene, spec, seed, exr)
    with FolderLock(out_dir):
        return _dataset_locked(scene, spec, seed, n, out_dir, key, exr=exr, resume=resume, overwrite=overwrite,
                               dask=dask, workers=workers, progress=progress)


def _dataset_locked(base, spec, seed, n, out_dir: Path, key, *, exr, resume, overwrite, dask, workers,
                    progress) -> DatasetResult:

    remove_temporaries(out_dir)
    size = (base.render.width, base.render.height)
    if resume:
        pending = [i for i in range(n) if not is_complete(out_dir, i, key, size, exr)]
    else:
        existing = [i for i in range(n) if file_paths(out_dir, i, exr)["labels"].exists()]
        if existing and not overwrite:
            raise OceanboatError("dataset_exists", path=str(out_dir), count=len(existing))
        pending = list(range(n))
    kept = sorted(set(range(n)) - set(pending))
    timings: list[ImageTiming] = []
    build_s = 0.0
    if pending and dask is not None:
        from distributed import as_completed

        client = cluster.open_client(dask, workers)
        try:
            futures = [client.submit(_image_task, base, spec, seed, i, str(out_dir), key, exr, pure=False)
                       for i in pending]
            with progress_bar(n, unit="image", desc="oceanboat dataset", enabled=progress,
                              initial=len(kept)) as bar:
                for future in as_completed(futures):
                    timings.append(future.result())
                    bar.update(1)
        finally:
            cluster.close_client(client)
    elif pending:
        pool = RendererPool()
        with progress_bar(n, unit="image", desc="oceanboat dataset", enabled=progress,
                              initial=len(kept)) as bar:
            try:
                for index in pending:
                    start = time.perf_counter()
                    if not pool.renderers:
                        pool.prepared(image_scene(base, spec, seed, index)[0])
                        build_s = time.perf_counter() - start
                    # Each image's files are written while the next one's scene is drawn and updated.
                    pool, timing = render_image(pool, base, spec, seed, index, out_dir, key, exr, background=True)
                    timings.append(timing)
                    bar.update(1)
            except BaseException:
                with contextlib.suppress(Exception):  # the loop's error is the one raised
                    pool.finish_writes(close=True)
                raise
            start = time.perf_counter()
            pool.finish_writes(close=True)  # the last image's files: the wait counts as its writing
            timings[-1] = dataclasses.replace(timings[-1], write_s=timings[-1].write_s + time.perf_counter() - start)
    coco = build_coco(out_dir, n, exr)
    instances = out_dir / "instances.json"
    atomic_write_bytes(instances, json.dumps(coco, default=str).encode("utf-8"))
    manifest_path = out_dir / "manifest.json"
    atomic_write_bytes(manifest_path, json.dumps(manifest(base, spec, seed, n, key, exr), indent=1,
                                                 default=str).encode("utf-8"))
    return DatasetResult(out_dir, list(pending), kept, sorted(timings, key=lambda t: t.index), instances,
                         manifest_path, build_s)


def throughput(timings: list[ImageTiming], wall_s: float) -> dict:
    """Images per hour over ``wall_s``, the mean per-image split (render, overhead) [s], and the median image's."""
    count = len(timings)
    render = float(np.mean([t.render_s for t in timings])) if count else math.nan
    overhead = float(np.mean([t.overhead_s for t in timings])) if count else math.nan
    return {"images": count, "wall_s": wall_s, "images_per_hour": 3600.0 * count / wall_s if wall_s else math.nan,
            "render_s": render, "overhead_s": overhead,
            "overhead_fraction": overhead / render if count and render else math.nan,
            "labels_s": float(np.mean([t.labels_s for t in timings])) if count else math.nan,
            "write_s": float(np.mean([t.write_s for t in timings])) if count else math.nan,
            "prepare_s": float(np.mean([t.prepare_s for t in timings])) if count else math.nan,
            # The median image: what a long run settles to once each boat layout is loaded and compiled.
            "median_render_s": float(np.median([t.render_s for t in timings])) if count else math.nan,
            "median_overhead_s": float(np.median([t.overhead_s for t in timings])) if count else math.nan,
            "median_overhead_fraction": float(np.median([t.overhead_s / t.render_s for t in timings]))
            if count else math.nan}


__all__ = ["DIGITS", "FOLDERS", "FORMAT_VERSION", "DatasetResult", "ImageTiming", "POOL_SIZE", "RendererPool",
           "boat_scenes", "build_coco", "dataset",
           "dataset_key", "file_paths", "image_scene", "is_complete", "manifest", "prepared_renderer", "render_image",
           "read_labels", "render_seed", "throughput"]
