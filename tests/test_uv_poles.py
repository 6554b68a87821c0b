"""A lat-long UV layout's poles get hair as fine as its equator's (a cap lattice at each pole)."""
from __future__ import annotations

import numpy as np
import pytest

from furscene import load_mesh
from furscene.fur.params import FurParams
from furscene.geometry.uvpoles import latlong_uvs
from furscene.render import variant


def test_a_latlong_layout_is_recognised_and_nothing_else():
    sphere, teapot = load_mesh("sphere"), load_mesh("teapot")
    assert sphere.latlong_uvs and not teapot.latlong_uvs
    p, uv = sphere.positions, sphere.uvs
    assert latlong_uvs(p, np.stack([1.0 - uv[:, 0], uv[:, 1]], 1))          # either way round
    assert latlong_uvs(p @ np.array([[0, 1, 0], [0, 0, 1], [1, 0, 0]], float), uv)   # any axis
    assert not latlong_uvs(p * [1.0, 0.5, 1.0], uv)                         # not a sphere
    assert not latlong_uvs(p, uv * [1.0, 0.5])                              # t not the polar angle
    assert not latlong_uvs(p, np.stack([uv[:, 0] ** 2, uv[:, 1]], 1))      # s not the longitude
    # only uv strands take the cap (the solid fur and the report's function have no pole to mend)
    assert "FUR_UV_POLES" in variant.shader_defines(FurParams(), "uv", skin=False, mesh=sphere)
    assert "FUR_UV_POLES" not in variant.shader_defines(FurParams(), "solid", skin=False, mesh=sphere)
    assert "FUR_UV_POLES" not in variant.shader_defines(FurParams(pattern="report"), "uv", skin=False, mesh=sphere)
    assert "FUR_UV_POLES" not in variant.shader_defines(FurParams(), "uv", skin=False, mesh=teapot)


def test_uvs_moved_far_by_whole_numbers_keep_the_caps():
    """The shells get far UVs shifted back by a whole number (float32 would round them): the caps' test
    sees the same UVs, so a sphere whose UVs were moved by 1e6 still gets its caps and the same image."""
    m = load_mesh("sphere")
    p, uv = m.positions, m.fur_uvs
    assert latlong_uvs(p, uv + 1e6) and latlong_uvs(p, uv - 3e4)
    assert not latlong_uvs(p, uv + 1.0)        # a near offset is uploaded as it is: no layout there


def _frequency(a):
    """Mean spatial frequency of an image's power spectrum (cycles a pixel): the hair pattern's fineness."""
    power = np.abs(np.fft.fft2(a - a.mean())) ** 2
    f = np.fft.fftfreq(a.shape[0])
    fr = np.hypot(*np.meshgrid(f, f))
    return float((power * fr).sum() / max(power.sum(), 1e-30))


def _shell_alpha(gl, mesh, params, eye, size=256, half=0.3, layer=2):
    """One low shell's alpha, orthographic, 2 ``half`` radii across, looking at the centre from ``eye``."""
    import pyrender

    from diagnostics import layer_only
    from furscene.render.scene import add_fur, look_at
    scene = pyrender.Scene(bg_color=(0.0, 0.0, 0.0, 0.0), ambient_light=(0.3, 0.3, 0.3))
    add_fur(scene, mesh, params)
    eye = np.asarray(eye, float)
    scene.add(pyrender.OrthographicCamera(xmag=half, ymag=half, znear=0.01, zfar=20.0), pose=look_at(eye, (0, 0, 0)))
    scene.add(pyrender.DirectionalLight(intensity=3.0), pose=look_at(eye + (1.0, 1.5, 0.0), (0, 0, 0)))
    gl.resize(size, size)
    with layer_only(gl, layer):
        return gl.render_rgba(scene)[..., 3]


@pytest.mark.parametrize("eye", [(0.0, 5.0, 0.001), (0.0, -5.0, 0.001)], ids=["north", "south"])
def test_the_sphere_pole_hair_is_as_fine_as_its_equators(gl, eye):
    sphere = load_mesh("sphere")
    p = FurParams(fur_space="uv", wind=False, lean=0.0, undercoat_density=0.0, jitter_layers=False, layers=16)
    ratio = _frequency(_shell_alpha(gl, sphere, p, eye)) / _frequency(_shell_alpha(gl, sphere, p, (0.0, 0.0, 5.0)))
    # measured 1.00 (solid fur, which has no pole, 1.005); 1.82 on the uv lattice alone (a star of thin hairs)
    assert 0.85 < ratio < 1.15, ratio
