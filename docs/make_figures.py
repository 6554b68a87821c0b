"""Make the README's figures and print the numbers quoted beside them.

    python docs/make_figures.py [--quick] [--pictures]

``--pictures``: only the default look's pictures (docs/teapot.png, docs/meshes.png), not the report
pattern's tilt and layer figures (which the strands' defaults do not change).

Writes docs/teapot.png, docs/meshes.png (the defaults), docs/tilt_modes.png (the report's
pattern, where the tilt applies) and prints,
as JSON lines: the error of each normal-tilt mode against its converged
reference (:func:`furscene.eval.reference.converged_reference`) and the error against N.
"""
import json
import sys
import time
from pathlib import Path

import numpy as np

import furscene
from furscene.eval.metrics import flip_error, rmse
from furscene.eval.reference import converged_reference
from furscene.render.scene import default_scene

DOCS = Path(__file__).resolve().parent
quick = "--quick" in sys.argv
W, H = (320, 240) if quick else (640, 480)
BG = (0.1, 0.12, 0.15, 1.0)


def main():
    r = furscene.OffscreenRenderer(W, H, msaa=0, color_format="rgba32f")
    sphere = furscene.load_mesh("sphere")

    if "--pictures" in sys.argv:
        return _pictures(r)
    # 1. the tilt modes: the report's dFdx/dFdy against the analytic gradient
    row = []
    for mode in ("derivatives", "analytic"):
        scene, fur = default_scene(sphere, furscene.FurParams(pattern="report", tilt_mode=mode, wind=False), W, H, bg_color=BG)
        img = r.render_rgba(scene)
        # how much the look depends on the pixel size: the same 30 layers, 4x4 supersampled
        same_n = r.render_rgba(scene, supersample=4)
        ref = converged_reference(r, scene)
        print(json.dumps({"figure": "tilt", "mode": mode, "size": f"{W}x{H}", "layers": 30,
                          "flip_vs_supersampled_same_layers": round(flip_error(same_n, img)[0], 4),
                          "flip_vs_converged": round(flip_error(ref, img)[0], 4),
                          "rmse_vs_converged": round(rmse(ref, img), 4)}))
        row.append(img)
    furscene.write_image(DOCS / "tilt_modes.png", np.concatenate(row, axis=1), alpha=False)

    # 2. error against N (FLIP against the converged reference), the report's pattern
    scene, fur = default_scene(sphere, furscene.FurParams(pattern="report", wind=False), W, H, bg_color=BG)
    ref = converged_reference(r, scene)
    for n in (8, 16, 32, 64):
        fur.params = fur.params.replace(layers=n)
        img = r.render_rgba(scene)
        print(json.dumps({"figure": "layers", "layers": n, "flip": round(flip_error(ref, img)[0], 4),
                          "rmse": round(rmse(ref, img), 4)}))

    _pictures(r)


def _pictures(r):
    """3. the pictures: the defaults"""
    scene, _ = default_scene(furscene.load_mesh("teapot"), furscene.FurParams(), W, H, bg_color=BG)
    furscene.write_image(DOCS / "teapot.png", r.render_rgba(scene), alpha=False)
    shared = DOCS.parents[1] / "shared" / "meshes"
    tiles = []
    for name in ("sphere", "teapot", "spot.obj", "stanford-bunny.obj", "suzanne.obj"):
        src = name if "." not in name else shared / name
        if "." in name and not src.exists():
            continue
        scene, _ = default_scene(furscene.load_mesh(src), furscene.FurParams(), W // 2, H // 2, bg_color=BG)
        r.resize(W // 2, H // 2)
        tiles.append(r.render_rgba(scene))
        r.resize(W, H)
    furscene.write_image(DOCS / "meshes.png", np.concatenate(tiles, axis=1), alpha=False)
    r.delete()


if __name__ == "__main__":
    t0 = time.time()
    main()
    print(json.dumps({"seconds": round(time.time() - t0, 1)}))
