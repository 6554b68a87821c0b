"""Frame times keyed by what was timed (furscene.eval.timemodel): the pattern, its opacity, the slabs.

- a key's two scales (the terms that do not grow with N, those that do) are fitted from rows timed
  in pairs with the model's own key;
- the planner prices each pattern with its own measured cost: for one budget the dearer strands get
  fewer layers than the report's pattern;
- a key never timed is priced by the nearest timed one, and a one-line note says so (the CLI
  prints it);
- the shipped calibration holds the strand default's measured times (``furscene bench --times``).
"""
from __future__ import annotations

import copy

import numpy as np
import pytest

from furscene.eval import quality, timemodel
from furscene.eval.quality import TIME_FEATURES, config_key
from furscene.fur.params import FurParams
from furscene.geometry.primitives import uv_sphere

W, H = 160, 120
NS = (4, 8, 16, 30, 64)


def _model(**coef):
    return {"features": list(TIME_FEATURES), "coef": [coef.get(f, 0.0) for f in TIME_FEATURES]}


def _curve(key, errs, radius=100.0):
    return {"key": key, "mesh": "sphere", "width": 0, "height": 0, "radius_px": radius, "coverage": 1.0,
            "layers": list(NS), "flip": list(errs), "object_error": list(errs)}


ERRS = (0.10, 0.08, 0.06, 0.05, 0.04)


def same_curves(keys=None) -> dict:
    """Both patterns with the same error curve and the same fitted terms: only time keys tell them apart."""
    return {"format": quality.FORMAT,
            "time_model": {"furscene-instanced": dict(_model(const=2.0, px_layers=1e-4), **(keys or {}))},
            "curves": [_curve(config_key("furscene-instanced", "volume", False, "none", "none", pattern="strands"),
                              ERRS),
                       _curve(config_key("furscene-instanced", "report", False, "none", "none", pattern="report"),
                              ERRS)]}


STRANDS_KEYS = {"keys": {"furscene-instanced/strands/volume/uniform": {"scale": [1.0, 2.0], "pairs": 10}}}


@pytest.fixture(scope="module")
def sphere():
    return uv_sphere(1.0, 32, 16)


def _row(pattern, n, ms, slabs=1, method="furscene-instanced", mesh="sphere", opacity=None):
    opts = {"pattern": pattern, "aa": False, "silhouette": "none", "blur": "none",
            "opacity": opacity or ("volume" if pattern == "strands" else "report")}
    if slabs > 1:
        opts["march_slabs"] = slabs
        method = f"{method}-s{slabs}"
    return {"method": method, "mesh": mesh, "faces": 1000, "covered_px": 5000.0, "width": W, "height": H,
            "layers": n, "options": opts, "ms_median": ms, "error": None}


def test_time_keys_are_fitted_from_pairs_against_the_model():
    model = {"furscene-instanced": _model(const=2.0, px_layers=1e-4)}
    rows = []
    for n in NS:
        rest, fur = 2.0, 1e-4 * 5000.0 * n
        load = 1.0 + 0.3 * (n % 3)   # each pair timed at its own load: only the ratio counts
        rows += [_row("report", n, load * (rest + fur)), _row("strands", n, load * (1.2 * rest + 1.8 * fur))]
    got = timemodel.fit_time_keys(rows, model)["furscene-instanced"]["keys"]
    assert list(got) == ["furscene-instanced/strands/volume/uniform"]
    a, b = got["furscene-instanced/strands/volume/uniform"]["scale"]
    assert (a, b) == pytest.approx((1.2, 1.8), rel=1e-6)
    assert got["furscene-instanced/strands/volume/uniform"]["pairs"] == len(NS)
    # a row with no pair of the model's own key (another size) fits nothing
    lone = [_row("strands", 8, 9.0, mesh="teapot")]
    assert "keys" not in timemodel.fit_time_keys(lone, model)["furscene-instanced"]


def test_a_bench_run_fits_its_terms_on_the_report_pattern_and_keys_the_others():
    true = _model(const=2.0, px_layers=1e-4)["coef"]
    rows = []
    for n in NS:
        for faces in (500, 5000):
            r = _row("report", n, 0.0)
            r["faces"] = faces
            r["ms_median"] = float(quality._row_features(r) @ np.asarray(true))
            s = dict(_row("strands", n, 0.0), faces=faces)
            s["ms_median"] = 2.0 + 2.5 * 1e-4 * 5000.0 * n
            rows += [r, s]
    model = quality.fit_time_model(rows)["furscene-instanced"]
    np.testing.assert_allclose(model["coef"], true, atol=1e-9)   # the strands' rows did not bend the terms
    assert model["fitted_on"] == ["furscene-instanced/report/report/uniform"]
    assert model["keys"]["furscene-instanced/strands/volume/uniform"]["scale"] == pytest.approx([1.0, 2.5], rel=1e-6)


def test_the_planner_gives_the_dearer_strands_fewer_layers_for_one_budget(sphere):
    curves = same_curves(STRANDS_KEYS)
    px = quality.covered_pixels(sphere, W, H, FurParams().length)
    budget = 2.0 + 1e-4 * px * 30 + 0.5   # the report pattern at N = 30 fits, at 64 not
    report = quality.choose_config(FurParams(pattern="report"), sphere, W, H, budget_ms=budget, curves=curves)
    strands = quality.choose_config(FurParams(), sphere, W, H, budget_ms=budget, curves=curves)
    assert report.params.layers == 30 and report.time_note is None
    assert strands.params.layers == 8, strands   # twice the fur terms: N = 16 costs more than the budget
    assert strands.time_note is None
    same_n = [c for c in quality.candidates(FurParams(), sphere, W, H, curves) if c.params.layers == 16]
    ref_n = [c for c in quality.candidates(FurParams(pattern="report"), sphere, W, H, curves) if c.params.layers == 16]
    fur = ref_n[0].predicted_ms - 2.0
    assert same_n[0].predicted_ms == pytest.approx(2.0 + 2.0 * fur)


def test_a_key_never_timed_is_priced_by_the_nearest_with_a_note(sphere):
    curves = same_curves(STRANDS_KEYS)
    c = quality.choose_config(FurParams(opacity="report"), sphere, W, H, budget_ms=1e3, curves=curves)
    assert c.time_note == ("frame times of furscene-instanced/strands/report/uniform were never measured: priced as "
                           "furscene-instanced/strands/volume/uniform, the nearest timed key (furscene bench --times "
                           "measures them)")
    # a calibration from before the keys: the strands are priced as the report's pattern, and said so
    old = same_curves()
    c = quality.choose_config(FurParams(), sphere, W, H, budget_ms=1e3, curves=old)
    assert c.time_note == ("frame times of furscene-instanced/strands/volume/uniform were never measured: priced as "
                           "furscene-instanced/report/volume/uniform, the nearest timed key (furscene bench --times "
                           "measures them)")
    # the march's slabs: the nearest slab count, and the note
    model = {"furscene-march": dict(_model(const=1.0, px_layers=1e-5), keys={
        "furscene-march-s3/strands/volume/uniform": {"scale": [1.5, 1.1]},
        "furscene-march/strands/volume/uniform": {"scale": [1.0, 1.9]}})}
    key, scale, note = timemodel.nearest_time_key(model, "furscene-march", "strands", "volume", slabs=6)
    assert (key, scale) == ("furscene-march-s3/strands/volume/uniform", (1.5, 1.1))
    assert note.startswith("frame times of furscene-march-s6/strands/volume/uniform were never measured")
    assert timemodel.nearest_time_key(model, "furscene-march", "strands", "volume", slabs=3)[2] is None


def test_the_cli_prints_the_time_note(monkeypatch, capsys, sphere):
    import types

    from furscene.app import cli

    curves = same_curves(STRANDS_KEYS)
    real = quality.choose_config
    monkeypatch.setattr(quality, "choose_config", lambda *a, **k: real(*a, **dict(k, curves=curves, renderer=None)))
    args = types.SimpleNamespace(target_error=None, budget_ms=1e3, blur="none")
    cli._choose(FurParams(opacity="report"), sphere, W, H, args, renderer=None)
    err = capsys.readouterr().err
    assert "furscene: note: frame times of furscene-instanced/strands/report/uniform were never measured" in err


def test_the_shipped_calibration_times_the_strand_default():
    """The shipped time model carries measured keys for the default look on both draw paths (and the
    march's slabs), from pairs, dearer than the report's pattern; and a budget prices it so."""
    doc = quality.default_curves()
    model = doc["time_model"]
    for key in ("furscene-instanced/strands/volume/uniform", "furscene-march/strands/volume/uniform",
                "furscene-march-s3/strands/volume/uniform"):
        entry = model[timemodel.parse_time_key(key)["method"]]["keys"][key]
        assert entry["pairs"] >= 10, key
        assert entry["ratio_median"] > 1.2, key   # measured: the strands cost more than the report's pattern
    assert doc["times_run"]["plan"] == "times"
    sphere = uv_sphere(1.0, 64, 32)
    strands = quality.candidates(FurParams(), sphere, 320, 240, doc, renderer=None)
    report = quality.candidates(FurParams(pattern="report", aa=False), sphere, 320, 240, doc, renderer=None)
    for draw in ("instanced", "march"):
        s = next(c for c in strands if c.params.draw == draw and c.params.layers == 30
                 and c.params.silhouette == "none")
        r = next(c for c in report if c.params.draw == draw and c.params.layers == 30 and not c.params.aa)
        assert s.time_note is None and r.time_note is None
        assert s.predicted_ms > 1.2 * r.predicted_ms, (draw, s, r)


def test_a_copy_keeps_older_keys_a_new_run_did_not_time():
    model = {"furscene-instanced": dict(_model(const=2.0, px_layers=1e-4),
                                        keys={"furscene-instanced/strands/report/uniform": {"scale": [1.0, 1.5]}})}
    rows = [_row("report", 8, 6.0), _row("strands", 8, 10.0)]
    got = timemodel.fit_time_keys(copy.deepcopy(rows), model)["furscene-instanced"]["keys"]
    assert set(got) == {"furscene-instanced/strands/report/uniform", "furscene-instanced/strands/volume/uniform"}
    assert model["furscene-instanced"]["keys"] == {"furscene-instanced/strands/report/uniform": {"scale": [1.0, 1.5]}}


def test_bench_times_needs_a_time_model_of_this_renderer(tmp_path, monkeypatch):
    from furscene.eval import calibration

    monkeypatch.setenv("FURSCENE_CACHE_DIR", str(tmp_path))
    with pytest.raises(ValueError, match="no frame-time calibration for GL renderer 'Some GPU' to add the "
                                         "pattern's times to: run 'furscene bench --quick' first"):
        calibration.calibration_to_extend("Some GPU")
    shipped = quality.default_curves()
    if calibration._recorded_here(shipped, shipped["renderer"]):   # this machine is the shipped calibration's
        assert calibration.calibration_to_extend(shipped["renderer"]) is shipped
