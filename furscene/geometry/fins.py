"""Fins: quads extruded from a mesh's edges, for the fur's silhouette.

Lengyel, Praun, Finkelstein and Hoppe ("Real-Time Fur over Arbitrary
Surfaces", I3D 2001) fix the shells' broken silhouette with "fins": one
quad per mesh edge, standing along the vertex normals from the skin to the
fur's tips, shown only near the silhouette and faded out as the edge turns
to face the camera. Here the fin is shaded with the side view of the same
fur function (the shells' hairs cut along the edge), and bent by the wind
like the shells (the fin's top vertices sit at h = 1 on the same strands).

Pure numpy: built once per mesh, from its edge adjacency. Open meshes
(boundary edges, one face) and non-manifold edges (three or more faces)
are handled: the edge normal is the normalised sum of its faces' normals.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .meshdata import MeshData
from .tangents import face_normals

__all__ = ["EdgeAdjacency", "edge_adjacency", "FinGeometry", "fin_geometry"]


@dataclass(frozen=True)
class EdgeAdjacency:
    """Unique undirected edges of a triangle mesh and their faces.

    Attributes
    ----------
    edges : (e, 2) int32
        Vertex indices, smaller first.
    face_count : (e,) int32
        Faces sharing each edge (1: boundary, 2: manifold, > 2: non-manifold).
    normal_sum : (e, 3) float64
        Sum of the unit normals of the edge's (non-degenerate) faces.
    """

    edges: np.ndarray
    face_count: np.ndarray
    normal_sum: np.ndarray


def edge_adjacency(positions: np.ndarray, faces: np.ndarray) -> EdgeAdjacency:
    """Edges of ``faces`` with their face counts and summed face normals.

    Vertices that share a position but not an index (UV seams) are merged
    by position first, so a seam does not count as a boundary.
    """
    positions = np.asarray(positions, float)
    faces = np.asarray(faces, np.int64)
    # weld by exact position so UV seams are interior edges; each vertex is
    # named by the smallest index at its position, so the edges' order (the
    # fins' draw order) and their representative corners depend on indices
    # only, not on where the mesh sits: a sorted-position id would change
    # with a translation, and blended fins drawn in another order differ
    _, lowest, weld = np.unique(positions, axis=0, return_index=True, return_inverse=True)
    weld = lowest[weld.ravel()]
    wf = weld[faces]
    corner_pairs = np.stack([wf[:, [0, 1]], wf[:, [1, 2]], wf[:, [2, 0]]], axis=1).reshape(-1, 2)
    orig_pairs = np.stack([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]], axis=1).reshape(-1, 2)
    key = np.sort(corner_pairs, axis=1)
    keep = key[:, 0] != key[:, 1]
    key, orig = key[keep], orig_pairs[keep]
    face_idx = np.repeat(np.arange(len(faces)), 3)[keep]
    uniq, first, inverse, counts = np.unique(key, axis=0, return_index=True, return_inverse=True,
                                             return_counts=True)
    inverse = inverse.ravel()
    fn, valid = face_normals(positions, faces.astype(np.int32))
    fn = np.where(valid[:, None], fn, 0.0)
    nsum = np.zeros((len(uniq), 3))
    np.add.at(nsum, inverse, fn[face_idx])
    # keep the original (unwelded) vertex indices of the first corner that
    # used each edge, so the fin carries that face's UVs and tangents
    edges = np.sort(orig[first], axis=1).astype(np.int32)
    return EdgeAdjacency(edges=edges, face_count=counts.astype(np.int32), normal_sum=nsum)


@dataclass(frozen=True)
class FinGeometry:
    """Vertex and index arrays of all fins of a mesh (four vertices per edge).

    Attributes
    ----------
    positions : (4e, 3) float64
        The edge's base vertices (repeated for the top: the shader lifts
        vertices with ``fin[0] = 1`` to the strand tip).  Kept in float64,
        like :attr:`MeshData.positions`, so that a mesh far from the origin
        loses nothing before the renderer subtracts its centre.
    normals : (4e, 3) float32
    tangents : (4e, 4) float32
    uvs : (4e, 2) float64
        float64 so that the renderer's shift of far-off uvs stays exact.
    fin : (4e, 4) float32
        ``(h, edge normal xyz)``: h is 0 at the skin and 1 at the tip.
    midpoint : (4e, 3) float64
        The edge's midpoint, the same for its four vertices, so that they
        agree on the fade (and a faded-out fin collapses whole); float64
        like ``positions``.
    faces : (2e, 3) uint32
    """

    positions: np.ndarray
    normals: np.ndarray
    tangents: np.ndarray
    uvs: np.ndarray
    fin: np.ndarray
    midpoint: np.ndarray
    faces: np.ndarray

    @property
    def n_edges(self) -> int:
        return len(self.faces) // 2


def fin_geometry(mesh: MeshData) -> FinGeometry:
    """One quad per edge of ``mesh``, from its edge adjacency."""
    adj = edge_adjacency(mesh.positions, mesh.faces)
    e = adj.edges
    n_e = adj.normal_sum
    length = np.linalg.norm(n_e, axis=1, keepdims=True)
    # an edge whose faces cancel (a fold) or are all degenerate: use the
    # mean of its two vertex normals
    fallback = mesh.normals[e[:, 0]] + mesh.normals[e[:, 1]]
    n_e = np.where(length > 1e-8, n_e / np.maximum(length, 1e-30), fallback)
    n_e /= np.maximum(np.linalg.norm(n_e, axis=1, keepdims=True), 1e-30)
    bad = ~np.isfinite(n_e).all(axis=1) | (np.linalg.norm(n_e, axis=1) < 0.5)
    n_e[bad] = mesh.normals[e[bad, 0]]

    # vertices: (a, h=0), (b, h=0), (b, h=1), (a, h=1)
    vid = np.stack([e[:, 0], e[:, 1], e[:, 1], e[:, 0]], axis=1).ravel()
    h = np.tile([0.0, 0.0, 1.0, 1.0], len(e))
    base = 4 * np.arange(len(e))[:, None]
    quads = np.concatenate([base + [0, 1, 2], base + [0, 2, 3]], axis=1).reshape(-1, 3)
    fin = np.concatenate([h[:, None], np.repeat(n_e, 4, axis=0)], axis=1)
    mid = np.repeat(0.5 * (mesh.positions[e[:, 0]] + mesh.positions[e[:, 1]]), 4, axis=0)
    f32, f64 = np.float32, np.float64
    # positions and uvs stay float64: float32 here, before the renderer
    # subtracts the centre (or shifts far uvs), would round a mesh 1e5 from
    # the origin to ~6e-3 units
    return FinGeometry(positions=mesh.positions[vid].astype(f64), normals=mesh.normals[vid].astype(f32),
                       tangents=mesh.tangents[vid].astype(f32), uvs=mesh.uvs[vid].astype(f64),
                       fin=fin.astype(f32), midpoint=mid.astype(f64), faces=quads.astype(np.uint32))
