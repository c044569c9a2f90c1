"""Image files: PNG (8-bit sRGB) and EXR (linear float RGB), written atomically.

A temporary file in the target directory is renamed over the target only once it is
complete, so a failed run never leaves a partial image behind.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Callable
from pathlib import Path

import numpy as np
import OpenEXR
from PIL import Image

from .errors import InputError

FORMATS = (".png", ".exr")


def check_writable(path: str | os.PathLike) -> Path:
    """Fail early, before any rendering, if `path` cannot be written."""
    p = Path(path)
    if p.suffix.lower() not in FORMATS:
        raise InputError(f"--out: '{p}' must end in .png (tone-mapped) or .exr (linear)")
    parent = p.parent if str(p.parent) else Path(".")
    if not parent.is_dir():
        raise InputError(f"--out: directory '{parent}' does not exist; create it first")
    if not os.access(parent, os.W_OK):
        raise InputError(f"--out: directory '{parent}' is not writable")
    if p.is_dir():
        raise InputError(f"--out: '{p}' is a directory; give a file name")
    return p


def _atomic(path: Path, write: Callable[[str], None]) -> None:
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=path.suffix, dir=path.parent)
    os.close(fd)
    try:
        write(tmp)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600; give the usual file mode
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_png(path: str | os.PathLike, rgb8: np.ndarray) -> None:
    p = check_writable(path)
    _atomic(p, lambda tmp: Image.fromarray(np.ascontiguousarray(rgb8, np.uint8)).save(tmp, "PNG"))


def write_exr(path: str | os.PathLike, rgb: np.ndarray) -> None:
    p = check_writable(path)
    header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}
    data = np.ascontiguousarray(rgb, np.float32)

    def write(tmp: str) -> None:
        with OpenEXR.File(header, {"RGB": data}) as f:
            f.write(tmp)

    _atomic(p, write)


def read_exr(path: str | os.PathLike) -> np.ndarray:
    with OpenEXR.File(str(path)) as f:
        ch = f.channels()
        if "RGB" in ch:
            return np.asarray(ch["RGB"].pixels, np.float32)
        return np.stack([np.asarray(ch[c].pixels, np.float32) for c in "RGB"], -1)
