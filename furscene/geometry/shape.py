"""What kind of shape a mesh is, where the fur's choices depend on it.

:func:`sphere_like`: the report's silhouette polygon (a camera-facing ring
at the bounding sphere's outline) fits only a mesh whose outline is that
circle from every side: convex and round.
"""
from __future__ import annotations

import numpy as np

__all__ = ["sphere_like", "ROUNDNESS_LIMIT"]

#: Largest ratio of the farthest to the nearest vertex from the bounding-box centre of a
#: sphere-like mesh (vertices and face centres): an icosphere of 80 faces is at 1.07, a cube at 1.57.
ROUNDNESS_LIMIT = 1.1


def sphere_like(positions, faces) -> bool:
    """True when the mesh is round (every vertex and face centre within ``ROUNDNESS_LIMIT`` of the same
    distance from the bounding-box centre: the face centres tell a cube's corners from a sphere's) and
    convex (every face looks away from that centre)."""
    p = np.asarray(positions, float)
    f = np.asarray(faces, np.int64)
    centre = 0.5 * (p.min(axis=0) + p.max(axis=0))
    tri = p[f]
    r = np.linalg.norm(np.concatenate([p[np.unique(f)], tri.mean(axis=1)]) - centre, axis=1)
    if not r.min() > 0.0 or r.max() / r.min() > ROUNDNESS_LIMIT:
        return False
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    out = np.einsum("ij,ij->i", n, tri.mean(axis=1) - centre)
    return bool((out >= 0.0).all())
