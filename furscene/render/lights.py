"""A pyrender scene's lights, read into the data the fur shaders (and the ground truth) take.

The pure parts (the limit, the cone factor, :class:`furscene.fur.lights.SceneLights`)
live in :mod:`furscene.fur.lights`; reading pyrender's light classes is here,
in the render layer, the only one that imports pyrender.
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np

from . import _gl_platform  # noqa: F401  (chooses the GL platform before pyrender loads OpenGL)
import pyrender

from ..fur.lights import MAX_LIGHTS, SceneLights

__all__ = ["scene_lights", "ordered_light_nodes", "PackedLights", "pack_lights"]


def ordered_light_nodes(scene) -> list:
    """The scene's light nodes in the order the shaders take them (by name, then id)."""
    return sorted(scene.light_nodes, key=lambda n: (n.name or "", id(n)))


def scene_lights(scene) -> SceneLights:
    """The first :data:`~furscene.fur.lights.MAX_LIGHTS` lights of ``scene`` by name, world space."""
    vecs, rads, spots, offsets = [], [], [], []
    for node in ordered_light_nodes(scene)[:MAX_LIGHTS]:
        light = node.light
        pose = scene.get_pose(node)
        dz = pose[:3, 2] / max(float(np.linalg.norm(pose[:3, 2])), 1e-30)
        if isinstance(light, pyrender.DirectionalLight):
            vecs.append([*dz, 0.0])
        else:
            vecs.append([*pose[:3, 3], 1.0])
        if isinstance(light, pyrender.SpotLight):
            ci, co = np.cos(light.innerConeAngle), np.cos(light.outerConeAngle)
            scale = 1.0 / max(0.001, ci - co)
            spots.append([*(-dz), scale])
            offsets.append(-co * scale)
        else:
            spots.append([0.0, 0.0, 0.0, 0.0])
            offsets.append(1.0)
        rads.append(np.asarray(light.color, float) * float(light.intensity))
    return SceneLights(np.asarray(vecs, float).reshape(-1, 4), np.asarray(rads, float).reshape(-1, 3),
                       np.asarray(spots, float).reshape(-1, 4), np.asarray(offsets, float).reshape(-1))


class PackedLights(NamedTuple):
    """The lights as uniform arrays of MAX_LIGHTS entries (zero past ``count``)."""

    count: int
    vec: np.ndarray      # (MAX_LIGHTS, 4) float64: point-light positions stay float64 until made relative
    radiance: np.ndarray  # (MAX_LIGHTS, 3) float32
    spot: np.ndarray     # (MAX_LIGHTS, 4) float32
    offset: np.ndarray   # (MAX_LIGHTS,) float32
    dropped: int         # lights of the scene past MAX_LIGHTS (not lit)


def pack_lights(scene) -> PackedLights:
    """The scene's lights packed for the shaders, with how many were past the limit."""
    lights = scene_lights(scene)
    n = lights.count
    vec = np.zeros((MAX_LIGHTS, 4), np.float64)
    rad = np.zeros((MAX_LIGHTS, 3), np.float32)
    spot = np.zeros((MAX_LIGHTS, 4), np.float32)
    offset = np.ones(MAX_LIGHTS, np.float32)
    vec[:n], rad[:n], spot[:n], offset[:n] = lights.vec, lights.radiance, lights.spot, lights.offset
    return PackedLights(n, vec, rad, spot, offset, max(0, len(scene.light_nodes) - n))
