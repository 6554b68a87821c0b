"""Hair scale from the asset: thin parts get hair no longer than they are thick.

One fur length (a fraction of the bounding radius) suits the body of an
asset, not its legs, ears or a sofa's feet. With ``FurParams.local_scale``
each vertex's hair is at most ``HAIR_SCALE_RADII`` times the mesh's local
radius there, the radius of its medial ball
(:func:`furscene.geometry.thickness.local_radius`, computed once per mesh
and fur length, its search bounded by the fur length): the scale ``min(1, HAIR_SCALE_RADII r / L)`` multiplies the length
map's fraction (the maps still multiply it) and reaches the shaders through
the same per-vertex attribute. A mesh that is everywhere thicker than the
fur is long (the sphere) gets no attribute and no define: it costs nothing.

The strands' spacing follows the same scale (:func:`spacing_follows_scale`,
the define FUR_HAIR_SPACING): a thin part gets hair as much finer as it is
shorter, the lattice at one of two whole octaves of its cells per sample,
the finer with the probability of the scale's fraction past the coarser
(:func:`spacing_octaves`, :func:`spacing_multiple`, the shaders'
``fur_spacing_octaves`` and ``fur_spacing_multiple``: a dither per pixel and
layer, so one strand search a sample), down to ``SPACING_MAX_OCTAVES`` octaves.
"""
from __future__ import annotations

import numpy as np

__all__ = ["HAIR_SCALE_RADII", "hair_scale", "uses_hair_scale", "spacing_follows_scale", "spacing_octaves",
           "spacing_multiple"]

#: The longest hair, in local radii: a leg of radius r gets hair no longer than r.
HAIR_SCALE_RADII = 1.0


def hair_scale(params, mesh) -> np.ndarray:
    """(n,) factor in (0, 1] on the fur length at each vertex (all 1 with ``local_scale`` off)."""
    n = mesh.n_vertices
    length = params.length * mesh.radius
    if not params.local_scale or length <= 0.0:
        return np.ones(n)
    return _memo(mesh, length)[0]


def _memo(mesh, length: float):
    """(scale, some vertex below 1) for ``mesh`` at fur ``length`` (object units), computed once."""
    memo = mesh.__dict__.setdefault("_hair_scale", {})   # frozen MeshData: a memo per fur length
    out = memo.get(length)
    if out is None:
        from ..geometry.thickness import local_radius
        # balls up to the fur length decide: a larger one leaves the hair as it is
        r = local_radius(mesh.positions, mesh.normals, mesh.faces, start=length / HAIR_SCALE_RADII)
        scale = np.minimum(1.0, HAIR_SCALE_RADII * r / length)
        scale.setflags(write=False)
        out = memo[length] = (scale, bool(scale.min() < 1.0))
    return out


def uses_hair_scale(params, mesh) -> bool:
    """Some vertex of ``mesh`` gets shorter hair than ``params.length`` (False for ``mesh=None``)."""
    if mesh is None or not params.local_scale or params.length <= 0.0:
        return False
    return _memo(mesh, params.length * mesh.radius)[1]


def spacing_follows_scale(params, mesh) -> bool:
    """The strands' spacing follows the hair scale on ``mesh`` (strands, some vertex shortened)."""
    return params.pattern == "strands" and uses_hair_scale(params, mesh)


def spacing_octaves(scale):
    """(2^k, t) per spacing scale: the two lattice octaves 2^k and 2^(k+1) times the cells that mix,
    the finer one with weight t (numpy twin of ``fur_spacing_octaves`` in fur_maps_pars_fragment.glsl)."""
    from .constants import SPACING_MAX_OCTAVES
    lv = np.clip(-np.log2(np.maximum(np.asarray(scale, np.float64), 1e-6)), 0.0, SPACING_MAX_OCTAVES)
    k = np.minimum(np.floor(lv), SPACING_MAX_OCTAVES - 1.0)
    return np.exp2(k), lv - k


def spacing_multiple(scale, pick):
    """The lattice's multiple a sample takes at spacing scale ``scale`` with dither ``pick`` in [0, 1):
    2^k, or 2^(k+1) where t > pick (numpy twin of ``fur_spacing_multiple``)."""
    m, t = spacing_octaves(scale)
    return np.where(t > np.asarray(pick, np.float64), 2.0 * m, m)
