"""Image size limits and their one check, shared by the renderer, its passes, the baseline and the eval.

It sits beside :mod:`furscene.fur.params` (whose :class:`ParameterError` it raises)
so every layer above can validate a width and height the same way.
"""
from __future__ import annotations

from typing import Tuple

import numpy as np

from .errors import ParameterError

__all__ = ["MAX_PIXELS", "MAX_SIDE", "check_size"]

MAX_PIXELS = 64 * 1024 * 1024
"""Largest framebuffer (width x height, supersampling included) we allocate."""
MAX_SIDE = 16384
"""Largest framebuffer side (llvmpipe's limit)."""


def check_size(width: int, height: int) -> Tuple[int, int]:
    """Validate an image size; returns it as ints, raises ParameterError naming the limit."""
    for name, v in (("width", width), ("height", height)):
        if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, np.integer)):
            raise ParameterError(f"{name} must be an integer, got {v!r}")
        if v < 1:
            raise ParameterError(f"{name} must be >= 1, got {v}")
        if v > MAX_SIDE:
            raise ParameterError(f"{name} must be <= {MAX_SIDE} (the GL limit), got {v}")
    if width * height > MAX_PIXELS:
        raise ParameterError(f"image of {width}x{height} pixels is over the limit of {MAX_PIXELS} pixels "
                             "(furscene.render.renderer.MAX_PIXELS); render smaller or with less supersampling")
    return int(width), int(height)
