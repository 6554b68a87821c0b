"""Objects of one mesh and parameters drawn in one instanced call, and the same image as one call each.

``FurRenderer.batch_objects`` (default on) draws a run of such objects (their skins, and their shells)
with one call whose instances carry each object's placement (furscene.render.batch); off, each object
is drawn by its own calls. Each test renders the same scene both ways and checks the batching happened
(fewer draw calls), so an image check cannot pass by both ways being the per-object path.
"""
from __future__ import annotations

import numpy as np
import pyrender
import pytest

from furscene import FurParams, load_animated
from furscene.geometry.primitives import uv_sphere
from furscene.render.scene import add_fur, default_light_pose, frame_camera

from rig_builders import bending_cylinder
from test_draw_calls import _frame, gl_calls  # noqa: F401  (a fixture)
from test_frame_cost import grid_scene


def _rotation(axis, angle):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    x, y, z = axis
    c, s = np.cos(angle), np.sin(angle)
    K = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
    return np.eye(3) + s * K + (1.0 - c) * K @ K


def _scene(size=(96, 72), distance=9.0):
    scene = pyrender.Scene(bg_color=(0.0, 0.0, 0.0, 0.0), ambient_light=(0.05, 0.05, 0.05))
    camera, pose = frame_camera(np.zeros(3), distance, *size, direction=(0.0, 0.0, 1.0))
    scene.add(camera, pose=pose, name="camera")
    scene.add(pyrender.DirectionalLight(color=np.ones(3), intensity=3.0), pose=default_light_pose(), name="light")
    return scene


def _placed(i, n, spin=True):
    """Object i of n in a row, turned about a different axis and scaled differently each."""
    pose = np.eye(4)
    if spin:
        pose[:3, :3] = _rotation((1.0, 0.3 * i, 0.5), 0.7 * i + 0.2) * (0.8 + 0.1 * (i % 3))
    pose[:3, 3] = [(i - (n - 1) / 2.0) * 2.2, 0.4 * ((i % 2) - 0.5), -0.5 * (i % 3)]
    return pose


def _both_ways(gl, scene, size=(96, 72), times=(0.0,)):
    """(image, draw calls) a frame with the batching on and off, at each time."""
    gl.resize(*size)
    out = []
    try:
        for on in (True, False):
            gl.batch_objects = on
            frames = []
            for t in times:
                image = gl.render_rgba(scene, time=t)
                frames.append((image, gl.stats.last_frame_draw_calls))
            out.append(frames)
    finally:
        gl.batch_objects = True
    return out


def test_equal_objects_draw_their_skins_and_shells_in_one_call_each(gl):
    """Six objects of one mesh and parameters, placed, turned and scaled differently: two draw calls
    (the skins, the shells) instead of two each, and the same image byte for byte."""
    mesh = uv_sphere(segments=16, rings=8)
    params = FurParams(layers=6, length=0.3)
    scene = _scene()
    for i in range(6):
        add_fur(scene, mesh, params, pose=_placed(i, 6), name=f"ball{i}")
    (on,), (off,) = _both_ways(gl, scene)
    assert on[1] == 2 and off[1] == 12
    assert np.array_equal(on[0], off[0])
    assert on[0][..., 3].max() > 0.5           # something drawn


def test_the_batched_image_is_the_per_object_one_with_wind_lean_and_time(gl):
    """The wind's gusts (their phase, each object's centre and radius) and the flow's lean (each object's
    direction) follow each object as with its own uniforms, at several scene times."""
    mesh = uv_sphere(segments=16, rings=8)
    params = FurParams(layers=6, length=0.35, wind=True, wind_strength=1.2, lean=40.0, gravity=0.5)
    scene = _scene()
    for i in range(5):
        add_fur(scene, mesh, params, pose=_placed(i, 5), name=f"ball{i}")
    on, off = _both_ways(gl, scene, times=(0.0, 0.37, 1.9))
    for (a, calls_on), (b, calls_off) in zip(on, off):
        assert calls_on == 2 and calls_off == 10
        assert np.array_equal(a, b)


def test_a_batch_is_split_into_calls_of_the_objects_it_holds(gl):
    """More objects than one call's ``u_batch`` holds: ceil(n / size) calls a pass, the same image."""
    mesh = uv_sphere(segments=12, rings=6)
    params = FurParams(layers=4, length=0.3)
    scene = _scene(distance=14.0)
    for i in range(10):
        pose = _placed(i, 10)
        pose[1, 3] += 1.5 * (i % 2)
        add_fur(scene, mesh, params, pose=pose, name=f"ball{i}")
    size = gl._batch_size
    try:
        gl._batch_size = 4
        (on,), (off,) = _both_ways(gl, scene)
    finally:
        gl._batch_size = size
    assert on[1] == 2 * 3 and off[1] == 20
    assert np.array_equal(on[0], off[0])


def test_a_mixed_scene_renders_as_with_one_call_an_object(gl, tmp_path):
    """Objects with different parameters (the report's polygon, fins, draw='layers', draw='march', solid
    fur, the undercoat's two programs), one behind the camera, a skinned and a posed object, a transparent
    plain mesh between them and runs of equal objects: the same image at two times, with fewer calls."""
    scene = _scene(size=(128, 96), distance=13.0)
    sphere = uv_sphere(segments=16, rings=8)
    rigged = load_animated(bending_cylinder(tmp_path / "cyl.glb"))
    kinds = [FurParams(layers=5, length=0.3), FurParams(layers=5, length=0.3),
             FurParams(layers=5, length=0.3, pattern="report", silhouette="polygon"),
             FurParams(layers=5, length=0.3, silhouette="fins"), FurParams(layers=5, length=0.3, silhouette="fins"),
             FurParams(layers=5, length=0.3, draw="layers"), FurParams(layers=5, length=0.3, draw="layers"),
             FurParams(layers=8, length=0.3, draw="march"), FurParams(layers=8, length=0.3, draw="march"),
             FurParams(layers=5, length=0.3, fur_space="solid"), FurParams(layers=5, length=0.3, fur_space="solid"),
             FurParams(length=0.3), FurParams(length=0.3),        # the undercoat's reach: two programs
             FurParams(layers=5, length=0.3, base_color=(0.8, 0.3, 0.1))]
    for i, params in enumerate(kinds):
        pose = _placed(i, len(kinds))
        pose[:3, 3] = [((i % 5) - 2) * 2.4, (i // 5 - 1) * 2.2, -0.3 * (i % 3)]
        add_fur(scene, sphere, params, pose=pose, name=f"obj{i}")
    behind = np.eye(4)
    behind[:3, 3] = [0.0, 0.0, 40.0]
    add_fur(scene, sphere, kinds[0], pose=behind, name="behind")
    skinned = add_fur(scene, rigged.mesh, FurParams(layers=5, length=0.2), pose=_placed(1, 3), name="skinned",
                      rig=rigged.rig)
    skinned.play(rigged.animations[0])
    posed = add_fur(scene, sphere, kinds[0], pose=_placed(4, 5), name="posed")
    posed.set_positions(sphere.positions * 1.05)
    glass = pyrender.Mesh.from_trimesh(
        __import__("trimesh").creation.box(extents=(1.5, 1.5, 0.2)),
        material=pyrender.MetallicRoughnessMaterial(baseColorFactor=(0.2, 0.5, 1.0, 0.4), alphaMode="BLEND"))
    scene.add(glass, pose=np.eye(4), name="glass")
    on, off = _both_ways(gl, scene, size=(128, 96), times=(0.0, 0.6))
    for (a, calls_on), (b, calls_off) in zip(on, off):
        assert calls_on < calls_off
        assert np.array_equal(a, b)


@pytest.mark.parametrize("n_lights", [1, 8])
def test_batched_objects_compile_and_match_with_every_light_the_shaders_take(gl, n_lights):
    """The instance's placement handed to the fragments (flat) fits beside the lights' vertex outputs."""
    mesh = uv_sphere(segments=12, rings=6)
    params = FurParams(layers=4, length=0.3)
    scene = _scene()
    for k in range(1, n_lights):
        light = np.eye(4)
        light[:3, :3] = _rotation((0.3, 1.0, 0.1 * k), 0.4 * k)
        scene.add(pyrender.DirectionalLight(color=np.ones(3), intensity=0.5), pose=light, name=f"light{k}")
    for i in range(3):
        add_fur(scene, mesh, params, pose=_placed(i, 3), name=f"ball{i}")
    (on,), (off,) = _both_ways(gl, scene)
    assert on[1] == 2 and off[1] == 6
    assert np.array_equal(on[0], off[0])


def test_a_point_light_draws_each_object_alone(gl):
    """A point light is set relative to each object (its uniforms differ by object): one call each."""
    mesh = uv_sphere(segments=12, rings=6)
    params = FurParams(layers=4, length=0.3)
    scene = _scene()
    light = np.eye(4)
    light[:3, 3] = [0.0, 3.0, 6.0]
    scene.add(pyrender.PointLight(color=np.ones(3), intensity=40.0), pose=light, name="point")
    for i in range(3):
        add_fur(scene, mesh, params, pose=_placed(i, 3), name=f"ball{i}")
    (on,), (off,) = _both_ways(gl, scene)
    assert on[1] == off[1] == 6
    assert np.array_equal(on[0], off[0])


def test_an_equal_object_adds_no_gl_call_to_a_frame(gl, gl_calls):
    """Eight objects of one mesh and parameters cost the GL calls of two (one call a pass for all; a
    call each, its VAO bound and unbound and its draw, were 4 to 6 an object and pass)."""
    gl.resize(96, 24)
    params = FurParams(layers=6, wind=False)
    counts = {n: _frame(gl, grid_scene(n, 0, params)[0], gl_calls) for n in (2, 8)}
    assert counts[8] == counts[2], counts
    assert gl_calls.count("glDrawElementsInstanced") == 2


def test_a_batched_program_the_gl_cannot_build_falls_back_to_a_call_each_said_once(gl):
    """More objects a call than the GL's vertex uniforms hold: the program does not link, the run is
    drawn object by object (the same image), one warning, and no batching after it."""
    mesh = uv_sphere(segments=12, rings=6)
    params = FurParams(layers=4, length=0.3)
    scene = _scene()
    for i in range(3):
        add_fur(scene, mesh, params, pose=_placed(i, 3), name=f"ball{i}")
    gl.resize(96, 72)
    size = gl._batch_size
    try:
        gl.batch_objects = False
        expected = gl.render_rgba(scene)
        gl.batch_objects = True
        gl._batch_size = 2000                    # a u_batch array of 30,000 vectors
        with pytest.warns(RuntimeWarning, match="one call each"):
            got = gl.render_rgba(scene)
        assert gl.stats.last_frame_draw_calls == 6 and not gl.batch_objects
        assert np.array_equal(got, expected)
    finally:
        gl._batch_size = size
        gl.batch_objects = True
