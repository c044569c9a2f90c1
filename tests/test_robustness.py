"""A new user's first hour: bad input from Python refused in one clear error, settings that
cannot be half applied, and GPU objects that are released (counted by GL itself)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import rsmgi
from rsmgi import InputError, Renderer, RenderSettings
from rsmgi.gpu.resources import live_gl_objects
from rsmgi.scene import Material, Mesh, load, quad, translate

TINY = {"width": 32, "height": 24, "vpls": 64, "rsm_size": 64}


@pytest.mark.parametrize("scene", [None, 123, 1.5, ["spheres"]])
def test01_render_refuses_what_is_not_a_scene(ctx, scene):
    with pytest.raises(InputError, match="expected a Scene"):
        rsmgi.render(scene, ctx=ctx, **TINY)


def test02_render_frame_refuses_what_is_not_a_scene(ctx):
    with Renderer(ctx, RenderSettings(**TINY)) as r, pytest.raises(InputError, match="Scene"):
        r.render_frame(None)


def test03_numpy_scalars_are_settings_like_python_numbers(ctx):
    s = RenderSettings(
        width=np.int64(32), height=np.int32(24), vpls=np.int32(64), rsm_size=np.uint16(64),
        exposure=np.float32(1.5), gi_intensity=np.float64(0.5), seed=np.uint32(7),
    )  # fmt: skip
    assert (type(s.width), type(s.vpls), type(s.exposure), type(s.seed)) == (int, int, float, int)
    assert s == RenderSettings(
        width=32, height=24, vpls=64, rsm_size=64, exposure=1.5, gi_intensity=0.5, seed=7
    )
    image = rsmgi.render("spheres", ctx=ctx, **s.as_dict())
    assert image.shape == (24, 32, 3) and np.isfinite(image).all()


@pytest.mark.parametrize(
    "kwargs,needle",
    [
        ({"width": 32.0}, "--width"),
        ({"width": True}, "--width"),
        ({"seed": 1 << 32}, "--seed"),
        ({"seed": -1}, "--seed"),
        ({"gi_intensity": 1e39}, "--gi-intensity"),
        ({"exposure": 1e30}, "--exposure"),
        ({"exposure": 0.0}, "--exposure"),
        ({"radius_scale": float("inf")}, "--radius-scale"),
        ({"clamp_distance": 1e30}, "--clamp-distance"),
        ({"vpls": 1 << 22}, "--vpls"),
        ({"gi": "yes"}, "gi"),
    ],
)
def test04_out_of_range_numbers_are_refused(kwargs, needle):
    with pytest.raises(InputError, match=needle):
        RenderSettings(**{**TINY, **kwargs})


def test05_settings_of_a_live_renderer_cannot_change(ctx):
    with Renderer(ctx, RenderSettings(**TINY)) as r:
        with pytest.raises(dataclasses.FrozenInstanceError):
            r.settings.width = 64
        # Per-frame seeds go through render_frame, and are range-checked there too.
        r.render_frame(load("spheres"), seed=3)
        with pytest.raises(InputError, match="--seed"):
            r.render_frame(load("spheres"), seed=1 << 33)


def _plane(**changes) -> Mesh:
    mesh = quad((-1, 0, 1), (2, 0, 0), (0, 0, -2), Material())
    for key, value in changes.items():
        setattr(mesh, key, value)
    return mesh


def _scene_with(mesh: Mesh):
    scene = load("spheres")
    scene.meshes.append(mesh)
    return scene


@pytest.mark.parametrize(
    "make,needle",
    [
        (lambda: Mesh(np.eye(4, 3), np.ones((4, 3)), [0, 1, 2, 3], Material()), "multiple of 3"),
        (lambda: Mesh(np.eye(3), np.ones((3, 3)), [0, -1, 2], Material()), "indices"),
        (lambda: Mesh(np.eye(3), np.ones((3, 3)), [0.0, 1.0, 2.0], Material()), "indices"),
    ],
)  # fmt: skip
def test06_malformed_indices_are_refused_when_the_mesh_is_made(make, needle):
    with pytest.raises(InputError, match=needle):
        make()


@pytest.mark.parametrize(
    "mesh,needle",
    [
        (_plane(transform=np.diag([1.0, 0.0, 1.0, 1.0])), "singular"),
        (_plane(transform=np.diag([1.0, 1.0, 1.0, 2.0])), "affine"),
        (_plane(positions=np.full((4, 3), 1e30, np.float32)), "float32"),
        (_plane(transform=translate((1e7, 0, 0))), "float32"),
        (_plane(normals=np.zeros((4, 3), np.float32)), "zero length"),
        (_plane(positions=np.full((4, 3), np.nan, np.float32)), "NaN"),
    ],
)  # fmt: skip
def test07_unusable_meshes_are_refused_before_any_gpu_work(ctx, mesh, needle):
    with pytest.raises(InputError, match=needle):
        rsmgi.render(_scene_with(mesh), ctx=ctx, **TINY)


def test08_light_values_beyond_float32_headroom_are_refused(ctx):
    scene = load("spheres")
    scene.light.intensity = (1e30, 1e30, 1e30)
    with pytest.raises(InputError, match="intensity"):
        rsmgi.render(scene, ctx=ctx, **TINY)
    scene = load("spheres")
    scene.light.position = (1e30, 3.0, 0.0)
    with pytest.raises(InputError, match="position"):
        rsmgi.render(scene, ctx=ctx, **TINY)


def test09_an_allocation_the_gpu_refuses_is_one_error_naming_the_setting(ctx):
    from rsmgi.gpu import is_software

    if not is_software(ctx):
        pytest.skip("a GPU may well allocate 16384² targets; llvmpipe refuses them")
    limit = rsmgi.gpu.max_image_size(ctx)
    with pytest.raises(InputError, match="--width/--height"):
        Renderer(ctx, RenderSettings(width=limit, height=limit))
    with pytest.raises(InputError, match="--rsm-size"):
        Renderer(ctx, RenderSettings(rsm_size=limit, **{k: TINY[k] for k in ("width", "height")}))
    # The context is left clean (the ctx fixture checks ctx.error) and still renders.
    assert rsmgi.render("spheres", ctx=ctx, **TINY).max() > 0


def test09b_any_gpu_allocation_error_becomes_bad_input(ctx, monkeypatch):
    import moderngl

    from rsmgi.passes import ism

    def refuse(*args, **kwargs):
        raise moderngl.Error("the framebuffer is not complete (INCOMPLETE_ATTACHMENT)")

    monkeypatch.setattr(ism.IsmStage, "__init__", refuse)
    before = _gl_counts()
    with pytest.raises(InputError, match="--ism-size/--ism-points: 32/65536 needs more"):
        Renderer(ctx, RenderSettings(visibility="ism", **TINY))
    after = _gl_counts()  # what was built before the failure is released again
    assert {k: after[k] - before[k] for k in after if k != "Program"} == dict.fromkeys(
        (k for k in after if k != "Program"), 0
    )


def _gl_counts() -> dict[str, int]:
    return live_gl_objects(1 << 13)


def test10_rebuilt_meshes_keep_the_gl_object_count_flat_and_release_frees_all(ctx):
    before = _gl_counts()
    settings = RenderSettings(visibility="ism", ism_points=1024, **TINY)
    with Renderer(ctx, settings) as r:
        r.render_frame(load("spheres"))
        after_one = _gl_counts()
        for k in range(12):  # new Mesh objects every frame, as animation makes them
            scene = load("spheres" if k % 2 else "wall")
            r.render_frame(scene)
            del scene
        r.render_frame(load("spheres"))
        assert _gl_counts() == after_one
    released = _gl_counts()
    for kind in ("Buffer", "Texture", "Framebuffer", "VertexArray", "Query"):
        assert released[kind] == before[kind], (kind, before, released)
    # A released program stays alive while it is still bound: at most the last two.
    assert released["Program"] - before["Program"] <= 2
    Renderer(ctx, settings).release()
    assert _gl_counts() == released  # a second build and release leaves nothing more


def test11_render_with_a_callers_context_releases_what_it_made(ctx):
    rsmgi.render("spheres", ctx=ctx, **TINY)
    first = _gl_counts()
    for _ in range(3):
        rsmgi.render("cornell", ctx=ctx, **TINY)
    assert _gl_counts() == first


def test12_save_writes_png_and_exr_and_refuses_a_linear_png(ctx, tmp_path):
    image = rsmgi.render("spheres", ctx=ctx, out=tmp_path / "a.png", **TINY)
    rsmgi.save(tmp_path / "b.exr", image)
    assert (tmp_path / "a.png").stat().st_size > 0 and (tmp_path / "b.exr").stat().st_size > 0
    with pytest.raises(InputError, match="read_display"):
        rsmgi.save(tmp_path / "c.png", image)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.png", "b.exr"]


def test13_a_released_renderer_says_so(ctx):
    r = Renderer(ctx, RenderSettings(**TINY))
    r.release()
    r.release()  # twice is harmless
    with pytest.raises(RuntimeError, match="released"):
        r.render_frame(load("spheres"))


def test14_a_renderer_works_after_another_context_came_and_went(ctx):
    from rsmgi.gpu import create_context

    with Renderer(ctx, RenderSettings(**TINY)) as r:
        first = r.render_frame(load("spheres")) and r.read()
        other = create_context()  # as the CLI or a README snippet does
        rsmgi.render("spheres", ctx=other, **TINY)
        other.release()
        r.render_frame(load("spheres"))
        np.testing.assert_array_equal(r.read(), first)
    with Renderer(ctx, RenderSettings(**TINY)) as r:  # and a new one builds
        r.render_frame(load("spheres"))
        np.testing.assert_array_equal(r.read(), first)
