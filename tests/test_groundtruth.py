"""The ray-traced ground truth of the furry sphere (furscene.eval.groundtruth).

- its pieces against first principles: volume_alpha's limits and
  composition, the strand inversion against strand_offset, the noise
  lookup at texel centres, the analytic sphere frame against uv_sphere;
- ``mode="report"`` against the GPU's shells (same N, same scene): the
  skin alone, the shells without and with wind, the silhouette coverage;
- ``mode="volume"`` has no N, differs from the report's plain shells, and
  the opacity-corrected shells approach it as N grows;
- bad input fails with a one-line ValueError.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.ndimage import binary_erosion

from furscene.fur import furmath
from furscene.eval.groundtruth import (render_sphere_reference, sample_noise, sphere_frame, strand_base,
                                  volume_alpha)
from furscene.geometry.meshdata import MeshData
from furscene.eval.metrics import flip_error
from furscene.fur.noise import noise_texture
from furscene.fur.params import FurParams
from furscene.geometry.primitives import utah_teapot, uv_sphere
from furscene.render.scene import default_scene

W, H = 96, 72
TIME = 0.3
# Shell-vs-ray-trace FLIP bound. Measured at 96x72 on llvmpipe with
# uv_sphere(1, 128, 64), noise on: 0.0172 (N=16, no wind), 0.0167 (N=16,
# wind), 0.0156 (N=30). The residue sits on the silhouette ring and at a
# few pixels where the tilt's gradient changes sign: the GPU interpolates
# texture coordinates over flat triangles, the ray tracer hits the true
# sphere, and at grazing angles that shifts the hair pattern. Wrong inputs
# land well above it: 4 more layers 0.039, another noise seed 0.073,
# another wind time 0.058 (asserted below, so the bound discriminates).
FLIP_SHELLS = 0.025


@pytest.fixture(scope="module")
def fine_sphere() -> MeshData:
    # finely tessellated, so rasterised and analytic spheres differ little
    return uv_sphere(1.0, 128, 64)


def fur(**kw) -> FurParams:
    # the GPU's analytic anti-aliasing approximates the truth; compare without it
    return FurParams(aa=False, pattern="report", **kw)   # the ground truth is of the report's function


# ------------------------------------------------------------------ pieces
def test_volume_alpha_limits_and_precision():
    assert volume_alpha(0.0, 1.0, 1.0) == 0.0
    assert volume_alpha(1.0, 1e-9, 1.0) == 1.0
    assert volume_alpha(1.0, 0.0, 1.0) == 0.0
    assert volume_alpha(0.0, 0.0, 1.0) == 0.0
    a = np.linspace(0.0, 1.0, 11)
    np.testing.assert_allclose(volume_alpha(a, 2.0, 2.0), a, atol=1e-15)
    # small alphas keep their digits (1 - (1 - a) ** r loses them)
    tiny = volume_alpha(1e-12, 0.5, 1.0)
    assert abs(tiny - 5e-13) < 1e-24
    # huge steps saturate without NaN
    assert volume_alpha(0.5, 1e6, 1.0) == 1.0
    with pytest.raises(ValueError, match="ds0 must be"):
        volume_alpha(0.5, 1.0, 0.0)


def test_volume_alpha_composes_over_steps():
    # two steps of ds/2 through the same fur are one step of ds
    a = np.array([0.0, 1e-6, 0.1, 0.5, 0.9, 0.999999])
    half = volume_alpha(a, 0.3, 1.0)
    np.testing.assert_allclose(1.0 - (1.0 - half) ** 2, volume_alpha(a, 0.6, 1.0), rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize("strength", [0.0, 0.8, 5.0])
def test_strand_base_inverts_strand_offset(strength):
    rng = np.random.default_rng(7)
    n0 = rng.normal(size=(5000, 3))
    n0 /= np.linalg.norm(n0, axis=1, keepdims=True)
    h = rng.random(5000)
    R, L = 1.3, 0.1
    c = np.array([0.2, -0.1, 0.4])
    d = np.array([1.0, 0.0, 0.35]) / np.linalg.norm([1.0, 0.0, 0.35])
    wind = dict(center=c, radius=R, direction=d, strength=strength, phase=1.3, wavenumber=3.0)
    p = c + R * n0 + furmath.strand_offset(c + R * n0, n0, h, L, wind)
    u, hh, res = strand_base(p, c, R, L, wind)
    assert np.abs(u - n0).max() < 1e-7
    assert np.abs(hh - h).max() < 1e-6
    assert res.max() < 1e-7 * L
    # bounded: one iteration is not enough with wind (the test can fail)
    if strength > 0:
        _, _, res1 = strand_base(p, c, R, L, wind, iterations=1)
        assert res1.max() > 1e-4 * L


def test_sample_noise_texel_centres_and_wrap():
    tex = np.asarray(noise_texture(300.0, 0), float)
    size = tex.shape[0]
    i, j = np.array([0, 5, size - 1]), np.array([3, 0, size - 1])
    s, t = (i + 0.5) / size, (j + 0.5) / size
    np.testing.assert_allclose(sample_noise(tex, s, t), tex[j, i], atol=1e-12)
    np.testing.assert_allclose(sample_noise(tex, s + 1.0, t - 2.0), tex[j, i], atol=1e-9)
    # half-way between two texels along s: their mean (GL_LINEAR)
    mid = sample_noise(tex, np.array([(5 + 1.0) / size]), np.array([(3 + 0.5) / size]))[0]
    np.testing.assert_allclose(mid, 0.5 * (tex[3, 5] + tex[3, 6]), atol=1e-12)
    # across the seam with GL_REPEAT
    edge = sample_noise(tex, np.array([0.0]), np.array([(3 + 0.5) / size]))[0]
    np.testing.assert_allclose(edge, 0.5 * (tex[3, 0] + tex[3, size - 1]), atol=1e-12)


def test_sphere_frame_matches_uv_sphere():
    m = uv_sphere(1.0, 24, 12)
    interior = (m.uvs[:, 1] > 0.0) & (m.uvs[:, 1] < 1.0)
    s, t, tan = sphere_frame(m.normals[interior])
    np.testing.assert_allclose(t, m.uvs[interior, 1], atol=1e-12)
    # the seam column s = 1 is the same direction as s = 0
    ds = np.abs(s - m.uvs[interior, 0])
    assert np.minimum(ds, 1.0 - ds).max() < 1e-12
    np.testing.assert_allclose(tan, m.tangents[interior, :3], atol=1e-12)


# ------------------------------------------------------------------ against the GPU
def test_skin_only_matches_gpu_exactly_without_tilt(gl, fine_sphere):
    scene, node = default_scene(fine_sphere, fur(layers=1, tilt=0.0), W, H)
    gl.resize(W, H)
    gpu = gl.render_rgba(scene)
    ref = render_sphere_reference(scene, node, W, H, mode="report")
    # same coverage, pixel for pixel, and the same lighting
    assert np.array_equal(gpu[..., 3] > 0.5, ref[..., 3] > 0.5)
    assert (ref[..., 3] > 0.5).sum() > 0.3 * W * H
    diff = np.abs(gpu - ref).max()
    # float32 GPU arithmetic and normals interpolated over 128 x 64 quads: 1.5e-3 measured
    assert diff < 5e-3, diff


def test_skin_only_matches_gpu_with_tilt(gl, fine_sphere):
    scene, node = default_scene(fine_sphere, fur(layers=1), W, H)
    gl.resize(W, H)
    gpu = gl.render_rgba(scene)
    ref = render_sphere_reference(scene, node, W, H, mode="report")
    assert np.array_equal(gpu[..., 3] > 0.5, ref[..., 3] > 0.5)
    # the tilt follows the hair gradient, whose sign flips on the hair
    # pattern's zero lines: a few pixels there differ. Measured 0.0068.
    assert flip_error(ref, gpu)[0] < 0.012


@pytest.mark.parametrize("wind", [False, True])
def test_report_mode_matches_gpu_shells(gl, fine_sphere, wind):
    N = 16
    params = fur(layers=N, wind=wind, noise=True)
    scene, node = default_scene(fine_sphere, params, W, H)
    gl.resize(W, H)
    gpu = gl.render_rgba(scene, time=TIME)
    ref = render_sphere_reference(scene, node, W, H, time=TIME, mode="report")
    assert np.isfinite(ref).all() and ref.dtype == np.float32 and ref.shape == (H, W, 4)
    flip, _ = flip_error(ref, gpu)
    assert flip < FLIP_SHELLS, flip
    # silhouette coverage: total coverage within 1 %, and the half-covered
    # outline differs on under 3 % of the covered pixels (measured 1.3 %)
    covered = gpu[..., 3] > 0.5
    assert abs(gpu[..., 3].sum() / ref[..., 3].sum() - 1.0) < 0.01
    assert (covered != (ref[..., 3] > 0.5)).sum() < 0.03 * covered.sum()
    # the bound tells wrong inputs apart
    wrong = render_sphere_reference(scene, node, W, H, time=TIME, mode="report", layers=N + 4)
    assert flip_error(wrong, gpu)[0] > FLIP_SHELLS
    node.params = params.replace(seed=1)
    wrong = render_sphere_reference(scene, node, W, H, time=TIME, mode="report", layers=N)
    assert flip_error(wrong, gpu)[0] > FLIP_SHELLS
    if wind:
        node.params = params
        wrong = render_sphere_reference(scene, node, W, H, time=TIME + 1.0, mode="report")
        assert flip_error(wrong, gpu)[0] > FLIP_SHELLS


# ------------------------------------------------------------------ the volume
def test_bent_shells_with_no_bend_are_the_straight_shells(fine_sphere):
    # the marched-and-refined crossings (wind on, strength 0) against the
    # analytic ray-sphere hits (wind off)
    w, h = 48, 36
    a_scene, a = default_scene(fine_sphere, fur(layers=12, wind=True, wind_strength=0.0), w, h)
    b_scene, b = default_scene(fine_sphere, fur(layers=12, wind=False), w, h)
    bent = render_sphere_reference(a_scene, a, w, h, mode="report")
    straight = render_sphere_reference(b_scene, b, w, h, mode="report")
    assert np.abs(bent - straight).max() < 1e-5


def test_volume_is_independent_of_layers_and_differs_from_report(fine_sphere):
    w, h = 64, 48
    scene, node = default_scene(fine_sphere, fur(layers=30, wind=False), w, h)
    vol = render_sphere_reference(scene, node, w, h, mode="volume", steps=128)
    node.params = node.params.replace(layers=7)
    assert np.array_equal(vol, render_sphere_reference(scene, node, w, h, mode="volume", steps=128))
    report = render_sphere_reference(scene, node, w, h, mode="report", layers=30)
    assert flip_error(vol, report)[0] > 0.04   # measured 0.083 at 96x72
    # both lie over the same opaque skin
    skin = render_sphere_reference(scene, node, w, h, mode="report", layers=1)[..., 3] == 1.0
    assert skin.sum() > 0.3 * w * h
    assert np.all(vol[skin, 3] == 1.0) and np.all(report[skin, 3] == 1.0)


def test_opacity_corrected_shells_converge_to_volume(fine_sphere):
    w, h = 64, 48
    scene, node = default_scene(fine_sphere, fur(wind=False), w, h)
    vol = render_sphere_reference(scene, node, w, h, mode="volume")
    skin = render_sphere_reference(scene, node, w, h, mode="report", layers=1)[..., 3] > 0.5
    inner = binary_erosion(skin, iterations=3)

    def err(N, corrected):
        img = render_sphere_reference(scene, node, w, h, mode="report", layers=N, opacity_correction=corrected)
        return flip_error(vol, img)[1][inner].mean()

    corrected = [err(N, True) for N in (8, 32, 128)]
    assert corrected[0] > corrected[1] > corrected[2]
    # inside the outline the corrected shells reach the volume (the floor
    # is at the silhouette, where single-sided shells miss the far fur)
    assert corrected[2] < 0.01
    # the plain shells do not converge: at 128 they are worse than at 32
    assert err(128, False) > 2.0 * corrected[2]


def test_opacity_correction_bounds_grazing_paths_as_the_shader_does():
    # shell.frag floors |n.v| at FUR_VOLUME_MIN_COS; the ground truth's
    # corrected shells must be those shells, also at grazing angles
    from types import SimpleNamespace

    from furscene.eval.groundtruth import _corrected
    from furscene.fur.constants import REPORT_LAYERS, VOLUME_MIN_COS

    N, a = 16, np.array([0.02, 0.02])
    su = SimpleNamespace(cam_pos=np.array([0.0, 0.0, 100.0]), length=0.2)
    n_w = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    pos = np.array([[0.2, 0.0, 0.0], [0.0, 0.0, 0.2]])   # |n.v| = 0.002 (grazing) and 1 (head-on)
    got = _corrected(su, a, n_w, pos, N)
    grazing = volume_alpha(0.02, (0.2 / N) / VOLUME_MIN_COS, 0.2 / REPORT_LAYERS)
    np.testing.assert_allclose(got, [grazing, volume_alpha(0.02, 0.2 / N, 0.2 / REPORT_LAYERS)], rtol=1e-12)
    assert got[0] < 0.6     # bounded (0.53): the unbounded path at |n.v| = 0.002 is opaque (1 - 6e-9)


def test_supersampling_is_seeded_and_averages(fine_sphere):
    w, h = 32, 24
    scene, node = default_scene(fine_sphere, fur(wind=False), w, h)
    one = render_sphere_reference(scene, node, w, h, mode="report")
    a = render_sphere_reference(scene, node, w, h, mode="report", samples_per_pixel=4, seed=3)
    b = render_sphere_reference(scene, node, w, h, mode="report", samples_per_pixel=4, seed=3)
    c = render_sphere_reference(scene, node, w, h, mode="report", samples_per_pixel=4, seed=4)
    assert np.array_equal(a, b) and not np.array_equal(a, c)
    assert np.all(a[0, 0] == 0.0)   # a corner sees only the background
    # partial coverage appears on the outline
    assert ((a[..., 3] > 0.05) & (a[..., 3] < 0.95)).sum() > ((one[..., 3] > 0.05) & (one[..., 3] < 0.95)).sum()
    assert abs(a[..., 3].mean() - one[..., 3].mean()) < 0.02


# ------------------------------------------------------------------ bad input
def test_rejects_what_it_cannot_render(fine_sphere):
    scene, node = default_scene(utah_teapot(subdivisions=2), fur(), 16, 12)
    with pytest.raises(ValueError, match="ground truth only supports the sphere"):
        render_sphere_reference(scene, node, 16, 12)
    bumpy = uv_sphere(1.0, 16, 8)
    pos = bumpy.positions * (1.0 + 0.01 * np.sin(7.0 * bumpy.positions[:, :1]))
    bumpy = MeshData(pos, bumpy.normals, bumpy.tangents, bumpy.uvs, bumpy.faces, name="bumpy", uv_source="mesh")
    scene, node = default_scene(bumpy, fur(), 16, 12)
    with pytest.raises(ValueError, match="ground truth only supports the sphere"):
        render_sphere_reference(scene, node, 16, 12)
    moved = uv_sphere(1.0, 16, 8)
    moved = MeshData(moved.positions, moved.normals, moved.tangents, moved.uvs[:, ::-1].copy(), moved.faces,
                     name="swapped", uv_source="mesh")
    scene, node = default_scene(moved, fur(), 16, 12)
    with pytest.raises(ValueError, match="texture coordinates"):
        render_sphere_reference(scene, node, 16, 12)

    scene, node = default_scene(fine_sphere, fur(), 16, 12)
    for kw, msg in [(dict(mode="shells"), "mode must be"), (dict(samples_per_pixel=2), "must be a square"),
                    (dict(layers=8), "report' only"), (dict(mode="report", layers=0), "layers must be"),
                    (dict(steps=1), "steps must be"), (dict(time=math.inf), "time must be"),
                    (dict(opacity_correction=True), "report' only"), (dict(seed=-1), "seed must be")]:
        with pytest.raises(ValueError, match=msg):
            render_sphere_reference(scene, node, 16, 12, **kw)
    with pytest.raises(ValueError, match="width must be"):
        render_sphere_reference(scene, node, 0, 12)
    node.params = fur(tilt_mode="derivatives")
    with pytest.raises(ValueError, match="tilt_mode"):
        render_sphere_reference(scene, node, 16, 12)


def test_crossing_strands_fail_loudly(fine_sphere):
    # so strong a wind bends neighbouring strands by very different angles:
    # they cross, and a point in the fur has no single strand
    scene, node = default_scene(fine_sphere, fur(wind_strength=1000.0), 32, 24)
    with pytest.raises(ValueError, match="strands cross"):
        render_sphere_reference(scene, node, 32, 24, time=TIME, steps=64)
