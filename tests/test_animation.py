"""Animations: one GIF / WebP / MP4 per render, turntables, progress, and no partial files."""
from __future__ import annotations

import io
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from furscene.app.cli import main
from furscene.io.animation import (AnimationWriter, TimedRecorder, gif_delays, open_animation,
                                   read_animation)
from furscene.io.imageio import read_image

ROOT = Path(__file__).resolve().parents[1]
SMALL = ["--size", "64x48", "--layers", "6"]
BG = "0.1,0.12,0.15"


def _cli(*args, env_extra=None, cwd=None):
    env = {**os.environ, "PYTHONPATH": str(ROOT), **(env_extra or {})}
    return subprocess.run([sys.executable, "-m", "furscene", *map(str, args)], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=300)


def _one_error_line(proc) -> str:
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("furscene: error: "), proc.stderr
    return lines[0]


def _frames(n, w=32, h=24, seed=0):
    rng = np.random.default_rng(seed)
    return [np.concatenate([rng.random((h, w, 3)), np.ones((h, w, 1))], -1).astype(np.float32)
            for _ in range(n)]


# ---------------------------------------------------------------- GIF against PNG
def test_gif_frames_equal_the_png_frames_within_the_palette_error(tmp_path):
    args = ["render", "teapot", *SMALL, "--frames", "6", "--background", BG, "--quiet"]
    assert main([*args, "-o", str(tmp_path / "f_%d.png")]) == 0
    assert main([*args, "-o", str(tmp_path / "a.gif")]) == 0
    pngs = [np.rint(read_image(tmp_path / f"f_{k}.png")[..., :3] * 255).astype(np.int64) for k in range(6)]
    gif, durations = read_animation(tmp_path / "a.gif")
    assert len(gif) == 6 and durations == pytest.approx([0.03, 0.04, 0.03, 0.03, 0.04, 0.03])
    colours = np.unique(np.concatenate([g.reshape(-1, 3) for g in gif]), axis=0)
    assert len(colours) <= 256, f"{len(colours)} colours: not one palette for the whole animation"
    for k, (png, g) in enumerate(zip(pngs, gif)):
        flat = png.reshape(-1, 1, 3)
        nearest = ((flat - colours[None].astype(np.int64)) ** 2).sum(-1).min(1)
        got = ((g.reshape(-1, 3).astype(np.int64) - flat[:, 0]) ** 2).sum(-1)
        # no dithering: every pixel is its own colour's nearest palette entry (the palette's error), exactly
        assert (got == nearest).all(), f"frame {k}: {(got != nearest).sum()} pixels off their nearest colour"
        assert np.sqrt(got).mean() < 4.0, f"frame {k}: mean error {np.sqrt(got).mean():.2f} levels"


def test_gif_palette_is_undithered_and_can_fail():
    """Control for the test above: a dithered quantisation breaks the nearest-colour property."""
    from PIL import Image

    png = np.rint(_frames(1, 64, 48)[0][..., :3] * 255).astype(np.uint8)
    pal = Image.fromarray(png).quantize(colors=16, dither=Image.Dither.NONE)
    dithered = np.asarray(Image.fromarray(png).quantize(palette=pal, dither=Image.Dither.FLOYDSTEINBERG)
                          .convert("RGB")).astype(np.int64)
    colours = np.asarray(pal.convert("RGB")).reshape(-1, 3)
    colours = np.unique(colours, axis=0).astype(np.int64)
    flat = png.reshape(-1, 1, 3).astype(np.int64)
    nearest = ((flat - colours[None]) ** 2).sum(-1).min(1)
    got = ((dithered.reshape(-1, 3) - flat[:, 0]) ** 2).sum(-1)
    assert (got != nearest).any()


# ---------------------------------------------------------------- counts and durations
@pytest.mark.parametrize("ext", ["gif", "webp", "mp4"])
def test_frame_counts_and_durations(tmp_path, ext):
    if ext == "mp4":
        pytest.importorskip("imageio_ffmpeg", reason="the video extra is not installed")
    out = tmp_path / f"wind.{ext}"
    # the report's pattern: its lobes are pixels wide at 64x48 (the strands are sub-pixel there and
    # their filtered motion is a fraction of a level: 0.18)
    assert main(["render", "teapot", *SMALL, "-o", str(out), "--frames", "10", "--fps", "20", "--quiet",
                 "--pattern", "report"]) == 0
    frames, durations = read_animation(out)
    assert len(frames) == 10
    assert durations == pytest.approx([0.05] * 10)
    assert sum(durations) == pytest.approx(0.5)
    assert frames[0].shape[:2] == (48, 64)
    assert np.abs(frames[0].astype(float) - frames[9]).mean() > 0.5  # the wind moves
    assert [p.name for p in tmp_path.iterdir()] == [out.name]         # no temp file left


def test_gif_delays_keep_the_true_clock():
    kept, delays = gif_delays([1 / 30] * 60)
    assert kept == list(range(60)) and sum(delays) == 200 and set(delays) == {3, 4}
    # faster than GIF can play: frames within 2/100 s of the last kept one are dropped
    kept, delays = gif_delays([0.01] * 10)
    assert min(delays) >= 2 and sum(delays) == 10 and len(kept) == 5


def test_mp4_holds_each_frame_for_its_own_time(tmp_path):
    pytest.importorskip("imageio_ffmpeg", reason="the video extra is not installed")
    out = tmp_path / "rec.mp4"
    a, b, c = (np.broadcast_to(np.array([*rgb, 1.0], np.float32), (25, 33, 4)).copy()
               for rgb in ((0.9, 0.1, 0.1), (0.1, 0.9, 0.1), (0.1, 0.1, 0.9)))  # odd size: padded
    with open_animation(out, fps=20) as w:
        rec = TimedRecorder(w)
        rec.frame(a, 10.0)
        rec.frame(b, 10.1)       # a shown 0.1 s: 2 frames at 20 fps
        rec.frame(c, 10.3)       # b 0.2 s: 4 frames
        rec.stop(10.35)          # c 0.05 s: 1 frame
    frames, durations = read_animation(out)
    assert len(frames) == 7 and durations[0] == pytest.approx(0.05)
    assert frames[0].shape == (26, 34, 3)
    order = [int(np.argmax(f[:25, :33].reshape(-1, 3).mean(0))) for f in frames]  # red, green or blue
    assert order == [0, 0, 1, 1, 1, 1, 2]


def test_webp_keeps_transparency(tmp_path):
    out = tmp_path / "t.webp"
    assert main(["render", "sphere", *SMALL, "-o", str(out), "--frames", "2", "--quiet"]) == 0
    frames, _ = read_animation(out)
    assert frames[0].shape[2] == 4 and frames[0][0, 0, 3] == 0 and frames[0][24, 32, 3] == 255


def test_gif_without_background_gets_the_video_background(tmp_path):
    out = tmp_path / "a.gif"
    assert main(["render", "sphere", *SMALL, "-o", str(out), "--frames", "2", "--quiet"]) == 0
    frames, _ = read_animation(out)
    # one 8-bit step: the float16 framebuffer holds 0.1 as 0.09998, 25.49 of 255
    assert np.abs(frames[0][0, 0].astype(int) - np.array([0.1, 0.12, 0.15]) * 255).max() <= 1.0


# ---------------------------------------------------------------- refusals
@pytest.mark.parametrize("args,needle", [
    (["-o", "{dir}/a.gif", "--fps", "60"], "GIF plays at most 50 fps"),
    (["-o", "{dir}/a.gif", "--fps", "0"], "fps must be in (0, 1000]"),
    (["-o", "{dir}/a.avi"], "unsupported extension '.avi' (use .png or .npy)"),  # the same text as the API's
    (["-o", "{dir}/a.gif", "--turntable", "nan"], "finite"),
    (["-o", "{dir}/a.gif", "--frames", "0"], "frames must be >= 1"),
])
def test_animation_refusals_are_one_line(tmp_path, args, needle):
    proc = _cli("render", "sphere", *[a.format(dir=tmp_path) for a in args], *SMALL)
    assert needle in _one_error_line(proc)
    assert list(tmp_path.iterdir()) == []


def test_mp4_without_the_extra_names_it(tmp_path):
    # a sitecustomize that hides imageio_ffmpeg, as on a machine without the extra
    hide = tmp_path / "hide"
    hide.mkdir()
    (hide / "sitecustomize.py").write_text("import sys\nsys.modules['imageio_ffmpeg'] = None\n")
    proc = _cli("render", "sphere", "-o", tmp_path / "a.mp4", "--frames", "3", *SMALL,
                env_extra={"PYTHONPATH": os.pathsep.join([str(hide), str(ROOT)])})
    line = _one_error_line(proc)
    assert "imageio-ffmpeg" in line and "pip install 'furscene[video]'" in line
    assert sorted(p.name for p in tmp_path.iterdir()) == ["hide"]


def test_writer_refuses_alpha_where_the_format_has_none(tmp_path):
    with pytest.raises(ValueError, match="GIF has no partial alpha"):
        AnimationWriter(tmp_path / "a.gif", alpha=True)
    w = AnimationWriter(tmp_path / "b.gif")
    w.append(_frames(1)[0])
    with pytest.raises(ValueError, match="frame 1 is 16x16, the animation is 32x24"):
        w.append(_frames(1, 16, 16)[0])
    w.abort()
    assert list(tmp_path.iterdir()) == []


# ---------------------------------------------------------------- interrupted
@pytest.mark.parametrize("ext", ["gif", "webp", "mp4"])
def test_interrupted_render_leaves_no_partial_file(gl, tmp_path, ext):
    if ext == "mp4":
        pytest.importorskip("imageio_ffmpeg", reason="the video extra is not installed")
    import furscene

    scene, _ = furscene.default_scene(furscene.load_mesh("sphere"), furscene.FurParams(layers=4), 64, 48)
    target = tmp_path / f"anim.{ext}"
    target.write_bytes(b"old")
    cam = scene.main_camera_node
    pose = scene.get_pose(cam).copy()

    def stop(k, image):
        if k == 2:
            raise KeyboardInterrupt

    gl.resize(64, 48)
    with pytest.raises(KeyboardInterrupt):
        furscene.render_animation(scene, target, 5, renderer=gl, turntable=360, on_frame=stop)
    assert target.read_bytes() == b"old"                      # untouched
    assert [p.name for p in tmp_path.iterdir()] == [target.name]  # and no temp file beside it
    np.testing.assert_array_equal(scene.get_pose(cam), pose)  # the scene is given back as it came


# ---------------------------------------------------------------- turntable
def test_turntable_orbits_the_camera_and_light_keeping_the_framing(gl, tmp_path):
    import furscene
    from furscene.render.animate import turntable_pose

    mesh = furscene.load_mesh("teapot")
    scene, fur = furscene.default_scene(mesh, furscene.FurParams(layers=6, wind=False), 96, 72)
    cam, light = scene.main_camera_node, next(iter(scene.light_nodes))
    home, home_light = scene.get_pose(cam).copy(), scene.get_pose(light).copy()
    seen = []

    def record(k, image):
        seen.append((scene.get_pose(cam).copy(), scene.get_pose(light).copy(), image))

    gl.resize(96, 72)
    furscene.render_animation(scene, tmp_path / "t.gif", 4, renderer=gl, turntable=360, on_frame=record)
    np.testing.assert_array_equal(seen[0][0], home)
    for k, (pose, lpose, image) in enumerate(seen):
        want = turntable_pose(home, 90.0 * k, mesh.center)
        np.testing.assert_allclose(pose, want, atol=1e-12)
        # distance and height above the centre kept: the framing does not change
        assert np.linalg.norm(pose[:3, 3] - mesh.center) == pytest.approx(np.linalg.norm(home[:3, 3] - mesh.center))
        assert pose[1, 3] == pytest.approx(home[1, 3])
        # the light turns with the camera (lit from the same side as seen)
        np.testing.assert_allclose(np.linalg.inv(pose) @ lpose, np.linalg.inv(home) @ home_light, atol=1e-9)
    # half way round is the teapot from behind: a different image
    assert np.abs(seen[0][2] - seen[2][2]).mean() > 0.01
    np.testing.assert_array_equal(scene.get_pose(cam), home)


def test_turntable_needs_fur(gl):
    import pyrender

    import furscene

    scene = pyrender.Scene()
    with pytest.raises(ValueError, match="the scene holds no fur"):
        furscene.render_animation(scene, "x.gif", 2, renderer=gl, turntable=360)


# ---------------------------------------------------------------- progress
def test_progress_bar_only_on_a_terminal(monkeypatch):
    from furscene.io.progress import progress

    class Tty(io.StringIO):
        def isatty(self):
            return True

    for stream, shown in ((io.StringIO(), False), (Tty(), True)):
        monkeypatch.setattr(sys, "stderr", stream)
        list(progress(range(3), total=3, desc="frames"))
        assert ("frames: " in stream.getvalue() and "/3 [" in stream.getvalue()) == shown, stream.getvalue()
    tty = Tty()
    monkeypatch.setattr(sys, "stderr", tty)
    list(progress(range(3), total=3, enabled=False))   # --quiet
    assert tty.getvalue() == ""


def test_cli_to_a_pipe_is_silent(tmp_path):
    proc = _cli("render", "sphere", "-o", tmp_path / "a.gif", "--frames", "3", *SMALL)
    assert proc.returncode == 0 and proc.stderr == "" and proc.stdout == ""


# ---------------------------------------------------------------- help and example
def test_help_gives_units_ranges_defaults_and_keys():
    r = _cli("render", "--help").stdout
    for needle in ("fraction of the mesh's bounding radius", "hairs per UV unit", "1 is a hard edge",
                   "default 0.32,0.32,0.32", "default 0.78,0.78,0.78", "--turntable [DEGREES]",
                   "--fps FPS", "furscene[video]", "--quiet"):
        assert needle in " ".join(r.split()), needle
    v = _cli("view", "--help").stdout
    for needle in ("H shows every key", "--record PATH", "--background R,G,B", "fraction of the mesh's"):
        assert needle in " ".join(v.split()), needle
    keys = _cli("view", "--keys")
    assert keys.returncode == 0 and "record on/off" in keys.stdout and "help on/off" in keys.stdout


def test_example_04_turntable_gif(tmp_path):
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.run([sys.executable, str(ROOT / "examples" / "04_turntable_gif.py"), "sphere",
                           str(tmp_path / "t.gif"), "4"], env=env, capture_output=True, text=True,
                          timeout=300, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    frames, durations = read_animation(tmp_path / "t.gif")
    assert len(frames) == 4 and frames[0].shape == (240, 320, 3) and "4 frames" in proc.stdout
