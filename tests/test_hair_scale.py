"""Hair scale from the asset: a thin part gets hair no longer than it is thick."""
from __future__ import annotations

import numpy as np
import pytest
import trimesh

from asset_builders import sphere_with_rod
from furscene import load_mesh
from furscene.fur.hairscale import hair_scale, uses_hair_scale
from furscene.fur.params import FurParams
from furscene.geometry.thickness import local_radius


def test_the_medial_radius_of_a_sphere_and_a_rod_is_their_radius():
    s = load_mesh(trimesh.creation.icosphere(subdivisions=3, radius=2.0))
    # (within 7 %: the loader's vertex normals are the faces' mean, a degree or so off radial, and a
    # near neighbour's depth below the tangent plane moves with the normal: measured 5.7 % at worst)
    r = local_radius(s.positions, s.normals, s.faces, start=5.0)
    np.testing.assert_allclose(r, 2.0, rtol=0.07)
    rod = load_mesh(trimesh.creation.capsule(height=1.0, radius=0.05, count=[32, 32]))
    r = local_radius(rod.positions, rod.normals, rod.faces, start=1.0)
    np.testing.assert_allclose(r, 0.05, rtol=0.08)
    # the search stops at its start: a ball that large is all the question asks
    assert local_radius(s.positions, s.normals, s.faces, start=0.5).max() == pytest.approx(0.5)


def test_a_thin_leg_gets_hair_no_longer_than_its_radius_the_body_its_full_length():
    mesh = load_mesh(sphere_with_rod(rod_radius=0.04))
    p = FurParams()
    L = p.length * mesh.radius
    assert L > 0.04                                          # the body's fur is longer than the leg is thick
    scale = hair_scale(p, mesh)
    on_rod = mesh.positions[:, 0] > 1.1
    assert (scale[on_rod] * L <= 0.04 * 1.02).all()
    body = np.linalg.norm(mesh.positions, axis=1) > 0.99
    assert np.median(scale[body & ~on_rod]) == 1.0
    assert uses_hair_scale(p, mesh)
    assert not uses_hair_scale(p.replace(local_scale=False), mesh)
    assert (hair_scale(p.replace(local_scale=False), mesh) == 1.0).all()
    # a sphere is thicker everywhere than its fur is long: no attribute, no define, no cost
    assert not uses_hair_scale(p, load_mesh("sphere"))


def _fringe_px(gl, mesh, params, size=200):
    """The fur's reach beyond the leg's skin, in pixels, across the leg (orthographic side view)."""
    import pyrender

    from furscene.render.scene import add_fur, look_at
    scene = pyrender.Scene(bg_color=(0.0, 0.0, 0.0, 0.0), ambient_light=(0.0, 0.0, 0.0))
    fur = add_fur(scene, mesh, params)
    scene.add(pyrender.OrthographicCamera(xmag=1.25, ymag=1.25, znear=0.1, zfar=20.0),
              pose=look_at((0.9, 0.0, 6.0), (0.9, 0.0, 0.0)))
    scene.add(pyrender.DirectionalLight(intensity=3.0), pose=look_at((0.0, 1.0, 6.0), (0.0, 0.0, 0.0)))
    gl.resize(size, size)
    covered = gl.render_rgba(scene)[..., 3] > 0.02
    fur.params = params.replace(length=0.0)
    skin = gl.render_rgba(scene)[..., 3] > 0.5
    cols = slice(int(size * 0.72), int(size * 0.86))          # across the leg, away from the body and its tip
    def extent(mask, q):   # per column, from the first covered row to the last, its q-th percentile
        rows = np.arange(mask.shape[0])[:, None]
        ext = np.where(mask, rows, -1).max(axis=0) - np.where(mask, rows, mask.shape[0]).min(axis=0) + 1
        return np.percentile(ext, q)
    # the longest hairs (90th percentile of the columns: a column's hairs rarely stand in the view plane)
    return 0.5 * (extent(covered[:, cols], 90) - extent(skin[:, cols], 50)), size / 2.5   # px, px per unit


def test_the_fringe_around_a_thin_leg_stays_within_its_radius(gl):
    mesh = load_mesh(sphere_with_rod(rod_radius=0.04))
    p = FurParams(wind=False)
    fringe, per_unit = _fringe_px(gl, mesh, p)
    one_length, _ = _fringe_px(gl, mesh, p.replace(local_scale=False))
    # the bound: 1.5 x the leg's radius; with one length for the whole asset it is the fur length
    assert fringe <= 1.5 * 0.04 * per_unit, (fringe, 0.04 * per_unit)
    assert one_length > 1.5 * 0.04 * per_unit, (one_length, 0.04 * per_unit)


def _hairs_seen_from_above(gl, mesh, params, x, y, half=0.3, size=384, layer=2):
    """(hairs per unit area, mean spatial frequency of the alpha, cycles a pixel) of one low shell of the
    fur on the part under (x, y), seen straight down, orthographic, 2 ``half`` units across."""
    import pyrender
    from scipy import ndimage

    from furscene.render.scene import add_fur, look_at
    scene = pyrender.Scene(bg_color=(0.0, 0.0, 0.0, 0.0), ambient_light=(0.3, 0.3, 0.3))
    add_fur(scene, mesh, params)
    scene.add(pyrender.OrthographicCamera(xmag=half, ymag=half, znear=0.01, zfar=20.0),
              pose=look_at((x, 5.0, 0.001), (x, y, 0.0)))
    scene.add(pyrender.DirectionalLight(intensity=3.0), pose=look_at((0.0, 5.0, 1.0), (0.0, 0.0, 0.0)))
    gl.resize(size, size)
    from diagnostics import layer_only
    with layer_only(gl, layer):
        a = gl.render_rgba(scene)[..., 3]
    power = np.abs(np.fft.fft2(a - a.mean())) ** 2
    f = np.fft.fftfreq(size)
    fr = np.hypot(*np.meshgrid(f, f))
    return ndimage.label(a > 0.3)[1] / (2 * half) ** 2, float((power * fr).sum() / max(power.sum(), 1e-30))


def test_a_thin_part_gets_finer_hair_not_only_shorter(gl):
    from asset_builders import box_and_plank
    mesh = load_mesh(box_and_plank(plank_half=0.04))
    # the guard hairs alone, standing straight (the undercoat, flow and jitter would blur the count)
    p = FurParams(wind=False, lean=0.0, undercoat_density=0.0, jitter_layers=False, layers=16)
    top = (mesh.positions[:, 0] > 0.3) & (mesh.positions[:, 1] > 0.03)
    scale = float(np.median(hair_scale(p, mesh)[top]))
    assert scale < 0.3                                       # the plank's hair is shortened to ~1/4
    thick = _hairs_seen_from_above(gl, mesh, p, -1.0, 0.8)
    thin = _hairs_seen_from_above(gl, mesh, p, 1.0, 0.04)
    # hairs per area follow 1 / scale^2 (measured 14.6 x at scale 0.235; 1.04 x with the spacing
    # left alone), the pattern's frequency 1 / scale (3.2 x; 1.07 x)
    assert thin[0] / thick[0] > 8.0, (thin, thick, scale)
    assert thin[1] / thick[1] > 2.5, (thin, thick, scale)


def test_the_spacing_octaves_mix_two_whole_octaves_smoothly():
    from furscene.fur.constants import SPACING_MAX_OCTAVES
    from furscene.fur.hairscale import spacing_octaves
    s = np.array([1.0, 0.5, 0.3, 0.25, 2.0 ** -SPACING_MAX_OCTAVES, 1e-3])
    m, t = spacing_octaves(s)
    np.testing.assert_allclose(m, [1, 2, 2, 4, 2 ** (SPACING_MAX_OCTAVES - 1), 2 ** (SPACING_MAX_OCTAVES - 1)])
    np.testing.assert_allclose(t, [0, 0, np.log2(1 / 0.3) - 1, 0, 1, 1])
    # the frequency it stands for, m (1 + t) roughly, rises steadily as the scale falls: no jump
    fine = np.geomspace(1.0, 2.0 ** -SPACING_MAX_OCTAVES, 400)
    m, t = spacing_octaves(fine)
    eff = np.log2(m) + t
    assert np.all(np.diff(eff) >= 0) and np.max(np.diff(eff)) < 0.02


def test_jittered_layer_heights_do_not_lengthen_shortened_hair(gl):
    mesh = load_mesh(sphere_with_rod(rod_radius=0.04))
    p = FurParams(wind=False)
    jittered, per_px = _fringe_px(gl, mesh, p, size=400)
    plain, _ = _fringe_px(gl, mesh, p.replace(jitter_layers=False), size=400)
    # a shell above a shortened strand's length samples past its tip, not a lower point of a full-length
    # strand: measured 1.9 radii with the jitter against 0.94 without, before (0.94 both after)
    assert jittered <= plain + 1.0, (jittered, plain, 0.04 * per_px)


def test_a_sample_at_the_local_spacing_searches_one_octave_picked_by_its_dither(gl, tmp_path):
    from glsl_probe import feedback, probe_program

    from furscene.fur.hairscale import spacing_multiple
    from furscene.render import variant
    from furscene.render.pattern import set_pattern_uniforms
    p = FurParams(undercoat_density=0.0)
    defines = {**variant.shader_defines(p, "uv", skin=False, n_lights=0), "FUR_LENGTH_MAP": 1, "FUR_HAIR_SPACING": 1}
    for k in ("FUR_WIND", "FUR_BEND", "FUR_LEAN", "FUR_JITTER"):
        defines.pop(k, None)       # the vertex stage's
    program = probe_program(tmp_path, "fur_probe_spacing.vert", defines, ["o_out"])
    program.bind()
    set_pattern_uniforms(program, p)
    program.set_uniform("u_softness", p.softness)
    rng = np.random.default_rng(5)
    n = 4000
    scale = np.float32(2.0 ** -1.5)                   # halfway between the octaves 2 and 4 (t = 0.5)
    x = np.stack([rng.uniform(0, 1, n), rng.uniform(0, 1, n), rng.uniform(0.0, 0.6, n), rng.uniform(0, 1, n)], 1)
    fur_map = np.tile([1.0, 1.0, scale], (n, 1))
    got = feedback(program, {0: x, "v_fur_map": fur_map}, 4)
    spaced, coarse, fine, m = got.T
    np.testing.assert_array_equal(m, spacing_multiple(np.float32(scale), x[:, 3].astype(np.float32)))
    differ = np.abs(coarse - fine) > 0.05             # where the two octaves disagree
    assert differ.mean() > 0.2
    # each sample is one octave's strand (one search), not a blend of both; the finer where t > pick
    np.testing.assert_allclose(spaced, np.where(m == 4.0, fine, coarse), atol=1e-6)
    assert abs((m == 4.0).mean() - 0.5) < 0.05
