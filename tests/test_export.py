"""oceanboat.jobs.export: the XML renders in stock Mitsuba (no oceanboat) and agrees with path."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from oceanboat.jobs import export
from oceanboat.rendering import mitsuba_scene as ms
from oceanboat.scene.model import apply_overrides
from oceanboat.scene.model import default_scene as _default_scene

#: The first wave's models, which the agreement below was built for: the noise water
#: (without its roughness hand-off: stock dielectric under normalmap), the seed boat,
#: the constant sky, clear air. The spectral sea's export is tested at the end.
ORIGINAL = {"water.model": "noise", "water.noise_roughness": False, "boat.model": "seed",
            "sky.model": "constant", "atmosphere.aerial_perspective": False}


def default_scene():
    return apply_overrides(_default_scene(), ORIGINAL)

SIZE = {"render.width": 128, "render.height": 72, "render.integrator": "path",
        "render.boat_bsdf": "microfacet", "render.aovs": True}
SPP = 36
#: Agreement within noise, per region (boat, water, sky, near water): the mean
#: absolute difference of the displayed values (oceanboat.rendering.outputs.display_rgb)
#: between the stock render and oceanboat's may exceed that between two
#: oceanboat renders of different seeds (pure noise) by this factor. Measured at
#: 128×72: ≤ 1.06 at 36 spp; at 4096 spp 0.98–1.13 (benchmarks/export_agreement.py),
#: where the bilinear bake of 1.5 texels per footprint had left 1.4 on the water.
NOISE_FACTOR = 1.2
#: Plus this share of the region's mean: the sky is nearly noise-free (mean
#: |Δ| 1e-4 of 0.32), and its horizon pixels see the far sea through two
#: different meshes of the same plane.
SLACK = 1e-3
#: Tolerance on each region's mean displayed value (relative).
MEAN_RTOL = 0.02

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


def test_the_manifest_says_what_each_file_is_and_holds_the_scene(exported):
    scene, path = exported
    manifest = json.loads((path.parent / "manifest.json").read_text())
    written = {p.relative_to(path.parent).as_posix() for p in path.parent.rglob("*") if p.is_file()}
    assert set(manifest["files"]) == written  # every file, and only those
    assert manifest["seed"] == scene.render.seed and manifest["render"] == "sh render.sh"
    assert manifest["scene"]["render"]["width"] == 128
    assert manifest["scene"]["water"]["model"] == "noise"


def test_render_sh_renders_the_export_with_stock_mitsuba(tmp_path):
    """The one-line script the export writes, run as a user would (no oceanboat imported)."""
    import OpenEXR

    scene = apply_overrides(default_scene(), {"render.width": 24, "render.height": 14,
                                              "render.spp": 1, "render.integrator": "path",
                                              "render.boat_bsdf": "microfacet"})
    xml = export.export_scene(scene, tmp_path / "ex")
    env = {k: v for k, v in os.environ.items() if k != "DRJIT_LIBLLVM_PATH"}
    done = subprocess.run(["sh", str(xml.parent / "render.sh"), sys.executable], env=env,
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    with OpenEXR.File(str(xml.parent / "scene.exr")) as exr:
        pixels = next(iter(exr.channels().values())).pixels
    assert pixels.shape[:2] == (14, 24) and np.isfinite(pixels).all() and pixels.mean() > 0


def test_stock_mitsuba_renders_the_export_like_oceanboat_path(mi, exported, tmp_path):
    """Fresh interpreter, no oceanboat: mi.load_file + render, then compare within noise."""
    _assert_agreement(*exported, tmp_path)


@pytest.fixture(scope="module")
def exported_sloop(mi, tmp_path_factory):
    out = tmp_path_factory.mktemp("export_sloop")
    scene = apply_overrides(default_scene(), {**SIZE, "boat.model": "sloop"})
    return scene, export.export_scene(scene, out)


def test_stock_mitsuba_renders_the_exported_sloop_like_oceanboat_path(mi, exported_sloop, tmp_path,
                                                                      monkeypatch):
    """The sloop on the original's water and sky: only the boat differs from the test above.

    Stock Mitsuba has no ``sailcloth`` (diffuse transmission): the export writes the
    sails as ``principledthin`` (:func:`oceanboat.boat.materials.sloop_physical_bsdf_dict`,
    ``stock_only``), and oceanboat's reference here renders that same BSDF; the hull,
    deck, spars and rigging are stock BSDFs in both (``roughplastic``, ``diffuse``,
    ``plastic``, ``roughconductor``).
    """
    from functools import partial

    monkeypatch.setattr(ms, "boat_bsdfs", partial(ms.boat_bsdfs, stock_only=True))
    _assert_agreement(*exported_sloop, tmp_path)


def _assert_agreement(scene, path, tmp_path):
    """Stock Mitsuba's render of the export ``path`` agrees with oceanboat's of ``scene``, per region."""
    from oceanboat.jobs.comparison import region_masks
    from oceanboat.rendering.llvm import find_llvm
    from oceanboat.rendering.outputs import display_rgb
    from oceanboat.rendering.renderer import Renderer

    result = tmp_path / "stock.npy"
    env = {**os.environ, "DRJIT_LIBLLVM_PATH": str(find_llvm())}
    env.pop("PYTHONPATH", None)
    run = subprocess.run([sys.executable, "-c", STOCK, str(path), str(result), str(SPP)],
                         cwd=tmp_path, env=env, capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr[-2000:]
    assert "IMPORTED []" in run.stdout  # oceanboat never entered the subprocess
    stock = np.load(result)[..., :3]
    renderer = Renderer(scene)
    first = renderer.render(seed=1, spp=SPP)
    second = renderer.render(seed=2, spp=SPP)
    shown = {name: display_rgb(image) for name, image in
             (("stock", stock), ("a", first.image), ("b", second.image))}
    assert shown["stock"].shape == shown["a"].shape
    masks = region_masks(scene, first.layers, renderer.mi)
    near = np.zeros_like(masks["water"])
    near[5 * scene.render.height // 6:] = True
    masks["near water"] = masks["water"] & near
    for name in ("all", "boat", "water", "near water", "sky"):
        m = masks[name]
        assert m.sum() > 100, name
        noise = np.abs(shown["a"] - shown["b"])[m].mean()
        difference = np.abs(shown["stock"] - shown["a"])[m].mean()
        slack = SLACK * shown["a"][m].mean()
        print(f"{name}: difference / noise = {difference / noise:.3f}")  # pytest -s shows the factors
        assert difference <= NOISE_FACTOR * noise + slack, (name, difference, noise)
        assert shown["stock"][m].mean() == pytest.approx(shown["a"][m].mean(), rel=MEAN_RTOL), name


def test_baked_normals_are_the_plugins(mi, exported):
    """Each texel of a normal map decodes to perlin_water's own normal at its centre."""
    import drjit as dr

    scene, path = exported
    water = ms.water_bsdf(scene)
    radii, n = export.ring_layout(scene, water)
    cx, _, cz = scene.camera.position
    bsdf = mi.load_dict(water)
    rng = np.random.default_rng(5)
    for k, outer in enumerate(radii):
        texels = np.array(mi.Bitmap(str(path.parent / f"textures/water_normal_{k}.exr")))
        assert texels.shape == (n, n, 3)
        row, col = rng.integers(0, n, 300), rng.integers(0, n, 300)
        texel = 2.0 * outer / n
        x = cx - outer + (col + 0.5) * texel
        z = cz - outer + (row + 0.5) * texel
        local = 2.0 * texels[row, col] - 1.0  # (s, t, n) = (+x, −z, +y)
        baked = np.stack([local[:, 0], local[:, 2], -local[:, 1]])
        si = dr.zeros(mi.SurfaceInteraction3f, 300)
        si.p = mi.Point3f(x.astype(np.float32), 0.0, z.astype(np.float32))
        si.n = mi.Normal3f(0.0, 1.0, 0.0)
        si.sh_frame = mi.Frame3f(si.n)
        si.wi = mi.Vector3f(0.0, 0.0, 1.0)  # seen from above: no view-dependent flip
        np.testing.assert_allclose(baked, np.array(bsdf.perturbed_normal(si)), atol=1e-5)


def test_export_rejects_an_unknown_water_map(mi, tmp_path):
    from oceanboat.scene.errors import ParameterError

    with pytest.raises(ParameterError, match="water_map"):
        export.export_scene(default_scene(), tmp_path, water_map="displacement")


def test_textures_travel_with_the_export(mi, tmp_path):
    """A BMP that Mitsuba reads is copied; one it cannot read (32-bit) is written as PNG."""
    from PIL import Image

    from oceanboat.boat import materials

    rgba = np.zeros((8, 8, 4), np.uint8)
    rgba[..., 0], rgba[..., 3] = 200, 255
    odd = tmp_path / "hull32.bmp"
    Image.fromarray(rgba, "RGBA").save(odd, format="BMP")
    assert not materials.bmp_is_plain(odd)
    plain = tmp_path / "sail24.bmp"
    Image.fromarray(rgba[..., :3], "RGB").save(plain, format="BMP")
    assert materials.bmp_is_plain(plain)
    scene = apply_overrides(default_scene(), {**SIZE, "boat.hull_texture": str(odd),
                                              "boat.sail_texture": str(plain)})
    path = export.export_scene(scene, tmp_path / "out")
    names = [e.get("value") for e in ET.parse(path).getroot().iter("string")
             if e.get("name") == "filename"]
    assert "textures/boat_hull.png" in names and "textures/boat_sail.bmp" in names
    hull = np.array(mi.Bitmap(str(path.parent / "textures/boat_hull.png")))
    assert hull.shape[:2] == (8, 8) and np.all(hull[..., 0] == 200)
    assert mi.load_file(str(path)) is not None


def test_stock_mitsuba_renders_the_exported_spectral_sea(mi, tmp_path):
    """The spectral sea exports as flat rings with the plugin's own normals and roughness baked
    (stock normalmap over a Beckmann roughdielectric, α isotropic = √(σu² + σc²)); stock
    Mitsuba renders it. Stated differences: no displaced geometry (the long waves are only
    in the normals), isotropic roughness. The water's mean agrees within 10 % and the sky's
    within 1 % (measured at 128×72, 36 spp: see the closing note of issue 10)."""
    from oceanboat.jobs.comparison import region_masks
    from oceanboat.rendering.llvm import find_llvm
    from oceanboat.rendering.outputs import display_rgb
    from oceanboat.rendering.renderer import Renderer

    scene = apply_overrides(_default_scene(), {**SIZE, "boat.model": "seed", "atmosphere.aerial_perspective": False,
                                               "water.foam": False})
    path = export.export_scene(scene, tmp_path / "out")
    types = {e.get("type") for e in ET.parse(path).getroot().iter("bsdf")}
    assert {"normalmap", "roughdielectric"} <= types
    result = tmp_path / "stock.npy"
    env = {**os.environ, "DRJIT_LIBLLVM_PATH": str(find_llvm())}
    env.pop("PYTHONPATH", None)
    run = subprocess.run([sys.executable, "-c", STOCK, str(path), str(result), str(SPP)],
                         cwd=tmp_path, env=env, capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr[-2000:]
    stock = display_rgb(np.load(result)[..., :3])
    renderer = Renderer(scene)
    first = renderer.render(seed=1, spp=SPP)
    ours = display_rgb(first.image)
    masks = region_masks(scene, first.layers, renderer.mi)
    assert np.isfinite(stock).all()
    assert stock[masks["sky"]].mean() == pytest.approx(ours[masks["sky"]].mean(), rel=0.01)
    assert stock[masks["water"]].mean() == pytest.approx(ours[masks["water"]].mean(), rel=0.10)
