"""The viewer's adaptive quality: cheaper frames while the user moves, full quality when still.

No GL here: :class:`Adaptive` decides, from the viewer's own measured frame
times and the time since the last input, which rung of :data:`LADDER` the
next frame is drawn at; the viewer applies it (render scale, layers, draw
path, blur). Nothing comes from a shipped time calibration: what the frames
cost on this machine, now, is measured as they are drawn.
"""
from __future__ import annotations

import math
import time as _time
from dataclasses import dataclass
from fractions import Fraction
from typing import Callable, Dict, Optional, Tuple

from ..fur.params import FurParams, ParameterError

__all__ = ["Quality", "LADDER", "FULL", "FrameController", "Adaptive", "FrameLog", "check_budget",
           "DEFAULT_BUDGET_MS", "SETTLE_S", "REFINE_S"]

DEFAULT_BUDGET_MS = 1000.0 / 24.0
"""Frame budget while the user moves: 24 frames per second."""
SETTLE_S = 0.25
"""Seconds without input after which the viewer draws full quality."""
REFINE_S = 0.1
"""Seconds without input after which it draws at full resolution (the first rung) until then."""
UP_FRACTION = 0.6
"""A rung is stepped up only after frames costing under this fraction of the budget."""
UP_FRAMES = 3
"""... that many in a row (hysteresis: one fast frame is not a trend)."""
FIRST_LEVEL = 3
"""The rung of the first drag's first frame, before anything is measured: mid-ladder, so a
slow machine's first frame is not a full-resolution one and a fast one steps up in a few."""
MEMORY_S = 2.0
"""How long a rung measured over budget is not tried again (the load changes)."""


@dataclass(frozen=True)
class Quality:
    """One rung: render ``scale`` of the window, at most ``max_layers``, the march or not, blur or not.

    ``max_layers`` None and ``march`` False with ``blur`` True is the user's own
    configuration: exactly what ``furscene render`` draws.
    """

    scale: float = 1.0
    max_layers: Optional[int] = None
    march: bool = False
    blur: bool = True

    @property
    def full(self) -> bool:
        return self == FULL

    def params(self, user: FurParams) -> FurParams:
        """The fur parameters this rung draws the user's ``user`` with."""
        if self.full:
            return user
        changes = {}
        if self.max_layers is not None and user.layers > self.max_layers:
            changes["layers"] = self.max_layers
            changes["grazing_boost"] = 1.0      # the rung's layers are what its measured times priced
        if self.march and user.draw != "march":
            changes["draw"] = "march"
        if self.march and user.march_slabs != 1:
            changes["march_slabs"] = 1              # one slab: the march's cheapest
        return user.replace(**changes) if changes else user

    def size(self, width: int, height: int) -> Tuple[int, int]:
        """The render size for a window framebuffer of ``width`` x ``height``."""
        if self.scale >= 1.0:
            return width, height
        return max(1, round(width * self.scale)), max(1, round(height * self.scale))

    def label(self, user: FurParams, shown: Optional[FurParams] = None) -> str:
        """What the HUD says, e.g. ``1/2 res, 12 layers, march``; ``shown``: this rung's
        :meth:`params` of ``user`` when the caller has them already (they are not made again)."""
        if self.full:
            return "full quality"
        p = self.params(user) if shown is None else shown
        res = "full res" if self.scale >= 1.0 else f"{Fraction(self.scale).limit_denominator(8)} res"
        return f"{res}, {p.layers} layers, {p.draw}" + ("" if self.blur else ", no blur")


FULL = Quality()
LADDER: Tuple[Quality, ...] = (
    FULL,
    Quality(1.0, 16, True, False),
    Quality(0.5, 8, False, False),
    Quality(0.5, 12, True, False),
    Quality(0.5, 8, True, False),
    Quality(1 / 3, 8, True, False),
    Quality(0.25, 6, True, False),
    Quality(0.25, 4, True, False),
)
"""The rungs, dearest first. The cheaper ones draw the march (on llvmpipe cheaper than the
shells at every layer count) and trade render scale and layers, because the fur is bound by
fragments x layers. The dearest moving rung draws the user's own path (the jittered shells)
at 8 layers, 1/2 res: at the bench's mid-drag views the march departs from the shells'
look on the teapot whatever its resolution and layers (FLIP over the object 0.21 at 1/2
res, 12 layers, against 0.13 for the shells at 8), while on the sphere the two tie; it costs
some 20-40 % more than the march at 1/2 res, 12 layers, and replaced a 3/4-res march rung
that cost more still (docs/drag.md)."""


def check_budget(budget_ms) -> float:
    """Validate a frame budget in milliseconds (one-line error naming the problem)."""
    if isinstance(budget_ms, bool) or not isinstance(budget_ms, (int, float)) or not math.isfinite(budget_ms) \
            or not 1.0 <= budget_ms <= 10000.0:
        raise ParameterError(f"budget-ms must be a frame time in milliseconds in [1, 10000], got {budget_ms!r}")
    return float(budget_ms)


class FrameController:
    """Chooses the rung of moving frames from their measured times against a budget.

    Steps down (cheaper) when two frames in a row at a rung came slower than
    the budget (one late frame on a shared machine is not a trend), at once
    and two rungs when one came over twice it; up after :data:`UP_FRAMES`
    frames whose work was under :data:`UP_FRACTION` of it, unless the dearer
    rung was measured over budget in the last :data:`MEMORY_S` seconds.
    """

    def __init__(self, budget_ms: float = DEFAULT_BUDGET_MS, levels: int = len(LADDER),
                 level: int = FIRST_LEVEL):
        self.budget_ms = check_budget(budget_ms)
        if levels < 2:
            raise ParameterError(f"a frame controller needs >= 2 levels, got {levels}")
        self.levels = levels
        self.level = min(max(int(level), 0), levels - 1)
        self._fast = 0
        self._slow = 0
        self._over: Dict[int, float] = {}   # level -> when it was last measured over budget

    def note_full(self, work_ms: float, now: float = 0.0) -> None:
        """A full-quality (level 0) frame drawn while still took ``work_ms``."""
        if math.isfinite(work_ms) and work_ms > self.budget_ms:
            self._over[0] = now

    def observe(self, work_ms: float, interval_ms: Optional[float] = None, now: float = 0.0) -> int:
        """Record one frame drawn at :attr:`level`: its work (render to blit) and, when the
        frame before was drawn the same way, the interval between the two. Returns the next level."""
        slow_ms = max(work_ms, interval_ms if interval_ms is not None and math.isfinite(interval_ms) else 0.0)
        if not math.isfinite(slow_ms):
            return self.level
        if slow_ms > self.budget_ms:
            self._fast, self._slow = 0, self._slow + 1
            if slow_ms > 2.0 * self.budget_ms or self._slow >= 2:
                self._over[self.level] = now
                self._step(2 if slow_ms > 2.0 * self.budget_ms else 1)
        elif work_ms < UP_FRACTION * self.budget_ms:
            self._fast, self._slow = self._fast + 1, 0
            dearer = self.level - 1
            recent = dearer in self._over and now - self._over[dearer] < MEMORY_S
            if self._fast >= UP_FRAMES and dearer >= 0 and not recent:
                self._step(-1)
        else:
            self._fast = self._slow = 0
        return self.level

    def _step(self, by: int) -> None:
        self.level = min(max(self.level + by, 0), self.levels - 1)
        self._fast = self._slow = 0


class Adaptive:
    """The viewer's quality state: moving (the controller's rung), refining, or still (full quality).

    After the input stops: :data:`REFINE_S` later, frames at full resolution (the first rung)
    when the moving ones were coarser; :data:`SETTLE_S` later, full quality. ``clock`` gives
    the seconds input times are compared on (injectable for tests).
    """

    def __init__(self, budget_ms: float = DEFAULT_BUDGET_MS, enabled: bool = True,
                 settle_s: float = SETTLE_S, refine_s: float = REFINE_S,
                 clock: Callable[[], float] = _time.perf_counter):
        self.enabled = bool(enabled)
        self.controller = FrameController(budget_ms)
        self.settle_s, self.refine_s = float(settle_s), float(refine_s)
        self.clock = clock
        self._last_input = -math.inf
        self._level, self._kind = 0, "full"     # the rung and kind of the frame being drawn / last drawn
        self._last_start: Optional[Tuple[float, int, str]] = None   # (start, level, kind) of the last frame
        self._cost: Dict[int, float] = {}       # rung -> work of its last frame, ms
        self._shown: Tuple = (None, None, None)  # (rung, user parameters, the rung's parameters)

    @property
    def budget_ms(self) -> float:
        return self.controller.budget_ms

    def note_input(self) -> None:
        """The user dragged, zoomed or changed a parameter: draw cheap frames until they stop."""
        self._last_input = self.clock()

    @property
    def moving(self) -> bool:
        """Input came less than :attr:`settle_s` ago (and adaptive quality is on)."""
        return self.enabled and self.clock() - self._last_input < self.settle_s

    def begin_frame(self, full: bool = False) -> Quality:
        """The rung for the next frame: the controller's while moving, the full-resolution
        preview while refining, else (or with ``full``) full quality."""
        since = self.clock() - self._last_input
        if full or not self.enabled or since >= self.settle_s:
            self._kind, self._level = "full", 0
        elif since >= self.refine_s and self._preview_pays():
            self._kind, self._level = "refine", 1
        else:
            self._kind, self._level = "moving", self.controller.level
        return LADDER[self._level]

    def _preview_pays(self) -> bool:
        # the moving frames were coarser than the preview, and the preview (when measured)
        # costs under half a full frame: it must not hold back the full-quality one
        pre, full = self._cost.get(1), self._cost.get(0)
        return self.controller.level > 1 and (pre is None or full is None or pre < 0.5 * full)

    def end_frame(self, start: float, end: float) -> Tuple[float, Optional[float]]:
        """The frame begun at ``start`` was shown at ``end`` (perf_counter seconds): moving frames
        teach the controller; a full-quality frame over budget tells it not to try full quality
        at the next drag's start. Returns (work ms, ms since the last frame's start if that one
        was drawn the same way, else None)."""
        work_ms = (end - start) * 1e3
        last, self._last_start = self._last_start, (start, self._level, self._kind)
        same = last is not None and last[1:] == (self._level, self._kind)
        interval_ms = (start - last[0]) * 1e3 if same else None
        self._cost[self._level] = work_ms
        if self._kind == "moving":
            self.controller.observe(work_ms, interval_ms, self.clock())
        elif self._kind == "full" and self.enabled:
            self.controller.note_full(work_ms, self.clock())
        return work_ms, interval_ms

    def shown_params(self, user: FurParams) -> FurParams:
        """The parameters the frame begun draws ``user`` with (its rung's :meth:`Quality.params`),
        made once per rung and user parameters, not once a frame: FurParams validates every
        field, a few ms a frame on llvmpipe."""
        rung, given, shown = self._shown
        if rung is not self.quality or given is not user:
            shown = self.quality.params(user)
            self._shown = (self.quality, user, shown)
        return shown

    @property
    def level(self) -> int:
        """Index in :data:`LADDER` of the last frame begun (0: full quality)."""
        return self._level

    @property
    def kind(self) -> str:
        """What the last frame begun was: 'moving', 'refine' or 'full'."""
        return self._kind

    @property
    def quality(self) -> Quality:
        """The rung of the last frame begun."""
        return LADDER[self._level]

    def status(self, user: FurParams) -> str:
        """The HUD's quality words: ``full quality``, ``moving: 1/2 res, 12 layers, march``,
        ``refining: full res, 16 layers, march``."""
        if self._kind == "full":
            return "full quality" if self.enabled else "full quality (adaptive off)"
        return ("moving: " if self._kind == "moving" else "refining: ") + self.label(user)

    def label(self, user: FurParams) -> str:
        """The rung's :meth:`Quality.label` for ``user``, from the parameters :meth:`shown_params`
        keeps (the HUD and the frame log ask every frame; FurParams are not made again for them)."""
        return self.quality.label(user, self.shown_params(user))


class FrameLog:
    """``--frame-log``: one tab-separated line per frame, written as it is drawn (line-buffered)."""

    COLUMNS = ("t_s", "work_ms", "interval_ms", "kind", "render_w", "render_h", "quality")

    def __init__(self, path, adaptive: Adaptive):
        self._f = open(path, "w", buffering=1)
        self._f.write(f"# furscene view frame log: adaptive {'on' if adaptive.enabled else 'off'}, budget "
                      f"{adaptive.budget_ms:.1f} ms\n# " + "\t".join(self.COLUMNS) + "\n")

    def write(self, t0: float, work_ms: float, interval_ms: Optional[float], kind: str,
              size: Tuple[int, int], quality: str) -> None:
        """``t0``: the frame's start, perf_counter seconds (CLOCK_MONOTONIC: comparable across processes)."""
        interval = "" if interval_ms is None else f"{interval_ms:.2f}"
        self._f.write(f"{t0:.4f}\t{work_ms:.2f}\t{interval}\t{kind}\t{size[0]}\t{size[1]}\t{quality}\n")

    def close(self) -> None:
        self._f.close()
