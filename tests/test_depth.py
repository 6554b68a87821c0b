"""The strands' self-shadowing: an opacity-weighted deep shadow from the coat's coverage profile."""
from __future__ import annotations

import numpy as np
import pytest

from furscene.fur.depth import depth_atten, depth_profile
from furscene.fur.params import FurParams


def test_the_deep_shadow_darkens_the_undercoat_towards_the_roots():
    p = FurParams()
    prof = depth_profile(p)
    assert prof[0] == pytest.approx(1.0) and prof[-1] == pytest.approx(0.0) and np.all(np.diff(prof) <= 0.0)
    h = np.array([0.1, 0.25, 0.4, 0.6, 0.75, 0.9])
    deep = depth_atten(h, 1.0, p.shadow, prof)
    linear = 1.0 - p.shadow * (1.0 - h)
    # the guard hairs above the undercoat (h > 0.5) barely shadow each other; inside the dense undercoat the
    # light falls fast towards the roots: most of the darkening lies below its length (0.5)
    assert deep[3:].min() > 0.85 and linear[3] < 0.8 and deep[4:].min() > 0.95, (deep, linear)
    assert deep[0] < 0.5 and deep[1] < deep[2] < deep[3], deep
    lost = 1.0 - depth_atten(np.linspace(0.0, 1.0, 101), 1.0, p.shadow, prof)
    assert lost[:51].sum() > 0.85 * lost.sum(), lost
    # opacity-weighted: guard hairs alone spread the shadow over the whole coat, thicker ones shadow more
    guard = depth_profile(p.replace(undercoat_density=0.0))
    thick = depth_profile(p.replace(undercoat_density=0.0, strand_thickness=0.4, strand_taper=1.0))
    assert depth_atten(0.6, 1.0, p.shadow, guard) < depth_atten(0.6, 1.0, p.shadow, prof) - 0.1
    assert not np.allclose(guard, thick, atol=0.02)


def test_the_deep_shadow_is_bounded_and_deeper_under_a_grazing_light():
    p = FurParams()
    prof = depth_profile(p)
    h = np.linspace(0.0, 1.0, 41)
    for shadow in (0.0, 0.6, 1.0):
        for cos_l in (1.0, 0.5, 0.2, 0.0):
            a = depth_atten(h, cos_l, shadow, prof)
            assert np.all(np.isfinite(a)) and np.all(a >= 1.0 - shadow - 1e-12) and np.all(a <= 1.0 + 1e-12)
    # shadow keeps its meaning: the attenuation at the skin under a light along the normal
    assert depth_atten(0.0, 1.0, 0.6, prof) == pytest.approx(0.4)
    assert np.all(depth_atten(h, 0.3, 0.6, prof) <= depth_atten(h, 1.0, 0.6, prof) + 1e-12)
    assert (depth_atten(h, 0.3, 0.6, prof) < depth_atten(h, 1.0, 0.6, prof) - 0.05).any()


def _sphere_scene(params, extra_lights=0, size=160):
    import pyrender

    from furscene import load_mesh
    from furscene.render.scene import default_scene
    scene, fur = default_scene(load_mesh("sphere"), params, size, size)
    for k in range(extra_lights):   # black lights: they add nothing, but the lighting loop has more lights
        scene.add(pyrender.DirectionalLight(color=np.ones(3), intensity=0.0), name=f"black{k}")
    return scene, fur


def test_strands_lit_at_the_vertices_match_the_per_fragment_lighting(gl):
    from furscene.eval.metrics import flip_error
    from furscene.fur.constants import LIGHT_VERTEX_MAX_LIGHTS
    from furscene.render.variant import shader_defines
    p = FurParams(wind=False)
    kw = dict(skin=False, vertex_light=True)
    assert "FUR_LIGHT_VERTEX" in shader_defines(p, "uv", n_lights=1, **kw)
    assert "FUR_LIGHT_VERTEX" not in shader_defines(p, "uv", n_lights=LIGHT_VERTEX_MAX_LIGHTS + 1, **kw)
    assert "FUR_LIGHT_VERTEX" not in shader_defines(p, "uv", n_lights=1, fin=True, **kw)
    assert "FUR_LIGHT_VERTEX" not in shader_defines(p.replace(pattern="report"), "uv", n_lights=1, **kw)
    # (the march and the fins do not ask for it)
    assert "FUR_LIGHT_VERTEX" not in shader_defines(p, "uv", skin=False, n_lights=1)
    gl.resize(160, 160)
    vertex = gl.render_rgba(_sphere_scene(p)[0])
    fragment = gl.render_rgba(_sphere_scene(p, extra_lights=LIGHT_VERTEX_MAX_LIGHTS)[0])
    # the same fur (the same jitter, the same coverage), lit from the vertices or per fragment: only the
    # smooth terms' interpolation differs (measured at 160 x 160: FLIP 0.0098, mean |d| 0.0010)
    np.testing.assert_array_equal(vertex[..., 3], fragment[..., 3])
    flip, _ = flip_error(fragment[..., :3] * fragment[..., 3:], vertex[..., :3] * vertex[..., 3:])
    assert flip < 0.02, flip
    assert np.abs(vertex[..., :3] - fragment[..., :3]).mean() < 0.006


