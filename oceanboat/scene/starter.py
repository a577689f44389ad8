"""A commented starter scene: every parameter with its default, unit, range and meaning.

``oceanboat new FILE.toml`` writes :func:`starter_text`. Generated from the
parameter table (:func:`oceanboat.scene.model.describe_parameters`), so it always
lists exactly the parameters this oceanboat knows, and it loads back as the
default scene. Optional parameters without a default (``camera.target``, a
texture) are written commented out.
"""

from __future__ import annotations

from typing import Any

import tomli_w

from oceanboat.scene.model import SCENE_VERSION, default_scene, describe_parameters

HEADER = f"""\
# An oceanboat scene (format version {SCENE_VERSION}), written by `oceanboat new`.
# Every parameter is here with its default; change what you need, delete the rest
# (a missing key takes its default). Render it:   oceanboat render THIS.toml -o sea.png
# Check it:   oceanboat validate THIS.toml        All parameters:   oceanboat params
"""


def _allowed(row: dict) -> str:
    """What the table allows for one parameter, as a short phrase."""
    if row["choices"]:
        return "one of: " + ", ".join(str(c) for c in row["choices"])
    if row["kind"] == "int" and row["low"] is not None:
        return f"an integer from {row['low']} to {row['high']}"
    if row["kind"] == "float" and row["low"] is not None:
        return f"{row['low']:g} to {row['high']:g}"
    if row["kind"] == "vector":
        return "[x, y, z]"
    if row["kind"] == "color":
        return "[r, g, b], each 0 to 1"
    if row["kind"] == "bool":
        return "true or false"
    if row["kind"] == "datetime":
        return "ISO 8601 date and time with its UTC offset"
    if row["kind"] == "path":
        return "a file, relative to this scene file"
    return row["kind"]


def _value(data: dict, dotted: str) -> Any:
    node: Any = data
    for part in dotted.split("."):
        if not isinstance(node, dict) or part not in node:
            return None
        node = node[part]
    return node


def _inline(value: Any) -> str:
    """``value`` as a one-line TOML value (arrays inline)."""
    if isinstance(value, list | tuple):
        return "[" + ", ".join(_inline(item) for item in value) + "]"
    return tomli_w.dumps({"v": value}).split("=", 1)[1].strip()


def _line(key: str, value: Any) -> str:
    """``key = value`` in TOML (one line)."""
    return f"{tomli_w.dumps({key: 0}).split('=', 1)[0].strip()} = {_inline(value)}"


def starter_text() -> str:
    """The starter scene as TOML text with comments (see the module docstring)."""
    data = default_scene().to_dict()
    version = next(row for row in describe_parameters() if row["name"] == "version")
    lines = [HEADER.rstrip("\n"), "", f"# {version['doc']}", _line("version", SCENE_VERSION)]
    table = None
    for row in describe_parameters():
        name = row["name"]
        if "." not in name:
            continue  # the version, written first
        group, key = name.rsplit(".", 1)
        if group != table:
            lines += ["", f"[{group}]"]
            table = group
        unit = f" [{row['unit']}]" if row["unit"] else ""
        lines.append(f"# {row['doc']}{unit}; {_allowed(row)}")
        value = _value(data, name)
        if value is None:
            example = {"vector": [0.0, 0.0, 0.0], "color": [1.0, 1.0, 1.0],
                       "path": "polar.csv" if key == "polar" else "file.png",
                       "float": row["low"], "int": row["low"], "bool": False,
                       "choice": (row["choices"] or [""])[0]}.get(row["kind"], "")
            lines.append(f"# {_line(key, example)}   (optional: absent by default)")
        else:
            lines.append(_line(key, value))
    return "\n".join(lines) + "\n"
