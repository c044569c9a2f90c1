"""Imperfect shadow maps against exact visibility for the same VPLs (docs/validation.md,
"Imperfect shadow maps").

    python3 bench/ism_quality.py [--size 96] [--vpls 256] [--embree]
        [--lookup QUALITY:REL,SPACINGS,plane|plain[,EXACT_REL[,plane|plain]] ...]
        [--ism-size N] [--ism-points N] [--ism-triangles N] [--ism-exact depth|cast]
        [--set FIELD=VALUE[,FIELD=VALUE] ...] [SCENE ...]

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
EXACT_REL (and plane|plain) replace the test of exact triangles' texels. `--ism-size`,
`--ism-points`, `--ism-triangles` and `--ism-exact` give every run those maps, points,
triangles and exact test.
`--set` measures `fast` with fields of its IsmLookup replaced (the others kept), e.g.
`--set bias_rel=0.15`; without a run named, the defaults' rows are measured.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import replace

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


EMBREE = False  # main() sets it from --embree


def embree_caster(tris: np.ndarray):
    """An Embree ray caster (trimesh + embreex) over triangles (T, 3, 3)."""
    import trimesh

    mesh = trimesh.Trimesh(tris.reshape(-1, 3), np.arange(tris.size // 3).reshape(-1, 3),
                           process=False)  # fmt: skip
    return trimesh.ray.ray_pyembree.RayMeshIntersector(mesh)


def embree_blocked(tris: np.ndarray):
    """blocked() of rsmgi.reference.raycast, by Embree (trimesh + embreex)."""
    caster = embree_caster(tris)

    def blocked(o, d, t_max, _tris, eps: float = 1e-4):
        loc, ray, _ = caster.intersects_location(o, d, multiple_hits=False)
        hit_t = np.full(len(o), np.inf)
        hit_t[ray] = np.linalg.norm(loc - o[ray], axis=1)
        return (hit_t > eps) & (hit_t < np.asarray(t_max) - eps)

    return blocked


def exact_far(renderer: Renderer, scene, k: int = 1, visible: bool = True):
    """The gather's `irradiance-far` with exact visibility (none if not `visible`), and the
    G-buffer: with K > 1, pixel (x, y) sums the VPLs of its interleaving subset
    (y mod K)·K + (x mod K), times K², as gather.glsl does."""
    gb = gbuffer_arrays(renderer)
    vpls = renderer.frame.vpls.read()
    d_min2 = vpl_clamp2(vpls, cap=CLAMP_CAP * scene.bounding_sphere()[1])
    tris = scene_triangles(scene) if visible else None
    if EMBREE and visible:
        raycast.blocked = embree_blocked(tris)  # vpl_irradiance casts through it
    rows, columns = np.indices(gb["covered"].shape)  # top row first, as read_texture
    subset = ((len(rows) - 1 - rows) % k) * k + columns % k  # gather.glsl's y runs upwards
    per = len(vpls["flux"]) // (k * k)
    E = np.zeros(gb["position"].shape)
    for s in range(k * k):
        sel = gb["covered"] & (subset == s)
        part = {n: vpls[n][s * per : (s + 1) * per] for n in ("position", "normal", "flux")}
        E[sel] = (k * k) * vpl_irradiance(
            gb["position"][sel], gb["normal"][sel], part, d_min2[s * per : (s + 1) * per], tris
        )
    return E, gb


def measure(ctx, name: str, size: int, n: int, **ism) -> dict:
    scene = load(name)
    settings = RenderSettings(width=size, height=size, vpls=n, visibility="ism", **ism)
    r = Renderer(ctx, settings, scene=scene)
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
        wall = cov & (np.abs(p[..., 2]) < 1e-4) & (p[..., 1] > 1.215) & (p[..., 1] < 1.315)
        band = lit & wall
        out["band"] = float(ours[band].sum() / exact[band].sum())
        out["band_all"] = float(ours[wall].sum() / exact[wall].sum())
    return out


def lookup_run(spec: str) -> tuple[str, dict, ism_pass.IsmLookup]:
    """One --lookup QUALITY:REL,SPACINGS,plane|plain as (label, RenderSettings fields,
    the depth test to give that quality)."""
    try:
        quality, rest = spec.split(":")
        rel, spacings, test, *exact = rest.split(",")
        exact_rel = {"exact_rel": float(exact[0])} if exact else {}
        if len(exact) > 1:
            exact_rel["exact_plane"] = exact[1] == "plane"
        lookup = ism_pass.IsmLookup(float(rel), float(spacings), test == "plane", **exact_rel)
        if quality not in ism_pass.LOOKUPS or test not in ("plane", "plain"):
            raise ValueError
    except ValueError:
        raise argparse.ArgumentTypeError(f"{spec!r}: expected e.g. fast:0.05,2,plane") from None
    label = f"{quality}, {test} {float(rel):.0%} + {spacings}"
    label += f", exact {','.join(exact)}" if exact else ""
    return label, {"ism_quality": quality}, lookup


def lookup_fields(spec: str) -> tuple[str, dict, ism_pass.IsmLookup]:
    """One --set FIELD=VALUE[,FIELD=VALUE] as a run of `fast` with those fields of its
    IsmLookup replaced (passes/ism.py; `none` for None), e.g. guard_margin=none."""
    fields = {}
    try:
        for item in spec.split(","):
            key, value = item.split("=")
            field = getattr(ism_pass.LOOKUPS["fast"], key)
            kind = bool if isinstance(field, bool) else float  # receiver_plane=1: on
            fields[key] = None if value == "none" else kind(float(value))
        lookup = replace(ism_pass.LOOKUPS["fast"], **fields)
    except (ValueError, TypeError, AttributeError):
        raise argparse.ArgumentTypeError(f"{spec!r}: expected e.g. exact_rel=0.005") from None
    return f"fast, {spec}", {"ism_quality": "fast"}, lookup


def arguments() -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("scenes", nargs="*", default=["corridor", "shelf", "cornell", "wall"])
    p.add_argument("--size", type=int, default=96, help="image side, px")
    p.add_argument("--vpls", type=int, default=256)
    p.add_argument("--embree", action="store_true", help="cast the exact rays with Embree")
    p.add_argument("--lookup", type=lookup_run, action="append", default=[],
                   help="QUALITY:REL,SPACINGS,plane|plain: a depth test to measure")  # fmt: skip
    p.add_argument("--ism-size", type=int, help="every run's map side")
    p.add_argument("--ism-points", type=int, help="every run's point budget")
    p.add_argument("--ism-triangles", type=int, help="every run's exact triangles")
    p.add_argument("--ism-exact", choices=("depth", "cast"), help="every run's exact test")
    p.add_argument("--set", type=lookup_fields, action="append", default=[],
                   help="FIELD=VALUE,...: fast's lookup with these fields to measure")  # fmt: skip
    return p.parse_args()


def main() -> None:
    global EMBREE
    a = arguments()
    EMBREE = a.embree
    runs = a.lookup + a.set or [
        ("fast (defaults)", {}, None),
        ("fast, points only", {"ism_triangles": 0}, None),
        ("fast, 4096 triangles", {"ism_triangles": 4096}, None),
        ("fast, 64² maps", {"ism_size": 64}, None),
        ("fine", {"ism_quality": "fine"}, None),
        ("fine, points only", {"ism_quality": "fine", "ism_triangles": 0}, None),
    ]
    given = (("ism_size", a.ism_size), ("ism_points", a.ism_points),
             ("ism_triangles", a.ism_triangles), ("ism_exact", a.ism_exact))  # fmt: skip
    fixed = {k: v for k, v in given if v is not None}
    defaults = dict(ism_pass.LOOKUPS)
    ctx = create_context()
    print("| scene | ISM | mean ratio | band | band, all | blotchiness | > 2× |\n"
          "|---|---|---|---|---|---|---|")  # fmt: skip
    for name in a.scenes:
        for label, ism, lookup in runs:
            ism_pass.LOOKUPS.update(defaults)  # each run from the defaults
            if lookup:
                ism_pass.LOOKUPS[ism["ism_quality"]] = lookup
            m = measure(ctx, name, a.size, a.vpls, **{**ism, **fixed})
            band = f"{m['band']:.3f} | {m['band_all']:.3f}" if "band" in m else "– | –"
            print(
                f"| {name} | {label} | {m['ratio']:.3f} | {band} | {m['blotch']:.3f} "
                f"| {100 * m['over2']:.2f}% |",
                flush=True,
            )


if __name__ == "__main__":
    main()
