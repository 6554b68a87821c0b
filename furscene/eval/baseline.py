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

from ..fur import furmath
from ..geometry.meshdata import MeshData
from ..fur.params import FurParams, ParameterError
from ..fur.sizes import check_size
from ..render.naive import LAYER_NAME, NaiveRenderer, layered_scene, release_pyrender_offscreen  # noqa: F401 (re-exported)

__all__ = ["METHOD", "LAYOUTS", "bake_layer_texture", "fur_value_grid", "build_naive_scene",
           "NaiveRenderer", "render_naive", "release_pyrender_offscreen"]

METHOD = "naive-pyrender"
"""The benchmark's name for this method."""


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
                      layout: str = "nodes"):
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
    value = fur_value_grid(params, int(texture_size))
    return layered_scene(mesh, params.layers, params.length * mesh.radius,
                         lambda k: bake_layer_texture(params, k / params.layers, texture_size, value),
                         width, height, mesh.radius * (1.0 + params.length), light_intensity, layout)


def render_naive(scene, width: int, height: int) -> np.ndarray:
    """Render the naive scene once with pyrender: (H, W, 4) float32 display-encoded RGBA."""
    with NaiveRenderer(width, height) as r:
        return r.render(scene)
