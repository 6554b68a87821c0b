"""One fur sample in numpy: the twin of ``shaders/fur_sample_pars_fragment.glsl``, function for function.

Each function here is the GLSL function of (nearly) the same name, without
the ``fur_`` prefix, with its uniforms as arguments: the pattern at one point
(:func:`sample_uv`, :func:`sample_solid`: the report's function or the
strands, with their lean in world space), the filter's inputs from the screen
derivatives (:func:`footprint_uv`, :func:`aa_uv`, :func:`uv_scale`,
:func:`world_to_uv`, :func:`parallax`, ...), the coverage (:func:`coverage`:
anti-aliasing's average, volume opacity, the density map) and the shading
inputs (:func:`shading`, :func:`hair_direction`, :func:`shade_sample`).
``tests/test_fur_sample.py`` evaluates both on the same grids of inputs.
The pieces below the sample are their own modules' (:mod:`.furmath`,
:mod:`.strands`, :mod:`.shading`), as the GLSL chunks are.

Arrays broadcast: scalars per sample are (...,), vectors (..., 3) or (..., 2).
"""
from __future__ import annotations

from typing import Optional, Tuple

import numpy as np

from . import furmath, strands
from .constants import (AA_PHASE_DAMPING, DISPLAY_GAMMA, LEAN_VAR_SOLID, LEAN_VAR_UV, PI, REPORT_LAYERS,
                        VOLUME_MIN_COS)
from .domain import DOMAIN_ROTATION, domain_point
from .shading import fur_shade, fur_shade_hair, safe_normalize

__all__ = ["report_alpha", "strand_height", "pattern_height", "jitter_uv", "jitter_solid", "strand_kwargs", "sample_uv", "sample_solid",
           "footprint_uv", "footprint_solid", "uv_scale", "world_to_uv", "aa_weight", "aa_uv", "aa_solid",
           "period_uv", "period_solid", "view_cos", "path_cos", "parallax", "mean_alpha", "volume_alpha", "coverage", "shading",
           "hair_direction", "shade_sample"]


def _dot(a, b):
    return np.einsum("...i,...i->...", np.asarray(a, float), np.asarray(b, float))


def _len(v):
    return np.sqrt(_dot(v, v))


# ------------------------------------------------------------ the pattern
def report_alpha(x, h, softness: float, length_fraction=None):
    """The report's alpha for value x at height h; a length map (its fraction l) ends the strand below h."""
    h = np.asarray(h, float)
    if length_fraction is None:
        return furmath.fur_alpha(x, h, softness)
    l = np.asarray(length_fraction, float)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(h < l, furmath.fur_alpha(x, h / np.where(h < l, l, 1.0), softness), 0.0)


def strand_height(h, length_fraction=None):
    """The strands' height at layer height h: the length map squeezes each strand below its fraction l (1 above)."""
    h = np.asarray(h, float)
    if length_fraction is None:
        return h
    l = np.asarray(length_fraction, float)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(h < l, h / np.where(h < l, l, 1.0), 1.0)


def pattern_height(h, pattern: str, length_fraction=None):
    """The height a sample takes in ``pattern`` ('strands' or 'report'; the report's alpha takes the map itself)."""
    return strand_height(h, length_fraction) if pattern == "strands" else np.asarray(h, float)


def jitter_uv(st, f, noise, *, jitter: float, freq_var: float):
    """The noise's jitter of uv ``st`` (..., 2) and the local frequency (GLSL ``fur_jitter_uv`` with FUR_NOISE):
    ``noise(s, t)`` is the noise texture's RGBA lookup (..., 4) (the march may interpolate it instead)."""
    st = np.asarray(st, float)
    f = np.asarray(f, float)
    nz = noise(st[..., 0], st[..., 1])
    f_local = f * (1.0 + freq_var * (nz[..., 2] - 0.5))
    return st + (nz[..., :2] - 0.5) * (jitter * 2.0 * PI / f)[..., None], f_local


def jitter_solid(q, n, f, noise, *, jitter: float, freq_var: float):
    """The same for solid fur (``fur_jitter_solid``): a triplanar lookup in the lattice's frame, blended by
    the normal n's weights there; the jitter takes channels R, G and A (the texture's alpha is 1)."""
    q, n, f = np.asarray(q, float), np.asarray(n, float), np.asarray(f, float)
    qr = domain_point(q)
    aw = np.abs(domain_point(n))
    aw = aw / np.maximum(aw.sum(-1), 1e-6)[..., None]
    nz = (aw[..., :1] * noise(qr[..., 1], qr[..., 2]) + aw[..., 1:2] * noise(qr[..., 2], qr[..., 0])
          + aw[..., 2:] * noise(qr[..., 0], qr[..., 1]))
    f_local = f * (1.0 + freq_var * (nz[..., 2] - 0.5))
    j = (nz[..., [0, 1, 3]] - 0.5) / np.sqrt(np.maximum(_dot(aw, aw), 1e-6))[..., None]
    return q + (j @ DOMAIN_ROTATION) * (jitter * 2.0 * PI * PI / f)[..., None], f_local


def strand_kwargs(params) -> dict:
    """:func:`furscene.fur.strands.strand_uv`'s shape arguments from a FurParams (its GLSL uniforms)."""
    return dict(density=params.strand_density, seed=params.seed, length_var=params.strand_length_variation,
                thickness=params.strand_thickness, thickness_var=params.strand_thickness_variation,
                softness=params.softness, clumping=params.clumping, taper=params.strand_taper,
                wave=params.strand_wave, wave_turns=params.strand_wave_turns,
                under_density=params.undercoat_density, under_length=params.undercoat_length)


def sample_uv(st, f, h, footprint, T, B, *, pattern: str, softness: float, length_fraction=None,
              strand: Optional[dict] = None) -> Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The pattern at uv ``st`` (..., 2) with local frequency f at height h (strands: :func:`pattern_height`);
    ``footprint``: the pixel's size in cells (strands), T, B (..., 3) the world tangent frame.

    Returns alpha, lean (..., 3) (report: the gradient / f in world space; strands: the rounded normal's
    sideways part), x (the report's value; strands 0) and the undercoat's share (report 0)."""
    st = np.asarray(st, float)
    T, B = np.asarray(T, float), np.asarray(B, float)
    if pattern == "strands":
        alpha, side, under = strands.strand_uv(st[..., 0], st[..., 1], h, footprint=footprint, coats=True,
                                               **strand)
        return alpha, side[..., :1] * T + side[..., 1:2] * B, np.zeros(np.shape(alpha)), under
    x, grad = furmath.fur_value_uv(st[..., 0], st[..., 1], f)
    alpha = report_alpha(x, h, softness, length_fraction)
    return alpha, grad[..., :1] * T + grad[..., 1:2] * B, x, np.zeros(np.shape(x))


def sample_solid(q, n_lat, f, h, footprint, T, B, n, *, obj_to_world, grad_to_world, pattern: str,
                 softness: float, length_fraction=None, strand: Optional[dict] = None):
    """The pattern at object-space point q (..., 3) (bounding radii) with the lattice frame's normal n_lat,
    in the world frame T, B, n. ``obj_to_world``, ``grad_to_world``: 3x3 matrices taking an object-space
    direction and gradient to world (unposed: the model's 3x3 and its inverse transpose). Returns as
    :func:`sample_uv`."""
    n = np.asarray(n, float)
    if pattern == "strands":
        alpha, side, under = strands.strand_solid(domain_point(np.asarray(q, float)), n_lat, h,
                                                  footprint=footprint, coats=True, **strand)
        w = (side @ DOMAIN_ROTATION) @ np.asarray(obj_to_world, float).T   # transpose(R) side, then to world
        w = w - n * _dot(n, w)[..., None]
        w = w * (_len(side) / np.maximum(_len(w), 1e-30))[..., None]
        return alpha, w, np.zeros(np.shape(alpha)), under
    x, grad = furmath.fur_value_solid(q, np.asarray(f, float)[..., None])   # f per sample
    gw = grad @ np.asarray(grad_to_world, float).T
    gw = gw * (_len(grad) / np.maximum(_len(gw), 1e-30))[..., None]
    alpha = report_alpha(x, h, softness, length_fraction)
    return alpha, gw - n * _dot(n, gw)[..., None], x, np.zeros(np.shape(x))


# ------------------------------------------------------------ filtering and coverage
def footprint_uv(ux, uy, cells):
    """The strands' footprint in cells from uv's screen derivatives ux, uy (..., 2) and cells per unit of uv."""
    c = np.asarray(cells, float)
    return np.maximum(_len(np.asarray(ux, float) * c), _len(np.asarray(uy, float) * c))


def footprint_solid(qx, qy, scale: float):
    """... from q's screen derivatives (bounding radii) and the cells per bounding radius."""
    return scale * np.maximum(_len(qx), _len(qy))


def uv_scale(px, py, ux, uy):
    """World length per unit of uv from the screen derivatives of the world position and uv: the larger
    of the two screen directions'."""
    return np.maximum(_len(py) / np.maximum(_len(uy), 1e-30), _len(px) / np.maximum(_len(ux), 1e-30))


def world_to_uv(d, px, py, ux, uy):
    """A world displacement d (..., 3) on the surface in uv, from the screen derivatives (0 where the
    derivatives' metric is degenerate, relative to its size)."""
    g11, g12, g22 = _dot(px, px), _dot(px, py), _dot(py, py)
    det = g11 * g22 - g12 * g12
    ok = (det > 1e-6 * g11 * g22) & (det > 0.0)
    safe = np.where(ok, det, 1.0)
    cx = np.where(ok, (g22 * _dot(px, d) - g12 * _dot(py, d)) / safe, 0.0)
    cy = np.where(ok, (g11 * _dot(py, d) - g12 * _dot(px, d)) / safe, 0.0)
    return np.asarray(ux, float) * cx[..., None] + np.asarray(uy, float) * cy[..., None]


def aa_weight(phase_per_pixel):
    """Analytic AA's weight of the averaged fur for a phase change of w radians per pixel:
    1 - exp(-AA_PHASE_DAMPING w^2), what a Gaussian pixel filter removes of a sinusoid."""
    w = np.asarray(phase_per_pixel, float)
    return 1.0 - np.exp(-AA_PHASE_DAMPING * w * w)


def aa_uv(ux, uy, f):
    """The AA weight from the (jittered) uv's screen derivatives: its fastest term sin(2 f s) or sin(f t)."""
    ux, uy = np.asarray(ux, float), np.asarray(uy, float)
    return aa_weight(np.maximum(2.0 * f * np.hypot(ux[..., 0], uy[..., 0]), f * np.hypot(ux[..., 1], uy[..., 1])))


def aa_solid(qx, qy, f):
    """The AA weight from q's screen derivatives: the solid function's phase a q, a = f / pi."""
    return aa_weight((f / PI) * np.maximum(_len(qx), _len(qy)))


def period_uv(f, per_uv):
    """The hair period along the surface (world) for uv fur: 2 pi / f uv units."""
    return 2.0 * PI / f * np.asarray(per_uv, float)


def period_solid(f, radius_world: float):
    """... for solid fur: 2 pi / a bounding radii, a = f / pi."""
    return 2.0 * PI * PI / f * radius_world


def view_cos(v, n):
    """|n.v| of a view direction (either way) for the parallax, in [1e-3, 1]."""
    return np.clip(np.abs(_dot(v, n)), 1e-3, 1.0)


def path_cos(v, n):
    """|n.v| of a view direction for a layer's path (volume opacity), at least VOLUME_MIN_COS."""
    return np.maximum(np.abs(_dot(v, n)), VOLUME_MIN_COS)


def parallax(cos_v, period, length: float):
    """The layers' parallax across the fur length, in hair periods, clamped to [0, 1] (AA's rho)."""
    c = np.asarray(cos_v, float)
    shift = length * np.sqrt(np.maximum(1.0 - c * c, 0.0)) / c
    return np.clip(shift / np.maximum(period, 1e-30), 0.0, 1.0)


def mean_alpha(h, layers: int, rho, softness: float, space: str):
    """The averaged fur's alpha of the layer at height h: the related layers' (rho 0) to the unrelated ones'
    (rho 1), as the shader's coverage table (:func:`furmath.layer_alphas`, :func:`furmath.mean_alphas`)."""
    k = np.clip((np.asarray(h, float) * layers + 0.5).astype(int), 0, layers - 1)
    related = furmath.layer_alphas(layers, softness, space).astype(float)[k]
    unrelated = furmath.mean_alphas(layers, softness, space).astype(float)[k]
    return related + (unrelated - related) * np.asarray(rho, float)


def volume_alpha(a, cos_path, layers: int):
    """Volume opacity: the report's alpha holds for one reference spacing L/30; a layer's path is
    (L/N) / cos_path. Written as the shader computes it (its 1e-6 floor keeps an opaque sample finite);
    :func:`furscene.eval.groundtruth_formulas.volume_alpha` is the exact form."""
    keep = np.log2(np.maximum(1.0 - np.asarray(a, float), 1e-6))
    return 1.0 - np.exp2(keep * (REPORT_LAYERS / float(layers)) / np.asarray(cos_path, float))


def coverage(a, h, *, layers: int, aa=None, rho=0.0, softness: float = 1.4, space: str = "uv",
             volume: bool = False, cos_path=1.0, density=None):
    """A sample's alpha after AA's average (``aa``: its weight, None: no AA), the volume correction and the
    density map (``density``: its value, None: no map)."""
    a = np.asarray(a, float)
    if aa is not None:
        aa = np.asarray(aa, float)
        a = a + (mean_alpha(h, layers, rho, softness, space) - a) * aa
    if volume:
        a = volume_alpha(a, cos_path, layers)
    if density is not None:
        a = a * np.asarray(density, float)
    return a


# ------------------------------------------------------------ the shading inputs
def shading(n, lean, aa=None, *, pattern: str, tilt: float, space: str = "uv"):
    """The shading normal and lean variance for the skin's normal n and a sample's lean: the strands'
    rounded normal (:func:`furscene.fur.strands.strand_normal`), or n leaning by ``tilt`` away from the
    hair's centre (``tilt`` 0: no tilt, as without a tilt define); with AA (``aa`` its weight) the lean
    fades and the hairs' spread of normals E|grad|^2 widens the highlight."""
    n, lean = np.asarray(n, float), np.asarray(lean, float)
    zero = np.zeros(n.shape[:-1])
    if pattern == "strands":
        return safe_normalize(strands.strand_normal(n, lean), n), zero
    if tilt <= 0.0:
        return n, zero
    lean_var = zero
    if aa is not None:
        aa = np.asarray(aa, float)
        lean = lean * (1.0 - aa)[..., None]
        lean_var = aa * tilt * tilt * (LEAN_VAR_SOLID if space == "solid" else LEAN_VAR_UV)
    return safe_normalize(n - tilt * lean, n), lean_var


def hair_direction(n, bend, h):
    """The strand's direction at height h: n bent by the wind (``bend`` (..., 4): direction xyz, tip angle w)."""
    n, bend = np.asarray(n, float), np.asarray(bend, float)
    th = (bend[..., 3] * np.asarray(h, float))[..., None]
    return safe_normalize(np.cos(th) * n + np.sin(th) * bend[..., :3], n)


def shade_sample(normal, lean_var, n, bend, pos, h, under=None, *, kajiya_kay: bool, strands_skin: bool,
                 under_color: Optional[float] = None, **lighting):
    """The shaded colour, display-encoded and clamped to [0, 1] (..., 3). ``strands_skin``: the strands'
    light horizon is the skin normal n's; ``under_color``: the undercoat's colour factor (None: no undercoat);
    ``lighting``: :func:`furscene.fur.shading.fur_shade`'s material, lights, ambient_light, cam_pos and (the
    strands, FUR_DEPTH) the coat's depth profile ``depth`` (:func:`furscene.fur.depth.depth_profile`). The
    shells' FUR_LIGHT_VERTEX takes the same terms at their vertices (interpolated: tests/test_depth.py)."""
    skin = np.asarray(n, float) if strands_skin else None
    if kajiya_kay:
        c = fur_shade_hair(normal, hair_direction(n, bend, h), pos, h, skin=skin, **lighting)
    else:
        c = fur_shade(normal, pos, h, lean_var, skin=skin, **lighting)
    if under_color is not None:
        c = c * (1.0 + (under_color - 1.0) * np.asarray(under, float))[..., None]
    return np.clip(np.maximum(c, 0.0) ** (1.0 / DISPLAY_GAMMA), 0.0, 1.0)

