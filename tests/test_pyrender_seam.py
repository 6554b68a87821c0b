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
    from furscene.render.offscreen import OffscreenRenderer

    w, h = 160, 120
    theirs = pyrender.OffscreenRenderer(w, h)
    expected, _ = theirs.render(plain_scene())
    # pyrender's own offscreen framebuffer: 8-bit RGBA, 4x multisampled.
    # (A pyrender primitive lives in one GL context at a time, so each
    # renderer gets its own, identical, scene.)
    with OffscreenRenderer(w, h, msaa=4, color_format="rgba8") as ours:
        got = ours.render_rgba(plain_scene())
    got8 = np.rint(got[..., :3] * 255.0).astype(np.uint8)
    _pyrender.release_offscreen(theirs)   # (its own delete() is tested beside ours below)
    assert got8.shape == expected.shape
    assert np.array_equal(got8, expected), f"{(got8 != expected).any(axis=2).sum()} pixels differ"


def test_numpy2_bounds_fix():
    mesh = pyrender.Mesh.from_trimesh(trimesh.creation.box(extents=(2.0, 4.0, 6.0)))
    assert np.allclose(mesh.bounds, [[-1, -2, -3], [1, 2, 3]])
    assert isinstance(pyrender.mesh.Mesh.__dict__["bounds"], _pyrender._FixedBounds) or hasattr(np, "infty")
    assert _pyrender.install_numpy2_fixes() is False   # idempotent
    scene, fur = default_scene(uv_sphere(), FurParams(length=0.1))
    # Scene.bounds, centroid and scale work, and include the fur
    assert np.allclose(scene.centroid, 0.0, atol=1e-6), scene.centroid   # the sphere's centre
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
    prog.bind()
    prog.set_uniform("u_not_there", 1.0)          # compiled out or unused: a documented no-op
    with pytest.raises(ValueError, match="u_view_proj"):
        prog.set_uniform("u_view_proj", np.eye(3))  # wrong size: raises, unlike pyrender's
    with pytest.raises(ValueError, match="finite"):
        prog.set_uniform("u_frequency", float("nan"))  # a NaN never reaches the GPU
    from OpenGL import GL

    GL.glUseProgram(0)


def test_fur_program_skips_values_it_holds_and_forgets_them_when_relinked(gl):
    from OpenGL import GL

    gl.activate()
    prog = gl.program_cache.get_fur_program("fur_shell.vert", "fur_shell.frag",
                                            {**constant_defines(), "FUR_N_LIGHTS": 1})
    prog.bind()
    loc = GL.glGetUniformLocation(prog._program_id, "u_frequency")

    def held():
        out = np.zeros(1, np.float32)
        GL.glGetUniformfv(prog._program_id, loc, out)
        return float(out[0])

    for v in (300.0, 120.0, 300.0, 300.0):
        prog.set_uniform("u_frequency", v)
        assert held() == v
    with pytest.raises(ValueError, match="finite"):
        prog.set_uniform("u_frequency", float("nan"))    # a new value is still checked
    # a program linked again starts from zeros: what it held before must be sent again
    prog._remove_from_context()
    prog._add_to_context()
    prog.bind()
    loc = GL.glGetUniformLocation(prog._program_id, "u_frequency")
    prog.set_uniform("u_frequency", 300.0)
    assert held() == 300.0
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
        assert order[2:4] == [("near", "skin"), ("far", "skin")]     # opaque: near to far (early depth)
        assert order[4:] == [("far", "shells"), ("glass", "plain"), ("near", "shells")]


# ------------------------------------------------------------ private reach
def test_every_private_attribute_the_seam_uses_exists():
    """A pyrender release that renames a private the seam touches fails here, by name."""
    import importlib

    from pyrender.platforms.egl import EGLPlatform

    missing = []
    for owner, names in _pyrender.PRIVATE_ATTRIBUTES.items():
        module, _, cls = owner.rpartition(".")
        try:
            target = getattr(importlib.import_module(module), cls)
        except (ImportError, AttributeError):
            target = importlib.import_module(owner)
        missing += [f"{owner}.{n}" for n in names if not hasattr(target, n)]
    instances = {
        "ShaderProgram": pyrender.shader_program.ShaderProgram(None, None),
        "ShaderProgramCache": pyrender.shader_program.ShaderProgramCache(),
        "Renderer": pyrender.Renderer(8, 8),
        "Mesh": pyrender.Mesh.from_trimesh(trimesh.creation.box()),
        "OffscreenRenderer": pyrender.OffscreenRenderer.__new__(pyrender.OffscreenRenderer),
        "EGLPlatform": EGLPlatform(8, 8),
        "Scene": pyrender.Scene(),
        "Node": pyrender.Node(),
    }
    # OffscreenRenderer's constructor makes a context; its attributes are read from __init__'s code
    init_names = pyrender.OffscreenRenderer.__init__.__code__.co_names
    for cls, names in _pyrender.PRIVATE_INSTANCE_ATTRIBUTES.items():
        obj = instances[cls]
        for n in names:
            ok = n in init_names if cls == "OffscreenRenderer" else hasattr(obj, n)
            if not ok:
                missing.append(f"{cls}().{n}")
    assert not missing, f"pyrender no longer has: {', '.join(missing)}"


def _gl_names(kind: str):
    """(create, is_name) for probing which GL names of ``kind`` are live."""
    from OpenGL import GL

    if kind == "shader":
        return (lambda: GL.glCreateShader(GL.GL_VERTEX_SHADER)), GL.glIsShader, GL.glDeleteShader
    if kind == "program":
        return GL.glCreateProgram, GL.glIsProgram, GL.glDeleteProgram
    return (lambda: GL.glGenVertexArrays(1)), GL.glIsVertexArray, (lambda v: GL.glDeleteVertexArrays(1, [v]))


def _live_between(kind, action):
    """GL names of ``kind`` made by ``action`` that are still live afterwards."""
    create, is_name, delete = _gl_names(kind)
    first = create()
    delete(first)
    action()
    last = create()
    delete(last)
    return [n for n in range(int(first), int(last)) if is_name(n)]


@pytest.mark.parametrize("failure", ["compile", "link"])
def test_failed_build_leaks_no_shader_program_or_vao(gl, tmp_path, monkeypatch, failure):
    from furscene.render import glsl

    (tmp_path / "fur_ok.vert").write_text("#version 330 core\nvoid main() { gl_Position = vec4(0.0); }\n")
    frag = ("#version 330 core\nout vec4 c;\nvoid main() { c = vec4(oops); }\n" if failure == "compile" else
            # compiles, but has no main(): the link fails
            "#version 330 core\nout vec4 c;\nvoid helper() { c = vec4(1.0); }\n")
    (tmp_path / "fur_bad.frag").write_text(frag)
    monkeypatch.setattr(glsl, "shader_dir", lambda: tmp_path)
    gl.activate()

    def build():
        with pytest.raises(_pyrender.ShaderCompileError):
            gl.program_cache.get_fur_program("fur_ok.vert", "fur_bad.frag", {"LEAK": failure})

    for kind in ("shader", "program", "vao"):
        assert _live_between(kind, build) == [], f"a failed {failure} leaked a {kind}"


# ------------------------------------------------------------ beside pyrender
def _fur_scene():
    return default_scene(uv_sphere(segments=16, rings=8), FurParams(layers=4), 48, 36)[0]


@pytest.mark.parametrize("how", ["delete", "garbage-collect"])
def test_pyrender_renderer_ending_leaves_furscene_alive(how):
    """pyrender's delete() (also its __del__) calls eglTerminate on its display: not ours."""
    import gc

    from furscene import OffscreenRenderer

    with OffscreenRenderer(48, 36, color_format="rgba32f") as ours:
        before = ours.render_rgba(_fur_scene())
        theirs = pyrender.OffscreenRenderer(32, 24)
        theirs.render(plain_scene())
        if how == "delete":
            theirs.delete()
        else:
            del theirs
            gc.collect()
        after = ours.render_rgba(_fur_scene())
    assert before[..., 3].max() > 0 and np.array_equal(before, after)


def test_dropping_a_furscene_renderer_leaves_other_contexts_alive(gl):
    """A furscene renderer garbage-collected without delete() ends only its own context."""
    import gc
    import weakref

    from furscene import OffscreenRenderer

    theirs = pyrender.OffscreenRenderer(32, 24)
    expected, _ = theirs.render(plain_scene())
    gl.resize(48, 36)
    mine = gl.render_rgba(_fur_scene())
    for _ in range(2):
        dropped = OffscreenRenderer(48, 36)
        dropped.render_rgba(_fur_scene())
        ref = weakref.ref(dropped)
        del dropped
        gc.collect()
        assert ref() is None
    again, _ = theirs.render(plain_scene())
    _pyrender.release_offscreen(theirs)
    assert np.array_equal(again, expected)
    assert np.array_equal(gl.render_rgba(_fur_scene()), mine)


def test_render_follows_pyrender_s_contract():
    """(color, depth) like pyrender.OffscreenRenderer.render, on pyrender's own kind of scene."""
    from pyrender.constants import RenderFlags

    from furscene import OffscreenRenderer
    from furscene.fur.params import ParameterError

    w, h = 160, 120
    theirs = pyrender.OffscreenRenderer(w, h)
    color_p, depth_p = theirs.render(plain_scene())
    rgba_p, _ = theirs.render(plain_scene(), flags=RenderFlags.RGBA)
    depth_only_p = theirs.render(plain_scene(), flags=RenderFlags.DEPTH_ONLY)
    _pyrender.release_offscreen(theirs)
    with OffscreenRenderer(w, h, msaa=4, color_format="rgba8") as ours:
        color, depth = ours.render(plain_scene())
        rgba, _ = ours.render(plain_scene(), flags=RenderFlags.RGBA)
        depth_only = ours.render(plain_scene(), flags=RenderFlags.DEPTH_ONLY)
        with pytest.raises(ParameterError, match="SHADOWS_DIRECTIONAL.* not supported"):
            ours.render(plain_scene(), flags=RenderFlags.SHADOWS_DIRECTIONAL)
        with pytest.raises(ParameterError, match="SEG not supported"):
            ours.render(plain_scene(), flags=RenderFlags.SEG)
    assert color.dtype == np.uint8 and color.shape == (h, w, 3) and rgba.shape == (h, w, 4)
    assert depth.dtype == np.float32 and depth.shape == (h, w)
    assert np.array_equal(color, color_p) and np.array_equal(rgba, rgba_p)
    assert (depth == 0).any() and (depth > 0).any()        # background 0, the objects at their distance
    assert np.array_equal(depth == 0, depth_p == 0)
    # the same window depths through the same float32 formula: equal up to float32 rounding
    np.testing.assert_allclose(depth, depth_p, rtol=1e-6, atol=0)
    np.testing.assert_allclose(depth_only, depth_only_p, rtol=1e-6, atol=0)
