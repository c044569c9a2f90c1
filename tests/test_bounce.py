"""Further bounces (`--bounces`, passes/bounce.py): in a closed room every watt reflected
lands on a wall, so each generation of VPLs carries ρ times the power of the one before
(less what the distance clamp keeps back), and the generations share --vpls by that
power; each interleaving subset holds its share of
every generation; the candidates follow moving meshes; imperfect shadow maps stop a
bounce through a wall; and the result matches Mitsuba at path depth 2 + bounces."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from helpers import render
from rsmgi.passes.albedo import mean_albedo
from rsmgi.scene import load, translate

SIZE = {"width": 48, "height": 36, "rsm_size": 64}


def generation_power(renderer) -> tuple[list[int], np.ndarray]:
    """Each generation's VPLs per subset, and its total flux (mean over channels)."""
    v = renderer.frame["vpls"]
    subsets = v.k * v.k
    flux = v.read()["flux"].reshape(subsets, v.count // subsets, 3)
    edges = np.cumsum([0, *v.generations])
    return v.generations, np.array([flux[:, a:b].sum() / 3 for a, b in itertools.pairwise(edges)])


@pytest.mark.parametrize("indirect", ["tiled", "interleaved"])
def test01_each_generation_carries_rho_times_the_one_before_in_a_closed_room(ctx, indirect):
    scene = load("whiteroom")
    rho = mean_albedo(scene)
    assert rho == pytest.approx(0.8)
    r = render(ctx, scene, **SIZE, vpls=256, bounces=3, indirect=indirect)
    counts, power = generation_power(r)
    # The budget follows the power: ρ̄ times the VPLs per subset, each generation, and
    # the generations share --vpls: the first gets 1/(1 + ρ̄ + ρ̄²) of it.
    assert counts[1] == round(counts[0] * rho) and counts[2] == round(counts[1] * rho)
    subsets = 1 if indirect == "tiled" else 16
    assert counts[0] - int(256 / (1 + rho + rho**2)) // subsets in (0, 1)
    assert abs(r.frame["vpls"].count - 256) <= subsets  # the nearest of the two
    ratios = power[1:] / power[:-1]
    # The clamp keeps back what lands within a VPL's disc: 3–5% here (measured; with
    # --clamp-distance 0.02 about 3%); candidates and VPLs add noise of about 1%.
    assert ((ratios > 0.92 * rho) & (ratios < 1.02 * rho)).all(), ratios
    r.release()
    assert ctx.error == "GL_NO_ERROR"


@pytest.mark.parametrize("sampling", ["grid", "jitter"])
def test01b_a_grid_s_share_of_the_budget_is_a_square_grid(ctx, sampling):
    """The grids' first generation is side² VPLs with the side a multiple of K (each
    interleaving subset a regular sub-grid), the side whose frame total is nearest the
    budget: 12² + 112 = 256 here. It is the very grid of one bounce with 144 VPLs."""
    scene = load("whiteroom")
    flags = {**SIZE, "indirect": "interleaved", "vpl_sampling": sampling}
    r = render(ctx, scene, vpls=256, bounces=2, **flags)
    v = r.frame["vpls"]
    assert [g * 16 for g in v.generations] == [144, 112] and v.count == 256
    assert np.isfinite(r.read("combined")).all()
    per = v.count // 16
    mine = {k: x.reshape(16, per, -1)[:, : v.generations[0]] for k, x in v.read().items()
            if k in ("position", "flux")}  # fmt: skip
    one = render(ctx, scene, vpls=144, bounces=1, **flags)
    theirs = {k: x.reshape(16, 9, -1) for k, x in one.frame["vpls"].read().items()
              if k in ("position", "flux")}  # fmt: skip
    for k in mine:
        np.testing.assert_allclose(mine[k], theirs[k], rtol=1e-6, atol=1e-7, err_msg=k)
    r.release()
    one.release()
    assert ctx.error == "GL_NO_ERROR"


@pytest.mark.parametrize("sampling", ["importance", "grid"])
@pytest.mark.parametrize("bounces", [2, 3, 4])
def test01c_the_frame_holds_about_the_budget(ctx, sampling, bounces):
    """Whatever the bounces, the frame's VPLs stay near --vpls (the gather's cost) and
    never above what the shadow maps are sized for (budget_capacity)."""
    from rsmgi.passes.albedo import budget_capacity

    scene = load("whiteroom")
    r = render(ctx, scene, **SIZE, vpls=1024, bounces=bounces, indirect="interleaved",
               vpl_sampling=sampling)  # fmt: skip
    v = r.frame["vpls"]
    assert len(v.generations) == bounces and sum(v.generations) * 16 == v.count
    assert v.count <= budget_capacity(1024, bounces, 16)
    # The grids' squares are coarse: with four bounces 20² VPLs in the first generation
    # make 1184 in all, 16² 752.
    assert abs(v.count - 1024) <= (0.02 if sampling == "importance" else 0.16) * 1024, v.count
    r.release()
    assert ctx.error == "GL_NO_ERROR"


def test02_every_subset_holds_its_share_of_every_generation(ctx):
    """Subset s of the interleaved gather is [s·M, (s+1)·M): each gets the same number of
    each generation, and each subset's new VPLs spread over the whole room."""
    scene = load("whiteroom")
    r = render(ctx, scene, **SIZE, vpls=256, bounces=2, indirect="interleaved", interleave=4)
    v = r.frame["vpls"]
    d = v.read()
    per = v.count // 16
    g1, g2 = v.generations
    assert per == g1 + g2
    second = d["position"].reshape(16, per, 3)[:, g1:]
    flux = d["flux"].reshape(16, per, 3)[:, g1:]
    assert (flux.sum(-1) > 0).all()  # every slot a lit VPL
    # Each subset's share reaches across the room: floor, ceiling and walls.
    for s in range(16):
        assert np.ptp(second[s, :, 1]) > 1.5, s  # heights 0 … 2.8 m
    power = flux.sum((1, 2))
    assert power.std() < 0.35 * power.mean()  # every subset estimates the same power
    r.release()
    assert ctx.error == "GL_NO_ERROR"


def test03_the_candidates_move_with_their_meshes(ctx):
    scene = load("whiteroom")
    r = render(ctx, scene, **SIZE, vpls=64, bounces=2)
    _, before = generation_power(r)
    moved = load("whiteroom")
    offset = np.array([3.0, -1.0, 2.0])
    for m in moved.meshes:
        m.transform = translate(offset) @ m.transform
    moved.lights[0].position = tuple(np.add(moved.lights[0].position, offset))
    moved.camera.eye = tuple(np.add(moved.camera.eye, offset))
    moved.camera.target = tuple(np.add(moved.camera.target, offset))
    r.render_frame(moved)
    _, after = generation_power(r)
    pos = r.frame["vpls"].read()["position"]
    assert pos[:, 0].min() > 0.5  # every VPL, of both generations, moved with the room
    np.testing.assert_allclose(after, before, rtol=0.02)
    r.release()
    assert ctx.error == "GL_NO_ERROR"


def test04_shadow_maps_stop_the_second_bounce_through_a_wall(ctx):
    """`wall`: only the left of the divider is lit, and nothing can bring light back over
    it (no ceiling). Without visibility the first generation lights the right sphere
    through it (coplanar floor points exchange nothing), and the second lands there:
    measured 2.0% of its power; with the maps 0.5%."""
    scene = load("wall")
    share = {}
    for visibility in ("none", "ism"):
        r = render(ctx, scene, **SIZE, vpls=256, bounces=2, visibility=visibility)
        v = r.frame["vpls"]
        d = v.read()
        per = v.count // (v.k * v.k)
        g1 = v.generations[0]
        second = (np.arange(v.count) % per) >= g1
        flux = d["flux"].sum(-1)
        right = d["position"][:, 0] > 0.05
        share[visibility] = flux[second & right].sum() / flux[second].sum()
        r.release()
    assert share["none"] > 0.01, share
    assert share["ism"] < 0.35 * share["none"], share
    assert ctx.error == "GL_NO_ERROR"


@pytest.mark.parametrize("bounces", [2, 3])
def test05_further_bounces_match_mitsuba_in_the_white_room(ctx, bounces):
    pytest.importorskip(
        "mitsuba", reason="needs the reference extra: pip install 'rsmgi[reference]'"
    )
    from rsmgi.pipeline import Renderer
    from rsmgi.reference.compare import compare, render_references
    from rsmgi.settings import RenderSettings

    scene = load("whiteroom")
    reference = render_references(scene, 48, 36, 256, bounces)
    settings = RenderSettings(width=48, height=36, vpls=1024, bounces=bounces)
    with Renderer(ctx, settings) as r:
        result = compare(r, scene, reference)
    ratio = np.mean(result["components"]["indirect"]["mean_ratio"])
    # Measured 0.98 (two bounces) and 0.97 (three): the clamp, once per generation.
    assert 0.9 <= ratio <= 1.05, ratio
    assert ctx.error == "GL_NO_ERROR"
