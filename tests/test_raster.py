"""The compute rasterizer (`--raster compute`, passes/raster.py): no cracks between
triangles that share edges, the same pixels through each of its paths (a thread per small
triangle, tiles for large ones, the fallback when the tile pairs overflow, 32- and 64-bit
atomics), and every pixel that has a depth has its triangle. test_gbuffer.py checks its
G-buffer and images against the hardware's."""

from __future__ import annotations

import numpy as np
import pytest

from helpers import render
from rsmgi.passes import defines, raster
from rsmgi.scene import Camera, Material, Mesh, Scene, SpotLight, quad

SIZE = {"width": 160, "height": 120, "vpls": 16, "rsm_size": 64}
COMPUTE = {"gbuffer": "visibility", "raster": "compute"}
HW = {"gbuffer": "visibility", "raster": "hw"}


def jittered_grid(cells: int, seed: int) -> Mesh:
    """A 2 m square in the plane z = 0 of cells² jittered quads, split along alternating
    diagonals: long thin triangles, every inner edge shared by two of them."""
    rng = np.random.default_rng(seed)
    t = np.linspace(-1.0, 1.0, cells + 1)
    x, y = np.meshgrid(t, t)
    jitter = rng.uniform(-0.35, 0.35, (2, cells + 1, cells + 1)) * (2.0 / cells)
    inner = np.zeros_like(x, bool)
    inner[1:-1, 1:-1] = True
    x, y = x + jitter[0] * inner, y + jitter[1] * inner
    positions = np.stack([x, y, np.zeros_like(x)], -1).reshape(-1, 3)
    tris = []
    for j in range(cells):
        for i in range(cells):
            a, b = j * (cells + 1) + i, j * (cells + 1) + i + 1
            c, d = a + cells + 1, b + cells + 1
            tris += [[a, b, d], [a, d, c]] if (i + j) % 2 else [[a, b, c], [b, d, c]]
    normals = np.tile([0.0, 0.0, 1.0], (len(positions), 1))
    return Mesh(positions, normals, np.array(tris), Material((0.8, 0.2, 0.2)), name="grid")


def grid_scene(seed: int = 1) -> Scene:
    backdrop = quad((-4, -4, -1), (8, 0, 0), (0, 8, 0), Material((0.2, 0.8, 0.2)), "backdrop")
    return Scene(
        [backdrop, jittered_grid(24, seed)],
        Camera(eye=(0.9, 0.6, 2.4), target=(0.0, 0.0, 0.0), fov_y=60.0),
        SpotLight(position=(0.0, 0.0, 3.0), direction=(0.0, 0.0, -1.0), cutoff=70, beam_width=60),
    )


def target_of(renderer) -> tuple[np.ndarray, np.ndarray]:
    """(ids, depth bits) of the compute rasterizer's target, top row first."""
    stage = renderer.stage("gbuffer")
    w, h = stage.size
    t = np.frombuffer(stage.rasterizer.target.read(), np.uint32).reshape(h, w, 2)
    return np.flipud(t[..., 0]), np.flipud(t[..., 1])


def hw_ids(renderer) -> np.ndarray:
    stage = renderer.stage("gbuffer")
    w, h = stage.size
    return np.flipud(np.frombuffer(stage.ids.read(), np.uint32).reshape(h, w))


def grid_pixels(ids: np.ndarray, scene: Scene) -> np.ndarray:
    """Where the ids are the grid's triangles (numbered after the backdrop's)."""
    first = len(scene.meshes[0].indices)
    tri = (ids & ~np.uint32(defines.BACK_FACE_BIT)).astype(np.int64) - 1
    return (tri >= first) & (ids != 0) & (ids != 0xFFFFFFFF)


@pytest.mark.parametrize("seed", [1, 2, 3])
def test01_no_cracks_between_triangles_that_share_edges(ctx, seed):
    """Inside the grid (where the hardware sees it, and at all 8 neighbours) the compute
    rasterizer never sees the backdrop through the grid's edges."""
    scene = grid_scene(seed)
    hw, cp = render(ctx, scene, **SIZE, **HW), render(ctx, scene, **SIZE, **COMPUTE)
    ref = grid_pixels(hw_ids(hw), scene)
    ids, depth = target_of(cp)
    got = grid_pixels(ids, scene)
    interior = ref.copy()
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            interior[1:-1, 1:-1] &= ref[
                1 + dy : ref.shape[0] - 1 + dy, 1 + dx : ref.shape[1] - 1 + dx
            ]
    interior[[0, -1], :] = interior[:, [0, -1]] = False
    assert interior.sum() > 3000  # the grid fills much of the view
    assert got[interior].all(), f"{(~got[interior]).sum()} cracks"
    assert (got != ref).mean() < 0.01  # and the same outline
    # Every pixel with a depth has its triangle (the 32-bit scheme's id pass found it).
    assert not ((depth != 0xFFFFFFFF) & (ids == 0xFFFFFFFF)).any()
    hw.release()
    cp.release()
    assert ctx.error == "GL_NO_ERROR"


def _ids_with(ctx, scene, monkeypatch, **patches) -> np.ndarray:
    with monkeypatch.context() as m:
        for name, value in patches.items():
            if name in defines.DEFINES:
                m.setitem(defines.DEFINES, name, value)
            else:
                m.setattr(raster, name, value)
        r = render(ctx, scene, **SIZE, **COMPUTE)
        ids = target_of(r)
        r.release()
    return np.stack(ids)


def test02_every_path_of_the_rasterizer_finds_the_same_pixels(ctx, monkeypatch):
    """All triangles through one thread each, all through tiles, all tiles overflowing
    into the expand kernel's fallback, and the dispatch sizes written by ARGS dispatches
    instead of the last work groups: bit for bit the same ids and depths."""
    from rsmgi.scene import load

    scene = load("cornell")
    scene.meshes += grid_scene().meshes[1:]
    base = _ids_with(ctx, scene, monkeypatch)
    assert (base[1] != 0xFFFFFFFF).mean() > 0.5
    variants = {
        "all small": {"RASTER_SMALL_AREA": 1 << 20},
        "all large": {"RASTER_SMALL_AREA": 0},
        "overflow": {"RASTER_SMALL_AREA": 0, "PAIRS_PER_TILE": 0, "MIN_PAIRS": 7},
        "args dispatches": {"RASTER_LAST_WRITES_GROUPS": 0},
        "args, all large": {"RASTER_LAST_WRITES_GROUPS": 0, "RASTER_SMALL_AREA": 0},
        "args, overflow": {
            "RASTER_LAST_WRITES_GROUPS": 0,
            "RASTER_SMALL_AREA": 0,
            "PAIRS_PER_TILE": 0,
            "MIN_PAIRS": 7,
        },
    }
    for name, patches in variants.items():
        got = _ids_with(ctx, scene, monkeypatch, **patches)
        assert (got == base).all(), f"{name}: {(got != base).any(0).sum()} pixels differ"
    assert ctx.error == "GL_NO_ERROR"


def test03_64_bit_and_32_bit_atomics_agree(ctx, monkeypatch):
    if not raster.has_atomics_64(ctx):
        pytest.skip("this GL has no GL_NV_shader_atomic_int64: only the 32-bit scheme runs")
    from rsmgi.scene import load

    scene = load("cornell")
    wide = _ids_with(ctx, scene, monkeypatch)
    narrow = _ids_with(ctx, scene, monkeypatch, has_atomics_64=lambda ctx: False)
    assert (wide == narrow).all()
    assert ctx.error == "GL_NO_ERROR"


def test04_each_mesh_samples_its_own_layer_of_the_texture_array(ctx):
    """Textures of different sizes share one array (resized to the largest)."""
    colours = [(255, 40, 40), (40, 255, 40), (40, 40, 255)]
    shapes = [(16, 16), (8, 32), (4, 4)]
    meshes = [
        quad((-1.5 + 1.05 * k, -0.5, 0), (1, 0, 0), (0, 1, 0),
             Material((1.0, 1.0, 1.0), texture=np.full((*s, 3), c, np.uint8)), f"q{k}")
        for k, (c, s) in enumerate(zip(colours, shapes, strict=True))
    ]  # fmt: skip
    meshes.append(quad((-1.5, -1.2, 0), (3, 0, 0), (0, 0.6, 0), Material((0.5, 0.5, 0.5)), "plain"))
    scene = Scene(
        meshes, Camera(eye=(0, -0.2, 3), target=(0, -0.2, 0)), SpotLight(position=(0, 0, 3))
    )
    from rsmgi.pipeline import read_texture

    albedos = []
    for path in (HW, COMPUTE):
        r = render(ctx, scene, **SIZE, **path)
        albedos.append(read_texture(r.frame["gbuffer"].albedo)[..., :3].astype(np.float64))
        r.release()
    covered = albedos[0].max(-1) > 0
    assert covered.mean() > 0.3
    assert np.percentile(np.abs(albedos[0] - albedos[1])[covered], 99) < 6e-3
    assert ctx.error == "GL_NO_ERROR"


def rsm_arrays(renderer) -> dict:
    a = renderer.frame["rsm"]
    return {
        k: np.frombuffer(getattr(a, k).read(), np.float32).reshape(a.size, a.size, 4).astype(float)
        for k in ("position", "normal", "flux")
    }


@pytest.mark.parametrize("name", ["cornell", "room", "skylight"])
def test05_the_compute_rsm_is_the_raster_rsm(ctx, name):
    """Spot, point (six cube views in six tiles) and directional lights: the same texels
    seen, positions, normals, texel areas and flux; the same pictures."""
    from rsmgi.passes.rsm import ComputeRsmStage, RsmStage
    from rsmgi.scene import load

    scene = load(name)
    out = []
    for path, cls in ((HW, RsmStage), (COMPUTE, ComputeRsmStage)):
        r = render(ctx, scene, **{**SIZE, "vpls": 256, "rsm_size": 128}, **path,
                   vpl_sampling="grid")  # fmt: skip
        assert type(r.stage("rsm")) is cls
        out.append({**rsm_arrays(r), "image": r.read_display().astype(float)})
        r.release()
    hw, cp = out
    seen = hw["normal"][..., 3] > 0
    assert seen.sum() > 5000
    assert (seen != (cp["normal"][..., 3] > 0)).mean() < 1e-3
    both = seen & (cp["normal"][..., 3] > 0)
    radius = scene.bounding_sphere()[1]
    dp = np.abs(hw["position"] - cp["position"])[both].max(-1)
    assert np.percentile(dp, 99) < 1e-4 * radius
    dn = np.abs(hw["normal"][..., :3] - cp["normal"][..., :3])[both].max(-1)
    assert np.percentile(dn, 99) < 1e-4
    area = [x["normal"][..., 3][both].sum() for x in out]
    flux = [x["flux"][..., :3][both].sum() for x in out]
    assert abs(area[1] / area[0] - 1) < 1e-3 and abs(flux[1] / flux[0] - 1) < 1e-3
    d = np.abs(hw["image"] - cp["image"])
    assert d.mean() <= 0.5 and np.percentile(d, 99.5) <= 6  # test_golden.py's tolerance
    assert ctx.error == "GL_NO_ERROR"


def test05b_tiles_a_removed_light_leaves_are_emptied_once_and_stay_empty(ctx):
    """The compute RSM rebuilds an idle atlas tile only when it turns idle: after the
    point light (six tiles) goes, those tiles hold nothing, frame after frame, and with
    it back the atlas is the first frame's again."""
    from rsmgi.scene import load

    scene = load("room")  # a spot and a point light: seven views in a 4×4 atlas
    lights = list(scene.lights)
    r = render(ctx, scene, **COMPUTE, width=32, height=24, vpls=16, rsm_size=32)
    first = rsm_arrays(r)
    spot = [light for light in lights if type(light).__name__ == "SpotLight"]
    assert len(spot) == 1 and len(lights) == 2
    scene.lights = spot
    for _ in range(2):
        r.render_frame(scene)
        a = rsm_arrays(r)
        seen = np.abs(a["normal"]).sum(-1).reshape(4, 32, 4, 32).sum((1, 3)) > 0  # per tile
        assert np.argwhere(seen).tolist() == [[0, 0]], seen
    scene.lights = lights
    r.render_frame(scene)
    again = rsm_arrays(r)
    r.release()
    for key in first:
        np.testing.assert_array_equal(again[key], first[key])
    assert ctx.error == "GL_NO_ERROR"


def test05c_a_full_large_list_still_draws_every_triangle(ctx, monkeypatch):
    """The RSM draws all its views at once, so its large triangles can outnumber the
    large list (where LARGE_LIST_ROOM caps it). With room for only 4, setup threads draw
    the rest,
    and the id pass of the 32-bit scheme draws them all again: the same bits."""
    from rsmgi.passes import raster
    from rsmgi.pipeline import read_texture
    from rsmgi.scene import load

    def arrays(r) -> list[np.ndarray]:
        a = r.frame["rsm"]
        rsm = [np.frombuffer(getattr(a, k).read(), np.float32) for k in ("position", "normal")]
        return [*rsm, read_texture(a.flux), read_texture(r.frame.gbuffer.position)]

    scene = load("room")  # seven views
    r = render(ctx, scene, **COMPUTE, width=64, height=48, vpls=16, rsm_size=128)
    full = arrays(r)
    r.release()

    def tiny(self, triangles: int, views: int) -> None:
        if self.large_capacity == 0:
            self.large_capacity = 4
            self.tris = self.ctx.buffer(reserve=raster.TRI_BYTES * 4)
            self.large = self.ctx.buffer(reserve=raster.LARGE_BYTES * 4)

    monkeypatch.setattr(raster.ComputeRasterizer, "_fit", tiny)
    r = render(ctx, scene, **COMPUTE, width=64, height=48, vpls=16, rsm_size=128)
    assert r.stage("rsm").rasterizer.large_capacity == 4
    small = arrays(r)
    r.release()
    for a, b in zip(full, small, strict=True):
        np.testing.assert_array_equal(a, b)
    assert ctx.error == "GL_NO_ERROR"


def test05d_the_large_list_has_room_for_every_view_of_a_low_poly_scene(ctx):
    """Setup threads that draw a large triangle alone draw its whole box, one pixel after
    another: a low-poly scene whose triangles are large in several of the RSM's views
    overflowed a list sized for one view's triangles (13 ms a frame on the H100 instead of
    0.7). Here three spots see all 1800 triangles of a grid large: 5400 large triangles,
    and none overflows."""
    spots = [
        SpotLight(position=(x, 0.0, 3.0), direction=(-x / 3, 0.0, -1.0), cutoff=25, beam_width=20)
        for x in (-0.3, 0.0, 0.3)
    ]
    grid = jittered_grid(30, 1)
    scene = Scene([grid], Camera(eye=(0.0, 0.0, 3.0), target=(0.0, 0.0, 0.0), fov_y=60.0), spots)
    r = render(ctx, scene, **COMPUTE, width=64, height=48, vpls=16, rsm_size=512)
    rasterizer = r.stage("rsm").rasterizer
    counters = np.frombuffer(rasterizer.counters.read(), np.uint32)
    assert counters[3] > 2 * len(grid.indices)  # large in two views at least
    assert counters[3] <= rasterizer.large_capacity
    r.release()
    assert ctx.error == "GL_NO_ERROR"


def test06_the_paraboloid_point_light_keeps_the_raster_rsm(ctx):
    from rsmgi.passes.rsm import RsmStage
    from rsmgi.scene import load

    r = render(ctx, load("room"), **SIZE, **COMPUTE, point_rsm="paraboloid")
    assert type(r.stage("rsm")) is RsmStage
    r.release()
    assert ctx.error == "GL_NO_ERROR"


def test07_a_fresh_context_draws_the_depth_texture_when_a_stage_first_reads_it(tmp_path):
    """`rsmgi render` makes its own context, on which no framebuffer was bound yet: the
    light volumes read the compute path's depth texture first (a bug found in review)."""
    from rsmgi.cli import main

    out = tmp_path / "splat.png"
    args = ["render", "--scene", "cornell", "--width", "48", "--height", "36", "--vpls", "64",
            "--raster", "compute", "--indirect", "splat", "--out", str(out)]  # fmt: skip
    assert main(args) == 0
    assert out.exists()


def _depth(tex) -> np.ndarray:
    return np.frombuffer(tex.read(), np.float32).reshape(tex.size[1], tex.size[0])


def test08_every_frame_draws_the_depth_for_the_stages_that_read_it(ctx):
    """The half-resolution G-buffer's depth and the VPL overlay's, frame after frame, as
    with the hardware's depth (the camera moves between frames). Only the splats' half
    G-buffer has a depth (their depth test reads it; a gather's is written in compute)."""
    from rsmgi.scene import load

    scene = load("cornell")
    moved = load("cornell")
    moved.camera.eye = (0.4, 1.2, 3.0)
    out = {}
    for name, path in (("hw", HW), ("compute", COMPUTE)):
        r = render(ctx, scene, **SIZE, **path, indirect="splat", indirect_scale=0.5)
        r.render_frame(moved)
        half = r.frame["gbuffer-half"].depth
        half.compare_func = ""
        out[name] = {"half": _depth(half)}
        r.release()
        r = render(ctx, scene, **SIZE, **path)  # the overlay alone reads the depth here
        r.read("vpls")
        r.render_frame(moved)
        out[name]["overlay"] = r.read("vpls").astype(float)
        r.release()
    hw, cp = out["hw"], out["compute"]
    assert (hw["half"] < 1).mean() > 0.5
    assert np.percentile(np.abs(hw["half"] - cp["half"]), 99) < 1e-4
    d = np.abs(hw["overlay"] - cp["overlay"])
    assert np.percentile(d, 99) < 0.05 * hw["overlay"].max()
    assert ctx.error == "GL_NO_ERROR"


def test09_tiles_that_no_view_draws_hold_nothing(ctx):
    """From four lights to three, the compute RSM's fourth tile is empty, as the raster
    RSM's clear leaves it: no VPL from a light that is gone (a bug found in review)."""
    from rsmgi.scene import SpotLight, load

    four = load("cornell")
    four.lights = [SpotLight(position=(x, 1.9, z), direction=(0, -1, 0), intensity=(3, 3, 3))
                   for x, z in ((-0.5, -0.5), (0.5, -0.5), (-0.5, 0.5), (0.5, 0.5))]  # fmt: skip
    three = load("cornell")
    three.lights = four.lights[:3]
    power = {}
    for name, path in (("hw", HW), ("compute", COMPUTE)):
        r = render(ctx, four, **{**SIZE, "vpls": 256, "rsm_size": 64}, **path)
        r.render_frame(three)
        normal = rsm_arrays(r)["normal"]
        power[name] = r.frame["vpls"].read()["flux"].sum()
        s = 64
        assert (normal[s:, s:, 3] == 0).all(), f"{name}: the fourth tile still holds texels"
        r.release()
    assert power["compute"] == pytest.approx(power["hw"], rel=1e-3)
    assert ctx.error == "GL_NO_ERROR"


def test10_the_rsm_and_the_gbuffer_rasterized_together_are_the_same_bits(ctx, monkeypatch):
    """With the compute rasterizer the RSM's and the G-buffer's chains of dispatches run
    link by link together (Stage.steps, pipeline._run_stages), each link binding its own
    buffers and textures: the RSM atlas of two lights (seven views: a point light's cube and
    a spot), the G-buffer and the image are the same bits as with the two stages one after
    the other, and the frame's timings name the pair (a textured floor: both rebuilds
    sample the scene's texture array). Without each dispatch binding the rasterizer's
    buffers this fails. What it cannot catch: a missing rebind of a stage's mesh table
    (the two stages' tables hold the same records, so either serves), and on llvmpipe,
    which runs dispatches one after another, a missing barrier (on a GPU a frame without
    them differs everywhere)."""
    from helpers import raw_texture
    from rsmgi import pipeline
    from rsmgi.scene import load

    room = load("room")
    yy, xx = np.mgrid[0:16, 0:16]
    checker = np.repeat(np.where(((xx // 4 + yy // 4) % 2 == 0)[..., None], 230, 30), 3, 2)
    floor = quad((-1.5, 0.01, 1.5), (3, 0, 0), (0, 0, -3),
                 Material((1.0, 1.0, 1.0), name="checker", texture=checker.astype(np.uint8)),
                 "checker")  # fmt: skip
    scene = Scene([*room.meshes, floor], room.camera, room.lights, name="room-checker")

    def frame(together: bool) -> dict:
        if not together:
            monkeypatch.setattr(pipeline, "independent", lambda a, b: False)
        r = render(ctx, scene, **COMPUTE, **SIZE, visibility="ism")
        r.timer.enabled = True
        r.render_frame(scene)
        r.timer.collect()
        names = set(r.timer.samples)
        f = r.frame
        out = {"names": names, "combined": r.read("combined")}
        for name in ("rsm-position", "rsm-normal", "rsm-flux", "position", "normal", "albedo"):
            out[name] = raw_texture(f[name])
        r.release()
        monkeypatch.undo()
        return out

    together, apart = frame(True), frame(False)
    assert "rsm+gbuffer" in together["names"] and "rsm" not in together["names"]
    assert {"rsm", "gbuffer"} <= apart["names"]
    assert (together["rsm-position"][..., 3] != 0).mean() > 0.3  # 7 of 16 tiles hold views
    assert (together["position"][..., 3] != 0).mean() > 0.5
    for name in ("combined", "rsm-position", "rsm-normal", "rsm-flux", "position", "normal",
                 "albedo"):  # fmt: skip
        np.testing.assert_array_equal(together[name], apart[name], err_msg=name)
    assert ctx.error == "GL_NO_ERROR"


def test11_a_frame_makes_the_mesh_records_once_and_the_next_frame_anew(ctx, monkeypatch):
    """The RSM's and the camera's rasterizers read the same mesh records: a frame makes
    them once for both tables (SceneGeometry.for_frame), and the next frame makes them
    again, so a transform and a base colour changed between frames reach both tables."""
    from rsmgi.passes.mesh_table import MeshTable

    scene = grid_scene()
    calls = []
    records_of = MeshTable.records_of

    def counted(*args):
        calls.append(1)
        return records_of(*args)

    monkeypatch.setattr(MeshTable, "records_of", staticmethod(counted))
    r = render(ctx, scene, **COMPUTE, **SIZE)
    tables = [r.stage("rsm").table, r.stage("gbuffer").table]
    assert len(calls) == 1 and tables[0] is not tables[1]
    mesh = scene.meshes[-1]
    mesh.transform = mesh.transform @ np.diag([1.0, 1.5, 1.0, 1.0]).astype(np.float32)
    mesh.material = Material((0.1, 0.9, 0.2), name="green")
    r.render_frame(scene)
    assert len(calls) == 2
    geometry = r.frame["geometry"]
    want = records_of(scene, geometry, None)[0]
    assert all(table.triangles == records_of(scene, geometry, None)[3] for table in tables)
    for table in tables:  # the layers are (0, 0): the scene has no textures
        assert table.records.read(len(want)) == want
    assert ctx.error == "GL_NO_ERROR"
