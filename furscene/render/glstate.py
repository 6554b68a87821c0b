"""Save and restore the GL state a frame changes, so the caller's context is left as it was found."""
from __future__ import annotations

import contextlib

from . import _gl_platform  # noqa: F401  (chooses EGL before OpenGL loads)
from OpenGL import GL

__all__ = ["saved_state", "snapshot", "TEXTURE_UNITS"]

TEXTURE_UNITS = 5  # noise, coverage, the asset's colour, joints, the asset's glow
"""Texture units whose 2D bindings are saved (the fur and blur programs use units 0-3)."""

_CAPS = (GL.GL_BLEND, GL.GL_CULL_FACE, GL.GL_DEPTH_TEST, GL.GL_SCISSOR_TEST, GL.GL_MULTISAMPLE,
         GL.GL_RASTERIZER_DISCARD, GL.GL_STENCIL_TEST, GL.GL_POLYGON_OFFSET_FILL,
         GL.GL_SAMPLE_ALPHA_TO_COVERAGE, GL.GL_PROGRAM_POINT_SIZE)
_INTS = {name: getattr(GL, name) for name in (
    "GL_BLEND_SRC_RGB", "GL_BLEND_DST_RGB", "GL_BLEND_SRC_ALPHA", "GL_BLEND_DST_ALPHA",
    "GL_BLEND_EQUATION_RGB", "GL_BLEND_EQUATION_ALPHA", "GL_CULL_FACE_MODE", "GL_FRONT_FACE",
    "GL_DEPTH_FUNC", "GL_DEPTH_WRITEMASK", "GL_CURRENT_PROGRAM", "GL_VERTEX_ARRAY_BINDING",
    "GL_DRAW_FRAMEBUFFER_BINDING", "GL_READ_FRAMEBUFFER_BINDING", "GL_ARRAY_BUFFER_BINDING",
    "GL_RENDERBUFFER_BINDING", "GL_ACTIVE_TEXTURE", "GL_PACK_ALIGNMENT", "GL_UNPACK_ALIGNMENT")}
_VECTORS = {name: getattr(GL, name) for name in (
    "GL_VIEWPORT", "GL_SCISSOR_BOX", "GL_COLOR_CLEAR_VALUE", "GL_DEPTH_RANGE", "GL_COLOR_WRITEMASK",
    "GL_POLYGON_MODE", "GL_BLEND_COLOR")}


def _tuple(value):
    try:
        return tuple(float(v) for v in value)
    except TypeError:
        return (float(value),)


def snapshot() -> dict:
    """The saved parts of the current context's state, as plain numbers (for tests too)."""
    state = {f"cap {int(cap)}": bool(GL.glIsEnabled(cap)) for cap in _CAPS}
    for name, pname in _INTS.items():
        state[name] = int(GL.glGetIntegerv(pname))
    for name, pname in _VECTORS.items():
        state[name] = _tuple(GL.glGetFloatv(pname))
    active = state["GL_ACTIVE_TEXTURE"]
    for unit in range(TEXTURE_UNITS):
        GL.glActiveTexture(GL.GL_TEXTURE0 + unit)
        state[f"texture {unit}"] = int(GL.glGetIntegerv(GL.GL_TEXTURE_BINDING_2D))
    GL.glActiveTexture(active)
    return state


def _restore(state: dict) -> None:
    for cap in _CAPS:
        (GL.glEnable if state[f"cap {int(cap)}"] else GL.glDisable)(cap)
    GL.glBlendFuncSeparate(state["GL_BLEND_SRC_RGB"], state["GL_BLEND_DST_RGB"],
                           state["GL_BLEND_SRC_ALPHA"], state["GL_BLEND_DST_ALPHA"])
    GL.glBlendEquationSeparate(state["GL_BLEND_EQUATION_RGB"], state["GL_BLEND_EQUATION_ALPHA"])
    GL.glBlendColor(*state["GL_BLEND_COLOR"])
    GL.glCullFace(state["GL_CULL_FACE_MODE"])
    GL.glFrontFace(state["GL_FRONT_FACE"])
    GL.glDepthFunc(state["GL_DEPTH_FUNC"])
    GL.glDepthMask(GL.GL_TRUE if state["GL_DEPTH_WRITEMASK"] else GL.GL_FALSE)
    GL.glDepthRange(*state["GL_DEPTH_RANGE"])
    GL.glClearColor(*state["GL_COLOR_CLEAR_VALUE"])
    GL.glColorMask(*[GL.GL_TRUE if v else GL.GL_FALSE for v in state["GL_COLOR_WRITEMASK"]])
    GL.glPolygonMode(GL.GL_FRONT_AND_BACK, int(state["GL_POLYGON_MODE"][0]))
    GL.glViewport(*[int(v) for v in state["GL_VIEWPORT"]])
    GL.glScissor(*[int(v) for v in state["GL_SCISSOR_BOX"]])
    GL.glPixelStorei(GL.GL_PACK_ALIGNMENT, state["GL_PACK_ALIGNMENT"])
    GL.glPixelStorei(GL.GL_UNPACK_ALIGNMENT, state["GL_UNPACK_ALIGNMENT"])
    for unit in range(TEXTURE_UNITS):
        GL.glActiveTexture(GL.GL_TEXTURE0 + unit)
        GL.glBindTexture(GL.GL_TEXTURE_2D, state[f"texture {unit}"])
    GL.glActiveTexture(state["GL_ACTIVE_TEXTURE"])
    GL.glUseProgram(state["GL_CURRENT_PROGRAM"])
    GL.glBindVertexArray(state["GL_VERTEX_ARRAY_BINDING"])
    GL.glBindBuffer(GL.GL_ARRAY_BUFFER, state["GL_ARRAY_BUFFER_BINDING"])
    GL.glBindRenderbuffer(GL.GL_RENDERBUFFER, state["GL_RENDERBUFFER_BINDING"])
    GL.glBindFramebuffer(GL.GL_DRAW_FRAMEBUFFER, state["GL_DRAW_FRAMEBUFFER_BINDING"])
    GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, state["GL_READ_FRAMEBUFFER_BINDING"])


@contextlib.contextmanager
def saved_state():
    """Within the block change what you like; afterwards the saved state is back."""
    state = snapshot()
    try:
        yield state
    finally:
        _restore(state)
