"""The viewer's window and its GL context (glfw through moderngl-window): with the EGL
contexts of gpu/context.py, the only place rsmgi makes a context."""

from __future__ import annotations

import os

from ..errors import InputError
from .context import REQUIRED_GL

NO_DISPLAY = (
    "view: no display to open a window on (DISPLAY and WAYLAND_DISPLAY are unset); "
    "render headless with `rsmgi render` or `rsmgi sequence`, or run the viewer under "
    "`xvfb-run -a`"
)
MISSING = (
    "view: needs moderngl-window, glfw and imgui-bundle: pip install 'rsmgi[view]' "
    "(`make demo` installs them)"
)


def has_display() -> bool:
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def open_window(size: tuple[int, int], title: str, vsync: bool = False):
    """A resizable glfw window with an OpenGL 4.3 core context (a moderngl-window Window;
    its `ctx` is the moderngl context)."""
    if not has_display():
        raise InputError(NO_DISPLAY)
    try:
        from moderngl_window.context.glfw import Window
    except ImportError:
        raise InputError(MISSING) from None
    major, minor = divmod(REQUIRED_GL, 100)
    try:
        wnd = Window(
            size=size,
            title=title,
            gl_version=(major, minor // 10),
            vsync=vsync,
            resizable=True,
            visible=True,
        )
    except Exception as exc:  # glfw raises bare exceptions naming the failed call
        reason = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise InputError(
            f"view: could not open an OpenGL {major}.{minor // 10} window ({reason}); "
            "render headless with `rsmgi render` instead"
        ) from None
    if wnd.ctx.version_code < REQUIRED_GL:
        version = wnd.ctx.info.get("GL_VERSION", "?")
        wnd.destroy()
        raise InputError(f"view: OpenGL {version} is too old: rsmgi needs 4.3")
    return wnd


class WindowSurface:
    """What the viewer draws into and reads input from: a glfw window."""

    offscreen = False

    def __init__(self, size: tuple[int, int], title: str) -> None:
        self.wnd = open_window(size, title)
        self.ctx = self.wnd.ctx

    @property
    def size(self) -> tuple[int, int]:
        return tuple(self.wnd.buffer_size)

    def target(self):
        return self.ctx.screen

    def modifiers(self):
        return self.wnd.modifiers

    def key_name(self, code) -> str | None:
        """moderngl-window's name of a key code (F, SPACE, F5, ...)."""
        keys = self.wnd.keys
        for name in dir(keys):
            if name.isupper() and not name.startswith("ACTION") and getattr(keys, name) == code:
                return name
        return None

    def button_name(self, code) -> str:
        m = self.wnd.mouse
        return {m.left: "left", m.right: "right", m.middle: "middle"}.get(code, "left")

    def is_closing(self) -> bool:
        return self.wnd.is_closing

    def set_title(self, title: str) -> None:
        self.wnd.title = title

    def swap(self) -> None:
        self.wnd.swap_buffers()  # polls the window's events too

    def close(self) -> None:
        self.wnd.close()

    def destroy(self) -> None:
        self.wnd.destroy()


class OffscreenSurface:
    """The same for a framebuffer of an EGL context: scripted sessions without a display
    (the GPU machine's timings of the viewer)."""

    offscreen = True

    def __init__(self, size: tuple[int, int], gpu: int | None = None) -> None:
        from .context import create_context

        self.ctx = create_context(gpu)
        self.size = size
        self._color = self.ctx.renderbuffer(size, 4)
        self._fbo = self.ctx.framebuffer([self._color])
        self._shown: object | None = None
        self._closing = False

    def target(self):
        return self._shown or self._fbo

    def show(self, fbo) -> None:
        """Make `fbo`, a framebuffer of the window's size on an image the viewer remakes
        every frame, the window until the next call (None: the surface's own). A window of
        a display needs a copy into its framebuffer; this one is ours, so nothing is copied.
        On the H100 the copy of a 1080p RGBA8 image cost 0.17 ms (raster output)."""
        self._shown = fbo

    def modifiers(self):
        return None

    def is_closing(self) -> bool:
        return self._closing

    def set_title(self, title: str) -> None:
        pass

    def swap(self) -> None:
        pass

    def close(self) -> None:
        self._closing = True

    def destroy(self) -> None:
        self._fbo.release()
        self._color.release()
        self.ctx.release()
