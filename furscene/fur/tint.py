"""The root-to-tip tint laid over an asset's own colour."""
from __future__ import annotations

import numpy as np

__all__ = ["tint_colors"]


def tint_colors(params):
    """(root, tip) linear RGB factors: ``base_color`` and ``tip_color`` over the tip colour's
    brightest channel, so the tips show the asset's colour as it is and the roots are darker
    by the same ratio as the params' own colours (capped at 1: the fur is never brighter than
    the asset); a black tip colour gives black fur."""
    base = np.asarray(params.base_color, float)
    tip = np.asarray(params.tip_color, float)
    top = float(tip.max())
    if top <= 0.0:
        return np.zeros(3), np.zeros(3)
    return np.minimum(base / top, 1.0), tip / top
