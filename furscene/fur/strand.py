"""A strand bent by the wind, in numpy: the same formulas as the shaders.

:func:`bend_offsets` is ``bend_offsets`` of ``shaders/fur_strand_pars.glsl``
(the shape of the bend, for the shells, fins and march); :func:`strand_bend`
and :func:`strand_offset` are those of ``shaders/fur_wind_pars_vertex.glsl``.
furmath and the ground truth place fur with these, the shaders with theirs,
and ``tests/test_fur_model.py`` holds the two together.
"""
from __future__ import annotations

import numpy as np

from .constants import THETA_MAX, THETA_SERIES, WIND_MIN_TANGENTIAL

__all__ = ["bend_offsets", "wind_theta", "strand_bend", "strand_offset"]


def bend_offsets(theta, h, derivative: bool = False):
    """Offsets along the normal and along the wind, in fur lengths, of a strand bent to tip angle theta.

    ``sin(theta h) / theta`` and ``(1 - cos(theta h)) / theta`` (their series
    below :data:`~furscene.fur.constants.THETA_SERIES`). With ``derivative``
    also their derivatives in h, ``cos(theta h)`` and ``sin(theta h)`` (the
    ground truth's Newton steps).
    """
    theta, h = np.broadcast_arrays(np.asarray(theta, float), np.asarray(h, float))
    small = theta < THETA_SERIES
    safe = np.where(small, 1.0, theta)
    a = theta * h
    along_n = np.where(small, h, np.sin(a) / safe)
    along_w = np.where(small, 0.5 * theta * h * h, 2.0 * np.sin(0.5 * a) ** 2 / safe)
    if not derivative:
        return along_n, along_w
    return along_n, along_w, np.where(small, 1.0, np.cos(a)), np.where(small, a, np.sin(a))


def wind_theta(p0, m, *, center, radius, direction, strength, phase, wavenumber):
    """Tip bend angle at base points p0 (n, 3) for tangential wind magnitude m (n,)."""
    along = (np.asarray(p0, float) - center) @ direction / max(radius, 1e-30)
    gust = 0.5 + 0.5 * np.sin(phase - wavenumber * along)
    return THETA_MAX * np.tanh(strength * gust * np.asarray(m, float) / THETA_MAX)


def strand_bend(p0, n, wind):
    """The bend at base points p0 with unit normals n (n, 3): tangential wind direction (n, 3) and tip angle (n,).

    ``wind`` as :func:`furscene.fur.furmath.wind_world` gives it.
    """
    n = np.asarray(n, float)
    d = np.asarray(wind["direction"], float)
    wt = d[None, :] - n * (n @ d)[:, None]
    m = np.linalg.norm(wt, axis=1)
    w = np.where(m[:, None] > WIND_MIN_TANGENTIAL, wt / np.maximum(m, 1e-30)[:, None], 0.0)
    theta = wind_theta(p0, np.minimum(m, 1.0), center=np.asarray(wind["center"], float),
                       radius=wind["radius"], direction=d, strength=wind["strength"],
                       phase=wind["phase"], wavenumber=wind["wavenumber"])
    return w, theta


def strand_offset(p0, n, h, length, wind=None):
    """Offset of the shell point at height h from its base point, (n, 3).

    Parameters
    ----------
    p0, n : (n, 3) float
        Base points and unit normals (world).
    h : float
        Normalised height in [0, 1].
    length : float
        Fur length L (world).
    wind : dict, optional
        ``center, radius, direction (unit), strength, phase, wavenumber``;
        None means no wind (straight strands along n).
    """
    n = np.asarray(n, float)
    if wind is None:
        return length * h * n
    w, theta = strand_bend(np.asarray(p0, float), n, wind)
    along_n, along_w = bend_offsets(theta, h)
    return length * (along_n[:, None] * n + along_w[:, None] * w)
