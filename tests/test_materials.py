"""oceanboat.boat.materials: the microfacet (stock Mitsuba) form of the Whitted materials."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from oceanboat.boat import materials
from oceanboat.scene.errors import ParameterError
from oceanboat.scene.model import Material, apply_overrides, default_scene

COLOR = (0.7, 0.2, 0.1)


def _sample(mi, bsdf_dict, cos_i: float, n: int = 200_000, seed: int = 3):
    """Weights and sampled types of n samples at incidence cos_i (front side)."""
    import drjit as dr

    bsdf = mi.load_dict(bsdf_dict)
    rng = np.random.default_rng(seed)
    si = dr.zeros(mi.SurfaceInteraction3f, n)
    si.wi = mi.Vector3f(float(np.sqrt(1 - cos_i ** 2)), 0.0, float(cos_i))
    si.sh_frame = mi.Frame3f(mi.Vector3f(0, 0, 1))
    bs, weight = bsdf.sample(mi.BSDFContext(), si, mi.Float(rng.random(n).astype(np.float32)),
                             mi.Point2f(*rng.random((2, n)).astype(np.float32)))
    return np.array(weight), np.array(bs.sampled_type)


def test_phong_to_beckmann():
    assert materials.phong_to_beckmann(0.0) == pytest.approx(1.0)
    assert materials.phong_to_beckmann(60.0) == pytest.approx(1 / np.sqrt(121))


@pytest.mark.parametrize("material", [
    Material(kd=0.5, ks=0.0, kr=0.5),             # Lambert + mirror
    Material(kd=0.5, ks=0.0, kr=0.0, kt=0.5),     # Lambert + thin transmission
    Material(kd=0.0, ks=0.0, kr=0.6, kt=0.4),     # mirror + thin transmission
])
def test_albedo_is_exact_with_mirror_and_transmission(mi, material):
    """E[weight] = kd·C + kr + kt: the blend keeps every lobe's energy.

    Stock ``blendbsdf`` (Mitsuba 3.8–3.9) loses a quarter of a Dirac lobe's
    energy next to a diffuse one; the near-Dirac lobes of the microfacet model
    must not.
    """
    weight, _ = _sample(mi, materials.stock_bsdf_dict(material, color=COLOR), cos_i=0.9)
    expected = material.kd * np.array(COLOR) + material.kr + material.kt
    np.testing.assert_allclose(weight.mean(axis=1), expected, rtol=0.01)


@pytest.mark.parametrize("material", [materials.HULL, materials.SAIL, materials.MAST])
def test_albedo_of_the_boat_materials(mi, material):
    """kd·C + kr exactly, plus the Beckmann lobe's ks·ρ with 0.9 ≤ ρ ≤ 1 (shadowing-masking)."""
    weight, _ = _sample(mi, materials.stock_bsdf_dict(material, color=COLOR), cos_i=0.9)
    exact = material.kd * np.array(COLOR) + material.kr
    glossy = weight.mean(axis=1) - exact
    assert np.all(glossy <= 1.01 * material.ks) and np.all(glossy >= 0.9 * material.ks), glossy


def test_lambert_only_equals_whitted_material(mi):
    """kd-only: the stock BSDF evaluates exactly like whitted_material (both kd·C/π·cos)."""
    import drjit as dr

    material = Material(kd=0.8, ks=0.0, kr=0.0, kt=0.0)
    stock = mi.load_dict(materials.stock_bsdf_dict(material, color=COLOR))
    ours = mi.load_dict(materials.material_bsdf_dict(material, color=COLOR))
    rng = np.random.default_rng(1)
    n = 1000
    si = dr.zeros(mi.SurfaceInteraction3f, n)
    wi = rng.normal(size=(3, n))
    wi[2] = np.abs(wi[2])
    si.wi = mi.Vector3f(*(wi / np.linalg.norm(wi, axis=0)).astype(np.float32))
    si.sh_frame = mi.Frame3f(mi.Vector3f(0, 0, 1))
    wo = rng.normal(size=(3, n))
    wo = mi.Vector3f(*(wo / np.linalg.norm(wo, axis=0)).astype(np.float32))
    ctx = mi.BSDFContext()
    np.testing.assert_allclose(np.array(stock.eval(ctx, si, wo)), np.array(ours.eval(ctx, si, wo)),
                               rtol=1e-5, atol=1e-7)


def test_stock_dict_checks_the_material():
    with pytest.raises(ParameterError) as error:
        materials.stock_bsdf_dict(dataclasses.replace(materials.HULL, kd=0.9, ks=0.5),
                                  color=COLOR, prefix="boat.sail_material")
    assert error.value.parameter == "boat.sail_material.kd"


def test_microfacet_needs_the_path_integrator():
    with pytest.raises(ParameterError) as error:
        apply_overrides(default_scene(), {"render.boat_bsdf": "microfacet"})
    assert error.value.parameter == "render.boat_bsdf"
    assert "render.integrator" in str(error.value)
    scene = apply_overrides(default_scene(), {"render.integrator": "path",
                                              "render.boat_bsdf": "microfacet"})
    assert scene.render.boat_bsdf == "microfacet"
