"""Wavefront OBJ with its MTL into meshes, one per material.

Read: v, vt, vn, f (polygons as fans, 1-based or negative indices, v, v/vt, v//vn,
v/vt/vn), usemtl, mtllib; from the MTL, Kd (the exact float factor) and map_Kd. Other
statements are ignored. OBJ texture coordinates have v up; they are flipped to glTF's v
down here. This reader is ours, not trimesh's: trimesh quantises Kd to 8 bits, needs SciPy
for normals and drops what it cannot read without saying so; a reader of these few
statements can name the file and line of every error.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ...errors import InputError
from ..material import Material
from ..mesh import Mesh
from .common import check_triangles, flat, read_image


def _floats(where: str, parts: list[str], n: int) -> list[float]:
    try:
        values = [float(p) for p in parts[:n]]
    except ValueError:
        raise InputError(f"{where}: expected {n} numbers, got {' '.join(parts)!r}") from None
    if len(values) < n:
        raise InputError(f"{where}: expected {n} numbers, got {len(values)}")
    return values


def _statements(path: Path):
    """(file:line, keyword, arguments) of every non-empty line, comments dropped."""
    text = path.read_text(encoding="utf-8", errors="replace")
    for number, raw in enumerate(text.splitlines(), 1):
        parts = raw.split("#", 1)[0].split()
        if parts:
            yield f"{path}:{number}", parts[0], parts[1:]


def read_mtl(path: Path, allow_missing_textures: bool, where: str = "") -> dict[str, Material]:
    if not path.is_file():
        raise InputError(f"{where or path}: the material library {path.name} does not exist")
    materials: dict[str, dict] = {}
    current = None
    for where, key, args in _statements(path):
        if key == "newmtl":
            current = materials.setdefault(" ".join(args), {"kd": (0.8, 0.8, 0.8), "map": None})
        elif current is None and key in ("Kd", "map_Kd"):
            raise InputError(f"{where}: {key} before any newmtl")
        elif key == "Kd":
            kd = _floats(where, args, 3)
            if not all(0.0 <= v <= 1.0 for v in kd):
                raise InputError(f"{where}: Kd {kd} must be in [0, 1]")
            current["kd"] = tuple(kd)
        elif key == "map_Kd" and args:
            current["map"] = read_image(where, path.parent / args[-1], allow_missing_textures)
    return {name: Material(m["kd"], name=name, texture=m["map"]) for name, m in materials.items()}


def load_obj(path: str | Path, allow_missing_textures: bool = False) -> dict:
    path = Path(path)
    if not path.is_file():
        raise InputError(f"{path}: no such file")
    v, vt, vn = [], [], []
    faces: dict[str, list] = {}  # material → [(v, vt, vn) per corner, per triangle]
    materials: dict[str, Material] = {}
    current = "default"
    for where, key, args in _statements(path):
        if key == "v":
            v.append(_floats(where, args, 3))
        elif key == "vt":
            vt.append(_floats(where, args, 2))
        elif key == "vn":
            vn.append(_floats(where, args, 3))
        elif key == "f":
            corners = [_corner(where, c, len(v), len(vt), len(vn)) for c in args]
            if len(corners) < 3:
                raise InputError(f"{where}: a face needs at least 3 vertices")
            tris = faces.setdefault(current, [])
            tris.extend(
                (corners[0], corners[i], corners[i + 1]) for i in range(1, len(corners) - 1)
            )
        elif key == "usemtl":
            current = " ".join(args) or "default"
        elif key == "mtllib":
            for name in args:
                materials.update(read_mtl(path.parent / name, allow_missing_textures, where))
    if not faces:
        raise InputError(f"{path}: has no faces")
    positions = np.asarray(v, np.float64).reshape(-1, 3)
    uvs = np.asarray(vt, np.float64).reshape(-1, 2)
    normals = np.asarray(vn, np.float64).reshape(-1, 3)
    meshes = []
    for name, tris in faces.items():
        if name not in materials and name != "default":
            raise InputError(f"{path}: usemtl {name!r} is not in its material library")
        material = materials.get(name) or Material(name="default")
        meshes.append(
            _mesh(f"{path}: material {name!r}", name, tris, positions, uvs, normals, material)
        )
    return {"meshes": meshes, "camera": None, "lights": []}


def _corner(where: str, text: str, nv: int, nt: int, nn: int) -> tuple[int, int, int]:
    fields = text.split("/")
    out = []
    kinds = (nv, nt, nn), ("vertex", "texture", "normal")
    for field, count, what in zip((fields + ["", ""])[:3], *kinds, strict=True):
        if field == "":
            out.append(-1)
            continue
        try:
            i = int(field)
        except ValueError:
            raise InputError(f"{where}: face corner {text!r} is not v[/vt][/vn]") from None
        i = i - 1 if i > 0 else count + i
        if not 0 <= i < count:
            raise InputError(f"{where}: {what} index {field} is out of range ({count} defined)")
        out.append(i)
    if out[0] < 0:
        raise InputError(f"{where}: face corner {text!r} has no vertex index")
    return out[0], out[1], out[2]


def _mesh(where, name, tris, positions, uvs, normals, material) -> Mesh:
    corners = np.asarray(tris, np.int64).reshape(-1, 3)  # (3T, [v, vt, vn])
    pos = positions[corners[:, 0]]
    uv = np.zeros((len(pos), 2))
    has = corners[:, 1] >= 0
    uv[has] = uvs[corners[has, 1]] * [1.0, -1.0] + [0.0, 1.0]  # OBJ's v up → glTF's v down
    index = np.arange(len(pos)).reshape(-1, 3)
    check_triangles(where, pos, index)
    if (corners[:, 2] >= 0).all() and len(normals):
        nrm = normals[corners[:, 2]]
        if (np.linalg.norm(nrm, axis=1) < 1e-12).any():
            raise InputError(f"{where}: a vertex normal has zero length")
    else:  # as glTF: flat normals where the file gives none
        pos, nrm, uv, index = flat(pos, index, uv)
    return Mesh(pos, nrm, index, material, uv, name=name)
