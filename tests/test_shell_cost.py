"""The shells skip work that changes nothing: fragments that cover nothing, the undercoat above its reach."""
from __future__ import annotations

import numpy as np

from furscene import load_mesh
from furscene.fur.params import FurParams
from furscene.render.scene import default_scene

from diagnostics import layer_only


def _sphere_scene(params, size=160):
    scene, fur = default_scene(load_mesh("sphere"), params, size, size)
    return scene, fur


def _samples_drawn(gl, scene, layer: int):
    """The whole frame, the layer's image and the samples it wrote (GL_SAMPLES_PASSED: a discarded fragment
    writes none)."""
    from OpenGL import GL

    full = gl.render_rgba(scene)                 # programs compiled, state settled
    gl.activate()
    query = int(np.ravel(GL.glGenQueries(1))[0])
    try:
        with layer_only(gl, layer):
            GL.glBeginQuery(GL.GL_SAMPLES_PASSED, query)
            img = gl.render_rgba(scene)
            gl.activate()
            GL.glEndQuery(GL.GL_SAMPLES_PASSED)
        return full, img, int(GL.glGetQueryObjectuiv(query, GL.GL_QUERY_RESULT))
    finally:
        GL.glDeleteQueries(1, [query])


def test_shell_fragments_that_cover_nothing_are_not_drawn(gl):
    gl.resize(160, 160)
    scene, _ = _sphere_scene(FurParams(wind=False))
    full, img, drawn = _samples_drawn(gl, scene, 25)   # a layer of sparse guard hairs: mostly gaps
    covered = int((img[..., 3] > 0.0).sum())
    disc = int((full[..., 3] > 0.0).sum())
    # the fragments drawn are the covered pixels (front faces only: one fragment a pixel), not the
    # whole shell: with every fragment drawn, the layer's samples would be about the sphere's disc
    assert covered > 50 and drawn == covered, (drawn, covered, disc)
    assert drawn < 0.7 * disc, (drawn, disc)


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
