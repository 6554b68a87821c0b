"""The converged reference: the one recipe the bench, the tests and the docs scripts measure against.

Shells discretise a continuous fur volume: its image is approached with
very many shells and a pixel footprint far below a pixel. :func:`converged_reference` renders exactly that, for any
scene, with the caller's renderer.
"""
from __future__ import annotations

import numpy as np

from ..fur.params import FurParams

__all__ = ["REFERENCE_LAYERS", "REFERENCE_SUPERSAMPLE", "reference_params", "converged_reference"]

REFERENCE_LAYERS = 256
"""Shells of the converged reference."""
REFERENCE_SUPERSAMPLE = 4
"""The reference is rendered K x K larger and box-filtered down in linear light."""


def reference_params(params: FurParams, layers: int = REFERENCE_LAYERS) -> FurParams:
    """``params`` as the reference draws them: many instanced shells (that many at any view: no grazing
    boost), no silhouette fix, no LOD, aa on.

    Anti-aliasing on: it filters the hairs the 4 x 4 samples would still alias, so the
    reference sits nearer the pixel-averaged limit (and the shipped calibration used it).
    """
    return params.replace(layers=layers, draw="instanced", silhouette="none", aa=True, lod_error=0.0,
                          grazing_boost=1.0)


def converged_reference(renderer, scene, time: float = 0.0, layers: int = REFERENCE_LAYERS,
                        supersample: int = REFERENCE_SUPERSAMPLE) -> np.ndarray:
    """The converged image of ``scene``: every furry object with :func:`reference_params`, no blur.

    Parameters
    ----------
    renderer : furscene.OffscreenRenderer
        With ``msaa=0`` and ``color_format='rgba32f'`` (half floats round away
        what each of 256 thin shells adds); resized to the output size.
    scene : pyrender.Scene
        Its FurNodes' parameters and the renderer's blur are restored afterwards.
    time : float
        Scene time in seconds (the wind's phase).

    Returns
    -------
    (H, W, 4) float32
        Display-encoded RGBA, as :meth:`OffscreenRenderer.render_rgba`.
    """
    from ..render.scene import FurNode

    if getattr(renderer, "color_format", None) != "rgba32f" or getattr(renderer, "msaa", None) != 0:
        raise ValueError("the converged reference needs a renderer with msaa=0 and color_format='rgba32f', "
                         f"got msaa={getattr(renderer, 'msaa', None)!r}, "
                         f"color_format={getattr(renderer, 'color_format', None)!r}")
    nodes = [n for n in scene.nodes if isinstance(n, FurNode)]
    if not nodes:
        raise ValueError("the scene has no furry object (FurNode) to render a converged reference of")
    saved = [(n, n.params) for n in nodes]
    blur = renderer.blur
    try:
        for node, params in saved:
            node.params = reference_params(params, layers)
        renderer.blur = "none"
        return renderer.render_rgba(scene, time, supersample=supersample)
    finally:
        renderer.blur = blur
        for node, params in saved:
            node.params = params
