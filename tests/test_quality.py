"""Automatic quality (furscene.eval.quality).

- on a small synthetic calibration, ``choose`` returns the fastest
  candidate under the error target and the most accurate one within the
  budget, and says clearly when nothing qualifies;
- error predictions scale with the covered fraction and average curves by
  projected size; the level of detail drops layers for small objects;
- the cost model's fit recovers known coefficients; the covered-pixel
  estimate matches the sphere's disc;
- on scenes it was not calibrated on (the teapot at 200x150, the sphere at
  240x180; the strand default and the report's pattern), the error measured
  for the chosen configuration is under the target and within the margin of
  its prediction (slow, bounded: about 20 s each).
"""
from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from furscene.eval import quality
from furscene.geometry.loading import load_mesh
from furscene.fur.params import FurParams
from furscene.geometry.primitives import uv_sphere
from furscene.eval.quality import TIME_FEATURES, config_key

W, H = 160, 120


def _model(**coef):
    return {"features": list(TIME_FEATURES), "coef": [coef.get(f, 0.0) for f in TIME_FEATURES]}


def _curve(key, radius, layers, object_error, mesh="sphere"):
    return {"key": key, "mesh": mesh, "width": 0, "height": 0, "radius_px": radius, "coverage": 1.0,
            "layers": list(layers), "flip": list(object_error), "object_error": list(object_error)}


INST = config_key("furscene-instanced", "volume", True, "none", "none", pattern="strands")
MARCH = config_key("furscene-march", "volume", True, "none", "none", pattern="strands")
POLY = config_key("furscene-march", "volume", True, "polygon", "none", pattern="strands")


def synthetic() -> dict:
    """Instanced: accurate, costs px x N; march: cheaper per layer, with an error floor."""
    Ns = (4, 8, 16, 30, 64)
    return {
        "format": quality.FORMAT,
        "time_model": {"furscene-instanced": _model(const=2.0, px_layers=2e-4, tri_layers=1e-5),
                       "furscene-march": _model(const=3.0, px_layers=4e-5, tris=1e-4, polygon_px=1e-3)},
        "curves": [_curve(INST, 100.0, Ns, (0.40, 0.30, 0.20, 0.15, 0.12)),
                   _curve(MARCH, 100.0, Ns, (0.35, 0.30, 0.28, 0.27, 0.27)),
                   _curve(POLY, 100.0, Ns, (0.30, 0.25, 0.23, 0.22, 0.22)),
                   # a small object: sub-pixel hairs, fewer layers reach the same error
                   _curve(INST, 25.0, Ns, (0.20, 0.12, 0.08, 0.07, 0.06))],
    }


@pytest.fixture(scope="module")
def sphere():
    return uv_sphere(1.0, 32, 16)


def test_target_error_is_the_fastest_candidate_under_it(sphere):
    curves = synthetic()
    params = FurParams(opacity="volume", frequency=250.0)
    cands = quality.candidates(params, sphere, W, H, curves)
    assert len(cands) == 15  # 5 N for each of the 3 configurations
    for target in (0.05, 0.1, 0.15, 0.3):
        under = [c for c in cands if c.predicted_error <= target]
        if not under:
            with pytest.raises(ValueError, match="no configuration reaches FLIP"):
                quality.choose(params, sphere, W, H, target_error=target, curves=curves)
            continue
        choice = quality.choose_config(params, sphere, W, H, target_error=target, curves=curves)
        assert choice.predicted_error <= target
        assert choice.predicted_ms == min(c.predicted_ms for c in under)
        chosen = quality.choose(params, sphere, W, H, target_error=target, curves=curves)
        assert chosen == choice.params
        assert chosen.frequency == 250.0 and chosen.opacity == "volume"  # the rest is kept


def test_budget_is_the_most_accurate_candidate_within_it(sphere):
    curves = synthetic()
    params = FurParams(opacity="volume")
    cands = quality.candidates(params, sphere, W, H, curves)
    times = sorted(c.predicted_ms for c in cands)
    for budget in (times[0] + 1e-6, times[len(times) // 2], times[-1] + 1.0):
        fits = [c for c in cands if c.predicted_ms <= budget]
        choice = quality.choose_config(params, sphere, W, H, budget_ms=budget, curves=curves)
        assert choice.predicted_ms <= budget
        assert choice.predicted_error == min(c.predicted_error for c in fits)
    with pytest.raises(ValueError, match=r"no configuration fits in 0\.5 ms"):
        quality.choose(params, sphere, W, H, budget_ms=0.5, curves=curves)
    # both: the target wins among those within the budget
    both = quality.choose_config(params, sphere, W, H, target_error=0.3, budget_ms=times[-1] + 1, curves=curves)
    assert both.predicted_error <= 0.3


def test_nothing_qualifies_is_a_clear_error(sphere):
    curves = synthetic()
    with pytest.raises(ValueError, match="no configuration reaches FLIP 0.001"):
        quality.choose(FurParams(opacity="volume"), sphere, W, H, target_error=0.001, curves=curves)
    with pytest.raises(ValueError, match="no calibrated configuration for pattern='strands', opacity='volume'"):
        quality.choose(FurParams(opacity="volume"), sphere, W, H, target_error=0.5, curves=dict(curves, curves=[]))
    with pytest.raises(ValueError, match="give target_error or budget_ms"):
        quality.choose(FurParams(), sphere, W, H, curves=curves)
    with pytest.raises(ValueError, match="target_error must be a finite number > 0, got -1"):
        quality.choose(FurParams(), sphere, W, H, target_error=-1, curves=curves)
    with pytest.raises(ValueError, match="expected a quality-curves document of format 2"):
        quality.choose(FurParams(), sphere, W, H, target_error=0.1, curves={"format": 99})


def test_the_polygon_is_offered_for_the_sphere_only(sphere):
    curves = synthetic()
    params = FurParams(opacity="volume")
    teapot = load_mesh("teapot")
    assert {c.params.silhouette for c in quality.candidates(params, sphere, W, H, curves)} == {"none", "polygon"}
    assert {c.params.silhouette for c in quality.candidates(params, teapot, W, H, curves)} == {"none"}


def test_error_scales_with_coverage_and_averages_sizes():
    curves = synthetic()
    # one curve at this radius for march: the object error times the coverage
    assert quality.predict_error(curves, MARCH, 16, 100.0, coverage=0.5) == pytest.approx(0.14)
    assert quality.predict_error(curves, MARCH, 16, 100.0, object_error=True) == pytest.approx(0.28)
    # halfway (in log) between the two instanced radii both weigh the same
    assert quality.predict_error(curves, INST, 16, 50.0, object_error=True) == pytest.approx(0.14)
    # never measured: no prediction, no extrapolation
    assert quality.predict_error(curves, MARCH, 128, 100.0) is None


def test_lod_uses_fewer_layers_for_small_objects():
    curves = synthetic()
    pixels = int(math.pi * 100.0 ** 2 / 0.5)     # an object of radius 100 px covers half the image

    def expected(r, target, ns=(4, 8, 16, 30, 64)):
        cov = min(1.0, math.pi * r * r / pixels)
        return next((n for n in ns if quality.predict_error(curves, INST, n, r, cov) <= target), ns[-1])

    big = quality.lod_layers(100.0, 0.075, curves, image_pixels=pixels)
    small = quality.lod_layers(30.0, 0.075, curves, image_pixels=pixels)
    assert (big, small) == (expected(100.0, 0.075), expected(30.0, 0.075)) == (30, 4)
    # nothing under max_layers qualifies: keep the object's own N
    assert quality.lod_layers(100.0, 0.075, curves, image_pixels=pixels, max_layers=20) == 20
    # never more than measured
    assert quality.lod_layers(100.0, 1e-4, curves, image_pixels=pixels) == 64
    with pytest.raises(ValueError, match="projected_radius_px must be a finite number > 0, got 0"):
        quality.lod_layers(0, 0.1, curves)
    with pytest.raises(ValueError, match="image_pixels must be a finite number > 0, got -5"):
        quality.lod_layers(10.0, 0.1, curves, image_pixels=-5)


def test_time_model_fit_recovers_coefficients():
    rng = np.random.default_rng(3)
    true = {"const": 4.0, "px": 1e-4, "px_layers": 3e-5, "tri_layers": 2e-6, "blur_full": 5e-5}
    coef = np.array([true.get(f, 0.0) for f in TIME_FEATURES])
    rows = []
    for _ in range(60):
        w, h = [(160, 120), (320, 240), (640, 480)][rng.integers(3)]
        row = {"method": "furscene-instanced", "faces": int(rng.integers(500, 50000)),
               "covered_px": float(rng.uniform(0.2, 0.6) * w * h), "width": w, "height": h,
               "layers": int(rng.integers(1, 128)), "error": None,
               "options": {"aa": bool(rng.integers(2)), "silhouette": "none",
                           "blur": ["none", "full"][rng.integers(2)]}}
        row["ms_median"] = float(quality._row_features(row) @ coef)
        rows.append(row)
    model = quality.fit_time_model(rows)["furscene-instanced"]
    assert model["rel_rms"] < 1e-6
    fitted = np.array(model["coef"])
    pred = np.array([quality._row_features(r) @ fitted for r in rows])
    np.testing.assert_allclose(pred, [r["ms_median"] for r in rows], rtol=1e-6)


def test_covered_pixels_of_the_sphere_is_its_disc():
    sphere = uv_sphere(1.0, 64, 32)
    for w, h in ((160, 120), (640, 480)):
        r = quality.projected_radius_px(sphere, w, h)
        # frame_camera leaves an 8% margin: the disc's radius is about h / 2 / 1.08
        assert r == pytest.approx(h / 2 / 1.08, rel=0.03)
        # the estimate is of the outer shell's disc (cells of w/160 px blur its edge by about a cell)
        assert quality.covered_pixels(sphere, w, h) == pytest.approx(math.pi * r * r, rel=0.06)


# ------------------------------------------------------------------ on a scene it was not calibrated on
@pytest.mark.parametrize("mesh_name, size, pattern", [("teapot", (200, 150), "strands"),
                                                      ("sphere", (240, 180), "strands"),
                                                      ("teapot", (200, 150), "report")])
def test_chosen_configuration_meets_its_target_off_the_calibrated_sizes(gl, mesh_name, size, pattern):
    """The README's promise, at a size the shipped calibration never measured, for the default fur
    (the strands, and the report's pattern), with the asset's hair scale: a configuration qualifies
    when its prediction times the shipped margin is under the target, so the error measured for it
    is under the target, and the prediction is off by less than the margin."""
    from furscene.eval.metrics import flip_error
    from furscene.eval.reference import converged_reference
    from furscene.render.scene import default_scene

    curves = quality.default_curves()
    margin = curves["error_margin"]["factor"]
    mesh = load_mesh(mesh_name)
    w, h = size
    params = FurParams(pattern=pattern)
    cands = quality.candidates(params, mesh, w, h, curves)
    assert cands and all(c.note is None for c in cands), "the default look was not calibrated"
    errs = sorted(c.predicted_error for c in cands)
    target = errs[len(errs) // 3] * margin   # reachable with the margin, not by the most expensive choice
    choice = quality.choose_config(params, mesh, w, h, target_error=target, curves=curves)
    assert choice.predicted_error * margin <= target
    assert quality.parse_key(choice.key)["pattern"] == pattern
    gl.resize(w, h)
    scene, _ = default_scene(mesh, choice.params, w, h)
    img = gl.render_rgba(scene, 0.0)
    measured, _ = flip_error(converged_reference(gl, scene), img)
    ratio = measured / choice.predicted_error
    assert measured <= target, f"{choice}: measured FLIP {measured:.4f} over the target {target:.4f}"
    # the margin is the 90 % quantile of measured / predicted (high side); the same bound the
    # other way keeps a too pessimistic prediction (needlessly slow choices) from passing
    assert 1.0 / margin <= ratio <= margin, (
        f"{choice}: measured FLIP {measured:.4f}, predicted {choice.predicted_error:.4f}, ratio {ratio:.2f}, "
        f"margin {margin:.2f}")


def test_a_mesh_factor_is_its_own_for_each_draw_path(sphere):
    """A mesh harder than the sphere for the march but easier for the shells gets a factor for each
    path, and each path's prediction carries its own (one factor for both over-predicted one)."""
    teapot = load_mesh("teapot")
    curves = synthetic()
    sph = {c["key"]: c for c in curves["curves"] if c["radius_px"] == 100.0}
    for key, f in ((INST, 0.8), (MARCH, 1.8)):
        curves["curves"].append(_curve(key, 100.0, sph[key]["layers"], [f * v for v in sph[key]["object_error"]],
                                       mesh="teapot"))
    curves["mesh_factors"] = quality._mesh_factors(
        [dict(c, width=1, height=1) for c in curves["curves"] if c["radius_px"] == 100.0],
        {"sphere": quality.geometry_id(sphere), "teapot": quality.geometry_id(teapot)})
    by = curves["mesh_factors"]["teapot"]["by_method"]
    assert by["furscene-instanced"]["factor"] == pytest.approx(0.8)
    assert by["furscene-march"]["factor"] == pytest.approx(1.8)
    assert quality.mesh_factor(curves, teapot, "furscene-march") == pytest.approx(1.8)
    assert quality.mesh_factor(curves, teapot) == pytest.approx(math.sqrt(0.8 * 1.8))   # overall
    # each path's teapot prediction is the sphere's times that path's factor, at a size only the sphere
    # measured and at the teapot's own (its curve divided by its path's factor is the sphere's there)
    for (key, method, f), r in itertools.product(((INST, "furscene-instanced", 0.8), (MARCH, "furscene-march", 1.8)),
                                                 (25.0, 100.0)):
        got = quality.predict_error(curves, key, 16, r, object_error=True,
                                    factor=quality.mesh_factor(curves, teapot, method))
        as_sphere = [c for c in curves["curves"] if c["mesh"] == "sphere"] + [sph[key]]   # the teapot's, / f
        want = f * quality.predict_error(dict(curves, curves=as_sphere), key, 16, r, object_error=True)
        assert got == pytest.approx(want), (key, r)


def test_mesh_factors_carry_a_mesh_from_one_size_to_another(sphere):
    teapot = load_mesh("teapot")
    curves = synthetic()
    # the teapot measured at radius 100 only, twice as hard as the sphere there
    curves["curves"].append(_curve(INST, 100.0, (4, 8, 16, 30, 64), (0.80, 0.60, 0.40, 0.30, 0.24),
                                   mesh="teapot"))
    curves["mesh_factors"] = quality._mesh_factors(
        [dict(c, width=1, height=1) for c in curves["curves"] if c["radius_px"] == 100.0],
        {"sphere": quality.geometry_id(sphere), "teapot": quality.geometry_id(teapot)})
    assert curves["mesh_factors"]["teapot"]["factor"] == pytest.approx(2.0)
    assert quality.mesh_factor(curves, teapot) == pytest.approx(2.0)
    assert quality.mesh_factor(curves, sphere) == 1.0
    assert quality.mesh_factor(curves, uv_sphere(2.0, 12, 6)) == 1.0      # any sphere
    import trimesh

    box = load_mesh(trimesh.creation.box())
    assert not quality.is_sphere(box)
    assert quality.mesh_factor(curves, box) == pytest.approx(2.0)       # never seen: as the others
    # at radius 25 only the sphere was measured: the teapot's factor carries it there
    small = quality.predict_error(curves, INST, 16, 25.0, object_error=True, factor=2.0)
    assert small == pytest.approx(2.0 * quality.predict_error(curves, INST, 16, 25.0, object_error=True))



def test_time_model_prices_small_triangles_for_the_march():
    """The march runs its N steps in every fragment block llvmpipe shades for a triangle: the
    cost model has a triangles x layers term for it, so a model that charges it predicts the
    march's time growing with triangles x N."""
    from furscene.geometry.primitives import uv_sphere

    model = {"furscene-march": _model(const=3.0, px_layers=4e-5, tri_layers=1e-5)}
    coarse, fine = uv_sphere(segments=32, rings=16), uv_sphere(segments=400, rings=200)
    feats = quality.time_features("furscene-march", fine.n_faces, 1000.0, 320, 240, 64)
    assert feats[TIME_FEATURES.index("tri_layers")] == fine.n_faces * 64
    grow = [quality.predict_ms(model, "furscene-march", fine, 320, 240, n, covered_px=1000.0) -
            quality.predict_ms(model, "furscene-march", coarse, 320, 240, n, covered_px=1000.0) for n in (8, 64)]
    assert grow == pytest.approx([1e-5 * (fine.n_faces - coarse.n_faces) * n for n in (8, 64)], rel=1e-6)


def test_error_margin_is_cross_validated_and_applied(sphere):
    """The margin is the measured/predicted ratio at a size left out of the
    calibration; choose_config divides the target by it."""
    Ns = (4, 8, 16)
    # one configuration at two sizes whose object errors differ by 1.25x:
    # each predicts the other off by 1.25 (one way) or 0.8 (the other)
    curves = synthetic()
    curves["curves"] = [_curve(INST, 100.0, Ns, (0.40, 0.30, 0.20)),
                        _curve(INST, 200.0, Ns, (0.50, 0.375, 0.25))]
    m = quality.cross_validated_margin(curves, quantile=0.9)
    assert m["points"] == 6
    assert m["factor"] == pytest.approx(1.25, rel=1e-9)
    curves["error_margin"] = m
    params = FurParams(opacity="volume")
    # predictions mix both curves by projected size
    pred = {c.params.layers: c.predicted_error for c in quality.candidates(params, sphere, W, H, curves)}
    target = 0.5 * (pred[8] + pred[4])                  # N=8 qualifies on the prediction alone
    assert quality.choose(params, sphere, W, H, target_error=target, curves=curves, margin=1.0).layers == 8
    assert quality.choose(params, sphere, W, H, target_error=target, curves=curves).layers == 16
    with pytest.raises(ValueError, match=r"x 1\.25 margin"):
        quality.choose(params, sphere, W, H, target_error=0.9 * pred[16] * 1.25, curves=curves)
    with pytest.raises(ValueError, match="margin must be a finite number >= 1, got 0.5"):
        quality.choose(params, sphere, W, H, target_error=0.3, curves=curves, margin=0.5)


def test_no_configuration_is_offered_far_below_the_sizes_it_was_measured_at(sphere):
    """At 64x48 (radius ~22 px) only the instanced curve measured at radius 25 answers; march
    and the polygon, measured at radius 100 only (4.5x larger), are not offered. Above the
    measured sizes every configuration is (a smaller size's curve over-predicts)."""
    curves = synthetic()
    volume = FurParams(opacity="volume")
    assert {c.key for c in quality.candidates(volume, sphere, 64, 48, curves)} == {INST}
    assert {c.key for c in quality.candidates(volume, sphere, W, H, curves)} == {INST, MARCH, POLY}
    assert {c.key for c in quality.candidates(volume, sphere, 1280, 960, curves)} == {INST, MARCH, POLY}
    only_march = dict(curves, curves=[c for c in curves["curves"] if c["key"] == MARCH])
    with pytest.raises(ValueError, match="at 64x48: they were measured at larger sizes only"):
        quality.choose(volume, sphere, 64, 48, target_error=0.5, curves=only_march)


def test_margin_leaves_the_whole_size_out(sphere):
    """Two meshes measured at one size only: nothing predicts that size from another, so there is
    no cross-validated point (predicting one mesh from the other at the same size is not a step in size)."""
    curves = synthetic()
    curves["curves"] = [_curve(INST, 100.0, (4, 8, 16), (0.40, 0.30, 0.20)),
                        _curve(INST, 100.0, (4, 8, 16), (0.40, 0.30, 0.20), mesh="teapot")]
    assert quality.cross_validated_margin(curves) == {"factor": 1.0, "quantile": 0.9, "points": 0}


def test_shipped_margin_is_the_shipped_curves_own():
    """The margin in assets/ is what cross-validating the shipped curves gives (a stale margin, or
    one from a different rule, fails), over enough points to be a quantile."""
    curves = quality.default_curves()
    assert curves["error_margin"] == pytest.approx(quality.cross_validated_margin(curves), rel=1e-12)
    assert curves["error_margin"]["points"] >= 50
