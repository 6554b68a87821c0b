"""A rerun of a finished batch: answered without parsing a line or importing numpy, GL or pyrender, and
only while nothing it depends on changed (the lines, the meshes, the outputs, the code)."""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from furscene.app import batch

ROOT = Path(__file__).resolve().parents[1]
TINY = {"size": "48x36", "layers": 4}
HEAVY = ("numpy", "OpenGL", "pyrender", "trimesh", "PIL", "scipy")


def _run(*args, code="", timeout=300):
    """``furscene`` through its entry point in a fresh interpreter; prints the heavy modules it imported."""
    script = ("import sys\nfrom furscene.app.entry import main\n"
              f"rc = main({[str(a) for a in args]!r})\n{code}"
              f"print(sorted({{m.split('.')[0] for m in sys.modules}} & {set(HEAVY)!r}))\nsys.exit(rc)\n")
    return subprocess.run([sys.executable, "-c", script], env={**os.environ, "PYTHONPATH": str(ROOT)},
                          capture_output=True, text=True, timeout=timeout, cwd=str(ROOT))


@pytest.fixture(scope="module")
def done_batch(tmp_path_factory):
    base = tmp_path_factory.mktemp("rerun")
    mesh = base / "ball.obj"
    import trimesh

    trimesh.creation.icosphere(subdivisions=1).export(mesh)
    manifest = base / "m.jsonl"
    manifest.write_text(json.dumps({"mesh": "sphere", "out": "a.png", **TINY}) + "\n"
                        + "# a comment\n\n"
                        + json.dumps({"mesh": "ball.obj", "out": "b/b.png", **TINY, "outputs": ["rgba", "depth"]}) + "\n")
    out = base / "out"
    p = _run("batch", manifest, "--out", out, "--workers", "1")
    assert p.returncode == 0, p.stderr
    return manifest, out, mesh


def test_a_rerun_of_a_done_batch_imports_no_numpy_gl_or_pyrender(done_batch):
    manifest, out, _ = done_batch
    stamp = {p: p.stat().st_mtime_ns for p in out.rglob("*.png")}
    p = _run("batch", manifest, "--out", out, "--workers", "1")
    assert p.returncode == 0, p.stderr
    assert p.stdout.strip() == "[]", p.stdout        # nothing heavy was imported
    assert "2 items: 0 rendered (0 images), 2 skipped, 0 failed" in p.stderr
    run = json.loads((out / "batch.json").read_text())["run"]
    assert run["skipped"] == 2 and run["rendered"] == 0 and run["items"] == 2
    assert {p: p.stat().st_mtime_ns for p in out.rglob("*.png")} == stamp
    assert (out / "failures.jsonl").read_text() == ""


def _items(out: Path) -> dict:
    return batch.read_items(out)


def test_the_shortcut_holds_only_while_lines_meshes_outputs_and_code_are_unchanged(done_batch, tmp_path,
                                                                                    monkeypatch):
    manifest, out, mesh = done_batch
    assert batch.quick_plan(manifest, out, _items(out)) == 2
    # a line changed
    changed = tmp_path / "m.jsonl"
    lines = manifest.read_text().splitlines()
    changed.write_text("\n".join([lines[0].replace('"layers": 4', '"layers": 5')] + lines[1:]) + "\n")
    assert batch.quick_plan(changed, out, _items(out)) is None
    # the same line twice (the parser reports the duplicate 'out')
    changed.write_text(manifest.read_text() + lines[0] + "\n")
    assert batch.quick_plan(changed, out, _items(out)) is None
    # a line added
    changed.write_text(manifest.read_text() + json.dumps({"mesh": "teapot", "out": "c.png", **TINY}) + "\n")
    assert batch.quick_plan(changed, out, _items(out)) is None
    # the code changed
    monkeypatch.setattr(batch, "code_stamp", lambda: "another build")
    assert batch.quick_plan(manifest, out, _items(out)) is None
    monkeypatch.undo()
    # an output gone
    copy = tmp_path / "out"
    shutil.copytree(out, copy)
    assert batch.quick_plan(manifest, copy, _items(copy)) is None       # another folder: parsed again
    depth = out / "b" / "b_depth.npy"
    saved = depth.read_bytes()
    depth.unlink()
    try:
        assert batch.quick_plan(manifest, out, _items(out)) is None
    finally:
        depth.write_bytes(saved)
    # the mesh file touched
    st = mesh.stat()
    os.utime(mesh, ns=(st.st_atime_ns, st.st_mtime_ns + 1_000_000))
    try:
        assert batch.quick_plan(manifest, out, _items(out)) is None
    finally:
        os.utime(mesh, ns=(st.st_atime_ns, st.st_mtime_ns))
    assert batch.quick_plan(manifest, out, _items(out)) == 2


def test_a_rerun_after_a_change_parses_and_renders_what_changed(done_batch, tmp_path):
    manifest, out, mesh = done_batch
    copy = tmp_path / "out"
    shutil.copytree(out, copy)
    (copy / "a.png").unlink()
    p = _run("batch", manifest, "--out", copy, "--workers", "1")
    assert p.returncode == 0, p.stderr
    run = json.loads((copy / "batch.json").read_text())["run"]
    assert run["rendered"] == 1 and run["skipped"] == 1
    assert (copy / "a.png").exists()
    # the full run recorded the shortcut for this folder: the next rerun takes it
    assert batch.quick_plan(manifest, copy, _items(copy)) == 2


def test_the_entry_point_leaves_bad_batch_arguments_to_the_cli(tmp_path):
    p = _run("batch", tmp_path / "missing.jsonl", "--out", tmp_path / "o")
    assert p.returncode == 2 and "is not a file" in p.stderr and p.stderr.count("error") == 1
    p = _run("batch", "--workers", "x")
    assert p.returncode == 2 and "invalid int value" in p.stderr
