"""Light kinds: point lights against closed forms (irradiance, the cube RSM's total flux,
shadows in every face), several lights (linearity, eight of three kinds), their export,
and the closed room against the path tracer."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from helpers import hit_plane_y0, project, render
from rsmgi import Renderer, RenderSettings
from rsmgi.lights import Point, kind_of
from rsmgi.passes.stage import in_power_units
from rsmgi.pipeline import read_texture
from rsmgi.reference.export import export_scene
from rsmgi.scene import (
    Camera,
    DirectionalLight,
    Material,
    PointLight,
    Scene,
    SpotLight,
    box,
    load,
    quad,
    translate,
)


def plane_under_point(height=1.5, intensity=(2.0, 3.0, 4.0), albedo=(0.5, 0.5, 0.5)) -> Scene:
    floor = quad((-6, 0, 6), (12, 0, 0), (0, 0, -12), Material(albedo), "plane")
    return Scene(
        [floor],
        Camera(eye=(0.0, 4.0, 0.0), target=(0.0, 0.0, 0.0), up=(0.0, 0.0, -1.0), fov_y=90.0),
        PointLight(position=(0.3, height, -0.2), intensity=intensity),
        name="plane-point",
    )


def closed_box(light, albedo=(0.6, 0.6, 0.6), half=1.0) -> Scene:
    """A cube of one-sided walls facing in around the origin."""
    inside = box((2 * half,) * 3, Material(albedo), "room")
    inside.normals = -inside.normals
    inside.indices = inside.indices[:, ::-1].copy()  # wound to face inward
    return Scene(
        [inside], Camera(eye=(0.0, 0.0, 0.9 * half), target=(0.0, 0.0, -1.0), fov_y=80.0), light
    )


def test01_point_light_on_a_plane_matches_analytic_irradiance(ctx):
    scene = plane_under_point()
    w = h = 96
    img = render(ctx, scene, width=w, height=h, gi=False, vpls=64).read("direct")
    p = hit_plane_y0(scene.camera, w, h)
    n = np.tile([0.0, 1.0, 0.0], p.shape[:2] + (1,))
    expected = 0.5 / np.pi * scene.light.irradiance_at(p.reshape(-1, 3), n.reshape(-1, 3))
    expected = expected.reshape(p.shape)
    rel = np.abs(img - expected) / expected
    # Every pixel of the floor sees the light through one of the six cube faces.
    assert np.median(rel) < 0.002 and np.percentile(rel, 99.5) < 0.01, np.percentile(rel, 99.5)


def test02_the_cube_rsm_reflects_4_pi_intensity_times_albedo(ctx):
    intensity, albedo = np.array([1.0, 2.0, 3.0]), np.array([0.6, 0.3, 0.9])
    scene = closed_box(PointLight(position=(0.1, -0.2, 0.15), intensity=tuple(intensity)), albedo)
    r = render(ctx, scene, width=16, height=16, gi=False, vpls=64, rsm_size=128)
    flux = read_texture(r.frame.rsm.flux).reshape(-1, 3).astype(np.float64).sum(0)
    flux *= in_power_units(r.frame)  # the RSM holds power-scaled flux
    # The six faces' texels tile the sphere of directions: Σ Δω = 4π.
    np.testing.assert_allclose(flux, 4 * np.pi * intensity * albedo, rtol=2e-3)
    assert r.frame.lights.views == 6


@pytest.mark.parametrize("side", [(1, 0, 0), (0, -1, 0), (0, 0, 1), (-1, 0, 0)])
def test03_a_card_shadows_the_wall_behind_it_through_any_cube_face(ctx, side):
    side = np.asarray(side, np.float64)
    card = box((0.4, 0.4, 0.4), Material((0.5, 0.5, 0.5)), "card")
    card.transform = translate(0.5 * side)
    scene = closed_box(PointLight(position=(0.0, 0.0, 0.0), intensity=(1.0, 1.0, 1.0)))
    scene.meshes.append(card)
    # Look at the wall behind the card from between the card and that wall.
    up = np.asarray(_up(side))
    eye = 0.8 * side - 0.15 * up
    scene.camera = Camera(eye=tuple(eye), target=tuple(side), up=tuple(up), fov_y=110.0)
    w = h = 64
    img = render(ctx, scene, width=w, height=h, gi=False, vpls=64).read("direct")
    r0, c0 = project(scene.camera, w, h, 0.999 * side)  # the wall right behind the card
    assert (img[r0 - 1 : r0 + 2, c0 - 1 : c0 + 2] == 0).all()
    beside = 0.999 * side + 0.8 * up  # the same wall outside the card's shadow (±0.67)
    r1, c1 = project(scene.camera, w, h, beside)
    assert img[r1, c1].min() > 0.05


def _up(d: np.ndarray) -> tuple[float, float, float]:
    return (0.0, 0.0, 1.0) if abs(d[1]) > 0.5 else (0.0, 1.0, 0.0)


def _two_lights() -> list:
    return [
        PointLight(position=(0.3, 2.3, 0.3), intensity=(3.0, 3.0, 3.0)),
        SpotLight(
            position=(-1.5, 2.5, 1.0),
            direction=(1.0, -1.2, -1.5),
            intensity=(12, 10, 8),
            beam_width=25,
            cutoff=35,
        ),
    ]


def test04_two_lights_render_as_the_sum_of_each_alone(ctx):
    settings = {
        "width": 64,
        "height": 48,
        "vpls": 16384,
        "rsm_size": 128,
        "vpl_sampling": "importance",
    }
    images = {}
    for key, lights in (
        ("both", _two_lights()),
        ("a", _two_lights()[:1]),
        ("b", _two_lights()[1:]),
    ):
        scene = load("room")
        scene.lights = lights
        r = render(ctx, scene, **settings)
        images[key] = {v: r.read(v).astype(np.float64) for v in ("direct", "indirect")}
    for view in ("direct", "indirect"):
        both, parts = images["both"][view], images["a"][view] + images["b"][view]
        assert abs(both.sum() / parts.sum() - 1) < 0.01, view
    np.testing.assert_allclose(
        images["both"]["direct"],
        images["a"]["direct"] + images["b"]["direct"],
        rtol=1e-4,
        atol=1e-6,
    )


def eight_lights() -> list:
    lights = []
    for i in range(8):
        a = 2 * np.pi * i / 8
        x, z = 1.6 * np.cos(a), 1.2 * np.sin(a)
        if i % 3 == 0:
            lights.append(PointLight(position=(x, 2.2, z), intensity=(0.5 + 0.1 * i, 0.6, 0.7)))
        elif i % 3 == 1:
            lights.append(
                SpotLight(
                    position=(x, 2.6, z),
                    direction=(-x, -2.0, -z),
                    intensity=(4.0, 3.0 + 0.2 * i, 2.0),
                    beam_width=20,
                    cutoff=30,
                )
            )
        else:
            lights.append(
                DirectionalLight(direction=(-x, -3.0, -z), irradiance=(0.2, 0.2, 0.25), extent=3.5)
            )
    return lights


def test05_eight_lights_of_three_kinds_each_shadowed_and_summed(ctx):
    scene = load("room")
    scene.lights = eight_lights()
    settings = {
        "width": 48,
        "height": 36,
        "vpls": 1024,
        "rsm_size": 64,
        "visibility": "ism",
        "ism_points": 4096,
    }
    with Renderer(ctx, RenderSettings(**settings)) as r:
        r.render_frame(scene)
        assert r.frame.lights.views == 3 * 6 + 5 and r.frame.rsm.size == 8 * 64
        direct, indirect = r.read("direct"), r.read("indirect")
        # Compose lit the pixels itself (the last light in its pass, seven summed before).
        np.testing.assert_allclose(r.read("combined") - indirect, direct, rtol=1e-5, atol=1e-6)
        vpls = r.frame.vpls.read()
        assert np.isfinite(indirect).all() and indirect.mean() > 0
        total = np.zeros_like(direct)
        for light in eight_lights():
            scene.lights = [light]
            r.render_frame(scene)
            total += r.read("direct")
    np.testing.assert_allclose(direct, total, rtol=1e-4, atol=1e-6)
    # The VPL budget follows reflected power: every light's RSM views got some VPLs.
    assert (vpls["flux"].max(1) > 0).mean() > 0.99


def test06_point_light_exports_as_mitsuba_point(tmp_path):
    light = PointLight(position=(0.1, 2.0, -0.3), intensity=(1.0, 2.0, 3.0))
    assert isinstance(kind_of(light), Point)
    scene = load("room")
    d = export_scene(scene, 8, 8, 1, "one", tmp_path)
    assert d["light0"] == {
        "type": "point",
        "intensity": {"type": "rgb", "value": list(map(float, scene.lights[0].intensity))},
        "position": list(map(float, scene.lights[0].position)),
    }
    assert d["light1"]["type"] == "spot" and "light2" not in d


def test07_more_lights_than_the_atlas_can_hold_is_one_clear_error(ctx):
    from rsmgi import InputError

    scene = load("room")
    scene.lights = [PointLight(position=(0.1 * i, 2.0, 0.0)) for i in range(16)]  # 96 views
    limit = ctx.info["GL_MAX_TEXTURE_SIZE"]
    size = limit // 8  # 16 tiles a side would need twice the limit
    settings = RenderSettings(width=16, height=16, vpls=64, rsm_size=size)
    with Renderer(ctx, settings) as r, pytest.raises(InputError, match="--rsm-size: 96 light"):
        r.render_frame(scene)


@pytest.fixture(scope="module")
def variant():
    pytest.importorskip(
        "mitsuba", reason="needs the reference extra: pip install 'rsmgi[reference]'"
    )
    from rsmgi.reference.mitsuba_backend import choose_variant

    return choose_variant()


Z = 4.0


@pytest.mark.mitsuba
def test08_the_room_against_the_path_tracer(ctx, variant):
    """Point + spot light, closed room, ISM: direct within 2%, indirect within 10% (plus
    4σ of the reference's measured noise)."""
    from rsmgi.reference.compare import compare, render_references

    scene = load("room")
    ref = render_references(scene, 64, 64, 256)
    settings = RenderSettings(width=64, height=64, vpls=1024, visibility="ism")
    with Renderer(ctx, settings) as r:
        result = compare(r, scene, ref)
    for name, allowed in (("direct", 0.02), ("indirect", 0.10)):
        m = result["components"][name]
        ratio, noise = np.asarray(m["mean_ratio"]), np.asarray(m["mean_ratio_noise"])
        assert (np.abs(ratio - 1) <= allowed + Z * noise).all(), (name, ratio, noise, variant)


def test09_a_refused_atlas_growth_is_one_error_and_the_renderer_stays_usable(ctx, monkeypatch):
    import moderngl

    from rsmgi import InputError

    with Renderer(ctx, RenderSettings(width=16, height=16, vpls=64, rsm_size=128)) as r:
        r.render_frame(load("spheres"))
        before = r.read()
        real = ctx.texture

        def small_only(size, *args, **kwargs):
            if max(size) > 256:
                raise moderngl.Error("the framebuffer is not complete (INCOMPLETE_ATTACHMENT)")
            return real(size, *args, **kwargs)

        monkeypatch.setattr(ctx, "texture", small_only)
        with pytest.raises(InputError, match="--rsm-size: 512² atlas"):
            r.render_frame(load("room"))  # seven views need a 4×4-tile atlas
        monkeypatch.undo()
        r.render_frame(load("spheres"))  # the old atlas is still there
        np.testing.assert_array_equal(r.read(), before)


def _dimmed(scene, factor: float):
    """`scene` with every light `factor` times as bright."""
    for i, light in enumerate(scene.lights):
        field = "irradiance" if isinstance(light, DirectionalLight) else "intensity"
        value = tuple(float(v) * factor for v in getattr(light, field))
        scene.lights[i] = dataclasses.replace(light, **{field: value})
    return scene


@pytest.mark.parametrize(
    "name, options",
    [
        ("cornell", {"indirect": "interleaved"}),
        ("cornell", {"indirect": "tiled", "visibility": "ism"}),
        ("atrium", {"indirect": "interleaved", "indirect_scale": 0.5}),
        ("glossyroom", {"indirect": "interleaved", "glossy": "on"}),
        ("room", {"indirect": "splat", "bounces": 2}),
        ("wall", {"indirect": "tiled", "near_field": "screen"}),
        ("room", {"indirect": "interleaved", "bounces": 3, "visibility": "ism"}),
        ("shelf", {"indirect": "splat-gs", "indirect_scale": 0.5}),
    ],
)
def test12_a_light_2_to_the_minus_20_as_bright_gives_the_same_image_scaled(ctx, name, options):
    """Radiometric linearity through the half floats: the frame's signals are stored in
    units of its power scale (a power of two from the lights' power), so a dim light's
    indirect light neither flushes to zero nor loses precision (before: cornell's spot at
    1e-5 left the interleaved indirect light 1.6% dark on average, 34% at a pixel)."""
    factor = 2.0**-20
    images, inside = [], []
    for f in (1.0, factor):
        r = render(ctx, _dimmed(load(name), f), width=48, height=32, vpls=64, **options)
        images.append([r.read(v).astype(np.float64) for v in ("direct", "indirect")])
        # inside the frame, the same bits: the indirect signal and the VPLs' flux
        inside.append([r.frame["irradiance"].read(), r.frame.vpls.read()["flux"]])
        assert r.frame.lights.power_scale != 1.0 or f == 1.0
        r.release()
    for bright, dim in zip(*images, strict=True):
        assert bright.max() > 0
        np.testing.assert_allclose(dim / factor, bright, rtol=1e-6, atol=1e-7 * bright.max())
    assert inside[0][0] == inside[1][0]
    np.testing.assert_array_equal(inside[0][1], inside[1][1])
    assert ctx.error == "GL_NO_ERROR"
