"""Uniform uploads straight to the driver, past PyOpenGL's array wrappers.

PyOpenGL's ``glUniform*fv`` and ``glUniformMatrix*fv`` convert their array argument through a
chain of Python handlers (type lookup, a copy check, the data pointer) and then ask the GL for its
error: about 30 microseconds a call on this machine, against a few for the call itself. Every
furry object and pass uploads the uniforms that follow its placement, so those wrappers were a
large share of what an object costs a frame. :func:`setter` gives, for a GL uniform type, a
function ``(location, value)`` that hands the value as float32 (or int) to the driver's entry point
directly (a ctypes prototype on the address PyOpenGL's own library handle resolves).

The value is checked before (size and finiteness: :meth:`furscene.render._pyrender.FurProgram.set_uniform`);
the driver's error flag is not read after each call (PyOpenGL reads it at its next checked call).
Where the library handle has no such entry point, the PyOpenGL function is used as before.
"""
from __future__ import annotations

import ctypes
import math
from typing import Callable, Dict, Optional

import numpy as np

from . import _gl_platform  # noqa: F401  (chooses EGL before OpenGL loads)
from OpenGL import GL
import OpenGL.platform

__all__ = ["SIZES", "setter", "direct", "key", "upload", "entry"]

SIZES = {
    GL.GL_FLOAT: 1, GL.GL_FLOAT_VEC2: 2, GL.GL_FLOAT_VEC3: 3, GL.GL_FLOAT_VEC4: 4, GL.GL_INT: 1,
    GL.GL_BOOL: 1, GL.GL_SAMPLER_2D: 1, GL.GL_FLOAT_MAT3: 9, GL.GL_FLOAT_MAT4: 16,
}
"""Values a uniform of each GL type takes."""

_i, _p, _b = ctypes.c_int, ctypes.c_void_p, ctypes.c_ubyte
_VECTOR = {GL.GL_FLOAT_VEC2: "glUniform2fv", GL.GL_FLOAT_VEC3: "glUniform3fv", GL.GL_FLOAT_VEC4: "glUniform4fv"}
_MATRIX = {GL.GL_FLOAT_MAT3: "glUniformMatrix3fv", GL.GL_FLOAT_MAT4: "glUniformMatrix4fv"}
_raw: Dict[str, Optional[Callable]] = {}


def direct(name: str, *argtypes) -> Optional[Callable]:
    """The driver's entry point ``name`` as a plain ctypes function (None where the library lacks it)."""
    key = name + repr(argtypes)
    if key not in _raw:
        fn = None
        try:
            address = ctypes.cast(getattr(OpenGL.platform.PLATFORM.GL, name), ctypes.c_void_p).value
        except (AttributeError, TypeError, ctypes.ArgumentError):
            address = None
        if address:
            fn = ctypes.CFUNCTYPE(None, *argtypes)(address)
        _raw[key] = fn
    return _raw[key]


def _wrapped(kind: int) -> Callable:
    """PyOpenGL's own call for ``kind`` (the fallback)."""
    if kind in _VECTOR:
        f = getattr(GL, _VECTOR[kind])
        return lambda loc, v: f(loc, 1, np.asarray(v, np.float32))
    if kind in _MATRIX:
        f = getattr(GL, _MATRIX[kind])
        return lambda loc, v: f(loc, 1, GL.GL_TRUE, np.asarray(v, np.float32))
    if kind == GL.GL_FLOAT:
        return lambda loc, v: GL.glUniform1f(loc, float(v))
    return lambda loc, v: GL.glUniform1i(loc, int(v))


_setters: Dict[int, Optional[Callable]] = {}


def setter(kind: int) -> Optional[Callable]:
    """``(location, value)`` uploading a uniform of GL type ``kind`` to the bound program (None: a
    type furscene does not set); made once per type."""
    try:
        return _setters[kind]
    except KeyError:
        fn = _setters[kind] = _make(kind) if kind in SIZES else None
        return fn


def _make(kind: int) -> Callable:
    if kind in _VECTOR:
        fn = direct(_VECTOR[kind], _i, _i, _p)
        if fn is not None:
            def vector(loc, v, fn=fn):
                a = np.ascontiguousarray(v, np.float32)
                fn(loc, 1, a.ctypes.data)
            return vector
    elif kind in _MATRIX:
        fn = direct(_MATRIX[kind], _i, _i, _b, _p)
        if fn is not None:
            def matrix(loc, v, fn=fn):
                a = np.ascontiguousarray(v, np.float32)
                fn(loc, 1, 1, a.ctypes.data)        # GL_TRUE: row-major, as numpy holds it
            return matrix
    return _wrapped(kind)


def key(name: str, value):
    """``(value as uploaded, key)``: a plain number is its own key (NaN never matches), anything else
    float64 and its bytes."""
    if type(value) is float or type(value) is int:
        return value, value
    try:
        array = np.asarray(value, np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"uniform '{name}' takes numbers, got {value!r}") from None
    return array, array.tobytes()


def upload(name: str, kind: int, location: int, array, value) -> None:
    """Check ``array`` (from :func:`key`) against the uniform's GL type and upload it to the bound program."""
    fn = setter(kind)
    if fn is None:
        raise TypeError(f"uniform '{name}' has a GL type furscene does not set ({kind})")
    size = np.size(array)
    if size != SIZES[kind]:
        raise ValueError(f"uniform '{name}' takes {SIZES[kind]} values, got {size}")
    if not math.isfinite(array if type(array) in (float, int) else float(array.sum())):   # NaN or inf anywhere
        raise ValueError(f"uniform '{name}' must be finite, got {value!r}")
    fn(location, array)


def entry(name: str, value) -> tuple:
    """``(name, value, key)`` of a uniform block (:meth:`furscene.render._pyrender.FurProgram.set_block`):
    the value copied as read-only float64 (a plain number as it is)."""
    if type(value) is float or type(value) is int:
        return name, value, value
    array = np.array(value, np.float64)
    array.setflags(write=False)
    return name, array, array.tobytes()
