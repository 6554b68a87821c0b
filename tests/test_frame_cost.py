"""The renderer's per-frame work does not grow with triangles, and barely with objects.

Structural checks (counters and call records, no wall clock): what a frame asks of the scene
graph, the LOD policy, the programs and the GL for objects on and off screen, with equal or
different parameters. The timings themselves are in docs/measure_scale.py (docs/scale.md).
"""
from __future__ import annotations

import numpy as np
import pyrender
import pytest

from furscene.fur.params import FurParams
from furscene.geometry.primitives import uv_sphere
from furscene.render import _pyrender
from furscene.render.scene import FurLayerNode, FurNode, add_fur, default_light_pose, frame_camera


def grid_scene(n_on: int, n_off: int, params: FurParams, mesh=None):
    """``n_on`` furry spheres in a row the camera frames and ``n_off`` behind the camera."""
    mesh = uv_sphere(segments=12, rings=6) if mesh is None else mesh
    scene = pyrender.Scene(bg_color=(0.0, 0.0, 0.0, 0.0), ambient_light=(0.0, 0.0, 0.0))
    nodes = []
    for i in range(n_on + n_off):
        pose = np.eye(4)
        pose[:3, 3] = [(i - (n_on - 1) / 2.0) * 2.5, 0.0, 0.0] if i < n_on else [0.0, 0.0, 80.0 + 3.0 * i]
        nodes.append(add_fur(scene, mesh, params, pose=pose, name=f"ball{i}"))
    camera, pose = frame_camera(np.zeros(3), 1.3 * max(n_on, 1) + 1.0, 64, 48, direction=(0.0, 0.0, 1.0))
    scene.add(camera, pose=pose, name="camera")
    scene.add(pyrender.DirectionalLight(color=np.ones(3), intensity=3.0), pose=default_light_pose(), name="light")
    return scene, nodes


class CountingLod:
    """An LOD policy that records each question it is asked."""

    def __init__(self):
        self.calls = []

    def layers(self, radius_px, params, blur, n_layers):
        self.calls.append(radius_px)
        return max(2, n_layers // 2)


@pytest.fixture
def set_uniform_calls(monkeypatch):
    """Every FurProgram.set_uniform call, as (program, name)."""
    calls = []
    original = _pyrender.FurProgram.set_uniform

    def record(self, name, value, unsigned=False):
        calls.append((self, name))
        return original(self, name, value, unsigned)

    monkeypatch.setattr(_pyrender.FurProgram, "set_uniform", record)
    # a uniform block's entries count as asked for, each (set_block skips those the program holds)
    monkeypatch.setattr(_pyrender.FurProgram, "set_block",
                        lambda self, block: [self.set_uniform(name, value) for name, value, _ in block] and None)
    return calls


# ------------------------------------------------------------------ layer nodes
def test_a_fur_node_has_layer_children_only_for_the_layers_draw_path():
    scene = pyrender.Scene()
    fur = add_fur(scene, uv_sphere(segments=8, rings=4), FurParams(layers=12), name="ball")
    assert fur.layer_nodes == [] and fur.n_layers == 12
    assert not any(isinstance(n, FurLayerNode) for n in scene.nodes), "instanced fur keeps a node per layer"
    fur.params = fur.params.replace(draw="layers")
    assert [n.layer for n in fur.layer_nodes] == list(range(12))
    assert {n for n in scene.nodes if isinstance(n, FurLayerNode)} == set(fur.layer_nodes)
    fur.params = fur.params.replace(layers=5)
    assert {n for n in scene.nodes if isinstance(n, FurLayerNode)} == set(fur.layer_nodes) and fur.n_layers == 5
    fur.params = fur.params.replace(draw="march")
    assert fur.layer_nodes == [] and not any(isinstance(n, FurLayerNode) for n in scene.nodes)
    fresh = FurNode(uv_sphere(segments=8, rings=4), FurParams(layers=7, draw="layers"))
    assert len(fresh.layer_nodes) == 7 and len(FurNode(uv_sphere(segments=8, rings=4)).children) == 0


def test_fifty_furry_objects_add_fifty_nodes_to_the_scene_graph():
    scene, nodes = grid_scene(0, 50, FurParams(layers=30))
    fur_and_children = [n for n in scene.nodes if isinstance(n, (FurNode, FurLayerNode))]
    assert len(fur_and_children) == 50


# ------------------------------------------------------------------ culling
def test_an_object_off_screen_costs_no_lod_question_no_uniform_and_no_draw(gl, per_object, set_uniform_calls):
    gl.resize(64, 48)
    lod = CountingLod()
    previous, gl._lod.policy = gl._lod.policy, lod
    try:
        params = FurParams(layers=8, lod_error=0.05, wind=False)
        scene, nodes = grid_scene(0, 6, params)
        gl.render_rgba(scene)
        calls = gl.stats.draw_calls
        set_uniform_calls.clear()
        gl.render_rgba(scene)
        assert gl.stats.draw_calls == calls and gl.stats.last_frame_draw_calls == 0
        assert lod.calls == [] and set_uniform_calls == []
        # the same objects on screen are drawn and asked about
        scene_on, _ = grid_scene(2, 6, params)
        gl.render_rgba(scene_on)
        assert gl.stats.last_frame_draw_calls == 4 and len(lod.calls) >= 1 and set_uniform_calls
    finally:
        gl._lod.policy = previous


def test_culling_keeps_exactly_the_objects_whose_fur_reaches_into_the_view(gl):
    gl.resize(64, 48)
    scene, nodes = grid_scene(3, 4, FurParams(layers=4, wind=False))
    frame = gl._frame_state(scene, 0.0)
    seen = [n for n, _, _ in gl._culler.visible(frame, scene, nodes)]
    assert seen == nodes[:3]
    # moved just outside the left edge: only its fur's padding would reach in, and it is culled with it
    from furscene.render.renderer import in_view

    for x in np.linspace(-40.0, 40.0, 33):
        pose = np.eye(4)
        pose[:3, 3] = (x, 0.0, 0.0)
        scene.set_pose(nodes[0], pose)
        frame = gl._frame_state(scene, 0.0)
        seen = {n for n, _, _ in gl._culler.visible(frame, scene, nodes)}
        assert (nodes[0] in seen) == in_view(scene, nodes[0], frame), x


@pytest.fixture
def per_object(gl):
    """The per-object path (a draw each object and pass; furscene.render.batch's one call for a run of
    equal objects off): what it costs an object is what these tests count."""
    gl.batch_objects = False
    yield gl
    gl.batch_objects = True


# ------------------------------------------------------------------ uniforms
def test_objects_with_equal_parameters_set_the_material_uniforms_once(gl, per_object, set_uniform_calls):
    gl.resize(64, 48)
    scene, nodes = grid_scene(4, 0, FurParams(layers=6, wind=False))   # one FurParams each, all equal
    for node in nodes:
        node.params = node.params.replace()        # distinct objects, equal values
    gl.render_rgba(scene)
    set_uniform_calls.clear()
    gl.render_rgba(scene)
    names = [name for _, name in set_uniform_calls]
    assert gl.stats.last_frame_draw_calls == 8
    assert names.count("u_model") == 8              # what follows the placement: every object and pass
    assert names.count("u_base_color") == 0         # the programs still hold the equal material
    assert names.count("u_light_vec[0]") == 2       # the frame's directional light: once per program
    nodes[2].params = nodes[2].params.replace(base_color=(0.9, 0.1, 0.1))
    set_uniform_calls.clear()
    gl.render_rgba(scene)
    names = [name for _, name in set_uniform_calls]
    assert 2 <= names.count("u_base_color") <= 6    # set where the object before it differs


def test_per_frame_work_is_the_same_for_a_coarse_and_a_dense_mesh(gl, set_uniform_calls):
    gl.resize(64, 48)
    counts = []
    for segments, rings in ((8, 4), (128, 64)):
        scene, _ = grid_scene(1, 0, FurParams(layers=6, wind=False), mesh=uv_sphere(segments=segments, rings=rings))
        gl.render_rgba(scene)
        uploads = gl.stats.mesh_uploads
        set_uniform_calls.clear()
        gl.render_rgba(scene)
        gl.render_rgba(scene)
        assert gl.stats.mesh_uploads == uploads, "a mesh went up again though nothing changed"
        counts.append((len(set_uniform_calls), gl.stats.last_frame_draw_calls))
    assert counts[0] == counts[1]


# ------------------------------------------------------------------ poses
def test_world_poses_match_pyrender_for_roots_children_and_moved_nodes():
    scene = pyrender.Scene()
    a = pyrender.Node(name="a", matrix=np.diag([2.0, 2.0, 2.0, 1.0]))
    scene.add_node(a)
    b = pyrender.Node(name="b", translation=[1.0, 2.0, 3.0])
    scene.add_node(b, parent_node=a)
    c = pyrender.Node(name="c", matrix=np.eye(4))
    scene.add_node(c)
    nodes = [a, b, c]
    for _ in range(2):                   # the second time from pyrender's path cache
        assert np.allclose(_pyrender.world_poses(scene, nodes), [scene.get_pose(n) for n in nodes])
    moved = np.eye(4)
    moved[:3, 3] = (5.0, 0.0, -1.0)
    scene.set_pose(c, moved)
    a.matrix = np.diag([1.0, 3.0, 1.0, 1.0])
    assert np.allclose(_pyrender.world_poses(scene, nodes), [scene.get_pose(n) for n in nodes])
    assert np.allclose(_pyrender.world_poses(scene, [b])[0], scene.get_pose(b))


def test_objects_off_screen_add_no_python_call_each(gl):
    """Counted as tests/test_scale.py counts them (every Python and C call of a frame): 40 objects behind
    the camera add no call each to a frame (7 each when every object was synced, asked if it is posed
    or springy, keyed for the culling and read its pose one by one; 165 each before the stacked test):
    the scene's furry objects are found once while its graph stays, their poses stacked in one step
    and their test kept while nothing moved."""
    from test_scale import _calls_per_frame

    gl.resize(32, 24)
    params = FurParams(layers=8, wind=False)
    empty = _calls_per_frame(gl, grid_scene(1, 0, params)[0])
    behind = _calls_per_frame(gl, grid_scene(1, 40, params)[0])
    assert behind - empty <= 4, (empty, behind)


def test_bounds_proxies_of_furry_objects_are_never_uploaded(gl):
    gl.resize(32, 24)
    scene, nodes = grid_scene(2, 2, FurParams(layers=4, wind=False))
    plain = pyrender.Mesh.from_trimesh(__import__("trimesh").creation.box(extents=(0.5, 0.5, 0.5)))
    scene.add(plain, name="box")
    gl.render_rgba(scene)
    uploaded = gl._renderer._meshes
    assert plain in uploaded and not any(n.mesh in uploaded for n in nodes)


def test_a_point_light_is_set_for_every_object_relative_to_its_centre(gl, set_uniform_calls):
    gl.resize(64, 48)
    scene, nodes = grid_scene(3, 0, FurParams(layers=6, wind=False))
    scene.add(pyrender.PointLight(color=np.ones(3), intensity=20.0), pose=np.eye(4), name="bulb")
    gl.render_rgba(scene)
    set_uniform_calls.clear()
    img = gl.render_rgba(scene)
    light_vecs = [name for _, name in set_uniform_calls if name.startswith("u_light_vec")]
    assert len(light_vecs) == 2 * 3 * 2 and np.isfinite(img).all()   # 2 lights, 3 objects, 2 passes


def test_a_remembered_program_the_cache_evicted_is_built_again_not_used(gl, per_object):
    gl.resize(32, 24)
    scene, nodes = grid_scene(2, 0, FurParams(layers=4, wind=False))   # a skin and a shell program
    cache = gl.program_cache
    previous = cache.capacity
    try:
        gl.render_rgba(scene)
        cache.capacity = 1              # every pass evicts the program the other pass remembers
        compiles = cache.compiles
        for _ in range(2):
            img = gl.render_rgba(scene)
        assert cache.compiles > compiles and cache.fur_program_count() == 1 and np.isfinite(img).all()
        assert gl.stats.last_frame_draw_calls == 4 and img[..., 3].max() > 0
    finally:
        cache.capacity = previous


def test_a_still_object_s_placement_is_worked_out_once_not_every_frame(gl, monkeypatch):
    from furscene.render import frame as frame_module

    frame_module._PLACEMENTS.clear()
    calls = []
    real = frame_module.object_state
    monkeypatch.setattr(frame_module, "object_state", lambda *a, **k: calls.append(1) or real(*a, **k))
    gl.resize(64, 48)
    scene, nodes = grid_scene(3, 0, FurParams(layers=4))
    for _ in range(3):
        gl.render_rgba(scene)
    assert len(calls) == 3                   # one per object, not one per object and frame
    node = nodes[0]
    pose = scene.get_pose(node).copy()
    pose[0, 3] += 0.01
    scene.set_pose(node, pose)
    gl.render_rgba(scene)
    assert len(calls) == 4                   # a moved object: placed again


def test_the_lean_direction_is_worked_out_once_a_frame_for_both_passes_of_an_object(gl, monkeypatch):
    from furscene.render import passes

    calls = []
    real = passes.lean_strength
    monkeypatch.setattr(passes, "lean_strength", lambda *a: calls.append(1) or real(*a))
    gl.resize(64, 48)
    params = FurParams(layers=4, pattern="strands", lean=20.0)
    scene, nodes = grid_scene(2, 0, params)
    gl.render_rgba(scene)
    assert len(calls) == 2                    # skin and shells of each object share it
