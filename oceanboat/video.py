"""An animation's video: its frames assembled into an MP4 (H.264) or a GIF, atomically."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from oceanboat.errors import OceanboatError, ParameterError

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
