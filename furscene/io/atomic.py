"""Atomic file writes: a temporary file beside the target, fsynced and renamed onto it.

Only the standard library: the batch's bookkeeping (``furscene.app.batch``) writes its record with
it on a rerun that imports nothing else.
"""
from __future__ import annotations

import os
import tempfile
from pathlib import Path

__all__ = ["write_bytes_atomic"]

# Keep temporary names well under NAME_MAX (255) for long target names.
_MAX_TEMP_STEM = 128


def _fspath(path, what="path"):
    """``os.fspath(path)`` as ``str``, with a ValueError for non-paths."""
    try:
        path = os.fspath(path)
    except TypeError:
        raise ValueError(f"{what} must be a str or os.PathLike, got {path!r}") from None
    if isinstance(path, bytes):
        path = os.fsdecode(path)
    return path


def _new_file_mode():
    """Permission bits a plain ``open(path, 'w')`` would give a new file."""
    try:
        with open("/proc/self/status", encoding="ascii") as f:
            for line in f:
                if line.startswith("Umask:"):
                    return 0o666 & ~int(line.split()[1], 8)
    except (OSError, ValueError):
        pass
    mask = os.umask(0o022)   # no race-free way to read it elsewhere
    os.umask(mask)
    return 0o666 & ~mask


def _fsync_dir(directory):
    """Best-effort fsync of a directory so a rename is durable."""
    try:
        fd = os.open(directory, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def _atomic_write(target, write, complete=None):
    """Call ``write(fileobj)`` on a temp file, then rename it onto ``target``.

    ``complete(path)``, if given, reads the temp file back and raises when
    it is not whole, before the rename. On any exception (including
    KeyboardInterrupt, and SIGTERM) the temp file is removed and ``target``
    is left untouched.
    """
    from .interrupt import terminate_as_exit

    with terminate_as_exit():   # SIGTERM removes the temporary file too
        try:
            _atomic_write_now(target, write, complete)
        except OSError as exc:
            if exc.strerror is None or exc.filename is not None or str(target) in str(exc):
                raise
            # "[Errno 28] No space left on device" says nothing of which file
            raise OSError(exc.errno, f"cannot write '{target}': {exc.strerror}") from exc


def _atomic_write_now(target, write, complete):
    directory = target.parent
    tmp = tempfile.NamedTemporaryFile(
        dir=directory, delete=False,
        prefix="." + target.name[:_MAX_TEMP_STEM] + ".", suffix=".tmp")
    try:
        with tmp:
            write(tmp)
            tmp.flush()
            os.fsync(tmp.fileno())
            try:   # NamedTemporaryFile creates 0600; give the usual mode
                os.chmod(tmp.name, _new_file_mode())
            except OSError:
                pass
        if complete is not None:
            try:
                complete(tmp.name)
            except (OSError, ValueError) as exc:
                raise OSError(f"cannot write '{target}': the file written is not whole, the old one is kept "
                              f"({' '.join(str(exc).split()) or type(exc).__name__})") from None
        os.replace(tmp.name, target)
    except BaseException:
        try:
            os.unlink(tmp.name)
        except OSError:
            pass
        raise
    _fsync_dir(directory)


def write_bytes_atomic(path, data):
    """Write ``data`` (bytes) to ``path`` atomically, as :func:`write_image` writes an image.

    A temporary file beside the target is written, fsynced and renamed onto
    it; on any failure (KeyboardInterrupt included) the target keeps its
    old contents and no temporary file is left.
    """
    target = Path(_fspath(path))
    if not isinstance(data, (bytes, bytearray, memoryview)):
        raise ValueError(f"write_bytes_atomic needs bytes, got {type(data).__name__}")
    _atomic_write(target, lambda f: f.write(data))
    return target
