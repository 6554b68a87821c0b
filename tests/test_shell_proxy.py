"""Dense meshes' skin and shells drawn from a coarser index buffer over their own vertices:
closed on hard-edged and multi-part meshes, thin parts kept apart, chosen by the screen size."""
from __future__ import annotations

import numpy as np
import pytest
import trimesh

from asset_builders import flat_box
from furscene.fur.params import FurParams
from furscene.geometry import proxy
from furscene.geometry.loading import load_mesh
from furscene.geometry.offsets import location_groups


def _open_location_edges(positions, faces) -> int:
    """Edges (between places, not vertex indices) used by an odd number of faces: cracks of a closed mesh."""
    g = location_groups(positions)[faces]
    a = np.concatenate([g[:, 0], g[:, 1], g[:, 2]])
    b = np.concatenate([g[:, 1], g[:, 2], g[:, 0]])
    n = int(g.max()) + 1
    key = np.minimum(a, b) * n + np.maximum(a, b)
    _, times = np.unique(key, return_counts=True)
    return int(np.count_nonzero(times % 2))


def _hard_box(subdiv=30):
    box, uv = flat_box(subdiv=subdiv)
    box.visual = trimesh.visual.TextureVisuals(uv=uv)
    return load_mesh(box)


def _parts():
    spheres = []
    for x in (-0.5, 0.5):
        s = trimesh.creation.icosphere(subdivisions=4, radius=0.7)
        s.apply_translation([x, 0.0, 0.0])
        spheres.append(s)
    return load_mesh(trimesh.util.concatenate(spheres))


@pytest.mark.parametrize("make", [_hard_box, _parts, lambda: load_mesh(trimesh.creation.icosphere(subdivisions=5))],
                         ids=["hard-edged box", "two overlapping parts", "icosphere"])
def test_every_proxy_level_of_a_closed_mesh_stays_closed(make):
    mesh = make()
    assert _open_location_edges(mesh.positions, mesh.faces) == 0
    levels = proxy.proxy_levels(mesh.positions, mesh.normals, mesh.faces, min_faces=0)
    assert levels, "no proxy level"
    for level in levels:
        assert len(level.faces) <= proxy.KEEP_FRACTION * mesh.n_faces
        assert level.faces.min() >= 0 and level.faces.max() < mesh.n_vertices
        assert _open_location_edges(mesh.positions, level.faces) == 0, f"cracks at cell {level.cell}"
        assert np.isfinite(level.depth_error)
    assert [len(v.faces) for v in levels] == sorted(len(v.faces) for v in levels)   # coarsest first


def test_the_two_sides_of_a_thin_part_never_share_a_representative():
    slab = trimesh.creation.box(extents=(1.0, 1.0, 0.01))
    slab = trimesh.Trimesh(*trimesh.remesh.subdivide_to_size(slab.vertices, slab.faces, 0.02))
    mesh = load_mesh(slab)
    levels = proxy.proxy_levels(mesh.positions, mesh.normals, mesh.faces, min_faces=0)
    n = len(mesh.positions)
    pinned = proxy._pinned(n, mesh.faces, location_groups(mesh.positions))
    rep = proxy.cluster_map(mesh.positions, levels[0].cell,
                            proxy._components(n, mesh.faces) * 6 + proxy.normal_class(mesh.normals), pinned)
    top = mesh.normals[:, 2] > 0.9
    bottom = mesh.normals[:, 2] < -0.9
    assert top.any() and bottom.any()
    assert (mesh.normals[rep[top], 2] > 0.9).all() and (mesh.normals[rep[bottom], 2] < -0.9).all()
    # so the coarse slab keeps its thickness: the depth error stays below it
    assert levels[-1].depth_error < 0.01


def test_a_small_mesh_gets_no_proxy_and_the_choice_follows_the_screen_size():
    small = load_mesh(trimesh.creation.icosphere(subdivisions=3))
    assert proxy.proxy_levels(small.positions, small.normals, small.faces) == []
    mesh = load_mesh(trimesh.creation.icosphere(subdivisions=5))
    levels = proxy.proxy_levels(mesh.positions, mesh.normals, mesh.faces, min_faces=0)
    gap = 1.0
    far, near = proxy.choose_level(levels, 20.0, gap), proxy.choose_level(levels, 400.0, gap)
    assert far is not None and (near is None or near > far)      # closer: a finer level or the full mesh
    assert proxy.choose_level(levels, 1e6, gap) is None
    assert proxy.choose_level(levels, float("inf"), gap) is None
    assert proxy.choose_level(levels, float("nan"), gap) is None
    # a proxy deeper than the first shell's height would sink it under the skin: not taken
    assert proxy.choose_level(levels, 20.0, 0.0) is None


def _dense_scene(gl, mesh, W=160, H=120):
    from furscene.render.scene import default_scene

    gl.resize(W, H)
    scene, _ = default_scene(mesh, FurParams(layers=12), W, H)
    return scene


def _frame(gl, scene, use_proxy: bool):
    gl.shell_proxy = use_proxy
    try:
        before = gl.stats.triangles
        img = gl.render_rgba(scene)
        return img, gl.stats.triangles - before
    finally:
        gl.shell_proxy = True


def test_a_dense_mesh_draws_its_skin_and_shells_from_a_proxy(gl):
    from furscene.eval.metrics import flip_error

    mesh = load_mesh(trimesh.creation.icosphere(subdivisions=6))     # 81,920 faces, ~1 px at 160x120
    scene = _dense_scene(gl, mesh)
    full, t_full = _frame(gl, scene, False)
    img, t_proxy = _frame(gl, scene, True)
    assert t_full == 12 * mesh.n_faces
    levels = gl.resources.shell_proxies(mesh).levels
    # the skin and the 11 shells from one level (the skin whole, as before, was 5.6x the 5,120-face
    # sphere's skin at the same coverage: docs/scale.md)
    assert t_proxy % 12 == 0 and t_proxy // 12 in [len(v.faces) for v in levels]
    assert t_proxy < t_full / 4
    assert np.isfinite(img).all()
    # the same fur: FLIP under the default fur's own 30-against-256-layer error (0.040, docs/scale.md)
    assert flip_error(full, img)[0] < 0.04
    # alpha: the same coverage (no cracks letting the background through)
    assert abs(float(img[..., 3].mean()) - float(full[..., 3].mean())) < 0.01


def test_a_posed_or_per_layer_object_keeps_the_full_shells(gl):
    mesh = load_mesh(trimesh.creation.icosphere(subdivisions=6))
    from furscene.render.scene import default_scene

    gl.resize(160, 120)
    scene, fur = default_scene(mesh, FurParams(layers=6, draw="layers"), 160, 120)
    _, tris = _frame(gl, scene, True)
    assert tris == 6 * mesh.n_faces
