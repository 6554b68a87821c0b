"""The ``furscene`` command as a user meets it."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from furscene.app.cli import main
from furscene.io.imageio import read_image

ROOT = Path(__file__).resolve().parents[1]


def furscene(*args, cwd=None):
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.run([sys.executable, "-m", "furscene.app.cli", *map(str, args)], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=300)


def test_version():
    p = furscene("--version")
    assert p.returncode == 0 and p.stdout.startswith("furscene ")


def test_render_teapot_png_and_stats(tmp_path):
    out = tmp_path / "teapot.png"
    p = furscene("render", "teapot", "-o", out, "--size", "160x120", "--layers", "12", "--stats")
    assert p.returncode == 0, p.stderr
    stats = json.loads(p.stdout.strip().splitlines()[-1])
    assert stats["ms_median"] > 0 and "renderer" in stats and stats["layers"] == 12
    img = read_image(out)
    assert img.shape == (120, 160, 4) and 0.05 < (img[..., 3] > 0.5).mean() < 0.9


def test_npy_is_linear_float_from_a_float_framebuffer(tmp_path):
    png, npy = tmp_path / "a.png", tmp_path / "a.npy"
    for out in (png, npy):
        assert main(["render", "sphere", "-o", str(out), "--size", "96x72", "--layers", "8"]) == 0
    arr = np.load(npy)
    assert arr.dtype == np.float32 and arr.shape == (72, 96, 4) and np.isfinite(arr).all()
    disp = read_image(png)
    # the .npy holds premultiplied linear light: read back, it is the PNG (to 8-bit rounding)
    assert np.abs(read_image(npy) - disp).max() < 1.0 / 255 + 1e-3
    opaque = arr[..., 3] == 1.0
    assert opaque.any() and np.abs(arr[opaque, :3] ** (1 / 2.2) - disp[opaque, :3]).max() < 1.0 / 255 + 1e-3
    # and it is not quantised to 8 bits
    frac = arr[..., :3] ** (1 / 2.2) * 255
    assert np.abs(frac - np.rint(frac)).max() > 0.01


def test_frames_and_time(tmp_path):
    p = furscene("render", "sphere", "-o", tmp_path / "f_%02d.png", "--size", "80x60", "--layers", "6",
                 "--frames", "3", "--stats")
    assert p.returncode == 0, p.stderr
    assert sorted(x.name for x in tmp_path.iterdir()) == ["f_00.png", "f_01.png", "f_02.png"]
    stats = json.loads(p.stdout)
    assert stats["frames"] == 3 and stats["first_frame_excluded"]
    a, b = read_image(tmp_path / "f_00.png"), read_image(tmp_path / "f_02.png")
    assert np.abs(a - b).max() > 0.02


def test_supersample(tmp_path):
    assert main(["render", "sphere", "-o", str(tmp_path / "s.npy"), "--size", "40x30", "--layers", "4",
                 "--supersample", "3"]) == 0
    assert np.load(tmp_path / "s.npy").shape == (30, 40, 4)


@pytest.mark.parametrize("args,needle", [
    (["render", "nope.obj", "-o", "{out}"], "nope.obj"),
    (["render", "sphere", "-o", "{out}", "--layers", "0"], "layers must be >= 1, got 0"),
    (["render", "sphere", "-o", "{dir}/x.jpg"], "unsupported extension '.jpg'"),
    (["render", "sphere", "-o", "{dir}/missing/x.png"], "missing"),
    (["render", "sphere", "-o", "{out}", "--size", "12"], "size must look like 640x480"),
    (["render", "sphere", "-o", "{out}", "--frequency", "nan"], "finite"),
    (["render", "sphere", "-o", "{out}", "--frames", "3"], "%d"),
    (["render", "sphere", "-o", "{out}", "--bogus"], "unrecognized arguments: --bogus"),
    (["render", "sphere", "-o", "{out}", "--softness", "0.5"], "softness must be >= 1"),
])
def test_errors_are_one_line_exit_2_and_leave_no_file(tmp_path, args, needle):
    out = tmp_path / "out.png"
    args = [a.format(out=out, dir=tmp_path) for a in args]
    p = furscene(*args, cwd=tmp_path)
    assert p.returncode == 2
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("furscene: error: "), p.stderr
    assert needle in lines[0]
    assert "Traceback" not in p.stderr
    assert list(tmp_path.iterdir()) == []


def test_mesh_file_with_generated_uvs_renders(tmp_path):
    import trimesh

    path = tmp_path / "ico.obj"
    trimesh.creation.icosphere(subdivisions=3).export(path)
    before = path.read_bytes()
    assert main(["render", str(path), "-o", str(tmp_path / "ico.png"), "--size", "64x48", "--layers", "6"]) == 0
    assert path.read_bytes() == before            # the input is never written to
    assert (read_image(tmp_path / "ico.png")[..., 3] > 0.5).mean() > 0.1


def test_cli_and_viewer_do_not_import_each_other():
    """The import-linter contract 'app' (setup.cfg): cli above viewer above options/keys/trackball."""
    import shutil

    exe = shutil.which("lint-imports")
    if exe is None:
        pytest.skip("import-linter is not installed")
    p = subprocess.run([exe, "--contract", "app", "--no-cache"], cwd=ROOT, capture_output=True, text=True,
                       timeout=300, env={**os.environ, "PYTHONPATH": str(ROOT)})
    assert p.returncode == 0 and "1 kept, 0 broken" in p.stdout, p.stdout[-3000:]
