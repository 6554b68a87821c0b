"""Candidate moving rungs, and plain low-resolution copies of the full frame, at the bench's own mid-drag views.

    PYTHONPATH=. python3 docs/measure_drag_views.py SHOTS_DIR [SHOTS_DIR ...] [--mesh sphere] [--repeats 3]

``SHOTS_DIR``: a folder of ``moving_NNN.npz`` shots that
``python -m furscene.app.dragbench --out OUT`` saved (``OUT/moving_0``), with the
full-quality frame of each view beside it (``moving_NNN.full.png``, written by the
bench; redrawn here when missing). A headless viewer (same mesh, default fur, the
shot's size) redraws each shot's view (camera, object pose, scene time) at every
candidate rung, as the window shows it (the rung's render scale, stretched to the
window with linear filtering), and prints one JSON line per candidate: FLIP against
the full frame over the whole window and over the object's pixels
(:func:`furscene.app.dragshots.moving_error`, medians over the shots) and the work
of the frame (render to blit, ms: median over shots of the fastest of ``--repeats``
interleaved draws; the machine is shared, the load is printed beside it).

``copy 1/k`` rows are no render at all: the full frame itself box-filtered to 1/k
resolution and stretched back with the GL blit's bilinear filter, the best any
1/k-resolution frame shown with a plain stretch could do by resolution alone.
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import time
from pathlib import Path

import numpy as np


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("shots", nargs="+")
    ap.add_argument("--mesh", default="teapot")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--rungs", nargs="*", default=None,
                    help="candidates as SCALE:LAYERS (the march, no blur; SCALE:LAYERS:shells for the user's own "
                    "draw path, LAYERS 0 for all the user's layers), e.g. 0.25:4 0.5:3; default a fixed set")
    ap.add_argument("--march-slabs", type=int, default=1,
                    help="the marching candidates march in K slabs (the ladder's rungs use 1, the cheapest)")
    args = ap.parse_args()
    from PIL import Image

    from furscene.app import adaptive
    from furscene.app.dragshots import full_quality, load_shot, low_res_copy, moving_error
    from furscene.app.viewer import Viewer
    from furscene.fur.params import FurParams

    Q = adaptive.Quality
    if args.march_slabs != 1:      # the candidates only: Quality.params marches one slab
        one_slab = Q.params

        def params(self, user):
            p = one_slab(self, user)
            return p.replace(march_slabs=args.march_slabs) if p.draw == "march" and not self.full else p
        Q.params = params
    specs = args.rungs or ["0.25:4", "0.25:6", "0.3333333333:4", "0.5:2", "0.5:3", "0.5:4", "0.5:6"]
    rungs = [Q(float(s.split(":")[0]), int(s.split(":")[1]) or None, not s.endswith(":shells"), False)
             for s in specs]
    paths = sorted(p for d in args.shots for p in Path(d).glob("moving_*.npz"))
    if not paths:
        raise SystemExit(f"no moving_*.npz shots in {args.shots}")
    shots = [load_shot(p) for p in paths]
    h, w = shots[0]["image"].shape[:2]
    v = Viewer(args.mesh, FurParams(), w, h, headless=True)
    ladder = adaptive.LADDER
    rows = {r: [] for r in rungs}
    copies = {k: [] for k in (2, 3, 4)}
    shot_rows = []
    try:
        for path, shot in zip(paths, shots):
            png = path.with_suffix(".full.png")
            full = (np.asarray(Image.open(png)) if png.exists() else full_quality(v, shot)).astype(np.float32) / 255
            shot_rows.append(moving_error(shot["image"].astype(np.float32) / 255, full))
            for k in copies:
                copies[k].append(moving_error(low_res_copy(full, k), full))
            times = {r: [] for r in rungs}
            images = {}
            now = [100.0]
            v.adaptive.clock = lambda: now[0]
            for _ in range(args.repeats):
                for r in rungs:          # interleaved: every rung sees the same load
                    adaptive.LADDER = ladder[:-1] + (r,)
                    v.adaptive.controller.level = len(ladder) - 1
                    v.adaptive.note_input()
                    grabbed = []
                    v.presenter.after_show = lambda: grabbed.append(v.read_window())
                    v.trackball.pose = np.array(shot["trackball_pose"])
                    v.scene.set_pose(v.fur, np.array(shot["object_pose"]))
                    v.time, v.paused = float(shot["time"]), True
                    t0 = time.perf_counter()
                    v.draw_frame()
                    times[r].append((time.perf_counter() - t0) * 1e3)
                    images[r] = grabbed[0].astype(np.float32) / 255
            v.presenter.after_show = None
            adaptive.LADDER = ladder
            for r in rungs:
                rows[r].append({**moving_error(images[r], full), "ms": min(times[r])})
    finally:
        adaptive.LADDER = ladder
        v.close()

    def med(rs, key):
        return round(statistics.median(x[key] for x in rs), 4)

    load = round(os.getloadavg()[0], 2)
    print(json.dumps({"mesh": args.mesh, "candidate": "the shots as the window showed them",
                      "qualities": sorted({str(s["quality"]) for s in shots}), "flip": med(shot_rows, "flip"),
                      "flip_object": med(shot_rows, "flip_object"), "shots": len(shots)}))
    for k, rs in copies.items():
        print(json.dumps({"mesh": args.mesh, "candidate": f"copy 1/{k} of the full frame", "flip": med(rs, "flip"),
                          "flip_object": med(rs, "flip_object")}))
    for r, rs in rows.items():
        print(json.dumps({"mesh": args.mesh, "candidate": r.label(FurParams()), "flip": med(rs, "flip"),
                          "flip_object": med(rs, "flip_object"), "ms": round(statistics.median(x["ms"] for x in rs), 1),
                          "load": load}))


if __name__ == "__main__":
    main()
