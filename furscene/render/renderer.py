"""The fur renderer: sequences the passes over a pyrender scene.

:class:`FurRenderer` draws a pyrender scene with furry objects into its own
framebuffer in whatever GL context is current (the viewer's window or an
offscreen EGL context); :class:`furscene.render.offscreen.OffscreenRenderer` brings its own headless
EGL context and returns images as arrays.

Per furry object and frame the work is fixed, whatever its triangle count:
one frustum test (all objects' at once: an object off screen costs nothing
more), one program bind, the uniforms that follow its placement (those that
follow its parameters only when the program last drew another's), one draw
call for the skin and one instanced call for all shells (or one per layer
node with ``draw='layers'``, kept to measure the difference); objects of one
mesh and parameters drawn one after another share those calls, one for all
their skins and one for all their shells (:mod:`furscene.render.batch`). Geometry is
uploaded once per mesh, never per frame. The passes live in
:mod:`furscene.render.passes`, the GPU resources in
:mod:`furscene.render.resources`, the per-frame state they are given in
:mod:`furscene.render.frame`.
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import Optional, Protocol

import numpy as np

from . import _gl_platform  # noqa: F401  (chooses EGL before OpenGL loads)
from OpenGL import GL

from . import _pyrender
from ..fur import furmath
from ..fur.dynamics import MotionState
from ..fur.lights import MAX_LIGHTS
from ..fur.params import ParameterError
from ..fur.sizes import MAX_PIXELS, MAX_SIDE, check_size  # noqa: F401  (MAX_SIDE: importable here as before)
from .frame import FrameState, bounding_sphere
from .drawstate import DrawState
from .glstate import saved_state
from . import batch
from .passes import FinPass, MarchPass, PolygonPass, ShellPass, polygon_phase
from .post import PostPass, check_blur_mode, check_blur_radius, default_radius
from .objects import Culler, LodLayers, Roster, advance_springs, drawn_objects, frame_poses
from .ownership import claim_gl
from .resources import FORMATS, Framebuffer, GpuResources
from .scene import FurNode
from .timing import FrameTiming

__all__ = ["FurRenderer", "RenderStats", "LodPolicy", "MAX_PIXELS", "check_size", "polygon_phase"]



@dataclass
class RenderStats:
    """Counters of the GL work done, for tests and benchmarks."""

    frames: int = 0
    draw_calls: int = 0
    mesh_uploads: int = 0
    noise_uploads: int = 0
    post_passes: int = 0
    last_frame_layers: int = 0
    last_frame_draw_calls: int = 0
    triangles: int = 0          # skin and shell triangles submitted (instances x triangles a draw)

    def as_dict(self) -> dict:
        return dict(self.__dict__)


def check_msaa(msaa, max_samples: Optional[int] = None) -> int:
    """A multisample count: 0 or 1 (off), 2, 4, 8 or 16, and at most ``max_samples`` (the GL's)."""
    if isinstance(msaa, bool) or not isinstance(msaa, int) or msaa < 0 or msaa > 16:
        raise ParameterError(f"msaa must be an integer in [0, 16], got {msaa!r}")
    if max_samples is None:
        return msaa
    if msaa > max_samples:
        raise ParameterError(f"msaa must be <= {max_samples} (GL_MAX_SAMPLES of this GL), got {msaa}")
    if msaa > 1 and msaa & (msaa - 1):
        # GL takes any count and rounds it up where it likes: 3 is surely a mistake
        raise ParameterError(f"msaa must be 0 or 1 (off), 2, 4, 8 or 16, got {msaa}")
    return msaa


def _set_batch_objects(renderer, on: bool) -> None:
    """Draw a run of objects of one mesh and parameters (drawn one after another, placed anyhow) in one
    instanced call for their skins and one for their shells (:mod:`furscene.render.batch`; the same
    image). Default True where the GL's vertex uniforms hold at least 2 objects; False: a call each."""
    renderer._batch_on = bool(on)


def _set_shell_proxy(renderer, on: bool) -> None:
    """Draw a dense mesh's skin and shells from a coarser index buffer where its triangles are small on
    screen (:mod:`furscene.geometry.proxy`). Default True; False: the skin and every shell from the full
    mesh."""
    renderer._shells.proxy = bool(on)


class LodPolicy(Protocol):
    """How many layers an object ``radius_px`` pixels across gets (``params.lod_error`` > 0)."""

    def layers(self, radius_px: float, params, blur: str, n_layers: int) -> int: ...


def in_view(scene, node: FurNode, frame: FrameState) -> bool:
    """Whether the object's fur-padded bounding sphere meets the view frustum (the frame's planes)."""
    M = scene.get_pose(node)
    scale = furmath.uniform_scale(M)
    obj_center, obj_radius = bounding_sphere(frame, node)
    center = (frame.V @ M @ np.append(obj_center, 1.0))[:3]
    radius = (obj_radius + node.length_object) * scale * 1.05
    return not bool(np.any(frame.planes[:, :3] @ center + frame.planes[:, 3] < -radius))


class FurRenderer:
    """Draws pyrender scenes with furry objects in the current GL context.

    Parameters
    ----------
    width, height : int
        Framebuffer size in pixels.
    blur : {'none', 'full', 'edges'}
        The final Gaussian blur pass: none, the report's whole-image blur, or
        only the fur fringe outside the objects' outline (interior untouched).
    blur_radius : float, optional
        Blur radius (3 sigma) in pixels; default :func:`furscene.render.post.default_radius`.
    msaa : int
        Multisample count for geometry edges (0 or 1 = off, the default: hairs are shaded once per
        pixel either way); pyrender's own offscreen renderer uses 4.
    color_format : {'rgba16f', 'rgba32f', 'rgba8'}
        Colour target: floating point keeps 30+ blended layers from banding; 'rgba8' is pyrender's.
    lod : LodPolicy, optional
        Fewer layers for small objects when ``FurParams.lod_error`` > 0 (without one, every layer);
        ``furscene.FurRenderer`` comes with the calibrated :class:`furscene.eval.lod.CurvesLod`.
    """

    def __init__(self, width: int = 640, height: int = 480, msaa: int = 0,
                 color_format: str = "rgba16f", blur: str = "none", blur_radius: Optional[float] = None,
                 lod: Optional[LodPolicy] = None):
        if color_format not in FORMATS:
            raise ParameterError(f"color_format must be one of {', '.join(FORMATS)}, got {color_format!r}")
        check_msaa(msaa)
        if lod is not None and not callable(getattr(lod, "layers", None)):
            raise ParameterError(f"lod must have a layers(radius_px, params, blur, n_layers) method, got {lod!r}")
        self.width, self.height = check_size(width, height)
        claim_gl()                 # the caller's context, in a process forked after its parent rendered: refused
        check_msaa(msaa, int(GL.glGetIntegerv(GL.GL_MAX_SAMPLES)))
        self.msaa = msaa
        self.color_format = color_format
        self.stats = RenderStats()
        self._renderer = _pyrender.SceneRenderer(self.width, self.height)
        self._fb: Optional[Framebuffer] = None
        self.resources = GpuResources(self.stats)
        self._lod = LodLayers(lod)
        cache, self._gl = self._renderer.program_cache, DrawState()    # the passes' cull, blend, depth writes
        self._shells = ShellPass(cache, self.resources, self.stats, self._gl)
        self._march = MarchPass(cache, self.resources, self.stats, self._gl)
        self._fins = FinPass(cache, self.resources, self.stats, self._gl)
        self._polygon = PolygonPass(cache, self.resources, self.stats, self._gl)
        self._post = PostPass(cache, color_format)
        self._batch_size, self._batch_on = batch.batch_size(), True    # objects per instanced call
        self.blur = blur
        self.blur_radius = blur_radius
        self.motion = MotionState()
        """The springs of secondary motion (``motion.reset()`` puts every object's fur at rest)."""
        self._lags: dict = {}
        self._layers, self._culler = {}, Culler()    # FurNode -> layers this frame (LOD); the culling
        self._roster = Roster()                      # the scene's furry objects
        self._warned_lights = False
        self._only_layer: Optional[int] = None     # just this shell layer, no skin (tests/diagnostics.py)
        self.renderer_name = GL.glGetString(GL.GL_RENDERER).decode(errors="replace")
        self._timing = FrameTiming(self.renderer_name)

    # -- public ---------------------------------------------------------
    shell_proxy = property(lambda self: self._shells.proxy, _set_shell_proxy, doc=_set_shell_proxy.__doc__)
    batch_objects = property(lambda self: self._batch_on and self._batch_size >= 2, _set_batch_objects,
                             doc=_set_batch_objects.__doc__)

    @property
    def pass_timing(self) -> Optional[str]:
        """How frames are timed per pass: None (off, the default: no queries, no finishes),
        'query' or 'finish'; set 'auto' to choose by the GL renderer."""
        return self._timing.method

    @pass_timing.setter
    def pass_timing(self, method: Optional[str]) -> None:
        self.activate()
        self._timing.set(method)

    @property
    def last_breakdown(self) -> Optional[dict]:
        """With :attr:`pass_timing` on: the last frame's ms per pass (see :mod:`furscene.render.timing`)."""
        return self._timing.last

    @property
    def lod(self) -> Optional[LodPolicy]:
        """The level-of-detail policy (None: every layer is drawn)."""
        return self._lod.policy

    @property
    def blur(self) -> str:
        """The blur pass: 'none' (not run at all), 'full' or 'edges'."""
        return self._blur_mode

    @blur.setter
    def blur(self, mode: str) -> None:
        self._blur_mode = check_blur_mode(mode)

    @property
    def blur_radius(self) -> Optional[float]:
        return self._blur_radius

    @blur_radius.setter
    def blur_radius(self, radius: Optional[float]) -> None:
        self._blur_radius = check_blur_radius(radius)

    def effective_blur_radius(self) -> float:
        """The blur radius used at the current size, in pixels."""
        if self._blur_radius is not None:
            return float(self._blur_radius)
        return default_radius(self._blur_mode, self.height)

    def activate(self) -> None:
        """Make this renderer's GL context current (a no-op: the caller owns the context)."""

    @property
    def program_cache(self) -> _pyrender.FurProgramCache:
        return self._renderer.program_cache

    def resize(self, width: int, height: int) -> None:
        """Change the framebuffer size (reallocated on the next render)."""
        width, height = check_size(width, height)
        if (width, height) != (self.width, self.height):
            self.width, self.height = width, height
            self._renderer.resize(width, height)
            if self._fb is not None:
                self._fb.delete()
                self._fb = None
            self._post.free_target()

    def draw(self, scene, time: float = 0.0) -> None:
        """Draw ``scene`` at scene time ``time`` (seconds) into the framebuffer."""
        if not isinstance(time, (int, float, np.floating, np.integer)) or not math.isfinite(time):
            raise ParameterError(f"time must be a finite number of seconds, got {time!r}")
        if scene.main_camera_node is None:
            raise ParameterError("scene has no camera to render from")
        self.activate()
        self._timing.begin()
        # found once while the graph stays; a FurNode added with scene.add_node gets its layer nodes
        fur_roots = self._roster.update(scene)
        poses = frame_poses(fur_roots, float(time))
        self._lags = advance_springs(self.motion, scene, fur_roots, float(time), poses)
        frame = self._frame_state(scene, time, poses)
        with saved_state():    # the caller's context is left as it was found
            self._draw_frame(scene, frame, fur_roots)
        self._timing.end()

    def _draw_frame(self, scene, frame: FrameState, fur_roots) -> None:
        fb = self._framebuffer()
        GL.glBindFramebuffer(GL.GL_DRAW_FRAMEBUFFER, fb.draw_fbo)
        GL.glViewport(0, 0, self.width, self.height)
        # what a caller's context may have changed from GL's defaults, which the frame needs
        for cap in (GL.GL_SCISSOR_TEST, GL.GL_STENCIL_TEST, GL.GL_RASTERIZER_DISCARD, GL.GL_POLYGON_OFFSET_FILL,
                    GL.GL_SAMPLE_ALPHA_TO_COVERAGE):
            GL.glDisable(cap)
        GL.glColorMask(GL.GL_TRUE, GL.GL_TRUE, GL.GL_TRUE, GL.GL_TRUE)
        GL.glBlendEquation(GL.GL_FUNC_ADD)
        GL.glFrontFace(GL.GL_CCW)
        GL.glPixelStorei(GL.GL_UNPACK_ALIGNMENT, 4)
        GL.glEnable(GL.GL_DEPTH_TEST)
        GL.glDepthMask(GL.GL_TRUE)
        GL.glDepthFunc(GL.GL_LESS)
        GL.glDepthRange(0.0, 1.0)
        self._timing.section("skin")
        GL.glClearColor(*[float(c) for c in scene.bg_color])
        GL.glClear(GL.GL_COLOR_BUFFER_BIT | GL.GL_DEPTH_BUFFER_BIT)
        if self.msaa > 1:
            GL.glEnable(GL.GL_MULTISAMPLE)
        else:
            GL.glDisable(GL.GL_MULTISAMPLE)
        calls_before = self.stats.draw_calls

        runs = batch.Runs(lambda node, opaque: self._draw_object(frame, scene, node, opaque),
                          lambda nodes, opaque, key: _draw_run(self, frame, scene, nodes, opaque, key))
        batched = self.batch_objects and self._only_layer is None

        def draw_fur(scene_, node, V, P, opaque):
            key = batch.run_key(frame, node, opaque, self._layers[node], self._shells) if batched else None
            runs.add(node, opaque, key)

        def before_plain():
            runs.flush()               # pyrender's transparent mesh draws after the objects before it
            self._depth_writes()

        drawn, self._layers = drawn_objects(self._culler, self._lod, self._shells.state_key, frame, scene, fur_roots,
                                            self._roster.top)
        self._gl.forget()              # set above, and by pyrender's own draws (forward forgets after each)
        self._renderer.forward(scene, fur_roots, draw_fur, drawn=drawn, before_plain=before_plain,
                               after_plain=self._gl.forget)
        runs.flush()
        self._depth_writes()
        fb.resolve()
        if self._blur_mode != "none":
            self._timing.section("post")
            self._post.apply(fb, self._blur_mode, self.effective_blur_radius(), scene.bg_color)
            self.stats.post_passes += 1
        self._timing.section(None)
        self.stats.frames += 1
        self.stats.last_frame_draw_calls = self.stats.draw_calls - calls_before

    def finish(self) -> None:
        """Wait until the GL has finished every command given so far (for timing)."""
        self.activate()
        GL.glFinish()

    def read(self) -> np.ndarray:
        """The last frame, (H, W, 4) float32 display-encoded RGBA, top row first."""
        if self._fb is None:
            raise RuntimeError("nothing rendered yet")
        self.activate()
        with saved_state():
            return self._timing.read(self._output().read)

    @property
    def color_texture(self) -> int:
        """GL name of the finished frame's colour texture (for the viewer's passes)."""
        return self._output().color_tex

    @property
    def depth_texture(self) -> int:
        """GL name of the resolved depth texture (window depth in [0, 1]; 1 = background)."""
        return self._framebuffer().depth_tex

    @property
    def framebuffer(self) -> int:
        """GL name of the finished frame's framebuffer (for blitting to a window)."""
        return self._output().fbo

    def delete(self) -> None:
        """Free every GL object this renderer made."""
        self.activate()
        self._timing.delete()
        self.resources.delete()
        if self._fb is not None:
            self._fb.delete()
            self._fb = None
        self._post.delete()
        self._renderer.delete()

    # -- internals ------------------------------------------------------
    def _frame_state(self, scene, time: float, poses=None) -> FrameState:
        V, P = self._renderer.camera_matrices(scene)
        frame = FrameState.build(scene, V, P, time, self._blur_mode, self.height, self._lags, poses)
        if frame.lights.dropped and not self._warned_lights:
            self._warned_lights = True
            warnings.warn(f"scene has {frame.lights.count + frame.lights.dropped} lights; the fur shaders take "
                          f"the first {MAX_LIGHTS} by name, so {frame.lights.dropped} do not light the fur "
                          "(plain meshes get them all; said once per renderer)", RuntimeWarning, stacklevel=3)
        return frame

    def _depth_writes(self) -> None:
        """Depth writes back on (the shells turn them off) for what draws next: pyrender, the blur."""
        self._gl.depth_mask(True)

    def _output(self) -> Framebuffer:
        """The framebuffer holding the finished frame (after the blur, if any)."""
        if self._blur_mode != "none" and self._post.target is not None:
            return self._post.target
        return self._framebuffer()

    def _framebuffer(self) -> Framebuffer:
        if self._fb is None:
            self._fb = Framebuffer(self.width, self.height, self.msaa if self.msaa > 1 else 0, self.color_format)
        return self._fb

    def _draw_object(self, frame: FrameState, scene, node: FurNode, opaque: bool) -> None:
        """One furry object's skin (``opaque``) or its fur: shells or march, then fins or polygon."""
        params = node.params
        n_layers = self.stats.last_frame_layers = self._layers[node]   # params and LOD: no per-layer work
        if self._only_layer is not None:
            first, count = (self._only_layer, 1) if (not opaque and 0 < self._only_layer < n_layers) else (0, 0)
        elif opaque:
            first, count = 0, min(1, n_layers)
        else:
            # layers that cannot contribute are not drawn: with no length
            # every shell coincides with the skin
            first, count = 1, (n_layers - 1 if node.length_object > 0.0 else 0)
        if count <= 0:
            return
        silhouette = node.silhouette if not opaque and self._only_layer is None else "none"
        try:
            if silhouette == "polygon":
                # the report's polygon sits behind the fringe: drawn first, the shells blend over it
                self._timing.section("polygon")
                self._polygon.draw(frame, scene, node)
            self._timing.section("skin" if opaque else "fur")
            if not opaque and params.draw == "march" and self._only_layer is None:
                self._march.draw(frame, scene, node, n_layers)
            else:
                self._shells.draw(frame, scene, node, n_layers, first, count, opaque)
            if silhouette == "fins":
                self._timing.section("fins")
                self._fins.draw(frame, scene, node, n_layers)
        finally:
            GL.glBindVertexArray(0)


def _draw_run(renderer: FurRenderer, frame: FrameState, scene, nodes, opaque: bool, key: tuple) -> None:
    """The skins or shells of a run of objects (:func:`furscene.render.batch.run_key`'s ``key``) in one call
    per batch."""
    _, _, n_layers, first, count, drop = key
    renderer.stats.last_frame_layers = n_layers
    renderer._timing.section("skin" if opaque else "fur")
    try:
        renderer._shells.draw_run(frame, scene, nodes, n_layers, first, count, opaque, drop, renderer._batch_size)
    except _pyrender.ShaderCompileError as error:
        # a GL whose limits the batched program exceeds (it is built before anything of the run is
        # drawn): one call an object from now on, said once
        renderer._batch_size = 0
        warnings.warn(f"objects are drawn one call each: the batched fur program does not build here "
                      f"({str(error).splitlines()[0]})", RuntimeWarning, stacklevel=2)
        for node in nodes:
            renderer._draw_object(frame, scene, node, opaque)
    finally:
        GL.glBindVertexArray(0)
