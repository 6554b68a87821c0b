"""Test-only views into a renderer: one shell layer alone, the shells' vertex positions, the springs' lags.

They read or set what :class:`furscene.render.renderer.FurRenderer` keeps
privately, so the renderer's own API is what users need, not what the tests
probe. ``shell_positions`` captures the vertex shader's world positions by
transform feedback, nothing drawn.
"""
from __future__ import annotations

import contextlib
from typing import Optional

import numpy as np

import furscene.render._gl_platform  # noqa: F401  (chooses EGL before OpenGL loads)
from OpenGL import GL

from furscene.render.frame import object_state
from furscene.render.glstate import saved_state
from furscene.render.objects import frame_poses
from furscene.render.passes import bind_pose, set_fur_uniforms, skin_rig
from furscene.render.posing import pose_switches
from furscene.render.variant import FRAGMENT_SHADER, VERTEX_SHADER, posed_look, shader_defines

__all__ = ["layer_only", "shell_positions", "motion_lag", "guard_hairs_resolved"]


@contextlib.contextmanager
def layer_only(renderer, layer: int):
    """Within the block ``renderer`` draws just shell ``layer`` of every furry object, no skin."""
    previous, renderer._only_layer = renderer._only_layer, int(layer)
    try:
        yield renderer
    finally:
        renderer._only_layer = previous


def guard_hairs_resolved(renderer, mesh, space: str, *, layer: int = 3, size: int = 192,
                         eye=(0.0, 0.0, 2.2), window=(56, 136)) -> int:
    """Hairs resolved in shell ``layer`` of ``mesh``'s guard hairs in fur space ``space``: the blobs
    over 0.3 alpha inside ``window`` (rows and columns) of a ``size`` x ``size`` image from ``eye``.

    The guard hairs alone, standing (no wind, no lean, no undercoat, no jittered layers): their blobs
    count the lattice's spacing (the undercoat's crimped hairs merge blobs differently in the uv and
    the solid space). The textured cube's ``+z`` face fills the default window.
    """
    from scipy import ndimage

    from furscene.fur.params import FurParams
    from furscene.render.scene import add_fur
    from test_fidelity import _scene

    params = FurParams(fur_space=space, wind=False, layers=8, color_from="params", lean=0.0,
                       undercoat_density=0.0, jitter_layers=False)
    renderer.resize(size, size)
    with layer_only(renderer, layer):
        img = renderer.render_rgba(_scene(lambda s: add_fur(s, mesh, params), eye=eye))
    lo, hi = window
    return int(ndimage.label(img[lo:hi, lo:hi, 3] > 0.3)[1])


def motion_lag(renderer, node) -> Optional[np.ndarray]:
    """The spring's lag the last draw gave ``node`` ((4, 4): centred object point to its lag in fur
    lengths, world axes; skinned: (J, 3, 4), one per palette entry), or None without motion."""
    return renderer._lags.get(node)


def shell_positions(renderer, scene, node, time: float = 0.0) -> np.ndarray:
    """World positions of every shell vertex as the vertex shader computes them, (N, n_vertices, 3)
    float32, the skin first, with the lags of ``renderer``'s last draw."""
    renderer.activate()
    node.sync(scene)
    frame = renderer._frame_state(scene, time, frame_poses([node], float(time), renderer._lags))
    with saved_state():
        return _capture(renderer._shells, frame, scene, node, renderer._framebuffer().fbo)


def _capture(shells, frame, scene, node, fbo: int) -> np.ndarray:
    gm = shells.resources.mesh(node.mesh_data, params=node.params, rig=skin_rig(frame, node))
    n_layers = node.n_layers
    defines = shader_defines(node.params, node.fur_space, skin=False, n_lights=frame.lights.count,
                             mesh=node.mesh_data)
    defines = posed_look(defines, pose_switches(frame.poses.get(node)), getattr(node, 'rig', None) is not None)
    program = shells.program_cache.get_fur_program(VERTEX_SHADER, FRAGMENT_SHADER, defines,
                                                   transform_feedback=("v_world_pos",))
    program.bind()
    obj = object_state(scene.get_pose(node), node.mesh_data.center)
    set_fur_uniforms(program, frame, scene, node, obj, n_layers, shells.resources)
    program.set_uniform("u_layer_first", 0)
    nbytes = n_layers * gm.n_vertices * 3 * 4
    buf = GL.glGenBuffers(1)
    GL.glBindBuffer(GL.GL_TRANSFORM_FEEDBACK_BUFFER, buf)
    GL.glBufferData(GL.GL_TRANSFORM_FEEDBACK_BUFFER, nbytes, None, GL.GL_STATIC_READ)
    GL.glBindBufferBase(GL.GL_TRANSFORM_FEEDBACK_BUFFER, 0, buf)
    GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, fbo)
    GL.glBindVertexArray(gm.vao)
    bind_pose(program, shells.resources, frame.poses.get(node), "shells", gm.n_vertices, None, obj.scale)
    GL.glEnable(GL.GL_RASTERIZER_DISCARD)
    try:
        GL.glBeginTransformFeedback(GL.GL_POINTS)
        GL.glDrawArraysInstanced(GL.GL_POINTS, 0, gm.n_vertices, n_layers)
        GL.glEndTransformFeedback()
        out = np.empty(n_layers * gm.n_vertices * 3, np.float32)
        ptr = GL.glMapBufferRange(GL.GL_TRANSFORM_FEEDBACK_BUFFER, 0, nbytes, GL.GL_MAP_READ_BIT)
        GL.ctypes.memmove(out.ctypes.data, ptr, nbytes)
        GL.glUnmapBuffer(GL.GL_TRANSFORM_FEEDBACK_BUFFER)
    finally:
        GL.glDisable(GL.GL_RASTERIZER_DISCARD)
        GL.glBindVertexArray(0)
        GL.glBindBufferBase(GL.GL_TRANSFORM_FEEDBACK_BUFFER, 0, 0)
        GL.glDeleteBuffers(1, [buf])
        GL.glUseProgram(0)
    return out.reshape(n_layers, gm.n_vertices, 3) + obj.origin
