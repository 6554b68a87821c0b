"""Fur true to the asset: its mean colour is the plain render's, whatever the tint and the shadowing."""
from __future__ import annotations

import colorsys

import numpy as np
import pytest

from asset_builders import duck_like, factor_box, vertex_colored_box
from furscene import load_mesh
from furscene.fur.params import FurParams


def _scene(add, eye=(0.0, 0.0, 3.2)):
    import pyrender

    from furscene.render.scene import look_at
    scene = pyrender.Scene(bg_color=(0.0, 0.0, 0.0, 0.0), ambient_light=(0.0, 0.0, 0.0))
    add(scene)
    eye = np.asarray(eye, float)
    scene.add(pyrender.PerspectiveCamera(yfov=np.radians(30.0), aspectRatio=1.0), pose=look_at(eye, np.zeros(3)))
    scene.add(pyrender.DirectionalLight(color=np.ones(3), intensity=3.0),
              pose=look_at(eye + (1.0, 1.5, 0.0), np.zeros(3)))
    return scene


def _mean_rgb(img):
    """Mean displayed RGB over the object's pixels (alpha over one half)."""
    return img[img[..., 3] > 0.5, :3].mean(axis=0)


def _luminance(rgb):
    return float(np.dot(rgb, (0.2126, 0.7152, 0.0722)))


def _hue_deg(rgb):
    return 360.0 * colorsys.rgb_to_hsv(*np.clip(rgb, 0.0, 1.0))[0]


def _hue_gap(a, b):
    d = abs(_hue_deg(a) - _hue_deg(b)) % 360.0
    return min(d, 360.0 - d)


def plain_and_furry(gl, tm, params, path, size=160):
    """Mean displayed colour of pyrender's plain render of trimesh `tm` saved as the GLB `path` and of
    its fur, under the same lights."""
    import pyrender
    import trimesh

    from furscene.render.scene import add_fur
    tm.export(path)
    parts = list(trimesh.load(path, process=False).geometry.values())
    gl.resize(size, size)
    plain = _mean_rgb(gl.render_rgba(_scene(lambda s: s.add(pyrender.Mesh.from_trimesh(parts)))))
    mesh = load_mesh(path)
    furry = _mean_rgb(gl.render_rgba(_scene(lambda s: add_fur(s, mesh, params))))
    return plain, furry


ASSETS = {"textured duck": duck_like, "vertex-coloured box": vertex_colored_box, "factor-only": factor_box}


@pytest.mark.parametrize("name", list(ASSETS))
@pytest.mark.parametrize("params", [{}, {"base_color": (1.0, 1.0, 1.0), "tip_color": (1.0, 1.0, 1.0)},
                                    {"shadow": 0.0}, {"shadow": 0.85}],
                         ids=["defaults", "white tints", "no shadow", "deep shadow"])
def test_fur_keeps_the_assets_mean_colour(gl, tmp_path, name, params):
    plain, furry = plain_and_furry(gl, ASSETS[name](), FurParams(**params), tmp_path / "asset.glb")
    ratio = _luminance(furry) / _luminance(plain)
    # measured before the tint's gain: 0.58 for the duck with the defaults, 0.77 with white tints.
    # (at shadow 1 the skin is black and the gain needs tips brighter than the display's 1: the
    # vertex-coloured green box then reaches 0.75, a limit of clamping, not of the gain)
    assert 0.85 <= ratio <= 1.15, (plain, furry, ratio)
    if np.ptp(plain) > 0.1:   # a colour with a hue: kept
        assert _hue_gap(plain, furry) <= 10.0, (plain, furry, _hue_gap(plain, furry))


def test_a_root_tint_darker_than_the_tip_keeps_the_mean_and_shows_from_root_to_tip():
    from furscene.fur.tint import tint_colors
    from furscene.fur.visible import LUMINANCE, color_gain
    p = FurParams()
    root, tip = tint_colors(p)
    # the params' own root-to-tip ratio is kept, ...
    np.testing.assert_allclose(root / tip, np.asarray(p.base_color) / np.asarray(p.tip_color))
    # ... and after the gain there is nothing left to restore
    assert color_gain(p, root, tip, p.layers) == pytest.approx(1.0)
    assert float(tip @ LUMINANCE) > 1.0     # the tips brighter than the asset, the roots darker
    assert float(root @ LUMINANCE) < float(tip @ LUMINANCE)


def _yellow_share(img):
    """Share of the lit object pixels whose hue is yellow or olive (25 to 100 degrees)."""
    c = np.clip(img[img[..., 3] > 0.5, :3], 0.0, 1.0)
    c = c[c.max(axis=1) > 0.08]
    hue = np.array([360.0 * colorsys.rgb_to_hsv(*x)[0] for x in c])
    return float(((hue > 25.0) & (hue < 100.0)).mean())


@pytest.mark.parametrize("params", [{"shading": "blinn-phong", "wind": False}, {}], ids=["blinn-phong", "defaults"])
def test_a_small_parts_chart_shows_no_specks_of_its_atlas_neighbours(gl, tmp_path, params):
    from asset_builders import bottle_like
    from furscene.render.scene import add_fur
    path = tmp_path / "cap.glb"
    bottle_like(cap_only=True).export(path)
    mesh = load_mesh(path)
    gl.resize(200, 200)
    share = [_yellow_share(gl.render_rgba(_scene(lambda s: add_fur(s, mesh, FurParams(**params)), eye)))
             for eye in ((0.0, 0.3, 1.2), (0.8, 0.8, 0.6), (0.0, 1.2, 0.2))]
    # the maroon cap's fur is maroon: measured up to 1.6e-3 of its pixels yellow before its mip level followed the
    # footprint's minor axis (edge-on shells read the atlas where the cap had blended with the label), 3e-4 after
    assert max(share) < 5e-4, share


def _lit_sphere(gl, params, light_from, size=160):
    """Displayed RGBA of the furry built-in sphere seen from +z, lit by one directional light from light_from."""
    import pyrender

    from furscene.render.scene import add_fur, look_at
    scene = pyrender.Scene(bg_color=(0.0, 0.0, 0.0, 0.0), ambient_light=(0.0, 0.0, 0.0))
    add_fur(scene, load_mesh("sphere"), params)
    eye = np.array([0.0, 0.0, 6.0])
    scene.add(pyrender.PerspectiveCamera(yfov=np.radians(30.0), aspectRatio=1.0), pose=look_at(eye, np.zeros(3)))
    scene.add(pyrender.DirectionalLight(color=np.ones(3), intensity=3.0),
              pose=look_at(np.asarray(light_from, float), np.zeros(3)))
    gl.resize(size, size)
    return gl.render_rgba(scene)


def _rim_band(img, px=4):
    """The object's pixels within px pixels of its silhouette (alpha over one half)."""
    from scipy.ndimage import binary_erosion
    inside = img[..., 3] > 0.5
    return inside & ~binary_erosion(inside, iterations=px)


def test_soft_rim_brightens_a_back_lit_rim_and_keeps_the_front_lit_mean(gl):
    on, off = FurParams(wind=False), FurParams(wind=False, rim=0.0)
    assert on.rim > 0.0   # the default has the rim
    # a light behind the sphere and above it: the fringe along the top of the silhouette is lit through
    back = {p.rim: _lit_sphere(gl, p, (0.0, 2.0, -2.5)) for p in (on, off)}
    band = _rim_band(back[0.0]) & _rim_band(back[on.rim])
    band[band.shape[0] // 2:] = False       # the upper half of the silhouette, the side the light comes over
    rim_on, rim_off = (_luminance(back[k][band, :3].mean(axis=0)) for k in (on.rim, 0.0))
    # measured (docs/look.md "Soft rim"): the band's displayed luminance rises by about 10 %
    assert rim_on > 1.05 * rim_off, (rim_on, rim_off)
    # under a front light the rim only moves energy: the whole object's mean stays (the gain is the same)
    front = {p.rim: _lit_sphere(gl, p, (1.0, 1.5, 3.2)) for p in (on, off)}
    mean_on, mean_off = (_luminance(_mean_rgb(front[k])) for k in (on.rim, 0.0))
    assert 0.95 <= mean_on / mean_off <= 1.0 + 1e-3, (mean_on, mean_off)
