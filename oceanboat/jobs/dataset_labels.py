"""What an ``oceanboat dataset`` image's label file says: its boats' COCO annotations and its conditions.

:func:`label_record` is the record of ``labels/NNNNNN.json`` (``docs/dataset.md``):
the COCO image and annotations (visible and hidden boats, from the unfiltered
pixel-centre id pass), the horizon, the camera K and pose, the sun, wind and sea
figures (:func:`conditions`), the draws and the scene. :mod:`oceanboat.jobs.datasets`
renders the image and writes the file.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from oceanboat.boat.scene_boat import fleet_scenes
from oceanboat.rendering import annotations as an
from oceanboat.rendering.annotations import encode_mask, mask_bbox
from oceanboat.scene.model import portable_dict
from oceanboat.sea.spectrum import Spectrum, cox_munk_slope_variance, wind_at_height
from oceanboat.sea.surface import ocean_for, sea_state
from oceanboat.sky.sun import scene_sun_position


def conditions(scene) -> dict:
    """The sun, wind, air and sea-state figures of a scene."""

    sun = scene_sun_position(scene).to_dict()
    result: dict[str, Any] = {"sun": {k: (v.isoformat() if hasattr(v, "isoformat") else v) for k, v in sun.items()},
                              "wind": {"speed_m_s": scene.wind.speed, "height_m": 12.5,
                                       "direction_from_deg": scene.wind.direction}}
    sea: dict[str, Any] = {"model": scene.water.model}
    try:
        u10 = wind_at_height(scene.wind.speed, 12.5, 10.0)
        result["wind"]["speed_10m_m_s"] = u10
        result["wind"]["beaufort"] = int(min(12, round((u10 / 0.836) ** (2.0 / 3.0))))
        up, cross = cox_munk_slope_variance(scene.wind.speed)
        sea["cox_munk_slope_variance"] = {"upwind": up, "crosswind": cross}
        # The rendered sea's own spectrum (its Ocean is cached), not a second one built here.
        spectrum = ocean_for(scene).spectrum if scene.water.model == "spectral" else Spectrum(sea_state(scene))
        sea["significant_wave_height_m"] = float(spectrum.hs)
        sea["peak_period_s"] = float(spectrum.peak_period)
    except (ValueError, ArithmeticError, AttributeError):
        pass  # a sea state the spectrum does not describe: the figures it has are kept
    sea["swell_height_m"] = getattr(scene.water, "swell_height", None)
    result["sea"] = sea
    atmosphere = scene.to_dict().get("atmosphere")
    if atmosphere is not None:
        result["atmosphere"] = atmosphere
    return result


def boat_scenes(scene) -> list[tuple[int, Any]]:
    """(instance id, the boat's own scene) of every boat: 1 the ``boat`` group, i + 2 ``fleet[i]``.

    The instance id is also the boat's track id: its index in the scene, the same boat in
    every frame of an animation.
    """

    return [(1, scene)] + [(i + 2, sub) for i, sub in enumerate(fleet_scenes(scene))]


def image_annotations(labels, scene, camera, image_id: int, boxes: dict) -> tuple[list[dict], list[dict]]:
    """(visible, hidden) COCO annotations of every boat in ``labels`` (``boxes``: id → its amodal box)."""

    visible, hidden = [], []
    for number, sub in boat_scenes(scene):
        mask = labels.instance == number
        amodal = labels.amodal_of(number)
        area, amodal_area = int(mask.sum()), int(amodal.sum())
        x, z = sub.boat.position
        record: dict[str, Any] = {
            "id": image_id * 100 + number, "image_id": image_id, "category_id": 1, "iscrowd": 0,
            "instance_id": number, "track_id": number,
            "amodal_segmentation": encode_mask(amodal), "amodal_area": amodal_area,
            "amodal_bbox": boxes.get(number, (None, None))[0],
            "visible_fraction": float(area / amodal_area) if amodal_area else 0.0,
            "distance_m": float(np.linalg.norm(np.array([x, 0.0, z]) - camera.t)),
        }
        if area:
            record.update({"segmentation": encode_mask(mask), "area": area, "bbox": mask_bbox(mask),
                           "depth_m": float(np.median(labels.depth[mask]))})
            visible.append(record)
        else:
            hidden.append(record)
    return visible, hidden


def label_record(job, paths: dict) -> dict:
    """The label file's record of an image (``labels/NNNNNN.json``).

    ``job``: the :class:`~oceanboat.jobs.datasets.ImageJob` of the image; ``paths``: its
    :func:`~oceanboat.jobs.dataset_files.file_paths`.
    """

    scene, camera = job.scene, job.camera
    height = float(scene.camera.position[1])
    horizon = an.horizon_line(camera, an.sea_horizon_dip(height, job.round_sea))
    image_id = job.index + 1
    visible, hidden = image_annotations(job.labels, scene, camera, image_id, job.boxes)
    rel = {kind: path.relative_to(job.out_dir).as_posix() for kind, path in paths.items()}
    w, h = scene.render.width, scene.render.height
    return {
        "key": job.key, "index": job.index, "seed": int(job.seed), "render_seed": job.render_seed,
        "image": {"id": image_id, "file_name": rel["image"], "width": w, "height": h,
                  "semantic_file": rel["semantic"], **({"depth_file": rel["depth"]} if job.exr else {})},
        "annotations": visible, "hidden_annotations": hidden,
        "horizon": horizon,
        "horizon_round_earth": an.horizon_line(camera, an.sea_horizon_dip(height, True)),
        "sea_surface": "round Earth" if job.round_sea else "flat plane",
        "camera": {**camera.to_dict(), "fov_deg": scene.camera.fov, "height_m": height},
        "conditions": conditions(scene),
        "draws": {k: (v.isoformat() if hasattr(v, "isoformat") else v) for k, v in job.draws.items()},
        "scene": portable_dict(scene),
        "files": rel, "nonfinite_pixels": job.result.nonfinite_pixels,
    }


__all__ = ["boat_scenes", "conditions", "image_annotations", "label_record"]
