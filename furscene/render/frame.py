"""The explicit per-frame and per-object state the passes are given.

:class:`FrameState` is built once per frame by the renderer (camera,
lights, time); :class:`ObjectState` once per furry object and pass (its
model matrix and the origin its shaders work around). Passes read these;
nothing is left behind on the renderer for later code to read.
"""
from __future__ import annotations

import math
from collections import OrderedDict
from dataclasses import dataclass, field
from typing import Mapping

import numpy as np

from ..fur import furmath
from ..fur.params import ParameterError
from . import _pyrender
from .lights import PackedLights, pack_lights

__all__ = ["FrameState", "ObjectState", "frustum_planes", "object_state", "translation"]


def translation(t) -> np.ndarray:
    """(4, 4) float64 translation by t."""
    T = np.eye(4)
    T[:3, 3] = t
    return T


@dataclass(frozen=True)
class FrameState:
    """What every pass of one frame shares."""

    time: float
    V: np.ndarray          # world to camera
    P: np.ndarray          # projection
    cam_pos: np.ndarray    # camera position, world, float64
    ambient: np.ndarray    # scene ambient light, float32
    lights: PackedLights
    blur: str              # the frame's blur mode (LOD curves depend on it)
    height: int            # framebuffer height in pixels (for LOD)
    lags: Mapping = field(default_factory=dict)  # FurNode -> (4, 4) spring lag matrix (secondary motion)
    planes: np.ndarray = None  # (6, 4) the view frustum's planes in camera space, unit normals (frustum_planes)
    poses: Mapping = field(default_factory=dict)  # FurNode -> NodePose of the posed objects (skinned, deformed)
    world: dict = field(default_factory=dict)    # node -> world pose matrix, each looked up once a frame
    objects: dict = field(default_factory=dict)  # FurNode -> its ObjectState, built once a frame
    derived: dict = field(default_factory=dict)  # (what, FurNode) -> a value its passes share this frame

    def pose(self, scene, node) -> np.ndarray:
        """``scene.get_pose(node)``, looked up once this frame (every pass and test of an object reads it)."""
        pose = self.world.get(node)
        if pose is None:
            pose = self.world[node] = _pyrender.world_poses(scene, [node])[0]
        return pose

    def shared(self, what: str, node, build):
        """``build()``, computed once this frame for ``node`` (a value every pass of it needs)."""
        key = (what, node)
        if key not in self.derived:
            self.derived[key] = build()
        return self.derived[key]

    def object(self, scene, node) -> "ObjectState":
        """The furry object's placement, built once this frame for all its passes (and kept across
        frames while its pose and centre stay: :func:`placement`)."""
        obj = self.objects.get(node)
        if obj is None:
            obj = self.objects[node] = placement(self.pose(scene, node), node.mesh_data.center)
        return obj

    @classmethod
    def build(cls, scene, V, P, time: float, blur: str, height: int, lags=None, poses=None) -> "FrameState":
        return cls(time=float(time), V=V, P=P, cam_pos=scene.get_pose(scene.main_camera_node)[:3, 3].copy(),
                   ambient=np.asarray(scene.ambient_light, np.float32), lights=pack_lights(scene),
                   blur=blur, height=int(height), lags={} if lags is None else lags, planes=frustum_planes(P),
                   poses={} if poses is None else poses)


def frustum_planes(P: np.ndarray) -> np.ndarray:
    """The six clip planes of projection ``P`` in camera space (Gribb & Hartmann), each scaled to a
    unit normal (a degenerate plane is left as it is and never culls)."""
    P = np.asarray(P, np.float64)
    planes = np.array([P[3] + P[0], P[3] - P[0], P[3] + P[1], P[3] - P[1], P[3] + P[2], P[3] - P[2]])
    norm = np.linalg.norm(planes[:, :3], axis=1)
    planes[norm > 0] /= norm[norm > 0, None]
    planes[norm <= 0] = 0.0
    return planes


@dataclass(frozen=True)
class ObjectState:
    """One furry object's placement for its draw calls."""

    model: np.ndarray          # centred mesh coordinates to world minus ``origin`` (float64)
    normal_matrix: np.ndarray  # inverse transpose of the model's 3x3
    origin: np.ndarray         # world point the shaders' coordinates are relative to
    scale: float               # the pose's uniform scale (cube root of |det|)


def object_state(pose: np.ndarray, center, origin=None) -> ObjectState:
    """Model matrix of a mesh centred at ``center`` under ``pose``, relative to ``origin``.

    ``origin`` defaults to the object's centre in world space: the shaders
    then work near zero, so float32 resolves the object however far it is.
    """
    M = np.asarray(pose, np.float64)
    M3 = M[:3, :3]
    det = float(np.linalg.det(M3))
    if not math.isfinite(det) or abs(det) < 1e-300:
        raise ParameterError("furry object's pose is singular (zero scale)")
    center = np.asarray(center, float)
    if origin is None:
        origin = (M @ np.append(center, 1.0))[:3]
    # composed in float64, so only small numbers reach float32
    Mr = np.array(M, dtype=np.float64)
    Mr[:3, 3] = M3 @ center + M[:3, 3] - origin
    return ObjectState(Mr, np.linalg.inv(M3).T, np.asarray(origin, float), abs(det) ** (1.0 / 3.0))


_PLACEMENTS: "OrderedDict[bytes, ObjectState]" = OrderedDict()
PLACEMENTS = 1024
"""Placements :func:`placement` keeps (the most recently used)."""


def placement(pose: np.ndarray, center) -> ObjectState:
    """:func:`object_state` of ``pose`` and ``center``, remembered by their values: a still object's
    placement (a determinant, an inverse) is not worked out again every frame."""
    pose = np.asarray(pose, np.float64)
    center = np.asarray(center, np.float64)
    key = pose.tobytes() + center.tobytes()
    obj = _PLACEMENTS.get(key)
    if obj is not None:
        _PLACEMENTS.move_to_end(key)
        return obj
    obj = object_state(pose, center)
    for a in (obj.model, obj.normal_matrix, obj.origin):
        a.setflags(write=False)          # shared between frames: nobody may change it
    _PLACEMENTS[key] = obj
    while len(_PLACEMENTS) > PLACEMENTS:
        _PLACEMENTS.popitem(last=False)
    return obj


def bounding_sphere(frame: FrameState, node):
    """Object-space centre and radius of the object's surface this frame (its pose's, if posed)."""
    posed = frame.poses.get(node)
    if posed is not None:
        return posed.center, posed.radius
    return node.mesh_data.center, node.mesh_data.radius


def pixel_radius(frame: FrameState, pose: np.ndarray, node) -> float:
    """Radius in pixels of the object's fur-padded bounding sphere (for LOD)."""
    scale = furmath.uniform_scale(pose)
    center, radius = bounding_sphere(frame, node)
    c = frame.V @ pose @ np.append(center, 1.0)
    depth = max(-float(c[2]), 1e-12)
    radius = (radius + node.length_object) * scale
    return radius / depth * abs(float(frame.P[1, 1])) * 0.5 * frame.height
