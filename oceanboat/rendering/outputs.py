"""Image outputs: PNG (sRGB, exposure) and EXR (linear, metadata, AOV layers).

Every file is written atomically: to a temporary file in the same folder, then
renamed over the target, so a failed or interrupted write never leaves a
half-written file and never destroys an earlier output.
"""

from __future__ import annotations

import contextlib
import errno
import functools
import json
import os
import tempfile
from collections.abc import Callable, Mapping
from pathlib import Path

import numpy as np

from oceanboat.jobs import cleanup
from oceanboat.rendering import film, memory
from oceanboat.scene.errors import OceanboatError, OutputError, ParameterError

#: File types :func:`save_image` writes.
IMAGE_SUFFIXES = (".png", ".exr")


#: errno values that mean the output cannot be written (whichever file the error names).
_OUTPUT_ERRNOS = {errno.ENOSPC, errno.EFBIG, errno.EDQUOT, errno.EROFS, errno.EISDIR}


def atomic_write(path: Path, write: Callable[[Path], None]) -> None:
    """Call ``write(temporary)`` on a temporary path next to ``path``, then rename it over ``path``.

    The temporary file has the target's suffix (tools such as ffmpeg choose
    the format from it) and a hidden name ``.<name>.<pid>.<random><suffix>``
    holding the writer's process id. If ``write`` raises (or the process is
    interrupted), the temporary file is removed and ``path`` is left as it
    was; one left by a killed process (SIGKILL, a power cut) is removed by the
    next write of the same file (:func:`remove_stale_temporaries_of`).
    """
    path = Path(path)
    folder = path.parent if str(path.parent) else Path(".")
    try:
        folder.mkdir(parents=True, exist_ok=True)
        remove_stale_temporaries_of(path)
        handle, temporary = tempfile.mkstemp(prefix=f".{path.name}.{os.getpid()}.",
                                             suffix=path.suffix, dir=folder)
        os.close(handle)
        cleanup.track(temporary)  # removed even on Ctrl-C or SIGTERM (oceanboat.jobs.cleanup)
    except OSError as error:
        raise OceanboatError("output_dir", path=str(path), detail=error.strerror) from None
    try:
        write(Path(temporary))
        # mkstemp creates the file private (0600); give it the usual umask mode.
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(temporary, 0o666 & ~umask)
        os.replace(temporary, path)
        cleanup.untrack(temporary)
    except OSError as error:
        cleanup.untrack(temporary)
        Path(temporary).unlink(missing_ok=True)
        # A full disk, a file size limit, a folder in the way of the target: the
        # output's fault, said as such. An input's error (a missing frame) goes on.
        if error.errno in _OUTPUT_ERRNOS or error.filename in (None, temporary, str(path)):
            raise OutputError("output_dir", path=str(path),
                              detail=error.strerror or str(error)) from None
        raise
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        cleanup.untrack(temporary)
        raise


def remove_stale_temporaries_of(path: Path) -> list[Path]:
    """Delete the temporaries of ``path`` that dead processes left (see :func:`atomic_write`).

    A temporary is stale when the process id in its name no longer runs; one
    of a live process (another run writing the same file) is never touched.
    """
    path = Path(path)
    folder = path.parent if str(path.parent) else Path(".")
    prefix = f".{path.name}."
    removed = []
    try:
        entries = [entry for entry in os.scandir(folder)
                   if entry.name.startswith(prefix) and entry.name.endswith(path.suffix)]
    except OSError:
        return removed
    for entry in entries:
        pid = entry.name[len(prefix):].split(".", 1)[0]
        if pid.isdigit() and not _running(int(pid)) and entry.is_file(follow_symlinks=False):
            with contextlib.suppress(OSError):
                os.unlink(entry.path)
                removed.append(Path(entry.path))
    return removed


def _running(pid: int) -> bool:
    """True if a process ``pid`` exists (this user's or another's)."""
    if pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def atomic_write_bytes(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically."""
    atomic_write(Path(path), lambda tmp: tmp.write_bytes(data))


# The standard view lives with the other view transforms (oceanboat.rendering.film); imported here
# under its old names, which callers use.
KNEE = film.KNEE
display_rgb = film.display_rgb
#: Entries of the display → 8-bit sRGB lookup table (steps of 1.5·10⁻⁵).
LUT_SIZE = 1 << 16
#: Pixels converted to display values at once (a piece of a memory chunk, its float
#: temporaries about 1 MB each: in cache, 1.5× faster than whole chunks).
DISPLAY_PIXELS = 1 << 16


def srgb_encode(linear: np.ndarray) -> np.ndarray:
    """The sRGB transfer function (IEC 61966-2-1) on values in [0, 1]."""
    c = np.clip(linear, 0.0, 1.0)
    return np.where(c <= 0.0031308, 12.92 * c, 1.055 * np.power(c, 1.0 / 2.4) - 0.055)


@functools.lru_cache(maxsize=1)
def _srgb8_table() -> np.ndarray:
    levels = np.linspace(0.0, 1.0, LUT_SIZE)
    return np.round(srgb_encode(levels) * 255.0).astype(np.uint8)


def to_srgb8(radiance: np.ndarray, exposure: float = 0.0, view: str = "standard") -> np.ndarray:
    """Radiance → 8-bit sRGB image of shape (height, width, 3).

    ``view`` is the view transform (:mod:`oceanboat.rendering.film`): ``standard``
    (:func:`display_rgb`) or ``agx``. Through a lookup table over the display
    value: as exact as the 8-bit output (the table's step is far below one
    level), and fast enough for every animation frame.
    """
    radiance = np.asarray(radiance)
    if radiance.ndim != 3:
        return _srgb8_of(radiance, exposure, view)
    # In chunks of rows: the view's float temporaries stay small for any picture size; each
    # converted in pieces of about DISPLAY_PIXELS, whose temporaries stay in the CPU's cache.
    pixels = np.empty((*radiance.shape[:2], 3), dtype=np.uint8)
    step = max(1, DISPLAY_PIXELS // max(1, radiance.shape[1]))
    for rows in memory.row_chunks(*radiance.shape[:2]):
        for y in range(rows.start, rows.stop, step):
            piece = slice(y, min(rows.stop, y + step))
            pixels[piece] = _srgb8_of(radiance[piece], exposure, view)
        memory.release_rows(radiance, rows)
    return pixels


def _srgb8_of(radiance: np.ndarray, exposure: float, view: str) -> np.ndarray:
    if view == "standard":
        shown = display_rgb(radiance[..., :3], exposure)
    else:
        shown = film.view_transform(radiance[..., :3], exposure, view)
    index = np.rint(shown * np.float32(LUT_SIZE - 1)).astype(np.int32)
    return _srgb8_table()[index]


def save_png(path: str | Path, radiance: np.ndarray, exposure: float = 0.0,
             compress_level: int = 6, text: Mapping[str, str] | None = None,
             view: str = "standard") -> Path:
    """Write ``radiance`` (H×W×3, linear) as an sRGB PNG through ``view``, atomically.

    ``compress_level`` is zlib's 0–9: animation frames, read once into a
    video, use a fast 1 (files about 12 % larger, four times faster).
    """
    from PIL import Image, PngImagePlugin

    pixels = to_srgb8(radiance, exposure, view)
    info = PngImagePlugin.PngInfo()
    for key, value in (text or {}).items():  # e.g. the scene key of an animation frame
        info.add_text(key, value)
    atomic_write(Path(path), lambda tmp: Image.fromarray(pixels, "RGB").save(
        tmp, format="PNG", compress_level=compress_level, pnginfo=info))
    return Path(path)


def save_exr(path: str | Path, radiance: np.ndarray, layers: Mapping[str, np.ndarray] | None = None,
             metadata: Mapping[str, object] | None = None) -> Path:
    """Write linear radiance as a float32 EXR, atomically.

    Parameters
    ----------
    radiance
        H×W×3 linear RGB radiance (kW m⁻² sr⁻¹), written as channels R, G, B.
    layers
        Extra channels by full name, e.g. ``{"depth.Y": H×W, "normal.X": H×W}``.
    metadata
        Header attributes; the scene goes in as ``oceanboat_scene`` (JSON).
    """
    import OpenEXR

    rgb = np.ascontiguousarray(np.asarray(radiance, dtype=np.float32)[..., :3])
    channels = {"RGB": rgb}
    for name, values in (layers or {}).items():
        channels[name] = np.ascontiguousarray(np.asarray(values, dtype=np.float32))
    header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}
    for key, value in (metadata or {}).items():
        header[key] = value if isinstance(value, str) else json.dumps(value, default=str)

    def write(tmp: Path) -> None:
        with OpenEXR.File(header, channels) as exr:
            exr.write(str(tmp))

    atomic_write(Path(path), write)
    return Path(path)


def read_exr(path: str | Path) -> tuple[dict[str, np.ndarray], dict[str, object]]:
    """Channels (by name; ``RGB`` as H×W×3) and header of an EXR file."""
    import OpenEXR

    with OpenEXR.File(str(path), separate_channels=False) as exr:
        channels = {name: np.array(ch.pixels) for name, ch in exr.channels().items()}
        return channels, dict(exr.header())


def read_exr_header(path: str | Path) -> dict[str, object]:
    """The header of an EXR file, without its pixels."""
    import OpenEXR

    with OpenEXR.File(str(path), header_only=True) as exr:
        return dict(exr.header())


def check_image_path(path: str | Path, parameter: str = "--output") -> Path:
    """Refuse an output path whose suffix is not ``.png`` or ``.exr``, or that cannot be written."""
    path = Path(path)
    if path.suffix.lower() not in IMAGE_SUFFIXES:
        raise ParameterError(parameter, str(path), "file_extension",
                             choices=", ".join(IMAGE_SUFFIXES))
    return check_output_path(path, parameter)


def check_output_path(path: str | Path, parameter: str = "--output", *,
                      folder: bool = False) -> Path:
    """Refuse, before any work, an output that could not be written.

    ``path`` is a file to write (or, with ``folder``, a folder to write into):
    refused when it names an existing folder (a file, with ``folder``), when
    the system cannot use the name (too long, control characters), or when
    the nearest existing folder above it is not a writable folder. Nothing
    is created.
    """
    path = Path(path)
    text = str(path)
    if any(ord(c) < 0x20 or ord(c) == 0x7F for c in text):
        raise ParameterError(parameter, text, "one_line")
    try:
        if folder:
            if path.exists() and not path.is_dir():
                raise ParameterError(parameter, text, "output_unwritable",
                                     detail="it exists and is not a folder")
        elif path.is_dir():
            raise ParameterError(parameter, text, "output_is_folder")
        ancestor = path if folder else path.parent
        ancestor = Path(os.path.abspath(ancestor))
        if any(len(part.encode("utf-8", "surrogateescape")) > 255 for part in path.absolute().parts):
            raise OSError(errno.ENAMETOOLONG, os.strerror(errno.ENAMETOOLONG))
        while not ancestor.exists():
            ancestor = ancestor.parent
    except OSError as error:
        raise ParameterError(parameter, text, "output_unwritable",
                             detail=error.strerror or str(error)) from None
    if not ancestor.is_dir():
        raise ParameterError(parameter, text, "output_unwritable",
                             detail=f"{ancestor} is not a folder")
    if not os.access(ancestor, os.W_OK | os.X_OK):
        raise ParameterError(parameter, text, "output_unwritable",
                             detail=os.strerror(13))
    return path
