"""The skinned Fox's default look, side view, at rest and walking: one checkout's frames, or the sheets.

    PYTHONPATH=<main checkout> python3 docs/make_fox_posed.py --tag before
    PYTHONPATH=. python3 docs/make_fox_posed.py --tag after
    python3 docs/make_fox_posed.py --compose      # docs/look/fox_rest.png, docs/look/fox_walk.png

Each sheet: before | after (800 x 600, 2 x 2 supersampled, wind off), and 3x crops of the
flank and a leg under them (before | after). Needs ../shared/meshes/Fox.glb.
"""
import argparse
import sys
from pathlib import Path

import numpy as np
from PIL import Image

FOX = Path(__file__).resolve().parents[1] / ".." / "shared" / "meshes" / "Fox.glb"
OUT = Path(__file__).resolve().parent / "look"
TMP = Path("/tmp/fox_posed")
POSES = {"rest": None, "walk": ("Walk", 0.4)}
CROPS = {"rest": [(330, 170, 490, 290), (220, 330, 320, 480)], "walk": [(330, 170, 490, 290), (150, 330, 290, 490)]}


def render(tag):
    import furscene
    from furscene import default_scene, load_animated
    from furscene.render.offscreen import OffscreenRenderer
    from furscene.render.scene import look_at

    animated = load_animated(str(FOX))
    W, H = 800, 600
    TMP.mkdir(parents=True, exist_ok=True)
    for name, play in POSES.items():
        scene, fur = default_scene(animated, furscene.FurParams(wind=False), W, H)
        c, r = animated.mesh.center, animated.mesh.radius
        scene.set_pose(scene.main_camera_node, look_at(c + np.array([2.2 * r, 0.25 * r, 0.6 * r]), c))
        if play:
            fur.play(play[0])
        with OffscreenRenderer(W, H) as gl:
            img = gl.render_rgba(scene, time=play[1] if play else 0.0, supersample=2)
        Image.fromarray((np.clip(img[..., :3], 0, 1) * 255).astype(np.uint8)).save(TMP / f"{tag}_{name}.png")


def compose():
    OUT.mkdir(exist_ok=True)
    for name in POSES:
        a, b = (Image.open(TMP / f"{t}_{name}.png") for t in ("before", "after"))
        w, h = a.size
        crops = [[im.crop(box) for box in CROPS[name]] for im in (a, b)]
        cw = [3 * (box[2] - box[0]) for box in CROPS[name]]
        ch = max(3 * (box[3] - box[1]) for box in CROPS[name])
        sheet = Image.new("RGB", (max(2 * w + 10, 2 * sum(cw) + 30), h + ch + 10))
        sheet.paste(a, (0, 0))
        sheet.paste(b, (w + 10, 0))
        x = 0
        for k, width in enumerate(cw):
            for side in (0, 1):
                c = crops[side][k]
                sheet.paste(c.resize((3 * c.size[0], 3 * c.size[1]), Image.NEAREST), (x, h + 10))
                x += width + 10
        sheet.save(OUT / f"fox_{name}.png")


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--tag", choices=("before", "after"))
    ap.add_argument("--compose", action="store_true")
    args = ap.parse_args(argv)
    if args.tag:
        render(args.tag)
    if args.compose:
        compose()
    return 0


if __name__ == "__main__":
    sys.exit(main())
