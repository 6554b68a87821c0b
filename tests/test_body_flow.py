"""The default flow on an elongated body: gravity plus the body's long axis, from its higher end to its
lower (furscene.geometry.bodyaxis, furscene.fur.strand.rest_flow_direction), so a back's hairs lie down
towards the tail instead of standing in a ridge."""
from __future__ import annotations

import numpy as np
import pytest
import trimesh

from furscene.fur.params import FurParams
from furscene.fur.strand import rest_flow_direction
from furscene.geometry.bodyaxis import body_axis
from furscene.geometry.loading import from_trimesh
from furscene.geometry.primitives import uv_sphere

DOWN = (0.0, -1.0, 0.0)


def _body(rise: float, length: float = 4.0):
    """A box ``length`` long along x, 1 high and 1 wide, subdivided, the top of its last eighth towards +x
    raised by ``rise`` (a 'head' end higher than its 'tail'): the rest of the top stays flat."""
    box = trimesh.creation.box(extents=(length, 1.0, 1.0)).subdivide().subdivide().subdivide()
    v = box.vertices.copy()
    v[(v[:, 1] > 0.0) & (v[:, 0] > 0.374 * length), 1] += rise
    return trimesh.Trimesh(v, box.faces, process=False)


def test_an_elongated_body_s_axis_runs_from_its_higher_end_to_its_lower():
    m = _body(0.5)
    axis = body_axis(m.vertices, m.faces, DOWN)
    # 1e-4: trimesh's box triangulation is not mirror-symmetric across z (1.2e-5 of z measured)
    assert np.allclose(axis, (-1.0, 0.0, 0.0), atol=1e-4), axis
    flipped = body_axis(m.vertices * (-1.0, 1.0, 1.0), m.faces[:, ::-1], DOWN)   # the head at -x
    assert np.allclose(flipped, (1.0, 0.0, 0.0), atol=1e-4), flipped


def test_a_round_or_level_body_has_no_axis():
    s = uv_sphere(segments=32, rings=16)
    assert not body_axis(s.positions, s.faces, DOWN).any()                    # round
    level = _body(0.0)
    assert not body_axis(level.vertices, level.faces, DOWN).any()             # ends level (a teapot's case)
    short = _body(0.5, length=1.1)
    assert not body_axis(short.vertices, short.faces, DOWN).any()             # not elongated


def test_the_body_axis_is_taken_about_the_given_down():
    m = _body(0.5)
    # with x as the vertical the long axis is vertical: what is left across it is 1 x 1, not elongated
    assert not body_axis(m.vertices, m.faces, (-1.0, 0.0, 0.0)).any()


def test_a_degenerate_mesh_has_no_axis_and_stays_finite():
    v = np.zeros((3, 3))
    out = body_axis(v, np.array([[0, 1, 2]]), DOWN)
    assert np.isfinite(out).all() and not out.any()


def test_the_rest_flow_tilts_towards_the_lower_end_by_the_share():
    mesh = from_trimesh(_body(0.5))
    d = rest_flow_direction(FurParams(), mesh)
    share = FurParams().lean_body
    assert np.allclose(d, np.array([-share, -1.0, 0.0]) / np.hypot(share, 1.0), atol=1e-4), d
    plain = rest_flow_direction(FurParams(lean_body=0.0), mesh)
    assert np.allclose(plain, DOWN)
    sphere = rest_flow_direction(FurParams(), uv_sphere(segments=16, rings=8))
    assert np.allclose(sphere, DOWN)                                          # nothing to add: unchanged


def test_an_elongated_body_s_back_hairs_lean_towards_its_tail_in_the_shells(gl):
    """Transform feedback of the shells: on the top of the raised box (normals within a few degrees of up,
    where gravity alone fades the lean out) the tips move towards -x with the body's share, and stay nearly
    straight up without it."""
    from diagnostics import shell_positions
    from furscene.render.scene import default_scene

    mesh = from_trimesh(_body(0.5))
    top = (mesh.normals[:, 1] > 0.99) & (np.abs(mesh.positions[:, 0]) < 1.0)
    assert top.sum() > 10
    drift = {}
    for share in (0.0, 0.6):
        params = FurParams(layers=4, wind=False, lean_body=share)
        scene, fur = default_scene(mesh, params, 64, 48)
        got = shell_positions(gl, scene, fur).astype(float)
        tip = got[-1][top] - got[0][top]
        drift[share] = float(np.mean(tip[:, 0] / np.linalg.norm(tip, axis=1)))
    assert abs(drift[0.0]) < 0.05, drift          # gravity alone: the back's hairs stand
    assert drift[0.6] < -0.4, drift               # the body's axis: they lie towards the lower end


def test_lean_body_on_a_round_mesh_says_in_one_line_that_it_does_nothing(tmp_path, capsys):
    from furscene.app.cli import main

    args = ["--size", "32x24", "--layers", "3", "--lean-body", "1"]
    assert main(["render", "sphere", "-o", str(tmp_path / "s.png"), *args]) == 0
    note = [line for line in capsys.readouterr().err.splitlines() if "--lean-body" in line]
    assert note == ["furscene: note: --lean-body does nothing on sphere: it has no long body axis (it is "
                    "round, or its two ends stand level)"], note
    path = tmp_path / "body.obj"
    _body(0.5).export(path)
    assert main(["render", str(path), "-o", str(tmp_path / "b.png"), *args]) == 0
    assert "--lean-body" not in capsys.readouterr().err


def test_info_names_the_flow_and_the_body_axis(tmp_path, capsys):
    from furscene.app.cli import main

    path = tmp_path / "body.obj"
    _body(0.5).export(path)
    assert main(["info", str(path)]) == 0
    flow = [line for line in capsys.readouterr().out.splitlines() if line.startswith("flow:")]
    assert len(flow) == 1 and "body's long axis (-1, 0" in flow[0], flow
