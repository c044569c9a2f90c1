"""Fast indirect light: tiled and interleaved compute gathers, half resolution, and the
VPL samplers, against brute force and statistics."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from helpers import (
    brute_force_irradiance,
    gbuffer_arrays,
    render,
    rerun_after,
    run_stage,
    vpl_data,
)
from rsmgi import Renderer, RenderSettings
from rsmgi.passes.gather import TiledGather
from rsmgi.passes.stage import CLAMP_CAP
from rsmgi.passes.vpl import VplBuffer
from rsmgi.pipeline import read_texture
from rsmgi.scene import Camera, Material, Scene, SpotLight, load, quad
from rsmgi.settings import FrameParams


def random_gbuffer(ctx, w, h, rng):
    pos = np.concatenate([rng.uniform(-1, 1, (h, w, 3)), np.ones((h, w, 1))], -1)
    pos[rng.uniform(size=(h, w)) < 0.1, 3] = 0.0  # some background pixels
    nrm = rng.normal(size=(h, w, 3))
    nrm /= np.linalg.norm(nrm, axis=-1, keepdims=True)
    nrm4 = np.concatenate([nrm, np.zeros((h, w, 1))], -1)

    class G:
        position = ctx.texture((w, h), 4, np.flipud(pos).astype("f4").tobytes(), dtype="f4")
        normal = ctx.texture((w, h), 4, np.flipud(nrm4).astype("f2").tobytes(), dtype="f2")

    gb = {
        "position": pos[..., :3],
        "normal": nrm4[..., :3].astype(np.float16).astype(float),
        "covered": pos[..., 3] > 0,
    }
    return G, gb


def random_vpls(ctx, n, rng) -> tuple[VplBuffer, dict]:
    p = rng.uniform(-1.2, 1.2, (n, 3))
    nr = rng.normal(size=(n, 3))
    nr /= np.linalg.norm(nr, axis=1, keepdims=True)
    flux = rng.uniform(0, 1, (n, 3)) / n
    flux[::7] = 0.0
    exitance = rng.uniform(0.5, 5.0, n).astype(np.float32)  # discs of up to 8 cm, cap 10 cm
    data = vpl_data(n)
    data[:, 0, :3], data[:, 1, :3], data[:, 2, :3], data[:, 2, 3] = p, nr, flux, 1e9
    data[:, 0, 3] = exitance
    mean_flux = 0.002
    vpls = {
        "position": p,
        "normal": nr,
        "flux": flux,
        "radius": np.full(n, 1e9),
        "exitance": exitance,
        "mean_flux": mean_flux,
    }
    stats = ctx.buffer(np.array([mean_flux, n, 0, 0], np.float32).tobytes())
    return VplBuffer(ctx.buffer(data.tobytes()), n, 1, stats), vpls


@pytest.mark.parametrize("clamp", [0.05, None])  # global, or each VPL's disc
@pytest.mark.parametrize("size", [(37, 23), (64, 48), (16, 16)])
def test01_tiled_equals_brute_force_on_random_gbuffers(ctx, size, clamp):
    rng = np.random.default_rng(size[0])
    w, h = size
    g, gb = random_gbuffer(ctx, w, h, rng)
    vpl_buffer, vpls = random_vpls(ctx, 300, rng)  # not a multiple of the batch size
    f, _ = run_stage(
        ctx,
        TiledGather,
        {"gbuffer": g, "vpls": vpl_buffer},
        ("irradiance",),
        sphere=(np.array([0.1, -0.2, 0.3]), 1.0),
        params=FrameParams(clamp_distance=clamp),
        width=w,
        height=h,
    )
    got = read_texture(f["irradiance"])
    cap = CLAMP_CAP * 1.0  # of the sphere's radius
    expected = brute_force_irradiance(gb, vpls, clamp, cut=False, cap=cap)
    np.testing.assert_allclose(got, expected, rtol=2e-4, atol=2e-5 * expected.max())


def test01b_tiled_stays_exact_where_a_vpl_nearly_touches_the_pixels(ctx):
    # Pixels 0.1–10 mm from a VPL 2 m from the origin: float32 |x|² + |y|² − 2x·y would
    # lose everything here; the clamp must still bound the term by Φ/(π d_min²).
    rng = np.random.default_rng(5)
    w, h = 32, 16
    y = np.array([2.0, 0.3, -1.0])
    offsets = rng.normal(size=(h, w, 3))
    offsets *= (10 ** rng.uniform(-4, -2, (h, w)) / np.linalg.norm(offsets, axis=-1))[..., None]
    pos = np.concatenate([y + offsets, np.ones((h, w, 1))], -1)
    nrm = np.concatenate(
        [-offsets / np.linalg.norm(offsets, axis=-1, keepdims=True), np.zeros((h, w, 1))], -1
    )  # facing the VPL

    class G:
        position = ctx.texture((w, h), 4, np.flipud(pos).astype("f4").tobytes(), dtype="f4")
        normal = ctx.texture((w, h), 4, np.flipud(nrm).astype("f2").tobytes(), dtype="f2")

    gb = {
        "position": pos[..., :3].astype(np.float32).astype(float),
        "normal": nrm[..., :3].astype(np.float16).astype(float),
        "covered": pos[..., 3] > 0,
    }
    data = vpl_data(1)
    data[0, 0, :3], data[0, 1, :3], data[0, 2, :3] = y, (0.0, 0.0, 1.0), 1.0
    vpls = {
        "position": y[None],
        "normal": np.array([[0.0, 0.0, 1.0]]),
        "flux": np.ones((1, 3)),
        "radius": np.array([1e9]),
        "exitance": np.array([1.0]),
        "mean_flux": 0.0,
    }
    clamp = 0.05
    f, _ = run_stage(
        ctx,
        TiledGather,
        {"gbuffer": G, "vpls": VplBuffer(ctx.buffer(data.tobytes()), 1, 1)},
        ("irradiance",),
        params=FrameParams(clamp_distance=clamp),
        width=w,
        height=h,
    )
    got = read_texture(f["irradiance"])
    expected = brute_force_irradiance(gb, vpls, clamp, cut=False)
    assert got.max() <= 1.0 / (np.pi * clamp**2) * 1.001
    np.testing.assert_allclose(got, expected, rtol=1e-3, atol=1e-6)


@pytest.mark.parametrize("name", ["spheres", "cornell"])
def test02_tiled_equals_brute_force_on_builtin_scenes(ctx, name):
    scene = load(name)
    r = render(ctx, scene, width=75, height=50, vpls=256, indirect="tiled")
    cap = CLAMP_CAP * scene.bounding_sphere()[1]
    vpls = r.frame.vpls.read()
    expected = brute_force_irradiance(gbuffer_arrays(r), vpls, cut=False, cap=cap)
    got = read_texture(r.frame["irradiance-far"])  # the VPLs' sum, before the near field
    np.testing.assert_allclose(got, expected, rtol=1e-3, atol=1e-5 * expected.max())


def test03_tiled_equals_uncut_splatting(ctx):
    a = render(ctx, load("cornell"), width=64, height=64, vpls=256, indirect="tiled")
    b = render(
        ctx, load("cornell"), width=64, height=64, vpls=256, indirect="splat", splat_threshold=1e-9
    )
    np.testing.assert_allclose(a.read("indirect"), b.read("indirect"), rtol=2e-3, atol=1e-6)


# Stated tolerance: interleaved (K = 4) is within 3% of tiled in mean absolute relative
# error over pixels with more than 1% of the peak indirect light, at 640×480 and up (the
# filter's footprint is a fixed number of pixels, so the error shrinks with resolution).
@pytest.mark.parametrize("name", ["spheres", "cornell", "wall"])
def test04_interleaved_is_within_3_percent_of_tiled(ctx, name):
    images = {}
    for mode in ("tiled", "interleaved"):
        images[mode] = render(  # the same grid VPLs: only the interleaving differs
            ctx, load(name), width=640, height=480, vpls=1024, indirect=mode, vpl_sampling="grid"
        ).read("indirect")
    ref, got = images["tiled"].mean(-1), images["interleaved"].mean(-1)
    lit = ref > 0.01 * ref.max()
    mare = (np.abs(got - ref)[lit] / ref[lit]).mean()
    assert mare <= 0.03, f"{name}: {mare:.4f}"
    assert abs(got.sum() / ref.sum() - 1) < 0.01


def two_planes_scene() -> Scene:
    """A near plane over the left half of the view, a far plane behind it."""
    white = Material((0.8, 0.8, 0.8))
    near = quad((-3, -2, 1), (3, 0, 0), (0, 4, 0), white, "near")  # x in [-3, 0], z = 1
    far = quad((-4, -3, -2), (8, 0, 0), (0, 6, 0), white, "far")  # z = -2
    return Scene(
        [near, far],
        Camera(eye=(0, 0, 5), target=(0, 0, 0), fov_y=50),
        SpotLight(position=(0, 0, 4), direction=(0, 0, -1), intensity=(1, 1, 1)),
        name="two_planes",
    )


def test05_half_resolution_upsampling_does_not_bleed_across_depth_edges(ctx):
    results = {}
    for scale in (1.0, 0.5):
        r = Renderer(
            ctx,
            RenderSettings(
                width=96,
                height=64,
                vpls=1,
                indirect="tiled",
                indirect_scale=scale,
                clamp_distance=0.01,
            ),
        )
        scene = two_planes_scene()
        r.render_frame(scene)
        f = r.frame
        # One VPL between the planes that faces the far plane: the near plane gets nothing.
        data = vpl_data(1)
        data[0, 0, :3], data[0, 1, :3], data[0, 2, :3] = (-1.0, 0.0, -1.0), (0, 0, -1), 1.0
        f.vpls.buffer.write(data.tobytes())
        rerun_after(r, "vpls")  # the indirect stages on the injected VPL
        results[scale] = read_texture(f.irradiance).mean(-1)
        pos = gbuffer_arrays(r)["position"]
    near = pos[..., 2] > 0
    full, half = results[1.0], results[0.5]
    assert near.any() and (~near).any()
    assert (full[near] == 0).all() and (half[near] == 0).all()  # no light onto the near plane
    # Far-plane pixels right at the edge keep their light (no dark halo from near samples).
    edge = ~near & np.roll(near, 1, axis=1)
    assert edge.sum() > 10
    assert (half[edge] >= 0.8 * full[edge]).all()
    edge &= full > 0
    assert np.median(np.abs(half[edge] / full[edge] - 1)) < 0.02


def _energy(r: Renderer, scene: Scene, seed: int | None = None) -> float:
    if seed is None:
        r.render_frame(scene)
    else:
        r.render_frame(scene, seed=seed)
    return float(r.read("indirect").sum())


def _reseeded_energy(r: Renderer, seed: int) -> float:
    """The indirect light's sum with the last frame's VPLs drawn again from `seed`: the
    stages from the sampler on run again (the RSM and G-buffer before it read no seed)."""
    f = r.frame
    f.params = f.resources["params"] = replace(f.params, seed=seed)
    rerun_after(r, "gbuffer")
    return float(r.read("indirect").sum())


# Seeds per sampler (the spread of one seed's energy, measured at this size: 1.8% for
# importance, 5.8% for jitter), for standard errors of 0.06% and 0.19%. The dense grid's
# clamps are likely not those of 256 VPLs (a VPL's disc grows with its share of the RSM):
# importance sampling reads about 0.2% low, 3 standard errors, inside both bounds.
SEEDS = {"importance": 1000, "jitter": 900}


@pytest.mark.parametrize("sampler", ["importance", "jitter"])
def test06_stochastic_samplers_are_unbiased_over_seeds(ctx, sampler):
    scene = load("spheres")
    common = {"width": 32, "height": 24, "rsm_size": 64, "indirect": "tiled"}
    dense = _energy(Renderer(ctx, RenderSettings(vpls=4096, **common)), scene)  # every texel
    r = Renderer(ctx, RenderSettings(vpls=256, vpl_sampling=sampler, **common))
    # Drawing again from a seed is the frame of that seed, to the bit.
    first = _energy(r, scene, seed=SEEDS[sampler])
    energies = [_reseeded_energy(r, seed) for seed in range(SEEDS[sampler])]
    assert _reseeded_energy(r, SEEDS[sampler]) == first
    mean, sem = np.mean(energies), np.std(energies) / np.sqrt(len(energies))
    # Unbiased: the mean over seeds matches the dense grid within 1%, and within 4 standard
    # errors of the mean (a real bias would show as a shift beyond that).
    assert sem < 0.0025 * dense  # 1% is at least 4 standard errors
    assert abs(mean / dense - 1) < 0.01
    assert abs(mean - dense) < 4 * sem
    assert np.std(energies) > 0  # the seed does change the VPLs


def test07_importance_sampling_never_picks_a_texel_without_flux(ctx):
    scene = load("spheres")  # the RSM's corners lie outside the cone: zero flux there
    r = Renderer(
        ctx,
        RenderSettings(
            width=16, height=16, vpls=256, rsm_size=64, vpl_sampling="importance", indirect="tiled"
        ),
    )
    grid = render(ctx, scene, width=16, height=16, vpls=256, rsm_size=64, vpl_sampling="grid")
    assert (grid.frame.vpls.read()["flux"].max(1) == 0).any()  # the grid does hit them
    total = read_texture(grid.frame.rsm.flux).reshape(-1, 3).max(1).sum()
    for seed in range(20):
        r.render_frame(scene, seed=seed)
        v = r.frame.vpls.read()
        assert (v["flux"].max(1) > 0).all()
        # Every VPL carries the same share of the sampled measure (each texel's largest
        # channel): total / N.
        np.testing.assert_allclose(v["flux"].max(1), total / 256, rtol=1e-3)


@pytest.mark.parametrize("size", [16, 32, 64, 1024])  # 1, 2, 2 and 3 dispatches
def test07b_the_luminance_pyramid_is_every_level_of_2x2_sums(ctx, size):
    """Each level of the importance sampler's pyramid, several to a dispatch, against the
    same float32 sums in numpy (x first, then y), to the bit."""
    from types import SimpleNamespace

    from rsmgi.passes.vpl import LuminancePyramid

    rng = np.random.default_rng(size)
    flux = rng.uniform(-0.2, 1.0, (size, size, 4)).astype(np.float32)  # < 0 counts as 0
    normal = np.zeros((size, size, 4), np.float32)
    normal[..., 3] = rng.uniform(size=(size, size)) > 0.3  # w = 0: the light saw nothing
    rsm = SimpleNamespace(
        size=size,
        flux=ctx.texture((size, size), 4, flux.tobytes(), dtype="f4"),
        normal=ctx.texture((size, size), 4, normal.tobytes(), dtype="f4"),
    )
    pyramid = LuminancePyramid(ctx)
    texture = pyramid.build(rsm)
    want = np.where(normal[..., 3] != 0, np.maximum(flux[..., :3], 0).max(-1), 0)
    want = want.astype(np.float32)
    for level in range(pyramid.levels):
        n = size >> level
        got = np.frombuffer(texture.read(level=level), np.float32).reshape(n, n)
        np.testing.assert_array_equal(got, want, err_msg=f"level {level}")
        want = ((want[0::2, 0::2] + want[0::2, 1::2]) + want[1::2, 0::2]) + want[1::2, 1::2]
    assert want.size == 0 or size == 1
    for t in (rsm.flux, rsm.normal, texture):
        t.release()
    assert ctx.error == "GL_NO_ERROR"


@pytest.mark.parametrize("sampler", ["grid", "importance"])
def test08_interleaved_vpl_subsets_each_cover_the_whole_rsm(ctx, sampler):
    r = render(
        ctx,
        load("cornell"),
        width=16,
        height=16,
        vpls=1024,
        indirect="interleaved",
        vpl_sampling=sampler,
    )
    v = r.frame.vpls.read()
    subsets = v["position"].reshape(16, 64, 3)
    spread = subsets.max(1) - subsets.min(1)
    assert (spread > 0.75 * spread.max(0)).all()  # no subset is a narrow strip


@pytest.mark.parametrize("k", [2, 4])
def test09_the_compact_gbuffer_gives_back_positions_and_normals(ctx, k):
    """The interleaved gather's compact G-buffer (passes/compact.py): distance along the
    pixel's ray and a packed normal, de-interleaved by K, give back the G-buffer's
    positions to float rounding and its normals to the packing's 0.05°."""
    from rsmgi.pipeline import read_texture

    scene = load("cornell")
    r = render(ctx, scene, width=75, height=50, vpls=64, indirect="interleaved", interleave=k,
               compact="on")  # fmt: skip
    packed = r.frame["gbuffer-compact"]
    w, h = packed.size
    sw, sh = packed.sub_size
    raw = np.frombuffer(packed.texture.read(), np.float32).reshape(sh * k, sw * k, 2)
    y, x = np.mgrid[0:h, 0:w]
    g = raw[(y % k) * sh + y // k, (x % k) * sw + x // k].astype(np.float64)  # GL rows
    pos = np.frombuffer(r.frame["gbuffer"].position.read(), np.float32).reshape(h, w, 4)
    normal = np.flipud(read_texture(r.frame["gbuffer"].normal))[..., :3].astype(np.float64)
    covered = pos[..., 3] != 0
    np.testing.assert_array_equal(covered, g[..., 0] > 0)
    camera = r.frame["camera"]
    ndc = np.stack([(x + 0.5) / w * 2 - 1, (y + 0.5) / h * 2 - 1, np.ones_like(x)], -1)
    rays = ndc @ camera.ray_matrix().T
    rays /= np.linalg.norm(rays, axis=-1, keepdims=True)
    back = camera.eye + g[..., :1] * rays
    radius = scene.bounding_sphere()[1]
    assert np.abs(back - pos[..., :3])[covered].max() < 1e-5 * radius
    qx = np.floor(g[..., 1] / 4096.0)
    o = np.stack([qx, g[..., 1] - qx * 4096.0], -1) / 4095.0 * 2.0 - 1.0
    n = np.concatenate([o, 1.0 - np.abs(o).sum(-1, keepdims=True)], -1)
    neg = n[..., 2] < 0
    n[neg, :2] = ((1.0 - np.abs(o[..., ::-1])) * np.where(o >= 0, 1.0, -1.0))[neg]
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    m = normal[covered] / np.linalg.norm(normal[covered], axis=-1, keepdims=True)
    cos = (n[covered] * m).sum(-1)
    assert np.degrees(np.arccos(np.clip(cos, -1, 1))).max() < 0.1  # half floats + packing
    r.release()
    assert ctx.error == "GL_NO_ERROR"


@pytest.mark.parametrize("visibility", ["none", "ism"])
def test10_the_compact_gbuffer_gives_the_same_picture(ctx, visibility):
    """`--compact on` against `off`: the interleaved gather and filter see the same
    surfaces, to float rounding and the normal's packing."""
    images = []
    for compact in ("on", "off"):
        r = render(ctx, load("cornell"), width=96, height=72, vpls=256, indirect="interleaved",
                   visibility=visibility, compact=compact)  # fmt: skip
        assert ("compact" in [s.spec.name for s in r.stages]) == (compact == "on")
        gather = r.stage("indirect")  # the plain gather, which reads it (cornell: no gloss)
        assert type(gather).__name__ == "InterleavedGather"
        assert ("compact" in gather.spec.inputs) == (compact == "on")
        images.append(r.read_display().astype(np.float64))
        r.release()
    d = np.abs(images[0] - images[1])
    assert images[0].std() > 10
    assert d.mean() <= 0.5 and np.percentile(d, 99.5) <= 6  # test_golden.py's tolerance
    assert ctx.error == "GL_NO_ERROR"


def interleave_filter_reference(raw, pos, nrm, eye, k):
    """The geometry-aware tent (gather_filter.glsl) in numpy: rows first, each pixel
    summing the neighbours on its surface, the row sums rounded to half floats, then
    columns. Arrays (H, W, C), top row first."""
    from rsmgi.passes.gather import FILTER_NORMAL_COS, FILTER_PLANE_TOLERANCE

    valid = pos[..., 3] != 0
    tol = FILTER_PLANE_TOLERANCE * np.linalg.norm(pos[..., :3] - eye, axis=-1)

    def shifted(a, t, axis, fill=0.0):
        out = np.full_like(a, fill)
        n = a.shape[axis]
        src = [slice(None)] * a.ndim
        dst = [slice(None)] * a.ndim
        src[axis], dst[axis] = slice(max(t, 0), n + min(t, 0)), slice(max(-t, 0), n - max(t, 0))
        out[tuple(dst)] = a[tuple(src)]
        return out

    def sums(signal, axis):
        total, weight = np.zeros_like(signal), np.zeros(valid.shape)
        for t in range(1 - k, k):
            y, m = shifted(pos, t, axis), shifted(nrm, t, axis)
            plane = np.abs((nrm * (y[..., :3] - pos[..., :3])).sum(-1)) <= tol
            ok = valid & (y[..., 3] != 0) & plane & ((nrm * m).sum(-1) >= FILTER_NORMAL_COS)
            w = (k - abs(t)) * ok
            total += w[..., None] * shifted(signal, t, axis)
            weight += w
        out = total / np.maximum(weight, 1.0)[..., None]
        out[~valid] = 0.0
        return out

    rows = sums(raw, 1).astype(np.float16).astype(np.float64)
    return sums(rows, 0)


@pytest.mark.parametrize("k", [2, 4, 7])
def test11_the_interleave_filter_is_its_separable_tent(ctx, k):
    """The filter (two passes over strips staged in shared memory) is the geometry-aware
    tent, rows then columns, on a frame's G-buffer and a random signal, at a size that
    no strip divides, for K whose aprons span one to six pixels."""
    from helpers import raw_texture
    from rsmgi.passes.gather import InterleaveFilter

    w, h = 83, 61
    r = render(ctx, load("cornell"), width=w, height=h, vpls=16, indirect="interleaved")
    f = r.frame
    rng = np.random.default_rng(k)
    raw = np.concatenate([rng.uniform(0, 4, (h, w, 3)), np.zeros((h, w, 1))], -1)
    texture = ctx.texture((w, h), 4, np.flipud(raw).astype("f2").tobytes(), dtype="f2")
    inputs = {"raw": texture, "gbuffer": f.gbuffer, "camera": f["camera"]}
    out, _ = run_stage(ctx, InterleaveFilter, inputs, ("irradiance",), width=w, height=h, k=k)
    got = raw_texture(out["irradiance"])[..., :3]
    pos, nrm = raw_texture(f.gbuffer.position), raw_texture(f.gbuffer.normal)[..., :3]
    expect = interleave_filter_reference(raw[..., :3].astype(np.float16), pos, nrm,
                                         np.asarray(f["camera"].eye, np.float64), k)  # fmt: skip
    # Where a neighbour sits on the plane tolerance's edge float32 and float64 may differ.
    close = np.isclose(got, expect, rtol=2e-3, atol=1e-4).all(-1)
    assert close.mean() > 0.995, f"{(~close).sum()} of {close.size} pixels differ"
    assert np.abs(got - raw[..., :3]).mean() > 0.1  # the filter smoothed the signal
    texture.release()
    r.release()
    assert ctx.error == "GL_NO_ERROR"


def test12_the_compact_measurement_times_the_gather_that_reads_it(ctx):
    """`--compact auto` times the gather and filter with the compact G-buffer against
    without: in its config the gather itself reads it (the one-pass glossy gather, which
    `--glossy auto` plans without a scene, does not)."""
    from rsmgi.passes.autotune import compact_config
    from rsmgi.passes.factory import plan

    for compact in ("on", "off"):
        frame, _ = plan(compact_config(320, 180, compact))
        gather = next(s for s in frame if s.name == "indirect")
        assert gather.cls.__name__ == "InterleavedGather"
        assert ("compact" in gather.inputs) == (compact == "on")


def test20_a_tile_s_subsets_run_as_consecutive_groups_within_gl_s_limit():
    """The gathers' work groups: the K² VPL subsets of each screen tile consecutive along x
    (gather_uniforms.glsl gather_group), every (tile, subset) pair exactly once; a size whose
    groups along x pass GL's 65535 (only narrow tuning shapes reach it) is refused."""
    from rsmgi.errors import InputError
    from rsmgi.passes.defines import MAX_GROUPS_X
    from rsmgi.passes.gather import gather_groups

    for (w, h), k, tile in (((1920, 1080), 4, (16, 8, 2)), ((37, 26), 3, (16, 16, 1))):
        gx, gy = gather_groups((w, h), k, tile)
        tiles_x = math.ceil(math.ceil(w / k) / tile[0])
        assert gx == tiles_x * k * k
        assert gy == math.ceil(math.ceil(h / k) / (tile[1] * tile[2]))
        # gather_group's mapping, in numpy: x -> (tile, subset)
        x = np.arange(gx)
        pairs = set(zip((x // (k * k)).tolist(), (x % (k * k)).tolist(), strict=True))
        assert pairs == {(t, s) for t in range(tiles_x) for s in range(k * k)}
    assert gather_groups((16384, 8), 8, (16, 8, 2))[0] <= MAX_GROUPS_X
    with pytest.raises(InputError, match="RSMGI_GATHER_TILE"):
        gather_groups((16384, 8), 8, (2, 1, 1))
