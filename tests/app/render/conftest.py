"""A headless GL context and the agent model, shared by the rendering tests."""

from __future__ import annotations

from collections.abc import Iterator

import moderngl
import pytest

from app.agent.model import AgentModel, build_agent
from app.errors import CommandError
from app.render.offscreen import OffscreenRenderer, create_headless_context


@pytest.fixture(scope="session")
def model() -> AgentModel:
    return build_agent()


@pytest.fixture(scope="session")
def gl_context() -> Iterator[moderngl.Context]:
    try:
        ctx = create_headless_context()
    except CommandError as error:
        pytest.skip(f"no EGL OpenGL context: {error}")
    yield ctx
    ctx.release()


@pytest.fixture(scope="session")
def offscreen(model: AgentModel, gl_context: moderngl.Context) -> OffscreenRenderer:
    return OffscreenRenderer(model, (320, 180), ctx=gl_context)
