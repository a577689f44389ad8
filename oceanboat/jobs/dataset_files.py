"""The files of an ``oceanboat dataset`` folder: their names, completeness, ``instances.json`` and ``manifest.json``.

:mod:`oceanboat.jobs.datasets` renders the images and writes each one's files;
this module names them (:func:`file_paths`), tells a complete image from a
partial one (:func:`is_complete`: its label file names the dataset's key and
its picture is whole), and builds the whole set's COCO file and manifest from
the label files (``docs/dataset.md``).
"""

from __future__ import annotations

import json
import re
from pathlib import Path

from oceanboat import __version__
from oceanboat.jobs.frames import is_complete_frame
from oceanboat.rendering import annotations as an
from oceanboat.scene.errors import OceanboatError
from oceanboat.scene.model import portable_dict

#: Version of the file layout and label schema (part of the dataset key).
FORMAT_VERSION = 1
#: Digits of image file names.
DIGITS = 6
#: Folders of the per-image files.
FOLDERS = {"image": "images", "depth": "depth", "semantic": "semantic", "labels": "labels"}


def file_paths(out_dir, index: int, exr: bool = True) -> dict[str, Path]:
    """Paths of image ``index``'s files by kind (``image``, ``semantic``, ``labels``, and ``depth``)."""
    stem = f"{int(index):0{DIGITS}d}"
    out = Path(out_dir)
    paths = {"image": out / FOLDERS["image"] / f"{stem}.png",
             "semantic": out / FOLDERS["semantic"] / f"{stem}.png",
             "labels": out / FOLDERS["labels"] / f"{stem}.json"}
    if exr:
        paths["depth"] = out / FOLDERS["depth"] / f"{stem}.exr"
    return paths


def read_labels(path) -> dict | None:
    """The label record of an image file, or None when it is missing or not whole JSON."""
    try:
        with open(path, "rb") as handle:
            record = json.loads(handle.read().decode("utf-8"))
    except (OSError, ValueError):
        return None
    return record if isinstance(record, dict) else None


def is_complete(out_dir, index: int, key: str, size: tuple[int, int], exr: bool) -> bool:
    """Whether image ``index`` is complete in ``out_dir``: its label file names ``key`` and its files are whole."""

    paths = file_paths(out_dir, index, exr)
    record = read_labels(paths["labels"])
    if record is None or record.get("key") != key or record.get("index") != index:
        return False
    if not is_complete_frame(paths["image"], size):
        return False
    return all(paths[kind].is_file() for kind in paths)


_TEMPORARY = re.compile(r"^\.\d+\.(png|exr|json)\..+\.(png|exr|json)$")


def remove_temporaries(out_dir: Path) -> None:
    for folder in [out_dir, *(out_dir / name for name in FOLDERS.values())]:
        if folder.is_dir():
            for path in folder.iterdir():
                if path.is_file() and (_TEMPORARY.match(path.name) or path.name.startswith(
                        (".instances.json.", ".manifest.json."))):
                    path.unlink(missing_ok=True)


def build_coco(out_dir, n: int, exr: bool = True) -> dict:
    """The COCO instances of images 0 … n−1 from their label files (all must be complete)."""

    images, annotations, hidden = [], [], []
    for index in range(n):
        record = read_labels(file_paths(out_dir, index, exr)["labels"])
        if record is None:
            raise OceanboatError("dataset_incomplete", path=str(out_dir), index=index)
        images.append({**record["image"], "horizon": record["horizon"], "camera": record["camera"],
                       "conditions": record["conditions"], "render_seed": record["render_seed"]})
        annotations.extend(record["annotations"])
        hidden.extend(record["hidden_annotations"])
    return {"info": {"description": "oceanboat synthetic maritime dataset", "version": str(FORMAT_VERSION)},
            "licenses": [], "categories": an.CATEGORIES, "images": images, "annotations": annotations,
            "hidden_annotations": hidden}


def manifest(base, spec, seed: int, n: int, key: str, exr: bool) -> dict:
    """``manifest.json``: what each file is, the conventions, and how the set was made."""

    files = {
        "images/NNNNNN.png": "the picture: 8-bit sRGB through the scene's exposure and view",
        "semantic/NNNNNN.png": "8-bit semantic mask, LaRS classes " + json.dumps(an.SEMANTIC_CLASSES)
                               + " (boats are obstacles; the sun is sky); one ray per pixel centre",
        "labels/NNNNNN.json": "one image's record: COCO image and annotations (hidden_annotations: boats with "
                              "no visible pixel), horizon, camera K and pose, sun/wind/sea figures, the draws "
                              "from the vary spec, the full scene, render_seed",
        "instances.json": "COCO instances of the whole set (pycocotools loads it); extra fields: "
                          "annotations[].amodal_segmentation (RLE, the boat above mean sea level as if no wave "
                          "or other boat stood in front), amodal_area, amodal_bbox (projected, unclipped, may "
                          "leave the picture), "
                          "visible_fraction, instance_id, track_id, depth_m, distance_m; images[].horizon, camera, "
                          "conditions; hidden_annotations (top level)",
        "manifest.json": "this file",
    }
    if exr:
        files["depth/NNNNNN.exr"] = ("float32 EXR: R, G, B linear radiance [kW m^-2 sr^-1] and depth.Y: distance "
                                     "[m] from the camera centre along the pixel-centre ray (inf: sky)")
    return {"format": FORMAT_VERSION, "oceanboat": __version__, "key": key, "seed": int(seed), "images": n,
            "files": files,
            "conventions": {
                "pixels": "pixel (i, j) covers [i, i+1) x [j, j+1), its centre at (i + 0.5, j + 0.5); COCO bbox "
                          "[x, y, w, h] in these units; RLE column-major (COCO)",
                "K": "fx = fy = (W/2) / tan(fov/2), cx = W/2, cy = H/2; OpenCV camera frame (x right, y down, "
                     "z forward)",
                "world": "+x north, +y up, +z east, metres; compass angles clockwise from north",
                "horizon": "mean-sea-level horizon of the rendered sea: dip arccos(R/(R+h)) on a round-Earth sea, "
                           "0 on a flat sea plane (horizon_round_earth: always the round Earth's); left/right: "
                           "points on the borders u = 0 and u = W, angle_deg + clockwise, offset_px: v at u = W/2",
                "ids": "image id = index + 1; instance id = track id = the boat's index in the scene (1 the boat "
                       "group, i + 2 fleet[i]: the same boat in every frame of an animation), as in the unfiltered "
                       "pixel-centre id pass; annotation id = 100 image id + instance id",
                "determinism": "image = f(seed, index): vary draws from SeedSequence([seed, index, crc32(name)]), "
                               "render seed from SeedSequence([seed, index, 0x5EED])"},
            "categories": an.CATEGORIES, "vary": spec.to_dict(), "scene": portable_dict(base)}


__all__ = ["DIGITS", "FOLDERS", "FORMAT_VERSION", "build_coco", "file_paths", "is_complete", "manifest",
           "read_labels", "remove_temporaries"]
