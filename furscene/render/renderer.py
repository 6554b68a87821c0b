"""The fur renderer: framebuffers, GL state and the fur's draw calls.

:class:`FurRenderer` draws a pyrender scene with furry objects into its own
framebuffer in whatever GL context is current (the viewer's window or an
offscreen EGL context); :class:`OffscreenRenderer` brings its own headless
EGL context and returns images as arrays.

Per furry object and frame the work is fixed: one program bind, about thirty
uniforms, one draw call for the skin and one instanced call for all shells
(or one per layer node with ``draw='layers'``, kept to measure the
difference). Geometry and noise are uploaded once per mesh and per
(noise layout, seed), never per frame.
"""
from __future__ import annotations

import contextlib
import math
from dataclasses import dataclass
from typing import Dict, List, Optional, Tuple

import numpy as np

from . import _gl_platform  # noqa: F401  (chooses EGL before OpenGL loads)
from OpenGL import GL

from . import _pyrender

from ..fur import furmath
from ..io.imageio import display_from_linear, linear_from_display
from ..geometry.meshdata import MeshData
from ..fur.noise import noise_layout, noise_texture
from ..fur.lights import MAX_LIGHTS, scene_lights
from .post import BlurPass, default_radius
from ..fur.params import ParameterError
from ..fur.sizes import MAX_PIXELS, MAX_SIDE, check_size  # noqa: F401  (MAX_SIDE: importable here as before)
from .scene import FurNode
from ..geometry.fins import fin_geometry
from ..geometry.tangents import vertex_curvature
from .variant import (FIN_VERTEX_SHADER, FRAGMENT_SHADER, MARCH_FRAGMENT_SHADER, POLYGON_FRAGMENT_SHADER,
                      POLYGON_VERTEX_SHADER, VERTEX_SHADER, shader_defines)

__all__ = ["FurRenderer", "OffscreenRenderer", "RenderStats", "MAX_PIXELS"]

BLUR_CHOICES = ("none", "full", "edges")

_FORMATS = {
    "rgba8": (GL.GL_RGBA8, GL.GL_UNSIGNED_BYTE),
    "rgba16f": (GL.GL_RGBA16F, GL.GL_HALF_FLOAT),
    "rgba32f": (GL.GL_RGBA32F, GL.GL_FLOAT),
}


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

    def as_dict(self) -> dict:
        return dict(self.__dict__)


# ---------------------------------------------------------------- GPU data
class _GpuMesh:
    """VAO of interleaved float32 attributes (locations 0, 1, ...) and uint32 indices.

    The shells use position, normal, tangent (xyzw), uv and mean curvature;
    the fins use position, normal, tangent, uv, (h, edge normal) and the edge's midpoint.
    """

    def __init__(self, columns, faces: np.ndarray, n_vertices: int):
        with np.errstate(over="ignore"):
            data = np.ascontiguousarray(np.hstack(columns).astype(np.float32))
        if not np.isfinite(data).all():
            # finite in float64 but past float32 (|x| > 3.4e38): inf on the GPU, NaN in the blend
            raise ParameterError("mesh data does not fit in float32 (a coordinate or UV beyond 3.4e38); "
                                 "scale the mesh down")
        sizes = [c.shape[1] for c in columns]
        stride = sum(sizes)
        idx = np.ascontiguousarray(np.asarray(faces).astype(np.uint32).ravel())
        self.count = int(idx.size)
        self.n_vertices = int(n_vertices)
        self.vao = GL.glGenVertexArrays(1)
        GL.glBindVertexArray(self.vao)
        self.vbo, self.ibo = GL.glGenBuffers(2)
        GL.glBindBuffer(GL.GL_ARRAY_BUFFER, self.vbo)
        GL.glBufferData(GL.GL_ARRAY_BUFFER, data.nbytes, data, GL.GL_STATIC_DRAW)
        offset = 0
        for loc, size in enumerate(sizes):
            GL.glEnableVertexAttribArray(loc)
            GL.glVertexAttribPointer(loc, size, GL.GL_FLOAT, GL.GL_FALSE, 4 * stride,
                                     GL.ctypes.c_void_p(4 * offset))
            offset += size
        GL.glBindBuffer(GL.GL_ELEMENT_ARRAY_BUFFER, self.ibo)
        GL.glBufferData(GL.GL_ELEMENT_ARRAY_BUFFER, idx.nbytes, idx, GL.GL_STATIC_DRAW)
        GL.glBindVertexArray(0)

    @staticmethod
    def shell_uvs(uvs: np.ndarray) -> np.ndarray:
        # texture coordinates far from the origin lose float32 precision in
        # sin(f s); shifting them all by the same whole number keeps the
        # noise (which tiles per unit) and moves the phase by 2 f k, which
        # the fur function absorbs only for whole periods: so shift only when
        # it matters (|uv| > 1e3), where precision would be gone anyway
        shift = np.floor(np.nanmin(uvs, axis=0))
        shift = np.where(np.abs(shift) > 1e3, shift, 0.0)
        return uvs - shift

    @classmethod
    def for_shells(cls, mesh: MeshData) -> "_GpuMesh":
        # the mean curvature lets the one-pass march follow a curved surface
        curvature = vertex_curvature(mesh.positions, mesh.normals, mesh.faces)[:, None]
        # float32 keeps ~7 digits: upload positions relative to the mesh centre
        # (in float64), the model matrix puts the centre back (_set_model)
        return cls([mesh.positions - mesh.center, mesh.normals, mesh.tangents, cls.shell_uvs(mesh.uvs),
                    curvature], mesh.faces, mesh.n_vertices)

    @classmethod
    def for_fins(cls, mesh: MeshData) -> "_GpuMesh":
        fins = fin_geometry(mesh)
        return cls([fins.positions - mesh.center, fins.normals, fins.tangents, cls.shell_uvs(fins.uvs),
                    fins.fin, fins.midpoint - mesh.center], fins.faces, len(fins.positions))

    def delete(self) -> None:
        GL.glDeleteVertexArrays(1, [self.vao])
        GL.glDeleteBuffers(2, [self.vbo, self.ibo])


def _upload_noise(tex: np.ndarray) -> int:
    tid = GL.glGenTextures(1)
    GL.glBindTexture(GL.GL_TEXTURE_2D, tid)
    size = tex.shape[0]
    GL.glTexImage2D(GL.GL_TEXTURE_2D, 0, GL.GL_RGBA16F, size, size, 0, GL.GL_RGBA, GL.GL_FLOAT,
                    np.ascontiguousarray(tex, np.float32))
    GL.glTexParameteri(GL.GL_TEXTURE_2D, GL.GL_TEXTURE_WRAP_S, GL.GL_REPEAT)
    GL.glTexParameteri(GL.GL_TEXTURE_2D, GL.GL_TEXTURE_WRAP_T, GL.GL_REPEAT)
    GL.glTexParameteri(GL.GL_TEXTURE_2D, GL.GL_TEXTURE_MIN_FILTER, GL.GL_LINEAR)
    GL.glTexParameteri(GL.GL_TEXTURE_2D, GL.GL_TEXTURE_MAG_FILTER, GL.GL_LINEAR)
    GL.glBindTexture(GL.GL_TEXTURE_2D, 0)
    return tid


class _Framebuffer:
    """Colour + depth target, optionally multisampled, resolved to a texture."""

    def __init__(self, width: int, height: int, samples: int, color_format: str):
        self.width, self.height, self.samples = width, height, samples
        internal, _ = _FORMATS[color_format]
        self.color_format = color_format
        # resolve target: what is read back and what post passes sample
        self.fbo = GL.glGenFramebuffers(1)
        self.color_tex = GL.glGenTextures(1)
        GL.glBindTexture(GL.GL_TEXTURE_2D, self.color_tex)
        GL.glTexImage2D(GL.GL_TEXTURE_2D, 0, internal, width, height, 0, GL.GL_RGBA, GL.GL_FLOAT, None)
        for p in (GL.GL_TEXTURE_MIN_FILTER, GL.GL_TEXTURE_MAG_FILTER):
            GL.glTexParameteri(GL.GL_TEXTURE_2D, p, GL.GL_NEAREST)
        for p in (GL.GL_TEXTURE_WRAP_S, GL.GL_TEXTURE_WRAP_T):
            GL.glTexParameteri(GL.GL_TEXTURE_2D, p, GL.GL_CLAMP_TO_EDGE)
        GL.glBindTexture(GL.GL_TEXTURE_2D, 0)
        # depth as a texture, so post passes (edge blur) can sample it
        self.depth_tex = GL.glGenTextures(1)
        GL.glBindTexture(GL.GL_TEXTURE_2D, self.depth_tex)
        GL.glTexImage2D(GL.GL_TEXTURE_2D, 0, GL.GL_DEPTH_COMPONENT24, width, height, 0,
                        GL.GL_DEPTH_COMPONENT, GL.GL_FLOAT, None)
        for p in (GL.GL_TEXTURE_MIN_FILTER, GL.GL_TEXTURE_MAG_FILTER):
            GL.glTexParameteri(GL.GL_TEXTURE_2D, p, GL.GL_NEAREST)
        for p in (GL.GL_TEXTURE_WRAP_S, GL.GL_TEXTURE_WRAP_T):
            GL.glTexParameteri(GL.GL_TEXTURE_2D, p, GL.GL_CLAMP_TO_EDGE)
        GL.glBindTexture(GL.GL_TEXTURE_2D, 0)
        GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, self.fbo)
        GL.glFramebufferTexture2D(GL.GL_FRAMEBUFFER, GL.GL_COLOR_ATTACHMENT0, GL.GL_TEXTURE_2D,
                                  self.color_tex, 0)
        GL.glFramebufferTexture2D(GL.GL_FRAMEBUFFER, GL.GL_DEPTH_ATTACHMENT, GL.GL_TEXTURE_2D,
                                  self.depth_tex, 0)
        self._check("resolve")
        self.fbo_ms = None
        self.rb_ms: Tuple[int, ...] = ()
        if samples > 1:
            color_rb, depth_rb = GL.glGenRenderbuffers(2)
            GL.glBindRenderbuffer(GL.GL_RENDERBUFFER, color_rb)
            GL.glRenderbufferStorageMultisample(GL.GL_RENDERBUFFER, samples, internal, width, height)
            GL.glBindRenderbuffer(GL.GL_RENDERBUFFER, depth_rb)
            GL.glRenderbufferStorageMultisample(GL.GL_RENDERBUFFER, samples, GL.GL_DEPTH_COMPONENT24,
                                                width, height)
            self.fbo_ms = GL.glGenFramebuffers(1)
            GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, self.fbo_ms)
            GL.glFramebufferRenderbuffer(GL.GL_FRAMEBUFFER, GL.GL_COLOR_ATTACHMENT0, GL.GL_RENDERBUFFER,
                                         color_rb)
            GL.glFramebufferRenderbuffer(GL.GL_FRAMEBUFFER, GL.GL_DEPTH_ATTACHMENT, GL.GL_RENDERBUFFER,
                                         depth_rb)
            self._check("multisample")
            self.rb_ms = (color_rb, depth_rb)
        GL.glBindRenderbuffer(GL.GL_RENDERBUFFER, 0)
        GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, 0)

    def _check(self, what: str) -> None:
        status = GL.glCheckFramebufferStatus(GL.GL_FRAMEBUFFER)
        if status != GL.GL_FRAMEBUFFER_COMPLETE:
            raise RuntimeError(f"{what} framebuffer {self.width}x{self.height} "
                               f"({self.color_format}, {self.samples} samples) incomplete: {status}")

    @property
    def draw_fbo(self) -> int:
        return self.fbo_ms if self.fbo_ms is not None else self.fbo

    def resolve(self) -> None:
        if self.fbo_ms is None:
            return
        GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, self.fbo_ms)
        GL.glBindFramebuffer(GL.GL_DRAW_FRAMEBUFFER, self.fbo)
        w, h = self.width, self.height
        GL.glBlitFramebuffer(0, 0, w, h, 0, 0, w, h, GL.GL_COLOR_BUFFER_BIT, GL.GL_LINEAR)
        GL.glBlitFramebuffer(0, 0, w, h, 0, 0, w, h, GL.GL_DEPTH_BUFFER_BIT, GL.GL_NEAREST)

    def read(self) -> np.ndarray:
        """(H, W, 4) float32, top row first."""
        GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, self.fbo)
        GL.glPixelStorei(GL.GL_PACK_ALIGNMENT, 1)
        buf = GL.glReadPixels(0, 0, self.width, self.height, GL.GL_RGBA, GL.GL_FLOAT)
        img = np.frombuffer(buf, dtype=np.float32).reshape(self.height, self.width, 4)
        return np.ascontiguousarray(img[::-1])

    def delete(self) -> None:
        GL.glDeleteFramebuffers(1, [self.fbo])
        GL.glDeleteTextures([self.color_tex, self.depth_tex])
        if self.fbo_ms is not None:
            GL.glDeleteFramebuffers(1, [self.fbo_ms])
            GL.glDeleteRenderbuffers(2, list(self.rb_ms))


# ---------------------------------------------------------------- renderer
def _translation(t) -> np.ndarray:
    """(4, 4) float64 translation by t."""
    T = np.eye(4)
    T[:3, 3] = t
    return T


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
        Blur radius (3 sigma) in pixels; default :func:`furscene.render.post.default_radius`
        (10 px at 640x480 for 'edges', 1.5 px for 'full').
    msaa : int
        Multisample count for geometry edges (0 or 1 = off, the default:
        the fur's hairs are shaded once per pixel either way, and 4x cost
        +65 % on llvmpipe). pyrender's own offscreen renderer uses 4.
    color_format : {'rgba16f', 'rgba32f', 'rgba8'}
        Colour target. Floating point keeps 30+ blended layers from
        banding; 'rgba8' is exactly pyrender's target.
    """

    def __init__(self, width: int = 640, height: int = 480, msaa: int = 0,
                 color_format: str = "rgba16f", blur: str = "none", blur_radius: Optional[float] = None):
        if color_format not in _FORMATS:
            raise ParameterError(f"color_format must be one of {', '.join(_FORMATS)}, got {color_format!r}")
        if isinstance(msaa, bool) or not isinstance(msaa, int) or msaa < 0 or msaa > 16:
            raise ParameterError(f"msaa must be an integer in [0, 16], got {msaa!r}")
        self.width, self.height = check_size(width, height)
        max_samples = int(GL.glGetIntegerv(GL.GL_MAX_SAMPLES))
        if msaa > max_samples:
            raise ParameterError(f"msaa must be <= {max_samples} (GL_MAX_SAMPLES of this GL), got {msaa}")
        self.msaa = msaa
        self.color_format = color_format
        self.stats = RenderStats()
        self._renderer = _pyrender.SceneRenderer(self.width, self.height)
        self._fb: Optional[_Framebuffer] = None
        self._meshes: Dict[Tuple[str, str], _GpuMesh] = {}
        self._noise: Dict[Tuple[int, int, int], int] = {}
        self._coverage: Dict[Tuple[int, float, str], int] = {}
        self._lod_cache: Dict[tuple, int] = {}
        self._frame: dict = {}
        self.blur = blur
        self.blur_radius = blur_radius
        self._blur: Optional[BlurPass] = None
        self._post_fb: Optional[_Framebuffer] = None
        self.only_layer: Optional[int] = None
        """Diagnostic: draw just this one shell layer of every furry object, no skin."""
        self.renderer_name = GL.glGetString(GL.GL_RENDERER).decode(errors="replace")

    # -- public ---------------------------------------------------------
    @contextlib.contextmanager
    def layer_only(self, layer: int):
        """Diagnostic: within the block draw just shell ``layer`` (see :attr:`only_layer`), then restore."""
        previous, self.only_layer = self.only_layer, int(layer)
        try:
            yield self
        finally:
            self.only_layer = previous

    @property
    def blur(self) -> str:
        """The blur pass: 'none' (not run at all), 'full' or 'edges'."""
        return self._blur_mode

    @blur.setter
    def blur(self, mode: str) -> None:
        if mode not in BLUR_CHOICES:
            raise ParameterError(f"blur must be one of {', '.join(BLUR_CHOICES)}, got {mode!r}")
        self._blur_mode = mode

    @property
    def blur_radius(self) -> Optional[float]:
        return self._blur_radius

    @blur_radius.setter
    def blur_radius(self, radius: Optional[float]) -> None:
        if radius is not None and (isinstance(radius, bool) or not isinstance(radius, (int, float))
                                   or not math.isfinite(radius) or not 0.0 <= radius <= 32.0):
            raise ParameterError(f"blur_radius must be a number of pixels in [0, 32], got {radius!r}")
        self._blur_radius = radius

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
            for name in ("_fb", "_post_fb"):
                if getattr(self, name) is not None:
                    getattr(self, name).delete()
                    setattr(self, name, None)

    def draw(self, scene, time: float = 0.0) -> None:
        """Draw ``scene`` at scene time ``time`` (seconds) into the framebuffer."""
        if not isinstance(time, (int, float, np.floating, np.integer)) or not math.isfinite(time):
            raise ParameterError(f"time must be a finite number of seconds, got {time!r}")
        if scene.main_camera_node is None:
            raise ParameterError("scene has no camera to render from")
        self.activate()
        fb = self._framebuffer()
        GL.glBindFramebuffer(GL.GL_DRAW_FRAMEBUFFER, fb.draw_fbo)
        GL.glViewport(0, 0, self.width, self.height)
        GL.glEnable(GL.GL_DEPTH_TEST)
        GL.glDepthMask(GL.GL_TRUE)
        GL.glDepthFunc(GL.GL_LESS)
        GL.glDepthRange(0.0, 1.0)
        GL.glClearColor(*[float(c) for c in scene.bg_color])
        GL.glClear(GL.GL_COLOR_BUFFER_BIT | GL.GL_DEPTH_BUFFER_BIT)
        if self.msaa > 1:
            GL.glEnable(GL.GL_MULTISAMPLE)
        else:
            GL.glDisable(GL.GL_MULTISAMPLE)
        fur_roots = [n for n in scene.mesh_nodes if isinstance(n, FurNode)]
        calls_before = self.stats.draw_calls
        self._begin_frame(scene, time)
        self._renderer.forward(scene, fur_roots, self._draw_fur)
        fb.resolve()
        if self._blur_mode != "none":
            self._post(scene)
        GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, 0)
        self.stats.frames += 1
        self.stats.last_frame_draw_calls = self.stats.draw_calls - calls_before

    def shell_positions(self, scene, node: FurNode, time: float = 0.0) -> np.ndarray:
        """World positions of every shell vertex as the vertex shader computes them.

        Captured with transform feedback (nothing is drawn), for testing the
        strand geometry against :func:`furscene.fur.furmath.strand_offset`.

        Returns
        -------
        (N, n_vertices, 3) float32, layer 0 (the skin) first.
        """
        self.activate()
        self._begin_frame(scene, time)
        gm = self._gpu_mesh(node.mesh_data)
        n_layers = node.n_layers
        program = self.program_cache.get_fur_program(
            VERTEX_SHADER, FRAGMENT_SHADER,
            shader_defines(node.params, node.fur_space, skin=False, n_lights=self._frame["lights"][0]),
            transform_feedback=("v_world_pos",))
        program._bind()
        V, P = self._renderer.camera_matrices(scene)
        self._set_uniforms(program, scene, node, V, P, n_layers)
        program.set_uniform("u_layer_first", 0)
        nbytes = n_layers * gm.n_vertices * 3 * 4
        buf = GL.glGenBuffers(1)
        GL.glBindBuffer(GL.GL_TRANSFORM_FEEDBACK_BUFFER, buf)
        GL.glBufferData(GL.GL_TRANSFORM_FEEDBACK_BUFFER, nbytes, None, GL.GL_STATIC_READ)
        GL.glBindBufferBase(GL.GL_TRANSFORM_FEEDBACK_BUFFER, 0, buf)
        GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, self._framebuffer().fbo)
        GL.glBindVertexArray(gm.vao)
        GL.glEnable(GL.GL_RASTERIZER_DISCARD)
        GL.glBeginTransformFeedback(GL.GL_POINTS)
        GL.glDrawArraysInstanced(GL.GL_POINTS, 0, gm.n_vertices, n_layers)
        GL.glEndTransformFeedback()
        GL.glDisable(GL.GL_RASTERIZER_DISCARD)
        GL.glBindVertexArray(0)
        out = np.empty(n_layers * gm.n_vertices * 3, np.float32)
        ptr = GL.glMapBufferRange(GL.GL_TRANSFORM_FEEDBACK_BUFFER, 0, nbytes, GL.GL_MAP_READ_BIT)
        GL.ctypes.memmove(out.ctypes.data, ptr, nbytes)
        GL.glUnmapBuffer(GL.GL_TRANSFORM_FEEDBACK_BUFFER)
        GL.glBindBufferBase(GL.GL_TRANSFORM_FEEDBACK_BUFFER, 0, 0)
        GL.glDeleteBuffers(1, [buf])
        GL.glUseProgram(0)
        return out.reshape(n_layers, gm.n_vertices, 3) + self._origin

    def wind_uniforms(self, scene, node: FurNode, time: float) -> Optional[dict]:
        """The wind as the shader gets it (world units), or None without wind."""
        return furmath.wind_world(node.params, scene.get_pose(node), node.mesh_data, time)

    def finish(self) -> None:
        """Wait until the GL has finished every command given so far (for timing)."""
        self.activate()
        GL.glFinish()

    def read(self) -> np.ndarray:
        """The last frame, (H, W, 4) float32 display-encoded RGBA, top row first."""
        if self._fb is None:
            raise RuntimeError("nothing rendered yet")
        self.activate()
        return self._output().read()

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
        for m in self._meshes.values():
            m.delete()
        self._meshes.clear()
        textures = list(self._noise.values()) + list(self._coverage.values())
        if textures:
            GL.glDeleteTextures(textures)
        self._noise.clear()
        self._coverage.clear()
        for name in ("_fb", "_post_fb"):
            if getattr(self, name) is not None:
                getattr(self, name).delete()
                setattr(self, name, None)
        if self._blur is not None:
            self._blur.delete()
            self._blur = None
        self._renderer.delete()

    # -- internals ------------------------------------------------------
    def _post(self, scene) -> None:
        """The blur pass: from the resolved frame into the post framebuffer."""
        if self._post_fb is None:
            self._post_fb = _Framebuffer(self.width, self.height, 0, self.color_format)
        if self._blur is None:
            self._blur = BlurPass(self.program_cache)
        fb = self._fb
        self._blur.apply(fb.color_tex, fb.depth_tex, self.width, self.height, self._blur_mode,
                         self.effective_blur_radius(), self._post_fb.fbo, background=scene.bg_color)
        self.stats.post_passes += 1

    def _output(self) -> _Framebuffer:
        """The framebuffer holding the finished frame (after the blur, if any)."""
        if self._blur_mode != "none" and self._post_fb is not None:
            return self._post_fb
        return self._framebuffer()

    def _framebuffer(self) -> _Framebuffer:
        if self._fb is None:
            self._fb = _Framebuffer(self.width, self.height, self.msaa if self.msaa > 1 else 0,
                                    self.color_format)
        return self._fb

    def _gpu_mesh(self, mesh: MeshData, kind: str = "shells") -> _GpuMesh:
        key = (kind, mesh.fingerprint())
        gm = self._meshes.get(key)
        if gm is None:
            build = _GpuMesh.for_fins if kind == "fins" else _GpuMesh.for_shells
            gm = self._meshes[key] = build(mesh)
            self.stats.mesh_uploads += 1
        return gm

    def _noise_texture(self, frequency: float, seed: int) -> int:
        size, cells = noise_layout(frequency)
        key = (size, cells, seed)
        tid = self._noise.get(key)
        if tid is None:
            tid = self._noise[key] = _upload_noise(noise_texture(frequency, seed))
            self.stats.noise_uploads += 1
        return tid

    def _coverage_texture(self, layers: int, softness: float, space: str) -> int:
        key = (layers, softness, space)
        tid = self._coverage.get(key)
        if tid is None:
            table = np.stack([furmath.layer_alphas(layers, softness, space),
                              furmath.mean_alphas(layers, softness, space)])
            tid = self._coverage[key] = GL.glGenTextures(1)
            GL.glBindTexture(GL.GL_TEXTURE_2D, tid)
            GL.glTexImage2D(GL.GL_TEXTURE_2D, 0, GL.GL_R32F, layers, 2, 0, GL.GL_RED, GL.GL_FLOAT,
                            np.ascontiguousarray(table, np.float32))
            for p, v in ((GL.GL_TEXTURE_MIN_FILTER, GL.GL_NEAREST), (GL.GL_TEXTURE_MAG_FILTER, GL.GL_NEAREST),
                         (GL.GL_TEXTURE_WRAP_S, GL.GL_CLAMP_TO_EDGE), (GL.GL_TEXTURE_WRAP_T, GL.GL_CLAMP_TO_EDGE)):
                GL.glTexParameteri(GL.GL_TEXTURE_2D, p, v)
            GL.glBindTexture(GL.GL_TEXTURE_2D, 0)
        return tid

    @staticmethod
    def _lights(scene) -> Tuple[int, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        lights = scene_lights(scene)
        n = lights.count
        vec = np.zeros((MAX_LIGHTS, 4), np.float64)  # point-light positions stay float64 until made relative
        rad = np.zeros((MAX_LIGHTS, 3), np.float32)
        spot = np.zeros((MAX_LIGHTS, 4), np.float32)
        offset = np.ones(MAX_LIGHTS, np.float32)
        vec[:n], rad[:n], spot[:n], offset[:n] = lights.vec, lights.radiance, lights.spot, lights.offset
        return n, vec, rad, spot, offset

    def _begin_frame(self, scene, time: float) -> None:
        self._frame = {"time": float(time), "lights": self._lights(scene),
                       "cam_pos": scene.get_pose(scene.main_camera_node)[:3, 3].copy(),
                       "ambient": np.asarray(scene.ambient_light, np.float32)}

    def _lod_layers(self, scene, node: FurNode, V, P, n_layers: int) -> int:
        """Layers to draw this frame: all, or fewer for an object small on screen (lod_error)."""
        params = node.params
        if params.lod_error <= 0.0 or n_layers <= 2:
            return n_layers
        M = scene.get_pose(node)
        scale = furmath.uniform_scale(M)
        c = V @ M @ np.append(node.mesh_data.center, 1.0)
        depth = max(-float(c[2]), 1e-12)
        radius = (node.mesh_data.radius + node.length_object) * scale
        r_px = radius / depth * abs(float(P[1, 1])) * 0.5 * self.height
        # quantised (2^(1/8) steps) and cached: no curve lookups per frame
        q = int(round(8.0 * math.log2(max(r_px, 1e-3))))
        key = (q, params.lod_error, params.draw, params.opacity, params.aa, params.silhouette, n_layers)
        n = self._lod_cache.get(key)
        if n is None:
            n = self._lod_cache[key] = lod_from_curves(2.0 ** (q / 8.0), params, self._blur_mode, n_layers)
        return n

    def _draw_fur(self, scene, node: FurNode, V, P, opaque: bool) -> None:
        params = node.params
        # no per-layer Python work per frame: the count comes from the params
        n_layers = self._lod_layers(scene, node, V, P, node.n_layers)
        self.stats.last_frame_layers = n_layers
        if self.only_layer is not None:
            first, count = (self.only_layer, 1) if (not opaque and 0 < self.only_layer < n_layers) else (0, 0)
        elif opaque:
            first, count = 0, min(1, n_layers)
        else:
            # layers that cannot contribute are not drawn: with no length
            # every shell coincides with the skin
            first, count = 1, (n_layers - 1 if node.length_object > 0.0 else 0)
        if count <= 0 or not self._in_view(scene, node, V, P):
            return
        mesh = node.mesh_data
        gm = self._gpu_mesh(mesh)
        march = not opaque and params.draw == "march" and self.only_layer is None
        program = self.program_cache.get_fur_program(
            VERTEX_SHADER, MARCH_FRAGMENT_SHADER if march else FRAGMENT_SHADER,
            shader_defines(params, node.fur_space, skin=opaque, n_lights=self._frame["lights"][0]))
        program._bind()
        self._set_uniforms(program, scene, node, V, P, n_layers)
        GL.glBindVertexArray(gm.vao)
        GL.glPolygonMode(GL.GL_FRONT_AND_BACK, GL.GL_FILL)
        if params.double_sided:
            GL.glDisable(GL.GL_CULL_FACE)
        else:
            GL.glEnable(GL.GL_CULL_FACE)
            GL.glCullFace(GL.GL_BACK)
        if opaque:
            GL.glDisable(GL.GL_BLEND)
            GL.glDepthMask(GL.GL_TRUE)
        else:
            GL.glEnable(GL.GL_BLEND)
            # colour: "over"; alpha: coverage accumulates correctly
            GL.glBlendFuncSeparate(GL.GL_SRC_ALPHA, GL.GL_ONE_MINUS_SRC_ALPHA,
                                   GL.GL_ONE, GL.GL_ONE_MINUS_SRC_ALPHA)
            GL.glDepthMask(GL.GL_FALSE)
        if march:
            # one pass over the outermost shell; its fragments composite the
            # hairs of every layer below, premultiplied, over the skin
            program.set_uniform("u_layer_first", n_layers - 1)
            program.set_uniform("u_model_inv", np.linalg.inv(self._model))
            program.set_uniform("u_march_min_cos", params.march_min_cos)
            GL.glBlendFuncSeparate(GL.GL_ONE, GL.GL_ONE_MINUS_SRC_ALPHA, GL.GL_ONE, GL.GL_ONE_MINUS_SRC_ALPHA)
            GL.glDrawElementsInstanced(GL.GL_TRIANGLES, gm.count, GL.GL_UNSIGNED_INT, None, 1)
            self.stats.draw_calls += 1
        elif opaque or params.draw == "instanced":
            program.set_uniform("u_layer_first", first)
            GL.glDrawElementsInstanced(GL.GL_TRIANGLES, gm.count, GL.GL_UNSIGNED_INT, None, count)
            self.stats.draw_calls += 1
        else:
            # one call per layer node, from the inside out, each at its pose
            for layer_node in node.layer_nodes[first:first + count]:
                program.set_uniform("u_layer_first", layer_node.layer)
                self._set_model(program, scene.get_pose(layer_node), node.mesh_data.center, self._origin)
                GL.glDrawElementsInstanced(GL.GL_TRIANGLES, gm.count, GL.GL_UNSIGNED_INT, None, 1)
                self.stats.draw_calls += 1
        if not opaque and self.only_layer is None:
            if params.silhouette == "fins":
                self._draw_fins(scene, node, V, P, n_layers)
            elif params.silhouette == "polygon":
                self._draw_polygon(scene, node, V, P)
        GL.glDepthMask(GL.GL_TRUE)
        GL.glBindVertexArray(0)

    @staticmethod
    def _in_view(scene, node: FurNode, V, P) -> bool:
        """Whether the object's fur-padded bounding sphere meets the view frustum."""
        M = scene.get_pose(node)
        scale = furmath.uniform_scale(M)
        center = (V @ M @ np.append(node.mesh_data.center, 1.0))[:3]
        radius = (node.mesh_data.radius + node.length_object) * scale * 1.05
        # the six clip planes of P, in camera space (Gribb & Hartmann)
        rows = [P[3] + P[0], P[3] - P[0], P[3] + P[1], P[3] - P[1], P[3] + P[2], P[3] - P[2]]
        for plane in rows:
            norm = float(np.linalg.norm(plane[:3]))
            if norm > 0 and (plane[:3] @ center + plane[3]) / norm < -radius:
                return False
        return True

    def _draw_fins(self, scene, node: FurNode, V, P, n_layers: int) -> None:
        """The fins of one object: blended, depth-tested, not written, both sides."""
        gm = self._gpu_mesh(node.mesh_data, "fins")
        program = self.program_cache.get_fur_program(
            FIN_VERTEX_SHADER, FRAGMENT_SHADER,
            shader_defines(node.params, node.fur_space, skin=False, n_lights=self._frame["lights"][0],
                           fin=True))
        program._bind()
        self._set_uniforms(program, scene, node, V, P, n_layers)
        program.set_uniform("u_fin_fade", node.params.fin_fade)
        GL.glBindVertexArray(gm.vao)
        GL.glDisable(GL.GL_CULL_FACE)
        GL.glEnable(GL.GL_BLEND)
        GL.glBlendFuncSeparate(GL.GL_SRC_ALPHA, GL.GL_ONE_MINUS_SRC_ALPHA, GL.GL_ONE, GL.GL_ONE_MINUS_SRC_ALPHA)
        GL.glDepthMask(GL.GL_FALSE)
        GL.glDrawElements(GL.GL_TRIANGLES, gm.count, GL.GL_UNSIGNED_INT, None)
        self.stats.draw_calls += 1

    def _draw_polygon(self, scene, node: FurNode, V, P) -> None:
        """The report's background polygon: one camera-facing square through the centre."""
        params = node.params
        program = self.program_cache.get_fur_program(
            POLYGON_VERTEX_SHADER, POLYGON_FRAGMENT_SHADER, {"FUR_N_LIGHTS": self._frame["lights"][0]})
        program._bind()
        M = scene.get_pose(node)
        scale = furmath.uniform_scale(M)
        cam = np.linalg.inv(V)
        radius = node.mesh_data.radius * scale
        length = node.length_object * scale
        center = (M @ np.append(node.mesh_data.center, 1.0))[:3]
        # a sphere's outline seen from distance D lies, projected onto the
        # plane through its centre, at R D / sqrt(D^2 - R^2): put the ring there
        D = float(np.linalg.norm(cam[:3, 3] - center))

        def outline(r):
            return r * D / math.sqrt(max(D * D - r * r, 1e-12 * D * D))

        r_in, r_out = outline(radius), outline(radius + length)
        radius, length = r_in, max(r_out - r_in, 1e-12 * r_in)
        set_ = program.set_uniform
        set_("u_view_proj", P @ V @ _translation(center))
        set_("u_center", np.zeros(3))
        set_("u_right", cam[:3, 0])
        set_("u_up", cam[:3, 1])
        set_("u_extent", (radius + length) * 1.05)
        set_("u_radius", radius)
        set_("u_length", length)
        hairs = max(1.0, round(params.frequency / math.pi))
        set_("u_hairs", hairs)
        set_("u_phase", math.fmod(hairs * polygon_phase(M[:3, :3] / scale, V[:3, :3]), 2.0 * math.pi))
        set_("u_softness", params.softness)
        self._set_lighting(program, params, center)
        GL.glBindVertexArray(program._vao_id)
        GL.glDisable(GL.GL_CULL_FACE)
        GL.glEnable(GL.GL_BLEND)
        GL.glBlendFuncSeparate(GL.GL_SRC_ALPHA, GL.GL_ONE_MINUS_SRC_ALPHA, GL.GL_ONE, GL.GL_ONE_MINUS_SRC_ALPHA)
        GL.glDepthMask(GL.GL_FALSE)
        GL.glDrawArrays(GL.GL_TRIANGLE_STRIP, 0, 4)
        self.stats.draw_calls += 1

    def _set_model(self, program, M: np.ndarray, center, origin) -> float:
        """Model matrix from centred mesh coordinates to world coordinates minus ``origin``."""
        M3 = M[:3, :3]
        det = float(np.linalg.det(M3))
        if not math.isfinite(det) or abs(det) < 1e-300:
            raise ParameterError("furry object's pose is singular (zero scale)")
        # composed in float64, so only small numbers reach float32
        Mr = np.array(M, dtype=np.float64)
        Mr[:3, 3] = M3 @ np.asarray(center, float) + M[:3, 3] - origin
        self._model = Mr
        program.set_uniform("u_model", Mr)
        program.set_uniform("u_normal_matrix", np.linalg.inv(M3).T)
        return abs(det) ** (1.0 / 3.0)

    def _set_lighting(self, program, params, origin) -> None:
        frame, set_ = self._frame, program.set_uniform
        n, vec, rad, spot, offset = frame["lights"]
        for i in range(n):
            v = vec[i].copy()
            if v[3] > 0.5:  # a point light's position
                v[:3] -= origin
            set_(f"u_light_vec[{i}]", v)
            set_(f"u_light_radiance[{i}]", rad[i])
            set_(f"u_light_spot[{i}]", spot[i])
            set_(f"u_light_spot_offset[{i}]", float(offset[i]))
        set_("u_ambient_light", frame["ambient"])
        set_("u_cam_pos", frame["cam_pos"] - origin)
        set_("u_base_color", params.base_color)
        set_("u_tip_color", params.tip_color)
        set_("u_ambient", params.ambient)
        set_("u_diffuse", params.diffuse)
        set_("u_specular", params.specular)
        set_("u_shininess", params.shininess)
        set_("u_shadow", params.shadow)

    def _set_uniforms(self, program, scene, node: FurNode, V, P, n_layers: int) -> None:
        params, mesh, frame = node.params, node.mesh_data, self._frame
        M = scene.get_pose(node)
        # the shaders work in world space shifted to the object's centre, so
        # float32 resolves the object however far it is from the origin
        origin = self._origin = (M @ np.append(mesh.center, 1.0))[:3]
        scale = self._set_model(program, M, mesh.center, origin)
        set_ = program.set_uniform
        set_("u_view_proj", P @ V @ _translation(origin))
        set_("u_layers", n_layers)
        set_("u_length", node.length_object * scale)
        set_("u_frequency", params.frequency)
        set_("u_softness", params.softness)
        wind = self.wind_uniforms(scene, node, frame["time"])
        if wind is not None:
            set_("u_wind_dir", wind["direction"])
            set_("u_wind_strength", wind["strength"])
            set_("u_wind_phase", wind["phase"])
            set_("u_wind_wavenumber", wind["wavenumber"])
            set_("u_center", wind["center"] - origin)
            set_("u_radius", wind["radius"])
        self._set_lighting(program, params, origin)
        set_("u_tilt", params.tilt)
        set_("u_radius_world", mesh.radius * scale)
        set_("u_obj_center", np.zeros(3))  # the uploaded positions are centred
        set_("u_obj_radius", mesh.radius)
        if params.noise:
            GL.glActiveTexture(GL.GL_TEXTURE0)
            GL.glBindTexture(GL.GL_TEXTURE_2D, self._noise_texture(params.frequency, params.seed))
            set_("u_noise", 0)
            set_("u_noise_jitter", params.noise_jitter)
            set_("u_noise_freq_var", params.noise_frequency_variation)
        if params.aa:
            GL.glActiveTexture(GL.GL_TEXTURE1)
            GL.glBindTexture(GL.GL_TEXTURE_2D, self._coverage_texture(n_layers, params.softness, node.fur_space))
            GL.glActiveTexture(GL.GL_TEXTURE0)
            set_("u_coverage", 1)


class OffscreenRenderer(FurRenderer):
    """A :class:`FurRenderer` with its own headless EGL context.

    ``render`` returns the image: (H, W, 4) float32 display-encoded RGBA.
    """

    def __init__(self, width: int = 640, height: int = 480, msaa: int = 0,
                 color_format: str = "rgba16f", blur: str = "none", blur_radius: Optional[float] = None):
        self._platform = _pyrender.egl_context(width, height)
        try:
            super().__init__(width, height, msaa=msaa, color_format=color_format, blur=blur,
                             blur_radius=blur_radius)
        except BaseException:
            # dropped, pyrender's EGLPlatform would eglTerminate the display
            # and with it every other EGL context of the process
            _pyrender.egl_release(self._platform)
            self._platform = None
            raise

    def render_rgba(self, scene, time: float = 0.0, supersample: int = 1) -> np.ndarray:
        """Render and read back; ``supersample`` K renders K x K larger and box-filters down
        (in linear light)."""
        if isinstance(supersample, bool) or not isinstance(supersample, (int, np.integer)) or supersample < 1:
            raise ParameterError(f"supersample must be an integer >= 1, got {supersample!r}")
        w, h = self.width, self.height
        if supersample == 1:
            self.draw(scene, time)
            return self.read()
        check_size(w * supersample, h * supersample)
        radius = self._blur_radius
        try:
            self.resize(w * supersample, h * supersample)
            # the blur is specified at the output size
            self._blur_radius = None if radius is None else min(radius * supersample, 32.0)
            self.draw(scene, time)
            big = self.read()
        finally:
            self._blur_radius = radius
            self.resize(w, h)
        return downsample(big, supersample)

    def activate(self) -> None:
        self._platform.make_current()

    def delete(self) -> None:
        if getattr(self, "_platform", None) is None:
            return
        self._platform.make_current()
        super().delete()
        _pyrender.egl_release(self._platform)
        self._platform = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.delete()


def lod_from_curves(radius_px: float, params, blur: str, n_layers: int) -> int:
    """Layers for an object whose fur-padded bounding sphere spans ``radius_px`` pixels.

    The benchmark measured, at its own object size r_cal, the error of each
    N (furscene.eval.quality's curves). What the layers resolve is their spacing
    in pixels, so an object r_px across needs the N that met the target at
    r_cal scaled by r_px / r_cal: half the size, half the layers, for the
    same layer spacing on screen. At least 2, at most ``n_layers``; all
    layers when the configuration has no curve.
    """
    from ..eval import quality

    method = {"instanced": "furscene-instanced", "layers": "furscene-layers", "march": "furscene-march"}[params.draw]
    try:
        curves = quality.default_curves()
        key = quality.config_key(method, params.opacity, params.aa, params.silhouette, blur)
        radii = [c["radius_px"] for c in curves["curves"] if c["key"] == key]
        if not radii:
            return n_layers
        r_cal = float(np.exp(np.mean(np.log(radii))))
        n_cal = quality.lod_layers(r_cal, params.lod_error, curves, method=method, opacity=params.opacity,
                                   aa=params.aa, silhouette=params.silhouette, blur=blur)
    except (ValueError, OSError, KeyError):
        return n_layers
    return int(max(2, min(n_layers, math.ceil(n_cal * radius_px / r_cal))))


def polygon_phase(rotation: np.ndarray, view_rotation: np.ndarray) -> float:
    """Rotation angle (radians) the report's polygon's hair phase follows.

    The object's rotation seen from the camera, as roll (about the view
    axis) plus yaw and pitch: the rim's hairs turn with a spinning sphere.
    """
    R = view_rotation @ rotation          # object axes in camera space
    roll = math.atan2(R[1, 0], R[0, 0])
    yaw = math.atan2(R[0, 2], R[2, 2])
    pitch = math.atan2(-R[1, 2], R[2, 2])
    return roll + yaw + pitch


def downsample(img: np.ndarray, k: int) -> np.ndarray:
    """Box-filter a display-encoded (kH, kW, 4) image by k, averaging in linear light."""
    H, W = img.shape[0] // k, img.shape[1] // k
    lin = linear_from_display(img)
    lin = lin[:H * k, :W * k].reshape(H, k, W, k, 4).mean(axis=(1, 3))
    return display_from_linear(lin).astype(np.float32)


