"""GLSL probes for the tests: a probe vertex shader (tests/glsl/) that includes the real chunks of
shaders/, run once per row of its inputs, its outputs read back by transform feedback."""
from __future__ import annotations

import math
import shutil
from pathlib import Path

import numpy as np

from furscene.fur.lights import SceneLights
from furscene.fur.params import FurParams
from furscene.io.resources import shader_dir
from furscene.render.glsl import assemble

PROBES = Path(__file__).parent / "glsl"


def probe_program(tmp_path, vertex: str, defines: dict, outputs):
    """A FurProgram from a probe vertex shader and the real chunks, with transform feedback."""
    from furscene.render._pyrender import FurProgram

    for f in list(shader_dir().glob("*.glsl")) + list(PROBES.iterdir()):
        shutil.copy(f, tmp_path / f.name)
    program = FurProgram(assemble(vertex, defines, tmp_path), assemble("fur_probe.frag", defines, tmp_path),
                         defines)
    program.transform_feedback = tuple(outputs)
    program._add_to_context()
    return program


def feedback(program, attributes, out_components: int) -> np.ndarray:
    """Run the probe once per row of the attributes ({location or input name: (n, k) array}); its outputs,
    interleaved, (n, out_components)."""
    from OpenGL import GL

    attributes = {(GL.glGetAttribLocation(program._program_id, k) if isinstance(k, str) else k): v
                  for k, v in attributes.items()}
    assert all(loc >= 0 for loc in attributes), "a probe input the program does not use"

    n = len(next(iter(attributes.values())))
    vao = GL.glGenVertexArrays(1)
    GL.glBindVertexArray(vao)
    vbos = list(np.atleast_1d(GL.glGenBuffers(len(attributes) + 1)))
    # a draw needs a complete framebuffer, even with nothing rasterised
    rbo = GL.glGenRenderbuffers(1)
    GL.glBindRenderbuffer(GL.GL_RENDERBUFFER, rbo)
    GL.glRenderbufferStorage(GL.GL_RENDERBUFFER, GL.GL_RGBA8, 1, 1)
    fbo = GL.glGenFramebuffers(1)
    GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, fbo)
    GL.glFramebufferRenderbuffer(GL.GL_FRAMEBUFFER, GL.GL_COLOR_ATTACHMENT0, GL.GL_RENDERBUFFER, rbo)
    try:
        for vbo, (loc, data) in zip(vbos, attributes.items()):
            data = np.ascontiguousarray(data, np.float32)
            GL.glBindBuffer(GL.GL_ARRAY_BUFFER, vbo)
            GL.glBufferData(GL.GL_ARRAY_BUFFER, data.nbytes, data, GL.GL_STATIC_DRAW)
            GL.glEnableVertexAttribArray(loc)
            GL.glVertexAttribPointer(loc, data.shape[1], GL.GL_FLOAT, GL.GL_FALSE, 0, None)
        nbytes = n * out_components * 4
        GL.glBindBuffer(GL.GL_TRANSFORM_FEEDBACK_BUFFER, vbos[-1])
        GL.glBufferData(GL.GL_TRANSFORM_FEEDBACK_BUFFER, nbytes, None, GL.GL_STATIC_READ)
        GL.glBindBufferBase(GL.GL_TRANSFORM_FEEDBACK_BUFFER, 0, vbos[-1])
        program.bind()
        GL.glEnable(GL.GL_RASTERIZER_DISCARD)
        GL.glBeginTransformFeedback(GL.GL_POINTS)
        GL.glDrawArrays(GL.GL_POINTS, 0, n)
        GL.glEndTransformFeedback()
        GL.glDisable(GL.GL_RASTERIZER_DISCARD)
        out = np.empty(n * out_components, np.float32)
        ptr = GL.glMapBufferRange(GL.GL_TRANSFORM_FEEDBACK_BUFFER, 0, nbytes, GL.GL_MAP_READ_BIT)
        GL.ctypes.memmove(out.ctypes.data, ptr, nbytes)
        GL.glUnmapBuffer(GL.GL_TRANSFORM_FEEDBACK_BUFFER)
        GL.glBindBufferBase(GL.GL_TRANSFORM_FEEDBACK_BUFFER, 0, 0)
        GL.glUseProgram(0)
        return out.reshape(n, out_components).astype(float)
    finally:
        GL.glBindVertexArray(0)
        GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, 0)
        GL.glDeleteFramebuffers(1, [fbo])
        GL.glDeleteRenderbuffers(1, [rbo])
        GL.glDeleteBuffers(len(vbos), vbos)
        GL.glDeleteVertexArrays(1, [vao])
        program.delete()


def scene_lights() -> SceneLights:
    """A directional light, a point light and a spot, as scene_lights gives them."""
    ci, co = math.cos(0.3), math.cos(0.6)
    scale = 1.0 / max(0.001, ci - co)
    axis = np.array([0.2, -1.0, -0.3]) / np.linalg.norm([0.2, -1.0, -0.3])
    return SceneLights(
        vec=np.array([[0.3, 0.8, 0.52, 0.0], [1.5, 2.0, 2.5, 1.0], [-0.4, 3.0, 1.0, 1.0]]),
        radiance=np.array([[3.0, 2.8, 2.5], [20.0, 12.0, 8.0], [30.0, 30.0, 40.0]]),
        spot=np.array([[0.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0], [*axis, scale]]),
        offset=np.array([1.0, 1.0, -co * scale]))


def set_lighting(program, lights: SceneLights, material: FurParams, ambient_light, cam_pos) -> None:
    """The uniforms of fur_lighting_pars_fragment.glsl, as the renderer sets them."""
    program.bind()
    for i in range(lights.count):
        program.set_uniform(f"u_light_vec[{i}]", lights.vec[i])
        program.set_uniform(f"u_light_radiance[{i}]", lights.radiance[i])
        program.set_uniform(f"u_light_spot[{i}]", lights.spot[i])
        program.set_uniform(f"u_light_spot_offset[{i}]", float(lights.offset[i]))
    program.set_uniform("u_ambient_light", ambient_light)
    program.set_uniform("u_cam_pos", cam_pos)
    for name in ("base_color", "tip_color", "ambient", "diffuse", "specular", "shininess", "shadow"):
        program.set_uniform(f"u_{name}", getattr(material, name))
