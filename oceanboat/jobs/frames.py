"""An animation's frame files: names, completeness, resume, atomic writes.

Frames are files ``frame_0000.png``, ``frame_0001.png``, ... (0-based, at
least :data:`MIN_DIGITS` digits) in an output folder, each written atomically
(:mod:`oceanboat.rendering.outputs`), so a killed run leaves only complete frames and
perhaps a hidden temporary file, which :func:`remove_stale_temporaries`
clears. ``--resume`` renders only the frames :func:`complete_frames` does
not find complete. Nothing here imports Mitsuba.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from oceanboat._version import __version__
from oceanboat.jobs import cleanup
from oceanboat.rendering.outputs import atomic_write_bytes, save_png
from oceanboat.scene.errors import OceanboatError
from oceanboat.scene.model import portable_dict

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


#: PNG text chunk holding the key of the scene a frame was rendered from (:func:`scene_key`).
SCENE_KEY = "oceanboat_scene_key"


def scene_key(scene) -> str:
    """A digest of everything that decides an animation's frames.

    The frame count and the video's frame rate are left out: more frames
    extend an animation without changing the first ones.
    """
    import hashlib
    import json

    data = scene.to_dict()
    data.get("animation", {}).pop("frames", None)
    data.get("animation", {}).pop("fps", None)
    text = json.dumps(data, sort_keys=True, default=str)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:32]


def frame_key(path) -> str | None:
    """The scene key stored in a frame file (None when it has none or cannot be read)."""
    from PIL import Image

    try:
        with Image.open(path) as image:
            return image.text.get(SCENE_KEY) if hasattr(image, "text") else None
    except Exception:  # any unreadable file has no key
        return None


def is_complete_frame(path, size: tuple[int, int]) -> bool:
    """Whether ``path`` is a whole, readable 8-bit RGB PNG of ``size`` = (width, height) pixels.

    A missing file, another format, another mode (RGBA, grey, 16 bits), a
    wrong size, a truncated file or one with a bad chunk checksum is not complete.
    """
    from PIL import Image

    path = Path(path)
    try:
        if not path.is_file():
            return False
    except OSError:
        return False
    try:
        with Image.open(path) as image:
            if image.format != "PNG" or tuple(image.size) != tuple(size) or image.mode != "RGB":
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


#: The manifest of a folder of frames: what each file is, and the scene and seed they show.
MANIFEST = "animation.json"


def write_manifest(out_dir, scene, key: str) -> Path:
    """Write ``MANIFEST`` into ``out_dir`` atomically: the frames' names, times, scene and seed.

    ``key`` is the :func:`scene_key`; :func:`pending_frames` refuses to resume
    into a folder whose manifest holds another.
    """
    import json


    a = scene.animation
    digits = frame_digits(a.frames)
    manifest = {
        "what": "the frames of an oceanboat animation",
        "oceanboat": __version__, "scene_key": key, "seed": scene.render.seed,
        "frames": a.frames, "fps": a.fps, "dt_s": a.dt,
        "size": [scene.render.width, scene.render.height],
        "files": {frame_path(".", 0, "png", digits).name.replace("0" * digits, "#" * digits):
                  f"frame i (0 … {a.frames - 1}) at t = i · {a.dt:g} s: 8-bit sRGB PNG, its "
                  f"scene key in the text chunk {SCENE_KEY!r}", MANIFEST: "this file"},
        "scene": portable_dict(scene),
    }
    path = Path(out_dir) / MANIFEST
    atomic_write_bytes(path, json.dumps(manifest, indent=1, default=str).encode("utf-8"))
    return path


def manifest_key(out_dir) -> str | None:
    """The scene key of ``out_dir``'s manifest (None when there is none or it cannot be read)."""
    import json

    try:
        return json.loads((Path(out_dir) / MANIFEST).read_text(encoding="utf-8")).get("scene_key")
    except (OSError, ValueError, AttributeError):
        return None


def pending_frames(out_dir, n_frames: int, size: tuple[int, int], *, resume: bool,
                   overwrite: bool = False, ext: str = "png", key: str | None = None) -> list[int]:
    """The frames still to render.

    With ``resume``, those not complete (:func:`complete_frames`); otherwise
    all of them — but a folder that already holds frames of this animation is
    refused unless ``overwrite``, so no earlier output is destroyed by mistake.

    Raises
    ------
    OceanboatError
        ``frames_exist``, when frames exist and neither ``resume`` nor
        ``overwrite`` is set; ``resume_other_scene``, with ``key`` (the
        :func:`scene_key` of the animation), when a complete frame was
        rendered from another scene or by another program: resuming never
        mixes two animations.
    """
    digits = frame_digits(n_frames)
    if resume:
        recorded = manifest_key(out_dir)
        if key is not None and recorded is not None and recorded != key:
            raise OceanboatError("resume_other_scene", path=str(out_dir), index=0)
        done = complete_frames(out_dir, n_frames, size, ext, digits)
        if key is not None:
            for i in done:
                if frame_key(frame_path(out_dir, i, ext, digits)) != key:
                    raise OceanboatError("resume_other_scene", path=str(out_dir), index=i)
        return [i for i in range(int(n_frames)) if i not in set(done)]
    if not overwrite:
        existing = [i for i in range(int(n_frames))
                    if frame_path(out_dir, i, ext, digits).exists()]
        if existing:
            raise OceanboatError("frames_exist", path=str(out_dir), count=len(existing))
    return list(range(int(n_frames)))


# The temporary names oceanboat.rendering.outputs gives a file while writing it:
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
                exposure: float = 0.0, key: str | None = None) -> Path:
    """Write one frame's radiance (H×W×3, linear) as its sRGB PNG, atomically.

    ``key`` (:func:`scene_key`) goes into the PNG's text, for ``resume``.
    """

    return save_png(frame_path(out_dir, index, "png", frame_digits(n_frames)), radiance, exposure,
                    compress_level=1, text={SCENE_KEY: key} if key else None)


class FolderLock:
    """An advisory lock (``fcntl.flock``) on an output folder, for one run at a time.

    The lock file ``.oceanboat.lock`` (holding the owner's pid) lies inside
    ``folder`` (created), or, with ``beside``, next to it as
    ``.<name>.oceanboat.lock`` (for a folder that is swapped in whole). It is
    removed on release. The lock dies with its process, so a killed run
    never blocks the next one, which then clears its stale temporary files.

    Raises
    ------
    OceanboatError
        ``folder_locked``, when another live run holds it; ``output_dir``
        when the lock file cannot be made.
    """

    def __init__(self, folder, *, beside: bool = False) -> None:
        folder = Path(folder)
        self.path = (folder.parent / f".{folder.resolve().name}.oceanboat.lock" if beside
                     else folder / ".oceanboat.lock")
        self.folder = folder
        self._handle = None

    def __enter__(self) -> FolderLock:
        import fcntl
        import os

        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            while True:
                handle = open(self.path, "a+")
                try:
                    fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
                except BlockingIOError:
                    handle.seek(0)
                    pid = handle.read().strip() or "?"
                    handle.close()
                    raise OceanboatError("folder_locked", path=str(self.folder), pid=pid) from None
                # The previous owner may have removed the file between our open and lock.
                if self.path.exists() and os.stat(self.path).st_ino == os.fstat(handle.fileno()).st_ino:
                    break
                handle.close()
            handle.seek(0)
            handle.truncate()
            handle.write(str(os.getpid()))
            handle.flush()
        except OSError as error:
            raise OceanboatError("output_dir", path=str(self.path),
                                 detail=error.strerror or str(error)) from None
        self._handle = handle
        cleanup.track(self.path)
        return self

    def __exit__(self, *exc) -> None:
        if self._handle is not None:
            self.path.unlink(missing_ok=True)  # before unlocking: nobody locks a removed file
            cleanup.untrack(self.path)
            self._handle.close()
            self._handle = None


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
