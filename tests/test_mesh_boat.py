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
