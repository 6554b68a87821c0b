"""The root-to-tip tint laid over an asset's own colour."""
from __future__ import annotations

import numpy as np

from .visible import color_gain

__all__ = ["tint_colors"]


def tint_colors(params, layers=None):
    """(root, tip) linear RGB factors on the asset's colour: ``base_color`` and ``tip_color`` over
    the tip colour's brightest channel (the roots darker than the tips by the params' own ratio,
    capped at 1), times the gain of :func:`furscene.fur.visible.color_gain` for ``layers`` (default
    ``params.layers``) that makes the tint and the self-shadowing average 1 over what the fur shows:
    the fur's mean colour is the asset's. A black tip colour gives black fur."""
    base = np.asarray(params.base_color, float)
    tip = np.asarray(params.tip_color, float)
    top = float(tip.max())
    if top <= 0.0:
        return np.zeros(3), np.zeros(3)
    root, tip = np.minimum(base / top, 1.0), tip / top
    gain = color_gain(params, root, tip, params.layers if layers is None else layers)
    return root * gain, tip * gain
