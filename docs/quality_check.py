"""How close automatic quality comes to its targets on scenes it was not calibrated at.

    PYTHONPATH=. python3 docs/quality_check.py [--out docs/quality_check.json] [--meshes sphere,teapot]
        [--sizes 240x180,480x360] [--targets 0.04,0.06,0.08,0.1] [--budgets 60,150] [--pattern strands]

For each mesh ('sphere', 'teapot', 'bunny' from ../shared/meshes) and size
(the curves in assets/ were measured at 640x480, 320x240, 160x120 and 80x60:
the default sizes here are between them), for each error target and time
budget: the configuration :func:`furscene.eval.quality.choose_config` picks for
the default fur (``--pattern``: the strand default or the report's) is rendered,
its FLIP measured against that scene's converged reference
(:func:`furscene.eval.reference.converged_reference`) and its frame time measured
(median of 5 frames, wind animating), beside the predictions. Prints a table and
the load average, and writes the rows as JSON.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import numpy as np

import furscene
from furscene.eval import quality
from furscene.eval.metrics import flip_error
from furscene.fur.params import FurParams
from furscene.eval.evaluate import timed_frames
from furscene.eval.reference import converged_reference
from furscene.render.scene import default_scene

SHARED = Path(__file__).resolve().parents[2] / "shared" / "meshes"


def _floats(text: str):
    return tuple(float(v) for v in text.split(",") if v.strip())


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=None, help="write the rows as JSON here")
    ap.add_argument("--meshes", default="sphere,teapot")
    ap.add_argument("--sizes", default="240x180,480x360")
    ap.add_argument("--targets", default="0.04,0.06,0.08,0.1")
    ap.add_argument("--budgets", default="", help="time budgets in ms (default none: timings need an idle machine)")
    ap.add_argument("--pattern", default="strands", choices=("strands", "report"))
    args = ap.parse_args(argv)
    meshes = []
    for name in args.meshes.split(","):
        if name == "bunny":
            bunny = SHARED / "stanford-bunny.obj"
            if not bunny.is_file():
                print(f"skipping the bunny: {bunny} not found", file=sys.stderr)
                continue
            meshes.append((name, str(bunny)))
        else:
            meshes.append((name, name))
    sizes = [tuple(int(v) for v in s.split("x")) for s in args.sizes.split(",")]
    rows = []
    base = FurParams(pattern=args.pattern)
    load_start = list(os.getloadavg())
    for name, source in meshes:
        mesh = furscene.load_mesh(source)
        for w, h in sizes:
            r = furscene.OffscreenRenderer(w, h)
            scene, fur = default_scene(mesh, base, w, h)
            t0 = time.perf_counter()
            with furscene.OffscreenRenderer(w, h, msaa=0, color_format="rgba32f") as ref_r:
                ref = converged_reference(ref_r, scene)
            r.activate()
            print(f"{name} {w}x{h}: reference in {time.perf_counter() - t0:.0f} s", flush=True)
            asks = [("target_error", e) for e in _floats(args.targets)] + \
                   [("budget_ms", b) for b in _floats(args.budgets)]
            for kind, value in asks:
                try:
                    c = quality.choose_config(base, mesh, w, h, renderer=r, **{kind: value})
                except ValueError as e:
                    print(f"  {kind}={value}: {e}", flush=True)
                    rows.append(dict(mesh=name, width=w, height=h, ask=kind, value=value, error=str(e)))
                    continue
                fur.params = c.params
                img = r.render_rgba(scene, 0.0)
                flip = float(flip_error(ref, img)[0])
                ms = float(np.median(timed_frames(r, scene, [0.0] + [k / 30 for k in range(5)])[1:]))
                row = dict(mesh=name, width=w, height=h, ask=kind, value=value, key=c.key, note=c.note,
                           draw=c.params.draw, layers=c.params.layers, silhouette=c.params.silhouette,
                           aa=c.params.aa, predicted_flip=c.predicted_error, flip=flip,
                           predicted_ms=c.predicted_ms, ms=ms,
                           met=(flip <= value) if kind == "target_error" else (ms <= value))
                rows.append(row)
                pms = "uncalibrated" if c.predicted_ms is None else f"{c.predicted_ms:.0f}"
                print(f"  {kind}={value:g}: {c.params.draw} N={c.params.layers} {c.params.silhouette} "
                      f"aa={c.params.aa}: FLIP {flip:.4f} (predicted {c.predicted_error:.4f}, ratio "
                      f"{flip / c.predicted_error:.2f}), {ms:.0f} ms (predicted {pms})"
                      f"{'' if row['met'] else '  MISSED'}", flush=True)
            r.delete()
    load_end = list(os.getloadavg())
    print(f"load average {load_start[0]:.1f} at the start, {load_end[0]:.1f} at the end")
    if args.out:
        Path(args.out).write_text(json.dumps(dict(furscene=furscene.__version__, argv=sys.argv[1:],
                                                  pattern=args.pattern, load_average_start=load_start,
                                                  load_average_end=load_end, rows=rows), indent=1))
    asked = [r for r in rows if "met" in r]
    print(f"met {sum(r['met'] for r in asked)} of {len(asked)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
