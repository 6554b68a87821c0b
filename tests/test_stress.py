"""Numerical stability: a stress matrix of parameters and meshes at and past their edges.

Every case renders at 64x48 (rgba32f, no MSAA) through :func:`load_mesh` and
:func:`default_scene`, and must give either a clear error or an image that is

* finite everywhere and inside [0, 1] (the shader clamps; blending keeps it);
* free of speckles that its 2x supersampled reference does not have
  (:func:`speckles` says what a speckle is and why);
* drawn from a mesh whose tangent frames are finite, unit and orthogonal.

Parts: a property-based sweep of the parameters (hypothesis, derandomized so
CI is reproducible), a parametrised mesh matrix (scales, offsets, broken
topology, broken UVs and positions, the teapot and the shared scans) crossed
with four parameter sets at the edges, and one targeted test per known GLSL
trap (each checks that the shaders handle it by construction).
The number of renders and the time they took is printed at the end of the
module (``stress: N renders in S s ...``).
"""
from __future__ import annotations

import math
import time
import warnings

import numpy as np
import pyrender
import pytest
import trimesh
from conftest import shared_mesh
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from furscene.fur import furmath

from furscene.geometry import safety
from furscene.geometry.loading import MeshLoadError, MeshWarning, load_mesh
from furscene.geometry.meshdata import MeshData
from furscene.fur.params import FurParams
from furscene.geometry.primitives import uv_sphere
from furscene.render.scene import add_fur, default_scene, look_at
from diagnostics import layer_only

W, H = 64, 48
LUMA = np.array([0.2126, 0.7152, 0.0722])

_STATS = {"cases": 0, "seconds": 0.0}


@pytest.fixture(scope="module", autouse=True)
def _report_case_count(request):
    """Print how many stress cases ran and how long they took (a report, never asserted)."""
    t0 = time.perf_counter()
    yield
    line = (f"stress: {_STATS['cases']} renders in {_STATS['seconds']:.1f} s "
            f"({1e3 * _STATS['seconds'] / max(_STATS['cases'], 1):.1f} ms each, scene set-up included); "
            f"module {time.perf_counter() - t0:.1f} s")
    capture = request.config.pluginmanager.getplugin("capturemanager")
    with capture.global_and_fixture_disabled():
        print("\n" + line)


# ------------------------------------------------------------------ helpers
def render(gl, mesh, params, time_s=0.0, supersample=1, bg=(0.0, 0.0, 0.0, 0.0), scale=1):
    """One stress case: (H, W, 4) float32 (``scale`` times larger), GL error state checked."""
    from OpenGL import GL

    t0 = time.perf_counter()
    w, h = W * scale, H * scale
    gl.resize(w, h)
    gl._only_layer = None       # a test's layer_only never leaks into a stress case
    scene, _ = default_scene(mesh, params, w, h, bg_color=bg)
    img = gl.render_rgba(scene, time=time_s, supersample=supersample)
    gl.activate()
    err = GL.glGetError()
    assert err == GL.GL_NO_ERROR, f"GL error 0x{err:x}"
    _STATS["cases"] += 1
    _STATS["seconds"] += time.perf_counter() - t0
    return img


def _luma(img):
    return np.nan_to_num(img[..., :3], nan=0.0) @ LUMA


def speckle_mask(img):
    """(H, W) bool: the isolated black or white pixels inside the object.

    A pixel is a speckle when its luminance (Rec. 709 weights on the
    display-encoded colour) differs from the median of its 8 neighbours by
    more than 0.5 while those neighbours agree with each other (their
    luminances span at most 0.1) and are all opaque (alpha >= 0.99).

    Why this rule: a NaN or a broken frame shows as a single wrong pixel in
    an otherwise smooth patch, which is what "neighbours agree" isolates;
    ordinary fur texture makes the neighbours disagree. The opaque condition
    keeps the test inside the object: in the transparent fringe a lone hair
    tip in front of the background is real geometry, not a defect.
    """
    y = _luma(img)
    a = np.nan_to_num(img[..., 3], nan=0.0)
    h, w = y.shape
    offsets = [(dy, dx) for dy in (-1, 0, 1) for dx in (-1, 0, 1) if (dy, dx) != (0, 0)]
    ny = np.stack([y[1 + dy:h - 1 + dy, 1 + dx:w - 1 + dx] for dy, dx in offsets])
    na = np.stack([a[1 + dy:h - 1 + dy, 1 + dx:w - 1 + dx] for dy, dx in offsets])
    med = np.median(ny, axis=0)
    mask = np.zeros((h, w), bool)
    mask[1:-1, 1:-1] = (np.abs(y[1:-1, 1:-1] - med) > 0.5) & (np.ptp(ny, axis=0) <= 0.1) \
        & (na.min(axis=0) >= 0.99)
    return mask


def speckles(img):
    """Number of speckles (see :func:`speckle_mask`)."""
    return int(speckle_mask(img).sum())


def unexplained_speckles(img, fine):
    """Speckles of ``img`` that a render at twice the resolution does not show as sub-pixel detail.

    Point sampling makes a hair thinner than a pixel either miss a pixel
    centre or fill the whole pixel: with hard edges and anti-aliasing off,
    an isolated pixel is then simply what sampling gives. Such a speckle is
    real detail when one of the 4 samples at the same place in ``fine``
    (rendered 2x2 larger, same camera) is as odd as it is (luminance within
    0.25 of the speckle's, and more than 0.25 from the neighbours' median).
    A defect tied to where the pixel centre fell (a NaN, a branch taken
    wrongly) has no such support.

    Parameters
    ----------
    img : (H, W, 4) float array
    fine : (2H, 2W, 4) float array

    Returns
    -------
    list of (row, column)
    """
    mask = speckle_mask(img)
    y, yf = _luma(img), _luma(fine)
    out = []
    for i, j in zip(*np.nonzero(mask)):
        nb = np.delete(y[i - 1:i + 2, j - 1:j + 2].ravel(), 4)
        med = np.median(nb)
        sub = yf[2 * i:2 * i + 2, 2 * j:2 * j + 2].ravel()
        if not ((np.abs(sub - y[i, j]) <= 0.25) & (np.abs(sub - med) > 0.25)).any():
            out.append((int(i), int(j)))
    return out


def assert_sane(gl, img, mesh, params, time_s=0.0, visible=True):
    """Finite, in range, visible when expected, and every speckle explained.

    A speckle is explained by the bare skin (the same scene with
    ``layers=1``, framed identically: a pixel-sized hole where an
    inconsistently wound face is culled is in the geometry, and
    :func:`test_bare_skin_is_clean` checks that sound meshes have none) or by
    sub-pixel detail in a render at twice the resolution
    (:func:`unexplained_speckles`). Both references are rendered only when
    the image has a speckle at all.
    """
    assert np.isfinite(img).all(), f"{np.count_nonzero(~np.isfinite(img))} non-finite values"
    assert img.min() >= 0.0 and img.max() <= 1.0, (img.min(), img.max())
    if visible:
        assert img[..., 3].max() > 0.5, "nothing was drawn"
    if not params.aa and params.softness < 1.05 and params.length > 0:
        # hard-edged hairs, point-sampled without anti-aliasing, are a binary
        # pattern at pixel scale: isolated pixels are its nature and no
        # single-pixel rule tells them from a defect. This configuration is
        # checked against the formula instead (test_trap_smoothstep_*).
        return
    if speckles(img):
        skin = speckle_mask(render(gl, mesh, params.replace(layers=1), time_s))
        left = [p for p in unexplained_speckles(img, render(gl, mesh, params, time_s, scale=2))
                if not skin[p]]
        assert not left, f"speckles at (row, column) {left} that neither the bare skin nor a 2x render explains"


def assert_frames(mesh):
    """Tangent frames finite, unit and orthogonal (MeshData also checks; this says so here)."""
    n, t = mesh.normals, mesh.tangents
    assert np.isfinite(n).all() and np.isfinite(t).all() and np.isfinite(mesh.uvs).all()
    assert np.allclose(np.linalg.norm(n, axis=1), 1.0, atol=1e-6)
    assert np.allclose(np.linalg.norm(t[:, :3], axis=1), 1.0, atol=1e-6)
    assert np.abs(np.einsum("ij,ij->i", n, t[:, :3])).max() < 1e-6
    assert set(np.unique(t[:, 3])) <= {-1.0, 1.0}


def _tm(positions, faces, uvs=None):
    visual = None if uvs is None else trimesh.visual.TextureVisuals(uv=np.asarray(uvs, float))
    return trimesh.Trimesh(np.asarray(positions, float), np.asarray(faces), process=False,
                           visual=visual, validate=False)


_SPHERE = uv_sphere(segments=24, rings=12)


def sphere(scale=1.0, offset=0.0, uvs=None):
    """The 24x12 UV sphere as a trimesh, scaled and moved."""
    return _tm(_SPHERE.positions * scale + offset, _SPHERE.faces, _SPHERE.uvs if uvs is None else uvs)


def ico():
    return trimesh.creation.icosphere(subdivisions=2)


def plane(n=6, uv=True):
    g = np.linspace(-1.0, 1.0, n + 1)
    x, y = np.meshgrid(g, g)
    pos = np.stack([x.ravel(), y.ravel(), np.zeros(x.size)], axis=1)
    idx = np.arange((n + 1) ** 2).reshape(n + 1, n + 1)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[:-1, 1:].ravel(), idx[1:, 1:].ravel(), idx[1:, :-1].ravel()
    faces = np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)])
    return pos, faces, (pos[:, :2] + 1.0) / 2.0 if uv else None


# ------------------------------------------------------------ mesh matrix
def _with_degenerate():
    m = sphere()
    f = m.faces
    extra = np.array([[0, 0, 1], [5, 5, 5], [f[3, 0], f[3, 1], f[3, 1]]])
    return _tm(m.vertices, np.vstack([f, extra]), m.visual.uv)


def _with_needles():
    m = sphere()
    p, f, uv = m.vertices, m.faces, m.visual.uv
    base = len(p)
    # slivers 1e-7 thick (kept: above the degenerate threshold) sticking out of the equator
    needle = np.array([[1.0, 0.0, 0.0], [2.5, 0.0, 0.0], [2.5, 1e-7, 0.0],
                       [0.0, 0.0, 1.0], [0.0, 2.0, 1.0], [1e-7, 2.0, 1.0]])
    nf = np.array([[base, base + 1, base + 2], [base + 3, base + 4, base + 5]])
    nuv = np.tile([[0.5, 0.5]], (6, 1))  # zero UV area too
    return _tm(np.vstack([p, needle]), np.vstack([f, nf]), np.vstack([uv, nuv]))


def _with_duplicates():
    m = sphere()
    p, f, uv = m.vertices, m.faces, m.visual.uv
    rng = np.random.default_rng(1)
    pick = rng.random(f.shape) < 0.5
    return _tm(np.vstack([p, p]), np.where(pick, f + len(p), f), np.vstack([uv, uv]))


def _with_unused():
    m = sphere()
    rng = np.random.default_rng(2)
    junk = rng.normal(size=(500, 3)) * 1e3
    junk[:10] = np.nan
    junk[10:20] = 1e30
    return _tm(np.vstack([m.vertices, junk]), m.faces, np.vstack([m.visual.uv, np.zeros((500, 2))]))


def _flipped():
    m = sphere()
    return _tm(m.vertices, m.faces[:, ::-1], m.visual.uv)


def _inconsistent():
    m = sphere()
    f = m.faces.copy()
    flip = np.random.default_rng(3).random(len(f)) < 0.5
    f[flip] = f[flip][:, ::-1]
    return _tm(m.vertices, f, m.visual.uv)


def _non_manifold():
    m = ico()
    p, f = m.vertices, m.faces
    # three fins on the first edge: the edge is shared by five faces
    a, b = f[0, 0], f[0, 1]
    mid = 0.5 * (p[a] + p[b])
    tips = mid + np.array([[0.0, 0.0, 0.8], [0.0, 0.8, 0.0], [0.8, 0.0, 0.0]])
    k = len(p)
    fins = np.array([[a, b, k], [b, a, k + 1], [a, b, k + 2]])
    return _tm(np.vstack([p, tips]), np.vstack([f, fins]))


def _opposite_sheets():
    pos, faces, uv = plane()
    # the same sheet wound both ways on shared vertices: vertex normals cancel to zero
    return _tm(pos, np.vstack([faces, faces[:, ::-1]]), uv)


def _holes():
    m = sphere()
    keep = np.random.default_rng(4).random(len(m.faces)) > 0.2
    return _tm(m.vertices, m.faces[keep], m.visual.uv)


def _triangle(flip=False):
    f = [[0, 2, 1]] if flip else [[0, 1, 2]]
    return _tm([[-1.0, -0.8, 0.0], [1.0, -0.8, 0.0], [0.0, 0.9, 0.0]], f, [[0, 0], [1, 0], [0.5, 1]])


def _uvs(kind):
    uv = _SPHERE.uvs.copy()
    if kind == "constant":
        uv[:] = 0.5
    elif kind == "nan":
        uv[::7] = np.nan
    elif kind == "offset1e6":
        uv += 1e6
    elif kind == "range1e6":
        uv *= 1e6
    elif kind == "past-float32":
        uv *= 1e39
    return sphere(uvs=uv)


def _bad_positions(kind):
    m = sphere()
    p = m.vertices.copy()
    rows = np.arange(5, len(p), 41)
    p[rows] = {"nan": np.nan, "inf": np.inf, "1e30": 1e30}[kind]
    return _tm(p, m.faces, m.visual.uv)


def _shared(name):
    return lambda: load_mesh(shared_mesh(name))


# name -> (builder, expectations). drops: a MeshWarning is expected (faces
# with unusable vertices dropped); visible: something must be drawn with the
# default (back-face culled) parameters; uv: the resulting uv_source.
MESHES = {
    "sphere": (sphere, {}),
    "icosphere-no-uvs": (ico, {"uv": "generated"}),
    "scale-1e-6": (lambda: sphere(1e-6), {}),
    "scale-1e-3": (lambda: sphere(1e-3), {}),
    "scale-1e3": (lambda: sphere(1e3), {}),
    "scale-1e6": (lambda: sphere(1e6), {}),
    "offset-1e5": (lambda: sphere(1.0, 1e5), {}),
    "scale-1e3-offset-1e5": (lambda: sphere(1e3, 1e5), {}),
    "scale-1e-3-offset-1e5": (lambda: sphere(1e-3, 1e5), {"visible": None}),
    "scale-1e-6-offset-1e5": (lambda: sphere(1e-6, 1e5), {"visible": None}),
    "degenerate-faces": (_with_degenerate, {}),
    "needle-triangles": (_with_needles, {}),
    "duplicate-vertices": (_with_duplicates, {}),
    "unused-vertices": (_with_unused, {}),
    "flipped-winding": (_flipped, {}),
    "inconsistent-winding": (_inconsistent, {}),
    "non-manifold-fins": (_non_manifold, {"uv": "generated"}),
    "opposite-sheets": (_opposite_sheets, {}),
    "holes": (_holes, {}),
    "single-triangle": (_triangle, {}),
    "single-triangle-back": (lambda: _triangle(flip=True), {"visible": False}),
    "uvs-constant": (lambda: _uvs("constant"), {}),
    "uvs-some-nan": (lambda: _uvs("nan"), {"uv": "generated"}),
    "uvs-offset-1e6": (lambda: _uvs("offset1e6"), {}),
    "uvs-range-1e6": (lambda: _uvs("range1e6"), {}),
    "uvs-past-float32": (lambda: _uvs("past-float32"), {"uv": "generated"}),
    "positions-nan": (lambda: _bad_positions("nan"), {"drops": True}),
    "positions-inf": (lambda: _bad_positions("inf"), {"drops": True}),
    "positions-1e30": (lambda: _bad_positions("1e30"), {"drops": True}),
    "teapot": (lambda: load_mesh("teapot"), {}),
    "bunny": (_shared("stanford-bunny.obj"), {"uv": "generated"}),
    "suzanne": (_shared("suzanne.obj"), {"uv": "generated"}),
    "spot": (_shared("spot.obj"), {}),
}

# Parameter sets at the edges, crossed with every mesh.
PARAMS = {
    "default": (FurParams(), 0.0),
    "report-default": (FurParams(pattern="report"), 0.0),
    "dense-long-hard-windy": (FurParams(pattern="report", layers=64, length=10.0, softness=1.0, frequency=1e5,
                                        wind_strength=100.0, silhouette="fins"), 1e6),
    "sparse-flat-soft-solid": (FurParams(pattern="report", layers=3, length=0.0, frequency=1e-3, softness=1.0001,
                                         tilt_mode="derivatives", fur_space="solid",
                                         double_sided=True), 12.5),
    "per-layer-plain": (FurParams(pattern="report", layers=16, length=1.0, frequency=3000.0, noise=False,
                                  wind=False, draw="layers", softness=100.0, aa=False, silhouette="polygon"), 0.0),
    # the strand pattern at its limits: the densest lattice, the longest and hardest hairs, every
    # hair's length and thickness drawn down to nearly nothing, strand lighting in the march
    "strands-dense-march-solid": (FurParams(layers=64, length=10.0, softness=1.0, strand_density=1e8,
                                            strand_thickness=0.4, strand_thickness_variation=1.0,
                                            strand_length_variation=0.95, wind_strength=100.0, draw="march",
                                            fur_space="solid", silhouette="fins", opacity="volume"), 1e6),
    "strands-sparse-blinn": (FurParams(layers=3, length=0.0, strand_density=1e-3, strand_thickness=1e-6,
                                       shading="blinn-phong", double_sided=True, draw="layers"), 12.5),
    # the sliced march: --preset report's slabs (the noise read at each slab's ends) in a gale, and
    # more slabs than layers with the longest bent strands
    "report-sliced-march-gale": (FurParams(pattern="report", opacity="report", layers=30, draw="march", march_slabs=4,
                                           wind_strength=100.0, frequency=1e5, silhouette="polygon"), 1e6),
    "strands-sliced-march-long": (FurParams(layers=8, length=10.0, draw="march", march_slabs=1024, gravity=1.0,
                                            clumping=1.0, fur_space="solid"), 12.5),
}

_MESH_CACHE = {}


def build(name):
    """MeshData of a matrix mesh (cached: the matrix renders each one four times)."""
    if name not in _MESH_CACHE:
        make, expect = MESHES[name]
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            obj = make()
            mesh = obj if isinstance(obj, MeshData) else load_mesh(obj)
        dropped = [w for w in caught if issubclass(w.category, MeshWarning)]
        assert bool(dropped) == bool(expect.get("drops")), [str(w.message) for w in caught]
        _MESH_CACHE[name] = mesh
    return _MESH_CACHE[name]


@pytest.mark.parametrize("pname", list(PARAMS))
@pytest.mark.parametrize("mname", list(MESHES))
def test_mesh_matrix(gl, mname, pname):
    mesh = build(mname)
    expect = MESHES[mname][1]
    assert_frames(mesh)
    assert mesh.uv_source == expect.get("uv", "mesh")
    params, t = PARAMS[pname]
    img = render(gl, mesh, params, t)
    visible = expect.get("visible", True)
    if visible is False and params.double_sided:
        visible = True
    assert_sane(gl, img, mesh, params, t, visible=bool(visible))


# Meshes whose skin legitimately shows pixel-sized holes: faces wound the
# wrong way round are culled, and with them the surface behind shows through.
_HOLEY = {"inconsistent-winding", "holes", "flipped-winding"}


@pytest.mark.parametrize("mname", [m for m in MESHES if m not in _HOLEY])
def test_bare_skin_is_clean(gl, mname):
    """The reference of :func:`assert_sane` itself: the bare skin of a sound mesh has no speckle."""
    mesh = build(mname)
    img = render(gl, mesh, FurParams(layers=1))
    assert np.isfinite(img).all()
    assert speckles(img) == 0


def test_nan_and_out_of_range_vertices_drop_their_faces():
    """Which faces go: exactly those with a vertex that is not finite or beyond MAX_COORDINATE."""
    for kind in ("nan", "inf", "1e30"):
        tm = _bad_positions(kind)
        bad_vertex = ~(np.abs(tm.vertices) <= safety.MAX_COORDINATE).all(axis=1)
        n_bad_faces = int(bad_vertex[tm.faces].any(axis=1).sum())
        with pytest.warns(MeshWarning, match=f"dropped {n_bad_faces} of {len(tm.faces)} faces"):
            mesh = load_mesh(tm)
        assert mesh.n_faces == len(tm.faces) - n_bad_faces
        assert np.abs(mesh.positions).max() <= 1.0 + 1e-9
    # all of them bad: a clear error, not an empty render
    p = np.full((3, 3), np.nan)
    with pytest.raises(MeshLoadError, match="not finite"):
        load_mesh(_tm(p, [[0, 1, 2]]))


def test_scales_outside_the_float32_range_are_refused():
    """Beyond the scales that render exactly, loading says so instead of drawing a wrong picture."""
    with pytest.raises(MeshLoadError, match=r"too small to render: radius 1e-13 is below 1e-10.*scale it up"):
        load_mesh(sphere(1e-13))
    with pytest.raises(MeshLoadError, match=r"all 528 have a vertex that is not finite or beyond \+-1e\+15; "
                                            r"coordinates reach 1e\+16: scale the mesh down"):
        load_mesh(sphere(1e16))
    # the edges of the range itself load
    assert load_mesh(sphere(2e-10)).radius == pytest.approx(2e-10)
    assert load_mesh(sphere(1e15)).radius == pytest.approx(1e15)


def test_removed_junk_leaves_the_same_mesh():
    """Degenerate faces and unused vertices go without a trace: same arrays as the clean sphere."""
    clean = load_mesh(sphere())
    assert load_mesh(_with_degenerate()).fingerprint() == clean.fingerprint()
    assert load_mesh(_with_unused()).fingerprint() == clean.fingerprint()


# ----------------------------------------------- invariance under scale/offset
SCALE_CASES = [(1e-6, 0.0), (1e-3, 0.0), (1e3, 0.0), (1e6, 0.0), (1e3, 1e5)]
OFFSET_CASES = [
    (1.0, 1e5),
    (1e-3, 1e5),
    (1e-6, 1e5),
]


@pytest.mark.parametrize("silhouette", ["none", "fins"])
@pytest.mark.parametrize("scale, offset", SCALE_CASES + OFFSET_CASES)
def test_render_is_invariant_under_scale_and_offset(gl, scale, offset, silhouette):
    """The camera frames the mesh, so a scaled or moved mesh must render like the unit one (fins too)."""
    # the report's alpha: the strands' default volume opacity reads the view direction per fragment,
    # which a 1e-6 mesh 1e5 away from the origin rounds (0.7 % of pixels off by up to 0.053 measured;
    # a known limit, docs/look.md)
    params = FurParams(layers=24, noise=True, wind=True, silhouette=silhouette, opacity="report")
    ref = render(gl, load_mesh(sphere()), params, 0.3)
    img = render(gl, load_mesh(sphere(scale, offset)), params, 0.3)
    diff = np.abs(img - ref)
    # 1/255: float32 rounding of a scaled mesh moves an edge by far less than a pixel. A 1e-6 mesh 1e5 away
    # from the origin is at float32's edge: scattered single pixels round differently, 0.32 % of them before
    # the pole caps and 0.44-0.55 % with them (this fixture; 0.55-0.67 % in a fresh process on both, up to
    # 0.023 off), so that case alone may have 1 % off; the mean bound holds for every case
    share = 0.99 if scale <= 1e-6 and offset >= 1e5 else 0.995
    assert (diff <= 1.0 / 255.0).mean() >= share and diff.mean() < 1e-3, \
        f"max {diff.max():.3f}, mean {diff.mean():.5f}"


def test_uv_offset_by_whole_numbers_is_exact(gl):
    """UVs moved by a whole number render identically (the renderer shifts them back)."""
    params = FurParams(layers=24, noise=False, wind=False)
    ref = render(gl, load_mesh(sphere()), params)
    img = render(gl, load_mesh(_uvs("offset1e6")), params)
    assert np.abs(img - ref).max() <= 1.0 / 255.0


# ------------------------------------------------------- property-based sweep
_SWEEP_MESHES = {}


def _sweep_mesh(name):
    if name not in _SWEEP_MESHES:
        _SWEEP_MESHES[name] = {
            "sphere": lambda: load_mesh(sphere()),
            "icosphere": lambda: load_mesh(ico()),
            "teapot": lambda: load_mesh("teapot"),
            "triangle": lambda: load_mesh(_triangle()),
            "holes": lambda: load_mesh(_holes()),
        }[name]()
    return _SWEEP_MESHES[name]


def _log_uniform(lo, hi):
    return st.floats(math.log10(lo), math.log10(hi)).map(lambda e: 10.0 ** e)


fur_params = st.fixed_dictionaries({
    "frequency": st.one_of(st.sampled_from([1e-3, 1e-2, 1.0, 300.0, 1e4, 1e5]), _log_uniform(1e-3, 1e5)),
    # most sweeps use few layers (time); 512 is covered by its own test below
    "layers": st.one_of(st.sampled_from([1, 2, 3, 30, 64]), st.integers(1, 96)),
    "length": st.one_of(st.sampled_from([0.0, 1e-9, 0.08, 10.0]), st.floats(0.0, 10.0)),
    "softness": st.sampled_from([1.0, 1.0 + 1e-7, 1.0001, 1.01, 1.4, 100.0]),
    "wind_strength": st.one_of(st.sampled_from([0.0, 1e-6, 100.0]), st.floats(0.0, 100.0)),
    "wind_speed": st.sampled_from([0.0, 0.5, 1e4]),
    "noise": st.booleans(),
    "wind": st.booleans(),
    "tilt": st.sampled_from([0.0, 0.3, 100.0]),
    "tilt_mode": st.sampled_from(["analytic", "derivatives"]),
    "fur_space": st.sampled_from(["auto", "uv", "solid"]),
    "double_sided": st.booleans(),
    "seed": st.sampled_from([0, 2**32 - 1]),
    "shininess": st.sampled_from([1.0, 24.0, 1e4]),
    "aa": st.booleans(),
    "silhouette": st.sampled_from(["none", "fins", "polygon"]),
    "fin_fade": st.sampled_from([1e-6, 0.35, 1.0]),
})


@settings(max_examples=170, derandomize=True, deadline=None, database=None, print_blob=True,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(kw=fur_params,
       mesh_name=st.sampled_from(["sphere", "icosphere", "teapot", "triangle", "holes"]),
       time_s=st.one_of(st.sampled_from([0.0, 1e6]), st.floats(0.0, 1e6)))
def test_parameter_sweep(gl, kw, mesh_name, time_s):
    mesh = _sweep_mesh(mesh_name)
    params = FurParams(**kw)
    img = render(gl, mesh, params, time_s)
    assert_sane(gl, img, mesh, params, time_s, visible=True)


@pytest.mark.parametrize("layers, mesh_name", [(512, "sphere"), (512, "teapot"), (1024, "sphere")])
def test_many_layers_finish(gl, layers, mesh_name):
    """The layer count bounds the only input-dependent loop (one instance per layer)."""
    mesh = _sweep_mesh(mesh_name)
    params = FurParams(layers=layers, length=0.3)
    img = render(gl, mesh, params, 2.0)      # its time: docs/measure_timing_goals.py (layers_1024)
    assert_sane(gl, img, mesh, params, 2.0)
    with pytest.raises(ValueError, match="layers must be <= 1024, got 1025"):
        FurParams(layers=1025)


# ------------------------------------------------------------- GLSL traps
def _plane_mesh():
    pos, faces, uv = plane(n=8)
    return MeshData(pos, np.tile([0.0, 0.0, 1.0], (len(pos), 1)), np.tile([1.0, 0.0, 0.0, 1.0], (len(pos), 1)),
                    uv, faces, name="plane")


def _ortho_plane(params, size, light_from=(0.0, 0.0, 1.0)):
    """The plane uv = ((x+1)/2, (y+1)/2) seen straight on: pixel centres map to uv exactly (its UVs
    as they are, not scaled to the solid fur's hair size: ``chart_scale`` off)."""
    scene = pyrender.Scene(bg_color=(0.0, 0.0, 0.0, 0.0))
    fur = add_fur(scene, _plane_mesh(), params.replace(chart_scale=False))
    scene.add(pyrender.OrthographicCamera(xmag=1.0, ymag=1.0, znear=0.01, zfar=10.0),
              pose=look_at((0.0, 0.0, 2.0), (0.0, 0.0, 0.0)))
    scene.add(pyrender.DirectionalLight(intensity=3.0), pose=look_at(light_from, (0.0, 0.0, 0.0)))
    return scene, fur


def _layer_alpha(gl, params, layer, size=64):
    gl.resize(size, size)
    scene, _ = _ortho_plane(params, size)
    with layer_only(gl, layer):
        img = gl.render_rgba(scene)
    _STATS["cases"] += 1
    s = (np.arange(size) + 0.5) / size
    S, T = np.meshgrid(s, 1.0 - s)  # top row first
    return img, S, T


@pytest.mark.parametrize("softness", [1.0, 1.0 + 1e-7])
def test_trap_smoothstep_equal_edges_is_a_hard_step(gl, softness):
    """smoothstep(h, h, x) is undefined in GLSL (llvmpipe inverts it): softness 1 must be step(h, x).

    1 + 1e-7 is 1 in float32, so the shader sees equal edges there too.
    """
    N, f, layer = 8, 40.0, 4
    params = FurParams(pattern="report", layers=N, frequency=f, softness=softness, noise=False, wind=False, length=0.01,
                       aa=False)
    img, S, T = _layer_alpha(gl, params, layer)
    x, _ = furmath.fur_value_uv(S, T, f)
    h = layer / N
    hard = (x >= h).astype(float)
    near_edge = np.abs(x - h) < 1e-3  # float32 rounding may flip a pixel sitting on the edge
    a = img[..., 3]
    assert np.isfinite(img).all()
    assert set(np.unique(a[~near_edge])) <= {0.0, 1.0}
    assert np.array_equal(a[~near_edge], hard[~near_edge])
    # an inverted step would be the complement: far from it
    assert np.abs(a - (1.0 - hard))[~near_edge].mean() > 0.99


# measured on llvmpipe: 100 % of pixels within 0.1 up to f = 3e5, 96 % at 1e6
@pytest.mark.parametrize("f, per_pixel", [(1e4, 0.999), (1e5, 0.995), (1e6, 0.9)])
def test_trap_sin_precision_at_large_frequency(gl, f, per_pixel):
    """f * uv up to 2e6 with anti-aliasing off: float32 rounds the argument of sin.

    The phase error is about 2 f |uv| 6e-8 rad (0.012 rad at f = 1e5, 0.12 at
    1e6). The output degrades gracefully: finite, the mean coverage of a
    shell stays that of the formula, and only near the hair edges do pixels
    flip (docs/LIMITS.md). 0.9 at 1e6 leaves room for another GPU's sin.
    """
    N, layer = 10, 3
    params = FurParams(pattern="report", layers=N, frequency=f, noise=False, wind=False, length=0.01, aa=False)
    img, S, T = _layer_alpha(gl, params, layer, size=96)
    x, _ = furmath.fur_value_uv(S, T, f)
    expected = furmath.fur_alpha(x, layer / N, params.softness)
    a = img[..., 3]
    assert np.isfinite(img).all()
    # mean over 9216 pixels of a pattern far finer than a pixel: the sampling
    # error of the mean is ~0.005 (std of alpha ~0.45 / sqrt(9216))
    assert abs(a.mean() - expected.mean()) < 0.03, (a.mean(), expected.mean())
    assert (np.abs(a - expected) < 0.1).mean() >= per_pixel


def test_trap_sin_precision_with_antialiasing(gl):
    """With anti-aliasing on (``aa=True``; off by default), hairs far below a pixel converge to the shell's
    mean coverage, so the float32 phase error at f = 1e6 does not show at all: each shell
    is uniform, and the plane renders the same at f = 1e4, 1e5 and 1e6."""
    images, shells = [], []
    for f in (1e4, 1e5, 1e6):
        params = FurParams(pattern="report", layers=10, frequency=f, noise=False, wind=False, aa=True)
        shells.append(_layer_alpha(gl, params, 3)[0][..., 3])
        gl.resize(W, W)
        images.append(gl.render_rgba(_ortho_plane(params, W)[0]))
        _STATS["cases"] += 1
    for img, shell in zip(images, shells):
        assert np.isfinite(img).all()
        # aa weight = 1 - exp(-0.18 w^2) with w ~ 2 f / 32 rad per pixel: 1 to float precision
        assert np.ptp(shell) < 2e-3 and 0.0 < shell.mean() < 1.0
    for k in (1, 2):
        assert np.abs(shells[k] - shells[0]).max() < 2e-3
        assert np.abs(images[k] - images[0]).max() < 2e-3


def test_trap_normalize_zero_wind_along_the_normal(gl):
    """Wind parallel to the normal has no tangential part: normalize(0) must not reach the strand."""
    base = FurParams(layers=12, length=0.3, noise=False, wind_strength=50.0)
    gl.resize(W, H)
    images = []
    for params in (base.replace(wind_direction=(0.0, 0.0, 1.0)), base.replace(wind_direction=(0.0, 0.0, 0.0)),
                   base.replace(wind=False)):
        scene, _ = _ortho_plane(params, W)
        images.append(gl.render_rgba(scene, time=0.25))
        _STATS["cases"] += 1
    for img in images:
        assert np.isfinite(img).all()
    # on a plane facing +z, wind along z (and no wind at all) bends nothing
    assert np.abs(images[0] - images[2]).max() < 1e-5
    assert np.abs(images[1] - images[2]).max() < 1e-5


@pytest.mark.parametrize("layers", [1, 8])
def test_trap_normalize_zero_interpolated_normal(gl, layers):
    """normalize(vec3(0)) is NaN on llvmpipe: a quad whose left vertices face +z and right
    vertices -z interpolates to an exactly zero normal on its centre line.

    The camera is shifted by half a pixel so that pixel column 31 sits on
    x = 0 exactly (dyadic numbers: the interpolation is exact there). Lit
    from both sides, either valid normal is lit; a NaN normal loses all
    diffuse light (max(NaN, 0) = 0 here) and the column turns dark.
    """
    pos = np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], float)
    nrm = np.array([[0, 0, 1], [0, 0, -1], [0, 0, -1], [0, 0, 1]], float)
    tan = np.array([[1, 0, 0, 1], [1, 0, 0, -1], [1, 0, 0, -1], [1, 0, 0, 1]], float)
    mesh = MeshData(pos, nrm, tan, (pos[:, :2] + 1) / 2, [[0, 1, 2], [0, 2, 3]])
    scene = pyrender.Scene(bg_color=(0.0, 0.0, 0.0, 0.0))
    # aa on (as measured when written): the neighbour bounds assume smooth hair edges
    add_fur(scene, mesh, FurParams(pattern="report", layers=layers, noise=False, wind=False, double_sided=True, length=0.05,
                                   aa=True))
    c = 1.0 / 64.0
    scene.add(pyrender.OrthographicCamera(xmag=1.0, ymag=1.0, znear=0.01, zfar=10.0),
              pose=look_at((c, c, 2.0), (c, c, 0.0)))
    for z in (1.0, -1.0):
        scene.add(pyrender.DirectionalLight(intensity=3.0), pose=look_at((0.3, 0.2, z), (0.0, 0.0, 0.0)))
    gl.resize(64, 64)
    img = gl.render_rgba(scene)
    _STATS["cases"] += 1
    assert np.isfinite(img).all()
    y = _luma(img)[8:56]
    left, mid, right = y[:, 30], y[:, 31], y[:, 32]
    lo, hi = np.minimum(left, right), np.maximum(left, right)
    # 0.02: the fallback normal is one of the two sides' normals, shaded a pixel away
    assert ((mid >= lo - 0.02) & (mid <= hi + 0.02)).all(), (mid.min(), lo.min())


def test_trap_cancelling_vertex_normals(gl):
    """Two sheets wound both ways on shared vertices: the summed normal is exactly zero."""
    mesh = load_mesh(_opposite_sheets())
    assert_frames(mesh)
    img = render(gl, mesh, FurParams(double_sided=True, length=0.2))
    assert_sane(gl, img, mesh, FurParams(double_sided=True, length=0.2))


def test_trap_pow_of_zero_and_light_from_behind(gl):
    """pow(max(n.h, 0), shininess) with n.h <= 0: a light behind the surface adds nothing,
    whatever the specular factor and exponent (no pow(negative) NaN, no 0^0 = 1)."""
    gl.resize(W, H)
    images = []
    for spec, shin in ((0.0, 24.0), (100.0, 1.0), (100.0, 1e4)):
        params = FurParams(layers=8, noise=False, wind=False, specular=spec, shininess=shin, tilt=0.0)
        scene, _ = _ortho_plane(params, W, light_from=(0.0, 0.3, -1.0))
        images.append(gl.render_rgba(scene))
        _STATS["cases"] += 1
    for img in images:
        assert np.isfinite(img).all()
        assert img[..., 3].max() == 1.0
    assert np.abs(images[1] - images[0]).max() < 1e-6
    assert np.abs(images[2] - images[0]).max() < 1e-6


@pytest.mark.parametrize("tilt_mode", ["analytic", "derivatives"])
def test_trap_zero_derivative_constant_uvs(gl, tilt_mode):
    """Constant UVs: the fur value is constant, dFdx/dFdy are zero and the UV frame is degenerate.

    Each shell is then uniform: alpha everywhere equals the formula at that one value.
    """
    N, f, layer = 10, 300.0, 2
    s0 = 0.37
    pos, faces, _ = plane(n=8)
    mesh = load_mesh(_tm(pos, faces, np.full((len(pos), 2), s0)))
    assert_frames(mesh)
    params = FurParams(layers=N, frequency=f, noise=False, wind=False, length=0.01, tilt=1.0,
                       tilt_mode=tilt_mode, fur_space="uv", aa=False,
                       pattern="report")   # the report's function, whose formula the test checks (with the
    # strands, main's expected 0 held only because that one point missed every hair; now it hits one)
    gl.resize(W, W)
    scene = pyrender.Scene(bg_color=(0.0, 0.0, 0.0, 0.0))
    add_fur(scene, mesh, params)
    scene.add(pyrender.OrthographicCamera(xmag=0.5, ymag=0.5, znear=0.01, zfar=10.0),
              pose=look_at((0.0, 0.0, 2.0), (0.0, 0.0, 0.0)))
    scene.add(pyrender.DirectionalLight(intensity=3.0), pose=look_at((0, 0, 1), (0, 0, 0)))
    with layer_only(gl, layer):
        img = gl.render_rgba(scene)
    _STATS["cases"] += 1
    x, _ = furmath.fur_value_uv(s0, s0, f)
    expected = float(furmath.fur_alpha(x, layer / N, params.softness))
    assert np.isfinite(img).all()
    assert np.abs(img[..., 3] - expected).max() < 2e-3
    # and the colour is uniform too: the tilted normal does not flicker
    assert np.ptp(img[..., :3].reshape(-1, 3), axis=0).max() < 2e-3


def test_trap_huge_time_keeps_the_gust_phase(gl):
    """Time 1e6 s: the wind phase is reduced in float64, so t = 1e6 (a whole number of
    gust periods at 0.5 Hz) looks like t = 0 and a frame step is still a small change."""
    mesh = _sweep_mesh("sphere")
    params = FurParams(layers=12, length=0.3, noise=False, aa=True)   # smooth hairs: the bound is on the gust
    a = render(gl, mesh, params, 0.0)
    b = render(gl, mesh, params, 1e6)
    c = render(gl, mesh, params, 1e6 + 1.0 / 30.0)
    assert np.abs(a - b).max() < 1e-3
    assert 0.0 < np.abs(b - c).max() < 0.5


def test_trap_nan_never_reaches_the_blend(gl):
    """Every path by which a NaN could enter is closed before the GPU.

    NaN vertices lose their faces in the loader; NaN UVs are replaced by
    generated ones; MeshData refuses non-finite arrays outright; so the
    float output stays finite (checked on a bright background, where a NaN
    alpha in the blend would poison the pixel).
    """
    tm = _bad_positions("nan")
    tm.visual = trimesh.visual.TextureVisuals(uv=np.where(np.arange(len(tm.vertices))[:, None] % 3 == 0,
                                                          np.nan, _SPHERE.uvs))
    with pytest.warns(MeshWarning):
        mesh = load_mesh(tm)
    assert mesh.uv_source == "generated"
    img = render(gl, mesh, FurParams(layers=16), bg=(1.0, 1.0, 1.0, 1.0))
    assert np.isfinite(img).all()
    assert speckles(img) == 0
    s = _SPHERE
    bad = s.positions.copy()
    bad[3] = np.nan
    with pytest.raises(ValueError, match="non-finite"):
        MeshData(bad, s.normals, s.tangents, s.uvs, s.faces)


def test_trap_values_past_float32_are_refused(gl):
    """A MeshData built directly (not through load_mesh) with coordinates past float32."""
    s = _SPHERE
    with pytest.raises(ValueError):
        mesh = MeshData(s.positions * 1e39, s.normals, s.tangents, s.uvs, s.faces)
        render(gl, mesh, FurParams(layers=4))


# ------------------------------------------------------- docs/LIMITS.md
def _limits_script():
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parents[1] / "docs" / "limits.py"
    spec = importlib.util.spec_from_file_location("furscene_docs_limits", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_limits_page_says_what_the_code_does():
    """docs/LIMITS.md regenerated from the current code's limits and defaults is the page."""
    limits = _limits_script()
    diff = limits.check(limits.PAGE.read_text())
    assert not diff, ("docs/LIMITS.md disagrees with the code (run python docs/limits.py):\n"
                      + "\n".join(diff[:20]))


def test_limits_page_measurements_still_hold():
    """The page's measured lines, measured again (a fresh process: it makes its own GL context)."""
    import json
    import subprocess
    import sys

    limits = _limits_script()
    page = limits.parse_measured(limits.PAGE.read_text())
    p = subprocess.run([sys.executable, str(limits.PAGE.parent / "limits.py"), "--measure-json"],
                       capture_output=True, text=True, timeout=300, check=False)
    assert p.returncode == 0, p.stderr[-800:]
    now = json.loads(p.stdout.strip().splitlines()[-1])
    if now["renderer"] == page["renderer"]:
        assert now["gl_max_samples"] == page["gl_max_samples"]
        assert now["msaa_over_limit"] == page["msaa_over_limit"]
    assert now["invariance_max_diff"].keys() == page["invariance_max_diff"].keys()
    # one 8-bit step of slack: another GL may round an edge pixel differently
    for key, value in now["invariance_max_diff"].items():
        assert value <= page["invariance_max_diff"][key] + 1 / 255, (key, value)
    assert now["time_big_max_diff"] <= page["time_big_max_diff"] + 1 / 255
