"""The ground truth's formulas, pure numpy: volume opacity, the noise lookup, the sphere's frame, the strand inversion.

Pieces of :mod:`furscene.eval.groundtruth` that stand on their own (each is
tested against first principles in ``tests/test_groundtruth.py``).
"""
from __future__ import annotations

import math
import numbers
from typing import Optional, Tuple

import numpy as np

from ..fur import furmath
from ..fur.shading import safe_normalize
from ..fur.strand import bend_offsets, strand_bend

__all__ = ["volume_alpha", "sample_noise", "sphere_frame", "strand_base"]


def volume_alpha(a, ds, ds0):
    """Opacity of a step ``ds`` through fur whose slab of thickness ``ds0`` has alpha ``a``.

    ``1 - (1 - a) ** (ds / ds0)``, computed as ``-expm1(ds / ds0 * log1p(-a))``
    so small alphas and small steps keep their precision. ``a = 0`` gives 0,
    ``a = 1`` gives 1 for any ``ds > 0``, and ``ds = 0`` gives 0.

    Parameters
    ----------
    a : array_like
        Alpha per reference slab, clipped to [0, 1].
    ds : array_like
        Step length (>= 0), broadcast against ``a``.
    ds0 : float
        Reference slab thickness, > 0.

    Returns
    -------
    ndarray of float64, the broadcast shape of ``a`` and ``ds``.
    """
    if not (isinstance(ds0, numbers.Real) and math.isfinite(ds0) and ds0 > 0):
        raise ValueError(f"ds0 must be a finite number > 0, got {ds0!r}")
    a = np.clip(np.asarray(a, float), 0.0, 1.0)
    ratio = np.maximum(np.asarray(ds, float), 0.0) / float(ds0)
    a, ratio = np.broadcast_arrays(a, ratio)
    with np.errstate(divide="ignore", invalid="ignore"):
        out = -np.expm1(ratio * np.log1p(-a))
    out = np.where(a >= 1.0, 1.0, out)
    return np.where(ratio <= 0.0, 0.0, out)


def sample_noise(tex: np.ndarray, s, t) -> np.ndarray:
    """Bilinear GL_LINEAR + GL_REPEAT lookup of the noise texture at (s, t).

    Row 0 of ``tex`` is ``t = 0`` (glTexImage2D's first row); texel centres
    sit at ``(i + 0.5) / size``, so the lookup is at ``s * size - 0.5``.

    Parameters
    ----------
    tex : (size, size, C) float
    s, t : (n,) float

    Returns
    -------
    (n, C) float64
    """
    size_y, size_x = tex.shape[:2]
    x = np.asarray(s, float) * size_x - 0.5
    y = np.asarray(t, float) * size_y - 0.5
    x0, y0 = np.floor(x), np.floor(y)
    fx, fy = (x - x0)[:, None], (y - y0)[:, None]
    i0 = x0.astype(np.int64) % size_x
    j0 = y0.astype(np.int64) % size_y
    i1, j1 = (i0 + 1) % size_x, (j0 + 1) % size_y
    bottom = tex[j0, i0] * (1.0 - fx) + tex[j0, i1] * fx
    top = tex[j1, i0] * (1.0 - fx) + tex[j1, i1] * fx
    return bottom * (1.0 - fy) + top * fy


def sphere_frame(n_obj: np.ndarray) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Texture coordinates and tangent of :func:`furscene.geometry.primitives.uv_sphere` at unit directions.

    ``uv_sphere`` maps ``phi = 2 pi s``, ``theta = pi t`` to
    ``(sin theta cos phi, -cos theta, -sin theta sin phi)``; its tangent is
    ``normalize(dP/ds) = (-sin phi, 0, -cos phi)`` with handedness +1.

    Parameters
    ----------
    n_obj : (n, 3) float
        Unit directions from the centre, object space.

    Returns
    -------
    s, t : (n,) float64, s in [0, 1), t in [0, 1]
    tangent : (n, 3) float64, object space
    """
    theta = np.arccos(np.clip(-n_obj[:, 1], -1.0, 1.0))
    phi = np.mod(np.arctan2(-n_obj[:, 2], n_obj[:, 0]), 2.0 * math.pi)
    s = phi / (2.0 * math.pi)
    s = np.where(s >= 1.0, 0.0, s)
    tangent = np.stack([-np.sin(phi), np.zeros_like(phi), -np.cos(phi)], axis=1)
    return s, theta / math.pi, tangent


def _unit(v: np.ndarray, fallback: Optional[np.ndarray] = None) -> np.ndarray:
    """Rows of v normalised; rows of length ~0 become ``fallback`` (GLSL safe_normalize), or 0."""
    return safe_normalize(v, 0.0 if fallback is None else fallback)


def _dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.einsum("ij,ij->i", a, b)


def strand_base(points, center, radius, length, wind=None, iterations=12, tol=1e-8, init=None):
    """Base point and height of the strand through each point of the fur shell.

    Without wind the strand is straight along the normal: the base
    direction is ``(p - c) / |p - c|`` and ``h = (|p - c| - r) / L``. With
    wind it solves ``p = p0 + strand_offset(p0, n0, h)`` (p0 = c + r n0)
    by fixed-point iteration: given n0, h follows from the strand's
    distance to the centre, ``|r n0 + offset(h)| = |p - c|`` (3 Newton
    steps, monotone in h because the bend stays below pi/2); then
    ``n0 <- normalize(p - c - offset(n0, h))``. The offset changes slowly
    with n0 (on the scale of r, by a factor L/r), so each iteration shrinks
    the error by about ``(L/r) * theta_max * (1 + strength * wavenumber / 2)``,
    ~0.1 at the defaults: 8 iterations reach 1e-8 L, 12 (the bound) 1e-12 L,
    and the loop stops once no n0 moves by more than ``tol``. Where the
    strands cross (very strong wind: neighbouring strands bent by very
    different angles) a point has no unique strand and the residual stays
    large; :func:`render_sphere_reference` counts such samples and fails
    when more than 0.1 % of the fur's are.

    Parameters
    ----------
    points : (n, 3) float
        World points with ``r <= |p - c| <= r + L``.
    center : (3,) float
    radius, length : float
        Sphere radius r and fur length L (world), L > 0.
    wind : dict, optional
        As :func:`furscene.fur.furmath.strand_offset` takes it; None: no wind.
    iterations : int
        Most fixed-point iterations.
    tol : float
        Stop when no base direction moves by more than this.
    init : (base_dirs, h), optional
        A starting guess (a nearby point's solution), for fewer iterations.

    Returns
    -------
    base_dirs : (n, 3) float64
        Unit normals n0 at the base points.
    h : (n,) float64
        Normalised heights along the strands.
    residual : (n,) float64
        ``|p0 + strand_offset(p0, n0, h) - p|`` (world), 0 without wind.
    """
    q = np.asarray(points, float) - np.asarray(center, float)
    rho = np.sqrt(_dot(q, q))
    R, L = float(radius), float(length)
    u = _unit(q, np.array([0.0, 0.0, 1.0]))
    h = (rho - R) / L
    if wind is None or float(wind["strength"]) == 0.0:
        return u, h, np.zeros_like(h)
    if init is not None:
        u, h = np.array(init[0], float), np.array(init[1], float)
    c = np.asarray(center, float)
    for it in range(int(iterations)):
        w, theta = strand_bend(c + R * u, u, wind)
        # Newton on G(h) = |r n + L (S n + C w)|^2 - rho^2 (n perpendicular to w);
        # later iterations start next to the root, one quadratic step keeps up
        for _ in range(3 if it == 0 else 1):
            S, C, dS, dC = bend_offsets(theta, h, derivative=True)
            radial = R + L * S
            G = radial * radial + (L * C) ** 2 - rho * rho
            dG = 2.0 * L * (radial * dS + L * C * dC)
            h = np.clip(h - G / np.maximum(dG, 1e-300), 0.0, 2.0)
        S, C = bend_offsets(theta, h)
        u_new = _unit(q - L * (S[:, None] * u + C[:, None] * w), u)
        moved = float(np.max(np.abs(u_new - u))) if len(u) else 0.0
        u = u_new
        if moved < tol:
            break
    off = furmath.strand_offset(c + R * u, u, h, L, wind)
    residual = np.sqrt(np.sum((c + R * u + off - (q + c)) ** 2, axis=1))
    return u, h, residual
