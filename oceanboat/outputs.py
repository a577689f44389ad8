"""Image outputs: PNG (sRGB, exposure) and EXR (linear, metadata, AOV layers).

Every file is written atomically: to a temporary file in the same folder, then
renamed over the target, so a failed or interrupted write never leaves a
half-written file and never destroys an earlier output.
"""

from __future__ import annotations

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


def display_rgb(radiance: np.ndarray, exposure: float = 0.0) -> np.ndarray:
    """Linear radiance (kW m⁻² sr⁻¹) → display-referred linear RGB in [0, 1].

    The scale is π · 2^exposure, so a white Lambert surface under 1 kW m⁻²
    shows as 1.0; highlights are compressed smoothly above 0.8 rather than
    clipped, so the sun's glitter keeps its shape.
    """
    x = np.nan_to_num(np.asarray(radiance, dtype=np.float64), nan=0.0, posinf=1e6, neginf=0.0)
    x = np.maximum(x, 0.0) * (np.pi * 2.0 ** exposure)
    knee = 0.8
    over = np.maximum(x - knee, 0.0)
    return np.where(x > knee, knee + (1.0 - knee) * (1.0 - np.exp(-over / (1.0 - knee))), x)


def srgb_encode(linear: np.ndarray) -> np.ndarray:
    """The sRGB transfer function (IEC 61966-2-1) on values in [0, 1]."""
    c = np.clip(linear, 0.0, 1.0)
    return np.where(c <= 0.0031308, 12.92 * c, 1.055 * np.power(c, 1.0 / 2.4) - 0.055)


def to_srgb8(radiance: np.ndarray, exposure: float = 0.0) -> np.ndarray:
    """Radiance → 8-bit sRGB image of shape (height, width, 3)."""
    return np.round(srgb_encode(display_rgb(radiance, exposure)[..., :3]) * 255.0).astype(np.uint8)


def save_png(path: str | Path, radiance: np.ndarray, exposure: float = 0.0) -> Path:
    """Write ``radiance`` (H×W×3, linear) as an sRGB PNG, atomically."""
    from PIL import Image

    pixels = to_srgb8(radiance, exposure)
    atomic_write(Path(path), lambda tmp: Image.fromarray(pixels, "RGB").save(tmp, format="PNG"))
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
