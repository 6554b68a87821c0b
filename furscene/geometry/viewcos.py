"""How squarely a camera sees a mesh: the visible surface's mean |n . v|, from a few area samples.

Shell fur shows its layers as slices where the surface is seen at a grazing angle (the view ray
crosses each slab over a long way); the renderer draws more layers there. What it needs per object
and frame is one number: the mean, over the pixels the object covers, of the cosine between the
surface normal and the direction to the eye. A sphere seen from afar gives 2/3 (a ring at cosine c
covers a share 2c dc of its disc), a face seen at 15 degrees above it sin 15 = 0.26.

:func:`surface_samples` draws, once per mesh, ``SAMPLES`` points spread over its area (each with its
face's normal), so a big face seen from close counts where it is, not at its centroid;
:func:`visible_mean_cos` weighs each sample seen (facing the eye, inside the view frustum) by the
solid angle its area covers, ``cos / d^2``, which is its share of the pixels. Occlusion is not
tested (a concave mesh's hidden front faces count). Pure numpy, :data:`SAMPLES` samples: a few tenths
of a millisecond an object on a software GL's CPU, spent only when it or the camera moved.
"""
from __future__ import annotations

from typing import NamedTuple, Optional, Tuple

import numpy as np

__all__ = ["SAMPLES", "ViewSamples", "surface_samples", "view_samples", "visible_mean_cos"]

SAMPLES = 1024
"""Area samples a mesh gets (deterministic: the same mesh gives the same samples). A close-up sees a
share of them; with 512 the count of a view sweeping steadily towards grazing went back and forth by
a layer or two as samples entered and left the frustum, with 1024 (and the renderer's hysteresis,
:attr:`furscene.render.objects.LodLayers.HOLD`) it moves one way."""


def surface_samples(positions: np.ndarray, faces: np.ndarray, count: int = SAMPLES,
                    seed: int = 0) -> Tuple[np.ndarray, np.ndarray]:
    """``(points, normals)``, each (count, 3): points uniform over the mesh's area (stratified over
    the faces' cumulative area, so every face of a share above 1/count gets its samples) and their
    faces' unit normals (counter-clockwise front). A mesh without area gives empty arrays."""
    p = np.asarray(positions, dtype=np.float64)
    f = np.asarray(faces, dtype=np.int64)
    a, b, c = p[f[:, 0]], p[f[:, 1]], p[f[:, 2]]
    cross = np.cross(b - a, c - a)
    area = 0.5 * np.linalg.norm(cross, axis=1)
    total = float(area.sum())
    if not np.isfinite(total) or total <= 0.0 or count < 1:
        return np.zeros((0, 3)), np.zeros((0, 3))
    rng = np.random.default_rng(seed)
    u = (np.arange(count) + rng.random(count)) / count            # stratified over the area
    idx = np.minimum(np.searchsorted(np.cumsum(area) / total, u, side="right"), len(f) - 1)
    r1, r2 = np.sqrt(rng.random(count)), rng.random(count)         # uniform in the triangle
    points = ((1.0 - r1)[:, None] * a[idx] + (r1 * (1.0 - r2))[:, None] * b[idx]
              + (r1 * r2)[:, None] * c[idx])
    n = cross[idx] / np.maximum(2.0 * area[idx], 1e-300)[:, None]
    return points, n


class ViewSamples(NamedTuple):
    """A mesh's area samples with what every view's test reuses."""

    points: np.ndarray      # (n, 3) object space
    normals: np.ndarray     # (n, 3) unit
    n_dot_p: np.ndarray     # (n,) normal . point
    p_dot_p: np.ndarray     # (n,) |point|^2


def view_samples(positions: np.ndarray, faces: np.ndarray, count: int = SAMPLES) -> ViewSamples:
    """:func:`surface_samples` of a mesh, ready for :func:`visible_mean_cos`."""
    p, n = surface_samples(positions, faces, count)
    return ViewSamples(p, n, np.einsum("ij,ij->i", n, p), np.einsum("ij,ij->i", p, p))


def visible_mean_cos(samples: "ViewSamples", pose: np.ndarray, view: np.ndarray,
                     planes: Optional[np.ndarray] = None, orthographic: bool = False) -> Optional[float]:
    """The mean |n . v| over the pixels ``samples`` (:func:`view_samples`, object space) cover, seen
    through ``view`` (world to camera, 4 x 4) with the object at ``pose`` (object to world): each
    sample that faces the eye and lies inside ``planes`` (the frustum's (6, 4) camera-space planes,
    :func:`furscene.render.frame.frustum_planes`; None: no frustum test) weighs by ``cos / d^2``;
    ``orthographic``: the view rays are all the camera's -z, and a sample weighs by ``cos`` (its
    projected area).

    Worked out in object space (the eye and the planes brought there: one small matrix product for
    all samples); cosines and distances are those of a rigid or uniformly scaled pose (a non-uniform
    scale is taken as its object-space view). None where no sample is seen or the pose is singular
    (the caller keeps its layer count)."""
    if len(samples.points) == 0:
        return None
    M = np.asarray(view, dtype=np.float64) @ np.asarray(pose, dtype=np.float64)   # object -> camera
    try:
        # the eye in object space (orthographic: the direction towards the camera, a vector)
        eye = np.linalg.solve(M, _BACK if orthographic else _ORIGIN)[:3]
    except np.linalg.LinAlgError:
        return None
    if orthographic:
        eye /= max(float(np.linalg.norm(eye)), 1e-300)
    if planes is None:
        cols = eye[:, None]
    else:
        obj_planes = np.asarray(planes, dtype=np.float64) @ M     # (6, 4) planes in object space
        cols = np.hstack([eye[:, None], obj_planes[:, :3].T])
    q = samples.points @ cols                                     # (n, 1 or 7): p . eye, plane dots
    if orthographic:
        c = samples.normals @ eye                                 # n . v, v the same for all
        seen = c > 0.0
        if planes is not None:
            seen &= np.all(q[:, 1:] >= -obj_planes[:, 3], axis=1)
        if not seen.any():
            return None
        c = c[seen]
        m = float(np.dot(c, c) / np.sum(c))                       # weight cos: sum(cos^2) / sum(cos)
        return m if np.isfinite(m) else None
    c = samples.normals @ eye - samples.n_dot_p                   # n . (eye - p)
    d2 = float(eye @ eye) - 2.0 * q[:, 0] + samples.p_dot_p      # |eye - p|^2
    seen = (c > 0.0) & (d2 > 0.0)
    if planes is not None:
        seen &= np.all(q[:, 1:] >= -obj_planes[:, 3], axis=1)
    if not seen.any():
        return None
    c, d2 = c[seen], d2[seen]
    # weight cos / d^2 with cos = c / d: sum(w cos) / sum(w) = sum(c^2 / d^4) / sum(c / d^3)
    m = float(np.sum(c * c / (d2 * d2)) / np.sum(c / (d2 * np.sqrt(d2))))
    return m if np.isfinite(m) else None


_ORIGIN = np.array([0.0, 0.0, 0.0, 1.0])
_BACK = np.array([0.0, 0.0, 1.0, 0.0])
