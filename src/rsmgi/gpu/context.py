"""The one place OpenGL contexts are made: headless EGL, OpenGL 4.3 or newer."""

from __future__ import annotations

import moderngl

from ..errors import ContextError

REQUIRED_GL = 430
INSTALL_HINT = (
    "install EGL and Mesa's GL driver (Debian/Ubuntu: apt-get install libegl1 libgl1-mesa-dri "
    "libegl-mesa0) or an NVIDIA driver with EGL"
)


def create_context(gpu: int | None = None) -> moderngl.Context:
    """A standalone EGL context; `gpu` picks the EGL device (0, 1, ...)."""
    kwargs = {"backend": "egl", "require": REQUIRED_GL}
    if gpu is not None:
        if gpu < 0:
            raise ContextError(f"--gpu: {gpu} must be an EGL device index >= 0")
        kwargs["device_index"] = gpu
    try:
        ctx = moderngl.create_standalone_context(**kwargs)
    except Exception as exc:  # glcontext raises bare Exceptions with terse messages
        reason = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        if "device index" in reason:
            raise ContextError(f"--gpu: {reason}; pick an index below that count") from None
        raise ContextError(f"no OpenGL 4.3 context over EGL ({reason}); {INSTALL_HINT}") from None
    if ctx.version_code < REQUIRED_GL:
        version = ctx.info.get("GL_VERSION", "?")
        ctx.release()
        raise ContextError(f"OpenGL {version} is too old: rsmgi needs 4.3 (compute shaders)")
    return ctx


def gpu_devices(limit: int = 16) -> list[int]:
    """The EGL device indices that open a hardware (not software-rendered) GL 4.3 context."""
    found = []
    for index in range(limit):
        try:
            ctx = create_context(index)
        except ContextError:
            break  # no device of that index, nor any above it
        if not is_software(ctx):
            found.append(index)
        ctx.release()
    return found


EGL_DRM_DEVICE_FILE_EXT = 0x3233


def egl_pci_bus_ids() -> list[str | None]:
    """The PCI bus id ("0000:3b:00.0") of each EGL device, in glcontext's device_index
    order (eglQueryDevicesEXT's), from the DRM device file that EGL_EXT_device_drm names;
    None for a device without one (llvmpipe). Empty where EGL lacks the extension."""
    import ctypes
    import os

    try:
        egl = ctypes.CDLL("libEGL.so.1")
        get = egl.eglGetProcAddress
        get.restype, get.argtypes = ctypes.c_void_p, [ctypes.c_char_p]
        query_devices = ctypes.CFUNCTYPE(
            ctypes.c_uint, ctypes.c_int, ctypes.POINTER(ctypes.c_void_p),
            ctypes.POINTER(ctypes.c_int),
        )(get(b"eglQueryDevicesEXT"))  # fmt: skip
        query_string = ctypes.CFUNCTYPE(ctypes.c_char_p, ctypes.c_void_p, ctypes.c_int)(
            get(b"eglQueryDeviceStringEXT")
        )
    except (OSError, TypeError, AttributeError):
        return []
    count = ctypes.c_int(0)
    devices = (ctypes.c_void_p * 32)()
    if not query_devices(32, devices, ctypes.byref(count)):
        return []
    ids: list[str | None] = []
    for device in devices[: count.value]:
        drm = query_string(device, EGL_DRM_DEVICE_FILE_EXT)
        if not drm:
            ids.append(None)
            continue
        sysfs = f"/sys/class/drm/{os.path.basename(drm.decode())}/device"
        ids.append(
            os.path.basename(os.path.realpath(sysfs)).lower() if os.path.exists(sysfs) else None
        )
    return ids


def egl_device_of_pci(bus_id: str) -> int:
    """The EGL device index of the GPU at PCI `bus_id` (nvidia-smi's "00000000:3B:00.0" or
    sysfs's "0000:3b:00.0")."""
    want = bus_id.lower().split(":", 1)[-1]  # domain widths differ: compare bus:dev.fn
    for index, found in enumerate(egl_pci_bus_ids()):
        if found is not None and found.split(":", 1)[-1] == want:
            return index
    raise ContextError(f"no EGL device is the GPU at PCI {bus_id}")


def is_software(ctx: moderngl.Context) -> bool:
    """llvmpipe and friends: GL timer queries there are not meaningful."""
    r = ctx.info.get("GL_RENDERER", "").lower()
    return any(s in r for s in ("llvmpipe", "softpipe", "swrast", "lavapipe"))


LIMITS = (
    "GL_MAX_TEXTURE_SIZE",
    "GL_MAX_VIEWPORT_DIMS",
    "GL_MAX_FRAMEBUFFER_WIDTH",
    "GL_MAX_FRAMEBUFFER_HEIGHT",
    "GL_MAX_COMPUTE_WORK_GROUP_INVOCATIONS",
    "GL_MAX_COMPUTE_WORK_GROUP_SIZE",
    "GL_MAX_SHADER_STORAGE_BLOCK_SIZE",
    "GL_MAX_VERTEX_SHADER_STORAGE_BLOCKS",
    "GL_MAX_GEOMETRY_OUTPUT_VERTICES",
    "GL_MAX_COLOR_ATTACHMENTS",
)


def describe(ctx: moderngl.Context) -> dict[str, object]:
    info = {
        "renderer": ctx.info.get("GL_RENDERER"),
        "vendor": ctx.info.get("GL_VENDOR"),
        "version": ctx.info.get("GL_VERSION"),
        "moderngl": moderngl.__version__,
    }
    info.update({k: ctx.info.get(k) for k in LIMITS})
    return info


def max_image_size(ctx: moderngl.Context) -> int:
    vp = ctx.info.get("GL_MAX_VIEWPORT_DIMS", (16384, 16384))
    return int(min(ctx.info.get("GL_MAX_TEXTURE_SIZE", 16384), *vp))
