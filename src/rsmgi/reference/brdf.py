"""The glTF 2.0 metallic-roughness BRDF in numpy (the specification's appendix B: GGX,
height-correlated Smith, Schlick Fresnel), and the Mitsuba 3 BSDFs that stand for it in
validation, with the numerical check of that mapping (`bench/bsdf_mapping.py`,
docs/validation.md). The renderer's GLSL twin is shaders/brdf.glsl; the tests hold the
two to each other.
"""

from __future__ import annotations

import numpy as np

from ..scene.material import DIELECTRIC_F0, ROUGHNESS_MIN


def ggx_d(n_h, roughness: float, floor: float = ROUGHNESS_MIN) -> np.ndarray:
    """The GGX (Trowbridge–Reitz) normal distribution, α = max(roughness, floor)²."""
    a2 = max(roughness, floor) ** 4
    return a2 / (np.pi * (np.asarray(n_h) ** 2 * (a2 - 1.0) + 1.0) ** 2)


def smith_v(n_l, n_v, roughness: float, floor: float = ROUGHNESS_MIN) -> np.ndarray:
    """The height-correlated Smith visibility V = G / (4 n·l n·v)."""
    a2 = max(roughness, floor) ** 4
    n_l, n_v = np.asarray(n_l), np.asarray(n_v)
    return 0.5 / (
        n_l * np.sqrt(n_v**2 * (1 - a2) + a2) + n_v * np.sqrt(n_l**2 * (1 - a2) + a2) + 1e-30
    )


def gltf_brdf(
    base, metallic: float, roughness: float, wi, wo, floor: float = ROUGHNESS_MIN
) -> np.ndarray:
    """f(wi, wo) (1/sr, RGB) for unit vectors in the local frame (normal +z), shaped
    (..., 3): the glTF specification's f_diffuse + f_specular with α = roughness²
    (roughness at least `floor`)."""
    base = np.asarray(base, np.float64)
    wi, wo = np.asarray(wi, np.float64), np.asarray(wo, np.float64)
    n_l, n_v = wi[..., 2], wo[..., 2]
    h = wi + wo
    h = h / np.maximum(np.linalg.norm(h, axis=-1, keepdims=True), 1e-30)
    n_h, v_h = h[..., 2], np.sum(wo * h, axis=-1)
    d, vis = ggx_d(n_h, roughness, floor), smith_v(n_l, n_v, roughness, floor)
    f0 = DIELECTRIC_F0 * (1 - metallic) + base * metallic
    fresnel = f0 + (1 - f0) * (1 - np.abs(v_h[..., None])) ** 5
    diffuse = (1 - fresnel) * (base * (1 - metallic)) / np.pi
    specular = fresnel * (d * vis)[..., None]
    f = diffuse + specular
    return np.where(((n_l > 0) & (n_v > 0))[..., None], f, 0.0)


def mitsuba_bsdf(
    base, metallic: float | dict, roughness: float | dict, kind: str = "principled"
) -> dict:
    """The Mitsuba 3 BSDF dict for a glTF material. `principled` (the mapping used for
    validation, chosen by `bench/bsdf_mapping.py`): Mitsuba's principled BSDF with the
    same base colour, metallic and roughness and specular 0.5 (F0 = 0.04); `split`:
    `roughconductor` for metals and `roughplastic` for dielectrics, GGX, α = roughness².
    `base`: RGB, or a Mitsuba texture dict; `metallic` and `roughness` (principled
    only): numbers, or texture dicts (roughness already clamped to ROUGHNESS_MIN)."""
    rgb = base if isinstance(base, dict) else {"type": "rgb", "value": [float(c) for c in base]}
    if kind == "principled":
        metal = metallic if isinstance(metallic, dict) else float(metallic)
        rough = roughness if isinstance(roughness, dict) else float(max(roughness, ROUGHNESS_MIN))
        return {"type": "principled", "base_color": rgb, "metallic": metal,
                "roughness": rough, "specular": 0.5}  # fmt: skip
    if isinstance(metallic, dict) or isinstance(roughness, dict):
        raise ValueError("the split mapping takes no metallic-roughness texture")
    alpha = max(roughness, ROUGHNESS_MIN) ** 2
    if metallic >= 0.5:
        # F0 = base colour: a conductor of reflectance 1 tinted by it (no complex IOR).
        return {"type": "roughconductor", "distribution": "ggx", "alpha": alpha,
                "material": "none", "specular_reflectance": rgb}  # fmt: skip
    # IOR 1.5: F0 = ((1.5 − 1)/(1.5 + 1))² = 0.04, glTF's dielectric reflectance.
    return {"type": "roughplastic", "distribution": "ggx", "alpha": alpha, "int_ior": 1.5,
            "diffuse_reflectance": rgb, "nonlinear": False}  # fmt: skip


def hemisphere(n_theta: int = 48, n_phi: int = 96) -> tuple[np.ndarray, np.ndarray]:
    """Midpoint directions over the upper hemisphere and their solid angles."""
    t = (np.arange(n_theta) + 0.5) * (np.pi / 2) / n_theta
    p = (np.arange(n_phi) + 0.5) * (2 * np.pi) / n_phi
    tt, pp = np.meshgrid(t, p, indexing="ij")
    dirs = np.stack([np.sin(tt) * np.cos(pp), np.sin(tt) * np.sin(pp), np.cos(tt)], -1)
    weight = np.sin(tt) * (np.pi / 2 / n_theta) * (2 * np.pi / n_phi)
    return dirs.reshape(-1, 3), weight.reshape(-1)


def directional_albedo_gltf(base, metallic, roughness, theta_i: float) -> np.ndarray:
    """∫ f cosθ_o dω_o for light from theta_i (radians), RGB."""
    dirs, w = hemisphere()
    wi = np.array([np.sin(theta_i), 0.0, np.cos(theta_i)])
    f = gltf_brdf(base, metallic, roughness, np.broadcast_to(wi, dirs.shape), dirs)
    return (f * (dirs[:, 2] * w)[:, None]).sum(0)


def directional_albedo_mitsuba(bsdf: dict, theta_i: float) -> np.ndarray:
    """The same integral of a Mitsuba BSDF (its eval includes cosθ_o), with scalar_rgb."""
    import mitsuba as mi

    mi.set_variant("scalar_rgb")
    b = mi.load_dict(bsdf)
    si = mi.SurfaceInteraction3f()
    si.n = mi.Normal3f(0, 0, 1)
    si.sh_frame = mi.Frame3f(si.n)
    si.wi = mi.Vector3f(np.sin(theta_i), 0.0, np.cos(theta_i))
    ctx = mi.BSDFContext()
    dirs, w = hemisphere()
    total = np.zeros(3)
    for d, wt in zip(dirs, w, strict=True):
        total += wt * np.array(b.eval(ctx, si, mi.Vector3f(*d)))
    return total
