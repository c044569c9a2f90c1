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
from .defines import ALBEDO_UNIT, LOBE_UNIT, VERTEX_FLOATS

SRGB8_ALPHA8 = 0x8C43  # GL internal format: the texture unit decodes sRGB to linear


ARRAY_MAX_SIDE = 2048  # texture_array(): larger textures are scaled down to this


def _linear_rgba(image: np.ndarray, size: tuple[int, int], srgb: bool = True) -> np.ndarray:
    """An 8-bit texture (sRGB-decoded, or as it is with `srgb` False) as linear RGBA
    float16 of `size` (w, h), alpha 1."""
    from PIL import Image

    rgb = np.ascontiguousarray(image[..., :3])
    if (rgb.shape[1], rgb.shape[0]) != size:
        rgb = np.asarray(Image.fromarray(rgb).resize(size, Image.Resampling.LANCZOS))
    c = rgb.astype(np.float64) / 255.0
    linear = np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4) if srgb else c
    return np.concatenate([linear, np.ones(linear.shape[:2] + (1,))], -1).astype(np.float16)


@dataclass
class _Upload:
    mesh: weakref.ref
    arrays: tuple[np.ndarray, ...]  # the arrays uploaded: new arrays mean a new upload
    vbo: moderngl.Buffer
    ibo: moderngl.Buffer
    vaos: dict[int, moderngl.VertexArray] = field(default_factory=dict)  # by program glo


@dataclass
class _Texture:
    array: weakref.ref  # the material's texture array
    texture: moderngl.Texture


class SceneGeometry:
    def __init__(self, ctx: moderngl.Context) -> None:
        self.ctx = ctx
        self._uploads: dict[int, _Upload] = {}  # by Mesh.uid
        # By (id() of the material's texture array, sRGB-decoded): one image can be both a
        # base colour and a metallic-roughness texture (a glTF may point both at it).
        self._textures: dict[tuple[int, bool], _Texture] = {}
        self.white = self._make_texture(np.full((1, 1, 4), 255, np.uint8), srgb=False)
        self._packed: tuple | None = None  # (key, vertices, indices, vertex and index bases)
        # By `albedo` (texture_array): (key, texture array, layers of each mesh, images).
        self._arrays: dict[bool, tuple] = {}
        self._frame: weakref.ref | None = None  # the frame that `_memo` holds values of
        self._memo: dict = {}

    def for_frame(self, frame, key, make):
        """`make()`, once per frame and key: what several stages of one frame compute from
        the same meshes (the mesh table's records), which cannot change within a frame."""
        if self._frame is None or self._frame() is not frame:
            self._frame, self._memo = weakref.ref(frame), {}
        if key not in self._memo:
            self._memo[key] = make()
        return self._memo[key]

    def _make_texture(self, image: np.ndarray, srgb: bool) -> moderngl.Texture:
        rgba = (
            image
            if image.shape[2] == 4
            else np.concatenate([image, np.full(image.shape[:2] + (1,), 255, np.uint8)], -1)
        )
        h, w = rgba.shape[:2]
        limit = self.ctx.info.get("GL_MAX_TEXTURE_SIZE", 16384)
        if max(w, h) > limit:
            from ..errors import InputError

            raise InputError(f"texture: {w}×{h} is above this GL's limit of {limit}; scale it down")
        # Rows top first: texture coordinate v = 0 is the image's top row, as in glTF.
        tex = self.ctx.texture(
            (w, h), 4, np.ascontiguousarray(rgba).tobytes(),
            internal_format=SRGB8_ALPHA8 if srgb else None,
        )  # fmt: skip
        tex.build_mipmaps()
        tex.filter = (moderngl.LINEAR_MIPMAP_LINEAR, moderngl.LINEAR)
        return tex

    def texture(self, image: np.ndarray | None, srgb: bool = True) -> moderngl.Texture:
        """The GPU copy of a material texture (a base colour: `srgb`; a metallic-roughness
        texture: linear), uploaded once per array."""
        if image is None:
            return self.white
        entry = self._textures.get((id(image), srgb))
        if entry is None or entry.array() is not image:
            if entry is not None:
                entry.texture.release()
            entry = _Texture(weakref.ref(image), self._make_texture(image, srgb))
            self._textures[(id(image), srgb)] = entry
        return entry.texture

    def _entry(self, mesh: Mesh) -> _Upload:
        arrays = (mesh.positions, mesh.normals, mesh.uvs, mesh.indices)
        entry = self._uploads.get(mesh.uid)
        if entry is not None and all(a is b for a, b in zip(entry.arrays, arrays, strict=True)):
            return entry
        if entry is not None:
            release_all(entry)
        data = np.hstack([mesh.positions, mesh.normals, mesh.uvs]).astype(np.float32)
        assert data.shape[1] == VERTEX_FLOATS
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
            names = [n for n in ("in_position", "in_normal", "in_uv") if n in prog]
            fmt = " ".join(
                f if n in names else pad
                for n, f, pad in (
                    ("in_position", "3f", "12x"),
                    ("in_normal", "3f", "12x"),
                    ("in_uv", "2f", "8x"),
                )
            )
            layout = (entry.vbo, fmt, *names)
            vao = entry.vaos[prog.glo] = self.ctx.vertex_array(prog, [layout], entry.ibo)
        return vao

    def purge(self) -> None:
        """Release the GPU copies of meshes and textures that no longer exist."""
        dead = [uid for uid, e in self._uploads.items() if e.mesh() is None]
        for uid in dead:
            release_all(self._uploads.pop(uid))
        gone = [key for key, e in self._textures.items() if e.array() is None]
        for key in gone:
            self._textures.pop(key).texture.release()

    def packed(self, scene: Scene) -> tuple[moderngl.Buffer, moderngl.Buffer, list, list]:
        """Every mesh's vertices and indices in one buffer each (copied on the GPU from the
        meshes' own, once per set of meshes), and where each mesh's begin: in vertices,
        and in indices. For passes that look triangles up by number."""
        entries = [self._entry(m) for m in scene.meshes]
        # The buffer objects themselves: a re-upload makes new ones (GL may reuse names).
        key = tuple((m.uid, e.vbo, e.ibo) for m, e in zip(scene.meshes, entries, strict=True))
        if self._packed is not None and self._packed[0] == key:
            return self._packed[1:]
        if self._packed is not None:
            release_all(self._packed[1:3])
        vsize = sum(e.vbo.size for e in entries)
        isize = sum(e.ibo.size for e in entries)
        limit = int(self.ctx.info.get("GL_MAX_SHADER_STORAGE_BLOCK_SIZE", 1 << 27))
        if max(vsize, isize) > limit:
            from ..errors import InputError

            raise InputError(
                f"--gbuffer visibility: the scene's {vsize // (4 * VERTEX_FLOATS)} vertices "
                f"need {max(vsize, isize) >> 20} MiB in one storage buffer, above this GL's "
                f"{limit >> 20} MiB; use --gbuffer full"
            )
        vertices, indices = (
            self.ctx.buffer(reserve=max(vsize, 4)),
            self.ctx.buffer(reserve=max(isize, 4)),
        )
        vbases, ibases, vo, io = [], [], 0, 0
        for e in entries:
            vbases.append(vo // (4 * VERTEX_FLOATS))
            ibases.append(io // 4)
            self.ctx.copy_buffer(vertices, e.vbo, e.vbo.size, write_offset=vo)
            self.ctx.copy_buffer(indices, e.ibo, e.ibo.size, write_offset=io)
            vo, io = vo + e.vbo.size, io + e.ibo.size
        self._packed = (key, vertices, indices, vbases, ibases)
        return self._packed[1:]

    def texture_array(
        self, scene: Scene, albedo: bool = True
    ) -> tuple[moderngl.TextureArray, list[tuple[int, int]]]:
        """Every mesh's base colour texture (unless not `albedo`) and metallic-roughness
        texture as layers of one array, for passes that cannot bind a texture per mesh
        (the visibility buffer's rebuild, the compute RSM), and each mesh's (base colour,
        metallic-roughness) layers. Layer 0 is white (no texture). Linear RGBA16F:
        filtering it is filtering after the sRGB decode, as the texture unit does for the
        meshes' own SRGB8 textures. Textures of other sizes are resized to the largest
        (at most ARRAY_MAX_SIDE)."""
        images = [(m.material.texture if albedo else None, m.material.lobe_image())
                  for m in scene.meshes]  # fmt: skip
        key = tuple((id(a), id(b)) for a, b in images)
        held = self._arrays.pop(albedo, None)
        if (
            held is not None
            and held[0] == key
            and all(a is c and b is d for (a, b), (c, d) in zip(held[3], images, strict=True))
        ):
            self._arrays[albedo] = held
            return held[1], held[2]
        if held is not None:
            held[1].release()
        # Distinct (image, sRGB-decoded) layers: a base colour is, a metallic-roughness
        # texture is not, and one image may be both.
        distinct = {}
        for pair in images:
            for image, srgb in zip(pair, (True, False), strict=True):
                if image is not None:
                    distinct.setdefault((id(image), srgb), (image, srgb))
        shapes = [i.shape for i, _ in distinct.values()]
        w = min(max([s[1] for s in shapes] or [1]), ARRAY_MAX_SIDE)
        h = min(max([s[0] for s in shapes] or [1]), ARRAY_MAX_SIDE)
        layers = [np.ones((h, w, 4), np.float16)]
        layers += [_linear_rgba(i, (w, h), srgb) for i, srgb in distinct.values()]
        array = self.ctx.texture_array((w, h, len(layers)), 4, np.stack(layers).tobytes(),
                                       dtype="f2")  # fmt: skip
        array.build_mipmaps()
        array.filter = (moderngl.LINEAR_MIPMAP_LINEAR, moderngl.LINEAR)
        layer_of = {key: k + 1 for k, key in enumerate(distinct)}
        mesh_layers = [
            tuple(layer_of[(id(i), srgb)] if i is not None else 0
                  for i, srgb in zip(pair, (True, False), strict=True))
            for pair in images
        ]  # fmt: skip
        self._arrays[albedo] = (key, array, mesh_layers, images)
        return array, mesh_layers

    def release(self) -> None:
        for held in self._arrays.values():
            held[1].release()
        self._arrays.clear()
        if self._packed is not None:
            release_all(self._packed[1:3])
            self._packed = None
        for entry in self._uploads.values():
            release_all(entry)
        self._uploads.clear()
        release_all([e.texture for e in self._textures.values()], self.white)
        self._textures.clear()

    def draw(
        self,
        prog: moderngl.Program,
        scene: Scene,
        view_proj: np.ndarray,
        per_mesh=None,
        optional: tuple[str, ...] = (),
    ) -> None:
        """Draw every mesh with its transform and material uniforms (and the uniforms
        `per_mesh(index)` returns, if given; `optional`: those the program may lack)."""
        self.purge()
        for index, mesh in enumerate(scene.meshes):
            model = mesh.transform.astype(np.float64)
            normal_matrix = np.linalg.inv(model[:3, :3]).T
            material = mesh.material
            # A mirroring transform flips the winding: keep its front faces front.
            self.ctx.front_face = "cw" if np.linalg.det(model[:3, :3]) < 0 else "ccw"
            self.texture(material.texture).use(ALBEDO_UNIT)
            self.texture(material.lobe_image(), srgb=False).use(LOBE_UNIT)
            set_uniforms(
                prog,
                {
                    "u_model": model,
                    "u_normal_matrix": normal_matrix,
                    "u_view_proj": view_proj,
                    "u_albedo": material.shading_albedo(),
                    "u_albedo_tex": ALBEDO_UNIT,
                    "u_lobe_tex": LOBE_UNIT,
                    "u_two_sided": bool(material.two_sided),
                    "u_lobe": material.shading_lobe(),
                    **(per_mesh(index) if per_mesh else {}),
                },
                # Programs that shade no glossy light lack the lobe.
                optional=(*optional, "u_lobe", "u_lobe_tex"),
            )
            self._vao(prog, mesh).render(moderngl.TRIANGLES)
        self.ctx.front_face = "ccw"
