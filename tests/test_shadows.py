"""Shadows of the direct light against exact ray-cast visibility: no light through
junctions where an occluder meets its receiver, no acne (bench/shadows.py measures the
same at full size)."""

from __future__ import annotations

import numpy as np
import pytest

from helpers import direct_and_exact, gbuffer_arrays, lone_sphere, render, tilted_plane
from rsmgi.lights.base import LUMINANCE as LUM
from rsmgi.reference.raycast import leak_metrics
from rsmgi.scene import Camera, DirectionalLight, Material, Scene, load, quad


def test01_no_sunlight_through_wall_ceiling_junctions(ctx):
    # Before the occluder-plane test: 74% of the true direct energy leaked at the
    # junctions at RSM 512 (bias of up to 30 texels on grazingly lit walls).
    ours, exact, _ = direct_and_exact(ctx, load("skylight"), 160, 120)
    m = leak_metrics(ours @ LUM, exact @ LUM)
    assert m["junctions"] <= 0.01, m
    # The filtered edges of the true shadows: as much light leaks as is missing there.
    assert m["leaked"] <= 0.03 and m["missing"] <= 0.03, m
    assert abs(m["leaked"] - m["missing"]) <= 0.01, m


@pytest.mark.parametrize("incidence", [10, 30, 50, 70, 80])
def test02_no_acne_on_a_lit_plane(ctx, incidence):
    ours, exact, _ = direct_and_exact(ctx, tilted_plane(incidence), 96, 96)
    lit = exact[..., 1] > 0
    assert lit.mean() > 0.9
    below = (ours[..., 1][lit] < 0.9 * exact[..., 1][lit]).mean()
    assert below <= 0.001, f"{below:.2%} of the plane's pixels in acne"
    assert np.allclose(ours[lit], exact[lit], rtol=1e-3)


def test03_no_acne_on_a_sphere_of_interpolated_normals(ctx):
    # Extending texels along their interpolated normals put dots over the whole sphere:
    # the test uses each facet's own plane.
    scene = lone_sphere()
    r = render(ctx, scene, width=96, height=96, gi=False)
    gb = gbuffer_arrays(r)
    cos = (gb["normal"] @ -np.asarray(scene.light.direction)) * gb["covered"]
    expected = gb["albedo"][..., 1] / np.pi * cos
    lit = cos > np.cos(np.radians(80))
    assert lit.sum() > 1000
    below = (r.read("direct")[..., 1][lit] < 0.9 * expected[lit]).mean()
    r.release()
    assert below <= 0.001, f"{below:.2%} of the sphere's lit pixels in acne"


def test04_floor_beside_a_lit_wall_is_not_darkened(ctx):
    # A depth test's filter reads the wall's texels as occluders of the floor beside it.
    grey = Material((0.8, 0.8, 0.8))
    floor = quad((-2, 0, 2), (4, 0, 0), (0, 0, -4), grey, "floor")
    wall = quad((1, 0, -2), (0, 0, 4), (0, 2, 0), grey, "wall")  # faces -x, toward the sun
    scene = Scene(
        [floor, wall],
        Camera(eye=(-0.5, 1.5, 0.0), target=(1.0, 0.0, 0.0), fov_y=50.0),
        DirectionalLight(direction=(0.6, -0.8, 0.0), irradiance=(1.0, 1.0, 1.0), extent=3.0),
    )
    ours, exact, gb = direct_and_exact(ctx, scene, 96, 96, rsm=64)  # 9 cm texels: wide bands
    inside = gb["covered"] & (gb["position"][..., 0] < 1.0 + 1e-4)  # this side of the wall
    assert (exact[..., 1][inside] > 0).all()  # nothing here is in shadow
    beside = (gb["position"][..., 1] < 1e-3) & (gb["position"][..., 0] > 0.8)  # ≤ 20 cm
    assert beside.sum() > 100
    assert np.allclose(ours[beside], exact[beside], rtol=1e-3)
    corner = gb["position"][..., 0] > 0.999  # the wall's foot, too
    assert np.allclose(ours[corner], exact[corner], rtol=1e-3)
