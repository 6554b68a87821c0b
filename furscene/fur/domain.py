"""The even fur domain: the solid (3-D) fur function, turned off the coordinate axes.

The solid function ``|sin(a x) + sin(a y) + sin(a z)| / 3`` has the same
frequency in every direction of space, so its hair size does not depend on
any texture atlas; but evaluated on the object's own axes, a face that looks
along an axis cuts its lattice straight and shows rows of hairs along the
other two axes. Evaluating it at ``R q`` with a fixed rotation ``R`` whose
rows (the lattice's wave vectors in object space) are each at least 47
degrees from every coordinate axis removes those rows. ``shaders/
fur_domain_pars.glsl`` holds the same matrix (a test compares them).

Also here: the empirical hair density used to measure how even a fur domain
is (``docs/measure_spacing.py``).
"""
from __future__ import annotations

import math

import numpy as np

__all__ = ["DOMAIN_ROTATION", "domain_point", "fur_value_even", "hairs_per_area_solid",
           "HAIRS_PER_CELL_UV"]

#: Rows: the solid lattice's wave directions in object space (a rotation, det +1).
#: Chosen by a seeded search for the largest smallest angle to the coordinate axes
#: (47.5 deg) with the rows' projections on the coordinate planes far from those planes' axes.
DOMAIN_ROTATION = np.array([
    [-0.6751054995, -0.3293164736, 0.6601387921],
    [0.6618702373, -0.6655929184, 0.3448388840],
    [0.3258225799, 0.6697288460, 0.6673102122],
])
DOMAIN_ROTATION.setflags(write=False)

#: Local maxima of the UV fur value ``|sin A + sin B| / 2`` per (2 pi)^2 cell of (A, B):
#: one at S = +2 and one at S = -2 (the other two critical points are saddles at 0).
HAIRS_PER_CELL_UV = 2


def domain_point(q):
    """The solid fur's evaluation point for object-space points q (..., 3): ``R q``."""
    return np.asarray(q, float) @ DOMAIN_ROTATION.T


def fur_value_even(q, f):
    """Even solid fur at object-space q (bounding radii): x in [0, 1] and d x / d q / a
    (the gradient turned back to object space), as the shaders compute it."""
    a = f / math.pi
    p = a * domain_point(q)
    S = np.sin(p).sum(axis=-1)
    sgn = np.where(S >= 0.0, 1.0, -1.0)[..., None]
    return np.abs(S) / 3.0, (sgn * np.cos(p) / 3.0) @ DOMAIN_ROTATION


def _local_maxima(x: np.ndarray, floor: float) -> int:
    """Strict local maxima of a 2-D grid over its 8 neighbours, above `floor`, borders excluded."""
    c = x[1:-1, 1:-1]
    is_max = c > floor
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            if dx or dy:
                is_max &= c > x[1 + dy:x.shape[0] - 1 + dy, 1 + dx:x.shape[1] - 1 + dx]
    return int(is_max.sum())


def hairs_per_area_solid(normal, rotation=DOMAIN_ROTATION, periods=24, samples_per_period=16,
                         floor=0.25, seed=0) -> float:
    """Hairs (local maxima of the fur value above `floor`) per unit area, in (2 pi / a)^2 units,
    of the solid fur with lattice `rotation` cut by a plane of unit `normal`.

    The plane passes through a seeded random point; it spans `periods` hair
    periods each way, sampled `samples_per_period` times per period.
    """
    n = np.asarray(normal, float)
    n = n / np.linalg.norm(n)
    helper = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = np.cross(n, helper)
    u /= np.linalg.norm(u)
    v = np.cross(n, u)
    k = periods * samples_per_period
    g = (np.arange(k) / samples_per_period) * 2.0 * math.pi  # phase units: period 2 pi
    origin = np.random.default_rng(seed).uniform(0.0, 2.0 * math.pi, 3)
    P = origin + g[:, None, None] * u + g[None, :, None] * v
    x = np.abs(np.sin(P @ np.asarray(rotation, float).T).sum(axis=-1)) / 3.0
    area = ((k - 2) / samples_per_period) ** 2  # in periods^2
    return _local_maxima(x, floor) / area
