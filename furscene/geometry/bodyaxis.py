"""An elongated body's long axis, from its higher end to its lower: where a coat's flow runs on a back.

Hair lies down a body: from the head towards the tail and down the flanks. Gravity alone gives the
flanks; on a back (or a belly), where the skin's normal is along gravity, it has no direction along the
skin, and the hairs of a quadruped's spine would stand up in a ridge of spikes. The long horizontal axis
of an elongated mesh, pointed away from its higher end (an animal's head is higher than its tail), gives
them one. A round mesh (a sphere) or one whose two ends stand level (a teapot) has no such axis: gravity
alone. Pure numpy, once per mesh.
"""
from __future__ import annotations

import numpy as np

__all__ = ["ELONGATION_MIN", "END_RISE_MIN", "body_axis"]

ELONGATION_MIN = 1.25
"""A body is elongated when its area's spread along its long horizontal axis is at least this many times
its spread across it (standard deviations; a sphere 1, the Newell teapot 1.33, glTF's fox 5)."""

END_RISE_MIN = 0.1
"""... and its two ends (the thirds of its area farthest along the axis) stand apart in height by at least
this share of its height (the teapot's spout and handle: 0.004; the fox's head and tail: 0.26)."""


def body_axis(positions, faces, down) -> np.ndarray:
    """The unit horizontal direction (3,) from the higher end of the mesh's long axis to its lower, in the
    mesh's axes, with ``down`` (3,) its vertical; zeros when the mesh is not elongated or its ends stand
    level (:data:`ELONGATION_MIN`, :data:`END_RISE_MIN`)."""
    p = np.asarray(positions, float)
    tri = p[np.asarray(faces)]
    centre = tri.mean(axis=1)
    area = 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
    total = float(area.sum())
    up = -np.asarray(down, float)
    up = up / max(float(np.linalg.norm(up)), 1e-300)
    none = np.zeros(3)
    if not (np.isfinite(total) and total > 0.0):
        return none
    height = centre @ up
    flat = centre - height[:, None] * up
    flat = flat - (area @ flat) / total
    cov = (flat * area[:, None]).T @ flat / total
    w, v = np.linalg.eigh(cov)                        # ascending: the last is the long axis; one is ~0 (up)
    if not np.all(np.isfinite(w)) or w[-1] <= 0.0 or w[-1] < ELONGATION_MIN ** 2 * max(w[-2], 0.0):
        return none
    axis = v[:, -1] - (v[:, -1] @ up) * up
    axis = axis / max(float(np.linalg.norm(axis)), 1e-300)
    along = flat @ axis
    lo, hi = np.quantile(along, [1.0 / 3.0, 2.0 / 3.0])
    back, front = along <= lo, along >= hi
    if area[back].sum() <= 0.0 or area[front].sum() <= 0.0:
        return none
    rise = np.average(height[front], weights=area[front]) - np.average(height[back], weights=area[back])
    extent = float(np.ptp(p @ up))
    if not abs(rise) >= END_RISE_MIN * extent:
        return none
    return -np.sign(rise) * axis                      # from the higher end towards the lower
