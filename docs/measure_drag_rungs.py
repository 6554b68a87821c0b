"""Each moving rung's frame, as the window shows it, against the full-quality frame of the same view.

    PYTHONPATH=. python3 docs/measure_drag_rungs.py [--meshes sphere teapot] [--size 640x480]

A headless viewer (the viewer's own draw path: the rung's render scale, layers and
draw path, stretched to the window with linear filtering) draws, after a short
rotating drag, the full-quality frame and then each rung's; prints one JSON line
per rung: its work (render to blit, ms, the fastest of ``--repeats`` interleaved
draws: the machine is shared, say the load beside it) and FLIP over the whole
window and over the object's pixels (:func:`furscene.app.dragshots.moving_error`).
The user's own draw path (the jittered shells) at 4 layers is drawn too, at four
scales, for comparison. Wind off: the time stands still, so only the rung differs.
"""
from __future__ import annotations

import argparse
import json
import os
import time

import numpy as np


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--meshes", nargs="+", default=["sphere", "teapot"])
    ap.add_argument("--size", default="640x480")
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    w, h = (int(v) for v in args.size.split("x"))
    from furscene.app import adaptive
    from furscene.app.dragshots import moving_error
    from furscene.app.viewer import Viewer
    from furscene.fur.params import FurParams

    Q = adaptive.Quality
    rungs = list(adaptive.LADDER[1:]) + [Q(s, 4, False, False) for s in (1.0, 0.5, 1 / 3, 0.25)]
    ladder = adaptive.LADDER
    for mesh in args.meshes:
        v = Viewer(mesh, FurParams(wind=False), w, h, headless=True)
        now = [100.0]
        v.adaptive.clock = lambda: now[0]
        v.trackball.rotate(0.4 * w, h / 2, 0.5 * w, h / 2)
        t0 = time.perf_counter()
        v.draw_frame(full=True)
        full_ms = (time.perf_counter() - t0) * 1e3
        full = np.clip(v.shown_image()[..., :3], 0, 1)
        print(json.dumps({"mesh": mesh, "rung": "full quality", "ms": round(full_ms), "load": os.getloadavg()[0]}),
              flush=True)
        times = {r: [] for r in rungs}
        images = {}
        for _ in range(args.repeats):
            for r in rungs:       # interleaved: every rung sees the same load
                adaptive.LADDER = ladder[:-1] + (r,)
                v.adaptive.controller.level = len(ladder) - 1
                v.adaptive.note_input()
                t0 = time.perf_counter()
                v.draw_frame()
                times[r].append((time.perf_counter() - t0) * 1e3)
                images[r] = np.clip(v.shown_image()[..., :3], 0, 1)
        adaptive.LADDER = ladder
        for r in rungs:
            print(json.dumps({"mesh": mesh, "rung": r.label(v.params), "in_ladder": r in ladder,
                              "ms": round(min(times[r])), **moving_error(images[r], full),
                              "load": os.getloadavg()[0]}), flush=True)
        v.close()


if __name__ == "__main__":
    main()
