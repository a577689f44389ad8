"""The scene file: TOML read safely, written atomically, its format version; ``--set`` values.

:func:`read_scene_file` turns a file into a nested dict (or a clear
:class:`~oceanboat.scene.errors.SceneFileError`), :func:`save_scene` writes a
scene back, :func:`parse_override` reads one ``--set key=value``.
:data:`SCENE_VERSION` is the format this oceanboat writes. Building and
validating the dict is :mod:`oceanboat.scene.model`'s.
"""

from __future__ import annotations

import stat
import tomllib
from pathlib import Path
from typing import Any

import tomli_w

from oceanboat.rendering.outputs import atomic_write_bytes
from oceanboat.scene.errors import ParameterError, SceneFileError

#: Largest scene file read [bytes]: a scene is a few kilobytes; a huge file is a mistake.
MAX_SCENE_BYTES = 1 << 20
#: Deepest nesting of tables and arrays in a scene file or a ``--set`` value.
MAX_NESTING = 32
#: Version of the scene-file format that this oceanboat writes (the ``version`` key). A file of
#: an older version (or none: version 1) loads with that version's meaning.
SCENE_VERSION = 1


def nesting_depth(value: Any, level: int = 0) -> int:
    """Nesting depth of dicts and lists (stops counting past MAX_NESTING)."""
    if level > MAX_NESTING or not isinstance(value, dict | list | tuple):
        return level
    items = value.values() if isinstance(value, dict) else value
    return max((nesting_depth(v, level + 1) for v in items), default=level + 1)


def read_scene_file(path: str | Path) -> dict:
    """Read a TOML scene file into a dict, with clear errors for unreadable files.

    Refused: a missing file, a folder, a device or pipe (``/dev/null``), a
    file over :data:`MAX_SCENE_BYTES`, one that is not UTF-8 text (a UTF-8
    byte-order mark is allowed), not TOML, or nested deeper than :data:`MAX_NESTING`.
    """
    path = Path(path)
    try:
        info = path.stat()
    except FileNotFoundError:
        raise SceneFileError("scene_missing", path=str(path)) from None
    except (OSError, ValueError) as error:
        raise SceneFileError("scene_unreadable", path=str(path),
                             detail=getattr(error, "strerror", None) or str(error)) from None
    if stat.S_ISDIR(info.st_mode):
        raise SceneFileError("scene_is_folder", path=str(path))
    if not stat.S_ISREG(info.st_mode):
        raise SceneFileError("scene_not_regular", path=str(path))
    if info.st_size > MAX_SCENE_BYTES:
        raise SceneFileError("scene_too_large", path=str(path), size=info.st_size,
                             limit=MAX_SCENE_BYTES)
    try:
        with open(path, "rb") as handle:
            raw = handle.read(MAX_SCENE_BYTES + 1)
    except OSError as error:
        raise SceneFileError("scene_unreadable", path=str(path), detail=error.strerror) from None
    if len(raw) > MAX_SCENE_BYTES:
        raise SceneFileError("scene_too_large", path=str(path), size=len(raw), limit=MAX_SCENE_BYTES)
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        raise SceneFileError("scene_not_text", path=str(path)) from None
    if "\x00" in text:
        raise SceneFileError("scene_not_text", path=str(path))
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise SceneFileError("scene_syntax", path=str(path), detail=str(error)) from None
    except RecursionError:
        raise SceneFileError("scene_too_deep", path=str(path)) from None
    if nesting_depth(data) > MAX_NESTING:
        raise SceneFileError("scene_too_deep", path=str(path))
    return data


def parse_override(text: str) -> tuple[str, Any]:
    """Parse one ``--set key=value``; the value is a TOML value.

    Text that is not a TOML value (``render.integrator=path``, a mistyped
    date) is passed on as a string, so that the parameter's own check says
    what is allowed.
    """
    if not isinstance(text, str):
        raise TypeError(f"an override must be a string key=value, not {type(text).__name__}")
    if "=" not in text:
        raise ParameterError("--set", text, "override_syntax", example="wind.speed=12")
    key, raw = text.split("=", 1)
    # A newline would start a second TOML statement that the parse below drops silently.
    if any(ord(c) < 0x20 or ord(c) == 0x7F for c in key):
        raise ParameterError("--set", text, "one_line")
    if any(ord(c) < 0x20 or ord(c) == 0x7F for c in raw):
        raise ParameterError(key.strip(), raw, "one_line")
    key, raw = key.strip(), raw.strip()
    if not key:
        raise ParameterError("--set", text, "override_syntax", example="wind.speed=12")
    try:
        parsed = tomllib.loads(f"v = {raw}")
    except tomllib.TOMLDecodeError:
        return key, raw
    except RecursionError:
        raise ParameterError(key, "...", "too_deep", depth=MAX_NESTING) from None
    if list(parsed) != ["v"]:
        return key, raw
    if nesting_depth(parsed["v"]) > MAX_NESTING:
        raise ParameterError(key, "...", "too_deep", depth=MAX_NESTING)
    return key, parsed["v"]


def save_scene(scene, path: str | Path) -> None:
    """Write ``scene`` (a :class:`~oceanboat.scene.model.Scene`) as TOML, atomically: a failed write
    leaves no file."""
    atomic_write_bytes(Path(path), tomli_w.dumps(scene.to_dict()).encode("utf-8"))
