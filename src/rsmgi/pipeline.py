"""The frame, read top to bottom as its list of passes.

    RSM -> G-buffer -> direct -> VPLs -> [downsample] -> indirect -> [filter]
        -> [upsample] -> compose (+ tone map)

indirect is one of: tiled or interleaved compute gather (passes/gather.py), or splatted
light volumes (passes/splat.py).

`Renderer` owns the GPU resources for one image size and one set of settings; call
`render_frame(scene)` as often as you like. Nothing is precomputed: every frame reads the
scene's camera, light and mesh transforms anew, and no pass reads GPU data back.
"""

from __future__ import annotations

from contextlib import contextmanager
from dataclasses import dataclass, replace

import moderngl
import numpy as np

from .errors import InputError
from .gpu import PassTimer, max_image_size
from .gpu.resources import release_all
from .passes.compose import Composed, ComposePass
from .passes.defines import PRESENT_COLOR, PRESENT_GRAY, PRESENT_NORMAL, PRESENT_RADIANCE
from .passes.direct import DirectPass
from .passes.gather import GatherPass, InterleaveFilterPass
from .passes.gbuffer import GBuffer, GBufferPass
from .passes.geometry import SceneGeometry
from .passes.ism import IsmAtlas, IsmPass
from .passes.present import PresentPass
from .passes.resample import DownsamplePass, UpsamplePass
from .passes.rsm import RsmOutputs, RsmPass
from .passes.setup import CameraSetup, LightSetup
from .passes.splat import MODES as SPLAT_MODES
from .passes.splat import SplatPass
from .passes.vpl import VplBuffer, VplSamplePass
from .passes.vpl_view import VplViewPass
from .scene import Scene
from .settings import RenderSettings


@dataclass
class Frame:
    """Every named output of one frame (GPU textures and buffers)."""

    rsm: RsmOutputs
    gbuffer: GBuffer
    direct: moderngl.Texture
    vpls: VplBuffer | None
    indirect_irradiance: moderngl.Texture
    composed: Composed
    vpl_view: moderngl.Texture | None
    ism: IsmAtlas | None
    light: LightSetup
    camera: CameraSetup


class Renderer:
    """The GPU resources for one set of `RenderSettings` (frozen: build a new renderer to
    change one). Release them with `release()` or by using the renderer as a context
    manager; the context itself belongs to the caller."""

    def __init__(self, ctx: moderngl.Context, settings: RenderSettings) -> None:
        if not isinstance(settings, RenderSettings):
            raise InputError(f"settings: expected RenderSettings, not {type(settings).__name__}")
        settings.validate()
        limit = max_image_size(ctx)
        for name, v in (
            ("width", settings.width),
            ("height", settings.height),
            ("rsm-size", settings.rsm_size),
        ):
            if v > limit:
                raise InputError(f"--{name}: {v} is above this GL's limit of {limit}")
        self.ctx = ctx
        self.settings = settings
        self.frame: Frame | None = None
        self._ism_scale = 1.0
        self._checked_frame = False
        make_current(ctx)
        pending = ctx.error
        if pending != "GL_NO_ERROR":
            raise RuntimeError(f"a GL error ({pending}) was pending before the renderer was built")
        try:
            self._build(ctx, settings)
        except BaseException:
            self.release()
            raise

    def _build(self, ctx: moderngl.Context, s: RenderSettings) -> None:
        w, h = s.width, s.height
        size = ("--width/--height", f"{w}x{h}")
        self.timer = PassTimer(ctx)
        self.geometry = SceneGeometry(ctx)
        with _allocating(ctx, "--rsm-size", s.rsm_size):
            self.rsm = RsmPass(ctx, s.rsm_size)
        with _allocating(ctx, *size):
            self.gbuffer = GBufferPass(ctx, w, h)
            self.direct = DirectPass(ctx, w, h)
        k = s.interleave if s.indirect == "interleaved" else 1
        with _allocating(ctx, "--vpls", s.vpls):
            self.vpls = VplSamplePass(ctx, s.vpls, s.vpl_sampling, k, s.rsm_size)
        half = s.indirect_scale < 1
        ism = s.visibility == "ism"
        with _allocating(ctx, "--ism-size/--ism-points", f"{s.ism_size}/{s.ism_points}"):
            self.ism = (
                IsmPass(ctx, s.vpls, s.ism_points, s.ism_size, s.seed, s.ism_splat) if ism else None
            )
        with _allocating(ctx, *size):
            self.downsample = DownsamplePass(ctx, w, h) if half else None
            self.upsample = UpsamplePass(ctx, w, h) if half else None
            iw, ih = ((w + 1) // 2, (h + 1) // 2) if half else (w, h)
            depth = self.downsample.out.depth if half else self.gbuffer.out.depth
            if s.indirect in SPLAT_MODES:
                self.indirect = SplatPass(ctx, iw, ih, depth, s.indirect, ism=ism)
            else:
                self.indirect = GatherPass(ctx, iw, ih, s.indirect, s.interleave, ism=ism)
            interleaved = s.indirect == "interleaved" and s.interleave > 1
            self.filter = InterleaveFilterPass(ctx, iw, ih, s.interleave) if interleaved else None
            final = (self.upsample or self.filter or self.indirect).irradiance
            self._no_gi = ctx.framebuffer([final])
            self.compose = ComposePass(ctx, w, h)
            self.vpl_view = VplViewPass(ctx, w, h, self.gbuffer.out) if s.view == "vpls" else None
            self.present = PresentPass(ctx, w, h)

    def release(self) -> None:
        """Release every GPU object of this renderer (safe to call twice)."""
        make_current(self.ctx)
        passes = {k: v for k, v in vars(self).items() if k not in ("ctx", "settings")}
        # moderngl rebinds the last-used framebuffer after creating one: don't leave it ours.
        self.ctx.detect_framebuffer(0).use()
        release_all(passes)  # the passes, their caches and the timer's queries
        for name, value in passes.items():
            if not isinstance(value, bool | int | float):
                setattr(self, name, None)

    def __enter__(self) -> Renderer:
        return self

    def __exit__(self, *exc) -> None:
        self.release()

    # ---- the frame ------------------------------------------------------------------------
    def render_frame(self, scene: Scene, *, seed: int | None = None) -> Frame:
        """Render one frame of `scene`. `seed` overrides settings.seed for this frame (the
        jitter and importance samplers draw new VPLs for each seed)."""
        if not isinstance(scene, Scene):
            raise InputError(f"scene: expected a Scene, not {type(scene).__name__}")
        if getattr(self, "rsm", None) is None:
            raise RuntimeError("this renderer was released; build a new one")
        make_current(self.ctx)
        s, t = self.settings, self.timer
        if seed is not None:
            s = replace(s, seed=seed)  # validates the seed
        scene.validate()
        sphere = centre, radius = scene.bounding_sphere()  # once: it moves every vertex
        light = LightSetup.from_scene(scene, s.rsm_size, sphere)
        camera = CameraSetup.from_scene(scene, s.width, s.height, sphere)
        self._ism_scale = 1.0 / (2.0 * radius)
        clamp = s.clamp_distance or 0.02 * radius
        with t.section("rsm"):
            rsm = self.rsm.execute(self.geometry, scene, light)
        with t.section("gbuffer"):
            gbuf = self.gbuffer.execute(self.geometry, scene, camera)
        with t.section("direct"):
            direct = self.direct.execute(gbuf, rsm, light)
        vpls = None
        if s.gi or self.vpl_view or self.ism:
            with t.section("vpls"):
                e_cut = self.cut_irradiance(light, radius)
                vpls = self.vpls.execute(rsm, e_cut, s.radius_scale, s.seed)
        atlas = None
        if self.ism and vpls is not None:
            with t.section("ism"):
                atlas = self.ism.execute(scene, vpls)
        if s.gi:
            target = gbuf
            if self.downsample:
                with t.section("downsample"):
                    target = self.downsample.execute(gbuf)
            with t.section("indirect"):
                indirect = self.indirect.execute(target, vpls, camera, clamp, centre, atlas)
            if self.filter:
                with t.section("filter"):
                    indirect = self.filter.execute(indirect, target, camera)
            if self.upsample:
                with t.section("upsample"):
                    indirect = self.upsample.execute(indirect, target, gbuf, camera)
        else:
            self._no_gi.clear(0.0, 0.0, 0.0, 0.0)  # --no-gi: exactly zero
            indirect = self._no_gi.color_attachments[0]
        with t.section("compose"):
            composed = self.compose.execute(
                direct, indirect, gbuf.albedo, s.gi_intensity, s.exposure
            )
        overlay = None
        if self.vpl_view:
            with t.section("vpl_view"):
                overlay = self.vpl_view.execute(composed.combined, vpls, camera, s.exposure)
        self.frame = Frame(
            rsm, gbuf, direct, vpls, indirect, composed, overlay, atlas, light, camera
        )
        if not self._checked_frame:  # once: glGetError may stall the pipeline
            self._checked_frame = True
            _check_gl(self.ctx, "--width/--height/--rsm-size", "the first frame")
        return self.frame

    def cut_irradiance(self, light: LightSetup, scene_radius: float) -> float:
        """E_cut (W/m²) = T · E_ref / N with E_ref = Y(Φ_light) / (π R²), the irradiance of
        the light's whole power spread over a disc of the scene's radius: the N volumes
        together cut at most T·E_ref at any point (docs/technique.md)."""
        s = self.settings
        e_ref = light.emitted_luminance() / (np.pi * scene_radius**2)
        return s.splat_threshold * e_ref / s.vpls

    # ---- reading results (after the frame) ----------------------------------------------------
    def view_texture(self, view: str | None = None) -> tuple[moderngl.Texture, int, float]:
        """The texture behind a view, its display mode and display scale."""
        f, s = self._need_frame(), self.settings
        view = view or s.view
        table = {
            "combined": (f.composed.combined, PRESENT_RADIANCE, s.exposure),
            "direct": (f.direct, PRESENT_RADIANCE, s.exposure),
            "indirect": (f.composed.indirect, PRESENT_RADIANCE, s.exposure),
            "albedo": (f.gbuffer.albedo, PRESENT_COLOR, 1.0),
            "normal": (f.gbuffer.normal, PRESENT_NORMAL, 1.0),
            "rsm-flux": (f.rsm.flux, PRESENT_COLOR, f.light.flux_display_scale()),
            "rsm-normal": (f.rsm.normal, PRESENT_NORMAL, 1.0),
            "vpls": (f.vpl_view, PRESENT_RADIANCE, s.exposure),
            # Distances from each VPL, scaled by the scene's diameter; blue = nothing seen.
            "ism": (f.ism.texture if f.ism else None, PRESENT_GRAY, self._ism_scale),
        }
        if view not in table or table[view][0] is None:
            raise InputError(f"--view: '{view}' is not available from this renderer")
        return table[view]

    def read(self, view: str | None = None) -> np.ndarray:
        """Linear float32 (H, W, 3), top row first: radiance, or the view's raw values."""
        make_current(self.ctx)
        tex, _, _ = self.view_texture(view)
        if tex.size != (self.settings.width, self.settings.height):
            tex = self.present.resample(tex)
        return read_texture(tex)

    def read_display(self, view: str | None = None) -> np.ndarray:
        """8-bit sRGB (H, W, 3) after exposure and tone mapping."""
        make_current(self.ctx)
        if (view or self.settings.view) == "combined":
            return read_texture(self._need_frame().composed.display)  # made by compose
        tex, mode, scale = self.view_texture(view)
        return read_texture(self.present.to_display(tex, mode, scale))

    def _need_frame(self) -> Frame:
        if self.frame is None:
            raise RuntimeError("render_frame() has not run yet")
        return self.frame


def make_current(ctx: moderngl.Context) -> None:
    """Make `ctx` the thread's current context and leave it so: with several contexts (a
    caller's and one the CLI made and released), GL calls must not go to another one."""
    ctx.__enter__()


@contextmanager
def _allocating(ctx: moderngl.Context, flag: str, value: object):
    """GPU allocation failures (moderngl errors, GL_OUT_OF_MEMORY) as bad input naming the
    setting that asked for too much."""
    try:
        yield
    except moderngl.Error as exc:
        reason = str(exc).strip().splitlines()[0]
        _drain_errors(ctx)  # leave the caller's context clean
        raise InputError(
            f"{flag}: {value} needs more than this GPU could allocate ({reason}); use less"
        ) from None
    _check_gl(ctx, flag, value)


def _drain_errors(ctx: moderngl.Context) -> None:
    for _ in range(16):  # GL keeps one flag per error kind; each read clears one
        if ctx.error == "GL_NO_ERROR":
            return


def _check_gl(ctx: moderngl.Context, flag: str, value: object) -> None:
    error = ctx.error
    if error != "GL_NO_ERROR":
        _drain_errors(ctx)
        raise InputError(f"{flag}: {value} failed on this GPU ({error}); use smaller sizes")


def read_texture(tex: moderngl.Texture) -> np.ndarray:
    # Compute passes wrote with imageStore: make those writes visible to glGetTexImage.
    tex.ctx.memory_barrier(moderngl.TEXTURE_UPDATE_BARRIER_BIT)
    dtype = {"f4": np.float32, "f2": np.float16, "f1": np.uint8}[tex.dtype]
    w, h = tex.size
    a = np.frombuffer(tex.read(), dtype).reshape(h, w, tex.components)
    a = np.flipud(a[:, :, :3])
    return np.ascontiguousarray(a if dtype == np.uint8 else a.astype(np.float32))
