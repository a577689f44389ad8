"""The public Python API: top-level names, laziness, and the README's example."""

from __future__ import annotations

import subprocess
import sys

import pytest

import oceanboat


@pytest.mark.parametrize("name", oceanboat.__all__)
def test_public_names_resolve(name):
    assert getattr(oceanboat, name) is not None


def test_functions_are_not_shadowed_by_their_modules():
    # Importing a submodule sets an attribute of the package: no module may be
    # named like a public function.
    import oceanboat.jobs.animation  # noqa: F401
    import oceanboat.jobs.comparison  # noqa: F401
    import oceanboat.jobs.export  # noqa: F401
    import oceanboat.rendering.renderer  # noqa: F401

    for name in ("render", "animate", "compare", "export_scene"):
        assert callable(getattr(oceanboat, name)), name
    assert oceanboat.animate.__module__ == "oceanboat.jobs.animation"


def test_import_is_light():
    code = ("import sys, oceanboat; heavy = [m for m in ('mitsuba', 'drjit', 'trimesh', "
            "'matplotlib') if m in sys.modules]; print(heavy)")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            timeout=60)
    assert result.stdout.strip() == "[]"


def test_readme_example(mi, tmp_path):
    scene = oceanboat.default_scene().replace("wind.speed", 10)
    scene = scene.replace("render.width", 48).replace("render.height", 27).replace("render.spp", 2)
    picture = oceanboat.render(scene)
    picture.save(tmp_path / "windy.png")
    assert (tmp_path / "windy.png").stat().st_size > 0
    assert picture._repr_png_().startswith(b"\x89PNG")
