"""Releasing GPU objects: every pass owns what it creates, and its owner releases it.

moderngl objects are not freed by Python's garbage collector (the context's gc_mode is
left to the user), so a renderer walks its passes and releases every GL object it finds
in their attributes, containers and dataclasses, exactly once.
"""

from __future__ import annotations

import moderngl

GL_TYPES = (
    moderngl.Buffer,
    moderngl.Texture,
    moderngl.TextureArray,
    moderngl.Texture3D,
    moderngl.TextureCube,
    moderngl.Framebuffer,
    moderngl.Renderbuffer,
    moderngl.Program,
    moderngl.ComputeShader,
    moderngl.VertexArray,
    moderngl.Query,
    moderngl.Sampler,
)


OWNERS = ("rsmgi.passes", "rsmgi.gpu", "rsmgi.pipeline")  # whose attributes are walked


def release_all(*owners: object) -> int:
    """Release every GL object reachable from `owners`; returns how many were released.
    The context itself is never released here."""
    seen: set[int] = set()
    count = 0
    stack = list(owners)
    while stack:
        obj = stack.pop()
        if obj is None or id(obj) in seen or isinstance(obj, str | bytes | int | float):
            continue
        seen.add(id(obj))
        if isinstance(obj, moderngl.Context):
            continue
        if isinstance(obj, GL_TYPES):
            obj.release()
            count += 1
        elif isinstance(obj, dict):
            stack.extend(obj.values())
        elif isinstance(obj, list | tuple | set):
            stack.extend(obj)
        elif hasattr(obj, "__dict__") and type(obj).__module__.startswith(OWNERS):
            stack.extend(vars(obj).values())
    return count
