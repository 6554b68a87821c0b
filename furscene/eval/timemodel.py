"""The frame-time model: a linear cost per method over the work llvmpipe does, fitted on bench rows.

:func:`time_features` are its terms, :func:`fit_time_model` fits them
(non-negative least squares), :func:`predict_ms` prices a configuration.
"""
from __future__ import annotations

from typing import Dict, Iterable, List, Optional

import numpy as np

from ..geometry.meshdata import MeshData
from .coverage import covered_pixels

__all__ = ["TIME_FEATURES", "time_features", "fit_time_model", "predict_ms"]

TIME_FEATURES = ("const", "pixels", "px", "tris", "px_layers", "tri_layers", "layers",
                 "aa_px_layers", "fins_tris", "fins_px", "polygon_px", "blur_full",
                 "blur_edges")
"""Terms of the cost model, see :func:`time_features`."""

_FURSCENE_METHODS = ("furscene-instanced", "furscene-layers", "furscene-march")
_BLURS = ("none", "full", "edges")


def time_features(method: str, n_faces: int, covered_px: float, width: int, height: int, layers: int,
                  aa: bool = True, silhouette: str = "none", blur: str = "none") -> np.ndarray:
    """The cost model's terms for one frame, (len(TIME_FEATURES),) float64.

    ``march`` draws the outer shell once, but its per-fragment loop runs
    N steps (``px_layers``) in every block of fragments llvmpipe shades
    for a triangle, however few of them the triangle covers, so small
    triangles cost it N steps each too (``tri_layers``); the other methods
    draw every shell's triangles. The per-layer term ``layers`` is the
    Python and driver work per draw call of ``draw='layers'``. The solid
    fur function (meshes without UVs) has no term of its own: the bunny,
    the only solid mesh the benchmark times, would give it its
    small-triangle cost (docs/NOTES.md, eval).
    """
    if method not in _FURSCENE_METHODS:
        raise ValueError(f"method must be one of {', '.join(_FURSCENE_METHODS)}, got {method!r}")
    if blur not in _BLURS:
        raise ValueError(f"blur must be one of {', '.join(_BLURS)}, got {blur!r}")
    N = float(layers)
    px, tris, pixels = float(covered_px), float(n_faces), float(width * height)
    f = {
        "const": 1.0, "pixels": pixels, "px": px, "tris": tris,
        "px_layers": px * N,
        "tri_layers": tris * N,
        "layers": N if method == "furscene-layers" else 0.0,
        "aa_px_layers": px * N if aa else 0.0,
        "fins_tris": tris if silhouette == "fins" else 0.0,
        "fins_px": px if silhouette == "fins" else 0.0,
        "polygon_px": px if silhouette == "polygon" else 0.0,
        "blur_full": pixels if blur == "full" else 0.0,
        "blur_edges": pixels if blur == "edges" else 0.0,
    }
    return np.array([f[k] for k in TIME_FEATURES])


def _row_features(row: dict) -> np.ndarray:
    opts = row.get("options", {})
    return time_features(row["method"], row["faces"], row["covered_px"], row["width"], row["height"],
                         row["layers"], aa=opts.get("aa", True), silhouette=opts.get("silhouette", "none"),
                         blur=opts.get("blur", "none"))


def fit_time_model(rows: Iterable[dict]) -> Dict[str, dict]:
    """Fit the cost model per method on timed benchmark rows.

    Non-negative least squares on the relative error (each row divided by
    its measured median), so fast and slow frames weigh alike; terms that
    never vary in the rows get weight 0.

    Parameters
    ----------
    rows : iterable of dict
        ``bench.json`` rows with ``method``, ``faces``, ``covered_px``,
        ``width``, ``height``, ``layers``, ``options`` and ``ms_median``.

    Returns
    -------
    dict
        ``{method: {"features": [...], "coef": [...], "rows": n, "rel_rms": r}}``
        with ``coef`` in ms per unit of each feature.
    """
    from scipy.optimize import nnls

    by_method: Dict[str, List[dict]] = {}
    for r in rows:
        if r.get("method") in _FURSCENE_METHODS and r.get("ms_median") and r.get("error") is None:
            by_method.setdefault(r["method"], []).append(r)
    out = {}
    for method, rs in sorted(by_method.items()):
        A = np.array([_row_features(r) for r in rs])
        b = np.array([float(r["ms_median"]) for r in rs])
        scale = np.where(A.max(axis=0) > 0, A.max(axis=0), 1.0)
        As = A / scale / b[:, None]
        coef_s, _ = nnls(As, np.ones(len(b)), maxiter=50 * A.shape[1])
        coef = coef_s / scale
        rel = (A @ coef) / b - 1.0
        out[method] = {"features": list(TIME_FEATURES), "coef": [float(c) for c in coef],
                       "rows": len(rs), "rel_rms": float(np.sqrt(np.mean(rel ** 2)))}
    return out


def predict_ms(model: Dict[str, dict], method: str, mesh: MeshData, width: int, height: int, layers: int,
               aa: bool = True, silhouette: str = "none", blur: str = "none",
               covered_px: Optional[float] = None) -> float:
    """Predicted median frame time (ms) of one configuration from a fitted model."""
    if method not in model:
        raise ValueError(f"no time model for method {method!r} in the curves "
                         f"(have: {', '.join(sorted(model)) or 'none'})")
    m = model[method]
    if list(m["features"]) != list(TIME_FEATURES):
        raise ValueError(f"time model of {method!r} has features {m['features']}, expected {list(TIME_FEATURES)}")
    px = covered_pixels(mesh, width, height) if covered_px is None else covered_px
    x = time_features(method, mesh.n_faces, px, width, height, layers, aa, silhouette, blur)
    return float(x @ np.asarray(m["coef"], float))
