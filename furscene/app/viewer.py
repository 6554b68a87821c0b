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
from pathlib import Path
from typing import Callable, Optional, Sequence, Tuple

import numpy as np

from ..fur.params import FurParams, ParameterError
from .keys import COLOR_PRESETS, KEY_BINDINGS, MOUSE_HELP, KeyBinding, help_text
from .trackball import Trackball
from .window import Overlay, blit, post_target, prepare_platform, read_float, read_window_rgb

__all__ = ["Viewer", "KeyBinding", "KEY_BINDINGS", "MOUSE_HELP", "COLOR_PRESETS", "help_text",
           "prepare_platform", "run_view"]

FRAME_WINDOW = 30
"""Frames the on-screen frame time and fps are the median of."""

RECORD_FPS = 30.0
"""Frame rate of an MP4 recording (GIF and WebP keep each frame's own time)."""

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
                 background: Optional[Sequence[float]] = None):
        params = FurParams() if params is None else params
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
        self.scene, self.fur = default_scene(mesh, params, fbw, fbh, bg_color=bg)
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
        self._recorder = None
        self.recording_path: Optional[str] = None
        self._keys = {b.key: b for b in KEY_BINDINGS}
        self._overlay = Overlay(pyglet, self.window, help_text(), self.status_text())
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
        stamp = _time.perf_counter()
        self._stamps.append(stamp)
        src = self.renderer.framebuffer
        if self.post_pass is not None:  # POST PASS HOOK (blur): see the docstring
            self._post_target = post_target(self._pyglet, self._post_target, self.renderer.width,
                                            self.renderer.height)
            target = self._post_target[0]
            target.bind()
            GL.glViewport(0, 0, self.renderer.width, self.renderer.height)
            self.post_pass(self.renderer, target)
            src = target.id
        blit(GL, src, self._framebuffer_size(), (self.renderer.width, self.renderer.height))
        if self._recorder is not None:  # the frame without the overlay, as a screenshot
            self._recorder.frame(self.shown_image(), stamp)
        self._overlay.draw(self._GL, self.status_text(), self.show_help)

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
        return read_float(self._GL, self._post_target[0].id, self.renderer.width, self.renderer.height)

    def read_window(self) -> np.ndarray:
        """What the window's framebuffer holds now, overlay included:
        (H, W, 3) uint8, top row first (read before the buffer swap)."""
        return read_window_rgb(self._GL, *self._framebuffer_size())

    def save_image(self, path) -> str:
        """Write the last frame shown (no overlay) to ``path`` (.png or .npy)."""
        from ..io.imageio import write_image

        write_image(path, self.shown_image(), alpha=True)
        return str(path)

    def _next_free(self, ext: str) -> Path:
        k = 1
        while (self.screenshot_dir / f"furscene_view_{k:03d}.{ext}").exists():
            k += 1
        return self.screenshot_dir / f"furscene_view_{k:03d}.{ext}"

    def screenshot(self) -> str:
        """Save the last frame shown as the next free ``furscene_view_NNN.png``."""
        path = self.save_image(self._next_free("png"))
        print(f"furscene view: saved {path}")
        self._message = (f"saved {path}", _time.perf_counter() + 3.0)
        return path

    # -- recording ----------------------------------------------------------
    @property
    def recording(self) -> bool:
        return self._recorder is not None

    def start_recording(self, path=None) -> str:
        """Record each frame shown from now on (no overlay; real frame times) to ``path``
        (.gif, .webp, .mp4; default the next free ``furscene_view_NNN.gif``)."""
        from ..io.animation import AnimationWriter, TimedRecorder

        self.stop_recording()
        path = self._next_free("gif") if path is None else path
        self._recorder = TimedRecorder(AnimationWriter(path, RECORD_FPS))
        self.recording_path = str(path)
        self._message = (f"recording {path}", _time.perf_counter() + 2.0)
        return str(path)

    def stop_recording(self) -> Optional[str]:
        """Write the recording (the last frame lasts until now); returns its path, None if none."""
        rec, self._recorder = self._recorder, None
        if rec is None:
            return None
        path = str(rec.stop(_time.perf_counter()))
        print(f"furscene view: recorded {rec.writer.frames} frames to {path}")
        self._message = (f"saved {path}", _time.perf_counter() + 3.0)
        return path

    def toggle_recording(self) -> None:
        if self._recorder is None:
            self.start_recording()
        else:
            self.stop_recording()

    # -- run and close -----------------------------------------------------
    def run(self, quit_after: Optional[float] = None) -> None:
        """Enter pyglet's event loop; with ``quit_after``, close after that many seconds.
        Interrupted (Ctrl-C), a recording is dropped: no partial file."""
        if quit_after is not None:
            self._pyglet.clock.schedule_once(lambda dt: self.close(), quit_after)
        try:
            self._pyglet.app.run()
        except BaseException:
            if self._recorder is not None:
                self._recorder.abort()
                self._recorder = None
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
        if self._recorder is not None and (fbw, fbh) != (self.renderer.width, self.renderer.height):
            self.stop_recording()  # one file holds one frame size
        self.renderer.resize(fbw, fbh)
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
                    background=background)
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
