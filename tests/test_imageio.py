"""Tests for furscene.io.imageio: output path checks and atomic image writes."""
import os
import stat
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from furscene.io import imageio
from furscene.io.imageio import (check_output_path, display_from_linear, frame_paths,
                              linear_from_display, premultiplied_from_straight, read_image,
                              straight_from_premultiplied, to_uint8, write_image)


def _image(h=5, w=7, seed=0):
    rng = np.random.default_rng(seed)
    return rng.random((h, w, 4)).astype(np.float32)


def _premultiplied(h=5, w=7, seed=0):
    """A valid premultiplied image (colour <= alpha), with one fully transparent pixel."""
    rng = np.random.default_rng(seed)
    straight = rng.random((h, w, 4))
    straight[..., 3] = 0.05 + 0.95 * straight[..., 3]
    straight[0, 0] = 0.0
    x = straight.copy()
    x[..., :3] *= x[..., 3:]
    return x.astype(np.float32)


def _listdir(d):
    return sorted(os.listdir(d))


# ------------------------------------------------------ check_output_path

def test_check_output_path_ok(tmp_path):
    for name in ("a.png", "b.npy", "C.PNG", "d.NpY"):
        assert check_output_path(tmp_path / name) == tmp_path / name
    assert check_output_path(str(tmp_path / "e.png")) == tmp_path / "e.png"


def test_check_output_path_relative(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert check_output_path("out.png") == Path("out.png")


def test_bad_extension_message(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ValueError) as err:
        check_output_path("x.jpg")
    assert str(err.value) == \
        "cannot write 'x.jpg': unsupported extension '.jpg' (use .png or .npy)"


def test_missing_extension(tmp_path):
    with pytest.raises(ValueError, match="missing extension"):
        check_output_path(tmp_path / "noext")


def test_custom_allowed(tmp_path):
    assert check_output_path(tmp_path / "a.npy", allowed=(".npy",)) == tmp_path / "a.npy"
    with pytest.raises(ValueError, match=r"\(use \.npy\)"):
        check_output_path(tmp_path / "a.png", allowed=(".npy",))
    assert check_output_path(tmp_path / "a.NPY", allowed=".npy") == tmp_path / "a.NPY"


def test_missing_directory(tmp_path):
    target = tmp_path / "nope" / "x.png"
    with pytest.raises(ValueError) as err:
        check_output_path(target)
    msg = str(err.value)
    assert str(target) in msg and "does not exist" in msg and str(tmp_path / "nope") in msg
    assert "\n" not in msg


def test_parent_is_a_file(tmp_path):
    (tmp_path / "file").write_text("x")
    with pytest.raises(ValueError, match="not a directory"):
        check_output_path(tmp_path / "file" / "x.png")


def test_directory_as_output(tmp_path):
    target = tmp_path / "out.png"
    target.mkdir()
    with pytest.raises(ValueError) as err:
        check_output_path(target)
    assert str(target) in str(err.value) and "directory" in str(err.value)


@pytest.mark.skipif(not hasattr(os, "geteuid") or os.geteuid() == 0,
                    reason="root ignores directory permissions")
def test_unwritable_directory(tmp_path):
    d = tmp_path / "ro"
    d.mkdir()
    d.chmod(0o500)
    try:
        with pytest.raises(ValueError) as err:
            check_output_path(d / "x.png")
        assert str(d / "x.png") in str(err.value) and "not writable" in str(err.value)
    finally:
        d.chmod(0o700)


def test_unwritable_directory_simulated(tmp_path, monkeypatch):
    # Runs as root too: os.access is what the check relies on.
    monkeypatch.setattr(imageio.os, "access", lambda path, mode: False)
    with pytest.raises(ValueError) as err:
        check_output_path(tmp_path / "x.png")
    assert str(tmp_path / "x.png") in str(err.value)
    assert f"directory '{tmp_path}' is not writable" in str(err.value)


def test_not_a_path():
    with pytest.raises(ValueError):
        check_output_path(12)


# ------------------------------------------------------------ frame_paths

def test_frame_paths_d():
    assert frame_paths("f%d.png", 3) == [Path("f0.png"), Path("f1.png"), Path("f2.png")]


def test_frame_paths_zero_padded():
    paths = frame_paths("out/frame_%04d.png", 30)
    assert len(paths) == 30
    assert paths[0] == Path("out/frame_0000.png")
    assert paths[29] == Path("out/frame_0029.png")
    assert len(set(paths)) == 30


def test_frame_paths_width_and_start():
    assert frame_paths("f%3d.npy", 2, start=9) == [Path("f  9.npy"), Path("f 10.npy")]
    # Numbers wider than the field just grow, as in printf.
    assert frame_paths("f%02d.png", 1, start=123) == [Path("f123.png")]


def test_frame_paths_literal_percent():
    assert frame_paths("100%%_%d.png", 2) == [Path("100%_0.png"), Path("100%_1.png")]
    # "%%d" is a literal "%d", not a field.
    with pytest.raises(ValueError, match="needs a %d-style frame number"):
        frame_paths("x%%d.png", 2)
    assert frame_paths("x%%d.png", 1) == [Path("x%d.png")]


def test_frame_paths_single_frame_without_field():
    assert frame_paths("x.png", 1) == [Path("x.png")]
    assert frame_paths(Path("a/b.npy"), 1) == [Path("a/b.npy")]
    assert frame_paths("x%d.png", 1) == [Path("x0.png")]


def test_frame_paths_missing_field_message():
    with pytest.raises(ValueError) as err:
        frame_paths("x.png", 30)
    assert str(err.value) == "output 'x.png' needs a %d-style frame number for 30 frames"


@pytest.mark.parametrize("pattern", ["x%s.png", "x%f.png", "x%.png", "x%-3d.png"])
def test_frame_paths_other_percent_is_not_a_field(pattern):
    with pytest.raises(ValueError, match="needs a %d-style"):
        frame_paths(pattern, 2)


def test_frame_paths_two_fields():
    with pytest.raises(ValueError, match="2 %d-style"):
        frame_paths("a%d_%04d.png", 3)
    with pytest.raises(ValueError):
        frame_paths("a%d_%d.png", 1)


@pytest.mark.parametrize("n", [0, -1, 2.0, True, None])
def test_frame_paths_bad_count(n):
    with pytest.raises(ValueError):
        frame_paths("x%d.png", n)


def test_frame_paths_bad_start():
    with pytest.raises(ValueError):
        frame_paths("x%d.png", 2, start=-1)


# ----------------------------------------------------------- conversions

def test_to_uint8_rounding_and_clip():
    x = np.array([[[0.0, 1.0, 0.5, 1.0 / 255 * 0.49],
                   [-0.3, 1.7, 0.501 / 255, 254.5 / 255]]], dtype=np.float32)
    u = to_uint8(x)
    assert u.dtype == np.uint8 and u.shape == x.shape
    assert u.tolist() == [[[0, 255, 128, 0], [0, 255, 1, 254]]]


def test_to_uint8_nan_and_inf():
    x = np.array([[[np.nan, np.inf, -np.inf, 0.2]]], dtype=np.float64)
    assert to_uint8(x).tolist() == [[[0, 255, 0, 51]]]


def test_to_uint8_rejects_integers():
    with pytest.raises(ValueError, match="dtype"):
        to_uint8(np.zeros((2, 2, 4), dtype=np.uint8))


def test_gamma_round_trip_and_alpha_untouched():
    x = _image()
    lin = linear_from_display(x)
    assert lin.dtype == np.float32
    np.testing.assert_allclose(lin[..., :3], x[..., :3].astype(np.float64) ** 2.2, rtol=1e-5)
    np.testing.assert_array_equal(lin[..., 3], x[..., 3])
    back = display_from_linear(lin)
    np.testing.assert_allclose(back, x, atol=1e-6)
    rgb = x[..., :3].astype(np.float64)
    np.testing.assert_allclose(display_from_linear(linear_from_display(rgb, 1.8), 1.8), rgb,
                               atol=1e-12)


def test_gamma_negative_clipped_no_nan():
    x = np.array([[-0.5, -1e-9, 0.25, -2.0]])
    lin = linear_from_display(x)
    assert np.all(np.isfinite(lin))
    assert lin[0, :3].tolist() == [0.0, 0.0, 0.25 ** 2.2]
    assert lin[0, 3] == -2.0   # alpha is passed through
    assert np.all(np.isfinite(display_from_linear(x)))


def test_gamma_does_not_modify_input():
    x = _image()
    before = x.copy()
    linear_from_display(x)
    display_from_linear(x)
    np.testing.assert_array_equal(x, before)


@pytest.mark.parametrize("bad", [0.0, -2.2, float("nan"), float("inf"), "2.2", True])
def test_gamma_bad(bad):
    with pytest.raises(ValueError, match="gamma"):
        linear_from_display(_image(), bad)


def test_gamma_bad_shape():
    with pytest.raises(ValueError, match="shape"):
        linear_from_display(np.zeros((4, 4, 2)))


# ----------------------------------------------------- write / read images

def test_png_round_trip_rgba(tmp_path):
    """The PNG holds straight alpha; read back, it is the premultiplied input (to 8-bit rounding)."""
    x = _premultiplied(6, 9)
    target = tmp_path / "img.png"
    assert write_image(target, x) == 0
    with Image.open(target) as im:
        assert im.mode == "RGBA" and im.size == (9, 6)
        stored = np.asarray(im)
    np.testing.assert_array_equal(stored, to_uint8(straight_from_premultiplied(x)))
    y = read_image(target)
    assert y.shape == x.shape and y.dtype == np.float32
    # straight colour and alpha each round by 0.5/255; their product by up to 1/255
    assert np.abs(y - x).max() <= 1.0 / 255 + 1e-6


def test_png_stores_straight_alpha(tmp_path):
    """A half-covered pixel of premultiplied colour 0.25 is stored as colour 0.5, alpha 0.5."""
    x = np.zeros((1, 2, 4), dtype=np.float32)
    x[0, 0] = (0.25, 0.1, 0.0, 0.5)
    x[0, 1] = (0.3, 0.3, 0.3, 1.0)
    target = tmp_path / "half.png"
    write_image(target, x)
    with Image.open(target) as im:
        assert im.getpixel((0, 0)) == (128, 51, 0, 128)
        assert im.getpixel((1, 0)) == (77, 77, 77, 255)


def test_png_top_row_first(tmp_path):
    x = np.zeros((4, 3, 4), dtype=np.float32)
    x[0, :, 0] = 1.0      # top row red
    x[..., 3] = 1.0
    target = tmp_path / "rows.png"
    write_image(target, x)
    with Image.open(target) as im:
        assert im.getpixel((0, 0)) == (255, 0, 0, 255)
        assert im.getpixel((0, 3)) == (0, 0, 0, 255)


def test_png_without_alpha(tmp_path):
    x = _image()
    x[..., 3] = 0.25
    target = tmp_path / "rgb.png"
    write_image(target, x, alpha=False)
    with Image.open(target) as im:
        assert im.mode == "RGB"
    y = read_image(target)
    assert np.abs(y[..., :3] - x[..., :3]).max() <= 1 / 255
    np.testing.assert_array_equal(y[..., 3], 1.0)


def test_npy_is_premultiplied_linear_and_round_trips(tmp_path):
    """The .npy holds alpha * (straight display colour) ** 2.2; read back, it is the input."""
    x = _premultiplied(8, 8)
    x[0, 1, :3] = x[0, 1, 3]          # a white, partly covered pixel
    target = tmp_path / "img.npy"
    assert write_image(target, x) == 0
    raw = np.load(target)
    assert raw.dtype == np.float32 and raw.shape == (8, 8, 4)
    a = x[..., 3:].astype(np.float64)
    straight = np.divide(x[..., :3], a, out=np.zeros((8, 8, 3)), where=a > 0)
    np.testing.assert_allclose(raw[..., :3], a * straight ** 2.2, rtol=1e-6, atol=1e-7)
    np.testing.assert_array_equal(raw[..., 3], x[..., 3])
    assert raw[0, 1, 0] == pytest.approx(x[0, 1, 3], rel=1e-6)   # white stays white: 1 ** 2.2
    y = read_image(target)
    assert y.dtype == np.float32 and y.shape == x.shape
    assert np.abs(y - x).max() < 1e-6


@pytest.mark.parametrize("bg", [(1.0, 1.0, 1.0), (0.2, 0.6, 0.9)])
def test_transparent_png_over_a_colour_is_the_render_on_that_background(tmp_path, bg):
    """What an image viewer shows for a transparent PNG over a colour is ``--background`` that colour."""
    from furscene.app.cli import main

    clear, opaque = tmp_path / "clear.png", tmp_path / "opaque.png"
    # the report's pattern: the strands' fringe blends many partial layers, and the rgba16f
    # framebuffer's rounding accumulates over them (mean 0.0035, max 0.010 with strands over
    # white), which is not the straight-alpha encoding this test is about
    report = ["--pattern", "report"]
    assert main(["render", "sphere", "-o", str(clear), "--size", "160x120", *report]) == 0
    assert main(["render", "sphere", "-o", str(opaque), "--size", "160x120", *report,
                 "--background", ",".join(map(str, bg))]) == 0
    with Image.open(clear) as im:
        rgba = np.asarray(im).astype(np.float64) / 255.0
    with Image.open(opaque) as im:
        ref = np.asarray(im.convert("RGB")).astype(np.float64) / 255.0
    a = rgba[..., 3:]
    composite = rgba[..., :3] * a + np.asarray(bg) * (1.0 - a)   # display space, as viewers do
    fringe = (a[..., 0] > 0) & (a[..., 0] < 1)
    assert fringe.sum() > 200, f"only {fringe.sum()} partly covered pixels"
    diff = np.abs(composite - ref)[fringe]
    # three 8-bit roundings (straight colour times alpha, alpha, the reference): at most
    # 1.5/255 per pixel; measured mean 0.0012, max 0.0048 (0.076 and 0.21 before the fix)
    assert diff.mean() < 2e-3 and diff.max() <= 1.5 / 255 + 1e-9, \
        f"fringe ({fringe.sum()} px): mean {diff.mean():.4f}, max {diff.max():.4f}"


def test_straight_and_premultiplied_are_inverse():
    x = _premultiplied(4, 4)
    s = straight_from_premultiplied(x)
    assert np.isfinite(s).all() and (s[0, 0] == 0).all()
    np.testing.assert_allclose(premultiplied_from_straight(s), x, atol=1e-7)


def test_uppercase_extension(tmp_path):
    x = _premultiplied()
    write_image(tmp_path / "A.PNG", x)
    write_image(tmp_path / "B.NPY", x)
    assert read_image(tmp_path / "A.PNG").shape == x.shape
    assert np.abs(read_image(tmp_path / "B.NPY") - x).max() < 1e-6


def test_nonfinite_replaced_and_counted(tmp_path):
    x = _image(3, 3)
    x[..., 3] = 1.0   # opaque: straight and premultiplied colour agree
    x[0, 0, 0] = np.nan
    x[1, 1, 1] = np.inf
    x[2, 2, 2] = -np.inf
    x[2, 1, 3] = np.nan
    for name in ("nan.png", "nan.npy"):
        target = tmp_path / name
        assert write_image(target, x) == 4
        y = read_image(target)
        assert np.all(np.isfinite(y))
        assert y[0, 0, 0] == 0.0
        assert y[1, 1, 1] == pytest.approx(1.0, abs=1e-6)
        assert y[2, 2, 2] == 0.0
        assert y[2, 1, 3] == 0.0
    assert np.all(np.isfinite(np.load(tmp_path / "nan.npy")))


def test_write_leaves_input_untouched(tmp_path):
    x = _image()
    x[0, 0, 0] = np.nan
    before = x.copy()
    write_image(tmp_path / "a.png", x)
    write_image(tmp_path / "a.npy", x)
    np.testing.assert_array_equal(x, before)


def test_overwrite_replaces_contents(tmp_path):
    target = tmp_path / "img.png"
    write_image(target, np.zeros((2, 2, 4), dtype=np.float32))
    write_image(target, np.ones((2, 2, 4), dtype=np.float32))
    np.testing.assert_array_equal(read_image(target), 1.0)
    assert _listdir(tmp_path) == ["img.png"]


def test_new_file_gets_umask_mode(tmp_path):
    old = os.umask(0o022)
    try:
        write_image(tmp_path / "m.png", _image())
        write_image(tmp_path / "m.npy", _image())
    finally:
        os.umask(old)
    for name in ("m.png", "m.npy"):
        assert stat.S_IMODE(os.stat(tmp_path / name).st_mode) == 0o644


@pytest.mark.parametrize("shape", [(4, 4), (4, 4, 3), (0, 4, 4), (4, 4, 4, 1)])
def test_write_bad_shape(tmp_path, shape):
    with pytest.raises(ValueError, match="shape"):
        write_image(tmp_path / "x.png", np.zeros(shape, dtype=np.float32))
    assert _listdir(tmp_path) == []


def test_write_bad_dtype(tmp_path):
    with pytest.raises(ValueError, match="dtype"):
        write_image(tmp_path / "x.png", np.zeros((2, 2, 4), dtype=np.uint8))


def test_write_bad_path(tmp_path):
    x = _image()
    with pytest.raises(ValueError, match="unsupported extension '.jpg'"):
        write_image(tmp_path / "x.jpg", x)
    with pytest.raises(ValueError, match="does not exist"):
        write_image(tmp_path / "missing" / "x.png", x)
    (tmp_path / "d.npy").mkdir()
    with pytest.raises(ValueError, match="directory"):
        write_image(tmp_path / "d.npy", x)
    assert _listdir(tmp_path) == ["d.npy"]


def _existing_target(tmp_path, name):
    target = tmp_path / name
    target.write_bytes(b"old contents")
    return target


def test_atomic_png_save_fails_midway(tmp_path, monkeypatch):
    target = _existing_target(tmp_path, "keep.png")

    def broken_save(self, fp, *args, **kwargs):
        fp.write(b"\x89PNG partial")
        raise OSError("disk full")

    monkeypatch.setattr(Image.Image, "save", broken_save)
    with pytest.raises(OSError, match="disk full"):
        write_image(target, _image())
    assert target.read_bytes() == b"old contents"
    assert _listdir(tmp_path) == ["keep.png"]


def test_atomic_npy_save_fails_midway(tmp_path, monkeypatch):
    target = _existing_target(tmp_path, "keep.npy")

    def broken_save(f, arr, **kwargs):
        f.write(b"\x93NUMPY partial")
        raise KeyboardInterrupt

    monkeypatch.setattr(imageio.np, "save", broken_save)
    with pytest.raises(KeyboardInterrupt):
        write_image(target, _image())
    assert target.read_bytes() == b"old contents"
    assert _listdir(tmp_path) == ["keep.npy"]


@pytest.mark.parametrize("name", ["keep.png", "keep.npy"])
def test_atomic_replace_fails(tmp_path, monkeypatch, name):
    target = _existing_target(tmp_path, name)
    seen = []

    def broken_replace(src, dst):
        seen.append(Path(src))
        assert Path(src).parent == tmp_path           # temp file in same dir
        assert Path(src).name.startswith("." + name + ".")
        assert Path(src).name.endswith(".tmp")
        assert Path(src).stat().st_size > 0           # fully written first
        raise OSError("rename failed")

    monkeypatch.setattr(imageio.os, "replace", broken_replace)
    with pytest.raises(OSError, match="rename failed"):
        write_image(target, _image())
    assert len(seen) == 1
    assert target.read_bytes() == b"old contents"
    assert _listdir(tmp_path) == [name]


def test_atomic_fsync_before_replace(tmp_path, monkeypatch):
    events = []
    real_fsync, real_replace = os.fsync, os.replace
    monkeypatch.setattr(imageio.os, "fsync",
                        lambda fd: (events.append("fsync"), real_fsync(fd))[1])
    monkeypatch.setattr(imageio.os, "replace",
                        lambda a, b: (events.append("replace"), real_replace(a, b))[1])
    write_image(tmp_path / "f.png", _image())
    assert events.index("fsync") < events.index("replace")
    assert _listdir(tmp_path) == ["f.png"]


def test_long_file_name(tmp_path):
    name = "a" * 240 + ".png"
    write_image(tmp_path / name, _image())
    assert _listdir(tmp_path) == [name]


def test_read_bad_extension(tmp_path):
    with pytest.raises(ValueError, match="cannot read .*x.jpg"):
        read_image(tmp_path / "x.jpg")


def test_read_bad_npy(tmp_path):
    np.save(tmp_path / "bad.npy", np.zeros((3, 3)))
    with pytest.raises(ValueError, match="bad.npy"):
        read_image(tmp_path / "bad.npy")


def test_read_rgb_npy_gets_opaque_alpha(tmp_path):
    np.save(tmp_path / "rgb.npy", np.full((2, 2, 3), 0.25, dtype=np.float32))
    y = read_image(tmp_path / "rgb.npy")
    assert y.shape == (2, 2, 4)
    np.testing.assert_allclose(y[..., :3], 0.25 ** (1 / 2.2), rtol=1e-6)
    np.testing.assert_array_equal(y[..., 3], 1.0)
