"""Which calibration prices a frame: time models are per GL renderer, error curves are the method's.

A frame time measured on one renderer says nothing about another (llvmpipe
on 2 cores and a GPU differ by orders of magnitude, and not uniformly per
term), so :func:`time_model_for` returns a time model only when it was
recorded for the renderer asked about: the user's own
(``furscene bench --quick`` saves one per renderer in :func:`cache_dir`), else
the shipped ``assets/quality_curves.json`` when its renderer string is the
same. A software rasteriser's string does not name the cores it runs on, so
for llvmpipe and softpipe the recorded CPU count and ``LP_NUM_THREADS`` must
match too. Otherwise it warns once, naming the renderer and the command, and
returns None: callers say the prediction is uncalibrated or measure frames.

The error curves (FLIP against the converged reference) are kept from the
shipped calibration on every renderer: they are a property of the method
and the images it draws, which GL's rasterisation rules fix to within
sample positions and precision, and a quick run measures far fewer of them.
"""
from __future__ import annotations

import hashlib
import json
import os
import re
import sys
import warnings
from pathlib import Path
from typing import Optional, Set

from .curves import default_curves, load_curves

__all__ = ["CACHE_ENV", "CALIBRATE_COMMAND", "UncalibratedWarning", "cache_dir", "calibration_path",
           "save_calibration", "load_calibration", "time_model_for", "is_calibrated", "calibration_to_extend"]

CACHE_ENV = "FURSCENE_CACHE_DIR"
"""Environment variable that moves the user cache (tests, read-only homes)."""
CALIBRATE_COMMAND = "furscene bench --quick"
"""What records a calibration for the renderer it runs on."""


class UncalibratedWarning(UserWarning):
    """A time prediction was asked for on a GL renderer with no calibration of its own."""


_warned: Set[str] = set()


def cache_dir() -> Path:
    """``$FURSCENE_CACHE_DIR``, else ``platformdirs.user_cache_dir('furscene')``, else ``~/.cache/furscene``."""
    env = os.environ.get(CACHE_ENV)
    if env:
        return Path(env)
    try:
        import platformdirs
    except ImportError:
        base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
        return Path(base) / "furscene"
    return Path(platformdirs.user_cache_dir("furscene"))


def calibration_path(renderer: str, directory: Optional[Path] = None) -> Path:
    """The cache file of one GL renderer string: a readable slug plus a hash of the exact string."""
    _check_renderer(renderer)
    slug = re.sub(r"[^A-Za-z0-9]+", "-", renderer).strip("-")[:48] or "renderer"
    digest = hashlib.sha1(renderer.encode()).hexdigest()[:10]
    return Path(directory or cache_dir()) / "calibration" / f"{slug}-{digest}.json"


def _check_renderer(renderer) -> None:
    if not isinstance(renderer, str) or not renderer.strip():
        raise ValueError(f"renderer must be a non-empty GL renderer string, got {renderer!r}")


def save_calibration(doc: dict, directory: Optional[Path] = None) -> Path:
    """Write a calibration document (``quality.build_curves``) for its own renderer; returns the path."""
    renderer = doc.get("renderer") if isinstance(doc, dict) else None
    path = calibration_path(renderer, directory)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(doc, indent=1))
    os.replace(tmp, path)
    return path


def load_calibration(renderer: str, directory: Optional[Path] = None) -> Optional[dict]:
    """The user's calibration for ``renderer``, or None when none was recorded (or it is unreadable)."""
    path = calibration_path(renderer, directory)
    if not path.is_file():
        return None
    try:
        doc = load_curves(path)
    except ValueError as exc:
        print(f"furscene: warning: ignoring the calibration {path}: {exc}", file=sys.stderr)
        return None
    return doc if _recorded_here(doc, renderer) else None


def _software(renderer: str) -> bool:
    return "llvmpipe" in renderer or "softpipe" in renderer


def _recorded_here(doc: dict, renderer: str) -> bool:
    """Whether ``doc`` was recorded on ``renderer`` (and, for a CPU rasteriser, on as many threads)."""
    if doc.get("renderer") != renderer:
        return False
    if not _software(renderer):
        return True
    machine = doc.get("machine") or {}
    return machine.get("cpu_count") == os.cpu_count() and \
        machine.get("LP_NUM_THREADS") == os.environ.get("LP_NUM_THREADS")


def time_model_for(renderer: Optional[str], shipped: Optional[dict] = None,
                   directory: Optional[Path] = None, warn: bool = True) -> Optional[dict]:
    """The time model recorded for ``renderer`` (the cache's, else the shipped one if it matches), or None.

    None (no renderer known, or none recorded for it) warns once per
    renderer with :class:`UncalibratedWarning`, naming the renderer and
    :data:`CALIBRATE_COMMAND`.
    """
    if renderer is not None:
        _check_renderer(renderer)
        own = load_calibration(renderer, directory)
        if own is not None and own.get("time_model"):
            return own["time_model"]
        if shipped is None:
            shipped = default_curves()
        if _recorded_here(shipped, renderer) and shipped.get("time_model"):
            return shipped["time_model"]
    if warn:
        name = renderer if renderer is not None else "unknown"
        where = ""
        if renderer is not None and _software(renderer):
            threads = os.environ.get("LP_NUM_THREADS")
            where = f" on {os.cpu_count()} CPUs" + (f" with LP_NUM_THREADS={threads}" if threads else "")
        if name not in _warned:
            _warned.add(name)
            warnings.warn(f"frame times are uncalibrated for GL renderer {name!r}{where}: run "
                          f"'{CALIBRATE_COMMAND}' on it to record them", UncalibratedWarning, stacklevel=3)
    return None


def is_calibrated(renderer: Optional[str], directory: Optional[Path] = None) -> bool:
    """Whether :func:`time_model_for` has a time model for ``renderer`` (never warns)."""
    return time_model_for(renderer, directory=directory, warn=False) is not None


def calibration_to_extend(renderer, directory: Optional[Path] = None) -> dict:
    """The calibration ``furscene bench --times`` adds its time keys to: ``renderer``'s own, else the
    shipped one when it was recorded on it; ValueError when there is neither (the keys scale a time
    model's terms, so they need one of this renderer)."""
    if isinstance(renderer, str) and renderer.strip():
        own = load_calibration(renderer, directory)
        if own is not None:
            return own
        shipped = default_curves()
        if _recorded_here(shipped, renderer):
            return shipped
    raise ValueError(f"no frame-time calibration for GL renderer {renderer!r} to add the pattern's times to: "
                     f"run '{CALIBRATE_COMMAND}' first")
