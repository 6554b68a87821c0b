"""An independent ground truth for the furry sphere: the fur ray-traced in numpy.

The shell renderer rasterises N tessellated shells on the GPU. This module
computes the same picture another way, per pixel on the CPU, from the same
inputs (the pyrender scene's camera, lights and the :class:`FurNode`'s
parameters) and the same formulas (:mod:`furscene.fur.furmath`, the strand
of :mod:`furscene.fur.strand`, the noise texture of
:func:`furscene.fur.noise.noise_texture` and the lighting of
:func:`furscene.fur.shading.fur_shade`), but with the analytic sphere and no
rasterisation:

* ``mode="report"``: the exact composite of the report's N blended shells.
  Each ray is intersected with every shell surface (without wind the
  spheres ``r + k/N L``; with wind the bent shells, found by marching the
  strand height along the ray and refining each crossing); only the hits
  where the ray enters a shell count, because the renderer culls back
  faces. The hits are composited over the opaque skin (or the background)
  in display space, as the framebuffer blends: ``c = a c_src + (1 - a) c_dst``.
  This is not a volume: more shells make it more opaque.
* ``mode="volume"``: the continuous fur volume whose limit the shells with
  opacity correction approach. A shell of alpha ``a(h)`` at the report's
  spacing ``ds0 = L / 30`` is read as a slab of extinction
  ``sigma(h) = -ln(1 - a(h)) / ds0``; the ray is marched in small steps
  ``ds`` with step opacity ``1 - exp(-sigma ds) = volume_alpha(a, ds, ds0)``.
  Colours are emitted and composited in display space, as in the
  framebuffer, so N opacity-corrected shells converge to it as N grows.
  The volume has no back-face culling: at the silhouette a ray also
  crosses the far half of the fur, which no single-sided shell draws.

Both modes shade every sample with ``fur_shade`` (the numpy twin of
``shaders/fur_lighting_pars_fragment.glsl``), with the analytically
tilted normal, and write display-encoded RGBA like
:meth:`furscene.render.renderer.OffscreenRenderer.render_rgba`. The renderer's
approximations of this picture (analytic anti-aliasing, silhouette fins,
blur) are not modelled: they are what it is measured against. Nothing
here touches GL. The formulas that stand alone (volume opacity, noise
lookup, sphere frame, strand inversion) are in
:mod:`furscene.eval.groundtruth_formulas`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional, Tuple

import numpy as np

from ..fur import furmath
from ..io.imageio import display_from_linear, linear_from_display
from ..fur.constants import DISPLAY_GAMMA, REPORT_LAYERS, VOLUME_MIN_COS
from ..fur.lights import SceneLights
from ..render.lights import scene_lights
from ..fur.noise import noise_texture
from ..fur.shading import fur_shade
from .groundtruth_formulas import _dot, _unit, sample_noise, sphere_frame, strand_base, volume_alpha

__all__ = ["render_sphere_reference", "volume_alpha", "strand_base", "sample_noise", "sphere_frame",
           "MODES", "REPORT_LAYERS"]

MODES = ("volume", "report")

_SAMPLES_PER_CHUNK = 1 << 18   # ray samples per vectorised chunk (bounds memory to ~100 MB)
_REFINE_ITERATIONS = 6     # Illinois steps per shell crossing: from 64 brackets a ray, exact to 1e-7
_RESIDUAL_TOL = 1e-4       # of L: a strand solved worse than this is unsolved
_MAX_UNSOLVED = 1e-3       # fraction of fur samples allowed unsolved before the render fails
_BLOCK_STEPS = 32          # volume steps marched per block before opaque rays are dropped
_OPAQUE_EPS = 1e-7         # transmittance below which a ray is opaque
_WEIGHT_EPS = 1e-9         # a sample weighing less than this cannot change a float32 pixel


# ------------------------------------------------------------------ set-up
@dataclass
class _Setup:
    """Everything a sample's colour depends on, in world units."""

    center: np.ndarray
    radius: float
    length: float
    rot: np.ndarray          # rotation part of the object's pose (world = rot @ object)
    params: object
    wind: Optional[dict]
    lights: SceneLights      # as the shaders get them (lights.scene_lights)
    ambient_light: np.ndarray
    cam_pos: np.ndarray
    noise: Optional[np.ndarray]
    inverted: int = 0        # fur samples whose strand was solved for
    unsolved: int = 0        # ... and did not converge (strands that cross)

    def invert(self, points: np.ndarray, init=None) -> Tuple[np.ndarray, np.ndarray]:
        """Base normals (n, 3) and heights (n,) of world points, counting unsolved ones."""
        n_w, h, res = strand_base(points, self.center, self.radius, self.length, self.wind, init=init)
        if self.wind is not None:
            fur = h < 1.0
            self.inverted += int(fur.sum())
            self.unsolved += int((fur & (res > _RESIDUAL_TOL * self.length)).sum())
        return n_w, h


def _wind(params, pose: np.ndarray, mesh, time: float) -> Optional[dict]:
    """The wind in world units, as FurRenderer.wind_uniforms gives it to the shader."""
    return furmath.wind_world(params, pose, mesh, time)


def _check_sphere(mesh) -> None:
    r, c = mesh.radius, mesh.center
    dist = np.linalg.norm(mesh.positions - c, axis=1)
    if np.max(np.abs(dist - r)) > 1e-6 * r:
        raise ValueError(f"ground truth only supports the sphere: vertices of mesh {mesh.name!r} "
                         f"are not all at distance {r:.6g} from its centre")
    # the analytic texture coordinates must be the mesh's own (uv_sphere's)
    phi, theta = 2.0 * math.pi * mesh.uvs[:, 0], math.pi * mesh.uvs[:, 1]
    dirs = np.stack([np.sin(theta) * np.cos(phi), -np.cos(theta), -np.sin(theta) * np.sin(phi)], axis=1)
    if np.max(np.abs(dirs - (mesh.positions - c) / r)) > 1e-5:
        raise ValueError(f"ground truth only supports the sphere with uv_sphere's texture coordinates; "
                         f"mesh {mesh.name!r} maps them differently")


def _check_int(name, value, low, high=None):
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise ValueError(f"{name} must be an integer, got {value!r}")
    if value < low or (high is not None and value > high):
        rng = f">= {low}" if high is None else f"in [{low}, {high}]"
        raise ValueError(f"{name} must be {rng}, got {value}")
    return int(value)


def _setup(scene, fur_node, time: float) -> _Setup:
    from ..render.scene import FurNode

    if not isinstance(fur_node, FurNode):
        raise ValueError(f"fur_node must be a furscene FurNode, got {type(fur_node).__name__}")
    if not scene.has_node(fur_node):
        raise ValueError(f"fur_node {fur_node.name!r} is not in the scene")
    if scene.main_camera_node is None:
        raise ValueError("scene has no camera to render from")
    params, mesh = fur_node.params, fur_node.mesh_data
    _check_sphere(mesh)
    if fur_node.fur_space != "uv":
        raise ValueError(f"ground truth only supports fur_space 'uv' on the sphere, got {fur_node.fur_space!r}")
    if params.tilt > 0.0 and params.tilt_mode != "analytic":
        raise ValueError(f"ground truth only supports tilt_mode 'analytic' (screen-space derivatives have "
                         f"no ray-traced equivalent), got {params.tilt_mode!r}")
    pose = np.asarray(scene.get_pose(fur_node), float)
    M3 = pose[:3, :3]
    det = float(np.linalg.det(M3))
    scale = abs(det) ** (1.0 / 3.0)
    rot = M3 / max(scale, 1e-300)
    if det <= 0.0 or np.max(np.abs(rot.T @ rot - np.eye(3))) > 1e-6:
        raise ValueError("ground truth only supports a fur pose of rotation, uniform scale and translation, "
                         f"got a 3x3 part with det {det:.6g} that is not a positive similarity")
    return _Setup(
        center=(pose @ np.append(mesh.center, 1.0))[:3], radius=mesh.radius * scale,
        length=fur_node.length_object * scale, rot=rot, params=params,
        wind=_wind(params, pose, mesh, time), lights=scene_lights(scene),
        ambient_light=np.asarray(scene.ambient_light, float)[:3],
        cam_pos=np.asarray(scene.get_pose(scene.main_camera_node), float)[:3, 3].copy(),
        # the renderer uploads the noise as RGB16F: sample the same rounded values
        noise=(np.asarray(noise_texture(params.frequency, params.seed)).astype(np.float16).astype(np.float64)
               if params.noise else None))


def _rays(scene, width: int, height: int, k: int, seed: int) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """World ray origins on the near plane, unit directions and far distances, pixel-major.

    Pixel (i, j) (row 0 at the top) is sampled at its centre for k = 1, else
    on a k x k stratified grid jittered from ``seed``.
    """
    node = scene.main_camera_node
    P = np.asarray(node.camera.get_projection_matrix(width, height), float)
    pose = np.asarray(scene.get_pose(node), float)
    ii, jj = np.meshgrid(np.arange(height, dtype=float), np.arange(width, dtype=float), indexing="ij")
    if k == 1:
        off = np.full((height, width, 1, 2), 0.5)
    else:
        grid = (np.stack(np.meshgrid(np.arange(k), np.arange(k), indexing="ij"), axis=-1).reshape(-1, 2))
        jitter = np.random.default_rng(seed).random((height, width, k * k, 2))
        off = (grid[None, None] + jitter) / k
    y_px = ii[..., None] + off[..., 0]
    x_px = jj[..., None] + off[..., 1]
    ndc_x = (2.0 * x_px / width - 1.0).ravel()
    ndc_y = (1.0 - 2.0 * y_px / height).ravel()
    Pinv = np.linalg.inv(P)

    def unproject(z):
        v = np.stack([ndc_x, ndc_y, np.full_like(ndc_x, z), np.ones_like(ndc_x)], axis=1) @ Pinv.T
        return v[:, :3] / v[:, 3:4]

    near, far = unproject(-1.0), unproject(1.0)
    o = near @ pose[:3, :3].T + pose[:3, 3]
    d = (far - near) @ pose[:3, :3].T
    t_far = np.sqrt(_dot(d, d))
    return o, d / t_far[:, None], t_far


def _sphere_hits(o, d, center, radius) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Near and far ray distances to a sphere, and whether the ray meets it."""
    oc = o - center
    b = _dot(d, oc)
    disc = b * b - (_dot(oc, oc) - radius * radius)
    hit = disc >= 0.0
    root = np.sqrt(np.where(hit, disc, 0.0))
    return -b - root, -b + root, hit


# ------------------------------------------------------------------ shading
def _fur_value(su: _Setup, n_w: np.ndarray):
    """Fur value x (n,) and shading normal (n, 3) at base directions n_w (world)."""
    p = su.params
    n_o = n_w @ su.rot          # rot.T @ n for each row
    s, t, tan_o = sphere_frame(n_o)
    f = p.frequency
    f_local = np.full_like(s, f)
    if su.noise is not None:
        nz = sample_noise(su.noise, s, t)
        f_local = f * (1.0 + p.noise_frequency_variation * (nz[:, 2] - 0.5))
        jit = p.noise_jitter * 2.0 * math.pi / f
        s = s + (nz[:, 0] - 0.5) * jit
        t = t + (nz[:, 1] - 0.5) * jit
    x, grad = furmath.fur_value_uv(s, t, f_local)
    if p.tilt > 0.0:
        T = tan_o @ su.rot.T
        B = np.cross(n_w, T)
        lean = grad[:, :1] * T + grad[:, 1:2] * B
        n = _unit(n_w - p.tilt * lean, n_w)
    else:
        n = n_w
    return x, n


def _shade(su: _Setup, n: np.ndarray, pos: np.ndarray, h: np.ndarray) -> np.ndarray:
    """``fur_shade`` (:func:`furscene.fur.shading.fur_shade`), display-encoded and clamped: (n, 3)."""
    c = fur_shade(n, pos, h, 0.0, material=su.params, lights=su.lights, ambient_light=su.ambient_light,
                  cam_pos=su.cam_pos)
    return np.clip(np.maximum(c, 0.0) ** (1.0 / DISPLAY_GAMMA), 0.0, 1.0)


def _sample(su: _Setup, pos: np.ndarray, n_w: np.ndarray, h: np.ndarray, skin: bool = False):
    """Alpha (n,) and display colour (n, 3) of fur samples at world points with base normals n_w."""
    x, n = _fur_value(su, n_w)
    alpha = np.ones(len(pos)) if skin else np.clip(furmath.fur_alpha(x, h, su.params.softness), 0.0, 1.0)
    return alpha, _shade(su, n, pos, h)


def _corrected(su: _Setup, a: np.ndarray, n_w: np.ndarray, pos: np.ndarray, N: int) -> np.ndarray:
    """Shell alpha with volume rendering's opacity correction for the spacing along the ray.

    Neighbouring shells lie ``L / N`` apart along the base normal n0, so a
    ray crosses ``ds = (L / N) / |n0 . v|`` of fur between them (``|n0 . v|``
    floored at ``VOLUME_MIN_COS``, as in the shader); the alpha becomes
    ``volume_alpha(a, ds, L / 30)``.
    """
    v = _unit(su.cam_pos - pos, n_w)
    cos = np.maximum(np.abs(_dot(n_w, v)), VOLUME_MIN_COS)
    return volume_alpha(a, (su.length / N) / cos, su.length / REPORT_LAYERS)


def _composite(alpha: np.ndarray, color: np.ndarray, dst: np.ndarray) -> np.ndarray:
    """Front-to-back "over" of (n, K) alphas and (n, K, 3) colours onto (n, 4) dst: (n, 4)."""
    if alpha.shape[1] == 0:
        return dst
    trans = np.cumprod(1.0 - alpha, axis=1)
    before = np.concatenate([np.ones((len(alpha), 1)), trans[:, :-1]], axis=1)
    w = before * alpha
    rgb = np.einsum("nk,nkc->nc", w, color) + trans[:, -1:] * dst[:, :3]
    a = w.sum(axis=1) + trans[:, -1] * dst[:, 3]
    return np.concatenate([rgb, a[:, None]], axis=1)


# ------------------------------------------------------------------ integrators
def _dst(su: _Setup, o, d, t_skin, skin_hit, bg) -> np.ndarray:
    """What lies behind the fur: the opaque skin where the ray meets it, else the background."""
    dst = np.tile(bg, (len(o), 1))
    if skin_hit.any():
        pos = o[skin_hit] + t_skin[skin_hit, None] * d[skin_hit]
        n_w = _unit(pos - su.center)
        _, col = _sample(su, pos, n_w, np.zeros(len(pos)), skin=True)
        dst[skin_hit, :3] = col
        dst[skin_hit, 3] = 1.0
    return dst


def _volume_chunk(su: _Setup, o, d, t0, t1, dst, steps: int) -> np.ndarray:
    """March ``steps`` equal steps from t0 to t1, front to back, in blocks.

    A ray whose transmittance falls below ``_OPAQUE_EPS`` stops: what lies
    behind it cannot change its colour by more than that.
    """
    n = len(o)
    ds = (t1 - t0) / steps                                       # (n,)
    trans = np.ones(n)
    acc = np.zeros((n, 4))
    for b0 in range(0, steps, _BLOCK_STEPS):
        rays = np.nonzero(trans > _OPAQUE_EPS)[0]
        if len(rays) == 0:
            break
        j = np.arange(b0, min(b0 + _BLOCK_STEPS, steps)) + 0.5
        tj = t0[rays, None] + j[None, :] * ds[rays, None]
        pos = (o[rays, None, :] + tj[..., None] * d[rays, None, :]).reshape(-1, 3)
        n_w, h = su.invert(pos)
        inside = np.nonzero((h >= 0.0) & (h < 1.0))[0]
        a = np.zeros(len(pos))
        normal = np.zeros((len(inside), 3))
        if len(inside):
            x, normal = _fur_value(su, n_w[inside])
            a[inside] = furmath.fur_alpha(x, h[inside], su.params.softness)
        alpha = volume_alpha(a, np.repeat(ds[rays], len(j)), su.length / REPORT_LAYERS).reshape(len(rays), len(j))
        cum = np.cumprod(1.0 - alpha, axis=1)
        before = trans[rays, None] * np.concatenate([np.ones((len(rays), 1)), cum[:, :-1]], axis=1)
        w = (before * alpha).ravel()
        live = np.nonzero(w[inside] > _WEIGHT_EPS)[0]
        if len(live):
            k = inside[live]
            emitted = np.zeros((len(pos), 3))
            emitted[k] = w[k, None] * _shade(su, normal[live], pos[k], h[k])
            acc[rays, :3] += emitted.reshape(len(rays), len(j), 3).sum(axis=1)
        acc[rays, 3] += w.reshape(len(rays), len(j)).sum(axis=1)
        trans[rays] *= cum[:, -1]
    acc[:, :3] += trans[:, None] * dst[:, :3]
    acc[:, 3] += trans * dst[:, 3]
    return acc


def _report_chunk_straight(su: _Setup, o, d, t_lo, t_skin, skin_hit, dst, N: int,
                           correct: bool) -> np.ndarray:
    """N straight shells: the spheres r + k/N L, near (front-facing) hits only, outermost first."""
    n = len(o)
    ks = np.arange(N - 1, 0, -1)
    alpha = np.zeros((n, len(ks)))
    color = np.zeros((n, len(ks), 3))
    for col, k in enumerate(ks):
        hk = k / N
        tn, _, hit = _sphere_hits(o, d, su.center, su.radius + hk * su.length)
        # a ray starting inside the shell sees only its back faces (culled)
        ok = hit & (tn >= t_lo) & (~skin_hit | (tn < t_skin))
        if not ok.any():
            continue
        pos = o[ok] + tn[ok, None] * d[ok]
        n_w = _unit(pos - su.center)
        a, c = _sample(su, pos, n_w, np.full(int(ok.sum()), hk))
        alpha[ok, col] = _corrected(su, a, n_w, pos, N) if correct else a
        color[ok, col] = c
    return _composite(alpha, color, dst)


def _report_chunk_wind(su: _Setup, o, d, t0, t1, dst, N: int, steps: int, correct: bool) -> np.ndarray:
    """N bent shells: h(t) marched along the ray, every downward crossing of k/N refined."""
    n = len(o)
    tj = t0[:, None] + np.linspace(0.0, 1.0, steps + 1)[None, :] * (t1 - t0)[:, None]   # (n, M+1)
    pos = (o[:, None, :] + tj[..., None] * d[:, None, :]).reshape(-1, 3)
    _, h = su.invert(pos)
    h = h.reshape(n, steps + 1)
    # shells k with h[j+1] < k/N <= h[j]: the ray enters them in interval j
    k_hi = np.minimum(np.floor(h[:, :-1] * N), N - 1).astype(np.int64)
    k_lo = np.maximum(np.floor(h[:, 1:] * N) + 1, 1).astype(np.int64)
    count = np.maximum(k_hi - k_lo + 1, 0)
    ray, j = np.nonzero(count)
    reps = count[ray, j]
    ray, j, k_top = np.repeat(ray, reps), np.repeat(j, reps), np.repeat(k_hi[ray, j], reps)
    start = np.repeat(np.cumsum(reps) - reps, reps)
    k = k_top - (np.arange(len(ray)) - start)
    hk = k / N
    # Illinois regula falsi on g(t) = h(t) - k/N, bracket g(ta) >= 0 > g(tb)
    ta, tb = tj[ray, j], tj[ray, j + 1]
    ga, gb = h[ray, j] - hk, h[ray, j + 1] - hk
    side = np.zeros(len(ray))
    guess = None
    for _ in range(_REFINE_ITERATIONS):
        tm = tb - gb * (tb - ta) / np.where(gb - ga == 0.0, -1e-300, gb - ga)
        pm = o[ray] + tm[:, None] * d[ray]
        # each iterate is close to the last: start its strand there
        um, hm = su.invert(pm, guess)
        guess = (um, hm)
        gm = hm - hk
        left = gm >= 0.0      # root lies in [tm, tb]
        ta, ga = np.where(left, tm, ta), np.where(left, gm, ga)
        tb, gb = np.where(left, tb, tm), np.where(left, gb, gm)
        # Illinois: halve the stale end's value when the same end is kept twice
        ga = np.where(~left & (side < 0), 0.5 * ga, ga)
        gb = np.where(left & (side > 0), 0.5 * gb, gb)
        side = np.where(left, 1.0, -1.0)
    t_hit = np.where(np.abs(ga) < np.abs(gb), ta, tb)
    pos_hit = o[ray] + t_hit[:, None] * d[ray]
    n_w, _ = su.invert(pos_hit, guess)
    a, c = _sample(su, pos_hit, n_w, hk)
    if correct:
        a = _corrected(su, a, n_w, pos_hit, N)
    # the renderer blends layer by layer from the inside out: front to back is outermost k first
    order = np.lexsort((t_hit, -k, ray))
    ray, a, c = ray[order], a[order], c[order]
    per_ray = np.bincount(ray, minlength=n)
    rank = np.arange(len(ray)) - np.repeat(np.cumsum(per_ray) - per_ray, per_ray)
    K = int(per_ray.max()) if len(ray) else 0
    alpha = np.zeros((n, K))
    color = np.zeros((n, K, 3))
    alpha[ray, rank] = a
    color[ray, rank] = c
    return _composite(alpha, color, dst)


# ------------------------------------------------------------------ entry point
def render_sphere_reference(scene, fur_node, width: int, height: int, time: float = 0.0,
                            mode: str = "volume", layers: Optional[int] = None,
                            samples_per_pixel: int = 1, steps: int = 256, seed: int = 0,
                            opacity_correction: bool = False) -> np.ndarray:
    """Ray-trace the furry sphere of ``fur_node`` as seen by the scene's main camera.

    Parameters
    ----------
    scene : pyrender.Scene
        Camera (``scene.main_camera_node``), lights, ambient light and
        background are taken from it; other meshes are not drawn.
    fur_node : FurNode
        A furry :func:`furscene.geometry.primitives.uv_sphere` in ``scene`` (any
        rotation, uniform scale and translation).
    width, height : int
        Image size in pixels.
    time : float
        Scene time in seconds (the wind's phase).
    mode : {'volume', 'report'}
        'volume': the continuous fur volume (independent of N);
        'report': the exact composite of N blended shells.
    layers : int, optional
        N for ``mode='report'`` (default: the node's layer count); not
        accepted with ``mode='volume'``.
    samples_per_pixel : int
        A square k*k: rays per pixel on a k x k stratified jittered grid,
        averaged in linear light as the renderer's supersampling does;
        1 = the pixel centre, as the rasteriser samples.
    steps : int
        Volume mode: ray-march steps across each ray's path through the
        fur shell. Report mode with wind: the strand height is sampled at
        ``max(32, steps // 4)`` points per ray to bracket the shell
        crossings, each then refined (64 brackets give the image of 512
        to 1e-7).
    seed : int
        Seed of the sub-pixel jitter.
    opacity_correction : bool
        ``mode='report'`` only: give each shell the alpha
        ``volume_alpha(a, (L/N) / |n0 . v|, L/30)`` (n0 the base normal, v
        towards the camera, ``|n0 . v|`` floored at 0.05 as in the shader),
        the shells that converge to ``mode='volume'`` as N grows.

    Returns
    -------
    (height, width, 4) float32
        Display-encoded RGBA, top row first, alpha = coverage.

    Raises
    ------
    ValueError
        On a bad argument, or a fur node that is not a uv_sphere.
    """
    width = _check_int("width", width, 1, 16384)
    height = _check_int("height", height, 1, 16384)
    if not isinstance(time, (int, float, np.integer, np.floating)) or not math.isfinite(time):
        raise ValueError(f"time must be a finite number of seconds, got {time!r}")
    if mode not in MODES:
        raise ValueError(f"mode must be one of {', '.join(MODES)}, got {mode!r}")
    spp = _check_int("samples_per_pixel", samples_per_pixel, 1, 1024)
    k = math.isqrt(spp)
    if k * k != spp:
        raise ValueError(f"samples_per_pixel must be a square (1, 4, 9, 16, ...), got {spp}")
    steps = _check_int("steps", steps, 4, 1 << 16)
    seed = _check_int("seed", seed, 0)
    if not isinstance(opacity_correction, (bool, np.bool_)):
        raise ValueError(f"opacity_correction must be True or False, got {opacity_correction!r}")
    if fur_node.params.pattern != "report":
        raise ValueError(f"the CPU ground truth models the report's pattern only, got pattern={fur_node.params.pattern!r}"
                         " (the strand pattern is checked against its converged reference)")
    su = _setup(scene, fur_node, float(time))
    if mode == "volume":
        if layers is not None:
            raise ValueError(f"layers applies to mode='report' only; the volume has no layers, got {layers!r}")
        N = 0
        if opacity_correction:
            raise ValueError("opacity_correction applies to mode='report' only; the volume needs none")
    else:
        N = fur_node.n_layers if layers is None else _check_int("layers", layers, 1, 1024)
        if su.params.double_sided:
            raise ValueError("mode='report' models back-face culled shells; double_sided fur is not supported")

    o, d, t_far = _rays(scene, width, height, k, seed)
    bg = np.asarray(scene.bg_color, float)[:4]
    out = np.tile(bg, (len(o), 1))
    has_fur = su.length > 0.0 and (mode == "volume" or N > 1)
    # straight report shells end at (N-1)/N; bent ones and the volume within r + L
    r_out = su.radius + (su.length if (mode == "volume" or su.wind is not None) else
                         (N - 1) / max(N, 1) * su.length) if has_fur else su.radius
    t_in, t_out, hit_out = _sphere_hits(o, d, su.center, r_out)
    t_sk, _, hit_sk = _sphere_hits(o, d, su.center, su.radius)
    # the rasteriser clips at the near and far planes: rays start on the near plane
    hit_sk &= (t_sk >= 0.0) & (t_sk <= t_far)
    todo = np.nonzero(hit_out & (t_out > 0.0))[0]
    per = max(1, _SAMPLES_PER_CHUNK // max(steps if has_fur else 1, 1))
    for lo in range(0, len(todo), per):
        idx = todo[lo:lo + per]
        oo, dd = o[idx], d[idx]
        sk = hit_sk[idx]
        dst = _dst(su, oo, dd, t_sk[idx], sk, bg)
        if not has_fur:
            out[idx] = dst
            continue
        t0 = np.maximum(t_in[idx], 0.0)
        t1 = np.minimum(np.where(sk, t_sk[idx], t_out[idx]), t_far[idx])
        if mode == "volume":
            out[idx] = _volume_chunk(su, oo, dd, t0, np.maximum(t1, t0), dst, steps)
        elif su.wind is None:
            out[idx] = _report_chunk_straight(su, oo, dd, 0.0, t_sk[idx], sk, dst, N, opacity_correction)
        else:
            out[idx] = _report_chunk_wind(su, oo, dd, t0, np.maximum(t1, t0), dst, N,
                                          max(32, steps // 4), opacity_correction)
    if su.unsolved > _MAX_UNSOLVED * max(su.inverted, 1):
        raise ValueError(f"ground truth: the strands cross at wind_strength={su.params.wind_strength} "
                         f"({su.unsolved} of {su.inverted} fur samples have no unique strand); "
                         "use a weaker wind")

    img = out.reshape(height, width, spp, 4)
    if spp > 1:
        img = display_from_linear(linear_from_display(img).mean(axis=2))
    else:
        img = img[:, :, 0]
    return np.clip(img, 0.0, 1.0).astype(np.float32)
