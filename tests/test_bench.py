"""The benchmark's machinery (furscene.eval.bench), on a tiny plan.

Two configurations at 64x48 with cheap references (16 layers x ss2, the
ground truth with 32 steps), two scaling and two overhead rows: the
command writes bench.json with the documented schema, the calibration and
the figures, prints the table and draws the progress bar. About 10 s.
"""
from __future__ import annotations

import json

import pytest

from furscene.eval import bench
from furscene.eval.bench.runner import _Progress

from furscene.app import cli

from furscene.eval import quality

ROW_KEYS = {"group", "method", "mesh", "faces", "width", "height", "layers", "options", "covered_px",
            "radius_px", "ms", "ms_median", "ms_min", "fps", "draw_calls", "flip", "rmse", "reference", "error"}


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    out = tmp_path_factory.mktemp("bench")
    return out, cli.main(["bench", "--tiny", "--out", str(out)])


def test_bench_command_writes_json_curves_and_figures(tiny, gl):
    out, rc = tiny
    assert rc == 0
    for name in ("bench.json", "quality_curves.json", "pareto.png", "scaling.png", "convergence.png"):
        data = (out / name).read_bytes()
        assert len(data) > 1000, name
        if name.endswith(".png"):
            assert data[:8] == b"\x89PNG\r\n\x1a\n"
    doc = json.loads((out / "bench.json").read_text())
    assert "partial" not in doc
    assert doc["renderer"] == gl.renderer_name      # the GL renderer the rows were measured on
    assert doc["machine"]["cpu_count"] >= 1 and len(doc["machine"]["load_average_start"]) == 3
    assert [r["method"] for r in doc["rows"]] == ["furscene-instanced", "furscene-march",
                                                  "naive-pyrender", "naive-pyrender-primitives",
                                                  "furscene-instanced"]   # the last: the skin alone ('floor')
    for r in doc["rows"][:2]:
        assert ROW_KEYS <= set(r), ROW_KEYS - set(r)
        assert r["error"] is None
        assert len(r["ms"]) == 5 and r["ms_min"] <= r["ms_median"] and r["ms_min"] > 0
        assert 0.0 < r["flip"] < 1.0 and 0.0 < r["rmse"] < 1.0
        assert r["reference"] == "converged/sphere/64x48/volume"
        assert (r["width"], r["height"], r["layers"]) == (64, 48, 4)
        # the per-pass breakdown (render.timing): the fur pass is timed, the blur only where it runs
        bd = r["breakdown"]
        assert bd["fur"] > 0 and bd["skin"] > 0 and bd["readback"] > 0 and bd["method"] in ("finish", "query")
        assert (bd["post"] > 0) == (r["options"]["blur"] != "none")
    first, second = doc["rows"][:2]
    assert second["options"]["blur"] == "full" and first["options"]["blur"] == "none"
    # the ground truth is measured for the row that asks for it
    assert set(first["errors"]) == {"converged/sphere/64x48/volume", "groundtruth-volume/sphere/64x48"}
    ref = doc["references"]["converged/sphere/64x48/volume"]
    assert (ref["layers"], ref["supersample"], ref["draw"]) == (16, 2, "instanced")
    assert set(ref["convergence"]) == {"layers8_vs_16", "ss1_vs_ss2"}
    assert doc["references"]["groundtruth-volume/sphere/64x48"]["kind"] == "groundtruth-volume"
    fit = doc["scaling"]["layers"]["furscene-march"]
    assert fit["x"] == [2, 4] and set(fit["fit"]) == {"a", "b", "r2"}
    away = doc["overhead"]["fits"]["uv_sphere:8:4 off-screen"]["furscene-instanced"]
    assert away["x"] == [2, 8] and "b" in away["fit"] and len(away["thread_cpu_ms"]) == 2
    assert away["draw_calls"] == [0, 0]   # off-screen: the renderer culls the object
    seen = doc["overhead"]["fits"]["uv_sphere:8:4 in view 64x48"]["furscene-instanced"]
    assert seen["draw_calls"] == [2, 2]   # skin + one instanced call for every shell
    assert "summary" in doc and "64x48" in doc["overhead"]["readback_ms"]


def test_bench_has_both_naive_layouts_and_quotes_the_fixed_one(tiny, gl):
    out, _ = tiny
    result = json.loads((out / "bench.json").read_text())
    naive = {r["method"]: r for r in result["rows"] if r["method"].startswith("naive-pyrender")}
    assert set(naive) == {bench.NAIVE, bench.NAIVE_FIXED}
    assert naive[bench.NAIVE_FIXED]["layout"] == "primitives" and naive[bench.NAIVE]["layout"] == "nodes"
    assert all(r["error"] is None and r["flip"] is not None for r in naive.values())
    # what was built: one node per layer, or one node holding the layers in order
    assert (naive[bench.NAIVE]["mesh_nodes"], naive[bench.NAIVE_FIXED]["mesh_nodes"]) == (2, 1)
    quoted = result["summary"]["speedup_vs_naive_primitives"]
    assert [q["layers"] for q in quoted] == [2]
    # the skin alone at the same size: the most any fur could gain against the baseline
    floor = [r for r in result["rows"] if r["group"] == "floor"]
    assert len(floor) == 1 and floor[0]["layers"] == 1 and floor[0]["method"] == "furscene-instanced"
    assert quoted[0]["speedup_ceiling"] == pytest.approx(naive[bench.NAIVE_FIXED]["ms_median"] / floor[0]["ms_median"])
    layouts = {e["layout"] for e in result["summary"]["naive"]}
    assert layouts == {"nodes", "primitives"}


def test_bench_has_scale_and_memory_rows(tiny, gl):
    out, _ = tiny
    result = json.loads((out / "bench.json").read_text())
    scale = [r for r in result["scaling"]["rows"] if r["group"] == "scale-objects"]
    assert sorted((r["objects"], r["layers"]) for r in scale) == [(1, 2), (1, 4), (3, 2), (3, 4)]
    for r in scale:
        assert r["error"] is None and r["draw_thread_cpu_ms_median"] > 0
        assert r["draw_thread_cpu_ms_per_object"] == pytest.approx(r["draw_thread_cpu_ms_median"] / r["objects"])
    summary = result["summary"]["scale_objects"]["furscene-instanced"]
    assert set(summary["cpu_ms_per_layer_per_object"]) == {"1", "3"}
    # the time model prices one object: the many-object rows stay out of its fit
    curves = json.loads((out / quality.CURVES_FILE).read_text())
    n_single = sum(1 for r in result["rows"] + result["scaling"]["rows"]
                   if r.get("error") is None and r["method"] == "furscene-instanced" and r.get("objects", 1) == 1)
    assert curves["time_model"]["furscene-instanced"]["rows"] == n_single
    (mem,) = result["memory"]
    assert mem["mesh"] == "uv_sphere:8:4" and mem["faces"] == 48, mem
    p = mem["peak_mb"]
    # the child's own peak from its start (Linux carries ru_maxrss over exec: it read the test's peak)
    assert p["start"] < p["imports"] < p["context"] <= p["load"] <= p["draw"] <= p["read"], p
    assert mem["buffer_mb"] > 0


def test_bench_curves_are_a_calibration_choose_can_use(tiny, gl):
    out, _ = tiny
    curves = quality.load_curves(out / "quality_curves.json")
    keys = {c["key"] for c in curves["curves"]}
    assert keys == {"furscene-instanced/report/volume/aa/none/none", "furscene-march/report/volume/aa/none/full"}
    assert set(curves["time_model"]) == {"furscene-instanced", "furscene-march"}
    from furscene.fur.params import FurParams
    from furscene.geometry.primitives import uv_sphere

    choice = quality.choose_config(FurParams(opacity="volume", pattern="report"), uv_sphere(), 64, 48,
                                   target_error=1.0, curves=curves)
    assert choice.params.layers == 4 and choice.params.draw == "instanced"


@pytest.mark.parametrize("module, name", [("flip_evaluator", "flip-evaluator"), ("matplotlib", "matplotlib")])
def test_bench_without_its_extra_names_it(module, name, monkeypatch, tmp_path, capsys):
    import sys

    monkeypatch.setitem(sys.modules, module, None)     # importing it now raises ImportError
    assert cli.main(["bench", "--tiny", "--out", str(tmp_path / "b")]) == 2
    err = capsys.readouterr().err.strip()
    assert err == f"furscene: error: furscene bench needs {name}, not installed: pip install 'furscene[bench]'"
    assert not (tmp_path / "b").exists()


def test_progress_bar_and_table(capsys):
    import io

    s = io.StringIO()
    p = _Progress(4, s, width=10)
    p.step("sphere march N=16")
    p.close()
    assert s.getvalue().startswith("\r[##........] 1/4 sphere march N=16")
    # with no stream given, only a terminal gets the bar: under pytest stderr is not one, and gets one
    # plain line as each stage starts (a long run into a log is never silent) and one at the end
    lines = _Progress(4, width=10)
    lines.show("sphere march N=16")
    lines.step("sphere march N=16")
    lines.show("teapot march N=16")
    lines.close()
    err = capsys.readouterr().err.splitlines()
    assert [e.split(" (")[0] for e in err] == ["furscene bench: 1/4 sphere march N=16",
                                               "furscene bench: 2/4 teapot march N=16", "furscene bench: 1/4 done"]
    assert "\r" not in "".join(err)
    row = {"method": "furscene-march", "mesh": "sphere", "width": 64, "height": 48, "layers": 4,
           "options": {"opacity": "volume", "aa": True, "silhouette": "fins", "blur": "none"},
           "ms_median": 3.0, "ms_min": 2.5, "fps": 333.3, "flip": 0.1, "rmse": 0.05, "reference": "r",
           "error": None}
    table = bench.format_table({"rows": [row]}).splitlines()
    assert table[0].startswith("| method | mesh | size | N |") and len(table) == 3
    assert "| furscene-march | sphere | 64x48 | 4 | volume, fins | 3.0 |" in table[2]


def test_pareto_front():
    pts = [(1.0, 0.5), (2.0, 0.6), (3.0, 0.2), (4.0, 0.3), (5.0, 0.1)]
    assert bench.pareto_front(pts) == [(1.0, 0.5), (3.0, 0.2), (5.0, 0.1)]


def test_quick_plan_is_the_documented_subset():
    plan = bench.plan_quick()
    rows = plan.rows
    assert {r.mesh for r in rows} >= {"sphere", "teapot"}
    assert {r.params.silhouette for r in rows} == set(bench.SILHOUETTES)
    assert {r.blur for r in rows} == set(bench.BLURS)
    assert {r.params.aa for r in rows} == {True, False}
    assert sorted({r.params.layers for r in rows if r.naive}) == [8, 16, 30]
    # both naive layouts at every N, and at the report's size at N = 8 and 30 beside furscene rows with errors
    naive = {(r.naive_layout, r.params.layers, r.width) for r in rows if r.naive}
    assert {(lay, n, 160) for lay in ("nodes", "primitives") for n in (8, 16, 30)} <= naive
    assert {(lay, n, 640) for lay in ("nodes", "primitives") for n in (8, 30)} <= naive
    assert any(not r.naive and r.width == 640 and r.references for r in rows)
    assert {r.naive_layout for r in bench.plan_full().rows if r.naive} == {"nodes", "primitives"}
    report = [r for r in rows if r.group == "report" and (r.width, r.height) == (640, 480)]
    assert report and all(r.params.layers == 30 and r.params.wind and r.params.noise and r.blur != "none"
                          and r.params.silhouette != "none" for r in report)
    # every row but the strand pattern's is the report's function (what the calibration models)
    assert all(r.params.pattern == "report" for r in rows if r.group != "strands")
    full = bench.plan_full()
    for plan_ in (plan, full):
        strand = [r for r in plan_.rows if r.group == "strands"]
        assert strand and all(r.params.pattern == "strands" for r in strand)
        assert {r.params.draw for r in strand} == {"instanced", "march"}
    assert {r.params.layers for r in full.rows if r.group == "layers"} == set(bench.LAYERS)
    assert {(r.width, r.height) for r in full.rows if r.group in ("layers", "options")} == {(640, 480)}
    assert max(r.params.layers for r in full.scaling) == 256
    assert min(r.width * r.height for r in full.scaling) == 320 * 240
    assert max(r.width * r.height for r in full.scaling) == 1920 * 1080


def test_each_pattern_has_its_own_converged_reference():
    from furscene.eval.bench.runner import _Runner as Runner
    plan = bench.plan_quick()
    report = next(r for r in plan.rows if r.group == "layers" and r.mesh == "sphere" and r.params.opacity == "volume")
    strand = next(r for r in plan.rows if r.group == "strands" and (r.width, r.height) == (report.width, report.height)
                  and r.params.opacity == "volume")
    runner = Runner.__new__(Runner)   # reference names need the plan only (no GL)
    runner.plan = plan
    names = {runner.reference_names(c)[0][0] for c in (report, strand)}
    assert len(names) == 2, names
    assert runner.reference_names(strand)[0][1][-1].pattern == "strands"
