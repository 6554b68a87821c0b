"""The interactive viewer: ``furscene view MESH``, a pyglet 2 window.

The window draws with the same :class:`furscene.render.renderer.FurRenderer` as
``furscene render``: each frame the fur is rendered into the renderer's own
framebuffer at scene time ``t``, optionally run through a post pass (the
:attr:`Viewer.post_pass` hook, where the blur goes), and blitted 1:1 to the
window; pyglet then draws the text overlay on top. The same camera, time and
parameters therefore give the same image as ``furscene render``.

Window code is optional: nothing imports this module except the ``view``
command, and it imports pyglet and OpenGL only when a viewer is made, after
:func:`prepare_platform` has bound both to the window system (GLX under X11;
EGL with ``headless=True``), because PyOpenGL and pyglet each choose their
platform once, at their first import.

Controls are the table :data:`KEY_BINDINGS` (key -> description, action); the
on-screen help is generated from it, so adding a key is one line there.
"""
from __future__ import annotations

import dataclasses
import math
import os
import statistics
import sys
import time as _time
from collections import deque
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Optional, Tuple

import numpy as np

from ..fur.params import FurParams, ParameterError
from .trackball import Trackball

__all__ = ["Viewer", "KeyBinding", "KEY_BINDINGS", "MOUSE_HELP", "COLOR_PRESETS", "help_text",
           "prepare_platform", "run_view"]

_FIELDS = frozenset(f.name for f in dataclasses.fields(FurParams))


# ---------------------------------------------------------------- platform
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


# ---------------------------------------------------------------- controls
@dataclass(frozen=True)
class KeyBinding:
    """One key of the viewer.

    Attributes
    ----------
    key : str
        pyglet key symbol name (``pyglet.window.key.symbol_string``), e.g. ``"UP"``.
    label : str
        The key as the help shows it.
    description : str
        What it does, for the help.
    action : callable
        ``action(viewer)``.
    params : tuple of str
        The :class:`FurParams` fields it changes (checked to exist).
    """

    key: str
    label: str
    description: str
    action: Callable[["Viewer"], None]
    params: Tuple[str, ...] = ()

    def __post_init__(self):
        missing = [p for p in self.params if p not in _FIELDS]
        if missing:
            raise ParameterError(f"key {self.label} is bound to unknown fur parameter {missing[0]!r}")


COLOR_PRESETS = (
    # name, base colour (skin), tip colour; linear RGB
    ("grey", (0.32, 0.32, 0.32), (0.78, 0.78, 0.78)),  # the report's; FurParams' default
    ("fox", (0.30, 0.09, 0.02), (0.90, 0.52, 0.22)),
    ("arctic", (0.55, 0.58, 0.62), (0.96, 0.97, 0.99)),
    ("black", (0.02, 0.02, 0.025), (0.22, 0.20, 0.19)),
    ("golden", (0.28, 0.16, 0.05), (0.95, 0.80, 0.45)),
)
"""Colour presets cycled by ``C``: (name, base_color, tip_color)."""


def _add(name: str, delta: float, lo: float, hi: float):
    def action(v: "Viewer") -> None:
        value = getattr(v.params, name) + delta
        v.set_params(**{name: type(delta)(min(max(value, lo), hi))})
    return action, (name,)


def _scale(name: str, factor: float, lo: float, hi: float):
    def action(v: "Viewer") -> None:
        v.set_params(**{name: min(max(getattr(v.params, name) * factor, lo), hi)})
    return action, (name,)


def _toggle(name: str):
    def action(v: "Viewer") -> None:
        v.set_params(**{name: not getattr(v.params, name)})
    return action, (name,)


def _cycle(name: str, choices: Tuple[str, ...]):
    for c in choices:  # fail at import on a choice FurParams does not take
        FurParams(**{name: c})

    def action(v: "Viewer") -> None:
        current = getattr(v.params, name)
        k = choices.index(current) + 1 if current in choices else 0
        v.set_params(**{name: choices[k % len(choices)]})
    return action, (name,)


def _next_colors(v: "Viewer") -> None:
    v.next_color_preset()


# Ranges are what stays usable on a software renderer, inside FurParams' limits.
KEY_BINDINGS: Tuple[KeyBinding, ...] = (
    KeyBinding("UP", "Up", "more layers (+2)", *_add("layers", 2, 1, 256)),
    KeyBinding("DOWN", "Down", "fewer layers (-2)", *_add("layers", -2, 1, 256)),
    KeyBinding("RIGHT", "Right", "higher frequency (x1.1)", *_scale("frequency", 1.1, 5.0, 5000.0)),
    KeyBinding("LEFT", "Left", "lower frequency (/1.1)", *_scale("frequency", 1 / 1.1, 5.0, 5000.0)),
    KeyBinding("BRACKETRIGHT", "]", "longer fur (x1.15)", *_scale("length", 1.15, 0.005, 1.0)),
    KeyBinding("BRACKETLEFT", "[", "shorter fur (/1.15)", *_scale("length", 1 / 1.15, 0.005, 1.0)),
    KeyBinding("W", "W", "wind on/off", *_toggle("wind")),
    KeyBinding("PERIOD", ".", "stronger wind (+0.1 rad)", *_add("wind_strength", 0.1, 0.0, 3.0)),
    KeyBinding("COMMA", ",", "weaker wind (-0.1 rad)", *_add("wind_strength", -0.1, 0.0, 3.0)),
    KeyBinding("N", "N", "noise on/off", *_toggle("noise")),
    KeyBinding("F", "F", "silhouette: none / fins / polygon",
               *_cycle("silhouette", ("none", "fins", "polygon"))),
    KeyBinding("A", "A", "anti-aliasing on/off", *_toggle("aa")),
    KeyBinding("B", "B", "blur: off / full / edges", lambda v: v.cycle_blur()),
    KeyBinding("C", "C", "next colour preset", _next_colors, ("base_color", "tip_color")),
    KeyBinding("R", "R", "reset view", lambda v: v.reset_view()),
    KeyBinding("S", "S", "screenshot to PNG", lambda v: v.screenshot()),
    KeyBinding("SPACE", "Space", "pause / resume time", lambda v: v.toggle_pause()),
    KeyBinding("H", "H", "help on/off", lambda v: v.toggle_help()),
    KeyBinding("Q", "Q", "quit", lambda v: v.close()),
    KeyBinding("ESCAPE", "Esc", "quit", lambda v: v.close()),
    # a new fur switch is one line: KeyBinding("X", "X", "feature on/off", *_toggle("feature")),
)
"""Every key of the viewer; the on-screen help lists them in this order."""

MOUSE_HELP = (
    ("drag", "rotate (trackball about the object)"),
    ("shift-drag / right-drag", "pan"),
    ("scroll", "zoom"),
)
"""The mouse controls, as the help lists them."""

def help_text() -> str:
    """The on-screen help: every key of :data:`KEY_BINDINGS` and every mouse control."""
    rows = [(b.label, b.description) for b in KEY_BINDINGS] + list(MOUSE_HELP)
    pad = max(len(k) for k, _ in rows)
    return "\n".join(["furscene view: controls"] + [f"{k.ljust(pad)}  {d}" for k, d in rows])


FRAME_WINDOW = 30
"""Frames the on-screen frame time and fps are the median of."""

BLUR_CYCLE = (None, "full", "edges")
"""What ``B`` cycles through: no post pass, then :class:`furscene.render.post.BlurPass` modes."""
BLUR_RADIUS = None
"""Blur radius of the viewer's blur pass, pixels (3 sigma); None: :func:`furscene.render.post.default_radius`."""


# ---------------------------------------------------------------- viewer
class Viewer:
    """A window showing one furry mesh, with trackball, keys and overlay.

    Parameters
    ----------
    mesh : str, path, trimesh.Trimesh or MeshData
        Anything :func:`furscene.geometry.loading.load_mesh` takes.
    params : FurParams, optional
    width, height : int
        Window size in pixels (the window is resizable).
    headless : bool
        Use pyglet's headless EGL window (no display, no input events).
    msaa : int
        Multisample count of the renderer (0: off, as ``furscene render``).
    visible : bool
        Show the window (False still renders).
    screenshot_dir : path
        Where the ``S`` key saves ``furscene_view_NNN.png``.

    Attributes
    ----------
    time : float
        Scene time in seconds; the clock advances it unless :attr:`paused`.
    post_pass : callable or None
        The post-processing hook (the blur pass goes here), see :meth:`draw_frame`.
    exit_screenshot : str or None
        Where :meth:`close` saves the last frame shown.
    """

    def __init__(self, mesh="teapot", params: Optional[FurParams] = None, width: int = 640,
                 height: int = 480, *, headless: bool = False, msaa: int = 0, visible: bool = True,
                 screenshot_dir=".", caption: Optional[str] = None):
        params = FurParams() if params is None else params
        if not isinstance(params, FurParams):
            raise ParameterError(f"params must be FurParams, got {type(params).__name__}")
        pyglet = prepare_platform(headless)
        from ..geometry.loading import load_mesh
        from ..geometry.meshdata import MeshData
        from ..render.renderer import check_size

        check_size(width, height)
        mesh = mesh if isinstance(mesh, MeshData) else load_mesh(mesh)
        self._pyglet = pyglet
        self.window = pyglet.window.Window(width, height, resizable=True, visible=visible,
                                           caption=caption or f"furscene view: {mesh.name}")
        self.window.switch_to()
        # every GL object is made now that the window's context is current:
        # PyOpenGL (renderer, pyrender) draws into whatever context is current
        from OpenGL import GL

        from ..eval.lod import default_lod
        from ..render.renderer import FurRenderer
        from ..render.scene import default_scene

        self._GL = GL
        fbw, fbh = self._framebuffer_size()
        self.mesh = mesh
        self.scene, self.fur = default_scene(mesh, params, fbw, fbh)
        self.camera_node = self.scene.main_camera_node
        self.camera = self.camera_node.camera
        self.renderer = FurRenderer(fbw, fbh, msaa=msaa, lod=default_lod())
        home = self.scene.get_pose(self.camera_node)
        self.trackball = Trackball(home, mesh.center, self.window.get_size(), self.camera.yfov)
        self._home_clip = (self.camera.znear, self.camera.zfar, params.length)
        self._shown_pose = home.copy()
        self.time = 0.0
        self.paused = False
        self.show_help = False
        self.post_pass: Optional[Callable] = None
        self._post_target = None
        self.blur_mode: Optional[str] = None
        self.blur_radius = BLUR_RADIUS
        self._blur = None
        self.exit_screenshot: Optional[str] = None
        self.screenshot_dir = Path(screenshot_dir)
        self.frame_times_ms: deque = deque(maxlen=FRAME_WINDOW)
        self._stamps: deque = deque(maxlen=FRAME_WINDOW + 1)
        self._message: Tuple[str, float] = ("", 0.0)
        self._preset = next((i for i, (_, b, t) in enumerate(COLOR_PRESETS)
                             if b == params.base_color and t == params.tip_color), -1)
        self._closed = False
        self._keys = {b.key: b for b in KEY_BINDINGS}
        self._make_overlay()
        self.window.push_handlers(self)
        pyglet.clock.schedule_interval(self.tick, 1.0 / 60.0)

    # -- state --------------------------------------------------------------
    @property
    def params(self) -> FurParams:
        """The fur parameters shown."""
        return self.fur.params

    def set_params(self, **changes) -> FurParams:
        """Change fur parameters (validated); uniforms change at once, switches
        rebuild their shader once, on the next frame."""
        self.fur.params = self.fur.params.replace(**changes)
        return self.fur.params

    def next_color_preset(self) -> str:
        """Switch to the next of :data:`COLOR_PRESETS`; returns its name."""
        self._preset = (self._preset + 1) % len(COLOR_PRESETS)
        name, base, tip = COLOR_PRESETS[self._preset]
        self.set_params(base_color=base, tip_color=tip)
        return name

    @property
    def color_preset(self) -> str:
        return COLOR_PRESETS[self._preset][0] if self._preset >= 0 else "custom"

    def reset_view(self) -> None:
        self.trackball.reset()

    def toggle_pause(self) -> None:
        self.paused = not self.paused

    def toggle_help(self) -> None:
        self.show_help = not self.show_help

    def cycle_blur(self) -> Optional[str]:
        """Next of :data:`BLUR_CYCLE`; the blur runs as the :attr:`post_pass`. Returns the mode."""
        mode = BLUR_CYCLE[(BLUR_CYCLE.index(self.blur_mode) + 1) % len(BLUR_CYCLE)]
        if mode is not None and self._blur is None:
            try:
                from ..render.post import BlurPass
            except ImportError:  # the viewer does not need the post module to run
                self._message = ("no blur pass in this furscene", _time.perf_counter() + 3.0)
                mode = None
            else:
                self._blur = BlurPass(self.renderer.program_cache)
        self.blur_mode = mode
        self.post_pass = None if mode is None else self._blur_pass
        return mode

    def _blur_pass(self, renderer, target) -> None:
        from ..render.post import default_radius

        # None: the same default as furscene render's, for the mode and size shown
        radius = self.blur_radius if self.blur_radius is not None else default_radius(self.blur_mode,
                                                                                       renderer.height)
        self._blur.apply(renderer.color_texture, renderer.depth_texture, renderer.width, renderer.height,
                         self.blur_mode, radius, target.id, background=self.scene.bg_color)

    def tick(self, dt: float) -> None:
        """The clock's callback: advance :attr:`time` by ``dt`` unless paused."""
        if not self.paused:
            self.time += dt

    @property
    def frame_time_ms(self) -> float:
        """Median render + finish time of the last :data:`FRAME_WINDOW` frames (ms; nan before any)."""
        return statistics.median(self.frame_times_ms) if self.frame_times_ms else math.nan

    @property
    def fps(self) -> float:
        """Frames per second, from the median interval between the last frames shown."""
        if len(self._stamps) < 2:
            return math.nan
        s = list(self._stamps)
        return 1.0 / max(statistics.median(b - a for a, b in zip(s, s[1:])), 1e-9)

    # -- frame --------------------------------------------------------------
    def draw_frame(self) -> None:
        """Render the fur at :attr:`time`, show it, draw the overlay (no buffer swap).

        With a :attr:`post_pass` set (the blur hook), it is called as
        ``post_pass(renderer, target)`` after the fur is rendered: ``target``
        is a ``pyglet.image.Framebuffer`` the size of the renderer's image,
        with an RGBA16F colour texture, bound as the draw framebuffer; the pass
        reads ``renderer.color_texture`` (and ``renderer.depth_texture``) and
        must fill ``target``, which is then shown instead of the fur image.
        """
        GL = self._GL
        self.window.switch_to()
        self._sync_camera()
        t0 = _time.perf_counter()
        self.renderer.draw(self.scene, time=self.time)
        GL.glFinish()
        self.frame_times_ms.append((_time.perf_counter() - t0) * 1e3)
        self._stamps.append(_time.perf_counter())
        src = self.renderer.framebuffer
        if self.post_pass is not None:  # POST PASS HOOK (blur): see the docstring
            target = self._post_framebuffer()
            target.bind()
            GL.glViewport(0, 0, self.renderer.width, self.renderer.height)
            self.post_pass(self.renderer, target)
            src = target.id
        self._blit(src)
        self._draw_overlay()

    def on_draw(self):
        if not self._closed:
            self.draw_frame()

    def shown_image(self) -> np.ndarray:
        """The last frame shown, without the overlay: (H, W, 4) float32
        display-encoded RGBA, top row first."""
        if self.renderer.stats.frames == 0:
            self.draw_frame()
        if self.post_pass is None or self._post_target is None:
            return self.renderer.read()
        GL = self._GL
        fb, w, h = self._post_target[0], self.renderer.width, self.renderer.height
        GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, fb.id)
        GL.glPixelStorei(GL.GL_PACK_ALIGNMENT, 1)
        buf = GL.glReadPixels(0, 0, w, h, GL.GL_RGBA, GL.GL_FLOAT)
        GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, 0)
        return np.ascontiguousarray(np.frombuffer(buf, np.float32).reshape(h, w, 4)[::-1])

    def read_window(self) -> np.ndarray:
        """What the window's framebuffer holds now, overlay included:
        (H, W, 3) uint8, top row first (read before the buffer swap)."""
        GL = self._GL
        w, h = self._framebuffer_size()
        GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, 0)
        GL.glPixelStorei(GL.GL_PACK_ALIGNMENT, 1)
        buf = GL.glReadPixels(0, 0, w, h, GL.GL_RGB, GL.GL_UNSIGNED_BYTE)
        return np.ascontiguousarray(np.frombuffer(buf, np.uint8).reshape(h, w, 3)[::-1])

    def save_image(self, path) -> str:
        """Write the last frame shown (no overlay) to ``path`` (.png or .npy)."""
        from ..io.imageio import write_image

        write_image(path, self.shown_image(), alpha=True)
        return str(path)

    def screenshot(self) -> str:
        """Save the last frame shown as the next free ``furscene_view_NNN.png``."""
        k = 1
        while (self.screenshot_dir / f"furscene_view_{k:03d}.png").exists():
            k += 1
        path = self.save_image(self.screenshot_dir / f"furscene_view_{k:03d}.png")
        print(f"furscene view: saved {path}")
        self._message = (f"saved {path}", _time.perf_counter() + 3.0)
        return path

    # -- run and close -----------------------------------------------------
    def run(self, quit_after: Optional[float] = None) -> None:
        """Enter pyglet's event loop; with ``quit_after``, close after that many seconds."""
        if quit_after is not None:
            self._pyglet.clock.schedule_once(lambda dt: self.close(), quit_after)
        self._pyglet.app.run()

    def close(self) -> None:
        """Save :attr:`exit_screenshot` if set, free the GL objects, close the window."""
        if self._closed:
            return
        self.window.switch_to()
        if self.exit_screenshot:
            self.save_image(self.exit_screenshot)
        self._closed = True
        self._pyglet.clock.unschedule(self.tick)
        if self._post_target is not None:
            self._post_target[0].delete()
            self._post_target = None
        if self._blur is not None:
            self._blur.delete()
        self.renderer.delete()
        self.window.close()

    @property
    def closed(self) -> bool:
        return self._closed

    # -- events -------------------------------------------------------------
    def on_key_press(self, symbol, modifiers):
        from pyglet.window import key

        binding = self._keys.get(key.symbol_string(symbol))
        if binding is None:
            return None
        binding.action(self)
        return True  # handled: stops pyglet's default (Escape closes without cleanup)

    def on_mouse_drag(self, x, y, dx, dy, buttons, modifiers):
        from pyglet.window import key, mouse

        if buttons & (mouse.RIGHT | mouse.MIDDLE) or (buttons & mouse.LEFT and modifiers & key.MOD_SHIFT):
            self.trackball.pan(dx, dy)
        elif buttons & mouse.LEFT:
            self.trackball.rotate(x - dx, y - dy, x, y)
        return True

    def on_mouse_scroll(self, x, y, scroll_x, scroll_y):
        self.trackball.scroll(scroll_y)
        return True

    def on_resize(self, width, height):
        fbw, fbh = self._framebuffer_size()
        self.renderer.resize(fbw, fbh)
        self.camera.aspectRatio = fbw / fbh
        self.trackball.resize(max(width, 1), max(height, 1))
        self._layout_overlay()
        # None: pyglet's own handler still sets the viewport and text projection

    def on_close(self):
        self.close()
        return True

    # -- internals ----------------------------------------------------------
    def _framebuffer_size(self) -> Tuple[int, int]:
        w, h = self.window.get_framebuffer_size()
        return max(int(w), 1), max(int(h), 1)

    def _sync_camera(self) -> None:
        pose = self.trackball.pose
        params = self.params
        near, far, length = self._home_clip
        if not np.array_equal(pose, self._shown_pose):
            self.scene.set_pose(self.camera_node, pose)
            self._shown_pose = pose.copy()
        if not (np.array_equal(pose, self.trackball.home_pose) and params.length == length):
            # clip planes hug the fur as frame_camera's do (kept exactly at home,
            # so the default view matches `furscene render` bit for bit)
            d = float(np.linalg.norm(pose[:3, 3] - self.mesh.center))
            r = self.mesh.radius * (1.0 + params.length)
            near, far = max(d - 2.0 * r, d * 1e-3), d + 2.0 * r
        if (self.camera.znear, self.camera.zfar) != (near, far):
            self.camera.znear, self.camera.zfar = near, far

    def _post_framebuffer(self):
        pyglet = self._pyglet
        w, h = self.renderer.width, self.renderer.height
        if self._post_target is None or self._post_target[1].width != w or self._post_target[1].height != h:
            if self._post_target is not None:
                self._post_target[0].delete()
            from pyglet.gl import GL_RGBA16F

            tex = pyglet.image.Texture.create(w, h, internalformat=GL_RGBA16F)
            fb = pyglet.image.Framebuffer()
            fb.attach_texture(tex)
            fb.unbind()
            self._post_target = (fb, tex)
        return self._post_target[0]

    def _blit(self, src: int) -> None:
        GL = self._GL
        w, h = self._framebuffer_size()
        rw, rh = self.renderer.width, self.renderer.height
        GL.glBindFramebuffer(GL.GL_DRAW_FRAMEBUFFER, 0)
        GL.glViewport(0, 0, w, h)
        GL.glClearColor(0.0, 0.0, 0.0, 1.0)
        GL.glClear(GL.GL_COLOR_BUFFER_BIT | GL.GL_DEPTH_BUFFER_BIT)
        GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, src)
        # 1:1, never scaled: a frame of the old size (before on_resize) is
        # shown unstretched
        GL.glBlitFramebuffer(0, 0, rw, rh, 0, 0, rw, rh, GL.GL_COLOR_BUFFER_BIT, GL.GL_NEAREST)
        GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, 0)

    def _make_overlay(self) -> None:
        pyglet = self._pyglet
        self._batch = pyglet.graphics.Batch()
        self._help_batch = pyglet.graphics.Batch()
        font = {"font_name": ["DejaVu Sans Mono", "Menlo", "Consolas", "Courier New"], "font_size": 10}
        # wide enough never to wrap: a narrow window clips the lines, the
        # overlay keeps its three lines
        self._status = pyglet.text.Label("", x=8, y=0, anchor_y="top", multiline=True, width=4000,
                                         color=(255, 255, 255, 255), batch=self._batch, **font)
        self._help_bg = pyglet.shapes.Rectangle(0, 0, 10, 10, color=(0, 0, 0, 190), batch=self._help_batch)
        self._status.text = self.status_text()
        # one size smaller: the whole table fits a 640x480 window
        self._help = pyglet.text.Label(help_text(), x=0, y=0, anchor_y="top", multiline=True, width=4000,
                                       color=(255, 230, 140, 255), batch=self._help_batch,
                                       **{**font, "font_size": 9})
        self._layout_overlay()

    def status_text(self) -> str:
        """The on-screen status: frame time, fps and the parameters shown."""
        p = self.params
        ms, fps = self.frame_time_ms, self.fps
        wind = f"on {p.wind_strength:.2f}" if p.wind else "off"
        msg = self._message[0] if _time.perf_counter() < self._message[1] else "H: help"
        on = {True: "on", False: "off"}
        return (f"{ms:.1f} ms/frame  {fps:.1f} fps  {self.renderer.width}x{self.renderer.height}  "
                f"t {self.time:.2f}{' paused' if self.paused else ''}  |  {msg}\n"
                f"layers {p.layers}  freq {p.frequency:.0f}  length {p.length:.3f}  wind {wind}  "
                f"noise {on[p.noise]}\n"
                f"silhouette {p.silhouette}  aa {on[p.aa]}  blur {self.blur_mode or 'off'}  "
                f"colours {self.color_preset}")

    def _layout_overlay(self) -> None:
        w, h = self.window.get_size()
        self._status.x, self._status.y = 8, h - 6
        top = h - self.overlay_height  # the box starts below the status lines
        self._help.x, self._help.y = 16, top - 8
        self._help_bg.x, self._help_bg.y = 8, max(top - self._help.content_height - 16, 0)
        self._help_bg.width = min(self._help.content_width + 16, max(w - 16, 1))
        self._help_bg.height = max(min(self._help.content_height + 16, top), 1)

    @property
    def overlay_height(self) -> int:
        """Pixel rows the status lines cover at the top of the window."""
        return int(self._status.content_height) + 8

    def _draw_overlay(self) -> None:
        GL = self._GL
        GL.glDisable(GL.GL_DEPTH_TEST)
        GL.glDisable(GL.GL_CULL_FACE)
        GL.glBindVertexArray(0)
        GL.glUseProgram(0)
        text = self.status_text()
        if text != self._status.text:
            self._status.text = text
        self._batch.draw()
        if self.show_help:
            self._help_batch.draw()

    def __repr__(self) -> str:
        w, h = self.window.get_size()
        return (f"Viewer(mesh={self.mesh.name!r}, size={w}x{h}, time={self.time:.3f}, "
                f"paused={self.paused}, params={self.params!r})")


# ---------------------------------------------------------------- command
def run_view(args) -> int:
    """The ``furscene view`` command (``args`` from :func:`furscene.app.cli.build_parser`)."""
    quit_after = args.quit_after
    if quit_after is not None and not (math.isfinite(quit_after) and quit_after >= 0):
        raise ParameterError(f"quit-after must be a finite number of seconds >= 0, got {quit_after!r}")
    if args.headless and quit_after is None:
        raise ParameterError("--headless gets no input events: give --quit-after SECONDS")
    if args.screenshot:
        from ..io.imageio import check_output_path

        check_output_path(args.screenshot)
    prepare_platform(args.headless)
    from .cli import params_from_args

    viewer = Viewer(args.mesh, params_from_args(args), *args.size, headless=args.headless)
    # the same blur as furscene render's --blur / --blur-radius (radius
    # height / 24 unless given, as FurRenderer.effective_blur_radius)
    viewer.blur_radius = getattr(args, "blur_radius", None)   # None: furscene render's default
    while viewer.blur_mode != (None if getattr(args, "blur", "none") == "none" else args.blur):
        viewer.cycle_blur()
    viewer.exit_screenshot = args.screenshot
    viewer.run(quit_after=quit_after)
    if quit_after is not None:
        print(f"furscene view: {viewer.renderer.stats.frames} frames, frame time "
              f"{viewer.frame_time_ms:.1f} ms (median of the last {len(viewer.frame_times_ms)}; "
              f"min {min(viewer.frame_times_ms, default=math.nan):.1f}), "
              f"{viewer.fps:.1f} fps, {viewer.renderer.renderer_name}"
              + (f", saved {args.screenshot}" if args.screenshot else ""))
    return 0
