"""Indirect light: one VPL against the formula, splatting against a brute-force sum."""

from __future__ import annotations

import numpy as np
import pytest

from helpers import (
    brute_force_irradiance,
    gbuffer_arrays,
    hit_plane_y0,
    plane_under_spot,
    project,
    render,
    rerun_after,
    vpl_data,
)
from rsmgi.lights.base import LUMINANCE
from rsmgi.passes.stage import CLAMP_CAP, in_power_units
from rsmgi.passes.vpl import VplBuffer
from rsmgi.pipeline import read_texture
from rsmgi.scene import Camera, load


def inject_vpls(r, position, normal, flux, radius) -> VplBuffer:
    """VPLs of `flux` watts: the buffer holds them in the frame's power units."""
    data = vpl_data(len(position))
    scaled = np.asarray(flux) / in_power_units(r.frame)
    data[:, 0, :3], data[:, 1, :3], data[:, 2, :3], data[:, 2, 3] = position, normal, scaled, radius
    r.frame.vpls.buffer.write(data.tobytes())
    return r.frame.vpls


@pytest.mark.parametrize("mode", ["splat", "splat-gs"])
def test01_one_vpl_lights_a_plane_as_flux_cos_cos_over_pi_d2(ctx, mode):
    scene = plane_under_spot(albedo=(0.5, 0.5, 0.5))
    w = h = 64
    r = render(ctx, scene, width=w, height=h, vpls=1, indirect=mode, clamp_distance=0.01)
    vpl_pos, flux, height = np.array([0.3, 0.5, -0.2]), np.array([0.2, 0.4, 0.6]), 0.5
    inject_vpls(r, [vpl_pos], [(0, -1, 0)], [flux], [100.0])
    rerun_after(r, "vpls")
    irr = r.read("irradiance")  # in W/m²
    p = hit_plane_y0(scene.camera, w, h)
    d2 = ((p - vpl_pos) ** 2).sum(-1)
    expected = flux * (height**2 / (np.pi * d2**2))[..., None]  # cosθ = h/d at both ends
    np.testing.assert_allclose(irr, expected, rtol=2e-3)
    # Composed radiance is albedo/π times that irradiance.
    np.testing.assert_allclose(r.read("indirect"), 0.5 / np.pi * expected, rtol=2e-3)


@pytest.mark.parametrize("mode", ["splat", "splat-gs"])
def test01b_the_distance_clamp_bounds_a_vpl_right_above_the_plane(ctx, mode):
    scene = plane_under_spot()
    w = h = 64
    clamp, height = 0.3, 0.05
    r = render(ctx, scene, width=w, height=h, vpls=1, indirect=mode, clamp_distance=clamp)
    vpl_pos, flux = np.array([0.0, height, 0.0]), np.array([0.3, 0.3, 0.3])
    inject_vpls(r, [vpl_pos], [(0, -1, 0)], [flux], [100.0])
    rerun_after(r, "vpls")
    irr = r.read("irradiance")  # in W/m²
    p = hit_plane_y0(scene.camera, w, h)
    d2 = ((p - vpl_pos) ** 2).sum(-1)
    cos2 = height**2 / d2
    expected = flux * (cos2 / (np.pi * np.maximum(d2, clamp**2)))[..., None]
    assert (d2 < clamp**2).sum() > 20  # pixels where the clamp is in force
    np.testing.assert_allclose(irr, expected, rtol=2e-3)


def _camera_case(scene, case: str) -> dict:
    if case == "outside":
        return {"splat_threshold": 8.0}
    scene.camera = Camera(eye=(0.2, 0.3, 0.9), target=(-0.4, 0.35, 0.0), fov_y=70.0)
    return {"splat_threshold": 0.1}


@pytest.mark.parametrize("case", ["outside", "inside"])
@pytest.mark.parametrize("mode", ["splat", "splat-gs"])
def test02_splat_equals_brute_force_sum_with_the_same_cut(ctx, mode, case):
    scene = load("spheres")
    settings = _camera_case(scene, case)
    # Grid VPLs: their fluxes, and so their volumes' radii, differ (importance: all equal).
    r = render(
        ctx, scene, width=96, height=72, vpls=144, indirect=mode, vpl_sampling="grid", **settings
    )
    vpls = r.frame.vpls.read()
    lit = vpls["radius"] > 0
    inside = np.linalg.norm(vpls["position"] - scene.camera.eye, axis=1) < vpls["radius"]
    frac = inside[lit].mean()
    # "inside": the camera sits inside most volumes, and outside the rest.
    assert frac == 0 if case == "outside" else 0.5 < frac < 1
    gb = gbuffer_arrays(r)
    cap = CLAMP_CAP * scene.bounding_sphere()[1]
    expected = brute_force_irradiance(gb, vpls, cap=cap)  # each VPL's disc clamp
    got = read_texture(r.frame["irradiance-far"])  # the VPLs' sum, before the near field
    assert expected.max() > 0.05
    np.testing.assert_allclose(got, expected, rtol=1e-3, atol=1e-4 * expected.max())


def test03_splat_and_splat_gs_give_the_same_image(ctx):
    images = [
        render(ctx, load("cornell"), width=80, height=80, vpls=256, indirect=m).read("combined")
        for m in ("splat", "splat-gs")
    ]
    np.testing.assert_allclose(images[0], images[1], rtol=1e-4, atol=1e-6)


def test04_no_gi_gives_exactly_zero_indirect(ctx):
    r = render(ctx, load("spheres"), width=64, height=48, vpls=64, gi=False)
    assert (r.read("indirect") == 0).all()
    assert np.array_equal(r.read("combined"), r.read("direct"))


def test05_underside_of_the_white_sphere_is_lit_red_by_the_floor(ctx):
    scene = load("spheres")
    w, h = 128, 96
    r = render(ctx, scene, width=w, height=h, vpls=256)
    centre = next(m for m in scene.meshes if m.name == "white_sphere").transform[:3, 3]
    n = np.array([0.0, -0.6, 0.8])
    row, col = project(scene.camera, w, h, centre + 0.5 * n)
    assert r.read("direct")[row, col].max() == 0  # faces away from the light
    red, green, blue = r.read("indirect")[row, col]
    assert red > 0.05 and red > 4 * green and red > 4 * blue


def test06_indirect_energy_converges_as_vpls_grow(ctx):
    energies = []
    for n in (256, 1024, 4096):
        img = render(ctx, load("spheres"), width=64, height=48, vpls=n).read("indirect")
        energies.append(img.sum())
    e256, e1024, e4096 = energies
    assert abs(e1024 / e4096 - 1) < abs(e256 / e4096 - 1) + 1e-6
    assert abs(e1024 / e4096 - 1) < 0.02


def test07_grid_vpls_carry_the_rsm_flux_and_radius_grows_with_its_sqrt(ctx):
    scene = plane_under_spot()
    r = render(ctx, scene, width=16, height=16, vpls=1024, rsm_size=256, radius_scale=1.5)
    rsm_total = read_texture(r.frame.rsm.flux).reshape(-1, 3).sum(0)
    vpls = r.frame.vpls.read()
    np.testing.assert_allclose(vpls["flux"].sum(0), rsm_total, rtol=0.02)
    # r = s·sqrt(Y(Φ)/(π E_cut)), E_cut = T·Y(Φ_light)/(π R² N)
    y = vpls["flux"] @ LUMINANCE * in_power_units(r.frame)  # the buffer's flux is power-scaled
    cone = 2 * np.pi * (1 - np.cos(np.radians(30)))  # beam part of ∫f dω ...
    theta = np.linspace(np.radians(30), np.radians(40), 2001)
    cone += (
        2 * np.pi * np.trapezoid((np.radians(40) - theta) / np.radians(10) * np.sin(theta), theta)
    )
    power = cone * float(np.array(scene.light.intensity) @ LUMINANCE)
    e_cut = 0.03 * power / (np.pi * scene.bounding_sphere()[1] ** 2 * 1024)
    np.testing.assert_allclose(vpls["radius"], 1.5 * np.sqrt(y / (np.pi * e_cut)), rtol=1e-4)


def test08_moving_an_object_updates_direct_and_indirect_in_the_same_renderer(ctx):
    scene = load("spheres")
    r = render(ctx, scene, width=96, height=72, vpls=64)
    before = {v: r.read(v).copy() for v in ("direct", "indirect")}
    blue = next(m for m in scene.meshes if m.name == "blue_sphere")
    blue.transform = blue.transform.copy()
    blue.transform[:3, 3] += (0.0, 0.0, -1.0)
    r.render_frame(scene)
    for view, old in before.items():
        assert np.abs(r.read(view) - old).max() > 1e-2, view
    assert ctx.error == "GL_NO_ERROR"


def test09_the_compute_downsample_writes_the_drawn_texels(ctx):
    """--indirect-scale 0.5: the gathers' half G-buffer is written by a compute pass, the
    splats' (which need its depth) by a draw. Both take the same texels of the full one,
    albedo included (the glossy part's), at an odd size too."""
    from helpers import raw_texture, run_stage
    from rsmgi.passes.resample import Downsample

    r = render(ctx, load("glossyroom"), width=37, height=26, vpls=16, glossy="on")
    size = {"width": 37, "height": 26, "albedo": True}
    halves = []
    for depth in (True, False):
        f, _ = run_stage(ctx, Downsample, {"gbuffer": r.frame.gbuffer}, ("gbuffer-half",),
                         depth=depth, **size)  # fmt: skip
        half = f["gbuffer-half"]
        assert (half.depth is not None) == depth
        halves.append([raw_texture(t) for t in (half.position, half.normal, half.albedo)])
    full = raw_texture(r.frame.gbuffer.position)[::-1]  # rows bottom first, as GL's
    np.testing.assert_array_equal(halves[0][0][::-1], full[::2, ::2])
    assert (halves[0][0][..., 3] > 0).mean() > 0.5  # mostly surfaces, not background
    for drawn, computed in zip(*halves, strict=True):
        np.testing.assert_array_equal(computed, drawn)
    r.release()
    assert ctx.error == "GL_NO_ERROR"


@pytest.mark.parametrize(
    "scene, options",
    [
        ("glossyroom", {"indirect": "interleaved", "glossy": "on"}),
        ("cornell", {"indirect": "tiled"}),
        ("cornell", {"indirect": "splat"}),
    ],
)
def test10_the_indirect_view_is_combined_less_direct_and_made_when_read(ctx, scene, options):
    """The frame does not write the indirect radiance (compose.glsl's INDIRECT_VIEW makes it
    when read): it is still combined − direct, and the frame's, not an earlier one's."""
    r = render(ctx, load(scene), width=64, height=48, vpls=64, **options)
    assert "indirect" not in r.frame.resources  # not made by the frame
    combined, direct, indirect = (r.read(v) for v in ("combined", "direct", "indirect"))
    assert indirect.max() > 0
    np.testing.assert_allclose(indirect, combined - direct, rtol=1e-5, atol=1e-6)
    r.render_frame(load(scene), gi_intensity=2.0)
    np.testing.assert_allclose(r.read("indirect"), 2 * indirect, rtol=1e-5, atol=1e-6)
    r.release()
    assert ctx.error == "GL_NO_ERROR"


@pytest.mark.parametrize("near_field, in_frame", [("rsm", False), ("screen", True)])
def test10b_the_frame_writes_direct_light_alone_only_where_a_stage_reads_it(
    ctx, near_field, in_frame
):
    """Compose lights each pixel with the last light itself; the direct stage runs in the
    frame only for the screen-space near field, which reads it, and else as the view."""
    r = render(ctx, load("cornell"), width=32, height=24, vpls=64, near_field=near_field)
    assert "combined" not in r.frame.resources  # the frame writes only the display image
    assert ("direct" in [s.name for s in r.stages]) is in_frame
    assert ("direct" in r.frame.resources) is in_frame
    direct = r.read("direct")
    assert direct.max() > 0
    np.testing.assert_allclose(r.read("combined") - r.read("indirect"), direct, atol=1e-6)
    assert "combined" in r.frame.resources  # read: made by its view stage
    if in_frame:  # compose reads the frame's sum rather than lighting the pixels again
        tex = r.frame["direct"]
        tex.write(bytes(16 * tex.width * tex.height))  # RGBA32F zeros
        r.frame.resources.pop("combined")
        np.testing.assert_allclose(r.read("combined"), r.read("indirect"), atol=1e-6)
    r.release()
    assert ctx.error == "GL_NO_ERROR"


@pytest.mark.parametrize("mode, filtered", [("interleaved", "f2"), ("tiled", "f4")])
def test11_the_filtered_irradiance_is_half_floats_only_where_its_input_was(ctx, mode, filtered):
    """The near field feeds the filter's first pass, which writes half floats: so does the
    near field. The filter's output is half floats after an interleaved gather (already
    half floats), floats where it adds the tiled gather's full-precision sum."""
    r = render(ctx, load("cornell"), width=32, height=24, vpls=64, indirect=mode)
    assert r.frame["irradiance-raw"].dtype == "f2"
    assert r.frame["irradiance"].dtype == filtered
    assert r.frame["irradiance-far"].dtype == ("f2" if mode == "interleaved" else "f4")
    r.release()
    assert ctx.error == "GL_NO_ERROR"
