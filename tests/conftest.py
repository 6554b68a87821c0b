"""Shared test fixtures: the one GL context, shared meshes, GL error checks."""
from __future__ import annotations

import os
from pathlib import Path

import pytest

os.environ.setdefault("PYOPENGL_PLATFORM", "egl")

import furscene._gl_platform  # noqa: E402,F401  (EGL before OpenGL loads)

SHARED_MESHES = Path(os.environ.get("FURSCENE_SHARED_MESHES",
                                    Path(__file__).resolve().parents[2] / "shared" / "meshes"))


def shared_mesh(name: str) -> Path:
    """Path of a mesh in ../shared/meshes, or skip the test when it is absent."""
    path = SHARED_MESHES / name
    if not path.is_file():
        pytest.skip(f"{path} not available (../shared is not part of a user's clone)")
    return path


@pytest.fixture(scope="session")
def gl():
    """The session's one offscreen renderer (and GL context); tests resize it."""
    from furscene.renderer import OffscreenRenderer

    r = OffscreenRenderer(64, 48, msaa=0, color_format="rgba32f")
    yield r
    r.delete()


@pytest.fixture(autouse=True)
def _no_gl_errors(request):
    """Fail a test that leaves a GL error behind."""
    yield
    if "gl" in request.fixturenames:
        from OpenGL import GL

        r = request.getfixturevalue("gl")
        r.activate()
        err = GL.glGetError()
        assert err == GL.GL_NO_ERROR, f"GL error 0x{err:x} left by the test"
