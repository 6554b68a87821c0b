"""How thick the mesh is at each vertex: the radius of the largest ball inside it that touches the
vertex (the medial ball), by the shrinking-ball method (Ma, Bae, Choi, Rusinkiewicz, "3D medial axis
point approximation using nearest neighbors and the normal field", 2012).

From each vertex ``v`` with unit normal ``n`` a ball ``c = v - r n`` of radius ``r`` is shrunk until
no sample of the opposite wall lies inside it: the sample ``p`` nearest its centre fixes
``r = |p - v|^2 / (2 (v - p) . n)``, the ball through ``v`` and ``p`` tangent at ``v``; a few
nearest-neighbour queries converge. Only samples that do not face the way ``n`` does
(``n_p . n < 1/2``: the other side of the part, or its lateral walls) count, so a coarse
tessellation's creases (a low-poly body's neighbours a facet away) do not shrink the ball to an edge
length: per vertex the k-d tree of the samples whose normals are far from the coordinate axis
nearest ``n`` is searched. On a sphere of radius R it
gives R, on a rod of radius a, a; with nothing opposite (an open surface) ``start`` stays. Pure
numpy and scipy.
"""
from __future__ import annotations

import numpy as np

__all__ = ["local_radius"]

_ITERATIONS = 24
_NEIGHBOURS = 4
_AXES = np.concatenate([np.eye(3), -np.eye(3)])
# a sample whose normal is within 60 degrees of the vertex's is on the same side (a facet or a crease
# away); lateral walls (90 degrees: a rod's sides, seen from its end) and the opposite wall count
_SAME_SIDE = 0.5
# the tree of an axis holds the samples whose normals are not within 75.5 degrees of it: every sample
# that can count for a vertex whose normal is within 54.7 degrees of that axis, most of those that cannot
_TREE_SIDE = 0.25


def _shrink(tree, samples, normals, p, n, start):
    """The shrinking ball of every (p, n) against the samples in ``tree`` facing away from n."""
    r = np.full(len(p), start)
    eps = 1e-9 * max(start, 1e-300)
    active = np.ones(len(p), bool)
    k = min(_NEIGHBOURS, len(samples))
    for _ in range(_ITERATIONS):
        idx = np.nonzero(active)[0]
        if not len(idx):
            break
        c = p[idx] - r[idx, None] * n[idx]
        # only a sample inside the ball matters: the bound prunes the search
        dist, j = tree.query(c, k=k, distance_upper_bound=float(r[idx].max()))
        dist, j = dist.reshape(len(idx), k), j.reshape(len(idx), k)
        hit = j < len(samples)
        jj = np.where(hit, j, 0)
        q = samples[jj]                                           # (m, k, 3)
        facing = np.einsum("mkj,mj->mk", normals[jj], n[idx]) < _SAME_SIDE
        inside = hit & facing & (dist < r[idx, None] - eps)
        depth = np.einsum("mkj,mj->mk", p[idx, None, :] - q, n[idx])
        with np.errstate(divide="ignore", invalid="ignore"):
            new = np.einsum("mkj,mkj->mk", q - p[idx, None, :], q - p[idx, None, :]) / (2.0 * depth)
        ok = inside & (depth > 0) & np.isfinite(new) & (new < r[idx, None])
        best = np.where(ok, new, np.inf).min(axis=1)
        shrink = np.isfinite(best)
        r[idx[shrink]] = np.maximum(best[shrink], eps)
        active[idx[~shrink]] = False
    return r


def local_radius(positions, normals, faces, start=None) -> np.ndarray:
    """(n,) radius of each vertex's medial ball, at most ``start`` (default: the largest distance of a
    vertex from the bounding-box centre); vertices sharing a location get the smallest of theirs."""
    from scipy.spatial import cKDTree

    from .offsets import location_groups
    p = np.asarray(positions, float)
    n = np.asarray(normals, float)
    if start is None:
        start = float(np.linalg.norm(p - 0.5 * (p.min(axis=0) + p.max(axis=0)), axis=1).max())
    r = np.full(len(p), float(start))
    axis = np.argmax(n @ _AXES.T, axis=1)            # the coordinate axis nearest each normal
    for a in range(len(_AXES)):
        mine = axis == a
        opposite = (n @ _AXES[a]) < _TREE_SIDE       # samples not facing along that axis
        if not mine.any() or not opposite.any():
            continue
        tree = cKDTree(p[opposite])
        r[mine] = _shrink(tree, p[opposite], n[opposite], p[mine], n[mine], float(start))
    group = location_groups(p)
    low = np.full(group.max() + 1, np.inf)
    np.minimum.at(low, group, r)
    return low[group]
