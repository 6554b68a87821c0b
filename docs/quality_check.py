"""How close automatic quality comes to its targets on scenes it was not calibrated at.

    python docs/quality_check.py [--out docs/quality_check.json]

For the teapot and the bunny (the bunny from ../shared/meshes, skipped when
absent) at 320x240 and 960x720 (the curves in assets/ were measured at
640x480, 160x120 and 80x60), for several error targets and time budgets:
the configuration :func:`furscene.eval.quality.choose_config` picks is rendered,
its FLIP measured against that scene's converged reference
(:func:`furscene.eval.reference.converged_reference`, same opacity mode) and
its frame time measured (median of 5 frames, wind animating), beside the
predictions. Prints a table and writes
the rows as JSON.
"""
from __future__ import annotations

import argparse
import json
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
TARGETS = (0.03, 0.05, 0.08)
BUDGETS_MS = (60.0, 150.0)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=None, help="write the rows as JSON here")
    ap.add_argument("--sizes", default="320x240,960x720")
    args = ap.parse_args(argv)
    meshes = [("teapot", "teapot")]
    bunny = SHARED / "stanford-bunny.obj"
    if bunny.is_file():
        meshes.append(("bunny", str(bunny)))
    else:
        print(f"skipping the bunny: {bunny} not found", file=sys.stderr)
    sizes = [tuple(int(v) for v in s.split("x")) for s in args.sizes.split(",")]
    rows = []
    base = FurParams()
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
            asks = [("target_error", e) for e in TARGETS] + [("budget_ms", b) for b in BUDGETS_MS]
            for kind, value in asks:
                try:
                    c = quality.choose_config(base, mesh, w, h, **{kind: value})
                except ValueError as e:
                    print(f"  {kind}={value}: {e}", flush=True)
                    rows.append(dict(mesh=name, width=w, height=h, ask=kind, value=value, error=str(e)))
                    continue
                fur.params = c.params
                img = r.render_rgba(scene, 0.0)
                flip = float(flip_error(ref, img)[0])
                ms = float(np.median(timed_frames(r, scene, [0.0] + [k / 30 for k in range(5)])[1:]))
                row = dict(mesh=name, width=w, height=h, ask=kind, value=value, draw=c.params.draw,
                           layers=c.params.layers, silhouette=c.params.silhouette, aa=c.params.aa,
                           predicted_flip=c.predicted_error, flip=flip, predicted_ms=c.predicted_ms, ms=ms,
                           met=(flip <= value) if kind == "target_error" else (ms <= value))
                rows.append(row)
                print(f"  {kind}={value:g}: {c.params.draw} N={c.params.layers} {c.params.silhouette} "
                      f"aa={c.params.aa}: FLIP {flip:.4f} (predicted {c.predicted_error:.4f}, ratio "
                      f"{flip / c.predicted_error:.2f}), {ms:.0f} ms (predicted {c.predicted_ms:.0f}, ratio "
                      f"{ms / c.predicted_ms:.2f}){'' if row['met'] else '  MISSED'}", flush=True)
            r.delete()
    if args.out:
        Path(args.out).write_text(json.dumps(dict(furscene=furscene.__version__, rows=rows), indent=1))
    asked = [r for r in rows if "met" in r]
    print(f"met {sum(r['met'] for r in asked)} of {len(asked)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
