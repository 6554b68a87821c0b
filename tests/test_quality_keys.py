"""Calibrated error curves keyed by what they measured (furscene.eval.curvekeys, quality, lod).

- a curve's key names the draw path (the march's slabs), the pattern, the opacity, aa, the
  silhouette fix and the blur; the planner and the level of detail use the curves of the
  pattern asked for, never another's;
- a look never calibrated is priced with the nearest calibrated key, and that is said in one
  line naming the key used;
- the CLI's --blur reaches the planner;
- a calibration of the first format (the report's pattern only, keys without it) still reads;
- the shipped calibration holds the default configuration's own curves.
"""
from __future__ import annotations

import json
import math
import types

import pytest

from furscene.eval import quality
from furscene.eval.lod import CurvesLod
from furscene.eval.quality import TIME_FEATURES, config_key
from furscene.fur.params import FurParams
from furscene.geometry.primitives import uv_sphere

W, H = 160, 120
NS = (4, 8, 16, 30, 64)


def _curve(key, radius, errs, mesh="sphere"):
    return {"key": key, "mesh": mesh, "width": 0, "height": 0, "radius_px": radius, "coverage": 1.0,
            "layers": list(NS), "flip": list(errs), "object_error": list(errs)}


def _model(**coef):
    return {"features": list(TIME_FEATURES), "coef": [coef.get(f, 0.0) for f in TIME_FEATURES]}


def _key(pattern, draw="furscene-instanced", opacity="volume", blur="none", slabs=1, silhouette="none"):
    return config_key(draw, opacity, False, silhouette, blur, pattern=pattern, slabs=slabs)


STRANDS = _key("strands")
REPORT = _key("report", opacity="report")
STRANDS_MARCH = _key("strands", "furscene-march")
STRANDS_MARCH3 = _key("strands", "furscene-march", slabs=3)


def two_patterns() -> dict:
    """The strands' instanced curve is 4x more accurate than the report's at every N."""
    return {"format": quality.FORMAT,
            "time_model": {"furscene-instanced": _model(const=1.0, px_layers=1e-4),
                           "furscene-march": _model(const=1.0, px_layers=2e-5)},
            "curves": [_curve(STRANDS, 100.0, (0.10, 0.08, 0.06, 0.05, 0.04)),
                       _curve(REPORT, 100.0, (0.40, 0.32, 0.24, 0.20, 0.16)),
                       _curve(STRANDS_MARCH, 100.0, (0.12, 0.10, 0.09, 0.08, 0.08)),
                       _curve(STRANDS_MARCH3, 100.0, (0.11, 0.09, 0.07, 0.06, 0.06))]}


@pytest.fixture(scope="module")
def sphere():
    return uv_sphere(1.0, 32, 16)


def test_keys_name_pattern_slabs_and_the_rest():
    k = quality.parse_key(STRANDS_MARCH3)
    assert k == {"method": "furscene-march-s3", "pattern": "strands", "opacity": "volume", "aa": False,
                 "silhouette": "none", "blur": "none", "slabs": 3}
    assert quality.base_method(k["method"]) == "furscene-march"
    assert quality.params_key(FurParams(draw="march", march_slabs=3)) == STRANDS_MARCH3
    assert quality.params_key(FurParams(pattern="report"), "edges") == _key("report", opacity="report", blur="edges")
    with pytest.raises(ValueError, match="calibration key 'furscene-instanced/volume' is not method/pattern"):
        quality.parse_key("furscene-instanced/volume")


def test_candidates_use_the_curves_of_the_pattern_asked_for(sphere):
    curves = two_patterns()
    for pattern, inst in (("strands", STRANDS), ("report", REPORT)):
        params = FurParams(pattern=pattern)
        cands = quality.candidates(params, sphere, W, H, curves)
        assert cands and {c.key for c in cands if c.params.draw == "instanced"} == {inst}
        assert all(quality.parse_key(c.key)["pattern"] == pattern for c in cands)
    cov = quality.covered_pixels(sphere, W, H) / (W * H)
    target = 0.05 * cov       # an object error of 0.05: instanced strands at N = 30
    strands = quality.choose_config(FurParams(), sphere, W, H, target_error=target, curves=curves, margin=1.0)
    assert strands.key == STRANDS and strands.params.layers == 30 and strands.note is None
    # the report's pattern never reaches it on its own curve; the strands' must not answer for it
    with pytest.raises(ValueError, match="no configuration reaches FLIP"):
        quality.choose_config(FurParams(pattern="report"), sphere, W, H, target_error=target, curves=curves,
                              margin=1.0)


def test_the_march_is_priced_with_its_own_slab_count(sphere):
    curves = two_patterns()
    one = {c.params.layers: c for c in quality.candidates(FurParams(), sphere, W, H, curves)
           if c.params.draw == "march"}
    three = {c.params.layers: c for c in quality.candidates(FurParams(march_slabs=3), sphere, W, H, curves)
             if c.params.draw == "march"}
    assert {c.key for c in one.values()} == {STRANDS_MARCH} and {c.key for c in three.values()} == {STRANDS_MARCH3}
    assert three[16].predicted_error < one[16].predicted_error
    assert all(c.params.march_slabs == 3 for c in three.values())


def test_a_look_never_calibrated_is_priced_by_the_nearest_key_with_a_note(sphere):
    curves = two_patterns()
    cands = quality.candidates(FurParams(), sphere, W, H, curves, blur="edges")
    inst = [c for c in cands if c.params.draw == "instanced"]
    assert inst and {c.key for c in inst} == {STRANDS}      # the strands' curve, not the report's
    note = inst[0].note
    assert note == ("furscene-instanced with pattern=strands opacity=volume blur=edges 1 slab was never "
                    "calibrated: priced with the nearest calibrated key, pattern=strands opacity=volume "
                    "blur=none 1 slab")
    # 6 slabs: the nearest count calibrated (3)
    six = [c for c in quality.candidates(FurParams(march_slabs=6), sphere, W, H, curves) if c.params.draw == "march"]
    assert {c.key for c in six} == {STRANDS_MARCH3} and "3 slabs" in six[0].note
    # a calibrated look carries no note
    assert all(c.note is None for c in quality.candidates(FurParams(), sphere, W, H, curves))


def test_the_level_of_detail_reads_the_pattern_s_curves(capsys):
    curves = two_patterns()
    lod = CurvesLod(curves)
    # at radius 100 px (the curves' own) in the 640x480 image lod_layers assumes: the strands reach an
    # object error of 0.065 at N = 16, the report's pattern never (its curve stops at 0.16: all its layers)
    target = 0.065 * math.pi * 100.0 ** 2 / (640 * 480)
    strands = lod.layers(100.0, FurParams(layers=64, lod_error=target), "none", 64)
    report = lod.layers(100.0, FurParams(layers=64, lod_error=target, pattern="report"), "none", 64)
    assert (strands, report) == (16, 64)
    assert capsys.readouterr().err == ""
    # never calibrated (the edge blur): the nearest key, said once
    for _ in range(3):
        assert lod.layers(100.0, FurParams(layers=64, lod_error=target), "edges", 64) == 16
    err = capsys.readouterr().err.splitlines()
    assert err == [f"furscene: note: level of detail: {_key('strands', blur='edges')} was never calibrated: "
                   f"priced with the nearest calibrated key, {STRANDS}"]


def test_cli_passes_the_blur_to_the_planner_and_says_the_key_used(sphere, capsys, monkeypatch):
    from furscene.app import cli

    curves = two_patterns()
    real = quality.choose_config
    monkeypatch.setattr(quality, "choose_config", lambda *a, **kw: real(*a, **dict(kw, curves=curves)))
    args = types.SimpleNamespace(target_error=0.5, budget_ms=None, blur="edges")
    params = cli._choose(FurParams(), sphere, W, H, args, None)
    assert isinstance(params, FurParams)
    err = capsys.readouterr().err.splitlines()
    quality_line = next(line for line in err if line.startswith("furscene: quality:"))
    assert "blur=edges" in quality_line and "pattern=strands" in quality_line
    notes = [line for line in err if line.startswith("furscene: note:") and "never calibrated" in line]
    assert len(notes) == 1 and "nearest calibrated key, pattern=strands opacity=volume blur=none" in notes[0]
    # (its synthetic time model never timed the strands: the frame time's own note, tests/test_time_keys.py)


def test_a_first_format_calibration_reads_as_the_report_pattern(tmp_path, sphere):
    doc = two_patterns()
    doc = {"format": 1, "time_model": doc["time_model"],
           "curves": [_curve("furscene-instanced/report/aa/none/none", 100.0, (0.4, 0.3, 0.2, 0.15, 0.1))]}
    path = tmp_path / "old.json"
    path.write_text(json.dumps(doc))
    curves = quality.load_curves(path)
    assert curves["format"] == quality.FORMAT
    assert [c["key"] for c in curves["curves"]] == ["furscene-instanced/report/report/aa/none/none"]
    report = quality.candidates(FurParams(pattern="report", aa=True), sphere, W, H, curves)
    assert report and all(c.note is None for c in report)
    strands = quality.candidates(FurParams(), sphere, W, H, curves)
    assert strands and "nearest calibrated key, pattern=report opacity=report" in strands[0].note


def test_the_shipped_calibration_holds_the_default_configuration():
    """The strand default's own curves (and the report pattern's), at two sizes, none priced by another
    pattern's; the shipped curves say which run measured them."""
    curves = quality.default_curves()
    keys = {c["key"] for c in curves["curves"]}
    default = quality.params_key(FurParams())
    assert default in keys
    assert quality.params_key(FurParams(pattern="report")) in keys
    assert quality.params_key(FurParams(draw="march")) in keys
    sizes = {c["width"] for c in curves["curves"] if c["key"] == default}
    assert {160, 320} <= sizes
    assert curves["curves_run"]["plan"] == "curves"


def _row(method, pattern, n, flip, opacity="volume", blur="none", mesh="sphere"):
    return {"group": "curves", "method": method, "mesh": mesh, "faces": 100, "geometry_id": "g-" + mesh,
            "width": 160, "height": 120, "layers": n, "covered_px": 9600.0, "radius_px": 55.0, "error": None,
            "ms_median": 10.0 + n, "flip": flip, "reference": f"converged/{mesh}/160x120/{opacity}/{pattern}",
            "options": {"opacity": opacity, "aa": False, "silhouette": "none", "blur": blur, "pattern": pattern}}


def test_build_curves_keys_every_pattern_and_slab_count_and_can_keep_a_time_model():
    rows = [_row(m, p, n, f * n ** -0.5) for m, p, f in (("furscene-instanced", "strands", 0.2),
                                                        ("furscene-instanced", "report", 0.4),
                                                        ("furscene-march-s3", "strands", 0.3))
            for n in (4, 16)]
    bench = {"plan": "curves", "renderer": "some GPU", "machine": {"cpu_count": 16}, "rows": rows, "seconds": 5.0}
    shipped = two_patterns()
    shipped.update(renderer="llvmpipe", machine={"cpu_count": 2})
    doc = quality.build_curves(bench, time_from=shipped)
    by_key = {c["key"]: c for c in doc["curves"]}
    assert set(by_key) == {_key("strands"), _key("report"), STRANDS_MARCH3}
    assert by_key[_key("strands")]["flip"] == pytest.approx([0.1, 0.05])
    # the error curves of one run, the time model (and the renderer it belongs to) of the other
    assert doc["time_model"] == shipped["time_model"] and doc["renderer"] == "llvmpipe"
    assert doc["machine"] == {"cpu_count": 2}
    assert doc["curves_run"] == {"plan": "curves", "renderer": "some GPU", "machine": {"cpu_count": 16},
                                 "seconds": 5.0}
    # without it the rows' own times are fitted (per draw path: the slabbed march is not one)
    own = quality.build_curves(bench)
    assert set(own["time_model"]) == {"furscene-instanced"} and own["renderer"] == "some GPU"


def test_a_draw_path_is_not_borrowed_another_look_when_one_measured_the_asked_look(sphere):
    """The edge blur measured instanced only: the march is not offered priced with its no-blur curve
    (a slower, less exact answer to a look that has curves), but with 6 slabs it is, with its 3 slabs'."""
    curves = two_patterns()
    curves["curves"].append(_curve(_key("strands", blur="edges"), 100.0, (0.10, 0.08, 0.06, 0.05, 0.04)))
    edges = quality.candidates(FurParams(), sphere, W, H, curves, blur="edges")
    assert {c.params.draw for c in edges} == {"instanced"} and all(c.note is None for c in edges)
    six = quality.candidates(FurParams(march_slabs=6), sphere, W, H, curves)
    assert {c.key for c in six} == {STRANDS, STRANDS_MARCH3}
