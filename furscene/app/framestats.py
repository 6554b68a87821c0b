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
        self.full_ms: deque = deque(maxlen=window)
        """Render + finish time of the last full-quality frames, ms."""
        self.moving_ms: deque = deque(maxlen=window)
        """Render + finish time of the last reduced frames (moving or refining), ms."""

    def add(self, work_ms: float, stamp: float, full: bool = True) -> None:
        """One frame: ``work_ms`` to render and finish, shown at ``stamp`` (perf_counter seconds);
        ``full``: drawn at full quality (else a reduced frame, while the user moves)."""
        self.times_ms.append(work_ms)
        self.stamps.append(stamp)
        (self.full_ms if full else self.moving_ms).append(work_ms)

    @property
    def full_frame_ms(self) -> float:
        """Median time of the full-quality frames kept (ms; nan before any)."""
        return statistics.median(self.full_ms) if self.full_ms else math.nan

    @property
    def moving_frame_ms(self) -> float:
        """Median time of the reduced frames kept (ms; nan before any)."""
        return statistics.median(self.moving_ms) if self.moving_ms else math.nan

    def summary(self) -> str:
        """``moving 20.1 ms (12), full 456.0 ms (3)``: each kind's median and how many frames it is of."""
        parts = [f"{name} {statistics.median(d):.1f} ms ({len(d)})"
                 for name, d in (("moving", self.moving_ms), ("full", self.full_ms)) if d]
        return ", ".join(parts) or "no frames"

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
