"""Gravity, fur maps and secondary motion.

Each feature bends or thins the fur in a way measured on the image's fur
fringe (the alpha outside the bare skin's silhouette) or on the shell
vertices the GPU computes (transform feedback), against the numpy twin in
:mod:`furscene.fur.strand`.
"""
from __future__ import annotations

import numpy as np
import pytest

from furscene import FurParams, ParameterError
from furscene.fur import furmath
from furscene.fur.dynamics import PoseSpring, lag_matrix
from furscene.fur.maps import comb_vectors
from furscene.fur.strand import gravity_vector, lean_strength, lean_vector
from furscene.geometry.primitives import uv_sphere
from furscene.render.scene import default_scene, frame_camera
from furscene.render.variant import shader_defines
from furscene.render.passes import wind_uniforms
from diagnostics import motion_lag, shell_positions

W, H = 120, 96
SPHERE = uv_sphere(segments=48, rings=24)
NEW_DEFINES = {"FUR_GRAVITY", "FUR_COMB", "FUR_MOTION", "FUR_BEND", "FUR_LENGTH_MAP", "FUR_DENSITY_MAP"}


def side_scene(params, mesh=SPHERE, length=0.3):
    """The sphere seen side-on (camera on +z, level), framed for fur of ``length``."""
    scene, fur = default_scene(mesh, params, W, H)
    _, pose = frame_camera(mesh.center, mesh.radius * (1.0 + length), W, H, direction=(0.0, 0.0, 1.0))
    scene.set_pose(scene.main_camera_node, pose)
    return scene, fur


def skin_mask(gl, mesh=SPHERE):
    scene, _ = side_scene(FurParams(length=0.0, wind=False, noise=False), mesh)
    return gl.render_rgba(scene)[..., 3] > 0.5


def fringe(gl, params, mesh=SPHERE, scene=None, time=0.0):
    """The fur's alpha outside the bare skin's silhouette, (H, W)."""
    if scene is None:
        scene, _ = side_scene(params, mesh)
    img = gl.render_rgba(scene, time=time)
    assert np.isfinite(img).all()
    return np.where(skin_mask(gl, mesh), 0.0, img[..., 3])


def centroid(a):
    rows, cols = np.mgrid[0:a.shape[0], 0:a.shape[1]]
    return float((a * rows).sum() / a.sum()), float((a * cols).sum() / a.sum())


# the report's pattern: the image-level thresholds were measured with its broad hairs (the strands'
# thin hairs change fewer pixels under the same bend: comb 0.009, lag 0.008 mean difference)
BASE = dict(length=0.3, wind=False, layers=16, pattern="report")


# ---------------------------------------------------------------- switches
def test_every_feature_off_by_default_adds_no_define():
    # the strands' default flow (lean) is on by default: off, nothing of these is compiled in
    d = shader_defines(FurParams(wind=False, lean=0.0), "uv", skin=False)
    assert not NEW_DEFINES & set(d)
    assert not NEW_DEFINES & set(shader_defines(FurParams(wind=False, pattern="report"), "uv", skin=False))
    on = shader_defines(FurParams(wind=False, gravity=1.0, stiffness=50.0, comb_map=np.ones((4, 4, 2)),
                                  length_map=np.ones((4, 4)), density_map=np.ones((4, 4))), "uv", skin=False)
    assert NEW_DEFINES <= set(on)
    assert "FUR_BEND" in shader_defines(FurParams(), "uv", skin=False)   # the wind alone bends too


def test_map_and_motion_parameters_fail_with_one_line_naming_the_problem(tmp_path):
    with pytest.raises(ParameterError, match="gravity must be >= 0"):
        FurParams(gravity=-1.0)
    with pytest.raises(ParameterError, match="no image file"):
        FurParams(length_map=str(tmp_path / "missing.png"))
    with pytest.raises(ParameterError, match="finite"):
        FurParams(density_map=np.array([0.5, np.nan]))
    with pytest.raises(ParameterError, match="damping must be <= 10"):
        FurParams(damping=11.0)
    from furscene.fur.maps import length_fractions
    with pytest.raises(ParameterError, match=r"no vertex attribute 'fluff' \(it has: none\)"):
        length_fractions(FurParams(length_map="fluff").length_map, SPHERE)
    with pytest.raises(ParameterError, match=r"values must lie in \[0, 1\]"):
        length_fractions(FurParams(length_map=np.full(SPHERE.n_vertices, 2.0)).length_map, SPHERE)
    with pytest.raises(ParameterError, match="has 3 values, the mesh"):
        length_fractions(FurParams(length_map=np.ones(3)).length_map, SPHERE)


def test_params_with_maps_compare_and_hash_by_content():
    a = FurParams(length_map=np.linspace(0, 1, 10))
    b = FurParams(length_map=np.linspace(0, 1, 10))
    assert a == b and hash(a) == hash(b) and a != FurParams(length_map=np.linspace(0, 0.5, 10))
    assert "length_map=FurMap(array(10,))" in repr(a)


# ---------------------------------------------------------------- gravity
@pytest.mark.parametrize("draw", ["instanced", "march"])
def test_gravity_lowers_the_fringe_centroid(gl, draw):
    gl.resize(W, H)
    rest = fringe(gl, FurParams(draw=draw, **BASE))
    heavy = fringe(gl, FurParams(draw=draw, gravity=3.0, **BASE))
    (y0, x0), (y1, x1) = centroid(rest), centroid(heavy)
    cols = np.where(skin_mask(gl).any(axis=0))[0]
    fur_px = BASE["length"] * 0.5 * (cols.max() - cols.min() + 1)   # the fur length on screen
    # rows grow downwards: the drooping fringe's centroid sits lower, by over a tenth of the fur
    # length (the crown's hairs lie down, the lower ones hang; the saturated bend keeps 0.72 of
    # the length standing at the crown, so the shells' outline moves about 0.15 of it)
    assert y1 - y0 > 0.1 * fur_px, f"fringe centroid row {y0:.2f} -> {y1:.2f} with gravity, fur {fur_px:.1f} px"
    assert abs(x1 - x0) < 0.05 * fur_px   # and does not move sideways


def _tip_offsets_object(gl, pose, params):
    scene, fur = default_scene(SPHERE, params, 64, 48)
    scene.set_pose(fur, pose)
    got = shell_positions(gl, scene, fur).astype(float)
    R = pose[:3, :3]
    world = got[-1] - got[0]
    return world @ R, fur   # object axes: R^T (tip - base)


def _rot_x(angle):
    c, s = np.cos(angle), np.sin(angle)
    M = np.eye(4)
    M[1:3, 1:3] = [[c, -s], [s, c]]
    return M


def test_gravity_follows_the_pose_upside_down_droops_the_other_way_in_object_space(gl):
    params = FurParams(layers=8, length=0.3, wind=False, gravity=1.0, lean=0.0)   # gravity alone
    n = SPHERE.normals
    L = params.length * SPHERE.radius
    for pose, sign in ((np.eye(4), -1.0), (_rot_x(np.pi), 1.0)):
        got, _ = _tip_offsets_object(gl, pose, params)
        side = got - n * np.sum(n * got, axis=1)[:, None]
        # upright the tips droop to object -y; upside down to object +y
        assert sign * side[:, 1].mean() > 0.05 * L, (sign, side[:, 1].mean())
        # exactly: world down turned into object space, the bend evaluated there
        down_obj = pose[:3, :3].T @ np.array([0.0, -1.0, 0.0])
        want = furmath.strand_offset(SPHERE.positions, n, 1.0 - 1.0 / 8, L,
                                     bend=gravity_vector(n, params.gravity, down_obj))
        assert np.abs(got - want).max() < 1e-5


def test_bend_of_gravity_comb_and_lag_on_the_gpu_equals_the_numpy_twin(gl):
    """Shell vertices by transform feedback against fur.strand with every bend cause on."""
    mesh = uv_sphere(segments=16, rings=8)
    N = 9
    comb = np.tile([0.7, -0.3], (mesh.n_vertices, 1))
    params = FurParams(layers=N, length=0.3, wind=True, wind_strength=0.6, gravity=0.8,
                       comb_map=comb, comb_strength=0.9, stiffness=120.0, damping=0.3)
    scene, fur = default_scene(mesh, params, 64, 48)
    gl.resize(64, 48)
    gl.motion.reset()
    pose = np.eye(4)
    for k in range(4):   # move and turn: the spring lags
        pose = _rot_x(0.2 * k)
        pose[:3, 3] = [0.1 * k, 0.0, 0.0]
        scene.set_pose(fur, pose)
        gl.draw(scene, time=k / 30.0)
    lag = motion_lag(gl, fur)
    assert np.abs(lag).max() > 0.05
    time = 3 / 30.0
    got = shell_positions(gl, scene, fur, time=time).astype(float)
    R = pose[:3, :3]
    p0 = mesh.positions @ R.T + pose[:3, 3]
    n = mesh.normals @ R.T
    q = mesh.positions - mesh.center
    lean = lean_vector(n, lean_strength(params.lean), R @ np.asarray(params.lean_direction))   # the default flow
    bend = (lean + gravity_vector(n, params.gravity) + params.comb_strength * comb_vectors(params.comb_map, mesh) @ R.T
            + q @ lag[:3, :3].T + lag[:3, 3])
    wind = wind_uniforms(scene, fur, time)
    L = fur.length_object
    want = np.stack([p0 + furmath.strand_offset(p0, n, h, L, wind, bend) for h in furmath.layer_heights(N)])
    assert np.abs(got - want).max() < 2e-5 * (1 + np.abs(pose[:3, 3]).max())
    steps = np.linalg.norm(np.diff(got, axis=0), axis=2)
    assert np.abs(steps - steps.mean(axis=0)).max() < 1e-5   # the bend keeps the spacing
    straight = np.stack([p0 + h * L * n for h in furmath.layer_heights(N)])
    assert np.abs(got - straight).max() > 0.1 * L


# ---------------------------------------------------------------- maps
def _half(mesh, white_where):
    return white_where(mesh).astype(float)


def test_length_map_lengthens_the_white_half(gl, tmp_path):
    from PIL import Image

    gl.resize(W, H)
    # an image: white for s in [0.25, 0.75), on the sphere the half x < 0
    img = np.zeros((16, 32), np.uint8)
    img[:, 8:24] = 255
    path = tmp_path / "length.png"
    Image.fromarray(img).save(path)
    a = fringe(gl, FurParams(length_map=str(path), **BASE))
    plain = fringe(gl, FurParams(**BASE))
    left, right = a[:, : W // 2].sum(), a[:, W // 2:].sum()
    s = SPHERE.uvs[:, 0]
    s_white_x = SPHERE.positions[(s >= 0.25) & (s < 0.75), 0].mean()
    white, black = (left, right) if s_white_x < 0 else (right, left)
    assert white > 3.0 * black, f"fringe white half {white:.1f}, black half {black:.1f}"
    # the white half keeps (nearly) the full length; the black half loses its fringe
    half_plain = plain[:, : W // 2].sum() if s_white_x < 0 else plain[:, W // 2:].sum()
    assert white > 0.7 * half_plain


def test_length_map_from_a_vertex_attribute_and_the_march(gl):
    import trimesh
    from furscene import load_mesh

    gl.resize(W, H)
    tm = trimesh.creation.icosphere(subdivisions=4)
    tm.vertex_attributes["fluff"] = (tm.vertices[:, 0] > 0).astype(float)
    mesh = load_mesh(tm)
    for draw in ("instanced", "march"):
        a = fringe(gl, FurParams(length_map="fluff", draw=draw, **BASE), mesh)
        left, right = a[:, : W // 2].sum(), a[:, W // 2:].sum()
        assert right > 3.0 * left, f"{draw}: fringe +x {right:.1f}, -x {left:.1f}"


def test_density_map_thins_the_black_half(gl):
    gl.resize(W, H)
    dens = np.where(SPHERE.positions[:, 0] < 0, 0.0, 1.0)
    scene, _ = side_scene(FurParams(density_map=dens, **BASE))
    img = gl.render_rgba(scene)
    scene0, _ = side_scene(FurParams(**BASE))
    img0 = gl.render_rgba(scene0)
    bare_scene, _ = side_scene(FurParams(**{**BASE, "length": 0.0}))
    bare = gl.render_rgba(bare_scene)
    skin = skin_mask(gl)
    a = np.where(skin, 0.0, img[..., 3])
    assert a[:, W // 2:].sum() > 5.0 * a[:, : W // 2].sum()
    # on the skin, away from the triangles across x = 0: the black half shows the bare skin,
    # the white half its fur as before
    cols = np.arange(W)[None, :]
    right, left = skin & (cols > W // 2 + 8), skin & (cols < W // 2 - 8)
    assert np.abs(img[right] - img0[right]).max() < 2e-3   # rgba16f: one half-float step near 1
    assert np.abs(img[left] - img0[left]).mean() > 5.0 * np.abs(img[left] - bare[left]).mean()


def _tips(gl, params, mesh=SPHERE, pose=None, scene=None, fur=None):
    """(n, 3) tip minus base of every strand, world, from the GPU."""
    if scene is None:
        scene, fur = default_scene(mesh, params, 64, 48)
    if pose is not None:
        scene.set_pose(fur, pose)
    got = shell_positions(gl, scene, fur).astype(float)
    return got[-1] - got[0]


def test_comb_map_turns_the_strands(gl):
    gl.resize(W, H)
    n = SPHERE.n_vertices
    t = SPHERE.tangents[:, :3]
    b = SPHERE.tangents[:, 3:] * np.cross(SPHERE.normals, t)
    p = dict(layers=8, length=0.3, wind=False, comb_strength=1.0, lean=0.0)   # the comb alone
    for comb, along, sign in (([1.0, 0.0], t, 1.0), ([-1.0, 0.0], t, -1.0), ([0.0, 1.0], b, 1.0)):
        tips = _tips(gl, FurParams(comb_map=np.tile(comb, (n, 1)), **p))
        lean = np.sum(tips * along, axis=1)
        # every strand leans the comb's way: a 1 rad comb saturates to 0.86 rad, (1 - cos)/theta = 0.4 L at
        # the tip, 0.31 L at the outer shell (h = 7/8)
        L = 0.3 * SPHERE.radius
        assert sign * lean.min() > 0.25 * L, (comb, lean.min())
    assert np.abs(_tips(gl, FurParams(**p)) @ np.ones(3)).max() > 0   # (sanity: tips exist)
    # the image changes: the hairs' pattern turns with the comb
    a = gl.render_rgba(side_scene(FurParams(comb_map=np.tile([1.0, 0.0], (n, 1)), **BASE))[0])
    c = gl.render_rgba(side_scene(FurParams(**BASE))[0])
    assert np.abs(a - c).mean() > 0.02
    # an image flow map: (0.5, 0.5) is no combing
    flat = np.full((4, 4, 3), 0.5)
    np.testing.assert_allclose(comb_vectors(FurParams(comb_map=flat).comb_map, SPHERE), 0.0, atol=1e-12)


# ---------------------------------------------------------------- secondary motion
def test_pose_spring_is_deterministic_settles_and_restarts_on_a_time_jump():
    def run():
        s = PoseSpring(np.eye(4), 0.0)
        out = []
        for k in range(1, 40):
            M = np.eye(4)
            M[0, 3] = 0.1 * min(k, 10)
            out.append(s.advance(M, k / 30.0, 200.0, 0.4))
        return np.array(out)
    a, b = run(), run()
    assert np.array_equal(a, b)
    assert a[5][0, 3] < -0.01            # lags behind the motion (+x)
    s = PoseSpring(np.eye(4), 0.0)
    M = np.eye(4)
    M[0, 3] = 1.0
    s.advance(M, 0.1, 200.0, 0.4)
    assert np.abs(s.advance(M, 3.0, 200.0, 0.4)).max() < 1e-6    # settled
    assert np.abs(s.advance(np.eye(4), 1.0, 200.0, 0.4)).max() == 0.0   # time went back: at rest
    np.testing.assert_allclose(lag_matrix(np.ones((3, 4)), [1.0, 0.0, 0.0], 2.0)[:3, 3], 1.0)
    # the stiffest, undamped spring stays bounded and finite over a long gap
    s = PoseSpring(np.eye(4), 0.0)
    s.advance(M, 1.0 / 30.0, 1e4, 0.0)
    far = s.advance(M, 1.0 / 30.0 + 9.9, 1e4, 0.0)
    assert np.isfinite(far).all() and np.abs(far).max() <= 1.0 + 1e-9


def test_secondary_motion_trails_then_settles_and_repeats_exactly(gl):
    gl.resize(W, H)
    params = FurParams(stiffness=150.0, damping=0.5, **BASE)
    scene, fur = side_scene(params)
    gl.motion.reset()

    def move():
        frames = []
        for k in range(8):   # sideways to +x in steps
            M = np.eye(4)
            M[0, 3] = 0.04 * k
            scene.set_pose(fur, M)
            frames.append(gl.render_rgba(scene, time=k / 30.0))
        return frames

    moving = move()[-1]
    trail = _tips(gl, params, scene=scene, fur=fur)   # the last draw's lag
    gl.motion.reset()   # the at-rest image and strands at the same pose
    rest = gl.render_rgba(scene, time=0.0)
    still = _tips(gl, params, scene=scene, fur=fur)
    # the tips trail behind the motion (towards -x) by a good part of the fur length
    L = fur.length_object
    assert (trail - still)[:, 0].mean() < -0.1 * L, (trail - still)[:, 0].mean()
    assert np.abs(motion_lag(gl, fur)).max() == 0.0     # at rest: no lag
    assert np.abs(moving - rest).mean() > 0.01       # and the image shows it

    # held still, the fur settles back to the at-rest image
    gl.motion.reset()
    move()
    settled = None
    for k in range(1, 31):
        settled = gl.render_rgba(scene, time=7 / 30.0 + 0.1 * k)
    assert np.abs(settled - rest).max() < 2.0 / 255.0, np.abs(settled - rest).max()

    # the same sequence of (pose, time) gives the same images
    gl.motion.reset()
    again = move()[-1]
    assert np.array_equal(again, moving)


# ---------------------------------------------------------------- the viewer's object mode
TURNER = r'''
import json, sys
import numpy as np
from furscene.app.viewer import Viewer
from furscene.fur.params import FurParams

v = Viewer("sphere", FurParams(layers=6, wind=False, stiffness=150.0), 64, 48, headless=True)
from pyglet.window import key, mouse  # after the viewer has bound pyglet to EGL
from diagnostics import motion_lag     # (it imports pyrender, so after the viewer too)
v.draw_frame()
cam0, obj0 = v.scene.get_pose(v.camera_node).copy(), v.scene.get_pose(v.fur).copy()
v.controls.on_key_press(key.O, 0)
v.controls.on_mouse_drag(40, 24, 8, 0, mouse.LEFT, 0)
v.time += 1 / 30
v.draw_frame()
info = {"turn": v.controls.turn_object, "status": "drag object" in v.status_text(),
        "cam_same": bool(np.array_equal(v.scene.get_pose(v.camera_node), cam0)),
        "obj_turned": float(np.abs(v.scene.get_pose(v.fur) - obj0).max()),
        "orthonormal": float(np.abs(v.scene.get_pose(v.fur)[:3, :3].T @ v.scene.get_pose(v.fur)[:3, :3]
                                    - np.eye(3)).max()),
        "lag": float(np.abs(motion_lag(v.renderer, v.fur)).max())}
v.controls.on_key_press(key.O, 0)
obj1 = v.scene.get_pose(v.fur).copy()
v.controls.on_mouse_drag(40, 24, 8, 0, mouse.LEFT, 0)
v.controls.sync_camera()
info["orbit_moves_camera"] = not np.array_equal(v.scene.get_pose(v.camera_node), cam0)
info["orbit_keeps_object"] = bool(np.array_equal(v.scene.get_pose(v.fur), obj1))
v.controls.on_key_press(key.R, 0)
info["reset_object"] = bool(np.array_equal(v.scene.get_pose(v.fur), np.eye(4)))
v.close()
print(json.dumps(info))
'''


def test_viewer_key_o_turns_the_object_instead_of_the_camera_and_its_fur_lags(tmp_path):
    import json
    import os
    import subprocess
    import sys
    from pathlib import Path

    from furscene.app.keys import help_text

    assert "drag turns the object / orbits the camera" in help_text()
    root = Path(__file__).resolve().parents[1]
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(root), str(root / "tests"), os.environ.get("PYTHONPATH", "")]))
    env.pop("DISPLAY", None)
    proc = subprocess.run([sys.executable, "-c", TURNER], env=env, cwd=root, capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 0, proc.stderr[-3000:]
    info = json.loads(proc.stdout.strip().splitlines()[-1])
    assert info["turn"] and info["status"] and info["cam_same"] and info["obj_turned"] > 0.05, info
    assert info["orthonormal"] < 1e-9 and info["lag"] > 1e-3, info
    assert info["orbit_moves_camera"] and info["orbit_keeps_object"] and info["reset_object"], info


# ---------------------------------------------------------------- the command line
def test_cli_flags_reach_the_params_and_bad_maps_fail_in_one_line(tmp_path, capsys):
    from furscene.app import cli
    from furscene.fur.maps import map_columns
    from furscene.io.imageio import read_image

    assert map_columns(FurParams(), SPHERE) == {}   # no map: no attribute uploaded
    args = ["render", "sphere", "--size", "48x36", "--no-wind", "--layers", "8", "--lean", "0"]
    assert cli.main(args + ["-o", str(tmp_path / "a.png")]) == 0
    assert cli.main(args + ["-o", str(tmp_path / "b.png"), "--gravity", "3", "--stiffness", "100"]) == 0
    a, b = read_image(tmp_path / "a.png"), read_image(tmp_path / "b.png")
    assert np.abs(a - b).max() > 0.05
    parser = cli.build_parser()
    ns = parser.parse_args(args + ["-o", "x.png", "--comb-map", "flow", "--comb-strength", "0.5",
                                   "--damping", "0.7", "--density-map", "thick"])
    from furscene.app.options import params_from_args
    p = params_from_args(ns)
    assert (p.comb_map.kind, p.comb_map.value, p.comb_strength, p.damping) == ("attribute", "flow", 0.5, 0.7)
    assert p.density_map.value == "thick"
    capsys.readouterr()
    assert cli.main(args + ["-o", str(tmp_path / "c.png"), "--length-map", "fluff"]) == 2
    err = capsys.readouterr().err.strip()
    assert err == ("furscene: error: length_map: the mesh has no vertex attribute 'fluff' (it has: none) "
                   "and no such image file"), err
    assert not (tmp_path / "c.png").exists()


# ---------------------------------------------------------------- the default flow
def test_the_default_flow_lays_the_hairs_down_the_object_by_the_lean_angle(gl):
    """Transform feedback: the strands' tips lean towards the object's -y by the lean angle, turn with the
    object, and fade to standing at the flow's poles; the numpy twin gives the same vertices."""
    params = FurParams(layers=8, length=0.3, wind=False)
    n = SPHERE.normals
    L = params.length * SPHERE.radius
    for pose in (np.eye(4), _rot_x(np.pi / 2)):
        R = pose[:3, :3]
        tip = _tips(gl, params, pose=pose) @ R          # object axes
        normal_part = np.sum(tip * n, axis=1)
        side = tip - n * normal_part[:, None]
        level = np.abs(n[:, 1]) < 0.5                  # the lean at full strength: 30+ degrees from the poles
        # the tip (h = 7/8) of a strand bent to 65 degrees: its chord leans 0.57 rad from the normal
        angle = np.arctan2(np.linalg.norm(side, axis=1), normal_part)
        assert np.all(angle[level] > 0.45) and np.all(angle[level] < 0.7), (angle[level].min(), angle[level].max())
        assert np.all(side[level, 1] < -0.3 * L), side[level, 1].max()      # towards the object's own -y
        poles = np.abs(n[:, 1]) > 0.999
        assert np.all(angle[poles] < 0.05), angle[poles].max()              # standing at the poles: no seam
        # exactly the numpy twin
        want = furmath.strand_offset(SPHERE.positions, n, 1.0 - 1.0 / 8, L,
                                     bend=lean_vector(n, lean_strength(params.lean), np.array([0.0, -1.0, 0.0])))
        assert np.abs(tip - want).max() < 1e-5
    # the lean off: the hairs stand on the normal
    flat = _tips(gl, params.replace(lean=0.0))
    assert np.abs(flat - n * np.sum(flat * n, axis=1)[:, None]).max() < 1e-5


def test_lean_parameters_are_checked():
    with pytest.raises(ParameterError, match="lean must be <= 80"):
        FurParams(lean=85.0)
    with pytest.raises(ParameterError, match="lean_direction must not be the zero vector"):
        FurParams(lean_direction=(0.0, 0.0, 0.0))
    assert lean_strength(0.0) == 0.0 and abs(1.4 * np.tanh(lean_strength(65.0) / 1.4) - np.radians(65.0)) < 1e-9
