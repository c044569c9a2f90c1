"""Scene meshes on the GPU. Geometry is uploaded once per Mesh object; transforms and
materials are read from the scene every frame, so objects can move between frames."""

from __future__ import annotations

import moderngl
import numpy as np

from ..gpu import set_uniforms
from ..scene import Mesh, Scene


class SceneGeometry:
    def __init__(self, ctx: moderngl.Context) -> None:
        self.ctx = ctx
        self._buffers: dict[int, tuple[Mesh, moderngl.Buffer, moderngl.Buffer]] = {}
        self._vaos: dict[tuple[int, int], moderngl.VertexArray] = {}

    def _upload(self, mesh: Mesh) -> tuple[moderngl.Buffer, moderngl.Buffer]:
        entry = self._buffers.get(id(mesh))
        if entry is None or entry[0] is not mesh:
            data = np.hstack([mesh.positions, mesh.normals]).astype(np.float32)
            entry = (mesh, self.ctx.buffer(data.tobytes()), self.ctx.buffer(mesh.indices.tobytes()))
            self._buffers[id(mesh)] = entry
        return entry[1], entry[2]

    def _vao(self, prog: moderngl.Program, mesh: Mesh) -> moderngl.VertexArray:
        key = (id(mesh), prog.glo)
        vao = self._vaos.get(key)
        if vao is None:
            vbo, ibo = self._upload(mesh)
            if "in_normal" in prog:
                layout = (vbo, "3f 3f", "in_position", "in_normal")
            else:  # e.g. a depth-only program
                layout = (vbo, "3f 12x", "in_position")
            vao = self.ctx.vertex_array(prog, [layout], ibo)
            self._vaos[key] = vao
        return vao

    def draw(self, prog: moderngl.Program, scene: Scene, view_proj: np.ndarray) -> None:
        """Draw every mesh with its transform and material uniforms."""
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
