"""Imperfect shadow maps: the paraboloid mapping, pull-push, occlusion, and the wall leak."""

from __future__ import annotations

import copy

import numpy as np
import pytest

from helpers import gbuffer_arrays, ism_basis, rerun_after, vpl_data
from rsmgi import Renderer, RenderSettings
from rsmgi.gpu import shaders
from rsmgi.passes.defines import ISM_TRIANGLE_VEC4S
from rsmgi.pipeline import read_texture
from rsmgi.scene import Camera, Material, Scene, SpotLight, load, quad

# A test harness around the package's own ism.glsl: direction -> texel -> direction.
ROUNDTRIP = (
    """#version 430
layout(local_size_x = 64) in;
layout(std430, binding = 0) buffer Io { vec4 io[]; };
uniform int u_size;
#line 1
"""
    + shaders.resolve("ism.glsl")
    + """
void main() {
    int i = int(gl_GlobalInvocationID.x);
    vec3 n = normalize(io[2 * i + 1].xyz), t, b;
    ism_basis(n, t, b);
    vec3 w = io[2 * i].xyz;  // a world direction in n's hemisphere
    vec3 local = vec3(dot(w, t), dot(w, b), dot(w, n));
    ivec2 texel = ism_texel(0, local, u_size, 1);
    vec3 back = paraboloid_decode((vec2(texel) + 0.5) / float(u_size));
    io[2 * i] = vec4(back.x * t + back.y * b + back.z * n, 0.0);
    io[2 * i + 1] = vec4(dot(t, b), dot(t, n), dot(b, n), dot(t, t) + dot(b, b));
}
"""
)


def test01_paraboloid_mapping_round_trips_directions_to_texels_and_back(ctx):
    rng = np.random.default_rng(3)
    n = rng.normal(size=(4096, 3))
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    w = rng.normal(size=(4096, 3))
    w /= np.linalg.norm(w, axis=1, keepdims=True)
    w *= np.sign((w * n).sum(1))[:, None]  # into n's hemisphere
    io = np.zeros((4096, 2, 4), np.float32)
    io[:, 0, :3], io[:, 1, :3] = w, n
    buf = ctx.buffer(io.tobytes())
    prog = ctx.compute_shader(ROUNDTRIP)
    size = 64
    prog["u_size"] = size
    buf.bind_to_storage_buffer(0)
    prog.run(4096 // 64)
    out = np.frombuffer(buf.read(), np.float32).reshape(4096, 2, 4)
    back, basis = out[:, 0, :3], out[:, 1]
    np.testing.assert_allclose(basis[:, :3], 0, atol=1e-5)  # t, b, n orthogonal
    np.testing.assert_allclose(basis[:, 3], 2, atol=1e-5)  # t, b unit
    angle = np.degrees(np.arccos(np.clip((back * w).sum(1), -1, 1)))
    # A texel of the 64² paraboloid spans at most 2·(180°/64)·√2/2 ≈ 4° at the rim.
    assert angle.max() < 4.0 and np.median(angle) < 1.5


def occluder_scene() -> Scene:
    white = Material((0.8, 0.8, 0.8))
    floor = quad((-2.5, 0, 2.5), (5, 0, 0), (0, 0, -5), white, "floor")
    card = quad((-0.5, 0.5, 0.5), (1, 0, 0), (0, 0, -1), white, "card")  # faces up
    return Scene(
        [floor, card],
        Camera(eye=(3.0, 1.6, 3.0), target=(0, 0, 0), fov_y=70),
        SpotLight(position=(0, 3, 0), direction=(0, -1, 0), intensity=(1, 1, 1)),
        name="occluder",
    )


def one_vpl_irradiance(
    r: Renderer, scene: Scene, position=(0.0, 1.0, 0.0), normal=(0.0, -1.0, 0.0)
) -> np.ndarray:
    """Irradiance (mean of RGB) from one unit VPL at `position` facing `normal` (by default
    1 m above the floor, facing down)."""
    r.render_frame(scene)
    data = vpl_data(1)  # a diffuse VPL (a zero lobe would be a glossy one, lit from nowhere)
    data[0, 0, :3], data[0, 1, :3], data[0, 2, :3] = position, normal, 1.0
    data[0, 2, 3] = 20.0  # its light volume's radius, for the splats: the whole scene
    r.frame.vpls.buffer.write(data.tobytes())
    rerun_after(r, "vpls")  # the ISM (if any) and the gather on the injected VPL
    return read_texture(r.frame["irradiance-far"]).mean(-1)  # the VPL alone, no near field


def card_regions(r: Renderer, lit: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The floor pixels in the card's shadow from one_vpl_irradiance's default VPL, and
    those well beside it that the VPL lights."""
    gb = gbuffer_arrays(r)
    pos = gb["position"]
    on_floor = gb["covered"] & (np.abs(pos[..., 1]) < 1e-3)
    reach = np.maximum(np.abs(pos[..., 0]), np.abs(pos[..., 2]))
    behind = on_floor & (reach < 0.7)  # the card's shadow on the floor has half-size 1
    beside = on_floor & (reach > 1.5) & (lit > 0)
    assert behind.sum() > 30 and beside.sum() > 300
    return behind, beside


def test02_a_vpl_behind_an_opaque_card_lights_nothing_behind_it_and_all_beside(ctx):
    scene = occluder_scene()
    common = {"width": 128, "height": 96, "vpls": 1, "ism_points": 16384, "ism_size": 32}
    lit = one_vpl_irradiance(Renderer(ctx, RenderSettings(**common)), scene)
    r = Renderer(ctx, RenderSettings(visibility="ism", **common))
    seen = one_vpl_irradiance(r, scene)
    behind, beside = card_regions(r, lit)
    assert (seen[behind] == 0).all()
    assert np.median(seen[beside] / lit[beside]) == 1.0
    assert (seen[beside] / lit[beside]).mean() > 0.9  # a few texels over-occlude
    # Move the card aside: its shadow moves with it (points follow the transform).
    scene.meshes[1].transform = scene.meshes[1].transform.copy()
    scene.meshes[1].transform[0, 3] = 3.0
    moved = one_vpl_irradiance(r, scene)
    assert (moved[behind] > 0).all()


def test03_pull_push_closes_a_sparsely_sampled_plane(ctx, monkeypatch):
    from rsmgi.passes import ism as ism_pass

    # The multi-pass build, whose splat atlas can be read before the pull-push
    # (test07: the one-dispatch build makes the same maps).
    monkeypatch.setattr(ism_pass, "ISM_BUILD_MAX_SIZE", 0)
    scene = occluder_scene()
    scene.meshes = scene.meshes[:1]  # the floor alone
    r = Renderer(
        ctx,
        RenderSettings(width=16, height=16, vpls=1, visibility="ism", ism_points=256, ism_size=32),
    )
    r.render_frame(scene)
    f = r.frame
    data = vpl_data(1)
    data[0, 0, :3], data[0, 1, :3], data[0, 2, :3] = (0.0, 1.0, 0.0), (0, -1, 0), 1.0
    f.vpls.buffer.write(data.tobytes())
    rerun_after(r, "vpls")
    ism = f.ism
    raw = np.frombuffer(r.stage("ism").atlas.read(), np.uint32).reshape(32, 32)
    depth = np.frombuffer(ism.texture.read(), np.float32).reshape(32, 32)
    # Texel centres as directions; those within 60° of the normal hit the 5 m floor.
    st = (np.stack(np.meshgrid(np.arange(32), np.arange(32)), -1) + 0.5) / 32
    uv = st * 2 - 1
    r2 = (uv**2).sum(-1)
    cos = (1 - r2) / (1 + r2)
    inside = (r2 < 1) & (cos > np.cos(np.radians(60)))
    empty_before = (raw == 0xFFFFFFFF) & inside
    assert empty_before.sum() > 10  # 64 points a map leave holes
    assert (depth[inside] > 0).all()  # pull-push closed them
    expected = 1.0 / cos  # the VPL is 1 m above the plane, distance along the texel centre
    rel = (depth[inside] - expected[inside]) / expected[inside]
    # A splatted texel keeps the nearest point over its footprint (a little nearer than its
    # centre's distance); a filled hole takes the mean of its coarser neighbourhood, which
    # near the rim, where 1/cos grows fast, reads farther.
    assert np.median(np.abs(rel)) < 0.15
    assert np.percentile(np.abs(rel), 90) < 0.35


def test04_wall_blocks_the_leak_and_keeps_the_lit_side(ctx):
    # Stated bounds (issue): behind the wall at most 10% of the light without visibility;
    # the lit side changes by less than 15%.
    images = {}
    for vis in ("none", "ism"):
        r = Renderer(ctx, RenderSettings(width=160, height=120, vpls=1024, visibility=vis))
        r.render_frame(load("wall"))
        images[vis] = r.read("indirect")
    w = 160
    left = images["ism"][:, : w // 2].sum() / images["none"][:, : w // 2].sum()
    right = images["ism"][:, w // 2 :].sum() / images["none"][:, w // 2 :].sum()
    assert right <= 0.10, right
    assert abs(left - 1) < 0.15, left


def test05_view_ism_shows_the_atlas(ctx):
    r = Renderer(ctx, RenderSettings(width=64, height=64, vpls=64, visibility="ism"))
    r.render_frame(load("cornell"))
    shown = np.flipud(r.read("ism")[..., 0])  # the atlas resampled (nearest), GL rows
    t = r.frame.ism.texture
    atlas = np.frombuffer(t.read(), np.float32).reshape(t.size[1], t.size[0])
    rows = ((np.arange(64) + 0.5) / 64 * atlas.shape[0]).astype(int)
    cols = ((np.arange(64) + 0.5) / 64 * atlas.shape[1]).astype(int)
    np.testing.assert_array_equal(shown, atlas[rows][:, cols])
    assert (shown > 0).mean() > 0.3
    img = r.read_display("ism")
    assert img.shape == (64, 64, 3) and img.std() > 5


def test06_rasterized_point_splats_make_the_same_maps_as_compute_atomics(ctx):
    atlases = {}
    for splat in ("compute", "raster"):
        r = Renderer(
            ctx,
            RenderSettings(
                width=32,
                height=32,
                vpls=64,
                visibility="ism",
                ism_points=8192,
                ism_size=16,
                ism_splat=splat,
                ism_triangles=0,  # the raster splat draws points only
            ),
        )
        r.render_frame(load("cornell"))
        atlases[splat] = np.frombuffer(r.frame.ism.texture.read(), np.float32)
    assert (atlases["compute"] > 0).mean() > 0.3
    np.testing.assert_array_equal(atlases["compute"], atlases["raster"])


def test07_the_one_dispatch_build_makes_the_multi_pass_builds_maps(ctx, monkeypatch):
    """Splat and pull-push in shared memory (ism_build.glsl) against the multi-pass build
    (global atomics, one dispatch per pyramid level): the same arithmetic, so the same
    bits, for every map size that fits and a VPL count that is not a power of two, with
    the fused build reading 1 (llvmpipe's), 3 or 4 (a GPU's) points before it splats."""
    from rsmgi.passes import ism

    defines, fits = ism.DEFINES, ism.ISM_BUILD_MAX_SIZE  # before the loop patches them
    # (map size, the fused build's queue of near splats): 2 entries overflow it at once
    for size, queue in ((8, None), (32, None), (32, 2), (64, None)):
        atlases = {}
        for limit, unroll in ((fits, 1), (fits, 3), (fits, 4), (0, 1)):
            monkeypatch.setattr(ism, "build_unroll", lambda ctx, u=unroll: u)
            monkeypatch.setattr(ism, "ISM_BUILD_MAX_SIZE", limit)
            monkeypatch.setattr(
                ism, "DEFINES", defines if queue is None else {**defines, "ISM_NEAR_QUEUE": queue}
            )
            settings = RenderSettings(
                width=32, height=32, vpls=49, visibility="ism", ism_points=8192, ism_size=size,
                ism_triangles=0,  # the multi-pass build draws points only
            )  # fmt: skip
            r = Renderer(ctx, settings)
            r.render_frame(load("cornell"))
            stage = r.stage("ism")
            assert stage.fused == (limit > 0)
            atlases[limit, unroll] = np.frombuffer(r.frame.ism.texture.read(), np.float32)
            r.release()
        assert (atlases[0, 1] > 0).mean() > 0.3
        for u in (1, 3, 4):
            np.testing.assert_array_equal(atlases[fits, u], atlases[0, 1])
    assert ctx.error == "GL_NO_ERROR"


def test08_the_pool_in_stride_order_holds_every_point_once_where_the_stride_puts_it(ctx):
    """Each VPL reads a contiguous run of the pool (ism_splat_common.glsl), which holds
    point k of the meshes' order at k·s⁻¹ mod n: run r, r + 1, ... is points r·s, r·s + s, ..."""
    from rsmgi.passes.ism import _coprime_stride
    from rsmgi.passes.points import SurfacePoints

    scene = load("cornell")
    n = 1000  # not a power of two: the stride is not 1 mod n
    stride = _coprime_stride(n)
    worlds = {}
    for s in (1, stride):
        pool = SurfacePoints(ctx, n, seed=0, stride=s)
        pool.sample(scene)
        pool.move(scene)
        worlds[s] = np.frombuffer(pool.world.read(), np.float32).reshape(n, 8)
        pool.release()
    k = np.arange(n)
    assert len(np.unique(worlds[1][:, :3], axis=0)) == n  # n distinct points
    np.testing.assert_array_equal(worlds[stride][(k * pow(stride, -1, n)) % n], worlds[1])
    run = worlds[stride][(37 + np.arange(50)) % n]  # a VPL's subset starting at 37
    np.testing.assert_array_equal(run, worlds[1][((37 + np.arange(50)) * stride) % n])
    assert ctx.error == "GL_NO_ERROR"


def test09_further_bounces_copy_the_maps_of_earlier_generations(ctx, monkeypatch):
    """With --bounces 2 the last build copies generation 1's maps from ism-1's atlas
    (each subset's first VPLs, passes/bounce.py) and splats only the new generation's,
    which are the maps a full rebuild makes."""
    from rsmgi.passes import ism

    settings = RenderSettings(
        width=32, height=32, vpls=64, bounces=2, visibility="ism", ism_points=8192, ism_size=16
    )
    scene = load("cornell")
    atlases = {}
    full = ism.IsmStage._reuse

    def rebuild_all(self, f, vpls) -> dict:
        return {**full(self, f, vpls), "u_reuse_per": 0}

    for reuse in (True, False):
        if not reuse:
            monkeypatch.setattr(ism.IsmStage, "_reuse", rebuild_all)
        with Renderer(ctx, settings) as r:
            f = r.render_frame(scene)
            vpls, last, first = f["vpls"], f["ism"], f["ism-1"]
            tiles = {}
            for name, a in (("last", last), ("first", first)):
                img = read_texture(a.texture, 1)[::-1]  # bottom row first, as GL's
                s = a.map_size
                rows = img.reshape(-1, s, a.tiles_x, s).transpose(0, 2, 1, 3).reshape(-1, s, s)
                tiles[name] = rows
            atlases[reuse] = (tiles, vpls.k, vpls.generations, vpls.count)
    (tiles, k, generations, count), (rebuilt, *_) = atlases[True], atlases[False]
    per, old_per = count // (k * k), generations[0]
    assert len(generations) == 2 and generations[1] > 0
    for i in range(count):
        s, j = divmod(i, per)
        if j < old_per:  # generation 1: copied from ism-1
            np.testing.assert_array_equal(tiles["last"][i], tiles["first"][s * old_per + j])
        else:  # generation 2: splatted, as a full rebuild does
            np.testing.assert_array_equal(tiles["last"][i], rebuilt["last"][i])
    assert (tiles["last"][:count] > 0).mean() > 0.3
    assert ctx.error == "GL_NO_ERROR"


def test10_the_fused_builds_shared_memory_fits_every_gl_43():
    """Level 0, its pyramid and the near-splat queue of the largest fused map, and the
    counter, within the 32 KiB that GL 4.3 guarantees a work group (ism_build.glsl)."""
    from rsmgi.passes.defines import ISM_BUILD_MAX_SIZE, ISM_NEAR_QUEUE, ISM_TRIANGLE_CHUNK

    side = ISM_BUILD_MAX_SIZE
    used = 4 * side * side + 4 * (side * side // 3 + 1) + 8 * ISM_NEAR_QUEUE + 4
    used += 8 * ISM_TRIANGLE_CHUNK + 4  # the exact triangles' queue and its counter
    assert used <= 32768, used


def test11_the_pool_follows_a_mesh_moved_between_frames_of_one_scene(ctx):
    """The points are moved only when a transform changed (passes/points.py), so moving a
    mesh of the same scene must still move its points, and the maps with them."""
    from rsmgi.scene import translate

    scene = load("cornell")
    settings = RenderSettings(width=32, height=32, vpls=64, visibility="ism", ism_points=4096)
    with Renderer(ctx, settings) as r:
        r.render_frame(scene)
        pool = r.stage("ism").pool
        first = np.frombuffer(pool.world.read(), np.float32).reshape(-1, 8).copy()
        atlas = read_texture(r.frame["ism"].texture, 1).copy()
        r.render_frame(scene)  # nothing moved: the same points, the same maps
        np.testing.assert_array_equal(np.frombuffer(pool.world.read(), np.float32), first.ravel())
        np.testing.assert_array_equal(read_texture(r.frame["ism"].texture, 1), atlas)
        index = max(range(len(scene.meshes)), key=lambda i: scene.meshes[i].world_area())
        scene.meshes[index].transform = translate((0.0, 0.1, 0.0)) @ scene.meshes[index].transform
        r.render_frame(scene)
        moved = np.frombuffer(pool.world.read(), np.float32).reshape(-1, 8)
    of_mesh = first[:, 3] == index  # w: the mesh's index
    assert of_mesh.any() and (~of_mesh).any()
    np.testing.assert_allclose(moved[of_mesh, 1] - first[of_mesh, 1], 0.1, atol=1e-5)
    np.testing.assert_array_equal(moved[~of_mesh], first[~of_mesh])
    assert ctx.error == "GL_NO_ERROR"


def fine_with_plane(monkeypatch, plane: bool) -> None:
    """--ism-quality fine with or without its receiver-plane test, biases alike."""
    from dataclasses import replace

    from rsmgi.passes import ism as ism_pass

    fine = replace(ism_pass.LOOKUPS["fine"], receiver_plane=plane)
    monkeypatch.setitem(ism_pass.LOOKUPS, "fine", fine)


@pytest.mark.parametrize("indirect", ["tiled", "splat"])  # gather.glsl, splat_shade.glsl
def test12_the_receiver_plane_test_keeps_a_bare_floor_from_shadowing_itself(
    ctx, monkeypatch, indirect
):
    # A wall VPL 20 cm above a bare floor sees it at grazing angles: one 3° texel spans
    # depths from 1.6 to 2.7 m at 2 m, far beyond fine's 5% bias. Nothing occludes the
    # floor, so every shadowed pixel is the map's own error.
    scene = occluder_scene()
    scene.meshes = scene.meshes[:1]
    common = {"width": 128, "height": 96, "vpls": 1, "indirect": indirect, "ism_triangles": 0}
    at = ((0.0, 0.2, 0.0), (1.0, 0.0, 0.0))
    lit = one_vpl_irradiance(Renderer(ctx, RenderSettings(**common)), scene, *at)
    shadowed = {}
    for plane in (True, False):
        fine_with_plane(monkeypatch, plane)
        r = Renderer(ctx, RenderSettings(visibility="ism", ism_quality="fine", **common))
        seen = one_vpl_irradiance(r, scene, *at)
        m = lit > 0
        assert m.sum() > 2000
        shadowed[plane] = (seen[m] < 0.5 * lit[m]).mean()
    # Measured on llvmpipe: 3.2% with the test, 54% without it at the same biases.
    assert shadowed[True] < 0.06 and shadowed[False] > 0.3, shadowed
    assert ctx.error == "GL_NO_ERROR"


def test13_the_receiver_plane_test_lights_nothing_behind_an_opaque_card(ctx, monkeypatch):
    # It only ever compares a nearer depth than the receiver's own, so it can pass a
    # surface's own texels, never a 50 cm gap to the card: the shadow behind it is the
    # plain test's, texel for texel (the few pixels lit there are holes between the card's
    # points, the same for both), and the light beside it is no less.
    scene = occluder_scene()
    common = {"width": 128, "height": 96, "vpls": 1, "ism_quality": "fine", "ism_triangles": 0}
    lit = one_vpl_irradiance(Renderer(ctx, RenderSettings(**common)), scene)
    seen = {}
    for plane in (True, False):
        fine_with_plane(monkeypatch, plane)
        r = Renderer(ctx, RenderSettings(visibility="ism", **common))
        seen[plane] = one_vpl_irradiance(r, scene)
    behind, beside = card_regions(r, lit)
    np.testing.assert_array_equal(seen[True][behind], seen[False][behind])
    assert seen[True][behind].sum() < 0.05 * lit[behind].sum()
    ratio = {k: (v[beside] / lit[beside]).mean() for k, v in seen.items()}
    assert ratio[True] > 0.97 and ratio[True] >= ratio[False], ratio
    assert ctx.error == "GL_NO_ERROR"


def test14_every_lookup_site_takes_the_receiver_plane_test(ctx, monkeypatch):
    # The gathers, the glossy gather and the bounce stage each pass their receivers'
    # normals to ism_visibility; with `fine` every one of them compiles, binds the
    # test's uniform and gives finite light within a few % of the plain test.
    # glossyroom: the glossy one-pass gather and the bounce stage; cornell (no glTF
    # material): gather.glsl.
    for name, gather in (("glossyroom", "GlossyDiffuseGather"), ("cornell", "TiledGather")):
        images = {}
        for plane in (True, False):
            fine_with_plane(monkeypatch, plane)
            settings = RenderSettings(
                width=48, height=48, vpls=64, visibility="ism", ism_quality="fine",
                bounces=2, indirect="tiled", ism_triangles=0,
            )  # fmt: skip
            scene = load(name)
            with Renderer(ctx, settings, scene=scene) as r:
                assert type(r.stage("indirect")).__name__ == gather
                r.render_frame(scene)
                images[plane] = r.read("indirect")
        assert np.isfinite(images[True]).all() and images[True].mean() > 0
        assert images[True].mean() >= images[False].mean(), name  # it only ever lights
        assert images[True].mean() < 1.1 * images[False].mean(), name  # measured: 1.025
    assert ctx.error == "GL_NO_ERROR"


def random_triangles_scene(
    count: int, seed: int = 5, horizon: bool = False, degenerate: bool = False
) -> Scene:
    """occluder_scene's floor and card under `count` random triangles of many sizes and
    slants, some crossing the VPLs' horizons, with a moved transform; `horizon`: small
    ones about the floor, on the floor VPLs' horizon (the rim of their maps); `degenerate`:
    every fourth triangle collinear, with a vertex twice, or a sliver 1e-6 wide."""
    from rsmgi.scene import Mesh, translate

    rng = np.random.default_rng(seed)
    low, high = (
        ((-2.0, -0.05, -2.0), (2.0, 0.1, 2.0)) if horizon else ((-2.0, 0.1, -2.0), (2.0, 2.5, 2.0))
    )
    centres = rng.uniform(low, high, (count, 1, 3))
    sizes = rng.choice([0.02, 0.05] if horizon else [0.05, 0.3, 1.5], (count, 1, 1))
    pos = centres + sizes * rng.normal(size=(count, 3, 3))
    if degenerate:
        pos[0::12, 2] = 0.5 * (pos[0::12, 0] + pos[0::12, 1])  # collinear
        pos[4::12, 2] = pos[4::12, 1]  # a vertex twice
        pos[8::12, 2] = 0.5 * (pos[8::12, 0] + pos[8::12, 1]) + 1e-6  # a sliver
    pos = pos.reshape(-1, 3)
    normals = np.tile((0.0, 1.0, 0.0), (len(pos), 1))
    white = Material((0.8, 0.8, 0.8))
    mesh = Mesh(pos, normals, np.arange(len(pos)).reshape(-1, 3), white, name="shards")
    mesh.transform = translate((0.1, 0.05, -0.1))
    scene = occluder_scene()
    scene.meshes.append(mesh)
    return scene


def texel_hits(tris: np.ndarray, p, n, size: int, offset: float) -> np.ndarray:
    """Every texel centre's ray of a VPL's map (ism_build.glsl's texel_ray, from ray origin
    p + offset·n, rows as the atlas stores them) against every triangle: the hit's
    distance (either side), inf where it misses; (size², triangles)."""
    st = (np.stack(np.meshgrid(np.arange(size), np.arange(size)), -1) + 0.5) / size
    uv = st * 2 - 1
    r2 = (uv**2).sum(-1)
    w = np.concatenate([2 * uv, (1 - r2)[..., None]], -1) / (1 + r2)[..., None]
    w[..., 2] = np.maximum(w[..., 2], 0)
    w /= np.linalg.norm(w, axis=-1, keepdims=True)
    t, b = ism_basis(n)
    d = (w[..., :1] * t + w[..., 1:2] * b + w[..., 2:] * n).reshape(-1, 1, 3)
    v0 = tris[:, 0] - (p + offset * n)
    e1, e2 = tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0]
    h = np.cross(d, e2)
    det = (e1 * h).sum(-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = 1 / det
        u = (-v0 * h).sum(-1) * inv
        q = np.cross(e1, v0)
        v = (d * q).sum(-1) * inv
        dist = (e2 * q).sum(-1) * inv
        hit = (np.abs(det) > 1e-20) & (u >= 0) & (v >= 0) & (u + v <= 1) & (dist > 0)
    return np.where(hit, dist, np.inf)


def ray_cast_maps(tris: np.ndarray, vpls: dict, size: int, offset: float) -> np.ndarray:
    """Each VPL's map by brute force: the nearest hit along every texel centre's ray
    (texel_hits), −1 where none; (VPLs, size, size)."""
    out = np.stack([
        texel_hits(tris, p, n, size, offset).min(1).reshape(size, size)
        for p, n in zip(vpls["position"], vpls["normal"], strict=True)
    ])  # fmt: skip
    return np.where(np.isfinite(out), out, -1.0)


@pytest.mark.parametrize(
    ("size", "horizon", "degenerate"),
    [(16, False, False), (32, False, False), (64, False, False), (64, True, False),
     (32, False, True)],
)  # fmt: skip
def test15_exact_triangles_make_the_ray_cast_maps(ctx, size, horizon, degenerate):
    """With every triangle exact (passes/occluders.py), each texel that a lookup can reach
    (it overlaps the unit disc) holds the nearest hit along its centre's ray, as a brute-
    force ray cast of the scene finds it, flagged exact (its distance bits end in 1): the
    texel boxes and the rows' spans miss no triangle, at the rim and across the horizon too
    (`horizon`: small shards on the floor VPLs' horizon, which the rim's growth of the boxes
    must reach), and triangles without area neither hide nor break anything
    (`degenerate`: the atlas is the same bits without them).
    Rays that graze an edge may differ (float rounding), at most 0.3% of the texels."""
    from rsmgi.reference.raycast import scene_triangles

    scene = random_triangles_scene(600 if horizon else 150, horizon=horizon, degenerate=degenerate)
    settings = RenderSettings(width=32, height=32, vpls=16, visibility="ism", ism_size=size)

    def maps(scene: Scene) -> tuple:
        with Renderer(ctx, settings, scene=scene) as r:
            r.render_frame(scene)
            stage = r.stage("ism")
            assert stage.triangles.count == len(scene_triangles(scene)) and stage.per_vpl == 0
            texture = r.frame["ism"].texture
            atlas = np.flipud(read_texture(texture, 1).reshape(texture.size[::-1]))  # GL rows
            return atlas, r.frame.vpls.read(), 0.5 * stage.exact_abs, r.frame["ism"].tiles_x

    atlas, vpls, offset, tiles_x = maps(scene)
    if degenerate:  # the same bits without them (every fourth shard)
        shards = scene.meshes[-1]
        kept = copy.copy(shards)
        kept.indices = shards.indices[np.arange(len(shards.indices)) % 4 != 0]
        without = Scene([*scene.meshes[:-1], kept], scene.camera, scene.lights)
        np.testing.assert_array_equal(maps(without)[0].view(np.uint32), atlas.view(np.uint32))
    gpu = np.stack([
        atlas[(i // tiles_x) * size : (i // tiles_x + 1) * size,
              (i % tiles_x) * size : (i % tiles_x + 1) * size]
        for i in range(16)
    ])  # fmt: skip
    ref = ray_cast_maps(scene_triangles(scene), vpls, size, offset)
    st = (np.stack(np.meshgrid(np.arange(size), np.arange(size)), -1) + 0.5) / size * 2 - 1
    reached = np.sqrt((st**2).sum(-1)) <= 1 + np.sqrt(2) / size
    both = (gpu > 0) & (ref > 0) & reached
    differ = ((gpu > 0) != (ref > 0)) & reached
    assert both.mean() > (0.1 if horizon else 0.3)
    assert differ.sum() <= 0.003 * reached.sum() * 16, differ.sum()
    assert np.isfinite(gpu).all()
    np.testing.assert_allclose(gpu[both], ref[both], rtol=1e-4)
    assert ((gpu[both].view(np.uint32) & 1) == 1).all()
    assert ctx.error == "GL_NO_ERROR"


@pytest.mark.parametrize("indirect", ["tiled", "splat"])  # gather.glsl, splat_shade.glsl
def test16_exact_texels_shadow_behind_a_card_and_never_a_bare_floor(ctx, indirect):
    """The default fast maps with the floor and card exact: the card hides the floor behind
    it completely and nothing beside it, moved aside it hides nothing, and a bare floor
    seen edge-on from 20 cm (test12: 54% of it shadowed by a plain test of a few %)
    shadows itself nowhere: exact texels take the receiver-plane test."""
    common = {"width": 128, "height": 96, "vpls": 1, "indirect": indirect}
    scene = occluder_scene()
    lit = one_vpl_irradiance(Renderer(ctx, RenderSettings(**common)), scene)
    r = Renderer(ctx, RenderSettings(visibility="ism", **common))
    seen = one_vpl_irradiance(r, scene)
    assert r.stage("ism").triangles.count == 4 and r.stage("ism").per_vpl == 0
    behind, beside = card_regions(r, lit)
    assert (seen[behind] == 0).all()
    np.testing.assert_array_equal(seen[beside], lit[beside])
    # Move the card aside: its exact triangles follow the transform, and its shadow with them.
    scene.meshes[1].transform = scene.meshes[1].transform.copy()
    scene.meshes[1].transform[0, 3] = 3.0
    moved = one_vpl_irradiance(r, scene)
    np.testing.assert_allclose(moved[behind], lit[behind], rtol=1e-5)
    scene.meshes = scene.meshes[:1]
    at = ((0.0, 0.2, 0.0), (1.0, 0.0, 0.0))
    lit = one_vpl_irradiance(Renderer(ctx, RenderSettings(**common)), scene, *at)
    seen = one_vpl_irradiance(Renderer(ctx, RenderSettings(visibility="ism", **common)), scene, *at)
    m = lit > 0
    assert m.sum() > 2000
    assert (seen[m] < 0.5 * lit[m]).mean() < 0.002
    assert ctx.error == "GL_NO_ERROR"


def test17_points_cover_only_the_other_triangles_and_fill_only_their_own_holes(ctx, monkeypatch):
    """--ism-triangles 2 makes a 1 m patch of floor (its two triangles, the largest) exact
    and leaves a 50 cm card beside it to the points (51 a VPL), whose discs are shrunk to
    a fifth so that half its texels are holes: the pool lies on the card alone; the
    patch's texels keep their exact distances through the pull-push; the card's texels
    hold the card's depth, its holes filled from its points and never from the exact
    patch's (twice as far), and flagged as points'; and the empty texels beside the patch,
    with no point within the hybrid pyramid's blocks, stay empty."""
    from rsmgi.passes import ism as ism_pass
    from rsmgi.reference.raycast import near, scene_triangles

    monkeypatch.setattr(ism_pass, "ISM_POINT_RADIUS", 0.2 * ism_pass.ISM_POINT_RADIUS)
    white = Material((0.8, 0.8, 0.8))
    patch = quad((0.4, 0, 0.5), (1, 0, 0), (0, 0, -1), white, "patch")
    card = quad((-0.25, 0.5, 0.25), (0.5, 0, 0), (0, 0, -0.5), white, "card")
    scene = occluder_scene()
    scene.meshes = [patch, card]
    settings = RenderSettings(width=16, height=16, vpls=1, visibility="ism", ism_points=1024,
                              ism_size=32, ism_triangles=2)  # fmt: skip
    r = Renderer(ctx, settings)
    one_vpl_irradiance(r, scene)
    stage = r.stage("ism")
    assert stage.triangles.count == 2 and stage.per_vpl == 51
    pool = np.frombuffer(stage.pool.world.read(), np.float32).reshape(-1, 8)
    np.testing.assert_allclose(pool[:, 1], 0.5, atol=1e-6)  # every point on the card
    depth = np.flipud(read_texture(r.frame["ism"].texture, 1).reshape(32, 32))
    vpl = {"position": np.array([[0.0, 1.0, 0.0]]), "normal": np.array([[0.0, -1.0, 0.0]])}
    ref = ray_cast_maps(scene_triangles(scene), vpl, 32, 0.5 * stage.exact_abs)[0]
    behind = ray_cast_maps(patch.world_positions()[patch.indices], vpl, 32, 0.0)[0] > 0
    # The card (0.5–0.6 m; the patch is past 1 m) where the patch is not behind it: a hole
    # between its points there shows the patch, as one shows any farther surface.
    on_card = (ref > 0) & (ref < 1.0 - 1e-3) & ~behind
    on_patch = (ref >= 1.0 - 1e-3) & ~near(on_card, 1)
    exact = (depth.view(np.uint32) & 1) == 1
    assert on_patch.sum() >= 12 and on_card.sum() > 50
    np.testing.assert_allclose(depth[on_patch], ref[on_patch], rtol=1e-4)
    assert exact[on_patch].all() and not exact[~behind].any()  # exact only where it is
    assert (np.abs(depth[on_card] / ref[on_card] - 1) < 0.2).all()
    # A splatted texel holds one point's distance; the others on the card are holes the
    # pull-push filled (with points' bits: not exact, above).
    dists = np.linalg.norm(pool[:, :3] - vpl["position"][0], axis=1).astype(np.float32)
    low = np.uint32(0xFFFFFFFE)  # the flag bit cleared
    splatted = np.isin(depth.view(np.uint32) & low, dists.view(np.uint32) & low)
    assert (on_card & ~splatted).sum() > 20 and (on_card & splatted).sum() > 5
    beside = near(ref >= 1.0 - 1e-3, 1) & (ref < 0) & ~near(on_card, 2)
    assert beside.sum() > 10 and (depth[beside] < 0).all()
    assert ctx.error == "GL_NO_ERROR"


@pytest.mark.parametrize(("test", "leak"), [("depth", 4.5), ("cast", 1.1)])
def test18_the_band_above_a_thin_board_gets_its_exact_light(ctx, test, leak):
    """Issue 11's band: on `shelf`, the wall's 10 cm just above the 3 cm board. Where the
    floor's VPLs reach it past the board's edge (docs/validation.md's band: its pixels
    with light), the light is within 5% of the same VPLs' light with ray-cast visibility
    (points only: 1.14×), and the image's mean within 4%. Where the board hides it from
    every VPL the depth test leaks through texels whose centre sees the wall below the
    board (the receiver-plane test takes it for the wall's own): over the whole band the
    light is 2.99× the exact (points only: 6.6× at 96²), below 4.5× here. `--ism-exact
    cast` casts the wall's receivers against the board that the texels beside theirs
    name: 1.049× (measured), below 1.1×."""
    from helpers import vpl_clamp2
    from rsmgi.passes.stage import CLAMP_CAP
    from rsmgi.reference.raycast import scene_triangles, vpl_irradiance

    scene = load("shelf")
    settings = RenderSettings(width=64, height=64, vpls=256, visibility="ism", ism_exact=test)
    with Renderer(ctx, settings, scene=scene) as r:
        r.render_frame(scene)
        ours = read_texture(r.frame["irradiance-far"]).astype(np.float64).mean(-1)
        gb = gbuffer_arrays(r)
        vpls = r.frame.vpls.read()
    cover = gb["covered"]
    d_min2 = vpl_clamp2(vpls, cap=CLAMP_CAP * scene.bounding_sphere()[1])
    exact = np.zeros_like(ours)
    exact[cover] = vpl_irradiance(gb["position"][cover], gb["normal"][cover], vpls, d_min2,
                                  scene_triangles(scene)).mean(-1)  # fmt: skip
    p = gb["position"]
    band = cover & (np.abs(p[..., 2]) < 1e-4) & (p[..., 1] > 1.215) & (p[..., 1] < 1.315)
    lit = band & (exact > 0.02 * exact[cover].mean())
    assert lit.sum() > 20 and (band & ~lit).sum() > 20
    assert ours[lit].sum() / exact[lit].sum() < 1.05
    assert ours[band].sum() / exact[band].sum() < leak
    assert abs(ours[cover].sum() / exact[cover].sum() - 1) < 0.04
    assert ctx.error == "GL_NO_ERROR"


def test19_new_arrays_in_a_mesh_choose_and_draw_again(ctx):
    """A mesh's geometry changes by new arrays (scene/mesh.py), which keep its uid: the
    exact triangles and the point pool are chosen again from them, so the maps follow."""
    scene = occluder_scene()
    settings = RenderSettings(width=16, height=16, vpls=1, visibility="ism")
    with Renderer(ctx, settings) as r:
        one_vpl_irradiance(r, scene)
        before = np.frombuffer(r.stage("ism").triangles.world.read(), np.float32).copy()
        card = scene.meshes[1]
        card.positions = card.positions + np.float32([0.0, 0.2, 0.0])  # a new array, 20 cm up
        one_vpl_irradiance(r, scene)
        after = np.frombuffer(r.stage("ism").triangles.world.read(), np.float32)
    change = (after - before).reshape(-1, ISM_TRIANGLE_VEC4S, 4)[:, :3, :3]  # the corners
    moved = (change != 0).any(axis=(1, 2))
    assert moved.sum() == 2  # the card's two triangles
    np.testing.assert_allclose(change[moved][..., 1], 0.2, atol=1e-6)
    assert ctx.error == "GL_NO_ERROR"


def fail_draw_once(monkeypatch, buffers) -> list[int]:
    """Make the first `_draw` of `buffers`' class raise MemoryError (an allocation that
    fails), the later ones draw; returns the list of calls, numbered."""
    draw = type(buffers)._draw
    calls: list[int] = []

    def failing_once(self, *args):
        calls.append(len(calls))
        if len(calls) == 1:
            raise MemoryError("out of buffers")
        return draw(self, *args)

    monkeypatch.setattr(type(buffers), "_draw", failing_once)
    return calls


def test20_a_draw_that_fails_is_tried_again(ctx, monkeypatch):
    """The pool keeps its meshes' geometry key only once it has drawn them: a draw that
    raises (an allocation, bad data) is tried again on the next frame, not taken as done."""
    scene = occluder_scene()
    settings = RenderSettings(width=16, height=16, vpls=1, visibility="ism")
    with Renderer(ctx, settings) as r:
        pool = r.stage("ism").pool
        calls = fail_draw_once(monkeypatch, pool)
        with pytest.raises(MemoryError):
            pool.sample(scene)
        assert pool.sample(scene) and not pool.sample(scene)  # drawn once more, then kept
        assert calls == [0, 1] and pool.counts(len(scene.meshes)).sum() == pool.count
    assert ctx.error == "GL_NO_ERROR"


def test21_every_mesh_moves_with_its_own_transform_in_one_dispatch(ctx, monkeypatch):
    """The point pool and the exact triangles move all meshes in one dispatch each (a
    dispatch per mesh made 400 moving boxes cost 128 ms a frame on the CPU), each item by
    its own mesh's transform: positions by the model matrix, normals by its inverse
    transpose (here rotations and a non-uniform scale, box by box)."""
    import moderngl

    from rsmgi.scene import box, rotate_y, translate

    floor = quad((-3, 0, 3), (6, 0, 0), (0, 0, -6), Material((0.8, 0.8, 0.8)), "floor")
    boxes = [box((0.3, 0.2 + 0.05 * k, 0.4), Material((0.5, 0.5, 0.5)), f"b{k}") for k in range(12)]
    for k, b in enumerate(boxes):
        b.transform = translate((k * 0.4 - 2.2, 0.3, 0.0))
    light = SpotLight(position=(0, 3, 0), direction=(0, -1, 0), cutoff=60, beam_width=50)
    scene = Scene([floor, *boxes], Camera(eye=(0, 2, 4), target=(0, 0, 0)), light)
    settings = RenderSettings(width=32, height=32, vpls=16, visibility="ism", ism_points=4096,
                              ism_triangles=64)  # fmt: skip
    runs: list[object] = []
    run = moderngl.ComputeShader.run
    monkeypatch.setattr(moderngl.ComputeShader, "run", lambda s, *a, **k: (runs.append(s),
                        run(s, *a, **k))[1])  # fmt: skip
    with Renderer(ctx, settings) as r:
        r.render_frame(scene)
        ism = r.stage("ism")
        pool, tris = ism.pool, ism.triangles
        assert len(pool.meshes) == 12 and len(tris.meshes) > 2  # the floor is exact only
        before = [m.transform.astype(np.float64) for m in scene.meshes]
        points = np.frombuffer(pool.world.read(), np.float32).reshape(-1, 8).astype(np.float64)
        record = ISM_TRIANGLE_VEC4S * 4  # floats of an exact triangle (vertices, plane)
        corners = np.frombuffer(tris.world.read(), np.float32)[: record * tris.count]
        corners = corners.reshape(-1, ISM_TRIANGLE_VEC4S, 4)[:, :3].reshape(-1, 4)
        corners = corners.astype(np.float64)
        for k, b in enumerate(boxes):
            scale = np.diag([1.0 + 0.1 * k, 1.0, 1.0, 1.0]).astype(np.float32)
            b.transform = translate((k * 0.4 - 2.2, 0.3 + 0.02 * k, 0.1)) @ rotate_y(15 * k) @ scale
        runs.clear()
        r.render_frame(scene)
        assert runs.count(pool.prog) == 1 and runs.count(tris.prog) == 1
        moved = np.frombuffer(pool.world.read(), np.float32).reshape(-1, 8)
        moved_corners = np.frombuffer(tris.world.read(), np.float32)[: record * tris.count]
        moved_corners = moved_corners.reshape(-1, ISM_TRIANGLE_VEC4S, 4)[:, :3]
    # which mesh each exact triangle is of: `meshes` (index, count, first) in world order
    tri_mesh = np.concatenate([np.full(n, i) for i, n, _ in tris.meshes]).repeat(3)
    for index, mesh in enumerate(scene.meshes):
        change = mesh.transform.astype(np.float64) @ np.linalg.inv(before[index])
        mine = points[:, 3] == index
        expect = points[mine, :3] @ change[:3, :3].T + change[:3, 3]
        np.testing.assert_allclose(moved[mine, :3], expect, atol=1e-5)
        normal = points[mine, 4:7] @ np.linalg.inv(change[:3, :3])
        normal /= np.linalg.norm(normal, axis=1, keepdims=True)
        np.testing.assert_allclose(moved[mine, 4:7], normal, atol=1e-5)
        corner = corners[tri_mesh == index, :3]
        expect = corner @ change[:3, :3].T + change[:3, 3]
        got = moved_corners.reshape(-1, 4)[tri_mesh == index, :3]
        np.testing.assert_allclose(got, expect, atol=1e-5)
    assert ctx.error == "GL_NO_ERROR"


def test22_a_pool_whose_draw_fails_after_the_triangles_is_drawn_on_the_next_frame(ctx, monkeypatch):
    """The stage draws its exact triangles, then the point pool over the rest: a pool draw
    that raises once must not leave the pool empty for as long as the meshes stay the
    same (the triangles, drawn, no longer ask for it)."""
    scene = occluder_scene()
    settings = RenderSettings(width=16, height=16, vpls=4, visibility="ism", ism_triangles=1)
    with Renderer(ctx, settings) as r:
        pool = r.stage("ism").pool
        calls = fail_draw_once(monkeypatch, pool)
        with pytest.raises(MemoryError):
            r.render_frame(scene)
        assert r.stage("ism").triangles.current(scene) and not pool.current(scene)
        r.render_frame(scene)
        assert calls == [0, 1] and pool.current(scene) and pool.total > 0
    assert ctx.error == "GL_NO_ERROR"


def far_against_exact(ctx, name: str, size: int, vpls: int, gather: str, **settings) -> tuple:
    """The VPLs' light before the near field (`irradiance-far`) with `--visibility ism` and
    `settings`, and the same VPLs' light with ray-cast visibility, over the covered pixels;
    `gather`: the indirect stage's class."""
    from helpers import vpl_clamp2
    from rsmgi.passes.stage import CLAMP_CAP
    from rsmgi.reference.raycast import scene_triangles, vpl_irradiance

    scene = load(name)
    settings = RenderSettings(width=size, height=size, vpls=vpls, visibility="ism", **settings)
    with Renderer(ctx, settings, scene=scene) as r:
        assert type(r.stage("indirect")).__name__ == gather
        r.render_frame(scene)
        ours = read_texture(r.frame["irradiance-far"]).astype(np.float64).mean(-1)
        gb = gbuffer_arrays(r)
        found = r.frame.vpls.read()
    cover = gb["covered"]
    d_min2 = vpl_clamp2(found, cap=CLAMP_CAP * scene.bounding_sphere()[1])
    exact = vpl_irradiance(gb["position"][cover], gb["normal"][cover], found, d_min2,
                           scene_triangles(scene)).mean(-1)  # fmt: skip
    return ours[cover], exact


@pytest.mark.parametrize(
    ("indirect", "glossy", "gather"),
    [("tiled", "auto", "TiledGather"), ("splat", "auto", "SphereSplat"),
     ("tiled", "on", "GlossyDiffuseGather")],
)  # fmt: skip
def test23_cast_lookups_give_cornells_exact_visibility(ctx, indirect, glossy, gather):
    """Every triangle of `cornell` is exact: `--ism-exact cast` ray casts each receiver
    against the triangles its texel names, so its light is the same VPLs' light with
    ray-cast visibility to within a few % per pixel (the 99th percentile of the error,
    measured 4.8%, below 10%) where the depth test's is 38% off (above 20%: at every
    junction and contact); the means within 1% (measured 1.0008 and 0.9946). At each
    lookup site that takes the receivers' world positions: gather.glsl, splat_shade.glsl
    and glossy.glsl."""
    errors = {}
    for test in ("depth", "cast"):
        ours, exact = far_against_exact(ctx, "cornell", 48, 64, indirect=indirect,
                                        glossy=glossy, ism_exact=test, gather=gather)  # fmt: skip
        lit = exact > 0.02 * exact.mean()
        errors[test] = np.quantile(np.abs(ours - exact)[lit] / exact[lit], 0.99)
        assert abs(ours.sum() / exact.sum() - 1) < 0.01, test
    assert errors["cast"] < 0.1 and errors["depth"] > 0.2, errors
    assert ctx.error == "GL_NO_ERROR"


def test24_cast_lookups_at_the_bounce(ctx):
    """The bounce stage (bounce.glsl) casts its candidates' rays too: on `cornell` with a
    second bounce, `cast` lights a little more than the depth test, which over-shadows
    at junctions (measured 1.0066×), and finitely."""
    images = {}
    for test in ("depth", "cast"):
        settings = RenderSettings(width=48, height=48, vpls=64, visibility="ism", bounces=2,
                                  indirect="tiled", ism_exact=test)  # fmt: skip
        scene = load("cornell")
        with Renderer(ctx, settings, scene=scene) as r:
            r.render_frame(scene)
            images[test] = r.read("indirect")
    assert np.isfinite(images["cast"]).all()
    ratio = images["cast"].mean() / images["depth"].mean()
    assert 1.0 < ratio < 1.02, ratio
    assert ctx.error == "GL_NO_ERROR"


def test25_exact_texels_name_the_triangle_their_centre_ray_hits(ctx):
    """The ids atlas (ism_build.glsl): each exact texel names the triangle that a brute-
    force cast of its centre's ray hits first (where the nearest two hits are apart by
    more than the distance's kept bits), and the triangles it names beside it are its
    neighbours' own, of other planes."""
    from rsmgi.reference.raycast import scene_triangles

    scene = random_triangles_scene(150)
    settings = RenderSettings(width=32, height=32, vpls=16, visibility="ism", ism_size=16,
                              ism_exact="cast")  # fmt: skip
    with Renderer(ctx, settings, scene=scene) as r:
        r.render_frame(scene)
        stage = r.stage("ism")
        size, tiles_x = 16, r.frame["ism"].tiles_x
        w, h = stage.ids.size
        ids = np.frombuffer(stage.ids.read(), np.uint32).reshape(h, w, 4)
        depth = read_texture(stage.depth, 1).reshape(h, w)
        vpls = r.frame.vpls.read()
        order = [tri for _, n, first in stage.triangles.meshes for tri in range(first, first + n)]
        world = np.frombuffer(stage.triangles.world.read(), np.float32)
        world = world[: ISM_TRIANGLE_VEC4S * 4 * len(order)].reshape(-1, ISM_TRIANGLE_VEC4S, 4)
        offset = 0.5 * stage.exact_abs
    tris = world[:, :3, :3].astype(np.float64)
    assert len(tris) == len(scene_triangles(scene))
    checked = 0
    for i in range(16):
        ty, tx = divmod(i, tiles_x)
        block = (slice(ty * size, (ty + 1) * size), slice(tx * size, (tx + 1) * size))
        d, named = depth[block], ids[block]
        hits = first_two_hits(tris, vpls["position"][i], vpls["normal"][i], size, offset)
        exact = (d >= 0) & ((d.view(np.uint32) & 1) == 1)
        clear = exact & (hits[..., 1, 0] > hits[..., 0, 0] * 1.001)
        np.testing.assert_array_equal(
            named[..., 0][clear], hits[..., 0, 1][clear].astype(np.uint32)
        )
        checked += clear.sum()
        for y, x in zip(*np.nonzero(exact), strict=True):
            around = named[max(y - 1, 0) : y + 2, max(x - 1, 0) : x + 2, 0].ravel()
            for k in named[y, x, 1:]:
                assert k == 0xFFFFFFFF or k & 0x7FFFFFFF in around  # bit 31: in front
    assert checked > 500
    assert ctx.error == "GL_NO_ERROR"


def first_two_hits(tris: np.ndarray, p, n, size: int, offset: float) -> np.ndarray:
    """Along each texel centre's ray of a VPL's map (texel_hits): the nearest two hits as
    (distance, triangle index), inf where fewer; (size, size, 2, 2)."""
    dist = texel_hits(tris, p, n, size, offset)
    first = np.argsort(dist, axis=1)[:, :2]
    out = np.stack([np.take_along_axis(dist, first, 1), first.astype(np.float64)], -1)
    return out.reshape(size, size, 2, 2)


def test26_quads_pair_the_triangles_that_share_their_longest_edge_in_one_plane():
    """quad_partners (passes/occluders.py): a box's faces pair up, a bent or flipped
    neighbour is no partner, and a lone triangle has none."""
    from rsmgi.passes.occluders import quad_partners

    square = np.array([[[0, 0, 0], [1, 0, 0], [1, 1, 0]], [[0, 0, 0], [1, 1, 0], [0, 1, 0]]], float)
    np.testing.assert_array_equal(quad_partners(square), [1, 0])
    bent = square.copy()
    bent[1, 2, 2] = 0.5  # the second half out of the plane
    np.testing.assert_array_equal(quad_partners(bent), [-1, -1])
    flipped = square.copy()
    flipped[1] = flipped[1, ::-1]  # facing the other way
    np.testing.assert_array_equal(quad_partners(flipped), [-1, -1])
    # a fan of three in one plane: the middle one pairs across its longer shared edge
    fan = np.array([[[0, 0, 0], [2, 0, 0], [2, 1, 0]], [[0, 0, 0], [2, 1, 0], [0, 3, 0]],
                    [[0, 0, 0], [0, 3, 0], [-1, 1, 0]]], float)  # fmt: skip
    partners = quad_partners(fan)
    assert partners[1] == 2 and partners[0] == 1 and partners[2] == 1
    assert quad_partners(square[:1]).tolist() == [-1]
    from rsmgi.scene import box

    b = box((1.0, 2.0, 3.0), Material((0.5, 0.5, 0.5)))
    p = quad_partners(b.positions[b.indices].astype(np.float64))
    assert (p >= 0).all() and (p[p] == np.arange(len(p))).all()


def grid_card_scene(cells: int = 4) -> Scene:
    """occluder_scene with its card split into cells × cells quads of shared vertices: the
    card's seams join coplanar triangles that are not each other's quad partners."""
    from rsmgi.scene import Mesh

    u = np.linspace(-0.5, 0.5, cells + 1)
    x, z = np.meshgrid(u, u)
    pos = np.stack([x.ravel(), np.full(x.size, 0.5), z.ravel()], -1).astype(np.float32)
    quads = [(j * (cells + 1) + i, j * (cells + 1) + i + 1, (j + 1) * (cells + 1) + i + 1,
              (j + 1) * (cells + 1) + i) for j in range(cells) for i in range(cells)]  # fmt: skip
    tris = [t for a, b, c, d in quads for t in ((a, c, b), (a, d, c))]  # facing up
    card = Mesh(pos, np.tile((0.0, 1.0, 0.0), (len(pos), 1)), np.array(tris), Material((0.8,) * 3))
    scene = occluder_scene()
    scene.meshes[1] = card
    return scene


@pytest.mark.parametrize("test", ["depth", "cast"])
def test27_a_card_of_many_quads_hides_the_floor_behind_it(ctx, test):
    """A cast that misses the texel's own quad is trusted only where no other quad of its
    plane is beside it: behind a card split into 4 × 4 quads (its seams' triangles are not
    partners) the floor gets nothing, as with the depth test, and beside it all its light."""
    common = {"width": 128, "height": 96, "vpls": 1}
    scene = grid_card_scene()
    lit = one_vpl_irradiance(Renderer(ctx, RenderSettings(**common)), scene)
    r = Renderer(ctx, RenderSettings(visibility="ism", ism_exact=test, **common))
    seen = one_vpl_irradiance(r, scene)
    assert r.stage("ism").triangles.count == 34
    behind, beside = card_regions(r, lit)
    assert (seen[behind] == 0).all(), (seen[behind] > 0).sum()
    np.testing.assert_array_equal(seen[beside], lit[beside])
    assert ctx.error == "GL_NO_ERROR"


@pytest.mark.parametrize("options", [{"ism_triangles": 0}, {"ism_splat": "raster"}])
def test28_cast_lookups_without_exact_triangles_are_the_depth_tests(ctx, options):
    """With no exact triangle (points only, or the raster splat, which draws none) the
    cast's lookups, compiled in, bind their ids and run the depth tests: the same image."""
    images = {}
    for test in ("depth", "cast"):
        settings = RenderSettings(width=48, height=48, vpls=64, visibility="ism",
                                  ism_exact=test, **options)  # fmt: skip
        scene = load("cornell")
        with Renderer(ctx, settings, scene=scene) as r:
            r.render_frame(scene)
            images[test] = r.read("indirect")
            assert ctx.error == "GL_NO_ERROR"
    assert images["depth"].mean() > 0
    np.testing.assert_array_equal(images["cast"], images["depth"])
