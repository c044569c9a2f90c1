"""Glossy shading (--glossy, issue 14): brdf.glsl is reference/brdf.py's glTF BRDF; direct
light on a glossy plane is f(l, v)·E in closed form; the glossy stage's sum is the brute-
force sum over the frame's own VPLs; Lambertian scenes are unchanged to the bit; glTF
materials reach the G-buffer, the RSM and the VPLs, and scene files and Mitsuba."""

from __future__ import annotations

import numpy as np
import pytest

from helpers import raw_texture, render, unpack_unit, upsample_reference, vpl_clamp2
from rsmgi.errors import InputError
from rsmgi.gpu.shaders import source
from rsmgi.passes.defines import DEFINES
from rsmgi.passes.stage import CLAMP_CAP
from rsmgi.reference.brdf import gltf_brdf
from rsmgi.scene import (
    Camera,
    DirectionalLight,
    Material,
    Scene,
    SpotLight,
    load,
    quad,
    translate,
    uv_sphere,
)
from rsmgi.scene.material import LAMBERT_ROUGHNESS, ROUGHNESS_MIN, VPL_ROUGHNESS_MIN

SMALL = {"width": 64, "height": 48, "vpls": 64, "rsm_size": 128}


def _frame(n: np.ndarray) -> np.ndarray:
    """(..., 3, 3) rows: an orthonormal frame with `n` as its third axis, for each n."""
    t = np.cross(n, np.where(np.abs(n[..., :1]) < 0.9, [1.0, 0, 0], [0, 1.0, 0]))
    t /= np.linalg.norm(t, axis=-1, keepdims=True)
    return np.stack([t, np.cross(n, t), n], -2)


def _local(frames: np.ndarray, w: np.ndarray) -> np.ndarray:
    return np.einsum("...ij,...j->...i", frames, w)


def _unit_vectors(rng, count: int) -> np.ndarray:
    v = rng.normal(size=(count, 3))
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def _brdf_rows(ctx, data: np.ndarray, body: str) -> np.ndarray:
    """Run `body` on brdf.glsl once per row of data (count, R, 4), one invocation a row
    (i; R its vec4s), and return what it wrote to each row's first vec4, as RGB."""
    count, rows = data.shape[:2]
    code = (
        source(("common.glsl", "brdf.glsl"), "COMPUTE_SHADER", DEFINES)
        + f"""
layout(local_size_x = 64) in;
layout(std430, binding = 0) buffer Data {{ vec4 data[]; }};
const uint R = {rows}u;
void main() {{
    uint i = gl_GlobalInvocationID.x;{body}
}}
"""
    )
    buf = ctx.buffer(data.astype(np.float32).tobytes())
    prog = ctx.compute_shader(code)
    buf.bind_to_storage_buffer(0)
    prog.run(count // 64)
    got = np.frombuffer(buf.read(), np.float32).reshape(count, rows, 4)[:, 0, :3]
    buf.release()
    prog.release()
    return got


def test01_brdf_glsl_is_the_numpy_brdf(ctx):
    """At 256 random (n, l, v) and materials, brdf.glsl's gltf_brdf equals
    reference/brdf.py's to float precision (relative 1e-4 of the larger value)."""
    rng = np.random.default_rng(3)
    count = 256
    n, wl, v = (_unit_vectors(rng, count) for _ in range(3))
    wl *= np.sign((wl * n).sum(1))[:, None]  # lit from the normal's side
    v *= np.sign((v * n).sum(1))[:, None] * np.where(np.arange(count) % 8 == 0, -1, 1)[:, None]
    mat = np.column_stack([rng.uniform(0, 1, (count, 3)), rng.integers(0, 2, count),
                           rng.uniform(0, 1, count)])  # fmt: skip
    data = np.zeros((count, 5, 4), np.float32)
    data[:, 0, :3], data[:, 1, :3], data[:, 2, :3] = n, wl, v
    data[:, 3, :3], data[:, 3, 3], data[:, 4, 0] = mat[:, :3], mat[:, 3], mat[:, 4]
    got = _brdf_rows(
        ctx,
        data,
        """
    vec4 m = data[R * i + 3], w = data[R * i + 4];
    data[R * i] = vec4(gltf_brdf(m.rgb, m.w, w.x, ROUGHNESS_MIN, data[R * i].xyz,
                                 data[R * i + 1].xyz, data[R * i + 2].xyz), 0.0);""",
    )
    frames = _frame(n)
    expect = np.array([
        gltf_brdf(mat[i, :3], mat[i, 3], mat[i, 4], frames[i] @ wl[i], frames[i] @ v[i])
        for i in range(count)
    ])  # fmt: skip
    front = (v * n).sum(1) > 1e-3
    scale = np.maximum(np.abs(expect).max(1, keepdims=True), 1e-6)
    np.testing.assert_allclose((got / scale)[front], (expect / scale)[front], atol=2e-4)
    # Seen from behind the shading normal (a silhouette's interpolated normal), n·v is
    # clamped to 1e-4 rather than cut to 0.
    assert (got[~front] > 0).all() and np.isfinite(got).all()


def test01b_a_glossy_vpls_emission_is_its_incident_power_times_the_brdf(ctx):
    """brdf.glsl's gltf_reflected, which the glossy gather evaluates from a VPL's flux
    Φ = Φ_in ⊙ base instead of its base colour, equals Φ_in ⊙ reference/brdf.py's
    gltf_brdf at 256 random directions and materials: dielectric, metal and between."""
    rng = np.random.default_rng(4)
    count = 256
    n, wl, v = (_unit_vectors(rng, count) for _ in range(3))
    wl *= np.sign((wl * n).sum(1))[:, None]
    v *= np.sign((v * n).sum(1))[:, None]
    base, incident = rng.uniform(0, 1, (count, 3)), rng.uniform(0, 2, (count, 3))
    incident[::16, 1] = 0.0  # no light in one channel: flux 0 there too
    metallic = rng.choice([0.0, 1.0, 0.3, 0.7], count)
    rough = rng.uniform(0, 1, count)
    data = np.zeros((count, 6, 4), np.float32)
    data[:, 0, :3], data[:, 1, :3], data[:, 2, :3] = n, wl, v
    data[:, 3, :3], data[:, 4, :3] = incident, incident * base
    data[:, 5, 0], data[:, 5, 1] = metallic, rough
    got = _brdf_rows(
        ctx,
        data,
        """
    vec4 e = data[R * i + 3], f = data[R * i + 4], m = data[R * i + 5];
    data[R * i] = vec4(gltf_reflected(e.rgb, f.rgb, m.x, m.y, VPL_ROUGHNESS_MIN,
                                      data[R * i].xyz, data[R * i + 1].xyz,
                                      data[R * i + 2].xyz), 0.0);""",
    )
    frames = _frame(n)
    expect = np.array([
        incident[i] * gltf_brdf(base[i], metallic[i], rough[i], frames[i] @ wl[i],
                                frames[i] @ v[i], floor=VPL_ROUGHNESS_MIN)
        for i in range(count)
    ])  # fmt: skip
    front = (v * n).sum(1) > 1e-3
    scale = np.maximum(np.abs(expect).max(1, keepdims=True), 1e-6)
    np.testing.assert_allclose((got / scale)[front], (expect / scale)[front], atol=2e-4)
    assert ctx.error == "GL_NO_ERROR"


def _glossy_plane(roughness: float, metallic: float) -> Scene:
    m = Material((0.6, 0.4, 0.2), name="plane", roughness=roughness, metallic=metallic,
                 brdf="gltf")  # fmt: skip
    return Scene(
        [quad((-3, 0, 3), (6, 0, 0), (0, 0, -6), m, "plane")],
        Camera(eye=(0.0, 1.2, 1.5), target=(0.0, 0.0, -0.5), fov_y=60.0),
        DirectionalLight(direction=(0.3, -0.8, 0.6), irradiance=(2.0, 2.0, 2.0)),
        name="glossy-plane",
    )


@pytest.mark.parametrize(("roughness", "metallic"), [(0.3, 0.0), (0.5, 1.0), (0.01, 0.0)])
def test02_direct_light_on_a_glossy_plane_is_f_times_irradiance(ctx, roughness, metallic):
    """A sun on a glTF plane: every pixel's direct radiance is f(l, v)·E·cosθ with f the
    numpy BRDF at the pixel's own view direction (roughness below ROUGHNESS_MIN shaded at
    ROUGHNESS_MIN), within 0.5% (half floats in the G-buffer's normal), 1% at the peak of
    the sharpest lobe (float32 near D's maximum)."""
    scene = _glossy_plane(roughness, metallic)
    r = render(ctx, scene, gi=False, **SMALL)
    p = raw_texture(r.frame.gbuffer.position)
    ours = r.read("direct").astype(np.float64)
    r.release()
    lit = p[..., 3] > 0
    wl = -np.array(scene.lights[0].direction, np.float64)
    wl /= np.linalg.norm(wl)
    v = np.asarray(scene.camera.eye) - p[..., :3]
    v /= np.linalg.norm(v, axis=-1, keepdims=True)
    frame = _frame(np.array([0.0, 1.0, 0.0]))  # world → the plane's frame (normal +y)
    f = gltf_brdf((0.6, 0.4, 0.2), metallic, roughness, frame @ wl, v[lit] @ frame.T)
    expect = f * (2.0 * wl[1])  # E = E_sun cosθ
    rtol = 5e-3 if roughness >= ROUGHNESS_MIN else 1e-2
    np.testing.assert_allclose(ours[lit], expect, rtol=rtol, atol=1e-4 * expect.max())
    if roughness < ROUGHNESS_MIN:  # shaded at the limit: finite, and sharply peaked
        assert np.isfinite(ours).all() and expect.max() > 20 * np.median(expect)


def _glossy_box(back_metallic: float = 0.0) -> Scene:
    """A glossy floor, a glossy back wall and a gold sphere under a spot, seen by the
    camera: glossy receivers, glossy VPLs and diffuse ones (the white side wall)."""
    floor = Material((0.5, 0.4, 0.3), name="floor", roughness=0.3, brdf="gltf")
    back = Material((0.2, 0.5, 0.3), name="back", roughness=0.6, metallic=back_metallic,
                    brdf="gltf")  # fmt: skip
    gold = Material((1.0, 0.77, 0.34), name="gold", metallic=1.0, roughness=0.4, brdf="gltf")
    white = Material((0.8, 0.8, 0.8), name="white")
    sphere = uv_sphere(0.3, gold, 24, 12, "sphere")
    sphere.transform = translate((0.3, 0.3, -0.6))
    return Scene(
        [
            quad((-1.5, 0, 1.5), (3, 0, 0), (0, 0, -3), floor, "floor"),
            quad((-1.5, 0, -1.5), (3, 0, 0), (0, 2, 0), back, "back"),
            quad((-1.5, 0, 1.5), (0, 0, -3), (0, 2, 0), white, "left"),
            sphere,
        ],
        Camera(eye=(0.4, 1.2, 1.6), target=(-0.2, 0.4, -1.0), fov_y=60.0),
        SpotLight(
            position=(0.8, 1.8, 0.6),
            direction=(-1.0, -1.2, -1.3),
            intensity=(6.0, 6.0, 6.0),
            beam_width=30,
            cutoff=45,
        ),
        name="glossy-box",
    )


def _emission(vpl: dict, i: int, w: np.ndarray) -> np.ndarray:
    """e_v(w) per unit geometry term (glossy.glsl): Φ/π, or Φ_in ⊙ f_v(ω_in, w)."""
    flux = vpl["flux"][i]
    if vpl["lobe"][i] < 0:
        return np.broadcast_to(flux / np.pi, w.shape)
    code = vpl["lobe"][i]
    rough, metal = np.floor(code / 4096.0) / 4095.0, (code % 4096) / 4095.0
    inc = vpl["incident"][i]
    base = np.where(inc > 0, flux / np.maximum(inc, 1e-30), 0.0)
    frame = _frame(vpl["normal"][i])
    wi = frame @ unpack_unit(np.array(vpl["toward_light"][i]))
    return inc * gltf_brdf(base, metal, rough, np.broadcast_to(wi, w.shape), w @ frame.T,
                           floor=VPL_ROUGHNESS_MIN)  # fmt: skip


def _receiver_brdf(gb: dict, wl: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Each pixel's BRDF toward wl (the light) from v: base/π, or glTF's per lobe."""
    n4, a4 = gb["normal"], gb["albedo"]
    f = np.broadcast_to(a4[:, :3] / np.pi, wl.shape).copy()
    frames = _frame(n4[:, :3])
    for rough, metal in {tuple(x) for x in np.c_[n4[:, 3], a4[:, 3]] if x[0] >= 0}:
        m = (n4[:, 3] == rough) & (a4[:, 3] == metal)
        f[m] = gltf_brdf(a4[m, :3], metal, rough, _local(frames[m], wl[m]),
                         _local(frames[m], v[m]), floor=VPL_ROUGHNESS_MIN)  # fmt: skip
    return f


@pytest.mark.parametrize("back_metallic", [0.0, 0.5])
def test03_the_glossy_stage_is_the_brute_force_sum(ctx, back_metallic):
    """Every pixel's indirect radiance from the VPLs (tiled: every VPL at every pixel), the
    one-pass gather's base/π ⊙ irradiance + glossy radiance, equals the numpy sum over the
    frame's VPLs of G·f_x ⊙ e_v, with each VPL's clamp, the receivers' BRDF from the
    G-buffer: within 1% of the image's largest value or 3% of the pixel's own (the packed
    light direction and float32 arithmetic), at pixels seen at n·v > 0.01 (below, n·v is
    clamped). Dielectrics, metals and (back_metallic 0.5) a surface between, whose VPLs'
    emission alone needs their base colour."""
    scene = _glossy_box(back_metallic)
    r = render(ctx, scene, indirect="tiled", glossy="on", **SMALL)
    names = ("position", "normal", "albedo")
    full = {name: raw_texture(getattr(r.frame.gbuffer, name)) for name in names}
    vpl = r.frame.vpls.read()
    irradiance = raw_texture(r.frame["irradiance-far"])[..., :3]  # the VPLs' sum alone
    ours = full["albedo"][..., :3] / np.pi * irradiance + raw_texture(r.frame["glossy"])[..., :3]
    cap = CLAMP_CAP * r.frame.sphere[1]
    r.release()
    live = full["position"][..., 3] > 0
    gb = {name: full[name][live] for name in names}
    x, n = gb["position"][:, :3], gb["normal"][:, :3]
    v = np.asarray(scene.camera.eye) - x
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    assert (gb["normal"][:, 3] >= 0).any() and (gb["normal"][:, 3] < 0).any()
    assert (vpl["lobe"] >= 0).any() and (vpl["lobe"] < 0).any()
    clamp2 = vpl_clamp2(vpl, cap=cap)
    expect = np.zeros_like(x)
    for i in np.flatnonzero((vpl["flux"] > 0).any(1)):
        d = vpl["position"][i] - x
        d2 = (d * d).sum(1)
        wl = d / np.sqrt(d2)[:, None]
        g = np.maximum((n * d).sum(1), 0) * np.maximum(-(vpl["normal"][i] * d).sum(1), 0)
        g /= d2 * np.maximum(d2, clamp2[i])
        expect += g[:, None] * _receiver_brdf(gb, wl, v) * _emission(vpl, i, -wl)
    seen = (n * v).sum(1) > 0.01
    scale = np.abs(expect).max()
    assert scale > 0 and seen.mean() > 0.9
    np.testing.assert_allclose(ours[live][seen], expect[seen], rtol=0.03, atol=0.01 * scale)
    assert np.abs(ours[live][seen] - expect[seen]).mean() < 1e-3 * scale


def test04_lambertian_scenes_are_unchanged_by_glossy_shading(ctx):
    """`cornell` has no glTF material: --glossy on renders it exactly as off (the glossy
    part is exactly 0), and auto with the scene makes no glossy part."""
    from rsmgi import Renderer, RenderSettings

    scene = load("cornell")
    images = {}
    for mode in ("on", "off"):
        # compact off: the plain gather would read the compact G-buffer where `auto` chose
        # it by timing, and with --glossy on (here the glossy part at half resolution
        # beside it, --glossy-scale 0.5) it never does (a flaky test before)
        r = render(ctx, scene, indirect="interleaved", glossy=mode, compact="off", **SMALL)
        images[mode] = r.read("combined")
        r.release()
    np.testing.assert_array_equal(images["on"], images["off"])
    with Renderer(ctx, RenderSettings(**SMALL), scene=scene) as r:
        assert r.config.glossy == "off" and "glossy" not in r.views()
    with Renderer(ctx, RenderSettings(**SMALL), scene=load("glossyroom")) as r:
        assert r.config.glossy == "on" and "glossy" in r.views()


def test05_glossy_materials_reach_the_gbuffer_and_the_vpls(ctx):
    """The G-buffer carries roughness (normal.w, LAMBERT_ROUGHNESS for Lambertian
    surfaces) and metallic (albedo.a) on every G-buffer path; every lit VPL on a glossy
    surface carries its lobe, the light it received (flux = incident ⊙ base colour) and
    the direction toward the spot."""
    scene = _glossy_box()
    for path in ({"gbuffer": "full"}, {"gbuffer": "visibility", "raster": "hw"},
                 {"gbuffer": "visibility", "raster": "compute"}):  # fmt: skip
        r = render(ctx, scene, glossy="on", **SMALL, **path)
        n4 = raw_texture(r.frame.gbuffer.normal)
        a4 = raw_texture(r.frame.gbuffer.albedo)
        vpl = r.frame.vpls.read()
        r.release()
        rough = set(np.round(n4[..., 3][n4[..., :3].any(-1)], 2))
        assert rough <= {0.3, 0.6, 0.4, LAMBERT_ROUGHNESS}, (path, rough)
        assert {0.3, 0.6, 0.4, LAMBERT_ROUGHNESS} <= rough, path
        assert set(np.round(a4[..., 3][a4[..., :3].any(-1)], 2)) == {0.0, 1.0}
    lit = (vpl["flux"] > 0).any(1)
    glossy = lit & (vpl["lobe"] >= 0)
    assert glossy.sum() > 10 and (lit & (vpl["lobe"] < 0)).sum() > 0
    base = vpl["flux"][glossy] / vpl["incident"][glossy]
    assert (base > 0).all() and (base <= 1.0 + 1e-4).all()
    toward = unpack_unit(vpl["toward_light"][glossy])
    spot = np.array(scene.lights[0].position) - vpl["position"][glossy]
    spot /= np.linalg.norm(spot, axis=1, keepdims=True)
    assert (np.einsum("ij,ij->i", toward, spot) > 0.999).all()


def test06_scene_files_and_the_mitsuba_export_carry_the_brdf(tmp_path):
    """A scene file's metallic or roughness makes the material glTF's; `brdf` names one
    and an unknown name is refused; the export gives glTF materials `principled`."""
    from rsmgi.reference.export import export_scene

    path = tmp_path / "s.toml"
    path.write_text('base = "cornell"\n[materials.white]\nroughness = 0.4\n'
                    '[materials.red]\nbrdf = "gltf"\n')  # fmt: skip
    scene = load(str(path))
    kinds = {m.material.name: m.material.brdf for m in scene.meshes}
    assert kinds["white"] == "gltf" and kinds["red"] == "gltf" and kinds["green"] == "lambert"
    exported = export_scene(scene, 8, 8, 4, "one", tmp_path)
    bsdfs = [v["bsdf"] for v in exported.values() if isinstance(v, dict) and "bsdf" in v]
    types = {b.get("material", b)["type"] for b in bsdfs}
    assert types == {"principled", "diffuse"}
    path.write_text('base = "cornell"\n[materials.white]\nbrdf = "shiny"\n')
    with pytest.raises(InputError, match="brdf 'shiny' unknown; choose one of lambert, gltf"):
        load(str(path))


# Quadrants of a metallic-roughness texture: (G, B) = roughness and metallic in 1/255.
MR_QUADRANTS = np.array([[[0, 255, 0], [0, 64, 255]], [[0, 128, 128], [0, 32, 64]]], np.uint8)
MR_FACTORS = (0.8, 0.5)  # roughnessFactor, metallicFactor


def _mr_quad(tmp_path):
    """test_models' textured quad with a metallic-roughness texture of four quadrants."""
    import base64

    from test_models import png_bytes, quad_gltf, write

    gltf = quad_gltf()
    image = np.repeat(np.repeat(MR_QUADRANTS, 16, 0), 16, 1)
    gltf["images"].append({"uri": "data:image/png;base64,"
                           + base64.b64encode(png_bytes(image)).decode()})  # fmt: skip
    gltf["textures"].append({"source": 1})
    pbr = gltf["materials"][0]["pbrMetallicRoughness"]
    pbr.update(roughnessFactor=MR_FACTORS[0], metallicFactor=MR_FACTORS[1],
               metallicRoughnessTexture={"index": 1})  # fmt: skip
    scene = load(str(write(tmp_path, "mr.gltf", gltf)))
    scene.camera.eye, scene.camera.target, scene.camera.fov_y = (0, 1, 2.4), (0, 1, 0), 45
    scene.lights = [SpotLight(position=(0, 1, 3), direction=(0, 0, -1), intensity=(5, 5, 5),
                              beam_width=40, cutoff=45)]  # fmt: skip
    return scene, image


def test07_metallic_roughness_textures_multiply_the_factors_everywhere(ctx, tmp_path):
    """A glTF metallicRoughnessTexture (roughness in G, metallic in B, v down the image)
    scales the factors in the G-buffer on all three paths and in the RSM's lobes on both
    rasterizers; the Mitsuba export writes the same products (roughness clamped to
    ROUGHNESS_MIN) as two grey textures of `principled`."""
    scene, image = _mr_quad(tmp_path)
    material = scene.meshes[0].material
    np.testing.assert_array_equal(material.metallic_roughness_texture[..., :3], image)
    expected = MR_QUADRANTS[..., 1:].astype(float) / 255.0 * MR_FACTORS  # (row, col, r|m)
    pairs = expected.reshape(-1, 2)
    for path in ({"gbuffer": "full"}, {"gbuffer": "visibility", "raster": "hw"},
                 {"gbuffer": "visibility", "raster": "compute"}):  # fmt: skip
        r = render(ctx, scene, width=64, height=64, vpls=64, rsm_size=64, glossy="on", **path)
        rough = raw_texture(r.frame.gbuffer.normal)[..., 3]
        metal = raw_texture(r.frame.gbuffer.albedo)[..., 3]
        from rsmgi.pipeline import read_texture

        code = read_texture(r.frame.rsm.lobe, 1)[..., 0].astype(np.float64)
        seen = read_texture(r.frame.rsm.normal, 4)[..., 3] > 0  # texel area: on the quad
        r.release()
        for row, col in np.ndindex(2, 2):  # the quad fills the view: a quadrant each
            y, x = 8 + 32 * row, 8 + 32 * col
            got = (rough[y : y + 16, x : x + 16], metal[y : y + 16, x : x + 16])
            np.testing.assert_allclose(got[0], expected[row, col, 0], atol=2e-3, err_msg=path)
            np.testing.assert_allclose(got[1], expected[row, col, 1], atol=2e-3, err_msg=path)
        c = code[seen]  # the RSM: pack_lobe codes (brdf.glsl) of the texels on the quad
        assert seen.sum() > 100
        r_m = np.stack([np.floor(c / 4096), c % 4096], -1) / 4095.0
        near = np.abs(r_m[:, None, :] - pairs[None]).max(-1) < 2e-3  # the rest: filtered edges
        assert near.any(1).mean() > 0.6 and (near.mean(0) > 0.1).all(), (path, near.mean(0))
    from rsmgi.image_io import read_exr
    from rsmgi.reference.export import export_scene

    exported = export_scene(scene, 8, 8, 4, "one", tmp_path)
    (bsdf,) = [v["bsdf"] for k, v in exported.items() if k.startswith("mesh")]
    assert bsdf["type"] == "principled"
    for channel, key in ((0, "roughness"), (1, "metallic")):
        grey = read_exr(bsdf[key]["filename"])[..., 0]
        want = np.repeat(np.repeat(expected[..., channel], 16, 0), 16, 1)
        if key == "roughness":
            want = np.maximum(want, ROUGHNESS_MIN)
        np.testing.assert_allclose(grey, want, atol=1e-6)
    assert ctx.error == "GL_NO_ERROR"


def test08_scene_files_set_textures_on_materials(tmp_path):
    """`texture` and `metallic_roughness_texture` in [materials.NAME] (paths relative to
    the scene file) set the images; the second makes the material glTF's; a missing file
    is one line naming it."""
    from PIL import Image

    sub = tmp_path / "maps"
    sub.mkdir()
    Image.fromarray(np.repeat(np.repeat(MR_QUADRANTS, 4, 0), 4, 1)).save(sub / "mr.png")
    Image.fromarray(np.full((4, 4, 3), 200, np.uint8)).save(sub / "base.png")
    path = tmp_path / "s.toml"
    text = ('[[primitives]]\nkind = "plane"\nname = "floor"\nsize = 4.0\n'
            '[materials.floor]\ntexture = "maps/base.png"\n'
            'metallic_roughness_texture = "maps/mr.png"\n')  # fmt: skip
    path.write_text(text)
    (mesh,) = load(str(path)).meshes
    assert mesh.material.brdf == "gltf" and mesh.material.texture[0, 0, 0] == 200
    assert mesh.material.metallic_roughness_texture.shape[:2] == (8, 8)
    path.write_text(text.replace("maps/mr.png", "maps/nope.png"))
    with pytest.raises(InputError, match=r"s\.toml:\d+: texture .*nope\.png does not exist"):
        load(str(path))


def test09_one_image_as_base_colour_and_metallic_roughness_is_decoded_for_each(ctx):
    """A glTF may point both textures at one image: the base colour reads it sRGB-decoded
    and the lobe reads it linear, on every G-buffer path (the GPU copies are kept apart)."""
    image = np.zeros((8, 8, 3), np.uint8)
    image[...] = (200, 128, 64)
    mat = Material((1.0, 1.0, 1.0), name="both", texture=image, metallic=0.5, roughness=0.8,
                   brdf="gltf", metallic_roughness_texture=image)  # fmt: skip
    spot = SpotLight(position=(0, 0, 3), direction=(0, 0, -1), intensity=(5, 5, 5))
    scene = Scene([quad((-1, -1, 0), (2, 0, 0), (0, 2, 0), mat, "q")],
                  Camera(eye=(0, 0, 2.4), target=(0, 0, 0), fov_y=45), spot)  # fmt: skip
    c = image[0, 0] / 255.0
    base = np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)
    for path in ({"gbuffer": "full"}, {"gbuffer": "visibility", "raster": "hw"},
                 {"gbuffer": "visibility", "raster": "compute"}):  # fmt: skip
        r = render(ctx, scene, width=32, height=32, vpls=16, rsm_size=64, glossy="on", **path)
        n4, a4 = raw_texture(r.frame.gbuffer.normal), raw_texture(r.frame.gbuffer.albedo)
        r.release()
        centre = (slice(12, 20), slice(12, 20))
        np.testing.assert_allclose(a4[centre][..., :3], np.broadcast_to(base, (8, 8, 3)),
                                   atol=3e-3, err_msg=str(path))  # fmt: skip
        lobe = (n4[centre][..., 3], a4[centre][..., 3])
        np.testing.assert_allclose(lobe[0], 0.8 * 128 / 255, atol=2e-3, err_msg=str(path))
        np.testing.assert_allclose(lobe[1], 0.5 * 64 / 255, atol=2e-3, err_msg=str(path))
    assert ctx.error == "GL_NO_ERROR"


def test10_one_filter_for_both_signals_is_two_filters(ctx):
    """Interleaved at full resolution, the irradiance's filter also filters the glossy
    radiance (InterleaveFilterPair): each of its two outputs is, to the bit, the plain
    filter of that signal alone."""
    from helpers import run_stage
    from rsmgi.passes.gather import InterleaveFilter

    r = render(ctx, load("glossyroom"), indirect="interleaved", glossy="on", glossy_scale=1.0,
               **SMALL)  # fmt: skip
    assert "glossy-filter" not in [s.name for s in r.stages]
    f = r.frame
    w, h = SMALL["width"], SMALL["height"]
    for raw, fused in (("irradiance-raw", "irradiance"), ("glossy-raw", "glossy")):
        inputs = {"raw": f[raw], "gbuffer": f.gbuffer, "camera": f["camera"]}
        alone, _ = run_stage(ctx, InterleaveFilter, inputs, ("irradiance",),
                                 width=w, height=h, k=4)  # fmt: skip
        expect = raw_texture(alone["irradiance"])
        assert np.abs(expect[..., :3]).max() > 0, raw
        np.testing.assert_array_equal(raw_texture(f[fused]), expect, err_msg=raw)
    r.release()
    assert ctx.error == "GL_NO_ERROR"


@pytest.mark.parametrize(
    ("indirect", "visibility", "scale"),
    [("interleaved", "ism", 1.0), ("tiled", "none", 1.0), ("interleaved", "none", 1.0),
     ("interleaved", "ism", 0.5), ("tiled", "none", 0.5)],
)  # fmt: skip
def test11_the_one_pass_gather_is_the_two_gathers(ctx, indirect, visibility, scale):
    """A gather makes the glossy part in the same pass (GlossyDiffuseGather), at full or
    (--indirect-scale 0.5) half resolution, its two outputs demodulated by the base colour:
    base/π ⊙ its irradiance + its radiance is base/π ⊙ the plain gather's irradiance + the
    glossy gather's radiance, each run alone on the same frame's G-buffer, to float
    rounding, and both of its outputs are non-negative. At half resolution that G-buffer
    is the half one, which then carries the albedo: its texels are the full one's."""
    from helpers import run_stage
    from rsmgi.passes.gather import InterleavedGather, TiledGather
    from rsmgi.passes.glossy import GlossyGather

    r = render(ctx, load("glossyroom"), indirect=indirect, glossy="on", visibility=visibility,
               indirect_scale=scale, glossy_scale=1.0, **SMALL)  # fmt: skip
    names = [s.name for s in r.stages]
    assert "glossy" not in names and type(r.stages[names.index("indirect")]).__name__ == (
        "GlossyDiffuseGather"
    )
    f, k = r.frame, (4 if indirect == "interleaved" else 1)
    gbuf = f["gbuffer-half"] if scale < 1 else f.gbuffer
    if scale < 1:
        full = raw_texture(f.gbuffer.albedo)[::-1]  # rows bottom first, as GL's
        np.testing.assert_array_equal(raw_texture(gbuf.albedo)[::-1], full[::2, ::2])
    inputs = {"gbuffer": gbuf, "vpls": f.vpls, "camera": f["camera"]}
    if visibility == "ism":
        inputs["ism"] = f["ism"]
    w, h = SMALL["width"], SMALL["height"]
    if scale < 1:
        w, h = (w + 1) // 2, (h + 1) // 2
    size = {"width": w, "height": h, "k": k}
    gather = InterleavedGather if k > 1 else TiledGather
    ism = {"ism": inputs["ism"]} if "ism" in inputs else {}
    plain = {"gbuffer": gbuf, "vpls": f.vpls, **ism}
    glossy = "glossy-raw" if k > 1 else ("glossy-half" if scale < 1 else "glossy")
    parts = {}
    for cls, given, role, name in (
        (gather, plain, "irradiance", "irradiance-far"),
        (GlossyGather, inputs, "radiance", glossy),
    ):
        alone, _ = run_stage(ctx, cls, given, {role: name}, sphere=f.sphere, params=f.params,
                             **size)  # fmt: skip
        parts[name] = (raw_texture(alone[name])[..., :3], raw_texture(f[name])[..., :3])
    base = raw_texture(gbuf.albedo)[..., :3] / np.pi
    (plain_e, ours_e), (alone_s, ours_s) = parts["irradiance-far"], parts[glossy]
    expect, ours = base * plain_e + alone_s, base * ours_e + ours_s
    peak = np.abs(expect).max()
    assert peak > 0 and np.abs(alone_s).max() > 0.01 * peak
    np.testing.assert_allclose(ours, expect, rtol=2e-3, atol=1e-4 * peak)
    assert ours_e.min() >= -1e-6 * peak and ours_s.min() >= -1e-6 * peak
    r.release()
    assert ctx.error == "GL_NO_ERROR"


@pytest.mark.parametrize("visibility", ["none", "ism"])
def test11b_the_half_glossy_part_and_the_diffuse_gather_are_the_one_pass_gather(ctx, visibility):
    """--glossy-scale 0.5: the interleaved gather at full resolution is the diffuse one and
    leaves glossy receivers 0; at half resolution GlossyDeltaGather visits only the pairs
    with a glossy end. On the same (half) G-buffer its outputs at glossy receivers are the
    one-pass gather's, and at Lambertian ones the diffuse gather's irradiance plus its own
    is the one-pass gather's, to float rounding (the VPLs staged in another order)."""
    from helpers import run_stage
    from rsmgi.passes.gather import InterleavedGather, InterleaveFilter
    from rsmgi.passes.glossy import GlossyDiffuseGather

    r = render(ctx, load("glossyroom"), indirect="interleaved", glossy="on",
               visibility=visibility, glossy_scale=0.5, **SMALL)  # fmt: skip
    stages = {s.name: type(s).__name__ for s in r.stages}
    assert stages["indirect"] == "InterleavedGather" and stages["glossy"] == "GlossyDeltaGather"
    assert r.stage("filter").spec.inputs["low"] == "glossy-delta-half"
    f = r.frame
    half = f["gbuffer-half"]
    size = {"width": (SMALL["width"] + 1) // 2, "height": (SMALL["height"] + 1) // 2, "k": 4}
    ism = {"ism": f["ism"]} if visibility == "ism" else {}
    given = {"gbuffer": half, "vpls": f.vpls, "camera": f["camera"], **ism}
    common = {"sphere": f.sphere, "params": f.params, **size}
    roles = {"irradiance": "irradiance-raw", "radiance": "glossy-half"}
    one, _ = run_stage(ctx, GlossyDiffuseGather, given, roles, **common)
    plain, _ = run_stage(ctx, InterleavedGather, {"gbuffer": half, "vpls": f.vpls, **ism},
                         {"irradiance": "irradiance-far"}, **common)  # fmt: skip
    glossy = raw_texture(half.normal)[..., 3] >= 0
    lit = raw_texture(half.position)[..., 3] != 0
    assert (glossy & lit).mean() > 0.1 and (~glossy & lit).mean() > 0.1
    delta = raw_texture(f["glossy-delta-raw"])[..., :3]
    expect = raw_texture(one["irradiance-raw"])[..., :3]
    peak = np.abs(expect).max()
    lambert = raw_texture(plain["irradiance-far"])[..., :3] * ~glossy[..., None]
    assert peak > 0 and np.abs((delta - expect)[~glossy & lit]).max() > 0.01 * peak
    np.testing.assert_allclose(lambert + delta, expect, rtol=2e-3, atol=2e-3 * peak)
    radiance = raw_texture(one["glossy-half"])[..., :3]
    np.testing.assert_allclose(raw_texture(f["glossy-raw"])[..., :3], radiance, rtol=2e-3,
                               atol=2e-3 * np.abs(radiance).max())  # fmt: skip
    # The full-resolution gather leaves glossy receivers 0 (and only those); the near
    # field still reaches them, once; the filter upsamples the half-resolution light (as
    # upsample_taps.glsl in numpy, glossy and Lambertian samples apart) and adds it, and
    # writes the upsampled radiance.
    full_glossy = raw_texture(f.gbuffer.normal)[..., 3] >= 0
    far = raw_texture(f["irradiance-far"])[..., :3]
    assert np.abs(far[full_glossy]).max() == 0 and far[~full_glossy].max() > 0
    near = raw_texture(f["irradiance-raw"])[..., :3]
    assert near[full_glossy].max() > 0
    alone, _ = run_stage(ctx, InterleaveFilter, {"raw": f["irradiance-raw"],
                         "gbuffer": f.gbuffer, "camera": f["camera"]}, ("irradiance",),
                         width=SMALL["width"], height=SMALL["height"], k=4,
                         material_classes=True)  # fmt: skip
    eye = f["camera"].eye
    up = upsample_reference(raw_texture(f["glossy-delta-half"]), half, f.gbuffer, eye, True)
    assert np.abs(up).max() > 0.1 * np.abs(near).max()
    added = raw_texture(alone["irradiance"])[..., :3] + up
    total = raw_texture(f["irradiance"])[..., :3]
    np.testing.assert_allclose(total, added, rtol=2e-3, atol=1e-3 * np.abs(added).max())
    up = upsample_reference(raw_texture(f["glossy-half"]), half, f.gbuffer, eye, True)
    assert np.abs(up).max() > 0
    np.testing.assert_allclose(raw_texture(f["glossy"])[..., :3], up, rtol=2e-3,
                               atol=1e-3 * np.abs(up).max())  # fmt: skip
    r.release()
    assert ctx.error == "GL_NO_ERROR"


@pytest.mark.parametrize("visibility", ["none", "ism"])
def test11c_the_glossy_part_at_half_resolution_is_close_to_full_and_never_negative(ctx, visibility):
    """--glossy-scale 0.5 against 1 on the same frame: the indirect light's mean within 3%
    and its relative L1 within 12% (measured at 192×144, 256 VPLs: +1.1% / +1.2% and 6.5% /
    7.2% without / with ISM; at 256×192 with 1024 VPLs and a 512² RSM −0.5% and 3.4%),
    and no pixel below 0 (before the filter and the upsample kept glossy and Lambertian
    receivers apart, 0.6% of glossyroom's pixels were, down to −8.5% of its peak)."""
    images = {}
    for scale in (1.0, 0.5):
        r = render(ctx, load("glossyroom"), indirect="interleaved", glossy="on",
                   visibility=visibility, glossy_scale=scale, width=192, height=144, vpls=256,
                   rsm_size=128)  # fmt: skip
        images[scale] = r.read("indirect")
        r.release()
    full, half = images[1.0], images[0.5]
    assert half.min() >= -1e-6 * full.max()
    assert abs(half.mean() / full.mean() - 1) < 0.03
    assert np.abs(half - full).mean() / full.mean() < 0.12
    assert ctx.error == "GL_NO_ERROR"


@pytest.mark.parametrize("visibility", ["none", "ism"])
def test11e_lambertian_receivers_never_go_negative_with_few_vpls(ctx, visibility):
    """--glossy-scale 0.5 at a Lambertian receiver: the irradiance is the full-resolution
    gather's plus the half-resolution ΔE′ (signed: what the glossy VPLs change), two
    estimates from different VPL subsets at different pixels. With 64 VPLs at 37×26 the
    second took the sum below 0 at 2 (5 with ISM) pixels, to −3% (−8%) of the peak; the
    filter clamps it there at 0, and no indirect pixel is negative."""
    r = render(ctx, load("glossyroom"), indirect="interleaved", glossy="on",
               visibility=visibility, glossy_scale=0.5, width=37, height=26, vpls=64,
               rsm_size=64)  # fmt: skip
    indirect = r.read("indirect")
    lambert = raw_texture(r.frame.gbuffer.normal)[..., 3] < 0
    irradiance = raw_texture(r.frame["irradiance"])[..., :3]
    r.release()
    assert lambert.mean() > 0.3 and indirect.max() > 0
    assert irradiance[lambert].min() >= 0
    assert indirect.min() >= 0
    assert ctx.error == "GL_NO_ERROR"


def _poles_box() -> Scene:
    """_glossy_box with eight metal poles about a pixel wide (at 96×72) before its back
    wall, a column apart: some on even pixel columns, some on odd."""
    scene = _glossy_box()
    metal = Material((0.9, 0.9, 0.9), name="metal", metallic=1.0, roughness=0.4, brdf="gltf")
    poles = [quad((x, 0.0, -1.2), (0.04, 0, 0), (0, 1.6, 0), metal, f"pole{i}")
             for i, x in enumerate(np.linspace(-1.2, 0.9, 8))]  # fmt: skip
    return Scene([*scene.meshes, *poles], scene.camera, scene.lights[0], name="poles")


def test11d_thin_glossy_features_keep_their_light_at_half_resolution(ctx):
    """--glossy-scale 0.5: glossy receivers take all their VPL light from half resolution,
    and the half G-buffer takes a glossy pixel of each 2×2 block where it has one (the
    upsample reads each pixel's own block). So a one-pixel glossy pole keeps its light:
    no lit glossy pixel whose light is above 2% of the peak at --glossy-scale 1 gets none
    (with the top-left pixel of every block, the poles on odd columns went black). What
    the filter adds from half resolution is its output less the same filter's without it."""
    from helpers import run_stage
    from rsmgi.passes.gather import InterleaveFilter

    scene = _poles_box()
    size = {"width": 96, "height": 72, "vpls": 256, "rsm_size": 128}
    images = {}
    for scale in (1.0, 0.5):
        r = render(ctx, scene, indirect="interleaved", glossy_scale=scale, **size)
        images[scale] = r.read("indirect") @ np.array([0.2126, 0.7152, 0.0722])
        if scale == 0.5:
            f = r.frame
            glossy = raw_texture(f.gbuffer.normal)[::-1, :, 3] >= 0
            lit = raw_texture(f.gbuffer.position)[::-1, :, 3] != 0
            alone, _ = run_stage(ctx, InterleaveFilter, {"raw": f["irradiance-raw"],
                                 "gbuffer": f.gbuffer, "camera": f["camera"]}, ("irradiance",),
                                 width=size["width"], height=size["height"], k=4,
                                 material_classes=True)  # fmt: skip
            delta = (raw_texture(f["irradiance"]) - raw_texture(alone["irradiance"]))[::-1]
            delta = delta[..., :3].max(-1)
        r.release()
    # the poles, the glossy floor and back wall: every glossy pixel with light of its own
    lighted = glossy & lit & (images[1.0] > 0.02 * images[1.0].max())
    assert lighted.sum() > 50
    assert (delta[lighted] > 0).all(), int((delta[lighted] <= 0).sum())
    assert ctx.error == "GL_NO_ERROR"


def test12_one_upsample_for_both_signals_is_two_upsamples(ctx):
    """At half resolution the irradiance's upsample also upsamples the glossy radiance
    (UpsamplePair): each of its two outputs is, to the bit, the plain upsample of that
    signal alone."""
    from helpers import run_stage
    from rsmgi.passes.resample import Upsample

    r = render(ctx, load("glossyroom"), indirect="interleaved", glossy="on",
               indirect_scale=0.5, **SMALL)  # fmt: skip
    assert type(r.stages[-2]).__name__ == "UpsamplePair", [type(s).__name__ for s in r.stages]
    f = r.frame
    for low, full in (("irradiance-half", "irradiance"), ("glossy-half", "glossy")):
        inputs = {"low": f[low], "gbuffer-half": f["gbuffer-half"], "gbuffer": f.gbuffer,
                  "camera": f["camera"]}  # fmt: skip
        alone, _ = run_stage(ctx, Upsample, inputs, {"irradiance": full},
                             width=SMALL["width"], height=SMALL["height"])  # fmt: skip
        expect = raw_texture(alone[full])
        assert np.abs(expect[..., :3]).max() > 0, low
        np.testing.assert_array_equal(raw_texture(f[full]), expect, err_msg=low)
    r.release()
    assert ctx.error == "GL_NO_ERROR"


def _checker_room(textured: bool) -> Scene:
    """A rough metal floor (a black-and-white checker base colour, or its mean grey) in a
    corner of two plaster walls, under a spot."""
    checker = None
    if textured:
        yy, xx = np.mgrid[0:64, 0:64]
        checker = np.where(((xx // 8 + yy // 8) % 2 == 0)[..., None], 255, 20).astype(np.uint8)
        checker = np.repeat(checker, 3, axis=2)
    floor = Material((1.0, 1.0, 1.0) if textured else (0.5, 0.5, 0.5), name="floor",
                     texture=checker, metallic=1.0, roughness=0.4, brdf="gltf")  # fmt: skip
    wall = Material((0.8, 0.6, 0.4), name="wall")
    return Scene(
        [
            quad((-2, 0, 2), (4, 0, 0), (0, 0, -4), floor, "floor"),
            quad((-2, 0, -2), (4, 0, 0), (0, 2.5, 0), wall, "back"),
            quad((-2, 0, 2), (0, 0, -4), (0, 2.5, 0), wall, "left"),
        ],
        Camera(eye=(0.5, 1.4, 2.2), target=(0.0, 0.3, -1.0), fov_y=60.0),
        SpotLight(
            position=(0.5, 2.0, 1.0),
            direction=(-0.3, -1.0, -1.2),
            intensity=(8.0, 8.0, 8.0),
            beam_width=40,
            cutoff=55,
        ),
        name="checker-room",
    )


def test13_a_textured_metal_is_filtered_like_an_untextured_one(ctx):
    """The interleave filter and the half-resolution upsample mix neighbouring pixels of a
    textured glossy surface: its light is filtered demodulated by the base colour, so a
    checkered metal floor's indirect light never goes negative, and against the gather of
    every VPL at every pixel it is as close as a grey floor's. (Before the one-pass
    gather's outputs were demodulated, 2% of the checker's pixels were negative and its
    error was 0.28 against the grey's 0.25.)"""
    errors = {}
    for textured in (False, True):
        scene = _checker_room(textured)
        images = {}
        for mode, scale in (("tiled", 1.0), ("interleaved", 1.0), ("interleaved", 0.5)):
            r = render(ctx, scene, width=128, height=96, vpls=256, indirect=mode,
                       indirect_scale=scale)  # fmt: skip
            images[mode, scale] = r.read("indirect")
            r.release()
        exact = images["tiled", 1.0]
        for key, image in images.items():
            assert image.min() >= -1e-6 * exact.max(), (textured, key)
        errors[textured] = np.abs(images["interleaved", 1.0] - exact).mean() / exact.mean()
    assert errors[True] <= errors[False] + 0.01, errors
    assert ctx.error == "GL_NO_ERROR"
