"""The one place OpenGL contexts are made: headless EGL, OpenGL 4.3 or newer."""

from __future__ import annotations

import os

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
EGL_CUDA_DEVICE_NV = 0x323A
EGL_DEVICE_UUID_EXT = 0x335C


class _Egl:
    """The EGL device-query entry points, through ctypes (glcontext exposes none)."""

    def __init__(self) -> None:
        import ctypes

        egl = ctypes.CDLL("libEGL.so.1")
        get = egl.eglGetProcAddress
        get.restype, get.argtypes = ctypes.c_void_p, [ctypes.c_char_p]
        vp, i = ctypes.c_void_p, ctypes.c_int

        def entry(name: bytes, *types):
            address = get(name)
            if not address:
                raise AttributeError(name.decode())
            return ctypes.CFUNCTYPE(*types)(address)

        self.query_devices = entry(b"eglQueryDevicesEXT", ctypes.c_uint, i,
                                   ctypes.POINTER(vp), ctypes.POINTER(i))  # fmt: skip
        self.query_string = entry(b"eglQueryDeviceStringEXT", ctypes.c_char_p, vp, i)
        self.query_attrib = entry(b"eglQueryDeviceAttribEXT", ctypes.c_uint, vp, i,
                                  ctypes.POINTER(ctypes.c_ssize_t))  # fmt: skip
        try:  # EGL_EXT_device_persistent_id (NVIDIA 470+)
            self.query_binary = entry(b"eglQueryDeviceBinaryEXT", ctypes.c_uint, vp, i, i,
                                      vp, ctypes.POINTER(i))  # fmt: skip
        except AttributeError:
            self.query_binary = None

    def devices(self) -> list[int]:
        import ctypes

        count = ctypes.c_int(0)
        found = (ctypes.c_void_p * 32)()
        if not self.query_devices(32, found, ctypes.byref(count)):
            return []
        return list(found[: count.value])

    def cuda_ordinal(self, device: int) -> int | None:
        """EGL_NV_device_cuda's CUDA device of an NVIDIA EGL device, else None."""
        import ctypes

        value = ctypes.c_ssize_t(-1)
        ok = self.query_attrib(device, EGL_CUDA_DEVICE_NV, ctypes.byref(value))
        return value.value if ok and value.value >= 0 else None

    def uuid(self, device: int) -> str | None:
        """The device's UUID as nvidia-smi writes it ("GPU-6f1a…"), else None."""
        import ctypes

        if self.query_binary is None:
            return None
        raw, size = (ctypes.c_ubyte * 16)(), ctypes.c_int(0)
        if not self.query_binary(device, EGL_DEVICE_UUID_EXT, 16, raw, ctypes.byref(size)):
            return None
        h = bytes(raw[: size.value]).hex()
        if len(h) != 32:
            return None
        return f"GPU-{h[:8]}-{h[8:12]}-{h[12:16]}-{h[16:20]}-{h[20:]}"


def _drm_pci_bus_id(egl: _Egl, device: int) -> str | None:
    """The device's PCI address from its DRM device file in sysfs (Mesa, and NVIDIA
    where /dev/dri is present)."""
    drm = egl.query_string(device, EGL_DRM_DEVICE_FILE_EXT)
    if not drm:
        return None
    sysfs = f"/sys/class/drm/{os.path.basename(drm.decode())}/device"
    return os.path.basename(os.path.realpath(sysfs)).lower() if os.path.exists(sysfs) else None


def nvidia_smi_gpus() -> list[dict[str, str]]:
    """nvidia-smi's rows (index, uuid, pci.bus_id), the numbering Ray uses; [] without it."""
    import subprocess

    try:
        rows = subprocess.run(
            ["nvidia-smi", "--query-gpu=index,uuid,pci.bus_id", "--format=csv,noheader"],
            capture_output=True, text=True, check=True, timeout=30,
        ).stdout  # fmt: skip
    except (OSError, subprocess.SubprocessError):
        return []
    gpus = []
    for row in rows.splitlines():
        values = [v.strip() for v in row.split(",")]
        if len(values) == 3:
            gpus.append(dict(zip(("index", "uuid", "pci"), values, strict=True)))
    return gpus


def cuda_pci_bus_id(ordinal: int) -> str | None:
    """The PCI address ("0000:3b:00.0") of CUDA device `ordinal`, from the driver's
    libcuda (no CUDA toolkit needed); None where there is no CUDA driver."""
    import ctypes

    try:
        cuda = ctypes.CDLL("libcuda.so.1")
    except OSError:
        return None
    device = ctypes.c_int(0)
    name = ctypes.create_string_buffer(32)
    if cuda.cuInit(0) or cuda.cuDeviceGet(ctypes.byref(device), ordinal):
        return None
    if cuda.cuDeviceGetPCIBusId(name, len(name), device):
        return None
    return name.value.decode().lower()


def egl_pci_bus_ids() -> list[str | None]:
    """The PCI bus id ("0000:3b:00.0") of each EGL device, in glcontext's device_index
    order (eglQueryDevicesEXT's); None for a device without one (llvmpipe). Empty where
    EGL lacks the device extensions.

    From the DRM device file that EGL_EXT_device_drm names; else (NVIDIA in a container
    without /dev/dri, as on the GPU machine on 2026-12-21) from the device's UUID
    (EGL_EXT_device_persistent_id) and nvidia-smi's row of that UUID; else from
    EGL_NV_device_cuda's CUDA ordinal and libcuda's cuDeviceGetPCIBusId, unless
    CUDA_VISIBLE_DEVICES is set (then the two may number the GPUs differently)."""
    try:
        egl = _Egl()
    except (OSError, AttributeError):
        return []
    smi: list[dict[str, str]] | None = None
    # NVIDIA's EGL may list every GPU whatever CUDA_VISIBLE_DEVICES says, while libcuda
    # renumbers the visible ones: under that variable the ordinals disagree.
    cuda_ok = "CUDA_VISIBLE_DEVICES" not in os.environ
    ids: list[str | None] = []
    for device in egl.devices():
        bus = _drm_pci_bus_id(egl, device)
        if bus is None and (uuid := egl.uuid(device)) is not None:
            smi = nvidia_smi_gpus() if smi is None else smi
            bus = next((g["pci"].lower() for g in smi if g["uuid"].lower() == uuid.lower()), None)
        if bus is None and cuda_ok and (ordinal := egl.cuda_ordinal(device)) is not None:
            bus = cuda_pci_bus_id(ordinal)
        ids.append(bus)
    return ids


def pci_address(bus_id: str) -> tuple[int, str]:
    """A PCI address as (domain, "bus:dev.fn"): nvidia-smi writes "00000000:3B:00.0",
    sysfs and libcuda "0000:3b:00.0". The domain is compared as a number: on some VMs
    every GPU has its own domain at the same bus address."""
    domain, rest = bus_id.strip().lower().split(":", 1)
    return int(domain, 16), rest


def egl_device_of_pci(bus_id: str) -> int:
    """The EGL device index of the GPU at PCI `bus_id` (either spelling)."""
    want = pci_address(bus_id)
    found = [i for i, bus in enumerate(egl_pci_bus_ids()) if bus and pci_address(bus) == want]
    if len(found) != 1:
        raise ContextError(
            f"{'no' if not found else 'more than one'} EGL device is the GPU at PCI {bus_id}"
        )
    return found[0]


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
