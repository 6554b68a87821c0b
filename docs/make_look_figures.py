"""The default look's before/after gallery (docs/look.md).

    PYTHONPATH=/work/main python3 docs/make_look_figures.py --tag before   # main's checkout
    PYTHONPATH=. python3 docs/make_look_figures.py --tag after             # this checkout
    python3 docs/make_look_figures.py --compose                            # docs/look/<view>.png

Each run renders, with the package it imports and no option but ``wind=False`` (so the frames
compare), 320 x 240 tiles over white, 2 x 2 supersampled: the sphere, the teapot, Spot and the Fox
(Fox.glb, its own colour texture) in full, a head-on close-up of the sphere (camera 1.6 radii
from the centre) and a grazing view of a furry box's top face (15 degrees), into
docs/look/<tag>/<view>.png. ``--compose`` puts each view's before | after side by side, and a 4x
crop of the centre of each under it.
"""
from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np
from PIL import Image

OUT = Path(__file__).resolve().parent / "look"
SHARED = Path("/work/shared/meshes")
W, H = 320, 240
VIEWS = ("sphere", "teapot", "spot", "fox", "closeup", "grazing")


def _scene(view):
    import trimesh

    import furscene
    from furscene.render.scene import default_scene, look_at

    params = furscene.FurParams(wind=False)
    src = {"spot": SHARED / "spot.obj", "fox": SHARED / "Fox.glb", "closeup": "sphere"}.get(view, view)
    if view == "grazing":
        mesh = furscene.load_mesh(trimesh.creation.box(extents=(2.0, 0.6, 2.0)))
    else:
        mesh = furscene.load_mesh(src)
    scene, _ = default_scene(mesh, params, W, H, bg_color=(1.0, 1.0, 1.0, 1.0))
    cam = scene.main_camera_node
    if view == "closeup":
        scene.set_pose(cam, look_at((0.0, 0.0, 1.6), (0.0, 0.0, 0.0)))
    elif view == "grazing":
        top = np.array([0.0, 0.3, 0.0])
        a = math.radians(15.0)
        scene.set_pose(cam, look_at(top + 0.9 * np.array([0.0, math.sin(a), math.cos(a)]),
                                    top + np.array([0.0, 0.0, -0.4])))
    if view in ("closeup", "grazing"):
        cam.camera.znear, cam.camera.zfar = 0.02, 20.0
    return scene


def render(tag):
    from furscene.render.offscreen import OffscreenRenderer

    out = OUT / tag
    out.mkdir(parents=True, exist_ok=True)
    with OffscreenRenderer(W, H) as r:
        for view in VIEWS:
            img = r.render_rgba(_scene(view), supersample=2)
            rgb = (np.clip(img[..., :3], 0.0, 1.0) * 255.0 + 0.5).astype(np.uint8)
            Image.fromarray(rgb).save(out / f"{view}.png")
            print(out / f"{view}.png", flush=True)


def compose():
    for view in VIEWS:
        tiles = [Image.open(OUT / tag / f"{view}.png").convert("RGB") for tag in ("before", "after")]
        crops = [t.crop((W // 2 - W // 8, H // 2 - H // 8, W // 2 + W // 8, H // 2 + H // 8))
                 .resize((W, H), Image.NEAREST) for t in tiles]
        sheet = Image.new("RGB", (2 * W + 4, 2 * H + 4), "white")
        for i, (t, c) in enumerate(zip(tiles, crops)):
            sheet.paste(t, (i * (W + 4), 0))
            sheet.paste(c, (i * (W + 4), H + 4))
        sheet.save(OUT / f"{view}.png")
        print(OUT / f"{view}.png")


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--tag", choices=("before", "after"))
    ap.add_argument("--compose", action="store_true")
    args = ap.parse_args(argv)
    if args.compose:
        compose()
    elif args.tag:
        render(args.tag)
    else:
        ap.error("give --tag before|after or --compose")
    return 0


if __name__ == "__main__":
    sys.exit(main())
