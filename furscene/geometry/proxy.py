"""Coarser index buffers of a dense mesh for its fur shells (a level of detail by vertex clustering).

The shells of a mesh whose triangles are far below a pixel do not need every triangle: each shell
is drawn again for every layer, so a software GL spends layers x faces on the vertex stage. A
*proxy level* is a list of triangles over the mesh's OWN vertices: every vertex is mapped to one
representative vertex of its cluster and the triangles are re-indexed (those collapsed to a line or
a point dropped). Because the representatives are existing vertices, the proxy carries their
normals, UVs, tangents, shell offsets, colours and skin weights exactly (the same vertex buffer),
and the skin is still drawn from the full mesh.

It stays closed: a cluster is a grid cell intersected with one connected piece of the vertex graph
(a UV chart, a smoothing group, a part) and one of six normal directions (so the two sides of a
thin part never merge), and every vertex at a place shared by several vertices
(a hard edge or UV seam) or on an open border keeps itself. The mapping is then a function of the
place, so two triangles that shared an edge share its image; seams and borders keep their full
resolution, and no triangle mixes two charts' UVs.

Each level records its cell size and a depth error: the largest distance of a mesh vertex from
the plane through its representative across its cluster's mean normal (how far the coarse surface
leaves the fine one, estimated at the vertices). The renderer picks the coarsest level whose cell and error are small on screen
(``furscene.render.passes``).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import List

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from .offsets import location_groups

__all__ = ["ProxyLevel", "choose_level", "cluster_map", "proxy_levels", "CELL_PX", "ERROR_PX", "MIN_FACES", "KEEP_FRACTION"]

MIN_FACES = 20_000
"""Meshes with fewer faces get no proxy levels (their shells are cheap enough)."""

KEEP_FRACTION = 0.5
"""A level is kept only when it has at most this fraction of the faces of the next finer one."""


@dataclass(frozen=True)
class ProxyLevel:
    cell: float          # grid cell edge, object units
    faces: np.ndarray    # (m, 3) int64 indices into the mesh's own vertices
    depth_error: float   # object units: max |(p_v - p_rep) . n_cluster| over the vertices (n_cluster: the
                         # cluster's mean normal)


def _pinned(n: int, faces: np.ndarray, groups: np.ndarray) -> np.ndarray:
    """Vertices that must keep themselves: on an open border (an edge of one face) or at a place
    shared with other vertices (hard edge, UV seam)."""
    counts = np.bincount(groups, minlength=int(groups.max()) + 1 if n else 0)
    pinned = counts[groups] > 1
    a = np.concatenate([faces[:, 0], faces[:, 1], faces[:, 2]])
    b = np.concatenate([faces[:, 1], faces[:, 2], faces[:, 0]])
    key = np.minimum(a, b) * n + np.maximum(a, b)        # an undirected edge as one int64 (n < 3e9)
    uniq, times = np.unique(key, return_counts=True)
    border = uniq[times == 1]
    pinned[border // n] = True
    pinned[border % n] = True
    return pinned


def _components(n: int, faces: np.ndarray) -> np.ndarray:
    rows = np.concatenate([faces[:, 0], faces[:, 1], faces[:, 2]])
    cols = np.concatenate([faces[:, 1], faces[:, 2], faces[:, 0]])
    graph = coo_matrix((np.ones(len(rows), np.int8), (rows, cols)), shape=(n, n))
    return connected_components(graph, directed=False)[1]


def normal_class(normals: np.ndarray) -> np.ndarray:
    """(n,) int in 0..5: the axis and sign the normal points along most (the two sides of a thin
    sheet, or of an ear, fall in different classes and never share a cluster)."""
    nrm = np.asarray(normals, np.float64)
    axis = np.argmax(np.abs(nrm), axis=1)
    return 2 * axis + (nrm[np.arange(len(nrm)), axis] < 0)


def cluster_map(positions: np.ndarray, cell: float, component: np.ndarray, pinned: np.ndarray) -> np.ndarray:
    """(n,) int64: each vertex's representative at grid cell ``cell``: the vertex of its (cell,
    component) cluster nearest the cluster's mean; a pinned vertex is its own. ``component``: any
    (n,) int labels clusters must not mix (pieces of the vertex graph, normal classes)."""
    p = np.asarray(positions, np.float64)
    n = len(p)
    k = np.floor((p - p.min(axis=0)) / cell).astype(np.int64)
    dims = k.max(axis=0) + 1
    key = ((component.astype(np.int64) * dims[0] + k[:, 0]) * dims[1] + k[:, 1]) * dims[2] + k[:, 2]
    key = np.where(pinned, -1 - np.arange(n, dtype=np.int64), key)   # a pinned vertex: a cluster alone
    _, cluster = np.unique(key, return_inverse=True)
    cluster = cluster.reshape(-1)
    m = int(cluster.max()) + 1
    count = np.bincount(cluster, minlength=m)
    mean = np.stack([np.bincount(cluster, p[:, j], minlength=m) for j in range(3)], axis=1) / count[:, None]
    dist = np.einsum("ij,ij->i", p - mean[cluster], p - mean[cluster])
    order = np.lexsort((dist, cluster))                  # by cluster, nearest first
    first = np.ones(n, bool)
    first[1:] = cluster[order[1:]] != cluster[order[:-1]]
    rep_of_cluster = np.empty(m, np.int64)
    rep_of_cluster[cluster[order[first]]] = order[first]
    return rep_of_cluster[cluster]


def remap_faces(faces: np.ndarray, rep: np.ndarray) -> np.ndarray:
    """The faces re-indexed by ``rep``, without those collapsed (two corners alike) or repeated."""
    f = rep[faces]
    keep = (f[:, 0] != f[:, 1]) & (f[:, 1] != f[:, 2]) & (f[:, 2] != f[:, 0])
    f = f[keep]
    if not len(f):
        return f.reshape(0, 3)
    n = int(f.max()) + 1
    if n >= 2_000_000:
        return f           # the key below would overflow int64; repeats only cost a little
    # the same triangle with the same winding, whichever corner comes first: drawn once
    shift = np.argmin(f, axis=1)
    rows = np.arange(len(f))
    key = (f[rows, shift] * n + f[rows, (shift + 1) % 3]) * n + f[rows, (shift + 2) % 3]
    _, first = np.unique(key, return_index=True)
    return f[np.sort(first)]


def proxy_levels(positions: np.ndarray, normals: np.ndarray, faces: np.ndarray,
                 min_faces: int = MIN_FACES) -> List[ProxyLevel]:
    """The mesh's proxy levels, coarsest first (none for a mesh under ``min_faces`` faces): cells
    halving from an eighth of the mesh's extent while each level keeps at most
    :data:`KEEP_FRACTION` of the next finer one's faces."""
    p = np.asarray(positions, np.float64)
    nrm = np.asarray(normals, np.float64)
    f = np.asarray(faces, np.int64).reshape(-1, 3)
    if len(f) < min_faces or not len(p) or not np.isfinite(p).all():
        return []
    n = len(p)
    pinned = _pinned(n, f, location_groups(p))
    component = _components(n, f) * 6 + normal_class(nrm)
    extent = float(np.ptp(p, axis=0).max())
    if not extent > 0.0:
        return []
    levels = []
    cell = extent / 8.0
    while True:
        rep = cluster_map(p, cell, component, pinned)
        ff = remap_faces(f, rep)
        # the cluster's mean normal: a scanned mesh's noisy vertex normals would overstate the error
        mean_n = np.stack([np.bincount(rep, nrm[:, j], minlength=n) for j in range(3)], axis=1)
        mean_n /= np.maximum(np.linalg.norm(mean_n, axis=1), 1e-300)[:, None]
        err = np.abs(np.einsum("ij,ij->i", p - p[rep], mean_n[rep]))
        levels.append(ProxyLevel(float(cell), ff, float(err.max()) if len(err) else 0.0))
        cell *= 0.5
        if len(ff) > KEEP_FRACTION * len(f):
            break          # finer levels would not halve the work again
    # coarsest first; each kept level has at most KEEP_FRACTION of the next finer's (or the mesh's) faces
    kept, finer = [], len(f)
    for level in reversed(levels):
        if len(level.faces) <= KEEP_FRACTION * finer:
            kept.append(level)
            finer = len(level.faces)
    return kept[::-1]


CELL_PX = 16.0
"""Largest proxy cell on screen, pixels: about the triangles of a 5,120-face sphere at the same
coverage. FLIP against the full shells (docs/measure_proxy.py, docs/scale.md): 0.029 on the
327,680-face sphere at 320x240, under the default fur's own 30-against-256-layer error (0.040)."""

ERROR_PX = 0.25
"""Largest proxy depth error on screen, pixels."""

SHELL_GAP_SHARE = 1.0
"""Largest proxy depth error against the first shell's height above the skin: the first shell, drawn
from the proxy, may at most touch the full-resolution skin where the proxy lies furthest inside it
(the depth error is measured at the vertices against the representatives' tangent planes, which
overestimates a smooth surface's chord error: a sphere's by about 3x)."""


def choose_level(levels, px_per_unit: float, first_shell: float):
    """Index of the coarsest level whose cell is at most :data:`CELL_PX` and whose depth error is at
    most :data:`ERROR_PX` on screen (``px_per_unit``: pixels per object unit at the object's nearest
    point) and at most :data:`SHELL_GAP_SHARE` of ``first_shell`` (object units); None: the full mesh."""
    if not (px_per_unit > 0.0 and np.isfinite(px_per_unit)):
        return None
    for i, level in enumerate(levels):
        if (level.cell * px_per_unit <= CELL_PX and level.depth_error * px_per_unit <= ERROR_PX
                and level.depth_error <= SHELL_GAP_SHARE * first_shell):
            return i
    return None
