"""The window side of the viewer: platform binding, the text overlay, and moving pixels.

Kept apart from :class:`furscene.app.viewer.Viewer` so the viewer reads as
state and events; everything here takes the GL module and pyglet it is given,
imported only once :func:`prepare_platform` has bound them.
"""
from __future__ import annotations

import math
import os
import sys
import time
from typing import Callable, Optional, Tuple

import numpy as np

from ..fur.params import ParameterError

__all__ = ["prepare_platform", "Overlay", "STATUS_PERIOD_S", "Presenter", "post_target", "blit", "copy", "read_float",
           "read_window_rgb"]


def prepare_platform(headless: bool = False):
    """Bind PyOpenGL and pyglet to the window system, before either is imported.

    Parameters
    ----------
    headless : bool
        True: pyglet's headless (EGL) windows and PyOpenGL on EGL, no display
        needed. False: a real window; under X11 both use GLX.

    Returns
    -------
    module
        ``pyglet``, with ``pyglet.window`` imported.

    Raises
    ------
    ParameterError
        No display for a window, or OpenGL/pyglet already bound to another
        platform in this process.
    """
    gl_loaded = "OpenGL.platform" in sys.modules
    if gl_loaded:
        import OpenGL.platform

        is_egl = type(OpenGL.platform.PLATFORM).__name__ == "EGLPlatform"
        if is_egl != headless:
            want = "EGL" if headless else "the window system's (GLX)"
            raise ParameterError(
                f"the viewer needs PyOpenGL on {want} platform, but OpenGL was already imported "
                f"with platform {type(OpenGL.platform.PLATFORM).__name__}: run the viewer in a fresh process")
    if headless:
        if not gl_loaded:
            os.environ["PYOPENGL_PLATFORM"] = "egl"
    else:
        if sys.platform.startswith("linux") and not os.environ.get("DISPLAY"):
            raise ParameterError("no display to open a window on: DISPLAY is not set "
                                 "(run under X or xvfb-run, or use --headless)")
        if not gl_loaded:
            # the window's context is GLX: a PYOPENGL_PLATFORM=egl meant for
            # headless scripts would send every GL call to no context
            if os.environ.get("PYOPENGL_PLATFORM") == "egl":
                del os.environ["PYOPENGL_PLATFORM"]
            os.environ["FURSCENE_HEADLESS"] = "0"  # read by furscene.render._gl_platform
    import pyglet

    if "pyglet.window" in sys.modules and bool(pyglet.options["headless"]) != headless:
        raise ParameterError(f"pyglet.window was already imported with headless={pyglet.options['headless']}: "
                             "run the viewer in a fresh process")
    pyglet.options["headless"] = headless
    # the window's own context is the only one; no hidden shadow window
    pyglet.options["shadow_window"] = False
    import pyglet.window

    return pyglet


STATUS_PERIOD_S = 0.25
"""Shortest time between two layouts of the status lines when only their live numbers changed."""


def _steady(status: str) -> list:
    # the status without its second line, the one that changes every frame
    lines = status.split("\n")
    return lines[:1] + lines[2:]


class Overlay:
    """The status lines at the top of the window and the help box below them."""

    def __init__(self, pyglet, window, help_text: str, status: str = ""):
        self.window = window
        self._batch = pyglet.graphics.Batch()
        self._help_batch = pyglet.graphics.Batch()
        font = {"font_name": ["DejaVu Sans Mono", "Menlo", "Consolas", "Courier New"], "font_size": 10}
        # wide enough never to wrap: a narrow window clips the lines, the
        # overlay keeps its three lines
        self._status = pyglet.text.Label(status, x=8, y=0, anchor_y="top", multiline=True, width=4000,
                                         color=(255, 255, 255, 255), batch=self._batch, **font)
        self._help_bg = pyglet.shapes.Rectangle(0, 0, 10, 10, color=(0, 0, 0, 190), batch=self._help_batch)
        self._laid_out = -math.inf      # when the status label was last laid out (seconds)
        # one size smaller: the whole table fits a 640x480 window
        self._help = pyglet.text.Label(help_text, x=0, y=0, anchor_y="top", multiline=True, width=4000,
                                       color=(255, 230, 140, 255), batch=self._help_batch,
                                       **{**font, "font_size": 9})
        self.layout()

    @property
    def height(self) -> int:
        """Pixel rows the status lines cover at the top of the window."""
        return int(self._status.content_height) + 8

    def layout(self) -> None:
        w, h = self.window.get_size()
        self._status.x, self._status.y = 8, h - 6
        top = h - self.height  # the box starts below the status lines
        self._help.x, self._help.y = 16, top - 8
        self._help_bg.x, self._help_bg.y = 8, max(top - self._help.content_height - 16, 0)
        self._help_bg.width = min(self._help.content_width + 16, max(w - 16, 1))
        self._help_bg.height = max(min(self._help.content_height + 16, top), 1)

    def draw(self, GL, status: str, show_help: bool, moving: bool = False, now: Optional[float] = None) -> None:
        """Draw the status lines (``status``) and the help box. While ``moving``, a change of the
        status's second line alone (frame time, fps, scene time, message) is laid out at most every
        :data:`STATUS_PERIOD_S` (``now``: seconds, default ``time.perf_counter()``): pyglet lays the
        whole label out again on each change, which costs about as much as a moving frame's render
        on llvmpipe."""
        GL.glDisable(GL.GL_DEPTH_TEST)
        GL.glDisable(GL.GL_CULL_FACE)
        GL.glBindVertexArray(0)
        GL.glUseProgram(0)
        now = (time.perf_counter() if now is None else now) if moving else None
        if status != self._status.text and (now is None or now - self._laid_out >= STATUS_PERIOD_S
                                            or _steady(status) != _steady(self._status.text)):
            self._status.text = status
            self._laid_out = -math.inf if now is None else now
        self._batch.draw()
        if show_help:
            self._help_batch.draw()


class Presenter:
    """Puts rendered frames in the window: the post pass's target, the stretch of a
    reduced-scale frame to the window (linear), and reading back what was shown."""

    def __init__(self, pyglet, GL):
        self._pyglet, self._GL = pyglet, GL
        self.post: Optional[tuple] = None        # (framebuffer, texture) the post pass fills
        self._upscaled: Optional[tuple] = None   # full-size copy of a reduced-scale frame, for read-backs
        self._shown: Tuple[int, Tuple[int, int], Tuple[int, int]] = (0, (1, 1), (1, 1))
        self.after_show: Optional[Callable[[], None]] = None
        """Called once each frame is in the window, before the overlay (dragshots' captures)."""

    def run_post(self, hook, renderer) -> int:
        """Run ``hook(renderer, target)`` into a target of the renderer's size; returns its framebuffer."""
        self.post = post_target(self._pyglet, self.post, renderer.width, renderer.height)
        target = self.post[0]
        target.bind()
        self._GL.glViewport(0, 0, renderer.width, renderer.height)
        hook(renderer, target)
        return target.id

    def show(self, src: int, size: Tuple[int, int], full_size: Tuple[int, int],
             window_size: Tuple[int, int]) -> None:
        """Blit framebuffer ``src`` (``size``) to the window, covering ``full_size`` pixels."""
        self._shown = (src, size, full_size)
        blit(self._GL, src, window_size, size, full_size)
        if self.after_show is not None:
            self.after_show()

    def read(self, renderer) -> np.ndarray:
        """The last frame shown, at its full size: (H, W, 4) float32, top row first."""
        src, size, (fw, fh) = self._shown
        if size != (fw, fh):  # stretched as the window shows it
            self._upscaled = post_target(self._pyglet, self._upscaled, fw, fh)
            copy(self._GL, src, self._upscaled[0].id, size, (fw, fh))
            src = self._upscaled[0].id
        elif src == renderer.framebuffer:
            return renderer.read()
        return read_float(self._GL, src, fw, fh)

    def delete(self) -> None:
        for target in (self.post, self._upscaled):
            if target is not None:
                target[0].delete()
        self.post = self._upscaled = None


def post_target(pyglet, old: Optional[tuple], width: int, height: int) -> tuple:
    """``(framebuffer, texture)``: an RGBA16F pyglet framebuffer of this size (``old`` kept if it fits)."""
    if old is not None and old[1].width == width and old[1].height == height:
        return old
    if old is not None:
        old[0].delete()
    from pyglet.gl import GL_RGBA16F

    tex = pyglet.image.Texture.create(width, height, internalformat=GL_RGBA16F)
    fb = pyglet.image.Framebuffer()
    fb.attach_texture(tex)
    fb.unbind()
    return fb, tex


def blit(GL, src: int, window_size: Tuple[int, int], image_size: Tuple[int, int],
         shown_size: Optional[Tuple[int, int]] = None) -> None:
    """Copy framebuffer ``src`` to the window's, over black, covering ``shown_size`` pixels
    (default ``image_size``: 1:1, so a frame of the old size, before on_resize, is shown
    unstretched). A reduced-scale frame is stretched to its full size with linear filtering.
    The window is cleared first even when the copy covers it: without the clear a moving frame
    in a real window on llvmpipe cost more, not less (the cheapest rung's work 33-35 ms without
    it against 18-22 with it, docs/drag.md; presumably the driver then keeps the old contents)."""
    (w, h), (rw, rh) = window_size, image_size
    sw, sh = image_size if shown_size is None else shown_size
    GL.glBindFramebuffer(GL.GL_DRAW_FRAMEBUFFER, 0)
    GL.glViewport(0, 0, w, h)
    GL.glClearColor(0.0, 0.0, 0.0, 1.0)
    GL.glClear(GL.GL_COLOR_BUFFER_BIT | GL.GL_DEPTH_BUFFER_BIT)
    copy(GL, src, 0, (rw, rh), (sw, sh))
    GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, 0)


def copy(GL, src: int, dst: int, src_size: Tuple[int, int], dst_size: Tuple[int, int]) -> None:
    """Blit the colour of framebuffer ``src`` into ``dst`` (0: the window), scaled linearly
    when the sizes differ (the cheap upsample of a reduced-scale frame), 1:1 otherwise."""
    (rw, rh), (dw, dh) = src_size, dst_size
    GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, src)
    GL.glBindFramebuffer(GL.GL_DRAW_FRAMEBUFFER, dst)
    filt = GL.GL_NEAREST if (rw, rh) == (dw, dh) else GL.GL_LINEAR
    GL.glBlitFramebuffer(0, 0, rw, rh, 0, 0, dw, dh, GL.GL_COLOR_BUFFER_BIT, filt)


def read_float(GL, fb: int, width: int, height: int) -> np.ndarray:
    """Framebuffer ``fb`` as (H, W, 4) float32, top row first."""
    GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, fb)
    GL.glPixelStorei(GL.GL_PACK_ALIGNMENT, 1)
    buf = GL.glReadPixels(0, 0, width, height, GL.GL_RGBA, GL.GL_FLOAT)
    GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, 0)
    return np.ascontiguousarray(np.frombuffer(buf, np.float32).reshape(height, width, 4)[::-1])


def read_window_rgb(GL, width: int, height: int) -> np.ndarray:
    """The window's framebuffer as (H, W, 3) uint8, top row first (read before the buffer swap)."""
    GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, 0)
    GL.glPixelStorei(GL.GL_PACK_ALIGNMENT, 1)
    buf = GL.glReadPixels(0, 0, width, height, GL.GL_RGB, GL.GL_UNSIGNED_BYTE)
    return np.ascontiguousarray(np.frombuffer(buf, np.uint8).reshape(height, width, 3)[::-1])
