"""Image outputs: PNG (sRGB, exposure) and EXR (linear, metadata, AOV layers).

Every file is written atomically: to a temporary file in the same folder, then
renamed over the target, so a failed or interrupted write never leaves a
half-written file and never destroys an earlier output.
"""

from __future__ import annotations

import functools
import json
import os
import tempfile
from collections.abc import Callable, Mapping
from pathlib import Path

import numpy as np

from oceanboat.errors import OceanboatError, ParameterError

#: File types :func:`save_image` writes.
IMAGE_SUFFIXES = (".png", ".exr")


def atomic_write(path: Path, write: Callable[[Path], None]) -> None:
    """Call ``write(temporary)`` on a temporary path next to ``path``, then rename it over ``path``.

    The temporary file has the target's suffix (tools such as ffmpeg choose
    the format from it) and a hidden name ``.<name>.<random><suffix>``. If
    ``write`` raises (or the process is interrupted), the temporary file is
    removed and ``path`` is left as it was.
    """
    path = Path(path)
    folder = path.parent if str(path.parent) else Path(".")
    try:
        folder.mkdir(parents=True, exist_ok=True)
        handle, temporary = tempfile.mkstemp(prefix=f".{path.name}.", suffix=path.suffix,
                                             dir=folder)
        os.close(handle)
    except OSError as error:
        raise OceanboatError("output_dir", path=str(path), detail=error.strerror) from None
    try:
        write(Path(temporary))
        # mkstemp creates the file private (0600); give it the usual umask mode.
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(temporary, 0o666 & ~umask)
        os.replace(temporary, path)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise


def atomic_write_bytes(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically."""
    atomic_write(Path(path), lambda tmp: tmp.write_bytes(data))


#: Display value above which highlights are compressed instead of clipped.
KNEE = 0.8
#: Entries of the display → 8-bit sRGB lookup table (steps of 1.5·10⁻⁵).
LUT_SIZE = 1 << 16


def display_rgb(radiance: np.ndarray, exposure: float = 0.0) -> np.ndarray:
    """Linear radiance (kW m⁻² sr⁻¹) → display-referred linear RGB in [0, 1] (float32).

    The scale is π · 2^exposure, so a white Lambert surface under 1 kW m⁻²
    shows as 1.0; highlights are compressed smoothly above :data:`KNEE`
    rather than clipped, so the sun's glitter keeps its shape.
    """
    x = np.nan_to_num(np.asarray(radiance, dtype=np.float32), nan=0.0, posinf=1e6, neginf=0.0)
    x = np.maximum(x, 0.0) * np.float32(np.pi * 2.0 ** exposure)
    over = x > KNEE
    if over.any():
        x[over] = KNEE + (1.0 - KNEE) * (1.0 - np.exp(-(x[over] - KNEE) / (1.0 - KNEE)))
    return x


def srgb_encode(linear: np.ndarray) -> np.ndarray:
    """The sRGB transfer function (IEC 61966-2-1) on values in [0, 1]."""
    c = np.clip(linear, 0.0, 1.0)
    return np.where(c <= 0.0031308, 12.92 * c, 1.055 * np.power(c, 1.0 / 2.4) - 0.055)


@functools.lru_cache(maxsize=1)
def _srgb8_table() -> np.ndarray:
    levels = np.linspace(0.0, 1.0, LUT_SIZE)
    return np.round(srgb_encode(levels) * 255.0).astype(np.uint8)


def to_srgb8(radiance: np.ndarray, exposure: float = 0.0) -> np.ndarray:
    """Radiance → 8-bit sRGB image of shape (height, width, 3).

    Through a lookup table over the display value: as exact as the 8-bit
    output (the table's step is far below one level), and fast enough for
    every animation frame.
    """
    shown = display_rgb(np.asarray(radiance)[..., :3], exposure)
    index = np.rint(shown * np.float32(LUT_SIZE - 1)).astype(np.int32)
    return _srgb8_table()[index]


def save_png(path: str | Path, radiance: np.ndarray, exposure: float = 0.0,
             compress_level: int = 6) -> Path:
    """Write ``radiance`` (H×W×3, linear) as an sRGB PNG, atomically.

    ``compress_level`` is zlib's 0–9: animation frames, read once into a
    video, use a fast 1 (files about 12 % larger, four times faster).
    """
    from PIL import Image

    pixels = to_srgb8(radiance, exposure)
    atomic_write(Path(path), lambda tmp: Image.fromarray(pixels, "RGB").save(
        tmp, format="PNG", compress_level=compress_level))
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


def check_image_path(path: str | Path, parameter: str = "--output") -> Path:
    """Refuse an output path whose suffix is not ``.png`` or ``.exr``."""
    path = Path(path)
    if path.suffix.lower() not in IMAGE_SUFFIXES:
        raise ParameterError(parameter, str(path), "file_extension",
                             choices=", ".join(IMAGE_SUFFIXES))
    return path
