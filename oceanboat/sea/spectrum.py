"""The directional wave spectrum of the sea (SPEC §15), in pure numpy.

Frame and units: wavenumbers k = (k_x, k_z) in rad/m in the WORLD horizontal
plane (+x north, +z east, :mod:`oceanboat.scene.frame`); directions are radians
measured from +x toward +z and name where the waves (and the wind) go TOWARD;
heights in m, periods in s, ω in rad/s. Ψ(k_x, k_z) [m⁴] is one-sided in
direction (the waves travel downwind), ∫∫Ψ dk_x dk_z = m₀ = Var η [m²].

Wind sea, ``SeaState.spectrum``:

``elfouhaily`` (default)
    Elfouhaily, Chapron, Katsaros & Vandemark 1997 (JGR 102(C7) 15781), the
    unified spectrum: curvature B = k³S = B_l + B_h with
    B_l = ½ α_p (c_p/c) L_PM J_p exp(−Ω/√10 (√(k/k_p) − 1)), α_p = 6·10⁻³ √Ω,
    B_h = ½ α_m (c_m/c) L_PM J_p exp(−¼ (k/k_m − 1)²), c_m = 0.23 m/s,
    α_m = 10⁻² (1 + ln(u*/c_m)) (u* < c_m) or 10⁻² (1 + 3 ln(u*/c_m)),
    L_PM = exp(−5/4 (k_p/k)²), J_p = γ^exp(−(√(k/k_p) − 1)²/2σ²),
    σ = 0.08 (1 + 4 Ω_c⁻³), γ = 1.7 (Ω_c < 1) or 1.7 + 6 log₁₀ Ω_c,
    k_p = g Ω_c²/U₁₀², Ω = U₁₀/c_p; spreading
    Δ(k) = tanh(ln2/4 + 4 (c/c_p)^2.5 + 0.13 (u*/c_m)(c_m/c)^2.5).
    The variant pinned here: u* from the neutral log profile with Charnock
    roughness (:func:`friction_velocity`, the same as :func:`wind_at_height`),
    α_m clamped at 0 (it turns negative for u* < c_m/e, U₁₀ ≲ 2.8 m/s), and
    the spectrum cut off at :data:`K_MAX`.
``jonswap``
    Hasselmann et al. 1973: S(ω) = α g² ω⁻⁵ exp(−5/4 (ω_p/ω)⁴) γ^r, γ = 3.3
    (``jonswap_gamma``), σ = 0.07/0.09; α = 0.076 X̃^−0.22, ω_p = 22 (g/U₁₀)
    X̃^−0.33 with X̃ = g x/U₁₀² from ``fetch``, or, without a fetch, the X̃ for
    which U₁₀/c_p = ``omega_c``.
``pierson_moskowitz``
    Pierson & Moskowitz 1964: S(ω) = α g² ω⁻⁵ exp(−0.74 (g/(U₁₉.₅ ω))⁴),
    α = 8.1·10⁻³, U₁₉.₅ from the 12.5 m wind by :func:`wind_at_height`.

Both frequency spectra enter in the TMA wavenumber form (Bouws et al. 1985,
Kitaigorodskii's depth factor): S(k) = S(ω(k)) ω⁵/(2 g² k³), which is
S(ω) dω/dk in deep water and keeps the k⁻³ saturation range depth-independent.
Elfouhaily's B(k) is a wavenumber spectrum already; in depth d its peak keeps
its deep-water frequency √(g k_p∞), k_p∞ = g Ω_c²/U₁₀², so k_p is the wavenumber
of that frequency there, and the phase speeds c(k), c_p in B and Δ are the
finite-depth ones (Ω = U₁₀/c_p grows in shallow water). All three wind seas
share Elfouhaily's Δ(k), folded downwind: the symmetric (1 + Δ cos 2φ)/2π
becomes (1 + Δ cos 2φ)/π for cos φ > 0 and 0 upwind (φ from the wind), which
keeps m₀ and both mean-square slopes.

Swell: JONSWAP with γ = :data:`SWELL_GAMMA` (narrow) and peak period
``swell_period``, tapered above 3 ω_p (a swell has no saturation tail: the
short waves are the wind sea's), scaled to ``swell_height`` = 4√m₀, spread as
cos^2s(φ − φ_s) on the half-plane |φ − φ_s| < π/2, s = ``swell_spread``
(s = 20: about 9° r.m.s.).

Calibration (SPEC §15). Cox & Munk's clean-surface slopes are the truth:
the wind sea is scaled per axis so that its total mean-square slopes up to
:data:`K_MAX` equal Cox–Munk's σu² (along the wind) and σc² (across), and the
slopes of its waves with k < :data:`K_RESOLVED` stay ≤ :data:`RESOLVED_CAP` ×
Cox–Munk per axis. Per axis x ∈ {u, c} the directional spectrum's slope
density per ln k, X(k) = B (1 ± Δ/2)/2, is multiplied by a gain
a_L w_L + a_M w_M + a_H w_H on three bands (smooth partition of unity in ln k):
long k < k_s = min(3 k_p, 50 rad/m), middle up to 100 rad/m, short above
100–150 rad/m. a_L = a_M = 1 unless the cap binds; then a_M falls first (not
below :data:`MIN_MID_GAIN`), and only then a_L (the wind sea's Hs falls only
below U ≈ 2.3 m/s); a_H closes the total. The calibrated B and Δ follow back
from the two axes' densities (each at most 3× the other: |Δ| ≤ 1). Below
U ≈ 1.1 m/s Cox–Munk's crosswind slope (its 0.003 offset) needs more than that,
and the crosswind total falls short (−11 % at 1 m/s); below 0.5 m/s there is
no wind sea. The swell is not calibrated: it adds its own slopes, so the
renderer's unresolved share is :meth:`Spectrum.unresolved_slope_variance`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq
from scipy.special import gammaln

#: Gravity [m/s²].
G = 9.81
#: Capillary wavenumber of the dispersion relation [rad/m] (minimum phase speed there).
K_M = 370.0
#: Minimum phase speed of gravity-capillary waves [m/s] (Elfouhaily's c_m).
C_M = 0.23
#: Von Kármán's constant.
KAPPA = 0.40
#: Charnock's constant (z₀ = 0.011 u*²/g).
CHARNOCK = 0.011
#: Kinematic viscosity of air [m²/s] in the smooth-flow roughness 0.11 ν/u*.
NU_AIR = 1.5e-5
#: The spectrum's cut-off [rad/m] (λ = 3.1 mm): Ψ = 0 above. Elfouhaily's Gaussian around k_m
#: leaves < 0.1 % of its slope variance beyond it; viscosity damps such waves in any case.
K_MAX = 2000.0
#: The end of the "resolved" band of the slope cap [rad/m] (λ = 6.3 cm).
K_RESOLVED = 100.0
#: The slope of waves with k < K_RESOLVED may be at most this fraction of Cox–Munk's, per axis.
RESOLVED_CAP = 0.85
#: Lowest gain of the middle band before the long waves (and Hs) are scaled too.
MIN_MID_GAIN = 0.3
#: Peak enhancement of the swell's JONSWAP spectrum (narrow; swells have 3.3–10, Goda 2000).
SWELL_GAMMA = 7.0
#: Names of the wind-sea spectra.
SPECTRA = ("elfouhaily", "jonswap", "pierson_moskowitz")

_N_QUAD = 4096  # radial nodes (log-spaced) of every integral
_U_MIN = 0.5  # m/s at 12.5 m: below it there is no wind sea (its k_p would lie among the capillaries)


def friction_velocity(speed: float, height: float = 10.0) -> float:
    """Friction velocity u* [m/s] of a neutral log profile through ``speed`` [m/s] ≥ 0 at ``height`` [m] > 0.

    Solves ``speed = u*/κ · ln(height/z₀)``, z₀ = 0.011 u*²/g + 0.11 ν/u* (Charnock; Smith 1988), κ = 0.4.
    """
    if not (math.isfinite(speed) and speed >= 0.0):
        raise ValueError(f"wind speed must be finite and >= 0 m/s, got {speed}")
    if not (math.isfinite(height) and height > 0.0):
        raise ValueError(f"height must be finite and > 0 m, got {height}")
    if speed == 0.0:
        return 0.0

    def excess(us):
        return us / KAPPA * math.log(height / _roughness(us)) - speed

    return brentq(excess, 1e-7, max(10.0, speed), xtol=1e-12, rtol=1e-12)


def _roughness(us: float) -> float:
    return CHARNOCK * us * us / G + 0.11 * NU_AIR / us


def wind_at_height(speed: float, from_height: float, to_height: float) -> float:
    """The wind [m/s] at ``to_height`` [m] of a neutral log profile through ``speed`` [m/s] at ``from_height`` [m].

    Charnock roughness z₀ = 0.011 u*²/g plus the smooth-flow term 0.11 ν/u*, solved for u*
    (:func:`friction_velocity`). E.g. 10 m/s at 12.5 m is 9.80 m/s at 10 m and 10.39 m/s at 19.5 m.
    """
    us = friction_velocity(speed, from_height)
    if not (math.isfinite(to_height) and to_height > 0.0):
        raise ValueError(f"height must be finite and > 0 m, got {to_height}")
    if us == 0.0:
        return 0.0
    return us / KAPPA * math.log(to_height / _roughness(us))


def _depth_factor(k, depth):
    return np.ones_like(k) if math.isinf(depth) else np.tanh(k * depth)


def dispersion(k, depth: float = math.inf):
    """Angular frequency ω [rad/s] of waves of wavenumber ``k`` [rad/m], any shape, ≥ 0.

    ω² = g k (1 + (k/k_m)²) tanh(k d), k_m = :data:`K_M`; ``depth`` d [m], > 0 (inf: deep water).
    """
    k = np.asarray(k, dtype=float)
    return np.sqrt(G * k * (1.0 + (k / K_M) ** 2) * _depth_factor(k, depth))


def phase_speed(k, depth: float = math.inf):
    """Phase speed c = ω/k [m/s] at ``k`` [rad/m] > 0 (any shape); √(g d) as k → 0 in depth d."""
    k = np.asarray(k, dtype=float)
    return dispersion(k, depth) / k


def group_speed(k, depth: float = math.inf):
    """Group speed c_g = dω/dk [m/s] at ``k`` [rad/m] > 0 (any shape), analytic derivative of :func:`dispersion`."""
    k = np.asarray(k, dtype=float)
    omega = dispersion(k, depth)
    d_omega2 = G * (1.0 + 3.0 * (k / K_M) ** 2)  # d(ω²)/dk in deep water
    if not math.isinf(depth):
        kd = np.minimum(k * depth, 350.0)
        d_omega2 = d_omega2 * np.tanh(kd) + G * k * (1.0 + (k / K_M) ** 2) * depth / np.cosh(kd) ** 2
    return d_omega2 / (2.0 * omega)


def wavenumber(omega: float, depth: float = math.inf) -> float:
    """The wavenumber k [rad/m] with :func:`dispersion` (k, depth) = ``omega`` [rad/s] > 0 (ω is monotone in k)."""
    if not (math.isfinite(omega) and omega > 0.0):
        raise ValueError(f"angular frequency must be finite and > 0 rad/s, got {omega}")
    return brentq(lambda k: float(dispersion(k, depth)) - omega, 1e-12, 1e7, xtol=1e-14, rtol=1e-13)


def cox_munk_slope_variance(wind_speed_12_5: float) -> tuple[float, float]:
    """Cox & Munk's (1954) clean-surface mean-square slopes (σu², σc²) along and across the wind.

    σu² = 3.16·10⁻³ U, σc² = 0.003 + 1.92·10⁻³ U, U [m/s] the wind at 12.5 m (their anemometer).
    """
    if not (math.isfinite(wind_speed_12_5) and wind_speed_12_5 >= 0.0):
        raise ValueError(f"wind speed must be finite and >= 0 m/s, got {wind_speed_12_5}")
    return 3.16e-3 * wind_speed_12_5, 0.003 + 1.92e-3 * wind_speed_12_5


def elfouhaily_omega_c(fetch: float, u10: float) -> float:
    """Elfouhaily's inverse wave age Ω_c = 0.84 tanh((X/X₀)^0.4)^−0.75, X = g ``fetch``/U₁₀², X₀ = 2.2·10⁴."""
    if not (math.isfinite(fetch) and fetch > 0.0):
        raise ValueError(f"fetch must be finite and > 0 m, got {fetch}")
    x = G * fetch / u10**2
    return 0.84 * math.tanh((x / 2.2e4) ** 0.4) ** -0.75


def _jonswap(omega, omega_p: float, alpha: float, gamma: float):
    """JONSWAP S(ω) [m² s] on ``omega`` [rad/s] (any shape, > 0)."""
    sigma = np.where(omega <= omega_p, 0.07, 0.09)
    r = np.exp(-((omega - omega_p) ** 2) / (2.0 * sigma**2 * omega_p**2))
    return alpha * G**2 * omega**-5.0 * np.exp(-1.25 * (omega_p / omega) ** 4) * gamma**r


def _smoothstep(x):
    x = np.clip(x, 0.0, 1.0)
    return x * x * (3.0 - 2.0 * x)


@dataclass(frozen=True)
class SeaState:
    """The sea's parameters; checked on construction (plain ``ValueError``).

    Attributes
    ----------
    wind_speed : float [m/s], 0–60, at 12.5 m (Cox & Munk's anemometer height).
    wind_toward : float [rad], where the wind blows TOWARD, from world +x toward +z.
    spectrum : str, one of :data:`SPECTRA`.
    omega_c : float, inverse wave age U₁₀/c_p, 0.84 (fully developed) to 5 (young sea).
    fetch : float or None [m], > 0; when given, Ω_c follows from it (Elfouhaily's relation,
        Hasselmann's for ``jonswap``) and ``omega_c`` is ignored.
    depth : float [m], > 0 (inf: deep water).
    jonswap_gamma : float, ≥ 1, peak enhancement of the ``jonswap`` wind sea.
    swell_height : float [m], ≥ 0, significant height 4√m₀ of the swell (0: none).
    swell_period : float [s], > 0, peak period.
    swell_toward : float [rad], where the swell travels, from +x toward +z.
    swell_spread : float, > 0, s of the cos^2s spreading (20 ≈ 9° r.m.s.).
    """

    wind_speed: float
    wind_toward: float = 0.0
    spectrum: str = "elfouhaily"
    omega_c: float = 0.84
    fetch: float | None = None
    depth: float = math.inf
    jonswap_gamma: float = 3.3
    swell_height: float = 0.0
    swell_period: float = 10.0
    swell_toward: float = 0.0
    swell_spread: float = 20.0

    def __post_init__(self):
        finite = math.isfinite
        checks = (
            (finite(self.wind_speed) and 0.0 <= self.wind_speed <= 60.0,
             f"wind speed must be in [0, 60] m/s, got {self.wind_speed}"),
            (self.spectrum in SPECTRA, f"spectrum must be one of {', '.join(SPECTRA)}, got {self.spectrum!r}"),
            (self.fetch is not None or 0.84 <= self.omega_c <= 5.0,
             f"inverse wave age must be in [0.84, 5], got {self.omega_c}"),
            (self.fetch is None or (finite(self.fetch) and self.fetch > 0.0),
             f"fetch must be finite and > 0 m, got {self.fetch}"),
            (self.depth > 0.0, f"depth must be > 0 m, got {self.depth}"),
            (finite(self.jonswap_gamma) and self.jonswap_gamma >= 1.0,
             f"JONSWAP peak enhancement must be >= 1, got {self.jonswap_gamma}"),
            (finite(self.wind_toward) and finite(self.swell_toward), "directions must be finite angles in radians"),
            (finite(self.swell_spread) and self.swell_spread > 0.0,
             f"swell spreading exponent must be > 0, got {self.swell_spread}"),
            (finite(self.swell_period) and self.swell_period > 0.0,
             f"swell period must be > 0 s, got {self.swell_period}"),
            (finite(self.swell_height) and self.swell_height >= 0.0,
             f"swell height must be >= 0 m, got {self.swell_height}"),
        )
        for ok, message in checks:
            if not ok:
                raise ValueError(message)
        if self.swell_height > 0.0:
            wavelength = 2.0 * math.pi / wavenumber(2.0 * math.pi / self.swell_period, self.depth)
            if self.swell_height > wavelength / 7.0:
                raise ValueError(f"swell too steep: height {self.swell_height:g} m exceeds 1/7 of its wavelength "
                                 f"{wavelength:.3g} m (period {self.swell_period:g} s)")
            if self.swell_height > 0.78 * self.depth:
                raise ValueError(f"swell breaks: height {self.swell_height:g} m exceeds 0.78 x depth {self.depth:g} m")


class Spectrum:
    """The calibrated directional spectrum of a :class:`SeaState` (see the module docstring).

    Attributes
    ----------
    state : SeaState
    u10, u19_5 : float [m/s], the wind at 10 m and 19.5 m.
    friction_velocity : float [m/s], u* of the pinned Charnock profile.
    omega_c : float, the wind sea's inverse wave age U₁₀/c_p as used (from the fetch if given).
    raw_slope_variance : (float, float), (σu², σc²) of the uncalibrated wind sea up to K_MAX.
    gain_long, gain_mid, gain_short : (float, float), the calibration gains (a_L, a_M, a_H) per axis (u, c).
    k_split : float [rad/m], k_s, where the long band hands over to the middle one.
    """

    def __init__(self, state: SeaState):
        self.state = state
        u = state.wind_speed
        self.u10 = wind_at_height(u, 12.5, 10.0)
        self.u19_5 = wind_at_height(u, 12.5, 19.5)
        self.friction_velocity = friction_velocity(self.u10, 10.0)
        self._has_wind = u >= _U_MIN
        if self._has_wind:
            self._setup_wind()
        else:
            self.omega_c, self._kp = state.omega_c, math.inf
        if state.swell_height > 0.0:
            self._setup_swell()
        # Below these L_PM (and the swell's) exp(−5/4 (k_p/k)²) factors leave nothing.
        self._k_low = min(0.05 * self._kp, 0.3 * getattr(self, "_kp_swell", math.inf), K_MAX)
        self._calibrate()

    # -- set-up ---------------------------------------------------------------------------------------
    def _setup_wind(self):
        st, d = self.state, self.state.depth
        if st.spectrum == "elfouhaily":
            self.omega_c = st.omega_c if st.fetch is None else elfouhaily_omega_c(st.fetch, self.u10)
            if self.omega_c > 5.0:
                raise ValueError(f"fetch {st.fetch:g} m too short for the Elfouhaily spectrum at U10 = "
                                 f"{self.u10:.3g} m/s: inverse wave age {self.omega_c:.3g} > 5")
            # The wind sets the peak frequency (TMA, Bouws et al. 1985): deep-water k_p = g Ω_c²/U₁₀², and in
            # depth d the wavenumber of the same frequency.
            kp_deep = G * self.omega_c**2 / self.u10**2
            self._kp = kp_deep if math.isinf(d) else wavenumber(float(dispersion(kp_deep)), d)
            self._cp = float(phase_speed(self._kp, d))
        else:
            if st.spectrum == "pierson_moskowitz":
                self._alpha, self._gamma = 8.1e-3, 1.0
                self._omega_p = (4.0 * 0.74 / 5.0) ** 0.25 * G / self.u19_5
            else:
                # X̃ from the fetch, or the X̃ whose Hasselmann peak has U10/c_p = omega_c (deep water); at most the
                # fully developed sea's (Ω_c = 0.84, X̃ = 2.1e4), beyond which the fetch laws do not hold.
                x_full = (22.0 / 0.84) ** (1.0 / 0.33)
                x = (22.0 / st.omega_c) ** (1.0 / 0.33) if st.fetch is None else min(G * st.fetch / self.u10**2, x_full)
                self._alpha, self._gamma = 0.076 * x**-0.22, st.jonswap_gamma
                self._omega_p = 22.0 * G / self.u10 * x**-0.33
            self._kp = wavenumber(self._omega_p, d)
            self._cp = float(phase_speed(self._kp, d))
            self.omega_c = self.u10 / self._cp

    def _setup_swell(self):
        st = self.state
        self._omega_p_swell = 2.0 * math.pi / st.swell_period
        self._kp_swell = wavenumber(self._omega_p_swell, st.depth)
        self._swell_scale = 1.0
        lk, w = self._grid(0.3 * self._kp_swell, K_MAX)
        m0 = np.sum(w * self._swell_curvature(np.exp(lk)) * np.exp(-2.0 * lk))
        self._swell_scale = (st.swell_height / 4.0) ** 2 / m0
        s = st.swell_spread
        self._swell_norm = math.exp(gammaln(s + 1.0) - gammaln(s + 0.5)) / math.sqrt(math.pi)
        self._swell_cos2 = s / (s + 1.0)  # <cos 2φ> of cos^2s on the half-plane

    def _calibrate(self):
        self.gain_long = self.gain_mid = self.gain_short = (1.0, 1.0)
        self.k_split = min(3.0 * self._kp, 50.0) if self._has_wind else 50.0
        if not self._has_wind:
            self.raw_slope_variance = (0.0, 0.0)
            return
        # A composite grid with a node at K_RESOLVED, so that the cap is met by slope_variance(0, K_RESOLVED) too.
        lk_lo, w_lo = self._grid(self._k_low, K_RESOLVED)
        lk_hi, w_hi = self._grid(K_RESOLVED, K_MAX)
        k, w = np.exp(np.concatenate([lk_lo, lk_hi])), np.concatenate([w_lo, w_hi])
        below = np.arange(len(k)) < len(lk_lo)
        b, delta = self._wind_raw(k)
        w_l, w_m, w_h = self._band_weights(k)
        targets = cox_munk_slope_variance(self.state.wind_speed)
        gains = []
        for sign, target in zip((1.0, -1.0), targets, strict=True):
            x = w * b * (1.0 + sign * delta / 2.0) / 2.0
            low, mid = np.sum(x * w_l), np.sum(x * w_m * below)
            mid_above, high = np.sum(x * w_m * ~below), np.sum(x * w_h)
            cap = RESOLVED_CAP * target
            a_l = a_m = 1.0
            if low + mid > cap:
                if low + MIN_MID_GAIN * mid <= cap:
                    a_m = (cap - low) / mid
                else:
                    a_l = cap / (low + MIN_MID_GAIN * mid)
                    a_m = MIN_MID_GAIN * a_l
            a_h = (target - a_l * low - a_m * (mid + mid_above)) / high
            gains.append((float(a_l), float(a_m), float(a_h), float(np.sum(x))))
        (lu, mu, hu, ru), (lc, mc, hc, rc) = gains
        self.raw_slope_variance = (ru, rc)
        self.gain_long, self.gain_mid, self.gain_short = (lu, lc), (mu, mc), (hu, hc)
        u, c = self._wind_axes(k, clip=False)
        if np.any(u > 3.0 * c) or np.any(c > 3.0 * u):
            self._refit_short(k, w, targets)

    def _refit_short(self, k, w, targets):
        """Re-solve a_H per axis when the two axes' ratio had to be clipped to [1/3, 3] (|Δ| ≤ 1).

        Below U ≈ 1.1 m/s Cox–Munk's crosswind slopes exceed 3× the upwind ones in the short band, which no
        downwind-travelling (1 + Δ cos 2φ) spreading can hold: there the crosswind total stays short of Cox–Munk.
        """
        for _ in range(4):
            for axis in (0, 1):
                def excess(a, axis=axis):
                    gains = list(self.gain_short)
                    gains[axis] = a
                    self.gain_short = tuple(gains)
                    return float(np.sum(w * self._wind_axes(k)[axis])) - targets[axis]

                start = self.gain_short[axis]
                hi = max(2.0 * start, 1.0)
                while excess(hi) < 0.0 and hi < 1e4:
                    hi *= 4.0
                ok = excess(0.0) < 0.0 < excess(hi)
                excess(brentq(excess, 0.0, hi, xtol=1e-12, rtol=1e-10) if ok else start)

    # -- the pieces -----------------------------------------------------------------------------------
    @staticmethod
    def _grid(k_lo: float, k_hi: float, n: int = _N_QUAD):
        """Log-spaced nodes ln k and trapezoid weights in ln k on [k_lo, k_hi]."""
        lk = np.linspace(math.log(k_lo), math.log(k_hi), n)
        w = np.full(n, (lk[-1] - lk[0]) / (n - 1))
        w[[0, -1]] *= 0.5
        return lk, w

    def _band_weights(self, k):
        s1 = _smoothstep(np.log(k / self.k_split) / math.log(2.0))
        s2 = _smoothstep(np.log(k / K_RESOLVED) / math.log(1.5))
        return 1.0 - s1, s1 - s2, s2

    def _wind_raw(self, k):
        """Raw wind-sea curvature B(k) = k³S(k) and spreading Δ(k) on ``k`` [rad/m] > 0 (any shape)."""
        st, d = self.state, self.state.depth
        c = phase_speed(k, d)
        us, cp = self.friction_velocity, self._cp
        delta = np.tanh(math.log(2.0) / 4.0 + 4.0 * (c / cp) ** 2.5 + 0.13 * us / C_M * (C_M / c) ** 2.5)
        if st.spectrum == "elfouhaily":
            oc, kp = self.omega_c, self._kp
            omega = self.u10 / cp
            gamma = 1.7 if oc < 1.0 else 1.7 + 6.0 * math.log10(oc)
            sigma = 0.08 * (1.0 + 4.0 * oc**-3)
            root = np.sqrt(k / kp)
            lj = np.exp(-1.25 * (kp / k) ** 2) * gamma ** np.exp(-((root - 1.0) ** 2) / (2.0 * sigma**2))
            b_l = 0.5 * 6e-3 * math.sqrt(omega) * cp / c * lj * np.exp(-omega / math.sqrt(10.0) * (root - 1.0))
            ratio = us / C_M
            alpha_m = max(0.0, 0.01 * (1.0 + (math.log(ratio) if ratio < 1.0 else 3.0 * math.log(ratio))))
            b_h = 0.5 * alpha_m * C_M / c * lj * np.exp(-0.25 * (k / K_M - 1.0) ** 2)
            b = b_l + b_h
        else:
            omega = dispersion(k, d)
            b = _jonswap(omega, self._omega_p, self._alpha, self._gamma) * omega**5 / (2.0 * G**2)
        return b, delta

    def _swell_curvature(self, k):
        omega = dispersion(k, self.state.depth)
        s = _jonswap(omega, self._omega_p_swell, 1.0, SWELL_GAMMA) * omega**5 / (2.0 * G**2)
        return self._swell_scale * s * np.exp(-((omega / (3.0 * self._omega_p_swell)) ** 8))

    def _wind_axes(self, k, clip: bool = True):
        """Calibrated slope densities per ln k (along, across the wind) of the wind sea on ``k`` > 0.

        Each at most 3× the other (``clip``), the range a (1 + Δ cos 2φ) spreading with |Δ| ≤ 1 can hold.
        """
        if not self._has_wind:
            return np.zeros_like(k), np.zeros_like(k)
        b, delta = self._wind_raw(k)
        w_l, w_m, w_h = self._band_weights(k)
        gu = self.gain_long[0] * w_l + self.gain_mid[0] * w_m + self.gain_short[0] * w_h
        gc = self.gain_long[1] * w_l + self.gain_mid[1] * w_m + self.gain_short[1] * w_h
        u, c = gu * b * (1.0 + delta / 2.0) / 2.0, gc * b * (1.0 - delta / 2.0) / 2.0
        if clip:
            u, c = np.minimum(u, 3.0 * c), np.minimum(c, 3.0 * u)
        return u, c

    def _inside(self, k):
        return (k >= self._k_low) & (k <= K_MAX)

    # -- public ---------------------------------------------------------------------------------------
    def curvature(self, k, calibrated: bool = True, swell: bool = True):
        """Omnidirectional curvature spectrum B(k) = k³ S(k) [rad²] on ``k`` [rad/m] (any shape); 0 outside.

        ``calibrated=False`` gives the wind sea as published; ``swell=False`` leaves the swell out.
        """
        k = np.asarray(k, dtype=float)
        out = np.zeros_like(k)
        inside = self._inside(k)
        ki = k[inside]
        if self._has_wind:
            if calibrated:
                u, c = self._wind_axes(ki)
                out[inside] = u + c
            else:
                out[inside] = self._wind_raw(ki)[0]
        if swell and self.state.swell_height > 0.0:
            out[inside] += self._swell_curvature(ki)
        return out

    def omnidirectional(self, k):
        """Omnidirectional elevation spectrum S(k) = ∫Ψ k dφ [m³] on ``k`` [rad/m] (any shape); 0 outside."""
        k = np.asarray(k, dtype=float)
        safe = np.where(self._inside(k), k, 1.0)
        return np.where(self._inside(k), self.curvature(safe) / safe**3, 0.0)

    def density(self, kx, kz):
        """Directional wavenumber spectrum Ψ(k_x, k_z) [m⁴], one-sided (downwind), plus the swell.

        Parameters
        ----------
        kx, kz : array_like [rad/m], broadcastable, world wavenumbers along +x and +z.

        Returns
        -------
        psi : ndarray, the broadcast shape, ≥ 0 and finite; 0 at k = 0, upwind and above K_MAX.
        """
        kx, kz = np.broadcast_arrays(np.asarray(kx, dtype=float), np.asarray(kz, dtype=float))
        k = np.hypot(kx, kz)
        inside = self._inside(k)
        ki, theta = k[inside], np.arctan2(kz[inside], kx[inside])
        psi = np.zeros(k.shape)
        if self._has_wind:
            u, c = self._wind_axes(ki)
            b = u + c
            delta = np.clip(2.0 * (u - c) / np.where(b > 0.0, b, 1.0), -1.0, 1.0)
            phi = theta - self.state.wind_toward
            spread = np.where(np.cos(phi) > 0.0, (1.0 + delta * np.cos(2.0 * phi)) / math.pi, 0.0)
            psi[inside] = b * spread / ki**4
        if self.state.swell_height > 0.0:
            cphi = np.cos(theta - self.state.swell_toward)
            spread = np.where(cphi > 0.0, self._swell_norm * np.maximum(cphi, 0.0) ** (2.0 * self.state.swell_spread),
                              0.0)
            psi[inside] += self._swell_curvature(ki) * spread / ki**4
        return psi

    def omega(self, k):
        """Angular frequency ω [rad/s] of ``k`` [rad/m] (any shape) in this sea's depth."""
        return dispersion(k, self.state.depth)

    def _integrate(self, k_min: float, k_max: float):
        """(σu², σc², m₀) of the waves with k_min ≤ k < k_max; axes relative to the wind."""
        lo, hi = max(k_min, self._k_low), min(k_max, K_MAX)
        if not lo < hi:
            return 0.0, 0.0, 0.0
        lk, w = self._grid(lo, hi)
        k = np.exp(lk)
        u, c = self._wind_axes(k)
        su, sc = np.sum(w * u), np.sum(w * c)
        m0 = np.sum(w * (u + c) / k**2)
        if self.state.swell_height > 0.0:
            bs = w * self._swell_curvature(k)
            tilt = self._swell_cos2 * math.cos(2.0 * (self.state.swell_toward - self.state.wind_toward))
            total = np.sum(bs)
            su, sc = su + total * (1.0 + tilt) / 2.0, sc + total * (1.0 - tilt) / 2.0
            m0 += np.sum(bs / k**2)
        return float(su), float(sc), float(m0)

    def slope_variance(self, k_min: float = 0.0, k_max: float = math.inf) -> tuple[float, float]:
        """(σu², σc²): mean-square slopes along and across the wind of the waves with ``k_min`` ≤ |k| < ``k_max``.

        ∫∫ k² cos²φ Ψ dk and ∫∫ k² sin²φ Ψ dk over that annulus [rad/m], φ from the wind; swell included.
        Log-spaced radial quadrature (4096 nodes) with the angular integrals in closed form.
        """
        if not (k_min >= 0.0 and k_max >= k_min):
            raise ValueError(f"need 0 <= k_min <= k_max, got {k_min}, {k_max}")
        su, sc, _ = self._integrate(k_min, k_max)
        return su, sc

    def total_slope_variance(self) -> tuple[float, float]:
        """(σu², σc²) of the whole spectrum (up to :data:`K_MAX`): Cox–Munk's for the wind sea, plus the swell's."""
        return self.slope_variance(0.0, K_MAX)

    def unresolved_slope_variance(self, k_max: float) -> tuple[float, float]:
        """(σu², σc²) of the waves with |k| ≥ ``k_max`` [rad/m]: the renderer's microfacet share, ≥ 0."""
        return self.slope_variance(k_max, math.inf)

    @property
    def m0(self) -> float:
        """Variance of the height m₀ = ∫∫Ψ dk [m²]."""
        return self._integrate(0.0, K_MAX)[2]

    @property
    def hs(self) -> float:
        """Significant wave height 4√m₀ [m]."""
        return 4.0 * math.sqrt(self.m0)

    @property
    def peak_wavenumber(self) -> float:
        """Peak wavenumber k_p [rad/m] of the wind sea's model; the swell's without wind.

        Elfouhaily: g Ω_c²/U₁₀² in deep water (S(k) itself peaks at 0.98 k_p); JONSWAP, PM: k of ω_p.
        """
        return self._kp if self._has_wind else getattr(self, "_kp_swell", math.nan)

    @property
    def peak_period(self) -> float:
        """Peak period Tp = 2π/ω_p [s] of the wind sea's omnidirectional frequency spectrum S(ω) = S(k)/c_g.

        The swell's when there is no wind sea; nan for a flat sea.
        """
        if not self._has_wind:
            return self.state.swell_period if self.state.swell_height > 0.0 else math.nan
        lk, _ = self._grid(0.2 * self._kp, 20.0 * self._kp, 8192)
        k = np.exp(lk)
        u, c = self._wind_axes(k)
        s_omega = (u + c) / k**3 / group_speed(k, self.state.depth)
        i = int(np.clip(np.argmax(s_omega), 1, len(k) - 2))
        y0, y1, y2 = np.log(s_omega[i - 1 : i + 2])
        step = lk[1] - lk[0]
        lk_peak = lk[i] + 0.5 * step * (y0 - y2) / (y0 - 2.0 * y1 + y2)  # parabola through the maximum
        return 2.0 * math.pi / float(dispersion(math.exp(lk_peak), self.state.depth))


__all__ = ["G", "K_M", "K_MAX", "SeaState", "Spectrum", "cox_munk_slope_variance", "dispersion", "wind_at_height"]
