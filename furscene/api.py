"""The public renderers and animation, made by the one factory :func:`furscene.eval.renderers.make_renderer`.

Above every room (it may import them all). ``furscene.FurRenderer(...)`` and
``furscene.OffscreenRenderer(...)`` return the render room's renderers with
the calibrated level of detail, so ``FurParams(lod_error=...)`` works out of
the box, and ``furscene.render_animation`` makes its own renderer the same
way when it is not given one; :mod:`furscene.render` itself knows nothing of
the benchmark's curves.
"""
from __future__ import annotations

from typing import Optional, Tuple

from .eval.renderers import make_renderer
from .render import animate as _animate
from .render.offscreen import OffscreenRenderer as _Offscreen
from .render.renderer import FurRenderer as _InContext, LodPolicy

__all__ = ["FurRenderer", "OffscreenRenderer", "render_animation"]


def FurRenderer(width: int = 640, height: int = 480, msaa: int = 0, color_format: str = "rgba16f",  # noqa: N802
                blur: str = "none", blur_radius: Optional[float] = None,
                lod: Optional[LodPolicy] = None) -> _InContext:
    return make_renderer(width, height, offscreen=False, msaa=msaa, color_format=color_format, blur=blur,
                         blur_radius=blur_radius, lod=lod)


def OffscreenRenderer(width: int = 640, height: int = 480, msaa: int = 0,  # noqa: N802
                      color_format: str = "rgba16f", blur: str = "none", blur_radius: Optional[float] = None,
                      lod: Optional[LodPolicy] = None) -> _Offscreen:
    return make_renderer(width, height, offscreen=True, msaa=msaa, color_format=color_format, blur=blur,
                         blur_radius=blur_radius, lod=lod)


_MADE_BY = ("\n\n    Made by :func:`furscene.eval.renderers.make_renderer`: ``lod=None`` (the default) is the "
            "calibrated\n    :class:`furscene.eval.lod.CurvesLod`; the object returned is a :class:`{}`.")
FurRenderer.__doc__ = _InContext.__doc__ + _MADE_BY.format("furscene.render.renderer.FurRenderer")
OffscreenRenderer.__doc__ = _Offscreen.__doc__ + _MADE_BY.format("furscene.render.offscreen.OffscreenRenderer")


def render_animation(scene, path, frames: int, fps: float = 30.0, *, renderer=None,
                     size: Tuple[int, int] = (640, 480), **options) -> _animate.AnimationResult:
    """:func:`furscene.render.animate.render_animation` (every option there), its ``renderer`` optional:
    without one, an :func:`OffscreenRenderer` of ``size`` (with the calibrated level of detail) is
    made for these frames and freed after them."""
    if renderer is not None:
        return _animate.render_animation(scene, path, frames, fps, renderer=renderer, **options)
    own = make_renderer(*size)
    try:
        return _animate.render_animation(scene, path, frames, fps, renderer=own, **options)
    finally:
        own.delete()
