"""The fur's mathematics in numpy: the same formulas as the shaders.

These mirror ``shaders/fur_function_pars.glsl`` and ``fur_common.glsl`` line
for line (the wind's bend is :mod:`furscene.fur.strand`, re-exported here),
so that tests can compare what the GPU drew with what the formulas say, and
so that a CPU reference can evaluate the same fur volume without the shell
renderer.
"""
from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from .constants import SMOOTHSTEP_HARD_EPS, THETA_MAX
from .strand import strand_offset

__all__ = ["safe_smoothstep", "fur_value_uv", "fur_value_solid", "fur_alpha", "layer_heights",
           "strand_offset", "THETA_MAX", "layer_alphas", "mean_alphas", "wind_world", "uniform_scale"]


def safe_smoothstep(e0, e1, x):
    """smoothstep with equal (or crossed) edges defined as ``step(e0, x)``."""
    e0, e1, x = np.broadcast_arrays(np.asarray(e0, float), np.asarray(e1, float), np.asarray(x, float))
    hard = (e1 - e0) <= SMOOTHSTEP_HARD_EPS * np.maximum(np.abs(e0), SMOOTHSTEP_HARD_EPS)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.clip((x - e0) / np.where(hard, 1.0, e1 - e0), 0.0, 1.0)
    return np.where(hard, (x >= e0).astype(float), t * t * (3.0 - 2.0 * t))


def fur_value_uv(s, t, f):
    """x = |sin(2 f s) + sin(f t)| / 2 in [0, 1], and its gradient / f.

    Returns
    -------
    x : array
    grad : (..., 2) array, d x / d(s, t) divided by f
    """
    a = 2.0 * f * np.asarray(s, float)
    b = f * np.asarray(t, float)
    S = np.sin(a) + np.sin(b)
    sgn = np.where(S >= 0.0, 1.0, -1.0)
    return 0.5 * np.abs(S), np.stack([sgn * np.cos(a), sgn * 0.5 * np.cos(b)], axis=-1)


def fur_value_solid(q, f):
    """Solid fur over object-space points q (in bounding radii): x in [0, 1] and d x / d q / a,
    on the lattice turned off the axes (:mod:`furscene.fur.domain`)."""
    from .domain import fur_value_even
    return fur_value_even(q, f)


def fur_alpha(x, h, softness=1.4):
    """Shell alpha at normalised height h: smoothstep(h, softness h, x); 1 at h = 0."""
    h = np.asarray(h, float)
    return safe_smoothstep(h, softness * h, x)


def layer_heights(layers: int) -> np.ndarray:
    """Normalised heights h_k = k / N of layers k = 0..N-1 (0 is the skin).

    The report puts layer k (1-based) at k/N and thresholds it with
    (k-1)/N; we use (k-1)/N for both, so the skin lies on the mesh and
    geometry and threshold agree. The two differ by one spacing, 1/N.
    """
    return np.arange(layers, dtype=float) / float(max(layers, 1))


# ------------------------------------------------------------ anti-aliasing
@lru_cache(maxsize=4)
def _value_distribution(space: str, bins: int = 4096) -> np.ndarray:
    """Probability of each bin of x in [0, 1] over one period of the hair pattern."""
    if space == "uv":
        a = (np.arange(1024) + 0.5) * (2.0 * math.pi / 1024)
        A, B = np.meshgrid(a, a, indexing="ij")
        x = 0.5 * np.abs(np.sin(A) + np.sin(B))
    elif space == "solid":
        a = (np.arange(96) + 0.5) * (2.0 * math.pi / 96)
        s = np.sin(a)
        x = np.abs(s[:, None, None] + s[None, :, None] + s[None, None, :]) / 3.0
    else:
        raise ValueError(f"space must be 'uv' or 'solid', got {space!r}")
    hist, _ = np.histogram(x.ravel(), bins=bins, range=(0.0, 1.0))
    return hist / hist.sum()


@lru_cache(maxsize=32)
def _layer_alphas(layers: int, softness: float, space: str) -> np.ndarray:
    p = _value_distribution(space)
    x = (np.arange(p.size) + 0.5) / p.size
    a = fur_alpha(x[None, :], layer_heights(layers)[:, None], softness)      # (N, bins)
    # the same hair spans every layer, so layers are not independent: the
    # expected weight with which layer k shows is E_x[a_k(x) prod_{j>k} (1 - a_j(x))]
    above = np.cumprod((1.0 - a)[::-1], axis=0)[::-1]                        # prod_{j>=k}
    trans_above = np.vstack([above[1:], np.ones((1, p.size))])               # prod_{j>k}
    weight = (a * trans_above) @ p                                            # (N,)
    # per-layer alphas whose inner-to-outer "over" blend shows layer k with
    # exactly that weight, for any layer colours: solve from the top down
    eff = np.zeros(layers)
    trans = 1.0
    for k in range(layers - 1, -1, -1):
        eff[k] = min(weight[k] / trans, 1.0) if trans > 1e-12 else 1.0
        trans *= 1.0 - eff[k]
    eff[0] = 1.0   # the skin stays opaque
    out = eff.astype(np.float32)
    out.setflags(write=False)
    return out


@lru_cache(maxsize=32)
def _mean_alphas(layers: int, softness: float, space: str) -> np.ndarray:
    p = _value_distribution(space)
    x = (np.arange(p.size) + 0.5) / p.size
    out = (fur_alpha(x[None, :], layer_heights(layers)[:, None], softness) @ p).astype(np.float32)
    out[0] = 1.0
    out.setflags(write=False)
    return out


def mean_alphas(layers: int, softness: float, space: str = "uv") -> np.ndarray:
    """Each layer's mean coverage over the hair pattern, (N,) float32.

    The averaged alphas when the layers see *unrelated* hairs, as they do
    where parallax shifts each layer by more than a hair period (oblique
    views of long fur); :func:`layer_alphas` is the other limit.
    """
    if isinstance(layers, bool) or int(layers) != layers or layers < 1:
        raise ValueError(f"layers must be an integer >= 1, got {layers!r}")
    return _mean_alphas(int(layers), float(softness), space)


def layer_alphas(layers: int, softness: float, space: str = "uv") -> np.ndarray:
    """Per-layer alphas of the fully averaged (sub-pixel) fur, (N,) float32.

    When hairs shrink far below a pixel, a pixel shows the average over the
    hair pattern of the whole stack's composite. Because one hair runs
    through all layers, that is not the composite of each layer's mean
    coverage; these alphas reproduce it exactly: blended from the skin out,
    layer k shows with weight E_x[a_k(x) prod_{j>k}(1 - a_j(x))], x
    distributed as the fur value over one period of the pattern. Computed
    once per (N, softness, fur space); the anti-aliased shader blends
    towards them.
    """
    if isinstance(layers, bool) or int(layers) != layers or layers < 1:
        raise ValueError(f"layers must be an integer >= 1, got {layers!r}")
    return _layer_alphas(int(layers), float(softness), space)


def uniform_scale(pose) -> float:
    """The uniform part of a pose's scale, |det(M3)|^(1/3): world length per object length."""
    return abs(float(np.linalg.det(np.asarray(pose, float)[:3, :3]))) ** (1.0 / 3.0)


def wind_world(params, pose, mesh, time: float):
    """The wind as the shaders get it, in world units, or None without wind.

    Parameters
    ----------
    params : FurParams
    pose : (4, 4) float
        The object's world pose.
    mesh : MeshData
    time : float
        Scene time in seconds; the gust phase is reduced mod 2 pi in float64,
        so huge times stay smooth.
    """
    if not params.wind:
        return None
    pose = np.asarray(pose, float)
    scale = uniform_scale(pose)
    d = np.asarray(params.wind_direction, float)
    norm = float(np.linalg.norm(d))
    return {
        "direction": d / norm if norm > 0 else np.zeros(3),
        "strength": params.wind_strength if norm > 0 else 0.0,
        "phase": math.fmod(2.0 * math.pi * params.wind_speed * float(time), 2.0 * math.pi),
        "wavenumber": params.wind_wavenumber,
        "center": (pose @ np.append(mesh.center, 1.0))[:3],
        "radius": mesh.radius * scale,
    }
