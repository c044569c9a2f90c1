"""Which EGL device is which GPU: every way rsmgi can tell (docs/scaling.md, Ray).

    python3 bench/egl_devices.py

Per EGL device (glcontext's device_index order): its DRM file and the PCI address sysfs
gives it, its UUID (EGL_EXT_device_persistent_id), its CUDA ordinal (EGL_NV_device_cuda)
and libcuda's PCI address of that ordinal; then nvidia-smi's rows, and the PCI address
`egl_pci_bus_ids` settles on.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))
from rsmgi.gpu.context import (
    EGL_DRM_DEVICE_FILE_EXT,
    _drm_pci_bus_id,
    _Egl,
    cuda_pci_bus_id,
    egl_pci_bus_ids,
    gpu_devices,
    nvidia_smi_gpus,
)


def main() -> None:
    egl = _Egl()
    print("CUDA_VISIBLE_DEVICES", os.environ.get("CUDA_VISIBLE_DEVICES"))
    print("/dev/dri", sorted(os.listdir("/dev/dri")) if os.path.isdir("/dev/dri") else None)
    for index, device in enumerate(egl.devices()):
        drm = egl.query_string(device, EGL_DRM_DEVICE_FILE_EXT)
        ordinal = egl.cuda_ordinal(device)
        exts = egl.query_string(device, 0x3055)  # EGL_EXTENSIONS
        print(f"EGL device {index}: drm {drm} -> {_drm_pci_bus_id(egl, device)}; "
              f"uuid {egl.uuid(device)}; cuda {ordinal} -> "
              f"{None if ordinal is None else cuda_pci_bus_id(ordinal)}; "
              f"extensions {exts.decode() if exts else None}")  # fmt: skip
    print("nvidia-smi", nvidia_smi_gpus())
    print("egl_pci_bus_ids", egl_pci_bus_ids(), "hardware EGL devices", gpu_devices())


if __name__ == "__main__":
    main()
