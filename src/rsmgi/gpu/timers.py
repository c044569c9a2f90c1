"""Per-pass timing: GL timer queries on a GPU, wall clock around `finish()` in software."""

from __future__ import annotations

import time
from collections import defaultdict, deque
from contextlib import contextmanager

import moderngl

from .context import is_software


def _spare_queries(ctx: moderngl.Context) -> list[moderngl.Query]:
    """The context's pool of unused timer queries. moderngl 5.13 cannot delete a query
    (Query has no release()): a timer hands its queries back here when its renderer is
    released, and the context's next timer takes them, so that rebuilding renderers (the
    viewer does on every build-time change) does not leak queries. Kept on the context
    itself (`ctx.extra`), so that it dies with it."""
    if not isinstance(ctx.extra, dict):
        ctx.extra = {}
    return ctx.extra.setdefault("rsmgi.spare_queries", [])


class PassTimer:
    """Times named sections of a frame. Disabled timers cost nothing.

    On hardware the queries are read only by `collect()` after the frame, so no read-back
    stalls the frame itself; `collect_late(lag)` reads them `lag` frames later still, for
    a viewer that must not wait for the frame it just submitted.
    """

    def __init__(self, ctx: moderngl.Context, enabled: bool = False) -> None:
        self.ctx = ctx
        self.enabled = enabled
        self.wall = is_software(ctx)
        # This frame's sections: (name, query), or (name, ms) where timed by wall clock.
        self._pending: list[tuple[str, moderngl.Query | float]] = []
        self._frames: deque[list[tuple[str, moderngl.Query | float]]] = deque()
        self.samples: dict[str, list[float]] = defaultdict(list)
        self._pool = _spare_queries(ctx)  # shared by the context's timers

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
            self._pending.append((name, (time.perf_counter() - t0) * 1e3))
            return
        q = self._pool.pop() if self._pool else self.ctx.query(time=True)
        with q:
            yield
        self._pending.append((name, q))

    def _read(self, frame: list[tuple[str, moderngl.Query | float]]) -> dict[str, float]:
        times: dict[str, float] = defaultdict(float)
        for name, q in frame:
            if isinstance(q, float):
                ms = q
            else:
                ms = q.elapsed / 1e6
                self._pool.append(q)
            times[name] += ms
        return dict(times)

    def collect(self) -> None:
        """Read every frame's queries so far into `samples` (call between frames)."""
        for frame in self.collect_late(0):
            for name, ms in frame.items():
                self.samples[name].append(ms)

    def end_frame(self) -> None:
        """Close this frame's sections (read later): one sample per section and frame.
        The caller ends its frames, after any sections of its own (the viewer's window
        and panel follow the renderer's stages). Until 2026-12-15 (fourth session)
        `rsmgi bench` never did, so on a GPU it read all its frames as one sample."""
        if self._pending:
            self._frames.append(self._pending)
            self._pending = []

    def collect_late(self, lag: int) -> list[dict[str, float]]:
        """End this frame; read and return (oldest first) the frames that are more than
        `lag` frames old, as {section: ms} (not kept in `samples`)."""
        self.end_frame()
        done = []
        while len(self._frames) > lag:
            done.append(self._read(self._frames.popleft()))
        return done

    def reset(self) -> None:
        self.collect()
        self.samples.clear()

    def give_back(self) -> None:
        """Return every query to the context's spare pool (the renderer is released)."""
        for frame in [*self._frames, self._pending]:
            self._pool.extend(q for _, q in frame if not isinstance(q, float))
        self._frames.clear()
        self._pending = []
