"""Automatic quality: layers and options chosen from curves the benchmark measured.

``furscene bench`` measures, on the machine it runs on, the error (mean FLIP
against the converged reference) of each configuration at each layer count
N, and the frame time of many configurations. :func:`build_curves` turns
that into a small JSON document (``quality_curves.json``; the copy in
``assets/`` is what :func:`default_curves` loads), reused as it is: nothing
is re-measured at render time.

Two predictions come out of it, for a mesh framed by
:func:`furscene.render.scene.default_scene` at ``width x height``:

* **time**, from a linear cost model per method, fitted by non-negative
  least squares on relative error over every timed row of the benchmark
  (:func:`fit_time_model`); its terms (:func:`time_features`) are the work
  llvmpipe does: a constant, the image's pixels (clear, resolve), the
  object's covered pixels (skin) and triangles, covered pixels x N (shell
  fragments, or march steps per fragment) and triangles x N (shell
  vertices, or the march's steps in each triangle's partly covered fragment
  blocks), with N-scaled terms for anti-aliasing and per-pixel or
  per-triangle terms for fins, the polygon and the two blurs. The covered
  pixels are estimated without rendering (:func:`covered_pixels`: the outer
  shell's surface sampled and projected by the default camera).
* **error**, from the measured curve of the same configuration (its key,
  :mod:`furscene.eval.curvekeys`: draw path and slabs, pattern, opacity,
  anti-aliasing, silhouette, blur) at the same N; a look never calibrated
  is priced with the nearest calibrated one, and a note says which. The mean FLIP of
  an image is, to first order, the object's own error times the fraction of
  the image it covers (the background has none), so each measured point is
  stored as an *object error* ``flip / coverage`` and predicted back as
  ``object_error x coverage`` of the new scene. Two things change the
  object error: how many pixels a hair spans, and the mesh (its outline
  and its curvature). So each
  calibrated mesh gets a *mesh factor* per draw path, the geometric mean
  ratio of its object errors to the sphere's at the same configuration, N
  and size (a mesh is not as much harder for the shells as for the march);
  the curves of all meshes, divided by their factors, are averaged with
  weights that fall with the distance in log projected radius (a
  Gaussian, sigma = ln 2: a curve measured at twice the radius weighs
  0.61), and the result is multiplied by the new mesh's factor: its own
  if it was calibrated (matched by :func:`geometry_id`, at any size), 1
  for a sphere, and the geometric mean of the calibrated non-sphere meshes'
  factors for a mesh never seen. Only measured N are candidates: nothing
  is extrapolated in N. ``draw='layers'`` is never chosen (it draws the
  same image as 'instanced', more slowly).

The error targets of :func:`choose` and :func:`lod_layers` are whole-image
mean FLIP (what ``bench.json``'s ``flip`` column holds): the level of
detail gives a small object the fewest layers whose share of the image's
error stays under the target.

Predictions hold for the fur parameters the benchmark used (the defaults
but for the key's fields); a different frequency or length changes both
error and time. The pattern, its opacity and the march's slabs scale the
time model's terms by what ``furscene bench --times`` measured for them
(:mod:`furscene.eval.timemodel`; docs/quality.md).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Dict, List, Optional, Tuple

import numpy as np

from ..geometry.meshdata import MeshData
from ..fur.hairscale import spacing_follows_scale
from ..fur.params import FurParams
from ..fur.sizes import check_size as _check_size
# re-exported: the calibration's screen terms and cost model live in their own modules
from .curves import CURVES_FILE, FORMAT, _check_curves, default_curves, load_curves
from .coverage import covered_pixels, geometry_id, is_sphere, projected_radius_px
from .timemodel import (_BLURS, _FURSCENE_METHODS, TIME_FEATURES, fit_time_keys, fit_time_model, predict_ms,
                        price_ms, time_features, time_key)
from .calibration import CALIBRATE_COMMAND, time_model_for
from .timemodel import _row_features  # noqa: F401  (the tests build rows with it)
from .curvekeys import (KEY_FIELDS, LOOK_FIELDS, base_method, config_key, method_name, nearest_key, nearest_look,
                        note_once, params_key, parse_key)

__all__ = ["CURVES_FILE", "FORMAT", "TIME_FEATURES", "Choice", "default_curves", "load_curves",
           "projected_radius_px", "covered_pixels", "is_sphere", "geometry_id", "mesh_factor",
           "time_features", "fit_time_model", "fit_time_keys", "time_key", "price_ms", "add_time_keys",
           "predict_ms", "build_curves", "cross_validated_margin", "predict_error", "candidates", "choose_config", "choose",
           "lod_layers", "config_key", "parse_key", "params_key", "method_name", "base_method", "nearest_look",
           "nearest_key", "note_once", "KEY_FIELDS", "LOOK_FIELDS"]

RADIUS_SIGMA = math.log(2.0)
"""Width (in ln projected radius) of the weights that average curves across sizes."""
SIZE_RANGE = 2.0
""":func:`candidates` offers a configuration at most this factor (projected radius) below a size it was
measured at: the calibration's sizes are this far apart, the step its margin validates. Larger sizes
are always offered: the object error falls as the object grows, so a smaller size's curve over-predicts."""


# ------------------------------------------------------------------ error curves
def _row_key(row: dict) -> str:
    opts = row.get("options", {})
    return config_key(row["method"], opts.get("opacity", "report"), opts.get("aa", True),
                      opts.get("silhouette", "none"), opts.get("blur", "none"),
                      pattern=opts.get("pattern", "report"))


def build_curves(bench: dict, time_from: Optional[dict] = None) -> dict:
    """The calibration document from a ``bench.json`` dict.

    Error points are the rows with a ``flip`` against a converged
    reference (``reference`` starting with ``converged/``), keyed by
    :func:`config_key` (each pattern, draw path, slab count, opacity, aa,
    silhouette fix and blur its own curve); every timed furscene row feeds
    the time model, unless ``time_from`` (a calibration document) is given:
    then its time model, renderer and machine are kept (the error curves
    of ``furscene bench --curves``, whose rows are drawn once, not timed),
    and the run that measured the curves is under ``curves_run``.

    Returns
    -------
    dict
        ``{"format", "renderer", "machine", "time_model", "curves"}``;
        ``curves`` is a list of ``{"key", "mesh", "width", "height",
        "radius_px", "coverage", "layers": [...], "flip": [...],
        "object_error": [...]}``, one per (configuration, mesh, size).
    """
    rows = [r for r in bench.get("rows", []) if r.get("error") is None]
    groups: Dict[Tuple[str, str, int, int], List[dict]] = {}
    for r in rows:
        method = r.get("method")
        if not isinstance(method, str) or base_method(method) not in _FURSCENE_METHODS or r.get("flip") is None:
            continue
        if not str(r.get("reference", "")).startswith("converged/"):
            continue
        groups.setdefault((_row_key(r), r["mesh"], r["width"], r["height"]), []).append(r)
    curves = []
    geometry = {}
    for (key, mesh, w, h), rs in sorted(groups.items()):
        rs = sorted(rs, key=lambda r: r["layers"])
        cov = float(rs[0]["covered_px"]) / (w * h)
        geometry.setdefault(mesh, rs[0].get("geometry_id"))
        curves.append({
            "key": key, "mesh": mesh, "width": w, "height": h,
            "radius_px": float(rs[0]["radius_px"]), "coverage": cov,
            "layers": [int(r["layers"]) for r in rs],
            "flip": [float(r["flip"]) for r in rs],
            "object_error": [float(r["flip"]) / max(cov, 1e-9) for r in rs],
        })
    # the cost model prices one object: the many-object scale rows have no term for the count
    timed = [r for r in bench.get("rows", []) + bench.get("scaling", {}).get("rows", [])
             if r.get("error") is None and r.get("objects", 1) == 1]
    doc = {"format": FORMAT, "renderer": bench.get("renderer"), "machine": bench.get("machine")}
    if time_from is None:
        doc["time_model"] = fit_time_model(timed)
    else:
        time_from = _check_curves(time_from)
        doc.update(renderer=time_from.get("renderer"), machine=time_from.get("machine"),
                   time_model=time_from["time_model"])
        doc["curves_run"] = {"plan": bench.get("plan"), "renderer": bench.get("renderer"),
                             "machine": bench.get("machine"), "seconds": bench.get("seconds")}
        if time_from.get("times_run"):   # the run that timed the time keys (furscene bench --times)
            doc["times_run"] = time_from["times_run"]
    doc.update(mesh_factors=_mesh_factors(curves, geometry), curves=curves)
    doc["error_margin"] = cross_validated_margin(doc)
    return doc


def add_time_keys(doc: dict, bench: dict) -> dict:
    """A copy of calibration ``doc`` whose time model has the keys :func:`fit_time_keys` fits from the
    paired rows of ``bench`` (``furscene bench --times``); its run is recorded under ``times_run``."""
    doc = _check_curves(doc)
    rows = [r for r in bench.get("rows", []) if r.get("error") is None]
    model = fit_time_keys(rows, doc["time_model"])
    return dict(doc, time_model=model,
                times_run={"plan": bench.get("plan"), "renderer": bench.get("renderer"),
                           "machine": bench.get("machine"), "seconds": bench.get("seconds")})


def cross_validated_margin(curves: dict, quantile: float = 0.9) -> dict:
    """How far measured error runs above the prediction at a size it was not calibrated at.

    Each curve (one configuration, mesh and size) is predicted from the
    curves of the other sizes alone (every mesh's curve at its size left
    out, its own mesh's factor kept, within :data:`SIZE_RANGE` as
    :func:`candidates` predicts) at every N it measured; the ``quantile`` of
    measured / predicted over all those points is the margin
    :func:`choose_config` divides an error target by, so a target is met
    that often on a scene of another size.
    """
    ratios = []
    all_curves = curves["curves"]
    for c in all_curves:
        others = dict(curves, curves=[o for o in all_curves
                                      if not math.isclose(o["radius_px"], c["radius_px"], rel_tol=1e-6)])
        f = _factor_of((curves.get("mesh_factors") or {}).get(c["mesh"], {}), parse_key(c["key"])["method"])
        for n, v in zip(c["layers"], c["object_error"]):
            pred = predict_error(others, c["key"], n, c["radius_px"], object_error=True, factor=f,
                                 size_range=SIZE_RANGE)
            if pred is not None and pred > 0 and v > 0:
                ratios.append(v / pred)
    if not ratios:
        return {"factor": 1.0, "quantile": quantile, "points": 0}
    r = np.asarray(ratios)
    return {"factor": float(max(1.0, np.quantile(r, quantile))), "quantile": quantile, "points": int(r.size),
            "median_ratio": float(np.median(r)), "max_ratio": float(r.max())}


def _mesh_factors(curves: List[dict], geometry: Dict[str, Optional[str]]) -> Dict[str, dict]:
    """Per calibrated mesh: geometric mean ratio of its object errors to the sphere's, over all its
    points and per draw path (``by_method``: a mesh is not as much harder for every path)."""
    points: Dict[str, Dict[tuple, float]] = {}
    for c in curves:
        for n, v in zip(c["layers"], c["object_error"]):
            points.setdefault(c["mesh"], {})[(c["key"], n, c["width"], c["height"])] = v
    base = points.get("sphere", {})
    out = {}
    for mesh, pts in points.items():
        logs = {k: math.log(v / base[k]) for k, v in pts.items() if k in base and v > 0 and base[k] > 0}
        by_method: Dict[str, List[float]] = {}
        for k, lg in logs.items():
            by_method.setdefault(base_method(parse_key(k[0])["method"]), []).append(lg)
        out[mesh] = {"geometry_id": geometry.get(mesh),
                     "factor": math.exp(float(np.mean(list(logs.values())))) if logs else 1.0,
                     "points": len(logs), "sphere": mesh == "sphere",
                     "by_method": {m: {"factor": math.exp(float(np.mean(v))), "points": len(v)}
                                   for m, v in sorted(by_method.items())}}
    return out


def _factor_of(entry: dict, method: Optional[str]) -> float:
    """A mesh_factors entry's factor for draw path ``method`` (its own when measured, else the overall)."""
    own = (entry.get("by_method") or {}).get(base_method(method)) if method else None
    return float(own["factor"] if own and own.get("points") else entry.get("factor", 1.0))


def mesh_factor(curves: dict, mesh: MeshData, method: Optional[str] = None) -> float:
    """How much harder than the sphere ``mesh`` is, from the calibration (see the module docstring);
    with ``method``, for that draw path (the factor measured for it, else the mesh's overall one)."""
    factors = curves.get("mesh_factors") or {}
    gid = geometry_id(mesh)
    for f in factors.values():
        if f.get("geometry_id") == gid:
            return _factor_of(f, method)
    if is_sphere(mesh):
        return 1.0
    others = [_factor_of(f, method) for f in factors.values() if not f.get("sphere") and f.get("points")]
    return float(math.exp(np.mean(np.log(others)))) if others else 1.0


def predict_error(curves: dict, key: str, layers: int, radius_px: float, coverage: float = 1.0,
                  object_error: bool = False, factor: float = 1.0,
                  size_range: Optional[float] = None) -> Optional[float]:
    """Predicted mean FLIP of configuration ``key`` at N = ``layers``, or None if never measured.

    Parameters
    ----------
    curves : dict
        A calibration document.
    key : str
        :func:`config_key` of the configuration.
    layers : int
        N; only measured values count.
    radius_px : float
        Projected radius of the new scene's bounding sphere (pixels).
    coverage : float
        Fraction of the image the object covers.
    object_error : bool
        Return the object error (mean over the object's pixels) instead.
    factor : float
        The new mesh's factor (:func:`mesh_factor`); each curve is first
        divided by its own mesh's factor.
    size_range : float, optional
        Use only curves measured at most this factor above ``radius_px`` (None
        if there are none; see :data:`SIZE_RANGE`); None: every curve, a far
        one with a small weight.
    """
    if not radius_px > 0:
        raise ValueError(f"radius_px must be > 0, got {radius_px!r}")
    factors = curves.get("mesh_factors") or {}
    method = parse_key(key)["method"]
    num = den = 0.0
    for c in curves["curves"]:
        if c["key"] != key or layers not in c["layers"]:
            continue
        if size_range is not None and c["radius_px"] > radius_px * size_range * (1.0 + 1e-9):
            continue
        v = c["object_error"][c["layers"].index(layers)] / _factor_of(factors.get(c["mesh"], {}), method)
        w = math.exp(-0.5 * (math.log(radius_px / c["radius_px"]) / RADIUS_SIGMA) ** 2)
        w = max(w, 1e-12)  # a far-off curve still answers when it is the only one
        num += w * v
        den += w
    if den == 0.0:
        return None
    obj = num / den * factor
    return float(obj if object_error else obj * coverage)


# ------------------------------------------------------------------ choosing
@dataclass(frozen=True)
class Choice:
    """A configuration :func:`choose_config` picked, with its predictions."""

    params: FurParams
    blur: str
    predicted_ms: Optional[float]
    """None when the GL renderer has no time calibration (:mod:`furscene.eval.calibration`)."""
    predicted_error: float
    key: str
    """The calibrated key that priced it (:func:`config_key`)."""
    note: Optional[str] = None
    """Set when that key is not the configuration's own (never calibrated): which key priced it."""
    time_note: Optional[str] = None
    """Set when its frame time's key (:func:`time_key`: pattern, opacity, slabs) was never timed: which
    timed key priced it."""

    def __str__(self) -> str:
        p = self.params
        ms = "time uncalibrated" if self.predicted_ms is None else f"{self.predicted_ms:.1f} ms"
        slabs = f" slabs={p.march_slabs}" if p.draw == "march" and p.march_slabs > 1 else ""
        return (f"draw={p.draw}{slabs} layers={p.layers} pattern={p.pattern} opacity={p.opacity_mode} "
                f"aa={'on' if p.aa else 'off'} silhouette={p.silhouette} blur={self.blur}: predicted {ms}, "
                f"FLIP {self.predicted_error:.4f}")


def _time_model(curves: Optional[dict], renderer) -> Optional[dict]:
    """The time model for ``renderer`` (a GL renderer string or a renderer with ``renderer_name``).

    Given curves and no renderer: the curves' own model (the caller's
    calibration). Otherwise the one recorded for that renderer
    (:func:`furscene.eval.calibration.time_model_for`), None with a
    one-time warning when there is none.
    """
    if renderer is None and curves is not None:
        return curves["time_model"]
    name = getattr(renderer, "renderer_name", renderer)
    return time_model_for(name, shipped=curves)


def candidates(params: FurParams, mesh: MeshData, width: int, height: int, curves: Optional[dict] = None,
               blur: str = "none", renderer=None) -> List[Choice]:
    """Every calibrated configuration for this scene, with predicted time and error.

    The look is the caller's (:data:`LOOK_FIELDS`: the pattern, the opacity
    mode, the blur and the march's slabs change what the fur looks like);
    draw, N, anti-aliasing and silhouette vary over what the curves hold for
    that look. A draw path whose curves never measured that look is priced
    with its nearest calibrated look (:func:`nearest_look`), each such
    choice carrying the note that says which; when another draw path
    measured the asked look, only with another slab count of the march. The report's polygon is
    offered only for a sphere, ``draw='layers'`` never (the same image as
    'instanced', slower), and a configuration not far below the sizes it
    was measured at (:data:`SIZE_RANGE`). Times come from
    :func:`_time_model` for ``renderer``, priced with the look's time key
    (:func:`time_key`: the pattern, its opacity, the march's slabs and whether the
    strands' spacing follows the mesh's hair scale), or the
    nearest timed one with ``time_note`` saying so; without a model,
    ``predicted_ms`` is None for every candidate.
    """
    doc = None if curves is None else _check_curves(curves)
    time_model = _time_model(doc, renderer)
    curves = default_curves() if doc is None else doc
    _check_size(width, height)
    if blur not in _BLURS:
        raise ValueError(f"blur must be one of {', '.join(_BLURS)}, got {blur!r}")
    radius = projected_radius_px(mesh, width, height, params.length)
    px = covered_pixels(mesh, width, height, params.length)
    cov = px / (width * height)
    sphere = is_sphere(mesh)
    spacing = "scale" if spacing_follows_scale(params, mesh) else "uniform"
    looks = {}
    for method in ("furscene-instanced", "furscene-march"):
        look, note = nearest_look(curves, method, params.pattern, params.opacity_mode, blur, params.march_slabs)
        if look is not None:
            looks[method] = (look, note)
    exact = [lk for lk, note in looks.values() if note is None]
    if exact:   # a draw path measured this look: the others only with their own curves of it (other slabs)
        looks = {m: (lk, note) for m, (lk, note) in looks.items()
                 if all(lk[f] == exact[0][f] for f in LOOK_FIELDS if f != "slabs")}
    seen = set()
    out = []
    for c in curves["curves"]:
        k = parse_key(c["key"])
        method = base_method(k["method"])
        if method not in looks or any(k[f] != looks[method][0][f] for f in LOOK_FIELDS):
            continue
        if k["silhouette"] == "polygon" and not sphere:
            continue
        if time_model is not None and method not in time_model:
            continue
        for n in c["layers"]:
            if (c["key"], n) in seen:
                continue
            seen.add((c["key"], n))
            err = predict_error(curves, c["key"], n, radius, cov, factor=mesh_factor(curves, mesh, method),
                                size_range=SIZE_RANGE)
            if err is None:   # measured only at sizes too far from this one
                continue
            ms, time_note = (None, None) if time_model is None else price_ms(
                time_model, method, mesh, width, height, n, k["aa"], k["silhouette"], blur, covered_px=px,
                pattern=params.pattern, opacity=params.opacity_mode, slabs=k["slabs"], spacing=spacing)
            # the layers priced are the layers drawn: no grazing boost on top of them
            chosen = params.replace(draw=method.split("-", 1)[1], layers=n, aa=k["aa"],
                                    silhouette=k["silhouette"], grazing_boost=1.0)
            out.append(Choice(chosen, blur, ms, err, c["key"], looks[method][1], time_note))
    return out


def choose_config(params: FurParams, mesh: MeshData, width: int, height: int,
                  target_error: Optional[float] = None, budget_ms: Optional[float] = None,
                  curves: Optional[dict] = None, blur: str = "none", margin: Optional[float] = None,
                  renderer=None) -> Choice:
    """The fastest configuration under ``target_error``, or the most accurate within ``budget_ms``.

    With both given, the target wins among those within the budget. A
    configuration is under the target when its predicted error times
    ``margin`` is; ``margin=None`` takes the calibration's cross-validated
    margin (:func:`cross_validated_margin`: measured error at a size left
    out of the calibration stays under the prediction times this in 90 %
    of the points), 1 trusts the prediction as it is. Times are those
    recorded for ``renderer`` (a GL renderer string, or a renderer); on a
    renderer with none, a budget cannot be priced (ValueError) and the
    target picks the qualifying configuration with the fewest layers.

    Raises
    ------
    ValueError
        If neither is given, a value is not a positive number, or no
        calibrated configuration qualifies.
    """
    if target_error is None and budget_ms is None:
        raise ValueError("give target_error or budget_ms")
    for name, v in (("target_error", target_error), ("budget_ms", budget_ms)):
        if v is not None and (isinstance(v, bool) or not isinstance(v, (int, float))
                              or not math.isfinite(v) or v <= 0):
            raise ValueError(f"{name} must be a finite number > 0, got {v!r}")
    if margin is not None and (isinstance(margin, bool) or not isinstance(margin, (int, float))
                               or not math.isfinite(margin) or margin < 1.0):
        raise ValueError(f"margin must be a finite number >= 1, got {margin!r}")
    cands = candidates(params, mesh, width, height, curves, blur, renderer)
    timed = all(c.predicted_ms is not None for c in cands)
    doc = _check_curves(curves) if curves is not None else default_curves()
    if margin is None:
        margin = float((doc.get("error_margin") or {}).get("factor", 1.0))
    if not cands:
        measured = bool(doc["curves"])
        near = (f" at {width}x{height}: they were measured at larger sizes only (the error grows as the "
                "object shrinks); render larger or calibrate this size with furscene bench") if measured else ""
        raise ValueError(f"no calibrated configuration for pattern={params.pattern!r}, "
                         f"opacity={params.opacity_mode!r} and blur={blur!r} in the quality curves{near}")
    if budget_ms is not None and not timed:
        name = getattr(renderer, "renderer_name", renderer) or "unknown"
        raise ValueError(f"a time budget needs frame times calibrated for GL renderer {name!r}: "
                         f"run '{CALIBRATE_COMMAND}' on it first")
    if budget_ms is not None:
        fits = [c for c in cands if c.predicted_ms <= budget_ms]
        if not fits:
            best = min(cands, key=lambda c: c.predicted_ms)
            raise ValueError(f"no configuration fits in {budget_ms:g} ms at {width}x{height}: the fastest "
                             f"calibrated one is predicted at {best.predicted_ms:.1f} ms")
        cands = fits
    if target_error is not None:
        under = [c for c in cands if c.predicted_error * margin <= target_error]
        if not under:
            best = min(cands, key=lambda c: c.predicted_error)
            within = f" within {budget_ms:g} ms" if budget_ms is not None else ""
            raise ValueError(f"no configuration{within} reaches FLIP {target_error:g} at {width}x{height}: "
                             f"the most accurate is predicted at {best.predicted_error:.4f}"
                             + (f" (x {margin:.2f} margin)" if margin > 1.0 else ""))
        if not timed:  # uncalibrated: fewest layers, the work that grows on every renderer
            return min(under, key=lambda c: (c.params.layers, c.predicted_error))
        return min(under, key=lambda c: (c.predicted_ms, c.predicted_error))
    return min(cands, key=lambda c: (c.predicted_error, c.predicted_ms if timed else c.params.layers))


def choose(params: FurParams, mesh: MeshData, width: int, height: int, target_error: Optional[float] = None,
           budget_ms: Optional[float] = None, curves: Optional[dict] = None, blur: str = "none",
           margin: Optional[float] = None, renderer=None) -> FurParams:
    """:func:`choose_config`'s parameters (draw, layers, aa and silhouette set; the rest kept)."""
    return choose_config(params, mesh, width, height, target_error, budget_ms, curves, blur, margin,
                         renderer).params


def lod_layers(projected_radius_px: float, target_error: float, curves: Optional[dict] = None, *,
               image_pixels: int = 640 * 480, fill: float = 1.0, method: str = "furscene-instanced",
               opacity: str = "volume", aa: bool = True, silhouette: str = "none", blur: str = "none",
               pattern: str = "strands", max_layers: Optional[int] = None, factor: float = 1.0,
               key: Optional[str] = None) -> int:
    """Fewest layers whose predicted share of the image's error stays under ``target_error`` (LOD).

    The target is a whole-image mean FLIP, as for :func:`choose`; an
    object's share of it is its object error times the fraction of the
    image it covers, ``fill * pi * r^2 / image_pixels``. The object error
    itself *grows* as an object shrinks (sub-pixel hairs; docs/NOTES.md), so
    a per-object target would need more layers for small objects, not
    fewer; their share of the image's error is what falls.

    Parameters
    ----------
    projected_radius_px : float
        Radius in pixels of the object's fur-padded bounding sphere on screen.
    target_error : float
        Whole-image mean FLIP the object may contribute.
    curves : dict, optional
        Calibration (default: :func:`default_curves`).
    image_pixels : int
        Pixels of the image (width x height; the default is the report's 640x480).
    fill : float
        Fraction of the bounding disc the object covers (1: conservative;
        :func:`covered_pixels` over ``pi r^2`` for a known mesh).
    method, opacity, aa, silhouette, blur, pattern
        The configuration whose curves are used (``method`` names the march's slabs,
        :func:`method_name`).
    max_layers : int, optional
        The object's own N: never more, and only calibrated N up to it.
    factor : float
        The object's mesh factor (:func:`mesh_factor`; 1 = as the sphere).
    key : str, optional
        The curves' key instead (e.g. :func:`nearest_key`'s for a configuration never calibrated).

    Returns
    -------
    int
        The smallest calibrated N that qualifies; ``max_layers`` (or the
        largest calibrated N) when none does, since more layers than the
        object asked for are never drawn.
    """
    curves = default_curves() if curves is None else _check_curves(curves)
    for name, v in (("projected_radius_px", projected_radius_px), ("target_error", target_error),
                    ("image_pixels", image_pixels), ("fill", fill)):
        if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)) \
                or not math.isfinite(v) or v <= 0:
            raise ValueError(f"{name} must be a finite number > 0, got {v!r}")
    if key is None:
        key = config_key(method, opacity, aa, silhouette, blur, pattern=pattern)
    ns = sorted({n for c in curves["curves"] if c["key"] == key for n in c["layers"]})
    if max_layers is not None:
        ns = [n for n in ns if n <= max_layers]
    if not ns:
        if max_layers is not None:
            return int(max_layers)
        raise ValueError(f"no calibrated curve for {key!r}")
    coverage = min(1.0, float(fill) * math.pi * float(projected_radius_px) ** 2 / float(image_pixels))
    for n in ns:
        err = predict_error(curves, key, n, float(projected_radius_px), coverage, factor=factor)
        if err is not None and err <= target_error:
            return int(n)
    return int(max_layers) if max_layers is not None else int(ns[-1])
