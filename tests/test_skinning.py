"""Skinned and deforming furry meshes: the glTF rig reader, GPU skinning against numpy, the rest-pose
fur domain, morph targets, secondary motion driven by the skin, replaced positions."""
from __future__ import annotations

import math

import numpy as np
import pytest

from furscene import FurParams, ParameterError, default_scene, load_animated
from furscene.geometry.loading import MeshLoadError
from furscene.geometry.rig import Sampler, quat_slerp, skin_directions, skin_points

from rig_builders import bending_cylinder, cylinder
from diagnostics import shell_positions


@pytest.fixture(scope="module")
def cyl(tmp_path_factory):
    path = bending_cylinder(tmp_path_factory.mktemp("rig") / "cyl.glb", morph=True,
                            interpolations=("LINEAR", "STEP", "CUBICSPLINE"))
    return load_animated(path)


def _rot_z(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


# ------------------------------------------------------------------ the reader
def test_reader_lines_up_skin_weights_with_the_loaded_vertices(cyl):
    mesh, rig = cyl.mesh, cyl.rig
    assert cyl.animations == ["BendLinear", "BendStep", "BendCubicspline", "Bulge"]
    assert rig.joints.shape == (mesh.n_vertices, 4)
    np.testing.assert_allclose(rig.weights.sum(axis=1), 1.0)
    # the elbow's weight follows each vertex's height as the file gives it
    s = np.clip((mesh.positions[:, 1] - 0.8) / 0.4, 0.0, 1.0)
    elbow = np.where(rig.joints == 1, rig.weights, 0.0).sum(axis=1)
    np.testing.assert_allclose(elbow, s, atol=1e-6)
    # at rest the skin gives the mesh back
    p, n = rig.skin(rig.pose(None, 0.0), mesh.positions, mesh.normals)
    np.testing.assert_allclose(p, mesh.positions, atol=1e-9)


def test_samplers_interpolate_linear_slerp_step_and_cubic_spline(cyl):
    rig, mesh = cyl.rig, cyl.mesh
    top = int(np.argmax(mesh.positions[:, 1] + 1e-3 * mesh.positions[:, 0]))
    elbow = np.array([0.0, 1.0, 0.0])
    for name, t, angle in (("BendLinear", 0.25, math.pi / 8), ("BendStep", 0.75, 0.0),
                           ("BendStep", 1.0, math.pi / 2),
                           # Hermite with zero tangents: u -> 3u^2 - 2u^3 of the way, then normalised
                           ("BendCubicspline", 0.25, None)):
        p, _ = rig.skin(rig.pose(name, t, loop=False), mesh.positions)
        if angle is None:
            u = 3 * 0.25 ** 2 - 2 * 0.25 ** 3
            q = (1 - u) * np.array([0, 0, 0, 1.0]) + u * np.array([0, 0, math.sin(math.pi / 4), math.cos(math.pi / 4)])
            angle = 2 * math.atan2(q[2], q[3])
        want = elbow + _rot_z(angle) @ (mesh.positions[top] - elbow)
        np.testing.assert_allclose(p[top], want, atol=1e-9, err_msg=f"{name} at {t}")
    # slerp: constant angular speed, unit length
    a, b = np.array([0, 0, 0, 1.0]), np.array([0, 0, 1.0, 0])
    q = quat_slerp(a, b, 1 / 3)
    assert abs(2 * math.atan2(q[2], q[3]) - math.pi / 3) < 1e-12
    s = Sampler(np.array([0.0, 2.0]), np.array([[0.0], [4.0]]), "LINEAR")
    assert s.sample(0.5)[0] == 1.0 and s.sample(-1)[0] == 0.0 and s.sample(9)[0] == 4.0


def test_animation_time_loops_over_the_duration(cyl):
    rig = cyl.rig
    a = rig.pose("BendLinear", 0.3).matrices
    np.testing.assert_allclose(rig.pose("BendLinear", 2.3).matrices, a, atol=1e-12)
    np.testing.assert_allclose(rig.pose(0, 0.3).matrices, a)   # by index too


def test_morph_weights_move_the_vertices(cyl):
    rig, mesh = cyl.rig, cyl.mesh
    pose = rig.pose("Bulge", 0.5)
    p, _ = rig.skin(pose, mesh.positions)
    upper = mesh.positions[:, 1] > 1.5
    want = 0.5 * 0.25 * np.sign(mesh.positions[:, 0]) * (mesh.positions[:, 1] - 1.0)
    np.testing.assert_allclose((p - mesh.positions)[upper, 0], want[upper], atol=1e-6)
    np.testing.assert_allclose(p[mesh.positions[:, 1] < 1.0], mesh.positions[mesh.positions[:, 1] < 1.0])


def test_unknown_animation_names_the_ones_there_are(cyl):
    with pytest.raises(ValueError, match=r"no animation 'Jump' \(the file has 0: BendLinear, 1: BendStep"):
        cyl.rig.pose("Jump", 0.0)


def test_truncated_skin_data_is_one_line_error(tmp_path):
    path = bending_cylinder(tmp_path / "c.glb")
    data = bytearray(path.read_bytes())
    # cut the binary chunk's tail (the inverse bind matrices and keys) but keep the header consistent
    import struct
    json_len = struct.unpack("<I", data[12:16])[0]
    bin_start = 20 + json_len
    bin_len = struct.unpack("<I", data[bin_start:bin_start + 4])[0]
    cut = 200
    data[bin_start:bin_start + 4] = struct.pack("<I", bin_len - cut)
    data = data[:len(data) - cut]
    data[8:12] = struct.pack("<I", len(data))
    path.write_bytes(bytes(data))
    with pytest.raises(MeshLoadError) as err:
        load_animated(path)
    assert "\n" not in str(err.value) and "c.glb" in str(err.value)


def test_skin_points_blends_the_matrices():
    M = np.stack([np.eye(4), np.eye(4)])
    M[1, :3, 3] = (2.0, 0.0, 0.0)
    p, n = skin_points(M, np.array([[0, 1]]), np.array([[0.25, 0.75]]), np.zeros((1, 3)),
                       np.array([[0.0, 1.0, 0.0]]))
    np.testing.assert_allclose(p, [[1.5, 0.0, 0.0]])
    np.testing.assert_allclose(n, [[0.0, 1.0, 0.0]])


# ------------------------------------------------------------------ the GPU
def _positions(gl, animated, params, play=None, time=0.0, pose=None):
    gl.resize(64, 48)
    scene, fur = default_scene(animated, params, 64, 48)
    if pose is not None:
        scene.set_pose(fur, pose)
    if play is not None:
        fur.play(play)
    return shell_positions(gl, scene, fur, time=time).astype(float), fur


@pytest.mark.parametrize("name,time", [("BendLinear", 0.6), ("BendCubicspline", 0.9), ("Bulge", 0.7)])
def test_gpu_skinning_equals_numpy_skinning(gl, cyl, name, time):
    params = FurParams(layers=4, length=0.2, wind=False, lean=0.0)   # straight strands: they stand on the normals
    pose = np.eye(4)
    pose[:3, :3] = _rot_z(0.3) * 1.5
    pose[:3, 3] = (0.5, -0.2, 0.1)
    got, fur = _positions(gl, cyl, params, play=name, time=time, pose=pose)
    # the shells stand on the (hard-edge offset) normals, skinned
    offsets = cyl.mesh.offset_normals[:, :3] if cyl.mesh.hard_edges else cyl.mesh.normals
    p, n = cyl.rig.skin(cyl.rig.pose(name, time), cyl.mesh.positions, offsets)
    want = p @ pose[:3, :3].T + pose[:3, 3]
    extent = 1.5 * 2 * cyl.mesh.radius
    assert np.abs(got[0] - want).max() <= 1e-5 * extent
    d = got[-1] - got[0]
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    nw = n @ pose[:3, :3].T
    nw /= np.linalg.norm(nw, axis=1, keepdims=True)
    assert np.abs(d - nw).max() < 1e-3


def test_skinned_hairs_lean_along_the_bones_frame(gl, cyl):
    """The default flow turns with the bones: with the elbow bent a quarter turn, each hair's tip leans
    towards the rest frame's flow direction carried by its vertex's skinning (transform feedback against
    the numpy twin), not towards the object's -y, which on the bent arm points across it."""
    params = FurParams(layers=4, length=0.2, wind=False)        # the default flow: 65 degrees, object -y
    pose = np.eye(4)
    pose[:3, :3] = _rot_z(0.3) * 1.5
    pose[:3, 3] = (0.5, -0.2, 0.1)
    got, _ = _positions(gl, cyl, params, play="BendLinear", time=0.99, pose=pose)
    rig, posed = cyl.rig, cyl.rig.pose("BendLinear", 0.99)
    offsets = cyl.mesh.offset_normals[:, :3] if cyl.mesh.hard_edges else cyl.mesh.normals
    _, n = rig.skin(posed, cyl.mesh.positions, offsets)
    n = n @ pose[:3, :3].T
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    rest_dir = np.asarray(params.lean_direction, float)
    carried = skin_directions(posed.matrices, rig.joints, rig.weights, rest_dir) @ pose[:3, :3].T
    carried /= np.linalg.norm(carried, axis=1, keepdims=True)
    object_dir = pose[:3, :3] @ rest_dir / np.linalg.norm(pose[:3, :3] @ rest_dir)

    def along(d):   # the unit tangential part of d (n, 3) or (3,), and its length
        t = d - n * np.sum(n * d, axis=1)[:, None]
        m = np.linalg.norm(t, axis=1)
        return t / np.maximum(m, 1e-12)[:, None], m

    want, strong = along(np.broadcast_to(carried, n.shape))
    side, _ = along(got[-1] - got[0])
    arm = (cyl.mesh.positions[:, 1] > 1.25) & (strong > 0.9)      # the bent arm's walls (lean at full strength)
    assert arm.sum() > 50
    err = np.degrees(np.arccos(np.clip(np.sum(side * want, axis=1), -1.0, 1.0)))
    assert err[arm].max() < 1.0, err[arm].max()
    # the object's direction would lean them elsewhere there (what the flow did before it was carried)
    old, _ = along(np.broadcast_to(object_dir, n.shape))
    off = np.degrees(np.arccos(np.clip(np.sum(old * want, axis=1), -1.0, 1.0)))
    assert np.median(off[arm]) > 45.0, np.median(off[arm])


def test_gpu_skinning_takes_eight_joints_a_vertex(gl, tmp_path):
    eight = load_animated(bending_cylinder(tmp_path / "e.glb", eight=True))
    assert eight.rig.influences == 8
    params = FurParams(layers=2, length=0.2, wind=False)
    got, _ = _positions(gl, eight, params, play=0, time=0.7)
    p, _ = eight.rig.skin(eight.rig.pose(0, 0.7), eight.mesh.positions)
    assert np.abs(got[0] - p).max() <= 1e-5 * 2 * eight.mesh.radius
    # the same skinning as the four-joint file's
    four = load_animated(bending_cylinder(tmp_path / "f.glb"))
    q, _ = four.rig.skin(four.rig.pose(0, 0.7), four.mesh.positions)
    np.testing.assert_allclose(p, q, atol=1e-6)


def test_stopped_animation_is_the_rest_mesh(gl, cyl):
    params = FurParams(layers=3, wind=False)
    got, fur = _positions(gl, cyl, params, play="BendLinear", time=0.5)
    fur.stop()
    assert not fur.posed and fur.animation is None


def _render(gl, scene, time=0.0, size=(96, 96)):
    gl.resize(*size)
    return gl.render_rgba(scene, time=time)


def _scene(mesh_or_animated, params, size=(96, 96)):
    return default_scene(mesh_or_animated, params, *size)


SOLID = dict(fur_space="solid", wind=False, length=0.15, layers=12)


def test_fur_stays_on_a_translated_surface(gl, cyl):
    """Replacing the positions with the rest mesh moved by d draws what moving the node by d draws:
    the hairs are placed by the rest pose, not by where the surface is now."""
    # flow and jitter off: this checks where the hairs are placed; the jittered heights turn the float
    # rounding between a moved node and moved positions into 0.9 % of changed pixels at hair edges
    params = FurParams(**SOLID, lean=0.0, jitter_layers=False)
    d = np.array([0.13, 0.07, 0.0])
    scene, fur = _scene(cyl.mesh, params)
    fur.set_positions(cyl.mesh.positions + d)
    moved = _render(gl, scene)
    scene2, fur2 = _scene(cyl.mesh, params)
    T = np.eye(4)
    T[:3, 3] = d
    scene2.set_pose(fur2, T)
    posed_node = _render(gl, scene2)
    changed = (np.abs(moved - posed_node).max(axis=2) > 0.02)
    assert changed.mean() < 0.002, f"{100 * changed.mean():.2f} % of the pixels differ"


def test_fur_stays_on_a_rigidly_skinned_surface(gl, tmp_path):
    """Skinning the whole mesh by a rotation and a translation draws what posing the node so draws
    (the solid fur's hairs, tilt and noise are placed in the rest frame)."""
    path = bending_cylinder(tmp_path / "r.glb", interpolations=("LINEAR",), bend=0.0,
                            node_translation=(0.0, 0.0, 0.0))
    animated = load_animated(path)
    # lean and jitter off: the posed draw has neither (docs/look.md), its unposed reference would
    params = FurParams(**SOLID, tilt=0.5, lean=0.0, jitter_layers=False)
    scene, fur = _scene(animated, params)
    # rotate the root joint: a rigid motion of every vertex
    rig = animated.rig
    R = np.eye(4)
    R[:3, :3] = _rot_z(0.4)
    rest = rig.rest.copy()
    fur._rig = type(rig)(**{**rig.__dict__, "rest": rest})
    rest[1, 3:7] = [0.0, 0.0, math.sin(0.2), math.cos(0.2)]
    fur.play(0)
    skinned = _render(gl, scene)
    scene2, fur2 = _scene(animated.mesh, params)
    scene2.set_pose(fur2, R)
    posed_node = _render(gl, scene2)
    changed = (np.abs(skinned - posed_node).max(axis=2) > 0.02)
    assert changed.mean() < 0.005, f"{100 * changed.mean():.2f} % of the pixels differ"


def _below_elbow_change(scene, size, rest, other, below=0.6):
    """The image rows showing the cylinder below y = ``below`` (its elbow weights start at 0.8): the first
    row, the pixels either image covers there, and those of them that changed."""
    cam = scene.main_camera_node
    V = np.linalg.inv(scene.get_pose(cam))
    P = cam.camera.get_projection_matrix(*size)
    clip = P @ V @ np.array([0.0, below, 0.0, 1.0])
    row = int(math.ceil((1 - clip[1] / clip[3]) * 0.5 * size[1]))
    region = (rest[row:, :, 3] > 0.05) | (other[row:, :, 3] > 0.05)
    changed = (np.abs(rest[row:] - other[row:]).max(axis=2) > 0.02) & region
    return row, region, changed


def test_bending_one_part_keeps_the_unmoved_part_pixels(gl, cyl):
    """Bending the elbow leaves the default fur of the part below it as it was (<= 2 % of its pixels), flow
    and jittered heights included, where rebuilding the mesh from the bent positions (what a user had to
    do before) changes far more."""
    from furscene.geometry.loading import load_mesh
    import trimesh

    params = FurParams(**SOLID)
    size = (128, 128)
    scene, fur = _scene(cyl, params, size)
    rest = _render(gl, scene, size=size)
    fur.play("BendLinear")
    bent = _render(gl, scene, time=0.99, size=size)
    cam = scene.main_camera_node
    # below y = 0.5: the default hairs of the elbow's blend zone (weights from y = 0.8, the triangles
    # down to the ring at 0.75) lean down 0.15 radii, so they hang over the rows just below 0.6, which
    # move with the elbow (9.7 % of the pixels below 0.6 changed, all in its first 4 rows; 0.19 % below 0.5)
    row, region, changed = _below_elbow_change(scene, size, rest, bent, below=0.5)
    assert region.sum() > 300
    assert changed.sum() <= 0.02 * region.sum(), f"{100 * changed.sum() / region.sum():.2f} % changed"
    # the old way: a new mesh of the bent positions (its centre, radius and domain move)
    p, _ = cyl.rig.skin(cyl.rig.pose("BendLinear", 0.99), cyl.mesh.positions)
    rebuilt = load_mesh(trimesh.Trimesh(p, cyl.mesh.faces, process=False))
    scene3, _ = _scene(rebuilt, params, size)
    scene3.set_pose(scene3.main_camera_node, scene.get_pose(cam))
    scene3.main_camera_node.camera = cam.camera
    old = _render(gl, scene3, size=size)
    changed_old = (np.abs(rest[row:] - old[row:]).max(axis=2) > 0.02) & region
    assert changed_old.sum() > 5 * max(changed.sum(), 1)


def test_lag_follows_the_skinned_velocity(gl, cyl):
    """With secondary motion, bending the elbow makes the upper part's fur trail while the fur below
    the elbow (which does not move) stays as it is without motion."""
    params = FurParams(layers=4, length=0.3, wind=False, stiffness=40.0, damping=0.3)
    gl.resize(64, 48)
    scene, fur = default_scene(cyl, params, 64, 48)
    fur.play("BendLinear")
    gl.motion.reset()
    for t in (0.0, 0.1, 0.2, 0.3):
        gl.render_rgba(scene, time=t)
    got = shell_positions(gl, scene, fur, time=0.3).astype(float)
    still = FurParams(layers=4, length=0.3, wind=False)
    scene2, fur2 = default_scene(cyl, still, 64, 48)
    fur2.play("BendLinear")
    ref = shell_positions(gl, scene2, fur2, time=0.3).astype(float)
    lag = np.linalg.norm(got[-1] - ref[-1], axis=1)
    y = cyl.mesh.positions[:, 1]
    L = params.length * cyl.mesh.radius
    assert lag[y < 0.7].max() < 1e-4 * L         # below the elbow: nothing moves, nothing lags
    assert lag[y > 1.5].mean() > 0.05 * L        # the bending part trails
    np.testing.assert_allclose(got[0], ref[0], atol=1e-6)   # the skin itself does not lag


# ------------------------------------------------------------------ replaced positions
def test_replaced_positions_reach_the_gpu(gl, cyl):
    params = FurParams(layers=3, length=0.2, wind=False, lean=0.0)   # straight strands: the tips are checked
    gl.resize(64, 48)
    scene, fur = default_scene(cyl.mesh, params, 64, 48)
    rng = np.random.default_rng(3)
    p = cyl.mesh.positions * 1.2 + rng.normal(0, 0.01, cyl.mesh.positions.shape)
    fur.set_positions(p)
    got = shell_positions(gl, scene, fur).astype(float)
    assert np.abs(got[0] - p).max() <= 1e-5 * 2 * cyl.mesh.radius
    # normals recomputed from the new positions
    from furscene.geometry.tangents import vertex_normals
    d = got[-1] - got[0]
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    # (where the seam splits the normals the shells follow the shared offset direction instead)
    smooth = np.all(cyl.mesh.offset_normals[:, :3] == cyl.mesh.normals, axis=1)
    assert smooth.sum() > 300
    assert np.abs(d - vertex_normals(p, cyl.mesh.faces))[smooth].max() < 1e-3
    fur.clear_positions()
    again = shell_positions(gl, scene, fur).astype(float)
    assert np.abs(again[0] - cyl.mesh.positions).max() <= 1e-5 * 2 * cyl.mesh.radius


def test_replaced_positions_refuse_bad_input(cyl):
    scene, fur = default_scene(cyl.mesh, FurParams(), 64, 48)
    with pytest.raises(ParameterError, match=r"positions must have shape \(427, 3\)"):
        fur.set_positions(np.zeros((3, 3)))
    bad = cyl.mesh.positions.copy()
    bad[0, 0] = np.nan
    with pytest.raises(ParameterError, match="finite"):
        fur.set_positions(bad)
    with pytest.raises(ParameterError, match="no rig"):
        fur.play("Walk")


def test_cylinder_builder_is_closed():
    pos, uv, faces = cylinder()
    assert faces.max() < len(pos) and len(uv) == len(pos)


# ------------------------------------------------------------------ normals, CLI, viewer
def test_fast_normals_equal_the_reference(cyl):
    from furscene.geometry.renormal import Renormal
    from furscene.geometry.tangents import vertex_normals

    p, _ = cyl.rig.skin(cyl.rig.pose("BendLinear", 0.7), cyl.mesh.positions)
    got = Renormal(cyl.mesh.faces, cyl.mesh.n_vertices)(p)
    np.testing.assert_allclose(got, vertex_normals(p, cyl.mesh.faces), atol=1e-12)


def _cli(*args):
    import os
    import subprocess
    import sys
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    env = {**os.environ, "PYTHONPATH": str(root)}
    return subprocess.run([sys.executable, "-m", "furscene", *map(str, args)], env=env, capture_output=True,
                          text=True, timeout=300)


def test_cli_plays_an_animation_by_name_or_index(tmp_path):
    from furscene.io.imageio import read_image

    glb = bending_cylinder(tmp_path / "c.glb")
    rest = _cli("render", glb, "-o", tmp_path / "rest.png", "--size", "64x64", "--layers", "4")
    assert rest.returncode == 0, rest.stderr
    # the rest pose by default, with one line naming the animations
    assert "has animations BendLinear" in rest.stderr and len(rest.stderr.strip().splitlines()) == 1
    for which in ("BendLinear", "0"):
        p = _cli("render", glb, "--animation", which, "--time", "0.9", "-o", tmp_path / f"{which}.png",
                 "--size", "64x64", "--layers", "4")
        assert p.returncode == 0, p.stderr
        assert "note" not in p.stderr
    a, b, c = (read_image(tmp_path / f) for f in ("rest.png", "BendLinear.png", "0.png"))
    assert np.abs(a - b).mean() > 1e-3 and np.array_equal(b, c)
    bad = _cli("render", glb, "--animation", "Jump", "-o", tmp_path / "x.png", "--size", "64x64")
    assert bad.returncode == 2 and not (tmp_path / "x.png").exists()
    assert bad.stderr.strip() == ("furscene: error: --animation: no animation 'Jump' "
                                  "(the file has 0: BendLinear)")


def test_cli_animation_frames_differ(tmp_path):
    from furscene.io.imageio import read_image

    glb = bending_cylinder(tmp_path / "c.glb")
    p = _cli("render", glb, "--animation", "BendLinear", "--frames", "2", "--fps", "2", "-o",
             tmp_path / "f_%d.png", "--size", "64x64", "--layers", "4")
    assert p.returncode == 0, p.stderr
    assert np.abs(read_image(tmp_path / "f_0.png") - read_image(tmp_path / "f_1.png")).mean() > 1e-3


def test_viewer_keys_switch_and_pause_the_animation(tmp_path):
    import os
    import subprocess
    import sys
    import textwrap
    from pathlib import Path

    glb = bending_cylinder(tmp_path / "c.glb", morph=True)
    script = tmp_path / "v.py"
    script.write_text(textwrap.dedent(f'''
        import json
        from furscene.app.viewer import Viewer
        from furscene.fur.params import FurParams
        v = Viewer({str(glb)!r}, FurParams(layers=3), 64, 48, headless=True, screenshot_dir={str(tmp_path)!r})
        from pyglet.window import key
        seen = [v.fur.animation]
        for _ in range(3):
            v.controls.on_key_press(key.P, 0)
            seen.append(v.fur.animation)
        v.controls.on_key_press(key.P, 0)
        v.draw_frame()
        v.controls.on_key_press(key.SPACE, 0)
        t = v.time
        v.tick(0.5)
        info = {{"seen": seen, "paused_time_kept": v.time == t, "status": v.status_text()}}
        v.close()
        print(json.dumps(info))
    '''))
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[1])}
    p = subprocess.run([sys.executable, str(script)], env=env, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr[-3000:]
    import json
    info = json.loads(p.stdout.strip().splitlines()[-1])
    assert info["seen"] == ["BendLinear", "Bulge", None, "BendLinear"]
    assert info["paused_time_kept"] and "animation" in info["status"]


def test_fox_skin_silhouette_matches_numpy_skinning(gl):
    """glTF's fox (../shared): the GPU-skinned skin's silhouette against a static mesh of the numpy
    skinning, at several times of each animation (docs/measure_skinning.py does it against plain
    pyrender and 640x480)."""
    from conftest import shared_mesh
    import trimesh
    from furscene.geometry.loading import load_mesh
    from furscene.render.scene import look_at

    fox = load_animated(shared_mesh("Fox.glb"))
    assert fox.animations == ["Survey", "Walk", "Run"]
    size = (240, 180)
    params = FurParams(layers=1, wind=False)
    scene, fur = _scene(fox, params, size)
    eye = fox.mesh.center + 2.6 * fox.mesh.radius * np.array([0.93, 0.23, 0.33])
    scene.set_pose(scene.main_camera_node, look_at(eye, fox.mesh.center))
    for a in fox.rig.animations:
        fur.play(a.name)
        for u in (0.2, 0.7):
            t = u * a.duration
            ours = _render(gl, scene, time=t, size=size)[..., 3] > 0.5
            p, _ = fox.rig.skin(fox.rig.pose(a.name, t), fox.mesh.positions)
            ref_scene, _ = _scene(load_mesh(trimesh.Trimesh(p, fox.mesh.faces, process=False)), params, size)
            ref_scene.set_pose(ref_scene.main_camera_node, scene.get_pose(scene.main_camera_node))
            ref_scene.main_camera_node.camera = scene.main_camera_node.camera
            ref = _render(gl, ref_scene, size=size)[..., 3] > 0.5
            iou = (ours & ref).sum() / (ours | ref).sum()
            assert iou >= 0.99, f"{a.name} at {t:.2f} s: IoU {iou:.4f}"   # the target is 0.97


def test_polygon_and_culling_follow_the_posed_surface(gl, cyl):
    """The report's polygon and the view-frustum test use the posed surface's bounding sphere: a
    surface moved out of its rest place is drawn there, polygon and all, and nothing stays behind."""
    params = FurParams(layers=6, wind=False, silhouette="polygon", length=0.2)
    size = (96, 96)
    scene, fur = _scene(cyl.mesh, params, size)
    rest = _render(gl, scene, size=size)[..., 3] > 0.02
    fur.set_positions(cyl.mesh.positions + np.array([2.0, 0.0, 0.0]))
    moved = _render(gl, scene, size=size)[..., 3] > 0.02
    left = np.nonzero(rest.any(axis=0))[0].min() + 15      # the rest polygon's left part
    # (a cylinder is not sphere-like: it gets fins for the polygon, which left the frame with it but
    # for a pixel, where the polygon's ring at the bounding sphere still showed 50 and more)
    assert rest.sum() > 200 and rest[:, :left].any()
    assert not moved[:, :left].any()                       # nothing of it stayed there
    fur.set_positions(cyl.mesh.positions + np.array([0.0, 0.0, 50.0]))   # behind the camera
    assert not (_render(gl, scene, size=size)[..., 3] > 0.02).any()


@pytest.mark.parametrize("damage,message", [
    (lambda g: setattr(g.skins[0], "joints", [1, 99]), "a joint is out of range"),
    (lambda g: setattr(g.accessors[g.skins[0].inverseBindMatrices], "count", 10 ** 9), "over the limit"),
    (lambda g: setattr(g.accessors[g.skins[0].inverseBindMatrices], "count", 10 ** 4), "reaches past its buffer"),
    (lambda g: setattr(g.accessors[g.animations[0].samplers[0].input], "count", 10 ** 5), "reaches past"),
    (lambda g: setattr(g.nodes[2], "children", [1]), "cycle|two parents"),
])
def test_hostile_rig_data_is_a_one_line_error(tmp_path, damage, message):
    """Each accessor is priced by the vertex limit and bounds-checked before it is read."""
    import pygltflib

    from furscene.geometry.gltf_rig import RigError, build_rig
    from furscene.geometry.loading import load_mesh_tracked

    path = bending_cylinder(tmp_path / "h.glb")
    # trimesh reads (and refuses) broken accessors first; the rig's reader checks them again itself
    mesh, parts, kept = load_mesh_tracked(path)
    g = pygltflib.GLTF2().load(str(path))
    damage(g)
    with pytest.raises(RigError, match=message) as err:
        build_rig(g, path.parent, mesh, parts, kept, 100_000)
    assert "\n" not in str(err.value)


def test_skin_joint_out_of_range_in_a_file_is_a_one_line_error(tmp_path):
    import pygltflib

    path = bending_cylinder(tmp_path / "j.glb")
    g = pygltflib.GLTF2().load(str(path))
    g.skins[0].joints = [1, 99]
    g.save_binary(str(path))
    with pytest.raises(MeshLoadError, match=r"j\.glb': skin 0: a joint is out of range$"):
        load_animated(path)


@pytest.mark.parametrize("extra", [
    dict(draw="march"), dict(draw="layers", fur_space="uv"), dict(silhouette="fins"),
    dict(pattern="report", noise=True, tilt=0.4, aa=True, fur_space="uv"),
    dict(pattern="report", tilt_mode="derivatives", tilt=0.4),
    dict(draw="march", pattern="report", noise=True, fur_space="uv"), dict(gravity=2.0, stiffness=50.0),
    dict(opacity="volume", fur_space="uv"),
])
@pytest.mark.parametrize("how", ["skinned", "morphed", "replaced"])
def test_every_variant_compiles_and_draws_posed(gl, cyl, extra, how):
    """Each fur variant with each kind of pose compiles and draws finite, furry pixels."""
    params = FurParams(layers=6, wind=True, **{"fur_space": "solid", **extra})
    scene, fur = _scene(cyl, params, (48, 48))
    if how == "replaced":
        fur.set_positions(cyl.mesh.positions * 1.1)
    else:
        fur.play("BendLinear" if how == "skinned" else "Bulge")
    img = _render(gl, scene, time=0.4, size=(48, 48))
    assert np.isfinite(img).all() and (img[..., 3] > 0.1).sum() > 50


def test_lag_follows_replaced_positions_per_vertex(gl, cyl):
    """Replaced positions get a spring per vertex: where the surface moves the fur trails, where it
    stays the fur stands as without motion."""
    params = FurParams(layers=4, length=0.3, wind=False, stiffness=40.0, damping=0.3, lean=0.0)   # the lag alone
    gl.resize(64, 48)
    scene, fur = default_scene(cyl.mesh, params, 64, 48)
    rest = cyl.mesh.positions
    upper = rest[:, 1] > 1.0

    def moved(t):
        p = rest.copy()
        p[upper, 0] += 0.6 * t
        return p

    gl.motion.reset()
    for t in (0.0, 0.1, 0.2, 0.3):
        fur.set_positions(moved(t))
        gl.render_rgba(scene, time=t)
    got = shell_positions(gl, scene, fur, time=0.3).astype(float)
    scene2, fur2 = default_scene(cyl.mesh, params.replace(stiffness=0.0), 64, 48)
    fur2.set_positions(moved(0.3))
    ref = shell_positions(gl, scene2, fur2, time=0.3).astype(float)
    lag = np.linalg.norm(got[-1] - ref[-1], axis=1)
    L = params.length * cyl.mesh.radius
    assert lag[rest[:, 1] < 0.9].max() < 1e-4 * L
    assert lag[rest[:, 1] > 1.2].mean() > 0.05 * L
    # it trails behind the motion (-x)
    assert np.mean((got[-1] - ref[-1])[rest[:, 1] > 1.2, 0]) < 0


def test_a_skin_that_cannot_be_lined_up_warns_and_renders_the_rest_pose(tmp_path, monkeypatch):
    import furscene.geometry.gltf_rig as gr

    path = bending_cylinder(tmp_path / "u.glb")
    monkeypatch.setattr(gr, "_match_part", lambda *a: None)   # as if trimesh had split the part its own way
    with pytest.warns(gr.RigWarning, match=r"u\.glb: a mesh part matches no glTF primitive.*rest pose"):
        animated = load_animated(path)
    assert animated.rig is None and animated.mesh.n_vertices > 0


def test_replacing_positions_keeps_the_default_look_of_the_unmoved_parts(gl, cyl):
    """With the default look (flow and jittered heights on), replacing the positions of the part above
    the elbow leaves the pixels of the part below it as they were: the look must not switch when an
    object's positions are first replaced (it did: every pixel changed)."""
    params = FurParams(**SOLID)
    size = (128, 128)
    mesh = cyl.mesh
    scene, fur = _scene(mesh, params, size)
    rest = _render(gl, scene, size=size)
    p = mesh.positions.copy()
    top = p[:, 1] > 0.8
    p[top, 0] += 0.02                   # move the top only, a little
    fur.set_positions(p, mesh.normals)    # (the file's own normals: recomputed ones differ slightly)
    moved = _render(gl, scene, size=size)
    # below y = 0.5, as for the bent elbow: the moved part's leaning hairs hang over the rows just below
    # 0.6 (3.8 % changed below 0.6, 0.19 % below 0.5). 93 % changed when the look switched off its flow
    # and jitter on the first replacement; 4 to 5 % everywhere while the posed fragments took world
    # directions to the rest frame by the interpolated frame's transpose
    _, region, changed = _below_elbow_change(scene, size, rest, moved, below=0.5)
    assert region.sum() > 300
    assert changed.sum() <= 0.02 * region.sum(), f"{100 * changed.sum() / region.sum():.2f} % changed"
