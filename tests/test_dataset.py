"""Datasets (oceanboat.jobs.datasets, oceanboat.rendering.annotations): COCO masks, horizon, determinism, resume, Dask.

Renders are tiny (≤ 128×72 px, 1–2 spp). The masks are checked against the
renderer's own boat AOV rendered with one sample at each pixel centre
(``render.sampler = "regular"``, 1 spp), where it is the unfiltered mask.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from PIL import Image

from oceanboat.jobs.datasets import dataset, dataset_key, file_paths, image_scene, is_complete, render_image
from oceanboat.jobs.vary import default_vary, parse_vary
from oceanboat.rendering import annotations as an
from oceanboat.scene.errors import OceanboatError
from oceanboat.scene.model import apply_overrides, default_scene

pytest.importorskip("pycocotools")
from pycocotools import mask as coco_mask  # noqa: E402
from pycocotools.coco import COCO  # noqa: E402

W, H = 96, 54
#: Horizon labels agree with the rendered sea/sky boundary within this [px] (the issue's target).
HORIZON_TOLERANCE_PX = 1.0


def tiny(**overrides):
    return apply_overrides(default_scene(), {"render.width": W, "render.height": H, "render.spp": 1,
                                             "render.sampler": "regular", **overrides})


@pytest.fixture(scope="module")
def small_set(tmp_path_factory):
    """Four images of the default vary around the default scene, and their folder."""
    out = tmp_path_factory.mktemp("ds") / "set"
    scene = tiny()
    result = dataset(scene, 4, out, seed=11, progress=False)
    return scene, out, result


def test_layout_manifest_and_coco_load(small_set):
    scene, out, result = small_set
    assert result.rendered == [0, 1, 2, 3] and result.kept == []
    manifest = json.loads((out / "manifest.json").read_text())
    for kind in ("images/NNNNNN.png", "semantic/NNNNNN.png", "labels/NNNNNN.json", "depth/NNNNNN.exr",
                 "instances.json"):
        assert kind in manifest["files"]
    assert manifest["seed"] == 11 and manifest["images"] == 4
    coco = COCO(str(out / "instances.json"))
    assert sorted(coco.getImgIds()) == [1, 2, 3, 4]
    assert coco.loadCats(1)[0]["name"] == "sailboat"
    for index in range(4):
        semantic = np.asarray(Image.open(file_paths(out, index)["semantic"]))
        assert semantic.shape == (H, W) and set(np.unique(semantic)) <= {1, 2, 3}
        assert is_complete(out, index, dataset_key(scene, default_vary(scene), 11, True), (W, H), True)


def test_every_mask_is_the_renderers_boat_aov_and_the_bbox_is_tight(small_set):
    from oceanboat.rendering.renderer import Renderer

    scene, out, _ = small_set
    coco = COCO(str(out / "instances.json"))
    spec = default_vary(scene)
    checked = 0
    for image_id in coco.getImgIds():
        image_scene_ = image_scene(scene, spec, 11, image_id - 1)[0].replace("render.aovs", True)
        layers = Renderer(image_scene_).render().layers
        aov, ids = layers["boat.Y"] > 0.5, layers["boat_id.Y"]
        annotations = coco.loadAnns(coco.getAnnIds(imgIds=[image_id]))
        union = np.zeros_like(aov)
        for ann in annotations:
            mask = coco.annToMask(ann).astype(bool)
            assert np.array_equal(mask, ids == ann["instance_id"])
            union |= mask
            assert ann["bbox"] == an.mask_bbox(mask)
            assert ann["bbox"] == coco_mask.toBbox(coco.annToRLE(ann)).tolist()
            assert ann["area"] == int(mask.sum()) == int(coco_mask.area(coco.annToRLE(ann)))
            amodal = coco_mask.decode({**ann["amodal_segmentation"],
                                       "counts": ann["amodal_segmentation"]["counts"].encode()}).astype(bool)
            assert not (mask & ~amodal).any()
            checked += 1
        assert np.array_equal(union, aov)
    assert checked >= 2


def test_rerunning_one_index_alone_is_bit_identical(small_set, tmp_path):
    scene, out, _ = small_set
    spec = default_vary(scene)
    key = dataset_key(scene, spec, 11, True)
    render_image(None, scene, spec, 11, 3, tmp_path, key, True)  # a fresh renderer, image 3 only
    for kind, path in file_paths(out, 3).items():
        assert path.read_bytes() == file_paths(tmp_path, 3)[kind].read_bytes(), kind


def test_same_seed_same_dataset_other_seed_other(small_set, tmp_path):
    scene, out, _ = small_set
    dataset(scene, 2, tmp_path / "again", seed=11, progress=False)
    dataset(scene, 1, tmp_path / "other", seed=12, progress=False)
    for index in range(2):
        for kind, path in file_paths(out, index).items():
            assert path.read_bytes() == file_paths(tmp_path / "again", index)[kind].read_bytes()
    assert (file_paths(out, 0)["image"].read_bytes() != file_paths(tmp_path / "other", 0)["image"].read_bytes())


def test_a_folder_with_images_needs_resume_and_resume_redoes_only_the_damaged(small_set, tmp_path):
    import shutil

    scene, out, _ = small_set
    copy = tmp_path / "copy"
    shutil.copytree(out, copy)
    with pytest.raises(OceanboatError) as error:
        dataset(scene, 4, copy, seed=11, progress=False)
    assert error.value.key == "dataset_exists"
    file_paths(copy, 1)["labels"].unlink()
    data = file_paths(copy, 2)["image"].read_bytes()
    file_paths(copy, 2)["image"].write_bytes(data[: len(data) // 2])
    result = dataset(scene, 4, copy, seed=11, resume=True, progress=False)
    assert result.rendered == [1, 2] and result.kept == [0, 3]
    assert file_paths(copy, 2)["image"].read_bytes() == file_paths(out, 2)["image"].read_bytes()
    assert json.loads((copy / "instances.json").read_text()) == json.loads((out / "instances.json").read_text())


#: Three boats in view: boat 1 ahead, two fleet sloops 25–60 m off within ±12° of the view.
FLEET_VARY = {"fleet.count": {"dist": "choice", "values": [2]},
              "fleet.range": {"dist": "uniform", "low": 25.0, "high": 60.0},
              "fleet.bearing": {"dist": "uniform", "low": -12.0, "high": 12.0},
              "fleet.heading": {"dist": "uniform", "low": 0.0, "high": 360.0},
              "fleet.sloop.hull_color": {"dist": "uniform", "low": [0.02, 0.02, 0.02], "high": [0.9, 0.9, 0.9]}}


def test_several_boats_one_annotation_each_from_the_id_aov(tmp_path):
    from oceanboat.rendering.renderer import Renderer

    scene = tiny(**{"render.width": 128, "render.height": 72, "camera.direction": [0.0, -0.02, -1.0]})
    spec = parse_vary(FLEET_VARY, scene)
    out = tmp_path / "fleet"
    dataset(scene, 3, out, seed=5, vary=spec, exr=False, progress=False)
    coco = COCO(str(out / "instances.json"))
    hidden = json.loads((out / "instances.json").read_text())["hidden_annotations"]
    seen = 0
    for image_id in coco.getImgIds():
        shown = image_scene(scene, spec, 5, image_id - 1)[0]
        assert len(shown.fleet) == 2
        ids = Renderer(shown.replace("render.aovs", True)).render().layers["boat_id.Y"]
        anns = coco.loadAnns(coco.getAnnIds(imgIds=[image_id]))
        numbers = [a["instance_id"] for a in anns] + [a["instance_id"] for a in hidden if a["image_id"] == image_id]
        assert sorted(numbers) == [1, 2, 3]  # every boat: visible, or hidden with its amodal fields
        assert all(a["track_id"] == a["instance_id"] for a in anns)
        total = np.zeros(ids.shape, dtype=int)
        for ann in anns:
            mask = coco.annToMask(ann).astype(bool)
            assert np.array_equal(mask, ids == ann["instance_id"])
            assert ann["bbox"] == an.mask_bbox(mask) == coco_mask.toBbox(coco.annToRLE(ann)).tolist()
            amodal = coco_mask.decode({**ann["amodal_segmentation"],
                                       "counts": ann["amodal_segmentation"]["counts"].encode()}).astype(bool)
            assert not (mask & ~amodal).any()
            total += mask
        assert total.max() <= 1  # disjoint
        seen = max(seen, len(anns))
    assert seen >= 2


def test_a_boat_outside_the_frame_gets_only_a_hidden_annotation(tmp_path):
    scene = tiny(**{"camera.direction": [0.0, 0.0, -1.0]})
    # The boat 60 m to the camera's side: outside a 45° view.
    spec = parse_vary({"boat.position": {"dist": "uniform", "low": [-60.0, 25.0], "high": [-60.0, 25.0]}}, scene)
    dataset(scene, 1, tmp_path / "side", vary=spec, progress=False)
    coco = json.loads((tmp_path / "side" / "instances.json").read_text())
    assert coco["annotations"] == []
    (hidden,) = coco["hidden_annotations"]
    assert hidden["amodal_area"] == 0 and "segmentation" not in hidden
    box = hidden["amodal_bbox"]
    assert box is None or box[0] + box[2] < 0 or box[0] > W


def test_crests_hide_the_hull_in_the_visible_mask_not_in_the_amodal_one(mi):
    from oceanboat.rendering.renderer import Renderer

    scene = tiny(**{"render.width": 128, "render.height": 72, "water.model": "spectral", "wind.speed": 18.0,
                    "water.resolution": 128, "camera.position": [0.0, 0.7, 30.0], "camera.direction": [0.0, 0.0, -1.0],
                    "camera.fov": 20.0, "boat.position": [0.0, -90.0]})
    renderer = Renderer(scene)
    camera = an.camera_model(scene)
    labels = an.pixel_centre_pass(renderer)
    visible = labels.instance == 1
    assert visible.any() and not (visible & ~labels.amodal).any()
    assert labels.amodal.sum() > visible.sum()
    # The projected box of the boat above the sea holds the amodal mask (pixel centres inside it) ...
    x, y, w, h = an.amodal_box(scene, camera)
    bx, by, bw, bh = an.mask_bbox(labels.amodal)
    assert x <= bx + 0.5 and bx + bw - 0.5 <= x + w and y <= by + 0.5 and by + bh - 0.5 <= y + h
    # ... and the pass limited to the whole boat's box gives the same mask.
    region = an.amodal_box(scene, camera, above_sea=False)
    assert np.array_equal(an.pixel_centre_pass(renderer, region).amodal, labels.amodal)


def _boundary_error(out, index):
    """Largest |rendered sky/sea boundary − horizon label| [px] over the columns of image ``index``."""
    record = json.loads(file_paths(out, index)["labels"].read_text())
    semantic = np.asarray(Image.open(file_paths(out, index)["semantic"]))
    camera = an.CameraModel(np.array(record["camera"]["K"]), np.array(record["camera"]["R_camera_to_world"]),
                            np.array(record["camera"]["position"]), W, H)
    dip = an.sea_horizon_dip(record["camera"]["height_m"], record["sea_surface"] == "round Earth")
    rows = an.horizon_rows(camera, dip, np.arange(W) + 0.5)
    # In each column the sky pixels above the sea: their count is the boundary's v [px] (±0.5 px: pixel centres).
    sky = semantic == an.SKY
    assert np.all(np.diff(sky.astype(int), axis=0) <= 0), "sky below sea in a column"
    boundary = sky.sum(axis=0).astype(float)
    inside = (rows > 0.5) & (rows < H - 0.5)
    assert inside.any()
    # The line label, too: within the exact curve's departure from it.
    line = record["horizon"]
    u = np.arange(W) + 0.5
    v_line = line["left"][1] + (line["right"][1] - line["left"][1]) * u / W
    assert np.abs(v_line - rows).max() <= line["max_departure_px"] + 1e-6
    return float(np.abs(boundary - rows)[inside].max()), record


def test_horizon_label_matches_the_rendered_boundary_on_20_random_images(tmp_path):
    # A calm round-Earth sea seen from 2–60 m with random pitch, roll and field of view; the boat far away.
    scene = tiny(**{"water.model": "spectral", "wind.speed": 1.0, "water.resolution": 16, "water.cascades": 1,
                    "camera.position": [0.0, 2.0, 0.0], "camera.direction": [0.0, 0.0, -1.0],
                    "boat.position": [0.0, -3000.0]})
    spec = parse_vary({
        "camera.position": {"dist": "uniform", "relative": True, "low": [0.0, 0.0, 0.0], "high": [0.0, 58.0, 0.0]},
        "camera.pitch": {"dist": "uniform", "low": -2.0, "high": 1.0},
        "camera.roll": {"dist": "uniform", "low": -8.0, "high": 8.0},
        "camera.fov": {"dist": "uniform", "low": 8.0, "high": 50.0},
    }, scene)
    out = tmp_path / "horizon"
    dataset(scene, 20, out, seed=4, vary=spec, exr=False, progress=False)
    errors, dips = [], []
    for index in range(20):
        error, record = _boundary_error(out, index)
        assert record["sea_surface"] == "round Earth"
        errors.append(error)
        dips.append(record["horizon_round_earth"]["offset_px"] - an.horizon_line(
            an.CameraModel(np.array(record["camera"]["K"]), np.array(record["camera"]["R_camera_to_world"]),
                           np.array(record["camera"]["position"]), W, H), 0.0)["offset_px"])
    print(f"horizon: largest error {max(errors):.3f} px over 20 images, largest dip {max(dips):.2f} px")
    assert max(errors) <= HORIZON_TOLERANCE_PX, errors
    assert max(dips) > 1.5  # the dip matters: a flat-sea label would be off by more than the tolerance


def test_kill_then_resume_completes_with_n_valid_images(tmp_path):
    n = 16  # enough that the run is still going when two images are done
    out = tmp_path / "killed"
    command = [sys.executable, "-m", "oceanboat", "dataset", "-n", str(n), "-o", str(out), "--seed", "2",
               "--set", f"render.width={W}", "--set", f"render.height={H}", "--set", "render.spp=1"]
    run = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and run.poll() is None:
        if (out / "labels").is_dir() and len(list((out / "labels").glob("*.json"))) >= 2:
            break
        time.sleep(0.005)
    assert run.poll() is None, "the run ended before it could be killed"
    os.kill(run.pid, signal.SIGKILL)
    run.wait()
    run.stderr.close()
    assert not (out / "instances.json").exists()
    resumed = subprocess.run(command + ["--resume"], capture_output=True, text=True, timeout=300)
    assert resumed.returncode == 0, resumed.stderr
    assert "already complete" in resumed.stdout
    coco = COCO(str(out / "instances.json"))
    assert len(coco.getImgIds()) == n
    scene = apply_overrides(default_scene(), {"render.width": W, "render.height": H, "render.spp": 1})
    key = dataset_key(scene, default_vary(scene), 2, True)
    assert all(is_complete(out, i, key, (W, H), True) for i in range(n))
    leftovers = [p for p in out.rglob(".*") if p.name != ".oceanboat.lock"]
    assert leftovers == []


def test_a_write_that_fails_in_the_writer_thread_is_raised_and_leaves_no_label_file(tmp_path, monkeypatch):
    # The one-process run writes each image's files in a thread; a failure there (here the
    # picture of image 1) stops the run with its error, and image 1 gets no label file.
    from oceanboat.jobs import datasets

    real = datasets.save_png

    def failing(path, *args, **kwargs):
        if path.name == "000001.png" and path.parent.name == "images":
            raise OSError("disk full (test)")
        return real(path, *args, **kwargs)

    monkeypatch.setattr(datasets, "save_png", failing)
    out = tmp_path / "set"
    with pytest.raises(OSError, match="disk full"):
        dataset(tiny(), 3, out, seed=5, progress=False)
    scene = tiny()
    key = dataset_key(scene, default_vary(scene), 5, True)
    assert is_complete(out, 0, key, (W, H), True)
    assert not file_paths(out, 1)["labels"].exists()
    assert not file_paths(out, 2)["labels"].exists()


def test_dask_local_worker_writes_the_same_images(small_set, tmp_path):
    pytest.importorskip("distributed")
    scene, out, _ = small_set
    dataset(scene, 2, tmp_path / "dask", seed=11, dask="local", workers=1, progress=False)
    for index in range(2):
        for kind, path in file_paths(out, index).items():
            assert path.read_bytes() == file_paths(tmp_path / "dask", index)[kind].read_bytes(), kind


@pytest.mark.parametrize("u_border", [0.0, 1.0])
def test_rle_matches_pycocotools(rng, u_border):
    for _ in range(50):
        mask = rng.random((int(rng.integers(1, 40)), int(rng.integers(1, 40)))) < rng.random()
        if u_border:
            mask[:, 0] = True
        ours = an.encode_mask(mask)
        theirs = coco_mask.encode(np.asfortranarray(mask.astype(np.uint8)))
        assert ours["counts"] == theirs["counts"].decode() and ours["size"] == theirs["size"]
        assert an.mask_bbox(mask) == coco_mask.toBbox(theirs).tolist()


def test_K_and_pose_reproduce_mitsubas_rays(mi):
    from oceanboat.rendering.renderer import Renderer

    scene = tiny(**{"camera.up": [0.1, 1.0, 0.05], "camera.direction": [0.3, -0.1, -1.0], "camera.fov": 60.0})
    renderer = Renderer(scene)
    camera = an.camera_model(scene)
    u = np.array([0.0, 10.5, W - 0.5, W / 2, W])
    v = np.array([0.0, 5.5, H - 0.5, H / 2, H])
    ray, _ = renderer.mi_scene.sensors()[0].sample_ray(0.0, 0.5, mi.Point2f(mi.Float(u / W), mi.Float(v / H)),
                                                         mi.Point2f(0.5, 0.5))
    assert np.abs(np.array(ray.d).T - camera.directions(u, v)).max() < 1e-6
    uv, front = camera.project(np.asarray(ray.o).T + 10.0 * np.array(ray.d).T)
    assert front.all() and np.abs(uv - np.column_stack([u, v])).max() < 1e-3
