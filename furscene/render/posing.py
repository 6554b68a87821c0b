"""A furry object's pose on the GPU: skin attributes, the palette texture, the posed-vertex buffer.

The rest mesh's VAO is uploaded once (:mod:`furscene.render.resources`); a skinned mesh's
VAO carries each vertex's palette entries and weights as well (:func:`rig_columns`). Per
frame, a posed object uploads only what moved: its palette matrices (and their spring
lags) as a small RGBA32F texture, and, where its positions were replaced or morph
targets move them, one buffer of posed positions and normals (O(vertices)), bound to
the VAO at locations 14 and 15 for its draws.
"""
from __future__ import annotations

from typing import Dict, List, Optional, Tuple

import numpy as np

from . import _gl_platform  # noqa: F401  (chooses EGL before OpenGL loads)
from OpenGL import GL

__all__ = ["bind_pose", "JOINTS_LOCATION", "WEIGHTS_LOCATION", "WEIGHTS_HI_LOCATION", "POSE_POSITION_LOCATION",
           "POSE_NORMAL_LOCATION", "JOINT_TEXTURE_UNIT", "rig_columns", "pose_switches", "PoseBuffer",
           "JointTexture", "pack_joints"]

# attribute locations in fur_pose_pars_vertex.glsl (past every other stage's own)
JOINTS_LOCATION, WEIGHTS_LOCATION, WEIGHTS_HI_LOCATION = 6, 7, 13
POSE_POSITION_LOCATION, POSE_NORMAL_LOCATION = 14, 15
POSE_LAG_LOCATION = 13   # replaced positions' per-vertex spring lag (never with FUR_SKIN8's weights)
JOINT_TEXTURE_UNIT = 3  # 0 noise, 1 coverage, 2 the asset's colour
_PACK = 4096            # two palette entries in one float32: a + 4096 b (both below 4096)


def pack_joints(joints: np.ndarray) -> np.ndarray:
    """(n, 4) float: vertex palette entries (n, 4 or 8) two to a component, as the shader reads them."""
    j = np.zeros((len(joints), 8), np.float64)
    j[:, :joints.shape[1]] = joints
    return j[:, 0::2] + _PACK * j[:, 1::2]


def rig_columns(rig, vertex_ids=None) -> List[Tuple[int, np.ndarray]]:
    """(location, column) of a skinned mesh's per-vertex skin (``vertex_ids``: per fin vertex)."""
    if rig is None:
        return []
    pick = (lambda a: a) if vertex_ids is None else (lambda a: a[vertex_ids])
    joints, weights = pick(rig.joints), pick(rig.weights)
    cols = [(JOINTS_LOCATION, pack_joints(joints)), (WEIGHTS_LOCATION, weights[:, :4])]
    if weights.shape[1] > 4:
        cols.append((WEIGHTS_HI_LOCATION, weights[:, 4:8]))
    return cols


def pose_switches(pose) -> Dict[str, object]:
    """The defines of an object's pose (a :class:`furscene.render.scene.NodePose`, or None: none)."""
    if pose is None:
        return {}
    out: Dict[str, object] = {}
    if pose.matrices is not None:
        out["FUR_SKINNED"] = 1
        if pose.influences > 4:
            out["FUR_SKIN8"] = 1
    if pose.positions is not None:
        out["FUR_DEFORMED"] = 1
    return out


class PoseBuffer:
    """One object's posed positions, normals (centred object coordinates) and spring lags (world, fur
    lengths; zero without), float32 interleaved."""

    def __init__(self, n_vertices: int):
        self.n_vertices = int(n_vertices)
        self.vbo = GL.glGenBuffers(1)
        self.version = None
        GL.glBindBuffer(GL.GL_ARRAY_BUFFER, self.vbo)
        GL.glBufferData(GL.GL_ARRAY_BUFFER, self.n_vertices * 36, None, GL.GL_DYNAMIC_DRAW)
        GL.glBindBuffer(GL.GL_ARRAY_BUFFER, 0)

    def update(self, positions: np.ndarray, normals: np.ndarray, version, vertex_ids=None, lags=None) -> None:
        if version == self.version:     # (a NodePose compares by identity)
            return
        data = np.zeros((self.n_vertices, 9), np.float32)
        pick = (lambda a: a) if vertex_ids is None else (lambda a: a[vertex_ids])
        data[:, :3], data[:, 3:6] = pick(positions), pick(normals)
        if lags is not None:
            data[:, 6:] = pick(lags)
        GL.glBindBuffer(GL.GL_ARRAY_BUFFER, self.vbo)
        GL.glBufferSubData(GL.GL_ARRAY_BUFFER, 0, data.nbytes, data)
        GL.glBindBuffer(GL.GL_ARRAY_BUFFER, 0)
        self.version = version

    def bind(self, lag: bool = True) -> None:
        """Point the bound VAO's locations 14 and 15 (and 13, with ``lag``) at this buffer."""
        GL.glBindBuffer(GL.GL_ARRAY_BUFFER, self.vbo)
        places = ((POSE_POSITION_LOCATION, 0), (POSE_NORMAL_LOCATION, 12)) + (((POSE_LAG_LOCATION, 24),) if lag else ())
        for loc, offset in places:
            GL.glEnableVertexAttribArray(loc)
            GL.glVertexAttribPointer(loc, 3, GL.GL_FLOAT, GL.GL_FALSE, 36, GL.ctypes.c_void_p(offset))
        GL.glBindBuffer(GL.GL_ARRAY_BUFFER, 0)

    @staticmethod
    def unbind(lag: bool = True) -> None:
        """Take locations 14, 15 (and 13, with ``lag``) off the bound VAO (shared by the mesh's objects)."""
        for loc in (POSE_POSITION_LOCATION, POSE_NORMAL_LOCATION) + ((POSE_LAG_LOCATION,) if lag else ()):
            GL.glDisableVertexAttribArray(loc)

    def delete(self) -> None:
        GL.glDeleteBuffers(1, [self.vbo])


class JointTexture:
    """Rows of (J, 6) RGBA32F texels: each palette entry's 3x4 matrix rows, then its spring lag's."""

    def __init__(self, n_joints: int):
        self.n_joints = int(n_joints)
        self.tid = GL.glGenTextures(1)
        self.stamp = None
        GL.glBindTexture(GL.GL_TEXTURE_2D, self.tid)
        GL.glTexImage2D(GL.GL_TEXTURE_2D, 0, GL.GL_RGBA32F, 6, self.n_joints, 0, GL.GL_RGBA, GL.GL_FLOAT, None)
        for p in (GL.GL_TEXTURE_MIN_FILTER, GL.GL_TEXTURE_MAG_FILTER):
            GL.glTexParameteri(GL.GL_TEXTURE_2D, p, GL.GL_NEAREST)
        GL.glBindTexture(GL.GL_TEXTURE_2D, 0)

    def update(self, matrices: np.ndarray, lags: Optional[np.ndarray], stamp) -> None:
        if stamp is not None and stamp is self.stamp:
            return
        data = np.zeros((self.n_joints, 6, 4), np.float32)
        data[:, 0:3] = matrices[:, :3, :4]
        if lags is not None:
            data[:, 3:6] = lags
        GL.glBindTexture(GL.GL_TEXTURE_2D, self.tid)
        GL.glPixelStorei(GL.GL_UNPACK_ALIGNMENT, 4)
        GL.glTexSubImage2D(GL.GL_TEXTURE_2D, 0, 0, 0, 6, self.n_joints, GL.GL_RGBA, GL.GL_FLOAT, data)
        GL.glBindTexture(GL.GL_TEXTURE_2D, 0)
        self.stamp = stamp

    def delete(self) -> None:
        GL.glDeleteTextures([self.tid])


def bind_pose(program, resources, pose, kind: str, n_vertices: int, vertex_ids, scale: float,
              state=None, vao=None) -> None:
    """Give the bound program and VAO ``pose`` (None: unposed): the palette texture and the model's
    scale as uniforms, the posed-vertex buffer (``kind`` 'shells' or 'fins', with ``vertex_ids``
    the mesh vertex of each fin vertex) at locations 14 and 15, and 13 (the per-vertex spring lag)
    unless the VAO is a skin's (whose location 13 holds weights 4-7). With ``state`` (the frame's
    :class:`furscene.render.drawstate.DrawState`) and the bound ``vao``, the locations are taken off
    a VAO once, not again for each unposed object that shares it."""
    skinned = pose is not None and pose.matrices is not None
    if pose is None or pose.positions is None:
        if state is None or state.first(("pose attributes off", vao, not skinned)):
            PoseBuffer.unbind(lag=not skinned)
    if pose is None:
        return
    program.set_uniform("u_pose_scale", float(scale))
    if skinned:
        tex = resources.joint_texture(pose.serial, len(pose.matrices))
        tex.update(pose.matrices, pose.lags, pose)
        GL.glActiveTexture(GL.GL_TEXTURE0 + JOINT_TEXTURE_UNIT)
        GL.glBindTexture(GL.GL_TEXTURE_2D, tex.tid)
        GL.glActiveTexture(GL.GL_TEXTURE0)
        program.set_uniform("u_joints", JOINT_TEXTURE_UNIT)
    if pose.positions is not None:
        buf = resources.pose_buffer(pose.serial, kind, n_vertices)
        vertex_lags = None if skinned else pose.lags      # a skin's lags are its joints'
        # lags change every frame: the buffer then goes up once a frame (the pose is the frame's)
        version = (pose.version, kind) if vertex_lags is None else (pose, kind)
        buf.update(pose.positions, pose.normals, version, vertex_ids, vertex_lags)
        buf.bind(lag=not skinned)
        if state is not None:
            state.drop(("pose attributes off", vao, True), ("pose attributes off", vao, False))
