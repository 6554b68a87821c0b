"""Output files under hostile conditions: a full disk, a writer that fails, SIGTERM and
Ctrl-C mid-animation, read-only targets, and the memory an animation holds.

What must hold everywhere: a good existing target is never replaced by a
broken file, no ``.NAME.XXXX.tmp`` is left behind, and the error is one line.
"""
from __future__ import annotations

import contextlib
import json
import os
import signal
import stat
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from furscene.io import animation
from furscene.io.animation import AnimationWriter, read_animation
from furscene.io.imageio import check_output_path, frame_paths, read_image, write_image

ROOT = Path(__file__).resolve().parents[1]
FORMATS = ["gif", "webp", "mp4"]


def _frame(k=0, w=64, h=48):
    img = np.zeros((h, w, 4), np.float32)
    img[..., 0] = (np.arange(w) / w)[None, :]
    img[..., 1] = (k % 10) / 10.0
    img[..., 3] = 1.0
    return img


def _write(path, frames=5, **kw):
    w = AnimationWriter(path, 30, **kw)
    for k in range(frames):
        w.append(_frame(k))
    return w.close()


def _leftovers(folder):
    return sorted(p.name for p in Path(folder).iterdir() if p.name.endswith(".tmp"))


def _no_ffmpeg():
    try:
        animation._ffmpeg()
    except ValueError:
        return True
    return False


def _params(formats=FORMATS):
    return [pytest.param(f, marks=pytest.mark.skipif(f == "mp4" and _no_ffmpeg(), reason="no imageio-ffmpeg"))
            for f in formats]


# ---------------------------------------------------------------- a full disk
@contextlib.contextmanager
def _tiny_disk(tmp_path, size="256k"):
    """A tmpfs of ``size`` mounted on a fresh folder (skips the test where mounting is not allowed)."""
    mnt = tmp_path / "tiny"
    mnt.mkdir()
    p = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(mnt)],
                       capture_output=True, text=True, check=False)
    if p.returncode != 0:
        pytest.skip(f"cannot mount a small tmpfs to fill ({(p.stderr or p.stdout).strip() or 'mount failed'})")
    try:
        yield mnt
    finally:
        subprocess.run(["umount", "-l", str(mnt)], capture_output=True, check=False)


def _fill(folder):
    """Fill the file system of ``folder`` to the last byte."""
    fd = os.open(folder / "filler", os.O_WRONLY | os.O_CREAT)
    try:
        for block in (4096, 1):
            with contextlib.suppress(OSError):
                while os.write(fd, b"\0" * block):
                    pass
    finally:
        os.close(fd)
    assert os.statvfs(folder).f_bavail == 0


@pytest.mark.parametrize("fmt", _params(FORMATS + ["png"]))
def test_a_full_disk_keeps_the_good_file_and_leaves_nothing(tmp_path, fmt):
    with _tiny_disk(tmp_path) as disk:
        target = disk / f"good.{fmt}"
        if fmt == "png":
            write_image(target, _frame())
        else:
            _write(target)
        good = target.read_bytes()
        _fill(disk)
        with pytest.raises(OSError) as info:
            if fmt == "png":
                write_image(target, np.random.default_rng(0).random((96, 128, 4)).astype(np.float32))
            else:
                _write(target, frames=60)
        assert "\n" not in str(info.value).strip()
        assert target.read_bytes() == good
        assert _leftovers(disk) == []


_FAKE_FFMPEG = """#!/bin/sh
# a stand-in for ffmpeg: counting frames goes to the real one; encoding writes 8 KB of junk
for a in "$@"; do [ "$a" = null ] && exec {real} "$@"; done
for last in "$@"; do :; done
cat > /dev/null
head -c 8192 /dev/urandom > "$last"
echo "[out#0/mp4 @ 0x1] Error writing trailer: No space left on device" >&2
exit {code}
"""


@pytest.mark.skipif(_no_ffmpeg(), reason="no imageio-ffmpeg")
@pytest.mark.parametrize("code, words", [(1, "ffmpeg failed .*No space left on device"),
                                         (0, "the file written is not whole, the old one is kept")])
def test_a_failing_ffmpeg_never_replaces_a_good_video(tmp_path, monkeypatch, code, words):
    """ffmpeg's failure (or a video that does not read back whole) is an error, and the old file stays."""
    import imageio_ffmpeg

    target = tmp_path / "good.mp4"
    _write(target)
    good = target.read_bytes()
    fake = tmp_path / "ffmpeg"
    fake.write_text(_FAKE_FFMPEG.format(real=imageio_ffmpeg.get_ffmpeg_exe(), code=code))
    fake.chmod(0o755)
    monkeypatch.setattr(imageio_ffmpeg, "get_ffmpeg_exe", lambda: str(fake))
    with pytest.raises(OSError, match=words) as info:
        _write(target, frames=10)
    assert str(target) in str(info.value) and "\n" not in str(info.value)
    assert target.read_bytes() == good
    assert len(read_animation(target)[0]) == 5
    assert _leftovers(tmp_path) == []


# ------------------------------------------------------------ SIGTERM, Ctrl-C
_RENDER = """
import sys
from furscene.geometry.primitives import uv_sphere
from furscene.fur.params import FurParams
from furscene import render_animation   # (it makes and frees its own renderer)
from furscene.render.scene import default_scene
scene, _ = default_scene(uv_sphere(segments=16, rings=8), FurParams(layers=4), 64, 48)
def tick(k, image):
    print("frame", k, flush=True)
render_animation(scene, sys.argv[1], 100000, 30, size=(64, 48), progress=False, on_frame=tick)
"""


@pytest.mark.parametrize("name", _params(FORMATS) + ["frame_%03d.png"])
def test_sigterm_mid_animation_leaves_no_temporary_file(tmp_path, name):
    name = name if "%" in name else f"anim.{name}"
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.Popen([sys.executable, "-c", _RENDER, str(tmp_path / name)], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        for line in proc.stdout:       # a few frames in: the temporary file exists
            if line.strip() == "frame 3":
                break
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 128 + signal.SIGTERM, err[-1000:]
    assert _leftovers(tmp_path) == []
    if "%" not in name:
        assert not (tmp_path / name).exists()
    assert "Traceback" not in err


def test_ctrl_c_mid_series_keeps_the_finished_frames_whole(tmp_path):
    """As the README says: the frames already written stay (each complete), the rest are not written."""
    from furscene.fur.params import FurParams
    from furscene.geometry.primitives import uv_sphere
    from furscene import render_animation
    from furscene.render.scene import default_scene

    scene, _ = default_scene(uv_sphere(segments=16, rings=8), FurParams(layers=4), 64, 48)

    def stop(k, image):
        if k == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        render_animation(scene, tmp_path / "f_%03d.png", 10, size=(64, 48), progress=False, on_frame=stop)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["f_000.png", "f_001.png"]
    assert read_image(tmp_path / "f_001.png").shape == (48, 64, 4)


def test_a_percent_d_in_a_folder_name_is_part_of_the_name(tmp_path):
    folder = tmp_path / "results_%d_percent"
    folder.mkdir()
    assert frame_paths(folder / "x.png", 1) == [folder / "x.png"]
    assert frame_paths(folder / "x_%02d.png", 2) == [folder / "x_00.png", folder / "x_01.png"]
    check_output_path(frame_paths(folder / "x.png", 1)[0])
    write_image(frame_paths(folder / "x.png", 1)[0], _frame())
    assert (folder / "x.png").is_file()


# ------------------------------------------------------------------ read-only
@pytest.mark.parametrize("name", ["x.png", "x.npy", "x.gif", "x.webp"])
def test_a_read_only_target_is_refused_unless_forced(tmp_path, name):
    target = tmp_path / name
    target.write_bytes(b"precious")
    target.chmod(0o444)
    write = (lambda **kw: write_image(target, _frame(), **kw)) if name[-3:] in ("png", "npy") else \
        (lambda **kw: _write(target, **kw))
    with pytest.raises(ValueError, match=r"cannot write '.*x\.[a-z]+': it is read-only \(--force") as info:
        write()
    assert "\n" not in str(info.value)
    assert target.read_bytes() == b"precious" and stat.S_IMODE(target.stat().st_mode) == 0o444
    assert _leftovers(tmp_path) == []
    write(force=True)
    assert target.read_bytes() != b"precious"


def test_the_cli_refuses_a_read_only_output_before_rendering(tmp_path, capsys):
    from furscene.app.cli import main

    target = tmp_path / "fur.png"
    target.write_bytes(b"precious")
    target.chmod(0o444)
    assert main(["render", "sphere", "-o", str(target), "--size", "32x24"]) == 2
    err = capsys.readouterr().err.strip()
    assert err == f"furscene: error: cannot write '{target}': it is read-only (--force, or force=True, replaces it)"
    assert target.read_bytes() == b"precious"
    assert main(["render", "sphere", "-o", str(target), "--size", "32x24", "--force", "--layers", "4"]) == 0
    assert read_image(target).shape == (24, 32, 4)


# ---------------------------------------------------------------- memory held
_HOLD = """
import json, resource, sys
import numpy as np
from furscene.io.animation import AnimationWriter
import scipy.spatial, PIL.GifImagePlugin, PIL.WebPImagePlugin
frames, path = int(sys.argv[1]), sys.argv[2]
h, w = 240, 320
y, x = np.mgrid[0:h, 0:w] / w
img = np.stack([x, y, 0.5 * (x + y), np.ones_like(x)], axis=2).astype(np.float32)
noise = np.random.default_rng(0).random((h, w + frames), np.float32)
writer = AnimationWriter(path, 30)
writer.append(img)
peak = lambda: resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
before = peak()
for k in range(frames):   # smooth colour with noise that moves: about as compressible as fur
    frame = img.copy()
    frame[..., :3] *= 0.6 + 0.4 * noise[:, k:k + w, None]
    writer.append(frame)
writer.close()
print(json.dumps({"growth_mb": peak() - before}))
"""


def _growth(tmp_path, fmt, frames):
    env = {**os.environ, "PYTHONPATH": str(ROOT), "OPENBLAS_NUM_THREADS": "1"}
    p = subprocess.run([sys.executable, "-c", _HOLD, str(frames), str(tmp_path / f"a{frames}.{fmt}")], env=env,
                       capture_output=True, text=True, timeout=300, check=False)
    assert p.returncode == 0, p.stderr[-1000:]
    return json.loads(p.stdout.strip().splitlines()[-1])["growth_mb"]


@pytest.mark.parametrize("fmt", ["gif", "webp"])
def test_gif_and_webp_do_not_hold_every_frame_in_memory(tmp_path, fmt):
    """The writer's peak memory grows by less than a frame per frame (it held each frame, and more).

    Measured (docs/animation_memory.md): 200 more frames of 320 x 240 grew the peak
    by 68 MB (GIF) and 124 MB (WebP) when every frame was held, by 0 MB (GIF) and
    20 MB (WebP: libwebp keeps its encoded frames until the end) when they are
    spooled to a file. One RGB frame is 0.22 MB.
    """
    frame_mb = 240 * 320 * 3 / 2 ** 20
    per_frame = (_growth(tmp_path, fmt, 240) - _growth(tmp_path, fmt, 40)) / 200
    assert per_frame < 0.6 * frame_mb, f"peak RSS grew {per_frame:.3f} MB a frame ({frame_mb:.3f} MB each)"


@pytest.mark.parametrize("name", ["x.png", "x.npy"])
def test_an_image_writer_that_stops_short_never_replaces_a_good_file(tmp_path, monkeypatch, name):
    """A write that 'succeeds' but leaves a cut file (a full disk some file systems report late)."""
    from PIL import Image

    target = tmp_path / name
    write_image(target, _frame())
    good = target.read_bytes()
    if name.endswith("png"):
        real = Image.Image.save

        def short(self, fp, *a, **k):
            real(self, fp, *a, **k)
            fp.truncate(fp.tell() - 20)
        monkeypatch.setattr(Image.Image, "save", short)
    else:
        real = np.save

        def short(f, arr, **k):
            real(f, arr, **k)
            f.truncate(f.tell() - 20)
        monkeypatch.setattr(np, "save", short)
    with pytest.raises(OSError, match=f"cannot write '{target}': the file written is not whole, the old one is kept"):
        write_image(target, _frame(3))
    assert target.read_bytes() == good and _leftovers(tmp_path) == []
