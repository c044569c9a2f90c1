"""Glossy surfaces against Mitsuba (docs/validation.md, "Glossy surfaces"): `glossyroom`
(a glTF dielectric floor, two glTF metals) with --glossy on, with and without imperfect
shadow maps, and with --glossy off (every surface Lambertian) to show what the glossy
shading changes; Mitsuba renders the glTF materials with `principled` (reference/brdf.py).

    python3 bench/glossy.py [--size 128x96] [--spp 1024] [--vpls 1024] [--out DIR]
                            [--indirect-scale 0.5] [--glossy-scale 1 0.5]

Per row: direct and indirect mean ratio (luminance), their relative L1 against the
reference's own noise, where the brightest 1% of the combined image's pixels lie (the
share of ours within 2 pixels of the reference's), and "> 2×": the share of lit pixels
whose indirect luminance exceeds twice the reference's plus 3σ of its noise (#9's
splotch metric: fireflies), with σ per pixel and as the RMS over 5×5 pixels, once as
rendered (a sample at each pixel centre) and once from 4×4 samples a pixel averaged, as
Mitsuba's box filter integrates each pixel: at a silhouette the centre sample is all one
surface and the reference a blend of two, which the first counts as a firefly. `--out`
writes rsmgi | Mitsuba | error figures.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from rsmgi import Renderer, RenderSettings
from rsmgi.gpu import create_context
from rsmgi.lights.base import LUMINANCE
from rsmgi.pipeline import read_texture
from rsmgi.reference.compare import compare, render_references
from rsmgi.scene import load

CASES = [("on", "none"), ("on", "ism"), ("off", "ism")]


def brightest(image: np.ndarray, share: float = 0.01) -> np.ndarray:
    lum = image @ LUMINANCE
    return lum >= np.quantile(lum, 1.0 - share)


def highlight_overlap(ours: np.ndarray, ref: np.ndarray, reach: int = 2) -> float:
    """The share of our brightest 1% that lies within `reach` pixels of the reference's."""
    a, b = brightest(ours), brightest(ref)
    near = np.zeros_like(b)
    for dy in range(-reach, reach + 1):
        for dx in range(-reach, reach + 1):
            near |= np.roll(np.roll(b, dy, 0), dx, 1)
    return float((a & near).sum() / max(a.sum(), 1))


def above_twice(
    ours: np.ndarray, ref_a: np.ndarray, ref_b: np.ndarray, mask, window: int = 1
) -> float:
    """The share of `mask` above 2× the reference + 3σ, σ its noise from the two halves:
    per pixel (window 1), or the RMS over a window² neighbourhood: one pixel's |a − b|
    is a single sample of its noise, and where the indirect reference is the difference
    of two large noisy terms (under a direct highlight) it is often far below it."""
    ref = 0.5 * (ref_a + ref_b) @ LUMINANCE
    half = 0.5 * (ref_a - ref_b) @ LUMINANCE
    r = window // 2
    pad = np.pad(half**2, r, mode="edge")
    h, w = half.shape
    sigma = np.sqrt(sum(pad[y : y + h, x : x + w] for y in range(window) for x in range(window))
                    / window**2)  # fmt: skip
    return float(((ours @ LUMINANCE > 2 * ref + 3 * sigma) & mask).sum() / max(mask.sum(), 1))


def mapping_ratio(gb: dict, direct: np.ndarray, scene) -> float:
    """What the validation's BSDF mapping alone makes of rsmgi's direct light: Σ ours over
    Σ ours · f_principled / f_glTF, per pixel at its own light and view directions (one
    point or spot light), with Mitsuba's BSDF evaluated at each glossy pixel."""
    import mitsuba as mi

    from rsmgi.reference.brdf import gltf_brdf, mitsuba_bsdf

    mi.set_variant("scalar_rgb")
    pos, n4, a4 = (gb[k].reshape(-1, 4) for k in ("position", "normal", "albedo"))
    ours = direct.reshape(-1, 3) @ LUMINANCE
    lit = (pos[:, 3] > 0) & (n4[:, 3] >= 0) & (ours > 0)
    predicted = ours.copy()
    light = np.asarray(scene.lights[0].position, np.float64)
    bsdfs: dict = {}
    for k in np.flatnonzero(lit):
        n = n4[k, :3] / np.linalg.norm(n4[k, :3])
        t = np.cross(n, [1.0, 0, 0] if abs(n[0]) < 0.9 else [0, 1.0, 0])
        t /= np.linalg.norm(t)
        frame = np.stack([t, np.cross(n, t), n])
        wl, wv = light - pos[k, :3], np.asarray(scene.camera.eye) - pos[k, :3]
        wl, wv = frame @ (wl / np.linalg.norm(wl)), frame @ (wv / np.linalg.norm(wv))
        if wv[2] <= 1e-3:
            continue
        key = (*np.round(a4[k], 4), round(n4[k, 3], 4))
        if key not in bsdfs:
            bsdfs[key] = mi.load_dict(mitsuba_bsdf(a4[k, :3], a4[k, 3], n4[k, 3]))
        si = mi.SurfaceInteraction3f()
        si.n = mi.Normal3f(0, 0, 1)
        si.sh_frame = mi.Frame3f(si.n)
        si.wi = mi.Vector3f(*wv)
        f_p = np.array(bsdfs[key].eval(mi.BSDFContext(), si, mi.Vector3f(*wl))) / wl[2]
        f_g = gltf_brdf(a4[k, :3], a4[k, 3], n4[k, 3], wl, wv)
        predicted[k] = ours[k] * float(f_p @ LUMINANCE) / max(float(f_g @ LUMINANCE), 1e-30)
    return float(ours.sum() / predicted.sum())


def supersampled_indirect(ctx, scene, settings: RenderSettings, k: int = 4) -> np.ndarray:
    """The indirect image rendered at k× the size and averaged over k×k pixel blocks."""
    big = settings.replace(width=settings.width * k, height=settings.height * k)
    with Renderer(ctx, big, scene=scene) as r:
        r.render_frame(scene)
        image = r.read("indirect")
    return image.reshape(settings.height, k, settings.width, k, 3).mean((1, 3))


def lum_ratio(component: dict) -> float:
    return float(np.dot(component["mean_ratio"], LUMINANCE))


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--size", default="128x96")
    p.add_argument("--spp", type=int, default=1024)
    p.add_argument("--vpls", type=int, default=1024)
    p.add_argument("--scene", default="glossyroom")
    p.add_argument("--out", type=Path)
    p.add_argument("--indirect-scale", type=float, default=1.0, help="rsmgi's --indirect-scale")
    p.add_argument(
        "--glossy-scale",
        type=float,
        nargs="+",
        default=[RenderSettings().glossy_scale],
        help="rsmgi's --glossy-scale (several: a row each, one reference; default rsmgi's)",
    )
    a = p.parse_args()
    w, h = (int(v) for v in a.size.split("x"))
    scene = load(a.scene)
    ref = render_references(scene, w, h, a.spp, 1)
    ctx = create_context()
    print(f"{a.scene} {w}×{h}, {a.vpls} VPLs interleaved, Mitsuba {ref.variant} {ref.spp} spp")
    print("| glossy | glossy scale | visibility | direct ratio | indirect ratio | "
          "indirect rel L1 / noise | highlights | > 2× | > 2× (5×5 σ) | > 2×, 4×4 a pixel | "
          "the same, 5×5 σ |\n"
          "|---|---|---|---|---|---|---|---|---|---|---|")  # fmt: skip
    cases = [(g, v, gs) for g, v in CASES for gs in (a.glossy_scale if g == "on" else [1.0])]
    for glossy, visibility, glossy_scale in cases:
        s = RenderSettings(width=w, height=h, vpls=a.vpls, glossy=glossy, visibility=visibility,
                           indirect="interleaved", indirect_scale=a.indirect_scale,
                           glossy_scale=glossy_scale)  # fmt: skip
        with Renderer(ctx, s, scene=scene) as r:
            result = compare(r, scene, ref)
            r_gbuffer = {n: read_texture(getattr(r.frame.gbuffer, n), 4).astype(np.float64)
                         for n in ("position", "normal", "albedo")}  # fmt: skip
        c, images = result["components"], result["images"]
        ia, ib = ref.component("indirect")
        mask = result["mask"]  # compare's pixels: the combined reference above its threshold
        i = c["indirect"]
        cells = [
            glossy,
            f"{glossy_scale:g}",
            visibility,
            f"{lum_ratio(c['direct']):.3f}",
            f"{lum_ratio(i):.3f} ± {np.mean(i['mean_ratio_noise']):.3f}",
            f"{i['rel_l1']:.3f} / {i['rel_l1_noise']:.3f}",
            f"{highlight_overlap(*images['combined']):.2f}",
            f"{100 * above_twice(images['indirect'][0], ia, ib, mask):.2f}%",
            f"{100 * above_twice(images['indirect'][0], ia, ib, mask, 5):.2f}%",
        ]
        sampled = supersampled_indirect(ctx, scene, s)
        cells += [f"{100 * above_twice(sampled, ia, ib, mask):.2f}%",
                  f"{100 * above_twice(sampled, ia, ib, mask, 5):.2f}%"]  # fmt: skip
        if glossy == "on" and visibility == "none" and glossy_scale == a.glossy_scale[0]:
            print(f"mapping: Mitsuba's principled over the glTF BRDF on rsmgi's direct light: "
                  f"{mapping_ratio(r_gbuffer, images['direct'][0], scene):.3f}")  # fmt: skip
        print("| " + " | ".join(cells) + " |", flush=True)
        if a.out is not None and glossy == "on" and visibility == "ism":
            from rsmgi.reference.figure import write_figure

            a.out.mkdir(parents=True, exist_ok=True)
            title = (f"{a.scene}: rsmgi (glossy scale {glossy_scale:g}, ISM) | Mitsuba "
                     f"{ref.spp} spp | error")  # fmt: skip
            name = f"{a.scene}-vs-mitsuba{'' if glossy_scale == 1 else f'-glossy{glossy_scale:g}'}"
            write_figure(result, a.out / f"{name}.png", title)
    assert ctx.error == "GL_NO_ERROR"


if __name__ == "__main__":
    main()
