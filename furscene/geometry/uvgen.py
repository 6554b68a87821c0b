"""Texture coordinates for meshes that come without any.

The renderer draws fur on meshes with ``uv_source == "generated"`` with a
solid (3-D, seamless) fur function, so these UVs only feed tangent frames and
export. A spherical projection is used: cheap, deterministic and defined for
any mesh, but it has a seam and two poles (see :func:`generate_uvs`), which
is exactly why the renderer does not put UV-based fur on such meshes.
"""
from __future__ import annotations

import numpy as np

__all__ = ["generate_uvs", "unwrap_seam"]


def generate_uvs(positions, normals, faces):
    """Spherical-projection UVs about the bounding-box centre, in [0, 1]^2.

    With ``d = p - c`` (``c`` the bounding-box centre) and Y up, matching
    :func:`furscene.geometry.primitives.uv_sphere`::

        s = atan2(-d_z, d_x) / (2 pi)  wrapped to [0, 1)
        t = arccos(-d_y / |d|) / pi    (t = 0 towards -Y, t = 1 towards +Y)

    so ``dP/ds`` runs around the Y axis and the frame is right-handed
    (``w = +1``) on a convex shape. The map has a seam at ``s = 0 / 1``
    (half-plane ``z = 0, x > 0`` through the centre), where faces straddling
    it get UVs spanning almost the whole ``s`` range (see
    :func:`unwrap_seam`), and poles on the Y axis where ``s`` is undefined.
    Surfaces that fold back (not star-shaped about ``c``) get overlapping UVs.

    Parameters
    ----------
    positions : (n, 3) array_like of float
        Vertex positions.
    normals : (n, 3) array_like of float
        Unit vertex normals; used as the direction for vertices sitting at
        the centre itself.
    faces : (m, 3) array_like of int
        Triangles; only checked, the projection is per vertex.

    Returns
    -------
    (n, 2) ndarray of float64
        ``(s, t)`` per vertex, finite, in [0, 1].
    """
    p = np.asarray(positions, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 3:
        raise ValueError(f"positions: expected shape (n, 3), got {p.shape}")
    nrm = np.asarray(normals, dtype=np.float64)
    if nrm.shape != p.shape:
        raise ValueError(f"normals: expected shape {p.shape}, got {nrm.shape}")
    f = np.asarray(faces)
    if f.size and (f.ndim != 2 or f.shape[1] != 3):
        raise ValueError(f"faces: expected shape (m, 3), got {f.shape}")
    if len(p) == 0:
        return np.zeros((0, 2), dtype=np.float64)

    finite = np.isfinite(p).all(axis=1)
    if finite.any():
        q = p[finite]
        centre = 0.5 * (q.min(axis=0) + q.max(axis=0))
        scale = float(np.max(q.max(axis=0) - q.min(axis=0)))
    else:
        centre, scale = np.zeros(3), 0.0
    d = np.where(finite[:, None], p - centre, 0.0)
    dlen = np.linalg.norm(d, axis=1)
    at_centre = ~(dlen > 1e-12 * scale) if scale > 0 else np.ones(len(p), dtype=bool)
    if at_centre.any():
        alt = np.where(np.isfinite(nrm[at_centre]), nrm[at_centre], 0.0)
        alt[np.linalg.norm(alt, axis=1) == 0] = (0.0, 1.0, 0.0)
        d[at_centre] = alt
        dlen[at_centre] = np.linalg.norm(alt, axis=1)
    s = np.mod(np.arctan2(-d[:, 2], d[:, 0]) / (2.0 * np.pi), 1.0)
    # mod can return exactly 1.0 for tiny negative inputs.
    s = np.where(s >= 1.0, 0.0, s)
    t = np.arccos(np.clip(-d[:, 1] / dlen, -1.0, 1.0)) / np.pi
    return np.stack([s, t], axis=1)


def unwrap_seam(uvs, faces, period=1.0):
    """Per-corner UVs with the periodic ``s`` seam unwrapped for each face.

    Within each face, corners whose ``s`` is more than half a period below
    the face's largest ``s`` are moved up by one period, so a face that
    straddles the seam of :func:`generate_uvs` gets a small, correctly
    oriented UV triangle (e.g. ``0.98, 1.01`` instead of ``0.98, 0.01``).
    Feed the result to :func:`furscene.geometry.tangents.corner_tangents`.

    Parameters
    ----------
    uvs : (n, 2) array_like of float
        Per-vertex UVs, ``s`` periodic with `period`.
    faces : (m, 3) array_like of int
        Triangles.
    period : float, optional
        Period of ``s``.

    Returns
    -------
    (m, 3, 2) ndarray of float64
        UV of every face corner.
    """
    uv = np.asarray(uvs, dtype=np.float64)
    if uv.ndim != 2 or uv.shape[1] != 2:
        raise ValueError(f"uvs: expected shape (n, 2), got {uv.shape}")
    cuv = uv[np.asarray(faces, dtype=np.int64)].copy()
    s = cuv[:, :, 0]
    smax = s.max(axis=1, keepdims=True)
    s += np.where(smax - s > 0.5 * period, period, 0.0)
    return cuv
