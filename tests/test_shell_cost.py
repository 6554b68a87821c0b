"""The shells skip work that changes nothing: the undercoat above its reach."""
from __future__ import annotations

import numpy as np

from furscene import load_mesh
from furscene.fur.params import FurParams
from furscene.render.scene import default_scene


def _sphere_scene(params, size=160):
    scene, fur = default_scene(load_mesh("sphere"), params, size, size)
    return scene, fur


def test_the_layers_above_the_undercoat_draw_without_it_and_the_same_image(gl, monkeypatch):
    from furscene.render import passes
    p = FurParams(wind=False)
    assert passes.undercoat_layers(p, 30) == 17 and passes.undercoat_layers(p.replace(undercoat_density=0.0), 30) == 30
    assert passes.undercoat_layers(p, 8) == 8        # too few layers above its reach: one program
    gl.resize(160, 160)
    scene, _ = _sphere_scene(p)
    split = gl.render_rgba(scene)
    calls = gl.stats.last_frame_draw_calls
    monkeypatch.setattr(passes, "undercoat_layers", lambda params, n: n)
    whole = gl.render_rgba(scene)
    assert gl.stats.last_frame_draw_calls == calls - 1     # one program for every shell
    np.testing.assert_array_equal(split, whole)
