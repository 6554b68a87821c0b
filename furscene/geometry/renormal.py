"""Vertex normals of one mesh's faces recomputed for new positions, fast enough per frame.

:func:`furscene.geometry.tangents.vertex_normals` is the robust reference (its fallbacks
for degenerate neighbourhoods walk the mesh); :class:`Renormal` gives the same angle-weighted
normals in a few sparse products, with the corner-to-vertex matrix built once per mesh,
and hands a frame whose sums vanish somewhere to the reference.
"""
from __future__ import annotations

import numpy as np
from scipy import sparse

from .tangents import vertex_normals

__all__ = ["Renormal"]


class Renormal:
    """Angle-weighted unit vertex normals of ``faces`` (m, 3) over n vertices, for any positions."""

    def __init__(self, faces: np.ndarray, n_vertices: int):
        self.faces = np.asarray(faces, np.int64)
        m = len(self.faces)
        self.n = int(n_vertices)
        # vertex x face, one entry per corner: its data (the corner's weight) is set per call, in
        # the matrix's own order (``_order``: which corner each stored entry is)
        rows = self.faces.ravel()
        cols = np.repeat(np.arange(m), 3)
        order = sparse.csr_matrix((np.arange(3 * m, dtype=np.float64) + 1.0, (rows, cols)), shape=(self.n, m))
        if order.nnz != 3 * m:      # a face naming one vertex twice: entries merged, no fixed order
            self._weights = None
        else:
            self._order = order.data.astype(np.int64) - 1
            self._weights = order.copy()

    def __call__(self, positions: np.ndarray) -> np.ndarray:
        p = np.asarray(positions, np.float64)
        f = self.faces
        if self._weights is None:
            return vertex_normals(p, f)
        a, b, c = p[f[:, 0]], p[f[:, 1]], p[f[:, 2]]
        ab, ac, bc = b - a, c - a, c - b
        cross = np.empty_like(ab)
        cross[:, 0] = ab[:, 1] * ac[:, 2] - ab[:, 2] * ac[:, 1]
        cross[:, 1] = ab[:, 2] * ac[:, 0] - ab[:, 0] * ac[:, 2]
        cross[:, 2] = ab[:, 0] * ac[:, 1] - ab[:, 1] * ac[:, 0]
        clen = np.sqrt(np.einsum("ij,ij->i", cross, cross))
        good = clen > 0
        inv = np.divide(1.0, clen, out=np.zeros_like(clen), where=good)
        # the corner angle at each vertex: atan2(|e1 x e2|, e1 . e2), |e1 x e2| = clen at every corner
        dots = np.stack([np.einsum("ij,ij->i", ab, ac), -np.einsum("ij,ij->i", ab, bc),
                         np.einsum("ij,ij->i", ac, bc)], axis=1)
        w = np.arctan2(clen[:, None], dots)
        w[~good] = 0.0
        M = self._weights
        M.data = (w * inv[:, None]).ravel()[self._order]
        acc = M @ cross                                  # sum over faces of angle x unit normal
        length = np.sqrt(np.einsum("ij,ij->i", acc, acc))
        M.data = w.ravel()[self._order]
        wsum = M @ np.ones(len(f))
        if not np.all(length > 1e-9 * np.maximum(wsum, 1e-300)):
            return vertex_normals(p, f)   # a vertex without a usable sum: the reference's fallbacks
        return acc / length[:, None]
