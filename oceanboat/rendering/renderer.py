"""Render a scene: :func:`render` for one picture, :class:`Renderer` to render many.

A :class:`Renderer` loads the Mitsuba scene once; :meth:`Renderer.update`
changes it in place through ``mi.traverse`` (the boat's pose, the water's time,
the sun, the camera), so the compiled kernels are reused from frame to frame.

Memory stays under a bound (``render.memory_limit``, :mod:`oceanboat.rendering.memory`):
an image whose samples exceed :data:`oceanboat.rendering.memory.MAX_LANES` is rendered in
bands of rows, each with all of its pixels' samples (a row too wide for that is
rendered in passes of fewer samples); the bands depend on the picture's size
alone, and the bound decides only whether the float picture is held in memory
or memory-mapped from a temporary file, so it never changes a pixel.
"""

from __future__ import annotations

import contextlib
import dataclasses
import io
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from oceanboat.boat.mount import world_scene
from oceanboat.rendering import film, memory, outputs
from oceanboat.rendering import mitsuba_scene as ms
from oceanboat.rendering.annotations import boat_id_rows
from oceanboat.rendering.in_place import NotInPlace, Repartition
from oceanboat.rendering.mitsuba_fleet import settle_fleet
from oceanboat.rendering.progress import progress_bar
from oceanboat.rendering.runtime import load_mitsuba
from oceanboat.rendering.sampling import multijitter_counts
from oceanboat.scene.errors import ParameterError
from oceanboat.scene.model import Scene, fixed_changes, portable_dict
from oceanboat.scene.params import check_count


@dataclass
class RenderResult:
    """A rendered picture.

    Attributes
    ----------
    image
        H×W×3 linear radiance (kW m⁻² sr⁻¹).
    layers
        AOVs by EXR channel name: ``depth.Y`` (m), ``normal.X/Y/Z`` (world
        shading normal after bump mapping), ``boat.Y`` (1 on the boat, 0 elsewhere),
        ``boat_id.Y`` (the instance id of the boat at the pixel centre: 1 the ``boat``
        group, 2, 3, … the ``[[fleet]]`` entries, 0 none; unfiltered).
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
        path = outputs.check_image_path(path)
        if path.suffix.lower() == ".png":
            exposure, view = self.display()
            return outputs.save_png(path, self.image, exposure, view=view)
        metadata = {"oceanboat_scene": portable_dict(self.scene)} if self.scene else {}
        return outputs.save_exr(path, self.image, self.layers, metadata)

    def display(self) -> tuple[float, str]:
        """(exposure [EV], view transform) the PNG is shown with.

        From ``render.exposure``, ``render.auto_exposure`` and ``render.view``
        (see :mod:`oceanboat.rendering.film`).
        """
        if self.scene is None:
            return 0.0, "standard"
        r = self.scene.render
        return film.exposure_of(self.image, r.exposure, r.auto_exposure), r.view

    def srgb(self) -> np.ndarray:
        """The picture as 8-bit sRGB (H×W×3), with the scene's exposure and view."""
        exposure, view = self.display()
        return outputs.to_srgb8(self.image, exposure, view)

    def _repr_png_(self) -> bytes:
        """Inline display in Jupyter notebooks."""
        from PIL import Image

        buffer = io.BytesIO()
        Image.fromarray(self.srgb(), "RGB").save(buffer, format="PNG")
        return buffer.getvalue()


def _passes(width: int, height: int, spp: int) -> list[int]:
    """Samples per pixel of each pass, so that no pass exceeds memory.MAX_LANES."""
    per_pass = max(1, memory.MAX_LANES // max(1, width * height))
    count = math.ceil(spp / per_pass)
    base, extra = divmod(spp, count)
    return [base + (1 if i < extra else 0) for i in range(count)]


def _bands(width: int, height: int, spp: int) -> list[tuple[int, int]]:
    """(first row, row count) of the bands an image is rendered in.

    Bands keep all of a pixel's samples in one wavefront (so the sampler's
    stratification holds); only a row wider than memory.MAX_LANES / spp needs passes.
    """
    most_rows = max(1, min(height, memory.MAX_LANES // max(1, width * spp)))
    rows = math.ceil(height / math.ceil(height / most_rows))  # bands of equal size
    return [(y, min(rows, height - y)) for y in range(0, height, rows)]


class Renderer:
    """A scene loaded into Mitsuba, ready to render and to change in place.

    Parameters
    ----------
    scene
        A validated scene (:func:`oceanboat.load_scene`, :func:`oceanboat.default_scene`).
        A camera riding the boat or a buoy (``camera.mount``) is placed for
        ``water.time``: :attr:`scene` (and a result's scene) then holds it in the
        world frame (:func:`oceanboat.boat.mount.world_scene`), the picture's own camera.
    """

    def __init__(self, scene: Scene) -> None:
        _check_scene(scene)
        self._load(world_scene(scene))  # a camera riding the boat or a buoy, placed for water.time

    def _load(self, scene: Scene) -> None:
        """Load ``scene`` (in the world frame) into Mitsuba."""
        self.mi = load_mitsuba(scene.render.variant)
        self.scene = scene
        self.memory = memory.check(scene.render)  # where the picture is held (oceanboat.rendering.memory)
        self._light = ms.lighting(scene, self.mi)
        # optimize=False: Mitsuba would merge boat parts that share a BSDF into one
        # shape and lose the ids that the boat mask and the animation updates use.
        self.mi_scene = self.mi.load_dict(ms.to_mitsuba_dict(scene, self.mi, self._light),
                                          optimize=False)
        self.params = self.mi.traverse(self.mi_scene)
        settle_fleet(self.params, scene)  # loaded = updated in place, bit for bit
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
            if r.width * r.height > memory.CACHED_SENSOR_PIXELS:
                # Each band's film keeps its block after the render: cached, the bands
                # of a huge picture would hold a second copy of it (measured +3.5 GB).
                return self.mi.load_dict(sensor)
            self._band_sensors = {k: v for k, v in self._band_sensors.items()
                                  if k[2] == self.scene.camera}
            self._band_sensors[key] = self.mi.load_dict(sensor)
        return self._band_sensors[key]

    def render(self, seed: int | None = None, spp: int | None = None,
               progress: bool | None = False) -> RenderResult:
        """Render the current scene.

        Parameters
        ----------
        seed
            Sampler seed (default: ``render.seed``); the same seed gives the same image.
        spp
            Samples per pixel (default: ``render.spp``).
        progress
            A bar on stderr over the bands and passes (:mod:`oceanboat.rendering.progress`):
            ``None`` on a terminal, ``False`` (the default) never.
        """
        return self.render_rows(0, self.scene.render.height, seed=seed, spp=spp, progress=progress)

    def render_rows(self, first_row: int, rows: int, seed: int | None = None,
                    spp: int | None = None, progress: bool | None = False) -> RenderResult:
        """Render the rows ``first_row`` … ``first_row + rows − 1`` of the picture only.

        The result (``rows`` × width) is those rows of :meth:`render` when the
        picture is rendered in bands starting there (:mod:`oceanboat.jobs.cluster`
        joins such bands). Parameters as :meth:`render`.
        """
        r = self.scene.render
        seed = r.seed if seed is None else check_count(seed, "seed", 0, 2**31 - 1)
        spp = r.spp if spp is None else check_count(spp, "spp", 1, 65536)
        first_row = check_count(first_row, "first_row", 0, r.height - 1)
        rows = check_count(rows, "rows", 1, r.height - first_row)
        steps = self._steps(spp, rows) * (1 + (self._aov_integrator is not None))
        with progress_bar(steps, unit="pass", desc="oceanboat render", enabled=progress) as bar:
            channels = self._render_channels(None, seed, spp, first_row, rows, bar.update)
            rgb = channels.pop("RGB")
            if self._aov_integrator is not None:
                channels = self._render_channels(self._aov_integrator, seed, spp, first_row, rows,
                                                 bar.update)
                channels.pop("RGB")
        layers = {name: values for name, values in channels.items()
                  if name not in ("R", "G", "B")}
        if r.aovs:  # next to boat.Y: the boats' instance ids, unfiltered (pixel centres)
            layers["boat_id.Y"] = boat_id_rows(self, first_row, rows)
        return RenderResult(rgb, layers, self.scene, nonfinite_pixels=_blacken_nonfinite(rgb))

    def _pass_counts(self, spp: int, rows: int) -> list[int]:
        """Samples per pixel of each pass of a band of ``rows`` rows."""
        counts = _passes(self.scene.render.width, rows, spp)
        if self.scene.render.sampler != "independent":  # multijitter would round other counts up
            counts = [part for count in counts for part in multijitter_counts(count)]
        return counts

    def _steps(self, spp: int, n_rows: int) -> int:
        """Mitsuba renders (bands × passes) of ``n_rows`` rows: the progress bar's length."""
        return sum(len(self._pass_counts(spp, rows))
                   for _, rows in _bands(self.scene.render.width, n_rows, spp))

    def _render_channels(self, integrator, seed: int, spp: int, first: int,
                         n_rows: int, step=lambda: None) -> dict[str, np.ndarray]:
        """Every film channel (float32) of rows first … first + n_rows − 1.

        By name: ``RGB`` (rows × width × 3) and each AOV channel. Bands are
        written into one array allocated up front (in memory, or mapped from a
        file: :mod:`oceanboat.rendering.memory`), so a large picture takes its own size
        once, plus one band's wavefront. ``step()`` is called after each pass.
        """
        r = self.scene.render
        if not (0 <= first and 1 <= n_rows and first + n_rows <= r.height):
            raise ValueError(f"rows {first}..{first + n_rows - 1} outside 0..{r.height - 1}")
        names = ["R", "G", "B", *(integrator or self.mi_scene.integrator()).aov_names()]
        data = None
        for offset, rows in _bands(r.width, n_rows, spp):
            first_row = first + offset
            sensor = self._sensor(first_row, rows)
            total = None
            for index, count in enumerate(self._pass_counts(spp, rows)):
                # Seeds of passes are spread so no two passes share a sequence, and
                # depend on the band's first row only (band_seed), never on who renders it.
                pass_seed = (band_seed(seed, first_row) + 7919 * index) % (2**31)
                image = self.mi.render(self.mi_scene, sensor=sensor, integrator=integrator,
                                       seed=pass_seed, spp=count) * count
                total = image if total is None else total + image
                step()
            band = np.asarray(total / spp, dtype=np.float32)
            del total, image
            if band.shape[-1] != len(names):
                raise RuntimeError(f"film has {band.shape[-1]} channels, expected {names}")
            if data is None:
                data = memory.picture_array((n_rows, r.width, len(names)),
                                            self.memory.picture_on_disk)
            data[offset:offset + rows] = band
            memory.release_rows(data, slice(offset, offset + rows))  # a mapped picture's rows to disk
            del band
        channels = {"RGB": data[..., :3] if len(names) > 3 else data}
        channels.update({name: data[..., i] for i, name in enumerate(names) if i >= 3})
        return channels

    def update(self, scene: Scene) -> None:
        """Change the loaded scene to ``scene`` in place (no reload, kernels reused).

        What may change is what the parameter table marks "updatable in place"
        (``oceanboat params --json``: ``updatable``): the boat's position,
        heading, colours and pose, the water's time and wind, the sun, the sky
        colours and the camera. Any other change raises a ``fixed_in_place``
        :class:`~oceanboat.scene.errors.ParameterError` naming the parameter: it needs
        a new Renderer. A fleet entry's colour that makes its finish equal to another
        entry's, or no longer equal, changes which entries share a mesh: the scene is then
        loaded again (:class:`~oceanboat.rendering.in_place.Repartition`).
        """
        _check_scene(scene)
        scene = world_scene(scene)
        fixed = fixed_changes(self.scene, scene)
        if fixed:
            value = scene.get(fixed[0])
            raise ParameterError(fixed[0], list(value) if isinstance(value, tuple) else value,
                                 "fixed_in_place")
        old = self.scene
        try:
            self._light = ms.update_parameters(self.params, old, scene, self.mi, self._light)
        except Repartition:
            # An updatable change (a fleet entry's colour) that regroups the fleet's merged
            # meshes or shapegroups: loaded again, as a new Renderer would be.
            self._load(scene)
            return
        except NotInPlace as error:
            with contextlib.suppress(Exception):
                self._light = ms.update_parameters(self.params, scene, old, self.mi,
                                                   ms.lighting(old, self.mi))
            name = next((n for n in error.candidates if scene.get(n) != old.get(n)), error.candidates[0])
            value = scene.get(name)
            raise ParameterError(name, list(value) if isinstance(value, tuple) else value,
                                 "fixed_in_place") from None
        except BaseException:
            # A refused update leaves the loaded scene as it was (and says so).
            with contextlib.suppress(Exception):
                self._light = ms.update_parameters(self.params, scene, old, self.mi,
                                                   ms.lighting(old, self.mi))
            raise
        if self._aov_integrator is not None:  # the AOV pass's Whitted follows the light too
            aov = self.mi.traverse(self._aov_integrator)
            ms.write_integrator_light(aov, self.mi, self._light, prefix="")
            aov.update()
        self.scene = scene


def _blacken_nonfinite(rgb: np.ndarray) -> int:
    """Set NaN/Inf pixels of ``rgb`` (H×W×3) to black, in row chunks; return their number.

    A NaN or Inf would be a bug in a plugin; the picture never carries one (it
    is counted, for tests and for the CLI's warning).
    """
    count = 0
    for rows in memory.row_chunks(*rgb.shape[:2]):
        bad = ~np.isfinite(rgb[rows]).all(axis=-1)
        if bad.any():
            rgb[rows][bad] = 0.0
            count += int(bad.sum())
        memory.release_rows(rgb, rows)
    return count


def band_seed(seed: int, first_row: int) -> int:
    """The sampler seed of the band starting at ``first_row``: ``seed`` for the first band.

    A function of the picture's seed and the band's place only, so a band is
    the same pixels whichever process renders it, and no two bands repeat one
    sample pattern.
    """
    if first_row == 0:
        return seed
    mixed = (seed * 0x9E3779B1 + first_row * 0x85EBCA77 + 0x27D4EB2F) % (2**32)
    mixed ^= mixed >> 15
    return (mixed * 0x2C1B3C6D) % (2**31)


def picture_bands(scene: Scene, spp: int | None = None) -> list[tuple[int, int]]:
    """(first row, row count) of the bands the picture of ``scene`` is rendered in.

    Fixed by the width, height and samples per pixel alone (:data:`oceanboat.rendering.memory.MAX_LANES`):
    one process and any number of Dask workers render the same bands with
    the same seeds, so the picture is the same.
    """
    r = scene.render
    return _bands(r.width, r.height, r.spp if spp is None else spp)


def _check_scene(scene) -> None:
    if not isinstance(scene, Scene):
        raise TypeError(f"scene must be an oceanboat Scene (oceanboat.load_scene, "
                        f"oceanboat.default_scene), not {type(scene).__name__}")


def render(scene: Scene, seed: int | None = None, progress: bool | None = False) -> RenderResult:
    """Render ``scene`` once (see :class:`Renderer` for many renders of one scene, and
    :meth:`Renderer.render` for ``progress``)."""
    _check_scene(scene)
    return Renderer(scene).render(seed=seed, progress=progress)

