"""Where a furry mesh lands on screen in the default camera, without rendering: radius, covered pixels.

The quality curves and the cost model (:mod:`furscene.eval.timemodel`)
scale with these; :func:`geometry_id` recognises a calibrated mesh.
"""
from __future__ import annotations

import math
from typing import Optional

import numpy as np

from ..fur.params import FurParams
from ..fur.sizes import check_size as _check_size
from ..geometry.meshdata import MeshData

__all__ = ["projected_radius_px", "covered_pixels", "is_sphere", "geometry_id"]


def _fur_length(length: Optional[float]) -> float:
    return FurParams().length if length is None else float(length)


def projected_radius_px(mesh: MeshData, width: int, height: int, length: Optional[float] = None) -> float:
    """Radius in pixels of the fur's bounding sphere as the default camera frames it.

    :func:`furscene.render.scene.frame_camera` fits the bounding sphere of radius
    ``r (1 + length)`` into the smaller field of view, so this depends only
    on the image size (and the field of view), not on the mesh.
    """
    from ..render.scene import frame_camera

    _check_size(width, height)
    R = mesh.radius * (1.0 + _fur_length(length))
    camera, pose = frame_camera(mesh.center, R, width, height)
    dist = float(np.linalg.norm(pose[:3, 3] - mesh.center))
    half = math.asin(min(R / dist, 1.0))
    return float(math.tan(half) / math.tan(camera.yfov / 2.0) * height / 2.0)


def covered_pixels(mesh: MeshData, width: int, height: int, length: Optional[float] = None,
                   samples: int = 60000, seed: int = 0) -> float:
    """Estimated pixels covered by the furry mesh in the default camera, without rendering.

    The outer shell (the mesh pushed out by the fur length) is sampled
    uniformly by area, projected, and binned into a grid of cells of about
    ``max(width, height) / 160`` pixels; the marked cells are closed and
    their holes filled. Deterministic for a given ``seed``.

    Returns
    -------
    float
        Pixels, at most ``width * height``.
    """
    from scipy.ndimage import binary_closing, binary_fill_holes

    from ..render.scene import frame_camera

    _check_size(width, height)
    L = _fur_length(length) * mesh.radius
    P = mesh.positions + L * mesh.normals
    tri = P[mesh.faces]
    area = 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
    total = float(area.sum())
    if not total > 0.0:
        return 0.0
    rng = np.random.default_rng(seed)
    pick = rng.choice(len(tri), size=int(samples), p=area / total)
    u, v = rng.random((2, int(samples)))
    flip = u + v > 1.0
    u, v = np.where(flip, 1.0 - u, u), np.where(flip, 1.0 - v, v)
    t = tri[pick]
    pts = t[:, 0] + u[:, None] * (t[:, 1] - t[:, 0]) + v[:, None] * (t[:, 2] - t[:, 0])
    camera, pose = frame_camera(mesh.center, mesh.radius * (1.0 + _fur_length(length)), width, height)
    clip = np.c_[pts, np.ones(len(pts))] @ np.linalg.inv(pose).T @ np.asarray(
        camera.get_projection_matrix(width, height)).T
    ok = clip[:, 3] > 1e-12
    ndc = clip[ok, :2] / clip[ok, 3:4]
    x = (ndc[:, 0] + 1.0) * 0.5 * width
    y = (1.0 - ndc[:, 1]) * 0.5 * height
    cell = max(1.0, max(width, height) / 160.0)
    gw, gh = math.ceil(width / cell), math.ceil(height / cell)
    inside = (x >= 0) & (x < width) & (y >= 0) & (y < height)
    grid = np.zeros((gh, gw), bool)
    grid[(y[inside] / cell).astype(int), (x[inside] / cell).astype(int)] = True
    grid = binary_fill_holes(binary_closing(grid, iterations=2, border_value=0))
    return float(min(grid.sum() * cell * cell, width * height))


def is_sphere(mesh: MeshData, tol: float = 1e-3) -> bool:
    """Whether the mesh is a tessellated sphere (the report's polygon fits its outline).

    Every vertex lies at the bounding radius from the centre (within
    ``tol``), and every face's centroid within 10 % of it: a cube's corners
    pass the first test, not the second.
    """
    d = np.linalg.norm(mesh.positions - mesh.center, axis=1)
    if np.max(np.abs(d - mesh.radius)) > tol * mesh.radius:
        return False
    c = np.linalg.norm(mesh.positions[mesh.faces].mean(axis=1) - mesh.center, axis=1)
    return bool(np.min(c) >= 0.9 * mesh.radius)


def geometry_id(mesh: MeshData) -> str:
    """Hash of the positions (to 1e-5 of the radius) and faces: which calibrated mesh this is.

    Unlike :meth:`MeshData.fingerprint` it ignores normals, tangents and
    texture coordinates, so a change in how those are computed keeps the
    calibration's mesh factors matched.
    """
    import hashlib

    q = np.round((mesh.positions - mesh.center) / (mesh.radius * 1e-5)).astype(np.int64)
    h = hashlib.sha1(q.tobytes())
    h.update(np.asarray(mesh.faces, np.int64).tobytes())
    return h.hexdigest()[:16]
