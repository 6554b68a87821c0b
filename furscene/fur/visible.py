"""How much each layer height shows in the fur's composite, and the gain that keeps the asset's colour.

Seen head-on, a pixel of fur shows layer k with weight
``a_k * prod_{j>k} (1 - a_j)`` (the skin, k = 0, is opaque), averaged over
the hair pattern. :func:`layer_weights` evaluates that on a patch of the
pattern's own numpy twin (:mod:`furscene.fur.strands` or the report's
function in :mod:`furscene.fur.furmath`). :func:`color_gain` uses it to
scale the root-to-tip tint of an asset's colour so that the fur's mean
displayed colour over the object is the asset's: the tint times the
self-shadowing (``1 - shadow (1 - h)``, or the strands' deep shadow) averages to 1 in luminance, instead
of darkening the asset by both.
"""
from __future__ import annotations

import math
from collections import namedtuple
from functools import lru_cache

import numpy as np

from .constants import DISPLAY_GAMMA, REPORT_LAYERS, VOLUME_MIN_COS
from .furmath import fur_alpha, fur_value_uv, layer_heights

__all__ = ["layer_weights", "color_gain", "LUMINANCE"]

#: Rec. 709 luminance of linear RGB.
LUMINANCE = np.array([0.2126, 0.7152, 0.0722])

# samples of the pattern: a patch of _CELLS x _CELLS hair cells (strands) or one period (the
# report's function), _PER_CELL samples a cell each way
_CELLS, _PER_CELL = 12, 6


def _composite_weights(alpha: np.ndarray) -> np.ndarray:
    """(N,) mean share of each layer in the inside-out 'over' composite of (N, points) alphas."""
    a = np.clip(alpha, 0.0, 1.0).copy()
    a[0] = 1.0
    above = np.vstack([np.cumprod((1.0 - a)[::-1], axis=0)[::-1][1:], np.ones((1, a.shape[1]))])
    return (a * above).mean(axis=1)


# what the weights depend on (the cache's key): the strands' twin's keywords (strand_args) as
# (keyword, value) pairs, so a field the twin reads is in the key
_Pattern = namedtuple("_Pattern", "pattern length softness frequency strand_density opacity_mode strand")

# views: |n . v| at the quantiles of its distribution over a sphere's image (density 2c: the
# projected area of the ring at c), so the weights hold for the whole object, rims included
_VIEWS = 6
_SIDE = 40          # samples per side of the patch


def _pattern_alpha(p, S, T, h):
    """Alpha of ``p``'s pattern at (s, t) and height h (arrays broadcast), on its numpy twin."""
    if p.pattern == "strands":
        from .strands import strand_uv
        return strand_uv(S, T, h, softness=p.softness, **dict(p.strand))[0]
    x, _ = fur_value_uv(S, T, p.frequency)
    return fur_alpha(x, h, p.softness)


@lru_cache(maxsize=64)
def _weights(p, layers):
    h = layer_heights(layers)
    # a patch in bounding radii on a sphere's (s, t): one unit of s spans 2 pi radii, one of t pi
    if p.pattern == "strands":
        patch = 8.0 / math.sqrt(p.strand_density)           # 8 hair spacings
    else:
        patch = 4.0 * 2.0 * math.pi ** 2 / p.frequency        # 4 periods of sin(f t)
    g = (np.arange(_SIDE) + 0.5) / _SIDE * patch
    X, Y = np.meshgrid(g, g, indexing="ij")
    out = np.zeros(layers)
    for i in range(_VIEWS):
        c = math.sqrt((i + 0.5) / _VIEWS)
        tan = math.sqrt(1.0 - c * c) / c
        # a ray entering at the top layer meets layer k this far along the surface
        shift = (layers - 1 - np.arange(layers)) / layers * p.length * tan
        S = (X[None] + shift[:, None, None]) / (2.0 * math.pi)
        alpha = _pattern_alpha(p, S, Y[None] / math.pi, h[:, None, None])
        if p.opacity_mode == "volume":   # the shells' path correction (fur_shell.frag, FUR_VOLUME)
            alpha = 1.0 - np.clip(1.0 - alpha, 1e-6, 1.0) ** ((REPORT_LAYERS / layers) / max(c, VOLUME_MIN_COS))
        out += _composite_weights(alpha.reshape(layers, -1))
    out /= _VIEWS
    out.setflags(write=False)
    return out


def layer_weights(params, layers: int) -> np.ndarray:
    """(layers,) share of each layer (0: the skin) in the head-on composite of ``params``' pattern; sums to 1."""
    from .strands import strand_args

    strand = tuple(sorted(strand_args(params).items())) if params.pattern == "strands" else ()
    key = _Pattern(params.pattern, params.length, params.softness, params.frequency, params.strand_density,
                   params.opacity_mode, strand)
    return _weights(key, int(layers))


def _mean_atten(params, h):
    """The self-shadowing at heights h: the strands' deep shadow (:mod:`furscene.fur.depth`) under a light along
    the normal, else the linear ``1 - shadow (1 - h)``. (Averaged over lights at the views' angles instead,
    the gain came out brighter: luminance ratio 1.15 on the factor-only box against 1.11, docs/look.md.)"""
    from .depth import depth_atten, depth_profile, uses_depth
    if not uses_depth(params):
        return 1.0 - params.shadow * (1.0 - h)
    prof = depth_profile(params)
    return depth_atten(h, 1.0, params.shadow, prof)


def color_gain(params, root, tip, layers: int) -> float:
    """The factor on the tint (``root`` at the skin, ``tip`` at the tips, linear RGB) that makes the
    tinted, self-shadowed fur's mean displayed luminance that of the untinted asset: the display-space
    composite ``sum_k w_k (g(h_k))^(1/gamma)`` of ``g(h) = luminance(tint(h)) (1 - shadow (1 - h))``
    equals 1 after the gain. 1 where the tint and shadow are black (nothing to restore)."""
    w = layer_weights(params, layers)
    h = layer_heights(int(layers))
    tint = np.asarray(root, float)[None, :] * (1.0 - h)[:, None] + np.asarray(tip, float)[None, :] * h[:, None]
    g = (tint @ LUMINANCE) * _mean_atten(params, h)
    shown = float(w @ np.maximum(g, 0.0) ** (1.0 / DISPLAY_GAMMA))
    if not shown > 1e-6:
        return 1.0
    return shown ** -DISPLAY_GAMMA
