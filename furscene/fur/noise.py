"""Tileable 2-D Perlin noise textures for jittering the fur shader.

Computing gradient noise per fragment was too slow on the original GPU, so
the fur shader samples a precomputed RGB noise texture instead.  The
texture is tileable (its lattice wraps), so it repeats without a seam under
``GL_REPEAT``, and it is a pure function of its layout and seed: the same
``(size, cells, seed)`` always gives the same bytes.
"""
import functools
import math
import numbers

import numpy as np

__all__ = ["perlin_2d", "noise_layout", "noise_texture", "noise_cache_info",
           "noise_cache_clear"]

#: Largest magnitude of classic 2-D Perlin noise with unit gradients.
_PERLIN_2D_BOUND = math.sqrt(2.0) / 2.0

_MIN_CELLS, _MAX_CELLS = 2, 256
_MIN_SIZE, _MAX_SIZE = 64, 2048
_TEXELS_PER_CELL = 8
_HAIR_PERIODS_PER_CELL = 4
_TEXTURE_OCTAVES = 2
_TEXTURE_CHANNELS = 3


def _check_int(name, value, minimum):
    """Return ``value`` as an ``int`` >= ``minimum``; bools are rejected."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral):
        raise ValueError(f"{name} must be an integer, got {value!r}")
    value = int(value)
    if value < minimum:
        raise ValueError(f"{name} must be >= {minimum}, got {value}")
    return value


def _fade(t):
    """Quintic fade ``6t^5 - 15t^4 + 10t^3``, elementwise."""
    return t * t * t * (t * (t * 6.0 - 15.0) + 10.0)


def _axis(size, cells):
    """Lattice indices and fractions for ``size`` pixel centres over ``cells``.

    Returns
    -------
    i0, i1 : ndarray of int, shape (size,)
        Lattice index left of / right of each pixel centre, wrapped mod
        ``cells``.
    frac : ndarray of float64, shape (size,)
        Position of each pixel centre inside its cell, in [0, 1).
    """
    pos = (np.arange(size, dtype=np.float64) + 0.5) * (cells / size)
    cell = np.floor(pos)
    frac = pos - cell
    i0 = cell.astype(np.intp) % cells
    i1 = (i0 + 1) % cells
    return i0, i1, frac


def _perlin_octave(size, cells, rng):
    """One octave of tileable Perlin noise, unscaled.

    Parameters
    ----------
    size : int
        Output is ``size x size`` pixels.
    cells : int
        Lattice is ``cells x cells``, wrapping.
    rng : numpy.random.Generator
        Source of the gradient angles (``cells * cells`` draws).

    Returns
    -------
    ndarray of float32, shape (size, size)
        Noise in about [-0.7071, 0.7071], indexed ``[y, x]``.
    """
    angle = rng.uniform(0.0, 2.0 * np.pi, size=(cells, cells))  # [row y, col x]
    gx, gy = np.cos(angle), np.sin(angle)

    x0, x1, fx = _axis(size, cells)
    y0, y1, fy = _axis(size, cells)
    ux, uy = _fade(fx), _fade(fy)

    # The noise is separable per lattice row: for lattice row r and pixel
    # column x, interpolating the left/right corner contributions along x
    # gives a term independent of fy (a) plus fy times another (b).  Build
    # those (cells, size) tables once, then each output row is a lerp of
    # two gathered table rows -- no per-pixel 2-D gathers.
    left_x = gx[:, x0] * fx
    right_x = gx[:, x1] * (fx - 1.0)
    a = left_x + ux * (right_x - left_x)
    b = gy[:, x0] + ux * (gy[:, x1] - gy[:, x0])

    # The per-pixel stage runs in float32, in place: it dominates the cost
    # (memory bound) and the result is stored as float32 anyway.
    a = a.astype(np.float32)
    b = b.astype(np.float32)
    fy_col = fy.astype(np.float32)[:, None]
    bottom = a[y0]
    tmp = b[y0]
    tmp *= fy_col
    bottom += tmp
    top = a[y1]
    np.take(b, y1, axis=0, out=tmp)
    tmp *= fy_col - np.float32(1.0)
    top += tmp
    top -= bottom
    top *= uy.astype(np.float32)[:, None]
    top += bottom
    return top


def perlin_2d(size, cells, seed, octaves=1):
    """Tileable classic 2-D Perlin noise remapped to [0, 1].

    The gradient lattice has ``cells x cells`` points and wraps (the
    gradient at lattice index ``i`` equals the one at ``i + cells``), so the
    texture repeats seamlessly.  Pixel ``(y, x)`` samples the lattice at
    ``((y + 0.5) / size * cells, (x + 0.5) / size * cells)``; ``cells`` need
    not divide ``size``.  Each lattice point gets a random unit gradient
    from ``np.random.default_rng(seed)``; interpolation uses the quintic
    fade ``6t^5 - 15t^4 + 10t^3``.

    Octave ``k`` (from 0) has ``cells * 2**k`` cells and amplitude
    ``0.5**k``.  The octave sum ``v`` is divided by the total amplitude and
    mapped by the fixed affine ``clip(0.5 + v / sqrt(2), 0, 1)`` (classic
    2-D Perlin lies in about [-0.7071, 0.7071]) -- never by per-image
    min/max, so the result is a pure function of the arguments.

    Parameters
    ----------
    size : int
        Texture side in pixels; a power of two >= 4.
    cells : int
        Lattice cells per side for the first octave; >= 1.
    seed : int
        Seed, >= 0.
    octaves : int, optional
        Number of octaves, >= 1.  Default 1.

    Returns
    -------
    ndarray of float32, shape (size, size)
        Noise in [0, 1], indexed ``[y, x]`` (row first).

    Raises
    ------
    ValueError
        If an argument has the wrong type or is out of range.
    """
    size = _check_int("size", size, 4)
    if size & (size - 1):
        raise ValueError(f"size must be a power of two, got {size}")
    cells = _check_int("cells", cells, 1)
    seed = _check_int("seed", seed, 0)
    octaves = _check_int("octaves", octaves, 1)

    rng = np.random.default_rng(seed)
    total = _perlin_octave(size, cells, rng)
    amplitude_sum = 1.0
    for k in range(1, octaves):
        amplitude = 0.5 ** k
        octave = _perlin_octave(size, cells << k, rng)
        octave *= np.float32(amplitude)
        total += octave
        amplitude_sum += amplitude
    # v / total amplitude, then 0.5 + v / sqrt(2), as one fixed affine map.
    total *= np.float32(1.0 / (amplitude_sum * math.sqrt(2.0)))
    total += np.float32(0.5)
    np.clip(total, 0.0, 1.0, out=total)
    return total


def noise_layout(frequency):
    """Noise texture layout for a fur frequency.

    The fur function is ``|sin(2 f s) + sin(f t)|`` over texture coordinates
    ``s, t`` in [0, 1], so its period along ``t`` is ``2 pi / f``.  The
    layout puts about one noise cell per 4 hair periods and 8 texels per
    cell::

        cells = clamp(round(f / (2 pi) / 4), 2, 256)
        size  = clamp(next power of two >= 8 * cells, 64, 2048)

    ``round`` rounds halves up.

    Parameters
    ----------
    frequency : float
        Fur frequency ``f``; finite and > 0.

    Returns
    -------
    size : int
        Texture side in pixels, a power of two in [64, 2048].
    cells : int
        Lattice cells per side, in [2, 256].

    Raises
    ------
    ValueError
        If ``frequency`` is not a finite real number > 0.
    """
    if isinstance(frequency, (bool, np.bool_)) or not isinstance(frequency, numbers.Real):
        raise ValueError(f"frequency must be a real number, got {frequency!r}")
    f = float(frequency)
    if not math.isfinite(f) or f <= 0.0:
        raise ValueError(f"frequency must be finite and > 0, got {f!r}")
    periods = f / (2.0 * math.pi)
    cells = min(max(math.floor(periods / _HAIR_PERIODS_PER_CELL + 0.5), _MIN_CELLS), _MAX_CELLS)
    size = 1 << (_TEXELS_PER_CELL * cells - 1).bit_length()
    size = min(max(size, _MIN_SIZE), _MAX_SIZE)
    return size, int(cells)


def _channel_seeds(seed):
    """Independent per-channel seeds (ints >= 0) derived from ``seed``, one per channel."""
    children = np.random.SeedSequence(seed).spawn(_TEXTURE_CHANNELS)
    return [int(child.generate_state(1, np.uint64)[0]) for child in children]


@functools.lru_cache(maxsize=8)
def _noise_texture_cached(size, cells, seed):
    """Build the read-only RGB texture for one (size, cells, seed)."""
    tex = np.stack(
        [perlin_2d(size, cells, s, octaves=_TEXTURE_OCTAVES) for s in _channel_seeds(seed)],
        axis=-1,
    )
    tex.setflags(write=False)
    # Hand out a view: a view of a read-only base cannot be made writeable
    # again, so no caller can corrupt the cached texture.
    view = tex.view()
    view.setflags(write=False)
    return view


def noise_texture(frequency, seed):
    """RGB noise texture for the fur shader, memoised.

    Layout comes from :func:`noise_layout`.  The three channels are
    independent two-octave :func:`perlin_2d` fields whose seeds are derived
    from ``seed`` via ``np.random.SeedSequence(seed).spawn(3)``:

    * R -- jitter of texture coordinate ``s``,
    * G -- jitter of texture coordinate ``t``,
    * B -- fur frequency variation.

    Results are cached by ``(size, cells, seed)`` (LRU, 8 entries), so the
    texture is regenerated only when the frequency's layout or the seed
    changes; see :func:`noise_cache_info`.

    Parameters
    ----------
    frequency : float
        Fur frequency; finite and > 0.
    seed : int
        Seed, >= 0.

    Returns
    -------
    ndarray of float32, shape (size, size, 3)
        Read-only RGB texture in [0, 1], row first.  Shared between
        callers: copy it before modifying.

    Raises
    ------
    ValueError
        If ``frequency`` or ``seed`` is invalid.
    """
    size, cells = noise_layout(frequency)
    seed = _check_int("seed", seed, 0)
    return _noise_texture_cached(size, cells, seed)


def noise_cache_info():
    """Statistics of the :func:`noise_texture` cache.

    Returns
    -------
    functools._CacheInfo
        Named tuple ``(hits, misses, maxsize, currsize)``.
    """
    return _noise_texture_cached.cache_info()


def noise_cache_clear():
    """Empty the :func:`noise_texture` cache and reset its statistics."""
    _noise_texture_cached.cache_clear()
