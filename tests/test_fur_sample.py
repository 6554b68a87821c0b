"""One fur sample: the GLSL sample both fur stages call equals its numpy twin, and the march equals the shells.

The GLSL side is shaders/fur_sample_pars_fragment.glsl run by the probe
tests/glsl/fur_probe_sample.vert (transform feedback) over random grids of
inputs; the numpy side is furscene.fur.sample.
"""
from __future__ import annotations

import numpy as np
import pytest

from furscene.fur import constants, furmath, sample, strands
from furscene.fur.depth import depth_profile, uses_depth
from furscene.fur.domain import DOMAIN_ROTATION, domain_point
from furscene.fur.params import FurParams
from furscene.fur.shading import safe_normalize
from furscene.render import variant
from furscene.render.pattern import set_pattern_uniforms
from glsl_probe import feedback, probe_program, scene_lights, set_lighting

EPS32 = float(np.finfo(np.float32).eps)
OUTPUTS = [("o_sample", 4), ("o_lean", 3), ("o_filter", 4), ("o_to_uv", 2), ("o_normal", 4), ("o_color", 3),
           ("o_height", 2), ("o_cos", 2), ("o_jitter", 4)]
LAYERS = 16
COUNT = 3000


def _f32(a):
    """The value the GPU sees (its inputs are float32)."""
    return np.asarray(a, np.float32).astype(float)


def _unit(v):
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def _inputs(rng, solid: bool):
    """Random sample inputs; derivatives log-uniform so that AA weights and footprints span (0, 1)."""
    n = _unit(rng.normal(size=(COUNT, 3)))
    t = _unit(np.cross(n, _unit(rng.normal(size=(COUNT, 3)))))
    b = np.cross(n, t)
    scale = 10.0 ** rng.uniform(-4.5, -1.5, (COUNT, 1))
    x = dict(
        st=rng.uniform(0.0, 1.0, (COUNT, 2)), f=rng.uniform(40.0, 400.0, COUNT),
        h=rng.integers(0, LAYERS, COUNT) / LAYERS,
        duv=rng.normal(size=(COUNT, 4)) * scale, px=rng.normal(size=(COUNT, 3)) * scale,
        py=rng.normal(size=(COUNT, 3)) * scale, n=n, t=t, b=b, q=rng.uniform(-1.0, 1.0, (COUNT, 3)),
        view=np.stack([rng.uniform(0.05, 1.0, COUNT), rng.uniform(0.05, 1.0, COUNT),
                       10.0 ** rng.uniform(-2.0, 0.0, COUNT), np.zeros(COUNT)], 1),
        bend=np.concatenate([_unit(rng.normal(size=(COUNT, 3))), rng.uniform(0.0, 1.2, (COUNT, 1))], 1),
        pos=rng.uniform(-1.0, 1.0, (COUNT, 3)),
        fur_map=np.stack([rng.uniform(0.2, 1.0, COUNT), rng.uniform(0.0, 1.0, COUNT)], 1))
    if solid:   # a hair period in q is 2 pi^2 / f: derivatives of q a share of it
        x["px"] *= 30.0
        x["py"] *= 30.0
    return {k: _f32(v) for k, v in x.items()}


_MODEL = np.array([[0.9, -0.3, 0.2, 0.1], [0.35, 1.1, -0.1, -0.2], [-0.15, 0.2, 1.2, 0.3], [0.0, 0.0, 0.0, 1.0]])


def _run(gl, tmp_path, params: FurParams, space: str, x, maps: bool):
    """The probe's outputs for params' sample defines, as the renderer builds them."""
    from OpenGL import GL

    lights, ambient, cam = scene_lights(), np.array([0.05, 0.04, 0.03]), np.array([0.3, 0.5, 4.0])
    defines = {**variant.shader_defines(params, space, skin=False, n_lights=lights.count)}
    for k in ("FUR_WIND", "FUR_BEND", "FUR_LEAN", "FUR_JITTER"):
        defines.pop(k, None)       # the vertex stage's
    if maps:
        defines.update(FUR_LENGTH_MAP=1, FUR_DENSITY_MAP=1)
    program = probe_program(tmp_path, "fur_probe_sample.vert", defines, [name for name, _ in OUTPUTS])
    set_lighting(program, lights, params, ambient, cam)
    set_pattern_uniforms(program, params)
    set_ = program.set_uniform
    set_("u_softness", params.softness)
    set_("u_layers", LAYERS)
    set_("u_length", 0.07)
    set_("u_radius_world", 1.3)
    set_("u_tilt", params.tilt)
    set_("u_model", _MODEL)
    set_("u_normal_matrix", np.linalg.inv(_MODEL[:3, :3]).T)
    if "FUR_NOISE" in defines:
        GL.glActiveTexture(GL.GL_TEXTURE0)
        GL.glBindTexture(GL.GL_TEXTURE_2D, gl.resources.noise_texture(params.frequency, params.seed))
        set_("u_noise", 0)
        set_("u_noise_jitter", params.noise_jitter)
        set_("u_noise_freq_var", params.noise_frequency_variation)
    if params.aa:
        GL.glActiveTexture(GL.GL_TEXTURE1)
        GL.glBindTexture(GL.GL_TEXTURE_2D, gl.resources.coverage_texture(LAYERS, params.softness, space))
        GL.glActiveTexture(GL.GL_TEXTURE0)
        set_("u_coverage", 1)
    attributes = {0: np.concatenate([x["st"], x["f"][:, None], x["h"][:, None]], 1), 1: x["duv"], 2: x["px"],
                  3: x["py"], 4: x["n"], 5: x["t"], 6: x["b"], 7: x["q"], 8: x["view"], 9: x["bend"],
                  10: x["pos"]}
    if maps:
        attributes["v_fur_map"] = x["fur_map"]
    try:
        out = feedback(program, attributes, sum(k for _, k in OUTPUTS))
    finally:
        # leave no texture bound: the renderer restores its caller's bindings after a frame, and a
        # cached texture it evicts meanwhile would be a deleted name to bind
        for unit in (1, 0):
            GL.glActiveTexture(GL.GL_TEXTURE0 + unit)
            GL.glBindTexture(GL.GL_TEXTURE_2D, 0)
    got, i = {}, 0
    for name, k in OUTPUTS:
        got[name] = out[:, i:i + k]
        i += k
    # the strands' deep shadow takes the coat's own profile (uploaded by set_pattern_uniforms)
    lighting = dict(material=params, lights=lights, ambient_light=ambient, cam_pos=cam,
                    depth=depth_profile(params) if uses_depth(params) else None)
    return got, lighting


def _want(params: FurParams, space: str, x, maps: bool, lighting, alpha_only=False):
    """The numpy twin's values of every probe output (``alpha_only``: the sample's alpha alone)."""
    pattern = params.pattern
    l = x["fur_map"][:, 0] if maps else None
    ux, uy = x["duv"][:, :2], x["duv"][:, 2:]
    h_s = sample.pattern_height(x["h"], pattern, l)
    common = dict(pattern=pattern, softness=params.softness, length_fraction=l, strand=sample.strand_kwargs(params))
    if space == "solid":
        n_obj = safe_normalize(x["n"] @ _MODEL[:3, :3], x["n"])      # transpose(M) n
        alpha, lean, val, under = sample.sample_solid(
            x["q"], domain_point(n_obj), x["f"], h_s, x["view"][:, 2], x["t"], x["b"], x["n"],
            obj_to_world=_MODEL[:3, :3], grad_to_world=np.linalg.inv(_MODEL[:3, :3]).T, **common)
        if alpha_only:
            return alpha
        footprint = sample.footprint_solid(x["px"], x["py"], np.sqrt(params.strand_density))
        per_uv = np.zeros(COUNT)
        aa = sample.aa_solid(x["px"], x["py"], x["f"])
        period = sample.period_solid(x["f"], 1.3)
    else:
        alpha, lean, val, under = sample.sample_uv(x["st"], x["f"], h_s, x["view"][:, 2], x["t"], x["b"], **common)
        if alpha_only:
            return alpha
        footprint = sample.footprint_uv(ux, uy, strands.strand_cells_uv(params.strand_density))
        per_uv = sample.uv_scale(x["px"], x["py"], ux, uy)
        aa = sample.aa_uv(ux, uy, x["f"])
        period = sample.period_uv(x["f"], per_uv)
    if pattern != "strands":
        footprint = np.zeros(COUNT)
    rho = sample.parallax(x["view"][:, 0], period, 0.07) if params.aa else np.zeros(COUNT)
    aa = aa if params.aa else None
    cov = sample.coverage(alpha, x["h"], layers=LAYERS, aa=aa, rho=rho, softness=params.softness, space=space,
                          volume=params.opacity_mode == "volume", cos_path=x["view"][:, 1],
                          density=x["fur_map"][:, 1] if maps else None)
    normal, lean_var = sample.shading(x["n"], lean, aa, pattern=pattern, tilt=params.tilt, space=space)
    color = sample.shade_sample(normal, lean_var, x["n"], x["bend"], x["pos"], x["h"], under,
                                kajiya_kay=params.hair_shading == "kajiya-kay", strands_skin=pattern == "strands",
                                under_color=params.undercoat_color if params.undercoat_density > 0 else None,
                                **lighting)
    if params.pattern == "report" and params.noise:
        noise = _noise_lookup(params)
        kw = dict(jitter=params.noise_jitter, freq_var=params.noise_frequency_variation)
        if space == "solid":
            pj, f_local = sample.jitter_solid(x["q"], x["n"], x["f"], noise, **kw)
        else:
            pj, f_local = sample.jitter_uv(x["st"], x["f"], noise, **kw)
            pj = np.concatenate([pj, np.zeros((COUNT, 1))], 1)
    else:
        pj, f_local = (x["q"] if space == "solid" else np.concatenate([x["st"], np.zeros((COUNT, 1))], 1)), x["f"]
    return {"o_cos": np.stack([sample.view_cos(x["bend"][:, :3], x["n"]), sample.path_cos(x["bend"][:, :3], x["n"])], 1),
            "o_jitter": np.concatenate([pj, f_local[:, None]], 1),
            "o_sample": np.stack([alpha, val, under, cov], 1), "o_lean": lean,
            "o_filter": np.stack([footprint, np.zeros(COUNT) if aa is None else aa, per_uv, rho], 1),
            "o_to_uv": sample.world_to_uv(x["bend"][:, :3], x["px"], x["py"], ux, uy),
            "o_normal": np.concatenate([normal, lean_var[:, None]], 1), "o_color": color,
            "o_height": np.stack([h_s, sample.strand_height(x["h"], l)], 1)}


def _ties(params, space, x, maps):
    """Samples where the strands are discontinuous: two hairs' pick scores tie within float32's rounding of
    the point, so that either hair is right (numpy's alpha jumps by more than the alpha's tolerance, 5e-3,
    when the point moves by 1e-7 of a unit, about float32's rounding of it; the report's pattern is continuous)."""
    tie = np.zeros(COUNT, bool)
    if params.pattern != "strands":
        return tie
    base = _want(params, space, x, maps, None, alpha_only=True)
    key = "q" if space == "solid" else "st"
    for axis in range(x[key].shape[1]):
        for step in (-1e-7, 1e-7):
            moved = dict(x)
            moved[key] = x[key].copy()
            moved[key][:, axis] += step
            tie |= np.abs(_want(params, space, moved, maps, None, alpha_only=True) - base) > 5e-3
    return tie


def _noise_lookup(params):
    """The noise texture's GL_LINEAR, GL_REPEAT lookup as uploaded (RGBA16F, alpha 1)."""
    from furscene.eval.groundtruth_formulas import sample_noise
    from furscene.fur.noise import noise_texture

    tex = noise_texture(params.frequency, params.seed)
    rgba = np.ones(tex.shape[:2] + (4,))
    rgba[..., :3] = tex.astype(np.float16)
    return lambda s, t: sample_noise(rgba, np.ravel(s), np.ravel(t)).reshape(np.shape(s) + (4,))


_CASES = {
    "report uv, AA, tilt, volume, maps": (dict(pattern="report", aa=True, opacity="volume"), "uv", True),
    "report solid, AA, tilt, volume, maps": (dict(pattern="report", aa=True, opacity="volume"), "solid", True),
    "report uv, no AA, no tilt, no noise": (dict(pattern="report", tilt=0.0, noise=False), "uv", False),
    "strands uv, clumps, undercoat, maps": (dict(clumping=0.6, undercoat_density=2.0, strand_wave=0.2), "uv", True),
    "strands solid, clumps, undercoat": (dict(clumping=0.6, undercoat_density=2.0), "solid", False),
    "strands uv, Blinn-Phong": (dict(shading="blinn-phong"), "uv", False),
    "strands uv, full soft rim": (dict(rim=1.0), "uv", False),
}


@pytest.mark.parametrize("case", list(_CASES))
def test_fur_sample_glsl_matches_numpy(gl, tmp_path, case):
    kw, space, maps = _CASES[case]
    params = FurParams(layers=LAYERS, fur_space=space, base_color=(0.1, 0.05, 0.02), tip_color=(0.9, 0.7, 0.4),
                       strand_density=400.0, **kw)
    x = _inputs(np.random.default_rng(sorted(_CASES).index(case)), space == "solid")
    got, lighting = _run(gl, tmp_path, params, space, x, maps)
    want = _want(params, space, x, maps, lighting)
    tie = _ties(params, space, x, maps)
    assert tie.mean() < 0.002, (case, int(tie.sum()))
    for name, _ in OUTPUTS:
        g, w = got[name], want[name]
        assert np.isfinite(g).all(), f"{case}: {name} not finite"
        err = np.where(tie[:, None], 0.0, np.abs(g - w))
        if name == "o_to_uv":
            # solving the 2x2 metric: float32's rounding grows with its condition g11 g22 / det (up to 1e6
            # at the relative threshold, where the two sides may even disagree on degeneracy)
            px, py = x["px"], x["py"]
            g11, g12, g22 = (np.einsum("ij,ij->i", a, b) for a, b in ((px, px), (px, py), (py, py)))
            cond = g11 * g22 / np.maximum(g11 * g22 - g12 * g12, 1e-300)
            tol = 64.0 * EPS32 * cond[:, None] * (np.abs(w) + 1.0)
            bad = err > tol
        elif name == "o_filter":
            # a handful of float32 operations on derivatives (1 - exp(-k w^2) cancels for small w:
            # an absolute floor, the weights are in [0, 1])
            bad = err > 64.0 * EPS32 * (np.abs(w) + 1.0)
        elif name == "o_jitter":
            # the GPU's bilinear filter weighs the noise's texels with 8-bit fractions (llvmpipe): the
            # lookup is within 2/256 of the noise's [0, 1] range, times the jitter's amplitude J (solid:
            # the blend's restored spread, up to sqrt(3)); the local frequency likewise
            J = params.noise_jitter * 2.0 * np.pi / x["f"]
            if space == "solid":
                aw = np.abs(domain_point(x["n"]))
                aw /= aw.sum(-1, keepdims=True)
                J = J * np.pi / np.sqrt(np.einsum("ij,ij->i", aw, aw))
            tol = np.concatenate([np.repeat((2.0 / 256.0 * J)[:, None], 3, 1),
                                  (2.0 / 256.0 * params.noise_frequency_variation * x["f"])[:, None]], 1)
            bad = err > tol + 64.0 * EPS32 * (np.abs(w) + 1.0)
        else:
            top, q999 = _TOL[name]
            assert np.quantile(err, 0.999) <= q999, (case, name, np.quantile(err, 0.999, axis=0))
            bad = err > top
        i = int(np.argmax(bad.any(axis=1)))
        assert not bad.any(), (f"{case}: {name}: {int(bad.any(1).sum())} of {COUNT} differ, e.g. got {g[i]}, "
                               f"numpy {w[i]} at uv {x['st'][i]}, q {x['q'][i]}, h {x['h'][i]}")
    # the inputs exercise the sample: hairs and gaps, AA from none to full, lit and unlit
    alpha = want["o_sample"][:, 0]
    assert (alpha > 0.9).mean() > 0.02 and (alpha < 0.1).mean() > 0.1, case
    if params.aa:
        aa = want["o_filter"][:, 1]
        assert (aa < 0.05).mean() > 0.1 and (aa > 0.9).mean() > 0.1, case
    assert np.ptp(want["o_color"]) > 0.3, case
    if kw.get("rim"):
        # the soft rim shows in the colour the two sides agree on: without it numpy's differs
        flat = _want(params.replace(rim=0.0), space, x, maps, {**lighting, "material": params.replace(rim=0.0)})
        assert (np.abs(flat["o_color"] - want["o_color"]) > 2e-2).any(1).mean() > 0.05, case


# (all, 99.9 % of the samples) within these absolute errors, for values of order 1: float32's rounding
# through the pattern. The report's sin(2 f s) at up to 800 rad carries its argument's ulp (6e-5), which
# the lowest layer's smoothstep (slope 1 / ((softness - 1) h) = 40) multiplies; the strands' lattice
# coordinates st * cells likewise, and the undercoat's share divides by the total alpha (large where it
# is small). A strand's rounded normal sqrt(1 - |side|^2) magnifies its side's error near the rim.
_TOL = {"o_sample": (5e-3, 1e-3), "o_lean": (1e-3, 3e-4), "o_normal": (2e-3, 1e-3), "o_color": (2e-3, 1e-3),
        "o_height": (1e-6, 1e-6), "o_cos": (1e-6, 1e-6)}


# ------------------------------------------------------------ the sample's constants
def test_lean_variances_are_the_gradients_mean_square():
    # AA's widened highlight: E|grad|^2 of each fur function's normalised gradient over its period
    a = (np.arange(256) + 0.5) * (2.0 * np.pi / 256)
    A, B = (g.ravel() for g in np.meshgrid(a, a, indexing="ij"))
    _, grad = furmath.fur_value_uv(A / 2.0, B, 1.0)                  # phases 2 f s = A, f t = B
    assert np.mean(np.sum(grad ** 2, -1)) == pytest.approx(constants.LEAN_VAR_UV, rel=1e-9)
    p = np.stack(np.meshgrid(a[::8], a[::8], a[::8], indexing="ij"), -1).reshape(-1, 3)
    q = np.pi * p @ DOMAIN_ROTATION      # the lattice's phases a R q = p, a = f / pi
    _, grad3 = furmath.fur_value_solid(q, 1.0)
    assert np.mean(np.sum(grad3 ** 2, -1)) == pytest.approx(constants.LEAN_VAR_SOLID, rel=1e-9)
    assert constants.LEAN_VAR_SOLID != constants.LEAN_VAR_UV    # the march once used the UV one for solid fur


def test_aa_weight_is_the_pixel_filters_loss():
    # a sinusoid of w radians per pixel through a Gaussian of sigma 0.6 px keeps exp(-(sigma w)^2 / 2)
    w = np.linspace(0.0, 6.0, 61)
    px = np.linspace(-6.0, 6.0, 4001)
    g = np.exp(-0.5 * (px / constants.AA_FILTER_SIGMA) ** 2)
    kept = np.array([np.sum(g * np.cos(wi * px)) / np.sum(g) for wi in w])
    np.testing.assert_allclose(sample.aa_weight(w), 1.0 - kept, atol=1e-9)
