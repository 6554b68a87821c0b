"""Post-process passes on the resolved frame: the Gaussian blur.

:class:`BlurPass` blurs a resolved colour texture into a framebuffer the
caller owns, with full-screen triangles in the current GL context.

``mode='full'`` is the report's blur: a separable Gaussian over the whole
image, one pass along x into an intermediate float texture the pass owns,
one along y into the target.

``mode='edges'`` is the blur the report wished for, only at the object's
silhouette. An outline pass marks the skin's outline from the depth buffer
(background pixels, depth 1.0, next to object pixels: the shells write no
depth); the two blur passes dilate that mark by the blur radius with a
smooth falloff while they blur, giving a weight ``w`` in [0, 1]; on the
*background side* of the outline, where the fur fringe is, the second pass
composites the blurred fur under the sharp one. Every pixel of the object,
and every pixel out of reach of the outline, is the input bit for bit.

The fringe formula (``fringe()`` in ``shaders/fur_post_blur.frag``): with a
background that is not opaque the image holds the coverage, and the pass
adds the blurred coverage to the sharp one, ``P = P_s + w P_b``,
``a = a_s + w a_b`` (premultiplied), scaled down together where ``a``
would pass 1. With an opaque background the coverage is gone from the
image; there the result is ``s + w (b - background)`` kept between the
sharp and the blurred pixel. Why not a plain blend: N shells under-cover
the fringe at grazing angles (the gaps between shells), so filling it
beats softening it (measurements in docs/NOTES.md, "render").

Blurring happens in linear light by default (each source tap decoded with
``max(c, 0) ** gamma`` as :mod:`furscene.io.imageio` does, the result
encoded), as the supersampled reference averages; ``linear_light=False``
blurs the display-encoded values, as the report's 8-bit pass did.

Kernel weights are computed here in numpy (:func:`gaussian_weights`) and
passed as uniform arrays; ``radius`` is 3 sigma with scipy's half-width
rule (``gaussian_filter1d(..., truncate=3)``), and border handling is
clamp-to-edge (scipy's ``mode='nearest'``). Every tap is its own
``texelFetch``: the bilinear trick (two taps per fetch) would halve the
fetches, but it mixes a NaN texel into its neighbour before the shader can
drop it. A non-finite input texel never spreads: it is left out of every
kernel (the other weights renormalised) and written out as 0.

GL objects are made on the first :meth:`BlurPass.apply` (the constructor
makes none), and the 'edges' textures only when that mode is used.
"""
from __future__ import annotations

import math
from typing import Dict, Optional, Sequence, Tuple

import numpy as np

from . import _gl_platform  # noqa: F401  (EGL before OpenGL loads)
from OpenGL import GL

from ..fur.params import ParameterError
from ..io.imageio import DEFAULT_GAMMA
from ..fur.sizes import check_size as _check_size
from .variant import post_defines

__all__ = ["BlurPass", "PostPass", "BLUR_MODES", "BLUR_CHOICES", "MAX_RADIUS", "check_blur_mode",
           "check_blur_radius", "gaussian_weights", "blur_taps", "edge_profile"]

BLUR_MODES = ("full", "edges")
"""Modes of :meth:`BlurPass.apply`."""
MAX_RADIUS = 32
"""Largest blur radius in pixels (the shader's uniform arrays have MAX_RADIUS + 1 entries)."""
BLUR_CHOICES = ("none", *BLUR_MODES)
"""A renderer's blur setting: no pass at all, or one of :data:`BLUR_MODES`."""


def check_blur_mode(mode) -> str:
    """``mode`` if it is one of :data:`BLUR_CHOICES`, else a ParameterError naming it."""
    if mode not in BLUR_CHOICES:
        raise ParameterError(f"blur must be one of {', '.join(BLUR_CHOICES)}, got {mode!r}")
    return mode


def check_blur_radius(radius) -> Optional[float]:
    """``radius`` (pixels, 3 sigma) if None or a number in [0, MAX_RADIUS], else a ParameterError."""
    if radius is not None and (isinstance(radius, bool) or not isinstance(radius, (int, float))
                               or not math.isfinite(radius) or not 0.0 <= radius <= MAX_RADIUS):
        raise ParameterError(f"blur_radius must be a number of pixels in [0, {MAX_RADIUS}], got {radius!r}")
    return radius


VERTEX_SHADER = "fur_post_fullscreen.vert"
BLUR_SHADER = "fur_post_blur.frag"
EDGE_SHADER = "fur_post_edges.frag"


def default_radius(mode: str, height: int) -> float:
    """The blur radius (pixels, 3 sigma) furscene uses when none is given.

    'edges': ``10 sqrt(height / 480)`` (the best radius grows with the image;
    see docs/NOTES.md, "render"); 'full' only softens, ``max(1, height / 320)``.
    """
    if mode == "full":
        return float(min(max(height / 320.0, 1.0), MAX_RADIUS))
    return float(min(max(10.0 * math.sqrt(height / 480.0), 1.0), MAX_RADIUS))


def _check_radius(radius) -> float:
    if isinstance(radius, bool) or not isinstance(radius, (int, float, np.integer, np.floating)):
        raise ValueError(f"blur radius must be a number of pixels, got {radius!r}")
    r = float(radius)
    if not math.isfinite(r) or r < 0.0 or r > MAX_RADIUS:
        raise ValueError(f"blur radius must be in [0, {MAX_RADIUS}] pixels, got {radius!r}")
    return r


def blur_taps(radius: float) -> int:
    """Half-width in pixels of the kernel for ``radius`` (= 3 sigma).

    scipy's rule for ``gaussian_filter1d(sigma, truncate=3)``:
    ``int(3 * sigma + 0.5)``; 0 means a copy.
    """
    sigma = _check_radius(radius) / 3.0
    return int(3.0 * sigma + 0.5)


def gaussian_weights(radius: float) -> np.ndarray:
    """One-sided normalised Gaussian weights for ``radius`` = 3 sigma pixels.

    Returns
    -------
    (taps + 1,) float64
        ``w[k]`` is the weight of offsets +k and -k, and
        ``w[0] + 2 * w[1:].sum() == 1``; ``[1.0]`` when the radius rounds to
        no taps.
    """
    n = blur_taps(radius)
    if n == 0:
        return np.ones(1)
    sigma = float(radius) / 3.0
    k = np.arange(n + 1, dtype=np.float64)
    w = np.exp(-0.5 * (k / sigma) ** 2)
    return w / (w[0] + 2.0 * w[1:].sum())


def edge_profile(taps: int) -> np.ndarray:
    """Falloff of the edge-blur weight with the distance (per axis) from the outline.

    ``1 - smoothstep(0, taps + 1, k)``: 1 on the outline, 0 from one pixel
    past the kernel's reach. The 2-D weight is the product of the two
    axes' falloffs, maximised over the outline pixels in reach.

    Returns
    -------
    (taps + 1,) float64 in (0, 1]
    """
    if isinstance(taps, bool) or not isinstance(taps, (int, np.integer)) or taps < 0:
        raise ValueError(f"taps must be an integer >= 0, got {taps!r}")
    t = np.arange(taps + 1, dtype=np.float64) / (taps + 1)
    return 1.0 - t * t * (3.0 - 2.0 * t)


def _check_background(background) -> np.ndarray:
    bg = np.asarray(background, dtype=np.float64)
    if bg.shape != (4,) or not np.all(np.isfinite(bg)):
        raise ValueError(f"background must be 4 finite numbers (RGBA), got {background!r}")
    return bg


def _texture(internal: int, fmt: int, width: int, height: int) -> int:
    tid = GL.glGenTextures(1)
    GL.glBindTexture(GL.GL_TEXTURE_2D, tid)
    GL.glTexImage2D(GL.GL_TEXTURE_2D, 0, internal, width, height, 0, fmt, GL.GL_FLOAT, None)
    # texelFetch ignores filtering, but the default mipmapped min filter
    # would leave a texture without mipmaps incomplete (it reads as 0)
    for p in (GL.GL_TEXTURE_MIN_FILTER, GL.GL_TEXTURE_MAG_FILTER):
        GL.glTexParameteri(GL.GL_TEXTURE_2D, p, GL.GL_NEAREST)
    for p in (GL.GL_TEXTURE_WRAP_S, GL.GL_TEXTURE_WRAP_T):
        GL.glTexParameteri(GL.GL_TEXTURE_2D, p, GL.GL_CLAMP_TO_EDGE)
    GL.glBindTexture(GL.GL_TEXTURE_2D, 0)
    return tid


def _framebuffer(textures: Sequence[int], what: str) -> int:
    fbo = GL.glGenFramebuffers(1)
    GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, fbo)
    attachments = [GL.GL_COLOR_ATTACHMENT0 + i for i in range(len(textures))]
    for att, tid in zip(attachments, textures):
        GL.glFramebufferTexture2D(GL.GL_FRAMEBUFFER, att, GL.GL_TEXTURE_2D, tid, 0)
    GL.glDrawBuffers(len(attachments), attachments)
    status = GL.glCheckFramebufferStatus(GL.GL_FRAMEBUFFER)
    GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, 0)
    if status != GL.GL_FRAMEBUFFER_COMPLETE:
        GL.glDeleteFramebuffers(1, [fbo])
        raise RuntimeError(f"blur {what} framebuffer incomplete: 0x{int(status):x}")
    return fbo


class BlurPass:
    """Separable Gaussian blur of a resolved frame: the whole image or the silhouette.

    Parameters
    ----------
    program_cache : furscene.render._pyrender.FurProgramCache
        The renderer's program cache (``FurRenderer.program_cache``); the
        pass's programs are built and kept there, per GL context.
    linear_light : bool
        Blur in linear light (default; lower error against the
        supersampled reference) or on the display-encoded values (the
        report's pass).
    gamma : float
        The display encoding's exponent (:data:`furscene.io.imageio.DEFAULT_GAMMA`).

    Notes
    -----
    Allocates on first use, and again after a size change: an RGBA32F
    intermediate texture and its framebuffer (both modes); for 'edges' also
    an R8 outline texture, an R32F mask texture and two framebuffers.
    Per call, with ``taps = int(radius + 0.5)``: 'full' draws 2 passes of
    ``2 taps + 1`` colour fetches per pixel; 'edges' draws an outline pass
    (5 depth fetches), a first-axis pass (``2 taps + 1`` colour and mask
    fetches) and a second-axis pass that costs 2 fetches on object pixels,
    ``2 taps + 3`` on background pixels, and a full blur only within reach
    of the outline.
    """

    def __init__(self, program_cache, linear_light: bool = True, gamma: float = DEFAULT_GAMMA):
        if not isinstance(linear_light, bool):
            raise ValueError(f"linear_light must be True or False, got {linear_light!r}")
        if isinstance(gamma, bool) or not isinstance(gamma, (int, float)) or not (0.0 < gamma < math.inf):
            raise ValueError(f"gamma must be a finite number > 0, got {gamma!r}")
        self.program_cache = program_cache
        self.linear_light = linear_light
        self.gamma = float(gamma)
        self.size: Optional[Tuple[int, int]] = None
        """(width, height) of the allocated textures, or None."""
        self.passes = 0
        """Number of full-screen draws made (for tests and benchmarks)."""
        self._vao: Optional[int] = None
        self._tmp: Optional[Tuple[int, int]] = None               # (texture, fbo)
        self._edges: Optional[Tuple[int, int, int, int]] = None   # (outline, mask, outline fbo, mrt fbo)

    def __repr__(self) -> str:
        size = "unallocated" if self.size is None else f"{self.size[0]}x{self.size[1]}"
        light = "linear" if self.linear_light else "display"
        return f"BlurPass({size}, {light} light, gamma={self.gamma}, passes={self.passes})"

    # -- public ---------------------------------------------------------
    def apply(self, color_tex: int, depth_tex: int, width: int, height: int, mode: str,
              radius: float, target_fbo: int, background=(0.0, 0.0, 0.0, 0.0)) -> None:
        """Blur ``color_tex`` into ``target_fbo``.

        Parameters
        ----------
        color_tex : int
            GL name of the resolved colour texture, (height, width) RGBA,
            display-encoded (a float format keeps the blur free of banding).
        depth_tex : int
            GL name of the resolved depth texture (window depth, 1.0 =
            background); read by mode 'edges' only.
        width, height : int
            Size of both textures and of the target.
        mode : {'full', 'edges'}
        radius : float
            Blur radius in pixels (3 sigma), in [0, MAX_RADIUS]; a radius
            under 0.5 is a copy.
        target_fbo : int
            Framebuffer to write (its draw buffer, same size), owned by the
            caller; it must not have ``color_tex`` attached.
        background : sequence of 4 float
            The scene's clear colour (``scene.bg_color``), display-encoded
            RGBA: 'edges' adds blurred fur over it.

        Notes
        -----
        Leaves framebuffer 0, program 0, VAO 0 and texture units 0-3
        unbound; restores the viewport and the depth test, blending, culling
        and scissor switches.
        """
        if mode not in BLUR_MODES:
            raise ValueError(f"blur mode must be one of {', '.join(BLUR_MODES)}, got {mode!r}")
        width, height = _check_size(width, height)
        weights = gaussian_weights(radius)
        bg = _check_background(background)
        taps = len(weights) - 1
        edges = mode == "edges" and taps > 0
        self._allocate(width, height, edges)
        state = self._save_state()
        try:
            GL.glViewport(0, 0, width, height)
            if taps == 0:
                # one tap of weight 1 in display space: the input unchanged,
                # a non-finite texel replaced by 0
                self._blur_draw(self._program(1, taps, linear=False), target_fbo, weights, 0, u_color=color_tex)
            elif not edges:
                self._blur_draw(self._program(1, taps), self._tmp[1], weights, 0, u_color=color_tex)
                self._blur_draw(self._program(2, taps), target_fbo, weights, 1, u_color=self._tmp[0])
            else:
                self._apply_edges(color_tex, depth_tex, target_fbo, weights, taps, bg)
        finally:
            self._restore_state(state)

    def delete(self) -> None:
        """Free the pass's textures, framebuffers and VAO (the programs belong to the cache)."""
        self._free_targets()
        if self._vao is not None:
            GL.glDeleteVertexArrays(1, [self._vao])
            self._vao = None

    # -- internals ------------------------------------------------------
    def _program(self, stage: int, taps: int, edges: bool = False, linear: Optional[bool] = None):
        # the loops unrolled for the kernel's width: 0.85x the post pass of --preset report
        # (docs/NOTES.md, march slabs); the program cache keeps a program per width in use
        linear = self.linear_light if linear is None else linear
        return self.program_cache.get_fur_program(VERTEX_SHADER, BLUR_SHADER,
                                                  post_defines(stage, edges, linear, MAX_RADIUS, taps))

    def _allocate(self, width: int, height: int, edges: bool) -> None:
        if self.size != (width, height):
            self._free_targets()
            self.size = (width, height)
        if self._vao is None:
            self._vao = GL.glGenVertexArrays(1)
        if self._tmp is None:
            tex = _texture(GL.GL_RGBA32F, GL.GL_RGBA, width, height)
            self._tmp = (tex, _framebuffer([tex], "intermediate"))
        if edges and self._edges is None:
            outline = _texture(GL.GL_R8, GL.GL_RED, width, height)
            mask = _texture(GL.GL_R32F, GL.GL_RED, width, height)
            self._edges = (outline, mask, _framebuffer([outline], "outline"),
                           _framebuffer([self._tmp[0], mask], "edge blur"))

    def _free_targets(self) -> None:
        if self._tmp is not None:
            GL.glDeleteFramebuffers(1, [self._tmp[1]])
            GL.glDeleteTextures([self._tmp[0]])
            self._tmp = None
        if self._edges is not None:
            GL.glDeleteFramebuffers(2, list(self._edges[2:]))
            GL.glDeleteTextures(list(self._edges[:2]))
            self._edges = None
        self.size = None

    def _set_kernel(self, program, weights: np.ndarray, profile: bool) -> None:
        # the program skips values it already holds
        for k, v in enumerate(weights):
            program.set_uniform(f"u_weights[{k}]", float(v))
        if profile:
            for k, v in enumerate(edge_profile(len(weights) - 1)):
                program.set_uniform(f"u_profile[{k}]", float(v))
        program.set_uniform("u_gamma", self.gamma)

    def _blur_draw(self, program, fbo: int, weights: np.ndarray, axis: int, profile: bool = False,
                   **textures: int) -> None:
        program.bind()
        self._set_kernel(program, weights, profile)
        program.set_uniform("u_axis", axis)
        self._bind_textures(program, textures)
        self._draw(fbo)

    def _apply_edges(self, color_tex: int, depth_tex: int, target_fbo: int, weights: np.ndarray, taps: int,
                     background: np.ndarray) -> None:
        outline_tex, mask_tex, outline_fbo, mrt_fbo = self._edges
        program = self.program_cache.get_fur_program(VERTEX_SHADER, EDGE_SHADER, {})
        program.bind()
        self._bind_textures(program, {"u_depth": depth_tex})
        self._draw(outline_fbo)
        # along x: blur the colour into the intermediate, dilate the outline into the mask
        self._blur_draw(self._program(1, taps, edges=True), mrt_fbo, weights, 0, profile=True,
                        u_color=color_tex, u_mask=outline_tex)
        # along y: finish the mask, add the blurred fur beyond the outline
        program = self._program(2, taps, edges=True)
        bg = background.copy()
        if self.linear_light:
            bg[:3] = np.maximum(bg[:3], 0.0) ** self.gamma
        program.bind()
        program.set_uniform("u_background", bg)
        self._blur_draw(program, target_fbo, weights, 1, profile=True, u_color=self._tmp[0],
                        u_mask=mask_tex, u_sharp=color_tex, u_depth=depth_tex)

    @staticmethod
    def _bind_textures(program, textures: Dict[str, int]) -> None:
        for unit, (name, tid) in enumerate(textures.items()):
            GL.glActiveTexture(GL.GL_TEXTURE0 + unit)
            GL.glBindTexture(GL.GL_TEXTURE_2D, tid)
            program.set_uniform(name, unit)

    def _draw(self, fbo: int) -> None:
        # bound per draw: building a program (on its first use) unbinds the VAO
        GL.glBindVertexArray(self._vao)
        GL.glBindFramebuffer(GL.GL_DRAW_FRAMEBUFFER, fbo)
        GL.glDrawArrays(GL.GL_TRIANGLES, 0, 3)
        self.passes += 1

    _CAPS = (GL.GL_DEPTH_TEST, GL.GL_BLEND, GL.GL_CULL_FACE, GL.GL_SCISSOR_TEST)

    def _save_state(self):
        caps = {cap: bool(GL.glIsEnabled(cap)) for cap in self._CAPS}
        viewport = [int(v) for v in GL.glGetIntegerv(GL.GL_VIEWPORT)]
        for cap in self._CAPS:
            GL.glDisable(cap)
        return caps, viewport

    def _restore_state(self, state) -> None:
        caps, viewport = state
        for unit in range(4):
            GL.glActiveTexture(GL.GL_TEXTURE0 + unit)
            GL.glBindTexture(GL.GL_TEXTURE_2D, 0)
        GL.glActiveTexture(GL.GL_TEXTURE0)
        GL.glBindVertexArray(0)
        GL.glUseProgram(0)
        GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, 0)
        GL.glViewport(*viewport)
        for cap, on in caps.items():
            (GL.glEnable if on else GL.glDisable)(cap)


class PostPass:
    """The renderer's post stage: the blur from the resolved frame into a framebuffer it owns."""

    def __init__(self, program_cache, color_format: str) -> None:
        self.program_cache = program_cache
        self.color_format = color_format
        self.target = None
        self.blur: Optional[BlurPass] = None

    def apply(self, source, mode: str, radius: float, background) -> None:
        """Blur ``source`` (a resolved :class:`furscene.render.resources.Framebuffer`) into :attr:`target`."""
        from .resources import Framebuffer

        if self.target is None:
            self.target = Framebuffer(source.width, source.height, 0, self.color_format)
        if self.blur is None:
            self.blur = BlurPass(self.program_cache)
        self.blur.apply(source.color_tex, source.depth_tex, source.width, source.height, mode, radius,
                        self.target.fbo, background=background)

    def free_target(self) -> None:
        """Drop the target (after a resize; reallocated on the next apply)."""
        if self.target is not None:
            self.target.delete()
            self.target = None

    def delete(self) -> None:
        self.free_target()
        if self.blur is not None:
            self.blur.delete()
            self.blur = None
