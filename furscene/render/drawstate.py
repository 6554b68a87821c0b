"""The few GL switches every furry object's pass sets, given to the GL only when they change.

Each pass of each object sets its cull mode, fill mode, blending and depth writes. With many objects
of the same kind these are the same values again and again, and each call is a trip through
PyOpenGL (argument conversion, an error check). :class:`DrawState` remembers what it last set and
skips a call that would set the same value. It knows only what went through it: the renderer
:meth:`DrawState.forget` s everything at the start of the furry part of a frame and after every draw
of pyrender's own (which sets these itself), so a value the GL holds is never assumed.
"""
from __future__ import annotations

from . import _gl_platform  # noqa: F401  (chooses EGL before OpenGL loads)
from OpenGL import GL

__all__ = ["DrawState", "OVER"]

OVER = (GL.GL_SRC_ALPHA, GL.GL_ONE_MINUS_SRC_ALPHA, GL.GL_ONE, GL.GL_ONE_MINUS_SRC_ALPHA)
"""Blend factors of "over": colour over the frame, coverage accumulated in alpha."""


class DrawState:
    """Cull, fill, blend and depth-write state, set through here (see the module docstring)."""

    def __init__(self) -> None:
        self._held: dict = {}
        self.calls = 0
        """GL calls made through it (tests count them)."""

    def forget(self) -> None:
        """Assume nothing about the GL's state any more (something else may have changed it)."""
        self._held.clear()

    def _set(self, what, value) -> bool:
        if self._held.get(what, self) == value:
            return False
        self._held[what] = value
        self.calls += 1
        return True

    def first(self, what) -> bool:
        """True the first time ``what`` (a hashable) is asked since it was last :meth:`drop` ped or all
        was forgotten: for a call whose effect lasts (a VAO's attributes taken off)."""
        return self._set(what, True)

    def drop(self, *what) -> None:
        """Forget each of ``what`` (its effect was undone)."""
        for w in what:
            self._held.pop(w, None)

    def cull(self, double_sided: bool) -> None:
        """Both sides drawn, or back faces culled."""
        if self._set("cull", bool(double_sided)):
            if double_sided:
                GL.glDisable(GL.GL_CULL_FACE)
            else:
                GL.glEnable(GL.GL_CULL_FACE)
                GL.glCullFace(GL.GL_BACK)

    def fill(self) -> None:
        """Filled polygons, both faces."""
        if self._set("fill", True):
            GL.glPolygonMode(GL.GL_FRONT_AND_BACK, GL.GL_FILL)

    def depth_mask(self, on: bool) -> None:
        if self._set("depth mask", bool(on)):
            GL.glDepthMask(GL.GL_TRUE if on else GL.GL_FALSE)

    def blend(self, factors=None) -> None:
        """Blending off (None), or on with ``factors`` (glBlendFuncSeparate's four)."""
        if self._set("blend", factors is not None):
            (GL.glEnable if factors is not None else GL.glDisable)(GL.GL_BLEND)
        if factors is not None and self._set("blend factors", tuple(factors)):
            GL.glBlendFuncSeparate(*factors)

    def over(self) -> None:
        """Blended "over" (:data:`OVER`), depth tested, not written."""
        self.blend(OVER)
        self.depth_mask(False)

    def opaque(self) -> None:
        """No blending, depth written."""
        self.blend(None)
        self.depth_mask(True)
