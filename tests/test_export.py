"""oceanboat.jobs.export: the XML renders in stock Mitsuba (no oceanboat) and agrees with path."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from oceanboat.jobs import export
from oceanboat.jobs import export_agreement as check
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
#: Agreement within noise, per region (oceanboat.jobs.export_agreement: boat, water,
#: near water, far water, the horizon band, sky): the mean absolute difference of the
#: displayed values between the stock render and oceanboat's may exceed that between two
#: oceanboat renders of different seeds (pure noise) by NOISE_FACTOR, plus SLACK of the
#: region's mean, and the region means agree within MEAN_RTOL. Noise water, measured at
#: 128×72: ≤ 1.06 at 36 spp; at 4096 spp 0.98–1.13 (benchmarks/export_agreement.py),
#: where the bilinear bake of 1.5 texels per footprint had left 1.4 on the water.
NOISE_FACTOR, SLACK, MEAN_RTOL = check.NOISE_FACTOR, check.SLACK, check.MEAN_RTOL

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


def _agreement(scene, path, tmp_path) -> dict:
    """Per region, stock Mitsuba's render of the export ``path`` against oceanboat's of ``scene``."""
    from oceanboat.rendering.outputs import display_rgb
    from oceanboat.rendering.renderer import Renderer

    stock = check.stock_render(path, SPP, 77, tmp_path, timeout=300)  # no oceanboat in there
    renderer = Renderer(scene)
    first = renderer.render(seed=1, spp=SPP)
    second = renderer.render(seed=2, spp=SPP)
    assert stock.shape == first.image.shape
    masks = check.regions(scene, first.layers, renderer.mi)
    result = check.measure(display_rgb(stock), display_rgb(first.image), display_rgb(second.image), masks)
    for name, entry in result.items():  # pytest -s shows the factors
        print(f"{name}: difference / noise = {entry['ratio']:.3f}, means {entry['mean_stock']:.4f} "
              f"vs {entry['mean_ours']:.4f} (z = {entry['z']:+.1f})")
    return result


def _assert_agreement(scene, path, tmp_path):
    """Stock Mitsuba's render of the export ``path`` agrees with oceanboat's of ``scene``, per region."""
    result = _agreement(scene, path, tmp_path)
    for name, entry in result.items():
        assert entry["pixels"] > 100, name
        assert check.agrees(entry), (name, entry)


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


#: The spectral sea's agreement scene: the default (spectral sea, sunsky, the wake and its
#: foam) with the seed boat and clear air (stock path has no aerial perspective).
SPECTRAL = {**SIZE, "boat.model": "seed", "atmosphere.aerial_perspective": False}


@pytest.fixture(scope="module")
def exported_sea(mi, tmp_path_factory):
    out = tmp_path_factory.mktemp("export_sea")
    scene = apply_overrides(_default_scene(), SPECTRAL)
    return scene, export.export_scene(scene, out)


def test_the_spectral_sea_exports_as_the_renderers_mesh(mi, exported_sea):
    """The PLYs hold the renderer's own displaced, round-Earth vertices and all its triangles."""
    from oceanboat.sea.mesh import earth_drop

    scene, path = exported_sea
    _, frame = ms._spectral_sea(scene)
    root = ET.parse(path).getroot()
    names = [e.get("value") for e in root.iter("string") if e.get("name") == "filename"
             and e.get("value").startswith("meshes/water")]
    assert "meshes/water_far.ply" in names and len(names) >= 3
    types = {e.get("type") for e in root.iter("bsdf")}
    assert {"blendbsdf", "normalmap", "roughdielectric", "twosided"} <= types
    alphas = {e.get("name") for e in root.iter("texture")}
    assert {"alpha_u", "alpha_v", "normalmap", "weight"} <= alphas
    from oceanboat.jobs.export_assets import FOAM_ALBEDO
    from oceanboat.plugins.spectral_water import FOAM_ALBEDO as PLUGIN_FOAM_ALBEDO

    foam = [[float(v) for v in rgb.get("value").split()] for shape in root.iter("shape")
            if shape.get("id").startswith("water_") for two in shape.iter("bsdf")
            if two.get("type") == "twosided" for rgb in two.iter("rgb")]
    assert FOAM_ALBEDO == PLUGIN_FOAM_ALBEDO
    assert len(foam) == len(names) and np.all(np.array(foam) == FOAM_ALBEDO)
    faces, vertices = 0, set()
    for name in names:
        mesh = mi.load_dict({"type": "ply", "filename": str(path.parent / name)})
        params = mi.traverse(mesh)
        faces += mesh.face_count()
        vertices.update(map(tuple, np.array(params["vertex_positions"]).reshape(-1, 3)))
    assert faces == len(frame.faces)
    assert vertices == set(map(tuple, frame.positions))  # the very float32 vertices
    edge = np.hypot(*frame.texcoords.T).max()
    assert frame.positions[:, 1].min() < -0.99 * earth_drop(edge)  # the far sea curves down with the Earth


def test_baked_sea_maps_are_the_plugins_at_the_camera_rays_hits(mi, exported_sea):
    """At the points the camera sees, stock normalmap's perturbed normal (decoded in the frame
    Mitsuba gives the exported triangle) and the baked α_u, α_v are spectral_water's own."""
    from oceanboat.sea import surface
    from oceanboat.sea.mesh import locate

    scene, path = exported_sea
    ours_scene = mi.load_dict({"type": "scene", "water": ms.spectral_water_mesh(mi, scene)})
    shapes, maps = {"type": "scene"}, {}
    for shape in ET.parse(path).getroot().iter("shape"):
        if shape.get("id", "").startswith("water_"):
            shapes[shape.get("id")] = {"type": "ply", "face_normals": True,
                                       "filename": str(path.parent / shape[0].get("value"))}
            maps[shape.get("id")] = {t.get("name"): str(path.parent / t.find("string").get("value"))
                                     for t in shape.iter("texture")}
    stock_scene = mi.load_dict(shapes)
    sensor = mi.load_dict(ms.sensor_dict(mi, scene))
    h, w = scene.render.height, scene.render.width
    ys, xs = np.meshgrid(np.arange(h // 2, h), np.arange(w), indexing="ij")
    uv = mi.Point2f(((xs.ravel() + 0.5) / w).astype(np.float32), ((ys.ravel() + 0.5) / h).astype(np.float32))
    ray, _ = sensor.sample_ray(0.0, 0.5, uv, mi.Point2f(0.5, 0.5))
    ours, theirs = ours_scene.ray_intersect(ray), stock_scene.ray_intersect(ray)
    # The normal before the view-dependent mirroring of one facing away from the viewer
    # (the plugin's and stock normalmap's flip_invalid_normals, the same at render time).
    gx, gz, un_u, un_c = (np.array(v) for v in ours_scene.shapes()[0].bsdf().slopes(ours)[:4])
    expected = np.stack([-gx, np.ones_like(gx), -gz], axis=-1)
    expected /= np.linalg.norm(expected, axis=1, keepdims=True)
    expected_alpha = np.sqrt(2.0 * np.stack([un_u, un_c], axis=-1))
    got, got_alpha = np.zeros_like(expected), np.zeros_like(expected_alpha)
    seen = np.zeros(len(expected), bool)
    for shape in stock_scene.shapes():
        mine = np.array(theirs.shape == mi.ShapePtr(shape)) & np.array(theirs.is_valid())
        if not mine.any():
            continue
        tex = {name: mi.load_dict({"type": "bitmap", "filename": f, "raw": True, "filter_type": "bilinear",
                                   "wrap_mode": "clamp"}) for name, f in maps[shape.id()].items()}
        normal = 2.0 * np.array(tex["normalmap"].eval(theirs)).T - 1.0
        normal /= np.linalg.norm(normal, axis=1, keepdims=True)
        world = np.array(theirs.sh_frame.to_world(mi.Vector3f(*normal.T.astype(np.float32)))).T
        got[mine] = world[mine]
        got_alpha[mine] = np.stack([np.array(tex["alpha_u"].eval_1(theirs)),
                                    np.array(tex["alpha_v"].eval_1(theirs))], axis=-1)[mine]
        seen |= mine
    assert seen.sum() > 1000 and np.allclose(np.array(ours.p).T[seen], np.array(theirs.p).T[seen], atol=1e-3)
    angle = np.arccos(np.clip(np.sum(got[seen] * expected[seen], axis=1), -1.0, 1.0))
    # Texels within one of a triangle's edge blend its frame with the neighbour's (the normals
    # are stored in the triangle's frame, where stock normalmap perturbs it): the error is there.
    _, bary = locate(surface.grid_for(scene.camera.position[1]), *np.array(ours.uv)[:, seen])
    inner = bary.min(axis=1) > 0.1
    rms, rms_inner = np.sqrt(np.mean(angle ** 2)), np.sqrt(np.mean(angle[inner] ** 2))
    print(f"rms angle {rms:.2e} rad ({rms_inner:.2e} inside the triangles), max {angle.max():.2e}")
    assert rms < 1e-2 and rms_inner < 2e-3 and inner.sum() > 0.3 * seen.sum()  # rad
    np.testing.assert_allclose(got_alpha[seen], expected_alpha[seen], rtol=0.02)


def test_stock_mitsuba_renders_the_exported_spectral_sea_like_oceanboat_path(mi, exported_sea, tmp_path):
    """The spectral sea (the renderer's displaced round-Earth mesh; its normals, anisotropic
    roughness and wake foam baked: stock blendbsdf of normalmap over roughdielectric and a
    two-sided diffuse), the sunsky (sky.exr: sky_map's radiance on 8× its rows), the seed boat:
    within noise in every region, the horizon band included. The export of issue 10's first
    round (flat rings, isotropic α, the coarse sky.exr) fails this: water 2.3× the noise and
    its mean +6.4 %, near water 2.8× and +10 %, horizon band 2.2× and −1.9 % (measured)."""
    _assert_agreement(*exported_sea, tmp_path)
