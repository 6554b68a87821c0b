"""Rendering invariants, each computed from first principles.

- a shell's alpha read back from the GPU equals the fur formula in numpy;
  (these tests pin pattern='report': the report's function, its noise, tilt and aa; the strand
  pattern's own invariants are tests/test_strands.py)
- the vertex shader's strand geometry equals furmath's and keeps its spacing;
- zero length renders like the bare skin; same inputs give the same bytes;
- error against the converged reference shrinks as N grows;
- switched-off features are compiled out; nothing is rebuilt or re-uploaded
  per frame; instanced and per-layer drawing give the same image.
"""
from __future__ import annotations

import numpy as np
import pyrender
import pytest

from furscene.fur import furmath
from furscene.geometry.meshdata import MeshData
from furscene.fur.params import FurParams
from furscene.geometry.primitives import uv_sphere
from furscene.render.scene import add_fur, default_scene, look_at
from furscene.render.passes import wind_uniforms
from diagnostics import layer_only, shell_positions


def plane_mesh(n: int = 8) -> MeshData:
    """The unit square in z = 0, uv = (x, y), facing +z."""
    g = np.linspace(0.0, 1.0, n + 1)
    x, y = np.meshgrid(g, g)
    pos = np.stack([x.ravel(), y.ravel(), np.zeros(x.size)], axis=1)
    idx = np.arange((n + 1) ** 2).reshape(n + 1, n + 1)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[:-1, 1:].ravel(), idx[1:, 1:].ravel(), idx[1:, :-1].ravel()
    faces = np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)])
    k = len(pos)
    return MeshData(positions=pos, normals=np.tile([0.0, 0.0, 1.0], (k, 1)),
                    tangents=np.tile([1.0, 0.0, 0.0, 1.0], (k, 1)), uvs=pos[:, :2].copy(),
                    faces=faces, name="plane")


def ortho_plane_scene(params: FurParams):
    """The plane seen straight on by an orthographic camera: pixel centres map to uv exactly (its UVs
    as they are, not scaled to the solid fur's hair size: ``chart_scale`` off)."""
    scene = pyrender.Scene(bg_color=(0.0, 0.0, 0.0, 0.0))
    fur = add_fur(scene, plane_mesh(), params.replace(chart_scale=False))
    cam = pyrender.OrthographicCamera(xmag=0.5, ymag=0.5, znear=0.01, zfar=10.0)
    scene.add(cam, pose=look_at((0.5, 0.5, 2.0), (0.5, 0.5, 0.0)))
    scene.add(pyrender.DirectionalLight(intensity=3.0), pose=look_at((0, 0, 1), (0, 0, 0)))
    return scene, fur


@pytest.mark.parametrize("layer", [1, 5, 12, 23])
def test_shell_alpha_matches_formula(gl, layer):
    size = 128
    N, f = 24, 60.0
    params = FurParams(pattern="report", layers=N, frequency=f, noise=False, wind=False, length=0.01, aa=False)
    scene, _ = ortho_plane_scene(params)
    gl.resize(size, size)
    with layer_only(gl, layer):
        img = gl.render_rgba(scene)
    s = (np.arange(size) + 0.5) / size
    t = 1.0 - (np.arange(size) + 0.5) / size   # top row first
    S, T = np.meshgrid(s, t)
    x, _ = furmath.fur_value_uv(S, T, f)
    expected = furmath.fur_alpha(x, layer / N, params.softness)
    diff = np.abs(img[..., 3] - expected)
    assert np.isfinite(img).all()
    assert (diff <= 2.0 / 255.0).mean() >= 0.999, f"max diff {diff.max():.4f}"
    # the test can fail: a different layer's formula is far off
    wrong = furmath.fur_alpha(x, (layer + 3) / N, params.softness)
    assert (np.abs(img[..., 3] - wrong) <= 2.0 / 255.0).mean() < 0.99


@pytest.mark.parametrize("strength,time", [(0.0, 0.0), (0.8, 0.37), (50.0, 123.4), (2.0, 1e6)])
def test_strand_geometry_matches_numpy_and_keeps_spacing(gl, strength, time):
    mesh = uv_sphere(segments=16, rings=8)
    N = 9
    params = FurParams(layers=N, length=0.3, wind_strength=strength, wind=True)
    scene, fur = default_scene(mesh, params, 64, 48)
    got = shell_positions(gl, scene, fur, time=time).astype(float)
    wind = wind_uniforms(scene, fur, time)
    L = fur.length_object
    from furscene.fur.strand import lean_strength, lean_vector
    lean = lean_vector(mesh.normals, lean_strength(params.lean), np.asarray(params.lean_direction))   # the default flow
    expected = np.stack([mesh.positions + furmath.strand_offset(mesh.positions, mesh.normals, h, L, wind, lean)
                         for h in furmath.layer_heights(N)])
    assert np.abs(got - expected).max() < 1e-5
    assert np.allclose(got[0], mesh.positions, atol=1e-6)        # the skin stays on the mesh
    steps = np.linalg.norm(np.diff(got, axis=0), axis=2)          # (N-1, n_vertices)
    # equal arcs of a circle have equal chords: the spacing along each strand is constant
    assert np.abs(steps - steps.mean(axis=0)).max() < 1e-5
    # and the strand does not stretch: no chord is longer than its arc L / N
    assert steps.max() <= L / N + 1e-6
    if strength > 0:
        straight = np.stack([mesh.positions + h * L * mesh.normals for h in furmath.layer_heights(N)])
        assert np.abs(got - straight).max() > 0.01 * L             # the wind does bend it


def test_wind_animates_and_no_wind_is_static(gl):
    mesh = uv_sphere(segments=24, rings=12)
    gl.resize(96, 72)
    scene, fur = default_scene(mesh, FurParams(layers=8, noise=False), 96, 72)
    a, b = gl.render_rgba(scene, 0.0), gl.render_rgba(scene, 0.5)
    assert np.abs(a - b).max() > 0.05
    fur.params = fur.params.replace(wind=False)
    a, b = gl.render_rgba(scene, 0.0), gl.render_rgba(scene, 0.5)
    assert np.array_equal(a, b)


def test_zero_length_renders_like_the_bare_skin(gl):
    mesh = uv_sphere(segments=24, rings=12)
    gl.resize(96, 72)
    scene, fur = default_scene(mesh, FurParams(layers=16, length=0.0), 96, 72)
    furry = gl.render_rgba(scene)
    drawn = gl.stats.last_frame_draw_calls
    fur.params = fur.params.replace(layers=1)
    bare = gl.render_rgba(scene)
    assert drawn == 1                     # no shell was drawn at all
    assert np.array_equal(furry, bare)
    assert furry[..., 3].max() == 1.0     # and the skin is there


def test_same_inputs_same_bytes():
    from furscene.render.offscreen import OffscreenRenderer

    images = []
    for _ in range(2):
        with OffscreenRenderer(80, 60) as r:
            scene, _ = default_scene(uv_sphere(segments=24, rings=12), FurParams(layers=12, seed=3), 80, 60)
            images.append(r.render_rgba(scene, time=0.25).tobytes())
    assert images[0] == images[1]


def test_instanced_and_per_layer_draws_agree(gl):
    gl.resize(96, 72)
    scene, fur = default_scene(uv_sphere(segments=24, rings=12), FurParams(layers=10), 96, 72)
    inst = gl.render_rgba(scene, 0.2)
    assert gl.stats.last_frame_draw_calls == 2          # skin + all shells in one call
    fur.params = fur.params.replace(draw="layers")
    per_layer = gl.render_rgba(scene, 0.2)
    assert gl.stats.last_frame_draw_calls == 10         # skin + one per shell
    assert np.abs(inst - per_layer).max() < 1e-5


def test_features_off_are_compiled_out(gl):
    from furscene.render.glsl import assemble
    from furscene.render.variant import FRAGMENT_SHADER, VERTEX_SHADER, shader_defines

    on = shader_defines(FurParams(pattern="report"), "uv", skin=False)
    off = shader_defines(FurParams(pattern="report", wind=False, noise=False, tilt=0.0), "uv", skin=False)
    assert {"FUR_WIND", "FUR_NOISE", "FUR_TILT_ANALYTIC"} <= set(on)
    assert not {"FUR_WIND", "FUR_NOISE", "FUR_TILT_ANALYTIC", "FUR_TILT_DERIVATIVES"} & set(off)
    # the compiled programs: the uniforms of a feature that is off do not exist
    gl.resize(32, 24)
    scene, fur = default_scene(uv_sphere(segments=8, rings=4), FurParams(pattern="report", layers=3), 32, 24)
    gl.render_rgba(scene)
    p_on = gl.program_cache.get_fur_program(VERTEX_SHADER, FRAGMENT_SHADER, {**on, "FUR_N_LIGHTS": 1})
    p_off = gl.program_cache.get_fur_program(VERTEX_SHADER, FRAGMENT_SHADER, {**off, "FUR_N_LIGHTS": 1})
    assert p_on.has_uniform("u_wind_strength") and p_on.has_uniform("u_noise")
    assert not p_off.has_uniform("u_wind_strength") and not p_off.has_uniform("u_noise")
    assert "FUR_WIND 1" not in assemble(VERTEX_SHADER, off).text


def test_uniform_changes_never_rebuild_and_switches_rebuild_once():
    from furscene.render.offscreen import OffscreenRenderer

    with OffscreenRenderer(48, 36) as gl:
        _rebuild_checks(gl)


def _rebuild_checks(gl):
    scene, fur = default_scene(uv_sphere(segments=12, rings=6), FurParams(pattern="report", layers=6), 48, 36)
    gl.render_rgba(scene)
    compiles, uploads = gl.program_cache.compiles, gl.stats.mesh_uploads
    noise_uploads = gl.stats.noise_uploads
    for k in range(4):  # continuous parameters: uniforms only
        fur.params = fur.params.replace(wind_strength=0.1 * k, length=0.05 + 0.01 * k,
                                        base_color=(0.1 * k, 0.2, 0.3), softness=1.2 + 0.1 * k)
        gl.render_rgba(scene, 0.1 * k)
    assert gl.program_cache.compiles == compiles
    assert gl.stats.mesh_uploads == uploads          # static buffers are not uploaded again
    assert gl.stats.noise_uploads == noise_uploads   # noise only changes with frequency or seed
    fur.params = fur.params.replace(noise=False)     # a switch: one rebuild (skin + shells)
    for k in range(3):
        gl.render_rgba(scene, 0.1 * k)
    assert gl.program_cache.compiles == compiles + 2
    fur.params = fur.params.replace(noise=True, seed=7)
    gl.render_rgba(scene)
    assert gl.stats.noise_uploads == noise_uploads + 1


def test_error_shrinks_with_layers(gl):
    from furscene.eval.metrics import flip_error
    from furscene.eval.reference import converged_reference
    from furscene.render.offscreen import OffscreenRenderer

    w, h = 120, 90
    mesh = uv_sphere(segments=32, rings=16)
    base = FurParams(frequency=120.0, length=0.15, wind=False)
    with OffscreenRenderer(w, h, msaa=0, color_format="rgba32f") as ref_r:
        scene, fur = default_scene(mesh, base, w, h, bg_color=(0, 0, 0, 1))
        reference = converged_reference(ref_r, scene)
        errors = {}
        for n in (8, 16, 32):
            fur.params = base.replace(layers=n)
            errors[n] = flip_error(reference, ref_r.render_rgba(scene, supersample=4))[0]
    assert errors[8] > errors[16] > errors[32], errors


def test_march_matches_the_shells_it_replaces(gl):
    """The one-pass march walks the same layer heights the shells draw: its
    error against the converged shells is close to the shells' own."""
    from furscene.eval.metrics import flip_error

    w, h = 160, 120
    gl.resize(w, h)
    scene, fur = default_scene(uv_sphere(segments=48, rings=24), FurParams(layers=128, wind=False), w, h,
                               bg_color=(0.1, 0.12, 0.15, 1.0))
    ref = gl.render_rgba(scene, supersample=2)
    fur.params = fur.params.replace(layers=16)
    shells = gl.render_rgba(scene)
    fur.params = fur.params.replace(draw="march")
    march = gl.render_rgba(scene)
    assert gl.stats.last_frame_draw_calls == 2          # skin + one march pass
    assert np.isfinite(march).all()
    e_shells, e_march = flip_error(ref, shells)[0], flip_error(ref, march)[0]
    # the march's approximations (one lighting evaluation, the uv drift
    # linearised through the screen derivatives) may cost at most 30 % more
    assert e_march < 1.3 * e_shells, (e_march, e_shells)
    # same coverage of the object (fuzzy outline included)
    assert abs((march[..., 0] > 0.15).mean() - (shells[..., 0] > 0.15).mean()) < 0.01


@pytest.mark.parametrize("opacity", ["report", "volume"])
def test_march_is_faithful_to_the_same_shells(gl, opacity):
    """The march with the defaults (noise and wind on) against instanced
    shells of the same count, directly. Measured at 160x120: FLIP 0.030
    (report) and 0.033 (volume) (0.027 / 0.030 once the wind's bent heights
    were followed too); with the noise jitter linearised about the
    ray's entry 0.051 / 0.054, and with the jitter fetched per sample but
    shaded at the entry point's normal and depth 0.045 / 0.046. The bound
    sits between, so either of those fails it."""
    from furscene.eval.metrics import flip_error

    w, h = 160, 120
    gl.resize(w, h)
    scene, fur = default_scene(uv_sphere(), FurParams(pattern="report", layers=30, opacity=opacity), w, h)
    shells = gl.render_rgba(scene)
    fur.params = fur.params.replace(draw="march")
    march = gl.render_rgba(scene)
    assert flip_error(shells, march)[0] < 0.038


def test_march_follows_a_strong_wind_s_bend(gl):
    """In a strong wind the shells sit lower and shifted along the wind;
    the march walks the same bent heights. Measured at 160x120, wind
    strength 2, t = 0.5, FLIP against the same 30 shells: 0.032; with the
    heights left unbent (only the sideways shift followed) 0.054."""
    from furscene.eval.metrics import flip_error

    w, h = 160, 120
    gl.resize(w, h)
    scene, fur = default_scene(uv_sphere(), FurParams(pattern="report", layers=30, wind_strength=2.0), w, h)
    shells = gl.render_rgba(scene, 0.5)
    fur.params = fur.params.replace(draw="march")
    march = gl.render_rgba(scene, 0.5)
    assert flip_error(shells, march)[0] < 0.043


def test_volume_opacity_converges_and_equals_report_at_30_head_on(gl):
    from furscene.eval.metrics import flip_error

    gl.resize(96, 72)
    mesh = uv_sphere(segments=32, rings=16)
    scene, fur = default_scene(mesh, FurParams(pattern="report", wind=False, opacity="volume", layers=128), 96, 72)
    ref = gl.render_rgba(scene, supersample=2)
    errs = []
    for n in (8, 16, 32, 64):
        fur.params = fur.params.replace(layers=n)
        errs.append(flip_error(ref, gl.render_rgba(scene, supersample=2))[0])
    assert errs == sorted(errs, reverse=True) and errs[-1] < 0.5 * errs[0], errs
    # the correction itself, read back: 1 - (1 - a)^((30 / N) / cos), cos
    # between the normal and the direction to the camera (as the shader
    # takes it, from the camera's position)
    N, k, size = 20, 7, 64
    params = FurParams(pattern="report", layers=N, frequency=40.0, noise=False, wind=False, length=0.01, aa=False)
    gl.resize(size, size)
    plane, fur = ortho_plane_scene(params)
    with layer_only(gl, k):
        report = gl.render_rgba(plane)
        fur.params = fur.params.replace(opacity="volume")   # the plane's params (its UVs as they are)
        volume = gl.render_rgba(plane)
    c = (np.arange(size) + 0.5) / size
    S, T = np.meshgrid(c, 1.0 - c)
    z = fur.length_object * k / N
    cos = (2.0 - z) / np.sqrt((S - 0.5) ** 2 + (T - 0.5) ** 2 + (2.0 - z) ** 2)
    a = report[..., 3].astype(float)
    expected = 1.0 - (1.0 - np.minimum(a, 1 - 1e-6)) ** ((30.0 / N) / cos)
    assert np.abs(volume[..., 3] - expected).max() < 2e-3
    assert np.abs(volume[..., 3] - a).max() > 0.05        # and it does change the alpha


def test_objects_outside_the_view_are_not_drawn(gl):
    gl.resize(64, 48)
    scene, fur = default_scene(uv_sphere(segments=16, rings=8), FurParams(layers=12), 64, 48)
    gl.render_rgba(scene)
    assert gl.stats.last_frame_draw_calls == 2
    away = np.eye(4)
    away[:3, 3] = (0.0, 0.0, 50.0)      # behind the camera
    scene.set_pose(fur, away)
    img = gl.render_rgba(scene)
    assert gl.stats.last_frame_draw_calls == 0 and img[..., 3].max() == 0.0
    away[:3, 3] = (1.6, 0.0, 0.0)        # half out of the frame: still drawn (culling is conservative)
    scene.set_pose(fur, away)
    img = gl.render_rgba(scene)
    assert gl.stats.last_frame_draw_calls == 2 and img[:, -1, 3].max() > 0 and img[:, 0, 3].max() == 0


def test_level_of_detail_draws_fewer_layers_for_a_small_object(gl):
    from furscene.eval import quality

    curves = quality.default_curves()     # the calibration ships in assets/
    key = quality.config_key("furscene-instanced", "volume", False, "none", "none", pattern="strands")
    curve = next(c for c in curves["curves"] if c["key"] == key)
    # a target the calibration meets at its middle N
    target = float(curve["object_error"][len(curve["layers"]) // 2])
    gl.resize(160, 120)
    params = FurParams(layers=64, opacity="volume", lod_error=target, wind=False)
    scene, fur = default_scene(uv_sphere(segments=32, rings=16), params, 160, 120)
    gl.render_rgba(scene)
    near = gl.stats.last_frame_layers
    far = np.eye(4)
    far[:3, 3] = (0.0, 0.0, -30.0)       # ten times further: a few pixels across
    scene.set_pose(fur, far)
    scene.main_camera_node.camera.zfar = 100.0   # still in view (past the framing far plane it is culled)
    calls = gl.stats.draw_calls
    gl.render_rgba(scene)
    small = gl.stats.last_frame_layers
    assert gl.stats.draw_calls > calls, "the distant object was not drawn"
    assert 2 <= small < near <= 64, (small, near)
    fur.params = params.replace(lod_error=0.0)
    gl.render_rgba(scene)
    assert gl.stats.last_frame_layers == 64      # off: every layer


@pytest.mark.parametrize("draw", ["instanced", "march"])
def test_spot_light_cone_is_pyrender_s(gl, draw):
    """A spot light lights its cone only, with pyrender's falloff: inside the
    inner cone as a point light of the same pose and intensity, outside the
    outer cone not at all (the fur's own ambient term remains)."""
    w, h = 96, 72
    gl.resize(w, h)
    # Blinn-Phong: with Kajiya-Kay the shells light a point light at their vertices and a spot per fragment
    # (a cone can be narrower than a triangle), which differ by the vertices' interpolation (up to 1.4e-3,
    # and 2.4e-3 once the guard roots jitter over their whole cell)
    scene, fur = default_scene(uv_sphere(), FurParams(layers=8, draw=draw, shading="blinn-phong"), w, h)
    scene.remove_node(next(iter(scene.light_nodes)))
    cam_pose = scene.get_pose(scene.main_camera_node)

    def render(light):
        node = scene.add(light, pose=cam_pose)
        try:
            return gl.render_rgba(scene)[..., :3].mean(axis=2)
        finally:
            scene.remove_node(node)

    import math

    point = render(pyrender.PointLight(intensity=30.0))
    # the camera frames the furry sphere in about 1.3 of its 40 degree field
    spot = render(pyrender.SpotLight(intensity=30.0, innerConeAngle=math.radians(4.0),
                                     outerConeAngle=math.radians(6.0)))
    fur.params = fur.params.replace(diffuse=0.0, specular=0.0)
    unlit = gl.render_rgba(scene)[..., :3].mean(axis=2)
    cy, cx = h // 2, w // 2
    centre = (slice(cy - 3, cy + 3), slice(cx - 3, cx + 3))
    rim = (slice(cy - 3, cy + 3), slice(cx - 24, cx - 16))
    assert point[centre].mean() > unlit[centre].mean() + 0.1
    np.testing.assert_allclose(spot[centre], point[centre], atol=1e-6)     # the same per-fragment sums: 0 measured
    assert point[rim].mean() > unlit[rim].mean() + 0.05
    np.testing.assert_allclose(spot[rim], unlit[rim], atol=2e-3)


# ------------------------------------------------------------ resources, state, lights, nodes
def test_changing_softness_with_aa_keeps_gl_textures_bounded(gl):
    """Every new softness uploads a coverage table; the cache keeps a few and deletes the rest."""
    from OpenGL import GL

    gl.resize(32, 24)
    scene, fur = default_scene(uv_sphere(segments=12, rings=6), FurParams(pattern="report", layers=4, aa=True, wind=False), 32, 24)
    gl.render_rgba(scene)
    first = int(GL.glGenTextures(1))
    GL.glDeleteTextures([first])
    for k in range(200):
        fur.params = fur.params.replace(softness=1.0 + 0.05 * k)
        gl.render_rgba(scene)
    last = int(GL.glGenTextures(1))
    GL.glDeleteTextures([last])
    live = [t for t in range(first, last) if GL.glIsTexture(t)]
    cache = gl.resources.coverage
    # the caches promise at most 16 coverage tables (and 8 noise textures): not one per softness
    assert len(live) <= 24, f"{len(live)} textures made while changing softness are still alive"
    assert len(cache) == cache.capacity and cache.evictions >= 200 - cache.capacity
    assert set(cache.values()) >= {t for t in live}


def test_draw_leaves_the_callers_gl_state_as_it_found_it(gl):
    from OpenGL import GL

    from furscene.render.glstate import snapshot

    gl.resize(48, 36)
    scene, _ = default_scene(uv_sphere(segments=14, rings=7),
                             FurParams(layers=6, aa=True, silhouette="fins", wind=False), 48, 36)
    gl.activate()
    # a caller's distinctive state
    tex = GL.glGenTextures(3)
    vao = GL.glGenVertexArrays(1)
    GL.glEnable(GL.GL_CULL_FACE)
    GL.glCullFace(GL.GL_FRONT)
    GL.glEnable(GL.GL_BLEND)
    GL.glBlendFuncSeparate(GL.GL_DST_COLOR, GL.GL_ZERO, GL.GL_ONE, GL.GL_ONE)
    GL.glDisable(GL.GL_DEPTH_TEST)
    GL.glDepthMask(GL.GL_FALSE)
    GL.glDepthFunc(GL.GL_GEQUAL)
    GL.glViewport(3, 5, 17, 11)
    GL.glClearColor(0.25, 0.5, 0.75, 1.0)
    for unit, t in enumerate(tex):
        GL.glActiveTexture(GL.GL_TEXTURE0 + unit)
        GL.glBindTexture(GL.GL_TEXTURE_2D, t)
    GL.glActiveTexture(GL.GL_TEXTURE2)
    from furscene.render.variant import VERTEX_SHADER, FRAGMENT_SHADER, shader_defines

    program = gl.program_cache.get_fur_program(VERTEX_SHADER, FRAGMENT_SHADER,
                                               shader_defines(FurParams(), "uv", skin=False, n_lights=1))
    program.bind()
    GL.glBindVertexArray(vao)
    before = snapshot()
    try:
        for blur in ("none", "edges"):
            gl.blur = blur
            gl.draw(scene, 0.0)
            gl.read()
            after = snapshot()
            changed = {k: (before[k], after[k]) for k in before if before[k] != after[k]}
            assert not changed, f"blur={blur}: draw() changed {changed}"
    finally:
        gl.blur = "none"
        GL.glBindVertexArray(0)
        GL.glUseProgram(0)
        GL.glDeleteVertexArrays(1, [vao])
        GL.glDeleteTextures(tex)
        GL.glActiveTexture(GL.GL_TEXTURE0)
        GL.glDisable(GL.GL_CULL_FACE)
        GL.glCullFace(GL.GL_BACK)
        GL.glDisable(GL.GL_BLEND)
        GL.glBlendFuncSeparate(GL.GL_ONE, GL.GL_ZERO, GL.GL_ONE, GL.GL_ZERO)
        GL.glEnable(GL.GL_DEPTH_TEST)
        GL.glDepthMask(GL.GL_TRUE)
        GL.glDepthFunc(GL.GL_LESS)


def test_lights_past_the_limit_warn_once_per_renderer(gl):
    from furscene.fur.lights import MAX_LIGHTS
    from furscene.render.renderer import FurRenderer

    scene, _ = default_scene(uv_sphere(segments=12, rings=6), FurParams(layers=4), 32, 24)
    for k in range(MAX_LIGHTS + 2):      # 1 + MAX_LIGHTS + 2 lights
        scene.add(pyrender.PointLight(intensity=0.1), pose=look_at((k, 2.0, 3.0), (0, 0, 0)), name=f"extra{k}")
    gl.activate()
    r = FurRenderer(32, 24)
    try:
        with pytest.warns(RuntimeWarning, match=f"scene has {MAX_LIGHTS + 3} lights.*first {MAX_LIGHTS}.*3 do not"):
            r.draw(scene)
        import warnings

        with warnings.catch_warnings():
            warnings.simplefilter("error")
            r.draw(scene)                     # said once per renderer
    finally:
        r.delete()


def test_fur_node_takes_a_trimesh_and_add_node_behaves_like_add_fur(gl):
    import trimesh

    from furscene.render.scene import FurNode

    gl.resize(48, 36)
    ball = trimesh.creation.icosphere(subdivisions=2)
    params = FurParams(layers=6, draw="layers", wind=False)
    scene_a, _ = default_scene(uv_sphere(), params, 48, 36)
    cam = scene_a.main_camera_node
    light = next(iter(scene_a.light_nodes))

    def scene_with(add):
        scene = pyrender.Scene(bg_color=(0.0, 0.0, 0.0, 0.0), ambient_light=(0.0, 0.0, 0.0))
        node = add(scene)
        scene.add(cam.camera, pose=scene_a.get_pose(cam))
        scene.add(light.light, pose=scene_a.get_pose(light))
        return scene, node

    ours, fur_a = scene_with(lambda s: add_fur(s, ball, params, name="ball"))
    theirs, fur_b = scene_with(lambda s: (s.add_node(n := FurNode.from_trimesh(ball, params, name="ball")), n)[1])
    assert fur_a.mesh_data.n_vertices == len(ball.vertices)
    for layers in (6, 3, 9):
        for node in (fur_a, fur_b):
            node.params = params.replace(layers=layers)
        a, b = gl.render_rgba(ours), gl.render_rgba(theirs)
        assert np.array_equal(a, b), f"{layers} layers: add_node's FurNode renders differently"
        for scene, node in ((ours, fur_a), (theirs, fur_b)):
            in_graph = {n for n in scene.nodes if isinstance(n, type(node.layer_nodes[0]))}
            assert in_graph == set(node.layer_nodes), f"{layers} layers: the scene holds stale layer nodes"
    theirs.remove_node(fur_b)                # the graph and the children agree
    assert not any(n.name and n.name.startswith("ball") for n in theirs.nodes)


def test_lru_cache_deletes_what_it_evicts_and_keeps_the_recent():
    from furscene.render.resources import LruCache

    deleted = []
    cache = LruCache(2, deleted.append)
    cache.put("a", 1)
    cache.put("b", 2)
    assert cache.get("a") == 1            # "a" is now the most recent
    cache.put("c", 3)
    assert deleted == [2] and "b" not in cache and cache.get("a") == 1 and cache.get("c") == 3
    cache.clear()
    assert sorted(deleted) == [1, 2, 3] and len(cache) == 0


def test_lod_is_a_policy_the_renderer_is_given(gl):
    """The render layer alone draws every layer; a given policy decides; the public renderer has the curves."""
    import furscene
    from furscene.eval.lod import CurvesLod
    from furscene.fur.params import ParameterError
    from furscene.render.renderer import FurRenderer

    class Three:
        def __init__(self):
            self.asked = []

        def layers(self, radius_px, params, blur, n_layers):
            self.asked.append((radius_px, blur, n_layers))
            return 3

    def scene():   # (a pyrender primitive lives in one renderer: a scene each)
        return default_scene(uv_sphere(segments=12, rings=6), FurParams(layers=16, lod_error=0.05), 32, 24)[0]

    gl.activate()
    plain, policy = FurRenderer(32, 24), Three()
    given = FurRenderer(32, 24, lod=policy)
    try:
        plain.draw(scene())
        theirs = scene()
        given.draw(theirs)
        given.draw(theirs)
        assert plain.stats.last_frame_layers == 16 and given.stats.last_frame_layers == 3
        assert len(policy.asked) == 1 and policy.asked[0][1:] == ("none", 16)   # cached per size step
        assert 5.0 < policy.asked[0][0] < 30.0                                   # the sphere's radius in pixels
    finally:
        plain.delete()
        given.delete()
    with pytest.raises(ParameterError, match="lod must have a layers"):
        FurRenderer(32, 24, lod=3)
    assert isinstance(gl.lod, CurvesLod) and isinstance(gl, FurRenderer)    # gl: a furscene.OffscreenRenderer
