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
    # k = 6: what _build holds at once (float64 positions, int64 faces, the results and MeshData's
    # own copy of them, one block's temporaries) measures 3.5x, headroom for other numpy versions'
    # temporaries; all faces' float64 temporaries at once (~540 bytes a face) measured 14.2x
    assert ratio < 6.0, f"load peak {peak / 2**20:.1f} MB is {ratio:.1f}x the mesh's arrays"


def test_blocks_give_the_same_frames_bit_for_bit(ico6, monkeypatch):
    whole = from_trimesh(ico6)
    monkeypatch.setattr(tangents, "FACE_CHUNK", 1000)   # not a divisor of 81,920: a short last block
    blocked = from_trimesh(ico6)
    for name in ("normals", "tangents", "uvs"):
        assert np.array_equal(getattr(whole, name), getattr(blocked, name)), name
    from furscene.geometry.uvgen import unwrap_seam
    m = whole
    by_block = tangents.corner_tangents_by_block(m.positions, m.normals, m.faces,
                                                 lambda s: unwrap_seam(m.uvs, m.faces[s]))
    assert np.array_equal(by_block, tangents.corner_tangents(m.positions, m.normals,
                                                             unwrap_seam(m.uvs, m.faces), m.faces))
    n, _ = tangents.face_normals(whole.positions, whole.faces)
    monkeypatch.setattr(tangents, "FACE_CHUNK", 1 << 20)
    assert np.array_equal(n, tangents.face_normals(whole.positions, whole.faces)[0])
    # the curvature's sums are regrouped by block: equal to rounding
    k1 = tangents.vertex_curvature(whole.positions, whole.normals, whole.faces)
    monkeypatch.setattr(tangents, "FACE_CHUNK", 1000)
    k2 = tangents.vertex_curvature(whole.positions, whole.normals, whole.faces)
    np.testing.assert_allclose(k2, k1, rtol=1e-12, atol=1e-12)


def test_layer_batches_cover_every_layer_once():
    from furscene.render.passes import layer_batches

    assert layer_batches(1, 30, 327_680, limit=1 << 20) == [(1, 3), (4, 3), (7, 3), (10, 3), (13, 3), (16, 3),
                                                           (19, 3), (22, 3), (25, 3), (28, 3)]
    assert layer_batches(1, 5, 10) == [(1, 5)]                   # a small mesh: one call
    assert layer_batches(0, 3, 5_000_000, limit=1000) == [(0, 1), (1, 1), (2, 1)]   # one layer at least


def test_dense_shells_are_drawn_in_batches_with_the_same_pixels(gl, monkeypatch):
    """On llvmpipe a call's binned triangles stay in memory until rasterised: many shells of a dense
    mesh go in several calls, waiting between them, and the image does not change."""
    from furscene.fur.params import FurParams
    from furscene.geometry.primitives import uv_sphere
    from furscene.render import passes
    from furscene.render.scene import default_scene

    if not passes._software_gl():
        pytest.skip("batching is for software GL (llvmpipe, softpipe)")
    mesh = uv_sphere()
    scene, _ = default_scene(mesh, FurParams(layers=8), 64, 48)
    gl.resize(64, 48)

    def frame():
        gl.draw(scene, 0.0)
        gl.finish()
        return gl.read(), gl.stats.last_frame_draw_calls

    whole, calls = frame()
    monkeypatch.setattr(passes, "MAX_BATCH_TRIANGLES", 3 * mesh.n_faces)   # 3 shells a call
    batched, batched_calls = frame()
    assert batched_calls > calls, (calls, batched_calls)   # 8 layers (unless LOD drops some): 3 + 3 + 1 shells
    assert np.array_equal(whole, batched)
