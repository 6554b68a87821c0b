"""The renderer's caches: bounded (the fur programs too) and keyed by content (maps from vertex
attributes and image files), so a long session neither grows nor shows stale data."""
from __future__ import annotations

import os

import numpy as np
import pytest
import trimesh

from furscene.fur.params import FurParams
from furscene.geometry.loading import load_mesh
from furscene.render.scene import default_scene

W, H = 48, 36

# eight programs of different switches: each compiles a program of its own
VARIANTS = [dict(pattern="report"), dict(pattern="report", noise=False), dict(pattern="report", aa=True),
            dict(), dict(wind=False), dict(gravity=1.0), dict(silhouette="fins"), dict(clumping=0.5)]


def _render(gl, mesh, **kw):
    scene, _ = default_scene(mesh, FurParams(layers=8, length=0.2, **kw), W, H)
    gl.resize(W, H)
    return gl.render_rgba(scene, time=0.3)


def test_the_fur_program_cache_is_bounded_and_deletes_what_it_evicts(gl):
    from OpenGL import GL

    from furscene.render._pyrender import FurProgramCache

    mesh = load_mesh("sphere")
    cache = gl.program_cache
    assert 16 <= FurProgramCache.CAPACITY <= 256
    first = _render(gl, mesh, **VARIANTS[0])
    saved = cache.capacity
    cache.capacity = 3
    try:
        seen = {}
        for kw in VARIANTS:
            _render(gl, mesh, **kw)
            for key, prog in cache._program_cache.items():
                if key[1:2] == ("furscene",):
                    seen[id(prog)] = (prog, prog._program_id)
            assert cache.fur_program_count() <= 3
        assert cache.evictions >= len(VARIANTS) - 3
        gone = [pid for prog, pid in seen.values() if prog._program_id is None]
        assert gone and not any(GL.glIsProgram(pid) for pid in gone), "an evicted program is still in the GL"
        compiles = cache.compiles
        again = _render(gl, mesh, **VARIANTS[0])          # evicted long ago: compiled again, same image
        assert cache.compiles > compiles and np.array_equal(again, first)
    finally:
        cache.capacity = saved


def _mesh_with_attribute(values):
    tm = trimesh.creation.icosphere(subdivisions=3)
    tm.vertex_attributes["fuzz"] = np.asarray(values, np.float64)
    return load_mesh(tm)


def test_meshes_that_differ_only_in_a_map_attribute_render_differently_in_one_renderer(gl):
    n = len(trimesh.creation.icosphere(subdivisions=3).vertices)
    a, b = _mesh_with_attribute(np.ones(n)), _mesh_with_attribute(np.full(n, 0.1))
    assert a.fingerprint() == b.fingerprint()            # the same geometry: only the attribute differs
    img_a = _render(gl, a, length_map="fuzz")
    img_b = _render(gl, b, length_map="fuzz")
    assert np.abs(img_a - img_b).max() > 0.05
    assert np.array_equal(_render(gl, a, length_map="fuzz"), img_a)   # and each is its own again


def test_an_image_map_edited_in_place_is_seen_by_the_same_renderer(gl, tmp_path):
    from PIL import Image

    mesh = load_mesh("sphere")
    path = tmp_path / "density.png"
    Image.fromarray(np.full((8, 8), 255, np.uint8)).save(path)
    full = _render(gl, mesh, density_map=str(path))
    params_path = str(path)
    Image.fromarray(np.full((8, 8), 20, np.uint8)).save(path)     # the same name, new content
    st = os.stat(path)
    os.utime(path, ns=(st.st_atime_ns, st.st_mtime_ns + 1_000_000_000))   # as a later save would stamp it
    sparse = _render(gl, mesh, density_map=params_path)
    assert np.abs(full - sparse).max() > 0.05


def test_content_keys_are_computed_once_not_per_frame(gl, tmp_path, monkeypatch):
    from PIL import Image

    import furscene.fur.maps as maps

    mesh = load_mesh("sphere")
    path = tmp_path / "length.png"
    Image.fromarray(np.full((8, 8), 200, np.uint8)).save(path)
    reads = []
    real_open = open

    def counting_open(file, *a, **k):
        if str(file) == str(path):
            reads.append(1)
        return real_open(file, *a, **k)

    scene, _ = default_scene(mesh, FurParams(layers=6, length_map=str(path)), W, H)
    gl.resize(W, H)
    gl.render_rgba(scene)
    monkeypatch.setattr("builtins.open", counting_open)
    for _ in range(5):
        gl.render_rgba(scene)
    assert reads == [], "the image's bytes were hashed again on a frame where it had not changed"
    assert maps.file_digest(str(path)) == maps.file_digest(str(path))
