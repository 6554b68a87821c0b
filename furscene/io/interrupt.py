"""SIGTERM as an exception while a file is being written, so its temporary file is removed.

Python's default SIGTERM ends the process at once: no ``finally`` runs, and a
writer's ``.NAME.XXXX.tmp`` beside the target stays behind. Inside
:func:`terminate_as_exit` a SIGTERM raises :class:`Terminated` (a
``SystemExit`` with code 143, 128 + SIGTERM) in the main thread instead, so
the writers' cleanup runs as it does for Ctrl-C, and the process then exits
with that code, printing nothing. Outside it, and where another handler is
installed already, nothing changes.
"""
from __future__ import annotations

import signal
import threading
from contextlib import contextmanager

__all__ = ["Terminated", "terminate_as_exit"]


class Terminated(SystemExit):
    """Raised by SIGTERM inside :func:`terminate_as_exit`; exits with 128 + the signal number."""


def _raise(signum, frame):
    raise Terminated(128 + signum)


@contextmanager
def terminate_as_exit():
    """While inside, SIGTERM raises :class:`Terminated` (main thread, default handler only)."""
    if threading.current_thread() is not threading.main_thread() \
            or signal.getsignal(signal.SIGTERM) is not signal.SIG_DFL:
        yield   # a thread cannot set handlers; someone else's (or ours, nested) is in charge
        return
    signal.signal(signal.SIGTERM, _raise)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
