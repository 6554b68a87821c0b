"""Lights as the fur shaders (and the CPU ground truth) take them: the pure parts.

One definition, so the GPU and the numpy mirror cannot drift apart; reading
a pyrender scene's lights is :func:`furscene.render.lights.scene_lights`.
Radiance is colour x intensity, as pyrender's shader has it. A spot light's cone is pyrender's: with ``c = cos`` of the angle between the
spot's axis and the direction to the point, the radiance is scaled by
``clamp(c * scale + offset, 0, 1)^2``, ``scale = 1 / max(0.001, cos(inner) -
cos(outer))``, ``offset = -cos(outer) * scale`` (pyrender/renderer.py).
Other lights get ``scale = 0, offset = 1``: a factor of 1.
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np

__all__ = ["MAX_LIGHTS", "SceneLights", "cone_factor"]

MAX_LIGHTS = 8
"""Lights a fur shader takes (the first in name order; furscene.render.variant unrolls the loop)."""


class SceneLights(NamedTuple):
    vec: np.ndarray       # (n, 4) float64: xyz direction to the light (w = 0) or its position (w = 1)
    radiance: np.ndarray  # (n, 3) float64: colour x intensity
    spot: np.ndarray      # (n, 4) float64: xyz the spot's axis (where it shines), w the cone scale
    offset: np.ndarray    # (n,) float64: the cone offset

    @property
    def count(self) -> int:
        return len(self.vec)


def cone_factor(spot: np.ndarray, offset: float, to_light: np.ndarray) -> np.ndarray:
    """The cone's factor for unit directions ``to_light`` (..., 3): 1 for non-spot lights."""
    cd = np.clip(-(to_light @ np.asarray(spot[:3], float)), 0.0, 1.0)
    f = np.clip(cd * float(spot[3]) + float(offset), 0.0, 1.0)
    return f * f
