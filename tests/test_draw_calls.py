"""What a frame of many furry objects asks of the GL and of the scene, counted (no wall clock).

The per-object part of a frame: GL calls through PyOpenGL, uniform uploads, the frustum test, the
scene walk. The timings are in docs/measure_scale.py (docs/scale.md).
"""
from __future__ import annotations

import numpy as np
import pyrender
import pytest
from OpenGL import GL

from furscene.fur.params import FurParams
from furscene.render import _pyrender, objects, uniforms
from furscene.render.drawstate import DrawState
from furscene.render.scene import FurNode, add_fur

from test_frame_cost import grid_scene, per_object  # noqa: F401  (a fixture)


@pytest.fixture
def gl_calls(monkeypatch):
    """Every call of a PyOpenGL ``GL.gl*`` function, by name."""
    calls = []
    for name in dir(GL):
        f = getattr(GL, name)
        if name.startswith("gl") and callable(f):
            monkeypatch.setattr(GL, name, (lambda n, f: lambda *a, **k: calls.append(n) or f(*a, **k))(name, f))
    return calls


@pytest.fixture
def uploads(monkeypatch):
    """Every uniform upload that reaches the driver, as its value's byte count."""
    sent = []
    monkeypatch.setattr(uniforms, "_setters", {})
    real = uniforms._make

    def counting(kind):
        upload = real(kind)
        return lambda loc, v: sent.append(np.size(v)) or upload(loc, v)

    monkeypatch.setattr(uniforms, "_make", counting)
    return sent


def _frame(gl, scene, calls):
    gl.render_rgba(scene)          # warm: programs, buffers, caches
    calls.clear()
    gl.draw(scene)
    return len(calls)


def test_gl_calls_an_object_adds_are_its_vao_and_its_draw(gl, per_object, gl_calls):
    """Objects with equal parameters set no cull, fill, blend, depth-write or pose-attribute state of
    their own: per object and pass, its VAO bound and unbound and its draw (31 calls an object when
    every pass set its state again)."""
    gl.resize(96, 24)
    params = FurParams(layers=6, wind=False)
    counts = {n: _frame(gl, grid_scene(n, 0, params)[0], gl_calls) for n in (2, 8)}
    each = (counts[8] - counts[2]) / 6
    assert each <= 6, counts
    scene, _ = grid_scene(8, 0, params)
    _frame(gl, scene, gl_calls)
    # depth writes: the frame's set-up, skins on, shells off, back on, the caller's restored: not per object
    assert gl_calls.count("glDrawElementsInstanced") == 16 and gl_calls.count("glDepthMask") <= 6


def test_uniform_uploads_go_straight_to_the_driver_and_arrive(gl, gl_calls):
    gl.resize(64, 48)
    scene, nodes = grid_scene(3, 0, FurParams(layers=6, wind=False))
    _frame(gl, scene, gl_calls)
    wrapped = [n for n in gl_calls if n.startswith("glUniform")]
    assert wrapped == [], "uniforms went through PyOpenGL's array wrappers"
    program = next(p for p in gl.program_cache._program_cache.values() if isinstance(p, _pyrender.FurProgram))
    program.bind()
    m = np.arange(16, dtype=np.float64).reshape(4, 4) / 7.0
    program.set_uniform("u_view_proj", m)
    program.set_uniform("u_cam_pos", (1.5, -2.0, 0.25))
    loc = program._uniforms["u_view_proj"][0]
    out = np.zeros(16, np.float32)
    GL.glGetUniformfv(program._program_id, loc, out)
    assert np.array_equal(out.reshape(4, 4).T, m.astype(np.float32))     # column-major in the GL
    GL.glGetUniformfv(program._program_id, program._uniforms["u_cam_pos"][0], out)
    assert np.array_equal(out[:3], np.float32([1.5, -2.0, 0.25]))
    with pytest.raises(ValueError, match="finite"):
        program.set_uniform("u_cam_pos", (1.0, np.inf, 0.0))
    with pytest.raises(ValueError, match="takes numbers"):
        program.set_uniform("u_cam_pos", ("a", "b", "c"))
    GL.glUseProgram(0)


def test_equal_objects_upload_only_the_uniforms_that_follow_their_place(gl, uploads):
    """50 objects of equal parameters: each object and pass uploads its view-projection and camera
    position (its own origin), nothing else; the frame's lights and the material once per program."""
    gl.resize(64, 48)
    params = FurParams(layers=4, wind=False)
    few, many = grid_scene(2, 0, params)[0], grid_scene(50, 0, params)[0]
    counts = []
    for scene in (few, many):
        gl.render_rgba(scene)
        uploads.clear()
        gl.render_rgba(scene)
        counts.append(len(uploads))
    assert (counts[1] - counts[0]) / 48 <= 2 * 2, counts


def test_a_still_scene_tests_its_objects_against_the_view_once(gl, monkeypatch):
    calls = []
    real = objects.Culler._test
    monkeypatch.setattr(objects.Culler, "_test", staticmethod(lambda *a: calls.append(1) or real(*a)))
    gl.resize(64, 48)
    scene, nodes = grid_scene(2, 20, FurParams(layers=4, wind=False))
    for _ in range(3):
        gl.render_rgba(scene)
    assert len(calls) == 1                    # neither the objects nor the camera moved
    pose = scene.get_pose(nodes[0]).copy()
    pose[0, 3] -= 30.0                        # out of the view
    scene.set_pose(nodes[0], pose)
    gl.render_rgba(scene)
    assert len(calls) == 2 and gl.stats.last_frame_draw_calls == 2
    cam = scene.main_camera_node
    cam_pose = scene.get_pose(cam).copy()
    cam_pose[0, 3] += 0.5
    scene.set_pose(cam, cam_pose)
    gl.render_rgba(scene)
    assert len(calls) == 3
    nodes[1].params = nodes[1].params.replace(length=0.5)      # longer fur: a larger sphere
    gl.render_rgba(scene)
    assert len(calls) == 4


def test_objects_are_found_again_when_the_scene_graph_changes(gl, per_object):
    gl.resize(64, 48)
    params = FurParams(layers=4, wind=False)
    scene, nodes = grid_scene(2, 0, params)
    gl.render_rgba(scene)
    assert gl.stats.last_frame_draw_calls == 4
    extra = FurNode(nodes[0].mesh_data, params, name="extra")        # the pyrender way: no layer sync yet
    scene.add_node(extra)
    gl.render_rgba(scene)
    assert gl.stats.last_frame_draw_calls == 6
    scene.remove_node(nodes[0])
    gl.render_rgba(scene)
    assert gl.stats.last_frame_draw_calls == 4
    # a pose set by translation (pyrender rebuilds the matrix on demand) and a furry child of a plain node
    extra.translation = (40.0, 0.0, 0.0)
    parent = pyrender.Node(name="parent", translation=(-40.0, 0.0, 0.0))
    scene.add_node(parent)
    child = add_fur(scene, nodes[1].mesh_data, params, name="child")
    scene.remove_node(child)
    scene.add_node(child, parent_node=parent)
    gl.render_rgba(scene)
    assert gl.stats.last_frame_draw_calls == 2                     # only nodes[1]: the others moved away
    parent.translation = (0.0, 0.0, 0.0)
    gl.render_rgba(scene)
    assert gl.stats.last_frame_draw_calls == 4
    roots = [n for n in scene.mesh_nodes if isinstance(n, FurNode)]
    assert np.allclose(_pyrender.world_poses(scene, roots, roots=_pyrender.root_nodes(scene, roots)),
                       [scene.get_pose(n) for n in roots])


def test_draw_state_sets_a_switch_once_until_it_is_forgotten(gl, gl_calls):
    state = DrawState()
    for _ in range(3):
        state.over()
        state.cull(False)
        state.fill()
    assert gl_calls.count("glBlendFuncSeparate") == 1 and gl_calls.count("glEnable") == 2   # blend, cull
    state.opaque()
    assert gl_calls.count("glDisable") == 1 and gl_calls.count("glDepthMask") == 2
    state.forget()
    state.opaque()
    assert gl_calls.count("glDisable") == 2
    assert state.first("x") and not state.first("x")
    state.drop("x")
    assert state.first("x")
    GL.glDepthMask(GL.GL_TRUE)
    GL.glDisable(GL.GL_CULL_FACE)


def test_a_still_object_s_placement_uniforms_are_worked_out_once_not_every_frame_and_pass(gl, monkeypatch):
    from furscene.render import passes

    calls = []
    real = passes._placement_uniforms
    monkeypatch.setattr(passes, "_placement_uniforms", lambda *a: calls.append(a[3]) or real(*a))
    gl.resize(64, 48)
    scene, nodes = grid_scene(3, 0, FurParams(layers=4))        # wind on: its phase follows the time
    for _ in range(3):
        gl.render_rgba(scene, time=0.5)
    assert len(calls) == 3                    # one per object: not per pass (2) and frame (3)
    gl.render_rgba(scene, time=0.75)
    assert len(calls) == 6                    # the wind's phase moved on
    pose = scene.get_pose(nodes[0]).copy()
    pose[1, 3] += 0.01
    scene.set_pose(nodes[0], pose)
    gl.render_rgba(scene, time=0.75)
    assert calls[6:] == [nodes[0]]            # a moved object: worked out again, alone
    nodes[1].params = nodes[1].params.replace(length=0.3)
    gl.render_rgba(scene, time=0.75)
    assert calls[7:] == [nodes[1]]
