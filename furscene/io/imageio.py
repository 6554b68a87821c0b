"""Writing and reading render output files (.png and .npy).

Output paths are validated before any rendering starts
(:func:`check_output_path`, :func:`frame_paths`), and files are written
atomically (:func:`write_image`): a temporary file in the target directory
is written, flushed and fsynced, then renamed onto the target, so a target
is never half-written and an existing one survives a failed write.

Colour conventions.  The renderer's framebuffer holds *premultiplied*,
display-encoded RGBA: pyrender's shaders write ``pow(c, 1/2.2)``, and the
shells blend that display-encoded colour with ``SRC_ALPHA,
ONE_MINUS_SRC_ALPHA`` over a clear of (0, 0, 0, 0), so its RGB is colour
times coverage, in display space.  Files use the usual conventions of their
format:

* ``.png``: 8-bit, *straight* alpha, display-encoded (RGB divided by alpha
  in display space).  Compositing it over a colour in display space, as
  image viewers do, gives the render with that background colour
  (``--background``) exactly, up to 8-bit rounding, because that is the
  space the renderer blends in.
* ``.npy``: float32, *premultiplied*, *linear* RGBA (the straight colour
  decoded with ``** 2.2``, times alpha), the convention of float render
  output such as OpenEXR.  Compositing it in linear light is the physically
  usual "over"; on partly covered pixels it differs slightly from
  furscene's own ``--background`` render, which blends in display space.

:func:`read_image` returns the renderer's convention (premultiplied,
display-encoded) for both, so ``read_image(write_image(x))`` gives ``x``
back (to 8-bit rounding for PNG).
"""
import math
import numbers
import os
import re
import stat
from pathlib import Path

import numpy as np

from .atomic import _atomic_write, _fspath, write_bytes_atomic  # noqa: F401  (write_bytes_atomic re-exported)

__all__ = [
    "check_output_path",
    "frame_paths",
    "to_uint8",
    "linear_from_display",
    "display_from_linear",
    "straight_from_premultiplied",
    "premultiplied_from_straight",
    "write_image",
    "read_image",
    "write_bytes_atomic",
]

DEFAULT_GAMMA = 2.2

# "%%" (a literal percent) or a printf-style integer field: %d, %4d, %04d.
_FIELD_RE = re.compile(r"%%|%(0?\d*)d")



def _format_ext_list(allowed):
    """``('.png', '.npy')`` -> ``'.png or .npy'``."""
    allowed = list(allowed)
    if len(allowed) <= 1:
        return "".join(allowed)
    return ", ".join(allowed[:-1]) + " or " + allowed[-1]


def check_output_path(path, allowed=(".png", ".npy"), force=False):
    """Validate an output file path before rendering.

    Parameters
    ----------
    path : str or os.PathLike
        The file to be written.
    allowed : sequence of str, optional
        Accepted extensions, with the dot; compared case-insensitively.
        Default ``(".png", ".npy")``.
    force : bool, optional
        Replace an existing read-only file (as ``cp -f`` would); by default it is refused.

    Returns
    -------
    pathlib.Path
        ``Path(path)``.

    Raises
    ------
    ValueError
        If the extension is not in ``allowed``, the parent directory does
        not exist or is not writable, ``path`` is an existing directory, or
        it is an existing read-only file and ``force`` is false.
    """
    text = _fspath(path)
    if isinstance(allowed, str):
        allowed = (allowed,)
    allowed = tuple(str(ext).lower() for ext in allowed)
    p = Path(text)
    ext = p.suffix.lower()
    if ext not in allowed:
        what = f"unsupported extension '{p.suffix}'" if p.suffix else "missing extension"
        raise ValueError(f"cannot write '{text}': {what} (use {_format_ext_list(allowed)})")
    if p.is_dir():
        raise ValueError(f"cannot write '{text}': it is a directory")
    parent = p.parent
    if not parent.exists():
        raise ValueError(f"cannot write '{text}': directory '{parent}' does not exist")
    if not parent.is_dir():
        raise ValueError(f"cannot write '{text}': '{parent}' is not a directory")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise ValueError(f"cannot write '{text}': directory '{parent}' is not writable")
    if not force and _read_only(p):
        raise ValueError(f"cannot write '{text}': it is read-only (--force, or force=True, replaces it)")
    return p


def _read_only(p):
    """Whether ``p`` is an existing file its mode or its owner's rights forbid writing to.

    The write bits count even for root (who may write anything), so a file
    made read-only on purpose is not replaced by accident: the rename that
    puts a finished file in place would otherwise replace it silently.
    """
    try:
        st = os.stat(p)
    except OSError:
        return False
    return stat.S_ISREG(st.st_mode) and (not st.st_mode & 0o222 or not os.access(p, os.W_OK))


def frame_paths(pattern, n, start=0):
    """Output paths for ``n`` frames from a printf-style pattern.

    The pattern's file name holds one integer field -- ``%d``, ``%4d`` or
    ``%04d`` (``%0?\\d*d``) -- that is replaced by the frame number,
    formatted as printf would.  ``%%`` is a literal percent; any other ``%``
    is kept as is.  With ``n == 1`` the field may be omitted.  Folders are
    taken literally: a ``%d`` in a folder name (``results_%d_percent/x.png``)
    is part of its name.

    Parameters
    ----------
    pattern : str or os.PathLike
        E.g. ``"out/frame_%04d.png"``.
    n : int
        Number of frames, >= 1.
    start : int, optional
        Number of the first frame, >= 0.  Default 0.

    Returns
    -------
    list of pathlib.Path, length n
        Paths for frames ``start, start + 1, ..., start + n - 1``.

    Raises
    ------
    ValueError
        If ``n`` or ``start`` is invalid, the pattern has more than one
        field, or it has none and ``n > 1``.
    """
    text = _fspath(pattern, "output pattern")
    for name, value, minimum in (("frame count n", n, 1), ("first frame start", start, 0)):
        if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral):
            raise ValueError(f"{name} must be an integer, got {value!r}")
        if value < minimum:
            raise ValueError(f"{name} must be >= {minimum}, got {value}")
    n, start = int(n), int(start)

    cut = max(text.rfind("/"), text.rfind(os.sep)) + 1
    name = text[cut:]
    pieces = [text[:cut]]   # literal str pieces, and None where the field goes
    field = None
    n_fields = 0
    pos = 0
    for m in _FIELD_RE.finditer(name):
        pieces.append(name[pos:m.start()])
        if m.group(0) == "%%":
            pieces.append("%")
        else:
            pieces.append(None)
            field = "%" + m.group(1) + "d"
            n_fields += 1
        pos = m.end()
    pieces.append(name[pos:])

    if n_fields > 1:
        raise ValueError(
            f"output '{text}' has {n_fields} %d-style frame-number fields; use exactly one")
    if n_fields == 0:
        if n > 1:
            raise ValueError(f"output '{text}' needs a %d-style frame number for {n} frames")
        return [Path("".join(pieces))]
    return [Path("".join(field % i if piece is None else piece for piece in pieces))
            for i in range(start, start + n)]


def to_uint8(rgba_float):
    """Quantise display-encoded floats to 8 bits.

    ``clip(rint(x * 255), 0, 255)``; NaN becomes 0, +inf 255, -inf 0.

    Parameters
    ----------
    rgba_float : array_like of float, shape (H, W, C)
        Display-encoded values, nominally in [0, 1].  Any shape is
        accepted and kept.

    Returns
    -------
    ndarray of uint8, same shape
        Quantised values.

    Raises
    ------
    ValueError
        If the input is not a floating-point array.
    """
    x = np.asarray(rgba_float)
    if not np.issubdtype(x.dtype, np.floating):
        raise ValueError(f"to_uint8 needs a floating-point array, got dtype {x.dtype}")
    scaled = np.rint(np.where(np.isnan(x), 0.0, x) * 255.0)
    return np.clip(scaled, 0.0, 255.0).astype(np.uint8)


def _gamma_map(rgb, exponent, name):
    """``max(rgb, 0) ** exponent`` on the first 3 channels, others kept."""
    x = np.asarray(rgb)
    if x.ndim < 1 or x.shape[-1] not in (3, 4):
        raise ValueError(f"{name} needs (..., 3) or (..., 4) colour, got shape {x.shape}")
    if not np.issubdtype(x.dtype, np.floating):
        x = x.astype(np.float64)
    out = x.copy()
    out[..., :3] = np.maximum(x[..., :3], 0) ** exponent
    return out


def _check_gamma(gamma):
    if isinstance(gamma, (bool, np.bool_)) or not isinstance(gamma, numbers.Real) \
            or not math.isfinite(gamma) or gamma <= 0:
        raise ValueError(f"gamma must be a finite number > 0, got {gamma!r}")
    return float(gamma)


def linear_from_display(rgb, gamma=DEFAULT_GAMMA):
    """Decode display-encoded colour to linear: ``max(rgb, 0) ** gamma``.

    Parameters
    ----------
    rgb : array_like, shape (..., 3) or (..., 4)
        Display-encoded colour; a 4th (alpha) channel is passed through.
        Negative colour values are clipped to 0 first, so no NaN appears.
    gamma : float, optional
        Decoding exponent, finite and > 0.  Default 2.2.

    Returns
    -------
    ndarray, same shape
        Linear colour; floating dtype of the input (float64 for integer
        input).

    Raises
    ------
    ValueError
        If the last axis is not 3 or 4 long, or ``gamma`` is invalid.
    """
    return _gamma_map(rgb, _check_gamma(gamma), "linear_from_display")


def display_from_linear(rgb, gamma=DEFAULT_GAMMA):
    """Encode linear colour for display: ``max(rgb, 0) ** (1 / gamma)``.

    Parameters
    ----------
    rgb : array_like, shape (..., 3) or (..., 4)
        Linear colour; a 4th (alpha) channel is passed through.  Negative
        colour values are clipped to 0 first, so no NaN appears.
    gamma : float, optional
        Encoding gamma, finite and > 0.  Default 2.2.

    Returns
    -------
    ndarray, same shape
        Display-encoded colour; floating dtype of the input (float64 for
        integer input).

    Raises
    ------
    ValueError
        If the last axis is not 3 or 4 long, or ``gamma`` is invalid.
    """
    return _gamma_map(rgb, 1.0 / _check_gamma(gamma), "display_from_linear")


def straight_from_premultiplied(rgba):
    """Divide colour by alpha (``rgb / a``; 0 where ``a <= 0``), in whatever space it is.

    Parameters
    ----------
    rgba : array_like of float, shape (..., 4)
        Premultiplied colour and alpha.

    Returns
    -------
    ndarray of float64, same shape
        Straight colour, alpha as given.
    """
    x = np.asarray(rgba, dtype=np.float64)
    out = x.copy()
    a = x[..., 3:4]
    out[..., :3] = np.divide(x[..., :3], a, out=np.zeros_like(x[..., :3]), where=a > 0)
    return out


def premultiplied_from_straight(rgba):
    """Multiply colour by alpha (``rgb * a``), in whatever space it is.

    Parameters
    ----------
    rgba : array_like of float, shape (..., 4)
        Straight colour and alpha.

    Returns
    -------
    ndarray of float64, same shape
        Premultiplied colour, alpha as given.
    """
    x = np.asarray(rgba, dtype=np.float64)
    out = x.copy()
    out[..., :3] = x[..., :3] * x[..., 3:4]
    return out


_F32_MAX = float(np.finfo(np.float32).max)
_PNG_END = b"\x00\x00\x00\x00IEND\xaeB`\x82"


def write_image(path, rgba_float, alpha=True, force=False):
    """Write a render to ``.png`` or ``.npy``, atomically.

    Non-finite input values are replaced (NaN -> 0, +inf -> 1, -inf -> 0)
    and counted, so the caller can warn; nothing is logged here.

    * ``.png``: 8-bit RGBA with *straight* alpha (colour divided by alpha in
      display space, where the renderer blends, so compositing the file over
      a colour equals rendering with that background), via Pillow
      (:func:`to_uint8`); or, when ``alpha`` is false, RGB of the
      premultiplied colour as is (alpha dropped: the image over black).
    * ``.npy``: float32 (H, W, 4) *premultiplied linear* RGBA: the straight
      display colour decoded (:func:`linear_from_display`) and multiplied
      by alpha; finite values not clipped to [0, 1]; ``alpha`` is ignored.

    The data goes to a temporary file in the target's directory, is
    flushed and fsynced, and is renamed onto the target with
    :func:`os.replace`; on failure the temporary file is removed and an
    existing target keeps its old contents.

    Parameters
    ----------
    path : str or os.PathLike
        Output file; extension ``.png`` or ``.npy`` (any case).
    rgba_float : array_like of float, shape (H, W, 4)
        Premultiplied, display-encoded RGBA as the renderer returns it
        (``render_rgba``), top row first.
    alpha : bool, optional
        Keep the alpha channel in PNG output.  Default True.
    force : bool, optional
        Replace a read-only target (see :func:`check_output_path`).

    Returns
    -------
    int
        Number of non-finite input values that were replaced.

    Raises
    ------
    ValueError
        If the path is invalid (see :func:`check_output_path`) or the
        array is not floating-point of shape (H, W, 4) with H, W >= 1.
    OSError
        If writing fails; the target is then unchanged.
    """
    target = check_output_path(path, force=force)
    x = np.asarray(rgba_float)
    if x.ndim != 3 or x.shape[2] != 4 or x.shape[0] < 1 or x.shape[1] < 1:
        raise ValueError(f"write_image needs an (H, W, 4) RGBA array, got shape {x.shape}")
    if not np.issubdtype(x.dtype, np.floating):
        raise ValueError(f"write_image needs a floating-point array, got dtype {x.dtype}")
    n_bad = int(x.size - np.count_nonzero(np.isfinite(x)))
    if n_bad:
        x = np.nan_to_num(x, nan=0.0, posinf=1.0, neginf=0.0)

    if target.suffix.lower() == ".png":
        from PIL import Image

        pixels = to_uint8(straight_from_premultiplied(x) if alpha else x[..., :3].astype(np.float64))
        image = Image.fromarray(np.ascontiguousarray(pixels))

        def write(f):
            image.save(f, format="PNG")

        def complete(name):
            with open(name, "rb") as f:
                f.seek(0, os.SEEK_END)
                if f.tell() < 57:   # signature, IHDR, one IDAT and IEND at the very least
                    raise ValueError("it is cut short")
                f.seek(-12, os.SEEK_END)
                if f.read() != _PNG_END:
                    raise ValueError("it does not end with its IEND chunk")
    else:
        lin = premultiplied_from_straight(linear_from_display(straight_from_premultiplied(x)))
        # float64 keeps any finite input finite; the cast to float32 must too
        linear = np.clip(lin, -_F32_MAX, _F32_MAX).astype(np.float32)

        def write(f):
            np.save(f, linear, allow_pickle=False)

        def complete(name):
            back = np.load(name, mmap_mode="r", allow_pickle=False)   # maps it: reads the header only
            if back.shape != linear.shape or back.dtype != linear.dtype:
                raise ValueError(f"it holds {back.dtype} {back.shape}")
            del back

    _atomic_write(target, write, complete)
    return n_bad


def read_image(path):
    """Read a file written by :func:`write_image`.

    Parameters
    ----------
    path : str or os.PathLike
        A ``.png`` (any mode Pillow can convert to RGBA, straight alpha;
        missing alpha reads as 1) or a ``.npy`` holding premultiplied linear
        (H, W, 4) or linear (H, W, 3) colour.

    Returns
    -------
    ndarray of float32, shape (H, W, 4)
        Premultiplied, display-encoded RGBA (the renderer's convention, so
        ``read_image(write_image(x))`` is ``x``), top row first; in [0, 1]
        for files written by :func:`write_image` from valid input.

    Raises
    ------
    ValueError
        If the extension is not ``.png``/``.npy`` or a ``.npy`` file does
        not hold a real (H, W, 3|4) array.
    OSError
        If the file cannot be read.
    """
    text = _fspath(path)
    p = Path(text)
    ext = p.suffix.lower()
    if ext == ".png":
        from PIL import Image

        with Image.open(p) as image:
            pixels = np.asarray(image.convert("RGBA"))
        return premultiplied_from_straight(pixels / 255.0).astype(np.float32)
    if ext == ".npy":
        data = np.load(p, allow_pickle=False)
        if data.ndim != 3 or data.shape[2] not in (3, 4) \
                or not (np.issubdtype(data.dtype, np.floating)
                        or np.issubdtype(data.dtype, np.integer)):
            raise ValueError(
                f"cannot read '{text}': expected a real (H, W, 3|4) array, "
                f"got {data.dtype} {data.shape}")
        data = data.astype(np.float64)
        if data.shape[2] == 3:
            data = np.concatenate([data, np.ones(data.shape[:2] + (1,))], axis=2)
        straight = display_from_linear(straight_from_premultiplied(data))
        return np.clip(premultiplied_from_straight(straight), -_F32_MAX, _F32_MAX).astype(np.float32)
    what = f"unsupported extension '{p.suffix}'" if p.suffix else "missing extension"
    raise ValueError(f"cannot read '{text}': {what} (use .png or .npy)")
