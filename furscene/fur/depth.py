"""The strands' self-shadowing (GLSL ``fur_atten`` with FUR_DEPTH, ``shaders/fur_light_pars.glsl``).

Model: an opacity-weighted deep shadow of a plane-parallel coat. Light reaching height h has crossed
the coat above it; with the hairs at random places across the surface, its transmittance is
``exp(-k tau(h) / cos_l)``, where ``tau(h)`` is the share of the coat's optical depth above h,
integrated from the mean coverage ``c(h')`` of its hairs at each height h' >= h (the dense crimped
undercoat and the sparse, tapered, varied guard hairs of the pattern's own numpy twin), as
``-log(1 - c)`` per height, and k (``DEPTH_OPTICAL``) the whole coat's effective optical depth. So the
undercoat, which covers most, darkens fast towards the roots, while the guard hairs above it barely
shadow each other, and a light at a grazing angle shadows more of the coat. The attenuation is
``1 - shadow * min((1 - T) / (1 - exp(-k)), 1)``: ``shadow`` keeps its meaning (the attenuation at the
skin under a light along the normal) and the result stays in ``[1 - shadow, 1]`` (it only removes
light). The profile is computed once per pattern and uploaded as ``u_depth``.
"""
from __future__ import annotations

from functools import lru_cache
import math

import numpy as np

from .constants import DEPTH_MIN_COS, DEPTH_OPTICAL, DEPTH_SAMPLES

__all__ = ["depth_profile", "depth_atten", "uses_depth"]

# the coverage integral: heights per profile sample, and a patch of _SIDE^2 points over _CELLS guard spacings
_FINE, _SIDE, _CELLS = 2, 40, 8


def uses_depth(params) -> bool:
    """Whether ``params``' fur shades with the deep shadow (FUR_DEPTH): the strand pattern."""
    return params.pattern == "strands"


@lru_cache(maxsize=64)
def _profile(softness, strand_density, strand) -> np.ndarray:
    from .strands import strand_uv
    n = (DEPTH_SAMPLES - 1) * _FINE
    h = (np.arange(n) + 0.5) / n                                  # midpoints of the fine steps
    patch = _CELLS / math.sqrt(strand_density)
    g = (np.arange(_SIDE) + 0.5) / _SIDE * patch
    X, Y = np.meshgrid(g, g, indexing="ij")
    kw = dict(strand)
    cover = np.array([float(np.mean(strand_uv(X / (2.0 * math.pi), Y / math.pi, hk, softness=softness, **kw)[0]))
                      for hk in h])
    sigma = -np.log(np.clip(1.0 - cover, 1e-6, 1.0))              # optical depth per height, up to a scale
    above = np.concatenate([np.cumsum(sigma[::-1])[::-1], [0.0]])  # at h = 0, 1/n, ..., 1
    share = above[::_FINE] / above[0] if above[0] > 0.0 else 1.0 - np.linspace(0.0, 1.0, DEPTH_SAMPLES)
    share = np.asarray(share, float)
    share.setflags(write=False)
    return share


def depth_profile(params) -> np.ndarray:
    """(DEPTH_SAMPLES,) share of the coat's optical depth above h = 0, 1/16, ..., 1 (1 at the skin, 0 at the
    tips), from the mean coverage of ``params``' strand pattern at each height."""
    from .strands import strand_args
    return _profile(params.softness, params.strand_density, tuple(sorted(strand_args(params).items())))


def depth_atten(h, cos_l, shadow: float, profile) -> np.ndarray:
    """The attenuation at heights h of light at cos_l to the skin's normal (GLSL ``fur_atten``, FUR_DEPTH)."""
    h = np.clip(np.asarray(h, float), 0.0, 1.0)
    x = h * (DEPTH_SAMPLES - 1)
    i = np.minimum(x.astype(int), DEPTH_SAMPLES - 2)
    prof = np.asarray(profile, float)
    tau = prof[i] + (prof[i + 1] - prof[i]) * (x - i)
    tr = np.exp(-DEPTH_OPTICAL * tau / np.maximum(np.asarray(cos_l, float), DEPTH_MIN_COS))
    return 1.0 - shadow * np.minimum((1.0 - tr) / (1.0 - math.exp(-DEPTH_OPTICAL)), 1.0)
