"""The strand pattern and strand lighting.

- a shell's alpha read back from the GPU equals furscene.fur.strands in numpy (uv and solid);
- strands make many more, thinner, separate hairs than the report's function;
- each hair has its own length: hairs end at different heights;
- Kajiya-Kay's highlight follows the strand direction (the wind's bend), Blinn-Phong's does not;
- self-shadowing darkens the roots;
- ``pattern='report'`` is the report's function, bit for bit;
- clumping gathers the hairs into fewer, larger blobs high up, on GPU as in numpy;
- the hairs keep their root radius up to the tip taper, wave with height, and the undercoat hides the skin.
"""
from __future__ import annotations

import numpy as np
import pyrender
import pytest
from scipy import ndimage

from furscene.fur import strands
from furscene.fur.domain import DOMAIN_ROTATION
from furscene.fur.params import FurParams, ParameterError
from furscene.geometry.primitives import uv_sphere
from furscene.render.scene import add_fur, default_scene, look_at
from furscene.render.variant import shader_defines

from test_render import ortho_plane_scene
from diagnostics import layer_only

SIZE = 192


def _shell(gl, params, layer, size=SIZE):
    """One shell's own pattern: its alpha at its layer's height (the report's alpha, no jittered heights:
    the volume opacity's path correction and the jitter's sample point are checked by their own tests)."""
    scene, fur = ortho_plane_scene(params.replace(opacity="report", jitter_layers=False))
    gl.resize(size, size)
    with layer_only(gl, layer):
        return gl.render_rgba(scene), fur


def _pixel_uv(size):
    s = (np.arange(size) + 0.5) / size
    t = 1.0 - (np.arange(size) + 0.5) / size   # top row first
    return np.meshgrid(s, t)


def _kw(p):
    return dict(softness=p.softness, **strands.strand_args(p))


@pytest.mark.parametrize("layer,clumping", [(1, 0.0), (6, 0.0), (11, 0.0), (6, 0.7), (9, 1.0)])
def test_strand_shell_alpha_matches_numpy_uv(gl, layer, clumping):
    N = 24
    p = FurParams(layers=N, strand_density=150.0, wind=False, length=0.01, seed=7, clumping=clumping, lean=0.0)
    img, _ = _shell(gl, p, layer)
    S, T = _pixel_uv(SIZE)
    cells = strands.strand_cells_uv(p.strand_density)
    want, _ = strands.strand_uv(S, T, layer / N, footprint=cells.max() / SIZE, **_kw(p))
    diff = np.abs(img[..., 3] - want)
    assert np.isfinite(img).all()
    # float32 cell coordinates: a pixel on a cell edge may pick the other cell's hair
    assert (diff <= 2.0 / 255.0).mean() >= 0.995, f"max diff {diff.max():.4f}, share {(diff <= 2 / 255).mean():.4f}"
    assert want.max() > 0.5 and (want > 0.25).mean() > 0.02          # there are hairs to compare
    # the test can fail: another seed's hairs are elsewhere
    other, _ = strands.strand_uv(S, T, layer / N, footprint=cells.max() / SIZE, **{**_kw(p), "seed": 8})
    assert (np.abs(img[..., 3] - other) <= 2.0 / 255.0).mean() < 0.9


@pytest.mark.parametrize("layer,clumping", [(5, 0.0), (8, 0.8)])
def test_strand_shell_alpha_matches_numpy_solid(gl, layer, clumping):
    N = 24
    p = FurParams(layers=N, strand_density=150.0, wind=False, length=0.01, fur_space="solid", seed=3,
                  clumping=clumping, lean=0.0)
    img, fur = _shell(gl, p, layer)
    S, T = _pixel_uv(SIZE)
    mesh = fur.mesh_data
    pos = np.stack([S, T, np.zeros_like(S)], -1)   # the plane's object space (z = 0)
    q = (pos - mesh.center) / mesh.radius
    qr = q @ DOMAIN_ROTATION.T
    nr = np.broadcast_to(DOMAIN_ROTATION @ np.array([0.0, 0.0, 1.0]), qr.shape)
    footprint = np.sqrt(p.strand_density) / (SIZE * mesh.radius)
    want, _ = strands.strand_solid(qr, nr, layer / N, footprint=footprint, **_kw(p))
    diff = np.abs(img[..., 3] - want)
    assert (diff <= 2.0 / 255.0).mean() >= 0.995, f"max diff {diff.max():.4f}, share {(diff <= 2 / 255).mean():.4f}"
    assert want.max() > 0.9 and (want > 0.5).mean() > 0.05
    if clumping:      # the test can fail: the clumped hairs are elsewhere than the unclumped ones
        flat, _ = strands.strand_solid(qr, nr, layer / N, footprint=footprint, **{**_kw(p), "clumping": 0.0})
        assert (np.abs(img[..., 3] - flat) <= 2.0 / 255.0).mean() < 0.9


def _blobs(alpha, level=0.5):
    """Connected hair cross-sections of one shell's alpha: count and mean area (pixels)."""
    labels, count = ndimage.label(alpha > level)
    return count, (alpha > level).sum() / max(count, 1)


def test_strands_make_many_more_thinner_separate_hairs(gl):
    layer = 6
    # one coat: the guard hairs' lattice alone (the undercoat is a second one)
    strands_img, _ = _shell(gl, FurParams(wind=False, length=0.01, strand_density=100.0, undercoat_density=0.0,
                                          lean=0.0), layer, size=256)
    report_img, _ = _shell(gl, FurParams(wind=False, length=0.01, pattern="report", frequency=60.0), layer,
                           size=256)
    n_s, area_s = _blobs(strands_img[..., 3])
    n_r, area_r = _blobs(report_img[..., 3])
    # the plane spans one unit of (s, t): the report's f = 60 makes lobes that merge into ridges;
    # 100 hairs per squared radius make 63 x 31 cells there, one blob per hair
    assert n_s > 3 * n_r and area_s < 0.5 * area_r, (n_s, n_r, area_s, area_r)
    # one blob per hair: about as many as the lattice has cells (hairs that touch merge)
    cells = strands.strand_cells_uv(100.0).prod()
    assert 0.7 * cells < n_s <= cells, (n_s, cells)


def test_each_hair_has_its_own_length(gl):
    N = 30
    # straight cones (no wave, no tip taper): the blobs are the hairs' disks, standing where they were
    varied = FurParams(layers=N, wind=False, length=0.01, strand_density=15.0, strand_length_variation=0.6,
                       strand_wave=0.0, strand_taper=1.0,
                       strand_thickness=0.25, strand_thickness_variation=0.0, undercoat_density=0.0, lean=0.0)
    even = varied.replace(strand_length_variation=0.0)
    low, high = 3, 17
    counts = {}
    for name, p in (("varied", varied), ("even", even)):
        counts[name] = [_blobs(_shell(gl, p, k, size=256)[0][..., 3], level=0.05)[0] for k in (low, high)]
    # the same roots (same seed): at the skin both count the same hairs; at h = 0.57 every hair of
    # even length still stands, while with lengths in [0.4, 1] about 28% have ended
    assert abs(counts["even"][0] - counts["varied"][0]) <= 0.02 * counts["even"][0], counts
    assert counts["even"][1] >= 0.95 * counts["even"][0], counts
    assert counts["varied"][1] < 0.85 * counts["even"][1], counts


@pytest.mark.parametrize("fur_space,density", [("uv", 100.0), ("solid", 1000.0)])
def test_clumping_gathers_the_hairs_into_fewer_larger_blobs(gl, fur_space, density):
    """Clumps as blobs: a high shell's hairs, with gaps under 2 pixels (half a hair spacing here) closed."""
    N, layer = 24, 18                                   # h = 0.75: the top shells, where the pull is strongest
    p = FurParams(layers=N, wind=False, length=0.01, strand_density=density, fur_space=fur_space)
    blobs, cover = {}, {}
    for c in (0.0, 0.7):
        alpha = _shell(gl, p.replace(clumping=c), layer, size=256)[0][..., 3]
        hair = ndimage.binary_dilation(alpha > 0.05, iterations=2)
        n = ndimage.label(hair)[1]
        blobs[c], cover[c] = (n, hair.sum() / n), alpha.mean()
    (n_off, area_off), (n_on, area_on) = blobs[0.0], blobs[0.7]
    # 3 x 3 hairs lean towards each clump's centre (39% of the way at h = 0.75): about a third fewer,
    # a third larger blobs (measured on both lattices, seeds 0 and 5)
    assert n_on < 0.8 * n_off and area_on > 1.15 * area_off, blobs
    # the hairs move, they do not thin: the same coverage (measured within 5%)
    assert abs(cover[0.7] - cover[0.0]) < 0.08 * cover[0.0], cover


def test_clumping_off_is_the_unclumped_pattern_bit_for_bit():
    S, T = _pixel_uv(64)
    kw = _kw(FurParams(strand_density=150.0))
    a0, s0 = strands.strand_uv(S, T, 0.6, **kw)
    a1, s1 = strands.strand_uv(S, T, 0.6, **{**kw, "clumping": 0.5})
    b0, _ = strands.strand_uv(S, T, 0.6, **{**kw, "clumping": 0.0})
    assert np.array_equal(a0, b0) and not np.allclose(a0, a1)


def _highlight_x(gl, shading, wind_dir, seed=0):
    """x of the centroid of the sphere's brightest pixels, with the strands bent along wind_dir."""
    p = FurParams(shading=shading, wind_direction=wind_dir, wind_strength=3.0, wind_speed=0.0, wind_wavenumber=0.0,
                  seed=seed,
                  specular=1.0, shininess=40.0, base_color=(0.2, 0.2, 0.2), tip_color=(0.2, 0.2, 0.2),
                  strand_density=400.0, length=0.15,
                  # the configuration the thresholds were measured with: the shells' own alpha at their own
                  # heights (with the volume opacity and jitter Blinn-Phong's highlight moved 7.2 px, kk 20.3)
                  opacity="report", jitter_layers=False)
    scene = pyrender.Scene(bg_color=(0.0, 0.0, 0.0, 0.0), ambient_light=(0.0, 0.0, 0.0))
    add_fur(scene, uv_sphere(segments=48, rings=24), p)
    scene.add(pyrender.OrthographicCamera(xmag=1.3, ymag=1.3, znear=0.1, zfar=10.0), pose=look_at((0, 0, 3), (0, 0, 0)))
    scene.add(pyrender.DirectionalLight(intensity=4.0), pose=look_at((0.0, 1.0, 3.0), (0, 0, 0)))
    gl.resize(160, 160)
    img = gl.render_rgba(scene)
    lum = img[..., :3].mean(-1) * img[..., 3]
    top = lum >= np.quantile(lum[img[..., 3] > 0.5], 0.98)
    ys, xs = np.nonzero(top)
    return xs.mean()


def _highlight_shift(gl, shading):
    """How far the highlight moves between the strands bent to +x and to -x, averaged over four seeds (the
    brightest 2 % of the pixels are a few hairs, so where the lattice puts them moves the centroid too:
    Blinn-Phong's 8.9 to 12.3 px over seeds 0-3 with the guard roots over their whole cell, 7.6 to 9.9
    with 0.35 cells; Kajiya-Kay's 34.8 to 36.1 and 33.6 to 36.9)."""
    return float(np.mean([_highlight_x(gl, shading, (1.0, 0.0, 0.0), seed) - _highlight_x(gl, shading, (-1.0, 0.0, 0.0), seed)
                          for seed in range(4)]))


def test_kajiya_kay_highlight_follows_the_strand_direction(gl):
    kk, bp = _highlight_shift(gl, "kajiya-kay"), _highlight_shift(gl, "blinn-phong")
    # strands bent to +x or -x: the strand highlight moves across the sphere; Blinn-Phong's stays
    # where the sphere's normal halves light and view (only the hairs' shift moves it a little)
    assert abs(kk) > 8.0 and abs(kk) > 3.0 * abs(bp), (kk, bp)


@pytest.mark.parametrize("shading", ["kajiya-kay", "blinn-phong"])
def test_self_shadowing_darkens_the_roots(gl, shading):
    grey = (0.5, 0.5, 0.5)
    N = 24
    p = FurParams(layers=N, wind=False, length=0.01, shading=shading, base_color=grey, tip_color=grey,
                  strand_density=15.0, strand_length_variation=0.0, ambient=0.0)
    ratio = {}
    for k in (1, 10, 18):
        lit, flat = (_shell(gl, q, k)[0] for q in (p, p.replace(shadow=0.0)))
        hair = (lit[..., 3] > 0.99) & (flat[..., 3] > 0.99)
        # linear light, the same pixels: the shadowed over the unshadowed shell
        ratio[k] = (lit[..., :3][hair] ** 2.2).mean() / (flat[..., :3][hair] ** 2.2).mean()
    # same albedo at both heights: the coat's deep shadow (the light is along the plane's normal)
    # darkens the lower shell more, as its numpy twin says, and not as the layer index would
    from furscene.fur.depth import depth_atten, depth_profile
    for k in ratio:
        want = float(depth_atten(k / N, 1.0, p.shadow, depth_profile(p)))
        assert ratio[k] == pytest.approx(want, rel=0.03), (ratio, k, want)
    want = float(depth_atten(18 / N, 1.0, p.shadow, depth_profile(p)))   # above the undercoat: nearly unshadowed
    assert want - (1.0 - p.shadow * (1.0 - 18 / N)) > 0.05, want
    assert ratio[1] < 0.8 * ratio[10], ratio


def test_report_pattern_is_the_report_s_code():
    report = FurParams(pattern="report")
    d = shader_defines(report, "uv", skin=False)
    assert "FUR_STRANDS" not in d and "FUR_KAJIYA_KAY" not in d and "FUR_NOISE" in d
    assert "FUR_TILT_ANALYTIC" in d
    s = shader_defines(FurParams(), "uv", skin=False)
    assert "FUR_STRANDS" in s and "FUR_KAJIYA_KAY" in s and "FUR_NOISE" not in s
    # clumping off is compiled out (llvmpipe runs both sides of a branch on the uniform)
    clumped = shader_defines(FurParams(clumping=0.3), "uv", skin=False)
    assert "FUR_STRAND_CLUMP" not in s and "FUR_STRAND_CLUMP" in clumped
    assert FurParams().hair_shading == "kajiya-kay" and report.hair_shading == "blinn-phong"
    assert "FUR_KAJIYA_KAY" in shader_defines(report.replace(shading="kajiya-kay"), "uv", skin=False)


def test_strand_parameters_are_checked():
    with pytest.raises(ParameterError, match="pattern must be one of strands, report, got 'hair'"):
        FurParams(pattern="hair")
    with pytest.raises(ParameterError, match="strand_thickness must be <= 0.4"):
        FurParams(strand_thickness=0.5)
    with pytest.raises(ParameterError, match="strand_density must be > 0"):
        FurParams(strand_density=0.0)
    with pytest.raises(ParameterError, match="clumping must be <= 1"):
        FurParams(clumping=1.5)


def test_strand_hash_is_the_shader_s():
    # lowbias32's published values (Wellons), so numpy and GLSL implement the same function
    assert int(strands.hash32(np.uint64(0))) == 0
    vals = strands.hash32(np.arange(1 << 16, dtype=np.uint64))
    assert len(np.unique(vals)) == 1 << 16          # a bijection on these inputs
    assert abs(((vals >> np.uint64(24)).astype(float) / 256).mean() - 0.5) < 0.01


@pytest.mark.parametrize("fur_space", ["uv", "solid"])
def test_march_draws_the_same_strands(gl, fur_space):
    """The march against the instanced shells it replaces, strands with the defaults (wind on).

    Measured at 160x120 on the sphere: FLIP 0.095 (uv; 0.105 with Blinn-Phong), against the
    report's pattern's 0.027: the march shades once per fragment with the hair that shows most,
    and its lateral drift is an approximation that a hair 2 to 3 pixels wide does not hide."""
    from furscene.eval.metrics import flip_error

    w, h = 160, 120
    gl.resize(w, h)
    scene, fur = default_scene(uv_sphere(), FurParams(layers=30, fur_space=fur_space), w, h)
    shells = gl.render_rgba(scene)
    fur.params = fur.params.replace(draw="march")
    march = gl.render_rgba(scene)
    assert np.isfinite(march).all()
    # 0.131 with the thin (0.25 spacing), waving, leaning default hairs, which the march's single
    # shading per fragment and its drift follow less closely than the thick cones (0.13 before)
    assert flip_error(shells, march)[0] < 0.14
    # the same coverage: the march composites the same hairs
    assert abs(march[..., 3].mean() - shells[..., 3].mean()) < 0.02


@pytest.mark.parametrize("draw", ["instanced", "march"])
def test_a_length_map_shortens_the_strands(gl, draw):
    """The length map on the strand pattern: each strand's taper squeezed below its fraction."""
    from test_render import plane_mesh

    mesh = plane_mesh()
    frac = np.where(mesh.positions[:, 0] < 0.5, 0.3, 1.0)          # the left half a third as long
    p = FurParams(layers=24, wind=False, length=0.01, strand_density=40.0, length_map=frac, draw=draw)
    if draw == "instanced":
        img, _ = _shell(gl, p, 12)                                  # h = 0.5: above the short strands
        # the map is per vertex: it blends from 0.3 to 1 over the grid cell x in [0.375, 0.5]
        left, right = img[:, : 3 * SIZE // 8 - 2, 3], img[:, SIZE // 2 + 2:, 3]
        assert left.max() < 0.02 and right.mean() > 0.02, (left.max(), right.mean())
    else:
        gl.resize(SIZE, SIZE)
        scene, _ = ortho_plane_scene(p)
        full, _ = ortho_plane_scene(p.replace(length_map=None))
        a, b = gl.render_rgba(scene), gl.render_rgba(full)
        # the short half's hairs are thinner at every height: less of the skin is covered by them
        diff = np.abs(a - b)[..., :3].sum(-1)
        assert diff[:, : 3 * SIZE // 8 - 2].mean() > 5.0 * diff[:, SIZE // 2 + 2:].mean() + 1e-3


def _skin_showing(p, N=30, size=128, footprint=0.22):
    """Share of pixels through which over half the light reaches the skin, seen along the normal, by the
    numpy twin (the GPU's alpha equals it: the two tests above), each layer shifted by the default
    flow's lean as its shell is; footprint: the pixel in guard-hair spacings (0.22: the default sphere
    at 640 x 480)."""
    import math
    from furscene.fur.strand import bend_offsets

    cells = strands.strand_cells_uv(p.strand_density)
    S, T = np.meshgrid(*(((np.arange(size) + 0.5) * footprint / cells[1]),) * 2)
    theta = math.radians(p.lean)
    fur_cells = p.length * math.sqrt(p.strand_density)      # the fur length in hair spacings
    trans = np.ones_like(S)
    for k in range(1, N):
        lean = float(bend_offsets(theta, k / N)[1]) * fur_cells / cells[1]
        a, _ = strands.strand_uv(S, T + lean, k / N, footprint=footprint, **_kw(p))
        trans *= 1.0 - a
    return (trans > 0.5).mean()


def test_the_undercoat_hides_the_skin():
    p = FurParams()
    with_coat = _skin_showing(p)
    guard_only = _skin_showing(p.replace(undercoat_density=0.0))
    # the default guard hairs alone (thin: 0.25 of their spacing at the root) leave the skin showing
    # through half the pixels; the crimped undercoat closes it (measured 0.50 -> 0.038; 0.02 with its
    # roots jittered 0.35 cells: filling the whole cell lets roots crowd and leave gaps)
    assert guard_only > 0.3, guard_only
    assert with_coat < 0.05, (with_coat, guard_only)


def test_hairs_keep_their_root_radius_up_to_the_tip_taper():
    """The profile: a hair's cross-section at mid-height is its root's (taper 0.3), a cone's shrinks."""
    S, T = _pixel_uv(256)
    base = FurParams(undercoat_density=0.0, strand_wave=0.0, strand_length_variation=0.0, strand_density=100.0)
    area = {}
    for taper in (0.3, 1.0):
        kw = _kw(base.replace(strand_taper=taper))
        area[taper] = [strands.strand_uv(S, T, h, **kw)[0].mean() for h in (0.0, 0.5, 0.85)]
    (r0, r5, r85), (c0, c5, c85) = area[0.3], area[1.0]
    assert r5 == pytest.approx(r0, rel=0.02) and c5 < 0.4 * c0, area     # a cone at half height: a quarter
    assert 0.05 * r0 < r85 < 0.5 * r0, area                               # inside the taper: thinning


def test_hairs_wave_sideways_with_height():
    """A hair's axis moves with height by up to strand_wave spacings (0: straight, the same disks)."""
    S, T = _pixel_uv(128)
    kw = _kw(FurParams(undercoat_density=0.0, strand_length_variation=0.0, strand_density=100.0,
                       strand_taper=1.0))
    straight = [strands.strand_uv(S, T, h, **{**kw, "wave": 0.0})[0] for h in (0.1, 0.6)]
    waved = [strands.strand_uv(S, T, h, **kw)[0] for h in (0.1, 0.6)]
    # near the root the wave has barely moved the hairs; higher up they sit elsewhere
    assert np.abs(waved[0] - straight[0]).mean() < 0.5 * np.abs(waved[1] - straight[1]).mean()
    assert np.abs(waved[1] - straight[1]).mean() > 0.2 * straight[1].mean()


def test_the_wave_s_sine_is_within_its_stated_error():
    # the wave's phases take a refined parabola (GLSL fur_sin_turns) for sin and cos: within 0.0011 of the
    # amplitude, periodic, odd, and not the plain parabola (which is 0.056 off)
    u = np.linspace(-2.0, 3.0, 200001)
    err = np.abs(strands.sin_turns(u) - np.sin(2.0 * np.pi * u))
    assert err.max() < 0.0011, err.max()
    np.testing.assert_allclose(strands.sin_turns(u + 1.0), strands.sin_turns(u), atol=1e-9)
    np.testing.assert_allclose(strands.sin_turns(-u[1:-1]), -strands.sin_turns(u[1:-1]), atol=1e-9)
    y = 2.0 * (u - np.floor(u)) - 1.0
    assert np.abs(-4.0 * y * (1.0 - np.abs(y)) - np.sin(2.0 * np.pi * u)).max() > 0.05


def _grazing_layer_peak(gl, jitter, elevation=10.0, N=8, size=256):
    """A furry plane seen at ``elevation`` degrees by an orthographic camera: the energy of the image's
    vertical spectrum at the layers' on-screen spacing over the median of the spectrum around it."""
    import math

    # exactly N layers: at 10 degrees the view's grazing boost would draw twice as many, and this measures
    # what the jitter does to N slices at their own spacing
    p = FurParams(layers=N, wind=False, lean=0.0, length=0.2, strand_density=100.0, undercoat_density=0.0,
                  jitter_layers=jitter, grazing_boost=1.0)
    scene = pyrender.Scene(bg_color=(0.0, 0.0, 0.0, 0.0))
    from test_render import plane_mesh

    fur = add_fur(scene, plane_mesh(), p)
    a = math.radians(elevation)
    c = np.array([0.5, 0.5, 0.0])
    eye = c + 3.0 * np.array([0.0, -math.cos(a), math.sin(a)])
    scene.add(pyrender.OrthographicCamera(xmag=0.25, ymag=0.25, znear=0.01, zfar=10.0), pose=look_at(eye, c, up=(0, 0, 1)))
    scene.add(pyrender.DirectionalLight(intensity=3.0), pose=look_at((0, -1, 1), (0, 0, 0)))
    gl.resize(size, size)
    img = gl.render_rgba(scene)
    assert np.isfinite(img).all()
    lum = img[..., 3] * img[..., :3].mean(-1)
    lum = lum - lum.mean(0, keepdims=True)
    power = (np.abs(np.fft.rfft(lum * np.hanning(size)[:, None], axis=0)) ** 2).mean(1)
    k = int(round(0.5 / ((fur.length_object / N) * math.cos(a))))    # image height 0.5 over the layer spacing
    return power[k - 2:k + 3].sum() / (5.0 * np.median(power[k // 2:3 * k // 2]))


def test_jittered_layer_heights_remove_the_slices_periodic_energy(gl):
    sliced = _grazing_layer_peak(gl, jitter=False)
    jittered = _grazing_layer_peak(gl, jitter=True)
    # 8 layers at 10 degrees: the slices stack at the layer spacing (measured peak 7.5 times the spectrum
    # around it); sampled at jittered heights they are noise (1.15)
    assert sliced > 4.0, sliced
    assert jittered < 2.0 and jittered < 0.35 * sliced, (sliced, jittered)
