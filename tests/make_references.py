"""Regenerate the small reference renders that tests/test_references.py compares against.

Run from the repository root after a change that is meant to alter the picture,
look at the new PNGs, and commit them:

    .venv/bin/python tests/make_references.py
"""

from __future__ import annotations

from pathlib import Path

#: The renders: file name → [render] overrides of the built-in default scene.
REFERENCES = {
    "default_whitted.png": {"render.integrator": "whitted"},
    "default_path.png": {"render.integrator": "path"},
}
#: Size and sampling of every reference render (small: they are committed).
SETTINGS = {"render.width": 128, "render.height": 72, "render.spp": 16, "render.seed": 7}
FOLDER = Path(__file__).resolve().parent / "references"


def reference_scene(name: str):
    """The scene of the reference ``name``."""
    from oceanboat.scene import apply_overrides, default_scene

    return apply_overrides(default_scene(), {**SETTINGS, **REFERENCES[name]})


def main() -> None:
    from oceanboat.render import render

    for name in REFERENCES:
        render(reference_scene(name)).save(FOLDER / name)
        print(f"wrote {FOLDER / name}")


if __name__ == "__main__":
    main()
