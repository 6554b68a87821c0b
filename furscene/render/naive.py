"""The pyrender part of the naive baseline: its layered scene and pyrender's own renderer.

:mod:`furscene.eval.baseline` bakes the layers' textures (the fur function)
and measures; building the pyrender scene from them and rendering it with
an unmodified ``pyrender.OffscreenRenderer`` is here, in the only layer that
imports pyrender.
"""
from __future__ import annotations

from typing import Callable

import numpy as np

from . import _gl_platform  # (EGL before pyrender loads OpenGL)
import pyrender
from pyrender.constants import RenderFlags

from . import _pyrender
from ..fur.sizes import check_size
from ..geometry.meshdata import MeshData
from .scene import default_light_pose, frame_camera

__all__ = ["LAYER_NAME", "layered_scene", "NaiveRenderer", "release_pyrender_offscreen"]

LAYER_NAME = "naive-layer{k}"


def layered_scene(mesh: MeshData, n_layers: int, length: float, texture: Callable[[int], np.ndarray],
                  width: int, height: int, radius: float, light_intensity: float = 3.0,
                  layout: str = "nodes") -> pyrender.Scene:
    """N copies of ``mesh``, copy k pushed out by ``k/N * length``, textured ``texture(k)``, blended.

    ``layout='nodes'``: one node per layer named ``naive-layer{k}``;
    ``'primitives'``: one node ``naive-layers`` holding the layers in order.
    The camera frames a sphere of ``radius`` around the mesh centre.
    """
    scene = pyrender.Scene(bg_color=(0.0, 0.0, 0.0, 0.0), ambient_light=(0.0, 0.0, 0.0))
    prims = []
    for k in range(n_layers):
        h = k / n_layers
        tex = pyrender.Texture(source=texture(k), source_channels="RGBA")
        # metallicFactor 0: pyrender's default (1) would have no diffuse at all
        material = pyrender.MetallicRoughnessMaterial(baseColorTexture=tex, alphaMode="BLEND",
                                                      metallicFactor=0.0, roughnessFactor=0.8)
        prims.append(pyrender.Primitive(positions=mesh.positions + (h * length) * mesh.normals,
                                        normals=mesh.normals, texcoord_0=mesh.fur_uvs, indices=mesh.faces,
                                        material=material))
    if layout == "nodes":
        for k, prim in enumerate(prims):
            scene.add(pyrender.Mesh([prim], name=LAYER_NAME.format(k=k)), name=LAYER_NAME.format(k=k))
    else:
        scene.add(pyrender.Mesh(prims, name="naive-layers"), name="naive-layers")
    camera, pose = frame_camera(mesh.center, radius, width, height)
    scene.add(camera, pose=pose, name="camera")
    scene.add(pyrender.DirectionalLight(color=np.ones(3), intensity=light_intensity),
              pose=default_light_pose(), name="light")
    return scene


def release_pyrender_offscreen(renderer: pyrender.OffscreenRenderer) -> None:
    """Free a ``pyrender.OffscreenRenderer`` without ending its display's other contexts (idempotent)."""
    _pyrender.release_offscreen(renderer)


class NaiveRenderer:
    """pyrender's own ``OffscreenRenderer``, released safely; usable as a context manager.

    ``render`` returns (H, W, 4) float32 display-encoded RGBA (pyrender's
    uint8 / 255), top row first.
    """

    def __init__(self, width: int, height: int, method: str = "naive-pyrender"):
        check_size(width, height)
        _gl_platform.require_egl()
        self.width, self.height = int(width), int(height)
        self.method = method
        self._r = pyrender.OffscreenRenderer(self.width, self.height)

    def render(self, scene: pyrender.Scene) -> np.ndarray:
        if self._r is None:
            raise RuntimeError("NaiveRenderer was deleted")
        color, _ = self._r.render(scene, flags=RenderFlags.RGBA)
        return np.asarray(color, np.float32) / np.float32(255.0)

    def delete(self) -> None:
        if self._r is not None:
            release_pyrender_offscreen(self._r)
            self._r = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.delete()

    def __repr__(self) -> str:
        return f"NaiveRenderer({self.width}x{self.height}, method={self.method!r})"
