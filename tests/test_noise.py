"""Tests for furscene.fur.noise: tileable Perlin noise textures."""
import math

import numpy as np
import pytest

from furscene.fur import noise
from furscene.fur.noise import noise_cache_info, noise_layout, noise_texture, perlin_2d


def _reference_perlin(size, cells, seed):
    """Per-pixel loop implementation (one octave), lattice wrapped by ``% cells``."""
    rng = np.random.default_rng(seed)
    angle = rng.uniform(0.0, 2.0 * np.pi, size=(cells, cells))
    grad = np.stack([np.cos(angle), np.sin(angle)], axis=-1)

    def fade(t):
        return 6 * t**5 - 15 * t**4 + 10 * t**3

    out = np.empty((size, size))
    for y in range(size):
        for x in range(size):
            px, py = (x + 0.5) / size * cells, (y + 0.5) / size * cells
            ix, iy = math.floor(px), math.floor(py)
            fx, fy = px - ix, py - iy

            def dot(j, i, dx, dy):
                return grad[j % cells, i % cells] @ (dx, dy)

            n00 = dot(iy, ix, fx, fy)
            n10 = dot(iy, ix + 1, fx - 1, fy)
            n01 = dot(iy + 1, ix, fx, fy - 1)
            n11 = dot(iy + 1, ix + 1, fx - 1, fy - 1)
            bottom = n00 + fade(fx) * (n10 - n00)
            top = n01 + fade(fx) * (n11 - n01)
            out[y, x] = bottom + fade(fy) * (top - bottom)
    return np.clip(0.5 + out / math.sqrt(2.0), 0.0, 1.0)


#: Wrap-edge difference / neighbour difference: about 1 (0.6-1.7 observed)
#: for wrapping noise, 3-9 for non-wrapping noise at 16 texels per cell.
SEAM_LIMIT = 2.0


def _seam_ratio(tex):
    """Mean difference across the wrap edge over the mean neighbour difference.

    Both directions: columns (x wrap) and rows (y wrap).
    """
    wrap = np.concatenate([np.abs(tex[:, 0] - tex[:, -1]).ravel(),
                           np.abs(tex[0, :] - tex[-1, :]).ravel()])
    neighbour = np.concatenate([np.abs(np.diff(tex, axis=1)).ravel(),
                                np.abs(np.diff(tex, axis=0)).ravel()])
    return wrap.mean() / neighbour.mean()


# --------------------------------------------------------------- perlin_2d

def test_shape_dtype_range():
    tex = perlin_2d(64, 8, 1)
    assert tex.shape == (64, 64)
    assert tex.dtype == np.float32
    assert np.all(np.isfinite(tex))
    assert tex.min() >= 0.0 and tex.max() <= 1.0


@pytest.mark.parametrize("size, cells", [(16, 3), (32, 5), (8, 1), (32, 32)])
def test_matches_reference_loop(size, cells):
    expected = _reference_perlin(size, cells, 7)
    np.testing.assert_allclose(perlin_2d(size, cells, 7), expected, atol=1e-6)


def test_deterministic_same_seed_identical_bytes():
    a = perlin_2d(128, 16, 42, octaves=3)
    b = perlin_2d(128, 16, 42, octaves=3)
    assert a.tobytes() == b.tobytes()


def test_different_seed_differs():
    a = perlin_2d(128, 16, 1)
    b = perlin_2d(128, 16, 2)
    assert not np.array_equal(a, b)
    assert np.abs(a - b).mean() > 0.05


@pytest.mark.parametrize("octaves", [1, 2, 4])
def test_mean_and_std(octaves):
    tex = perlin_2d(256, 16, 3, octaves=octaves)
    assert abs(float(tex.mean()) - 0.5) < 0.05
    assert 0.05 < float(tex.std()) < 0.3
    assert tex.min() >= 0.0 and tex.max() <= 1.0


def test_fixed_affine_map_not_min_max_normalised():
    # Per-image min/max normalisation would hit 0 and 1 exactly.
    tex = perlin_2d(256, 16, 5)
    assert tex.min() > 0.0 and tex.max() < 1.0
    # A sub-block equals the reference map 0.5 + v / sqrt(2) of the raw noise.
    np.testing.assert_allclose(tex[:8, :8], _reference_perlin(256, 16, 5)[:8, :8], atol=1e-6)


@pytest.mark.parametrize("size, cells, octaves", [(64, 8, 1), (128, 16, 2), (64, 5, 2),
                                                  (128, 3, 1)])
def test_tileable_no_seam(size, cells, octaves):
    tex = perlin_2d(size, cells, 11, octaves=octaves)
    ratio = _seam_ratio(tex)
    assert 0.3 < ratio < SEAM_LIMIT, ratio


@pytest.mark.parametrize("seed", range(8))
def test_seam_check_detects_non_wrapping_noise(seed):
    # A quarter of a texture with twice the cells per side is Perlin noise
    # with the same statistics whose lattice does not wrap at the crop
    # edge (as a non-wrapping implementation would produce): the seam check
    # must reject it, or the tileability tests prove nothing.
    crop = perlin_2d(256, 16, seed, octaves=2)[:128, :128]
    assert _seam_ratio(crop) > SEAM_LIMIT


def test_tiled_mosaic_is_seamless():
    tex = perlin_2d(64, 8, 11)
    mosaic = np.tile(tex, (2, 2))
    across = np.abs(mosaic[:, 63] - mosaic[:, 64]).mean()
    typical = np.abs(np.diff(mosaic, axis=1)).mean()
    assert across < SEAM_LIMIT * typical


def test_cells_need_not_divide_size():
    tex = perlin_2d(64, 7, 2, octaves=2)
    assert tex.shape == (64, 64)
    assert 0.3 < _seam_ratio(tex) < SEAM_LIMIT


def test_octaves_change_texture_but_stay_normalised():
    one = perlin_2d(128, 8, 4, octaves=1)
    two = perlin_2d(128, 8, 4, octaves=2)
    assert not np.array_equal(one, two)
    # The first octave dominates: strongly correlated.
    assert np.corrcoef(one.ravel(), two.ravel())[0, 1] > 0.7


@pytest.mark.parametrize("kwargs", [
    dict(size=3, cells=2, seed=0), dict(size=0, cells=2, seed=0),
    dict(size=48, cells=2, seed=0), dict(size=2, cells=1, seed=0),
    dict(size=64.0, cells=2, seed=0), dict(size=True, cells=2, seed=0),
    dict(size=64, cells=0, seed=0), dict(size=64, cells=-1, seed=0),
    dict(size=64, cells=2.5, seed=0),
    dict(size=64, cells=2, seed=-1), dict(size=64, cells=2, seed=1.5),
    dict(size=64, cells=2, seed=True), dict(size=64, cells=2, seed="1"),
    dict(size=64, cells=2, seed=None),
    dict(size=64, cells=2, seed=0, octaves=0), dict(size=64, cells=2, seed=0, octaves=1.0),
])
def test_perlin_bad_arguments(kwargs):
    with pytest.raises(ValueError):
        perlin_2d(**kwargs)


def test_perlin_error_names_value():
    with pytest.raises(ValueError, match="size.*48"):
        perlin_2d(48, 2, 0)
    with pytest.raises(ValueError, match="seed.*-3"):
        perlin_2d(64, 2, -3)


def test_numpy_integers_accepted():
    a = perlin_2d(np.int64(32), np.int32(4), np.uint8(3))
    b = perlin_2d(32, 4, 3)
    assert a.tobytes() == b.tobytes()


# ------------------------------------------------------------ noise_layout

def test_layout_formula():
    for f in [1e-3, 1.0, 50.0, 100.0, 200.0, 500.0, 1000.0, 5000.0, 1e4, 1e5]:
        size, cells = noise_layout(f)
        expected_cells = min(max(math.floor(f / (2 * math.pi) / 4 + 0.5), 2), 256)
        assert cells == expected_cells
        assert size & (size - 1) == 0
        assert 64 <= size <= 2048
        assert size >= min(8 * cells, 2048)
        assert size == min(max(1 << (8 * cells - 1).bit_length(), 64), 2048)


def test_layout_grows_with_frequency_and_clamps():
    freqs = np.geomspace(1e-3, 1e5, 200)
    layouts = [noise_layout(float(f)) for f in freqs]
    sizes = [s for s, _ in layouts]
    cells = [c for _, c in layouts]
    assert all(b >= a for a, b in zip(sizes, sizes[1:]))
    assert all(b >= a for a, b in zip(cells, cells[1:]))
    assert noise_layout(1e-3) == (64, 2)
    assert noise_layout(1e5) == (2048, 256)
    assert min(cells) == 2 and max(cells) == 256
    assert min(sizes) == 64 and max(sizes) == 2048
    assert noise_layout(1000.0) == (512, 40)


@pytest.mark.parametrize("bad", [0, 0.0, -1.0, float("nan"), float("inf"), -float("inf"),
                                 "100", None, True, 1 + 2j])
def test_layout_bad_frequency(bad):
    with pytest.raises(ValueError, match="frequency"):
        noise_layout(bad)


def test_layout_accepts_numpy_float():
    assert noise_layout(np.float32(1000.0)) == noise_layout(1000.0)


# ----------------------------------------------------------- noise_texture

def test_texture_shape_dtype_range_readonly():
    tex = noise_texture(1000.0, 3)
    size, cells = noise_layout(1000.0)
    # R, G, B: s jitter, t jitter, frequency variation; no spare channel nothing reads
    assert tex.shape == (size, size, 3)
    assert tex.dtype == np.float32
    assert np.all(np.isfinite(tex))
    assert tex.min() >= 0.0 and tex.max() <= 1.0
    assert not tex.flags.writeable
    with pytest.raises(ValueError):
        tex[0, 0, 0] = 1.0
    with pytest.raises(ValueError):
        tex.setflags(write=True)


def test_texture_channels_independent():
    tex = noise_texture(1000.0, 3)
    chans = tex.reshape(-1, 3).T
    corr = np.corrcoef(chans)
    off_diag = corr[~np.eye(3, dtype=bool)]
    assert np.all(np.abs(off_diag) < 0.3)
    for k in range(3):
        assert abs(float(chans[k].mean()) - 0.5) < 0.05
        assert float(chans[k].std()) > 0.05
        assert 0.3 < _seam_ratio(tex[..., k]) < SEAM_LIMIT


def test_texture_channel_is_two_octave_perlin():
    size, cells = noise_layout(300.0)
    tex = noise_texture(300.0, 5)
    seeds = noise._channel_seeds(5)
    assert len(set(seeds)) == 3
    for k, s in enumerate(seeds):
        np.testing.assert_array_equal(tex[..., k], perlin_2d(size, cells, s, octaves=2))


def test_texture_deterministic_and_seed_dependent():
    noise.noise_cache_clear()
    a = np.array(noise_texture(500.0, 1))
    noise.noise_cache_clear()
    b = np.array(noise_texture(500.0, 1))
    assert a.tobytes() == b.tobytes()
    c = noise_texture(500.0, 2)
    assert not np.array_equal(a, c)


def test_cache_hit_on_second_call():
    noise.noise_cache_clear()
    first = noise_texture(700.0, 9)
    info = noise_cache_info()
    assert info.misses == 1 and info.hits == 0
    second = noise_texture(700.0, 9)
    info2 = noise_cache_info()
    assert info2.hits == info.hits + 1
    assert info2.misses == info.misses
    assert second is first


def test_cache_shared_by_frequencies_with_same_layout():
    # 1e4 and 1e5 both clamp to (2048, 256): no regeneration.  Use small
    # frequencies with the same layout to keep the test fast.
    assert noise_layout(0.5) == noise_layout(20.0)
    noise.noise_cache_clear()
    a = noise_texture(0.5, 4)
    b = noise_texture(20.0, 4)
    assert b is a
    assert noise_cache_info().misses == 1 and noise_cache_info().hits == 1
    # A different seed or a different layout is a miss.
    noise_texture(20.0, 5)
    noise_texture(1000.0, 4)
    assert noise_cache_info().misses == 3


def test_cache_info_fields():
    info = noise_cache_info()
    assert info.maxsize == 8


@pytest.mark.parametrize("freq, seed", [(0.0, 1), (float("nan"), 1), (100.0, -1),
                                        (100.0, True), (100.0, 1.0), (100.0, "1")])
def test_texture_bad_arguments(freq, seed):
    with pytest.raises(ValueError):
        noise_texture(freq, seed)
