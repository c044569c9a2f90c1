"""The viewer's ImGui panel (imgui-bundle, drawn by moderngl-window's ModernGL renderer).
Every widget changes the viewer through `viewer.set(name, value)`, the one setter that
scripts call too; the panel itself keeps no settings."""

from __future__ import annotations

import numpy as np

from ..passes.factory import unused_settings
from ..settings import (
    COMPACTS,
    GBUFFERS,
    GLOSSIES,
    INDIRECT_MODES,
    INDIRECT_SCALES,
    ISM_EXACT_TESTS,
    ISM_QUALITIES,
    ISM_SIZES,
    ISM_SPLATS,
    NEAR_FIELDS,
    POINT_RSMS,
    RASTERS,
    VISIBILITIES,
    VPL_SAMPLERS,
)
from . import edits

# Keys that the panel's fields and sliders take (moderngl-window's name -> ImGui's Key).
PANEL_KEYS = {
    "BACKSPACE": "backspace", "DELETE": "delete", "ENTER": "enter", "ESCAPE": "escape",
    "TAB": "tab", "LEFT": "left_arrow", "RIGHT": "right_arrow", "UP": "up_arrow",
    "DOWN": "down_arrow", "HOME": "home", "END": "end",
}  # fmt: skip

WIDTH = 340
VPL_COUNTS = (64, 256, 1024, 4096, 16384)
RSM_SIZES = (128, 256, 512, 1024, 2048)
ISM_POINTS = (16384, 65536, 262144, 1048576)
ISM_TRIANGLES = (0, 256, 1024, 4096, 16384)
BUTTON_INDEX = {"left": 0, "right": 1, "middle": 2}
GRAPH_S = 2.0  # seconds of per-pass GPU times in the graph
RED = (1.0, 0.45, 0.4, 1.0)


class Panel:
    def __init__(self, viewer) -> None:
        from imgui_bundle import imgui
        from moderngl_window.integrations.imgui_bundle import ModernGLRenderer

        self.imgui = imgui
        self.viewer = viewer
        self.context = imgui.create_context()
        imgui.get_io().set_ini_filename("")  # no imgui.ini next to the user's files
        self.renderer = ModernGLRenderer(ctx=viewer.ctx, display_size=viewer.size)
        self.rect = (0.0, 0.0, 0.0, 0.0)  # the panel's window last frame: x, y, w, h
        self.fit = 0.0  # the height its contents took last frame (0: not drawn yet)
        self.mouse = (-1.0, -1.0)  # the cursor, in window pixels

    # ---- input (window pixels) --------------------------------------------------------
    def _over(self) -> bool:
        (x, y), (rx, ry, rw, rh) = self.mouse, self.rect
        return self.viewer.options.panel and rx <= x < rx + rw and ry <= y < ry + rh

    def mouse_move(self, x: float, y: float) -> None:
        self.mouse = (float(x), float(y))  # ImGui's own io.mouse_pos moves only per frame
        self.imgui.get_io().add_mouse_pos_event(*self.mouse)

    def mouse_button(self, button: str, down: bool) -> bool:
        """Forward a press or release; True if the panel takes it (pressed over it)."""
        self.imgui.get_io().add_mouse_button_event(BUTTON_INDEX[button], down)
        return self._over()

    def mouse_wheel(self, dx: float, dy: float) -> bool:
        self.imgui.get_io().add_mouse_wheel_event(float(dx), float(dy))
        return self._over()

    def key(self, name: str, down: bool, mods: set[str]) -> None:
        """Keys that text fields and sliders need (editing, confirming, ctrl+click)."""
        key = self.imgui.Key
        io = self.imgui.get_io()
        for mod, k in (("ctrl", key.mod_ctrl), ("shift", key.mod_shift), ("alt", key.mod_alt)):
            io.add_key_event(k, mod in mods)
        if name in PANEL_KEYS:
            io.add_key_event(getattr(key, PANEL_KEYS[name]), down)

    def char(self, c: str) -> None:
        self.imgui.get_io().add_input_character(ord(c))

    def wants_keyboard(self) -> bool:
        return self.viewer.options.panel and self.imgui.get_io().want_text_input

    # ---- drawing ----------------------------------------------------------------------
    def draw(self, dt: float) -> None:
        imgui, v = self.imgui, self.viewer
        imgui.set_current_context(self.context)
        io = imgui.get_io()
        io.display_size = v.size
        io.delta_time = max(dt, 1e-4)
        imgui.new_frame()
        if v.options.panel:
            imgui.set_next_window_pos(imgui.ImVec2(8, 8), imgui.Cond_.first_use_ever.value)
            tallest = max(v.size[1] - 16, 1)
            imgui.set_next_window_size(
                imgui.ImVec2(WIDTH, tallest), imgui.Cond_.first_use_ever.value
            )
            # As tall as its contents were last frame, up to the window (then it scrolls);
            # its width is the user's to drag. The panel's pixels are drawn blended over
            # the image, and on data-centre GPUs raster output costs by the pixel.
            height = min(self.fit or tallest, tallest)
            imgui.set_next_window_size_constraints(
                imgui.ImVec2(0, height), imgui.ImVec2(float("inf"), height)
            )
            expanded, _ = imgui.begin("rsmgi")
            pos, size = imgui.get_window_pos(), imgui.get_window_size()
            self.rect = (pos.x, pos.y, size.x, size.y)
            self._contents()
            if expanded:  # the contents' height (from the window's top, scroll included)
                style = imgui.get_style()
                self.fit = imgui.get_cursor_pos().y + style.window_padding.y - style.item_spacing.y
            imgui.end()
        if v.options.panel:
            self._markers()
        imgui.render()
        self.renderer.render(imgui.get_draw_data())

    def _markers(self) -> None:
        """Spot and point lights as circles in the view (the selected one filled), spots
        with a line along their direction."""
        imgui, v = self.imgui, self.viewer
        draw = imgui.get_background_draw_list()
        for i, at, aim in v.light_markers():
            selected = i == v.selected_light
            colour = imgui.get_color_u32(imgui.ImVec4(1.0, 0.85, 0.2, 1.0 if selected else 0.7))
            centre = imgui.ImVec2(float(at[0]), float(at[1]))
            if aim is not None:
                draw.add_line(centre, imgui.ImVec2(float(aim[0]), float(aim[1])), colour, 2.0)
            if selected:
                draw.add_circle_filled(centre, 6.0, colour)
            else:
                draw.add_circle(centre, 6.0, colour, 0, 2.0)

    def _contents(self) -> None:
        imgui, v = self.imgui, self.viewer
        imgui.text(f"{v.label}   {v.fps:5.1f} fps   {v.frame_ms:6.2f} ms")
        for line in v.messages:
            imgui.text_wrapped(line)
        if v.shader_error:
            imgui.text_colored(imgui.ImVec4(*RED), "shader error (the last good shaders run):")
            imgui.text_wrapped(v.shader_error)
        if self._header("View", True):
            self._view()
        if self._header("GPU time per pass", True):
            self._timings()
        if v.sf is not None and v.sf.tracks and self._header("Animation", True):
            self._animation()
        if self._header("Camera"):
            self._camera()
        if self._header("Lights", True):
            self._lights()
        if self._header("Objects"):
            self._objects()
        if self._header("Per frame", True):
            self._frame_params()
        if self._header("Build (rebuilds the stages)"):
            self._build()

    def _header(self, label: str, open_first: bool = False) -> bool:
        """A collapsing section: open at first if `open_first`, every one open while the
        `panel_open` option is on (a script's way to draw every widget)."""
        imgui = self.imgui
        if self.viewer.options.panel_open:
            imgui.set_next_item_open(True)
        flags = imgui.TreeNodeFlags_.default_open.value if open_first else 0
        return imgui.collapsing_header(label, flags)

    def _combo(self, label: str, current, options) -> None:
        options = list(options)
        names = [str(o) for o in options]
        index = options.index(current) if current in options else 0
        changed, index = self.imgui.combo(label, index, names)
        if changed:
            self.viewer.set(label.split("##")[-1], options[index])

    def _check(self, label: str, name: str, value: bool) -> None:
        changed, value = self.imgui.checkbox(label, value)
        if changed:
            self.viewer.set(name, value)

    def _view(self) -> None:
        v = self.viewer
        self._combo("view", v.options.view, v.renderer.views())
        self._check("GI (G)", "gi", v.options.gi)
        self.imgui.same_line()
        self._check("split (X)", "split", v.options.split)
        self.imgui.same_line()
        self._check("VPLs (O)", "overlay", v.options.overlay)
        if self.imgui.button("screenshot (P)"):
            v.screenshot_now()
        self.imgui.same_line()
        if self.imgui.button("save view (ctrl+S)"):
            v.save_view()
        self.imgui.same_line()
        if self.imgui.button("reload shaders (F5)"):
            v.reload_shaders()

    def _animation(self) -> None:
        imgui, v = self.imgui, self.viewer
        if imgui.button("pause" if v.playing else "play"):
            v.set("playing", not v.playing)
        imgui.same_line()
        changed, t = imgui.slider_float("time", v.time, v.sf.start, v.sf.end, "%.2f s")
        if changed:
            v.set("time", t)
        self._check("animated camera", "animated_camera", v.options.animated_camera)

    def _camera(self) -> None:
        imgui, v = self.imgui, self.viewer
        self._check("fly mode (V)", "fly", v.options.fly)
        if imgui.button("frame (F)"):
            v.frame_scene()
        imgui.same_line()
        if imgui.button("reset (C)"):
            v.reset_camera()
        changed, fov = imgui.slider_float("fov", v.control.fov_y, 10.0, 120.0, "%.0f°")
        if changed:
            v.control.fov_y = fov
        e = v.control.eye
        imgui.text(f"eye {e[0]:.2f} {e[1]:.2f} {e[2]:.2f}")

    def _lights(self) -> None:
        imgui, v = self.imgui, self.viewer
        for i, light in enumerate(v.scene.lights):
            clicked, _ = imgui.selectable(
                f"{i}: {edits.light_kind(light)}##light{i}", i == v.selected_light
            )
            if clicked:
                v.set("light", i)
        for kind in edits.LIGHT_KINDS:
            if imgui.button(f"+ {kind}"):
                v.set("add_light", kind)
            imgui.same_line()
        if imgui.button("remove") and len(v.scene.lights) > 1:
            v.set("remove_light", True)
        light = v.light
        kind = edits.light_kind(light)
        colour, strength = edits.power(light)
        unit = "W/m²" if kind == "directional" else "W/sr"
        c1, colour = imgui.color_edit3("colour", list(colour))
        c2, strength = imgui.drag_float(
            f"strength ({unit})", strength, max(strength, 1e-3) * 0.01, 0.0, 1e6
        )
        if c1 or c2:
            v.edit_light(lambda lt: edits.set_power(lt, colour, strength))
        if kind == "spot":
            c1, beam = imgui.slider_float("beam", light.beam_width, 1.0, light.cutoff, "%.1f°")
            c2, cut = imgui.slider_float("cutoff", light.cutoff, 1.0, 80.0, "%.1f°")
            if c1 or c2:
                v.edit_light(lambda lt: _cone(lt, beam, cut))
        for name in ("position", "direction"):
            if hasattr(light, name):
                changed, value = imgui.drag_float3(name, list(getattr(light, name)), 0.01)
                if changed:
                    v.set(f"light.{name}", value)
        imgui.text_disabled("ctrl+left drag: move   ctrl+right drag: aim")

    def _objects(self) -> None:
        imgui, v = self.imgui, self.viewer
        for i, mesh in enumerate(v.scene.meshes):
            clicked, _ = imgui.selectable(f"{mesh.name}##mesh{i}", i == v.selected_object)
            if clicked:
                v.set("object", i)
        imgui.text_disabled("shift+click: pick   shift+drag: move")

    def _frame_params(self) -> None:
        imgui, v = self.imgui, self.viewer
        p = v.params
        changed, x = imgui.slider_float("exposure", p.exposure, 0.01, 100.0, "%.3f",
                                        imgui.SliderFlags_.logarithmic.value)  # fmt: skip
        if changed:
            v.set("exposure", x)
        changed, x = imgui.slider_float("gi_intensity", v.gi_intensity, 0.0, 4.0)
        if changed:
            v.set("gi_intensity", x)
        on = p.clamp_distance is not None
        changed, on = imgui.checkbox("global clamp", on)
        if changed:
            v.set("clamp_distance", 0.1 * v.radius if on else None)
        if p.clamp_distance is not None:
            log = imgui.SliderFlags_.logarithmic.value
            changed, x = imgui.slider_float(
                "clamp_distance", p.clamp_distance, 1e-4, v.radius, "%.4f m", log
            )
            if changed:
                v.set("clamp_distance", x)
        changed, x = imgui.input_int("seed", p.seed)
        if changed:
            v.set("seed", max(x, 0))
        if "splat_threshold" not in unused_settings(v.config):
            log = imgui.SliderFlags_.logarithmic.value
            changed, x = imgui.slider_float(
                "splat_threshold", p.splat_threshold, 1e-4, 1.0, "%.4f", log
            )
            if changed:
                v.set("splat_threshold", x)
            changed, x = imgui.slider_float("radius_scale", p.radius_scale, 0.1, 10.0)
            if changed:
                v.set("radius_scale", x)

    def _build(self) -> None:
        v = self.viewer
        c = v.config
        self._combo("gbuffer", c.gbuffer, GBUFFERS)
        self._combo("raster", c.raster, RASTERS)
        self._combo("indirect", c.indirect, INDIRECT_MODES)
        unused = unused_settings(c)
        # by the renderer's config, where --glossy auto is resolved by the scene
        resolved_unused = unused_settings(v.renderer.config)
        if "interleave" not in unused:
            self._combo("interleave", c.interleave, range(1, 9))
        if "compact" not in resolved_unused:
            self._combo("compact", c.compact, COMPACTS)
        self._combo("vpls", c.vpls, sorted({*VPL_COUNTS, c.vpls}))
        self._combo("vpl_sampling", c.vpl_sampling, VPL_SAMPLERS)
        self._combo("visibility", c.visibility, VISIBILITIES)
        self._combo("bounces", c.bounces, range(1, 5))
        self._combo("rsm_size", c.rsm_size, sorted({*RSM_SIZES, c.rsm_size}))
        if "ism_size" not in unused:
            self._combo("ism_quality", c.ism_quality, ISM_QUALITIES)
            self._combo("ism_size", c.ism_size, ISM_SIZES)
            self._combo("ism_points", c.ism_points, sorted({*ISM_POINTS, c.ism_points}))
            self._combo("ism_triangles", c.ism_triangles, sorted({*ISM_TRIANGLES, c.ism_triangles}))
            self._combo("ism_exact", c.ism_exact, ISM_EXACT_TESTS)
            self._combo("ism_splat", c.ism_splat, ISM_SPLATS)
        self._combo("point_rsm", c.point_rsm, POINT_RSMS)
        self._combo("near_field", c.near_field, NEAR_FIELDS)
        self._combo("indirect_scale", c.indirect_scale, INDIRECT_SCALES)
        self._combo("glossy", c.glossy, GLOSSIES)
        if "glossy_scale" not in resolved_unused:
            self._combo("glossy_scale", c.glossy_scale, INDIRECT_SCALES)
        if v.rebuild_ms is not None:
            self.imgui.text(f"last rebuild {v.rebuild_ms:.0f} ms")

    def _timings(self) -> None:
        imgui, v = self.imgui, self.viewer
        passes = v.pass_history()
        if not passes:
            imgui.text("(timings appear two frames late)")
            return
        imgui.text(f"{v.timer_method}, last {GRAPH_S:g} s")
        total = np.sum([a for a in passes.values()], axis=0).astype(np.float32)
        imgui.plot_lines("frame##total", total, graph_size=imgui.ImVec2(0, 40))
        for name, values in passes.items():
            imgui.plot_lines(
                f"{name} {values[-1]:6.3f} ms", values.astype(np.float32),
                graph_size=imgui.ImVec2(120, 18),
            )  # fmt: skip

    def release(self) -> None:
        self.renderer.shutdown()
        self.imgui.destroy_context(self.context)


def _cone(light, beam: float, cutoff: float) -> None:
    light.cutoff = cutoff
    light.beam_width = min(beam, cutoff)
