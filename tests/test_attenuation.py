"""The original's attenuation coefficient: Beer–Lambert absorption inside transparent materials.

A slab of thickness d (a ``cube``) between an orthographic camera and a white
area emitter transmits exp(−a·d) of the sky when its material has ``attenuation``
a: measured as the mean pixel of the slab render over that of the same render
without absorption, for two values of a·d, under ``whitted``, under ``volpath``
with the interior medium that oceanboat gives the shape for ``path``
(:func:`oceanboat.rendering.mitsuba_scene.absorbing_medium`), and under ``hazy_path``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from oceanboat.rendering import mitsuba_scene as ms
from oceanboat.scene.errors import ParameterError
from oceanboat.scene.model import apply_overrides, default_scene

#: Slab thickness [m] and the two optical depths a·d tested.
THICKNESS = 0.25
OPTICAL_DEPTHS = (0.3, 1.5)
#: ``whitted`` and ``hazy_path`` apply exp(−a·t) exactly; t is short of d by the offset of
#: the ray spawned at the entry (≈ 1.5e-4 m here: 1.8e-4 relative at a·d = 0.3, measured).
EXACT_RTOL = 1e-3
#: ``volpath`` absorbs by sampling free-flight distances: each sample survives with
#: probability exp(−a·d), so the ratio is binomial; 24×24 px × 32 spp = 18 432 samples
#: give a relative σ of 1.0 % at a·d = 1.5 (4 σ here) and 0.4 % at 0.3.
SAMPLED_RTOL = 0.04
#: A Fresnel slab (ior 1.5) also reflects back and forth inside: the second pass
#: (F² ≈ 0.2 %, over 3d) shifts the ratio by less than this.
FRESNEL_RTOL = 0.005

CLEAR = {"kd": 0.0, "ks": 0.0, "ka": 0.0, "kr": 0.0, "kt": 1.0, "ior": 1.0}
GLASS = {"kd": 0.0, "ks": 0.0, "ka": 0.0, "fresnel": True, "ior": 1.5}


def _slab_scene(mi, integrator: str, material: dict, attenuation: float) -> dict:
    t = mi.ScalarTransform4f()
    bsdf = {"type": "whitted_material", **material, "attenuation": attenuation}
    slab = {"type": "cube", "to_world": t.scale([3.0, 3.0, THICKNESS / 2]), "bsdf": bsdf}
    if attenuation > 0.0 and integrator != "whitted":
        slab["interior"] = ms.absorbing_medium(attenuation)
    return {
        "type": "scene",
        "integrator": {"type": integrator, "max_depth": 8},
        "sensor": {"type": "orthographic",
                   "to_world": t.look_at(origin=[0, 0, -5], target=[0, 0, 0], up=[0, 1, 0]),
                   "film": {"type": "hdrfilm", "width": 24, "height": 24,
                            "rfilter": {"type": "box"}},
                   "sampler": {"type": "independent", "sample_count": 32}},
        # A white emitter behind the slab, facing it; nothing else (no sky that the
        # slab's reflection would see).
        "light": {"type": "rectangle",
                  "to_world": t.translate([0, 0, 2]).rotate([0, 1, 0], 180).scale(6.0),
                  "emitter": {"type": "area", "radiance": {"type": "rgb", "value": [1.0, 1.0, 1.0]}}},
        "slab": slab,
    }


def _mean(mi, integrator, material, attenuation):
    scene = mi.load_dict(_slab_scene(mi, integrator, material, attenuation))
    return float(np.array(mi.render(scene, seed=3)).mean())


@pytest.mark.parametrize("integrator", ["whitted", "volpath", "hazy_path"])
def test_a_clear_slab_transmits_exp_minus_a_d(mi, integrator):
    clear = _mean(mi, integrator, CLEAR, 0.0)
    assert clear == pytest.approx(1.0, rel=1e-5)
    rtol = SAMPLED_RTOL if integrator == "volpath" else EXACT_RTOL
    for optical_depth in OPTICAL_DEPTHS:
        ratio = _mean(mi, integrator, CLEAR, optical_depth / THICKNESS) / clear
        assert ratio == pytest.approx(math.exp(-optical_depth), rel=rtol), optical_depth


@pytest.mark.parametrize("integrator", ["whitted", "volpath", "hazy_path"])
def test_a_fresnel_glass_slab_transmits_exp_minus_a_d_of_its_clear_self(mi, integrator):
    clear = _mean(mi, integrator, GLASS, 0.0)
    assert clear == pytest.approx((1 - 0.04) ** 2, rel=0.01)  # two surfaces, F = 4 %
    rtol = SAMPLED_RTOL if integrator == "volpath" else FRESNEL_RTOL
    for optical_depth in OPTICAL_DEPTHS:
        ratio = _mean(mi, integrator, GLASS, optical_depth / THICKNESS) / clear
        assert ratio == pytest.approx(math.exp(-optical_depth), rel=rtol), optical_depth


def test_shadow_rays_through_an_absorbing_slab(mi):
    """Whitted's shadow ray through a kt = 1 slab of optical depth a·d carries exp(−a·d)."""
    import drjit as dr

    from oceanboat.plugins.whitted import WhittedIntegrator

    integrator = WhittedIntegrator(mi.Properties())
    t = mi.ScalarTransform4f()
    for optical_depth in (0.0, *OPTICAL_DEPTHS):
        scene = mi.load_dict({"type": "scene", "slab": {
            "type": "cube", "to_world": t.scale([3.0, 3.0, THICKNESS / 2]),
            "bsdf": {"type": "whitted_material", **CLEAR,
                     "attenuation": optical_depth / THICKNESS}}})
        si = dr.zeros(mi.SurfaceInteraction3f, 1)
        si.p, si.n = mi.Point3f(0.0, 0.0, -1.0), mi.Normal3f(0.0, 0.0, 1.0)
        s, _ = integrator._transmittance(scene, si, mi.Point3f(0.0, 0.0, 1.0), mi.Bool(True))
        assert float(s[0]) == pytest.approx(math.exp(-optical_depth), rel=EXACT_RTOL)


def test_the_seed_materials_take_an_attenuation_and_path_gets_an_absorbing_medium(mi):
    scene = apply_overrides(default_scene(), {
        "boat.model": "seed", "render.integrator": "path", "atmosphere.aerial_perspective": False,
        "boat.material.kd": 0.3, "boat.material.ks": 0.1, "boat.material.kt": 0.5, "boat.material.attenuation": 2.0})
    assert ms.boat_attenuations(scene) == {"hull": 2.0}
    assert ms.boat_bsdfs(scene)["hull"]["attenuation"] == 2.0
    assert ms.integrator_dict(scene, None)["type"] == "volpath"
    assert ms.integrator_dict(apply_overrides(scene, {"boat.material.attenuation": 0.0}),
                              None)["type"] == "path"  # no absorption: stock path as before
    haze = apply_overrides(scene, {"atmosphere.aerial_perspective": True})
    light = ms.lighting(haze, mi)  # hazy_path's shadow roulette follows it
    assert ms.integrator_dict(haze, light)["type"] == "hazy_path"  # absorbs too
    assert ms.integrator_dict(haze, light)["absorbing"]
    whitted = apply_overrides(scene, {"render.integrator": "whitted"})
    assert ms.path_media(whitted) == {}  # whitted reads the BSDF's attribute
    shape = ms.to_mi_mesh(mi, "boat_hull", ms.boat_shapes(scene)["hull"],
                          ms.boat_bsdfs(scene)["hull"], 2.0)
    assert shape.interior_medium() is not None


@pytest.mark.parametrize("value", [-0.1, float("nan"), 1e4, "1"])
def test_bad_attenuation_is_refused(value):
    with pytest.raises(ParameterError, match="boat.sail_material.attenuation"):
        apply_overrides(default_scene(), {"boat.model": "seed",
                                          "boat.sail_material.attenuation": value})


def test_the_export_writes_the_absorbing_medium_and_volpath(mi, tmp_path):
    import xml.etree.ElementTree as ET

    from oceanboat.jobs import export

    scene = apply_overrides(default_scene(), {
        "boat.model": "seed", "water.model": "noise", "atmosphere.aerial_perspective": False,
        "render.width": 24, "render.height": 14, "boat.mast_material.kt": 0.1,
        "boat.mast_material.attenuation": 3.0})
    root = ET.parse(export.export_scene(scene, tmp_path / "ex")).getroot()
    assert root.find("integrator").get("type") == "volpath"
    media = {shape.get("id"): shape.find("medium") for shape in root.iter("shape")}
    assert media["boat_mast"].get("name") == "interior"
    assert float(media["boat_mast"].find("float[@name='sigma_t']").get("value")) == 3.0
    assert media["boat_hull"] is None and media["boat_sail"] is None
