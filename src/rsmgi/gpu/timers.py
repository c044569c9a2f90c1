"""Per-pass timing: GL timer queries on a GPU, wall clock around `finish()` in software."""

from __future__ import annotations

import time
from collections import defaultdict
from contextlib import contextmanager

import moderngl

from .context import is_software


class PassTimer:
    """Times named sections of a frame. Disabled timers cost nothing.

    On hardware the queries are read only by `collect()` after the frame, so no read-back
    stalls the frame itself.
    """

    def __init__(self, ctx: moderngl.Context, enabled: bool = False) -> None:
        self.ctx = ctx
        self.enabled = enabled
        self.wall = is_software(ctx)
        self._pending: list[tuple[str, moderngl.Query]] = []
        self.samples: dict[str, list[float]] = defaultdict(list)
        self._pool: list[moderngl.Query] = []

    @property
    def method(self) -> str:
        return "wall clock + glFinish" if self.wall else "GL_TIME_ELAPSED queries"

    @contextmanager
    def section(self, name: str):
        if not self.enabled:
            yield
            return
        if self.wall:
            self.ctx.finish()
            t0 = time.perf_counter()
            yield
            self.ctx.finish()
            self.samples[name].append((time.perf_counter() - t0) * 1e3)
            return
        q = self._pool.pop() if self._pool else self.ctx.query(time=True)
        with q:
            yield
        self._pending.append((name, q))

    def collect(self) -> None:
        """Read the finished frame's queries (call between frames)."""
        for name, q in self._pending:
            self.samples[name].append(q.elapsed / 1e6)
            self._pool.append(q)
        self._pending.clear()

    def reset(self) -> None:
        self.collect()
        self.samples.clear()
