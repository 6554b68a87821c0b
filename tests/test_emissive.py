"""The asset's emissive colour glows through its fur (unless asked not to), and is said to."""
from __future__ import annotations

import numpy as np
import pytest
import trimesh
from PIL import Image

from asset_builders import emissive_box, flat_box
from furscene import load_mesh
from furscene.app.cli import main
from furscene.fur.params import FurParams
from test_fidelity import _hue_gap, _luminance, plain_and_furry


@pytest.mark.parametrize("draw", ["instanced", "march"])
def test_a_glowing_asset_keeps_its_mean_colour_through_the_fur(gl, tmp_path, draw):
    plain, furry = plain_and_furry(gl, emissive_box(), FurParams(draw=draw), tmp_path / "glow.glb")
    ratio = _luminance(furry) / _luminance(plain)
    # measured 0.905 (march 0.867), hue gap 1.4 deg; with the glow left out (emissive="off") 0.64 and 23 deg
    assert 0.85 <= ratio <= 1.15, (plain, furry, ratio)
    assert _hue_gap(plain, furry) <= 10.0, (plain, furry)


def test_the_glow_shows_where_the_emissive_texture_is_and_can_be_turned_off(gl, tmp_path):
    from test_fidelity import _scene

    from furscene.render.scene import add_fur
    path = tmp_path / "glow.glb"
    emissive_box().export(path)
    mesh = load_mesh(path)
    gl.resize(160, 160)
    imgs = {on: gl.render_rgba(_scene(lambda s: add_fur(s, mesh, FurParams(emissive="on" if on else "off", wind=False))))
            for on in (True, False)}
    # the front face's middle square glows cyan (the texture's), its border does not
    mid = (slice(68, 92), slice(68, 92))
    rim = (slice(22, 40), slice(40, 120))        # above the square, on the same face
    cyan = {on: img[mid][..., 1:3].mean() - img[mid][..., 0].mean() for on, img in imgs.items()}
    assert cyan[True] > cyan[False] + 0.3, cyan
    assert abs(imgs[True][rim][..., :3].mean() - imgs[False][rim][..., :3].mean()) < 0.05


def _two_part_glb(path):
    """A glowing box (emissive factor only, no emissive texture) beside a textured one that does not glow."""
    scene = trimesh.Scene()
    for dx, glow, tex in ((-1.0, [1.0, 0.5, 0.0], None), (1.0, None, (40, 200, 40))):
        box, uv = flat_box()
        kw = {"emissiveFactor": glow} if glow else {}
        if tex:
            kw["baseColorTexture"] = Image.new("RGB", (8, 8), tex)
        box.visual = trimesh.visual.TextureVisuals(uv=uv, material=trimesh.visual.material.PBRMaterial(**kw))
        scene.add_geometry(box, transform=trimesh.transformations.translation_matrix([dx, 0.0, 0.0]))
    scene.export(path)
    return path


def test_each_part_glows_with_its_own_emissive_colour_in_the_atlas_layout(tmp_path):
    from furscene.fur.maps import _sample
    mesh = load_mesh(_two_part_glb(tmp_path / "two.glb"))
    assert mesh.emissive is not None and mesh.emissive.shape == mesh.texture.shape
    glow = _sample(mesh.emissive / 255.0, mesh.color_uvs)      # sRGB, as stored
    base = _sample(mesh.texture / 255.0, mesh.color_uvs)
    left = mesh.positions[:, 0] < 0
    np.testing.assert_allclose(glow[left].mean(axis=0), [1.0, 0.735, 0.0], atol=0.01)   # sRGB of (1, 0.5, 0)
    assert glow[~left].max() < 0.01                       # the other part does not glow
    np.testing.assert_allclose(base[~left].mean(axis=0), np.array([40, 200, 40]) / 255.0, atol=0.01)


def test_info_and_render_say_the_glow_is_drawn_or_why_not(tmp_path, capsys):
    path = tmp_path / "glow.glb"
    emissive_box().export(path)
    assert main(["info", str(path)]) == 0
    assert "glow the fur takes: emissive 64x64, added to the lit fur" in capsys.readouterr().out
    args = ["render", str(path), "-o", str(tmp_path / "out.png"), "--size", "32x24", "--quiet", "--layers", "4"]
    assert main(args) == 0
    assert "emissive" not in capsys.readouterr().err       # drawn: nothing dropped
    assert main(args + ["--emissive", "off"]) == 0
    err = [line for line in capsys.readouterr().err.splitlines() if "emissive" in line]
    assert len(err) == 1 and "the glow is not drawn (--emissive off)" in err[0], err


def test_an_emissive_image_without_a_texture_to_share_uvs_with_is_refused():
    from furscene.geometry.meshdata import MeshData
    sphere = load_mesh("sphere")
    with pytest.raises(ValueError, match="emissive: needs a texture"):
        MeshData(sphere.positions, sphere.normals, sphere.tangents, sphere.uvs, sphere.faces,
                 emissive=np.zeros((4, 4, 3), np.uint8))
