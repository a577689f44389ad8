"""The scene model: every parameter typed, with unit, range and default.

A scene is data — a TOML file or the same structure as Python dataclasses —
and no code runs from it. :func:`load_scene` reads and validates a file,
:func:`scene_from_dict` validates a nested dict, :func:`apply_overrides` applies
``--set key=value`` overrides, :func:`save_scene` writes TOML back, and
:func:`describe_parameters` lists every parameter with its unit, range and
default. Frames and angles follow :mod:`oceanboat.scene.frame`.

Example
-------
>>> import oceanboat
>>> scene = oceanboat.default_scene()
>>> scene = scene.replace("wind.speed", 12.0)
>>> scene.wind.speed
12.0
"""

from __future__ import annotations

import dataclasses
import datetime as _dt
import difflib
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import tomli_w

from oceanboat.boat import mesh_boat, sloop
from oceanboat.boat.meshes import BoatDimensions, dimension_problems
from oceanboat.rendering import memory
from oceanboat.rendering.outputs import atomic_write_bytes
from oceanboat.scene.errors import NO_VALUE, ParameterError, SceneFileError
from oceanboat.scene.params import Param, check_value, param, plain_value, to_toml_value

#: Largest scene file read [bytes]: a scene is a few kilobytes; a huge file is a mistake.
MAX_SCENE_BYTES = 1 << 20
#: Deepest nesting of tables and arrays in a scene file or a ``--set`` value.
MAX_NESTING = 32
#: Version of the scene-file format that this oceanboat writes (the ``version`` key). A file of
#: an older version (or none: version 1) loads with that version's meaning.
SCENE_VERSION = 1
#: Slack on a material's kd + ks + kr + kt ≤ 1 for values written with a few decimals.
ENERGY_TOLERANCE = 1e-6
#: Sun discs render without overflow or float32 trouble between these angular radii [deg].
SUN_ANGULAR_RADIUS_DEG = (0.01, 20.0)

_UTC3 = _dt.timezone(_dt.timedelta(hours=3))


@dataclass(frozen=True)
class RenderSettings:
    """[render]: image size, sampling and integrator."""

    width: int = param(1280, "int", "image width in pixels", low=1, high=16384, updatable=False)
    height: int = param(720, "int", "image height in pixels", low=1, high=16384, updatable=False)
    spp: int = param(16, "int", "samples per pixel", low=1, high=65536, updatable=False)
    max_depth: int = param(6, "int", "maximum ray depth (bounces)", low=0, high=32, updatable=False)
    seed: int = param(0, "int", "random seed: same scene + seed give the same image",
                      low=0, high=2**31 - 1, updatable=False)
    integrator: str = param("whitted", "choice", "integrator: the Whitted ray tracer or "
                            "Mitsuba's path tracer (physically based reference)",
                            choices=("whitted", "path"), updatable=False)
    variant: str = param("llvm_ad_rgb", "choice", "Mitsuba variant (CPU or CUDA)",
                         choices=("llvm_ad_rgb", "cuda_ad_rgb"), updatable=False)
    sampler: str = param("jittered", "choice", "pixel sampling: jittered (stochastic "
                         "supersampling), regular grid, or independent random",
                         choices=("jittered", "regular", "independent"), updatable=False)
    exposure: float = param(0.0, "float", "exposure of the PNG in stops (EV)",
                            unit="EV", low=-20.0, high=20.0, updatable=False)
    view: str = param("agx", "choice", "view transform of the PNG/MP4: standard (sRGB "
                      "with a soft knee, the first wave's curve) or agx (Blender's AgX, a "
                      "filmic curve that keeps hues in bright light); EXR stays linear",
                      choices=("standard", "agx"), updatable=False)
    auto_exposure: bool = param(False, "bool", "set the exposure from the picture's mean "
                                "luminance (render.exposure then adds to it)", updatable=False)
    consistent: bool = param(False, "bool", "physically consistent Whitted mode (no ambient, "
                             "normalised lobes, Fresnel): matches the path tracer", updatable=False)
    aovs: bool = param(False, "bool", "add depth, normal and boat-mask layers to the EXR", updatable=False)
    boat_bsdf: str = param("phong", "choice", "boat materials: the original's Phong model, "
                           "or stock Mitsuba microfacet BSDFs with the same lobe weights "
                           "(path only; the reference of compare and export)",
                           choices=("phong", "microfacet"), updatable=False)
    memory_limit: float = param(0.0, "float", "memory a render may take (the float picture goes "
                                "to a memory-mapped temporary file beyond it; never changes a "
                                "pixel); 0: half of the machine's memory", unit="GB",
                                low=0.0, high=1e6, updatable=False)


@dataclass(frozen=True)
class Camera:
    """[camera]: a pinhole camera in the world frame (+x north, +y up, +z east).

    With ``mount = "boat"`` or ``"buoy"`` it rides the sea (:mod:`oceanboat.boat.mount`):
    position, direction, target and up are then given in the boat's or the buoy's frame.
    """

    position: tuple = param((-1.05, 2.5, 36.0), "vector", "camera position",
                            unit="m", low=-1e6, high=1e6, updatable=True)
    direction: tuple = param((0.035, 0.05, -1.0), "vector", "view direction (need not be unit)",
                             low=-1e6, high=1e6, updatable=True)
    target: tuple | None = param(None, "vector", "point to look at (overrides direction)",
                                 unit="m", low=-1e6, high=1e6, optional=True, updatable=True)
    fov: float = param(45.0, "float", "horizontal field of view", unit="deg",
                       low=0.1, high=170.0, updatable=True)
    up: tuple = param((0.0, 1.0, 0.0), "vector", "up vector", low=-1e6, high=1e6, updatable=True)
    follow_boat: bool = param(False, "bool", "in animations, keep the boat at the same "
                              "place in the frame", updatable=True)
    mount: str = param("none", "choice", "what the camera rides (oceanboat.boat.mount): none (position, "
                       "direction, up in the world frame), boat (in the boat's frame: +x bow, +y up, "
                       "+z starboard, origin midships on the waterline; it follows the boat's pose) "
                       "or buoy (a buoy at position's x, z that heaves and tilts with the sea)",
                       choices=("none", "boat", "buoy"), updatable=True)
    buoy_diameter: float = param(1.0, "float", "diameter of the camera's buoy (camera.mount = buoy): "
                                 "waves shorter than it are averaged out", unit="m",
                                 low=0.1, high=100.0, updatable=True)


@dataclass(frozen=True)
class Sun:
    """[sun]: where and when; the sun's position, size and brightness follow."""

    datetime: _dt.datetime = param(_dt.datetime(2024, 7, 15, 19, 0, tzinfo=_UTC3), "datetime",
                                   "local date and time, ISO 8601 with UTC offset", updatable=True)
    latitude: float = param(43.6, "float", "latitude, north positive", unit="deg",
                            low=-90.0, high=90.0, updatable=True)
    longitude: float = param(39.7, "float", "longitude, east positive", unit="deg",
                             low=-180.0, high=180.0, updatable=True)
    model: str = param("precise", "choice", "position model: precise (Meeus/NOAA, ~0.01°) "
                       "or simple (the original's formulas, errors of degrees)",
                       choices=("precise", "simple"), updatable=True)
    rotation: float = param(0.0, "float", "scene rotation: compass azimuth of the +x axis",
                            unit="deg", low=-360.0, high=360.0, updatable=True)
    refraction: bool = param(False, "bool", "use the apparent (refracted) elevation", updatable=True)
    distance: float = param(1.496e11, "float", "distance of the sun sphere", unit="m",
                            low=1.0, high=1e13, updatable=True)
    radius: float = param(6.957e8, "float", "radius of the sun sphere", unit="m",
                          low=1e-3, high=1e12, updatable=True)
    intensity: float = param(1.0, "float", "scale of the clear-sky direct irradiance",
                             low=0.0, high=1000.0, updatable=True)


@dataclass(frozen=True)
class Sky:
    """[sky]: the sky's colour and the ambient light."""

    model: str = param("sunsky", "choice", "constant colour with optional horizon gradient, "
                       "or Mitsuba's sunsky (Hosek-Wilkie)", choices=("constant", "sunsky"), updatable=False)
    color: tuple = param((0.22, 0.42, 0.85), "color", "sky colour at the zenith (linear RGB)",
                         low=0.0, high=1.0, updatable=True)
    horizon_color: tuple = param((0.72, 0.80, 0.90), "color", "sky colour at the horizon",
                                 low=0.0, high=1.0, updatable=True)
    gradient: bool = param(True, "bool", "blend from the horizon colour to the zenith colour", updatable=True)
    brightness: float = param(0.15, "float", "sky radiance at colour 1",
                              unit="kW m^-2 sr^-1", low=0.0, high=100.0, updatable=True)
    ambient: float = param(1.0, "float", "Whitted ambient light level, as a fraction of the "
                           "sky's mean radiance", low=0.0, high=100.0, updatable=True)
    turbidity: float | None = param(None, "float", "atmospheric turbidity of the sunsky "
                                    "model (absent: from atmosphere.visibility)",
                                    low=1.0, high=10.0, optional=True, updatable=True)


@dataclass(frozen=True)
class Atmosphere:
    """[atmosphere]: the air between the camera and what it sees (haze, sea fog)."""

    visibility: float = param(25.0, "float", "meteorological visibility (Koschmieder: a black "
                              "object's contrast falls to 2 %); sets sky.turbidity unless "
                              "that is given", unit="km", low=0.05, high=300.0, updatable=True)
    aerial_perspective: bool = param(True, "bool", "fade what the camera and reflections see "
                                     "into the horizon sky with distance (Koschmieder)", updatable=False)
    layer_height: float = param(1000.0, "float", "thickness of the hazy or foggy layer: the "
                                "sun's slant path and the sky's greying in fog (visibility "
                                "under 5 km)", unit="m", low=10.0, high=10000.0, updatable=False)


@dataclass(frozen=True)
class Wind:
    """[wind]: drives the waves' slopes and the boat."""

    speed: float = param(5.0, "float", "wind speed at 12.5 m", unit="m/s", low=0.0, high=40.0, updatable=True)
    direction: float = param(300.0, "float", "compass direction the wind blows FROM",
                             unit="deg", low=0.0, high=360.0, updatable=True)


@dataclass(frozen=True)
class Water:
    """[water]: the sea surface: its model, colour, index of refraction, spectrum and noise.

    ``model = "spectral"`` is the spectral sea (:mod:`oceanboat.sea`): waves of
    a directional spectrum as geometry, normal map and roughness, with the
    keys from ``spectrum`` to ``roughness``. ``model = "noise"`` is the
    original's bump-mapped noise plane, with the keys from ``noise`` to
    ``amplitude``. ``color``, ``ior`` and ``time`` belong to both.
    """

    model: str = param("spectral", "choice", "water model: the spectral sea (waves with geometry, "
                       "Cox-Munk glitter) or the original's noise bump map",
                       choices=("spectral", "noise"), updatable=False)
    spectrum: str = param("elfouhaily", "choice", "spectral sea: wave spectrum (Elfouhaily et al. "
                          "1997, JONSWAP, Pierson-Moskowitz)",
                          choices=("elfouhaily", "jonswap", "pierson_moskowitz"), updatable=True)
    seed: int = param(0, "int", "spectral sea: the sea's own random seed (apart from render.seed)",
                      low=0, high=2**31 - 1, updatable=True)
    wave_age: float = param(0.84, "float", "spectral sea: inverse wave age U10/c_p (0.84 fully "
                            "developed, up to 5 for a young sea); ignored when fetch is set",
                            low=0.84, high=5.0, updatable=True)
    fetch: float | None = param(None, "float", "spectral sea: fetch, the distance the wind has blown "
                                "over open water (absent: from wave_age)", unit="m", low=1e3, high=1e7,
                                optional=True, updatable=True)
    depth: float | None = param(None, "float", "spectral sea: water depth (absent: deep water)",
                                unit="m", low=1.0, high=1e4, optional=True, updatable=True)
    choppiness: float = param(0.8, "float", "spectral sea: horizontal displacement that sharpens the "
                              "crests (Tessendorf's lambda)", low=0.0, high=2.0, updatable=True)
    swell_height: float = param(0.0, "float", "spectral sea: significant height of a swell (0: none)",
                                unit="m", low=0.0, high=15.0, updatable=True)
    swell_period: float = param(10.0, "float", "spectral sea: peak period of the swell", unit="s",
                                low=4.0, high=25.0, updatable=True)
    swell_direction: float = param(270.0, "float", "spectral sea: compass direction the swell comes "
                                   "FROM", unit="deg", low=0.0, high=360.0, updatable=True)
    resolution: int = param(256, "int", "spectral sea: grid points per side of each FFT tile",
                            low=16, high=1024, updatable=False)
    cascades: int = param(4, "int", "spectral sea: number of FFT tiles of different sizes", low=1,
                          high=6, updatable=False)
    tile: float | None = param(None, "float", "spectral sea: size of the largest tile (absent: 8 peak "
                               "wavelengths)", unit="m", low=1.0, high=1e4, optional=True, updatable=True)
    roughness: bool = param(True, "bool", "spectral sea: slopes finer than a pixel become a microfacet "
                            "roughness (false: a smooth dielectric under the normal map)", updatable=False)
    color: tuple = param((0.03, 0.12, 0.16), "color", "body colour of deep water (reflectance "
                         "of the water column, linear RGB)", low=0.0, high=1.0, updatable=True)
    ior: float = param(1.333, "float", "index of refraction", low=1.0, high=3.0, updatable=True)
    noise: str = param("value", "choice", "noise: the original's value noise or Perlin's "
                       "gradient noise", choices=("value", "gradient"), updatable=False)
    octaves: int = param(6, "int", "noise octaves", low=1, high=12, updatable=False)
    persistence: float = param(0.5, "float", "amplitude ratio between octaves", low=0.0, high=1.0, updatable=False)
    frequency: float = param(0.35, "float", "frequency of the first octave",
                             unit="1/m", low=1e-4, high=100.0, updatable=False)
    smoothing: bool = param(True, "bool", "smooth the hash noise over its neighbours", updatable=False)
    amplitude: float | None = param(None, "float", "bump amplitude: height scale of the noise "
                                    "surface (absent: from the wind, calibrated to Cox-Munk)",
                                    unit="m", low=0.0, high=100.0, optional=True, updatable=True)
    noise_roughness: bool = param(True, "bool", "noise water: the slopes of the octaves too fine for a "
                                  "pixel become a microfacet roughness, so the glitter follows Cox-Munk "
                                  "(false: the original's smooth water)", updatable=False)
    time: float = param(0.0, "float", "time of the water pattern", unit="s",
                        low=0.0, high=1e7, updatable=True)
    foam: bool = param(True, "bool", "spectral sea: whitecaps where the choppy surface has been squeezed, "
                       "one threshold fitted to Monahan's whitecap coverage at 10 m/s", updatable=True)
    foam_persistence: float = param(2.0, "float", "spectral sea: the whitecaps' memory, the e-folding time "
                                    "over which a water particle remembers its squeeze (Monahan's fit holds "
                                    "at the default 2 s; 0: no whitecaps)", unit="s", low=0.0, high=30.0,
                                    updatable=True)
    wake: bool = param(True, "bool", "spectral sea: a sailing boat's Kelvin wake, bow wave and foam trail",
                       updatable=True)


@dataclass(frozen=True)
class Material:
    """A Whitted material (the original's CSurface)."""

    ka: float = param(0.6, "float", "ambient coefficient", low=0.0, high=1.0, updatable=False)
    kd: float = param(0.6, "float", "diffuse coefficient", low=0.0, high=1.0, updatable=False)
    ks: float = param(0.2, "float", "Phong specular coefficient", low=0.0, high=1.0, updatable=False)
    phong_exponent: float = param(40.0, "float", "Phong exponent", low=0.0, high=10000.0, updatable=False)
    kr: float = param(0.05, "float", "mirror reflection coefficient", low=0.0, high=1.0, updatable=False)
    kt: float = param(0.0, "float", "transparency", low=0.0, high=1.0, updatable=False)
    ior: float = param(1.0, "float", "index of refraction (1: thin surface)", low=1.0, high=3.0, updatable=False)
    attenuation: float = param(0.0, "float", "Beer–Lambert absorption inside the object "
                               "(the original's attenuation coefficient): light refracted in keeps "
                               "exp(−attenuation·distance); 0: none", unit="1/m", low=0.0,
                               high=1000.0, updatable=False)

    def check(self, prefix: str = "material") -> None:
        """Check kd + ks + kr + kt ≤ 1 (the ranges are the table's), naming ``{prefix}.kd`` in errors."""
        total = self.kd + self.ks + self.kr + self.kt
        if total > 1.0 + ENERGY_TOLERANCE:
            raise ParameterError(f"{prefix}.kd", self.kd, "energy_sum", total=round(total, 6))


def _material(**changes: Any) -> Any:
    value = dataclasses.replace(Material(), **changes)
    return dataclasses.field(default=value, metadata={"group": Material})


@dataclass(frozen=True)
class Sloop:
    """[boat.sloop]: the sloop's lines, weight and colours (``boat.model = "sloop"``, SPEC §17).

    Only the sloop reads these keys (``docs/sloop.md``); the rig, keel, rudder,
    cockpit and coachroof scale with ``length``. Relations between the keys
    are checked with the scene (beam 0.2–0.5 × length; rocker below the sheer).
    """

    length: float = param(8.0, "float", "sloop: length overall (LOA); rig, keel and deck "
                          "scale with it", unit="m", low=4.0, high=30.0, updatable=False)
    beam: float = param(2.75, "float", "sloop: greatest beam at the sheer", unit="m",
                        low=0.8, high=15.0, updatable=False)
    freeboard: float = param(0.80, "float", "sloop: height of the sheer above the design "
                             "waterline at its lowest point", unit="m", low=0.2, high=4.0, updatable=False)
    draft: float = param(0.46, "float", "sloop: depth of the canoe body (hull without keel) "
                         "below the design waterline", unit="m", low=0.1, high=3.0, updatable=False)
    keel_depth: float = param(1.10, "float", "sloop: depth of the fin keel below the canoe "
                              "body (total draft = draft + keel_depth)", unit="m",
                              low=0.2, high=6.0, updatable=False)
    sheer: float = param(0.22, "float", "sloop: rise of the sheer line at the bow above its "
                         "lowest point (a third of it at the transom)", unit="m",
                         low=0.0, high=2.0, updatable=False)
    rocker: float = param(0.45, "float", "sloop: rise of the canoe body's keel line at the "
                          "transom above its deepest point", unit="m", low=0.0, high=3.0, updatable=False)
    deadrise: float = param(12.0, "float", "sloop: deadrise of the bottom amidships (a V "
                            "forward, flatter aft)", unit="deg", low=0.0, high=30.0, updatable=False)
    flare: float = param(8.0, "float", "sloop: flare of the topsides at the sheer, from "
                         "the vertical", unit="deg", low=0.0, high=25.0, updatable=False)
    mass: float = param(2500.0, "float", "sloop: displacement, for its draft when "
                        "boat.draft is absent", unit="kg", low=50.0, high=1e6, updatable=False)
    hull_color: tuple = param((0.80, 0.80, 0.78), "color", "sloop: gelcoat of the topsides "
                              "and coachroof (linear RGB)", low=0.0, high=1.0, updatable=True)
    stripe_color: tuple = param((0.015, 0.04, 0.16), "color", "sloop: boot stripe (linear RGB)",
                                low=0.0, high=1.0, updatable=True)
    bottom_color: tuple = param((0.22, 0.025, 0.02), "color", "sloop: antifouling below the "
                                "boot top, keel and rudder (linear RGB)", low=0.0, high=1.0, updatable=True)
    deck_color: tuple = param((0.62, 0.60, 0.55), "color", "sloop: non-skid deck (linear RGB)",
                              low=0.0, high=1.0, updatable=True)
    sail_color: tuple = param((0.86, 0.85, 0.80), "color", "sloop: Dacron sails, reflected "
                              "plus transmitted (linear RGB)", low=0.0, high=1.0, updatable=True)


@dataclass(frozen=True)
class Boat:
    """[boat]: sizes, pose and look of the sailing boat (SPEC §4, §17).

    ``model`` picks the boat: ``seed`` (the original's box boat, the keys from
    ``length`` to ``mast_material``) or ``sloop`` (the ``boat.sloop`` keys).
    ``position``, ``heading`` and ``draft`` place either.
    """

    model: str = param("sloop", "choice", "boat model: the original's box boat (seed), a "
                       "sloop lofted from the boat.sloop keys, or your own mesh (boat.mesh)",
                       choices=("seed", "sloop", "mesh"), updatable=False)
    mesh: str | None = param(None, "path", "your own boat (boat.model = \"mesh\"): a glTF/GLB, "
                             "OBJ or PLY file, +Y up and +Z forward (the bow), scaled to boat.length",
                             optional=True, updatable=False)
    length: float = param(6.0, "float", "hull length", unit="m", low=0.5, high=200.0, updatable=False)
    width: float = param(2.0, "float", "hull width (beam)", unit="m", low=0.1, high=50.0, updatable=False)
    board_height: float = param(0.8, "float", "height of the board, keel to deck", unit="m",
                                low=0.05, high=30.0, updatable=False)
    nose_length: float = param(1.5, "float", "length over which the bow tapers", unit="m",
                               low=0.0, high=200.0, updatable=False)
    mast_height: float = param(7.0, "float", "mast height above the deck", unit="m",
                               low=0.1, high=300.0, updatable=False)
    sail_width: float = param(3.0, "float", "sail width (foot)", unit="m", low=0.05, high=200.0, updatable=False)
    sail_height: float = param(5.5, "float", "sail height (luff)", unit="m",
                               low=0.05, high=300.0, updatable=False)
    position: tuple = param((0.0, 0.0), "vector", "position [x, z] of the hull's centre",
                            unit="m", low=-1e5, high=1e5, size=2, updatable=True)
    heading: float = param(10.0, "float", "compass direction the bow points to", unit="deg",
                           low=0.0, high=360.0, updatable=True)
    propulsion: str = param("sail", "choice", "what moves the boat: its sails (speed from the "
                            "wind, animation.motion) or a motor (boat.motor_speed, whatever the wind)",
                            choices=("sail", "motor"), updatable=True)
    motor_speed: float = param(5.0, "float", "speed through the water under motor "
                               "(boat.propulsion = \"motor\")", unit="m/s", low=0.0, high=30.0,
                               updatable=True)
    draft: float | None = param(None, "float", "depth of the keel below the water (absent: "
                                "from buoyancy)", unit="m", low=0.0, high=30.0, optional=True, updatable=True)
    mass: float = param(650.0, "float", "mass of the boat, for its draft", unit="kg",
                        low=1.0, high=1e8, updatable=True)
    gm: float = param(1.0, "float", "metacentric height GM: righting arm GZ = GM sin(heel) "
                      "(about 1 m for an 8 m keelboat)", unit="m", low=0.05, high=20.0, updatable=True)
    heel_cap: float = param(35.0, "float", "heel the crew never passes: past 30 deg they flatten, "
                            "then reef the sails", unit="deg", low=0.0, high=60.0, updatable=True)
    hull_color: tuple = param((0.75, 0.12, 0.08), "color", "hull colour (linear RGB)",
                              low=0.0, high=1.0, updatable=True)
    sail_color: tuple = param((0.92, 0.9, 0.84), "color", "sail colour (linear RGB)",
                              low=0.0, high=1.0, updatable=True)
    mast_color: tuple = param((0.55, 0.45, 0.32), "color", "mast colour (linear RGB)",
                              low=0.0, high=1.0, updatable=True)
    hull_texture: str | None = param(None, "path", "hull texture image (BMP, PNG, JPEG, EXR)",
                                     optional=True, updatable=False)
    sail_texture: str | None = param(None, "path", "sail texture image (BMP, PNG, JPEG, EXR)",
                                     optional=True, updatable=False)
    texture_repeat: tuple = param((1.0, 1.0), "vector", "texture repeat factors [u, v]",
                                  low=1e-3, high=1e4, size=2, updatable=False)
    material: Material = _material(ka=0.5, kd=0.65, ks=0.3, phong_exponent=60.0, kr=0.05)
    sail_material: Material = _material(ka=0.6, kd=0.85, ks=0.05, phong_exponent=8.0, kr=0.0)
    mast_material: Material = _material(ka=0.5, kd=0.6, ks=0.3, phong_exponent=30.0, kr=0.0)
    sloop: Sloop = dataclasses.field(default_factory=Sloop, metadata={"group": Sloop})


@dataclass(frozen=True)
class Animation:
    """[animation]: frames, time step and motion model (SPEC §5)."""

    frames: int = param(48, "int", "number of frames", low=1, high=100000, updatable=True)
    dt: float = param(0.5, "float", "time between frames", unit="s", low=1e-4, high=86400.0, updatable=True)
    fps: float = param(24.0, "float", "frames per second of the video", low=1.0, high=240.0, updatable=True)
    motion: str = param("polar", "choice", "boat motion: a polar table, or the original's "
                        "v·t·cos α", choices=("polar", "seed"), updatable=True)
    polar: str | None = param(None, "path", "polar table CSV (absent: the generic polar)",
                              optional=True, updatable=True)
    sun_moves: bool = param(False, "bool", "move the sun with the clock", updatable=True)


def _group(cls: type) -> Any:
    return dataclasses.field(default_factory=cls, metadata={"group": cls})


@dataclass(frozen=True)
class Scene:
    """A whole oceanboat scene. Immutable: change it with :meth:`replace`."""

    version: int = param(SCENE_VERSION, "int", "scene-file format version (as Mitsuba's XML has one): "
                         "a file without it is read as version 1", low=1, high=SCENE_VERSION,
                         updatable=False)
    render: RenderSettings = _group(RenderSettings)
    camera: Camera = _group(Camera)
    sun: Sun = _group(Sun)
    sky: Sky = _group(Sky)
    atmosphere: Atmosphere = _group(Atmosphere)
    wind: Wind = _group(Wind)
    water: Water = _group(Water)
    boat: Boat = _group(Boat)
    #: More boats (``[[fleet]]``): each entry a table of the ``boat`` keys, with their ranges.
    fleet: tuple = field(default=(), metadata={"fleet": Boat})
    animation: Animation = _group(Animation)
    #: Folder that relative paths in the scene were resolved against (not a parameter).
    source_dir: str | None = field(default=None, compare=False)

    def to_dict(self) -> dict:
        """The scene as a nested dict of TOML values (absent optionals left out)."""
        return _to_dict(self)

    def replace(self, name: str, value: Any) -> Scene:
        """A copy with the parameter ``name`` (dotted path) set to ``value``, validated."""
        return apply_overrides(self, {name: value})

    def get(self, name: str) -> Any:
        """The value of the parameter ``name`` (dotted path; ``fleet[0].heading`` for a fleet entry)."""
        node: Any = self
        for part in name.split("."):
            key, index = _indexed(part)
            node = getattr(node, key)
            if index is not None:
                node = node[index]
        return node


#: Most entries of ``[[fleet]]`` (boat 1 is the ``boat`` group; ids 2 … MAX_FLEET + 1).
MAX_FLEET = 64


def _indexed(part: str) -> tuple[str, int | None]:
    """``"fleet[3]"`` → ("fleet", 3); a plain key → (key, None)."""
    if part.endswith("]") and "[" in part:
        key, _, index = part[:-1].partition("[")
        if index.isdigit():
            return key, int(index)
    return part, None


def _to_dict(obj: Any) -> dict:
    result: dict[str, Any] = {}
    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name)
        if "group" in f.metadata:
            result[f.name] = _to_dict(value)
        elif "fleet" in f.metadata:
            if value:
                result[f.name] = [_to_dict(entry) for entry in value]
        elif "param" in f.metadata and value is not None:
            result[f.name] = to_toml_value(value)
    return result


def _build(cls: type, data: Any, prefix: str, base_dir: Path | None) -> Any:
    """Validate ``data`` (a dict for the group ``cls``) and build the dataclass."""
    if not isinstance(data, dict):
        raise ParameterError(prefix or "scene", data, "table", group=prefix)
    fields = {f.name: f for f in dataclasses.fields(cls) if f.metadata}
    for key in data:
        if key not in fields:
            raise _unknown_key(prefix, key, list(fields))
    values = {}
    for name, f in fields.items():
        dotted = f"{prefix}.{name}" if prefix else name
        if "group" in f.metadata:
            default = f.default if f.default is not dataclasses.MISSING else f.default_factory()
            sub = data.get(name)
            values[name] = default if sub is None else _build(
                f.metadata["group"], {**_to_dict(default), **sub} if isinstance(sub, dict)
                else sub, dotted, base_dir)
        elif "fleet" in f.metadata:
            values[name] = _build_fleet(f.metadata["fleet"], data.get(name, []), dotted, base_dir)
        elif name in data:
            values[name] = check_value(dotted, data[name], f.metadata["param"], base_dir)
    return cls(**values)


def _build_fleet(cls: type, data: Any, name: str, base_dir: Path | None) -> tuple:
    """``[[fleet]]``: a list of tables, each checked as the ``boat`` group (errors name ``fleet[i].key``).

    An entry's absent keys take the table's defaults (not the ``boat`` group's values).
    """
    if isinstance(data, dict):
        data = [data]  # --set fleet={...}: one entry
    if not isinstance(data, list | tuple) or len(data) > MAX_FLEET:
        raise ParameterError(name, data, "fleet_entries", most=MAX_FLEET)
    return tuple(_build(cls, entry, f"{name}[{i}]", base_dir) for i, entry in enumerate(data))


def _unknown_key(prefix: str, key: str, allowed: list[str]) -> ParameterError:
    dotted = f"{prefix}.{key}" if prefix else key
    close = difflib.get_close_matches(key, allowed, n=1, cutoff=0.6)
    suggestion = ""
    if close:
        from oceanboat.scene.errors import _Reason

        suggestion = _Reason("did_you_mean", {"name": f"{prefix}.{close[0]}" if prefix
                                              else close[0]})
    return ParameterError(dotted, NO_VALUE, "unknown_key", suggestion=suggestion,
                          allowed=", ".join(allowed))


def _check_constraints(scene: Scene) -> None:
    """Cross-field constraints (the boat's sizes, the camera, the sun sphere).

    A key that belongs to one model (the seed boat's sizes, textures and
    materials; the noise water's octaves) is checked when that model is chosen:
    exactly what the render would refuse (``tests/test_table_walk.py``).
    """
    _check_boat(scene.boat)
    for index, entry in enumerate(scene.fleet):
        try:
            _check_boat(entry)
        except ParameterError as error:
            raise _renamed(error, f"fleet[{index}].") from None
    cam = scene.camera
    # math.hypot scales: [1e-160, 0, 0] is a direction, only all zeros is none. A
    # view along the up vector is allowed (mitsuba_scene._look_at picks another up).
    if math.hypot(*cam.direction) == 0.0 and cam.target is None:
        raise ParameterError("camera.direction", cam.direction, "vector_nonzero", n=3)
    if math.hypot(*cam.up) == 0.0:
        raise ParameterError("camera.up", cam.up, "vector_nonzero", n=3)
    if cam.target is not None and math.hypot(
            *(t - p for t, p in zip(cam.target, cam.position, strict=True))) == 0.0:
        raise ParameterError("camera.target", cam.target, "target_at_camera")
    _check_sun_size(scene.sun)
    r = scene.render
    # The noise water's mip footprint is (fov in rad) / width per metre and must stay ≤ 1.
    noise = scene.water.model == "noise"
    if noise and math.radians(cam.fov) / r.width > 1.0:
        raise ParameterError("camera.fov", cam.fov, "fov_per_pixel", other="render.width",
                             other_value=r.width, high=f"{math.degrees(r.width):.4g}")
    if noise and scene.water.persistence <= 0.0:  # the octave sum needs persistence > 0
        raise ParameterError("water.persistence", scene.water.persistence, "number_above_range",
                             low=0, high=1)
    if scene.animation.polar is not None and scene.animation.motion == "polar":
        from oceanboat.boat.wind import PolarFileError, load_polar

        try:
            load_polar(scene.animation.polar)  # read and parsed now, not first when the boom is set
        except PolarFileError as error:
            raise ParameterError("animation.polar", error.shown, error.reason_key,
                                 **error.fields) from None
    if r.boat_bsdf == "microfacet" and r.integrator != "path":
        raise ParameterError("render.boat_bsdf", r.boat_bsdf, "microfacet_needs_path",
                             other="render.integrator", other_value="path")
    memory.check(r)  # the picture fits render.memory_limit, in memory or mapped from disk


def _check_boat(b: Boat) -> None:
    """One boat's relations between its keys (named ``boat.…``), for the model it is."""
    if b.model == "seed":
        _check_seed_boat(b)
    if b.model == "sloop":
        _check_sloop(b)
    elif b.model == "mesh":
        _check_mesh_boat(b)
    elif b.draft is None:
        from oceanboat.boat.meshes import most_mass

        most = most_mass(_seed_dimensions(b))
        if b.mass > most:  # the hull would be swamped
            raise ParameterError("boat.mass", b.mass, "number_range", low=0, high=f"{most:.4g}")
    elif b.draft > b.board_height:
        raise ParameterError("boat.draft", b.draft, "must_not_exceed",
                             other="boat.board_height", other_value=b.board_height)
    for name in ("hull_texture", "sail_texture") if b.model == "seed" else ():
        if getattr(b, name) is not None:
            from oceanboat.boat.textures import check_texture

            check_texture(getattr(b, name), f"boat.{name}")
    for name in ("material", "sail_material", "mast_material") if b.model == "seed" else ():
        getattr(b, name).check(f"boat.{name}")


def _check_mesh_boat(b: Boat) -> None:
    """``boat.mesh`` given and a readable boat; a draft below its top; a mass it floats."""

    if b.mesh is None:
        raise ParameterError("boat.mesh", NO_VALUE, "mesh_needed")
    model = mesh_boat.check_mesh_file(b.mesh, "boat.mesh", b.length)
    if b.draft is not None and b.draft > model.height:
        raise ParameterError("boat.draft", b.draft, "number_range", low=0, high=f"{model.height:.4g}")
    most = mesh_boat.most_mass(model)
    if b.draft is None and b.mass > most:
        raise ParameterError("boat.mass", b.mass, "number_range", low=0, high=f"{most:.4g}")


def _renamed(error: ParameterError, prefix: str) -> ParameterError:
    """``error`` with ``boat.`` in the names it gives replaced by ``prefix`` (a fleet entry)."""
    def rename(text: Any) -> Any:
        return prefix + text[len("boat."):] if isinstance(text, str) and text.startswith("boat.") else text

    fields = {k: rename(v) for k, v in error.fields["reason"].fields.items()}
    value = NO_VALUE if error.fields.get("value", NO_VALUE) is NO_VALUE and error.value is None else error.value
    return ParameterError(rename(error.parameter), value, error.reason_key, **fields)


def _seed_dimensions(b: Boat):

    return BoatDimensions(length=b.length, width=b.width, board_height=b.board_height,
                          nose_length=b.nose_length, mast_height=b.mast_height,
                          sail_width=b.sail_width, sail_height=b.sail_height)


#: The other key a seed-boat size is bounded by, per relation of :func:`oceanboat.boat.meshes.dimension_problems`.
_SEED_BOUNDS = {("nose_length", "<"): ("must_be_less", "boat.length"),
                ("board_height", "<="): ("must_not_exceed", "boat.length"),
                ("sail_height", "<="): ("must_not_exceed", "boat.mast_height")}


def _check_seed_boat(b: Boat) -> None:
    """The seed boat's sizes against each other (the boat's own relations, named by scene key).

    Checked for either model, as today: the seed keys keep values a hull can be built from.
    """

    sizes = {name: getattr(b, name) for name in ("length", "width", "board_height", "nose_length",
                                                   "mast_height", "sail_width", "sail_height")}
    for name, relation, bound in dimension_problems(**sizes):
        key, other = _SEED_BOUNDS.get((name, relation), ("number_range", None))
        if other is not None:
            raise ParameterError(f"boat.{name}", sizes[name], key, other=other,
                                 other_value=scene_value(b, other))
        table_low, table_high = _table_range(Boat, name)
        low, high = (bound, min(b.length, table_high)) if relation == ">=" else (table_low, bound)
        raise ParameterError(f"boat.{name}", sizes[name], "number_range", low=f"{low:.4g}",
                             high=f"{high:.4g}")


def scene_value(boat: Boat, dotted: str) -> Any:
    """The value of ``boat.<name>`` on a :class:`Boat`."""
    return getattr(boat, dotted.removeprefix("boat."))


def _table_range(cls: type, name: str) -> tuple[float, float]:
    spec = next(f.metadata["param"] for f in dataclasses.fields(cls) if f.name == name)
    return spec.low, spec.high


def _check_sloop(b: Boat) -> None:
    """The sloop's relations: beam 0.2–0.5 × length, rocker below the sheer, a mass it floats."""

    p = b.sloop
    low, high = 0.2 * p.length, 0.5 * p.length
    if not low <= p.beam <= high:
        raise ParameterError("boat.sloop.beam", p.beam, "number_range", low=f"{low:.4g}",
                             high=f"{high:.4g}")
    # The transom's bottom must stay below its sheer, with room for the boot stripe.
    highest = p.draft + p.freeboard * 0.5
    if p.rocker > highest:
        raise ParameterError("boat.sloop.rocker", p.rocker, "number_range", low=0,
                             high=f"{highest:.4g}")
    lowest_sheer = sloop.keel_bottom_depth(p) + p.freeboard
    if b.draft is not None and b.draft > lowest_sheer:
        raise ParameterError("boat.draft", b.draft, "number_range", low=0,
                             high=f"{lowest_sheer:.4g}")
    if b.draft is None:
        most = sloop.most_mass(p)
        if p.mass > most:
            raise ParameterError("boat.sloop.mass", p.mass, "number_range", low=0,
                                 high=f"{most:.4g}")


def _check_sun_size(sun: Sun) -> None:
    """The sun disc's angular radius asin(radius / distance) within :data:`SUN_ANGULAR_RADIUS_DEG`.

    Smaller, its solid angle underflows and its radiance E / Ω overflows
    float32; larger, the proxy sphere reaches the scene.
    """
    low, high = SUN_ANGULAR_RADIUS_DEG
    ratio = sun.radius / sun.distance
    angle = math.degrees(math.asin(min(ratio, 1.0)))
    if not low <= angle <= high:
        r_low = sun.distance * math.sin(math.radians(low))
        r_high = sun.distance * math.sin(math.radians(high))
        raise ParameterError("sun.radius", sun.radius, "sun_angular_radius",
                             angle=f"{angle:.3g}", other="sun.distance",
                             other_value=sun.distance, low=f"{r_low:.4g}",
                             high=f"{r_high:.4g}", angle_low=f"{low:g}", angle_high=f"{high:g}")


def scene_from_dict(data: dict, base_dir: str | Path | None = None) -> Scene:
    """Validate a nested dict (the structure of a TOML scene file) into a :class:`Scene`.

    Parameters
    ----------
    data
        Groups ``render``, ``camera``, ``sun``, ... as dicts; absent parameters
        take their defaults.
    base_dir
        Folder that relative file paths (textures, polar) are resolved against.

    Raises
    ------
    ParameterError
        For the first parameter that is not allowed (unknown keys included).
    """
    if not isinstance(data, dict):
        raise TypeError(f"data must be a dict of parameter groups, not {type(data).__name__}")
    base = Path(base_dir) if base_dir is not None else None
    if _depth(data) > MAX_NESTING:
        raise ParameterError("scene", "...", "too_deep", depth=MAX_NESTING)
    scene = _build(Scene, data, "", base)
    scene = dataclasses.replace(scene, source_dir=str(base) if base else None)
    _check_constraints(scene)
    return scene


def default_scene() -> Scene:
    """The built-in default scene: a sailing boat on a sunny afternoon sea."""
    return scene_from_dict({})


def _depth(value: Any, level: int = 0) -> int:
    """Nesting depth of dicts and lists (stops counting past MAX_NESTING)."""
    if level > MAX_NESTING or not isinstance(value, dict | list | tuple):
        return level
    items = value.values() if isinstance(value, dict) else value
    return max((_depth(v, level + 1) for v in items), default=level + 1)


def read_scene_file(path: str | Path) -> dict:
    """Read a TOML scene file into a dict, with clear errors for unreadable files.

    Refused: a missing file, a folder, a device or pipe (``/dev/null``), a
    file over :data:`MAX_SCENE_BYTES`, one that is not UTF-8 text (a UTF-8
    byte-order mark is allowed), not TOML, or nested deeper than :data:`MAX_NESTING`.
    """
    import stat

    path = Path(path)
    try:
        info = path.stat()
    except FileNotFoundError:
        raise SceneFileError("scene_missing", path=str(path)) from None
    except (OSError, ValueError) as error:
        raise SceneFileError("scene_unreadable", path=str(path),
                             detail=getattr(error, "strerror", None) or str(error)) from None
    if stat.S_ISDIR(info.st_mode):
        raise SceneFileError("scene_is_folder", path=str(path))
    if not stat.S_ISREG(info.st_mode):
        raise SceneFileError("scene_not_regular", path=str(path))
    if info.st_size > MAX_SCENE_BYTES:
        raise SceneFileError("scene_too_large", path=str(path), size=info.st_size,
                             limit=MAX_SCENE_BYTES)
    try:
        with open(path, "rb") as handle:
            raw = handle.read(MAX_SCENE_BYTES + 1)
    except OSError as error:
        raise SceneFileError("scene_unreadable", path=str(path), detail=error.strerror) from None
    if len(raw) > MAX_SCENE_BYTES:
        raise SceneFileError("scene_too_large", path=str(path), size=len(raw), limit=MAX_SCENE_BYTES)
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        raise SceneFileError("scene_not_text", path=str(path)) from None
    if "\x00" in text:
        raise SceneFileError("scene_not_text", path=str(path))
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise SceneFileError("scene_syntax", path=str(path), detail=str(error)) from None
    except RecursionError:
        raise SceneFileError("scene_too_deep", path=str(path)) from None
    if _depth(data) > MAX_NESTING:
        raise SceneFileError("scene_too_deep", path=str(path))
    return data


def load_scene(path: str | Path, overrides: dict[str, Any] | None = None) -> Scene:
    """Load, override and validate a TOML scene file.

    Relative paths inside the file are resolved against the file's folder.
    """
    data = read_scene_file(path)
    if overrides:
        data = _merge_overrides(data, overrides)
    return scene_from_dict(data, base_dir=Path(path).resolve().parent)


def _merge_overrides(data: dict, overrides: dict[str, Any]) -> dict:
    merged = _deep_copy(data)
    for name, value in overrides.items():
        parts = name.split(".")
        node = merged
        cls: type = Scene
        for depth, part in enumerate(parts):
            fields = {f.name: f for f in dataclasses.fields(cls) if f.metadata}
            prefix = ".".join(parts[:depth])
            part, index = _indexed(part)
            if part not in fields:
                raise _unknown_key(prefix, part, list(fields))
            f = fields[part]
            last = depth == len(parts) - 1
            if "fleet" in f.metadata:
                if index is None or last:
                    if not last:
                        raise _unknown_key(prefix, parts[depth], [f"{part}[0]"])
                    node = _fleet_entry(node, part, index, value, name)
                    continue
                cls, node = f.metadata["fleet"], _fleet_entry(node, part, index, None, name)
            elif "group" in f.metadata:
                if last:
                    raise ParameterError(name, value, "table", group=name)
                cls = f.metadata["group"]
                node = node.setdefault(part, {})
                if not isinstance(node, dict):
                    raise ParameterError(".".join(parts[:depth + 1]), node, "table",
                                         group=".".join(parts[:depth + 1]))
            elif not last:
                raise _unknown_key(".".join(parts[:depth + 1]), parts[depth + 1], [])
            else:
                node[part] = _from_current_folder(value, f.metadata["param"])
    return merged


def _fleet_entry(node: dict, key: str, index: int | None, value: Any, name: str) -> dict:
    """The table ``node[key][index]`` of an override (a new last entry when ``index`` is the count).

    With ``value``: the whole list (``index`` None) or the whole entry is set to it.
    """
    if index is None:
        node[key] = value
        return node
    entries = node.setdefault(key, [])
    if not isinstance(entries, list):
        raise ParameterError(key, entries, "fleet_entries", most=MAX_FLEET)
    if index > len(entries):
        raise ParameterError(name, NO_VALUE, "fleet_index", index=index, count=len(entries))
    if index == len(entries):
        entries.append({})
    if value is not None:
        entries[index] = value
    if not isinstance(entries[index], dict):
        raise ParameterError(f"{key}[{index}]", entries[index], "table", group=f"{key}[{index}]")
    return entries[index]


def _from_current_folder(value: Any, spec: Param) -> Any:
    """A relative file path given as an override is meant from the current folder.

    (Paths written in a scene file are relative to the file's folder; a
    ``--set`` or ``Scene.replace`` value is typed where the user stands.)
    """
    if spec.kind == "path" and isinstance(value, str) and value.strip() and not (
            value.startswith("~") or Path(value).is_absolute()):
        return str(Path.cwd() / value)
    return value


def _deep_copy(data: dict) -> dict:
    return {k: _deep_copy(v) if isinstance(v, dict) else [_deep_copy(e) if isinstance(e, dict) else e
                                                           for e in v] if isinstance(v, list) else v
            for k, v in data.items()}


def apply_overrides(scene: Scene, overrides: dict[str, Any]) -> Scene:
    """A copy of ``scene`` with dotted-name overrides applied and validated."""
    if not isinstance(scene, Scene):
        raise TypeError(f"scene must be an oceanboat Scene, not {type(scene).__name__}")
    data = _merge_overrides(scene.to_dict(), {k: plain_value(v) for k, v in overrides.items()})
    return scene_from_dict(data, base_dir=scene.source_dir)


def parse_override(text: str) -> tuple[str, Any]:
    """Parse one ``--set key=value``; the value is a TOML value.

    Text that is not a TOML value (``render.integrator=path``, a mistyped
    date) is passed on as a string, so that the parameter's own check says
    what is allowed.
    """
    if not isinstance(text, str):
        raise TypeError(f"an override must be a string key=value, not {type(text).__name__}")
    if "=" not in text:
        raise ParameterError("--set", text, "override_syntax", example="wind.speed=12")
    key, raw = text.split("=", 1)
    # A newline would start a second TOML statement that the parse below drops silently.
    if any(ord(c) < 0x20 or ord(c) == 0x7F for c in key):
        raise ParameterError("--set", text, "one_line")
    if any(ord(c) < 0x20 or ord(c) == 0x7F for c in raw):
        raise ParameterError(key.strip(), raw, "one_line")
    key, raw = key.strip(), raw.strip()
    if not key:
        raise ParameterError("--set", text, "override_syntax", example="wind.speed=12")
    try:
        parsed = tomllib.loads(f"v = {raw}")
    except tomllib.TOMLDecodeError:
        return key, raw
    except RecursionError:
        raise ParameterError(key, "...", "too_deep", depth=MAX_NESTING) from None
    if list(parsed) != ["v"]:
        return key, raw
    if _depth(parsed["v"]) > MAX_NESTING:
        raise ParameterError(key, "...", "too_deep", depth=MAX_NESTING)
    return key, parsed["v"]


def portable_dict(scene: Scene) -> dict:
    """:meth:`Scene.to_dict` with file paths reduced to names, for metadata in shared outputs.

    A texture or polar inside the scene file's folder keeps its path relative
    to that folder; any other keeps only its file name: no absolute path (a
    user's home, a project's layout) leaves the machine inside an image.
    """
    data = scene.to_dict()
    base = Path(scene.source_dir).resolve() if scene.source_dir else None
    rows = [row["name"] for row in describe_parameters() if row["kind"] == "path"]
    # A fleet entry's paths are the boat's, under fleet[i].
    rows += [f"fleet[{i}].{n.removeprefix('boat.')}" for i in range(len(scene.fleet))
             for n in rows if n.startswith("boat.")]
    for dotted in rows:
        group, _, name = dotted.rpartition(".")
        node = data
        for part in group.split(".") if group else []:
            key, index = _indexed(part)
            node = node.get(key, {}) if index is None else node.get(key, [{}] * (index + 1))[index]
        if name in node:
            path = Path(node[name])
            try:
                node[name] = path.relative_to(base).as_posix() if base else path.name
            except ValueError:
                node[name] = path.name
    return data


def save_scene(scene: Scene, path: str | Path) -> None:
    """Write ``scene`` as TOML (atomically: a failed write leaves no file)."""

    atomic_write_bytes(Path(path), tomli_w.dumps(scene.to_dict()).encode("utf-8"))


def parameter_table() -> list[tuple[str, Param, Any]]:
    """Every parameter of the scene as (dotted name, :class:`~oceanboat.scene.params.Param`, default).

    The one place that types, units, ranges, defaults, choices and the
    "updatable in place" flag are written (SPEC §20); everything else reads them here.
    """
    rows: list[tuple[str, Param, Any]] = []

    def walk(cls: type, default: Any, prefix: str) -> None:
        for f in dataclasses.fields(cls):
            dotted = f"{prefix}.{f.name}" if prefix else f.name
            if "group" in f.metadata:
                walk(f.metadata["group"], getattr(default, f.name), dotted)
            elif "param" in f.metadata:
                rows.append((dotted, f.metadata["param"], getattr(default, f.name)))

    walk(Scene, Scene(), "")
    return rows


def describe_parameters() -> list[dict[str, Any]]:
    """Every parameter: dotted name, kind, unit, range or choices, default, doc, updatable in place."""
    return [{"name": dotted, "kind": spec.kind, "unit": spec.unit, "low": spec.low, "high": spec.high,
             "choices": list(spec.choices), "optional": spec.optional, "doc": spec.doc,
             "default": default, "updatable": bool(spec.updatable)}
            for dotted, spec, default in parameter_table()]


def fixed_changes(old: Scene, new: Scene) -> list[str]:
    """Dotted names of the parameters that differ between ``old`` and ``new`` and are not updatable in place."""
    changed = [dotted for dotted, spec, _ in parameter_table()
               if not spec.updatable and old.get(dotted) != new.get(dotted)]
    if len(old.fleet) != len(new.fleet):
        return [*changed, "fleet"]
    boat_rows = [(dotted.removeprefix("boat."), spec) for dotted, spec, _ in parameter_table()
                 if dotted.startswith("boat.")]
    for index, (a, b) in enumerate(zip(old.fleet, new.fleet, strict=True)):
        pair = (Scene(boat=a), Scene(boat=b))
        changed += [f"fleet[{index}].{name}" for name, spec in boat_rows
                    if not spec.updatable and pair[0].get(f"boat.{name}") != pair[1].get(f"boat.{name}")]
    return changed
