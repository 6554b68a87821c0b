"""Shared test fixtures: the one GL context, shared meshes, GL error checks."""
from __future__ import annotations

import os
from pathlib import Path

import pytest

os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
# the user's own frame-time calibration (furscene bench --quick) must not change what tests see,
# nor may a test write into it: an empty cache of the session's own (CLI subprocesses inherit it)
import tempfile  # noqa: E402
os.environ["FURSCENE_CACHE_DIR"] = tempfile.mkdtemp(prefix="furscene-test-cache-")

import furscene.render._gl_platform  # noqa: E402,F401  (EGL before OpenGL loads)

SHARED_MESHES = Path(os.environ.get("FURSCENE_SHARED_MESHES",
                                    Path(__file__).resolve().parents[2] / "shared" / "meshes"))


def shared_mesh(name: str) -> Path:
    """Path of a mesh in ../shared/meshes, or skip the test when it is absent."""
    path = SHARED_MESHES / name
    if not path.is_file():
        pytest.skip(f"{path} not available (../shared is not part of a user's clone)")
    return path


@pytest.fixture(scope="session")
def _gl_session():
    from furscene import OffscreenRenderer

    r = OffscreenRenderer(64, 48, msaa=0, color_format="rgba32f")
    yield r
    r.delete()




@pytest.fixture
def gl(_gl_session):
    """The session's one offscreen renderer (and GL context), made current; tests resize it.

    A test that leaves a GL error behind fails.
    """
    from OpenGL import GL

    _gl_session.activate()
    _gl_session._only_layer = None      # a test's layer_only (tests/diagnostics.py) ends with it
    yield _gl_session
    _gl_session.activate()
    err = GL.glGetError()
    assert err == GL.GL_NO_ERROR, f"GL error 0x{err:x} left by the test"
