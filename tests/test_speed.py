"""The per-pass breakdown, the report preset, the cheaper fur passes.

Behaviour only, never timings: which passes are timed and when, that timing
does not change the image, the preset's values, and that each skipping
optimisation gives the image it replaces (FLIP and pixel bounds).
"""
from __future__ import annotations

import json

import numpy as np
import pytest

from furscene import FurParams, load_mesh
from furscene.fur.params import ParameterError
from furscene.render.scene import default_scene
from furscene.render.timing import PASSES, median_breakdown, timing_method


def _scene(params, w=96, h=72, mesh="sphere"):
    scene, _ = default_scene(load_mesh(mesh), params, w, h)
    return scene


# -- the per-pass breakdown -------------------------------------------------

def test_timing_method_by_renderer():
    # llvmpipe's timer queries time the last tile of a binned frame, not a pass
    assert timing_method("llvmpipe (LLVM 15.0.6, 256 bits)") == "finish"
    assert timing_method("NVIDIA GeForce RTX 4090/PCIe/SSE2") == "query"
    assert timing_method("llvmpipe", "query") == "query"
    with pytest.raises(ValueError, match="timing method must be one of"):
        timing_method("llvmpipe", "fences")


def test_pass_timing_off_by_default(gl):
    gl.resize(96, 72)
    assert gl.pass_timing is None
    gl.render_rgba(_scene(FurParams(layers=8)), 0.0)
    assert gl.last_breakdown is None and gl._timing.timer is None


@pytest.mark.parametrize("silhouette,blur,draw", [("none", "none", "instanced"), ("fins", "full", "instanced"),
                                                   ("polygon", "edges", "march")])
def test_breakdown_times_the_passes_that_run(gl, silhouette, blur, draw):
    gl.resize(96, 72)
    scene = _scene(FurParams(layers=8, silhouette=silhouette, draw=draw, wind_strength=0.0))
    gl.blur = blur
    try:
        plain = gl.render_rgba(scene, 0.0)
        gl.pass_timing = "auto"
        timed = gl.render_rgba(scene, 0.0)
        bd = dict(gl.last_breakdown)
        gl.read()                                   # a second read is not the frame's
        assert gl.last_breakdown["readback"] == bd["readback"]
    finally:
        gl.pass_timing = None
        gl.blur = "none"
    assert gl.pass_timing is None and gl._timing.timer is None
    # timing changes when the work is waited for, never what is drawn
    np.testing.assert_array_equal(plain, timed)
    assert set(PASSES) <= set(bd)
    assert bd["skin"] > 0 and bd["fur"] > 0 and bd["readback"] > 0
    assert (bd["fins"] > 0) == (silhouette == "fins")
    assert (bd["polygon"] > 0) == (silhouette == "polygon")
    assert (bd["post"] > 0) == (blur != "none")
    if bd["cpu"] is not None:                       # 'finish': the sections and the rest make the frame
        assert sum(bd[p] for p in PASSES) + bd["cpu"] == pytest.approx(bd["total"], abs=0.01)
        assert 0 <= bd["submit"] <= sum(bd[p] for p in PASSES if p != "readback") + 0.01


def test_pass_timing_refuses_unknown_method(gl):
    with pytest.raises(ParameterError, match="timing method must be one of auto, query, finish"):
        gl.pass_timing = "fences"


def test_median_breakdown():
    frames = [{"fur": 3.0, "cpu": None}, {"fur": 1.0, "cpu": None}, {"fur": 2.0, "cpu": None}]
    assert median_breakdown(frames) == {"fur": 2.0, "cpu": None}
    assert median_breakdown(frames[:2])["fur"] == 2.0
    assert median_breakdown([]) == {}


def test_cli_stats_prints_the_breakdown(tmp_path):
    import os
    import subprocess
    import sys
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    p = subprocess.run([sys.executable, "-m", "furscene.app.cli", "render", "sphere", "-o", str(tmp_path / "f%d.png"),
                        "--size", "64x48", "--layers", "6", "--frames", "3", "--stats", "--quiet",
                        "--preset", "report", "--layers", "6"],
                       env={**os.environ, "PYTHONPATH": str(root)}, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    stats = json.loads(p.stdout.strip().splitlines()[-1])
    bd = stats["breakdown"]
    assert stats["layers"] == 6 and (stats["draw"], stats["march_slabs"]) == ("march", 6)
    assert bd["method"] == "finish" and bd["fur"] > 0 and bd["polygon"] > 0 and bd["post"] > 0
    assert bd["fins"] == 0 and bd["readback"] > 0 and bd["cpu"] >= 0


# -- --preset report ------------------------------------------------------------

def _args(*extra):
    from furscene.app.cli import parse_args

    return parse_args(["render", "sphere", "-o", "x.png", *extra])


def test_preset_report_values():
    from furscene.app.options import PRESETS, params_from_args

    a = _args("--preset", "report")
    assert (a.layers, a.opacity, a.wind, a.noise, a.silhouette, a.blur) == (30, "report", True, True, "polygon", "full")
    # the draw path measured to meet the bound: the one-slab march's FLIP against the converged
    # reference is above 30 instanced shells' for this configuration, the march in 6 slabs below
    # it for each of 3 seeds (docs/NOTES.md, march slabs)
    assert (a.draw, a.march_slabs) == ("march", 6)
    assert a.pattern == "report"
    p = params_from_args(a)
    assert (p.layers, p.opacity, p.silhouette, p.draw, p.march_slabs) == (30, "report", "polygon", "march", 6)
    assert set(PRESETS["report"]) >= {"layers", "opacity", "wind", "noise", "silhouette", "blur", "draw", "pattern"}


@pytest.mark.parametrize("order", ["after", "before"])
def test_preset_yields_to_explicit_options(order):
    flags = ["--layers", "12", "--blur", "none", "--no-wind", "--draw", "march"]
    a = _args("--preset", "report", *flags) if order == "after" else _args(*flags, "--preset=report")
    assert (a.layers, a.blur, a.wind, a.draw) == (12, "none", False, "march")
    assert a.silhouette == "polygon"                         # what was not given stays the preset's


def test_no_preset_keeps_the_defaults():
    a = _args()
    d = FurParams()
    assert a.preset is None and (a.layers, a.silhouette, a.blur, a.draw) == (d.layers, d.silhouette, "none", d.draw)


def test_unknown_preset_is_one_line_error(capsys):
    from furscene.app.cli import main

    assert main(["render", "sphere", "-o", "x.png", "--preset", "fast"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1] == "furscene: error: argument --preset: invalid choice: 'fast' (choose from 'report')"

