"""The README's figures for issue 10 (fur on real assets), before and after.

    PYTHONPATH=<a checkout from before issue 10> python docs/make_asset_figures.py before
    PYTHONPATH=. python docs/make_asset_figures.py after

Each run renders every subject with the furscene on PYTHONPATH and default
FurParams (so the old code can run it too) and writes
docs/assets/<subject>_<tag>.png (240 x 240); once both tags exist, the
"after" run writes docs/assets/<subject>.png, before | after side by side,
and removes the two singles (so run "before" again before another "after"). Subjects: a red/blue checker-textured box (glTF), Spot with a
colour texture on its own atlas (the duck glTF named in the issue is not in
this checkout: Spot stands in for a textured asset), an axis-aligned box
with noise (solid fur), an icosphere (solid fur: the axis lattice showed a
band at its equator), a flat-shaded box and a flat-shaded cylinder (a
CAD part; the fandisk is not in this checkout).
"""
from __future__ import annotations

import os
import sys
import tempfile
from pathlib import Path

import numpy as np
import trimesh
from PIL import Image

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
from asset_builders import checker_box, flat_box  # noqa: E402

import furscene  # noqa: E402
from furscene.render.scene import default_scene  # noqa: E402

OUT = ROOT / "docs" / "assets"
SHARED = Path(os.environ.get("FURSCENE_SHARED_MESHES", ROOT.parent / "shared" / "meshes"))   # ../shared beside the checkout
SIZE = 240


def _flat(mesh):
    return trimesh.Trimesh(mesh.vertices[mesh.faces].reshape(-1, 3),
                           np.arange(3 * len(mesh.faces)).reshape(-1, 3), process=False)


def _spot_textured(folder: Path) -> Path:
    """Spot with a texture painted over its own UV atlas: hue by u, bands by v."""
    mesh = trimesh.load(SHARED / "spot.obj", process=False, force="mesh")
    u, v = np.meshgrid(np.linspace(0, 1, 256), np.linspace(1, 0, 256))
    hue = np.stack([0.5 + 0.5 * np.cos(2 * np.pi * (u + k / 3)) for k in range(3)], axis=-1)
    bands = 0.75 + 0.25 * (np.floor(v * 8) % 2)[..., None]
    img = Image.fromarray((255 * hue * bands).astype(np.uint8))
    mesh.visual = trimesh.visual.TextureVisuals(
        uv=mesh.visual.uv, material=trimesh.visual.material.PBRMaterial(baseColorTexture=img))
    path = folder / "spot_textured.glb"
    mesh.export(path)
    return path


def subjects(folder: Path):
    box_path = folder / "checker.glb"
    checker_box(subdiv=3).export(box_path)
    yield "checker_box", box_path
    yield "spot_textured", _spot_textured(folder)
    box = trimesh.creation.box().subdivide().subdivide().subdivide()
    yield "box_noise", trimesh.Trimesh(box.vertices, box.faces, process=False)
    ico = trimesh.creation.icosphere(subdivisions=4)
    yield "icosphere", trimesh.Trimesh(ico.vertices, ico.faces, process=False)
    yield "flat_box", flat_box(subdiv=8)[0]
    yield "cad_part", _flat(trimesh.creation.cylinder(radius=0.6, height=1.0, sections=16))


def main(tag: str) -> None:
    OUT.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp, furscene.OffscreenRenderer(SIZE, SIZE, msaa=4) as r:
        for name, source in subjects(Path(tmp)):
            mesh = furscene.load_mesh(source)
            scene, _ = default_scene(mesh, furscene.FurParams(), SIZE, SIZE)
            furscene.write_image(OUT / f"{name}_{tag}.png", r.render_rgba(scene))
            before, after = OUT / f"{name}_before.png", OUT / f"{name}_after.png"
            if tag == "after" and before.is_file():
                pair = Image.new("RGB", (2 * SIZE, SIZE), (255, 255, 255))
                for k, path in enumerate((before, after)):
                    im = Image.open(path).convert("RGBA")
                    pair.paste(im, (k * SIZE, 0), im)
                # a 256-colour palette keeps the README's figures small
                pair.quantize(256).save(OUT / f"{name}.png", optimize=True)
                before.unlink()
                after.unlink()


if __name__ == "__main__":
    if len(sys.argv) != 2 or sys.argv[1] not in ("before", "after"):
        sys.exit("usage: python docs/make_asset_figures.py before|after")
    main(sys.argv[1])
