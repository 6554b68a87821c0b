"""How unevenly a mesh's own UVs would size the fur.

The UV fur function has a fixed number of hairs per unit of UV area, so on
a face its hairs per unit *world* area is proportional to the face's UV area
over its world area. The fur's world-space frequency on the face is the
square root of that (hairs per unit length). :func:`uv_frequency_spread` is
the area-weighted coefficient of variation (standard deviation over mean)
of that frequency over the surface: 0 for UVs that are an isometry up to
scale, large for a texture atlas whose charts have different scales.
"""
from __future__ import annotations

import numpy as np

__all__ = ["face_uv_frequency", "uv_frequency_spread", "weighted_cv", "uv_charts", "chart_scales", "UV_SPREAD_LIMIT",
           "DESIGN_AREA", "CHART_SCALE_TOLERANCE"]

#: Above this spread ``fur_space='auto'`` does not use the mesh's UVs: between the
#: designed UVs of the built-in sphere and teapot and a texture atlas such as
#: Spot's (the measured values are in docs/measure_spacing.md).
UV_SPREAD_LIMIT = 0.4


def face_uv_frequency(positions, uvs, faces):
    """(world areas, frequencies) per face: ``sqrt(uv area / world area)``, 0 on degenerate faces."""
    p = np.asarray(positions, float)[np.asarray(faces)]
    t = np.asarray(uvs, float)[np.asarray(faces)]
    area = 0.5 * np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1)
    e1, e2 = t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]
    uv_area = 0.5 * np.abs(e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0])
    with np.errstate(divide="ignore", invalid="ignore"):
        freq = np.where(area > 0, np.sqrt(uv_area / np.where(area > 0, area, 1.0)), 0.0)
    return area, freq


def weighted_cv(values, weights) -> float:
    """Weighted coefficient of variation: sqrt(weighted variance) / weighted mean (0 if the mean is 0)."""
    w = np.asarray(weights, float)
    v = np.asarray(values, float)
    total = w.sum()
    if total <= 0:
        return 0.0
    mean = float((w * v).sum() / total)
    if mean <= 0:
        return 0.0
    var = float((w * (v - mean) ** 2).sum() / total)
    return float(np.sqrt(var) / mean)


def uv_frequency_spread(positions, uvs, faces) -> float:
    """Area-weighted CV of the UV fur's world-space frequency (see the module docstring);
    infinite when the UVs collapse to a point or a line (no hair has a size there)."""
    area, freq = face_uv_frequency(positions, uvs, faces)
    if not (area * freq).sum() > 0:
        return float("inf")
    return weighted_cv(freq, area)


def uv_charts(positions, uvs, faces):
    """(per-face chart index, chart count): faces are in one chart when they share a corner with the
    same location and the same UV (vertices split only for their normals do not cut a chart)."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    from .offsets import location_groups
    f = np.asarray(faces, np.int64)
    uv = np.asarray(uvs, float)
    tol = 1e-6 * max(float(np.ptp(uv, axis=0).max()) if len(uv) else 0.0, 1e-12)
    key = np.concatenate([location_groups(positions)[:, None], np.round(uv / tol).astype(np.int64)], axis=1)
    _, corner = np.unique(key, axis=0, return_inverse=True)
    corner = corner.reshape(-1)[f]                       # (m, 3) corner ids
    m, k = len(f), int(corner.max()) + 1 if len(f) else 0
    rows = np.repeat(np.arange(m), 3)
    graph = coo_matrix((np.ones(3 * m), (rows, m + corner.ravel())), shape=(m + k, m + k))
    count, labels = connected_components(graph, directed=False)
    face_labels = labels[:m]
    _, face_labels = np.unique(face_labels, return_inverse=True)
    return face_labels.reshape(-1), int(face_labels.max()) + 1 if m else 0


#: World area, in squared bounding radii, that one unit of UV area is designed to span: a sphere's
#: (s around, 2 pi radii; t pole to pole, pi radii). Both fur patterns size their hairs for it.
DESIGN_AREA = 2.0 * np.pi ** 2

#: UVs whose every chart is within this factor of the design's scale are left as they are: the
#: designed UVs of the built-in sphere (0.80) and teapot keep their tiling across the wrap of s.
CHART_SCALE_TOLERANCE = 1.28


def chart_scales(positions, uvs, faces, radius):
    """(per-vertex scale, per-chart scale): the factor on each chart's UVs that gives it the design's
    hairs per world area, ``sqrt(world area / (DESIGN_AREA uv area))`` with the world area in squared
    ``radius`` (1 for a chart without UV area); all 1 when every chart is within
    ``CHART_SCALE_TOLERANCE`` of the design."""
    f = np.asarray(faces, np.int64)
    labels, count = uv_charts(positions, uvs, faces)
    area, freq = face_uv_frequency(positions, uvs, faces)
    uv_area = area * freq ** 2
    world = np.bincount(labels, area, minlength=count) / float(radius) ** 2
    uva = np.bincount(labels, uv_area, minlength=count)
    with np.errstate(divide="ignore", invalid="ignore"):
        scale = np.where(uva > 0, np.sqrt(world / (DESIGN_AREA * np.where(uva > 0, uva, 1.0))), 1.0)
    scale = np.where(np.isfinite(scale) & (scale > 0), scale, 1.0)
    if np.all((scale <= CHART_SCALE_TOLERANCE) & (scale >= 1.0 / CHART_SCALE_TOLERANCE)):
        scale = np.ones_like(scale)
    per_vertex = np.ones(len(np.asarray(positions)))
    per_vertex[f.ravel()] = np.repeat(scale[labels], 3)     # a vertex lies in one chart
    return per_vertex, scale
