"""The naive pyrender baseline (furscene.eval.baseline, method 'naive-pyrender').

- the scene is what the naive user builds: N blended nodes (or one node
  with N primitives), offset by k/N L, each texture the fur formula;
- its image is furry: the pattern follows the fur function, checked
  against the ray-traced shells of the same two layers;
- releasing pyrender's renderer leaves the session's GL context alive.
"""
from __future__ import annotations

import numpy as np
import pyrender
import pytest

from furscene.fur import furmath
from furscene.eval.baseline import (METHOD, NaiveRenderer, bake_layer_texture, build_naive_scene,
                               render_naive)
from furscene.eval.groundtruth import render_sphere_reference
from furscene.fur.params import FurParams, ParameterError
from furscene.geometry.primitives import uv_sphere
from furscene.render.scene import default_scene

W, H = 96, 72


def test_naive_scene_has_one_blended_node_per_layer():
    mesh = uv_sphere(1.0, 16, 8)
    N = 5
    params = FurParams(layers=N, length=0.2, frequency=20.0)
    scene = build_naive_scene(mesh, params, W, H, texture_size=32)
    nodes = sorted(scene.mesh_nodes, key=lambda n: n.name)
    assert [n.name for n in nodes] == [f"naive-layer{k}" for k in range(N)]
    assert scene.main_camera_node is not None and len(scene.light_nodes) == 1
    L = params.length * mesh.radius
    for k, node in enumerate(nodes):
        (prim,) = node.mesh.primitives
        assert prim.material.alphaMode == "BLEND"
        np.testing.assert_allclose(prim.positions, mesh.positions + k / N * L * mesh.normals, atol=1e-6)
        np.testing.assert_array_equal(scene.get_pose(node), np.eye(4))
        tex = prim.material.baseColorTexture.source
        assert tex.shape == (32, 32, 4) and tex.dtype == np.uint8
    # the skin's texture is opaque; the others follow the formula
    assert np.all(nodes[0].mesh.primitives[0].material.baseColorTexture.source[..., 3] == 255)
    one = build_naive_scene(mesh, params, W, H, texture_size=32, layout="primitives")
    (node,) = one.mesh_nodes
    assert len(node.mesh.primitives) == N
    np.testing.assert_allclose(node.mesh.primitives[-1].positions,
                               mesh.positions + (N - 1) / N * L * mesh.normals, atol=1e-6)


def test_baked_alpha_is_the_fur_formula():
    params = FurParams(frequency=30.0, softness=1.4)
    size, h = 64, 0.4
    tex = bake_layer_texture(params, h, size)
    # row 0 is the top of the image: t = 1 - (i + 0.5) / size
    i, j = 10, 41
    s, t = (j + 0.5) / size, 1.0 - (i + 0.5) / size
    x, _ = furmath.fur_value_uv(s, t, params.frequency)
    assert abs(tex[i, j, 3] / 255.0 - furmath.fur_alpha(x, h, params.softness)) <= 0.5 / 255.0
    alpha = tex[..., 3] / 255.0
    assert 0.05 < alpha.mean() < 0.95      # a pattern, not a fill
    assert np.all(tex[..., :3] == tex[0, 0, :3])   # one grey per layer


def test_naive_render_is_furry_and_leaves_other_contexts_alive(gl):
    mesh = uv_sphere(1.0, 64, 32)
    # two layers (skin and one shell at h = 1/2) and hairs several pixels wide
    params = FurParams(pattern="report", layers=2, frequency=40.0, length=0.08, noise=False, wind=False, tilt=0.0)
    scene = build_naive_scene(mesh, params, W, H, texture_size=256, layout="primitives")
    img = render_naive(scene, W, H)
    assert img.shape == (H, W, 4) and img.dtype == np.float32 and np.isfinite(img).all()
    assert 0.0 <= img.min() and img.max() <= 1.0
    covered = img[..., 3] > 0
    assert 0.2 * W * H < covered.sum() < 0.8 * W * H
    # the same two layers ray-traced: shell texels over the skin show as the
    # brighter tip grey, so the brightness over the bare skin's (which
    # divides the lighting out) follows the shell's fur function
    bare = render_naive(build_naive_scene(mesh, params.replace(layers=1), W, H, texture_size=256), W, H)
    ref_scene, node = default_scene(mesh, params, W, H)

    def ray_traced(p):
        node.params = p
        return render_sphere_reference(ref_scene, node, W, H, mode="report")

    ref, ref_bare = ray_traced(params), ray_traced(params.replace(layers=1))
    skin = (ref[..., 3] == 1.0) & (bare[..., :3].mean(axis=-1) > 0.1)
    assert skin.sum() > 0.2 * W * H

    def gain(img, base):
        return img[..., :3].mean(axis=-1)[skin] / np.maximum(base[..., :3].mean(axis=-1)[skin], 1e-6)

    naive = gain(img, bare)
    r = np.corrcoef(naive, gain(ref, ref_bare))[0, 1]
    # measured 0.67 (pyrender's PBR light, MSAA and mipmaps blur the edges);
    # the same check against a frequency of 47 instead of 40 gives 0.19
    assert r > 0.5, r
    # ... and not another frequency's (the check can fail)
    r_other = np.corrcoef(naive, gain(ray_traced(params.replace(frequency=47.0)), ref_bare))[0, 1]
    assert abs(r_other) < 0.5 * r, (r, r_other)
    # the session's renderer still works after pyrender's was released
    gl.resize(32, 24)
    out = gl.render_rgba(default_scene(uv_sphere(1.0, 16, 8), FurParams(layers=4), 32, 24)[0])
    assert np.isfinite(out).all() and out[..., 3].max() > 0.9


def test_naive_nodes_layout_renders(gl):
    mesh = uv_sphere(1.0, 16, 8)
    scene = build_naive_scene(mesh, FurParams(layers=4), 48, 36, texture_size=64)
    with NaiveRenderer(48, 36) as r:
        a = r.render(scene)
        b = r.render(scene)
    # undefined layer order, but one renderer draws the same scene the same way
    assert np.array_equal(a, b) and a[..., 3].max() > 0.0
    assert repr(r).startswith("NaiveRenderer(48x36") and METHOD == "naive-pyrender"
    r.delete()  # idempotent
    with pytest.raises(RuntimeError, match="deleted"):
        r.render(scene)


def test_naive_rejects_bad_input():
    mesh = uv_sphere(1.0, 8, 4)
    with pytest.raises(ParameterError, match="layout must be"):
        build_naive_scene(mesh, FurParams(layers=2), 8, 8, texture_size=8, layout="sorted")
    with pytest.raises(ParameterError, match="texture_size must be"):
        build_naive_scene(mesh, FurParams(layers=2), 8, 8, texture_size=0)
    with pytest.raises(ParameterError, match="mesh must be"):
        build_naive_scene("sphere", FurParams(), 8, 8)
    with pytest.raises(ParameterError, match="width must be"):
        NaiveRenderer(0, 8)
    assert isinstance(build_naive_scene(mesh, FurParams(layers=2), 8, 8, texture_size=8), pyrender.Scene)
