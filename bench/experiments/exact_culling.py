"""Twenty-fourth session: how much of the exact-triangle ISM build is wasted on triangles
that lie behind what the map already holds, i.e. what occlusion culling could save
(docs/validation.md, twenty-fourth session). A numpy model of ism_build.glsl's exact
path (each triangle ray casts every texel of its box) on the low-poly `atrium` with every
triangle exact:

    python3 bench/experiments/exact_culling.py [--size 64] [--vpls 24] [--chunk 128]

For sampled VPLs of a real frame it counts the ray tests of the build as it is (the sum
of the triangles' box texels), the texels that some triangle hits (the least any build
must do), and the ray tests left when a triangle is skipped whose plane lies, from the
VPL, beyond the farthest depth already in its box (the maps as the chunks before it left
them: a conservative test a build could run at setup), in scene order and with the
largest triangles first; and the ray tests of a build that casts only each row's span of
the triangle (the hull of its corners, with the horizon's arc and the rim's growth at
the rim, grown by the bulge), checking that no hit texel a lookup reads lies outside.
"""

from __future__ import annotations

import argparse
import sys

import numpy as np
from proxy_cost import lowpoly_atrium  # bench/experiments is the script's own directory

sys.path.insert(0, "tests")
from helpers import ism_basis
from rsmgi import Renderer, RenderSettings
from rsmgi.gpu import create_context
from rsmgi.passes.defines import ISM_SEGMENT


def boxes(tris: np.ndarray, n, t, b, side: int) -> np.ndarray:
    """ism_build.glsl's triangle_box for every triangle (relative to the VPL): (T, 4) lo
    x, lo y, hi x, hi y, or -1 rows for triangles behind the VPL."""
    z = tris @ n  # (T, 3)
    out = np.full((len(tris), 4), -1, int)
    u0 = np.full((len(tris), 2), 1e30)
    u1 = np.full((len(tris), 2), -1e30)
    for k in range(3):
        j = (k + 1) % 3
        for corner, ok in ((tris[:, k], z[:, k] >= 0),
                           (None, (z[:, k] > 0) != (z[:, j] > 0))):  # fmt: skip
            if corner is None:
                f = z[:, k] / np.where(z[:, k] == z[:, j], 1, z[:, k] - z[:, j])
                corner = tris[:, k] + f[:, None] * (tris[:, j] - tris[:, k])
            length = np.linalg.norm(corner, axis=1)
            uv = (
                np.stack([corner @ t, corner @ b], 1)
                / (length + np.maximum(corner @ n, 0))[:, None]
            )
            u0 = np.where(ok[:, None], np.minimum(u0, uv), u0)
            u1 = np.where(ok[:, None], np.maximum(u1, uv), u1)
    live = z.max(1) > 0
    chord = np.minimum(np.linalg.norm(u1 - u0, axis=1), 2.0)
    bulge = (1 - np.sqrt(np.maximum(1 - 0.25 * chord**2, 0)) + 1e-4)[:, None]
    u0, u1 = u0 - bulge, u1 + bulge
    far = np.maximum(np.abs(u0), np.abs(u1))
    rim = (far**2).sum(1) > (1 - 3 / side) ** 2
    grow = 1 + 3 / side
    u0 = np.where(rim[:, None], np.minimum(u0, grow * u0), u0)
    u1 = np.where(rim[:, None], np.maximum(u1, grow * u1), u1)
    lo = np.clip(np.floor((u0 * 0.5 + 0.5) * side), 0, side - 1).astype(int)
    hi = np.clip(np.floor((u1 * 0.5 + 0.5) * side), 0, side - 1).astype(int)
    out[live] = np.concatenate([lo, hi], 1)[live]
    return out


def corner_uvs(tri: np.ndarray, n, t, b) -> np.ndarray:
    """The uv corners of the triangle's part above the VPL's horizon (triangle_box's)."""
    z = tri @ n
    out = []
    for k in range(3):
        j = (k + 1) % 3
        if z[k] >= 0:
            out.append(tri[k])
        if (z[k] > 0) != (z[j] > 0) and z[k] != z[j]:
            out.append(tri[k] + z[k] / (z[k] - z[j]) * (tri[j] - tri[k]))
    c = np.array(out)
    return np.stack([c @ t, c @ b], 1) / (np.linalg.norm(c, axis=1) + np.maximum(c @ n, 0))[:, None]


def rim_polygon(uv: np.ndarray, side: int, samples: int = 16) -> tuple[np.ndarray, float]:
    """Points whose hull, grown by the returned margin on top of the bulge, holds the part
    of a rim triangle's image that the build's texels can reach: the corners, points along
    the unit circle (the horizon) between any two corners on it, the short way, and all of
    them scaled by the build's rim growth (texels beyond the disc cast along the horizon)."""
    on = np.abs(np.linalg.norm(uv, axis=1) - 1) < 1e-6
    pts = [uv]
    margin = 0.0
    if on.sum() >= 2:
        a0, a1 = np.arctan2(uv[on, 1], uv[on, 0])[:2]
        d = (a1 - a0 + np.pi) % (2 * np.pi) - np.pi
        phi = a0 + d * np.linspace(0, 1, samples)
        pts.append(np.stack([np.cos(phi), np.sin(phi)], 1))
        margin = 1 - np.cos(abs(d) / (samples - 1) / 2)  # the arc beyond its samples' chords
    p = np.concatenate(pts)
    return np.concatenate([p, p * (1 + 3 / side)]), margin


def span_texels(uv: np.ndarray, box, side: int, extra: float = 0.0) -> np.ndarray:
    """A (side, side) mask of the box's texels whose centres lie within the bulge of the
    corners' convex hull, row by row: the hull within each row's band ±bulge, grown by the
    bulge (every arc lies within the bulge of its chord). Conservative."""
    x0, y0, x1, y1 = box
    chord = min(np.linalg.norm(uv.max(0) - uv.min(0)), 2.0)
    r = 1 - np.sqrt(max(1 - 0.25 * chord**2, 0)) + 1e-4 + extra
    mask = np.zeros((side, side), bool)
    centres = (np.arange(side) + 0.5) / side * 2 - 1
    pairs = [(uv[i], uv[j]) for i in range(len(uv)) for j in range(i, len(uv))]
    for row in range(y0, y1 + 1):
        lo_v, hi_v = centres[row] - r, centres[row] + r
        xs = []
        for a, b in pairs:  # each corner pair's segment clipped to the band
            da = b - a
            if abs(da[1]) < 1e-15:
                if lo_v <= a[1] <= hi_v:
                    xs += [a[0], b[0]]
                continue
            t0, t1 = sorted(((lo_v - a[1]) / da[1], (hi_v - a[1]) / da[1]))
            t0, t1 = max(t0, 0.0), min(t1, 1.0)
            if t0 <= t1:
                xs += [a[0] + t0 * da[0], a[0] + t1 * da[0]]
        if xs:
            inside = (centres >= min(xs) - r) & (centres <= max(xs) + r)
            mask[row, x0 : x1 + 1] = inside[x0 : x1 + 1]
    return mask


def _keep_quadratic(a, b, c, lo, hi, pad):
    """ism_build.glsl's keep_quadratic: of [lo, hi], one interval that holds every u with
    a u² + b u + c ≥ 0, the roots widened by pad."""
    if abs(a) < 1e-6:
        if abs(b) < 1e-6:
            return (lo, lo - 1.0) if c < -1e-6 else (lo, hi)
        root = -c / b
        return (max(lo, root - pad), hi) if b > 0 else (lo, min(hi, root + pad))
    disc = b * b - 4 * a * c
    if disc < 0:
        return (lo, lo - 1.0) if a < 0 else (lo, hi)
    q = -0.5 * (b + (1.0 if b >= 0 else -1.0) * np.sqrt(disc))
    r0 = q / a
    r1 = c / q if q != 0 else r0
    first, last = min(r0, r1), max(r0, r1)
    if a < 0:
        return max(lo, first - pad), min(hi, last + pad)
    gap_lo, gap_hi = first + pad, last - pad
    if gap_lo <= lo:
        return max(lo, gap_hi), hi
    if gap_hi >= hi:
        return lo, min(hi, gap_lo)
    return lo, hi


def cone_span_texels(tri: np.ndarray, box, side: int, n, t, b) -> np.ndarray:
    """A (side, side) mask of the box's texels within ism_build.glsl's row_span: the
    centres whose rays may lie inside the triangle's three edge planes (a quadratic in u
    along a row inside the unit disc, a line past it), per row."""
    x0, y0, x1, y1 = box
    mask = np.zeros((side, side), bool)
    p0, p1, p2 = tri
    sign = np.dot(np.cross(p0, p1), p2)
    if sign == 0:
        return mask
    pad = 0.5 / side
    reach = 1 + np.sqrt(2) / side
    edges = [np.cross(p0, p1), np.cross(p1, p2), np.cross(p2, p0)]
    frames = []
    for e in edges:
        length = np.linalg.norm(e)
        if length >= 1e-30:
            e = e * np.sign(sign) / length
            frames.append((e @ t, e @ b, e @ n))
    centres = (np.arange(side) + 0.5) / side * 2 - 1
    for row in range(y0, y1 + 1):
        v = centres[row]
        disc = np.sqrt(max(1 - v * v, 0))
        rim = np.sqrt(max(reach * reach - v * v, 0))
        lo, hi, rlo, rhi = -disc, disc, -rim, rim
        for mx, my, mz in frames:
            lo, hi = _keep_quadratic(-mz, 2 * mx, 2 * v * my + (1 - v * v) * mz, lo, hi, pad)
            rlo, rhi = _keep_quadratic(0.0, mx, my * v, rlo, rhi, pad)
        first, last = (lo, hi) if lo <= hi else (1e30, -1e30)
        if rlo <= min(rhi, -disc):
            first, last = min(first, rlo), max(last, min(rhi, -disc))
        if max(rlo, disc) <= rhi:
            first, last = min(first, max(rlo, disc)), max(last, rhi)
        a = max(int(np.ceil((first + 1) * side / 2 - 0.5)), x0)
        z = min(int(np.floor((last + 1) * side / 2 - 0.5)), x1)
        if a <= z:
            mask[row, a : z + 1] = True
    return mask


def texel_rays(side: int, n, t, b) -> np.ndarray:
    q = (np.indices((side, side)).transpose(1, 2, 0)[..., ::-1] + 0.5) / side * 2 - 1  # (y, x, 2)
    r2 = (q**2).sum(-1)
    w = np.concatenate([2 * q, (1 - r2)[..., None]], -1) / (1 + r2)[..., None]
    w[..., 2] = np.maximum(w[..., 2], 0)
    w /= np.linalg.norm(w, axis=-1, keepdims=True)
    return w[..., 0:1] * t + w[..., 1:2] * b + w[..., 2:3] * n  # (side, side, 3)


def hit(tri: np.ndarray, d: np.ndarray) -> np.ndarray:
    """Möller–Trumbore from the origin along rays d (..., 3), both sides; inf on a miss."""
    p0, e1, e2 = tri[0], tri[1] - tri[0], tri[2] - tri[0]
    p = np.cross(d, e2)
    det = p @ e1
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = 1 / det
        u = -(p @ p0) * inv
        q = np.cross(e1, p0)
        v = (d @ q) * inv
        dist = (e2 @ q) * inv
    ok = (np.abs(det) > 1e-20) & (u >= 0) & (v >= 0) & (u + v <= 1) & (dist > 0)
    return np.where(ok, dist, np.inf)


def one_vpl(tris_world, y, n, side, chunk, orders):
    t, b = ism_basis(n)
    tris = tris_world - y
    box = boxes(tris, n, t, b, side)
    rays = texel_rays(side, n, t, b)
    normal = np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0])
    normal /= np.maximum(np.linalg.norm(normal, axis=1, keepdims=True), 1e-30)
    plane = np.abs((tris[:, 0] * normal).sum(1))  # no point of the triangle is nearer
    area = ((box[:, 2] - box[:, 0] + 1) * (box[:, 3] - box[:, 1] + 1)) * (box[:, 0] >= 0)
    result = {"box texels": int(area.sum())}
    first_order = next(iter(orders))
    covered = 0  # box texels whose ray meets the box's triangle (in the first order)
    cone = cone_missed = segments = 0  # texels of row_span's spans, covered texels outside
    # them (must be 0), and the build's items (rows' segments of ISM_SEGMENT texels)
    spans = missed = rim = rim_spans = 0  # texels of rows' spans; covered texels outside
    # them (must be 0); box texels and span texels of triangles at the rim
    rim_limit = (1 - 3 / side) ** 2
    # the texels that a lookup reads: those that overlap the unit disc (ism_texel_in)
    c = (np.indices((side, side)) + 0.5) / side * 2 - 1
    reached = np.hypot(c[0], c[1]) <= 1 + np.sqrt(2) / side
    for i in np.flatnonzero(box[:, 0] >= 0):
        x0, y0, x1, y1 = box[i]
        h = np.isfinite(hit(tris[i], rays[y0 : y1 + 1, x0 : x1 + 1]))
        uv = corner_uvs(tris[i], n, t, b)
        chord = min(np.linalg.norm(uv.max(0) - uv.min(0)), 2.0)
        r = 1 - np.sqrt(max(1 - 0.25 * chord**2, 0)) + 1e-4
        far = np.maximum(np.abs(uv.min(0) - r), np.abs(uv.max(0) + r))
        extra = 0.0
        at_rim = (far**2).sum() > rim_limit
        if at_rim:  # the horizon's arc between the crossings, and the build's rim growth
            uv, extra = rim_polygon(uv, side)
            rim += area[i]
        cmask = cone_span_texels(tris[i], box[i], side, n, t, b)[y0 : y1 + 1, x0 : x1 + 1]
        cone += int(cmask.sum())
        cone_missed += int((h & ~cmask & reached[y0 : y1 + 1, x0 : x1 + 1]).sum())
        segments += (y1 - y0 + 1) * -(-(x1 - x0 + 1) // ISM_SEGMENT)
        mask = span_texels(uv, box[i], side, extra)[y0 : y1 + 1, x0 : x1 + 1]
        spans += int(mask.sum())
        rim_spans += int(mask.sum()) if at_rim else 0
        missed += int((h & ~mask & reached[y0 : y1 + 1, x0 : x1 + 1]).sum())
    result["row_span's spans (the build's tests)"] = cone
    result["covered texels that a lookup reads outside row_span's (must be 0)"] = cone_missed
    result["the build's items (rows' segments)"] = segments
    result["row spans"] = spans
    result["rim triangles' boxes"] = rim
    result["rim triangles' spans"] = rim_spans
    result["covered texels that a lookup reads outside the spans (must be 0)"] = missed
    for name, order in orders.items():
        depth = np.full((side, side), np.inf)
        tested = 0
        for first in range(0, len(order), chunk):
            ids = order[first : first + chunk]
            before = depth.copy()  # the chunk's setup sees the maps the chunks before left
            for i in ids:
                x0, y0, x1, y1 = box[i]
                if x0 < 0:
                    continue
                if plane[i] >= before[y0 : y1 + 1, x0 : x1 + 1].max():
                    continue  # behind everything in its box already
                tested += area[i]
                h = hit(tris[i], rays[y0 : y1 + 1, x0 : x1 + 1])
                covered += int(np.isfinite(h).sum()) if name == first_order else 0
                np.minimum(depth[y0 : y1 + 1, x0 : x1 + 1], h,
                           out=depth[y0 : y1 + 1, x0 : x1 + 1])  # fmt: skip
        result[name] = int(tested)
        result["hit texels"] = int(np.isfinite(depth).sum())
    result["box texels the triangle covers"] = covered
    return result


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--size", type=int, default=64)
    ap.add_argument("--vpls", type=int, default=24)
    ap.add_argument("--chunk", type=int, default=128)
    a = ap.parse_args()
    scene = lowpoly_atrium()
    r = Renderer(create_context(), RenderSettings(width=64, height=64, vpls=1024), scene=scene)
    r.render_frame(scene)
    vpls = r.frame.vpls.read()
    lit = np.flatnonzero(vpls["flux"].any(1))
    pick = np.random.default_rng(0).choice(lit, min(a.vpls, len(lit)), replace=False)
    tris = np.concatenate([(m.world_positions()[m.indices]) for m in scene.meshes]).astype(
        np.float64
    )
    areas = np.linalg.norm(np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0]), axis=1)
    orders = {"culled, scene order": np.arange(len(tris)),
              "culled, largest first": np.argsort(-areas, kind="stable")}  # fmt: skip
    total: dict[str, int] = {}
    for i in pick:
        res = one_vpl(tris, vpls["position"][i].astype(np.float64),
                      vpls["normal"][i].astype(np.float64), a.size, a.chunk, orders)  # fmt: skip
        for k, v in res.items():
            total[k] = total.get(k, 0) + v
    base = total["box texels"]
    print(f"low-poly atrium, {len(tris)} triangles, {a.size}² maps, {len(pick)} VPLs, "
          f"chunks of {a.chunk}: ray tests per VPL")  # fmt: skip
    for k, v in total.items():
        print(f"  {k}: {v / len(pick):.0f} ({v / base:.3f} of the build's)")


if __name__ == "__main__":
    main()
