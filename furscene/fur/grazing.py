"""More layers where an object is seen at a grazing angle: the layer count from the view.

The shells slice the fur at N heights; the view ray crosses a slab of height L / N over a lateral
run of about L / (N |n . v|), so at a grazing view the slabs show as slices (stacked sheets, bands)
unless N grows as |n . v| falls. The renderer measures, per object and frame, the mean |n . v| over
the pixels the object covers (:func:`furscene.geometry.viewcos.visible_mean_cos`: a sphere 2/3, a
face seen 15 degrees above it about 0.26 to 0.31 from close) and draws

    N' = round(N * min(boost, GRAZING_COS / mean))   where mean < GRAZING_COS, else N

with ``boost`` :attr:`FurParams.grazing_boost`. Objects seen at least as squarely as a surface 30
degrees above the view keep N (a sphere, the teapot, the bunny from their default cameras: 0.67 to
0.70), so the default frames cost nothing more. The count is a continuous function of the view
(no threshold to flicker about); the renderer holds an object's last count until the view asks for
6 % more or fewer (:attr:`furscene.render.objects.LodLayers.HOLD`), and the volume opacity keeps
the fur's look the same at any layer count, so a moving view changes it seldom and without a pop.
"""
from __future__ import annotations

from typing import Optional

from .schema import SCHEMA

__all__ = ["GRAZING_COS", "MAX_LAYERS", "acts", "view_layers"]

GRAZING_COS = 0.5
"""The mean |n . v| below which an object gets more layers (a plane seen 30 degrees above it)."""
MAX_LAYERS = next(p.high for p in SCHEMA if p.name == "layers")
"""No view draws more layers than ``--layers`` may ask for (its bound on the instances of a draw)."""


def acts(params) -> bool:
    """Whether the view may change ``params``' layer count: a boost above 1, the volume opacity (the
    report's plain alpha would thicken the fur with every layer added) and a draw path whose layer
    count is a number (instanced shells, the march; ``draw='layers'`` has a node per layer)."""
    return params.grazing_boost > 1.0 and params.opacity_mode == "volume" and params.draw != "layers"


def view_layers(n_layers: int, mean_cos: Optional[float], boost: float) -> int:
    """The layers an object drawn with ``n_layers`` head-on gets at a visible mean |n . v| of
    ``mean_cos`` (None: not known, ``n_layers``), at most ``boost`` times as many and
    :data:`MAX_LAYERS`."""
    n = int(n_layers)
    if mean_cos is None or not mean_cos < GRAZING_COS or boost <= 1.0 or n < 2:
        return n
    factor = min(float(boost), GRAZING_COS / max(float(mean_cos), 1e-6))
    return max(n, min(int(MAX_LAYERS), int(round(n * factor))))
