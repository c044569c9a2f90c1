"""Reference computations in numpy, independent of the shaders."""

from __future__ import annotations

import numpy as np

from rsmgi import Renderer, RenderSettings
from rsmgi.passes.defines import LAMBERT_ROUGHNESS, VPL_DISC_SCALE, VPL_STRIDE_VEC4
from rsmgi.pipeline import read_texture
from rsmgi.scene import Camera, DirectionalLight, Material, Scene, SpotLight, quad, uv_sphere


def unpack_unit(f: np.ndarray) -> np.ndarray:
    """common.glsl's unpack_unit: 24-bit octahedral unit vectors."""
    qx = np.floor(f / 4096.0)
    o = np.stack([qx, f - qx * 4096.0], -1) / 4095.0 * 2.0 - 1.0
    n = np.concatenate([o, 1.0 - np.abs(o).sum(-1, keepdims=True)], -1)
    back = n[..., 2] < 0
    sign = np.where(o >= 0, 1.0, -1.0)
    n[back, :2] = ((1.0 - np.abs(o[..., ::-1])) * sign)[back]
    return n / np.linalg.norm(n, axis=-1, keepdims=True)


def vpl_data(n: int) -> np.ndarray:
    """Zeroed VPLs as the buffer holds them (vpl.glsl's struct), each diffuse."""
    data = np.zeros((n, VPL_STRIDE_VEC4, 4), np.float32)
    data[:, 1, 3] = LAMBERT_ROUGHNESS
    return data


def ism_basis(n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """ism.glsl's ism_basis: the tangent and bitangent of unit normal n (Duff et al. 2017)."""
    s = 1.0 if n[2] >= 0 else -1.0
    a = -1.0 / (s + n[2])
    c = n[0] * n[1] * a
    return np.array([1 + s * n[0] * n[0] * a, s * c, -s * n[0]]), np.array(
        [c, s + n[1] * n[1] * a, -n[1]]
    )


def raw_texture(tex) -> np.ndarray:
    """All four channels of an RGBA texture as float64, top row first."""
    return read_texture(tex, 4).astype(np.float64)


def upsample_reference(low, low_gbuffer, gbuffer, eye, classes: bool = False) -> np.ndarray:
    """upsample_taps.glsl in numpy: each full-resolution pixel's value of the half-resolution
    signal `low` (H/2 × W/2 × 3), from the four nearest samples weighted bilinearly where
    they lie on the pixel's surface, else the one closest to its tangent plane; with
    `classes` only samples of the pixel's class (normal.w ≥ 0 glossy). Top row first, as
    raw_texture; the sample grid is GL's, bottom row first."""
    from rsmgi.passes.resample import NORMAL_COS, PLANE_TOLERANCE

    def gl_rows(tex) -> np.ndarray:
        return raw_texture(tex)[::-1]

    low = low[::-1]
    pos, nrm = gl_rows(gbuffer.position), gl_rows(gbuffer.normal)
    low_pos, low_nrm = gl_rows(low_gbuffer.position), gl_rows(low_gbuffer.normal)
    (h, w), (lh, lw) = pos.shape[:2], low_pos.shape[:2]
    yy, xx = np.mgrid[0:h, 0:w]
    bx, by, tx, ty = xx // 2, yy // 2, (xx % 2) * 0.5, (yy % 2) * 0.5
    x, n = pos[..., :3], nrm[..., :3]
    tol = PLANE_TOLERANCE * np.linalg.norm(x - np.asarray(eye), axis=-1)
    total, weight = np.zeros((h, w, 3)), np.zeros((h, w))
    best, fallback = np.full((h, w), np.inf), np.zeros((h, w, 3))
    for ox, oy in ((0, 0), (1, 0), (0, 1), (1, 1)):
        qy, qx = np.minimum(by + oy, lh - 1), np.minimum(bx + ox, lw - 1)
        y, m4, e = low_pos[qy, qx], low_nrm[qy, qx], low[qy, qx, :3]
        valid = y[..., 3] != 0
        if classes:
            valid &= (m4[..., 3] >= 0) == (nrm[..., 3] >= 0)
        plane = np.abs((n * (y[..., :3] - x)).sum(-1))
        cos = (n * m4[..., :3]).sum(-1)
        bilinear = (tx if ox else 1 - tx) * (ty if oy else 1 - ty) + 1e-3
        ok = valid & (plane <= tol) & (cos >= NORMAL_COS)
        total += np.where(ok, bilinear, 0)[..., None] * e
        weight += np.where(ok, bilinear, 0)
        score = plane + (1 - cos) * tol
        better = valid & (score < best)
        best = np.where(better, score, best)
        fallback = np.where(better[..., None], e, fallback)
    out = np.where((weight > 0)[..., None], total / np.maximum(weight, 1e-30)[..., None], fallback)
    return (out * (pos[..., 3] != 0)[..., None])[::-1]


def pixel_rays(camera: Camera, width: int, height: int) -> tuple[np.ndarray, np.ndarray]:
    """Ray origin and unit directions through pixel centres, top row first."""
    view = camera.view()
    rot = view[:3, :3]  # world -> view
    t = np.tan(np.radians(camera.fov_y) / 2)
    aspect = width / height
    xs = ((np.arange(width) + 0.5) / width * 2 - 1) * t * aspect
    ys = (1 - (np.arange(height) + 0.5) / height * 2) * t
    x, y = np.meshgrid(xs, ys)
    d_view = np.stack([x, y, -np.ones_like(x)], -1)
    d = d_view @ rot  # view -> world (rot is orthonormal)
    d /= np.linalg.norm(d, axis=-1, keepdims=True)
    return np.asarray(camera.eye, np.float64), d


def hit_plane_y0(camera: Camera, width: int, height: int) -> np.ndarray:
    """World points where each pixel's ray meets the plane y = 0 (NaN where it misses)."""
    o, d = pixel_rays(camera, width, height)
    t = -o[1] / d[..., 1]
    p = o + d * t[..., None]
    p[t <= 0] = np.nan
    return p


def project(camera: Camera, width: int, height: int, point) -> tuple[int, int]:
    """(row, col) of the pixel that sees `point`, top row first."""
    p = camera.view() @ np.r_[np.asarray(point, np.float64), 1.0]
    t = np.tan(np.radians(camera.fov_y) / 2)
    ndc_x = p[0] / (-p[2] * t * width / height)
    ndc_y = p[1] / (-p[2] * t)
    col = int((ndc_x * 0.5 + 0.5) * width)
    row = int((0.5 - ndc_y * 0.5) * height)
    return row, col


def plane_under_spot(
    albedo=(0.5, 0.5, 0.5), height=2.0, cutoff=40.0, beam=30.0, intensity=(4.0, 6.0, 8.0), size=12.0
) -> Scene:
    floor = quad((-size / 2, 0, size / 2), (size, 0, 0), (0, 0, -size), Material(albedo), "plane")
    return Scene(
        [floor],
        Camera(eye=(0.0, 4.0, 0.0), target=(0.0, 0.0, 0.0), up=(0.0, 0.0, -1.0), fov_y=70.0),
        SpotLight(
            position=(0, height, 0),
            direction=(0, -1, 0),
            intensity=intensity,
            beam_width=beam,
            cutoff=cutoff,
        ),
        name="plane",
    )


def gbuffer_arrays(renderer: Renderer) -> dict[str, np.ndarray]:
    g = renderer.frame.gbuffer
    pos4 = np.flipud(
        np.frombuffer(g.position.read(), np.float32).reshape(
            renderer.settings.height, renderer.settings.width, 4
        )
    )
    return {
        "position": read_texture(g.position).astype(np.float64),
        "normal": read_texture(g.normal).astype(np.float64),
        "albedo": read_texture(g.albedo).astype(np.float64),
        "covered": pos4[..., 3] > 0,
    }


def brute_force_irradiance(
    gb: dict, vpls: dict, clamp: float | None = None, cut: bool = True, cap: float = np.inf
) -> np.ndarray:
    """Σ over VPLs of Φ cosθ_v cosθ_x / (π max(d², d_min²)), inside each radius if `cut`;
    d_min = `clamp`, or by default each VPL's disc (vpl.glsl): d_min² = VPL_DISC_SCALE ·
    Φ̄ / (π M), at most `cap`²."""
    P, N = gb["position"], gb["normal"]
    E = np.zeros_like(P)
    names = ("position", "normal", "flux", "radius")
    columns = (*(vpls[n] for n in names), vpl_clamp2(vpls, clamp, cap))
    for pos, nrm, flux, radius, d_min2 in zip(*columns, strict=True):
        d = pos - P
        d2 = (d * d).sum(-1)
        w = d / np.sqrt(np.maximum(d2, 1e-20))[..., None]
        cos_x = np.maximum((N * w).sum(-1), 0)
        cos_v = np.maximum(-(w * nrm).sum(-1), 0)
        inside = gb["covered"] & ((d2 < radius**2) if cut else True)
        term = cos_x * cos_v / (np.pi * np.maximum(d2, max(d_min2, 1e-12)))
        E += np.where(inside[..., None], flux * term[..., None], 0.0)
    return E


def vpl_clamp2(vpls: dict, clamp: float | None = None, cap: float = np.inf) -> np.ndarray:
    """Each VPL's d_min² as vpl.glsl has it: `clamp`² if given, else its disc,
    VPL_DISC_SCALE · Φ̄ / (π M), at most `cap`²."""
    if clamp is not None:
        return np.full(len(vpls["flux"]), clamp**2)
    disc2 = VPL_DISC_SCALE * vpls["mean_flux"] / (np.pi * np.maximum(vpls["exitance"], 1e-30))
    return np.minimum(disc2, cap**2)


def direct_and_exact(ctx, scene: Scene, w: int, h: int, rsm: int = 512):
    """rsmgi's direct radiance (no GI), the exact one of the scene's suns by ray casting
    (rsmgi.reference.raycast), and the G-buffer."""
    from rsmgi.reference.raycast import sun_direct

    r = render(ctx, scene, width=w, height=h, rsm_size=rsm, gi=False)
    gb = gbuffer_arrays(r)
    exact = sun_direct(scene, gb["position"], gb["normal"], gb["albedo"], gb["covered"])
    ours = r.read("direct").astype(np.float64)
    r.release()
    return ours, exact, gb


def render(ctx, scene: Scene, **settings) -> Renderer:
    """A renderer built for `scene`, as the CLI builds it (`--glossy auto` settled by the
    scene's materials: a scene without glTF materials runs the plain gathers), after one
    frame of it."""
    r = Renderer(ctx, RenderSettings.from_kwargs(**settings), scene=scene)
    r.render_frame(scene)
    return r


def run_stage(
    ctx, cls, inputs: dict, outputs: tuple[str, ...] | dict, sphere=None, params=None, **options
):
    """Build one stage of class `cls` on its own and run it on injected inputs (roles named
    like the resources); returns the frame's table with its outputs (roles named like
    the resources, or `outputs` maps each role to its resource)."""
    from rsmgi.passes.factory import CATALOGUE
    from rsmgi.passes.stage import FrameState, StageSpec
    from rsmgi.settings import FrameParams

    spec = StageSpec(
        cls,
        cls.__name__,
        {r: r for r in inputs},
        {r: CATALOGUE[r] for r in outputs}
        if not isinstance(outputs, dict)
        else {role: CATALOGUE[r] for role, r in outputs.items()},
        options,
    )
    stage = cls(ctx, spec, **options)
    f = FrameState(params or FrameParams(), sphere or (np.zeros(3), 1.0), dict(inputs))
    stage.execute(f)
    return f, stage


def rerun_after(renderer: Renderer, name: str) -> None:
    """Run again every stage of the last frame after the one called `name` (a test changed
    that stage's outputs in place)."""
    names = [s.name for s in renderer.stages]
    for stage in renderer.stages[names.index(name) + 1 :]:
        stage.execute(renderer.frame)
    for view in renderer.view_stages:  # made again when next read, from the new outputs
        renderer.frame.resources.pop(view, None)


def tilted_plane(incidence: float) -> Scene:
    """A 6 × 6 m plane at y = 0 under a sun `incidence` degrees from its normal."""
    a = np.radians(incidence)
    plane = quad((-3, 0, 3), (6, 0, 0), (0, 0, -6), Material((0.8, 0.8, 0.8)), "plane")
    return Scene(
        [plane],
        Camera(eye=(0.0, 4.0, 0.01), target=(0.0, 0.0, 0.0), fov_y=60.0),
        DirectionalLight(
            direction=(np.sin(a), -np.cos(a), 0.0), irradiance=(1.0, 1.0, 1.0), extent=4.3
        ),
        name=f"plane at {incidence:g}°",
    )


def lone_sphere(incidence: float = 40.0) -> Scene:
    """A tessellated sphere (48 × 24, interpolated normals) alone under a sun: convex, so
    exactly every point facing the sun is lit."""
    a = np.radians(incidence)
    ball = uv_sphere(0.5, Material((0.8, 0.8, 0.8)), name="ball")
    return Scene(
        [ball],
        Camera(eye=(0.0, 0.3, 1.6), target=(0.0, 0.0, 0.0), fov_y=45.0),
        DirectionalLight(
            direction=(np.sin(a), -np.cos(a), 0.0), irradiance=(1.0, 1.0, 1.0), extent=0.6
        ),
        name="sphere",
    )
