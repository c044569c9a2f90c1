"""An rsmgi scene as a Mitsuba 3 scene description, in the same units.

`export_scene` returns a plain dict in Mitsuba's `load_dict` layout with numpy 4×4 arrays
where Mitsuba wants transforms, and writes each mesh, in world space, as a binary PLY file
into `mesh_dir`. It imports nothing from Mitsuba, so its values can be unit-tested
without it; `mitsuba_backend.to_mitsuba` turns the arrays into Mitsuba transforms.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..scene import DirectionalLight, Mesh, Scene, SpotLight
from ..scene.camera import look_at

BOUNCES = {"direct": 2, "one": 3}  # Mitsuba path depth: 2 = direct only, 3 = + one bounce


def camera_to_world(eye, target, up) -> np.ndarray:
    """Mitsuba's look_at: the camera looks down +z with +x to the left, so world = view⁻¹
    with x and z flipped."""
    m = np.linalg.inv(look_at(eye, target, up))
    return m @ np.diag([-1.0, 1.0, -1.0, 1.0])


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
        f"element face {len(mesh.indices)}\n"
        "property list uchar int vertex_indices\nend_header\n"
    )
    faces = np.zeros(len(mesh.indices), dtype=[("n", "u1"), ("i", "<i4", (3,))])
    faces["n"], faces["i"] = 3, mesh.indices
    with open(path, "wb") as f:
        f.write(header.encode("ascii"))
        f.write(np.hstack([pos, nrm]).astype("<f4").tobytes())
        f.write(faces.tobytes())


def _rgb(value) -> dict:
    return {"type": "rgb", "value": [float(v) for v in value]}


def _bsdf(mesh: Mesh) -> dict:
    diffuse = {"type": "diffuse", "reflectance": _rgb(mesh.material.albedo)}
    # Mitsuba's diffuse is one-sided (black from behind), as rsmgi's default.
    return {"type": "twosided", "material": diffuse} if mesh.material.two_sided else diffuse


def light_dict(scene: Scene) -> dict:
    light = scene.light
    if isinstance(light, SpotLight):
        d = np.asarray(light.direction, np.float64)
        up = (1.0, 0.0, 0.0) if abs(d[1] / np.linalg.norm(d)) > 0.99 else (0.0, 1.0, 0.0)
        target = np.asarray(light.position, np.float64) + d
        # Mitsuba's spot: intensity on the axis, 1 within beam_width, linear in angle to
        # 0 at cutoff_angle — the same profile as rsmgi's SpotLight.
        return {
            "type": "spot",
            "intensity": _rgb(light.intensity),
            "cutoff_angle": float(light.cutoff),
            "beam_width": float(light.beam_width),
            "to_world": camera_to_world(light.position, target, up),
        }
    assert isinstance(light, DirectionalLight)
    return {
        "type": "directional",
        "irradiance": _rgb(light.irradiance),
        "direction": [float(v) for v in light.direction],
    }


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
        "light": light_dict(scene),
    }
    mesh_dir.mkdir(parents=True, exist_ok=True)
    for k, mesh in enumerate(scene.meshes):
        path = mesh_dir / f"mesh{k:03d}_{mesh.name}.ply"
        write_ply(path, mesh)
        out[f"mesh{k:03d}_{mesh.name}"] = {
            "type": "ply",
            "filename": str(path),
            "face_normals": False,
            "bsdf": _bsdf(mesh),
        }
    return out
