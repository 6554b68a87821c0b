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

The viewer is state and drawing; its parts each do one job and are its
attributes, called by their own names: :attr:`Viewer.controls` (input: the
window sends it the key and mouse events), :attr:`Viewer.capture`
(screenshots, recordings, HUD messages), :attr:`Viewer.blur` (the ``B`` key's
post pass) and :attr:`Viewer.frame_stats`.
"""
from __future__ import annotations

import math
import os
import time as _time
from typing import Callable, Optional, Sequence, Tuple

import numpy as np

from ..fur.params import FurParams, ParameterError
from .adaptive import DEFAULT_BUDGET_MS, Adaptive, FrameLog, check_budget
from .blur import BLUR_CYCLE, BLUR_RADIUS, BlurControl
from .capture import RECORD_FPS, Capture
from .controls import Controls
from .framestats import FRAME_WINDOW, FrameStats
from .keys import COLOR_PRESETS, KEY_BINDINGS, MOUSE_HELP, KeyBinding, help_text, status_text
from .trackball import Trackball
from .window import Overlay, Presenter, prepare_platform, read_window_rgb

__all__ = ["Viewer", "KeyBinding", "KEY_BINDINGS", "MOUSE_HELP", "COLOR_PRESETS", "help_text",
           "prepare_platform", "run_view", "FRAME_WINDOW", "BLUR_CYCLE", "BLUR_RADIUS"]


def _check_background(bg) -> Tuple[float, float, float]:
    bg = tuple(float(c) for c in bg)
    if len(bg) != 3 or not all(math.isfinite(c) and 0.0 <= c <= 1.0 for c in bg):
        raise ParameterError(f"background colour must be R,G,B each in [0, 1], got {bg!r}")
    return bg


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
        Where the ``S`` key saves ``furscene_view_NNN.png`` and ``V`` records ``furscene_view_NNN.gif``.
    background : (r, g, b), optional
        Opaque display-encoded background; default transparent (black in the window).
    adaptive : bool
        While the user drags, zooms or changes a parameter, draw cheaper frames (render scale,
        layers, the march, no blur) chosen from the measured frame times against ``budget_ms``;
        full quality again :data:`furscene.app.adaptive.SETTLE_S` after the input stops.
        False: every frame at full quality.
    budget_ms : float
        Frame time the moving frames aim at (default 1000/24: 24 fps).
    frame_log : path, optional
        Write one tab-separated line per frame (time, work, interval, quality) there.
    animation : str or int, optional
        The glTF animation to play (a name or an index); default the file's first, if it has any.
        P switches to the next (then the rest pose), Space pauses.

    Attributes
    ----------
    time : float
        Scene time in seconds; the clock advances it unless :attr:`paused`.
    post_pass : callable or None
        The post-processing hook (the blur pass goes here), see :meth:`draw_frame`.
    exit_screenshot : str or None
        Where :meth:`close` saves the last frame shown.
    controls, capture, blur, frame_stats
        The parts: :class:`~furscene.app.controls.Controls` (input, what a drag turns),
        :class:`~furscene.app.capture.Capture`, :class:`~furscene.app.blur.BlurControl`,
        :class:`~furscene.app.framestats.FrameStats`.
    """

    def __init__(self, mesh="teapot", params: Optional[FurParams] = None, width: int = 640,
                 height: int = 480, *, headless: bool = False, msaa: int = 0, visible: bool = True,
                 screenshot_dir=".", caption: Optional[str] = None,
                 background: Optional[Sequence[float]] = None, adaptive: bool = True,
                 budget_ms: float = DEFAULT_BUDGET_MS, frame_log=None, animation=None):
        params = FurParams() if params is None else params
        self.adaptive = Adaptive(check_budget(budget_ms), enabled=adaptive)
        bg = (0.0, 0.0, 0.0, 0.0) if background is None else (*_check_background(background), 1.0)
        if not isinstance(params, FurParams):
            raise ParameterError(f"params must be FurParams, got {type(params).__name__}")
        pyglet = prepare_platform(headless)
        from ..geometry.gltf_rig import AnimatedMesh, load_animated
        from ..geometry.meshdata import MeshData
        from ..render.renderer import check_size

        check_size(width, height)
        animated = mesh if isinstance(mesh, AnimatedMesh) else \
            AnimatedMesh(mesh, None) if isinstance(mesh, MeshData) else load_animated(mesh)
        mesh = animated.mesh
        self._pyglet = pyglet
        self.window = pyglet.window.Window(width, height, resizable=True, visible=visible,
                                           caption=caption or f"furscene view: {mesh.name}")
        self.window.switch_to()
        # every GL object is made now that the window's context is current:
        # PyOpenGL (renderer, pyrender) draws into whatever context is current
        from OpenGL import GL

        from ..eval.renderers import make_renderer
        from ..render.scene import default_scene

        self._GL = GL
        fbw, fbh = self._framebuffer_size()
        self.mesh = mesh
        self._params = params      # the user's; the fur node gets the rung's (see draw_frame)
        self._full_size = (fbw, fbh)
        self.scene, self.fur = default_scene(animated, params, fbw, fbh, bg_color=bg)
        if animated.animations or animation is not None:
            self.fur.play(0 if animation is None else animation)   # a ParameterError names the ones there are
        self.camera_node = self.scene.main_camera_node
        self.camera = self.camera_node.camera
        self.renderer = make_renderer(fbw, fbh, offscreen=False, msaa=msaa)   # in the window's context
        home = self.scene.get_pose(self.camera_node)
        self.trackball = Trackball(home, mesh.center, self.window.get_size(), self.camera.yfov)
        self.time = 0.0
        self.paused = False
        self.show_help = False
        self.post_pass: Optional[Callable] = None
        self.presenter = Presenter(pyglet, GL)
        self.exit_screenshot: Optional[str] = None
        self.capture = Capture(screenshot_dir, still=self._still)
        self.blur = BlurControl(self.renderer, self.scene)
        self.frame_stats = FrameStats(FRAME_WINDOW)
        self.controls = Controls(self)
        self._closed = False
        self._frame_log = None if frame_log is None else FrameLog(frame_log, self.adaptive)
        self._overlay = Overlay(pyglet, self.window, help_text(), self.status_text())
        self.window.push_handlers(self, self.controls)   # window events here, input to the controls
        pyglet.clock.schedule_interval(self.tick, 1.0 / 60.0)

    # -- state --------------------------------------------------------------
    @property
    def params(self) -> FurParams:
        """The user's fur parameters (full quality draws exactly these)."""
        return self._params

    def set_params(self, **changes) -> FurParams:
        """Change fur parameters (validated); uniforms change at once, switches
        rebuild their shader once, on the next frame. Counts as input (adaptive quality)."""
        self._params = self._params.replace(**changes)
        self.fur.params = self.adaptive.quality.params(self._params)
        self.adaptive.note_input()
        return self._params

    def toggle_pause(self) -> None:
        self.paused = not self.paused

    def toggle_help(self) -> None:
        self.show_help = not self.show_help

    def cycle_blur(self) -> Optional[str]:
        """Next of :data:`BLUR_CYCLE`; the blur runs as the :attr:`post_pass`. Returns the mode."""
        mode = self.blur.cycle()
        self.post_pass = None if mode is None else self.blur
        return mode

    def tick(self, dt: float) -> None:
        """The clock's callback: advance :attr:`time` by ``dt`` unless paused."""
        if not self.paused:
            self.time += dt

    # -- frame --------------------------------------------------------------
    def draw_frame(self, full: bool = False) -> None:
        """Render the fur at :attr:`time`, show it, draw the overlay (no buffer swap).

        The quality is :attr:`adaptive`'s rung (``full``: full quality regardless): a
        reduced render scale is stretched to the window with linear filtering.

        With a :attr:`post_pass` set (the blur hook), it is called as
        ``post_pass(renderer, target)`` after the fur is rendered: ``target``
        is a ``pyglet.image.Framebuffer`` the size of the renderer's image,
        with an RGBA16F colour texture, bound as the draw framebuffer; the pass
        reads ``renderer.color_texture`` (and ``renderer.depth_texture``) and
        must fill ``target``, which is then shown instead of the fur image.
        """
        GL = self._GL
        self.window.switch_to()
        t0 = _time.perf_counter()
        quality = self.adaptive.begin_frame(full)
        shown = self.adaptive.shown_params(self._params)
        if shown != self.fur.params:
            self.fur.params = shown
        self.renderer.resize(*quality.size(*self._full_size))
        self.controls.sync_camera()
        self.renderer.draw(self.scene, time=self.time)
        GL.glFinish()
        stamp = _time.perf_counter()
        self.frame_stats.add((stamp - t0) * 1e3, stamp, full=self.adaptive.kind == "full")
        src = self.renderer.framebuffer
        # the blur is skipped while moving; another post-pass hook still runs
        if self.post_pass is not None and (quality.blur or self.post_pass is not self.blur):
            src = self.presenter.run_post(self.post_pass, self.renderer)
        size = (self.renderer.width, self.renderer.height)
        self.presenter.show(src, size, self._full_size, self._framebuffer_size())
        if self.capture.recording:  # the frame without the overlay, as a screenshot
            self.capture.frame(self.shown_image(), stamp)
        self._overlay.draw(GL, self.status_text(), self.show_help, moving=self.adaptive.kind == "moving")
        work, interval = self.adaptive.end_frame(t0, _time.perf_counter())
        if self._frame_log is not None:
            self._frame_log.write(t0, work, interval, self.adaptive.kind, size, self.adaptive.label(self._params))

    def on_draw(self):
        if not self._closed:
            self.draw_frame()

    def shown_image(self) -> np.ndarray:
        """The last frame shown, without the overlay: (H, W, 4) float32
        display-encoded RGBA, top row first."""
        if self.renderer.stats.frames == 0:
            self.draw_frame()
        return self.presenter.read(self.renderer)

    def read_window(self) -> np.ndarray:
        """What the window's framebuffer holds now, overlay included:
        (H, W, 3) uint8, top row first (read before the buffer swap)."""
        return read_window_rgb(self._GL, *self._framebuffer_size())

    def _still(self) -> np.ndarray:
        """What a screenshot saves: the last frame shown, a moving one first redrawn at full
        quality, so a saved image is always full quality."""
        if self.adaptive.kind != "full":
            self.draw_frame(full=True)
        return self.shown_image()

    # -- run and close -----------------------------------------------------
    def run(self, quit_after: Optional[float] = None) -> None:
        """Enter pyglet's event loop; with ``quit_after``, close after that many seconds.
        Interrupted (Ctrl-C), a recording is dropped: no partial file."""
        if quit_after is not None:
            self._pyglet.clock.schedule_once(lambda dt: self.close(), quit_after)
        try:
            self._pyglet.app.run()
        except BaseException:
            self.capture.abort()
            raise

    def close(self) -> None:
        """Save :attr:`exit_screenshot` if set, free the GL objects, close the window."""
        if self._closed:
            return
        self.window.switch_to()
        if self.exit_screenshot:
            self.capture.save_image(self.exit_screenshot)
        self.capture.stop()
        self._closed = True
        self._pyglet.clock.unschedule(self.tick)
        self.presenter.delete()
        self.blur.delete()
        if self._frame_log is not None:
            self._frame_log.close()
        self.renderer.delete()
        self.window.close()

    @property
    def closed(self) -> bool:
        return self._closed

    # -- window events (input events: controls) -------------------------------
    def on_resize(self, width, height):
        fbw, fbh = self._framebuffer_size()
        if self.capture.recording and (fbw, fbh) != self._full_size:
            self.capture.stop()  # one file holds one frame size
        self._full_size = (fbw, fbh)
        self.renderer.resize(*self.adaptive.quality.size(fbw, fbh))
        self.camera.aspectRatio = fbw / fbh
        self.trackball.resize(max(width, 1), max(height, 1))
        self._overlay.layout()
        # None: pyglet's own handler still sets the viewport and text projection

    def on_close(self):
        self.close()
        return True

    # -- internals ----------------------------------------------------------
    def _framebuffer_size(self) -> Tuple[int, int]:
        w, h = self.window.get_framebuffer_size()
        return max(int(w), 1), max(int(h), 1)

    def status_text(self) -> str:
        """The on-screen status: the quality shown, frame time, fps and the parameters."""
        return status_text(self)

    @property
    def full_size(self) -> Tuple[int, int]:
        """The window's framebuffer size: what full quality renders and every frame is shown at."""
        return self._full_size

    @property
    def overlay_height(self) -> int:
        """Pixel rows the status lines cover at the top of the window."""
        return self._overlay.height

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
    budget_ms = check_budget(getattr(args, "budget_ms", DEFAULT_BUDGET_MS))
    frame_log = getattr(args, "frame_log", None)
    if frame_log:
        try:   # an unwritable path fails now, before the window opens
            open(frame_log, "w").close()
        except OSError as exc:
            raise ParameterError(f"cannot write --frame-log {frame_log}: {exc.strerror or exc}") from None
    capture_moving = getattr(args, "capture_moving", None)
    if capture_moving and os.path.exists(capture_moving) and not os.path.isdir(capture_moving):
        raise ParameterError(f"capture-moving must be a folder, got the file {capture_moving}")
    if args.screenshot:
        from ..io.imageio import check_output_path

        check_output_path(args.screenshot)
    record = getattr(args, "record", None)
    if record:
        from ..io.animation import check_animation_path

        check_animation_path(record, RECORD_FPS)
    background = getattr(args, "background", None)
    if background is not None:
        _check_background(background)
    prepare_platform(args.headless)
    from .options import params_from_args, warn_inert_options

    params = params_from_args(args)
    warn_inert_options(params, getattr(args, "given", {}))
    viewer = Viewer(args.mesh, params, *args.size, headless=args.headless,
                    background=background, adaptive=getattr(args, "adaptive", True), budget_ms=budget_ms,
                    frame_log=frame_log, animation=getattr(args, "animation", None))
    if capture_moving:   # some moving frames and their views, for dragbench's FLIP
        from .dragshots import MovingCapture

        viewer.presenter.after_show = MovingCapture(capture_moving, viewer)
    # the same blur as furscene render's --blur / --blur-radius (radius
    # height / 24 unless given, as FurRenderer.effective_blur_radius)
    viewer.blur.radius = getattr(args, "blur_radius", None)   # None: furscene render's default
    while viewer.blur.mode != (None if getattr(args, "blur", "none") == "none" else args.blur):
        viewer.cycle_blur()
    viewer.exit_screenshot = args.screenshot
    if record:
        viewer.capture.start(record)
    viewer.run(quit_after=quit_after)
    if quit_after is not None:
        print(f"furscene view: {viewer.renderer.stats.frames} frames, frame time "
              f"{viewer.frame_stats.summary()} (median ms of the last of each kind, how many), "
              f"{viewer.frame_stats.fps:.1f} fps, {viewer.renderer.renderer_name}"
              + (f", saved {args.screenshot}" if args.screenshot else "")
              + (f", recorded {record}" if record else ""))
    return 0
