"""Direct light and the RSM against closed forms."""

from __future__ import annotations

import numpy as np

from helpers import hit_plane_y0, plane_under_spot, project, render
from rsmgi.passes.stage import in_power_units
from rsmgi.pipeline import read_texture
from rsmgi.scene import Camera, DirectionalLight, Material, Scene, load, quad

W, H = 96, 96


def test01_plane_under_spot_matches_analytic_irradiance(ctx):
    scene = plane_under_spot()
    r = render(ctx, scene, width=W, height=H, gi=False, vpls=64)
    img = r.read("direct")
    p = hit_plane_y0(scene.camera, W, H)
    n = np.tile([0.0, 1.0, 0.0], p.shape[:2] + (1,))
    E = scene.light.irradiance_at(p.reshape(-1, 3), n.reshape(-1, 3)).reshape(p.shape)
    expected = 0.5 / np.pi * E
    lit = expected[..., 2] > 0.01 * expected[..., 2].max()
    assert lit.sum() > 0.2 * W * H
    rel = np.abs(img[lit] - expected[lit]) / expected[lit]
    # The cone's edge is where a pixel straddles the linear ramp; compare inside it.
    assert np.median(rel) < 0.005
    assert np.percentile(rel, 99) < 0.02
    assert (img[expected[..., 0] == 0] == 0).all()  # outside the cutoff: nothing


def test02_directional_light_on_a_plane_gives_e_cos(ctx):
    floor = quad((-3, 0, 3), (6, 0, 0), (0, 0, -6), Material((0.6, 0.4, 0.2)), "plane")
    d = np.array([1.0, -2.0, 0.5])
    scene = Scene(
        [floor],
        Camera(eye=(0, 3, 0.01), target=(0, 0, 0), fov_y=60),
        DirectionalLight(direction=tuple(d), irradiance=(2.0, 3.0, 4.0), extent=4.0),
    )
    img = render(ctx, scene, width=64, height=64, gi=False, vpls=64).read("direct")
    cos = -(d / np.linalg.norm(d))[1]
    expected = np.array([0.6, 0.4, 0.2]) / np.pi * np.array([2.0, 3.0, 4.0]) * cos
    np.testing.assert_allclose(img[8:-8, 8:-8].reshape(-1, 3).mean(0), expected, rtol=1e-3)
    np.testing.assert_allclose(img[8:-8, 8:-8].reshape(-1, 3).std(0), 0, atol=1e-4)


def test03_point_in_shadow_gets_no_direct_light_and_a_lit_one_does(ctx):
    scene = load("spheres")
    w, h = 128, 96
    img = render(ctx, scene, width=w, height=h, gi=False, vpls=64).read("direct")
    sphere = next(m for m in scene.meshes if m.name == "white_sphere")
    below = sphere.transform[:3, 3] * [1, 0, 1]  # the floor right under the sphere's centre
    row, col = project(scene.camera, w, h, below + [0, 0, 0.3])
    assert (img[row - 1 : row + 2, col - 1 : col + 2] == 0).all()
    row, col = project(scene.camera, w, h, (0.0, 0.0, 1.2))
    assert img[row, col, 0] > 0.1


def test04_rsm_flux_sums_to_the_reflected_power_of_the_cone(ctx):
    scene = plane_under_spot(cutoff=40.0, beam=25.0, albedo=(0.5, 0.25, 1.0))
    r = render(ctx, scene, width=32, height=32, gi=False, vpls=64, rsm_size=256)
    flux = np.frombuffer(r.frame.rsm.flux.read(), np.float32).reshape(-1, 4)[:, :3]
    flux = flux * in_power_units(r.frame)  # the RSM holds power-scaled flux
    theta = np.linspace(0, np.radians(40), 20001)
    f = scene.light.falloff(np.cos(theta))
    cone = 2 * np.pi * np.trapezoid(f * np.sin(theta), theta)  # ∫ f dω over the cone
    expected = np.array([0.5, 0.25, 1.0]) * np.array(scene.light.intensity) * cone
    np.testing.assert_allclose(flux.sum(0), expected, rtol=0.01)


def test04b_directional_rsm_flux_is_irradiance_times_texel_area(ctx):
    floor = quad((-20, 0, 20), (40, 0, 0), (0, 0, -40), Material((0.5, 0.25, 1.0)), "plane")
    d = (0.3, -1.0, 0.2)
    scene = Scene(
        [floor],
        Camera(eye=(0, 3, 0.01), target=(0, 0, 0), fov_y=60),
        DirectionalLight(direction=d, irradiance=(2.0, 3.0, 4.0), extent=2.5),
    )
    r = render(ctx, scene, width=16, height=16, gi=False, vpls=64, rsm_size=128)
    flux = read_texture(r.frame.rsm.flux).reshape(-1, 3).sum(0) * in_power_units(r.frame)
    # The plane covers the whole RSM: all of its (2·extent)² cross-section is reflected.
    expected = np.array([0.5, 0.25, 1.0]) * np.array([2.0, 3.0, 4.0]) * (2 * 2.5) ** 2
    np.testing.assert_allclose(flux, expected, rtol=1e-4)


def test05_back_of_a_one_sided_surface_is_black_and_casts_no_flux(ctx):
    # The plane faces down, away from the light above and the camera above.
    floor = quad((-3, 0, -3), (6, 0, 0), (0, 0, 6), Material((0.8, 0.8, 0.8)), "down")
    scene = plane_under_spot()
    scene.meshes = [floor]
    r = render(ctx, scene, width=32, height=32, vpls=64, rsm_size=64)
    assert (r.read("combined") == 0).all()
    assert (read_texture(r.frame.rsm.flux) == 0).all()
    floor.material.two_sided = True
    r.render_frame(scene)
    assert r.read("direct").max() > 0.05
    assert read_texture(r.frame.rsm.flux).max() > 0
    # Seen from behind, a two-sided surface turns its normal towards the light.
    lit = read_texture(r.frame.rsm.flux).max(-1) > 0
    assert (read_texture(r.frame.rsm.normal)[lit][:, 1] > 0.99).all()


def test06_moving_the_light_moves_the_shadow(ctx):
    scene = load("spheres")
    w, h = 128, 96
    r = render(ctx, scene, width=w, height=h, vpls=64)
    sphere_foot = next(m for m in scene.meshes if m.name == "white_sphere").transform[:3, 3]
    row, col = project(scene.camera, w, h, sphere_foot * [1, 0, 1] + [0, 0, 0.3])
    before = r.read("direct")[row, col].copy()
    indirect_before = r.read("indirect").copy()
    # From the front and lower down, the light now reaches the floor under the sphere.
    target = sphere_foot * [1, 0, 1] + [0, 0, 0.3]
    scene.light.position = tuple(target + [0.0, 2.0, 2.7])
    scene.light.direction = (0.0, -2.0, -2.7)
    r.render_frame(scene)
    after = r.read("direct")[row, col]
    assert before.max() == 0 and after[0] > 0.05
    assert np.abs(r.read("indirect") - indirect_before).max() > 1e-3
