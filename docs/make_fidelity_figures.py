"""The README's figures for fur true to the asset: a textured animal, a character and a small-parts
asset, each as pyrender draws it plain | its fur before | after.

    PYTHONPATH=<a checkout from before> python docs/make_fidelity_figures.py before
    PYTHONPATH=. python docs/make_fidelity_figures.py after

Each run renders every subject with the furscene on PYTHONPATH and default FurParams (so the old code
can run it too), same lights and camera, and writes docs/assets/fidelity_<subject>_<tag>.png; the
"after" run, once both exist, writes docs/assets/fidelity_<subject>.png (plain | before | after) and
removes the singles. Subjects: the Fox (../shared/meshes/Fox.glb, textured; its skin and animations
are not played), a character-like atlas (tests/asset_builders.py character_like: a white, striped
body and a head whose chart has 6 x the body's texel density) and a bottle whose small cap has its
own chart in the atlas (bottle_like).
"""
from __future__ import annotations

import os
import sys
import tempfile
from pathlib import Path

import numpy as np
import pyrender
import trimesh
from PIL import Image

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
from asset_builders import bottle_like, character_like  # noqa: E402

import furscene  # noqa: E402
from furscene.render.scene import add_fur, look_at  # noqa: E402

OUT = ROOT / "docs" / "assets"
SHARED = Path(os.environ.get("FURSCENE_SHARED_MESHES", ROOT.parent / "shared" / "meshes"))   # ../shared beside the checkout
SIZE = 200


def subjects(folder: Path):
    """(name, glb path, eye direction, fur params) of each subject: the defaults, but the character's
    fur on its UVs (fur_space='uv': the auto domain would take the even solid fur for so uneven an
    atlas; the issue's character, spread 0.21, got its UVs)."""
    out = [("fox", SHARED / "Fox.glb", (0.8, 0.35, 1.0), {})]
    for name, make, eye, kw in (("character", character_like, (0.6, 0.3, 1.0), {"fur_space": "uv"}),
                                ("bottle", bottle_like, (0.5, 0.6, 1.0), {})):
        path = folder / f"{name}.glb"
        make().export(path)
        out.append((name, path, eye, kw))
    return out


def _scene(path, eye, fur: bool, kw=None):
    mesh = furscene.load_mesh(str(path))
    scene = pyrender.Scene(bg_color=(0.0, 0.0, 0.0, 0.0), ambient_light=(0.0, 0.0, 0.0))
    if fur:
        add_fur(scene, mesh, furscene.FurParams(**(kw or {})))
    else:
        # the file's node transforms: the fur's mesh has them applied, pyrender's plain mesh gets them here
        tm = trimesh.load(path, process=False)
        for name in tm.graph.nodes_geometry:
            T, geom = tm.graph[name]
            scene.add(pyrender.Mesh.from_trimesh(tm.geometry[geom]), pose=T)
    c, r = mesh.center, mesh.radius * 1.1
    d = np.asarray(eye, float) / np.linalg.norm(eye)
    pose = look_at(c + d * r / np.tan(np.radians(15.0)), c)
    scene.add(pyrender.PerspectiveCamera(yfov=np.radians(30.0), aspectRatio=1.0, znear=0.01 * r), pose=pose)
    scene.add(pyrender.DirectionalLight(color=np.ones(3), intensity=3.0),
              pose=look_at(c + (d + (0.6, 1.0, 0.0)) * r * 4.0, c))
    return scene


def render(scene) -> Image.Image:
    with furscene.OffscreenRenderer(SIZE, SIZE, msaa=0) as r:
        img = r.render_rgba(scene, supersample=2)
    rgb = np.clip(img[..., :3], 0.0, 1.0) * img[..., 3:4] + 0.12 * (1.0 - img[..., 3:4])   # on dark grey
    return Image.fromarray((rgb * 255 + 0.5).astype(np.uint8))


def main(tag: str) -> None:
    OUT.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        for name, path, eye, kw in subjects(Path(tmp)):
            render(_scene(path, eye, fur=True, kw=kw)).save(OUT / f"fidelity_{name}_{tag}.png", optimize=True)
            if tag == "after" and (OUT / f"fidelity_{name}_before.png").exists():
                panels = [render(_scene(path, eye, fur=False)), Image.open(OUT / f"fidelity_{name}_before.png"),
                          Image.open(OUT / f"fidelity_{name}_after.png")]
                sheet = Image.new("RGB", (3 * SIZE, SIZE))
                for i, p in enumerate(panels):
                    sheet.paste(p.convert("RGB"), (i * SIZE, 0))
                sheet.save(OUT / f"fidelity_{name}.png", optimize=True)
                for t in ("before", "after"):
                    (OUT / f"fidelity_{name}_{t}.png").unlink()
            print(name, tag)


if __name__ == "__main__":
    if len(sys.argv) != 2 or sys.argv[1] not in ("before", "after"):
        sys.exit("usage: make_fidelity_figures.py before|after")
    main(sys.argv[1])
