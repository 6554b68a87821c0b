"""The docs: the measurement tables are generated from their JSON, and the README stays a manual."""
from __future__ import annotations

import copy
import importlib.util
import json
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
README_MAX_LINES = 300


def _make_docs():
    spec = importlib.util.spec_from_file_location("make_docs", ROOT / "docs" / "make_docs.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_committed_tables_match_their_json():
    make_docs = _make_docs()
    stale = [str(path.relative_to(ROOT)) for path, text, new in make_docs.pages() if new != text]
    assert stale == [], f"run 'python docs/make_docs.py': {stale} differ from their JSON"


@pytest.mark.parametrize("page, source", [("bench.md", "bench/bench.json"), ("bench.md", "bench/quick.json"),
                                          ("edges.md", "edges.json"), ("quality.md", "quality/bench.json")])
def test_a_changed_measurement_changes_its_page(tmp_path, page, source):
    """The check can fail: one figure changed in the JSON, the regenerated page differs just there
    (the quick run's speed-up table: a fixed-order baseline's frame time; the shipped curves: one
    FLIP of the default look)."""
    make_docs = _make_docs()
    docs = tmp_path / "docs"
    for p, s, _ in make_docs.PAGES:
        for name in (p, s):
            (docs / name).parent.mkdir(parents=True, exist_ok=True)
            (docs / name).write_text((ROOT / "docs" / name).read_text())
    doc = json.loads((docs / source).read_text())
    if source == "bench/quick.json":
        rows = [n for n in doc["summary"]["naive"] if n.get("layout") == "primitives"
                or n.get("method", "").endswith("primitives")]
        field = "naive_ms"
    elif source == "quality/bench.json":
        rows = [r for r in doc["rows"] if r["options"].get("pattern") == "strands" and r["options"]["opacity"]
                == "volume" and r["options"]["silhouette"] == r["options"]["blur"] == "none"]
        field = "flip"
    else:
        rows = doc["rows"] if isinstance(doc, dict) else doc
        field = "ms_median" if page == "bench.md" else "flip"
    changed = copy.deepcopy(rows[0])
    rows[0][field] = 12345.0
    (docs / source).write_text(json.dumps(doc))
    results = {path.name: (text, new) for path, text, new in make_docs.pages(docs)}
    text, new = results[page]
    assert new != text and "12345" in new and "12345" not in text, changed
    others = [name for name, (t, n) in results.items() if name != page and t != n]
    assert others == []


def test_a_page_without_its_block_is_refused():
    make_docs = _make_docs()
    with pytest.raises(ValueError, match="no generated block for docs/edges.json"):
        make_docs.regenerate("# a page\n", "edges.json", "| table |")


def test_the_readme_is_a_short_manual():
    text = (ROOT / "README.md").read_text()
    lines = text.count("\n")
    assert lines <= README_MAX_LINES, f"README.md has {lines} lines (at most {README_MAX_LINES}: measurements go to docs/)"
    setup = text.split("## Set-up: the two commands", 1)[1].split("\n## ", 1)[0]
    commands = re.findall(r"```\n(.*?)\n```", setup, flags=re.S)
    assert commands == ["pip install . && furscene render teapot -o teapot.png", "bash .ci/run"], commands
    for section in ("## Python API", "## The command", "## The look", "## Robustness and limits"):
        assert section in text, section
    # no measurement tables: those are generated into docs/
    assert not re.search(r"^\|.*\|\s*$", text, flags=re.M), "a table in the README"
