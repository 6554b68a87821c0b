"""The silhouette figure: the sphere's rim close up (1280x960, top-left crop).

    python docs/make_edges_figure.py

Writes docs/edges.png: the converged reference (its recipe, 2x2
supersampled), then 30 layers with no fix, the report's polygon, fins,
full blur and edge blur.
"""
from pathlib import Path

import numpy as np

import furscene
from furscene.eval.reference import converged_reference
from furscene.render.scene import default_scene

DOCS = Path(__file__).resolve().parent
W, H = 1280, 960
BG = (0.1, 0.12, 0.15, 1.0)


def main():
    r = furscene.OffscreenRenderer(W, H, msaa=0, color_format="rgba32f")
    scene, fur = default_scene(furscene.load_mesh("sphere"), furscene.FurParams(layers=30, wind=False),
                               W, H, bg_color=BG)
    tiles = [converged_reference(r, scene, supersample=2)]   # 2 x 2: the figure is large already
    for sil, blur in (("none", "none"), ("polygon", "none"), ("fins", "none"), ("none", "full"),
                      ("none", "edges")):
        fur.params = furscene.FurParams(layers=30, wind=False, silhouette=sil)
        r.blur = blur
        tiles.append(r.render_rgba(scene))
    r.delete()
    crops = [t[60:380, 200:520] for t in tiles]
    furscene.write_image(DOCS / "edges.png", np.concatenate(crops, axis=1), alpha=False)


if __name__ == "__main__":
    main()
