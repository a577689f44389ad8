"""oceanboat.export: the XML renders in stock Mitsuba (no oceanboat) and agrees with path."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from oceanboat import export
from oceanboat import mitsuba_scene as ms
from oceanboat.scene import apply_overrides, default_scene

SIZE = {"render.width": 64, "render.height": 36, "render.integrator": "path"}
SPP = 32
#: Export agreement: the mean absolute difference of the displayed values
#: (oceanboat.outputs.display_rgb) between stock and oceanboat path renders may
#: exceed that between two oceanboat renders of different seeds (pure noise)
#: by this factor, plus this slack (the bake's bilinear gradient and the
#: Beckmann-for-Phong boat lobes).
NOISE_FACTOR, SLACK = 1.3, 0.01
#: Tolerance on the mean displayed value of the whole image (relative).
MEAN_RTOL = 0.03
#: Near-field water (bottom sixth of the image, ~14–20 m, where the plugin's
#: fading is under way): difference ≤ NEAR_FACTOR × noise there. Measured at
#: 64×36, 32 spp: normalmap 0.0091 vs noise 0.0082; the old bumpmap bake 0.0184.
NEAR_FACTOR = 1.5

STOCK = textwrap.dedent("""
    import sys
    import numpy as np
    import mitsuba as mi
    mi.set_variant("llvm_ad_rgb")
    scene = mi.load_file(sys.argv[1])
    np.save(sys.argv[2], np.array(mi.render(scene, spp=int(sys.argv[3]), seed=77)))
    print("IMPORTED", sorted(m for m in sys.modules if m.startswith("oceanboat")))
""")


def test_baked_height_matches_the_plugin_gradient(mi):
    """Central differences of export.water_height = perlin_water's analytic slope (no fading)."""
    import drjit as dr

    scene = default_scene()
    water = {**ms.water_bsdf(scene), "footprint_per_metre": 0.0}
    bsdf = mi.load_dict(water)
    rng = np.random.default_rng(3)
    x, z = rng.uniform(-30, 30, 500), rng.uniform(-30, 30, 500)
    si = dr.zeros(mi.SurfaceInteraction3f, 500)
    si.p = mi.Point3f(x.astype(np.float32), 0.0, z.astype(np.float32))
    si.wi = mi.Vector3f(0, 0, 1)
    gx, gz = (np.array(g) for g in bsdf.height_gradient(si))
    e = 1e-3
    hx = (export.water_height(water, x + e, z) - export.water_height(water, x - e, z)) / (2 * e)
    hz = (export.water_height(water, x, z + e) - export.water_height(water, x, z - e)) / (2 * e)
    scale = np.sqrt(np.mean(gx ** 2 + gz ** 2))
    assert np.sqrt(np.mean((gx - hx) ** 2 + (gz - hz) ** 2)) < 0.01 * scale


def test_phong_to_beckmann():
    assert export.phong_to_beckmann(0.0) == pytest.approx(1.0)
    assert export.phong_to_beckmann(60.0) == pytest.approx(1 / np.sqrt(121))


@pytest.fixture(scope="module")
def exported(mi, tmp_path_factory):
    out = tmp_path_factory.mktemp("export")
    scene = apply_overrides(default_scene(), SIZE)
    return scene, export.export_scene(scene, out)


def test_xml_is_well_formed_with_relative_paths(exported):
    _, path = exported
    root = ET.parse(path).getroot()
    assert root.tag == "scene" and root.get("version") == "3.0.0"
    names = [e.get("value") for e in root.iter("string") if e.get("name") == "filename"]
    assert "sky.exr" in names and "meshes/boat_hull.ply" in names
    for name in names:
        assert not os.path.isabs(name) and (path.parent / name).is_file()
    types = {e.get("type") for e in root.iter("bsdf")}
    assert {"normalmap", "dielectric", "blendbsdf", "roughconductor", "diffuse"} <= types
    assert not list(path.parent.rglob(".*"))


def test_stock_mitsuba_renders_the_export_like_oceanboat_path(mi, exported, tmp_path):
    """Fresh interpreter, no oceanboat: mi.load_file + render, then compare within noise."""
    from oceanboat.llvm import find_llvm
    from oceanboat.outputs import display_rgb
    from oceanboat.rendering import Renderer

    scene, path = exported
    result = tmp_path / "stock.npy"
    env = {**os.environ, "DRJIT_LIBLLVM_PATH": str(find_llvm())}
    env.pop("PYTHONPATH", None)
    run = subprocess.run([sys.executable, "-c", STOCK, str(path), str(result), str(SPP)],
                         cwd=tmp_path, env=env, capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr[-2000:]
    assert "IMPORTED []" in run.stdout  # oceanboat never entered the subprocess
    stock = np.load(result)
    renderer = Renderer(scene)
    ours_a = renderer.render(seed=1, spp=SPP).image
    ours_b = renderer.render(seed=2, spp=SPP).image
    shown = {name: display_rgb(image) for name, image in
             (("stock", stock), ("a", ours_a), ("b", ours_b))}
    assert shown["stock"].shape == shown["a"].shape
    assert shown["stock"].mean() == pytest.approx(shown["a"].mean(), rel=MEAN_RTOL)
    noise = np.mean(np.abs(shown["a"] - shown["b"]))
    difference = np.mean(np.abs(shown["stock"] - shown["a"]))
    assert difference <= NOISE_FACTOR * noise + SLACK, (difference, noise)
    rows = slice(5 * scene.render.height // 6, None)
    near_noise = np.mean(np.abs(shown["a"] - shown["b"])[rows])
    near = np.mean(np.abs(shown["stock"] - shown["a"])[rows])
    assert near <= NEAR_FACTOR * near_noise, (near, near_noise)


def test_baked_slope_matches_the_plugin_with_fading_for_camera_rays(mi):
    """export.water_slope = perlin_water's faded slope at camera-ray hits (si.t, cos θ)."""
    import drjit as dr

    scene = apply_overrides(default_scene(), SIZE)
    water = ms.water_bsdf(scene)
    bsdf = mi.load_dict(water)
    cam = np.array(scene.camera.position, dtype=float)
    rng = np.random.default_rng(5)
    r, phi = rng.uniform(8.0, 30.0, 400), rng.uniform(0.0, 2 * np.pi, 400)
    x, z = cam[0] + r * np.cos(phi), cam[2] + r * np.sin(phi)
    t = np.sqrt(r * r + cam[1] ** 2)
    si = dr.zeros(mi.SurfaceInteraction3f, 400)
    si.p = mi.Point3f(x.astype(np.float32), 0.0, z.astype(np.float32))
    si.t = mi.Float(t.astype(np.float32))
    si.wi = mi.Vector3f(0.0, np.sqrt(1 - (cam[1] / t) ** 2), cam[1] / t)
    gx, gz = (np.array(g) for g in bsdf.height_gradient(si))
    hx, hz = export.water_slope(water, x, z, camera=cam)
    scale = np.sqrt(np.mean(gx ** 2 + gz ** 2))
    assert scale > 0.01  # the fade has left octaves to compare
    assert np.sqrt(np.mean((gx - hx) ** 2 + (gz - hz) ** 2)) < 0.01 * scale


def test_export_rejects_an_unknown_water_map(mi, tmp_path):
    from oceanboat.errors import ParameterError

    with pytest.raises(ParameterError, match="water_map"):
        export.export_scene(default_scene(), tmp_path, water_map="displacement")
