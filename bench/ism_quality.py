"""Imperfect shadow maps against exact visibility for the same VPLs (docs/validation.md,
"Imperfect shadow maps").

    python3 bench/ism_quality.py [--size 96] [--vpls 256] [--embree]
        [--lookup QUALITY:REL,SPACINGS,plane|plain ...] [SCENE ...]

rsmgi's VPL sum with --visibility ism (its `irradiance-far`, before the near field) is
compared with the same VPLs' sum where every pixel–VPL pair is ray cast against the
scene's triangles (rsmgi.reference.raycast). Both have the same clamps, so every
difference is the maps': the mean ratio; `band`, the ratio over the 10 cm of `shelf`'s
wall just above its board; and blotchiness, the mean |e − ē| of the per-pixel error e
(per the mean lit indirect light) about its 9×9 local mean ē: 0 for an error that is
smooth over the image, however large; and "> 2×", the share of pixels whose light exceeds
twice the exact light plus 5% of its mean. `--embree` casts the rays with Embree through
trimesh (`pip install embreex`; not a dependency of rsmgi): needed for `atrium`'s 220k
triangles, which the numpy caster would take hours over. `--lookup` replaces a quality's
depth test (passes/ism.py LOOKUPS) for a sweep, and then measures only that quality:
e.g. `--lookup fast:0.05,2,plane` is the row "plane, 5% + 2" of docs/validation.md.
"""

from __future__ import annotations

import sys

import numpy as np

sys.path.insert(0, "tests")
from helpers import gbuffer_arrays, vpl_clamp2
from rsmgi import Renderer, RenderSettings
from rsmgi.gpu import create_context
from rsmgi.lights.base import LUMINANCE as LUM
from rsmgi.passes import ism as ism_pass
from rsmgi.passes.stage import CLAMP_CAP
from rsmgi.pipeline import read_texture
from rsmgi.reference import raycast
from rsmgi.reference.raycast import scene_triangles, vpl_irradiance
from rsmgi.scene import load


def box_mean(a: np.ndarray, r: int) -> np.ndarray:
    pad = np.pad(a, r, mode="edge")
    c = pad.cumsum(0).cumsum(1)
    c = np.pad(c, ((1, 0), (1, 0)))
    k = 2 * r + 1
    return (c[k:, k:] - c[:-k, k:] - c[k:, :-k] + c[:-k, :-k]) / (k * k)


EMBREE = "--embree" in sys.argv


def embree_blocked(tris: np.ndarray):
    """blocked() of rsmgi.reference.raycast, by Embree (trimesh + embreex)."""
    import trimesh

    mesh = trimesh.Trimesh(tris.reshape(-1, 3), np.arange(tris.size // 3).reshape(-1, 3),
                           process=False)  # fmt: skip
    caster = trimesh.ray.ray_pyembree.RayMeshIntersector(mesh)

    def blocked(o, d, t_max, _tris, eps: float = 1e-4):
        loc, ray, _ = caster.intersects_location(o, d, multiple_hits=False)
        hit_t = np.full(len(o), np.inf)
        hit_t[ray] = np.linalg.norm(loc - o[ray], axis=1)
        return (hit_t > eps) & (hit_t < np.asarray(t_max) - eps)

    return blocked


def exact_far(renderer: Renderer, scene) -> tuple[np.ndarray, dict]:
    gb = gbuffer_arrays(renderer)
    vpls = renderer.frame.vpls.read()
    d_min2 = vpl_clamp2(vpls, cap=CLAMP_CAP * scene.bounding_sphere()[1])
    c = gb["covered"]
    E = np.zeros(gb["position"].shape)
    tris = scene_triangles(scene)
    if EMBREE:
        raycast.blocked = embree_blocked(tris)  # vpl_irradiance casts through it
    E[c] = vpl_irradiance(gb["position"][c], gb["normal"][c], vpls, d_min2, tris)
    return E, gb


def measure(ctx, name: str, size: int, n: int, **ism) -> dict:
    scene = load(name)
    r = Renderer(ctx, RenderSettings(width=size, height=size, vpls=n, visibility="ism", **ism))
    r.render_frame(scene)
    ours = read_texture(r.frame["irradiance-far"]) @ LUM
    exact, gb = exact_far(r, scene)
    r.release()
    exact = exact @ LUM
    lit = gb["covered"] & (exact > 0.02 * exact[gb["covered"]].mean())
    # The error per mean lit indirect light, less its local mean: what is left is blotches.
    err = np.where(lit, ours - exact, 0.0) / exact[lit].mean()
    cov = gb["covered"]
    over = (ours > 2 * exact + 0.05 * exact[cov].mean()) & cov
    out = {
        "ratio": float(ours[lit].sum() / exact[lit].sum()),
        "blotch": float(np.abs(err - box_mean(err, 4))[lit].mean()),
        "over2": float(over.sum() / cov.sum()),
    }
    if name == "shelf":
        p = gb["position"]
        band = lit & (np.abs(p[..., 2]) < 1e-4) & (p[..., 1] > 1.215) & (p[..., 1] < 1.315)
        out["band"] = float(ours[band].sum() / exact[band].sum())
    return out


def lookups(args: list[str]) -> list[tuple[str, dict, ism_pass.IsmLookup]]:
    """The --lookup arguments as (label, RenderSettings fields, the depth test to give
    their quality)."""
    runs = []
    for i in [i for i, a in enumerate(args) if a == "--lookup"]:
        quality, spec = args[i + 1].split(":")
        rel, spacings, test = spec.split(",")
        lookup = ism_pass.IsmLookup(float(rel), float(spacings), test == "plane")
        label = f"{quality}, {test} {float(rel):.0%} + {spacings}"
        runs.append((label, {"ism_quality": quality}, lookup))
    return runs


def main() -> None:
    args = sys.argv[1:]
    size = int(args[args.index("--size") + 1]) if "--size" in args else 96
    n = int(args[args.index("--vpls") + 1]) if "--vpls" in args else 256
    valued = {args[i + 1] for i, a in enumerate(args) if a in ("--size", "--vpls", "--lookup")}
    names = [a for a in args if not a.startswith("--") and a not in valued] or [
        "corridor", "shelf", "cornell", "wall",
    ]  # fmt: skip
    runs = lookups(args) or [
        ("fast (defaults)", {}, None),
        ("fast, 1M points", {"ism_points": 1 << 20}, None),
        ("fast, 64² maps", {"ism_size": 64}, None),
        ("fine", {"ism_quality": "fine"}, None),
    ]
    ctx = create_context()
    print("| scene | ISM | mean ratio | band | blotchiness | > 2× |\n|---|---|---|---|---|---|")
    for name in names:
        for label, ism, lookup in runs:
            if lookup:
                ism_pass.LOOKUPS[ism["ism_quality"]] = lookup
            m = measure(ctx, name, size, n, **ism)
            band = f"{m['band']:.3f}" if "band" in m else "–"
            print(
                f"| {name} | {label} | {m['ratio']:.3f} | {band} | {m['blotch']:.3f} "
                f"| {100 * m['over2']:.2f}% |",
                flush=True,
            )


if __name__ == "__main__":
    main()
