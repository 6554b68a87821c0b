"""Shell offset directions that keep hard edges closed.

A flat-shaded mesh (or any UV seam) splits one location into several
vertices with different normals; shells pushed along those normals tear
apart along the edge. Here every vertex gets the normal averaged over all
faces around its *location*, and a scale that keeps the shell at the fur
length along each of those faces' normals (a mitred offset), so all copies
of a location move together. Shading keeps the split normals.
"""
from __future__ import annotations

import numpy as np

from .tangents import corner_angles, face_normals

__all__ = ["location_groups", "offset_normals", "MAX_OFFSET_SCALE"]

#: Most a shell offset is lengthened at a sharp corner (a cube's corner needs sqrt(3)).
MAX_OFFSET_SCALE = 2.0
# Copies of a location whose normals agree this closely keep their own normal exactly.
_AGREE_COS = 1.0 - 1e-9
# Locations are compared after rounding to this fraction of the mesh's extent.
_WELD_REL = 1e-7


def location_groups(positions: np.ndarray) -> np.ndarray:
    """(n,) int: the index of each vertex's location (vertices at the same place share it)."""
    p = np.asarray(positions, dtype=np.float64)
    extent = float(np.ptp(p, axis=0).max()) if len(p) else 0.0
    tol = max(extent * _WELD_REL, 1e-300)
    key = np.round((p - p.min(axis=0)) / tol).astype(np.int64)
    _, inverse = np.unique(key, axis=0, return_inverse=True)
    return inverse.reshape(-1)


def offset_normals(positions, normals, faces) -> np.ndarray:
    """(n, 4) float64: unit offset direction (xyz) and length scale (w >= 1) per vertex.

    Where all the vertices at one location share one normal (smooth, unsplit
    surface) that normal is kept exactly with scale 1, so smooth meshes
    render as before; elsewhere the direction is the angle-weighted mean of
    the face normals around the location, and the scale is
    ``1 / min(dot(direction, face normal))`` (capped at MAX_OFFSET_SCALE) so
    every adjacent face's shell still sits a full fur length above it.
    """
    p = np.asarray(positions, dtype=np.float64)
    nrm = np.asarray(normals, dtype=np.float64)
    f = np.asarray(faces, dtype=np.int64)
    n = len(p)
    out = np.concatenate([nrm, np.ones((n, 1))], axis=1)
    group = location_groups(p)
    n_groups = int(group.max()) + 1 if n else 0
    # a location is split when its vertices' normals differ
    ref = np.zeros((n_groups, 3))
    ref[group] = nrm  # any one copy's normal
    split_g = np.zeros(n_groups, dtype=bool)
    np.logical_or.at(split_g, group, np.einsum("ij,ij->i", nrm, ref[group]) < _AGREE_COS)
    split = split_g[group]
    if not split.any():
        return out
    fn, valid = face_normals(p, f)
    w = corner_angles(p, f) * valid[:, None]
    g = group[f]  # (m, 3) location of each corner
    acc = np.zeros((n_groups, 3))
    np.add.at(acc, g.ravel(), (w[:, :, None] * fn[:, None, :]).reshape(-1, 3))
    alen = np.linalg.norm(acc, axis=1)
    good = alen > 1e-12
    mean = np.where(good[:, None], acc / np.maximum(alen, 1e-300)[:, None], ref)
    # the smallest cosine between the mean and any face normal at the location
    cos = np.einsum("mkj,mkj->mk", mean[g], np.broadcast_to(fn[:, None, :], g.shape + (3,)))
    cos = np.where(valid[:, None], cos, 1.0)
    min_cos = np.ones(n_groups)
    np.minimum.at(min_cos, g.ravel(), cos.ravel())
    scale = 1.0 / np.maximum(min_cos, 1.0 / MAX_OFFSET_SCALE)
    out[split, :3] = mean[group[split]]
    out[split, 3] = scale[group[split]]
    return out
