"""The public renderer is made in one place, with the calibrated level of detail, wherever it is asked for."""
from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parent.parent / "furscene"
FACTORY = PACKAGE / "eval" / "renderers.py"


class _Recording:
    """A LOD policy that gives every object 3 layers and remembers being asked."""

    def __init__(self):
        self.asked = 0

    def layers(self, radius_px, params, blur, n_layers):
        self.asked += 1
        return 3


def _lod_scene():
    from furscene import FurParams
    from furscene.geometry.primitives import uv_sphere
    from furscene.render.scene import default_scene

    return default_scene(uv_sphere(segments=12, rings=6), FurParams(layers=16, lod_error=0.05), 32, 24)[0]


def test_public_renderers_come_with_the_calibrated_lod(gl):
    import furscene
    from furscene.eval.lod import CurvesLod
    from furscene.render.offscreen import OffscreenRenderer
    from furscene.render.renderer import FurRenderer

    assert isinstance(gl, OffscreenRenderer) and isinstance(gl.lod, CurvesLod)   # conftest's furscene.OffscreenRenderer
    in_context = furscene.FurRenderer(32, 24)        # in gl's context, current now
    policy = _Recording()
    given = furscene.FurRenderer(32, 24, lod=policy)
    try:
        assert type(in_context) is FurRenderer and isinstance(in_context.lod, CurvesLod)
        assert given.lod is policy
    finally:
        in_context.delete()
        given.delete()
        gl.activate()


def test_render_animation_without_a_renderer_has_the_calibrated_lod(monkeypatch, tmp_path):
    """It made a render-room renderer of its own, which drew every layer whatever lod_error asked for."""
    import furscene
    from furscene.eval import renderers

    policy = _Recording()
    monkeypatch.setattr(renderers, "default_lod", lambda: policy)
    drawn = []
    result = furscene.render_animation(_lod_scene(), tmp_path / "f_%d.png", 2, size=(32, 24), progress=False,
                                       on_frame=lambda k, image: drawn.append(k))
    assert drawn == [0, 1] and len(result.paths) == 2 and policy.asked >= 1


def _constructions(path: Path):
    """(line, name) of every call of furscene's FurRenderer, OffscreenRenderer or default_lod in ``path``."""
    names = {"FurRenderer", "OffscreenRenderer", "default_lod"}
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Call):
            f = node.func
            if isinstance(f, ast.Attribute) and isinstance(f.value, ast.Name) and f.value.id == "pyrender":
                continue                          # pyrender's own renderer (the naive baseline's)
            name = f.id if isinstance(f, ast.Name) else f.attr if isinstance(f, ast.Attribute) else None
            if name in names:
                yield node.lineno, name


def test_only_the_factory_puts_the_renderer_together():
    """The CLI, the viewer, batch, the bench and the public API call make_renderer, never the classes."""
    found = [f"{p.relative_to(PACKAGE)}:{line} {name}()" for p in sorted(PACKAGE.rglob("*.py"))
             if p != FACTORY for line, name in _constructions(p)]
    assert found == [], f"renderers made outside furscene/eval/renderers.py: {found}"
    assert [name for _, name in _constructions(FACTORY)] == ["default_lod"]


@pytest.mark.parametrize("module", ["furscene.app.cli", "furscene.app.viewer", "furscene.app.batch_render",
                                    "furscene.eval.bench.runner", "furscene.eval.bench.memory", "furscene.api"])
def test_every_caller_names_the_factory(module):
    import importlib.util

    path = Path(importlib.util.find_spec(module).origin)
    assert "make_renderer(" in path.read_text(), module
