"""The viewer's frame statistics: the median frame time and the frame rate the HUD shows.

No GL here: the viewer measures and hands over each frame's work time and the
time it was shown.
"""
from __future__ import annotations

import math
import statistics
from collections import deque

__all__ = ["FrameStats", "FRAME_WINDOW"]

FRAME_WINDOW = 30
"""Frames the on-screen frame time and fps are the median of."""


class FrameStats:
    """The last ``window`` frames: their render + finish times and the times they were shown."""

    def __init__(self, window: int = FRAME_WINDOW):
        self.times_ms: deque = deque(maxlen=window)
        """Render + finish time of each frame, ms."""
        self.stamps: deque = deque(maxlen=window + 1)
        """``time.perf_counter()`` when each frame was shown (one more: ``window`` intervals)."""

    def add(self, work_ms: float, stamp: float) -> None:
        """One frame: ``work_ms`` to render and finish, shown at ``stamp`` (perf_counter seconds)."""
        self.times_ms.append(work_ms)
        self.stamps.append(stamp)

    @property
    def frame_time_ms(self) -> float:
        """Median render + finish time of the frames kept (ms; nan before any)."""
        return statistics.median(self.times_ms) if self.times_ms else math.nan

    @property
    def fps(self) -> float:
        """Frames per second, from the median interval between the frames kept (nan before two)."""
        if len(self.stamps) < 2:
            return math.nan
        s = list(self.stamps)
        return 1.0 / max(statistics.median(b - a for a, b in zip(s, s[1:])), 1e-9)
