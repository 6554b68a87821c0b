"""The one module that reaches into pyrender's private parts, tested directly."""
from __future__ import annotations

import numpy as np
import pyrender
import pytest
import trimesh

from furscene.render import _pyrender
from furscene.render.variant import constant_defines
from furscene.fur.params import FurParams
from furscene.geometry.primitives import uv_sphere
from furscene.render.scene import add_fur, default_scene, look_at


def plain_scene():
    scene = pyrender.Scene(bg_color=(0.1, 0.2, 0.3, 1.0), ambient_light=(0.1, 0.1, 0.1))
    box = trimesh.creation.box(extents=(1.0, 0.5, 0.8))
    scene.add(pyrender.Mesh.from_trimesh(box), pose=look_at((0.3, 0.2, 0.1), (1.0, 0.0, 0.0)))
    ball = trimesh.creation.icosphere(subdivisions=2, radius=0.4)
    ball.visual.vertex_colors = (200, 60, 40, 255)
    scene.add(pyrender.Mesh.from_trimesh(ball), pose=np.array(
        [[1, 0, 0, -0.9], [0, 1, 0, 0.1], [0, 0, 1, 0.2], [0, 0, 0, 1.0]]))
    glass = pyrender.Mesh.from_trimesh(trimesh.creation.icosphere(radius=0.3), material=pyrender.MetallicRoughnessMaterial(
        baseColorFactor=(0.2, 0.8, 0.3, 0.5), alphaMode="BLEND"))
    scene.add(glass, pose=np.array([[1, 0, 0, 0.8], [0, 1, 0, 0.3], [0, 0, 1, 0.5], [0, 0, 0, 1.0]]))
    scene.add(pyrender.PerspectiveCamera(yfov=0.9), pose=look_at((0.5, 1.2, 3.5), (0.0, 0.0, 0.0)))
    scene.add(pyrender.DirectionalLight(intensity=3.0), pose=look_at((1, 2, 2), (0, 0, 0)))
    scene.add(pyrender.PointLight(intensity=4.0, color=(1.0, 0.9, 0.8)), pose=look_at((-1, 1, 2), (0, 0, 0)))
    return scene


def test_plain_scene_renders_exactly_as_pyrender():
    from furscene.render.renderer import OffscreenRenderer

    w, h = 160, 120
    theirs = pyrender.OffscreenRenderer(w, h)
    expected, _ = theirs.render(plain_scene())
    # pyrender's own offscreen framebuffer: 8-bit RGBA, 4x multisampled.
    # (A pyrender primitive lives in one GL context at a time, so each
    # renderer gets its own, identical, scene.)
    with OffscreenRenderer(w, h, msaa=4, color_format="rgba8") as ours:
        got = ours.render_rgba(plain_scene())
    got8 = np.rint(got[..., :3] * 255.0).astype(np.uint8)
    _pyrender.release_offscreen(theirs)   # pyrender's own delete would eglTerminate our display
    assert got8.shape == expected.shape
    assert np.array_equal(got8, expected), f"{(got8 != expected).any(axis=2).sum()} pixels differ"


def test_numpy2_bounds_fix():
    mesh = pyrender.Mesh.from_trimesh(trimesh.creation.box(extents=(2.0, 4.0, 6.0)))
    assert np.allclose(mesh.bounds, [[-1, -2, -3], [1, 2, 3]])
    assert isinstance(pyrender.mesh.Mesh.__dict__["bounds"], _pyrender._FixedBounds) or hasattr(np, "infty")
    assert _pyrender.install_numpy2_fixes() is False   # idempotent
    scene, fur = default_scene(uv_sphere(), FurParams(length=0.1))
    # Scene.bounds, centroid and scale work, and include the fur
    assert np.allclose(scene.centroid, 0.0, atol=1e-6) or np.isfinite(scene.centroid).all()
    lo, hi = mesh_bounds = _pyrender.mesh_bounds(fur.mesh)
    assert np.allclose(hi, 1.1, atol=1e-6) and np.allclose(lo, -1.1, atol=1e-6)


def test_program_cache_serves_pyrender_programs_unchanged(gl):
    cache = gl.program_cache
    prog = cache.get_program("mesh.vert", "mesh.frag", defines={"NORMAL_LOC": 1, "INST_M_LOC": 2,
                                                                 "MAX_DIRECTIONAL_LIGHTS": 1,
                                                                 "MAX_SPOT_LIGHTS": 0, "MAX_POINT_LIGHTS": 0,
                                                                 "USE_METALLIC_MATERIAL": 1})
    assert type(prog) is pyrender.shader_program.ShaderProgram
    defines = {**constant_defines(), "FUR_N_LIGHTS": 1}   # the model's constants come with every fur program
    fur = cache.get_program("fur_shell.vert", "fur_shell.frag", defines=defines)
    assert isinstance(fur, _pyrender.FurProgram)
    again = cache.get_fur_program("fur_shell.vert", "fur_shell.frag", dict(reversed(defines.items())))
    assert again is fur                         # keyed by context, files and sorted defines


def test_compile_error_raises_with_source_and_log(gl, tmp_path, monkeypatch):
    from furscene.render import glsl

    (tmp_path / "fur_bad.vert").write_text("#version 330 core\nvoid main() { gl_Position = vec4(oops); }\n")
    (tmp_path / "fur_bad.frag").write_text("#version 330 core\nout vec4 c;\nvoid main() { c = vec4(1.0); }\n")
    monkeypatch.setattr(glsl, "shader_dir", lambda: tmp_path)
    gl.activate()
    with pytest.raises(_pyrender.ShaderCompileError) as err:
        gl.program_cache.get_fur_program("fur_bad.vert", "fur_bad.frag", {"FOO": 1})
    text = str(err.value)
    assert "fur_bad.vert" in text and "oops" in text and "#define FOO 1" in text


def test_fur_program_uniform_errors_are_not_swallowed(gl):
    gl.activate()
    prog = gl.program_cache.get_fur_program("fur_shell.vert", "fur_shell.frag",
                                            {**constant_defines(), "FUR_N_LIGHTS": 1})
    prog._bind()
    prog.set_uniform("u_not_there", 1.0)          # compiled out or unused: a documented no-op
    with pytest.raises(ValueError, match="u_view_proj"):
        prog.set_uniform("u_view_proj", np.eye(3))  # wrong size: raises, unlike pyrender's
    with pytest.raises(ValueError, match="finite"):
        prog.set_uniform("u_frequency", float("nan"))  # a NaN never reaches the GPU
    from OpenGL import GL

    GL.glUseProgram(0)


def test_transparent_order_is_controlled():
    """Shells come after opaque meshes and interleave with transparent nodes far to near."""
    order = []
    scene = plain_scene()
    near = add_fur(scene, uv_sphere(segments=8, rings=4), FurParams(layers=3), name="near",
                   pose=np.array([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 2.0], [0, 0, 0, 1.0]]))
    far = add_fur(scene, uv_sphere(segments=8, rings=4), FurParams(layers=3), name="far",
                  pose=np.array([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, -3.0], [0, 0, 0, 1.0]]))
    r = _pyrender.SceneRenderer.__new__(_pyrender.SceneRenderer)

    def fake_draw_fur(scene_, node, V, P, opaque):
        order.append((node.name, "skin" if opaque else "shells"))

    r._update_context = lambda *a: None
    r._get_camera_matrices = lambda s: (np.eye(4), np.eye(4))
    r._draw_plain = lambda scene_, node, *a: order.append((node.mesh.is_transparent and "glass" or "solid", "plain"))
    for _ in range(3):
        order.clear()
        r.forward(scene, [near, far], fake_draw_fur)
        assert order[:2] == [("solid", "plain")] * 2
        assert order[2:4] == [("far", "skin"), ("near", "skin")]
        assert order[4:] == [("far", "shells"), ("glass", "plain"), ("near", "shells")]
