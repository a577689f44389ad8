"""Animations, the renderer-free part: per-frame poses and resumable frame files.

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
not find complete. Nothing here imports Mitsuba.
"""

from __future__ import annotations

import datetime as _dt
import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from oceanboat.errors import OceanboatError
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

    return save_png(frame_path(out_dir, index, "png", frame_digits(n_frames)), radiance, exposure)
