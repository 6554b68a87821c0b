"""The baseline a pyrender user would write without furscene: ``naive-pyrender``.

N transparent copies of the mesh, copy k pushed out along the vertex
normals by ``k/N * L``, each with the report's fur function for its height
baked into its own RGBA texture (alpha = ``fur_alpha(value(s, t), k/N)``,
colour a grey ramp from the base to the tip colour), drawn with pyrender's
own ``MetallicRoughnessMaterial(alphaMode='BLEND')``, shader and
``OffscreenRenderer``. One ``pyrender.Mesh`` per layer, each its own node.

What the naive user gets, and the benchmark measures as it is:

* pyrender 0.1.45 never counts a texture's alpha as transparency
  (``Texture._is_transparent`` starts False, so it is never computed), so
  the layers are drawn in its opaque pass, still blended as
  ``alphaMode='BLEND'`` asks. It sorts them by the distance of their
  pose's origin from the camera; every layer sits at the same pose, so the
  order is that of a ``set`` of nodes (memory addresses): undefined, not
  inside-out, and it can change from run to run;
* pyrender writes depth for blended meshes too, so a layer drawn before a
  lower one hides it wherever the two overlap, transparent texels included:
  with the order above most of the fur disappears.

``layout="primitives"`` is the same user's fix once they see that: one
``pyrender.Mesh`` whose N primitives pyrender draws in list order, inside
out, so every layer is drawn over the one beneath it (still pyrender only).
Either way:

* no noise, no wind, no tilted normals, pyrender's PBR lighting and its
  4x MSAA; textures are mipmapped, so distant hairs blur to their mean;
* pyrender blends alpha with ``GL_SRC_ALPHA`` too, so the image's alpha is
  not coverage (it drifts towards the last layers' alpha): compare colour.
"""
from __future__ import annotations

from typing import Optional

import numpy as np

from ..render import _gl_platform  # (EGL before pyrender loads OpenGL)
import pyrender
from pyrender.constants import RenderFlags

from ..render import _pyrender
from ..fur import furmath
from ..geometry.meshdata import MeshData
from ..fur.params import FurParams, ParameterError
from ..fur.sizes import check_size
from ..render.scene import default_light_pose, frame_camera

__all__ = ["METHOD", "LAYOUTS", "bake_layer_texture", "fur_value_grid", "build_naive_scene",
           "NaiveRenderer", "render_naive", "release_pyrender_offscreen"]

METHOD = "naive-pyrender"
"""The benchmark's name for this method."""

LAYER_NAME = "naive-layer{k}"


def _srgb_encode(c: np.ndarray) -> np.ndarray:
    """Linear [0, 1] to sRGB, the inverse of pyrender's ``srgb_to_linear`` for textures."""
    c = np.clip(np.asarray(c, float), 0.0, 1.0)
    return np.where(c <= 0.0031308, 12.92 * c, 1.055 * c ** (1.0 / 2.4) - 0.055)


def bake_layer_texture(params: FurParams, h: float, size: int = 1024,
                       value: Optional[np.ndarray] = None) -> np.ndarray:
    """The RGBA texture of the layer at normalised height h, over uv in [0, 1]^2.

    Parameters
    ----------
    params : FurParams
        frequency, softness, base_color and tip_color are used.
    h : float
        Layer height in [0, 1] (0: the skin, fully opaque).
    size : int
        Texture side in texels.
    value : (size, size) float, optional
        The fur value x of every texel, if already computed (it is the same
        on every layer).

    Returns
    -------
    (size, size, 4) uint8
        Row 0 is the top (t = 1): pyrender flips a texture's rows on upload.
    """
    if value is None:
        value = fur_value_grid(params, size)
    alpha = furmath.fur_alpha(value, h, params.softness)
    grey = np.asarray(params.base_color, float) + h * (np.asarray(params.tip_color, float)
                                                       - np.asarray(params.base_color, float))
    rgb = np.round(_srgb_encode(grey) * 255.0).astype(np.uint8)
    tex = np.empty(value.shape + (4,), np.uint8)
    tex[..., :3] = rgb
    tex[..., 3] = np.round(np.clip(alpha, 0.0, 1.0) * 255.0).astype(np.uint8)
    return tex


def fur_value_grid(params: FurParams, size: int) -> np.ndarray:
    """(size, size) fur value x at texel centres, row 0 at t = 1."""
    s = (np.arange(size) + 0.5) / size
    t = 1.0 - (np.arange(size) + 0.5) / size
    S, T = np.meshgrid(s, t)
    return furmath.fur_value_uv(S, T, params.frequency)[0]


LAYOUTS = ("nodes", "primitives")


def build_naive_scene(mesh: MeshData, params: FurParams, width: int, height: int,
                      texture_size: int = 1024, light_intensity: float = 3.0,
                      layout: str = "nodes") -> pyrender.Scene:
    """The naive furry scene: N offset, textured, blended copies of ``mesh``.

    Camera, light and background are those of
    :func:`furscene.render.scene.default_scene` for the same mesh and parameters.

    Parameters
    ----------
    mesh : MeshData
        The base mesh (its texture coordinates carry the fur).
    params : FurParams
        ``layers`` (N), ``length``, ``frequency``, ``softness`` and the
        colours are used; the rest are furscene features the naive user
        does not have.
    width, height : int
        Image size (for the camera's aspect ratio).
    texture_size : int
        Side of each layer's texture in texels (1024: about 10 texels per
        hair period at the default frequency on the sphere's UV range).
    light_intensity : float
        Of the directional light (default_scene's default).
    layout : {'nodes', 'primitives'}
        'nodes': one mesh node per layer (the naive result, undefined
        order); 'primitives': one node whose mesh holds the layers as
        primitives, inside out.

    Returns
    -------
    pyrender.Scene
        With N mesh nodes named ``naive-layer{k}`` ('nodes') or one named
        ``naive-layers`` ('primitives'), a camera and a light.
    """
    if not isinstance(mesh, MeshData):
        raise ParameterError(f"mesh must be a furscene MeshData, got {type(mesh).__name__}")
    if not isinstance(params, FurParams):
        raise ParameterError(f"params must be FurParams, got {type(params).__name__}")
    if isinstance(texture_size, bool) or not isinstance(texture_size, (int, np.integer)) \
            or not 1 <= texture_size <= 8192:
        raise ParameterError(f"texture_size must be an integer in [1, 8192], got {texture_size!r}")
    check_size(width, height)
    if layout not in LAYOUTS:
        raise ParameterError(f"layout must be one of {', '.join(LAYOUTS)}, got {layout!r}")
    N = params.layers
    L = params.length * mesh.radius
    value = fur_value_grid(params, int(texture_size))
    scene = pyrender.Scene(bg_color=(0.0, 0.0, 0.0, 0.0), ambient_light=(0.0, 0.0, 0.0))
    prims = []
    for k in range(N):
        h = k / N
        texture = pyrender.Texture(source=bake_layer_texture(params, h, texture_size, value),
                                   source_channels="RGBA")
        # metallicFactor 0: pyrender's default (1) would have no diffuse at all
        material = pyrender.MetallicRoughnessMaterial(baseColorTexture=texture, alphaMode="BLEND",
                                                      metallicFactor=0.0, roughnessFactor=0.8)
        prims.append(pyrender.Primitive(positions=mesh.positions + (h * L) * mesh.normals,
                                        normals=mesh.normals, texcoord_0=mesh.uvs, indices=mesh.faces,
                                        material=material))
    if layout == "nodes":
        for k, prim in enumerate(prims):
            scene.add(pyrender.Mesh([prim], name=LAYER_NAME.format(k=k)), name=LAYER_NAME.format(k=k))
    else:
        scene.add(pyrender.Mesh(prims, name="naive-layers"), name="naive-layers")
    camera, pose = frame_camera(mesh.center, mesh.radius * (1.0 + params.length), width, height)
    scene.add(camera, pose=pose, name="camera")
    scene.add(pyrender.DirectionalLight(color=np.ones(3), intensity=light_intensity),
              pose=default_light_pose(), name="light")
    return scene


def release_pyrender_offscreen(renderer: pyrender.OffscreenRenderer) -> None:
    """Free a ``pyrender.OffscreenRenderer`` without ending the process's EGL display.

    pyrender's own ``delete()`` calls ``eglTerminate`` on the EGL display
    every context of the process shares, which kills all other contexts
    (furscene's renderers, the test session's). This reaches into
    pyrender's private ``_platform`` and ``_renderer`` to free its GL
    objects and destroy only its own context (see
    :func:`furscene.render._pyrender.egl_release`). Idempotent.
    """
    platform = getattr(renderer, "_platform", None)
    if platform is None:
        return
    platform.make_current()
    renderer._renderer.delete()
    _pyrender.egl_release(platform)
    renderer._platform = None
    renderer._renderer = None


class NaiveRenderer:
    """pyrender's own ``OffscreenRenderer``, released safely; usable as a context manager.

    ``render`` returns (H, W, 4) float32 display-encoded RGBA (pyrender's
    uint8 / 255), top row first.
    """

    def __init__(self, width: int, height: int):
        check_size(width, height)
        _gl_platform.require_egl()
        self.width, self.height = int(width), int(height)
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
        return f"NaiveRenderer({self.width}x{self.height}, method={METHOD!r})"


def render_naive(scene: pyrender.Scene, width: int, height: int) -> np.ndarray:
    """Render the naive scene once with pyrender: (H, W, 4) float32 display-encoded RGBA."""
    with NaiveRenderer(width, height) as r:
        return r.render(scene)
