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

from .constants import CELL_KEYS, HASH_MUL_A, HASH_MUL_B, HASH_PHASE_MUL, STRAND_SALT, UNDER_SALT as _UNDER_SALT
from .constants import PI, SIN_TURNS_REFINE, STRAND_CLUMP_CELLS, STRAND_JITTER as JITTER, UNDERCOAT_JITTER, UNDERCOAT_THICKNESS, UNDERCOAT_TURNS
from .constants import UNDERCOAT_WAVE
from .furmath import safe_smoothstep

__all__ = ["JITTER", "UV_JITTER_MAX", "uv_jitter", "MAX_THICKNESS", "hash32", "strand_cells_uv", "strand_args", "strand_uv", "strand_solid", "strand_normal"]

MAX_THICKNESS = 0.4
"""Largest root radius in cells: the solid lattice's slab (|normal offset| < 1/2) plus this radius stays
inside 0.65 cells, so no hair is cut by the search."""

_M32 = np.uint64(0xFFFFFFFF)


def hash32(x) -> np.ndarray:
    """Chris Wellons' lowbias32 integer hash of uint32 values (GLSL ``fur_hash``), as uint64 holding 32 bits."""
    x = np.asarray(x).astype(np.uint64) & _M32
    x ^= x >> np.uint64(16)
    x = (x * np.uint64(HASH_MUL_A)) & _M32
    x ^= x >> np.uint64(15)
    x = (x * np.uint64(HASH_MUL_B)) & _M32
    x ^= x >> np.uint64(16)
    return x


def _u32(i) -> np.ndarray:
    """int cell index -> its uint32 bit pattern (GLSL uint(int))."""
    return np.asarray(i, np.int64).astype(np.uint64) & _M32


_KEYS = tuple(int(k) for k in CELL_KEYS)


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


def _radius(h, height, length_var, thickness, thickness_var, taper=1.0):
    """Radius at height h of hairs with hashes h (GLSL ``fur_hair_radius``): the root radius up to the
    tip taper (the last ``taper`` of the hair's length), then falling linearly to its tip."""
    length = 1.0 - length_var * _byte(h, 2)
    radius = thickness * (1.0 - thickness_var * _byte(h, 3))
    return radius * np.clip((1.0 - height / np.maximum(length, 1e-6)) / taper, 0.0, 1.0)


def _wave(hh, height, wave, turns):
    """The wave's sideways offset (..., 3) of the axis of hairs with hashes hh at height h, in cells
    (GLSL ``fur_hair_wave``)."""
    hw = (hh * np.uint64(HASH_PHASE_MUL)) & _M32
    u = _byte(hw, 2) + turns * np.asarray(height, float)     # the phase, in turns
    return (wave * np.asarray(height, float))[..., None] * np.stack(
        [sin_turns(u + 0.25), sin_turns(u), sin_turns(u + 1.0 / PI)], -1)


def sin_turns(u):
    """sin(2 pi u) of u turns within 0.0011 (GLSL ``fur_sin_turns``): a parabola, refined once."""
    u = np.asarray(u, float)
    y = 2.0 * (u - np.floor(u)) - 1.0
    s = 4.0 * y * (1.0 - np.abs(y))
    return -(s + SIN_TURNS_REFINE * s * (np.abs(s) - 1.0))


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
    return hash32(_cell_key(*b) ^ salt ^ np.uint64(STRAND_SALT))


def _clump_centre(c, n, salt):
    """The centre of the clump holding cells c (GLSL ``fur_clump_uv`` with n, ``fur_clump_solid`` without)."""
    hb = _clump_hash(c, n, salt)
    return np.stack([_clump_axis(c[..., i], None if n is None else n[i], hb, i) for i in range(c.shape[-1])], -1)


def _coats(guard, under):
    """Both coats' coverage, the side of the one covering more, the undercoat's share (GLSL ``fur_coats``)."""
    (ag, sg), (au, su) = guard, under
    alpha = 1.0 - (1.0 - ag) * (1.0 - au)
    side = np.where((au > ag)[..., None], su, sg)
    return alpha, side, au * (1.0 - ag) / np.maximum(alpha, 1e-6)


UNDER_SHAPE = {"thickness": UNDERCOAT_THICKNESS, "wave": UNDERCOAT_WAVE, "turns": UNDERCOAT_TURNS,
               "jitter": UNDERCOAT_JITTER}
"""The undercoat's hairs: their root radius, crimp and root jitter (GLSL: the FUR_UNDERCOAT_* constants)."""


def _below(h, length, hair):
    """The undercoat's hair only where h is below its length (GLSL: the branch around it); h may be an array."""
    alpha, side = hair
    return np.where(np.broadcast_to(np.asarray(h) < length, alpha.shape), alpha, 0.0), side


UNDER_SALT = np.uint64(_UNDER_SALT)
"""The undercoat's lattice: the seed's salt xor'ed with this (GLSL ``fur_strand_uv`` / ``_solid``)."""


def _pick(best, r_best, off_best, score, r, off):
    """Keep the candidate a point is deepest inside (smallest d - r; the first on ties, as GLSL's <)."""
    better = score < best
    return (np.where(better, score, best), np.where(better, r, r_best),
            np.where(better[..., None], off, off_best))


def _coat_uv(P, cells, salt, h, w, length_var, thickness, thickness_var, taper, wave, turns, clump_salt, jitter=JITTER):
    """One coat's search at lattice points P (GLSL ``fur_coat_uv``): radius and offset of the best hair."""
    w = np.broadcast_to(w, P.shape[:-1])[..., None]
    # the search at the point mapped back to the roots' plane (see the GLSL's header)
    base = np.floor(P + (P - _clump_centre(np.floor(P), cells, clump_salt)) * (w / np.maximum(1.0 - w, 1e-6)) - 0.5)
    best, r_best, off_best = np.full(P.shape[:-1], 1e30), np.zeros(P.shape[:-1]), np.zeros(P.shape)
    off_best[..., 0] = 1.0
    for oy in (0.0, 1.0):
        for ox in (0.0, 1.0):
            c = base + np.array([ox, oy])
            ci = np.mod(c, cells).astype(np.int64)             # wrap: the pattern tiles the unit square
            hh = hash32(_cell_key(ci[..., 0], ci[..., 1]) ^ salt)
            root = c + 0.5 + jitter * (2.0 * np.stack([_byte(hh, 0), _byte(hh, 1)], -1) - 1.0)
            axis = root + _wave(hh, np.broadcast_to(h, P.shape[:-1]), wave, turns)[..., :2]
            off = P - (axis + w * (_clump_centre(c, cells, clump_salt) - root))
            r = _radius(hh, h, length_var, thickness, thickness_var, taper)
            score = np.sqrt(np.einsum("...i,...i->...", off, off)) - r
            best, r_best, off_best = _pick(best, r_best, off_best, score, r, off)
    return r_best, off_best


UV_JITTER_MAX = 0.5
"""The UV lattice's guard roots jitter by up to this (cells): a root uniform in its cell, whose jitter's
transform, sinc(2 a f), vanishes at the lattice's own frequencies, so the lattice leaves no peak in the
spectrum (at the solid lattice's JITTER, 0.35, 13.5 % of each peak's energy is left)."""


def uv_jitter(thickness: float, wave: float) -> float:
    """The guard hairs' root jitter on the UV lattice (GLSL ``u_strand_jitter``): the most the 2x2 search
    holds, up to :data:`UV_JITTER_MAX`. A root jittered by a about its cell centre lies at least 1 - a cells
    (along an axis) from any point whose search leaves its cell out, and a hair reaches at most its root
    radius plus its wave sideways from its root, so none is cut while thickness + wave <= 1 - a: 0.5 for
    the default's 0.25 + 0.2, the solid lattice's 0.35 at the schema's widest 0.4 + 0.25."""
    return float(min(UV_JITTER_MAX, max(JITTER, 1.0 - float(thickness) - float(wave))))


def strand_args(params) -> dict:
    """The keywords of :func:`strand_uv` and :func:`strand_solid` that ``params`` (FurParams) give:
    the one place the numpy twin reads the strand fields (beside ``softness`` and ``footprint``)."""
    p = params
    return dict(density=p.strand_density, seed=p.seed, length_var=p.strand_length_variation,
                thickness=p.strand_thickness, thickness_var=p.strand_thickness_variation, clumping=p.clumping,
                taper=p.strand_taper, wave=p.strand_wave, wave_turns=p.strand_wave_turns,
                under_density=p.undercoat_density, under_length=p.undercoat_length)


def strand_uv(s, t, h, *, density, seed, length_var, thickness, thickness_var, softness, footprint=0.0,
              clumping=0.0, taper=1.0, wave=0.0, wave_turns=0.0, under_density=0.0, under_length=0.5,
              coats=False):
    """The strand pattern over texture coordinates at normalised height h.

    ``taper``, ``wave`` and ``wave_turns`` shape the hairs (GLSL ``u_strand_taper``, ...);
    ``under_density`` > 0 adds the undercoat (its density a multiple of ``density``, its length
    ``under_length``; its hairs' shape: constants.UNDERCOAT_*), as FUR_UNDERCOAT.

    Returns
    -------
    alpha : array
        Coverage of the shell by the hair the point is deepest inside.
    side : (..., 2) array
        The strand normal's sideways part in (tangent, binormal), |side| <= 1: 0 on a hair's axis.
    under : array, only with ``coats=True``
        The undercoat's share of alpha.
    """
    cells = strand_cells_uv(density)
    S, T = np.broadcast_arrays(np.asarray(s, float), np.asarray(t, float))
    salt = hash32(np.uint64(seed))
    shape = dict(length_var=length_var, thickness=thickness, thickness_var=thickness_var, taper=taper,
                 wave=wave, turns=wave_turns, clump_salt=salt)
    P = np.stack([S * cells[0], T * cells[1]], -1)
    r, off = _coat_uv(P, cells, salt, h, _clump_weight(h, clumping), **shape, jitter=uv_jitter(thickness, wave))
    out = _hair(r, off, softness, footprint)
    under = np.zeros(out[0].shape)
    if under_density > 0.0 and np.any(np.asarray(h) < under_length):
        uc = strand_cells_uv(density * under_density)
        Pu = np.stack([S * uc[0], T * uc[1]], -1)
        ru, offu = _coat_uv(Pu, uc, salt ^ UNDER_SALT, np.asarray(h, float) / under_length, 0.0,
                            **{**shape, **UNDER_SHAPE})
        out = _coats(out, _below(h, under_length, _hair(ru, offu, softness, footprint * uc[0] / cells[0])))
        out, under = out[:2], out[2]
    return (*out, under) if coats else out


def _coat_solid(P, n, salt, h, w, length_var, thickness, thickness_var, taper, wave, turns, clump_salt, jitter=JITTER):
    """One coat's search at lattice points P with unit normals n (GLSL ``fur_coat_solid``)."""
    w = np.broadcast_to(w, P.shape[:-1])[..., None]
    to_c = P - _clump_centre(np.floor(P), None, clump_salt)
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
                hz = (hh * np.uint64(HASH_PHASE_MUL)) & _M32          # a fifth random byte: its top byte
                root = c + 0.5 + jitter * (2.0 * np.stack([_byte(hh, 0), _byte(hh, 1), _byte(hz, 3)], -1) - 1.0)
                off = P - root
                along = np.einsum("...i,...i->...", off, n)       # the root's slab: where the hair stands
                off = off - _wave(hh, np.broadcast_to(h, P.shape[:-1]), wave, turns)
                off = off - w * (_clump_centre(c, None, clump_salt) - root)   # from its axis, leaning to the clump
                off = off - n * np.einsum("...i,...i->...", off, n)[..., None]
                r = _radius(hh, h, length_var, thickness, thickness_var, taper)
                score = np.where(np.abs(along) < 0.5, np.sqrt(np.einsum("...i,...i->...", off, off)) - r, 1e30)
                best, r_best, off_best = _pick(best, r_best, off_best, score, r, off)
    return r_best, off_best


def strand_solid(q, n, h, *, density, seed, length_var, thickness, thickness_var, softness, footprint=0.0,
                 clumping=0.0, taper=1.0, wave=0.0, wave_turns=0.0, under_density=0.0, under_length=0.5,
                 coats=False):
    """The strand pattern over object-space points q (bounding radii, lattice frame) with unit normals n there.

    A root counts for a surface point when it lies in the slab |n . (root - q)| < 1/2 cell: one slab of a
    lattice of one root per cell gives one hair per cell area, on any surface, with no seam. Returns alpha and
    the strand normal's sideways part (..., 3) in the same frame (and the undercoat's share with
    ``coats=True``), as :func:`strand_uv`.
    """
    k = math.sqrt(float(density))
    q = np.asarray(q, float)
    n = np.broadcast_to(np.asarray(n, float), q.shape)
    salt = hash32(np.uint64(seed))
    shape = dict(length_var=length_var, thickness=thickness, thickness_var=thickness_var, taper=taper,
                 wave=wave, turns=wave_turns, clump_salt=salt)
    r, off = _coat_solid(q * k, n, salt, h, _clump_weight(h, clumping), **shape)
    out = _hair(r, off, softness, footprint)
    under = np.zeros(out[0].shape)
    if under_density > 0.0 and np.any(np.asarray(h) < under_length):
        ku = math.sqrt(float(density * under_density))
        ru, offu = _coat_solid(q * ku, n, salt ^ UNDER_SALT, np.asarray(h, float) / under_length, 0.0,
                               **{**shape, **UNDER_SHAPE})
        out = _coats(out, _below(h, under_length, _hair(ru, offu, softness, footprint * ku / k)))
        out, under = out[:2], out[2]
    return (*out, under) if coats else out


def strand_normal(n, side):
    """The rounded strand's normal: ``n sqrt(1 - |side|^2) + side`` for a unit n and a sideways part |side| <= 1."""
    side = np.asarray(side, float)
    s2 = np.clip(np.einsum("...i,...i->...", side, side), 0.0, 1.0)
    return np.asarray(n, float) * np.sqrt(1.0 - s2)[..., None] + side
