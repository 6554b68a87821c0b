"""Which process and thread a GL context belongs to, checked before it is used.

A GL context is current in one thread at a time, and EGL refuses to make it
current in another while it is (a raw multi-line ``GLError(err = 12290,
eglMakeCurrent...)``). A process forked after its parent used the GL
inherits a driver whose worker threads did not survive the fork: any GL call
there can hang forever (llvmpipe waits in ``glReadPixels`` on a rasterizer
thread that is gone), whether it reuses the parent's renderer or makes a new
one, even after the parent deleted its own. Both are refused at once, in one
line, before any GL call: a renderer belongs to the thread that made it, and a
process that uses the GL starts its workers with the ``spawn`` method.
No GL here: just the process and thread ids.
"""
from __future__ import annotations

import os
import threading
from typing import Optional

__all__ = ["GLOwnershipError", "Owner", "note_gl_use", "check_process", "claim_gl", "gl_process"]

_gl_pid: Optional[int] = None      # the process that first made or used a GL context in this interpreter


class GLOwnershipError(RuntimeError):
    """A GL context used from a process or thread it does not belong to."""


def note_gl_use() -> None:
    """Record that this process now uses the GL (its children forked from now on cannot)."""
    global _gl_pid
    if _gl_pid is None:
        _gl_pid = os.getpid()


def gl_process() -> Optional[int]:
    """The pid of the process that used the GL in this interpreter (None: none has)."""
    return _gl_pid


def check_process() -> None:
    """Raise :class:`GLOwnershipError` in a process forked after its parent used the GL."""
    if _gl_pid is not None and _gl_pid != os.getpid():
        raise GLOwnershipError(
            f"the GL cannot be used in process {os.getpid()}, forked from process {_gl_pid} after that one "
            "rendered (the GL driver's threads do not survive fork(), and a GL call here would hang): start "
            "worker processes with the 'spawn' method, e.g. multiprocessing.get_context('spawn').Pool()")


def claim_gl() -> None:
    """About to use the GL here: refused in a process forked after its parent used it, else recorded."""
    check_process()
    note_gl_use()


class Owner:
    """The process and thread that made a renderer; :meth:`check` refuses any other."""

    def __init__(self, what: str = "renderer") -> None:
        claim_gl()
        self.what = what
        self.pid = os.getpid()
        self.thread = threading.get_ident()
        self.thread_name = threading.current_thread().name

    def in_own_process(self) -> bool:
        return os.getpid() == self.pid

    def check(self) -> None:
        """Raise :class:`GLOwnershipError` unless called from the owning process and thread."""
        if os.getpid() != self.pid:
            check_process()       # the fork's own message
            raise GLOwnershipError(f"this {self.what} was made in process {self.pid}, not this one "
                                   f"({os.getpid()}): make one in each process")
        if threading.get_ident() != self.thread:
            raise GLOwnershipError(
                f"this {self.what} belongs to the thread that made it ({self.thread_name!r}), not "
                f"{threading.current_thread().name!r}: its GL context is current there; make one "
                "renderer per thread")
