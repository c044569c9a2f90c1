"""An rsmgi scene as a Mitsuba 3 scene description, in the same units.

`export_scene` returns a plain dict in Mitsuba's `load_dict` layout with numpy 4×4 arrays
where Mitsuba wants transforms, and writes each mesh, in world space, as a binary PLY file
into `mesh_dir`. It imports nothing from Mitsuba, so its values can be unit-tested
without it; `mitsuba_backend.to_mitsuba` turns the arrays into Mitsuba transforms.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..lights import kind_of
from ..scene import Mesh, Scene
from ..scene.camera import mitsuba_to_world as camera_to_world

# Mitsuba path depth: 2 = direct only, 3 = + one bounce, ... (rsmgi's --bounces).
BOUNCES = {"direct": 2, "one": 3, "two": 4, "three": 5, "four": 6}
BOUNCE_NAMES = ("direct", "one", "two", "three", "four")  # by number of bounces


def write_ply(path: Path, mesh: Mesh) -> None:
    """Binary little-endian PLY with world-space positions and normals."""
    pos = mesh.world_positions().astype(np.float32)
    nrm_m = np.linalg.inv(mesh.transform[:3, :3].astype(np.float64)).T
    nrm = mesh.normals @ nrm_m.T
    nrm = (nrm / np.linalg.norm(nrm, axis=1, keepdims=True)).astype(np.float32)
    header = (
        "ply\nformat binary_little_endian 1.0\n"
        f"element vertex {len(pos)}\n"
        "property float x\nproperty float y\nproperty float z\n"
        "property float nx\nproperty float ny\nproperty float nz\n"
        "property float u\nproperty float v\n"
        f"element face {len(mesh.indices)}\n"
        "property list uchar int vertex_indices\nend_header\n"
    )
    uv = mesh.uvs  # Mitsuba's bitmap, like glTF and rsmgi, has v = 0 at the top row
    faces = np.zeros(len(mesh.indices), dtype=[("n", "u1"), ("i", "<i4", (3,))])
    faces["n"], faces["i"] = 3, mesh.indices
    with open(path, "wb") as f:
        f.write(header.encode("ascii"))
        f.write(np.hstack([pos, nrm, uv]).astype("<f4").tobytes())
        f.write(faces.tobytes())


def _rgb(value) -> dict:
    return {"type": "rgb", "value": [float(v) for v in value]}


def _bsdf(mesh: Mesh, mesh_dir: Path, key: str) -> dict:
    material = mesh.material
    reflectance = _rgb(material.shading_albedo())
    if material.texture is not None:
        reflectance = _bitmap(material, mesh_dir / f"{key}_albedo.exr")
    if material.glossy:  # the mapping that bench/bsdf_mapping.py chose (reference/brdf.py)
        from .brdf import mitsuba_bsdf

        metallic, roughness = material.metallic, material.roughness
        if material.metallic_roughness_texture is not None:
            metallic, roughness = _lobe_bitmaps(material, mesh_dir / key)
        bsdf = mitsuba_bsdf(reflectance, metallic, roughness)
    else:
        bsdf = {"type": "diffuse", "reflectance": reflectance}
    # Mitsuba's BSDFs are one-sided (black from behind), as rsmgi's default.
    return {"type": "twosided", "material": bsdf} if mesh.material.two_sided else bsdf


def _bitmap(material, path: Path) -> dict:
    """The base colour texture, sRGB-decoded and times the factor, as a linear EXR (exactly
    what rsmgi's shaders sample before filtering)."""
    from ..image_io import write_exr

    srgb = material.texture[..., :3].astype(np.float64) / 255.0
    linear = np.where(srgb <= 0.04045, srgb / 12.92, ((srgb + 0.055) / 1.055) ** 2.4)
    write_exr(path, (linear * material.shading_albedo()).astype(np.float32))
    return {"type": "bitmap", "filename": str(path), "raw": True, "filter_type": "bilinear"}


def _lobe_bitmaps(material, stem: Path) -> tuple[dict, dict]:
    """The metallic-roughness texture's B and G times the factors (roughness clamped to
    ROUGHNESS_MIN, as rsmgi's direct light clamps it) as two grey linear EXRs."""
    from ..image_io import write_exr
    from ..scene.material import ROUGHNESS_MIN

    texel = material.metallic_roughness_texture.astype(np.float64) / 255.0
    roughness = np.maximum(texel[..., 1] * material.roughness, ROUGHNESS_MIN)
    metallic = texel[..., 2] * material.metallic
    out = []
    for name, value in (("metallic", metallic), ("roughness", roughness)):
        path = stem.parent / f"{stem.name}_{name}.exr"
        write_exr(path, np.repeat(value[..., None], 3, -1).astype(np.float32))
        out.append({"type": "bitmap", "filename": str(path), "raw": True,
                    "filter_type": "bilinear"})  # fmt: skip
    return out[0], out[1]


def light_dicts(scene: Scene) -> dict[str, dict]:
    """Every light as its kind exports it (rsmgi.lights), named light0, light1, ..."""
    return {f"light{i}": kind_of(light).mitsuba(light) for i, light in enumerate(scene.lights)}


def export_scene(
    scene: Scene, width: int, height: int, spp: int, bounces: str, mesh_dir: Path
) -> dict:
    scene.validate()
    cam = scene.camera
    out: dict = {
        "type": "scene",
        "integrator": {
            "type": "path",
            "max_depth": BOUNCES[bounces],
            "rr_depth": 100,
            "hide_emitters": True,
        },
        "sensor": {
            "type": "perspective",
            "fov": float(cam.fov_y),
            "fov_axis": "y",
            "near_clip": 1e-3,
            "far_clip": 1e5,
            "to_world": camera_to_world(cam.eye, cam.target, cam.up),
            "sampler": {"type": "independent", "sample_count": int(spp)},
            "film": {
                "type": "hdrfilm",
                "width": int(width),
                "height": int(height),
                "rfilter": {"type": "box"},
                "pixel_format": "rgb",
            },
        },
        **light_dicts(scene),
    }
    mesh_dir.mkdir(parents=True, exist_ok=True)
    for k, mesh in enumerate(scene.meshes):
        # Mitsuba reserves '.' in keys; keep names readable but safe.
        safe = "".join(c if c.isalnum() or c in "_-" else "_" for c in mesh.name)
        path = mesh_dir / f"mesh{k:03d}_{safe}.ply"
        write_ply(path, mesh)
        out[f"mesh{k:03d}_{safe}"] = {
            "type": "ply",
            "filename": str(path),
            "face_normals": False,
            "bsdf": _bsdf(mesh, mesh_dir, f"mesh{k:03d}"),
        }
    return out
