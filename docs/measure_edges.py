"""Issue 3's matrix: silhouette, blur and anti-aliasing modes against the converged reference.

    python docs/measure_edges.py [--size 640x480] [--meshes sphere,teapot,bunny] [--out docs/edges.json]

For each mesh, 30 layers: FLIP (whole image and silhouette band: pixels
within 3 px of the reference's outline) and RMSE against the converged
reference (:func:`furscene.eval.reference.converged_reference`), and the median frame time (render + glFinish) of each
combination. Prints one JSON line per row and writes them all to --out.
"""
import argparse
import itertools
import json
import sys
import time
from pathlib import Path

import numpy as np

import furscene
from furscene.eval.evaluate import errors, silhouette_band
from furscene.eval.evaluate import timed_frames
from furscene.eval.reference import converged_reference
from furscene.render.offscreen import OffscreenRenderer
from furscene.render.scene import default_scene

SHARED = Path(__file__).resolve().parents[2] / "shared" / "meshes"


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--size", default="640x480")
    ap.add_argument("--meshes", default="sphere,teapot,bunny")
    ap.add_argument("--layers", type=int, default=30)
    ap.add_argument("--out", default=None)
    ap.add_argument("--draw", default="instanced")
    args = ap.parse_args(argv)
    w, h = (int(v) for v in args.size.split("x"))
    rows = []
    r = OffscreenRenderer(w, h, msaa=0, color_format="rgba16f")
    has_blur = hasattr(r, "blur")
    for name in args.meshes.split(","):
        src = SHARED / "stanford-bunny.obj" if name == "bunny" else name
        if name == "bunny" and not src.exists():
            print(json.dumps({"mesh": name, "skipped": "not available"}))
            continue
        mesh = furscene.load_mesh(src)
        base = furscene.FurParams(wind=False, layers=args.layers)
        scene, fur = default_scene(mesh, base, w, h)
        t0 = time.time()
        with OffscreenRenderer(w, h, msaa=0, color_format="rgba32f") as ref_r:
            ref = converged_reference(ref_r, scene)
        r.activate()
        band = silhouette_band(ref[..., 3], width=3)
        ref_s = time.time() - t0
        blurs = ("none", "full", "edges") if has_blur else ("none",)
        for sil, blur, aa in itertools.product(("none", "polygon", "fins"), blurs, (False, True)):
            fur.params = base.replace(silhouette=sil, aa=aa, draw=args.draw)
            if has_blur:
                r.blur = blur
            ms = timed_frames(r, scene, [0.0] * 6)[1:]
            img = r.read()
            e = errors(ref, img, band)
            row = {"mesh": mesh.name, "size": f"{w}x{h}", "layers": args.layers, "draw": args.draw,
                   "silhouette": sil, "blur": blur, "aa": aa,
                   "flip": round(e["flip"], 4), "flip_band": round(e["flip_band"], 4),
                   "rmse": round(e["rmse"], 4), "ms_median": round(float(np.median(ms)), 1),
                   "reference_s": round(ref_s, 1)}
            rows.append(row)
            print(json.dumps(row), flush=True)
        if has_blur:
            r.blur = "none"
    r.delete()
    if args.out:
        Path(args.out).write_text(json.dumps(rows, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
