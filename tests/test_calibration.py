"""Frame-time predictions use a calibration recorded for the GL renderer they run on.

- a renderer the shipped calibration was not recorded on: one warning, naming it and the
  command that calibrates it; no time from the shipped curves; a budget is refused in one line;
- a calibration saved for that renderer in the cache (``FURSCENE_CACHE_DIR``) is what prices it;
- the shipped renderer string keeps the shipped time model;
- the CLI prints the warning as one ``furscene: warning:`` line.
"""
from __future__ import annotations

import copy
import types
import warnings

import pytest

from furscene.eval import calibration, quality
from furscene.fur.params import FurParams
from furscene.geometry.primitives import uv_sphere

FAKE = "FakeGL 9000 (test renderer)"
W, H = 160, 120


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv(calibration.CACHE_ENV, str(tmp_path))
    monkeypatch.setattr(calibration, "_warned", set())
    return tmp_path


@pytest.fixture(scope="module")
def sphere():
    return uv_sphere()


def _uncalibrated(caught):
    return [w for w in caught if issubclass(w.category, calibration.UncalibratedWarning)]


def test_unknown_renderer_warns_once_and_never_prices_with_the_shipped_curves(cache, sphere):
    params = FurParams(opacity="volume")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        first = quality.candidates(params, sphere, W, H, renderer=FAKE)
        choice = quality.choose_config(params, sphere, W, H, target_error=1.0, renderer=FAKE)
    found = _uncalibrated(caught)
    assert len(found) == 1, [str(w.message) for w in caught]
    assert FAKE in str(found[0].message) and calibration.CALIBRATE_COMMAND in str(found[0].message)
    assert first and all(c.predicted_ms is None for c in first)
    assert choice.predicted_ms is None and "time uncalibrated" in str(choice)
    # uncalibrated, the target takes the fewest layers that meet it
    assert choice.params.layers == min(c.params.layers for c in first)
    with pytest.raises(ValueError, match=r"calibrated for GL renderer 'FakeGL 9000.*furscene bench --quick"):
        quality.choose_config(params, sphere, W, H, budget_ms=1e6, renderer=FAKE)


def test_a_saved_calibration_prices_its_renderer(cache, sphere):
    shipped = quality.default_curves()
    doc = copy.deepcopy(shipped)
    doc["renderer"] = FAKE
    for m in doc["time_model"].values():   # a renderer ten times slower than the shipped one
        m["coef"] = [10.0 * c for c in m["coef"]]
    path = calibration.save_calibration(doc)
    assert path.is_file() and str(path).startswith(str(cache))
    params = FurParams(opacity="volume")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        cands = quality.candidates(params, sphere, W, H, renderer=FAKE)
        ref = quality.candidates(params, sphere, W, H, renderer=shipped["renderer"])
    assert not _uncalibrated(caught)
    assert len(cands) == len(ref) > 0
    for c, r in zip(cands, ref):
        assert c.key == r.key and c.params.layers == r.params.layers
        assert c.predicted_ms == pytest.approx(10.0 * r.predicted_ms, rel=1e-9)
    # a renderer object carries its name
    obj = types.SimpleNamespace(renderer_name=FAKE)
    assert quality.choose_config(params, sphere, W, H, budget_ms=1e6, renderer=obj).predicted_ms is not None


def test_the_shipped_renderer_keeps_the_shipped_time_model(cache):
    shipped = quality.default_curves()
    assert calibration.time_model_for(shipped["renderer"]) is shipped["time_model"]
    assert not calibration.is_calibrated(FAKE)


def test_a_cpu_rasteriser_is_calibrated_for_its_core_count(cache, monkeypatch):
    """llvmpipe's string is the same on 2 cores and on 64: the shipped times hold only on as many."""
    shipped = quality.default_curves()
    assert "llvmpipe" in shipped["renderer"]
    monkeypatch.setattr(calibration.os, "cpu_count", lambda: shipped["machine"]["cpu_count"] * 8)
    with pytest.warns(calibration.UncalibratedWarning, match=r"llvmpipe.* on \d+ CPUs"):
        assert calibration.time_model_for(shipped["renderer"]) is None
    # a calibration recorded on this many cores is used
    doc = copy.deepcopy(shipped)
    doc["machine"] = dict(doc["machine"], cpu_count=calibration.os.cpu_count())
    calibration.save_calibration(doc)
    assert calibration.time_model_for(shipped["renderer"]) == doc["time_model"]


def test_calibration_files_are_per_renderer_string(cache):
    a = calibration.calibration_path("llvmpipe (LLVM 15.0.6, 256 bits)")
    b = calibration.calibration_path("llvmpipe (LLVM 15.0.6, 128 bits)")
    assert a != b and a.parent == b.parent == cache / "calibration"
    with pytest.raises(ValueError, match="renderer must be a non-empty GL renderer string"):
        calibration.calibration_path("")
    # a file recorded for another string (renamed by hand) is not used
    doc = copy.deepcopy(quality.default_curves())
    doc["renderer"] = "Other GL"
    calibration.calibration_path(FAKE).parent.mkdir(parents=True)
    calibration.save_calibration(doc).rename(calibration.calibration_path(FAKE))
    assert calibration.load_calibration(FAKE) is None


def test_cli_warns_in_one_line(cache, sphere, capsys):
    from furscene.app import cli

    args = types.SimpleNamespace(target_error=1.0, budget_ms=None, blur="none")
    params = cli._choose(FurParams(opacity="volume"), sphere, W, H, args,
                         types.SimpleNamespace(renderer_name=FAKE))
    assert isinstance(params, FurParams)
    err = capsys.readouterr().err.splitlines()
    warn = [line for line in err if "warning" in line]
    assert len(warn) == 1 and warn[0].startswith("furscene: warning: ") and FAKE in warn[0], err


def test_cli_refuses_a_budget_in_one_line(cache, sphere, capsys):
    from furscene.app import cli

    args = types.SimpleNamespace(target_error=None, budget_ms=50.0, blur="none")
    with pytest.raises(ValueError, match="a time budget needs frame times calibrated for GL renderer"):
        cli._choose(FurParams(opacity="volume"), sphere, W, H, args, types.SimpleNamespace(renderer_name=FAKE))
    assert capsys.readouterr().err == ""    # the error is the one line; no warning repeats it
