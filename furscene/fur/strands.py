"""The strand pattern in numpy: ``shaders/fur_strands_pars.glsl`` statement for statement.

Hair roots sit one per cell of a jittered lattice whose cell is the hair
spacing, 1 / sqrt(density) bounding radii; each hair has its own random
length and thickness (from an integer hash, bit-identical on GPU and CPU)
and tapers from its root radius to a point at its own length. A shell at
height h cuts each hair in a disk; the shading normal of a fragment is that
of the rounded strand at its offset from the hair's axis, so each hair is
lit as a cylinder. With clumping, the hairs of each block of
``STRAND_CLUMP_CELLS`` cells lean towards the block's jittered centre, more the
higher up. ``tests/test_strands.py`` holds the two implementations together
through the shells the renderer draws.
"""
from __future__ import annotations

import math

import numpy as np

from .constants import PI, STRAND_CLUMP_CELLS, STRAND_JITTER as JITTER
from .furmath import safe_smoothstep

__all__ = ["JITTER", "MAX_THICKNESS", "hash32", "strand_cells_uv", "strand_uv", "strand_solid", "strand_normal"]

MAX_THICKNESS = 0.4
"""Largest root radius in cells: the solid lattice's slab (|normal offset| < 1/2) plus this radius stays
inside 0.65 cells, so no hair is cut by the search."""

_M32 = np.uint64(0xFFFFFFFF)


def hash32(x) -> np.ndarray:
    """Chris Wellons' lowbias32 integer hash of uint32 values (GLSL ``fur_hash``), as uint64 holding 32 bits."""
    x = np.asarray(x).astype(np.uint64) & _M32
    x ^= x >> np.uint64(16)
    x = (x * np.uint64(0x7FEB352D)) & _M32
    x ^= x >> np.uint64(15)
    x = (x * np.uint64(0x846CA68B)) & _M32
    x ^= x >> np.uint64(16)
    return x


def _u32(i) -> np.ndarray:
    """int cell index -> its uint32 bit pattern (GLSL uint(int))."""
    return np.asarray(i, np.int64).astype(np.uint64) & _M32


_KEYS = (0x8DA6B343, 0xD8163841, 0xCB1AB31F)


def _cell_key(*coords) -> np.ndarray:
    """A cell's integer coordinates folded into one uint32 (GLSL: uint(c) * odd constant, xor'ed)."""
    key = np.uint64(0)
    for c, k in zip(coords, _KEYS):
        key = key ^ ((_u32(c) * np.uint64(k)) & _M32)
    return key


def _byte(h, k: int) -> np.ndarray:
    """Byte k of a hash as a float in [0, 1): exact in float32, as the shader's."""
    return ((h >> np.uint64(8 * k)) & np.uint64(255)).astype(float) / 256.0


def strand_cells_uv(density: float) -> np.ndarray:
    """Lattice cells per unit of (s, t): whole numbers (the pattern tiles the unit square, no seam at s = 0 = 1).

    The report's (2 f s, f t) aspect: on a sphere of radius 1 one unit of s spans 2 pi, one of t spans pi.
    """
    k = math.sqrt(float(density))
    return np.array([max(1.0, round(2.0 * PI * k)), max(1.0, round(PI * k))])


def _radius(h, height, length_var, thickness, thickness_var):
    """Radius at height h of hairs with hashes h (GLSL ``fur_hair_radius``)."""
    length = 1.0 - length_var * _byte(h, 2)
    radius = thickness * (1.0 - thickness_var * _byte(h, 3))
    return radius * np.clip(1.0 - height / np.maximum(length, 1e-6), 0.0, 1.0)


def _hair(r, off, softness, footprint):
    """Coverage and the rounded normal's sideways part of hairs of radius r whose axes are off away
    (GLSL ``fur_hair``)."""
    d = np.sqrt(np.einsum("...i,...i->...", off, off))
    e = 0.5 * footprint
    r_in = r / softness
    alpha = (1.0 - safe_smoothstep(r_in - e, r + e, d)) * np.minimum(1.0, (r + r_in) / np.maximum(2.0 * e, 1e-9))
    side = off * (np.clip(d / np.maximum(r, 1e-9), 0.0, 1.0) / np.maximum(d, 1e-15))[..., None]
    return alpha, side


def _clump_weight(h, clumping):
    """The clump's pull at height h: the share of the way from the root to the clump centre."""
    return clumping * np.asarray(h, float) ** 2


def _clump_axis(c, n, hb, j):
    """Centre of the clump holding cells c along one axis of n cells per tile (None: no wrap)."""
    k = float(STRAND_CLUMP_CELLS)
    ci = np.mod(c, n) if n is not None else c
    start = k * np.floor(ci / k)
    width = np.minimum(k, n - start) if n is not None else k
    return c - ci + start + 0.5 * width + 0.25 * (width - 1.0) * (2.0 * _byte(hb, j) - 1.0)


def _clump_hash(c, n, salt):
    """A clump's hash from a cell c (..., 2 or 3) in it (GLSL ``fur_clump_hash``); n: cells per tile or None."""
    k = float(STRAND_CLUMP_CELLS)
    ci = [np.mod(c[..., i], n[i]) if n is not None else c[..., i] for i in range(c.shape[-1])]
    b = [np.floor(x / k).astype(np.int64) for x in ci]
    return hash32(_cell_key(*b) ^ salt ^ np.uint64(0x5BD1E995))


def _clump_centre(c, n, salt):
    """The centre of the clump holding cells c (GLSL ``fur_clump_uv`` with n, ``fur_clump_solid`` without)."""
    hb = _clump_hash(c, n, salt)
    return np.stack([_clump_axis(c[..., i], None if n is None else n[i], hb, i) for i in range(c.shape[-1])], -1)


def _pick(best, r_best, off_best, score, r, off):
    """Keep the candidate a point is deepest inside (smallest d - r; the first on ties, as GLSL's <)."""
    better = score < best
    return (np.where(better, score, best), np.where(better, r, r_best),
            np.where(better[..., None], off, off_best))


def strand_uv(s, t, h, *, density, seed, length_var, thickness, thickness_var, softness, footprint=0.0,
              clumping=0.0):
    """The strand pattern over texture coordinates at normalised height h.

    Returns
    -------
    alpha : array
        Coverage of the shell by the hair the point is deepest inside.
    side : (..., 2) array
        The strand normal's sideways part in (tangent, binormal), |side| <= 1: 0 on a hair's axis.
    """
    cells = strand_cells_uv(density)
    P = np.stack(np.broadcast_arrays(np.asarray(s, float) * cells[0], np.asarray(t, float) * cells[1]), -1)
    salt = hash32(np.uint64(seed))
    w = np.broadcast_to(_clump_weight(h, clumping), P.shape[:-1])[..., None]
    # the search at the point mapped back to the roots' plane (see the GLSL's header)
    base = np.floor(P + (P - _clump_centre(np.floor(P), cells, salt)) * (w / np.maximum(1.0 - w, 1e-6)) - 0.5)
    best, r_best, off_best = np.full(P.shape[:-1], 1e30), np.zeros(P.shape[:-1]), np.zeros(P.shape)
    off_best[..., 0] = 1.0
    for oy in (0.0, 1.0):
        for ox in (0.0, 1.0):
            c = base + np.array([ox, oy])
            ci = np.mod(c, cells).astype(np.int64)             # wrap: the pattern tiles the unit square
            hh = hash32(_cell_key(ci[..., 0], ci[..., 1]) ^ salt)
            root = c + 0.5 + JITTER * (2.0 * np.stack([_byte(hh, 0), _byte(hh, 1)], -1) - 1.0)
            off = P - (root + w * (_clump_centre(c, cells, salt) - root))
            r = _radius(hh, h, length_var, thickness, thickness_var)
            score = np.sqrt(np.einsum("...i,...i->...", off, off)) - r
            best, r_best, off_best = _pick(best, r_best, off_best, score, r, off)
    return _hair(r_best, off_best, softness, footprint)


def strand_solid(q, n, h, *, density, seed, length_var, thickness, thickness_var, softness, footprint=0.0,
                 clumping=0.0):
    """The strand pattern over object-space points q (bounding radii, lattice frame) with unit normals n there.

    A root counts for a surface point when it lies in the slab |n . (root - q)| < 1/2 cell: one slab of a
    lattice of one root per cell gives one hair per cell area, on any surface, with no seam. Returns alpha and
    the strand normal's sideways part (..., 3) in the same frame, as :func:`strand_uv`.
    """
    k = math.sqrt(float(density))
    P = np.asarray(q, float) * k
    n = np.asarray(n, float)
    salt = hash32(np.uint64(seed))
    w = np.broadcast_to(_clump_weight(h, clumping), P.shape[:-1])[..., None]
    to_c = P - _clump_centre(np.floor(P), None, salt)
    to_c = to_c - n * np.einsum("...i,...i->...", to_c, n)[..., None]
    base = np.floor(P + to_c * (w / np.maximum(1.0 - w, 1e-6)) - 0.5)
    best, r_best, off_best = np.full(P.shape[:-1], 1e30), np.zeros(P.shape[:-1]), np.zeros(P.shape)
    off_best[..., 0] = 1.0
    for oz in (0.0, 1.0):
        for oy in (0.0, 1.0):
            for ox in (0.0, 1.0):
                c = base + np.array([ox, oy, oz])
                ci = c.astype(np.int64)
                hh = hash32(_cell_key(ci[..., 0], ci[..., 1], ci[..., 2]) ^ salt)
                hz = (hh * np.uint64(0x9E3779B9)) & _M32          # a fifth random byte: its top byte
                root = c + 0.5 + JITTER * (2.0 * np.stack([_byte(hh, 0), _byte(hh, 1), _byte(hz, 3)], -1) - 1.0)
                off = P - root
                along = np.einsum("...i,...i->...", off, n)       # the root's slab: where the hair stands
                off = off - w * (_clump_centre(c, None, salt) - root)   # from its axis, leaning to the clump
                off = off - n * np.einsum("...i,...i->...", off, n)[..., None]
                r = _radius(hh, h, length_var, thickness, thickness_var)
                score = np.where(np.abs(along) < 0.5, np.sqrt(np.einsum("...i,...i->...", off, off)) - r, 1e30)
                best, r_best, off_best = _pick(best, r_best, off_best, score, r, off)
    return _hair(r_best, off_best, softness, footprint)


def strand_normal(n, side):
    """The rounded strand's normal: ``n sqrt(1 - |side|^2) + side`` for a unit n and a sideways part |side| <= 1."""
    side = np.asarray(side, float)
    s2 = np.clip(np.einsum("...i,...i->...", side, side), 0.0, 1.0)
    return np.asarray(n, float) * np.sqrt(1.0 - s2)[..., None] + side
