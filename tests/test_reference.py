"""The Mitsuba 3 reference: exported values, metrics, and an end-to-end comparison."""

from __future__ import annotations

import json
import sys

import numpy as np
import pytest

from helpers import plane_under_spot
from rsmgi.cli import main
from rsmgi.image_io import read_exr, read_exr_header
from rsmgi.reference.compare import compare, metrics, render_references
from rsmgi.reference.export import BOUNCES, export_scene
from rsmgi.scene import DirectionalLight, load
from rsmgi.settings import RenderSettings


def read_ply(path):
    data = path.read_bytes()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    header = data[:end].decode()
    nv = int(header.split("element vertex ")[1].split()[0])
    verts = np.frombuffer(data[end : end + nv * 32], "<f4").reshape(nv, 8)
    return verts[:, :3], verts[:, 3:6]


def test01_exported_camera_film_and_integrator(tmp_path):
    scene = load("cornell")
    d = export_scene(scene, 64, 48, 32, "one", tmp_path)
    s = d["sensor"]
    assert (s["fov"], s["fov_axis"]) == (scene.camera.fov_y, "y")
    assert (s["film"]["width"], s["film"]["height"]) == (64, 48)
    assert s["sampler"]["sample_count"] == 32
    m = s["to_world"]
    np.testing.assert_allclose(m[:3, 3], scene.camera.eye)
    forward = np.subtract(scene.camera.target, scene.camera.eye)
    np.testing.assert_allclose(m[:3, 2], forward / np.linalg.norm(forward), atol=1e-12)
    # Mitsuba's camera x axis points to the image's left.
    right = np.cross(forward, scene.camera.up)
    np.testing.assert_allclose(m[:3, 0], -right / np.linalg.norm(right), atol=1e-12)
    assert d["integrator"]["max_depth"] == BOUNCES["one"] == 3
    assert export_scene(scene, 8, 8, 1, "direct", tmp_path)["integrator"]["max_depth"] == 2


def test02_exported_spot_light_has_the_same_cone_and_intensity(tmp_path):
    scene = load("spheres")
    light = export_scene(scene, 8, 8, 1, "one", tmp_path)["light0"]
    assert light["type"] == "spot"
    assert light["intensity"]["value"] == list(map(float, scene.light.intensity))
    assert light["cutoff_angle"] == scene.light.cutoff
    assert light["beam_width"] == scene.light.beam_width
    np.testing.assert_allclose(light["to_world"][:3, 3], scene.light.position)
    np.testing.assert_allclose(light["to_world"][:3, 2], scene.light.direction, atol=1e-12)


def test03_exported_directional_light(tmp_path):
    scene = load("spheres")
    scene.light = DirectionalLight(direction=(0.0, -1.0, 0.5), irradiance=(1.0, 2.0, 3.0))
    light = export_scene(scene, 8, 8, 1, "one", tmp_path)["light0"]
    assert light == {
        "type": "directional",
        "irradiance": {"type": "rgb", "value": [1, 2, 3]},
        "direction": [0.0, -1.0, 0.5],
    }


def test04_exported_meshes_are_in_world_space_with_their_albedo(tmp_path):
    scene = load("cornell")
    scene.meshes[0].material.two_sided = True
    d = export_scene(scene, 8, 8, 1, "one", tmp_path)
    shapes = [v for k, v in d.items() if k.startswith("mesh")]
    assert len(shapes) == len(scene.meshes)
    for shape, mesh in zip(shapes, scene.meshes, strict=True):
        pos, nrm = read_ply(tmp_path / shape["filename"].split("/")[-1])
        np.testing.assert_allclose(pos, mesh.world_positions(), atol=1e-6)
        np.testing.assert_allclose(np.linalg.norm(nrm, axis=1), 1, atol=1e-5)
        bsdf = shape["bsdf"]
        if mesh.material.two_sided:
            assert bsdf["type"] == "twosided"
            bsdf = bsdf["material"]
        assert bsdf == {
            "type": "diffuse",
            "reflectance": {"type": "rgb", "value": list(mesh.material.albedo)},
        }
    tall = next(s for k, s in d.items() if "tall_box" in k)
    pos, nrm = read_ply(tmp_path / tall["filename"].split("/")[-1])
    assert not np.allclose(nrm, np.round(nrm))  # rotated 17°: normals carry the rotation


def test05_metrics_of_a_scaled_image_and_of_synthetic_noise():
    rng = np.random.default_rng(1)
    truth = rng.uniform(0.5, 1.0, (64, 64, 3))
    m = metrics(1.1 * truth, truth, truth, 0.01)
    np.testing.assert_allclose(m["mean_ratio"], 1.1)
    assert m["mean_ratio_noise"] == [0, 0, 0] and not m["ratio_within_noise"]
    sigma = 0.05
    a, b = (truth + rng.normal(0, sigma, truth.shape) for _ in range(2))
    m = metrics(truth, a, b, 0.01)
    # The reference (a + b)/2 is off the truth by σ/√2 per pixel: L1 = σ/√2·√(2/π).
    expected_l1 = sigma / np.sqrt(np.pi) / truth.mean()
    assert m["rel_l1"] == pytest.approx(expected_l1, rel=0.05)
    assert m["rel_l1_noise"] == pytest.approx(expected_l1, rel=0.05)
    assert m["ratio_within_noise"]


# The estimator's own error on these scenes, beside the reference's noise: direct light is
# within 0.7% of the path tracer, and one bounce on `spheres` at 48², 256 VPLs is 1.056,
# 1.043, 1.022 of it (2026-12-18, ±0.004, against the reference whose indirect has no
# direct noise; 1.047 ± 0.006 before, whose noise the 3.5% that this allowed leaned on).
# Each check allows that plus 4 standard deviations of the reference's measured noise.
DIRECT_MODEL_ERROR = 0.01
INDIRECT_MODEL_ERROR = 0.06
Z = 4.0
SPP = 1024  # two 512-spp halves per path depth: about 1 s at 48² with scalar_rgb


@pytest.fixture(scope="module")
def variant():
    pytest.importorskip(
        "mitsuba", reason="needs the reference extra: pip install 'rsmgi[reference]'"
    )
    from rsmgi.reference.mitsuba_backend import choose_variant

    return choose_variant()


@pytest.fixture(scope="module")
def spheres_reference(variant):
    return render_references(load("spheres"), 48, 48, SPP)


def assert_ratio(m: dict, expected: float, model_error: float, what: str) -> None:
    """mean ratio within model_error + Z·noise of `expected`, the noise measured from the
    reference's two independent halves."""
    ratio, noise = np.asarray(m["mean_ratio"]), np.asarray(m["mean_ratio_noise"])
    bound = model_error + Z * noise
    assert (np.abs(ratio - expected) <= bound).all(), (
        f"{what}: mean ratio {np.round(ratio, 4)} not within {np.round(bound, 4)} of "
        f"{expected} (noise {np.round(noise, 4)})"
    )


@pytest.mark.mitsuba
def test06_direct_and_indirect_light_agree_with_the_path_tracer(ctx, spheres_reference):
    from rsmgi import Renderer

    v = spheres_reference.variant
    with Renderer(ctx, RenderSettings(width=48, height=48, vpls=256)) as r:
        result = compare(r, load("spheres"), spheres_reference)
    assert result["variant"] == v
    assert_ratio(result["components"]["direct"], 1.0, DIRECT_MODEL_ERROR, f"direct ({v})")
    assert_ratio(result["components"]["indirect"], 1.0, INDIRECT_MODEL_ERROR, f"indirect ({v})")


@pytest.mark.mitsuba
def test07_a_wrong_intensity_is_detected(ctx, spheres_reference):
    from rsmgi import Renderer

    scene = load("spheres")
    scene.light.intensity = tuple(1.15 * v for v in scene.light.intensity)
    with Renderer(ctx, RenderSettings(width=48, height=48, vpls=256)) as r:
        result = compare(r, scene, spheres_reference)
    direct = result["components"]["direct"]
    assert_ratio(direct, 1.15, DIRECT_MODEL_ERROR, f"direct ×1.15 ({spheres_reference.variant})")
    assert not direct["ratio_within_noise"]


def direct_ratio(scene, size: int, spp: int) -> tuple[float, float]:
    """rsmgi's total direct radiance over the path tracer's, and that ratio's noise from two
    independent half-spp references."""
    from rsmgi import render
    from rsmgi.reference.mitsuba_backend import render_reference

    a, b = (render_reference(scene, size, size, spp // 2, "direct", seed=s) for s in (1, 2))
    ours = render(scene, width=size, height=size, vpls=64, view="direct")
    ref = 0.5 * (a + b)
    noise = np.sqrt((0.25 * (a - b).astype(np.float64) ** 2).sum()) / ref.sum()
    return float(ours.sum() / ref.sum()), float(noise)


@pytest.mark.mitsuba
def test08_plane_under_spot_matches_mitsuba_to_one_percent(variant):
    ratio, noise = direct_ratio(plane_under_spot(), 32, 256)
    assert abs(ratio - 1) <= DIRECT_MODEL_ERROR + Z * noise, (ratio, noise, variant)


@pytest.mark.mitsuba
def test09_reference_and_compare_commands(tmp_path, capsys, variant):
    out = tmp_path / "ref.exr"
    args = ["--scene", "spheres", "--width", "24", "--height", "24", "--spp", "4"]
    assert main(["reference", *args, "--bounces", "direct", "--out", str(out)]) == 0
    assert read_exr(out).shape == (24, 24, 3)
    header = read_exr_header(out)
    assert header["rsmgi_variant"] == variant and header["rsmgi_spp"] == 4
    assert variant in capsys.readouterr().out
    fig, js = tmp_path / "f.png", tmp_path / "m.json"
    assert main(["compare", *args, "--vpls", "64", "--figure", str(fig), "--json", str(js)]) == 0
    assert fig.stat().st_size > 0 and json.loads(js.read_text())["variant"] == variant
    printed = capsys.readouterr().out
    assert "indirect" in printed and variant in printed


def test10_without_mitsuba_one_line_says_how_to_install(tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "mitsuba", None)  # makes `import mitsuba` fail
    out = tmp_path / "ref.exr"
    assert main(["reference", "--spp", "4", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "pip install 'rsmgi[reference]'" in err
    assert not out.exists()


@pytest.mark.mitsuba
def test11_directional_light_agrees_with_the_path_tracer(variant):
    scene = load("spheres")
    scene.light = DirectionalLight(
        direction=(0.3, -1.0, 0.2), irradiance=(2.0, 2.5, 3.0), extent=3.5
    )
    ratio, noise = direct_ratio(scene, 32, 256)
    # The directional RSM's shadow map resolves the spheres' shadow edges less well: 3%.
    assert abs(ratio - 1) <= 0.03 + Z * noise, (ratio, noise, variant)


def test12_long_references_render_in_passes_that_report_progress():
    from rsmgi.reference.mitsuba_backend import MAX_PASSES, split_passes

    for spp in (1, 16, 63, 64, 100, 512, 1000, 1 << 20):
        passes = split_passes(spp)
        assert sum(passes) == spp and len(passes) <= MAX_PASSES
        assert max(passes) - min(passes) <= 1
    assert len(split_passes(512)) == MAX_PASSES and split_passes(32) == [32]


@pytest.mark.mitsuba
def test13_the_passes_of_a_reference_add_up_to_one_render(variant):
    from rsmgi.reference.mitsuba_backend import render_reference

    seen = []
    image = render_reference(load("spheres"), 16, 16, 96, "direct", seed=3, progress=seen.append)
    assert sum(seen) == 96 and len(seen) > 1 and np.isfinite(image).all() and image.max() > 0


@pytest.mark.mitsuba
def test14_the_indirect_reference_is_depth_3_minus_depth_2_of_the_same_samples(variant):
    """With the same seed, the two depths draw the same random numbers for their first two
    vertices, so their difference is the bounce alone: no pixel below zero. One scalar
    call of 16 spp left 3% of `wall`'s pixels negative."""
    from rsmgi.reference.export import BOUNCE_NAMES
    from rsmgi.reference.mitsuba_backend import render_reference

    images = [
        render_reference(load("wall"), 32, 32, 16, b, seed=5) for b in ("direct", BOUNCE_NAMES[1])
    ]
    indirect = images[1] - images[0]
    assert indirect.max() > 0
    assert indirect.min() >= -1e-6 * images[1].max(), (indirect.min(), variant)


def test15_the_passes_of_two_seeds_never_share_random_streams():
    """Mitsuba's scalar variants seed pixel i of an image of P pixels with seed·P + i in
    32 bits: at 128² seeds 2^18 apart render the same image (checked with Mitsuba 3.9.1),
    which once made a reference's two halves equal and its noise zero. Where the seeds
    would repeat, the reference is refused instead."""
    from rsmgi.errors import InputError
    from rsmgi.reference.mitsuba_backend import plan_passes, scalar_distinct_seeds

    assert scalar_distinct_seeds(128 * 128) == 1 << 18
    assert scalar_distinct_seeds(1920 * 1080) == 1 << 22  # 1920·1080 = 2^10 · 2025
    assert scalar_distinct_seeds(33 * 33) == 1 << 32
    sizes = ((128, 128, 512), (256, 256, 2048), (1024, 1024, 1365), (640, 480, 64), (48, 48, 1))
    for w, h, half in sizes:
        m = scalar_distinct_seeds(w * h)
        passes = [plan_passes(half, s, w * h, "scalar_rgb") for s in (0, 1, 2)]
        seeds = [p[0] % m for run in passes for p in run]
        assert len(set(seeds)) == len(seeds)  # no two samples of seeds 0, 1, 2 alike
        assert all(n == 1 for run in passes for _, n in run)
        assert all(sum(n for _, n in run) == half for run in passes)
    for w, h, half, seed in ((1024, 1024, 1366, 2), (1024, 1024, 4097, 0), (2048, 2048, 342, 2)):
        with pytest.raises(InputError, match="distinct seeds"):
            plan_passes(half, seed, w * h, "scalar_rgb")
    with pytest.raises(InputError, match="seed"):
        plan_passes(4, -1, 64, "scalar_rgb")
    assert plan_passes(64, 1, 128 * 128, "llvm_ad_rgb") == [(4096 + k, 16) for k in range(4)]
