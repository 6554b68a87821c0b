"""Options that act on one pattern or draw path only: the table (furscene.fur.scope) is checked
against the renderer, and an option or key that cannot act says so in one line."""
from __future__ import annotations

import numpy as np
import pytest

from furscene.app.cli import build_parser, main, parse_args
from furscene.fur.params import FurParams, ParameterError
from furscene.fur.scope import SCOPES, inert

W, H = 48, 36

# field: (the changed value, parameters where the table says it acts, where it says it cannot)
CASES = {
    "frequency": (150.0, {"pattern": "report"}, {"pattern": "strands"}),
    "noise": (False, {"pattern": "report"}, {"pattern": "strands"}),
    "noise_jitter": (0.5, {"pattern": "report"}, {"pattern": "strands"}),
    "noise_frequency_variation": (0.6, {"pattern": "report"}, {"pattern": "strands"}),
    "aa": (True, {"pattern": "report"}, {"pattern": "strands"}),
    "tilt": (2.0, {"pattern": "report"}, {"pattern": "strands"}),
    "tilt_mode": ("derivatives", {"pattern": "report"}, {"pattern": "strands"}),
    "strand_density": (300.0, {"pattern": "strands"}, {"pattern": "report"}),
    "strand_thickness": (0.15, {"pattern": "strands"}, {"pattern": "report"}),
    "strand_thickness_variation": (0.9, {"pattern": "strands"}, {"pattern": "report"}),
    "strand_length_variation": (0.0, {"pattern": "strands"}, {"pattern": "report"}),
    "clumping": (0.9, {"pattern": "strands"}, {"pattern": "report"}),
    "strand_taper": (0.9, {"pattern": "strands"}, {"pattern": "report"}),
    "strand_wave": (0.0, {"pattern": "strands"}, {"pattern": "report"}),
    "strand_wave_turns": (3.0, {"pattern": "strands"}, {"pattern": "report"}),
    "undercoat_density": (0.0, {"pattern": "strands"}, {"pattern": "report"}),
    "undercoat_length": (1.0, {"pattern": "strands"}, {"pattern": "report"}),
    "undercoat_color": (0.2, {"pattern": "strands"}, {"pattern": "report"}),
    "lean": (0.0, {"pattern": "strands"}, {"pattern": "report"}),
    "lean_direction": ((1.0, 0.0, 0.0), {"pattern": "strands"}, {"pattern": "report"}),
    "lean_body": (0.0, {"pattern": "strands"}, {"pattern": "report"}),
    "jitter_layers": (False, {"pattern": "strands"}, {"pattern": "report"}),
    "march_slabs": (5, {"draw": "march"}, {"draw": "instanced"}),
    # on a curved surface the march follows the sphere; the incidence floor shows in its volume opacity
    "march_min_cos": (0.9, {"draw": "march", "opacity": "volume"}, {"draw": "instanced", "opacity": "volume"}),
    "fin_fade": (0.9, {"silhouette": "fins"}, {"silhouette": "none"}),
    "highlight_shift": (0.6, {"shading": "kajiya-kay"}, {"shading": "blinn-phong"}),
    "highlight2_shift": (-0.6, {"shading": "kajiya-kay"}, {"shading": "blinn-phong"}),
    "specular2": (3.0, {"shading": "kajiya-kay"}, {"shading": "blinn-phong"}),
    "shininess2": (60.0, {"shading": "kajiya-kay"}, {"shading": "blinn-phong"}),
    "rim": (1.0, {"shading": "kajiya-kay"}, {"shading": "blinn-phong"}),
    "wind_strength": (0.1, {"wind": True}, {"wind": False}),
    "wind_speed": (2.0, {"wind": True}, {"wind": False}),
    "wind_wavenumber": (9.0, {"wind": True}, {"wind": False}),
    "wind_direction": ((0.0, 0.0, 1.0), {"wind": True}, {"wind": False}),
    "comb_strength": (0.2, {"comb_map": np.full((4, 4, 3), (0.95, 0.5, 0.5))}, {}),
    "damping": (1.5, {"stiffness": 300.0}, {}),
}


def test_every_scoped_field_has_a_case():
    assert set(CASES) == set(SCOPES)


_MESH = {}

# fields that act only on some meshes, and the mesh they are checked on (the rest: the sphere)
CASE_MESH = {"lean_body": "raised box"}     # a long body with a higher end (a round mesh has no body axis)


def _mesh(name):
    if name not in _MESH:
        from furscene.geometry.loading import from_trimesh, load_mesh

        if name == "raised box":
            import trimesh

            box = trimesh.creation.box(extents=(2.4, 0.8, 0.8)).subdivide().subdivide()
            v = box.vertices.copy()
            v[(v[:, 1] > 0.0) & (v[:, 0] > 0.5), 1] += 0.5
            _MESH[name] = from_trimesh(trimesh.Trimesh(v, box.faces, process=False))
        else:
            _MESH[name] = load_mesh(name)
    return _MESH[name]


def _image(gl, mesh="sphere", **kw) -> np.ndarray:
    from furscene.render.scene import default_scene

    params = FurParams(layers=16, length=0.25, lod_error=0.0, **kw)
    scene, fur = default_scene(_mesh(mesh), params, W, H)
    gl.resize(W, H)
    gl.motion.reset()
    # the object turns over three frames, so the springs (stiffness, damping) have motion to follow
    for k, t in enumerate((0.0, 0.05, 0.1)):
        c, s = np.cos(0.4 * k), np.sin(0.4 * k)
        scene.set_pose(fur, np.array([[c, 0, s, 0], [0, 1, 0, 0], [-s, 0, c, 0], [0, 0, 0, 1.0]]))
        img = gl.render_rgba(scene, time=0.7 + t)
    return img


@pytest.mark.parametrize("field", sorted(CASES))
def test_a_field_acts_exactly_where_the_table_says(gl, field):
    value, acts, idle = CASES[field]
    assert not inert(FurParams(**acts), [field]) and inert(FurParams(**idle), [field])
    mesh = CASE_MESH.get(field, "sphere")
    changed = np.abs(_image(gl, mesh, **acts) - _image(gl, mesh, **acts, **{field: value})).max()
    assert changed > 1e-3, f"{field} changed nothing where the table says it acts ({acts})"
    same = np.abs(_image(gl, mesh, **idle) - _image(gl, mesh, **idle, **{field: value})).max()
    assert same == 0.0, f"{field} changed the image where the table says it cannot ({idle})"


def _render(args, tmp_path, capsys):
    rc = main(["render", "sphere", "-o", str(tmp_path / "x.png"), "--size", "32x24", "--layers", "3", *args])
    return rc, capsys.readouterr().err.splitlines()


@pytest.mark.parametrize("args, line", [
    (["--frequency", "200"], "--frequency does nothing with --pattern strands"),
    (["--aa"], "--aa does nothing with --pattern strands: it acts only with --pattern report"),
    (["--no-noise"], "--no-noise does nothing with --pattern strands"),
    (["--march-slabs", "4"], "--march-slabs does nothing with --draw instanced: it acts only with --draw march"),
    (["--pattern", "report", "--clumping", "0.5"], "--clumping does nothing with --pattern report"),
])
def test_an_option_that_cannot_act_says_so_in_one_line(args, line, tmp_path, capsys):
    rc, err = _render(args, tmp_path, capsys)
    assert rc == 0 and len(err) == 1 and err[0].startswith("furscene: warning: ") and line in err[0], err


@pytest.mark.parametrize("args", [
    [], ["--pattern", "report", "--frequency", "200", "--aa"], ["--draw", "march", "--march-slabs", "2"],
    ["--preset", "report", "--draw", "instanced"],      # the preset's march slabs are its default, not given
])
def test_options_that_act_print_nothing(args, tmp_path, capsys):
    rc, err = _render(args, tmp_path, capsys)
    assert rc == 0 and err == []


def test_msaa_that_no_gl_means_is_refused(tmp_path, capsys):
    rc, err = _render(["--msaa", "3"], tmp_path, capsys)
    assert rc == 2 and err == ["furscene: error: msaa must be 0 or 1 (off), 2, 4, 8 or 16, got 3"]
    assert not (tmp_path / "x.png").exists()
    from furscene import OffscreenRenderer
    with pytest.raises(ParameterError, match="got 6"):
        OffscreenRenderer(16, 16, msaa=6)


def test_the_help_says_where_each_scoped_option_acts():
    parser = build_parser().commands["render"]
    helps = {a.dest: a.help for a in parser._actions}
    for dest in ("frequency", "aa", "march_slabs", "strand_density", "clumping", "tilt"):
        assert f"(only with {SCOPES[dest].where})" in helps[dest], dest
    from furscene.app.keys import help_text
    right = next(line for line in help_text().splitlines() if line.startswith("Right"))
    assert "only with --pattern report" in right


def test_given_options_are_the_ones_on_the_command_line():
    args = parse_args(["render", "sphere", "-o", "x.png", "--aa", "--no-noise", "--layers", "30"])
    assert args.given == {"output": "--output", "aa": "--aa", "noise": "--no-noise"}   # 30 layers: the default
