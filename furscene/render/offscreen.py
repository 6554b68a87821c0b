"""The offscreen renderer: a FurRenderer with its own headless EGL context, and pyrender's contract.

``render(scene, flags, time)`` returns what ``pyrender.OffscreenRenderer.render``
returns: ``(color, depth)``, colour uint8 (H, W, 3), or (H, W, 4) with
``RenderFlags.RGBA``; depth float32, linear eye distance along the view axis
as pyrender computes it from the window depth (0 at the background); with
``RenderFlags.DEPTH_ONLY`` the depth alone. The fur's skin writes depth, its
shells do not. ``render_rgba`` is the float method: (H, W, 4) float32
display-encoded RGBA, optionally supersampled.
"""
from __future__ import annotations

from typing import Optional

import numpy as np

from . import _gl_platform  # noqa: F401  (chooses EGL before OpenGL loads)
from pyrender.constants import RenderFlags

from . import _pyrender
from .ownership import Owner
from ..fur.params import ParameterError
from ..io.imageio import display_from_linear, linear_from_display
from .renderer import FurRenderer, LodPolicy, check_size

__all__ = ["OffscreenRenderer", "RenderFlags", "SUPPORTED_FLAGS", "linear_depth", "downsample"]

SUPPORTED_FLAGS = RenderFlags.RGBA | RenderFlags.DEPTH_ONLY | RenderFlags.OFFSCREEN
"""The pyrender render flags ``OffscreenRenderer.render`` honours (OFFSCREEN: it always is)."""


def _flag_names(flags: int) -> str:
    names = [name for name, v in vars(RenderFlags).items()
             if isinstance(v, int) and v and v & (v - 1) == 0 and flags & v]
    return ", ".join(names) or str(flags)


def linear_depth(window_depth: np.ndarray, znear: float, zfar: Optional[float]) -> np.ndarray:
    """pyrender's depth image from window depth in [0, 1]: eye distance, 0 where nothing was drawn."""
    depth = np.array(window_depth, dtype=np.float32)
    background = depth == 1.0
    depth = 2.0 * depth - 1.0
    hit = ~background
    if zfar is None:
        depth[hit] = 2 * znear / (1.0 - depth[hit])
    else:
        depth[hit] = (2.0 * znear * zfar) / (zfar + znear - depth[hit] * (zfar - znear))
    depth[background] = 0.0
    return depth


class OffscreenRenderer(FurRenderer):
    """A :class:`FurRenderer` with its own headless EGL context (see the module docstring).

    The context lives on an EGL display of furscene's own, so a
    ``pyrender.OffscreenRenderer`` deleted (or collected) beside it cannot
    end it; dropping this renderer without :meth:`delete` ends only its own
    context. With ``msaa=4, color_format='rgba8'`` a plain pyrender scene's
    colour is exactly pyrender's.
    """

    def __init__(self, width: int = 640, height: int = 480, msaa: int = 0,
                 color_format: str = "rgba16f", blur: str = "none", blur_radius: Optional[float] = None,
                 lod: Optional[LodPolicy] = None):
        self._platform = None
        self._owner = Owner("OffscreenRenderer")      # refuses a process forked after its parent rendered
        self._platform = _pyrender.egl_context(width, height)
        try:
            super().__init__(width, height, msaa=msaa, color_format=color_format, blur=blur,
                             blur_radius=blur_radius, lod=lod)
        except BaseException:
            _pyrender.egl_release(self._platform)
            self._platform = None
            raise

    def render(self, scene, flags: int = RenderFlags.NONE, time: float = 0.0):
        """Render as pyrender does: ``(color, depth)``, or the depth alone with ``DEPTH_ONLY``."""
        if isinstance(flags, bool) or not isinstance(flags, (int, np.integer)):
            raise ParameterError(f"flags must be pyrender RenderFlags, got {flags!r}")
        unsupported = int(flags) & ~int(SUPPORTED_FLAGS)
        if unsupported:
            raise ParameterError(f"RenderFlags {_flag_names(unsupported)} not supported by furscene's renderer "
                                 "(it honours RGBA and DEPTH_ONLY)")
        self.draw(scene, time)
        camera = scene.main_camera_node.camera
        depth = linear_depth(self._framebuffer().read_depth(), camera.znear, getattr(camera, "zfar", None))
        if flags & RenderFlags.DEPTH_ONLY:
            return depth
        rgba = self.read()
        color = np.rint(np.clip(np.nan_to_num(rgba), 0.0, 1.0) * 255.0).astype(np.uint8)
        return (color if flags & RenderFlags.RGBA else np.ascontiguousarray(color[..., :3])), depth

    def read_depth(self, scene) -> np.ndarray:
        """The depth of the last frame drawn (at this renderer's size), as :meth:`render` returns it:
        float32 eye distance along ``scene``'s camera axis, 0 at the background."""
        camera = scene.main_camera_node.camera
        return linear_depth(self._framebuffer().read_depth(), camera.znear, getattr(camera, "zfar", None))

    def render_rgba(self, scene, time: float = 0.0, supersample: int = 1) -> np.ndarray:
        """Render and read back (H, W, 4) float32 display-encoded RGBA; ``supersample`` K renders
        K x K larger and box-filters down (in linear light)."""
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
        if self._platform is None:
            raise RuntimeError("this OffscreenRenderer was deleted")
        self._owner.check()       # one line for another thread or a forked process, before EGL is asked
        self._platform.make_current()

    def delete(self) -> None:
        if getattr(self, "_platform", None) is None:
            return
        if not self._owner.in_own_process():
            self._platform = None     # a forked child's copy: its parent's GL is not ours to free (nor safe)
            return
        self._owner.check()
        self._platform.make_current()
        super().delete()
        _pyrender.egl_release(self._platform)
        self._platform = None

    def __del__(self):
        # dropped without delete(): end our own context only (its GL objects go with it)
        platform = getattr(self, "_platform", None)
        if platform is not None:
            self._platform = None
            if not self._owner.in_own_process():
                return                # a forked child's copy: no EGL call (it could hang)
            try:
                _pyrender.egl_release(platform)
            except Exception:  # pragma: no cover - interpreter shutdown
                pass

    def __reduce__(self):
        raise TypeError("an OffscreenRenderer cannot be pickled (its GL context stays in its own process): "
                        "make one in each worker")

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.delete()


def downsample(img: np.ndarray, k: int) -> np.ndarray:
    """Box-filter a display-encoded (kH, kW, 4) image by k, averaging in linear light."""
    H, W = img.shape[0] // k, img.shape[1] // k
    lin = linear_from_display(img)
    lin = lin[:H * k, :W * k].reshape(H, k, W, k, 4).mean(axis=(1, 3))
    return display_from_linear(lin).astype(np.float32)
