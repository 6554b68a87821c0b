"""The lattice measure (furscene.eval.spectrum.axis_peak): it finds a jittered lattice's axis-aligned
peak and none in hairs placed at random; the default look's head-on close-up against it."""
from __future__ import annotations

import numpy as np
import pytest

from furscene.eval.spectrum import axis_peak, axis_profile, lattice_peak


def _discs(centres, size=256, radius=3.0):
    """An image of bright discs of ``radius`` pixels at ``centres`` (n, 2) over black, (size, size, 3)."""
    y, x = np.mgrid[0:size, 0:size] + 0.5
    img = np.zeros((size, size))
    for cx, cy in centres:
        img = np.maximum(img, np.clip(radius - np.hypot(x - cx, y - cy) + 0.5, 0.0, 1.0))
    return np.repeat(img[..., None], 3, axis=2)


def _jittered_lattice(pitch, jitter, size=256, seed=1):
    rng = np.random.default_rng(seed)
    n = int(size / pitch)
    c = (np.stack(np.meshgrid(np.arange(n), np.arange(n)), -1).reshape(-1, 2) + 0.5
         + jitter * (2.0 * rng.random((n * n, 2)) - 1.0)) * pitch
    return c


def test_axis_peak_finds_a_jittered_lattice_at_its_pitch():
    size, pitch = 256, 12.8                     # 20 cells across: the peak sits at spectral radius 20
    lattice = axis_peak(_discs(_jittered_lattice(pitch, 0.35, size), size))
    assert lattice["radius"] == 20, lattice
    assert lattice["peak"] > 12.0, lattice       # measured 25


def test_axis_peak_finds_no_peak_in_hairs_placed_at_random():
    size, n = 256, 400                           # the lattice's count of hairs, placed uniformly
    rng = np.random.default_rng(2)
    random = axis_peak(_discs(rng.random((n, 2)) * size, size))
    # the largest of ~250 noisy ratios: 3.2 to 5.1 over seeds 2, 5, 7, 11
    assert random["peak"] < 6.0, random


def test_axis_profile_is_about_one_for_isotropic_noise():
    rng = np.random.default_rng(3)
    _, qx, qy = axis_profile(rng.random((256, 256, 3)))
    assert 0.7 < np.median(qx) < 1.4 and 0.7 < np.median(qy) < 1.4, (np.median(qx), np.median(qy))


def test_axis_peak_refuses_a_tiny_image():
    with pytest.raises(ValueError, match="axis_peak needs an image of at least"):
        axis_peak(np.zeros((16, 16, 3)))


def _streaks(size=256, n=300, seed=0):
    """Hairs that all lie down the image: n vertical streaks 3 px wide, 10 to 30 px long, placed at random."""
    rng = np.random.default_rng(seed)
    y, x = np.mgrid[0:size, 0:size] + 0.5
    img = np.zeros((size, size))
    for _ in range(n):
        cx, cy = rng.random(2) * size
        img = np.maximum(img, np.clip(2.0 - np.abs(x - cx), 0.0, 1.0) * ((y > cy) & (y < cy + 10 + 20 * rng.random())))
    return np.repeat(img[..., None], 3, axis=2)


SEEDS = 8
NO_LATTICE = 3.0
"""lattice_peak over 8 seeds: hairs at random, streaks at random and roots over their whole cell give 1.9 to
2.2 (the largest of ~250 ratios of 8-image means); a lattice jittered 0.35 cells 16.9."""


def test_lattice_peak_finds_a_jittered_lattice_over_seeds():
    p = lattice_peak([_discs(_jittered_lattice(12.8, 0.35, seed=s)) for s in range(SEEDS)])
    assert p["radius"] == 20 and p["peak"] > 8.0, p


def test_lattice_peak_finds_none_in_random_hairs_streaks_or_roots_over_their_whole_cell():
    rng = np.random.default_rng(5)
    random = lattice_peak([_discs(rng.random((400, 2)) * 256) for _ in range(SEEDS)])
    streaks = [_streaks(seed=s) for s in range(SEEDS)]
    whole_cell = lattice_peak([_discs(_jittered_lattice(12.8, 0.5, seed=s)) for s in range(SEEDS)])
    assert random["peak"] < NO_LATTICE and whole_cell["peak"] < NO_LATTICE, (random, whole_cell)
    ridge = lattice_peak(streaks)
    assert ridge["peak"] < NO_LATTICE, ridge
    assert axis_peak(streaks)["peak"] > 10.0      # the ring ratio alone takes the ridge for a peak


def _head_on_close_up(gl, params, size=320):
    """The sphere seen head-on from 1.6 radii (its equator's UV cells line up with the image), the
    centre 256 x 256 of a size x size frame."""
    import furscene
    from furscene.render.scene import default_scene, look_at

    scene, _ = default_scene(furscene.load_mesh("sphere"), params, size, size)
    scene.set_pose(scene.main_camera_node, look_at((0.0, 0.0, 1.6), (0.0, 0.0, 0.0)))
    cam = scene.main_camera_node.camera
    cam.znear, cam.zfar = 0.02, 20.0
    gl.resize(size, size)
    img = gl.render_rgba(scene)
    assert np.isfinite(img).all()
    h = size // 2
    return img[h - 128:h + 128, h - 128:h + 128]


def _close_ups(gl, **kw):
    from furscene import FurParams

    return [_head_on_close_up(gl, FurParams(seed=s + 1, **kw)) for s in range(SEEDS)]


# the look before the flow and the two coats: cones standing on the normal, one coat, the report's alpha
OLD = dict(wind=False, lean=0.0, jitter_layers=False, undercoat_density=0.0, strand_thickness=0.4, strand_taper=1.0,
           strand_density=1500.0, opacity="report")


def test_a_guard_lattice_jittered_by_a_third_of_its_cell_shows_in_a_head_on_close_up(gl):
    """The old look's cones, wavy enough (0.4 + 0.25 cells of reach) that the 2x2 search holds roots only
    0.35 cells about their centres, as every look's were: the guard lattice shows at its pitch."""
    from furscene.fur.strands import uv_jitter

    assert uv_jitter(0.4, 0.25) == pytest.approx(0.35)
    p = lattice_peak(_close_ups(gl, **OLD, strand_wave=0.25))
    assert p["peak"] > 2.0 * NO_LATTICE and 10 <= p["radius"] <= 18, p


def test_the_default_look_shows_no_lattice_peak_in_a_head_on_close_up(gl):
    """The default look (the flow, two coats, jittered heights): its guard roots are uniform in their cells
    (the 2x2 search holds the default's 0.25 + 0.2 cells of reach with 0.5 of jitter), so the lattice leaves
    no peak (measured 4.3 at r = 14 with 0.35 cells, the guard lattice's pitch)."""
    p = lattice_peak(_close_ups(gl, wind=False))
    assert p["peak"] < NO_LATTICE, p


def test_the_default_coats_leave_no_lattice_peak_in_a_head_on_close_up(gl):
    """The default look without the flow (hairs standing, seen as round dots): neither coat's lattice shows."""
    p = lattice_peak(_close_ups(gl, wind=False, lean=0.0))
    assert p["peak"] < NO_LATTICE, p
