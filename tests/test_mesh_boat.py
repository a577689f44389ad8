"""Your own boat (SPEC §17): ``boat.model = "mesh"`` from a glTF/GLB, OBJ or PLY file.

An imported GLB renders at its length and draft, its mask is its projected
silhouette, a model that is not watertight takes the stated fallback (and says so),
and bad files are refused naming ``boat.mesh``.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest
import trimesh

from oceanboat.scene.errors import ParameterError
from oceanboat.scene.model import scene_from_dict

ROOT = Path(__file__).resolve().parents[1]
#: A box barge in glTF's axes: 4 along +Z (the bow), 1.2 wide (X), 1 high (Y), in file units.
BARGE = (1.2, 1.0, 4.0)
#: Small and flat: the noise water is the plane y = 0, so the silhouette is exact.
SMALL = {"render": {"width": 160, "height": 90, "spp": 4, "aovs": True},
         "water": {"model": "noise"}, "camera": {"position": [-14.0, 3.0, 9.0], "target": [0.0, 0.5, 0.0],
                                                 "fov": 40.0}}


def _glb(path: Path, mesh: trimesh.Trimesh, color=(0.7, 0.1, 0.1), metallic=0.0, roughness=0.4) -> Path:
    mesh.visual = trimesh.visual.TextureVisuals(material=trimesh.visual.material.PBRMaterial(
        baseColorFactor=[*color, 1.0], metallicFactor=metallic, roughnessFactor=roughness))
    path.write_bytes(trimesh.Scene(mesh).export(file_type="glb"))
    return path


def _scene(path: Path, **boat):
    return scene_from_dict({**SMALL, "boat": {"model": "mesh", "mesh": str(path), **boat}})


def test_an_imported_glb_is_scaled_to_its_length_and_floats_at_its_buoyancy(tmp_path):
    from oceanboat.rendering import mitsuba_scene as ms

    path = _glb(tmp_path / "barge.glb", trimesh.creation.box(BARGE))
    scene = _scene(path, length=8.0, mass=3000.0, heading=90.0)
    # Scaled ×2: 8 m × 2.4 m × 2 m; a box floats at m / (ρ L B).
    draft = ms.boat_draft(scene)
    assert draft == pytest.approx(3000.0 / (1025.0 * 8.0 * 2.4), rel=1e-6)
    vertices = np.concatenate([m.vertices for m in ms.boat_shapes(scene).values()])
    lo, hi = vertices.min(0), vertices.max(0)
    # Heading 90: the bow (+Z of the file) points east, +z of the world.
    np.testing.assert_allclose(hi - lo, [2.4, 2.0, 8.0], atol=1e-6)
    assert lo[1] == pytest.approx(-draft, abs=1e-9)


def _silhouette(scene) -> np.ndarray:
    """Pixel centres inside the projection of the boat's part above the water (y ≥ 0)."""
    from oceanboat.rendering import mitsuba_scene as ms
    from oceanboat.rendering.annotations import camera_model

    camera = camera_model(scene)
    mesh = trimesh.util.concatenate(list(ms.boat_shapes(scene).values()))
    # The faces above y = 0 (no cap: they cover the solid's projection by themselves).
    vertices, faces = trimesh.intersections.slice_faces_plane(
        mesh.vertices, mesh.faces, plane_normal=[0.0, 1.0, 0.0], plane_origin=[0.0, 0.0, 0.0])[:2]
    uv, front = camera.project(vertices)
    assert front.all()
    tri = uv[faces]                                            # (t, 3, 2)
    ys, xs = np.mgrid[0:camera.height, 0:camera.width] + 0.5
    p = np.stack([xs.ravel(), ys.ravel()], 1)[:, None, :]      # (n, 1, 2)

    def side(a, b):
        return (b[..., 0] - a[..., 0]) * (p[..., 1] - a[..., 1]) - (b[..., 1] - a[..., 1]) * (p[..., 0] - a[..., 0])

    s = [side(tri[None, :, i], tri[None, :, (i + 1) % 3]) for i in range(3)]
    inside = ((s[0] >= 0) & (s[1] >= 0) & (s[2] >= 0)) | ((s[0] <= 0) & (s[1] <= 0) & (s[2] <= 0))
    return inside.any(axis=1).reshape(camera.height, camera.width)


def test_the_boat_mask_is_the_projected_silhouette(mi, tmp_path):
    from oceanboat.rendering.renderer import Renderer

    path = _glb(tmp_path / "barge.glb", trimesh.creation.box(BARGE))
    scene = _scene(path, length=8.0, mass=3000.0, heading=60.0)
    result = Renderer(scene).render()
    expected = _silhouette(scene)
    ids = result.layers["boat_id.Y"]
    assert set(np.unique(ids)) == {0.0, 1.0}                   # unfiltered: whole ids only
    got = ids == 1.0
    assert expected.sum() > 150
    # Pixel centres: only centres within float rounding of an edge may differ.
    assert (got != expected).sum() <= 0.02 * expected.sum()
    filtered = result.layers["boat.Y"] > 0.5
    assert (filtered & expected).sum() / (filtered | expected).sum() > 0.9


def test_a_model_that_is_not_watertight_takes_the_stated_fallback(tmp_path):
    from oceanboat.boat import mesh_boat
    from oceanboat.rendering import mitsuba_scene as ms

    box = trimesh.creation.box(BARGE)
    open_box = trimesh.Trimesh(box.vertices, box.faces[:-2], process=False)  # one face missing
    scene = _scene(_glb(tmp_path / "open.glb", open_box), length=8.0)
    with pytest.warns(mesh_boat.MeshNotWatertight, match="not watertight.*0.2 × its height"):
        draft = ms.boat_draft(scene)
    assert draft == pytest.approx(mesh_boat.FALLBACK_DRAFT_FRACTION * 2.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert ms.boat_draft(scene.replace("boat.draft", 0.5)) == 0.5  # boat.draft: no fallback


def test_pbr_factors_become_principled_and_a_phong_fit(tmp_path):
    from oceanboat.rendering import mitsuba_scene as ms

    path = _glb(tmp_path / "steel.glb", trimesh.creation.box(BARGE), color=(0.2, 0.4, 0.6),
                metallic=1.0, roughness=0.3)
    scene = _scene(path)
    path_bsdf = ms.boat_bsdfs(scene.replace("render.integrator", "path"))["mesh0"]["bsdf"]
    assert path_bsdf["type"] == "principled"
    np.testing.assert_allclose(path_bsdf["base_color"]["value"], [0.2, 0.4, 0.6], atol=3e-3)
    assert (path_bsdf["metallic"], path_bsdf["roughness"]) == pytest.approx((1.0, 0.3), abs=3e-3)
    phong = ms.boat_bsdfs(scene)["mesh0"]
    assert phong["type"] == "whitted_material"
    assert phong["kd"] + phong["ks"] + phong["kr"] <= 1.0 and phong["ks"] > 0.3


def test_the_shipped_motor_vessel_is_watertight_small_and_floats(tmp_path):
    from oceanboat.rendering import mitsuba_scene as ms
    from oceanboat.scene.model import load_scene

    glb = ROOT / "scenes" / "motor_vessel.glb"
    assert glb.stat().st_size < 200_000
    scene = load_scene(ROOT / "scenes" / "motor_vessel.toml")
    assert ms.mesh_model(scene).watertight
    assert 0.3 < ms.boat_draft(scene) < 1.5
    # The script in the repository builds the same file.
    import runpy

    runpy.run_path(str(ROOT / "scenes" / "make_motor_vessel.py"))["build"](tmp_path / "mv.glb")
    assert ms.mesh_model(_scene(tmp_path / "mv.glb", length=12.0)).hull.volume == pytest.approx(
        ms.mesh_model(scene).hull.volume)


def _bad(tmp_path: Path, kind: str) -> Path:
    box = trimesh.creation.box(BARGE)
    if kind == "not_a_mesh":
        return _file(tmp_path / "x.glb", b"glTF" + bytes(range(200)))
    if kind == "text_obj":
        return _file(tmp_path / "x.obj", b"hello, this is no mesh\n")
    if kind == "empty":
        return _file(tmp_path / "x.ply", trimesh.Trimesh(box.vertices, np.zeros((0, 3), int)).export(
            file_type="ply"))
    if kind == "nonfinite":
        v = box.vertices.copy()
        v[0, 0] = np.nan
        return _file(tmp_path / "x.obj", trimesh.Trimesh(v, box.faces, process=False).export(file_type="obj"))
    if kind == "huge":
        return _glb(tmp_path / "x.glb", trimesh.Trimesh(box.vertices * 1e9, box.faces))
    if kind == "flat":
        return _glb(tmp_path / "x.glb", trimesh.creation.box((1.2, 1.0, 0.001)))
    if kind == "suffix":
        return _file(tmp_path / "x.stl", box.export(file_type="stl"))
    raise AssertionError(kind)


def _file(path: Path, data) -> Path:
    path.write_bytes(data.encode() if isinstance(data, str) else data)
    return path


BAD = ["not_a_mesh", "text_obj", "empty", "nonfinite", "huge", "flat", "suffix"]


@pytest.mark.parametrize("kind", BAD)
def test_bad_mesh_files_are_refused_naming_boat_mesh(kind, tmp_path):
    path = _bad(tmp_path, kind)
    with pytest.raises(ParameterError) as caught:
        _scene(path)
    assert caught.value.parameter == "boat.mesh", caught.value.message()


def test_a_mesh_model_needs_a_mesh_and_a_mass_it_floats(tmp_path):
    with pytest.raises(ParameterError) as caught:
        scene_from_dict({"boat": {"model": "mesh"}})
    assert caught.value.parameter == "boat.mesh"
    path = _glb(tmp_path / "barge.glb", trimesh.creation.box(BARGE))
    with pytest.raises(ParameterError) as caught:
        _scene(path, length=8.0, mass=1e8)
    assert caught.value.parameter == "boat.mass" and "3.936e+04" in caught.value.message()


# -- textures (issue 12) ---------------------------------------------------------------------------

#: 8×8 sRGB texture: top half red at the left (u < ½), blue at the right; bottom half green.
#: On the barge below the image stands upright on the hull sides, its left at the stern.
def _texture_pixels() -> np.ndarray:
    image = np.zeros((8, 8, 3), np.uint8)
    image[:4, :4] = (230, 20, 20)
    image[:4, 4:] = (20, 20, 230)
    image[4:] = (20, 200, 20)
    return image


def _textured_barge(finish: np.ndarray | None = None, factor=(1.0, 1.0, 1.0)) -> trimesh.Trimesh:
    """The barge with UVs in trimesh's convention (v up): u along the bow axis, v up the side."""
    from PIL import Image

    box = trimesh.creation.box(BARGE)
    lo, hi = box.vertices.min(0), box.vertices.max(0)
    uv = np.stack([(box.vertices[:, 2] - lo[2]) / (hi[2] - lo[2]),
                   (box.vertices[:, 1] - lo[1]) / (hi[1] - lo[1])], 1)
    box.visual = trimesh.visual.TextureVisuals(uv=uv, material=trimesh.visual.material.PBRMaterial(
        baseColorFactor=[*factor, 1.0], baseColorTexture=Image.fromarray(_texture_pixels()),
        metallicFactor=0.0 if finish is None else 1.0, roughnessFactor=1.0,  # glTF: factor × map
        metallicRoughnessTexture=None if finish is None else Image.fromarray(finish)))
    return box


def _write(path: Path, *meshes) -> Path:
    path.write_bytes(trimesh.Scene(list(meshes)).export(file_type="glb"))
    return path


#: A side view of the textured barge (8 m, bow toward +z, 1.4 m above the water): 32×24, 4 spp.
TINY = {"render": {"width": 32, "height": 24, "spp": 4}, "water": {"model": "noise"},
        "camera": {"position": [-13.0, 1.2, 0.0], "target": [0.0, 0.7, 0.0], "fov": 45.0}}


def _tiny(path: Path, **render):
    config = {**TINY, "render": {**TINY["render"], **render},
              "boat": {"model": "mesh", "mesh": str(path), "length": 8.0, "heading": 90.0,
                       "mass": 1025.0 * 8.0 * 2.4 * 0.6}}        # 0.6 m draft of its 2 m
    return scene_from_dict(config)


def _stern_and_bow_pixels(scene, image: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The pixels at ¼ and ¾ of the length (stern, bow), 1.5 m above the keel, on the camera's side."""
    from oceanboat.rendering import mitsuba_scene as ms
    from oceanboat.rendering.annotations import camera_model

    y = 1.5 - ms.boat_draft(scene)
    points = [[-1.2, y, -2.0], [-1.2, y, 2.0]]                 # the side facing the camera (−x)
    uv, front = camera_model(scene).project(points)
    assert front.all()
    return tuple(image[int(v), int(u)] for u, v in uv)


def test_a_glb_base_color_texture_becomes_a_bitmap_with_its_uvs(mi, tmp_path):
    from oceanboat.rendering import mitsuba_scene as ms

    finish = np.zeros((2, 2, 3), np.uint8)
    finish[..., 1], finish[..., 2] = 128, 255                  # roughness ½, metallic 1
    scene = _tiny(_write(tmp_path / "tex.glb", _textured_barge(finish, factor=(1.0, 0.5, 1.0))))
    part = ms.mesh_model(scene).parts["mesh0"]
    # The factor baked in, in linear light: G × 0.5 (200 → 147 in sRGB).
    assert part.textures.base_color[6, 0].tolist() == [20, 147, 20]
    assert (part.metallic, part.roughness) == pytest.approx((1.0, 128 / 255), abs=1e-6)
    assert np.ptp(part.mesh.visual.uv, axis=0) == pytest.approx([1.0, 1.0])
    principled = ms.boat_bsdfs(scene.replace("render.integrator", "path"))["mesh0"]["bsdf"]
    assert principled["base_color"]["type"] == "bitmap" and "raw" not in principled["base_color"]
    assert isinstance(principled["base_color"]["bitmap"], mi.Bitmap)
    assert principled["roughness"]["raw"] and principled["metallic"]["raw"]
    assert np.asarray(principled["metallic"]["bitmap"]).ravel().tolist() == [255] * 4
    whitted = ms.boat_bsdfs(scene)["mesh0"]
    assert whitted["type"] == "whitted_material" and whitted["color"]["type"] == "bitmap"
    assert whitted["ks"] > 0.3                                 # the Phong fit of a metal


@pytest.mark.parametrize("integrator", ["path", "whitted"])
def test_the_texture_shows_the_right_way_round(mi, tmp_path, integrator):
    """Red at the stern, blue at the bow, both in the image's top half: a flipped u or v fails."""
    from oceanboat.rendering.renderer import Renderer

    scene = _tiny(_write(tmp_path / "tex.glb", _textured_barge()), integrator=integrator)
    image = Renderer(scene).render().image
    stern, bow = _stern_and_bow_pixels(scene, image)
    assert stern[0] > 3 * max(stern[1], stern[2]), stern
    assert bow[2] > 3 * max(bow[0], bow[1]), bow


def test_each_primitive_keeps_its_own_material_and_texture(mi, tmp_path):
    from oceanboat.rendering import mitsuba_scene as ms

    plain = trimesh.creation.box((1.2, 0.4, 1.0))
    plain.apply_translation([0.0, 0.7, 0.0])                   # a deckhouse on the barge
    plain.visual = trimesh.visual.TextureVisuals(material=trimesh.visual.material.PBRMaterial(
        baseColorFactor=[0.8, 0.8, 0.1, 1.0], metallicFactor=0.0, roughnessFactor=0.5))
    scene = _tiny(_write(tmp_path / "two.glb", _textured_barge(), plain))
    parts = ms.mesh_model(scene).parts
    assert len(parts) == 2
    textured = [p for p in parts.values() if p.textures is not None]
    assert len(textured) == 1 and len(textured[0].mesh.faces) == 12
    bsdfs = ms.boat_bsdfs(scene.replace("render.integrator", "path"))
    kinds = sorted(b["bsdf"]["base_color"]["type"] for b in bsdfs.values())
    assert kinds == ["bitmap", "rgb"]


def test_the_export_writes_the_texture_and_stock_mitsuba_renders_it(mi, tmp_path):
    import xml.etree.ElementTree as ET

    from oceanboat.jobs.export import export_scene

    finish = np.full((2, 2, 3), 200, np.uint8)
    scene = _tiny(_write(tmp_path / "tex.glb", _textured_barge(finish)), integrator="path")
    out = export_scene(scene, tmp_path / "out").parent          # it returns scene.xml
    written = mi.Bitmap(str(out / "textures" / "boat_mesh0.png"))
    assert np.array_equal(np.asarray(written), _texture_pixels()) and written.srgb_gamma()
    assert (out / "textures" / "boat_mesh0_roughness.png").is_file()
    root = ET.parse(out / "scene.xml").getroot()
    names = {e.get("value") for e in root.iter("string") if e.get("name") == "filename"}
    assert {"textures/boat_mesh0.png", "textures/boat_mesh0_roughness.png",
            "textures/boat_mesh0_metallic.png"} <= names
    # Stock Mitsuba in a fresh interpreter (no oceanboat) renders it: the texture the right way round.
    image = _stock_render(out / "scene.xml", tmp_path / "stock.npy")
    stern, bow = _stern_and_bow_pixels(scene, image)
    assert stern[0] > 3 * max(stern[1], stern[2]) and bow[2] > 3 * max(bow[0], bow[1]), (stern, bow)


def _stock_render(xml: Path, result: Path) -> np.ndarray:
    import os
    import subprocess
    import sys

    from oceanboat.rendering.llvm import find_llvm

    code = ("import sys, numpy as np, mitsuba as mi; mi.set_variant('llvm_ad_rgb'); "
            "np.save(sys.argv[2], np.array(mi.render(mi.load_file(sys.argv[1]), spp=4, seed=3))); "
            "print('IMPORTED', sorted(m for m in sys.modules if m.startswith('oceanboat')))")
    env = {**os.environ, "DRJIT_LIBLLVM_PATH": str(find_llvm())}
    env.pop("PYTHONPATH", None)
    run = subprocess.run([sys.executable, "-c", code, str(xml), str(result)], cwd=result.parent,
                         env=env, capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr[-2000:]
    assert "IMPORTED []" in run.stdout
    return np.load(result)[..., :3]


@pytest.mark.parametrize("damage", ["magic", "data"])
def test_an_undecodable_texture_is_refused_naming_boat_mesh(tmp_path, damage):
    data = bytearray(trimesh.Scene(_textured_barge()).export(file_type="glb"))
    start = data.index(b"\x89PNG")
    if damage == "magic":                                      # trimesh cannot open it
        data[start:start + 8] = b"NOTANIMG"
    else:                                                      # Pillow opens it, cannot decode it
        idat = data.index(b"IDAT", start)
        data[idat + 4:idat + 12] = bytes(8)
    with pytest.raises(ParameterError) as caught:
        _tiny(_file(tmp_path / "bad.glb", bytes(data)))
    assert caught.value.parameter == "boat.mesh"
    assert "texture image cannot be decoded" in caught.value.message()


def _with_json(glb: bytes, change) -> bytes:
    """A GLB whose JSON chunk ``change(header)`` edits (the chunk padded with spaces, as glTF asks)."""
    import json
    import struct

    length = struct.unpack_from("<I", glb, 12)[0]
    header = json.loads(glb[20:20 + length])
    change(header)
    text = json.dumps(header).encode()
    text += b" " * (-len(text) % 4)
    rest = glb[20 + length:]
    return struct.pack("<4sII", b"glTF", 2, 20 + len(text) + len(rest)) + struct.pack(
        "<I4s", len(text), b"JSON") + text + rest


def test_a_ktx2_texture_is_left_out_with_a_warning(tmp_path):
    from oceanboat.boat import mesh_boat
    from oceanboat.rendering import mitsuba_scene as ms

    def ktx2(header):
        header["images"][0]["mimeType"] = "image/ktx2"

    data = _with_json(trimesh.Scene(_textured_barge(factor=(0.2, 0.4, 0.6))).export(file_type="glb"), ktx2)
    with pytest.warns(mesh_boat.MeshTextureSkipped, match="KTX2"):
        scene = _tiny(_file(tmp_path / "ktx2.glb", data))
    part = ms.mesh_model(scene).parts["mesh0"]
    assert part.textures is None and part.base_color == pytest.approx((0.2, 0.4, 0.6), abs=3e-3)
