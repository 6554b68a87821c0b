"""The README's figures for issue 15's strand pattern and strand lighting.

    PYTHONPATH=. python docs/make_strand_figures.py            # all of them
    PYTHONPATH=. python docs/make_strand_figures.py clumping   # only the clumping pair

Writes docs/strands/:

- ``<subject>.png``: the report's pattern | the strand pattern (every other option at
  its default), 240 x 240 each, on the sphere, the teapot and Spot with a colour texture
  on its own atlas (the duck glTF named in the issue is not in this checkout: Spot
  stands in for a textured asset, as in docs/make_asset_figures.py);
- ``closeup.png``: the sphere's limb cropped from a 960 x 960 render, strands with Kajiya-Kay | Blinn-Phong;
- ``shading.png``: strands on the sphere under Blinn-Phong | Kajiya-Kay, wind bending them;
- ``clumping.png``: the close-up's crop, clumping 0 | 0.7 (``--clumping``).
"""
from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import numpy as np
from PIL import Image

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "docs"))
from make_asset_figures import _spot_textured  # noqa: E402

import furscene  # noqa: E402
from furscene.render.scene import default_scene  # noqa: E402

OUT = ROOT / "docs" / "strands"
SIZE = 240


def _render(renderer, mesh, params, size=(SIZE, SIZE), time=0.0) -> np.ndarray:
    scene, _ = default_scene(mesh, params, *size, bg_color=(1.0, 1.0, 1.0, 1.0))
    img = renderer.render_rgba(scene, time=time, supersample=2)
    return (np.clip(img[..., :3], 0.0, 1.0) * 255.0 + 0.5).astype(np.uint8)


def _save(name: str, tiles) -> None:
    OUT.mkdir(parents=True, exist_ok=True)
    Image.fromarray(np.concatenate(tiles, axis=1)).save(OUT / f"{name}.png", optimize=True)
    print(OUT / f"{name}.png")


BROWN = dict(base_color=(0.12, 0.07, 0.04), tip_color=(0.55, 0.38, 0.22), length=0.12)


def _closeups(params) -> list:
    """The sphere's limb at the upper right of a 960 x 960 render, cropped to 320 x 240, for each params."""
    sphere = furscene.load_mesh("sphere")
    big = furscene.OffscreenRenderer(960, 960)
    crops = [_render(big, sphere, p, size=(960, 960))[150:390, 560:880] for p in params]
    big.delete()
    return crops


def clumping() -> None:
    strands = furscene.FurParams(**BROWN)
    _save("clumping", _closeups([strands, strands.replace(clumping=0.7)]))


def main() -> None:
    r = furscene.OffscreenRenderer(SIZE, SIZE)
    report, strands = furscene.FurParams(pattern="report"), furscene.FurParams()
    with tempfile.TemporaryDirectory() as tmp:
        subjects = {"sphere": "sphere", "teapot": "teapot", "spot": str(_spot_textured(Path(tmp)))}
        for name, source in subjects.items():
            mesh = furscene.load_mesh(source)
            _save(name, [_render(r, mesh, report), _render(r, mesh, strands)])
    sphere = furscene.load_mesh("sphere")
    _save("closeup", _closeups([strands.replace(**BROWN), strands.replace(shading="blinn-phong", **BROWN)]))
    windy = dict(wind_strength=1.2, wind_speed=0.0, wind_wavenumber=0.0, **BROWN)
    _save("shading", [_render(r, sphere, strands.replace(shading="blinn-phong", **windy)),
                      _render(r, sphere, strands.replace(**windy))])
    r.delete()
    clumping()


if __name__ == "__main__":
    clumping() if sys.argv[1:] == ["clumping"] else main()
