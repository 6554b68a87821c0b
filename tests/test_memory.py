"""Memory of loading a big mesh: the per-face work runs in blocks, so its temporaries stay bounded.

Behaviour only (no timing): tracemalloc's peak while building a MeshData
from an 81,920-face icosphere, with the block size made small so the test
sees the regime of a multi-million-face mesh at a test's cost; and the
frames computed in blocks are bit-identical to one block of every face.
"""
from __future__ import annotations

import gc
import tracemalloc

import numpy as np
import pytest

from furscene.geometry import tangents
from furscene.geometry.loading import from_trimesh


@pytest.fixture(scope="module")
def ico6():
    trimesh = pytest.importorskip("trimesh")
    return trimesh.creation.icosphere(subdivisions=6)   # 40,962 vertices, 81,920 faces, no UVs


def _array_bytes(m):
    return sum(getattr(m, k).nbytes for k in ("positions", "normals", "tangents", "uvs", "faces"))


def test_loading_peak_is_a_small_multiple_of_the_mesh_arrays(ico6, monkeypatch):
    monkeypatch.setattr(tangents, "FACE_CHUNK", 4096)
    from_trimesh(ico6)   # warm: imports and caches outside the measurement
    gc.collect()
    tracemalloc.start()
    try:
        m = from_trimesh(ico6)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    ratio = peak / _array_bytes(m)
    # k = 6: what _build holds at once (float64 positions, int64 faces, the per-corner UVs at
    # 48 bytes a face, the results and MeshData's own copy of them) measures 4.3x; all faces'
    # float64 temporaries at once (~540 bytes a face in vertex_normals) measured 14.2x
    assert ratio < 6.0, f"load peak {peak / 2**20:.1f} MB is {ratio:.1f}x the mesh's arrays"


def test_blocks_give_the_same_frames_bit_for_bit(ico6, monkeypatch):
    whole = from_trimesh(ico6)
    monkeypatch.setattr(tangents, "FACE_CHUNK", 1000)   # not a divisor of 81,920: a short last block
    blocked = from_trimesh(ico6)
    for name in ("normals", "tangents", "uvs"):
        assert np.array_equal(getattr(whole, name), getattr(blocked, name)), name
    n, _ = tangents.face_normals(whole.positions, whole.faces)
    monkeypatch.setattr(tangents, "FACE_CHUNK", 1 << 20)
    assert np.array_equal(n, tangents.face_normals(whole.positions, whole.faces)[0])
    # the curvature's sums are regrouped by block: equal to rounding
    k1 = tangents.vertex_curvature(whole.positions, whole.normals, whole.faces)
    monkeypatch.setattr(tangents, "FACE_CHUNK", 1000)
    k2 = tangents.vertex_curvature(whole.positions, whole.normals, whole.faces)
    np.testing.assert_allclose(k2, k1, rtol=1e-12, atol=1e-12)
