"""The fur's lighting in numpy: ``fur_shade`` and ``fur_shade_hair`` of ``shaders/fur_lighting_pars_fragment.glsl``.

Statement for statement the GLSL function (ambient + Lambert diffuse with
pyrender's 1/pi + energy-kept Blinn-Phong, attenuated towards the skin), with
its uniforms as arguments, so the CPU ground truth shades exactly as the
shaders do; ``tests/test_fur_model.py`` runs both on the same inputs.
"""
from __future__ import annotations

import numpy as np

from .constants import DEPTH_OPTICAL, HAIR_HORIZON, NORMALIZE_MIN_LEN2, PI, RIM_EXPONENT
from .depth import depth_atten
from .lights import SceneLights, cone_factor

__all__ = ["safe_normalize", "fur_shade", "fur_shade_hair", "strand_spec", "rim_weight"]


def safe_normalize(v, fallback):
    """Rows of v (n, 3) normalised; a row of squared length <= 1e-24 becomes ``fallback`` (fur_common.glsl)."""
    v = np.asarray(v, float)
    n2 = np.einsum("...i,...i->...", v, v)
    ok = n2 > NORMALIZE_MIN_LEN2
    out = v / np.sqrt(np.where(ok, n2, 1.0))[..., None]
    return np.where(ok[..., None], out, fallback)


def _dot(a, b):
    return np.einsum("...i,...i->...", a, b)


def _atten(h, cos_l, shadow, depth):
    """GLSL ``fur_atten``: the deep shadow with a profile (FUR_DEPTH), else the linear one."""
    if depth is None:
        return 1.0 - shadow * (1.0 - h)
    return depth_atten(h, cos_l, shadow, depth)


def rim_weight(h, cos_v, rim: float, depth=None):
    """GLSL ``fur_rim_weight``: the share of the diffuse the soft rim moves into its forward lobe at heights h seen
    at cos_v to the skin's normal: ``rim (1 - |cos_v|) exp(-k tau(h))``, the fringe's transmittance from the tips
    down to h (the deep shadow's profile ``depth``, else linear) at grazing views."""
    h = np.clip(np.asarray(h, float), 0.0, 1.0)
    if depth is None:
        tau = 1.0 - h
    else:
        prof = np.asarray(depth, float)
        x = h * (len(prof) - 1)
        i = np.minimum(x.astype(int), len(prof) - 2)
        tau = prof[i] + (prof[i + 1] - prof[i]) * (x - i)
    return rim * (1.0 - np.abs(np.asarray(cos_v, float))) * np.exp(-DEPTH_OPTICAL * tau)


def fur_shade(n, pos, h, lean_var, *, material, lights: SceneLights, ambient_light, cam_pos,
              skin=None, depth=None) -> np.ndarray:
    """Linear (not display-encoded) colour of fur samples, (n, 3): GLSL ``fur_shade``.

    Parameters
    ----------
    n, pos : (n, 3) float
        Unit shading normals and world positions.
    h : (n,) float or float
        Normalised height (albedo from base to tip, shadow towards the skin).
    lean_var : (n,) float or float
        Variance of the normal's lean over the pixel: the highlight widens
        (Toksvig), its energy kept. 0 for a sharp sample.
    material : FurParams
        ``base_color, tip_color, ambient, diffuse, specular, shininess, shadow``.
    lights : SceneLights
        As :func:`furscene.render.lights.scene_lights` gives them (the shader's ``u_light_*``).
    ambient_light, cam_pos : (3,) float
        The scene's ambient light and the camera position (world).
    skin : (n, 3) float, optional
        The strand pattern's skin normals (GLSL ``fur_skin_normal``): lights below the skin's
        horizon fade out. None for the report's pattern.
    depth : (DEPTH_SAMPLES,) float, optional
        The coat's depth profile (:func:`furscene.fur.depth.depth_profile`, FUR_DEPTH: the strands): each
        light is shadowed by the coat above h at its angle to ``skin``. None: the linear attenuation.
    """
    n = np.asarray(n, float)
    pos = np.asarray(pos, float)
    count = len(n)
    h = np.broadcast_to(np.asarray(h, float), (count,))[:, None]
    lean_var = np.broadcast_to(np.asarray(lean_var, float), (count,))[:, None]
    m = material
    s0 = float(m.shininess)
    shininess = s0 / (1.0 + s0 * lean_var)
    spec_norm = (1.0 + shininess) / (1.0 + s0)
    base, tip = np.asarray(m.base_color, float), np.asarray(m.tip_color, float)
    albedo = base * (1.0 - h) + tip * h                     # GLSL mix()
    v = safe_normalize(np.asarray(cam_pos, float) - pos, n)
    c = albedo * (m.ambient + np.asarray(ambient_light, float)[:3])
    if depth is not None:
        c = c * _atten(h, 1.0, m.shadow, depth)
    for vec, rad, spot, offset in zip(lights.vec, lights.radiance, lights.spot, lights.offset):
        # point lights fall off with 1/d^2, as pyrender's do
        radiance, l = _light(vec, rad, spot, offset, pos, n, skin)
        if depth is not None:
            radiance = radiance * _atten(h, _dot(skin, l)[:, None], m.shadow, depth)
        ndl = np.maximum(_dot(n, l), 0.0)[:, None]
        hv = safe_normalize(l + v, n)
        spec = np.where(ndl > 0.0, spec_norm * np.maximum(_dot(n, hv), 0.0)[:, None] ** shininess, 0.0)
        c = c + radiance * (albedo * (m.diffuse / PI) * ndl + m.specular * spec)
    return c if depth is not None else c * (1.0 - m.shadow * (1.0 - h))


def _light(vec, rad, spot, offset, pos, n, skin=None):
    """One light at pos: its radiance (n, 3) and unit direction l (n, 3) (GLSL ``fur_light``);
    with the skin's normals (strands), faded below the skin's horizon."""
    point = vec[3] > 0.5
    l = vec[:3] - pos if point else np.broadcast_to(vec[:3], pos.shape)
    d2 = np.maximum(_dot(l, l), 1e-30)[:, None]
    l = safe_normalize(l, n)
    radiance = rad / d2 if point else np.broadcast_to(rad, pos.shape)
    if skin is not None:
        x = np.clip(_dot(np.asarray(skin, float), l) / HAIR_HORIZON, 0.0, 1.0)
        radiance = radiance * (x * x * (3.0 - 2.0 * x))[:, None]
    return radiance * cone_factor(spot, offset, l)[:, None], l


def strand_spec(t, hv, s):
    """Kajiya-Kay's sin(t, hv)^s, faded where hv points back along the strand (GLSL ``fur_strand_spec``)."""
    th = _dot(t, hv)
    x = np.clip((th + 1.0), 0.0, 1.0)
    return x * x * (3.0 - 2.0 * x) * np.maximum(1.0 - th * th, 0.0) ** (0.5 * s)


def fur_shade_hair(n, t, pos, h, *, material, lights: SceneLights, ambient_light, cam_pos, skin=None,
                   depth=None) -> np.ndarray:
    """Linear colour of strand-lit fur samples, (n, 3): GLSL ``fur_shade_hair`` (Kajiya-Kay, Scheuermann's lobes).

    Parameters
    ----------
    n, t : (n, 3) float
        Unit cylinder normals and unit strand directions (root to tip).
    pos : (n, 3) float
    h : (n,) float or float
    material : FurParams
        As :func:`fur_shade`, plus ``highlight_shift, highlight2_shift, specular2, shininess2``.
    skin : (n, 3) float, optional
        The skin's unit normals (the strand pattern, GLSL ``fur_skin_normal``): lights below its
        horizon fade out, and the highlights shift along it (along ``n`` without it).
    depth : (DEPTH_SAMPLES,) float, optional
        The coat's depth profile (FUR_DEPTH), as :func:`fur_shade`.
    """
    n, t, pos = (np.asarray(a, float) for a in (n, t, pos))
    count = len(n)
    h = np.broadcast_to(np.asarray(h, float), (count,))[:, None]
    m = material
    base, tip = np.asarray(m.base_color, float), np.asarray(m.tip_color, float)
    albedo = base * (1.0 - h) + tip * h
    v = safe_normalize(np.asarray(cam_pos, float) - pos, n)
    ns = n if skin is None else np.asarray(skin, float)
    t1 = safe_normalize(t - m.highlight_shift * ns, t)
    t2 = safe_normalize(t - m.highlight2_shift * ns, t)
    c = albedo * (m.ambient + np.asarray(ambient_light, float)[:3]) * _atten(h, 1.0, m.shadow, depth)
    rim = float(getattr(m, "rim", 0.0))
    rim_share = rim_weight(h, _dot(ns, v)[:, None], rim, depth) if rim > 0.0 else None
    for vec, rad, spot, offset in zip(lights.vec, lights.radiance, lights.spot, lights.offset):
        # GLSL fur_hair_light (the smooth part) and fur_hair_combine (the wrap over n)
        radiance, l = _light(vec, rad, spot, offset, pos, ns, skin)
        radiance = radiance * _atten(h, _dot(ns, l)[:, None], m.shadow, depth)
        hv = safe_normalize(l + v, ns)
        s1 = strand_spec(t1, hv, m.shininess)[:, None]
        s2 = strand_spec(t2, hv, m.shininess2)[:, None]
        wrap = np.clip(0.75 * _dot(n, l) + 0.25, 0.0, 1.0)[:, None]
        c = c + (radiance * wrap) * (albedo * (m.diffuse / PI + m.specular2 * s2) + m.specular * s1)
        if rim_share is not None:
            # the soft rim (GLSL fur_hair_light's spec.zw): a share of the wrap moves into the forward lobe
            fwd = (np.clip(0.5 - 0.5 * _dot(l, v), 0.0, 1.0) ** RIM_EXPONENT * ((RIM_EXPONENT + 1.0) / 3.0))[:, None]
            c = c + radiance * (albedo * (m.diffuse / PI)) * (rim_share * fwd - rim_share * wrap)
    return c
