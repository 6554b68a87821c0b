"""The level-of-detail policy calibrated by the benchmark: layers from the error curves.

:class:`CurvesLod` is what ``FurRenderer(lod=...)`` is given by default
(:func:`furscene.eval.renderers.make_renderer`): for an object whose fur-padded bounding sphere spans
``radius_px`` pixels it picks the fewest layers whose measured error meets
``FurParams.lod_error``.
"""
from __future__ import annotations

import math

import numpy as np

from . import quality

__all__ = ["CurvesLod", "default_lod"]


class CurvesLod:
    """Layers from :func:`furscene.eval.quality.default_curves` (or the curves given).

    The benchmark measured, at its own object size r_cal, the error of each
    N. What the layers resolve is their spacing in pixels, so an object
    r_px across needs the N that met the target at r_cal scaled by
    r_px / r_cal. At least 2, at most ``n_layers``. The curves are those of
    the object's own configuration (:func:`furscene.eval.quality.params_key`:
    pattern, draw path and slabs, opacity, aa, silhouette fix, blur); one
    never calibrated uses the nearest calibrated key, said once on stderr;
    all layers when the calibration has no curve.
    """

    def __init__(self, curves=None) -> None:
        self._curves = curves

    def curves(self):
        if self._curves is None:
            self._curves = quality.default_curves()
        return self._curves

    def layers(self, radius_px: float, params, blur: str, n_layers: int) -> int:
        try:
            curves = self.curves()
            key, note = quality.nearest_key(curves, quality.params_key(params, blur))
            if key is None:
                return n_layers
            quality.note_once(note and f"level of detail: {note}")
            radii = [c["radius_px"] for c in curves["curves"] if c["key"] == key]
            r_cal = float(np.exp(np.mean(np.log(radii))))
            n_cal = quality.lod_layers(r_cal, params.lod_error, curves, key=key)
        except (ValueError, OSError, KeyError):
            return n_layers
        return int(max(2, min(n_layers, math.ceil(n_cal * radius_px / r_cal))))

    def __repr__(self) -> str:
        return "CurvesLod()"


def default_lod() -> CurvesLod:
    """The policy furscene's public renderers, the CLI, the viewer and the bench use."""
    return CurvesLod()
