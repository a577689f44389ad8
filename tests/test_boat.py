"""Tests of oceanboat.boat.meshes: invariants against trimesh's own checks and analytic values."""

from __future__ import annotations

import math
import os

import numpy as np
import pytest
import trimesh
from scipy.spatial import cKDTree
from trimesh.intersections import mesh_plane, slice_faces_plane

from oceanboat.boat.meshes import (
    DEFAULT_MASS_KG,
    MAST_FRACTION,
    SAIL_THICKNESS,
    BoatDimensions,
    BoatMeshes,
    boat_meshes,
    build_boat,
    buoyancy_draft,
    export_boat,
    mitsuba_texcoords,
    place_boat,
    submerged_volume,
)
from oceanboat.scene.errors import ParameterError

#: Relative tolerance of lengths that the construction sets exactly.
EXACT = 1e-9

DIMS = {
    "default": BoatDimensions(),
    "long_nose": BoatDimensions(length=8.0, width=2.5, board_height=1.0, nose_length=7.5,
                                mast_height=9.0, sail_width=4.0, sail_height=8.0),
    "narrow_stubby": BoatDimensions(length=4.0, width=0.2, board_height=0.3, nose_length=0.05,
                                    mast_height=3.0, sail_width=3.9, sail_height=3.0),
    "ship": BoatDimensions(length=150.0, width=25.0, board_height=20.0, nose_length=30.0,
                           mast_height=60.0, sail_width=50.0, sail_height=45.0),
}


@pytest.fixture(scope="module", params=list(DIMS))
def boat(request):
    """(dims, meshes in the boat frame) for each set of dimensions."""
    dims = DIMS[request.param].check()
    return dims, build_boat(dims)


def _deck_y_at(hull: trimesh.Trimesh, x: float) -> float:
    """Deck height on the centre line at x, measured on the mesh (plane section)."""
    segments = mesh_plane(hull, plane_normal=[1.0, 0.0, 0.0], plane_origin=[x, 0.0, 0.0])
    points = segments.reshape(-1, 3)
    return float(points[:, 1].max())


def _volume_below_by_trimesh(mesh: trimesh.Trimesh, level: float) -> float:
    """Volume under y = level, clipped by trimesh's own slicer (no cap needed:
    the flux of (0, y − level, 0) through the cap is zero)."""
    verts, faces = slice_faces_plane(mesh.vertices, mesh.faces, plane_normal=[0.0, -1.0, 0.0],
                                     plane_origin=[0.0, level, 0.0])[:2]
    tri = verts[faces]
    area_y = 0.5 * np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])[:, 1]
    return float(np.sum(area_y * (tri[:, :, 1].mean(axis=1) - level)))


# -- hull --------------------------------------------------------------------

def test_hull_is_a_closed_outward_solid(boat):
    _, meshes = boat
    hull = meshes.hull
    assert hull.is_watertight
    assert hull.is_winding_consistent
    assert hull.is_volume
    assert hull.volume > 0.0
    assert hull.body_count == 1


def test_hull_extents_match_dimensions(boat):
    dims, meshes = boat
    lo, hi = meshes.hull.bounds
    assert hi[0] - lo[0] == pytest.approx(dims.length, rel=EXACT)
    assert lo[0] == pytest.approx(-dims.length / 2, rel=EXACT)
    assert hi[2] - lo[2] == pytest.approx(dims.width, rel=EXACT)
    assert hi[1] - lo[1] == pytest.approx(dims.board_height, rel=EXACT)
    assert lo[1] == pytest.approx(0.0, abs=EXACT)  # y = 0 is the keel bottom


def test_hull_is_mirror_symmetric(boat):
    _, meshes = boat
    verts = meshes.hull.vertices
    mirrored = verts * [1.0, 1.0, -1.0]
    # Every mirrored vertex is a vertex.
    distance, _ = cKDTree(verts).query(mirrored)
    assert distance.max() < 1e-12


def test_bow_is_a_point_and_stern_a_transom(boat):
    dims, meshes = boat
    verts = meshes.hull.vertices
    tip = verts[np.isclose(verts[:, 0], dims.length / 2)]
    assert np.all(np.abs(tip[:, 2]) < 1e-12)  # the stem lies in the centre plane
    stern = verts[np.isclose(verts[:, 0], -dims.length / 2)]
    assert np.ptp(stern[:, 2]) > 0.5 * dims.width  # a wide, flat stern


def test_hull_is_wider_amidships_than_near_the_bow():
    dims = DIMS["default"]
    hull = build_boat(dims).hull
    def beam_at(x):
        return np.ptp(mesh_plane(hull, [1.0, 0, 0], [x, 0, 0]).reshape(-1, 3)[:, 2])
    assert beam_at(0.0) == pytest.approx(dims.width, rel=1e-3)
    assert beam_at(dims.length / 2 - 0.25 * dims.nose_length) < 0.6 * dims.width


# -- normals and UVs -----------------------------------------------------------

@pytest.mark.parametrize("part", ["hull", "mast", "sail"])
def test_vertex_normals_agree_with_face_normals(boat, part):
    _, meshes = boat
    mesh = getattr(meshes, part)
    normals = mesh.vertex_normals
    assert normals.shape == mesh.vertices.shape
    np.testing.assert_allclose(np.linalg.norm(normals, axis=1), 1.0, atol=1e-12)
    dots = np.einsum("fij,fj->fi", normals[mesh.faces], mesh.face_normals)
    assert dots.min() > 0.0
    weighted = float(np.sum(dots.mean(axis=1) * mesh.area_faces) / mesh.area)
    assert weighted > 0.98


@pytest.mark.parametrize("part", ["mast", "sail"])
def test_thin_parts_are_closed_once_merged(boat, part):
    _, meshes = boat
    merged = getattr(meshes, part).copy()
    merged.merge_vertices(merge_tex=True, merge_norm=True)
    assert merged.is_watertight and merged.is_winding_consistent
    assert merged.volume > 0.0


@pytest.mark.parametrize("part", ["hull", "mast", "sail"])
def test_uvs_present(boat, part):
    dims, meshes = boat
    mesh = getattr(meshes, part)
    uv = np.asarray(mesh.visual.uv)
    assert uv.shape == (len(mesh.vertices), 2)
    assert np.all(np.isfinite(uv))
    assert uv.max() <= 1.0 + 1e-12 and uv[:, 1].min() >= 0.0
    # Only the transom's interior reaches below u = 0 (by its distance from the edge).
    assert uv[:, 0].min() >= (-dims.board_height / dims.length if part == "hull" else 0.0)


def test_hull_uv_runs_along_the_length(boat):
    dims, meshes = boat
    hull = meshes.hull
    uv = np.asarray(hull.visual.uv)
    side = hull.vertices[:, 0] > -dims.length / 2 + 1e-9  # all but the transom
    np.testing.assert_allclose(uv[side, 0], (hull.vertices[side, 0] + dims.length / 2)
                               / dims.length, atol=1e-12)
    # v: 0.5 on the keel line, above on starboard, below on port.
    keel = (np.isclose(hull.vertices[:, 2], 0.0) & (hull.vertices[:, 1] < 0.3 * dims.board_height)
            & (hull.vertices[:, 0] < dims.length / 2 - 1e-9))  # not the stem
    assert np.all(np.isclose(uv[keel, 1], 0.5))
    star = hull.vertices[:, 2] > 1e-6
    assert np.all(uv[star, 1] > 0.5) and np.all(uv[hull.vertices[:, 2] < -1e-6, 1] < 0.5)


def test_sail_uv_spans_the_unit_square_on_each_face():
    sail = build_boat(DIMS["default"]).sail
    uv = np.asarray(sail.visual.uv)
    for sign in (1.0, -1.0):
        face_ids = np.flatnonzero(np.isclose(sail.face_normals[:, 2], sign))
        corners = uv[np.unique(sail.faces[face_ids])]
        assert sorted(map(tuple, np.round(corners, 12))) == [(0, 0), (0, 1), (1, 0), (1, 1)]


def test_mitsuba_texcoords_flip_v():
    sail = build_boat(DIMS["default"]).sail
    uv = np.asarray(sail.visual.uv)
    flipped = mitsuba_texcoords(sail)
    assert flipped.dtype == np.float32 and flipped.shape == uv.shape
    np.testing.assert_allclose(flipped, np.stack([uv[:, 0], 1.0 - uv[:, 1]], axis=1), atol=1e-7)
    # The head of the sail (top) gets Mitsuba's v = 0: the image's top row.
    head = sail.vertices[:, 1] == sail.vertices[:, 1].max()
    assert np.all(flipped[head, 1] == 0.0)


# -- mast and sail ---------------------------------------------------------------

def test_mast_cross_section_and_position(boat):
    dims, meshes = boat
    mast = meshes.mast
    side = dims.length * MAST_FRACTION
    assert MAST_FRACTION == pytest.approx(1 / 40)
    lo, hi = mast.bounds
    assert hi[0] - lo[0] == pytest.approx(side, rel=EXACT)
    assert hi[2] - lo[2] == pytest.approx(side, rel=EXACT)
    centre = 0.5 * (lo + hi)
    assert centre[0] == pytest.approx(-dims.sail_width / 2, rel=EXACT)
    assert centre[2] == pytest.approx(0.0, abs=EXACT)
    deck = _deck_y_at(meshes.hull, -dims.sail_width / 2)
    assert hi[1] - deck == pytest.approx(dims.mast_height, abs=1e-3 * dims.board_height)
    # Stands on the deck: its foot is inside the hull, above the keel.
    assert 0.0 < lo[1] < deck
    # Its whole footprint lies on the deck.
    for x in (lo[0], hi[0]):
        beam = np.ptp(mesh_plane(meshes.hull, [1.0, 0, 0], [x, 0, 0]).reshape(-1, 3)[:, 2])
        assert beam > side


def test_sail_area_and_place(boat):
    dims, meshes = boat
    sail, mast = meshes.sail, meshes.mast
    for sign in (1.0, -1.0):
        faces = np.isclose(sail.face_normals[:, 2], sign)
        assert sail.area_faces[faces].sum() == pytest.approx(dims.sail_width * dims.sail_height,
                                                             rel=EXACT)
    lo, hi = sail.bounds
    assert hi[1] == pytest.approx(mast.bounds[1][1], rel=EXACT)  # top at the mast's top
    assert hi[1] - lo[1] == pytest.approx(dims.sail_height, rel=EXACT)
    assert lo[0] == pytest.approx(-dims.sail_width / 2, rel=EXACT)  # from the mast's axis
    assert hi[0] == pytest.approx(dims.sail_width / 2, rel=EXACT)  # ... forward
    assert hi[2] - lo[2] == pytest.approx(SAIL_THICKNESS, rel=EXACT)


@pytest.mark.parametrize("angle", [0.0, 30.0, 90.0, -45.0, 180.0])
def test_boom_angle_turns_the_sail_about_the_mast(angle):
    dims = DIMS["default"]
    sail = build_boat(dims, boom_angle_deg=angle).sail
    mast_x = -dims.sail_width / 2
    # The centre of the sail's mid-plane is half a width from the mast, at
    # compass-like angle: positive turns the free end to starboard (+z).
    centre = sail.vertices.mean(axis=0)
    a = math.radians(angle)
    assert centre[0] == pytest.approx(mast_x + 0.5 * dims.sail_width * math.cos(a), abs=1e-9)
    assert centre[2] == pytest.approx(0.5 * dims.sail_width * math.sin(a), abs=1e-9)
    # Area unchanged, still vertical.
    assert sail.area == pytest.approx(build_boat(dims).sail.area, rel=EXACT)
    assert np.ptp(sail.vertices[:, 1]) == pytest.approx(dims.sail_height, rel=EXACT)


def test_metadata():
    dims = DIMS["default"]
    meshes = build_boat(dims, boom_angle_deg=12.0)
    assert list(meshes.as_dict()) == ["hull", "mast", "sail"]
    for name, mesh in meshes.as_dict().items():
        assert mesh.metadata["name"] == name and mesh.metadata["frame"] == "boat"
        assert mesh.metadata["dimensions"]["length"] == dims.length
    assert meshes.sail.metadata["boom_angle_deg"] == 12.0
    placed = place_boat(meshes, (1.0, 2.0), 45.0, 0.2)
    assert placed.hull.metadata["frame"] == "world"
    assert placed.hull.metadata["draft_m"] == 0.2
    assert meshes.hull.metadata["frame"] == "boat"  # the input is not changed


# -- buoyancy -------------------------------------------------------------------

@pytest.mark.parametrize("level", [-1.0, 0.0, 0.3, 1.0, 1.7, 2.0, 5.0])
def test_submerged_volume_of_a_box(level):
    box = trimesh.creation.box(extents=(3.0, 2.0, 1.5))  # y from −1 to 1
    expected = 3.0 * 1.5 * min(max(level + 1.0, 0.0), 2.0)
    assert submerged_volume(box, level) == pytest.approx(expected, rel=1e-12, abs=1e-12)


def _v_prism(length: float, half_beam: float, depth: float) -> trimesh.Trimesh:
    """A V-bottomed prism (triangular section, apex down at y = 0) along x."""
    verts = []
    for x in (-length / 2, length / 2):
        verts += [(x, 0.0, 0.0), (x, depth, half_beam), (x, depth, -half_beam)]
    faces = [(0, 2, 1), (3, 4, 5), (0, 1, 4), (0, 4, 3), (1, 2, 5), (1, 5, 4), (2, 0, 3),
             (2, 3, 5)]
    mesh = trimesh.Trimesh(verts, faces, process=False)
    if mesh.volume < 0:
        mesh.invert()
    return mesh


@pytest.mark.parametrize("draft", [0.05, 0.2, 0.5, 0.8])
def test_submerged_volume_of_a_v_hull_is_analytic(draft):
    # Section below the waterline: a triangle of half-width b·d/D, height d.
    length, half_beam, depth = 5.0, 1.0, 0.8
    prism = _v_prism(length, half_beam, depth)
    assert prism.is_watertight and prism.volume == pytest.approx(length * half_beam * depth)
    expected = length * half_beam * draft**2 / depth
    assert submerged_volume(prism, draft) == pytest.approx(expected, rel=1e-12)


def test_submerged_volume_of_a_sphere_cap():
    radius, h = 1.0, 0.6
    sphere = trimesh.creation.icosphere(subdivisions=5, radius=radius)
    cap = math.pi * h**2 * (3 * radius - h) / 3
    assert submerged_volume(sphere, -radius + h) == pytest.approx(cap, rel=2e-3)


@pytest.mark.parametrize("level", [0.05, 0.2, 0.45, 0.8, 2.0])
def test_submerged_volume_agrees_with_trimesh_slicing(level):
    hull = build_boat(DIMS["default"]).hull
    assert submerged_volume(hull, level) == pytest.approx(
        _volume_below_by_trimesh(hull, level), rel=1e-9)
    if level >= DIMS["default"].board_height:
        assert submerged_volume(hull, level) == pytest.approx(hull.volume, rel=1e-12)


@pytest.mark.parametrize("mass", [50.0, 300.0, DEFAULT_MASS_KG, 1200.0, 2500.0])
def test_draft_floats_the_mass(mass):
    dims = DIMS["default"]
    draft = buoyancy_draft(dims, mass)
    placed = boat_meshes(dims, draft=draft, heading_deg=33.0, position_xz=(4.0, -7.0))
    assert placed.hull.bounds[0][1] == pytest.approx(-draft, abs=1e-12)
    displaced = _volume_below_by_trimesh(placed.hull, 0.0)
    assert displaced * 1025.0 == pytest.approx(mass, rel=5e-3)


def test_default_draft_is_believable():
    draft = buoyancy_draft(BoatDimensions())
    assert 0.10 <= draft <= 0.25
    assert boat_meshes().hull.bounds[0][1] == pytest.approx(-draft, abs=1e-12)


def test_draft_grows_with_mass_and_falls_with_density():
    dims = DIMS["default"]
    drafts = [buoyancy_draft(dims, m) for m in (200.0, 400.0, 800.0, 1600.0)]
    assert np.all(np.diff(drafts) > 0)
    assert buoyancy_draft(dims, 800.0, water_density=1000.0) > buoyancy_draft(dims, 800.0)


@pytest.mark.parametrize("mass", [-5.0, 0.0, 1e7, float("nan"), "heavy", True])
def test_mass_that_cannot_float_is_refused(mass):
    # A lower layer: a plain ValueError about its own contract, naming no scene key (SPEC §20).
    with pytest.raises(ValueError, match="mass") as info:
        buoyancy_draft(DIMS["default"], mass)
    assert not isinstance(info.value, ParameterError) and "boat." not in str(info.value)


def test_the_scene_refuses_a_mass_the_hull_cannot_float():
    from oceanboat.scene.model import default_scene

    with pytest.raises(ParameterError) as info:
        default_scene().replace("boat.model", "seed").replace("boat.mass", 1e7)
    assert info.value.parameter == "boat.mass" and info.value.reason_key == "number_range"


# -- placement ------------------------------------------------------------------

@pytest.mark.parametrize("heading, rotation, bow_dir", [
    (0.0, 0.0, (1.0, 0.0)), (90.0, 0.0, (0.0, 1.0)), (180.0, 0.0, (-1.0, 0.0)),
    (270.0, 0.0, (0.0, -1.0)), (90.0, 90.0, (1.0, 0.0)), (45.0, 0.0, (0.5**0.5, 0.5**0.5))])
def test_heading_points_the_bow(heading, rotation, bow_dir):
    dims = DIMS["default"]
    placed = place_boat(build_boat(dims), (10.0, -3.0), heading, 0.2, rotation)
    verts = placed.hull.vertices
    # The bow tip is the vertex farthest along bow_dir; it lies L/2 from the origin.
    along = (verts[:, 0] - 10.0) * bow_dir[0] + (verts[:, 2] + 3.0) * bow_dir[1]
    assert along.max() == pytest.approx(dims.length / 2, rel=1e-9)
    assert along.min() == pytest.approx(-dims.length / 2, rel=1e-9)
    # Starboard is 90° clockwise of the bow: the mast is aft, the sail forward.
    mast_c = placed.mast.vertices.mean(axis=0)
    assert (mast_c[0] - 10.0) * bow_dir[0] + (mast_c[2] + 3.0) * bow_dir[1] == pytest.approx(
        -dims.sail_width / 2, abs=1e-9)


def test_heading_90_is_east_and_starboard_south():
    placed = place_boat(build_boat(DIMS["default"], boom_angle_deg=90.0), (0.0, 0.0), 90.0, 0.0)
    hull = placed.hull
    assert hull.vertices[np.argmax(hull.vertices[:, 2])][0] == pytest.approx(0.0, abs=1e-9)
    # Boom 90: the sail swings to starboard, which for an east-heading boat is south (−x).
    assert placed.sail.vertices[:, 0].mean() < -1.0


def test_position_and_draft_move_the_hull():
    dims = DIMS["default"]
    base = build_boat(dims)
    placed = place_boat(base, (5.0, -2.0), 0.0, 0.3)
    np.testing.assert_allclose(placed.hull.bounds, base.hull.bounds + [5.0, -0.3, -2.0],
                               atol=1e-12)
    assert placed.hull.bounds[0][1] == pytest.approx(-0.3)
    assert placed.hull.is_watertight and placed.hull.volume == pytest.approx(base.hull.volume)


def test_placed_normals_turn_with_the_boat():
    placed = place_boat(build_boat(DIMS["default"]), (0.0, 0.0), 123.0, 0.1, rotation_deg=17.0)
    for mesh in placed.as_dict().values():
        dots = np.einsum("fij,fj->fi", mesh.vertex_normals[mesh.faces], mesh.face_normals)
        assert dots.min() > 0.0


# -- constraints ----------------------------------------------------------------

#: Sizes the geometry cannot take (its own contract; the scene's table refuses them first).
@pytest.mark.parametrize("changes", [
    {"length": 0.0}, {"length": -6.0}, {"length": float("nan")}, {"length": float("inf")},
    {"length": "6"}, {"length": True}, {"width": 0.0}, {"width": 0.2}, {"width": 7.0},
    {"board_height": -0.8}, {"board_height": 7.0}, {"nose_length": -1.0}, {"nose_length": 6.0},
    {"nose_length": 9.0}, {"mast_height": 0.0}, {"sail_height": 7.5}, {"sail_height": float("inf")},
    {"sail_width": -3.0}, {"sail_width": 6.5}, {"sail_width": 5.9},  # 5.9: the mast would overhang
])
def test_geometry_refuses_sizes_it_cannot_build(changes):
    dims = BoatDimensions(**changes)
    with pytest.raises(ValueError) as info:
        dims.check()
    assert not isinstance(info.value, ParameterError) and "boat." not in str(info.value)
    with pytest.raises(ValueError):
        boat_meshes(dims)


#: The same relations, named by scene key, where the scene is read.
@pytest.mark.parametrize("changes, parameter, key", [
    ({"width": 0.2}, "boat.width", "number_range"),  # < length/20
    ({"width": 7.0}, "boat.width", "number_range"),  # > length
    ({"board_height": 7.0}, "boat.board_height", "must_not_exceed"),
    ({"nose_length": 6.0}, "boat.nose_length", "must_be_less"),
    ({"nose_length": 9.0}, "boat.nose_length", "must_be_less"),
    ({"sail_height": 7.5}, "boat.sail_height", "must_not_exceed"),
    ({"sail_width": 5.9}, "boat.sail_width", "number_range"),  # mast would overhang the stern
])
def test_scene_names_the_broken_relation(changes, parameter, key):
    from oceanboat.scene.model import apply_overrides, default_scene

    with pytest.raises(ParameterError) as info:
        apply_overrides(default_scene(), {"boat.model": "seed", **{f"boat.{k}": v for k, v in changes.items()}})
    error = info.value
    assert error.parameter == parameter and error.reason_key == key
    assert parameter in str(error) and parameter in error.message("ru")


def test_constraint_messages_name_the_other_parameter():
    from oceanboat.scene.model import default_scene

    with pytest.raises(ParameterError) as info:
        default_scene().replace("boat.model", "seed").replace("boat.nose_length", 6.0)
    assert str(info.value) == "boat.nose_length = 6.0: must be less than boat.length = 6.0"
    with pytest.raises(ParameterError) as info:
        default_scene().replace("boat.model", "seed").replace("boat.sail_height", 8.0)
    assert "boat.mast_height = 7.0" in str(info.value)
    with pytest.raises(ParameterError) as info:
        default_scene().replace("boat.model", "seed").replace("boat.sail_width", 5.9)
    assert float(info.value.fields["reason"].fields["high"]) == pytest.approx(6.0 * 39 / 40, rel=1e-3)


def test_a_blunt_bow_is_built():
    hull = boat_meshes(BoatDimensions(nose_length=0.0)).hull
    assert hull.is_watertight and hull.volume > 0


@pytest.mark.parametrize("kwargs", [
    {"draft": -0.1}, {"draft": 0.9}, {"draft": float("nan")}, {"mass_kg": -1.0},
    {"position_xz": (float("nan"), 0.0)}, {"position_xz": (1.0, 2.0, 3.0)}, {"position_xz": "here"},
    {"heading_deg": float("inf")}, {"boom_angle_deg": float("nan")}, {"rotation_deg": "north"},
])
def test_boat_meshes_refuses_bad_placement(kwargs):
    with pytest.raises(ValueError) as info:
        boat_meshes(BoatDimensions(), **kwargs)
    assert not isinstance(info.value, ParameterError)


def test_boundary_values_are_allowed():
    dims = BoatDimensions(sail_height=7.0, sail_width=6.0 * 39 / 40, width=0.3, nose_length=5.99)
    meshes = boat_meshes(dims, draft=0.0)
    assert meshes.hull.is_watertight
    assert isinstance(meshes, BoatMeshes)


# -- export ---------------------------------------------------------------------

@pytest.fixture(scope="module")
def placed():
    return boat_meshes(BoatDimensions(), position_xz=(3.0, 4.0), heading_deg=30.0,
                       boom_angle_deg=20.0)


def _combined_bounds(meshes: BoatMeshes) -> np.ndarray:
    verts = np.concatenate([m.vertices for m in meshes.as_dict().values()])
    return np.array([verts.min(axis=0), verts.max(axis=0)])


@pytest.mark.parametrize("ext", [".ply", ".obj", ".glb"])
def test_export_round_trip(tmp_path, placed, ext):
    path = export_boat(placed, tmp_path / f"boat{ext}")
    assert path.exists() and [p.name for p in tmp_path.iterdir()] == [f"boat{ext}"]
    if ext == ".ply":
        mesh = trimesh.load(path, process=False)
        parts = mesh.split(only_watertight=False)
        assert len(parts) == 3 and all(p.is_watertight for p in parts)
        hull = max(parts, key=lambda p: len(p.faces))
        assert len(hull.faces) == len(placed.hull.faces)
        assert hull.volume == pytest.approx(placed.hull.volume, rel=1e-5)
        np.testing.assert_allclose(mesh.bounds, _combined_bounds(placed), atol=1e-5)
        assert np.asarray(mesh.visual.uv).shape == (len(mesh.vertices), 2)
        # Parts are concatenated in order: the hull's normals come first.
        n = len(placed.hull.vertices)
        np.testing.assert_allclose(mesh.vertex_normals[:n], placed.hull.vertex_normals,
                                   atol=1e-6)
        return
    if ext == ".obj":
        scene = trimesh.load(path, process=False, force="scene", split_objects=True,
                             group_material=False)
    else:
        scene = trimesh.load(path, process=False, force="scene")
    assert set(scene.geometry) == {"hull", "mast", "sail"}
    for name, original in placed.as_dict().items():
        loaded = scene.geometry[name]
        transform, geometry_name = scene.graph[name]
        np.testing.assert_allclose(transform, np.eye(4), atol=1e-12)  # world coordinates
        assert geometry_name == name
        np.testing.assert_allclose(loaded.bounds, original.bounds, atol=1e-5)
        assert np.asarray(loaded.visual.uv).shape == (len(loaded.vertices), 2)
    hull = scene.geometry["hull"]
    assert hull.is_watertight and hull.volume == pytest.approx(placed.hull.volume, rel=1e-5)
    # The file's normals are ours (hull vertices have distinct positions).
    distance, index = cKDTree(placed.hull.vertices).query(hull.vertices)
    assert distance.max() < 1e-5
    np.testing.assert_allclose(hull.vertex_normals, placed.hull.vertex_normals[index], atol=1e-6)


@pytest.mark.parametrize("name", ["boat.stl", "boat", "boat.obj.txt"])
def test_export_refuses_other_extensions(tmp_path, placed, name):
    with pytest.raises(ParameterError) as info:
        export_boat(placed, tmp_path / name)
    error = info.value
    assert error.parameter == "output" and error.reason_key == "file_extension"
    assert ".ply, .obj, .glb" in str(error)
    assert list(tmp_path.iterdir()) == []


def test_failed_export_keeps_the_old_file(tmp_path, placed, monkeypatch):
    path = tmp_path / "boat.ply"
    path.write_bytes(b"earlier output")

    def broken_replace(src, dst):
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", broken_replace)
    with pytest.raises(OSError):
        export_boat(placed, path)
    assert path.read_bytes() == b"earlier output"
    assert [p.name for p in tmp_path.iterdir()] == ["boat.ply"]
