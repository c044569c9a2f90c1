"""VPL splotches against a numerically integrated one-bounce reference: a lit wall meets
a floor, and the floor's indirect light near the corner comes from wall points a few
centimetres away, where a point VPL's 1/d² makes bright dots. bench/splotches.py measures
the same on the built-in scenes against Mitsuba."""

from __future__ import annotations

import numpy as np
import pytest

from helpers import gbuffer_arrays, render
from rsmgi.scene import Camera, Material, Scene, SpotLight, quad

WALL_H, HALF_Z = 2.0, 1.5
RHO_WALL, RHO_FLOOR = 0.8, 0.6


def corner() -> Scene:
    floor = quad((0, 0, HALF_Z), (3, 0, 0), (0, 0, -2 * HALF_Z), Material((RHO_FLOOR,) * 3))
    wall = quad((0, 0, HALF_Z), (0, 0, -2 * HALF_Z), (0, WALL_H, 0), Material((RHO_WALL,) * 3))
    return Scene(
        [floor, wall],
        Camera(eye=(1.6, 0.9, 0.0), target=(0.0, 0.15, 0.0), fov_y=60.0),
        SpotLight(
            position=(1.4, 1.6, 0.0),
            direction=(-1.0, -0.35, 0.0),
            intensity=(5.0, 5.0, 5.0),
            beam_width=40,
            cutoff=55,
        ),
    )


def exact_floor_irradiance(scene: Scene, points: np.ndarray) -> np.ndarray:
    """E(x) = ∫_wall ρ/π E_spot(y) cosθ_x cosθ_y / d² dA at floor points, in polar
    coordinates (r, φ) about each point's foot on the wall, geometric in r: fine where
    the integrand peaks (wall points about as far from the foot as x is from the wall).
    Written out by component (the wall is x = 0, the floor y = 0): the same sums as
    SpotLight.irradiance_at's in a quarter of its time."""
    r = np.geomspace(1e-4, 4.0, 96)
    phi = (np.arange(64) + 0.5) / 64 * np.pi
    rr, pp = (a.ravel() for a in np.meshgrid(r, phi, indexing="ij"))
    dA = rr * np.repeat(np.gradient(r), len(phi)) * (np.pi / len(phi))
    light = scene.light
    lx, ly, lz = light.position
    axis = np.asarray(light.direction, float) / np.linalg.norm(light.direction)
    wall_y, wall_dz = rr * np.sin(pp), rr * np.cos(pp)  # y − x on the wall: (−x₀, y, dz)
    out = np.zeros(len(points))
    for s in range(0, len(points), 256):
        x0, z = points[s : s + 256, 0, None], points[s : s + 256, 2, None]
        wall_z = z + wall_dz
        inside = (wall_y <= WALL_H) & (np.abs(wall_z) <= HALF_Z)
        # The spot's irradiance on the wall (normal +x): I f(angle) cos / d².
        tx, ty, tz = lx, ly - wall_y, lz - wall_z  # wall point to the light
        d2_light = tx * tx + ty * ty + tz * tz
        d_light = np.sqrt(d2_light)
        cos_axis = -(tx * axis[0] + ty * axis[1] + tz * axis[2]) / d_light
        cos_wall = np.maximum(tx / d_light, 0)
        e_wall = light.intensity[0] * light.falloff(cos_axis) * cos_wall / d2_light
        # cosθ_x = y / d (floor normal +y), cosθ_y = x₀ / d (wall normal +x), d² = x₀² + r².
        d2 = x0 * x0 + rr * rr
        term = e_wall * wall_y * x0 / (d2 * d2) * dA * inside
        out[s : s + 256] = RHO_WALL / np.pi * term.sum(-1)
    return out


W, H = 128, 96


def floor_pixels(ctx, scene: Scene) -> tuple[np.ndarray, np.ndarray]:
    r = render(ctx, scene, width=W, height=H, vpls=64, gi=False)
    gb = gbuffer_arrays(r)
    r.release()
    p = gb["position"]
    floor = gb["covered"] & (p[..., 1] < 1e-4) & (p[..., 0] > 0.01)
    return floor, p


def check_corner(ctx, scene, floor, points, expected, **settings) -> None:
    r = render(ctx, scene, width=W, height=H, vpls=256, **settings)
    ours = r.read("indirect")[..., 1][floor]
    r.release()
    hot = (ours > 2 * expected).mean()
    ratio = ours.sum() / expected.sum()
    near = points[:, 0] < 0.15  # the 15 cm beside the wall
    near_ratio = ours[near].sum() / expected[near].sum()
    assert floor.sum() > 3000 and near.sum() > 200
    assert hot <= 0.002, f"{hot:.2%} of the floor above 2× the exact indirect light"
    assert abs(ratio - 1) <= 0.05, f"floor's indirect light {ratio:.3f}× the exact"
    assert near_ratio >= 0.85, f"the corner's indirect light is {near_ratio:.3f}× the exact"
    assert ctx.error == "GL_NO_ERROR"


@pytest.fixture(scope="module")
def exact(gl_context):
    """The floor pixels (≥ 1 cm from the wall) and their exact indirect radiance, once:
    every sampler sees the same G-buffer."""
    floor, p = floor_pixels(gl_context, corner())
    return floor, p[floor], RHO_FLOOR / np.pi * exact_floor_irradiance(corner(), p[floor])


# Before the near field (global clamp at 2% of the scene radius): importance sampling
# put 0.5% of the floor above 2× (dots), the grid's 15 cm beside the wall got 0.52×.
@pytest.mark.parametrize("near_field", ["screen", "rsm"])
@pytest.mark.parametrize("sampler", ["grid", "importance"])
def test01_no_splotches_and_no_dark_corner_where_a_floor_meets_a_lit_wall(
    ctx, exact, sampler, near_field
):
    check_corner(ctx, corner(), *exact, vpl_sampling=sampler, near_field=near_field)


# The screen's near field has no emitters here: 0.68× (grid) and 0.80× (importance) in
# the 15 cm beside the wall (docs/validation.md).
@pytest.mark.parametrize("sampler", ["grid", "importance"])
def test02_the_rsm_near_field_keeps_the_corner_when_the_wall_is_off_screen(
    ctx, exact_off_screen, sampler
):
    scene, floor, points, expected = exact_off_screen
    assert floor.all() and points[:, 0].min() > 0.05  # only floor on screen, no wall
    check_corner(ctx, scene, floor, points, expected, vpl_sampling=sampler, near_field="rsm")


@pytest.fixture(scope="module")
def exact_off_screen(gl_context):
    """test02's scene (the camera above the floor, the wall out of view), its floor pixels
    and their exact indirect radiance, once for both samplers."""
    scene = corner()
    scene.camera = Camera(eye=(0.7, 1.1, 0.0), target=(0.7, 0.0, 0.0), up=(1.0, 0.0, 0.0),
                          fov_y=60.0)  # fmt: skip
    floor, p = floor_pixels(gl_context, scene)
    expected = RHO_FLOOR / np.pi * exact_floor_irradiance(scene, p[floor])
    return scene, floor, p[floor], expected


@pytest.mark.parametrize(
    "name, point_rsm",
    [("room", "cube"), ("room", "paraboloid"), ("skylight", "cube")],  # point + spot, sun
)
def test03_the_rsm_near_field_adds_light_for_every_light_kind(ctx, name, point_rsm):
    """Each light's dispatch (its own module) adds a near field ≥ 0 to the VPLs' sum, and
    some: every one of these rooms has corners."""
    from rsmgi.pipeline import read_texture
    from rsmgi.scene import load

    r = render(ctx, load(name), width=48, height=48, vpls=256, indirect="interleaved",
               near_field="rsm", point_rsm=point_rsm)  # fmt: skip
    far = read_texture(r.frame["irradiance-far"])
    near = read_texture(r.frame["irradiance-raw"]) - far
    r.release()
    assert np.isfinite(near).all() and near.min() >= -1e-6 * far.max()
    assert near.sum() > 1e-3 * far.sum()
    assert ctx.error == "GL_NO_ERROR"
