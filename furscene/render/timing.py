"""Per-pass frame timing for ``--stats`` and the bench: off unless asked for.

A frame is cut into named sections (:data:`PASSES`); :class:`PassTimer`
gives each its milliseconds. Two ways to measure:

- ``'query'``: ``GL_TIME_ELAPSED`` queries, one per section, read after the
  frame. Right on a GPU, whose commands run in order.
- ``'finish'``: ``glFinish`` at every section boundary and the wall clock.
  llvmpipe bins a whole frame and then runs every pass tile by tile, so its
  timer queries measure the last tile, not the pass (its ``TIME_ELAPSED`` is
  the last bin's begin to end); finishing per pass serialises the work, which
  costs a little (a tile load and store per pass), so this is a stats mode.

``'auto'`` picks ``'finish'`` on a software rasteriser and ``'query'``
elsewhere. Every section includes the Python that issues its GL calls;
``submit`` is that part (measured before the finish, ``'finish'`` only) and
``cpu`` is the frame time outside every section (scene sync, frame state,
GL state save and restore).
"""
from __future__ import annotations

import time as _time
from typing import Dict, List, Optional

import numpy as np

from . import _gl_platform  # noqa: F401  (chooses EGL before OpenGL loads)
from OpenGL import GL

from ..fur.params import ParameterError

__all__ = ["PASSES", "PassTimer", "FrameTiming", "timing_method", "median_breakdown"]

PASSES = ("skin", "fur", "fins", "polygon", "post", "readback")
"""The frame's sections: opaque geometry (the skins and plain meshes), the
shells or the march, the fins, the report's polygon, the blur, read-back."""

METHODS = ("auto", "query", "finish")
_SOFTWARE = ("llvmpipe", "softpipe", "swrast", "lavapipe")


def timing_method(renderer_name: str, method: str = "auto") -> str:
    """The way ``method`` measures on the GL renderer named ``renderer_name``."""
    if method not in METHODS:
        raise ValueError(f"timing method must be one of {', '.join(METHODS)}, got {method!r}")
    if method != "auto":
        return method
    name = renderer_name.lower()
    return "finish" if any(s in name for s in _SOFTWARE) else "query"


class PassTimer:
    """Milliseconds per section of one frame at a time (see the module docstring)."""

    def __init__(self, method: str) -> None:
        if method not in ("query", "finish"):
            raise ValueError(f"PassTimer method must be 'query' or 'finish', got {method!r}")
        self.method = method
        self._current: Optional[str] = None
        self._t0 = 0.0
        self._frame_t0 = 0.0
        self._ms: Dict[str, float] = {}
        self._submit = 0.0
        self._queries: List[tuple] = []      # (name, query id), this frame's
        self._free: List[int] = []           # query objects to reuse

    # -- one frame ------------------------------------------------------
    def begin_frame(self) -> None:
        self._ms = {name: 0.0 for name in PASSES}
        self._submit = 0.0
        self._current = None
        if self.method == "finish":
            GL.glFinish()                    # the caller's earlier work is not this frame's
        self._frame_t0 = _time.perf_counter()

    def switch(self, name: Optional[str]) -> None:
        """End the running section (if any) and start ``name`` (None: outside every section)."""
        if name == self._current:
            return
        if self._current is not None:
            if self.method == "finish":
                t_issue = _time.perf_counter()
                GL.glFinish()
                t = _time.perf_counter()
                self._ms[self._current] += (t - self._t0) * 1e3
                self._submit += (t_issue - self._t0) * 1e3
            else:
                GL.glEndQuery(GL.GL_TIME_ELAPSED)
        self._current = name
        if name is None:
            return
        if self.method == "finish":
            self._t0 = _time.perf_counter()
        else:
            q = self._free.pop() if self._free else int(np.ravel(GL.glGenQueries(1))[0])
            self._queries.append((name, q))
            GL.glBeginQuery(GL.GL_TIME_ELAPSED, q)

    def end_frame(self) -> Dict[str, float]:
        """Close the frame: ``{section: ms, 'submit': ms, 'cpu': ms, 'total': ms}``."""
        self.switch(None)
        total = (_time.perf_counter() - self._frame_t0) * 1e3
        if self.method == "query":
            for name, q in self._queries:
                ns = GL.glGetQueryObjectuiv(q, GL.GL_QUERY_RESULT)   # 32 bits of ns: up to 4 s a pass
                self._ms[name] += float(ns) * 1e-6
                self._free.append(q)
            self._queries = []
        out = {name: round(v, 3) for name, v in self._ms.items()}
        spent = sum(self._ms.values())
        out["submit"] = round(self._submit, 3) if self.method == "finish" else None
        # with queries the sections run asynchronously: cpu is not the remainder of the frame there
        out["cpu"] = round(max(total - spent, 0.0), 3) if self.method == "finish" else None
        out["total"] = round(total, 3)
        return out

    def delete(self) -> None:
        ids = self._free + [q for _, q in self._queries]
        if ids:
            GL.glDeleteQueries(len(ids), ids)
        self._free, self._queries = [], []


class FrameTiming:
    """A renderer's per-pass timing: off (the default: no timer, no queries, no finishes) or on,
    with the last frame's breakdown, to which the frame's first read-back is added."""

    def __init__(self, renderer_name: str) -> None:
        self.renderer_name = renderer_name
        self.timer: Optional[PassTimer] = None
        self.last: Optional[Dict[str, Optional[float]]] = None
        self._open = False                   # the last frame has not been read back yet

    @property
    def method(self) -> Optional[str]:
        return None if self.timer is None else self.timer.method

    def set(self, method: Optional[str]) -> None:
        """Time by ``method`` ('auto', 'query', 'finish') or not at all (None); the GL context is current."""
        if method is not None:
            try:
                method = timing_method(self.renderer_name, method)
            except ValueError as exc:
                raise ParameterError(str(exc)) from None
        if self.timer is not None and method != self.timer.method:
            self.timer.delete()
            self.timer = None
        if method is not None and self.timer is None:
            self.timer = PassTimer(method)
        self.last, self._open = None, False

    def begin(self) -> None:
        if self.timer is not None:
            self.timer.begin_frame()

    def section(self, name: Optional[str]) -> None:
        if self.timer is not None:
            self.timer.switch(name)

    def end(self) -> None:
        if self.timer is not None:
            self.last, self._open = self.timer.end_frame(), True

    def read(self, read_back):
        """``read_back()``, timed as the frame's 'readback' when it is the frame's first."""
        if self.timer is None or not self._open:
            return read_back()
        if self.timer.method == "finish":
            GL.glFinish()
        t0 = _time.perf_counter()
        out = read_back()
        ms = (_time.perf_counter() - t0) * 1e3
        self._open = False                   # a second read of the same frame is not the frame's
        self.last["readback"] = round(self.last["readback"] + ms, 3)
        self.last["total"] = round(self.last["total"] + ms, 3)
        return out

    def delete(self) -> None:
        if self.timer is not None:
            self.timer.delete()
            self.timer = None


def median_breakdown(frames: List[Dict[str, Optional[float]]]) -> Dict[str, Optional[float]]:
    """The per-field median of several frames' breakdowns."""
    if not frames:
        return {}
    out: Dict[str, Optional[float]] = {}
    for key in frames[0]:
        vals = sorted(f[key] for f in frames if f.get(key) is not None)
        if not vals:
            out[key] = None
            continue
        m = len(vals) // 2
        out[key] = round(vals[m] if len(vals) % 2 else 0.5 * (vals[m - 1] + vals[m]), 3)
    return out
