"""Per-object decisions the renderer makes before it draws: the layers an object gets, its springs' lag."""
from __future__ import annotations

import math
from typing import Optional, Sequence

from ..fur import furmath
from ..fur.dynamics import MotionState, lag_matrix
from .frame import FrameState, pixel_radius
from .resources import LruCache

__all__ = ["LodLayers", "advance_springs"]


class LodLayers:
    """Layers to draw for an object: all, or what the LOD policy gives an object this small on screen.

    The object's pixel radius is quantised to 2^(1/8) steps and the policy's
    answer cached, so there are no policy lookups per frame.
    """

    def __init__(self, policy=None, size: int = 256):
        self.policy = policy
        self._cache: LruCache[tuple, int] = LruCache(size, lambda n: None)

    def layers(self, frame: FrameState, scene, node, n_layers: int) -> int:
        params = node.params
        if self.policy is None or params.lod_error <= 0.0 or n_layers <= 2:
            return n_layers
        r_px = pixel_radius(frame, scene.get_pose(node), node)
        q = int(round(8.0 * math.log2(max(r_px, 1e-3))))
        key = (q, params.lod_error, params.draw, params.opacity, params.aa, params.silhouette, n_layers,
               frame.blur)
        n = self._cache.get(key)
        if n is None:
            n = self._cache.put(key, int(self.policy.layers(2.0 ** (q / 8.0), params, frame.blur, n_layers)))
        return n


def advance_springs(motion: MotionState, scene, nodes: Sequence, time: float) -> dict:
    """Secondary motion: each springy object's lag matrix at ``time`` (the springs advance once per draw)."""
    lags = {}
    for node in nodes:
        p = node.params
        if p.stiffness > 0.0:
            pose = scene.get_pose(node)
            lag = motion.lag(node, pose, time, p.stiffness, p.damping)
            lags[node] = lag_matrix(lag, node.mesh_data.center, node.length_object * furmath.uniform_scale(pose))
    return lags
