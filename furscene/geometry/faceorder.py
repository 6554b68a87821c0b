"""The order a mesh's triangles are drawn in: spatially compact runs, so a vertex is shaded once, not again.

A software rasteriser's vertex stage shades the indexed vertices of a draw in short runs of triangles, with a
small cache that each run starts empty (Mesa's llvmpipe: a few hundred indices a run); a vertex shared by
triangles of two runs is shaded in both. A mesh in the order it was written (ring after ring of a sphere)
re-shades each ring's vertices in the next run: the default sphere's 30 shells shaded 146,070 vertices for
64,290 (2.3x). Triangles sorted along a space-filling curve (the Morton order of their centroids) form compact
patches, whose runs share most of their vertices: 85,530 (docs/look.md, frame cost).

Pure numpy; the order is stable (ties keep the mesh's order) and the same every time for the same mesh.
"""
from __future__ import annotations

import numpy as np

__all__ = ["MORTON_BITS", "locality_order"]

MORTON_BITS = 10
"""Bits per axis of the centroids' Morton code (a 1024^3 grid over the mesh's bounds)."""


def locality_order(positions: np.ndarray, faces: np.ndarray, bits: int = MORTON_BITS) -> np.ndarray:
    """The permutation of ``faces`` (F, 3) that sorts the triangles by the Morton code of their centroids
    (``positions`` (V, 3)) on a ``bits``-per-axis grid over their bounds."""
    faces = np.asarray(faces)
    if len(faces) == 0:
        return np.zeros(0, np.int64)
    centroids = np.asarray(positions, np.float64)[faces].mean(axis=1)
    lo, hi = centroids.min(axis=0), centroids.max(axis=0)
    span = np.where(hi - lo > 0.0, hi - lo, 1.0)
    cells = np.clip((centroids - lo) / span * ((1 << bits) - 1), 0, (1 << bits) - 1).astype(np.uint64)
    code = np.zeros(len(faces), np.uint64)
    for b in range(bits):
        for axis in range(3):
            code |= ((cells[:, axis] >> np.uint64(b)) & np.uint64(1)) << np.uint64(3 * b + axis)
    return np.argsort(code, kind="stable")
