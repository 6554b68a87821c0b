"""Scenes of many furry objects for the benchmark's scale rows: k copies covering the same pixels.

:func:`multi_object_scene` puts ``k`` copies of a mesh on a square grid, each
scaled by ``0.8 / sqrt(k)`` of the mesh's radius, so the total area of their
discs (and the fur's pixels) is the same for 1, 10 or 100 objects: frame time
against k then measures what each object costs beyond its pixels.
"""
from __future__ import annotations

import math
from typing import List

import numpy as np

from ...fur.params import FurParams
from ...geometry.meshdata import MeshData

__all__ = ["multi_object_scene", "FILL"]

FILL = 0.8
"""Radius of the single object, as a fraction of half the framed square (k objects: FILL / sqrt(k))."""


def multi_object_scene(mesh: MeshData, params: FurParams, k: int, width: int, height: int,
                       light_intensity: float = 3.0):
    """``k`` furry copies of ``mesh`` (one FurNode each, shared mesh data) on a grid in one scene.

    Returns
    -------
    scene : pyrender.Scene
    nodes : list of FurNode
    """
    from ...render.scene import add_fur, default_scene, frame_camera

    if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or k < 1:
        raise ValueError(f"k must be an integer >= 1, got {k!r}")
    side = math.ceil(math.sqrt(k))
    cell = 2.0 / side
    scale = FILL / math.sqrt(k) / mesh.radius

    def pose(i: int) -> np.ndarray:
        x, y = i % side, i // side
        m = np.eye(4)
        m[:3, :3] *= scale
        m[:3, 3] = np.array([-1.0 + cell * (x + 0.5), 1.0 - cell * (y + 0.5), 0.0]) - scale * mesh.center
        return m

    # default_scene's light and background; its camera reframed on the grid (no pyrender here: eval)
    scene, first = default_scene(mesh, params, width, height, light_intensity=light_intensity)
    scene.set_pose(first, pose(0))
    nodes: List = [first] + [add_fur(scene, mesh, params, pose=pose(i), name=f"object{i}") for i in range(1, int(k))]
    framed, cam_pose = frame_camera(np.zeros(3), math.sqrt(2.0) * (1.0 + params.length * FILL), width, height)
    cam_node = scene.main_camera_node
    for attr in ("yfov", "aspectRatio", "znear", "zfar"):
        setattr(cam_node.camera, attr, getattr(framed, attr))
    scene.set_pose(cam_node, cam_pose)
    return scene, nodes
