"""`furscene info` says what an asset holds and what the fur takes; `render` warns for what it drops."""
from __future__ import annotations

import re

import trimesh
from PIL import Image

from asset_builders import checker_box, flat_box
from conftest import shared_mesh
from furscene.app.cli import main


def _two_part_glb(path):
    """A GLB of two parts: a checker-textured box and an alpha-masked, emissive one."""
    scene = trimesh.Scene()
    scene.add_geometry(checker_box(), node_name="body", geom_name="body-mesh")
    box, uv = flat_box()
    mat = trimesh.visual.material.PBRMaterial(name="glow", baseColorFactor=[0.2, 0.4, 0.9, 1.0],
                                              emissiveFactor=[0.0, 1.0, 1.0], alphaMode="MASK",
                                              baseColorTexture=Image.new("RGB", (4, 4), (255, 255, 255)))
    box.visual = trimesh.visual.TextureVisuals(uv=uv, material=mat)
    scene.add_geometry(box, node_name="ring", geom_name="ring-mesh",
                       transform=trimesh.transformations.translation_matrix([2.0, 0.0, 0.0]))
    scene.export(path)
    return path


def test_info_lists_the_parts_charts_fur_space_and_materials(tmp_path, capsys):
    path = _two_part_glb(tmp_path / "two.glb")
    assert main(["info", str(path)]) == 0
    out = capsys.readouterr().out
    assert "24 triangles" in out
    assert "parts: 2" in out and "body: mesh body-mesh" in out and "ring: mesh ring-mesh" in out
    assert re.search(r"UV charts: \d+ \(hair size spread [0-9.]+\); fur space: (uv|solid) \(auto\)", out), out
    assert "alpha MASK" in out and "emissive factor (0, 1, 1)" in out and "base colour texture" in out
    assert "skins: 0" in out and "animations: 0" in out
    assert re.search(r"hair scale: [0-9.]+ \.\. 1 of the fur length", out), out


def test_info_lists_a_skinned_files_skins_and_animations(capsys):
    assert main(["info", str(shared_mesh("Fox.glb"))]) == 0
    out = capsys.readouterr().out
    assert "skins: 1" in out and "24 joints" in out
    assert "Survey: 21 channels, 3.42 s" in out and "Walk:" in out and "Run:" in out


def test_render_warns_once_a_line_for_each_thing_it_drops(tmp_path, capsys):
    path = _two_part_glb(tmp_path / "two.glb")
    assert main(["render", str(path), "-o", str(tmp_path / "out.png"), "--size", "32x24", "--quiet",
                 "--layers", "4", "--silhouette", "polygon"]) == 0
    err = capsys.readouterr().err.splitlines()
    warnings = [line for line in err if line.startswith("furscene: warning: two.glb:")]
    assert any("alpha-masked material glow" in w for w in warnings), err
    assert any("polygon fits only a sphere-like mesh: fins instead" in w for w in warnings), err
    assert len(warnings) == 2, err       # the emissive material's glow is drawn: not a warning


def test_render_of_a_plain_mesh_warns_nothing(tmp_path, capsys):
    assert main(["render", "sphere", "-o", str(tmp_path / "out.png"), "--size", "32x24", "--quiet",
                 "--layers", "4", "--silhouette", "polygon"]) == 0
    assert "warning" not in capsys.readouterr().err
