"""One EGL context for the whole session; every GPU test checks ctx.error before and after."""

from __future__ import annotations

import pytest

from rsmgi.gpu import create_context


@pytest.fixture(scope="session")
def gl_context():
    ctx = create_context()
    yield ctx
    ctx.release()


@pytest.fixture
def ctx(gl_context):
    assert gl_context.error == "GL_NO_ERROR", "a GL error was left by an earlier test"
    yield gl_context
    assert gl_context.error == "GL_NO_ERROR"
