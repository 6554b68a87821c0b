"""Whether a mesh's UVs are a lat-long layout (the built-in sphere's): s the longitude about an axis
through the centre, t the polar angle from one pole (t = 0) to the other (t = 1). There the strands'
lattice columns narrow towards the poles; the shaders give such a mesh a cap lattice at each pole
(``shaders/fur_poles_pars_fragment.glsl``, FUR_UV_POLES)."""
from __future__ import annotations

import numpy as np

__all__ = ["latlong_uvs", "shift_far_uvs"]

#: The largest gap, radians, between a vertex's polar angle and pi t (and between its longitude's
#: offset from 2 pi s and their mean) for the layout to count as lat-long.
LATLONG_TOLERANCE = 0.02


def shift_far_uvs(uvs) -> np.ndarray:
    """``uvs`` shifted by a whole number per axis where |uv| > 1e3, as the shells' UVs are uploaded
    (float32 would lose sin(f s)'s phase there). The noise tiles per unit and the phase moves by 2 f k,
    which the fur function absorbs only for whole periods: so it shifts only where it matters."""
    uvs = np.asarray(uvs)
    shift = np.floor(np.nanmin(uvs, axis=0))
    shift = np.where(np.abs(shift) > 1e3, shift, 0.0)
    return uvs - shift


def latlong_uvs(positions, uvs) -> bool:
    """True when ``uvs`` (n, 2), as the shells get them (:func:`shift_far_uvs`), is a lat-long layout of
    ``positions`` (n, 3) about their centre."""
    p = np.asarray(positions, np.float64)
    uv = np.asarray(shift_far_uvs(np.asarray(uvs, np.float64)), np.float64)
    south, north = uv[:, 1] <= 1e-6, uv[:, 1] >= 1.0 - 1e-6
    if not south.any() or not north.any() or uv[:, 0].min() < -1e-6 or uv[:, 0].max() > 1.0 + 1e-6:
        return False
    a, b = p[south].mean(axis=0), p[north].mean(axis=0)
    axis = b - a
    length = np.linalg.norm(axis)
    if length <= 0.0:
        return False
    axis /= length
    d = p - 0.5 * (a + b)
    r = np.linalg.norm(d, axis=1)
    if r.min() <= 0.0:
        return False
    theta = np.arccos(np.clip(-(d @ axis) / r, -1.0, 1.0))
    if np.abs(theta - np.pi * uv[:, 1]).max() > LATLONG_TOLERANCE:
        return False
    away = np.sin(theta) > 0.2                 # the longitude is defined away from the poles
    helper = np.array([1.0, 0.0, 0.0]) if abs(axis[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    e1 = np.cross(axis, helper)
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(axis, e1)
    phi = np.arctan2(d[away] @ e2, d[away] @ e1)
    for sign in (1.0, -1.0):                   # either way round
        z = np.exp(1j * (phi - sign * 2.0 * np.pi * uv[away, 0]))
        if np.abs(z - z.mean() / max(abs(z.mean()), 1e-300)).max() <= LATLONG_TOLERANCE:
            return True
    return False
