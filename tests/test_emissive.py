"""The asset's emissive colour glows through its fur (unless asked not to), and is said to."""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
import trimesh
from PIL import Image

from asset_builders import emissive_box, flat_box
from furscene import load_mesh
from furscene.app.cli import main
from furscene.fur.params import FurParams
from furscene.geometry.meshdata import MeshData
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


def _square_glow(gl, path, **kw):
    """Cyan of the front face's middle square (where the emissive texture glows) and of its border."""
    from test_fidelity import _scene

    from furscene.render.scene import add_fur
    mesh = path if isinstance(path, MeshData) else load_mesh(path)
    gl.resize(160, 160)
    img = gl.render_rgba(_scene(lambda s: add_fur(s, mesh, FurParams(wind=False, **kw))))
    mid, rim = img[68:92, 68:92], img[22:40, 40:120]
    return [float(a[..., 1:3].mean() - a[..., 0].mean()) for a in (mid, rim)]


def test_an_emissive_texture_on_the_second_uv_set_glows_where_that_set_puts_it(gl, tmp_path):
    from asset_builders import emissive_box_glb
    path = emissive_box_glb(tmp_path / "uv1.glb", uv_set=1)   # TEXCOORD_0 would read the texture's black corner
    mid, rim = _square_glow(gl, path)
    off, _ = _square_glow(gl, path, emissive="off")
    assert mid > off + 0.3, (mid, off)       # the square glows cyan
    assert rim < off + 0.05, (rim, off)      # its border does not


def test_the_emissive_strength_multiplies_the_glow_past_one(gl, tmp_path):
    from asset_builders import emissive_box_glb
    from furscene.fur.maps import _sample
    quarter = load_mesh(emissive_box_glb(tmp_path / "q.glb", strength=4.0, factor=(0.25, 0.25, 0.25)))
    one = load_mesh(emissive_box_glb(tmp_path / "one.glb"))
    np.testing.assert_allclose(_sample(quarter.emissive / 255.0, quarter.color_uvs),
                               _sample(one.emissive / 255.0, one.color_uvs), atol=1 / 255)
    assert quarter.emissive_scale == 1.0
    bright = load_mesh(emissive_box_glb(tmp_path / "b.glb", strength=4.0, factor=(0.5, 0.5, 0.5)))
    assert bright.emissive_scale == 2.0      # the image holds glow / 2, the shader multiplies it back
    mids = {name: _square_glow(gl, tmp_path / name)[0] for name in ("q.glb", "one.glb")}
    assert abs(mids["q.glb"] - mids["one.glb"]) < 0.02, mids
    # the shader multiplies the image by its scale: half the glow, scaled by 2, glows as the whole
    half = load_mesh(emissive_box_glb(tmp_path / "half.glb", factor=(0.5, 0.5, 0.5)))
    doubled = _square_glow(gl, replace(half, emissive_scale=2.0))[0]
    assert abs(doubled - mids["one.glb"]) < 0.02 and doubled > _square_glow(gl, half)[0] + 0.1, doubled


def test_an_emissive_texture_on_another_uv_set_than_the_base_colour_is_said_not_drawn(tmp_path, capsys):
    from asset_builders import emissive_box_glb
    path = emissive_box_glb(tmp_path / "two_sets.glb", base_texture=True)
    assert load_mesh(path).emissive is None
    assert main(["info", str(path)]) == 0
    out = capsys.readouterr().out
    assert "emissive texture (TEXCOORD_1) times factor (1, 1, 1)" in out
    assert "base colour texture TEXCOORD_0" in out and "the glow is not drawn" in out
    assert main(["render", str(path), "-o", str(tmp_path / "out.png"), "--size", "32x24", "--quiet",
                 "--layers", "4"]) == 0
    err = [line for line in capsys.readouterr().err.splitlines() if "emissive" in line]
    assert len(err) == 1 and "TEXCOORD_1" in err[0] and "not drawn" in err[0], err
    strong = emissive_box_glb(tmp_path / "strong.glb", strength=4.0)
    assert main(["info", str(strong)]) == 0
    out = capsys.readouterr().out
    assert "times strength 4" in out and "emissive 64x64 times 4, added to the lit fur" in out


def test_an_obj_materials_ke_glows(gl, tmp_path):
    from furscene.fur.maps import _sample
    box, uv = flat_box(subdiv=2)
    lines = ["mtllib box.mtl", "usemtl glow"]
    lines += [f"v {x:.6f} {y:.6f} {z:.6f}" for x, y, z in box.vertices]
    lines += [f"vt {u:.6f} {v:.6f}" for u, v in uv]
    lines += [f"f {a + 1}/{a + 1} {b + 1}/{b + 1} {c + 1}/{c + 1}" for a, b, c in box.faces]
    (tmp_path / "box.obj").write_text("\n".join(lines) + "\n")
    (tmp_path / "box.mtl").write_text("newmtl glow\nKd 0.1 0.1 0.3\nKe 0 0.8 0.8\n")
    mesh = load_mesh(tmp_path / "box.obj")
    assert mesh.emissive is not None
    glow = _sample(mesh.emissive / 255.0, mesh.color_uvs)      # sRGB, as stored: Ke is display-encoded
    np.testing.assert_allclose(glow.mean(axis=0), [0.0, 0.8, 0.8], atol=0.01)
    (tmp_path / "box.mtl").write_text("newmtl glow\nKd 0.1 0.1 0.3\n")
    assert load_mesh(tmp_path / "box.obj").emissive is None   # no Ke: no glow
    # an emissive map is not read: Ke alone would light the whole part, so the glow is left out, said
    (tmp_path / "box.mtl").write_text("newmtl glow\nKd 0.1 0.1 0.3\nKe 0 0.8 0.8\nmap_Ke glow.png\n")
    with pytest.warns(UserWarning, match="map_Ke"):
        assert load_mesh(tmp_path / "box.obj").emissive is None


@pytest.mark.parametrize("scale", [0.0, -1.0, float("nan"), float("inf"), "x"])
def test_a_bad_emissive_scale_is_refused_in_one_line(scale):
    sphere = load_mesh("sphere")
    with pytest.raises(ValueError, match="^emissive_scale: ") as exc:
        MeshData(sphere.positions, sphere.normals, sphere.tangents, sphere.uvs, sphere.faces, emissive_scale=scale)
    assert "\n" not in str(exc.value)
