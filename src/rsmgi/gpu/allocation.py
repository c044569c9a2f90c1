"""GPU allocation failures as bad input: one line naming the setting that asked for too
much, and a clean context afterwards."""

from __future__ import annotations

from contextlib import contextmanager

import moderngl

from ..errors import InputError


@contextmanager
def guard(ctx: moderngl.Context, flag: str, value: object):
    try:
        yield
    except moderngl.Error as exc:
        reason = str(exc).strip().splitlines()[0]
        if "Compiler failed" in reason or "Linker failed" in reason:
            raise  # a shader of ours that does not build: a bug, not too large a setting
        drain_errors(ctx)  # leave the caller's context clean
        raise InputError(
            f"{flag}: {value} needs more than this GPU could allocate ({reason}); use less"
        ) from None
    check_gl(ctx, flag, value)


def drain_errors(ctx: moderngl.Context) -> None:
    for _ in range(16):  # GL keeps one flag per error kind; each read clears one
        if ctx.error == "GL_NO_ERROR":
            return


def check_gl(ctx: moderngl.Context, flag: str, value: object) -> None:
    error = ctx.error
    if error != "GL_NO_ERROR":
        drain_errors(ctx)
        raise InputError(f"{flag}: {value} failed on this GPU ({error}); use smaller sizes")
