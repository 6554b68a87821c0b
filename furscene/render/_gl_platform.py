"""The one place that chooses PyOpenGL's platform.

PyOpenGL binds to a platform (EGL, GLX, ...) when OpenGL is first imported,
so the choice must come before pyrender (which imports OpenGL) loads.
Headless rendering, the default for scripts and tests, needs EGL; the
viewer, under a display, uses the platform its window system gives.
Importing this module picks EGL unless ``PYOPENGL_PLATFORM`` is already
set or OpenGL is already loaded.
"""
from __future__ import annotations

import os
import sys

__all__ = ["choose_platform", "platform", "require_egl"]


def choose_platform(headless: bool = True) -> str:
    """Set ``PYOPENGL_PLATFORM`` before OpenGL loads; returns the platform name."""
    if "OpenGL" not in sys.modules and "PYOPENGL_PLATFORM" not in os.environ:
        if headless or not os.environ.get("DISPLAY"):
            os.environ["PYOPENGL_PLATFORM"] = "egl"
    return platform()


def platform() -> str:
    """The platform PyOpenGL uses (or will use)."""
    return os.environ.get("PYOPENGL_PLATFORM", "default")


def require_egl() -> None:
    """Raise a clear error if PyOpenGL was bound to a platform other than EGL."""
    if platform() != "egl":
        raise RuntimeError(
            "headless rendering needs PyOpenGL's EGL platform, but OpenGL was imported first with "
            f"platform '{platform()}': set PYOPENGL_PLATFORM=egl, or import furscene before "
            "OpenGL/pyrender")


choose_platform(headless=os.environ.get("FURSCENE_HEADLESS", "1") != "0")
