"""The film: view transforms from linear radiance to a display, and automatic exposure.

Radiance [kW m⁻² sr⁻¹] becomes display-linear scene values by the scale
π · 2^EV (a white Lambert surface under 1 kW m⁻² is 1.0; see
:func:`oceanboat.rendering.outputs.display_rgb`). A *view* then maps those unbounded
values to the display's [0, 1]:

* ``standard`` — the first wave's curve: linear up to 0.8, then a soft
  exponential knee to 1 (:func:`oceanboat.rendering.outputs.display_rgb`), then sRGB.
  Bright saturated colours clip channel by channel toward yellow-white.
* ``agx`` — AgX (Troy Sobotka, https://github.com/sobotka/AgX, 2022), in the
  form Blender 4 ships as its default view (Eary Chow's ``AgX_LUT_Gen``,
  ``AgXBasesRGB.py``): the colour is moved into a slightly desaturated
  ("inset") Rec. 2020-based space, each channel is encoded as log2 over
  16.5 stops around middle grey 0.18 (−10 to +6.5 EV), passed through a
  sigmoid, raised to 2.4 and moved back with the "outset" matrix. Because the
  channels go through the same smooth curve in a space whose primaries are
  pulled toward white, bright colours desaturate gracefully instead of
  clipping: hues are kept (an orange sunset stays orange) and no channel
  reaches 1 below the shoulder.

The sigmoid is the one of ``AgXBasesRGB.py``: through the pivot
(x_p, y_p) = (10 / 16.5, 0.18^(1/2.4)) with slope 2.4, and limbs
s(x − x_p) / (1 + (s |x − x_p| / L)^1.5)^(1/1.5) whose scales L (toe and
shoulder) are set so that the curve meets (0, 0) and (1, 1).

Automatic exposure (:func:`auto_exposure`) puts the log-average luminance of
the picture at middle grey: EV = log2(0.18 / L̄), L̄ = exp(mean log(δ + Y))
(Reinhard, Stark, Shirley & Ferwerda, "Photographic tone reproduction for
digital images", SIGGRAPH 2002, eq. 1, key a = 0.18).
"""

from __future__ import annotations

import math

import numpy as np

from oceanboat.rendering.memory import release_rows, row_chunks

#: View transforms by name (``render.view``).
VIEWS = ("standard", "agx")
#: Middle grey of the display-linear scale.
MIDDLE_GREY = 0.18
#: AgX's log2 range around middle grey [EV].
AGX_MIN_EV = math.log2(MIDDLE_GREY) - 10.0
AGX_MAX_EV = math.log2(MIDDLE_GREY) + 6.5
#: Slope of the sigmoid at the pivot and the power of its limbs (AgXBasesRGB.py).
AGX_SLOPE = 2.4
AGX_POWER = 1.5
#: Linear Rec. 709 → Blender's AgX working space (Rec. 2020 primaries, inset),
#: one matrix; rows apply to (R, G, B) column vectors.
AGX_INSET = np.array([
    [0.54490813676363087, 0.37377945959812267, 0.081384976686407536],
    [0.14044005884001287, 0.75410959864013760, 0.10543358536857773],
    [0.088827411851915369, 0.17887712465043811, 0.73224999956948383],
])
#: Blender's AgX outset (restoring purity), back to linear Rec. 709.
AGX_OUTSET = np.array([
    [1.9645509602733326, -0.85585845117807514, -0.10886710826831608],
    [-0.29932243390911084, 1.3264510741502357, -0.027084020983874826],
    [-0.16436833806080403, -0.23822464068860595, 1.4026653471432719],
])
#: Rec. 709 luminance weights.
LUMINANCE = np.array([0.2126, 0.7152, 0.0722])


def _limb_scale(run: float, rise: float) -> float:
    """Scale L of a limb that rises ``rise`` over ``run`` from the pivot (slope AGX_SLOPE)."""
    u = AGX_SLOPE * run
    return u / ((u / rise) ** AGX_POWER - 1.0) ** (1.0 / AGX_POWER)


_X_PIVOT = (math.log2(MIDDLE_GREY) - AGX_MIN_EV) / (AGX_MAX_EV - AGX_MIN_EV)  # 10 / 16.5
_Y_PIVOT = MIDDLE_GREY ** (1.0 / 2.4)
_TOE = _limb_scale(_X_PIVOT, _Y_PIVOT)
_SHOULDER = _limb_scale(1.0 - _X_PIVOT, 1.0 - _Y_PIVOT)


def _working_type(values: np.ndarray) -> type:
    """The float type the view computes in: float32 for float32 input (a rendered picture), else float64."""
    return np.float32 if values.dtype == np.float32 else np.float64


def agx_sigmoid(x: np.ndarray) -> np.ndarray:
    """AgX's curve on log-encoded values x ∈ [0, 1] → [0, 1] (f(0) = 0, f(1) = 1).

    In float32 for float32 ``x``, else in float64. The limbs' powers are taken as
    t^1.5 = t·√t and u^(1/1.5) = ∛(u²), the same function at a fraction of np.power's cost.
    """
    x = np.asarray(x)
    f = _working_type(x)
    d = x.astype(f)  # a copy, changed in place below
    d -= f(_X_PIVOT)
    d *= f(AGX_SLOPE)
    t = d / np.where(d < 0.0, f(_TOE), f(_SHOULDER))
    np.abs(t, out=t)
    t *= np.sqrt(t)
    t += f(1.0)
    np.square(t, out=t)
    np.cbrt(t, out=t)
    d /= t
    d += f(_Y_PIVOT)
    return d


def agx(display_linear: np.ndarray) -> np.ndarray:
    """AgX: display-linear scene values (…, 3), unbounded → linear display RGB in [0, 1].

    In float32 for float32 input (what :func:`view_transform` passes: a PNG's 8 bits
    are far coarser than float32's rounding), else in float64.
    """
    display_linear = np.asarray(display_linear)
    f = _working_type(display_linear)
    c = np.maximum(display_linear.astype(f, copy=False), f(2e-10)) @ AGX_INSET.T.astype(f)
    np.maximum(c, f(1e-10), out=c)
    np.log2(c, out=c)
    c -= f(AGX_MIN_EV)
    c *= f(1.0 / (AGX_MAX_EV - AGX_MIN_EV))
    np.clip(c, f(0.0), f(1.0), out=c)
    y = agx_sigmoid(c)
    np.maximum(y, f(0.0), out=y)  # f(0) rounds to about ±10⁻⁸ in float32: no power of a negative
    np.power(y, f(2.4), out=y)
    y = y @ AGX_OUTSET.T.astype(f)
    return np.clip(y, f(0.0), f(1.0), out=y)


def scene_linear(radiance: np.ndarray, exposure: float = 0.0, dtype: type = np.float64) -> np.ndarray:
    """Radiance → display-linear scene values π · 2^EV · L (as ``dtype``), NaN/Inf scrubbed, ≥ 0."""
    x = np.nan_to_num(np.asarray(radiance, dtype=dtype), nan=0.0, posinf=1e6, neginf=0.0)
    x = np.maximum(x, dtype(0.0))
    x *= dtype(math.pi * 2.0 ** exposure)
    return x


def auto_exposure(radiance: np.ndarray, key: float = MIDDLE_GREY) -> float:
    """EV that puts the log-average luminance of ``radiance`` (H×W×3) at ``key``.

    Reinhard et al. (2002): L̄ = exp(mean(log(δ + Y))), δ = 10⁻⁶; EV =
    log2(key / L̄), clipped to ±20 (δ keeps a black picture at +17.5).
    """
    radiance = np.asarray(radiance)
    if radiance.ndim == 3 and radiance.size:  # in chunks of rows: no picture-sized temporaries
        total = 0.0
        for rows in row_chunks(*radiance.shape[:2]):
            y = scene_linear(radiance[rows][..., :3]) @ LUMINANCE
            total += float(np.sum(np.log(1e-6 + y), dtype=np.float64))
            release_rows(radiance, rows)
        mean_log = total / (radiance.shape[0] * radiance.shape[1])
    else:
        y = scene_linear(radiance[..., :3]) @ LUMINANCE
        mean_log = float(np.mean(np.log(1e-6 + y))) if y.size else 0.0
    return float(np.clip(math.log2(key) - mean_log / math.log(2.0), -20.0, 20.0))


def exposure_of(radiance: np.ndarray, exposure: float, auto: bool) -> float:
    """The EV a picture is shown at: ``exposure``, plus the automatic one if ``auto``."""
    return exposure + (auto_exposure(radiance) if auto else 0.0)


#: Display value above which the standard view compresses highlights instead of clipping them.
KNEE = 0.8


def display_rgb(radiance: np.ndarray, exposure: float = 0.0) -> np.ndarray:
    """Linear radiance (kW m⁻² sr⁻¹) → display-referred linear RGB in [0, 1] (float32): the standard view.

    The scale is π · 2^exposure, so a white Lambert surface under 1 kW m⁻²
    shows as 1.0; highlights are compressed smoothly above :data:`KNEE`
    rather than clipped, so the sun's glitter keeps its shape.
    """
    x = np.nan_to_num(np.asarray(radiance, dtype=np.float32), nan=0.0, posinf=1e6, neginf=0.0)
    x = np.maximum(x, 0.0) * np.float32(np.pi * 2.0 ** exposure)
    over = x > KNEE
    if over.any():
        x[over] = KNEE + (1.0 - KNEE) * (1.0 - np.exp(-(x[over] - KNEE) / (1.0 - KNEE)))
    return x


def view_transform(radiance: np.ndarray, exposure: float = 0.0,
                   view: str = "standard") -> np.ndarray:
    """Radiance (…, 3) → linear display RGB in [0, 1] through ``view`` (:data:`VIEWS`)."""
    if view == "standard":
        return display_rgb(radiance, exposure)
    if view == "agx":
        return agx(scene_linear(radiance, exposure, np.float32))
    raise ValueError(f"view must be one of {', '.join(VIEWS)}, not {view!r}")
