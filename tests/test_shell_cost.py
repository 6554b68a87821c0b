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


def test_the_shell_vertices_take_no_sine_or_cosine_beyond_the_bends_two():
    # llvmpipe evaluates each sine and cosine by a polynomial, on the thread that submits the draws: the
    # strand's direction (the vertex lighting) and the jittered heights' half-slab angle take theirs from
    # the two sines bend_offsets takes (theta h and its half angle), so the stage itself calls only those two
    import re

    from furscene.render.glsl import shader_dir
    source = (shader_dir() / "fur_shell.vert").read_text()
    code = "\n".join(line.split("//", 1)[0] for line in source.splitlines())
    calls = re.findall(r"\b(sin|cos|tan|asin|acos|atan)\s*\(([^()]*)\)", code)
    assert sorted(arg.replace(" ", "") for _, arg in calls) == ["0.5*bend.w*h", "bend.w*h"], calls


def _vertex_invocations(gl, scene) -> int:
    """The vertex stage's invocations of one frame of ``scene`` (GL_ARB_pipeline_statistics_query)."""
    import ctypes

    from OpenGL import GL
    GL_VERTEX_SHADER_INVOCATIONS = 0x82F0
    gl.render_rgba(scene)      # the programs built, the meshes uploaded
    query = GL.glGenQueries(1)
    query = int(query[0]) if hasattr(query, "__len__") else int(query)
    try:
        GL.glBeginQuery(GL_VERTEX_SHADER_INVOCATIONS, query)
        gl.render_rgba(scene)
        gl.activate()
        GL.glEndQuery(GL_VERTEX_SHADER_INVOCATIONS)
        out = GL.GLuint(0)
        GL.glGetQueryObjectuiv(query, GL.GL_QUERY_RESULT, ctypes.byref(out))
        return int(out.value)
    finally:
        GL.glDeleteQueries(1, [query])


def test_the_shells_draw_their_triangles_in_compact_runs_so_each_vertex_is_shaded_about_once(gl, monkeypatch):
    # llvmpipe shades a draw's vertices in short runs of triangles, each with an empty cache: the sphere in
    # its own ring-by-ring order shaded 2.3x its vertices a frame, in the Morton order of the triangles'
    # centroids 1.3x (measured 146,070 -> 85,530 at 30 layers); the image is the same on a convex mesh
    from furscene.geometry import faceorder
    from furscene.render import resources
    p = FurParams(wind=False)
    gl.resize(160, 160)
    scene, fur = _sphere_scene(p)
    shaded = _vertex_invocations(gl, scene)
    image = gl.render_rgba(scene)
    per_layer = shaded / (fur.n_layers * fur.mesh_data.n_vertices)
    monkeypatch.setattr(resources, "locality_order", lambda positions, faces: np.arange(len(faces)))
    gl.activate()
    gl.resources.meshes.clear()          # uploaded again, in the mesh's own order
    own = _vertex_invocations(gl, scene)
    assert per_layer < 1.5 and shaded < 0.7 * own, (shaded, own)
    np.testing.assert_array_equal(image, gl.render_rgba(scene))
    gl.activate()
    gl.resources.meshes.clear()          # the next test's uploads in the renderer's order again


def test_the_locality_order_is_a_stable_permutation_of_the_faces():
    from furscene import load_mesh
    from furscene.geometry.faceorder import locality_order
    mesh = load_mesh("sphere")
    order = locality_order(mesh.positions, mesh.faces)
    assert sorted(order.tolist()) == list(range(len(mesh.faces)))
    np.testing.assert_array_equal(order, locality_order(mesh.positions, mesh.faces))
    assert locality_order(mesh.positions, mesh.faces[:0]).size == 0
    # a flat mesh (one axis without extent) and a single triangle are ordered too
    flat = mesh.positions * np.array([1.0, 1.0, 0.0])
    assert sorted(locality_order(flat, mesh.faces).tolist()) == list(range(len(mesh.faces)))
    assert locality_order(mesh.positions, mesh.faces[:1]).tolist() == [0]
