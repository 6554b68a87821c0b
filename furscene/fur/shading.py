"""The fur's lighting in numpy: ``fur_shade`` of ``shaders/fur_lighting_pars_fragment.glsl``.

Statement for statement the GLSL function (ambient + Lambert diffuse with
pyrender's 1/pi + energy-kept Blinn-Phong, attenuated towards the skin), with
its uniforms as arguments, so the CPU ground truth shades exactly as the
shaders do; ``tests/test_fur_model.py`` runs both on the same inputs.
"""
from __future__ import annotations

import numpy as np

from .constants import NORMALIZE_MIN_LEN2, PI
from .lights import SceneLights, cone_factor

__all__ = ["safe_normalize", "fur_shade"]


def safe_normalize(v, fallback):
    """Rows of v (n, 3) normalised; a row of squared length <= 1e-24 becomes ``fallback`` (fur_common.glsl)."""
    v = np.asarray(v, float)
    n2 = np.einsum("...i,...i->...", v, v)
    ok = n2 > NORMALIZE_MIN_LEN2
    out = v / np.sqrt(np.where(ok, n2, 1.0))[..., None]
    return np.where(ok[..., None], out, fallback)


def _dot(a, b):
    return np.einsum("...i,...i->...", a, b)


def fur_shade(n, pos, h, lean_var, *, material, lights: SceneLights, ambient_light, cam_pos) -> np.ndarray:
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
        As :func:`furscene.fur.lights.scene_lights` gives them (the shader's ``u_light_*``).
    ambient_light, cam_pos : (3,) float
        The scene's ambient light and the camera position (world).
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
    atten = 1.0 - m.shadow * (1.0 - h)
    v = safe_normalize(np.asarray(cam_pos, float) - pos, n)
    c = albedo * (m.ambient + np.asarray(ambient_light, float)[:3])
    for vec, rad, spot, offset in zip(lights.vec, lights.radiance, lights.spot, lights.offset):
        point = vec[3] > 0.5
        l = vec[:3] - pos if point else np.broadcast_to(vec[:3], pos.shape)
        d2 = np.maximum(_dot(l, l), 1e-30)[:, None]
        l = safe_normalize(l, n)
        # point lights fall off with 1/d^2, as pyrender's do
        radiance = rad / d2 if point else np.broadcast_to(rad, pos.shape)
        radiance = radiance * cone_factor(spot, offset, l)[:, None]
        ndl = np.maximum(_dot(n, l), 0.0)[:, None]
        hv = safe_normalize(l + v, n)
        spec = np.where(ndl > 0.0, spec_norm * np.maximum(_dot(n, hv), 0.0)[:, None] ** shininess, 0.0)
        c = c + radiance * (albedo * (m.diffuse / PI) * ndl + m.specular * spec)
    return c * atten
