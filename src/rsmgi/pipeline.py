"""The renderer: a frame is the list of stages the factory (passes/factory.py) built for
one BuildConfig, run in order on a table of named resources; for the default config

    rsm -> gbuffer -> vpls -> indirect -> nearfield -> filter -> compose

(`rsmgi graph` draws the plan of any config). `Renderer` owns the stages' GPU objects;
call `render_frame(scene)` as often as you like with new FrameParams, none of which
compiles or allocates anything. Nothing is precomputed: every frame reads the scene's
camera, lights and mesh transforms anew, and no stage reads GPU data back.
"""

from __future__ import annotations

from dataclasses import asdict, replace

import moderngl
import numpy as np

from .errors import InputError
from .gpu import PassTimer, max_image_size
from .gpu.allocation import check_gl, guard
from .gpu.resources import release_all
from .lights import LightsSetup
from .passes.factory import (
    CATALOGUE,
    VIEW_ALIASES,
    available_views,
    build,
    light_kinds,
    plan,
    resolve,
)
from .passes.geometry import SceneGeometry
from .passes.present import PresentPass
from .passes.setup import CameraSetup
from .passes.stage import FrameState, Output, Stage, independent, run_interleaved
from .scene import Scene
from .settings import BuildConfig, FrameParams, RenderSettings

# Which settings ask for a stage's GPU memory, to name them when an allocation fails.
ALLOCATION_FLAGS = {"rsm": "--rsm-size", "vpls": "--vpls", "ism": "--ism-size/--ism-points"}


class Renderer:
    """The stages for one BuildConfig (frozen: build a new renderer to change it) and the
    current FrameParams (`renderer.params = ...`, or per call of render_frame). Release
    the GPU objects with `release()` or by using the renderer as a context manager; the
    context itself belongs to the caller. `scene`, where given, settles `--glossy auto`
    (off for a scene without glTF materials: no glossy stage; any scene renders either way).
    """

    def __init__(
        self,
        ctx: moderngl.Context,
        config: BuildConfig | RenderSettings,
        params: FrameParams | None = None,
        scene: Scene | None = None,
    ) -> None:
        if isinstance(config, RenderSettings):
            params = params or config.params
            config = config.config
        if not isinstance(config, BuildConfig):
            raise InputError(f"config: expected BuildConfig, not {type(config).__name__}")
        if params is not None and not isinstance(params, FrameParams):
            raise InputError(f"params: expected FrameParams, not {type(params).__name__}")
        limit = max_image_size(ctx)
        for name, v in (
            ("width", config.width),
            ("height", config.height),
            ("rsm-size", config.rsm_size),
        ):
            if v > limit:
                raise InputError(f"--{name}: {v} is above this GL's limit of {limit}")
        self.ctx = ctx
        plan(config)  # bad input is refused before any GL work (auto plans as full)
        make_current(ctx)
        config = resolve(ctx, config, scene)  # "auto" choices, by measurement on this GPU
        self.config = config
        self.params = params or FrameParams()
        self.frame: FrameState | None = None
        self._checked_frame = False
        self.specs, self.view_specs = plan(config)
        self.kinds = light_kinds(config)
        make_current(ctx)
        pending = ctx.error
        if pending != "GL_NO_ERROR":
            raise RuntimeError(f"a GL error ({pending}) was pending before the renderer was built")
        self.stages: list[Stage] = []
        self.view_stages: dict[str, Stage] = {}
        try:
            self._build(ctx)
        except BaseException:
            self.release()
            raise

    def _build(self, ctx: moderngl.Context) -> None:
        c = self.config
        self.timer = PassTimer(ctx)
        self.geometry = SceneGeometry(ctx)
        sizes = {
            "--rsm-size": c.rsm_size,
            "--vpls": c.vpls,
            "--ism-size/--ism-points": f"{c.ism_size}/{c.ism_points}",
        }
        for spec in [*self.specs, *self.view_specs]:
            flag = ALLOCATION_FLAGS.get(spec.name, "--width/--height")
            with guard(ctx, flag, sizes.get(flag, f"{c.width}x{c.height}")):
                stage = build(ctx, [spec])[0]
            if spec in self.view_specs:
                self.view_stages[next(iter(spec.outputs.values())).name] = stage
            else:
                self.stages.append(stage)
        with guard(ctx, "--width/--height", f"{c.width}x{c.height}"):
            self.present = PresentPass(ctx, c.width, c.height)

    @property
    def settings(self) -> RenderSettings:
        """The config and the current params as one read-only RenderSettings."""
        return RenderSettings(**asdict(self.config), **asdict(self.params))

    def release(self) -> None:
        """Release every GPU object of this renderer (safe to call twice)."""
        make_current(self.ctx)
        # moderngl rebinds the last-used framebuffer after creating one: don't leave it ours.
        self.ctx.detect_framebuffer(0).use()
        if getattr(self, "timer", None) is not None:
            self.timer.give_back()  # its queries, for the context's next renderer
        owned = [getattr(self, n, None) for n in ("stages", "view_stages", "geometry", "present")]
        release_all(owned)  # the stages and their caches
        self.stages, self.view_stages = [], {}
        self.geometry = self.present = self.frame = None

    def __enter__(self) -> Renderer:
        return self

    def __exit__(self, *exc) -> None:
        self.release()

    # ---- the frame ------------------------------------------------------------------------
    def render_frame(
        self, scene: Scene, params: FrameParams | None = None, **changes
    ) -> FrameState:
        """Render one frame of `scene` with `params` (default: the current ones), changed by
        any keyword FrameParams field (`seed=3`). The params become the current ones."""
        if not isinstance(scene, Scene):
            raise InputError(f"scene: expected a Scene, not {type(scene).__name__}")
        if not self.stages:
            raise RuntimeError("this renderer was released; build a new one")
        if params is not None and not isinstance(params, FrameParams):
            raise InputError(f"params: expected FrameParams, not {type(params).__name__}")
        params = params or self.params
        if changes:
            params = replace(params, **changes)  # checks the new values
        self.params = params
        self.frame = None  # let the last frame's scene go: its meshes' GPU copies with it
        make_current(self.ctx)
        sphere = scene.validate()  # and the bounding sphere, once: it moves every vertex
        c = self.config
        f = FrameState(params, sphere)
        f.resources.update(
            scene=scene,
            geometry=self.geometry,
            camera=CameraSetup.from_scene(scene, c.width, c.height, sphere),
            lights=LightsSetup.from_scene(scene, c.rsm_size, sphere, self.kinds),
            params=params,
        )
        self._run_stages(f)
        self.frame = f
        if not self._checked_frame:  # once: glGetError may stall the pipeline
            self._checked_frame = True
            check_gl(self.ctx, "--width/--height/--rsm-size", "the first frame")
        return f

    def _run_stages(self, f: FrameState) -> None:
        """The stages in order, but two neighbours whose chains of dispatches are
        independent (Stage.steps: the RSM's and the G-buffer's through the compute
        rasterizer) run link by link together, timed as one ("rsm+gbuffer")."""
        stages, i = self.stages, 0
        while i < len(stages):
            stage = stages[i]
            after = stages[i + 1] if i + 1 < len(stages) else None
            if after is not None and independent(stage, after):
                with self.timer.section(f"{stage.name}+{after.name}"):
                    run_interleaved(self.ctx, stage.steps(f), after.steps(f))
                i += 2
                continue
            with self.timer.section(stage.name):
                stage.execute(f)
            i += 1

    # ---- reading results (after the frame) ----------------------------------------------------
    def views(self) -> dict[str, Output]:
        """Every view this renderer can show: each texture a stage makes, and the view
        stages' (the vpls overlay)."""
        names = available_views(self.specs, self.view_specs)
        return {n: CATALOGUE[VIEW_ALIASES.get(n, n)] for n in names}

    def view_texture(self, view: str = "combined") -> tuple[moderngl.Texture, Output]:
        """The texture behind a view, and how to show it: this frame's. A view stage's
        texture (`combined`, `direct`, `indirect`, ...) is made when first read in a frame
        and holds that frame's until read again in a later one."""
        f = self._need_frame()
        available = self.views()
        if view not in available:
            raise InputError(
                f"--view: '{view}' is not available from this renderer; "
                f"choose one of {', '.join(available)}"
            )
        name = VIEW_ALIASES.get(view, view)
        self._make_view(name, f)
        return f[name], CATALOGUE[name]

    def _make_view(self, name: str, f: FrameState) -> None:
        """Run the view stage that makes `name` if this frame has not, after the view
        stages that make its inputs (the vpls overlay reads the `combined` view)."""
        stage = self.view_stages.get(name)
        if stage is None or name in f:
            return
        for resource in stage.spec.inputs.values():
            self._make_view(resource, f)
        stage.execute(f)

    def read(self, view: str = "combined") -> np.ndarray:
        """Linear float32 (H, W, 3), top row first: radiance, or the view's raw values."""
        make_current(self.ctx)
        tex, out = self.view_texture(view)
        if tex.size != (self.config.width, self.config.height):
            tex = self.present.resample(tex)
        image, unit = read_texture(tex), out.unit(self.frame)  # 1 but for power-scaled ones
        return image if unit == 1.0 else image * np.float32(unit)

    def display_texture(self, view: str = "combined") -> moderngl.Texture:
        """The view as shown: RGBA8 sRGB after exposure and tone mapping, on the GPU."""
        if view == "combined":
            return self._need_frame()["display"]  # made by compose
        tex, out = self.view_texture(view)
        return self.present.to_display(tex, out.mode, out.scale(self.frame) * out.unit(self.frame))

    def read_display(self, view: str = "combined") -> np.ndarray:
        """8-bit sRGB (H, W, 3) after exposure and tone mapping."""
        make_current(self.ctx)
        return read_texture(self.display_texture(view))

    def stage(self, name: str) -> Stage:
        """The stage called `name` (a test can run it on injected inputs)."""
        for stage in [*self.stages, *self.view_stages.values()]:
            if stage.name == name:
                return stage
        raise KeyError(f"no stage {name!r}; stages: {', '.join(s.name for s in self.stages)}")

    def _need_frame(self) -> FrameState:
        if self.frame is None:
            raise RuntimeError("render_frame() has not run yet")
        return self.frame


def make_current(ctx: moderngl.Context) -> None:
    """Make `ctx` the thread's current context and leave it so: with several contexts (a
    caller's and one the CLI made and released), GL calls must not go to another one."""
    ctx.__enter__()


def read_texture(tex: moderngl.Texture, channels: int = 3) -> np.ndarray:
    """The texture's first `channels` channels (float32, or uint8 for 8-bit), top row first."""
    # Compute passes wrote with imageStore: make those writes visible to glGetTexImage.
    tex.ctx.memory_barrier(moderngl.TEXTURE_UPDATE_BARRIER_BIT)
    dtype = {"f4": np.float32, "f2": np.float16, "f1": np.uint8}[tex.dtype]
    w, h = tex.size
    a = np.frombuffer(tex.read(), dtype).reshape(h, w, tex.components)
    a = np.flipud(a[:, :, :channels])
    return np.ascontiguousarray(a if dtype == np.uint8 else a.astype(np.float32))
