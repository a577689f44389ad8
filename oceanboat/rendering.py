"""Render a scene: :func:`render` for one picture, :class:`Renderer` to render many.

A :class:`Renderer` loads the Mitsuba scene once; :meth:`Renderer.update`
changes it in place through ``mi.traverse`` (the boat's pose, the water's time,
the sun, the camera), so the compiled kernels are reused from frame to frame.

Memory stays bounded at large sizes: an image whose samples exceed
:data:`MAX_LANES` is rendered in bands of rows, each with all of its pixels'
samples (a row too wide for that is rendered in passes of fewer samples).
Measured: 4096×4096 at 16 spp (268 M samples) peaks at 2.2 GB of memory.
"""

from __future__ import annotations

import dataclasses
import io
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from oceanboat import mitsuba_scene as ms
from oceanboat.sampling import multijitter_counts
from oceanboat.scene import Scene

#: Most samples traced at once (one Dr.Jit wavefront): about 2 GB at the peak.
MAX_LANES = 1 << 23


@dataclass
class RenderResult:
    """A rendered picture.

    Attributes
    ----------
    image
        H×W×3 linear radiance (kW m⁻² sr⁻¹).
    layers
        AOVs by EXR channel name: ``depth.Y`` (m), ``normal.X/Y/Z`` (world
        shading normal after bump mapping), ``boat.Y`` (1 on the boat, 0 elsewhere).
    scene
        The scene it shows.
    nonfinite_pixels
        Pixels whose radiance came out NaN or infinite (shown black); 0 for a
        correct render.
    """

    image: np.ndarray
    layers: dict[str, np.ndarray] = field(default_factory=dict)
    scene: Scene | None = None
    nonfinite_pixels: int = 0

    def save(self, path: str | Path) -> Path:
        """Write a PNG (sRGB, the scene's exposure) or an EXR (linear, with the AOVs)."""
        from oceanboat import outputs

        path = outputs.check_image_path(path)
        if path.suffix.lower() == ".png":
            exposure = self.scene.render.exposure if self.scene else 0.0
            return outputs.save_png(path, self.image, exposure)
        metadata = {"oceanboat_scene": self.scene.to_dict()} if self.scene else {}
        return outputs.save_exr(path, self.image, self.layers, metadata)

    def srgb(self) -> np.ndarray:
        """The picture as 8-bit sRGB (H×W×3), with the scene's exposure."""
        from oceanboat.outputs import to_srgb8

        return to_srgb8(self.image, self.scene.render.exposure if self.scene else 0.0)

    def _repr_png_(self) -> bytes:
        """Inline display in Jupyter notebooks."""
        from PIL import Image

        buffer = io.BytesIO()
        Image.fromarray(self.srgb(), "RGB").save(buffer, format="PNG")
        return buffer.getvalue()


def _passes(width: int, height: int, spp: int) -> list[int]:
    """Samples per pixel of each pass, so that no pass exceeds MAX_LANES."""
    per_pass = max(1, MAX_LANES // max(1, width * height))
    count = math.ceil(spp / per_pass)
    base, extra = divmod(spp, count)
    return [base + (1 if i < extra else 0) for i in range(count)]


def _bands(width: int, height: int, spp: int) -> list[tuple[int, int]]:
    """(first row, row count) of the bands an image is rendered in.

    Bands keep all of a pixel's samples in one wavefront (so the sampler's
    stratification holds); only a row wider than MAX_LANES / spp needs passes.
    """
    most_rows = max(1, min(height, MAX_LANES // max(1, width * spp)))
    rows = math.ceil(height / math.ceil(height / most_rows))  # bands of equal size
    return [(y, min(rows, height - y)) for y in range(0, height, rows)]


class Renderer:
    """A scene loaded into Mitsuba, ready to render and to change in place.

    Parameters
    ----------
    scene
        A validated scene (:func:`oceanboat.load_scene`, :func:`oceanboat.default_scene`).
    """

    def __init__(self, scene: Scene) -> None:
        from oceanboat.runtime import load_mitsuba

        self.mi = load_mitsuba(scene.render.variant)
        self.scene = scene
        self._light = ms.lighting(scene, self.mi)
        # optimize=False: Mitsuba would merge boat parts that share a BSDF into one
        # shape and lose the ids that the boat mask and the animation updates use.
        self.mi_scene = self.mi.load_dict(ms.to_mitsuba_dict(scene, self.mi, self._light),
                                          optimize=False)
        self.params = self.mi.traverse(self.mi_scene)
        self._band_sensors: dict = {}  # crop sensors of the bands, by (row, rows, camera)
        # Under `path`, the AOVs come from a Whitted pass: the same geometry, and the
        # water's bumped normal (which Mitsuba's own `aov` integrator cannot see).
        self._aov_integrator = None
        if scene.render.aovs and scene.render.integrator == "path":
            whitted = dataclasses.replace(scene.render, integrator="whitted")
            self._aov_integrator = self.mi.load_dict(ms.integrator_dict(
                dataclasses.replace(scene, render=whitted), self._light))

    def _sensor(self, first_row: int, rows: int):
        r = self.scene.render
        if rows == r.height:
            return self.mi_scene.sensors()[0]
        key = (first_row, rows, self.scene.camera)
        if key not in self._band_sensors:
            sensor = ms.sensor_dict(self.mi, self.scene)
            sensor["film"].update({"crop_offset_x": 0, "crop_offset_y": first_row,
                                   "crop_width": r.width, "crop_height": rows})
            self._band_sensors = {k: v for k, v in self._band_sensors.items()
                                  if k[2] == self.scene.camera}
            self._band_sensors[key] = self.mi.load_dict(sensor)
        return self._band_sensors[key]

    def render(self, seed: int | None = None, spp: int | None = None) -> RenderResult:
        """Render the current scene.

        Parameters
        ----------
        seed
            Sampler seed (default: ``render.seed``); the same seed gives the same image.
        spp
            Samples per pixel (default: ``render.spp``).
        """
        return self.render_rows(0, self.scene.render.height, seed=seed, spp=spp)

    def render_rows(self, first_row: int, rows: int, seed: int | None = None,
                    spp: int | None = None) -> RenderResult:
        """Render the rows ``first_row`` … ``first_row + rows − 1`` of the picture only.

        The result (``rows`` × width) is those rows of :meth:`render` when the
        picture is rendered in bands starting there (:mod:`oceanboat.cluster`
        joins such bands). Parameters as :meth:`render`.
        """
        r = self.scene.render
        seed = r.seed if seed is None else seed
        spp = r.spp if spp is None else spp
        channels = self._render_channels(None, seed, spp, first_row, rows)
        rgb = np.stack([channels["R"], channels["G"], channels["B"]], axis=-1)
        if self._aov_integrator is not None:
            channels = self._render_channels(self._aov_integrator, seed, spp, first_row, rows)
        layers = {name: values.astype(np.float32) for name, values in channels.items()
                  if name not in ("R", "G", "B")}
        # A NaN or Inf would be a bug in a plugin; the picture never carries one
        # (it is counted, for tests and for the CLI's warning, and set to black).
        bad = ~np.isfinite(rgb).all(axis=-1)
        rgb[bad] = 0.0
        return RenderResult(rgb.astype(np.float32), layers, self.scene,
                            nonfinite_pixels=int(bad.sum()))

    def _render_channels(self, integrator, seed: int, spp: int, first: int,
                         n_rows: int) -> dict[str, np.ndarray]:
        """Every film channel by name (R, G, B and the AOVs) of rows first … first + n_rows − 1."""
        r = self.scene.render
        if not (0 <= first and 1 <= n_rows and first + n_rows <= r.height):
            raise ValueError(f"rows {first}..{first + n_rows - 1} outside 0..{r.height - 1}")
        names = ["R", "G", "B", *(integrator or self.mi_scene.integrator()).aov_names()]
        bands = []
        for offset, rows in _bands(r.width, n_rows, spp):
            first_row = first + offset
            sensor = self._sensor(first_row, rows)
            total = None
            counts = _passes(r.width, rows, spp)
            if r.sampler != "independent":  # multijitter would round other counts up
                counts = [part for count in counts for part in multijitter_counts(count)]
            for index, count in enumerate(counts):
                # Seeds of passes are spread so no two passes share a sequence.
                pass_seed = (seed + 7919 * index) % (2**31)
                image = self.mi.render(self.mi_scene, sensor=sensor, integrator=integrator,
                                       seed=pass_seed, spp=count) * count
                total = image if total is None else total + image
            bands.append(np.array(total / spp, dtype=np.float64))
        data = np.concatenate(bands, axis=0)
        if data.shape[-1] != len(names):
            raise RuntimeError(f"film has {data.shape[-1]} channels, expected {names}")
        return {name: data[..., i] for i, name in enumerate(names)}

    def update(self, scene: Scene) -> None:
        """Change the loaded scene to ``scene`` in place (no reload, kernels reused).

        What may change: the boat's position, heading and boom, the water's
        time and wind, the sun (place, time), the sky colours and the camera.
        Changes to sizes, sampling or the integrator need a new Renderer.
        """
        fixed = ("render", "boat.length", "boat.width", "boat.board_height",
                 "boat.nose_length", "boat.mast_height", "boat.sail_width",
                 "boat.sail_height", "boat.material", "boat.sail_material",
                 "boat.mast_material", "boat.hull_texture", "boat.sail_texture", "sky.model")
        for name in fixed:
            if scene.get(name) != self.scene.get(name):
                raise ValueError(f"{name} cannot change in place; create a new Renderer")
        old, self.scene = self.scene, scene
        self._light = ms.update_parameters(self.params, old, scene, self.mi, self._light)


def render(scene: Scene, seed: int | None = None) -> RenderResult:
    """Render ``scene`` once (see :class:`Renderer` for many renders of one scene)."""
    return Renderer(scene).render(seed=seed)

