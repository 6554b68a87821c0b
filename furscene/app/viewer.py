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

import math
import statistics
import time as _time
from collections import deque
from typing import Callable, Optional, Sequence, Tuple

import numpy as np

from ..fur.params import FurParams, ParameterError
from .adaptive import DEFAULT_BUDGET_MS, Adaptive, FrameLog, check_budget
from .capture import RECORD_FPS, Capture
from .keys import COLOR_PRESETS, KEY_BINDINGS, MOUSE_HELP, KeyBinding, help_text, status_text
from .trackball import Trackball
from .window import Overlay, Presenter, prepare_platform, read_window_rgb

__all__ = ["Viewer", "KeyBinding", "KEY_BINDINGS", "MOUSE_HELP", "COLOR_PRESETS", "help_text",
           "prepare_platform", "run_view"]

FRAME_WINDOW = 30
"""Frames the on-screen frame time and fps are the median of."""


BLUR_CYCLE = (None, "full", "edges")
"""What ``B`` cycles through: no post pass, then :class:`furscene.render.post.BlurPass` modes."""
BLUR_RADIUS = None
"""Blur radius of the viewer's blur pass, pixels (3 sigma); None: :func:`furscene.render.post.default_radius`."""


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
                 screenshot_dir=".", caption: Optional[str] = None,
                 background: Optional[Sequence[float]] = None, adaptive: bool = True,
                 budget_ms: float = DEFAULT_BUDGET_MS, frame_log=None):
        params = FurParams() if params is None else params
        self.adaptive = Adaptive(check_budget(budget_ms), enabled=adaptive)
        bg = (0.0, 0.0, 0.0, 0.0) if background is None else (*_check_background(background), 1.0)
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
        self._params = params      # the user's; the fur node gets the rung's (see draw_frame)
        self._full_size = (fbw, fbh)
        self.scene, self.fur = default_scene(mesh, params, fbw, fbh, bg_color=bg)
        self.camera_node = self.scene.main_camera_node
        self.camera = self.camera_node.camera
        self.renderer = FurRenderer(fbw, fbh, msaa=msaa, lod=default_lod())
        home = self.scene.get_pose(self.camera_node)
        self.trackball = Trackball(home, mesh.center, self.window.get_size(), self.camera.yfov)
        self._home_clip = (self.camera.znear, self.camera.zfar, params.length)
        self._shown_pose = home.copy()
        self.time = 0.0
        self.turn_object = False
        """A drag turns the object instead of orbiting the camera (key O)."""
        self.paused = False
        self.show_help = False
        self.post_pass: Optional[Callable] = None
        self.presenter = Presenter(pyglet, GL)
        self.blur_mode: Optional[str] = None
        self.blur_radius = BLUR_RADIUS
        self._blur = None
        self.exit_screenshot: Optional[str] = None
        self.capture = Capture(screenshot_dir)
        self.frame_times_ms: deque = deque(maxlen=FRAME_WINDOW)
        self._stamps: deque = deque(maxlen=FRAME_WINDOW + 1)
        self._preset = next((i for i, (_, b, t) in enumerate(COLOR_PRESETS)
                             if b == params.base_color and t == params.tip_color), -1)
        self._closed = False
        self._keys = {b.key: b for b in KEY_BINDINGS}
        self._frame_log = None if frame_log is None else FrameLog(frame_log, self.adaptive)
        self._overlay = Overlay(pyglet, self.window, help_text(), self.status_text())
        self.window.push_handlers(self)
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
        self.scene.set_pose(self.fur, np.eye(4))
        self.adaptive.note_input()

    def toggle_turn_object(self) -> bool:
        """Switch what a drag turns: the camera (orbit, the default) or the object (its fur lags
        with secondary motion, ``FurParams(stiffness=...)``)."""
        self.turn_object = not self.turn_object
        self.capture.say("drag turns the object" if self.turn_object else "drag orbits the camera", 2.0)
        return self.turn_object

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
                self.capture.say("no blur pass in this furscene")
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
        shown = quality.params(self._params)
        if shown != self.fur.params:
            self.fur.params = shown
        self.renderer.resize(*quality.size(*self._full_size))
        self._sync_camera()
        self.renderer.draw(self.scene, time=self.time)
        GL.glFinish()
        self.frame_times_ms.append((_time.perf_counter() - t0) * 1e3)
        stamp = _time.perf_counter()
        self._stamps.append(stamp)
        src = self.renderer.framebuffer
        # the blur is skipped while moving; another post-pass hook still runs
        if self.post_pass is not None and (quality.blur or self.post_pass != self._blur_pass):
            src = self.presenter.run_post(self.post_pass, self.renderer)
        size = (self.renderer.width, self.renderer.height)
        self.presenter.show(src, size, self._full_size, self._framebuffer_size())
        if self.capture.recording:  # the frame without the overlay, as a screenshot
            self.capture.frame(self.shown_image(), stamp)
        self._overlay.draw(GL, self.status_text(), self.show_help)
        work, interval = self.adaptive.end_frame(t0, _time.perf_counter())
        if self._frame_log is not None:
            self._frame_log.write(t0, work, interval, self.adaptive.kind, size, quality.label(self._params))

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

    def save_image(self, path) -> str:
        """Write the last frame shown (no overlay) to ``path`` (.png or .npy); a moving
        frame is first redrawn at full quality, so a saved image is always full quality."""
        from ..io.imageio import write_image

        if self.adaptive.kind != "full":
            self.draw_frame(full=True)

        write_image(path, self.shown_image(), alpha=True)
        return str(path)

    def screenshot(self) -> str:
        """Save the last frame shown as the next free ``furscene_view_NNN.png``."""
        return self.capture.saved(self.save_image(self.capture.next_free("png")))

    # -- recording (the frames shown, at their real times) ---------------------
    @property
    def recording(self) -> bool:
        return self.capture.recording

    @property
    def recording_path(self) -> Optional[str]:
        return self.capture.recording_path

    def start_recording(self, path=None) -> str:
        """Record each frame shown from now on (no overlay; real frame times) to ``path``
        (.gif, .webp, .mp4; default the next free ``furscene_view_NNN.gif``)."""
        return self.capture.start(path)

    def stop_recording(self) -> Optional[str]:
        """Write the recording; returns its path, None if none."""
        return self.capture.stop()

    def toggle_recording(self) -> None:
        if self.capture.recording:
            self.capture.stop()
        else:
            self.capture.start()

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
            self.save_image(self.exit_screenshot)
        self.stop_recording()
        self._closed = True
        self._pyglet.clock.unschedule(self.tick)
        self.presenter.delete()
        if self._blur is not None:
            self._blur.delete()
        if self._frame_log is not None:
            self._frame_log.close()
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
        elif buttons & mouse.LEFT and self.turn_object:
            from .trackball import turn_object

            R = self.trackball.drag_rotation(x - dx, y - dy, x, y)
            pose = self.scene.get_pose(self.fur)
            center = (pose @ np.append(self.mesh.center, 1.0))[:3]
            self.scene.set_pose(self.fur, turn_object(pose, center, self.scene.get_pose(self.camera_node), R))
        elif buttons & mouse.LEFT:
            self.trackball.rotate(x - dx, y - dy, x, y)
        self.adaptive.note_input()
        return True

    def on_mouse_scroll(self, x, y, scroll_x, scroll_y):
        self.trackball.scroll(scroll_y)
        self.adaptive.note_input()
        return True

    def on_resize(self, width, height):
        fbw, fbh = self._framebuffer_size()
        if self.capture.recording and (fbw, fbh) != self._full_size:
            self.stop_recording()  # one file holds one frame size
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

    def _sync_camera(self) -> None:
        pose = self.trackball.pose
        if not np.array_equal(pose, self._shown_pose):
            self.scene.set_pose(self.camera_node, pose)
            self._shown_pose = pose.copy()
        near, far = self.trackball.clip_planes(self.mesh.center, self.mesh.radius, self.params.length,
                                                self._home_clip)
        if (self.camera.znear, self.camera.zfar) != (near, far):
            self.camera.znear, self.camera.zfar = near, far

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
    from .options import params_from_args

    viewer = Viewer(args.mesh, params_from_args(args), *args.size, headless=args.headless,
                    background=background, adaptive=getattr(args, "adaptive", True), budget_ms=budget_ms,
                    frame_log=frame_log)
    # the same blur as furscene render's --blur / --blur-radius (radius
    # height / 24 unless given, as FurRenderer.effective_blur_radius)
    viewer.blur_radius = getattr(args, "blur_radius", None)   # None: furscene render's default
    while viewer.blur_mode != (None if getattr(args, "blur", "none") == "none" else args.blur):
        viewer.cycle_blur()
    viewer.exit_screenshot = args.screenshot
    if record:
        viewer.start_recording(record)
    viewer.run(quit_after=quit_after)
    if quit_after is not None:
        print(f"furscene view: {viewer.renderer.stats.frames} frames, frame time "
              f"{viewer.frame_time_ms:.1f} ms (median of the last {len(viewer.frame_times_ms)}; "
              f"min {min(viewer.frame_times_ms, default=math.nan):.1f}), "
              f"{viewer.fps:.1f} fps, {viewer.renderer.renderer_name}"
              + (f", saved {args.screenshot}" if args.screenshot else "")
              + (f", recorded {record}" if record else ""))
    return 0
