"""Secondary motion: a damped spring per furry object that makes its fur lag and settle.

The spring follows the object's pose: a lagging copy of the pose's 3x4
affine part is pulled towards the pose, ``x'' = k (pose - x) - 2 zeta
sqrt(k) x'``, integrated from one draw's scene time to the next with the
pose moving linearly in between (semi-implicit Euler, the damping implicit, in equal substeps of at
most :data:`MAX_STEP`), so the same sequence of (pose, time) always gives
the same lag. Where the lagging pose puts a point, minus where the pose
puts it, is how far the fur's tips trail: divided by the fur length it is
one more bend vector (:mod:`furscene.fur.strand`). Translation and rotation
are handled alike, as the affine matrix's entries.
"""
from __future__ import annotations

import math
import weakref
from typing import Optional

import numpy as np

__all__ = ["PoseSpring", "MotionState", "lag_matrix", "joint_lags", "MAX_STEP", "MAX_GAP"]

MAX_STEP = 1.0 / 240.0
"""Longest integration substep, seconds (stable and accurate for stiffness up to 1e4)."""

MAX_GAP = 10.0
"""A time step longer than this (or backwards) restarts the spring at rest: the fur has settled."""


class PoseSpring:
    """The lagging pose of one object: state (3, 4) position and velocity, and the last time.
    A stack of poses (..., 4, 4) gives a stack of independent springs (a skin's joints: the
    springs are linear, so a skinned vertex's lag is the blend of its joints' lags, the lag of its
    own skinned motion)."""

    def __init__(self, pose: np.ndarray, time: float):
        self.reset(pose, time)

    def reset(self, pose, time: float) -> None:
        self.x = np.array(pose, float)[..., :3, :4]
        self.v = np.zeros_like(self.x)
        self.pose = self.x.copy()
        self.time = float(time)

    def advance(self, pose, time: float, stiffness: float, damping: float) -> np.ndarray:
        """Advance to ``time`` where the object has ``pose``; returns the lag, lagging minus current (3, 4)."""
        target = np.array(pose, float)[..., :3, :4]
        dt = float(time) - self.time
        if not (0.0 <= dt <= MAX_GAP) or not np.isfinite(self.x).all() or target.shape != self.x.shape:
            self.reset(pose, time)
            return np.zeros_like(self.x)
        if dt > 0.0:
            n = max(1, math.ceil(dt / MAX_STEP))
            h = dt / n
            c = 2.0 * damping * math.sqrt(stiffness)
            start = self.pose
            for i in range(1, n + 1):
                goal = start + (target - start) * (i / n)
                # the damping implicit: stable for any damping ratio
                self.v = (self.v + h * stiffness * (goal - self.x)) / (1.0 + h * c)
                self.x += h * self.v
        self.pose = target
        self.time = float(time)
        return self.x - target


def joint_lags(motion: "MotionState", node, pose, matrices, center, time: float, stiffness: float,
               damping: float, length_world: float) -> np.ndarray:
    """(J, 3, 4) spring lags of a skin's palette entries in fur lengths: entry j's rows take a centred
    rest point q to the lag of where the entry puts it, ``pose @ T(center) @ matrices[j]``."""
    T = np.eye(4)
    T[:3, 3] = center
    world = np.asarray(pose, float) @ T @ np.asarray(matrices, float)
    return motion.lag(node, world, time, stiffness, damping) / max(float(length_world), 1e-30)


def lag_matrix(lag: np.ndarray, center, length_world: float) -> np.ndarray:
    """(4, 4) matrix taking a centred object point q to its lag in fur lengths: ``lag @ (q + center, 1) / L``."""
    D = np.asarray(lag, float)
    M = np.zeros((4, 4))
    M[:3, :3] = D[:, :3]
    M[:3, 3] = D[:, :3] @ np.asarray(center, float) + D[:, 3]
    return M / max(float(length_world), 1e-30)


class MotionState:
    """The springs of one renderer's furry objects, by node (dropped with the node)."""

    def __init__(self) -> None:
        self._springs: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()

    def lag(self, node, pose, time: float, stiffness: float, damping: float) -> np.ndarray:
        """Advance ``node``'s spring to ``time`` at ``pose``; its lag (3, 4), lagging minus current."""
        spring: Optional[PoseSpring] = self._springs.get(node)
        if spring is None:
            self._springs[node] = spring = PoseSpring(pose, time)
            return np.zeros_like(spring.x)
        return spring.advance(pose, time, stiffness, damping)

    def reset(self) -> None:
        """Every object at rest (the next draw starts each spring afresh)."""
        self._springs = weakref.WeakKeyDictionary()
