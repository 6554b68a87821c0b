"""What a new user reads: a close name suggested, an output folder that cannot be, a long run that
says where it is, warnings from other libraries kept off the error line, help that agrees with itself."""
from __future__ import annotations

import os
import subprocess
import sys
import warnings
from pathlib import Path

import pytest

from furscene.app.cli import build_parser, main

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("name, hint", [
    ("teapto", "did you mean the built-in 'teapot'?"),
    ("Sphere", "did you mean the built-in 'sphere'?"),
    ("cube", "(built in: 'sphere', 'teapot')"),
])
def test_a_missing_bare_name_suggests_the_built_in_meshes(name, hint, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["render", name, "-o", "x.png"]) == 2
    err = capsys.readouterr().err.splitlines()
    assert err == [f"furscene: error: cannot read mesh '{name}': file not found" +
                   ("; " if hint.startswith("did") else " ") + hint]
    from furscene.geometry.loading import load_mesh
    with pytest.raises(ValueError, match="built"):
        load_mesh(name)


def test_a_missing_file_with_a_suffix_gets_no_suggestion(tmp_path, capsys):
    assert main(["render", str(tmp_path / "teapto.obj"), "-o", str(tmp_path / "x.png")]) == 2
    assert capsys.readouterr().err.strip().endswith("file not found")


@pytest.mark.parametrize("out, words", [
    ("/dev/null/x", "cannot make the output folder '/dev/null/x': '/dev/null' is not a folder"),
    ("{tmp}/file/sub", "'{tmp}/file' is not a folder"),
    ("{tmp}/file", "cannot make the output folder '{tmp}/file': '{tmp}/file' is not a folder"),
])
def test_bench_output_folder_that_cannot_be_made_is_one_clear_line(out, words, tmp_path, capsys):
    (tmp_path / "file").write_text("x")
    out, words = out.format(tmp=tmp_path), words.format(tmp=tmp_path)
    assert main(["bench", "--quick", "--out", out]) == 2
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and err[0].startswith("furscene: error: ") and words in err[0], err
    assert "Errno" not in err[0]


def test_os_errors_are_one_line_without_errno():
    from furscene.app.cli import os_error_line

    assert os_error_line(FileNotFoundError(2, "No such file or directory", "/a/b")) == \
        "'/a/b': No such file or directory"


def test_warnings_after_a_command_that_succeeds_are_one_line_each(capsys):
    from furscene.app.cli import one_line_warnings

    with one_line_warnings() as held:
        warnings.warn_explicit("overflow\n  in multiply", RuntimeWarning, filename="/x/numpy/core.py",
                               lineno=1, module="numpy.core")
        warnings.warn_explicit("the fur shaders take 8 lights", RuntimeWarning,
                               filename=str(ROOT / "furscene" / "render" / "renderer.py"), lineno=1,
                               module="furscene.render.renderer")
    assert held == ["overflow in multiply"]
    assert capsys.readouterr().err == "furscene: warning: the fur shaders take 8 lights\n"


def test_the_warning_routing_holds_in_a_real_process(tmp_path):
    """No trimesh/NumPy source line on stderr: a subprocess whose mesh loader warns and fails."""
    code = (
        "import sys, warnings, furscene.geometry.loading as L\n"
        "def bad(source, *a, **k):\n"
        "    warnings.warn_explicit('invalid value', RuntimeWarning, '/site-packages/trimesh/t.py', 9,"
        " module='trimesh.t')\n"
        "    raise ValueError('cannot read mesh: broken')\n"
        "L.load_mesh = bad\n"
        "from furscene.app.cli import main\n"
        f"sys.exit(main(['render', {str(tmp_path / 'm.obj')!r}, '-o', {str(tmp_path / 'x.png')!r}]))\n")
    (tmp_path / "m.obj").write_text("v 0 0 0\n")
    p = subprocess.run([sys.executable, "-c", code], env={**os.environ, "PYTHONPATH": str(ROOT)},
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 2 and p.stderr == "furscene: error: cannot read mesh: broken\n", p.stderr


def test_comb_map_help_agrees_with_itself():
    helps = {a.dest: a.help for a in build_parser().commands["render"]._actions}
    comb = helps["comb_map"]
    assert "flow map" in comb and "first channel" not in comb
    assert "first channel" in helps["length_map"] and "first channel" in helps["density_map"]
