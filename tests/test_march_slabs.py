"""The sliced march (FurParams.march_slabs): every layer marched exactly once, inside out.

One slab is the march as it was; one slab per layer is the instanced shells
(each fragment marches only its own layer, at its own point); in between,
slabs follow a bumpy surface more closely than one march from the outer shell.
"""
from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from furscene import FurParams, load_mesh
from furscene.fur.params import ParameterError
from furscene.render.passes import march_slabs
from furscene.render.scene import default_scene


def _walked(n_layers, slabs):
    """The layers each slab's fragments walk, bottom slab first (as fur_march.frag's loop)."""
    first, stride, count, per = march_slabs(n_layers, slabs)
    out = []
    for i in range(count):
        top = first + i * stride
        out.append(list(range(top, max(top - per + 1, 1) - 1, -1)))
    return out


@pytest.mark.parametrize("n_layers", [2, 3, 8, 16, 29, 30, 31, 64])
@pytest.mark.parametrize("slabs", [1, 2, 3, 4, 7, 29, 100])
def test_slabs_walk_every_layer_once_top_shell_outermost(n_layers, slabs):
    walked = _walked(n_layers, slabs)
    flat = [k for slab in walked for k in slab]
    assert sorted(flat) == list(range(1, n_layers)), walked
    assert walked[-1][0] == n_layers - 1                    # the outer shell is the last slab's
    assert len(walked) <= min(slabs, n_layers - 1)
    tops = [s[0] for s in walked]
    assert tops == sorted(tops)                             # drawn inside out: over the slabs below
    sizes = [len(s) for s in walked]
    assert all(s == sizes[-1] for s in sizes[1:]) and sizes[0] <= sizes[-1]   # only the bottom one short


def test_one_layer_marches_nothing():
    assert march_slabs(1, 3) == (0, 1, 1, 1)


def _render(gl, params, mesh="sphere", w=160, h=120, fragment_light=False):
    gl.resize(w, h)
    scene, _ = default_scene(mesh if not isinstance(mesh, str) else load_mesh(mesh), params, w, h)
    if fragment_light:   # black lights: the shells light per fragment, as the march does (not at the vertices)
        import pyrender
        from furscene.fur.constants import LIGHT_VERTEX_MAX_LIGHTS
        for k in range(LIGHT_VERTEX_MAX_LIGHTS):
            scene.add(pyrender.DirectionalLight(color=np.ones(3), intensity=0.0), name=f"black{k}")
    return gl.render_rgba(scene, 0.0)


@pytest.mark.parametrize("mesh, fur_space", [("sphere", "uv"), ("sphere", "solid"), ("teapot", "solid")])
@pytest.mark.parametrize("look", [{"opacity": "report"}, {"pattern": "report", "aa": True}])
def test_one_slab_per_layer_is_the_instanced_shells(gl, mesh, fur_space, look):
    # each fragment then marches only its own layer at its own point, with the shells' fur sample
    # (fur_sample_pars_fragment.glsl): the shells' image in every fur space, for the strands and the
    # report's pattern (its noise, tilt and anti-aliasing). Not the same: the shells' jittered heights
    # (a sampling the march does not share: off here) and the volume opacity's path through a layer,
    # whose |n.v| the march floors at its march_min_cos (the report's opacity here).
    base = FurParams(jitter_layers=False, fur_space=fur_space, **look)
    # (both lit per fragment: the shells' vertex lighting has its own test, test_depth.py)
    shells = _render(gl, base.replace(draw="instanced"), mesh, fragment_light=True)
    sliced = _render(gl, base.replace(draw="march", march_slabs=29), mesh, fragment_light=True)
    one = _render(gl, base.replace(draw="march"), mesh)
    d = np.abs(sliced - shells)
    # float rounding of the march's ray arithmetic (t = 0 at its own shell) and hair edges a
    # rounding away from a pixel (measured: mean <= 1.7e-5, 99th percentile <= 4.9e-4 on llvmpipe);
    # a layer missed or drawn twice, or another filter, moves the mean by > 1e-3
    assert d.mean() < 5e-5 and np.percentile(d, 99) < 1e-3, (d.mean(), np.percentile(d, 99))
    assert np.abs(one - shells).mean() > 20 * d.mean()     # the one-slab march is another image


def test_slabs_follow_a_bumpy_surface_more_closely(gl):
    sys.path.insert(0, str(__import__("pathlib").Path(__file__).parent))
    from asset_builders import bumpy_sphere
    from furscene.eval.evaluate import errors
    from furscene.eval.reference import converged_reference
    from furscene.geometry.loading import from_trimesh

    mesh = from_trimesh(bumpy_sphere(4, 0.25, 6.0), "bumpy")
    w, h = 320, 240
    gl.resize(w, h)
    scene, _ = default_scene(mesh, FurParams(), w, h)
    ref = converged_reference(gl, scene, 0.0)
    flip = {k: errors(ref, _render(gl, FurParams(draw="march", march_slabs=k), mesh, w, h))["flip"]
            for k in (1, 3)}
    # measured 0.1003 (one slab) and 0.0967 (three) on llvmpipe
    assert flip[3] < 0.99 * flip[1], flip


@pytest.mark.parametrize("bad", [0, -1, 1.5, True, "3"])
def test_march_slabs_validated(bad):
    with pytest.raises(ParameterError, match="march_slabs must be"):
        FurParams(march_slabs=bad)


def test_cli_march_slabs(tmp_path):
    out = tmp_path / "m.png"
    ok = subprocess.run([sys.executable, "-m", "furscene", "render", "sphere", "-o", str(out), "--size", "64x48",
                         "--draw", "march", "--march-slabs", "3"], capture_output=True, text=True)
    assert ok.returncode == 0, ok.stderr
    assert out.is_file()
    bad = subprocess.run([sys.executable, "-m", "furscene", "render", "sphere", "-o", str(tmp_path / "x.png"),
                          "--march-slabs", "0"], capture_output=True, text=True)
    assert bad.returncode != 0
    assert bad.stderr.strip().splitlines() == ["furscene: error: march_slabs must be >= 1, got 0"]
    assert not (tmp_path / "x.png").exists()


# -- the report pattern's noise read at a slab's two ends --------------------------------

def test_noise_at_slab_ends_only_for_short_slabs_of_the_noisy_report_pattern():
    from furscene.render.variant import march_switches

    report = FurParams(pattern="report", noise=True, draw="march", march_slabs=4)
    assert march_switches(report, 30, march_slabs(30, 4)[3]) == {"FUR_MARCH_NOISE_ENDS": 1}   # 8 of 30 layers
    assert march_switches(report, 30, march_slabs(30, 2)[3]) == {}       # 15 of 30: the noise bends on the way
    assert march_switches(report, 30, march_slabs(30, 1)[3]) == {}       # the one-slab march
    assert march_switches(report, 8, march_slabs(8, 4)[3]) == {"FUR_MARCH_NOISE_ENDS": 1}   # 2 of 8 layers
    assert march_switches(report.replace(noise=False), 30, 8) == {}
    assert march_switches(report.replace(pattern="strands"), 30, 8) == {}


def test_noise_at_slab_ends_keeps_the_per_sample_image(gl, monkeypatch):
    import furscene.render.passes as passes

    p = FurParams(pattern="report", opacity="report", noise=True, wind=True, draw="march", march_slabs=6)
    ends = _render(gl, p)
    monkeypatch.setattr(passes, "march_switches", lambda *a: {})
    per_sample = _render(gl, p)
    d = np.abs(ends - per_sample)
    # measured at 640x480 (6 slabs): FLIP 0.0862/0.0864/0.0865 (seeds 0-2) against 0.0861/0.0863/0.0866
    assert 0.0 < d.mean() < 0.01 and np.percentile(d, 99) < 0.2, (d.mean(), np.percentile(d, 99))


@pytest.mark.parametrize("slabs", [1, 4])
def test_a_bright_march_over_the_skin_stays_in_range(gl, slabs):
    # a highlight past 1 was clamped in colour but not bounded by the march's coverage: premultiplied
    # "over" then left [0, 1] (1.0018 with one slab, 2.25 with four, at specular 20)
    gl.resize(64, 48)
    p = FurParams(pattern="report", draw="march", march_slabs=slabs, specular=20.0, wind_strength=100.0)
    scene, _ = default_scene(load_mesh("sphere"), p, 64, 48)
    img = gl.render_rgba(scene, 1e6)
    assert np.isfinite(img).all() and img.min() >= 0.0 and img.max() <= 1.0, (img.min(), img.max())
