"""The code's layout as tests: import-linter's contracts, and the size of every class and module.

The contracts live in setup.cfg ([importlinter]): each room imports only the
rooms below it, and OpenGL/pyrender/pyglet appear only in the render room and
the viewer. Sizes: no module over MAX_MODULE_LINES, no class over
MAX_CLASS_LINES, so no file has to be read whole to change one thing.
"""
from __future__ import annotations

import ast
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PACKAGE = ROOT / "furscene"
MAX_MODULE_LINES = 600
MAX_CLASS_LINES = 300
ROOMS = ("io", "geometry", "fur", "render", "eval", "app")


def _lint_imports() -> subprocess.CompletedProcess:
    exe = shutil.which("lint-imports")
    cmd = [exe] if exe else [sys.executable, "-m", "importlinter.cli"]
    return subprocess.run([*cmd, "--config", str(ROOT / "setup.cfg")], cwd=ROOT, capture_output=True,
                          text=True, timeout=300, check=False)


def test_import_contracts_are_kept():
    pytest.importorskip("importlinter")
    run = _lint_imports()
    assert run.returncode == 0, run.stdout[-4000:] + run.stderr[-2000:]
    assert "broken" not in run.stdout.lower().replace("0 broken", "")


def test_a_new_import_cycle_breaks_the_contracts(tmp_path):
    """setup.cfg's acyclic contract, applied to a package whose two modules import each other, fails."""
    pytest.importorskip("importlinter")
    import configparser

    cfg = configparser.ConfigParser()
    cfg.read(ROOT / "setup.cfg")
    contract = dict(cfg["importlinter:contract:acyclic"])
    assert contract["ancestors"].split() == ["furscene"]      # every package of furscene, at any depth
    pkg = tmp_path / "cyclic" / "inner"
    pkg.mkdir(parents=True)
    (pkg.parent / "__init__.py").write_text("")
    (pkg / "__init__.py").write_text("")
    (pkg / "a.py").write_text("def f():\n    from . import b  # a lazy import closes a cycle too\n")
    (pkg / "b.py").write_text("from . import a\n")
    contract["ancestors"] = "cyclic"
    mine = configparser.ConfigParser()
    mine["importlinter"] = {"root_package": "cyclic"}
    mine["importlinter:contract:acyclic"] = contract
    with open(tmp_path / "setup.cfg", "w") as f:
        mine.write(f)
    exe = shutil.which("lint-imports")
    cmd = [exe] if exe else [sys.executable, "-m", "importlinter.cli"]
    run = subprocess.run([*cmd, "--config", str(tmp_path / "setup.cfg")], cwd=tmp_path, capture_output=True,
                         text=True, timeout=300, check=False)
    assert run.returncode != 0 and "No cycles are allowed in cyclic.inner" in run.stdout, run.stdout[-2000:]
    (pkg / "a.py").write_text("")                                # no cycle: kept
    run = subprocess.run([*cmd, "--config", str(tmp_path / "setup.cfg")], cwd=tmp_path, capture_output=True,
                         text=True, timeout=300, check=False)
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]


def test_contracts_name_every_room():
    text = (ROOT / "setup.cfg").read_text()
    for room in ROOMS:
        assert f"furscene.{room}\n" in text, room
    found = {p.name for p in PACKAGE.iterdir() if p.is_dir() and (p / "__init__.py").exists()}
    assert found == set(ROOMS), f"a room outside the layers contract: {sorted(found - set(ROOMS))}"


def _modules():
    return sorted(PACKAGE.rglob("*.py"))


@pytest.mark.parametrize("path", _modules(), ids=lambda p: str(p.relative_to(PACKAGE)))
def test_module_and_class_sizes(path):
    text = path.read_text()
    lines = text.count("\n") + 1
    assert lines <= MAX_MODULE_LINES, f"{path.relative_to(ROOT)} has {lines} lines (limit {MAX_MODULE_LINES})"
    for node in ast.walk(ast.parse(text)):
        if isinstance(node, ast.ClassDef):
            size = node.end_lineno - node.lineno + 1
            assert size <= MAX_CLASS_LINES, (f"class {node.name} in {path.relative_to(ROOT)} has {size} lines "
                                             f"(limit {MAX_CLASS_LINES})")


def test_no_module_outside_a_room_but_the_face():
    top = {p.name for p in PACKAGE.glob("*.py")}
    # the package's face: public names, version, `python -m furscene`, and the
    # composition of defaults that sits above every room
    allowed = {"__init__.py", "_version.py", "__main__.py", "api.py"}
    assert top <= allowed, f"modules outside the rooms: {sorted(top - allowed)}"


def test_every_package_is_installed():
    # a subpackage setup.cfg does not list is left out of `pip install .` (the source tree's
    # tests still import it): `furscene bench` failed with "No module named 'furscene.eval.bench'"
    import configparser

    cfg = configparser.ConfigParser()
    cfg.read(ROOT / "setup.cfg")
    listed = {p.strip() for p in cfg["options"]["packages"].split() if p.strip()}
    found = {".".join(p.parent.relative_to(ROOT).parts) for p in PACKAGE.rglob("__init__.py")}
    assert found - listed == set(), f"packages missing from setup.cfg [options] packages: {sorted(found - listed)}"
