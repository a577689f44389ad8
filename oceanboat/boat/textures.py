"""Texture files: which images oceanboat accepts, decoded in full before Mitsuba sees them.

:func:`check_texture` is the scene's boundary check (a file that passes is
one Mitsuba reads); :mod:`oceanboat.boat.materials` builds the texture dicts.
Nothing here imports the scene model or Mitsuba.
"""

from __future__ import annotations

import functools
import struct
import zlib
from pathlib import Path

from oceanboat.scene.errors import ParameterError

#: File name endings accepted for textures.
TEXTURE_SUFFIXES = (".bmp", ".png", ".jpg", ".jpeg", ".exr")


def bmp_is_plain(path: str | Path) -> bool:
    """True if ``path`` is a BMP that Mitsuba reads itself.

    That is: the 40-byte BITMAPINFOHEADER, no compression (BI_RGB), 24 bits per pixel.
    """
    with open(path, "rb") as handle:
        head = handle.read(34)
    if len(head) < 34 or head[:2] != b"BM":
        return False
    header_size, = struct.unpack_from("<I", head, 14)
    bit_count, compression = struct.unpack_from("<HI", head, 28)
    return header_size == 40 and compression == 0 and bit_count == 24


#: Largest texture accepted [pixels] (8192²; a 60000² "decompression bomb" is refused).
MAX_TEXTURE_PIXELS = 8192 * 8192
#: Largest texture file read [bytes].
MAX_TEXTURE_BYTES = 1 << 30


def check_texture(path: str | Path, parameter: str) -> None:
    """Decode the texture ``path`` fully (Pillow, or OpenEXR for ``.exr``) or refuse it.

    A file that passes is one Mitsuba reads: its header alone is not trusted
    (an EXR of only its magic bytes, a PNG whose stream is broken under valid
    checksums, a truncated file). Results are cached by path, size and time stamp.

    Raises
    ------
    ParameterError
        ``parameter``: unknown suffix, missing file, too large (bytes or
        pixels, :data:`MAX_TEXTURE_PIXELS`), undecodable, or NaN/Inf in an EXR.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in TEXTURE_SUFFIXES:
        raise ParameterError(parameter, str(path), "file_extension",
                             choices=", ".join(TEXTURE_SUFFIXES))
    try:
        info = path.stat()
    except OSError as error:
        raise ParameterError(parameter, str(path), "file_exists" if isinstance(
            error, FileNotFoundError) else "path_invalid", detail=error.strerror) from None
    if info.st_size > MAX_TEXTURE_BYTES:
        raise ParameterError(parameter, str(path), "file_too_large", size=info.st_size,
                             limit=MAX_TEXTURE_BYTES)
    _checked_texture(str(path), info.st_size, info.st_mtime_ns, parameter)


@functools.lru_cache(maxsize=64)
def _checked_texture(path: str, size: int, mtime_ns: int, parameter: str) -> None:
    import warnings

    import numpy as np

    def refuse(detail: str) -> ParameterError:
        return ParameterError(parameter, path, "texture_unreadable", detail=detail)

    if path.lower().endswith(".exr"):
        import OpenEXR

        try:
            with OpenEXR.File(path, header_only=True) as exr:
                window = exr.header()["dataWindow"]
            width, height = (int(window[1][0]) - int(window[0][0]) + 1,
                             int(window[1][1]) - int(window[0][1]) + 1)
        except Exception as error:  # OpenEXR raises RuntimeError, TypeError, KeyError, ...
            raise refuse(str(error) or type(error).__name__) from None
        if width * height > MAX_TEXTURE_PIXELS:
            raise ParameterError(parameter, path, "texture_too_large", width=width, height=height,
                                 limit=MAX_TEXTURE_PIXELS)
        try:
            with OpenEXR.File(path) as exr:
                pixels = [np.asarray(ch.pixels) for ch in exr.channels().values()]
        except Exception as error:
            raise refuse(str(error) or type(error).__name__) from None
        if not pixels or not all(np.isfinite(p).all() for p in pixels):
            raise refuse("NaN or infinite pixels" if pixels else "no channels")
        return
    from PIL import Image, UnidentifiedImageError

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error", Image.DecompressionBombWarning)
            with Image.open(path) as image:
                image.verify()  # chunk checksums (Mitsuba's libpng checks them too)
            with Image.open(path) as image:
                width, height = image.size
                if width * height > MAX_TEXTURE_PIXELS:
                    raise ParameterError(parameter, path, "texture_too_large", width=width,
                                         height=height, limit=MAX_TEXTURE_PIXELS)
                image.load()  # every pixel: a broken stream fails here, not in Mitsuba
    except ParameterError:
        raise
    except (Image.DecompressionBombError, Image.DecompressionBombWarning) as error:
        raise refuse(str(error)) from None
    except (UnidentifiedImageError, OSError, ValueError, SyntaxError, EOFError, MemoryError,
            struct.error, zlib.error) as error:
        raise refuse(str(error) or type(error).__name__) from None


def _decode_with_pillow(path: Path, parameter: str):
    import numpy as np
    from PIL import Image, UnidentifiedImageError

    try:
        with Image.open(path) as image:
            return np.ascontiguousarray(np.array(image.convert("RGB"), dtype=np.uint8))
    except (UnidentifiedImageError, OSError, ValueError) as error:
        raise ParameterError(parameter, str(path), "texture_unreadable",
                             detail=str(error)) from None
