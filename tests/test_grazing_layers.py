"""More layers where an object is seen at a grazing angle, the same elsewhere, and a given count kept."""
from __future__ import annotations

import math

import numpy as np
import pytest

from furscene.fur.grazing import GRAZING_COS, MAX_LAYERS, view_layers
from furscene.fur.params import FurParams
from furscene.geometry.primitives import uv_sphere
from furscene.geometry.viewcos import view_samples, visible_mean_cos
from furscene.render.frame import frustum_planes
from furscene.render.scene import default_scene, look_at


def _box():
    import trimesh

    from furscene.geometry.loading import load_mesh

    return load_mesh(trimesh.creation.box(extents=(2.0, 0.6, 2.0)))


def _view(eye, target):
    return np.linalg.inv(look_at(np.asarray(eye, float), np.asarray(target, float)))


def _projection(fovy=math.radians(45.0), aspect=4 / 3, near=0.02, far=50.0):
    f = 1.0 / math.tan(fovy / 2)
    return np.array([[f / aspect, 0, 0, 0], [0, f, 0, 0],
                     [0, 0, (far + near) / (near - far), 2 * far * near / (near - far)], [0, 0, -1, 0]])


def test_a_sphere_seen_from_afar_has_a_visible_mean_cosine_of_two_thirds():
    mesh = uv_sphere(segments=64, rings=32)
    samples = view_samples(mesh.positions, mesh.faces, 8192)
    m = visible_mean_cos(samples, np.eye(4), _view((0, 0, 200.0), (0, 0, 0)), frustum_planes(_projection(far=1000.0)))
    assert m == pytest.approx(2.0 / 3.0, abs=0.02)


def test_a_face_seen_from_afar_at_fifteen_degrees_has_the_sine_as_its_mean_cosine():
    box = _box()
    samples = view_samples(box.positions, box.faces, 4096)
    a = math.radians(15.0)
    # far along the top face's grazing direction, looking at the top face only (the frustum narrow)
    eye = np.array([0.0, 0.3, 0.0]) + 400.0 * np.array([0.0, math.sin(a), math.cos(a)])
    proj = _projection(fovy=math.radians(0.05), aspect=1.0, near=1.0, far=1000.0)
    m = visible_mean_cos(samples, np.eye(4), _view(eye, (0, 0.3, 0)), frustum_planes(proj))
    assert m == pytest.approx(math.sin(a), abs=0.01)


def test_an_orthographic_view_of_a_face_at_fifteen_degrees_has_the_sine_as_its_mean_cosine_from_close():
    box = _box()
    samples = view_samples(box.positions, box.faces, 4096)
    a = math.radians(15.0)
    eye = np.array([0.0, 0.3, 0.0]) + 0.5 * np.array([0.0, math.sin(a), math.cos(a)])   # close: a
    # perspective eye this near would see the face's near part far more squarely
    ortho = np.diag([1 / 0.3, 1 / 0.3, -2 / 9.99, 1.0])
    ortho[2, 3] = -10.01 / 9.99
    m = visible_mean_cos(samples, np.eye(4), _view(eye, (0, 0.3, 0)), frustum_planes(ortho), orthographic=True)
    assert m == pytest.approx(math.sin(a), abs=0.01)
    persp = visible_mean_cos(samples, np.eye(4), _view(eye, (0, 0.3, 0)), frustum_planes(_projection()))
    assert persp > math.sin(a) + 0.05


def test_the_mean_cosine_turns_with_the_object_and_ignores_a_uniform_scale():
    box = _box()
    samples = view_samples(box.positions, box.faces)
    V = _view((0, 0, 6.0), (0, 0, 0))
    head_on = visible_mean_cos(samples, np.eye(4), V)
    turned = np.eye(4)
    turned[:3, :3] = [[1, 0, 0], [0, 0, -1], [0, 1, 0]]      # the top face towards the camera
    scaled = turned.copy()
    scaled[:3, :3] *= 0.5
    assert visible_mean_cos(samples, turned, V) == pytest.approx(visible_mean_cos(samples, scaled, V), abs=0.05)
    assert visible_mean_cos(samples, np.eye(4), V, frustum_planes(_projection())) == pytest.approx(head_on)
    assert visible_mean_cos(samples, np.eye(4), _view((0, 0, 6.0), (0, 0, 30.0)), frustum_planes(_projection())) \
        is None     # looking away: nothing seen, the caller keeps its count


def test_the_view_layer_count_grows_only_below_the_grazing_cosine_and_up_to_the_boost():
    assert view_layers(30, 2.0 / 3.0, 2.0) == 30          # a sphere
    assert view_layers(30, GRAZING_COS, 2.0) == 30
    assert view_layers(30, 0.4, 2.0) == round(30 * GRAZING_COS / 0.4)
    assert view_layers(30, 0.05, 2.0) == 60                # capped at the boost
    assert view_layers(30, 0.05, 1.0) == 30                # boost 1: the count as given
    assert view_layers(30, None, 2.0) == 30                # nothing seen
    assert view_layers(1000, 0.05, 8.0) == MAX_LAYERS      # never past what --layers may ask
    counts = [view_layers(30, c, 2.0) for c in np.linspace(0.5, 0.2, 61)]
    assert all(0 <= b - a <= 1 for a, b in zip(counts, counts[1:]))   # one layer at a time, no jump


def _grazing_scene(params, w, h, degrees):
    scene, fur = default_scene(_box(), params, w, h)
    top = np.array([0.0, 0.3, 0.0])
    a = math.radians(degrees)
    eye = top + 0.9 * np.array([0.0, math.sin(a), math.cos(a)])
    scene.set_pose(scene.main_camera_node, look_at(eye, top + np.array([0.0, 0.0, -0.4])))
    cam = scene.main_camera_node.camera
    cam.znear, cam.zfar = 0.02, 20.0
    return scene


def _drawn_layers(gl, scene):
    gl.render_rgba(scene)
    return gl.stats.last_frame_layers


def test_a_box_face_seen_at_fifteen_degrees_gets_more_layers_than_seen_head_on(gl):
    gl.resize(64, 48)
    params = FurParams(wind=False)
    grazed = _drawn_layers(gl, _grazing_scene(params, 64, 48, 15.0))
    head_on = _drawn_layers(gl, _grazing_scene(params, 64, 48, 90.0))
    assert head_on == params.layers
    assert params.layers * 1.3 <= grazed <= params.layers * params.grazing_boost, grazed


def test_the_default_sphere_keeps_its_layer_count(gl):
    from furscene.geometry.loading import load_mesh

    gl.resize(64, 48)
    params = FurParams(wind=False)
    scene, _ = default_scene(load_mesh("sphere"), params, 64, 48)
    assert _drawn_layers(gl, scene) == params.layers


def test_a_view_sweeping_towards_grazing_changes_the_count_one_way_in_steps(gl):
    from furscene.geometry.loading import load_mesh  # noqa: F401  (the box loads through it)

    gl.resize(64, 48)
    params = FurParams(wind=False)
    scene = _grazing_scene(params, 64, 48, 40.0)
    top = np.array([0.0, 0.3, 0.0])
    counts = []
    for degrees in np.arange(40.0, 11.0, -1.0):
        a = math.radians(degrees)
        eye = top + 0.9 * np.array([0.0, math.sin(a), math.cos(a)])
        scene.set_pose(scene.main_camera_node, look_at(eye, top + np.array([0.0, 0.0, -0.4])))
        counts.append(_drawn_layers(gl, scene))
    steps = [b - a for a, b in zip(counts, counts[1:]) if b != a]
    assert counts[0] == params.layers and counts[-1] > 1.4 * params.layers, counts
    assert all(s > 0 for s in steps), counts                  # never back
    assert len(steps) <= len(counts) // 2, counts             # held between steps, not every frame


def test_a_grazed_object_drawn_without_the_boost_keeps_its_given_layers(gl):
    gl.resize(64, 48)
    assert _drawn_layers(gl, _grazing_scene(FurParams(wind=False, layers=12, grazing_boost=1.0), 64, 48, 15.0)) == 12
    # the report's plain alpha would thicken with every layer added: its count is kept
    report = FurParams(wind=False, layers=12, pattern="report")
    assert _drawn_layers(gl, _grazing_scene(report, 64, 48, 15.0)) == 12


def test_an_explicit_layers_option_means_that_many_layers_at_every_view():
    from furscene.app.cli import parse_args
    from furscene.app.options import params_from_args

    def params(*extra):
        return params_from_args(parse_args(["render", "sphere", "-o", "x.png", *extra]))

    assert params().grazing_boost == FurParams().grazing_boost > 1.0
    assert params("--layers", "40").grazing_boost == 1.0
    assert params("--layers", str(FurParams().layers)).grazing_boost == 1.0   # the default's value, given
    assert params("--layers=40", "--grazing-boost", "3").grazing_boost == 3.0
    assert params("--length", "0.3").grazing_boost == FurParams().grazing_boost


def test_the_converged_reference_and_a_priced_choice_pin_their_layer_counts():
    from furscene.app.adaptive import LADDER
    from furscene.eval.reference import reference_params

    assert reference_params(FurParams()).grazing_boost == 1.0
    rung = next(q for q in LADDER if q.max_layers is not None)
    assert rung.params(FurParams()).grazing_boost == 1.0
