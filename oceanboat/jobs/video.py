"""An animation's video: its frames assembled into an MP4 (H.264) or a GIF, atomically."""

from __future__ import annotations

import contextlib
from pathlib import Path

import numpy as np

from oceanboat.rendering.outputs import atomic_write
from oceanboat.scene.errors import OceanboatError, ParameterError

#: Video file types :func:`write_video` writes.
VIDEO_SUFFIXES = (".mp4", ".gif")
#: Highest frame rate of a GIF: its delays are whole hundredths of a second, and
#: browsers slow delays under 20 ms down to 100 ms.
GIF_MAX_FPS = 50.0
#: x264 constant rate factor: 18 is visually near-lossless.
MP4_CRF = 18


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


def _die_with_parent() -> None:
    """In the child, before ffmpeg starts: its own process group (Ctrl-C reaches the parent
    only, which ends it cleanly), and SIGKILL when the parent dies, however it dies (Linux)."""
    import ctypes
    import os
    import signal
    import sys

    os.setpgrp()
    if sys.platform.startswith("linux"):
        with contextlib.suppress(OSError, AttributeError):
            ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG


def _start_ffmpeg(path: Path, width: int, height: int, fps: float):
    """ffmpeg (``imageio-ffmpeg``'s) encoding raw RGB24 frames from its stdin to H.264 ``path``.

    libx264, yuv420p, CRF :data:`MP4_CRF`, ``+faststart``. ffmpeg ends with
    this process, even after a SIGKILL that gives it no chance to clean up.
    """
    import subprocess
    from fractions import Fraction

    import imageio_ffmpeg

    rate = Fraction(fps).limit_denominator()
    command = [imageio_ffmpeg.get_ffmpeg_exe(), "-y", "-v", "error", "-f", "rawvideo",
               "-vcodec", "rawvideo", "-s", f"{width}x{height}", "-pix_fmt", "rgb24",
               "-r", str(rate), "-i", "-", "-an", "-vcodec", "libx264", "-pix_fmt", "yuv420p",
               "-crf", str(MP4_CRF), "-movflags", "+faststart", str(path)]
    return subprocess.Popen(command, stdin=subprocess.PIPE, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, preexec_fn=_die_with_parent)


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


    frame_paths = [Path(p) for p in frame_paths]
    path = check_video_path(path, fps)
    if not frame_paths:
        raise OceanboatError("video_failed", path=str(path), detail="no frames")

    def pixels(p: Path) -> np.ndarray:
        with Image.open(p) as image:
            return np.asarray(image.convert("RGB"))

    def write_mp4(tmp: Path) -> None:
        first = _even(pixels(frame_paths[0]))
        height, width = first.shape[:2]
        encoder = _start_ffmpeg(tmp, width, height, fps)
        try:
            for p in frame_paths:
                frame = _even(pixels(p))
                if frame.shape != first.shape:
                    raise OceanboatError("video_failed", path=str(path),
                                         detail=f"{p.name} has another size")
                encoder.stdin.write(np.ascontiguousarray(frame).tobytes())
            encoder.stdin.close()
            errors = encoder.stderr.read()  # ffmpeg -v error: a few lines at most
            encoder.wait()
            if encoder.returncode != 0:
                raise RuntimeError(f"ffmpeg exited with {encoder.returncode}: "
                                   f"{errors.decode('utf-8', 'replace').strip()[-300:]}")
        finally:
            if encoder.poll() is None:
                encoder.kill()
                encoder.wait()
            encoder.stderr.close()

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
