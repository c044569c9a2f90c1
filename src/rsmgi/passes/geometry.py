"""Scene meshes on the GPU. Geometry is uploaded once per Mesh object; transforms and
materials are read from the scene every frame, so objects can move between frames.

The cache holds only weak references to meshes: once a Mesh is garbage-collected, its
buffers and vertex arrays are released at the next draw, so a scene rebuilt every frame
(animation, a viewer, `load()` per frame) keeps GPU memory flat.
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass, field

import moderngl
import numpy as np

from ..gpu import set_uniforms
from ..gpu.resources import release_all
from ..scene import Mesh, Scene


@dataclass
class _Upload:
    mesh: weakref.ref
    arrays: tuple[np.ndarray, ...]  # the arrays uploaded: new arrays mean a new upload
    vbo: moderngl.Buffer
    ibo: moderngl.Buffer
    vaos: dict[int, moderngl.VertexArray] = field(default_factory=dict)  # by program glo


class SceneGeometry:
    def __init__(self, ctx: moderngl.Context) -> None:
        self.ctx = ctx
        self._uploads: dict[int, _Upload] = {}  # by Mesh.uid

    def _entry(self, mesh: Mesh) -> _Upload:
        arrays = (mesh.positions, mesh.normals, mesh.indices)
        entry = self._uploads.get(mesh.uid)
        if entry is not None and all(a is b for a, b in zip(entry.arrays, arrays, strict=True)):
            return entry
        if entry is not None:
            release_all(entry)
        data = np.hstack([mesh.positions, mesh.normals]).astype(np.float32)
        entry = _Upload(
            weakref.ref(mesh),
            arrays,
            self.ctx.buffer(data.tobytes()),
            self.ctx.buffer(mesh.indices.tobytes()),
        )
        self._uploads[mesh.uid] = entry
        return entry

    def _vao(self, prog: moderngl.Program, mesh: Mesh) -> moderngl.VertexArray:
        entry = self._entry(mesh)
        vao = entry.vaos.get(prog.glo)
        if vao is None:
            if "in_normal" in prog:
                layout = (entry.vbo, "3f 3f", "in_position", "in_normal")
            else:  # e.g. a depth-only program
                layout = (entry.vbo, "3f 12x", "in_position")
            vao = entry.vaos[prog.glo] = self.ctx.vertex_array(prog, [layout], entry.ibo)
        return vao

    def purge(self) -> None:
        """Release the GPU copies of meshes that no longer exist."""
        dead = [uid for uid, e in self._uploads.items() if e.mesh() is None]
        for uid in dead:
            release_all(self._uploads.pop(uid))

    def release(self) -> None:
        for entry in self._uploads.values():
            release_all(entry)
        self._uploads.clear()

    def draw(self, prog: moderngl.Program, scene: Scene, view_proj: np.ndarray) -> None:
        """Draw every mesh with its transform and material uniforms."""
        self.purge()
        for mesh in scene.meshes:
            model = mesh.transform.astype(np.float64)
            normal_matrix = np.linalg.inv(model[:3, :3]).T
            set_uniforms(
                prog,
                {
                    "u_model": model,
                    "u_normal_matrix": normal_matrix,
                    "u_view_proj": view_proj,
                    "u_albedo": np.asarray(mesh.material.albedo, np.float64),
                    "u_two_sided": bool(mesh.material.two_sided),
                },
            )
            self._vao(prog, mesh).render(moderngl.TRIANGLES)
