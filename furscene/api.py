"""The public renderers, composed: the render layer's renderers with the calibrated LOD policy.

Above every room (it may import them all): ``furscene.FurRenderer`` and
``furscene.OffscreenRenderer`` are these, so ``FurParams(lod_error=...)``
works out of the box, while :mod:`furscene.render` itself knows nothing of
the benchmark's curves.
"""
from __future__ import annotations

from .eval.lod import default_lod
from .render import renderer as _renderer

__all__ = ["FurRenderer", "OffscreenRenderer"]


class FurRenderer(_renderer.FurRenderer):
    __doc__ = _renderer.FurRenderer.__doc__

    def __init__(self, *args, lod=None, **kwargs):
        super().__init__(*args, lod=default_lod() if lod is None else lod, **kwargs)


class OffscreenRenderer(_renderer.OffscreenRenderer):
    __doc__ = _renderer.OffscreenRenderer.__doc__

    def __init__(self, *args, lod=None, **kwargs):
        super().__init__(*args, lod=default_lod() if lod is None else lod, **kwargs)
