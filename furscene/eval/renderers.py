"""The public renderer, put together in one place: the render room's renderer with the calibrated LOD.

:func:`make_renderer` is the only place the renderer of ``furscene.FurRenderer``,
``furscene.OffscreenRenderer`` and ``furscene.render_animation``, of the CLI's
``render`` and ``batch``, of the viewer and of the benchmark is made: the
render room's :class:`~furscene.render.renderer.FurRenderer` (the caller's
GL context) or :class:`~furscene.render.offscreen.OffscreenRenderer` (its own
headless EGL context), given the level-of-detail policy calibrated by the
benchmark (:class:`furscene.eval.lod.CurvesLod`) unless another is asked for.
The render room itself knows nothing of the benchmark's curves: without a
policy it draws every layer.
"""
from __future__ import annotations

from typing import Optional

from ..render.offscreen import OffscreenRenderer
from ..render.renderer import FurRenderer, LodPolicy
from .lod import default_lod

__all__ = ["make_renderer"]


def make_renderer(width: int = 640, height: int = 480, *, offscreen: bool = True, msaa: int = 0,
                  color_format: str = "rgba16f", blur: str = "none", blur_radius: Optional[float] = None,
                  lod: Optional[LodPolicy] = None) -> FurRenderer:
    """The public renderer: an :class:`OffscreenRenderer` (``offscreen``), else a :class:`FurRenderer`
    drawing in the GL context current now (a window's).

    ``lod``: the level-of-detail policy for objects with ``FurParams.lod_error`` > 0; None (the
    default) is the calibrated :func:`furscene.eval.lod.default_lod`. The other parameters are the
    renderer's (see :class:`furscene.render.renderer.FurRenderer`).
    """
    cls = OffscreenRenderer if offscreen else FurRenderer
    return cls(width, height, msaa=msaa, color_format=color_format, blur=blur, blur_radius=blur_radius,
               lod=default_lod() if lod is None else lod)
