"""The air between the camera and what it sees: Koschmieder's law, haze and fog.

Everything here is plain numpy, testable without a renderer; the integrators
(``plugins/whitted.py``, ``plugins/hazy_path.py``) evaluate the same blend in
Dr.Jit per traced segment.

**Koschmieder's law** (H. Koschmieder, "Theorie der horizontalen Sichtweite",
Beiträge zur Physik der freien Atmosphäre 12, 33–53 and 171–181, 1924;
W. E. K. Middleton, *Vision through the Atmosphere*, 1952). In a homogeneous
atmosphere of extinction coefficient β [m⁻¹] the radiance seen along a path of
length d toward a surface of radiance L_s is

    L = T·L_s + (1 − T)·L_h,    T = exp(−β d),

L_h the radiance of the horizon sky in that direction (the airlight of an
infinite path). The contrast of a black object against the horizon is then T,
and the meteorological visibility V is the distance at which it falls to the
2 % threshold of the eye: β = −ln 0.02 / V = 3.912 / V.

**Turbidity from visibility.** Preetham, Shirley & Smits ("A practical analytic
model for daylight", SIGGRAPH 1999) define the turbidity as the ratio of the
vertical optical thickness of haze + molecules to that of the molecules alone,
T = (τ_R + τ_a) / τ_R. With Koschmieder's β at the ground split into a
Rayleigh part β_R = 0.0116 km⁻¹ at 550 nm (Bucholtz 1995, sea level) and an
aerosol part β_a = 3.912 / V − β_R, and the aerosol confined to an exponential
layer of scale height H_a = 1.2 km (Preetham et al.'s haze scale height; cf.
McCartney, *Optics of the Atmosphere*, 1976), τ_a = β_a H_a and τ_R = 0.0977
(Hansen & Travis 1974 at 550 nm, :func:`oceanboat.sky.sun.rayleigh_optical_depth`):

    T = 1 + (3.912 / V − β_R) · H_a / τ_R.

V = 25 km gives T = 2.8, 10 km 5.7, 50 km 1.8; Mitsuba's ``sunsky`` accepts
1–10, reached at V ≈ 5.2 km. Below that (fog), the extinction the sky model
cannot hold is applied as a grey layer (:func:`fog_excess_extinction`).
"""

from __future__ import annotations

import math

import numpy as np

#: −ln(0.02): Koschmieder's constant (the eye's 2 % contrast threshold).
KOSCHMIEDER = 3.912
#: Rayleigh extinction at sea level, 550 nm [km⁻¹] (Bucholtz 1995).
RAYLEIGH_EXTINCTION_PER_KM = 0.0116
#: Vertical Rayleigh optical thickness at 550 nm (Hansen & Travis 1974).
RAYLEIGH_OPTICAL_DEPTH = 0.0977
#: Scale height of the haze layer [km] (Preetham, Shirley & Smits 1999).
HAZE_SCALE_HEIGHT_KM = 1.2
#: Turbidity range of Mitsuba's ``sunsky`` (Hosek–Wilkie's fitted range).
TURBIDITY_RANGE = (1.0, 10.0)
#: Visibility [km] that the clear-sky sun of :mod:`oceanboat.sky.sun` (Meinel's model)
#: stands for: the "clear" 23 km of LOWTRAN/MODTRAN's standard rural aerosol.
CLEAR_VISIBILITY_KM = 23.0
#: Asymmetry parameter of fog droplets' scattering (Mie, visible light).
FOG_ASYMMETRY = 0.85


def extinction_per_metre(visibility_km: float) -> float:
    """Koschmieder extinction coefficient β = 3.912 / V [m⁻¹] for V in km (> 0)."""
    v = float(visibility_km)
    if not v > 0.0:
        raise ValueError(f"visibility must be positive, not {visibility_km!r}")
    return KOSCHMIEDER / (v * 1000.0)


def transmittance(distance_m, visibility_km: float) -> np.ndarray:
    """Koschmieder transmittance T = exp(−3.912 d / V), d in m, V in km."""
    return np.exp(-extinction_per_metre(visibility_km) * np.asarray(distance_m, dtype=float))


def airlight_blend(surface, horizon, distance_m, visibility_km: float) -> np.ndarray:
    """L = T·L_surface + (1 − T)·L_horizon (RGB arrays broadcast against each other)."""
    t = transmittance(distance_m, visibility_km)[..., None]
    return t * np.asarray(surface, dtype=float) + (1.0 - t) * np.asarray(horizon, dtype=float)


def turbidity_from_visibility(visibility_km: float) -> float:
    """Preetham turbidity for a meteorological visibility V [km], clamped to 1–10.

    T = 1 + (3.912 / V − β_R) H_a / τ_R (see the module docstring).
    """
    beta = extinction_per_metre(visibility_km) * 1000.0
    t = 1.0 + max(beta - RAYLEIGH_EXTINCTION_PER_KM, 0.0) * HAZE_SCALE_HEIGHT_KM \
        / RAYLEIGH_OPTICAL_DEPTH
    return min(max(t, TURBIDITY_RANGE[0]), TURBIDITY_RANGE[1])


def visibility_from_turbidity(turbidity: float) -> float:
    """The inverse of :func:`turbidity_from_visibility` [km] (turbidity > 1)."""
    t = float(turbidity)
    if not t > 1.0:
        raise ValueError(f"turbidity must exceed 1 for a finite visibility, not {turbidity!r}")
    beta = RAYLEIGH_EXTINCTION_PER_KM + (t - 1.0) * RAYLEIGH_OPTICAL_DEPTH / HAZE_SCALE_HEIGHT_KM
    return KOSCHMIEDER / beta


def fog_excess_extinction(visibility_km: float) -> float:
    """Extinction [m⁻¹] beyond what the sky model and the clear-sky sun already hold.

    The sky (Hosek–Wilkie at the turbidity of :func:`turbidity_from_visibility`)
    holds the haze down to the visibility of turbidity 10 (≈ 5.2 km); the sun's
    clear-sky model stands for :data:`CLEAR_VISIBILITY_KM`. What a thicker air
    adds is the difference of the Koschmieder coefficients against the larger
    of the two (so 0 for every V ≥ 5.2 km: haze never greys a clear sky).
    """
    limit = min(visibility_from_turbidity(TURBIDITY_RANGE[1]), CLEAR_VISIBILITY_KM)
    return max(extinction_per_metre(visibility_km) - extinction_per_metre(limit), 0.0)


def slant_air_mass(elevation_deg) -> np.ndarray:
    """Relative path length through a flat layer at elevation h (Kasten–Young near 0).

    1 / (sin h + 0.50572 (h + 6.07995°)^−1.6364) for h ≥ 0 (38 at the
    horizon), the horizon's value below it.
    """
    h = np.clip(np.asarray(elevation_deg, dtype=float), 0.0, 90.0)
    return 1.0 / (np.sin(np.radians(h)) + 0.50572 * (h + 6.07995) ** -1.6364)


def layer_transmittance(elevation_deg, excess_extinction: float, layer_height_m: float):
    """Transmittance exp(−β_excess · H · AM(h)) of the fog layer along a slant path."""
    return np.exp(-excess_extinction * layer_height_m * slant_air_mass(elevation_deg))


def diffuse_transmittance(optical_depth: float, asymmetry: float = FOG_ASYMMETRY) -> float:
    """Total (direct + diffuse) transmittance of a conservative scattering layer.

    Two-stream result 1 / (1 + 0.75 τ (1 − g)) (Bohren, "Multiple scattering of
    light and some of its observable consequences", Am. J. Phys. 55, 1987):
    how much of the light entering the top of a fog layer reaches the sea.
    """
    return 1.0 / (1.0 + 0.75 * float(optical_depth) * (1.0 - asymmetry))


def fog_sky(sky_radiance: np.ndarray, elevations_deg: np.ndarray, sun_irradiance_rgb,
            sun_elevation_deg: float, sky_irradiance_rgb, excess_extinction: float,
            layer_height_m: float):
    """The sky and the sun seen from inside a fog layer.

    Parameters
    ----------
    sky_radiance : (..., 3) float
        The clear sky's radiance [kW m⁻² sr⁻¹].
    elevations_deg : (...) float
        Elevation of each direction [deg] (or of each row, shaped to broadcast
        against ``sky_radiance[..., 0]``).
    sun_irradiance_rgb : (3,) float
        Direct normal irradiance of the sun above the layer [kW m⁻²].
    sun_elevation_deg
        The sun's elevation [deg].
    sky_irradiance_rgb : (3,) float
        Irradiance of the clear sky on the ground [kW m⁻²].
    excess_extinction
        :func:`fog_excess_extinction` [m⁻¹]; 0 returns the inputs unchanged.
    layer_height_m
        Thickness of the fog layer above the camera [m].

    Returns
    -------
    (sky radiance (..., 3), sun transmittance (float), fog radiance (3,))
        Each direction of elevation e is T(e)·L_sky + (1 − T(e))·L_fog with
        T(e) = :func:`layer_transmittance`; L_fog is the diffuse light that the
        layer lets through (:func:`diffuse_transmittance` of the sun and sky
        light entering it, less the direct beam), spread evenly (/π).
    """
    if excess_extinction <= 0.0:
        return sky_radiance, 1.0, np.zeros(3)
    sun_h = max(math.sin(math.radians(sun_elevation_deg)), 0.0)
    t_sun = float(layer_transmittance(sun_elevation_deg, excess_extinction, layer_height_m))
    sun_on_ground = np.asarray(sun_irradiance_rgb, dtype=float) * sun_h
    entering = sun_on_ground + np.asarray(sky_irradiance_rgb, dtype=float)
    total = entering * diffuse_transmittance(excess_extinction * layer_height_m)
    fog = np.maximum(total - sun_on_ground * t_sun, 0.0) / math.pi
    t = layer_transmittance(elevations_deg, excess_extinction, layer_height_m)[..., None]
    t = t.astype(np.result_type(sky_radiance, np.float32), copy=False)  # float32 stays float32
    return t * sky_radiance + (1.0 - t) * fog.astype(t.dtype), t_sun, fog
