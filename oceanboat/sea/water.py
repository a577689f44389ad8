"""Sea-surface slope statistics and the water BSDF's parameters (SPEC §6).

* Cox & Munk (1954): the mean square slope of the sea surface,
  σ² = 0.003 + 5.12·10⁻³·v (v: wind speed [m/s] at 12.5 m), and its upwind
  and crosswind parts σu² = 3.16·10⁻³·v, σc² = 0.003 + 1.92·10⁻³·v.
* Calibration: the water's height field is y = a·H(x, z), with H the
  dimensionless fractal noise of :mod:`oceanboat.sea.noise` and a the bump
  amplitude [m]. Its normals have tan²θ = a²·|∇H|², so the mean square slope
  is a²·E|∇H|². Octaves sit on independent (rotated, offset) lattices, so
  their slopes are uncorrelated and
  E|∇H|² = K · Σ_i persistence^(2i) · (f·2^i)² · (ku² + kc²)/2,
  with K = E|∇n|² of one octave on the unit lattice (:data:`UNIT_SLOPE_VARIANCE`,
  measured once from the numpy noise over 2·10⁶ points; tests re-measure it)
  and (ku, kc) the along/across-wind stretch. Then a = sqrt(σ²(v) / E|∇H|²).
* Orientation and time: the lattices are stretched along the wind so that the
  upwind/crosswind slope ratio follows Cox & Munk, and each octave drifts
  downwind at the deep-water phase speed of its wavelength,
  c = sqrt(g·λ / 2π); octaves move at different speeds (and, with their
  per-octave jitter, in slightly different directions), so the pattern
  evolves rather than sliding rigidly.

References: C. Cox and W. Munk, "Measurement of the roughness of the sea
surface from photographs of the sun's glitter", J. Opt. Soc. Am. 44 (1954)
838–850.
"""

from __future__ import annotations

import math

import numpy as np

from oceanboat.sea import noise
from oceanboat.sea.noise import octave_jitter_deg

#: Cox & Munk (1954) isotropic fit: σ² = CM_ISOTROPIC[0] + CM_ISOTROPIC[1]·v.
CM_ISOTROPIC = (0.003, 5.12e-3)
#: Cox & Munk upwind fit: σu² = CM_UPWIND[0] + CM_UPWIND[1]·v.
CM_UPWIND = (0.0, 3.16e-3)
#: Cox & Munk crosswind fit: σc² = CM_CROSSWIND[0] + CM_CROSSWIND[1]·v.
CM_CROSSWIND = (0.003, 1.92e-3)

#: E|∇n|² of one noise octave on the unit lattice, per (kind, smoothing).
#: Measured with :func:`measure_unit_slope_variance` (2·10⁶ uniform points over
#: 6000² cells, seed 1). Unsmoothed value noise agrees with the analytic π²/8 =
#: 1.2337 for i.i.d. uniform lattice values.
UNIT_SLOPE_VARIANCE = {
    ("value", True): 0.07059,
    ("value", False): 1.2357,
    ("gradient", True): 1.0854,
    ("gradient", False): 1.0854,
}

#: Gravity [m/s²] for the deep-water dispersion relation.
GRAVITY = 9.81

#: Below this wind speed [m/s] the anisotropy is that of this speed: Cox & Munk's
#: upwind variance goes to 0 with v, which would collapse the lattice.
ANISOTROPY_MIN_WIND = 1.0

NOISE_KINDS = ("value", "gradient")


#: Footprint/wavelength ratios between which an octave fades out (smoothstep):
#: fully present below 1/4 lattice cell per pixel footprint, gone at one cell per
#: footprint. The plugin and the exported height maps both use them.
FADE_START, FADE_END = 0.25, 1.0
#: Smallest |cos θ| (camera height / distance) that stretches the footprint at grazing angles.
MIN_COS = 1e-4


def cox_munk_mss(wind_speed):
    """Cox–Munk mean square slope σ² (dimensionless) at wind speed [m/s]."""
    return CM_ISOTROPIC[0] + CM_ISOTROPIC[1] * np.asarray(wind_speed, dtype=float)


def cox_munk_upwind(wind_speed):
    """Cox–Munk upwind slope variance σu² at wind speed [m/s]."""
    return CM_UPWIND[0] + CM_UPWIND[1] * np.asarray(wind_speed, dtype=float)


def cox_munk_crosswind(wind_speed):
    """Cox–Munk crosswind slope variance σc² at wind speed [m/s]."""
    return CM_CROSSWIND[0] + CM_CROSSWIND[1] * np.asarray(wind_speed, dtype=float)


def wind_stretch(wind_speed: float, *, octaves: int = 1, persistence: float = 0.5,
                 seed: int = 0) -> tuple[float, float]:
    """(along, across) lattice stretch giving the Cox–Munk upwind/crosswind ratio.

    The ratio of the along- to the across-wind mean square slope of the noise
    becomes σu²/σc², with (ku² + kc²)/2 = 1 so that the total mean square slope
    is unchanged; crests then run across the wind. Each octave's lattice is
    turned by its jitter φ_i (:func:`oceanboat.sea.noise.octave_jitter_deg`), which
    mixes the two axes: with A = Σ W_i cos²φ_i / Σ W_i (W_i = (4p²)^i, the
    octave's share of slope variance) and B = 1 − A, the measured ratio is
    (A r + B)/(B r + A) for r = ku²/kc², solved here for r.
    """

    v = max(float(wind_speed), ANISOTROPY_MIN_WIND)
    q = float(cox_munk_upwind(v)) / float(cox_munk_crosswind(v))
    shares = [(4.0 * persistence * persistence) ** i for i in range(octaves)]
    a = sum(w * math.cos(math.radians(octave_jitter_deg(i, seed))) ** 2
            for i, w in enumerate(shares)) / sum(shares)
    b = 1.0 - a
    # a > 0.5 always (jitter ≤ 40°); guard the denominator for extreme ratios anyway.
    r = max((q * a - b) / max(a - q * b, 1e-3), 1e-3)
    return math.sqrt(2.0 * r / (1.0 + r)), math.sqrt(2.0 / (1.0 + r))


def measure_unit_slope_variance(kind: str, smoothing: bool, samples: int = 2_000_000,
                                extent: float = 3000.0, seed: int = 1) -> float:
    """Re-measure E|∇n|² of one octave on the unit lattice (for :data:`UNIT_SLOPE_VARIANCE`)."""

    rng = np.random.default_rng(seed)
    x = rng.uniform(-extent, extent, samples)
    y = rng.uniform(-extent, extent, samples)
    if kind == "value":
        _, dx, dy = noise.value_noise(x, y, smoothing=smoothing, gradient=True)
    else:
        _, dx, dy = noise.gradient_noise(x, y, gradient=True)
    return float(np.mean(dx * dx + dy * dy))


def slope_variance(*, noise: str, octaves: int, persistence: float, frequency: float,
                   smoothing: bool, stretch=(1.0, 1.0)) -> float:
    """E|∇H|² [m⁻²] of the fractal noise H (amplitude 1), see the module docstring."""
    k = UNIT_SLOPE_VARIANCE[(noise, bool(smoothing))]
    octave_sum = sum(persistence ** (2 * i) * (frequency * 2.0 ** i) ** 2 for i in range(octaves))
    return k * octave_sum * (stretch[0] ** 2 + stretch[1] ** 2) / 2.0


def amplitude_from_wind(wind_speed: float, *, noise: str, octaves: int, persistence: float,
                        frequency: float, smoothing: bool, stretch=(1.0, 1.0)) -> float:
    """Bump amplitude a [m] whose normals have Cox–Munk's mean square slope at ``wind_speed``."""
    variance = slope_variance(noise=noise, octaves=octaves, persistence=persistence,
                              frequency=frequency, smoothing=smoothing, stretch=stretch)
    return math.sqrt(float(cox_munk_mss(wind_speed)) / variance)


def phase_speed(wavelength):
    """Deep-water phase speed c = sqrt(g·λ/2π) [m/s] of waves of ``wavelength`` [m]."""
    return np.sqrt(GRAVITY * np.asarray(wavelength, dtype=float) / (2.0 * math.pi))


def octave_drift(time: float, *, octaves: int, frequency: float, stretch=(1.0, 1.0)) -> list:
    """Downwind displacement [m] of each octave after ``time`` [s].

    Octave i's wavelength along the wind is taken as one lattice cell,
    λ_i = 1 / (f·2^i·ku); it moves at :func:`phase_speed` (λ_i).
    """
    wavelengths = [1.0 / (frequency * 2.0 ** i * stretch[0]) for i in range(octaves)]
    return [float(phase_speed(w)) * float(time) for w in wavelengths]


def noise_angle(wind_direction_deg: float, rotation_deg: float = 0.0) -> float:
    """Angle [deg from +x toward +z] of the direction the wind blows TOWARD.

    ``wind_direction_deg`` is the compass direction it blows FROM
    (:mod:`oceanboat.scene.frame`); the pattern drifts the opposite way.
    """
    return (wind_direction_deg + 180.0 - rotation_deg) % 360.0


#: Most octaves the in-kernel noise sums (its own contract, ``plugins/perlin_water.py``); the
#: scene allows fewer (``oceanboat params``).
MAX_OCTAVES = 16


def _number(what, value, low=-math.inf, high=math.inf, *, low_open=False):
    """A finite float in [low, high] (or (low, high]); a plain ValueError about this function's contract.

    The scene's own ranges are checked where the scene is read (:mod:`oceanboat.scene.model`).
    """
    if (isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating))
            or not math.isfinite(value) or value < low or value > high or (low_open and value == low)):
        bracket = "(" if low_open else "["
        raise ValueError(f"{what} must be a finite number in {bracket}{low:g}, {high:g}], not {value!r}")
    return float(value)


def _integer(what, value, low, high):
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or not low <= value <= high:
        raise ValueError(f"{what} must be an integer from {low} to {high}, not {value!r}")
    return int(value)


def _checked_arguments(color, ior, noise, octaves, persistence, frequency, smoothing, wind_speed,
                       wind_direction_deg, rotation_deg, time, seed, footprint_per_metre) -> tuple:
    """:func:`water_bsdf_dict`'s arguments checked against its contract (see there), as floats and ints."""
    if (not isinstance(color, (list, tuple, np.ndarray)) or len(color) != 3
            or any(isinstance(c, bool) or not isinstance(c, (int, float, np.floating))
                   or not 0.0 <= c <= 1.0 for c in color)):
        raise ValueError(f"color must be three reflectances in [0, 1], not {color!r}")
    ior = _number("ior", ior, 1.0)
    if noise not in NOISE_KINDS:
        raise ValueError(f"noise must be one of {', '.join(NOISE_KINDS)}, not {noise!r}")
    octaves = _integer("octaves", octaves, 1, MAX_OCTAVES)
    persistence = _number("persistence", persistence, 0.0, 1.0, low_open=True)
    frequency = _number("frequency", frequency, 0.0, low_open=True)
    if not isinstance(smoothing, bool):
        raise ValueError(f"smoothing must be True or False, not {smoothing!r}")
    wind_speed = _number("wind_speed", wind_speed, 0.0)
    wind_direction_deg = _number("wind_direction_deg", wind_direction_deg)
    rotation_deg = _number("rotation_deg", rotation_deg)
    time = _number("time", time)
    seed = _integer("seed", seed, 0, 2 ** 31 - 1)
    footprint_per_metre = _number("footprint_per_metre", footprint_per_metre, 0.0, 1.0)
    return (color, ior, octaves, persistence, frequency, wind_speed, wind_direction_deg, rotation_deg, time,
            seed, footprint_per_metre)


def water_bsdf_dict(*, color, ior: float = 1.333, noise: str = "value", octaves: int = 6,
                    persistence: float = 0.5, frequency: float = 0.25, smoothing: bool = True,
                    amplitude: float | None = None, wind_speed: float = 5.0,
                    wind_direction_deg: float = 0.0, rotation_deg: float = 0.0,
                    time: float = 0.0, seed: int = 0, footprint_per_metre: float = 0.0,
                    camera=(0.0, 0.0, 0.0), anisotropic: bool = True, roughness: bool = False) -> dict:
    """The Mitsuba dict of the ``perlin_water`` BSDF for the scene's water.

    Each keyword is the scene parameter of the same name (``water.<name>``;
    ``wind_speed`` [m/s] and ``wind_direction_deg`` [deg, the wind blows FROM]
    are ``wind.speed`` and ``wind.direction``, ``rotation_deg`` is
    ``sun.rotation``, ``seed`` is ``render.seed``, ``time`` [s] is
    ``water.time``): its unit, range and default are those of the scene's
    parameter table (``oceanboat params``), the one place they are written.
    The others:

    color
        Water body colour, linear RGB.
    amplitude
        Bump amplitude a [m] of the height field y = a·H; None: from the wind
        via Cox–Munk.
    footprint_per_metre
        Pixel footprint per metre of distance [rad], ≈ fov / width, for the
        far-field fading of fine octaves; 0 disables the fading.
    camera
        Camera position (x, y, z) [m]: the fading uses the camera's pixel
        footprint on the sea at each point, whichever ray meets it.
    anisotropic
        Stretch the pattern along the wind per Cox–Munk's upwind/crosswind ratio.
    roughness
        Hand the slope variance of the octaves the footprint fades to a
        microfacet roughness (``water.noise_roughness``); False is the
        original's smooth water.

    Returns ``{"type": "perlin_water", ...}`` for ``mi.load_dict``. Raises
    ``ValueError`` when a value breaks this function's own contract (a
    reflectance outside [0, 1], ior < 1, persistence or frequency ≤ 0, a
    non-finite number...); the scene's ranges are checked where the scene is read.
    """
    (color, ior, octaves, persistence, frequency, wind_speed, wind_direction_deg, rotation_deg, time, seed,
     footprint_per_metre) = _checked_arguments(color, ior, noise, octaves, persistence, frequency, smoothing,
                                               wind_speed, wind_direction_deg, rotation_deg, time, seed,
                                               footprint_per_metre)
    stretch = (wind_stretch(wind_speed, octaves=octaves, persistence=persistence, seed=seed)
               if anisotropic else (1.0, 1.0))
    if amplitude is None:
        amplitude = amplitude_from_wind(wind_speed, noise=noise, octaves=octaves,
                                        persistence=persistence, frequency=frequency,
                                        smoothing=smoothing, stretch=stretch)
    else:
        amplitude = _number("amplitude", amplitude, 0.0)
    return {
        "type": "perlin_water",
        "color": {"type": "rgb", "value": [float(c) for c in color]},
        "int_ior": ior,
        "noise": noise,
        "octaves": octaves,
        "persistence": persistence,
        "frequency": frequency,
        "smoothing": smoothing,
        "amplitude": float(amplitude),
        "wind_angle": noise_angle(wind_direction_deg, rotation_deg),
        "stretch_along": float(stretch[0]),
        "stretch_across": float(stretch[1]),
        "time": time,
        "seed": seed,
        "footprint_per_metre": footprint_per_metre,
        "camera_x": float(camera[0]),
        "camera_y": float(camera[1]),
        "camera_z": float(camera[2]),
        "roughness": bool(roughness),
    }
