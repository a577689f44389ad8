"""The scene's parameter groups: every parameter typed, with unit, range, default, "updatable".

Each ``[group]`` of a scene file is a frozen dataclass here whose fields are
:func:`oceanboat.scene.params.param` entries (kind, doc, unit, low, high,
choices, optional, updatable): the one place these are written (SPEC §20).
:class:`oceanboat.scene.model.Scene` gathers the groups; :func:`oceanboat.scene.model.parameter_table`
lists them. Frames and angles follow :mod:`oceanboat.scene.frame`.
"""

from __future__ import annotations

import dataclasses
import datetime as _dt
from dataclasses import dataclass
from typing import Any

from oceanboat.scene.errors import ParameterError
from oceanboat.scene.params import param

#: Slack on a material's kd + ks + kr + kt ≤ 1 for values written with a few decimals.
ENERGY_TOLERANCE = 1e-6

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
