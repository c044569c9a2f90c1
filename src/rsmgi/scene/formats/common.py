"""What both model readers share: flat normals where a file has none, checks of the
geometry, images, and a camera and light for files that bring none."""

from __future__ import annotations

import io
import sys
from pathlib import Path

import numpy as np
from PIL import Image, UnidentifiedImageError

from ...errors import InputError
from ..camera import Camera
from ..lights import DirectionalLight
from ..mesh import Mesh

# glTF photometric units to rsmgi's radiometric ones: 683 lm/W, the luminous efficacy of
# monochromatic 555 nm light that defines the candela (docs/scene-format.md).
LUMENS_PER_WATT = 683.0


def flat(positions: np.ndarray, indices: np.ndarray, uvs: np.ndarray):
    """Unshared vertices with face normals (the glTF rule where NORMAL is missing)."""
    tri = positions[indices]  # (T, 3, 3)
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    count = len(indices)
    return (
        tri.reshape(-1, 3),
        np.repeat(n, 3, axis=0),
        uvs[indices].reshape(-1, 2),
        np.arange(3 * count).reshape(-1, 3),
    )


def check_triangles(where: str, positions: np.ndarray, indices: np.ndarray) -> None:
    if not np.isfinite(positions).all():
        raise InputError(f"{where}: positions contain NaN or infinite values")
    if len(indices) == 0:
        raise InputError(f"{where}: no triangles")
    if indices.min() < 0 or indices.max() >= len(positions):
        raise InputError(
            f"{where}: an index ({int(indices.max())}) is out of range for "
            f"{len(positions)} vertices"
        )
    tri = positions[indices].astype(np.float64)
    area2 = np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
    bad = np.flatnonzero(~(area2 > 0))
    if bad.size:
        raise InputError(
            f"{where}: {bad.size} degenerate triangle(s) of zero area (first: triangle "
            f"{bad[0]}); remove them from the file"
        )


def decode_image(where: str, data: bytes) -> np.ndarray:
    try:
        image = Image.open(io.BytesIO(data))
        image.load()
    except (UnidentifiedImageError, OSError, ValueError, Image.DecompressionBombError) as exc:
        raise InputError(f"{where}: the image cannot be decoded ({exc})") from None
    if image.mode in ("I;16", "I;16B", "I;16L", "I", "F"):  # 16-bit or float grey
        grey = np.asarray(image, np.float64)
        top = 65535.0 if image.mode.startswith("I;16") or grey.max() > 255 else 255.0
        image = Image.fromarray(np.clip(grey / top * 255.0 + 0.5, 0, 255).astype(np.uint8))
    return np.asarray(image.convert("RGBA"), np.uint8)


def read_image(where: str, path: Path, allow_missing: bool) -> np.ndarray | None:
    """A texture file; a missing one is an error unless `allow_missing` (then a warning and
    the material's factor alone)."""
    if not path.is_file():
        if allow_missing:
            print(
                f"rsmgi: warning: {where}: texture {path} is missing; using the factor",
                file=sys.stderr,
            )
            return None
        raise InputError(
            f"{where}: texture {path} does not exist (--allow-missing-textures uses the "
            "material's factor instead)"
        )
    return decode_image(f"{where}: texture {path.name}", path.read_bytes())


def framing_camera(bounds: tuple[np.ndarray, np.ndarray], fov_y: float = 45.0) -> Camera:
    """A camera that sees the whole of `bounds`, from the front, above and to the right."""
    lo, hi = bounds
    centre, radius = 0.5 * (lo + hi), 0.5 * float(np.linalg.norm(hi - lo))
    direction = np.array([0.45, 0.35, 1.0]) / np.linalg.norm([0.45, 0.35, 1.0])
    distance = 1.15 * radius / np.sin(np.radians(fov_y) / 2)
    return Camera(eye=tuple(centre + distance * direction), target=tuple(centre), fov_y=fov_y)


DEFAULT_LIGHT_DIRECTION = (-0.3, -1.0, -0.5)
DEFAULT_IRRADIANCE = (3.0, 3.0, 3.0)


def default_light(bounds: tuple[np.ndarray, np.ndarray]) -> DirectionalLight:
    """A sun from above, front and left, 3 W/m², its RSM covering the model's bounds."""
    lo, hi = bounds
    centre, radius = 0.5 * (lo + hi), 0.5 * float(np.linalg.norm(hi - lo))
    return DirectionalLight(
        direction=DEFAULT_LIGHT_DIRECTION,
        irradiance=DEFAULT_IRRADIANCE,
        center=tuple(centre),
        extent=1.05 * radius,
    )


def bounds(meshes: list[Mesh]) -> tuple[np.ndarray, np.ndarray]:
    pts = np.concatenate([m.world_positions() for m in meshes]).astype(np.float64)
    return pts.min(0), pts.max(0)
