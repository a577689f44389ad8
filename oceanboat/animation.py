"""Animations: per-frame poses, resumable frame files, rendering and the video.

An animation of ``animation.frames`` frames, ``animation.dt`` seconds apart,
changes per frame only what moves (SPEC §5):

* the boat's pose (position, heading, boom) from :mod:`oceanboat.wind`;
* the water's time, ``water.time + t``, so the pattern drifts and evolves;
* the sun's clock, ``sun.datetime + t``, when ``animation.sun_moves``;
* the camera, fixed, or translated with the boat when ``camera.follow_boat``
  (a tracking shot: the boat stays at the same place in the frame).

Frames are files ``frame_0000.png``, ``frame_0001.png``, ... (0-based, at
least 4 digits) in an output folder, each written atomically
(:mod:`oceanboat.outputs`), so a killed run leaves only complete frames and
perhaps a hidden temporary file, which :func:`remove_stale_temporaries`
clears. ``--resume`` renders only the frames :func:`complete_frames` does
not find complete.

:func:`animate` renders them: it loads the Mitsuba scene once
(:class:`oceanboat.rendering.Renderer`) and changes it in place for each
further frame, so the compiled kernels are reused; :func:`write_video`
assembles the frames into an MP4 or a GIF. The pose and file helpers above
it import no Mitsuba. See ``docs/animation.md``.
"""

from __future__ import annotations

import datetime as _dt
import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from oceanboat.errors import OceanboatError, ParameterError
from oceanboat.wind import BoatState, initial_state, trajectory

#: Least number of digits in frame file names (more when the count needs them).
MIN_DIGITS = 4


@dataclass(frozen=True)
class FramePose:
    """What changes in frame ``index`` of an animation.

    Parameters
    ----------
    index
        Frame number, 0-based.
    time_s
        Animation clock [s] since frame 0 (index · dt).
    boat
        The boat: position (x, z) [m, world frame], heading [compass deg],
        speed [m/s], boom angle [deg, + to starboard].
    water_time_s
        Time of the water pattern [s] (``water.time`` + ``time_s``).
    sun_datetime
        Date and time for the sun's position (time-zone aware); moves with
        the clock only when ``animation.sun_moves``.
    camera_position
        Camera position (x, y, z) [m, world frame].
    camera_target
        The point looked at [m, world frame], or None when the scene gives a
        view direction instead.
    camera_direction
        View direction (unchanged over the animation).
    """

    index: int
    time_s: float
    boat: BoatState
    water_time_s: float
    sun_datetime: _dt.datetime
    camera_position: tuple[float, float, float]
    camera_target: tuple[float, float, float] | None
    camera_direction: tuple[float, float, float]


def frame_poses(scene) -> list[FramePose]:
    """The pose of every frame of the scene's animation.

    Parameters
    ----------
    scene
        A validated :class:`oceanboat.scene.Scene`, or a nested mapping with
        the structure of a scene file (validated here with
        :func:`oceanboat.scene.scene_from_dict`).

    Returns
    -------
    ``animation.frames`` poses; frame 0 is the scene as written (boat at
    ``boat.position``, water at ``water.time``, sun at ``sun.datetime``).
    Deterministic.
    """
    if isinstance(scene, Mapping):
        from oceanboat.scene import scene_from_dict

        scene = scene_from_dict(dict(scene))
    anim, wind, boat, cam = scene.animation, scene.wind, scene.boat, scene.camera
    motion = dict(wind_speed=wind.speed, wind_from_deg=wind.direction, model=anim.motion,
                  polar=anim.polar, boat_length=boat.length)
    start = initial_state(boat.position, boat.heading, **motion)
    states = trajectory(start, anim.frames, anim.dt, rotation_deg=scene.sun.rotation, **motion)
    x0, z0 = start.position_xz
    poses = []
    for index, state in enumerate(states):
        t = index * anim.dt  # rather than summing dt, which drifts over long runs
        shift = ((state.position_xz[0] - x0, 0.0, state.position_xz[1] - z0)
                 if cam.follow_boat else (0.0, 0.0, 0.0))
        sun_time = (scene.sun.datetime + _dt.timedelta(seconds=t) if anim.sun_moves
                    else scene.sun.datetime)
        poses.append(FramePose(
            index=index, time_s=t, boat=state, water_time_s=scene.water.time + t,
            sun_datetime=sun_time,
            camera_position=_shifted(cam.position, shift),
            camera_target=None if cam.target is None else _shifted(cam.target, shift),
            camera_direction=tuple(float(c) for c in cam.direction)))
    return poses


def _shifted(point: Iterable[float], shift: tuple[float, float, float]) -> tuple:
    return tuple(float(p + s) for p, s in zip(point, shift, strict=True))


# ------------------------------------------------------------ frame files

def frame_digits(n_frames: int) -> int:
    """Digits in frame names for ``n_frames`` frames: names sort in frame order."""
    return max(MIN_DIGITS, len(str(max(int(n_frames) - 1, 0))))


def frame_path(out_dir, index: int, ext: str = "png", digits: int = MIN_DIGITS) -> Path:
    """Path of frame ``index`` (0-based): ``out_dir/frame_0007.png``."""
    if isinstance(index, bool) or int(index) != index or index < 0:
        raise ValueError(f"frame index must be a non-negative integer, not {index!r}")
    return Path(out_dir) / f"frame_{int(index):0{digits}d}.{ext.lstrip('.')}"


def is_complete_frame(path, size: tuple[int, int]) -> bool:
    """Whether ``path`` is a whole, readable PNG of ``size`` = (width, height) pixels.

    A missing file, another format, a wrong size, a truncated file or one
    with a bad chunk checksum is not complete.
    """
    from PIL import Image

    path = Path(path)
    if not path.is_file():
        return False
    try:
        with Image.open(path) as image:
            if image.format != "PNG" or tuple(image.size) != tuple(size):
                return False
            image.verify()  # chunk checksums and the IEND chunk
        with Image.open(path) as image:
            image.load()  # decodes the pixel data: catches a damaged IDAT stream
    except Exception:  # Pillow raises OSError, SyntaxError, ValueError, zlib.error, ...
        return False
    return True


def complete_frames(out_dir, n_frames: int, size: tuple[int, int], ext: str = "png",
                    digits: int | None = None) -> list[int]:
    """Indices (sorted) of the frames 0..n_frames−1 already complete in ``out_dir``.

    Parameters
    ----------
    out_dir
        The animation's folder.
    n_frames
        Frame count of the animation.
    size
        (width, height) [pixels] every frame must have.
    ext, digits
        File extension and name digits (default :func:`frame_digits`).
    """
    digits = frame_digits(n_frames) if digits is None else digits
    return [i for i in range(int(n_frames))
            if is_complete_frame(frame_path(out_dir, i, ext, digits), size)]


def pending_frames(out_dir, n_frames: int, size: tuple[int, int], *, resume: bool,
                   overwrite: bool = False, ext: str = "png") -> list[int]:
    """The frames still to render.

    With ``resume``, those not complete (:func:`complete_frames`); otherwise
    all of them — but a folder that already holds frames of this animation is
    refused unless ``overwrite``, so no earlier output is destroyed by mistake.

    Raises
    ------
    OceanboatError
        ``frames_exist``, when frames exist and neither ``resume`` nor
        ``overwrite`` is set.
    """
    digits = frame_digits(n_frames)
    if resume:
        done = set(complete_frames(out_dir, n_frames, size, ext, digits))
        return [i for i in range(int(n_frames)) if i not in done]
    if not overwrite:
        existing = [i for i in range(int(n_frames))
                    if frame_path(out_dir, i, ext, digits).exists()]
        if existing:
            raise OceanboatError("frames_exist", path=str(out_dir), count=len(existing))
    return list(range(int(n_frames)))


# The temporary names oceanboat.outputs gives a file while writing it:
# ".<name>.<random><suffix>" next to the target.
_TEMPORARY = re.compile(r"^\.frame_\d+\.(png|exr)\..+\.(png|exr)$")


def remove_stale_temporaries(out_dir) -> list[Path]:
    """Delete temporary frame files a killed run left in ``out_dir``; return them.

    Only hidden files named like oceanboat's own temporaries of frame files
    are touched; call this before rendering, never while another run writes
    to the same folder.
    """
    folder = Path(out_dir)
    if not folder.is_dir():
        return []
    removed = []
    for path in sorted(folder.iterdir()):
        if path.is_file() and _TEMPORARY.match(path.name):
            path.unlink(missing_ok=True)
            removed.append(path)
    return removed


def write_frame(out_dir, index: int, n_frames: int, radiance: np.ndarray,
                exposure: float = 0.0) -> Path:
    """Write one frame's radiance (H×W×3, linear) as its sRGB PNG, atomically."""
    from oceanboat.outputs import save_png

    return save_png(frame_path(out_dir, index, "png", frame_digits(n_frames)), radiance, exposure,
                    compress_level=1)


# ------------------------------------------------------------ rendering

#: Video file types :func:`write_video` writes.
VIDEO_SUFFIXES = (".mp4", ".gif")
#: Highest frame rate of a GIF: its delays are whole hundredths of a second, and
#: browsers slow delays under 20 ms down to 100 ms.
GIF_MAX_FPS = 50.0
#: x264 constant rate factor: 18 is visually near-lossless.
MP4_CRF = 18


@dataclass(frozen=True)
class FrameTiming:
    """Wall-clock seconds spent on one rendered frame.

    ``update_s`` is the in-place scene update (0 for the frame the renderer
    was built with), ``render_s`` the render, ``write_s`` the PNG write.
    """

    index: int
    update_s: float
    render_s: float
    write_s: float

    @property
    def total_s(self) -> float:
        """Seconds for the whole frame."""
        return self.update_s + self.render_s + self.write_s


@dataclass(frozen=True)
class AnimationResult:
    """What :func:`animate` did.

    Attributes
    ----------
    out_dir
        The frames' folder.
    frames
        Paths of all ``animation.frames`` frames, in order.
    rendered
        Indices of the frames rendered by this call.
    kept
        Indices of the frames found complete and left untouched (``resume``).
    video
        Path of the video written, or None.
    timings
        One :class:`FrameTiming` per rendered frame, in render order; the
        first one includes loading the Mitsuba scene only in ``build_s``.
    build_s
        Seconds to build the renderer (scene load), 0 when nothing was rendered.
    """

    out_dir: Path
    frames: list[Path]
    rendered: list[int]
    kept: list[int]
    video: Path | None
    timings: list[FrameTiming]
    build_s: float = 0.0


def frame_scene(scene, pose: FramePose, *, draft: float | None = None):
    """The scene of one frame: ``scene`` with the pose of ``pose`` applied.

    Parameters
    ----------
    scene
        The validated animation scene.
    pose
        The frame's pose (:func:`frame_poses`).
    draft
        Keel depth [m] to write into ``boat.draft``; the draft does not change
        with the pose, so :func:`animate` computes it once rather than solving
        the buoyancy per frame. None keeps ``boat.draft`` as it is.

    Notes
    -----
    Built with :func:`dataclasses.replace`, without validating again: the
    values come from the motion model. :func:`animate` validates the last
    frame's scene up front (the motion is linear in time, so the first and
    last frames bound every value).
    """
    import dataclasses

    boat = dataclasses.replace(scene.boat, position=tuple(pose.boat.position_xz),
                               heading=float(pose.boat.heading_deg),
                               draft=scene.boat.draft if draft is None else float(draft))
    camera = dataclasses.replace(scene.camera, position=pose.camera_position,
                                 target=pose.camera_target)
    return dataclasses.replace(
        scene, boat=boat, camera=camera,
        water=dataclasses.replace(scene.water, time=float(pose.water_time_s)),
        sun=dataclasses.replace(scene.sun, datetime=pose.sun_datetime))


def _validated(scene, pose: FramePose):
    """``frame_scene`` through full validation: a ParameterError names what leaves its range."""
    from oceanboat.scene import apply_overrides

    return apply_overrides(scene, {
        "boat.position": list(pose.boat.position_xz), "water.time": pose.water_time_s,
        "sun.datetime": pose.sun_datetime, "camera.position": list(pose.camera_position),
        **({} if pose.camera_target is None else {"camera.target": list(pose.camera_target)})})


def check_video_path(video, fps: float, parameter: str = "--video") -> Path:
    """Refuse a video path that is not ``.mp4`` / ``.gif``, or a GIF faster than 50 fps."""
    path = Path(video)
    suffix = path.suffix.lower()
    if suffix not in VIDEO_SUFFIXES:
        raise ParameterError(parameter, str(path), "file_extension",
                             choices=", ".join(VIDEO_SUFFIXES))
    if suffix == ".gif" and fps > GIF_MAX_FPS:
        raise ParameterError("animation.fps", fps, "gif_fps", high=f"{GIF_MAX_FPS:g}")
    return path


def _even(pixels: np.ndarray) -> np.ndarray:
    """Pad an odd width or height by repeating the last column or row (H.264 needs even)."""
    h, w = pixels.shape[:2]
    if h % 2 == 0 and w % 2 == 0:
        return pixels
    return np.pad(pixels, ((0, h % 2), (0, w % 2), (0, 0)), mode="edge")


def write_video(frame_paths, path, fps: float) -> Path:
    """Assemble PNG frames into an MP4 (H.264) or a GIF, atomically.

    Parameters
    ----------
    frame_paths
        The frames in order; all the same size, all complete.
    path
        ``.mp4`` or ``.gif``. Written to a temporary file next to it and
        renamed over it, so an interrupted or failed write leaves any earlier
        video as it was.
    fps
        Frames per second (1–240; at most 50 for a GIF).

    Notes
    -----
    MP4: libx264 (the ffmpeg of ``imageio-ffmpeg``), yuv420p, CRF 18. H.264
    with yuv420p needs an even width and height: an odd size is padded by
    one repeated row or column. GIF (Pillow): a 256-colour palette per frame,
    delays rounded to whole hundredths of a second (24 fps plays at 25 fps),
    looping; Pillow merges consecutive identical frames into one longer one.
    """
    from PIL import Image

    from oceanboat.outputs import atomic_write

    frame_paths = [Path(p) for p in frame_paths]
    path = check_video_path(path, fps)
    if not frame_paths:
        raise OceanboatError("video_failed", path=str(path), detail="no frames")

    def pixels(p: Path) -> np.ndarray:
        with Image.open(p) as image:
            return np.asarray(image.convert("RGB"))

    def write_mp4(tmp: Path) -> None:
        import imageio_ffmpeg

        first = _even(pixels(frame_paths[0]))
        height, width = first.shape[:2]
        writer = imageio_ffmpeg.write_frames(
            str(tmp), (width, height), fps=float(fps), codec="libx264", quality=None,
            macro_block_size=1, ffmpeg_log_level="error",
            output_params=["-crf", str(MP4_CRF), "-movflags", "+faststart"])
        writer.send(None)  # starts ffmpeg
        try:
            for p in frame_paths:
                frame = _even(pixels(p))
                if frame.shape != first.shape:
                    raise OceanboatError("video_failed", path=str(path),
                                         detail=f"{p.name} has another size")
                writer.send(np.ascontiguousarray(frame))
        finally:
            writer.close()

    def write_gif(tmp: Path) -> None:
        frames = (Image.open(p).convert("RGB") for p in frame_paths)
        first = next(frames)
        first.save(tmp, format="GIF", save_all=True, append_images=frames, loop=0,
                   duration=max(20, round(100.0 / fps) * 10), disposal=1)

    try:
        atomic_write(path, write_mp4 if path.suffix.lower() == ".mp4" else write_gif)
    except OceanboatError:
        raise
    except (OSError, RuntimeError, ValueError) as error:
        raise OceanboatError("video_failed", path=str(path), detail=str(error)) from None
    return path


def _progress_bar(total: int, initial: int, enabled: bool):
    import sys

    from tqdm import tqdm

    # Only on a terminal: a log file or a pipe gets no carriage-return noise.
    return tqdm(total=total, initial=initial, unit="frame", file=sys.stderr,
                disable=not (enabled and sys.stderr.isatty()), dynamic_ncols=True,
                desc="oceanboat animate")


def animate(scene, out_dir, *, video=None, resume: bool = False, progress: bool = True,
            overwrite: bool = False, dask: str | None = None,
            workers: int | None = None) -> AnimationResult:
    """Render the scene's animation into numbered PNG frames, and optionally a video.

    Parameters
    ----------
    scene
        A validated :class:`oceanboat.scene.Scene` (or a nested mapping with the
        structure of a scene file). ``animation.frames``, ``animation.dt``,
        ``animation.fps``, ``animation.sun_moves`` and ``camera.follow_boat``
        say what to render.
    out_dir
        Folder of the frames ``frame_0000.png``, ... (created if absent).
    video
        Optional ``.mp4`` or ``.gif`` path, assembled from all the frames once
        every frame is complete (:func:`write_video`).
    resume
        Keep the frames already complete in ``out_dir`` (whole PNGs of the
        right size, untouched: same bytes and time stamps) and render only
        the others. Without it, a folder that already holds frames of the
        animation is refused (``frames_exist``) unless ``overwrite``.
    progress
        Show a progress bar with ETA on stderr (only when it is a terminal).
    overwrite
        Render every frame again over existing ones.
    dask
        Render the frames on Dask (:mod:`oceanboat.cluster`): ``"local"`` for
        worker processes on this machine, or a scheduler address
        (``tcp://host:8786``; the workers must see ``out_dir`` and the scene's
        files at the same paths). None (default): in this process.
    workers
        Local worker processes with ``dask="local"`` (default: one per two cores).

    Returns
    -------
    AnimationResult

    Raises
    ------
    ParameterError
        A bad video path, a GIF faster than 50 fps, or a frame whose motion
        takes a parameter out of its range (e.g. ``boat.position``), before
        anything is written.
    OceanboatError
        ``frames_exist``; ``not_a_folder``; ``video_failed``; ``dask_unreachable``.

    Notes
    -----
    The Mitsuba scene is loaded once (:class:`oceanboat.rendering.Renderer`),
    once per worker on Dask; each further frame is an in-place parameter
    update, so the compiled kernels are reused. Every frame uses the sampler
    seed ``render.seed``, so a frame is the same wherever it is rendered.
    """
    import time

    if isinstance(scene, Mapping):
        from oceanboat.scene import scene_from_dict

        scene = scene_from_dict(dict(scene))
    out_dir = Path(out_dir)
    if workers is not None and dask != "local":
        raise ParameterError("--workers", workers, "workers_local_only")
    video_path = None if video is None else check_video_path(video, scene.animation.fps)
    if out_dir.exists() and not out_dir.is_dir():
        raise OceanboatError("not_a_folder", path=str(out_dir))
    n = scene.animation.frames
    size = (scene.render.width, scene.render.height)
    poses = frame_poses(scene)
    _validated(scene, poses[-1])  # bounds every frame: the motion is linear in time
    draft = scene.boat.draft
    if draft is None:  # constant over the animation: solve the buoyancy once
        from oceanboat.boat import buoyancy_draft
        from oceanboat.mitsuba_scene import boat_dimensions

        draft = buoyancy_draft(boat_dimensions(scene), scene.boat.mass)

    remove_stale_temporaries(out_dir)
    pending = pending_frames(out_dir, n, size, resume=resume, overwrite=overwrite)
    kept = sorted(set(range(n)) - set(pending))
    timings: list[FrameTiming] = []
    build_s = 0.0
    if pending and dask is not None:
        from oceanboat import cluster

        client = cluster.open_client(dask, workers)
        try:
            with _progress_bar(n, len(kept), progress) as bar:
                timings = cluster.animate_frames(
                    client, scene, [(i, frame_scene(scene, poses[i], draft=draft)) for i in pending],
                    n, out_dir, lambda: bar.update(1))
        finally:
            cluster.close_client(client)
    elif pending:
        from oceanboat.rendering import Renderer

        start = time.perf_counter()
        renderer = Renderer(frame_scene(scene, poses[pending[0]], draft=draft))
        build_s = time.perf_counter() - start
        with _progress_bar(n, len(kept), progress) as bar:
            for k, index in enumerate(pending):
                t0 = time.perf_counter()
                if k:
                    renderer.update(frame_scene(scene, poses[index], draft=draft))
                t1 = time.perf_counter()
                image = renderer.render().image
                t2 = time.perf_counter()
                write_frame(out_dir, index, n, image, scene.render.exposure)
                t3 = time.perf_counter()
                timings.append(FrameTiming(index, t1 - t0, t2 - t1, t3 - t2))
                bar.update(1)

    digits = frame_digits(n)
    frames = [frame_path(out_dir, i, "png", digits) for i in range(n)]
    if video_path is not None:
        # Frames kept from an earlier run were checked by pending_frames; the
        # rest were just written atomically. Check again: another process may
        # share the folder.
        for i in range(n):
            if not is_complete_frame(frames[i], size):
                raise OceanboatError("video_frames_missing", total=n, path=str(out_dir), index=i)
        write_video(frames, video_path, scene.animation.fps)
    return AnimationResult(out_dir, frames, list(pending), kept, video_path, timings, build_s)


def animate_cli(args, scene_factory, lang: str) -> AnimationResult:
    """``oceanboat animate``: parse ``--frames/--dt/--fps``, build the scene, animate.

    Parameters
    ----------
    args
        The parsed arguments (``frames``, ``dt``, ``fps`` as strings or None;
        ``output``, ``video``, ``resume``, plus the scene arguments).
    scene_factory
        ``scene_factory(args, overrides) -> Scene`` (validates; ParameterError
        names ``animation.frames`` etc. for bad values).
    lang
        Language of the messages.
    """
    import sys

    from oceanboat.cluster import MAX_LOCAL_WORKERS as MAX_WORKERS
    from oceanboat.i18n import translate
    from oceanboat.params import parse_count
    from oceanboat.scene import parse_override

    extra = {}
    for name in ("frames", "dt", "fps"):
        text = getattr(args, name, None)
        if text is not None:
            # As TOML values, like --set: "1.5", "nan", "x" reach the scene's
            # checks, which name animation.<name> in the error.
            key, value = parse_override(f"animation.{name}={text}")
            extra[key] = value
    scene = scene_factory(args, extra)
    result = animate(scene, args.output, video=args.video, resume=args.resume, progress=True,
                     dask=args.dask, workers=parse_count(args.workers, "--workers", 1, MAX_WORKERS))
    lines = [translate("animation_done", lang, rendered=len(result.rendered),
                       kept=len(result.kept), path=str(result.out_dir))]
    if result.video is not None:
        lines.append(translate("saved", lang, path=str(result.video)))
    sys.stdout.write("\n".join(lines) + "\n")
    return result
