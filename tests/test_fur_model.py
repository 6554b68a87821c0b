"""The fur model has one source: GLSL and numpy agree on the same inputs, and the shared constants are one number.

The GLSL side runs through probe shaders (tests/glsl/) that include the real
chunks from shaders/ and hand their results back by transform feedback.
"""
from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

from furscene.fur import constants, furmath, strand
from furscene.fur.params import FurParams
from furscene.fur.shading import fur_shade, fur_shade_hair
from furscene.io.imageio import DEFAULT_GAMMA
from furscene.io.resources import shader_dir
from furscene.render import variant
from furscene.render.glsl import assemble
from glsl_probe import feedback, probe_program, scene_lights, set_lighting

EPS32 = float(np.finfo(np.float32).eps)


# ------------------------------------------------------------ the strand's bend
def test_strand_bend_glsl_matches_numpy(gl, tmp_path):
    # tip angles around the series' threshold, small, moderate and saturated
    thetas = np.array([0.0, 1e-6, 0.5 * constants.THETA_SERIES, 0.999 * constants.THETA_SERIES,
                       constants.THETA_SERIES, 1.001 * constants.THETA_SERIES, 1e-3, 0.05, 0.3, 0.8,
                       1.2, constants.THETA_MAX])
    hs = np.linspace(0.0, 1.0, 31)
    T, H = (a.ravel() for a in np.meshgrid(thetas, hs, indexing="ij"))
    # the GPU sees float32 inputs: the numpy side takes the same rounded values
    T, H = T.astype(np.float32).astype(float), H.astype(np.float32).astype(float)
    S = np.sin(T * H).astype(np.float32).astype(float)
    OMC = (2.0 * np.sin(0.5 * T * H) ** 2).astype(np.float32).astype(float)
    program = probe_program(tmp_path, "fur_probe_strand.vert", variant.constant_defines(), ["v_out"])
    got = feedback(program, {0: np.stack([T, H, S, OMC], axis=1)}, 4)

    want_n, want_w = strand.bend_offsets(T, H)
    small = T < constants.THETA_SERIES
    safe = np.where(small, 1.0, T)
    sc_n, sc_w = np.where(small, H, S / safe), np.where(small, 0.5 * T * H * H, OMC / safe)
    want = np.stack([want_n, want_w, sc_n, sc_w], axis=1)
    # float32 precision: a few ulps of the value (sin and the division each round once;
    # llvmpipe's sin is within about 2 ulps), and an absolute floor of 1 ulp of 1 for zeros
    tol = 8.0 * EPS32 * np.abs(want) + EPS32
    bad = np.abs(got - want) > tol
    assert not bad.any(), (f"{int(bad.sum())} of {bad.size} differ, worst at theta={T[bad.any(1)][0]:.6g}, "
                           f"h={H[bad.any(1)][0]:.4g}: got {got[bad.any(1)][0]}, numpy {want[bad.any(1)][0]}")
    # the bend is really exercised: sideways offsets up to that of the saturated angle
    assert want_w.max() > 0.5


def test_strand_offset_is_bend_offsets_along_normal_and_wind():
    rng = np.random.default_rng(3)
    n = rng.normal(size=(50, 3))
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    p0 = n * 1.0
    wind = {"center": np.zeros(3), "radius": 1.0, "direction": np.array([1.0, 0.0, 0.0]), "strength": 1.5,
            "phase": 0.7, "wavenumber": 2.0}
    w, theta = strand.strand_bend(p0, n, wind)
    assert np.all((theta >= 0.0) & (theta < constants.THETA_MAX))
    along_n, along_w = strand.bend_offsets(theta, 0.6)
    off = furmath.strand_offset(p0, n, 0.6, 0.2, wind)
    np.testing.assert_allclose(off, 0.2 * (along_n[:, None] * n + along_w[:, None] * w), rtol=0, atol=1e-15)
    # the arc keeps its length: |offset| is the chord of an arc 0.6 L
    chord = np.where(theta > 1e-9, 2.0 * np.sin(0.5 * theta * 0.6) / np.maximum(theta, 1e-300), 0.6)
    np.testing.assert_allclose(np.linalg.norm(off, axis=1), 0.2 * chord, rtol=1e-12)


# ------------------------------------------------------------ lighting
def _assert_shading_matches(got, want, count, describe) -> np.ndarray:
    """The GLSL shading ``got`` equals numpy's ``want`` to 64 float32 ulps, and the samples light
    and shade (``describe(i)`` names the worst sample's inputs). Returns the tolerance."""
    assert np.isfinite(got).all()
    # float32 through ~40 operations, and pow(x, s) multiplies x's relative
    # rounding by s (40 ulps at s = 40): 64 ulps of the value, and a floor of
    # 64 ulps of the brightest channel for the sums that cancel to ~0
    tol = 64.0 * EPS32 * (np.abs(want) + np.abs(want).max())
    bad = np.abs(got - want) > tol
    i = int(np.argmax(np.abs(got - want).max(axis=1)))
    assert not bad.any(), (f"{int(bad.any(1).sum())} of {count} samples differ; worst: got {got[i]}, "
                           f"numpy {want[i]} ({describe(i)})")
    # the samples cover what the shading does: lit and unlit, highlights, the spot's cone
    assert (want.max(axis=1) > 5.0 * want.min(axis=1)).any() and (got.max() > 0.5)
    return tol


@pytest.mark.parametrize("shininess", [1.0, 40.0])
def test_lighting_glsl_matches_numpy(gl, tmp_path, shininess):
    rng = np.random.default_rng(11)
    count = 4000
    n = rng.normal(size=(count, 3))
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    pos = rng.uniform(-1.0, 1.0, size=(count, 3))
    h = rng.uniform(0.0, 1.0, count)
    lean = np.where(rng.random(count) < 0.5, 0.0, rng.uniform(0.0, 0.3, count))
    n, pos, h, lean = (a.astype(np.float32).astype(float) for a in (n, pos, h, lean))
    material = FurParams(base_color=(0.1, 0.05, 0.02), tip_color=(0.9, 0.7, 0.4), ambient=0.1, diffuse=0.9,
                         specular=0.4, shininess=shininess, shadow=0.6)
    lights, ambient, cam = scene_lights(), np.array([0.05, 0.04, 0.03]), np.array([0.3, 0.5, 4.0])
    program = probe_program(tmp_path, "fur_probe_shade.vert",
                             {**variant.constant_defines(), "FUR_N_LIGHTS": lights.count}, ["v_out"])
    set_lighting(program, lights, material, ambient, cam)
    got = feedback(program, {0: n, 1: pos, 2: np.stack([h, lean], axis=1)}, 3)
    want = fur_shade(n, pos, h, lean, material=material, lights=lights, ambient_light=ambient, cam_pos=cam)
    _assert_shading_matches(got, want, count, lambda i: f"n={n[i]}, h={h[i]:.3f}, lean_var={lean[i]:.3f}")


@pytest.mark.parametrize("shading, shift, deep", [("kajiya-kay", (0.1, -0.1), False), ("kajiya-kay", (-0.3, 0.25), False),
                                                  ("blinn-phong", (0.1, -0.1), False), ("kajiya-kay", (0.1, -0.1), True),
                                                  ("blinn-phong", (0.1, -0.1), True)])
def test_strand_lighting_glsl_matches_numpy(gl, tmp_path, shading, shift, deep):
    """Kajiya-Kay's and (for the strand pattern) Blinn-Phong's shading with the skin's horizon, and with the
    coat's deep shadow (FUR_DEPTH)."""
    rng = np.random.default_rng(12)
    count = 4000
    n, t, skin = (rng.normal(size=(count, 3)) for _ in range(3))
    n, t, skin = (a / np.linalg.norm(a, axis=1, keepdims=True) for a in (n, t, skin))
    pos = rng.uniform(-1.0, 1.0, size=(count, 3))
    h = rng.uniform(0.0, 1.0, count)
    n, t, skin, pos, h = (a.astype(np.float32).astype(float) for a in (n, t, skin, pos, h))
    material = FurParams(base_color=(0.1, 0.05, 0.02), tip_color=(0.9, 0.7, 0.4), ambient=0.1, diffuse=0.9,
                         specular=0.4, shininess=40.0, shadow=0.6, highlight_shift=shift[0],
                         highlight2_shift=shift[1], specular2=0.7, shininess2=6.0)
    lights, ambient, cam = scene_lights(), np.array([0.05, 0.04, 0.03]), np.array([0.3, 0.5, 4.0])
    defines = {**variant.constant_defines(), "FUR_N_LIGHTS": lights.count, "FUR_STRANDS": 1}
    if shading == "kajiya-kay":
        defines["FUR_KAJIYA_KAY"] = 1
    # a made-up profile that is not linear in h (the coat's own: test_depth.py)
    depth = (1.0 - np.linspace(0.0, 1.0, constants.DEPTH_SAMPLES)) ** 2 if deep else None
    if deep:
        defines["FUR_DEPTH"] = 1
    program = probe_program(tmp_path, "fur_probe_shade_hair.vert", defines, ["v_out"])
    set_lighting(program, lights, material, ambient, cam)
    for name in ("highlight_shift", "highlight2_shift", "specular2", "shininess2", "rim"):
        program.set_uniform(f"u_{name}", getattr(material, name))
    for i, share in enumerate(depth if deep else ()):
        program.set_uniform(f"u_depth[{i}]", float(share))
    got = feedback(program, {0: n, 1: pos, 2: np.stack([h, np.zeros(count)], axis=1), 3: t, 4: skin}, 3)
    kw = dict(material=material, lights=lights, ambient_light=ambient, cam_pos=cam, skin=skin, depth=depth)
    want = fur_shade_hair(n, t, pos, h, **kw) if shading == "kajiya-kay" else fur_shade(n, pos, h, 0.0, **kw)
    tol = _assert_shading_matches(got, want, count, lambda i: f"n={n[i]}, t={t[i]}, h={h[i]:.3f}")
    # the horizon matters here: without it numpy's shading differs
    shade = fur_shade_hair if shading == "kajiya-kay" else (lambda n, t, pos, h, **k: fur_shade(n, pos, h, 0.0, **k))
    other = shade(n, t, pos, h, **{**kw, "skin": None, "depth": None})
    assert (np.abs(other - want) > tol).any(1).mean() > 0.2
    if deep:   # and so does the deep shadow
        linear = shade(n, t, pos, h, **{**kw, "depth": None})
        assert (np.abs(linear - want) > tol).any(1).mean() > 0.2


# ------------------------------------------------------------ shared constants
def _fur_sources():
    """Every fur stage with the defines its program is built with."""
    p = FurParams()
    fur = variant.shader_defines(p, "uv", skin=False)
    yield variant.VERTEX_SHADER, fur
    yield variant.FRAGMENT_SHADER, fur
    yield variant.MARCH_FRAGMENT_SHADER, fur
    yield variant.FIN_VERTEX_SHADER, variant.shader_defines(p, "uv", skin=False, fin=True)
    yield variant.POLYGON_FRAGMENT_SHADER, variant.polygon_defines(1)


_DEFINE = re.compile(r"^#define (\w+) (\S+)$", re.MULTILINE)


def test_shader_constants_are_the_python_values():
    used = set()
    for stage, defines in _fur_sources():
        text = assemble(stage, defines).text
        emitted = dict(_DEFINE.findall(text))
        for name, value in constants.SHADER_CONSTANTS.items():
            assert name in emitted, f"{stage}: no #define {name}"
            if isinstance(value, constants.Uint32):     # a uint literal: exactly the Python integer
                assert emitted[name].endswith("u") and int(emitted[name][:-1], 0) == value, (stage, name)
            else:  # the literal as GLSL reads it (float32) is the Python value rounded to float32
                assert np.float32(float(emitted[name])) == np.float32(value), (stage, name, emitted[name], value)
            if re.search(rf"\b{name}\b", text.split("#line 2 0", 1)[1]):
                used.add(name)
    unused = set(constants.SHADER_CONSTANTS) - used
    assert not unused, f"defined but used by no shader: {unused}"
    assert constants.DISPLAY_GAMMA == DEFAULT_GAMMA            # the file codec's encoding is the shaders'
    assert constants.THETA_MAX < math.pi / 2                    # a strand never bends into the skin


# the literals a constant replaced: none may come back into shader code
# (1e-4 and 1e-6 also serve other purposes in the shaders, so they are not scanned)
_NUM = r"(?<![\w.\-])"
_LITERALS = {"FUR_PI": _NUM + r"3\.14159", "FUR_THETA_MAX": _NUM + r"1\.40*\b", "FUR_DISPLAY_GAMMA": _NUM + r"2\.20*\b",
             "FUR_REPORT_LAYERS": _NUM + r"30(\.0*)?\b", "FUR_NORMALIZE_MIN_LEN2": _NUM + r"1e-24\b",
             "FUR_VOLUME_MIN_COS": _NUM + r"0\.050*\b", "FUR_AA_PHASE_DAMPING": r"(?<![\w.])-?0\.180*\b",
             "FUR_LEAN_VAR_UV": _NUM + r"0\.6250*\b", "FUR_LEAN_VAR_SOLID": _NUM + r"(1\.0* */ *6\.0*\b|0\.1666)",
             "FUR_MARCH_MIN_TRANSMITTANCE": _NUM + r"(1\.0* */ *)?512(\.0*)?\b",
             "FUR_HASH_MUL_A": r"(?i)0x7feb352d", "FUR_HASH_MUL_B": r"(?i)0x846ca68b",
             "FUR_CELL_KEY_X": r"(?i)0x8da6b343", "FUR_CELL_KEY_Y": r"(?i)0xd8163841", "FUR_CELL_KEY_Z": r"(?i)0xcb1ab31f",
             "FUR_HASH_PHASE_MUL": r"(?i)0x9e3779b9", "FUR_STRAND_SALT": r"(?i)0x5bd1e995",
             "FUR_UNDER_SALT": r"(?i)0x68e31da4", "FUR_SIN_TURNS_REFINE": _NUM + r"0\.2250*\b"}


def test_shader_code_has_no_copy_of_a_constant():
    assert set(_LITERALS) <= set(constants.SHADER_CONSTANTS)
    for f in sorted(shader_dir().iterdir()):
        code = re.sub(r"//[^\n]*", "", f.read_text())
        for name, literal in _LITERALS.items():
            m = re.search(literal, code)
            assert m is None, f"{f.name}: literal {m.group(0)!r} in code; use {name} (furscene/fur/constants.py)"


def test_missing_constants_fail_with_a_clear_message(gl):
    from furscene.render._pyrender import ShaderCompileError

    with pytest.raises(ShaderCompileError, match="fur constants missing"):
        gl.program_cache.get_fur_program(variant.VERTEX_SHADER, variant.FRAGMENT_SHADER, {"FUR_N_LIGHTS": 1})


def test_every_program_takes_its_defines_from_variant():
    # post and polygon defines come from the one module too
    assert variant.post_defines(2, True, False, 32, 5) == {"POST_MAX_TAPS": 32, "POST_PASS": 2, "POST_EDGES": 1,
                                                           "POST_LINEAR": 0, "POST_TAPS": 5}
    with pytest.raises(ValueError, match="post stage must be 1 or 2"):
        variant.post_defines(3, False, False, 32, 5)
    for bad in (33, -1, 2.0, True):
        with pytest.raises(ValueError, match="post taps must be an integer"):
            variant.post_defines(1, False, False, 32, bad)
    assert variant.polygon_defines(20)["FUR_N_LIGHTS"] == 8
    src = "\n".join(p.read_text() for p in (Path(variant.__file__).parent).glob("*.py") if p.name != "variant.py")
    assert '"POST_PASS"' not in src and '{"FUR_N_LIGHTS"' not in src
