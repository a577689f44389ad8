"""An animation's frame files: names, completeness, resume, atomic writes.

Frames are files ``frame_0000.png``, ``frame_0001.png``, ... (0-based, at
least :data:`MIN_DIGITS` digits) in an output folder, each written atomically
(:mod:`oceanboat.outputs`), so a killed run leaves only complete frames and
perhaps a hidden temporary file, which :func:`remove_stale_temporaries`
clears. ``--resume`` renders only the frames :func:`complete_frames` does
not find complete. Nothing here imports Mitsuba.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from oceanboat.errors import OceanboatError

#: Least number of digits in frame file names (more when the count needs them).
MIN_DIGITS = 4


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
