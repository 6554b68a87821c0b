"""Fur that holds up at the edges: fins, the report's polygon, analytic anti-aliasing.

Measured against the converged reference (many layers, 4x4 supersampled);
sizes are small so the suite stays fast.
"""
from __future__ import annotations

import numpy as np
import pyrender
import pytest
import trimesh

from furscene.eval.evaluate import errors, flicker, rotation_pose, silhouette_band
from furscene.geometry.fins import edge_adjacency, fin_geometry
from furscene.geometry.loading import from_trimesh, load_mesh
from furscene.fur.params import FurParams
from furscene.geometry.primitives import uv_sphere
from furscene.render.scene import default_scene


# ------------------------------------------------------------ fin geometry
def test_edge_adjacency_closed_open_and_non_manifold():
    box = trimesh.creation.box()
    adj = edge_adjacency(box.vertices, box.faces)
    assert len(adj.edges) == 18 and (adj.face_count == 2).all()      # a closed mesh: every edge has two faces
    tri = np.array([[0, 1, 2]])
    adj = edge_adjacency(np.eye(3), tri)
    assert len(adj.edges) == 3 and (adj.face_count == 1).all()       # a single triangle: three boundary edges
    # three triangles on one edge (a non-manifold "book")
    pos = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [0, -1, 0.5]], float)
    faces = np.array([[0, 1, 2], [1, 0, 3], [0, 1, 4]])
    adj = edge_adjacency(pos, faces)
    shared = [i for i, e in enumerate(adj.edges) if tuple(e) == (0, 1)]
    assert len(shared) == 1 and adj.face_count[shared[0]] == 3


def test_uv_seams_are_interior_edges():
    sphere = uv_sphere(segments=16, rings=8)
    adj = edge_adjacency(sphere.positions, sphere.faces)
    # the seam column duplicates vertices: welded by position, no edge is a boundary
    assert (adj.face_count == 2).all()


def test_fin_geometry_is_finite_and_stands_on_the_edges():
    mesh = load_mesh("teapot")
    fins = fin_geometry(mesh)
    assert np.isfinite(fins.fin).all() and np.isfinite(fins.positions).all()
    assert np.allclose(np.linalg.norm(fins.fin[:, 1:], axis=1), 1.0, atol=1e-5)
    h = fins.fin[:, 0].reshape(-1, 4)
    assert (h == [0, 0, 1, 1]).all()
    assert fins.faces.max() < len(fins.positions) and len(fins.faces) == 2 * fins.n_edges


# ------------------------------------------------------------ switches cost nothing when off
def test_switched_off_features_build_and_run_nothing(gl):
    gl.resize(64, 48)
    # a mesh of this test's own: the session renderer's cache keeps other tests' fins of their meshes
    scene, fur = default_scene(uv_sphere(segments=17, rings=7), FurParams(layers=6, silhouette="none"), 64, 48)
    gl.render_rgba(scene)
    fp = fur.mesh_data.fingerprint()

    def fins_built():   # the key also holds the chart scale and the maps: any fin mesh of this mesh
        return any(k[:2] == ("fins", fp) for k in gl.resources.meshes)
    assert not fins_built()                           # no fin geometry built for this mesh
    calls = gl.stats.last_frame_draw_calls
    fur.params = fur.params.replace(silhouette="fins")
    gl.render_rgba(scene)
    assert fins_built()
    assert gl.stats.last_frame_draw_calls == calls + 1              # one more call: the fins
    fur.params = fur.params.replace(silhouette="polygon")
    gl.render_rgba(scene)
    assert gl.stats.last_frame_draw_calls == calls + 1
    from furscene.render.variant import shader_defines

    assert "FUR_AA" not in shader_defines(FurParams(aa=False), "uv", skin=False)


def test_polygon_phase_follows_rotation():
    from furscene.render.renderer import polygon_phase

    V = np.eye(3)
    a = polygon_phase(rotation_pose(0.0)[:3, :3], V)
    b = polygon_phase(rotation_pose(0.3)[:3, :3], V)
    c = polygon_phase(rotation_pose(0.3, axis=(0, 0, 1))[:3, :3], V)
    assert a == 0.0 and abs(b - 0.3) < 1e-9 and abs(c - 0.3) < 1e-9


# ------------------------------------------------------------ measured against the reference
def _reference(mesh, params, w, h):
    from furscene.render.offscreen import OffscreenRenderer

    with OffscreenRenderer(w, h, msaa=0, color_format="rgba32f") as r:
        scene, _ = default_scene(mesh, params, w, h)
        return r.render_rgba(scene, supersample=4)


def test_fins_lower_the_silhouette_error():
    from furscene.render.offscreen import OffscreenRenderer

    w, h = 160, 120
    mesh = uv_sphere(segments=48, rings=24)
    # the report's pattern (its frequency; fins 0.366 against 0.464 without): the strands' volume opacity
    # and jittered heights leave the fins little to do (band FLIP 0.2949 against 0.2963 without, and
    # 0.2956 against 0.2940 once the guard roots jitter over their whole cell: within the hairs' placement)
    base = FurParams(wind=False, length=0.15, frequency=150.0, pattern="report")
    ref = _reference(mesh, base.replace(layers=128, silhouette="none", aa=False), w, h)
    band = silhouette_band(ref[..., 3], width=3)
    with OffscreenRenderer(w, h, msaa=0, color_format="rgba32f") as r:
        scene, fur = default_scene(mesh, base.replace(layers=16), w, h)
        none = errors(ref, r.render_rgba(scene), band)
        fur.params = fur.params.replace(silhouette="fins")
        fins = errors(ref, r.render_rgba(scene), band)
    assert fins["flip_band"] < none["flip_band"], (fins, none)


def test_anti_aliasing_lowers_error_and_flicker():
    """High frequency at low resolution: hairs far below a pixel."""
    from furscene.render.offscreen import OffscreenRenderer

    w, h = 96, 72
    mesh = uv_sphere(segments=32, rings=16)
    base = FurParams(pattern="report", wind=False, frequency=1200.0, layers=16)   # the report's aa
    angles = [0.004 * k for k in range(5)]   # a slow rotation

    def series(r, scene, fur, ss):
        def frame(k):
            scene.set_pose(fur, rotation_pose(angles[k]))
            return r.render_rgba(scene, supersample=ss)
        return frame

    with OffscreenRenderer(w, h, msaa=0, color_format="rgba32f") as r:
        scene, fur = default_scene(mesh, base.replace(aa=False), w, h)
        ref_frames = [series(r, scene, fur, 4)(k) for k in range(len(angles))]
        ref_flicker = flicker(lambda k: ref_frames[k], len(angles))
        result = {}
        for aa in (False, True):
            fur.params = base.replace(aa=aa)
            frames = [series(r, scene, fur, 1)(k) for k in range(len(angles))]
            errs = [errors(ref_frames[k], frames[k]) for k in range(len(angles))]
            result[aa] = (np.mean([e["flip"] for e in errs]), np.mean([e["rmse"] for e in errs]),
                          flicker(lambda k: frames[k], len(angles)) - ref_flicker)
    (flip_off, rmse_off, flick_off), (flip_on, rmse_on, flick_on) = result[False], result[True]
    # "clearly": measured here RMSE drops about 3x and FLIP about 15 %
    # (FLIP's contrast filter at 67 ppd already forgives much of the aliasing
    # noise); flicker beyond the reference's drops to about zero
    assert rmse_on < 0.6 * rmse_off, result
    assert flip_on < flip_off, result
    assert flick_on < 0.5 * flick_off, result


def test_blur_pass_runs_only_when_on_and_edges_keeps_the_interior(gl):
    gl.resize(96, 72)
    scene, fur = default_scene(uv_sphere(segments=24, rings=12), FurParams(layers=8, wind=False), 96, 72)
    try:
        sharp = gl.render_rgba(scene)
        passes = gl.stats.post_passes
        gl.blur = "edges"
        edges = gl.render_rgba(scene)
        assert gl.stats.post_passes == passes + 1
        gl.blur = "full"
        full = gl.render_rgba(scene)
    finally:
        gl.blur = "none"
    gl.render_rgba(scene)
    assert gl.stats.post_passes == passes + 2            # off again: the pass does not run
    from scipy.ndimage import binary_erosion

    inside = binary_erosion(sharp[..., 3] > 0.999, iterations=3)
    assert np.array_equal(edges[inside], sharp[inside])  # the interior stays sharp
    assert np.abs(full[inside] - sharp[inside]).max() > 2e-3   # radius 1 px here: a light touch
    assert np.abs(edges[~inside] - sharp[~inside]).max() > 0.01


def test_report_polygon_sits_behind_the_fringe(gl, monkeypatch):
    """Polygon first, shells "over" it: at every fringe pixel the frame is shells over polygon."""
    w, h = 160, 120
    gl.resize(w, h)
    params = FurParams(layers=12, wind=False, silhouette="polygon", length=0.2)
    scene, fur = default_scene(uv_sphere(segments=32, rings=16), params, w, h)
    both = gl.render_rgba(scene)
    fur.params = params.replace(silhouette="none")
    shells = gl.render_rgba(scene)                      # skin and shells alone
    fur.params = params
    draw = type(gl._shells).draw
    monkeypatch.setattr(gl._shells, "draw", lambda frame, scene_, node, n, first, count, opaque:
                        draw(gl._shells, frame, scene_, node, n, first, count, opaque) if opaque else None)
    polygon = gl.render_rgba(scene)                     # skin and polygon alone
    monkeypatch.undo()
    # premultiplied "over" in the (display-encoded) framebuffer, background (0, 0, 0, 0)
    fringe = (shells[..., 3] > 0.02) & (shells[..., 3] < 0.98) & (polygon[..., 3] > 0.02) & (polygon[..., 3] < 0.98)
    assert fringe.sum() > 30, fringe.sum()

    def over(top, below):
        return top + (1.0 - top[..., 3:]) * below

    behind = np.abs(both - over(shells, polygon))[fringe].max()
    in_front = np.abs(both - over(polygon, shells))[fringe].max()
    # float32 target: the blend is exact up to rounding
    assert behind < 1e-4 < in_front, (behind, in_front)
