"""Geometry tests: MeshData, normals/tangents, primitives, UV generation, loading.

Pure numpy/trimesh, no GL. The real meshes in ``<repo>/../shared/meshes``
(or ``$FURSCENE_SHARED_MESHES``) are optional; their tests skip without them.
"""
from __future__ import annotations

import dataclasses
import os
from pathlib import Path

import numpy as np
import pytest
import trimesh

from furscene.geometry.loading import MeshLoadError, from_trimesh, load_mesh
from furscene.geometry.meshdata import MeshData
from furscene.geometry.primitives import read_bpt, utah_teapot, uv_sphere
from furscene.geometry.tangents import (corner_tangents, face_normals, orthonormal_frame,
                               vertex_normals, vertex_tangents)
from furscene.geometry.uvgen import generate_uvs, unwrap_seam

TEAPOT_K = 10
TEAPOT_NV = (TEAPOT_K + 1) ** 2  # vertices per patch (see utah_teapot)
ASSETS = Path(__file__).resolve().parents[1] / "assets"


def _shared_meshes_dir():
    env = os.environ.get("FURSCENE_SHARED_MESHES")
    return Path(env) if env else Path(__file__).resolve().parents[2] / "shared" / "meshes"


def assert_frames(positions, normals, tangents, tol=1e-6):
    """Finite, unit normals and tangents, t orthogonal to n, w in {-1, +1}."""
    assert np.isfinite(positions).all()
    assert np.isfinite(normals).all() and np.isfinite(tangents).all()
    np.testing.assert_allclose(np.linalg.norm(normals, axis=1), 1.0, atol=tol)
    np.testing.assert_allclose(np.linalg.norm(tangents[:, :3], axis=1), 1.0, atol=tol)
    assert np.abs(np.einsum("ij,ij->i", normals, tangents[:, :3])).max() < tol
    assert set(np.unique(tangents[:, 3])) <= {-1.0, 1.0}


def assert_mesh_frames(mesh):
    assert_frames(mesh.positions, mesh.normals, mesh.tangents)
    assert mesh.uvs.shape == (mesh.n_vertices, 2) and np.isfinite(mesh.uvs).all()


@pytest.fixture(scope="module")
def sphere():
    return uv_sphere(radius=2.0, segments=24, rings=12)


@pytest.fixture(scope="module")
def teapot():
    return utah_teapot(subdivisions=TEAPOT_K)


# ---------------------------------------------------------------- MeshData

def _tri_arrays():
    pos = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], float)
    nrm = np.tile([0.0, 0.0, 1.0], (3, 1))
    tan = np.tile([1.0, 0.0, 0.0, 1.0], (3, 1))
    uv = pos[:, :2].copy()
    faces = np.array([[0, 1, 2]])
    return pos, nrm, tan, uv, faces


def test_meshdata_casts_and_freezes():
    pos, nrm, tan, uv, faces = _tri_arrays()
    m = MeshData(pos.astype(np.float32), nrm, tan, uv, faces.astype(np.int64), name="tri")
    assert m.positions.dtype == np.float64 and m.faces.dtype == np.int32
    assert m.positions.flags.c_contiguous and not m.positions.flags.writeable
    for arr in (m.normals, m.tangents, m.uvs, m.faces, m.bounds, m.center):
        assert not arr.flags.writeable
    with pytest.raises(ValueError):
        m.positions[0, 0] = 5.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        m.name = "other"
    pos[0, 0] = 9.0  # the caller's array is copied, not aliased
    assert m.positions[0, 0] == 0.0
    assert (m.n_vertices, m.n_faces) == (3, 1)
    np.testing.assert_allclose(m.bounds, [[0, 0, 0], [1, 1, 0]])
    np.testing.assert_allclose(m.center, [0.5, 0.5, 0])
    assert m.radius == pytest.approx(np.sqrt(0.5))
    r = repr(m)
    assert "tri" in r and "n_vertices=3" in r and "n_faces=1" in r and "uv_source='mesh'" in r


def test_meshdata_fingerprint():
    pos, nrm, tan, uv, faces = _tri_arrays()
    a = MeshData(pos, nrm, tan, uv, faces)
    b = MeshData(pos.copy(), nrm, tan, uv, faces, name="renamed")
    assert a.fingerprint() == b.fingerprint() == a.fingerprint()
    assert len(a.fingerprint()) == 40
    uv2 = uv.copy()
    uv2[0, 0] = 0.25
    assert MeshData(pos, nrm, tan, uv2, faces).fingerprint() != a.fingerprint()
    assert MeshData(pos, nrm, tan, uv, faces, uv_source="generated").fingerprint() != a.fingerprint()


@pytest.mark.parametrize("field, value, words", [
    ("positions", np.zeros((3, 2)), "positions"),
    ("normals", np.zeros((2, 3)), "normals"),
    ("normals", np.zeros((3, 3)), "normals"),
    ("tangents", np.tile([1.0, 0, 0, 0.5], (3, 1)), "w must be"),
    ("tangents", np.tile([0.0, 0, 1, 1], (3, 1)), "orthogonal"),
    ("uvs", np.full((3, 2), np.nan), "uvs"),
    ("positions", np.array([[0, 0, 0], [1, 0, 0], [np.inf, 1, 0]]), "non-finite"),
    ("faces", np.array([[0, 1, 3]]), "out of range"),
    ("faces", np.array([[0, 1, -1]]), "out of range"),
    ("faces", np.zeros((0, 3), int), "no faces"),
    ("faces", np.array([[0.0, 1.0, 2.0]]), "integer"),
    ("uv_source", "magic", "uv_source"),
])
def test_meshdata_rejects(field, value, words):
    pos, nrm, tan, uv, faces = _tri_arrays()
    kw = dict(positions=pos, normals=nrm, tangents=tan, uvs=uv, faces=faces)
    kw[field] = value
    with pytest.raises(ValueError, match=words):
        MeshData(**kw)


def test_meshdata_rejects_collapsed_positions():
    _, nrm, tan, uv, faces = _tri_arrays()
    with pytest.raises(ValueError, match="coincide"):
        MeshData(np.ones((3, 3)), nrm, tan, uv, faces)


# ------------------------------------------------------- normals, tangents

@pytest.mark.parametrize("n", [
    [0, 0, 1], [0, 0, -1], [1, 0, 0], [0, -1, 0], [1, 0, -0.0], [0, 1, -0.0], [1e-12, -1e-12, -1], [1, 1, 1],
])
def test_orthonormal_frame_special_directions(n):
    t, b = orthonormal_frame(np.array([n], float))
    nn = np.array(n, float) / np.linalg.norm(n)
    assert np.isfinite(t).all() and np.isfinite(b).all()
    np.testing.assert_allclose([np.linalg.norm(t), np.linalg.norm(b)], 1.0, atol=1e-12)
    assert abs(t[0] @ nn) < 1e-12 and abs(b[0] @ nn) < 1e-12 and abs(t[0] @ b[0]) < 1e-12
    np.testing.assert_allclose(b[0], np.cross(nn, t[0]), atol=1e-12)


def test_orthonormal_frame_random_and_rejects_zero():
    n = np.random.default_rng(0).normal(size=(1000, 3))
    t, b = orthonormal_frame(n)
    nn = n / np.linalg.norm(n, axis=1, keepdims=True)
    assert_frames(np.zeros((1000, 3)), nn, np.concatenate([t, np.ones((1000, 1))], 1), tol=1e-12)
    np.testing.assert_allclose(b, np.cross(nn, t), atol=1e-12)
    with pytest.raises(ValueError, match="normals"):
        orthonormal_frame(np.array([[0.0, 0, 0]]))


def test_degenerate_face_gives_no_nan_normals():
    pos = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [2, 0, 0], [5, 5, 5], [np.nan, 0, 0]], float)
    faces = np.array([
        [0, 1, 2],  # good, normal +Z
        [0, 1, 3],  # collinear: zero area
        [1, 1, 2],  # repeated vertex
        [3, 3, 3],  # a point
        [0, 4, 4],  # vertex 4 only in degenerate faces
        [0, 1, 5],  # NaN vertex
    ])
    fn, valid = face_normals(pos, faces)
    assert valid.tolist() == [True, False, False, False, False, False]
    np.testing.assert_allclose(fn[0], [0, 0, 1])
    assert (fn[1:] == 0).all()
    vn = vertex_normals(pos, faces)
    assert np.isfinite(vn).all()
    np.testing.assert_allclose(np.linalg.norm(vn, axis=1), 1.0, atol=1e-12)
    np.testing.assert_allclose(vn[:3], np.tile([0, 0, 1.0], (3, 1)), atol=1e-12)
    # 3 and 4 touch only degenerate faces: they inherit a neighbour's normal.
    np.testing.assert_allclose(vn[3], [0, 0, 1], atol=1e-12)
    np.testing.assert_allclose(vn[4], [0, 0, 1], atol=1e-12)


def test_vertex_normals_isolated_and_cancelling_vertices():
    # Two coincident triangles with opposite winding: normals cancel at every
    # vertex, so they fall back to the direction from the bounding-box centre.
    pos = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [9, 9, 9]], float)
    faces = np.array([[0, 1, 2], [0, 2, 1]])
    vn = vertex_normals(pos, faces)
    assert np.isfinite(vn).all()
    np.testing.assert_allclose(np.linalg.norm(vn, axis=1), 1.0, atol=1e-12)
    c = 0.5 * (pos.min(0) + pos.max(0))
    np.testing.assert_allclose(vn[3], (pos[3] - c) / np.linalg.norm(pos[3] - c))


def test_vertex_normals_angle_weighted_on_cube():
    box = trimesh.creation.box()
    vn = vertex_normals(box.vertices, box.faces)
    # Angle weighting is symmetric on a cube corner whatever the triangulation.
    np.testing.assert_allclose(np.abs(vn), 1 / np.sqrt(3), atol=1e-12)
    assert (np.einsum("ij,ij->i", vn, box.vertices) > 0).all()


def test_degenerate_uv_triangle_falls_back_to_finite_frame():
    pos = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0.5]], float)
    faces = np.array([[0, 1, 2], [1, 3, 2]])
    nrm = vertex_normals(pos, faces)
    uv = np.full((4, 2), 0.3)  # every UV triangle collapsed to a point
    tan = vertex_tangents(pos, nrm, uv, faces)
    assert_frames(pos, nrm, tan, tol=1e-9)
    np.testing.assert_allclose(tan[:, :3], orthonormal_frame(nrm)[0], atol=1e-12)
    assert (tan[:, 3] == 1).all()
    # Non-finite and collinear UVs behave the same.
    for bad in (np.array([[0, 0], [1, 1], [2, 2], [3, 3]], float), np.full((4, 2), np.nan)):
        tan = vertex_tangents(pos, nrm, bad, faces)
        assert_frames(pos, nrm, tan, tol=1e-9)


def test_one_degenerate_uv_face_does_not_spoil_its_neighbours():
    # A flat strip with s along +x; the last face has all-equal UVs.
    pos = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0], [2, 1, 0]], float)
    faces = np.array([[0, 1, 2], [1, 3, 2], [1, 4, 3]])
    uv = pos[:, :2].copy()
    uv[4] = uv[1]
    tan = vertex_tangents(pos, vertex_normals(pos, faces), uv, faces)
    np.testing.assert_allclose(tan[:, :3], np.tile([1.0, 0, 0], (5, 1)), atol=1e-12)


def test_uv_seam_wrap_does_not_scramble_generated_tangents():
    m = from_trimesh(trimesh.creation.icosphere(subdivisions=3))
    assert m.uv_source == "generated"
    p = m.positions
    phi = np.arctan2(-p[:, 2], p[:, 0])
    expected = np.stack([-np.sin(phi), 0 * phi, -np.cos(phi)], 1)
    away_from_poles = np.hypot(p[:, 0], p[:, 2]) > 0.3
    dots = np.einsum("ij,ij->i", expected, m.tangents[:, :3])[away_from_poles]
    assert dots.min() > 0.999
    assert (m.tangents[away_from_poles, 3] == 1).all()
    # Without unwrapping, the faces across the seam flip the seam tangents.
    naive = vertex_tangents(p, m.normals, m.uvs, m.faces)
    assert np.einsum("ij,ij->i", expected, naive[:, :3])[away_from_poles].min() < 0
    again = corner_tangents(p, m.normals, unwrap_seam(m.uvs, m.faces), m.faces)
    np.testing.assert_allclose(again, m.tangents)


# ------------------------------------------------------------------ sphere

def test_sphere_topology(sphere):
    S, R = 24, 12
    assert sphere.n_vertices == (S + 1) * (R - 1) + 2 * S
    assert sphere.n_faces == 2 * S * (R - 1)
    assert sphere.uv_source == "mesh" and sphere.name == "sphere"
    fn, valid = face_normals(sphere.positions, sphere.faces)
    assert valid.all()  # no degenerate pole triangles
    centroids = sphere.positions[sphere.faces].mean(axis=1)
    assert (np.einsum("ij,ij->i", fn, centroids) > 0).all()  # CCW from outside
    np.testing.assert_allclose(np.linalg.norm(sphere.positions, axis=1), 2.0)
    np.testing.assert_allclose(sphere.normals, sphere.positions / 2.0, atol=1e-15)
    assert sphere.radius == pytest.approx(2.0)
    assert sphere.uvs.min() >= 0 and sphere.uvs.max() <= 1
    # Seam column: s = 0 and s = 1 vertices at identical positions.
    s0 = np.where(sphere.uvs[:, 0] == 0)[0]
    s1 = np.where(sphere.uvs[:, 0] == 1)[0]
    assert len(s0) == len(s1) == R - 1
    np.testing.assert_array_equal(sphere.positions[s0], sphere.positions[s1])
    # t = 0 at y = -r, t = 1 at y = +r.
    np.testing.assert_allclose(sphere.positions[:, 1], -2.0 * np.cos(np.pi * sphere.uvs[:, 1]), atol=1e-12)


def _sphere_point(s, t, r=2.0):
    phi, theta = 2 * np.pi * s, np.pi * t
    return r * np.stack([np.sin(theta) * np.cos(phi), -np.cos(theta), -np.sin(theta) * np.sin(phi)], -1)


def test_sphere_frames_match_analytic(sphere):
    assert_mesh_frames(sphere)
    s, t = sphere.uvs[:, 0], sphere.uvs[:, 1]
    h = 1e-6
    np.testing.assert_allclose(_sphere_point(s, t), sphere.positions, atol=1e-12)
    dps = _sphere_point(s + h, t) - _sphere_point(s - h, t)
    # The formula is smooth through the poles, so central differences work there too.
    dpt = _sphere_point(s, t + h) - _sphere_point(s, t - h)
    pole = (t == 0) | (t == 1)
    interior = ~pole
    t_expect = dps[interior] / np.linalg.norm(dps[interior], axis=1, keepdims=True)
    np.testing.assert_allclose(sphere.tangents[interior, :3], t_expect, atol=1e-6)
    # At the poles dP/ds vanishes; the tangent is its limit along the meridian.
    phi = 2 * np.pi * s[pole]
    np.testing.assert_allclose(sphere.tangents[pole, :3],
                               np.stack([-np.sin(phi), 0 * phi, -np.cos(phi)], 1), atol=1e-12)
    b = sphere.tangents[:, 3:] * np.cross(sphere.normals, sphere.tangents[:, :3])
    b_expect = dpt / np.linalg.norm(dpt, axis=1, keepdims=True)
    np.testing.assert_allclose(b, b_expect, atol=1e-6)
    assert (sphere.tangents[:, 3] == 1).all()


def test_vertex_tangents_reproduce_sphere_frames(sphere):
    tan = vertex_tangents(sphere.positions, sphere.normals, sphere.uvs, sphere.faces)
    assert_frames(sphere.positions, sphere.normals, tan)
    assert (tan[:, 3] == 1).all()
    dots = np.einsum("ij,ij->i", tan[:, :3], sphere.tangents[:, :3])
    pole = (sphere.uvs[:, 1] == 0) | (sphere.uvs[:, 1] == 1)
    seam = (sphere.uvs[:, 0] == 0) | (sphere.uvs[:, 0] == 1)
    assert dots[~pole & ~seam].min() > 0.9999
    # Seam and pole vertices only see faces on one side: off by half a segment.
    assert dots.min() > np.cos(np.pi / 24) - 1e-9


@pytest.mark.parametrize("bad", [dict(radius=0), dict(radius=np.nan), dict(segments=2), dict(rings=1),
                                 dict(segments=3.5)])
def test_sphere_rejects_bad_arguments(bad):
    with pytest.raises(ValueError):
        uv_sphere(**bad)


def test_mirrored_uvs_flip_handedness(sphere, teapot):
    for mesh in (sphere, teapot):
        tan = vertex_tangents(mesh.positions, mesh.normals, mesh.uvs, mesh.faces)
        mirrored = mesh.uvs * [-1, 1] + [1, 0]  # s -> 1 - s
        tan_m = vertex_tangents(mesh.positions, mesh.normals, mirrored, mesh.faces)
        used = np.unique(mesh.faces)
        np.testing.assert_array_equal(tan_m[used, 3], -tan[used, 3])
        np.testing.assert_allclose(tan_m[used, :3], -tan[used, :3], atol=1e-9)
        # The binormal w * cross(n, t) is unchanged: it still follows +t.
        b = tan[:, 3:] * np.cross(mesh.normals, tan[:, :3])
        b_m = tan_m[:, 3:] * np.cross(mesh.normals, tan_m[:, :3])
        np.testing.assert_allclose(b_m[used], b[used], atol=1e-9)


# ------------------------------------------------------------------ teapot

def _patch(p):
    return slice(p * TEAPOT_NV, (p + 1) * TEAPOT_NV)


def _patch_centre(p):
    half = TEAPOT_K // 2
    return p * TEAPOT_NV + half * (TEAPOT_K + 1) + half


def assert_teapot_outward(m):
    assert np.isfinite(m.positions).all() and np.isfinite(m.normals).all()
    np.testing.assert_allclose(np.linalg.norm(m.normals, axis=1), 1.0, atol=1e-12)
    d = np.einsum("ij,ij->i", m.normals, m.positions - m.center)
    assert d.mean() > 0
    # Per patch. The rim (0-3) is a lip whose inner wall faces the opening,
    # so its mean is legitimately negative; its crest must face up instead.
    for p in range(4, 32):
        assert d[_patch(p)].mean() > 0, f"patch {p} faces inward"
    up = np.array([0.0, 1.0, 0.0])
    for p in range(4):
        assert m.normals[_patch_centre(p)] @ up > 0.99, f"rim patch {p}"
    # The patch centres, part by part (spout towards +X, Y up).
    for p in range(32):
        i = _patch_centre(p)
        pos, n = m.positions[i], m.normals[i]
        radial = np.array([pos[0], 0.0, pos[2]]) / np.hypot(pos[0], pos[2])
        if 4 <= p < 12:  # body
            assert n @ radial > 0.4, f"body patch {p}"
        elif 12 <= p < 20:  # handle and spout: half tubes split at z = 0
            assert n[2] * np.sign(pos[2]) > 0.05, f"handle/spout patch {p}"
        elif 24 <= p < 28:  # lid
            assert n[1] > 0.9, f"lid patch {p}"
        elif 28 <= p:  # bottom
            assert n[1] < -0.9, f"bottom patch {p}"
    # Face winding agrees with the vertex normals: CCW seen from outside.
    fn, valid = face_normals(m.positions, m.faces)
    assert valid.all()
    assert (np.einsum("ij,ij->i", fn, m.normals[m.faces].mean(axis=1)) > 0).all()


def test_teapot_frames(teapot):
    assert teapot.name == "teapot" and teapot.uv_source == "mesh"
    assert teapot.n_vertices == 32 * TEAPOT_NV
    assert_mesh_frames(teapot)
    lo, hi = teapot.bounds
    np.testing.assert_allclose([lo[1], hi[1]], [0.0, 3.15], atol=1e-12)  # Y up, on the ground
    assert hi[0] > 3.4 and lo[0] == pytest.approx(-3.0)  # spout +X, handle -X
    # binormal follows +t (dP/dv): w * cross(n, t) . dP/dt > 0 on every used vertex
    used = np.unique(teapot.faces)
    assert (teapot.tangents[used, 3] == 1).all()


def test_teapot_normals_point_outward(teapot):
    assert_teapot_outward(teapot)


def test_teapot_collapsed_edges_have_sensible_frames(teapot):
    p = teapot.positions
    knob = np.where(np.linalg.norm(p - [0, 3.15, 0], axis=1) < 1e-9)[0]
    bottom = np.where(np.linalg.norm(p, axis=1) < 1e-9)[0]
    # Four patches collapse an edge onto each point, one vertex per grid column.
    assert len(knob) == len(bottom) == 4 * (TEAPOT_K + 1)
    for idx, expect in ((knob, [0, 1, 0]), (bottom, [0, -1, 0])):
        assert_frames(p[idx], teapot.normals[idx], teapot.tangents[idx], tol=1e-9)
        np.testing.assert_allclose(teapot.normals[idx], np.tile(expect, (len(idx), 1)), atol=1e-4)
        # Each keeps its own meridian's tangent: they fan out, not one vector.
        assert np.unique(teapot.tangents[idx, :3].round(6), axis=0).shape[0] > TEAPOT_K


def test_teapot_uvs_per_patch_atlas(teapot):
    uv = teapot.uvs.reshape(32, TEAPOT_NV, 2)
    cell = np.floor(uv.min(axis=1))
    np.testing.assert_array_equal(cell, np.floor(uv.max(axis=1) - 1e-12))  # one cell each
    assert len({tuple(c) for c in cell}) == 32  # patches never share UVs
    # Density: 3-D area per UV area is about 2 L0^2 = 2 (pi * radius)^2 on every
    # patch (a unit of s spans 2 L0, a unit of t spans L0: round hairs).
    tri = teapot.positions[teapot.faces]
    area3 = 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
    tuv = teapot.uvs[teapot.faces]
    d1, d2 = tuv[:, 1] - tuv[:, 0], tuv[:, 2] - tuv[:, 0]
    area2 = 0.5 * np.abs(d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0])
    patch = teapot.faces[:, 0] // TEAPOT_NV
    ratio = np.bincount(patch, area3) / np.bincount(patch, area2) / (2.0 * (np.pi * teapot.radius) ** 2)
    assert ratio.min() > 0.5 and ratio.max() < 1.5


def test_teapot_fixes_inward_patches_in_the_data(tmp_path):
    text = (ASSETS / "newell-teapot.bpt").read_text()
    lines = text.splitlines()
    for p in (0, 5, 13, 18, 21, 30):  # reverse the columns: normal flips
        idx = np.array(lines[1 + p].split(","), int).reshape(4, 4)[:, ::-1]
        lines[1 + p] = ",".join(map(str, idx.ravel()))
    path = tmp_path / "mixed.bpt"
    path.write_text("\n".join(lines) + "\n")
    assert_teapot_outward(utah_teapot(subdivisions=TEAPOT_K, path=path))


def test_teapot_subdivisions_and_bad_input(tmp_path):
    small = utah_teapot(subdivisions=2)
    assert small.n_vertices == 32 * 9
    assert_mesh_frames(small)
    with pytest.raises(ValueError):
        utah_teapot(subdivisions=0)
    bad = tmp_path / "bad.bpt"
    bad.write_text("1\n1,2,3\n")
    with pytest.raises(ValueError, match="16"):
        utah_teapot(path=bad)
    with pytest.raises(ValueError, match="out of range"):
        read_bpt("1\n" + ",".join(["1"] * 15 + ["9"]) + "\n1\n0,0,0\n")
    with pytest.raises(ValueError, match="cannot read"):
        utah_teapot(path=tmp_path / "missing.bpt")


# ------------------------------------------------------------------ uvgen

def test_generate_uvs_spherical_projection(sphere):
    uv = generate_uvs(sphere.positions, sphere.normals, sphere.faces)
    assert uv.shape == (sphere.n_vertices, 2) and np.isfinite(uv).all()
    assert uv.min() >= 0 and uv.max() <= 1
    np.testing.assert_allclose(uv[:, 1], sphere.uvs[:, 1], atol=1e-12)
    interior = (sphere.uvs[:, 1] > 0) & (sphere.uvs[:, 1] < 1) & (sphere.uvs[:, 0] < 1)
    np.testing.assert_allclose(uv[interior, 0], sphere.uvs[interior, 0], atol=1e-12)
    # A vertex at the centre itself uses its normal's direction.
    pos = np.array([[0, 0, 0], [1, 0, 0], [-1, 0, 0], [0, 1, 1], [0, -1, -1]], float)
    uv = generate_uvs(pos, np.tile([0, 1.0, 0], (5, 1)), np.array([[0, 1, 3]]))
    assert np.isfinite(uv).all() and uv[0, 1] == pytest.approx(1.0)


# ----------------------------------------------------------------- loading

def test_load_builtins():
    s = load_mesh("sphere")
    t = load_mesh("teapot")
    assert s.name == "sphere" and t.name == "teapot"
    for m in (s, t):
        assert_mesh_frames(m)


@pytest.mark.parametrize("make", [
    lambda: trimesh.creation.icosphere(subdivisions=2),
    lambda: trimesh.creation.box(extents=[1, 2, 3]),
    lambda: trimesh.creation.cylinder(radius=0.5, height=2.0, sections=16),
    lambda: trimesh.creation.torus(1.0, 0.3),
])
def test_from_trimesh_without_uvs(make):
    mesh = make()
    m = from_trimesh(mesh, name="x")
    assert m.uv_source == "generated" and m.name == "x"
    assert m.n_faces == len(mesh.faces)
    assert_mesh_frames(m)
    assert m.uvs.min() >= 0 and m.uvs.max() <= 1
    # Outward normals on these closed shapes.
    fn, _ = face_normals(m.positions, m.faces)
    assert (np.einsum("ij,ij->i", fn, m.normals[m.faces].mean(axis=1)) > 0).all()


def test_from_trimesh_keeps_uvs_and_drops_degenerate_faces():
    sphere = uv_sphere(segments=8, rings=4)
    pos = np.vstack([sphere.positions, [[5, 5, 5], [np.nan, 0, 0]]])
    uv = np.vstack([sphere.uvs, [[0.5, 0.5], [0.1, 0.1]]])
    extra = np.array([[0, 0, 1], [8, 8, 8], [3, 4, sphere.n_vertices + 1]])
    mesh = trimesh.Trimesh(pos, np.vstack([sphere.faces, extra]), process=False,
                           visual=trimesh.visual.TextureVisuals(uv=uv))
    m = from_trimesh(mesh)
    assert m.uv_source == "mesh"
    assert m.n_faces == sphere.n_faces and m.n_vertices == sphere.n_vertices  # unused removed
    np.testing.assert_array_equal(m.uvs, sphere.uvs)
    np.testing.assert_allclose(m.tangents, vertex_tangents(m.positions, m.normals, m.uvs, m.faces))
    assert_mesh_frames(m)


def test_from_trimesh_ignores_unusable_uvs():
    box = trimesh.creation.box()
    uv = np.zeros((len(box.vertices), 2))
    uv[0] = np.nan
    box.visual = trimesh.visual.TextureVisuals(uv=uv)
    assert from_trimesh(box).uv_source == "generated"


def test_from_trimesh_all_degenerate_raises():
    mesh = trimesh.Trimesh(np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0]], float),
                           np.array([[0, 1, 2], [0, 0, 1]]), process=False)
    with pytest.raises(ValueError, match=r"no faces \(after removing 2 degenerate\)"):
        from_trimesh(mesh)
    with pytest.raises(MeshLoadError, match="no faces"):
        load_mesh(mesh)


def test_load_obj_roundtrip(tmp_path):
    ico = trimesh.creation.icosphere(subdivisions=2)
    path = tmp_path / "ico.obj"
    ico.export(path)
    m = load_mesh(path)
    assert m.name == "ico" and m.uv_source == "generated"
    assert (m.n_vertices, m.n_faces) == (len(ico.vertices), len(ico.faces))
    assert_mesh_frames(m)
    assert load_mesh(str(path)).fingerprint() == m.fingerprint()


def test_load_obj_with_uvs_keeps_seam_split_vertices(tmp_path):
    sphere = uv_sphere(segments=12, rings=6)
    mesh = trimesh.Trimesh(sphere.positions, sphere.faces, process=False,
                           visual=trimesh.visual.TextureVisuals(uv=sphere.uvs))
    path = tmp_path / "uvsphere.obj"
    mesh.export(path)
    m = load_mesh(path)
    assert m.uv_source == "mesh"
    assert m.n_vertices == sphere.n_vertices  # seam and pole copies not merged
    np.testing.assert_allclose(m.uvs, sphere.uvs, atol=1e-6)
    assert_mesh_frames(m)
    assert np.einsum("ij,ij->i", m.tangents[:, :3], sphere.tangents[:, :3]).min() > 0.95


def test_load_multipart_glb(tmp_path):
    a = trimesh.creation.box()
    b = trimesh.creation.box()
    scene = trimesh.Scene()
    scene.add_geometry(a, node_name="a", geom_name="a")
    scene.add_geometry(b, node_name="b", geom_name="b",
                       transform=trimesh.transformations.translation_matrix([3, 0, 0]))
    scene.add_geometry(trimesh.PointCloud(np.random.default_rng(1).random((5, 3))), geom_name="pc")
    path = tmp_path / "two.glb"
    scene.export(path)
    m = load_mesh(path)
    assert m.name == "two" and m.n_faces == 24
    np.testing.assert_allclose(m.bounds, [[-0.5, -0.5, -0.5], [3.5, 0.5, 0.5]], atol=1e-6)
    assert_mesh_frames(m)
    direct = load_mesh(scene)  # the in-memory scene too (point cloud ignored)
    assert direct.n_faces == 24
    np.testing.assert_allclose(direct.bounds, m.bounds, atol=1e-6)


def test_load_scene_mirroring_transform_keeps_outward_winding():
    scene = trimesh.Scene()
    scene.add_geometry(trimesh.creation.icosphere(), geom_name="s",
                       transform=np.diag([-1.0, 1.0, 1.0, 1.0]))
    m = load_mesh(scene)
    fn, _ = face_normals(m.positions, m.faces)
    assert (np.einsum("ij,ij->i", fn, m.positions[m.faces].mean(axis=1)) > 0).all()
    assert (np.einsum("ij,ij->i", m.normals, m.positions) > 0).all()


@pytest.mark.parametrize("name, content, words", [
    ("empty.obj", b"", "file is empty"),
    ("points.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\n", "no faces"),
    ("garbage.obj", bytes(range(256)) * 4, "no geometry"),
    ("garbage.glb", b"\x00\xffnot a glb at all" * 20, "GLB"),
    ("garbage.stl", b"solid x\nfacet normal 0 0 1\n", "no geometry"),
    ("flat.obj", b"v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n", "no faces"),
])
def test_load_bad_files_raise_meshloaderror(tmp_path, name, content, words):
    path = tmp_path / name
    path.write_bytes(content)
    with pytest.raises(MeshLoadError, match=words) as info:
        load_mesh(path)
    msg = str(info.value)
    assert name in msg and "\n" not in msg
    assert isinstance(info.value, ValueError)


def test_load_missing_file_and_directory(tmp_path):
    with pytest.raises(MeshLoadError, match="not found") as info:
        load_mesh(tmp_path / "nope.obj")
    assert "nope.obj" in str(info.value)
    with pytest.raises(MeshLoadError, match="directory"):
        load_mesh(tmp_path)
    with pytest.raises(MeshLoadError, match="expected"):
        load_mesh(42)


# ----------------------------------------------------------- real meshes

@pytest.mark.parametrize("name, uv_source", [
    ("spot.obj", "mesh"), ("stanford-bunny.obj", "generated"), ("suzanne.obj", "generated"),
])
def test_shared_meshes(name, uv_source):
    path = _shared_meshes_dir() / name
    if not path.is_file():
        pytest.skip(f"shared mesh {path} not available")
    m = load_mesh(path)
    assert m.uv_source == uv_source
    assert_mesh_frames(m)
    if name == "spot.obj":
        raw = trimesh.load(path, process=False, force="mesh")
        assert m.n_vertices == len(raw.vertices)  # split at seams as in the file
        np.testing.assert_array_equal(m.uvs, raw.visual.uv)


def test_fin_positions_keep_float64_far_from_the_origin():
    """Fins of a sphere 1e5 from the origin sit exactly on its float64 vertices and edge midpoints."""
    from furscene.geometry.fins import fin_geometry

    s = uv_sphere(segments=24, rings=12)
    far = MeshData(s.positions + 1e5, s.normals, s.tangents, s.uvs, s.faces)
    fins = fin_geometry(far)
    # each fin vertex is a mesh vertex: its distance to the nearest one, relative to the centre
    rel = fins.positions - far.center
    mesh_rel = far.positions - far.center
    err = np.sqrt(((rel[:, None, :] - mesh_rel[None, :, :]) ** 2).sum(-1)).min(axis=1).max()
    mid = 0.5 * (fins.positions[0::4] + fins.positions[1::4]) - far.center
    err_mid = np.abs((fins.midpoint[0::4] - far.center) - mid).max()
    # float64 keeps ~1e-11 at 1e5; a float32 cast before centring rounds to ~4e-3
    assert err < 1e-9 and err_mid < 1e-9, f"fin positions off by {err:.2e}, midpoints by {err_mid:.2e}"


def test_fins_do_not_depend_on_where_the_mesh_sits():
    """The fins of a moved sphere, centred, are the fins at the origin: same edges, same order."""
    from furscene.geometry.fins import fin_geometry

    s = uv_sphere(segments=24, rings=12)
    far = MeshData(s.positions + 1e5, s.normals, s.tangents, s.uvs, s.faces)
    near, moved = fin_geometry(s), fin_geometry(far)
    for name in ("positions", "midpoint"):
        err = np.abs((getattr(moved, name) - far.center) - (getattr(near, name) - s.center)).max()
        assert err < 1e-9, f"{name}: off by {err:.3g}"
    for name in ("normals", "tangents", "uvs", "fin", "faces"):
        err = np.abs(getattr(moved, name).astype(float) - getattr(near, name)).max()
        assert err < 1e-6, f"{name}: off by {err:.3g} (edges in another order?)"


# ------------------------------------------------------------- PLY strips
def _ply_bytes(positions, lists, fmt="ascii", element="tristrips", uvs=None):
    """A PLY file with float x y z (and s t) vertices and one list element, built with numpy."""
    positions = np.asarray(positions, np.float32)
    props = "property float x\nproperty float y\nproperty float z\n"
    if uvs is not None:
        props += "property float s\nproperty float t\n"
    head = (f"ply\nformat {fmt} 1.0\ncomment made by the furscene tests\n"
            f"element vertex {len(positions)}\n{props}"
            f"element {element} {len(lists)}\nproperty list int int vertex_indices\nend_header\n")
    verts = positions if uvs is None else np.hstack([positions, np.asarray(uvs, np.float32)])
    if fmt == "ascii":
        body = "".join(" ".join(f"{v:.9g}" for v in row) + "\n" for row in verts)
        body += "".join(f"{len(row)} " + " ".join(str(int(i)) for i in row) + "\n" for row in lists)
        return head.encode() + body.encode()
    order = "<" if fmt == "binary_little_endian" else ">"
    body = verts.astype(order + "f4").tobytes()
    for row in lists:
        body += np.array([len(row), *row], order + "i4").tobytes()
    return head.encode() + body


def _grid(nx=5, ny=4):
    """A flat nx x ny grid in z = 0: positions, uvs, and one strip per row (restarted with -1)."""
    x, y = np.meshgrid(np.arange(nx, dtype=float), np.arange(ny, dtype=float))
    positions = np.stack([x.ravel(), y.ravel(), np.zeros(nx * ny)], axis=1)
    strips = []
    for r in range(ny - 1):
        for c in range(nx):
            strips += [(r + 1) * nx + c, r * nx + c]   # counter-clockwise seen from +z
        strips.append(-1)
    return positions, positions[:, :2] / [nx - 1, ny - 1], strips[:-1]


def test_strip_triangles_alternate_winding_and_restart():
    from furscene.geometry.ply import strip_triangles

    tris = strip_triangles([0, 1, 2, 3, 4, -1, 5, 6, 7, -1, 8, 9])
    np.testing.assert_array_equal(tris, [[0, 1, 2], [2, 1, 3], [2, 3, 4], [5, 6, 7]])
    assert strip_triangles([]).shape == (0, 3)


@pytest.mark.parametrize("fmt", ["ascii", "binary_little_endian", "binary_big_endian"])
@pytest.mark.parametrize("rows", ["one", "per-strip"])
def test_ply_with_triangle_strips_loads(tmp_path, fmt, rows):
    """A grid stored as tristrips loads with every quad's two triangles, all facing +z."""
    positions, uvs, strips = _grid()
    if rows == "one":
        lists = [strips]
    else:   # one row per strip, no -1
        cut = [i for i, v in enumerate(strips) if v < 0]
        lists = [s[int(s[0] < 0):] for s in np.split(np.array(strips), cut)]
    path = tmp_path / "grid.ply"
    path.write_bytes(_ply_bytes(positions, lists, fmt, uvs=uvs))
    mesh = load_mesh(path)
    assert mesh.n_faces == 2 * 4 * 3
    assert mesh.uv_source == "mesh"
    np.testing.assert_allclose(mesh.uvs, uvs, atol=1e-7)
    fn, valid = face_normals(mesh.positions, mesh.faces)
    assert valid.all()
    np.testing.assert_allclose(fn, np.tile([0.0, 0.0, 1.0], (mesh.n_faces, 1)), atol=1e-12)


@pytest.mark.parametrize("fmt", ["ascii", "binary_little_endian"])
def test_ply_strips_give_the_same_mesh_as_faces(tmp_path, fmt):
    """An icosphere as strips (two triangles per strip where they pair up) equals its face PLY."""
    ico = trimesh.creation.icosphere(subdivisions=1)
    f = ico.faces
    strips = sum(([*map(int, t), -1] for t in f), [])[:-1]      # one strip per triangle
    (tmp_path / "faces.ply").write_bytes(_ply_bytes(ico.vertices, f.tolist(), fmt, element="face"))
    (tmp_path / "strips.ply").write_bytes(_ply_bytes(ico.vertices, [strips], fmt))
    strips, faces = load_mesh(tmp_path / "strips.ply"), load_mesh(tmp_path / "faces.ply")
    assert strips.n_faces == faces.n_faces == len(f)
    assert strips.fingerprint() == faces.fingerprint()


def test_face_less_ply_says_what_it_holds(tmp_path):
    path = tmp_path / "edges.ply"
    head = ("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
            "element edge 2\nproperty int vertex1\nproperty int vertex2\nend_header\n")
    path.write_text(head + "0 0 0\n1 0 0\n0 1 0\n0 1\n1 2\n")
    with pytest.raises(MeshLoadError, match=r"3 points and no faces \(its header declares vertex 3, edge 2"):
        load_mesh(path)
    path.write_bytes(_ply_bytes(np.eye(3), [[]]))   # a tristrips element with an empty strip
    with pytest.raises(MeshLoadError, match=r"3 points and no faces .*tristrips 1, with empty strips"):
        load_mesh(path)
