"""The frame-time model: a linear cost per method over the work llvmpipe does, fitted on bench rows.

:func:`time_features` are its terms, :func:`fit_time_model` fits them
(non-negative least squares) on the report pattern's one-slab rows, and
:func:`predict_ms` prices a configuration.

What the terms do not price, the fur pattern, its resolved opacity, the
march's slab count and whether the strands' spacing follows the mesh's
hair scale (what the fur sample computes per step, how many shells the march
draws; the spacing mixes two lattice octaves), is keyed by what was
measured, as the error curves are (:func:`time_key`): each measured key stores two scales, one on the
terms that do not grow with N and one on those that do
(:func:`fit_time_keys`), fitted from rows timed right after a row of the
model's own key at the same mesh, size, N and draw path (the pair shares
the machine's load). A key never timed is priced by the nearest timed one
with a one-line note (:func:`nearest_time_key`). Blur, silhouette and
anti-aliasing have terms of their own, so they are no part of the key.
"""
from __future__ import annotations

from typing import Dict, Iterable, List, Optional

import numpy as np

from ..geometry.meshdata import MeshData
from .coverage import covered_pixels
from .curvekeys import _LOOK_WEIGHTS, _distance, base_method, method_name

__all__ = ["TIME_FEATURES", "FUR_FEATURES", "BASE_PATTERN", "time_features", "fit_time_model", "fit_time_keys",
           "SPACINGS", "time_key", "parse_time_key", "nearest_time_key", "predict_ms", "price_ms"]

TIME_FEATURES = ("const", "pixels", "px", "tris", "px_layers", "tri_layers", "layers",
                 "aa_px_layers", "fins_tris", "fins_px", "polygon_px", "blur_full",
                 "blur_edges")
"""Terms of the cost model, see :func:`time_features`."""

FUR_FEATURES = ("px_layers", "tri_layers", "layers", "aa_px_layers")
"""The terms that grow with N (a time key's second scale multiplies them, the first the others)."""
BASE_PATTERN = "report"
"""The pattern the terms are fitted on (:func:`fit_time_model`); other patterns are time keys."""
SPACINGS = ("uniform", "scale")
"""A time key's last field: the strands' lattice one octave everywhere, or following the hair scale
(:func:`furscene.fur.hairscale.spacing_follows_scale`: two octaves mixed where hair is shortened)."""
_TIME_WEIGHTS = dict(_LOOK_WEIGHTS, spacing=2.0)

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


def time_key(method: str, pattern: str, opacity: str, slabs: int = 1, spacing: str = "uniform") -> str:
    """What a frame time is keyed by beyond the terms: ``<method>/<pattern>/<opacity>/<spacing>``, the
    march's slabs in the method's name as the error curves' keys have them
    (``furscene-march-s3/strands/volume/uniform``), :data:`SPACINGS` the last field."""
    if spacing not in SPACINGS:
        raise ValueError(f"spacing must be one of {', '.join(SPACINGS)}, got {spacing!r}")
    return f"{method_name(base_method(method).split('-', 1)[1], slabs)}/{pattern}/{opacity}/{spacing}"


def parse_time_key(key: str) -> dict:
    """A time key's fields: ``method`` (without slabs), ``pattern``, ``opacity``, ``spacing``, ``slabs``;
    ValueError naming it."""
    from .curvekeys import _SLABS

    parts = str(key).split("/")
    if len(parts) != 4 or not parts[0].startswith("furscene-") or parts[3] not in SPACINGS:
        raise ValueError(f"time key {key!r} is not <method>/<pattern>/<opacity>/<{'|'.join(SPACINGS)}>")
    m = _SLABS.match(parts[0])
    return {"method": base_method(parts[0]), "pattern": parts[1], "opacity": parts[2], "spacing": parts[3],
            "slabs": int(m.group(2)) if m else 1, "blur": "none"}


def _row_time_key(row: dict) -> str:
    opts = row.get("options", {})
    slabs = int(opts.get("march_slabs", 1))
    m = base_method(row["method"])
    if m != row["method"]:
        slabs = int(row["method"].rsplit("-s", 1)[1])
    return time_key(m, opts.get("pattern", BASE_PATTERN), opts.get("opacity", "report"), slabs,
                    row.get("hair_spacing", "uniform"))


def _split(model_m: dict, x: np.ndarray) -> tuple:
    """(the terms that do not grow with N, those that do) of one frame under one method's model."""
    coef = np.asarray(model_m["coef"], float)
    fur = np.array([f in FUR_FEATURES for f in model_m["features"]])
    return float(x[~fur] @ coef[~fur]), float(x[fur] @ coef[fur])


def _pair_key(row: dict) -> tuple:
    opts = row.get("options", {})
    return (row.get("mesh"), row["width"], row["height"], int(row["layers"]), base_method(row["method"]),
            bool(opts.get("aa", True)), opts.get("silhouette", "none"), opts.get("blur", "none"))


def fit_time_keys(rows: Iterable[dict], model: Dict[str, dict]) -> Dict[str, dict]:
    """Fit each timed key's two scales against ``model`` (a copy of it with ``keys`` set is returned).

    A row of a key that is not one the model was fitted on (``fitted_on``) is
    paired with the row of the model's own key timed at the same mesh, size,
    N, draw path, anti-aliasing, silhouette and blur (the median of them, one
    of the same opacity first); its measured ratio to that row times the
    model's prediction for it is what the key's frame costs on the model's
    machine and load. Two non-negative scales, ``(a, b)`` with the frame at
    ``a * rest + b * fur`` (:data:`FUR_FEATURES` the fur part), are fitted
    by least squares on the relative error. Keys with no paired row are left
    out (priced by :func:`nearest_time_key`, with its note).
    """
    from scipy.optimize import nnls

    rows = [r for r in rows if r.get("ms_median") and r.get("error") is None
            and isinstance(r.get("method"), str) and base_method(r["method"]) in _FURSCENE_METHODS]
    out = {m: dict(v) for m, v in model.items()}
    base = {}
    for r in rows:
        m = base_method(r["method"])
        if m in out and _row_time_key(r) in _fitted_on(out[m], m):
            base.setdefault(_pair_key(r), []).append(r)
    targets: Dict[str, List[tuple]] = {}
    for r in rows:
        m = base_method(r["method"])
        key = _row_time_key(r)
        if m not in out or key in _fitted_on(out[m], m):
            continue
        pairs = base.get(_pair_key(r))
        if not pairs:
            continue
        same = [p for p in pairs if p.get("options", {}).get("opacity") == r.get("options", {}).get("opacity")]
        t_base = float(np.median([float(p["ms_median"]) for p in (same or pairs)]))
        x = _row_features(dict(r, method=m))
        rest, fur = _split(out[m], x)
        targets.setdefault(key, []).append((float(r["ms_median"]) / t_base * (rest + fur), rest, fur,
                                            float(r["ms_median"]) / t_base))
    for key, ts in sorted(targets.items()):
        m = parse_time_key(key)["method"]
        y = np.array([t[0] for t in ts])
        A = np.array([[t[1], t[2]] for t in ts]) / y[:, None]
        ab, _ = nnls(A, np.ones(len(y)))
        rel = (A @ ab) - 1.0
        keys = dict(out[m].get("keys") or {})
        keys[key] = {"scale": [float(ab[0]), float(ab[1])], "pairs": len(ts),
                     "rel_rms": float(np.sqrt(np.mean(rel ** 2))),
                     "ratio_median": float(np.median([t[3] for t in ts]))}
        out[m] = dict(out[m], keys=keys)
    return out


def _fitted_on(model_m: dict, method: str) -> List[str]:
    """The time keys a method's terms were fitted on (a model from before the keys: the report pattern's)."""
    got = model_m.get("fitted_on")
    if got:
        return list(got)
    return [time_key(method, BASE_PATTERN, o) for o in ("report", "volume")]


def nearest_time_key(model: Dict[str, dict], method: str, pattern: str, opacity: str,
                     slabs: int = 1, spacing: str = "uniform") -> tuple:
    """``(key, (a, b), note)``: the timed key nearest the one asked for draw path ``method``.

    The model's own keys (``fitted_on``) have scales (1, 1); measured ones
    (:func:`fit_time_keys`) their own. ``note`` is None when the asked key was
    timed, else one line naming both (distance as :func:`furscene.eval.curvekeys.nearest_look`'s).
    """
    m = base_method(method)
    if m not in model:
        raise ValueError(f"no time model for method {m!r} in the curves "
                         f"(have: {', '.join(sorted(model)) or 'none'})")
    slabs = int(slabs) if m == "furscene-march" else 1
    want_key = time_key(m, pattern, opacity, slabs, spacing)
    timed = {k: (1.0, 1.0) for k in _fitted_on(model[m], m)}
    for k, v in (model[m].get("keys") or {}).items():
        timed[k] = tuple(float(x) for x in v["scale"])
    if want_key in timed:
        return want_key, timed[want_key], None
    want = parse_time_key(want_key)
    best = min(sorted(timed), key=lambda k: _distance(want, parse_time_key(k), _TIME_WEIGHTS))
    return best, timed[best], (f"frame times of {want_key} were never measured: priced as {best}, the nearest "
                               "timed key (furscene bench --times measures them)")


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

    rows = list(rows)
    by_method: Dict[str, List[dict]] = {}
    for r in rows:
        if r.get("method") in _FURSCENE_METHODS and r.get("ms_median") and r.get("error") is None \
                and r.get("options", {}).get("pattern", BASE_PATTERN) == BASE_PATTERN:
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
                       "rows": len(rs), "rel_rms": float(np.sqrt(np.mean(rel ** 2))),
                       "fitted_on": sorted({_row_time_key(r) for r in rs})}
    return fit_time_keys(rows, out)


def price_ms(model: Dict[str, dict], method: str, mesh: MeshData, width: int, height: int, layers: int,
             aa: bool = True, silhouette: str = "none", blur: str = "none",
             covered_px: Optional[float] = None, *, pattern: str = BASE_PATTERN, opacity: str = "report",
             slabs: int = 1, spacing: str = "uniform") -> tuple:
    """``(ms, note)``: :func:`predict_ms` and the note of :func:`nearest_time_key` (None: the key was timed)."""
    key, (a, b), note = nearest_time_key(model, method, pattern, opacity, slabs, spacing)
    m = model[base_method(method)]
    if list(m["features"]) != list(TIME_FEATURES):
        raise ValueError(f"time model of {method!r} has features {m['features']}, expected {list(TIME_FEATURES)}")
    px = covered_pixels(mesh, width, height) if covered_px is None else covered_px
    x = time_features(base_method(method), mesh.n_faces, px, width, height, layers, aa, silhouette, blur)
    rest, fur = _split(m, x)
    return float(a * rest + b * fur), note


def predict_ms(model: Dict[str, dict], method: str, mesh: MeshData, width: int, height: int, layers: int,
               aa: bool = True, silhouette: str = "none", blur: str = "none",
               covered_px: Optional[float] = None, *, pattern: str = BASE_PATTERN, opacity: str = "report",
               slabs: int = 1, spacing: str = "uniform") -> float:
    """Predicted median frame time (ms) of one configuration from a fitted model: its terms, times the
    scales of its time key (:func:`time_key`: the pattern, the opacity, the march's slabs, the spacing) or of
    the nearest timed one (:func:`price_ms` gives the note too)."""
    return price_ms(model, method, mesh, width, height, layers, aa, silhouette, blur, covered_px,
                    pattern=pattern, opacity=opacity, slabs=slabs, spacing=spacing)[0]
