"""The glTF metallic-roughness BRDF that glossy shading will be validated with
(reference/brdf.py): its GGX distribution integrates to one, it is reciprocal, it never
reflects more than it receives; and the Mitsuba BSDF chosen to stand for it
(`principled`) matches it, where roughconductor/roughplastic do not (bench/bsdf_mapping.py)."""

from __future__ import annotations

import numpy as np
import pytest

from rsmgi.reference.brdf import (
    directional_albedo_gltf,
    directional_albedo_mitsuba,
    ggx_d,
    gltf_brdf,
    hemisphere,
    mitsuba_bsdf,
)

BASE = (0.8, 0.5, 0.2)


@pytest.mark.parametrize("roughness", [0.3, 0.6, 1.0])
def test01_the_ggx_distribution_projects_to_unit_area(roughness):
    """∫ D(h) cosθ_h dω_h = 1: the microfacets' projected area is the surface's."""
    theta = (np.arange(4000) + 0.5) * (np.pi / 2) / 4000
    integral = np.sum(ggx_d(np.cos(theta), roughness) * np.cos(theta) * np.sin(theta))
    assert integral * (np.pi / 2 / 4000) * 2 * np.pi == pytest.approx(1.0, abs=2e-3)


@pytest.mark.parametrize("metallic", [0.0, 1.0])
def test02_the_brdf_has_the_specifications_values(metallic):
    """By hand from glTF 2.0 appendix B, α = roughness²: at normal incidence D = 1/(πα²)
    and V = 1/4; in the mirror direction at 30°, h is the normal and V, F follow."""
    rough, a = 0.5, 0.25
    base = np.array(BASE)
    f0 = 0.04 * (1 - metallic) + base * metallic
    z = np.array([0.0, 0.0, 1.0])
    expect = (1 - f0) * (1 - metallic) * base / np.pi + f0 / (4 * np.pi * a * a)
    np.testing.assert_allclose(gltf_brdf(BASE, metallic, rough, z, z), expect, rtol=1e-9)
    c, s_ = np.cos(np.radians(30)), np.sin(np.radians(30))
    wi, wo = np.array([s_, 0, c]), np.array([-s_, 0, c])
    f = f0 + (1 - f0) * (1 - c) ** 5
    v = 0.5 / (2 * c * np.sqrt(c * c * (1 - a * a) + a * a))
    expect = (1 - f) * (1 - metallic) * base / np.pi + f * v / (np.pi * a * a)
    np.testing.assert_allclose(gltf_brdf(BASE, metallic, rough, wi, wo), expect, rtol=1e-9)


def test03_the_brdf_is_reciprocal_and_conserves_energy():
    rng = np.random.default_rng(3)
    dirs = rng.normal(size=(2, 500, 3))
    dirs[..., 2] = np.abs(dirs[..., 2])
    wi, wo = dirs / np.linalg.norm(dirs, axis=-1, keepdims=True)
    for metallic in (0.0, 0.5, 1.0):
        for rough in (0.2, 0.5, 1.0):
            a = gltf_brdf(BASE, metallic, rough, wi, wo)
            np.testing.assert_allclose(a, gltf_brdf(BASE, metallic, rough, wo, wi), rtol=1e-9)
            # A white surface reflects about what arrives at most: glTF's (1 − F(v·h))
            # diffuse mix is not exactly energy-conserving, measured 1.021 at 60° for a
            # smooth white dielectric (and more towards grazing, where this grid's
            # quadrature also fails for sharp lobes, so only up to 60° here).
            for deg in (0, 45, 60):
                albedo = directional_albedo_gltf((1, 1, 1), metallic, rough, np.radians(deg))
                assert (albedo <= 1.03).all(), (metallic, rough, deg, albedo)
    dirs, w = hemisphere()
    assert w.sum() == pytest.approx(2 * np.pi, rel=1e-4)  # the midpoint rule over θ


@pytest.mark.mitsuba
def test04_principled_stands_for_the_gltf_brdf_in_mitsuba():
    pytest.importorskip(
        "mitsuba", reason="needs the reference extra: pip install 'rsmgi[reference]'"
    )
    for rough in (0.3, 0.6, 1.0):
        for deg in (0.0, 60.0):
            t = np.radians(deg)
            g = directional_albedo_gltf(BASE, 1.0, rough, t)
            metal = directional_albedo_mitsuba(mitsuba_bsdf(BASE, 1.0, rough), t) / g
            # Metals: the same Schlick lobe; rough ones lose a little more at grazing.
            assert np.abs(metal - 1).max() < (0.1 if rough == 1.0 else 0.01), (rough, deg, metal)
            g = directional_albedo_gltf(BASE, 0.0, rough, t)
            plastic = directional_albedo_mitsuba(mitsuba_bsdf(BASE, 0.0, rough), t) / g
            split = directional_albedo_mitsuba(mitsuba_bsdf(BASE, 0.0, rough, "split"), t) / g
            # Dielectrics: principled's diffuse (Disney's, with retro-reflection) reflects
            # 3–11% more; roughplastic's, with its internal scattering, 30–70% less once
            # rough (bench/bsdf_mapping.py).
            assert (np.abs(plastic - 1) < 0.11).all(), (rough, deg, plastic)
            if rough >= 0.6:
                assert (split < 0.75).all(), (rough, deg, split)
