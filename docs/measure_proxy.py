"""The shells' proxy levels (furscene/geometry/proxy.py): image error and frame cost, full mesh against proxy.

    python3 docs/measure_proxy.py [--size 320x240] [--repeats 3] [--cell-px 2 4 8] [--json OUT]

For each mesh (a 327,680-face icosphere, the Stanford bunny, a dense hard-edged box, four dense
spheres as one multi-part mesh, a sphere with a thin rod) it renders the default fur with every
shell drawn from the full mesh (A) and from the proxy level the renderer picks (B), for each
``--cell-px`` (the largest proxy cell on screen, ``furscene.geometry.proxy.CELL_PX``): the mean
FLIP of B against A, whether B is finite, the shell triangles drawn, and the frame time of A and
B interleaved (medians). The bound the FLIP is read against: the same fur with 30 layers against
256 (full mesh, the default layer count's own error), on the 20,480-face icosphere at the same
size. Prints the load average beside the figures.
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time

import numpy as np
import trimesh

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)
sys.path.insert(0, os.path.join(ROOT, "tests"))

from asset_builders import flat_box, sphere_with_rod  # noqa: E402

from furscene import OffscreenRenderer  # noqa: E402
from furscene.eval.metrics import flip_error  # noqa: E402
from furscene.fur.params import FurParams  # noqa: E402
from furscene.geometry import proxy  # noqa: E402
from furscene.geometry.loading import load_mesh  # noqa: E402
from furscene.render.scene import default_scene  # noqa: E402

BUNNY = "/work/shared/meshes/stanford-bunny.obj"


def load() -> str:
    return "load average %.2f %.2f %.2f" % os.getloadavg()


def meshes():
    yield "icosphere 327,680 faces", load_mesh(trimesh.creation.icosphere(subdivisions=7))
    if os.path.exists(BUNNY):
        yield "bunny", load_mesh(BUNNY)
    box, uv = flat_box(subdiv=64)
    box.visual = trimesh.visual.TextureVisuals(uv=uv)
    yield "hard-edged box (flat shaded)", load_mesh(box)
    parts = []
    for i, (x, y) in enumerate(((-0.6, 0.0), (0.6, 0.0), (0.0, 0.6), (0.0, -0.6))):
        s = trimesh.creation.icosphere(subdivisions=6, radius=0.7)
        s.apply_translation([x, y, 0.1 * i])
        parts.append(s)
    yield "4 overlapping parts (icosphere 6 each)", load_mesh(trimesh.util.concatenate(parts))
    rod = sphere_with_rod()
    yield "sphere with a thin rod", load_mesh(trimesh.Trimesh(*trimesh.remesh.subdivide_loop(
        rod.vertices, rod.faces, iterations=2)) if len(rod.faces) < 20_000 else rod)


def render(r, scene, use_proxy: bool):
    r.shell_proxy = use_proxy
    before = r.stats.triangles
    t0 = time.perf_counter()
    img = r.render_rgba(scene)
    return img, (time.perf_counter() - t0) * 1e3, r.stats.triangles - before


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", default="320x240")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--cell-px", type=float, nargs="+", default=[proxy.CELL_PX])
    ap.add_argument("--images", default=None, help="write the full and proxy images to this folder")
    ap.add_argument("--only", default=None, help="only the meshes whose name contains this")
    ap.add_argument("--no-bound", action="store_true", help="skip the 30-vs-256-layer bound")
    ap.add_argument("--json", default=None)
    args = ap.parse_args(argv)
    W, H = (int(v) for v in args.size.split("x"))
    rows = []
    print(load(), flush=True)
    with OffscreenRenderer(W, H) as r:
        bound = float("nan")
        if not args.no_bound:
            ref_mesh = load_mesh(trimesh.creation.icosphere(subdivisions=5))
            s30, _ = default_scene(ref_mesh, FurParams(), W, H)
            s256, _ = default_scene(ref_mesh, FurParams(layers=256), W, H)
            bound = flip_error(render(r, s256, False)[0], render(r, s30, False)[0])[0]
            print(f"bound: 30 against 256 layers, icosphere 20,480 faces: FLIP {bound:.4f}  [{load()}]", flush=True)
            rows.append({"what": "30 vs 256 layers (bound)", "flip": round(bound, 5), "load": load()})
        saved = proxy.CELL_PX
        for name, mesh in meshes():
            if args.only and args.only not in name:
                continue
            scene, _ = default_scene(mesh, FurParams(), W, H)
            full, _, tri_a = render(r, scene, False)
            for cell_px in args.cell_px:
                proxy.CELL_PX = cell_px
                try:
                    img, _, tri_b = render(r, scene, True)
                    ta, tb = [], []
                    for _ in range(args.repeats):
                        ta.append(render(r, scene, False)[1])
                        tb.append(render(r, scene, True)[1])
                finally:
                    proxy.CELL_PX = saved
                err = flip_error(full, img)[0]
                if args.images:
                    from furscene.io.imageio import write_image
                    stem = os.path.join(args.images, name.split()[0] + f"_{cell_px:g}px")
                    write_image(stem + "_proxy.png", img)
                    write_image(stem.rsplit("_", 1)[0] + "_full.png", full)
                row = {"mesh": name, "faces": mesh.n_faces, "cell_px": cell_px, "flip": round(err, 5),
                       "finite": bool(np.isfinite(img).all()), "triangles_full": tri_a, "triangles_proxy": tri_b,
                       "full_ms": round(statistics.median(ta), 1), "proxy_ms": round(statistics.median(tb), 1),
                       "load": load()}
                row["ratio"] = round(row["proxy_ms"] / row["full_ms"], 3)
                rows.append(row)
                print(f"{name:40s} cell {cell_px:4.1f} px  FLIP {err:.4f} (bound {bound:.4f})  finite {row['finite']}"
                      f"  triangles {tri_a:,} -> {tri_b:,}  {row['full_ms']:.0f} -> {row['proxy_ms']:.0f} ms"
                      f"  [{row['load']}]", flush=True)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
