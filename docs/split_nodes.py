"""Where the 50 furry nodes' frame goes: Python and driver state, the draw calls, the final wait.

    python3 docs/split_nodes.py [--rounds N]

Renders, in turn, one object; one object's draw calls given 50 times over (the same triangles and
pixels, no per-object work); 50 objects at one place; the 50 of docs/measure_scale.py's grid with
``batch_objects`` on and off (160x120, ``opacity='volume', lod_error=0.02``). Prints the medians of
each frame's wall ms: outside the draw calls (Python, uniforms, state), inside them (llvmpipe's
vertex and binning work, and its fill where a call waits for it), the final ``glFinish`` (the fill),
the read-back, and the process's CPU ms.
"""
from __future__ import annotations

import argparse
import os
import statistics
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import measure_scale as ms  # noqa: E402
from furscene import OffscreenRenderer  # noqa: E402
from furscene.fur.params import FurParams  # noqa: E402
from furscene.render import passes  # noqa: E402
from furscene.render.scene import add_fur  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=20)
    args = ap.parse_args(argv)
    W, H = 160, 120
    params = FurParams(opacity="volume", lod_error=0.02)
    spent, copies = [0.0], [1]
    real = passes.GL.glDrawElementsInstanced

    def timed(*a):
        t = time.perf_counter()
        for _ in range(copies[0]):
            real(*a)
        spent[0] += time.perf_counter() - t

    together, mesh = ms.grid_scene(0, params, True, W, H), ms.icosphere(3)
    for i in range(50):
        add_fur(together, mesh, params, pose=np.eye(4), name=f"ball{i}")
    one = ms.single_scene(params, W, H)
    grid = ms.grid_scene(50, params, True, W, H)
    cases = [("one", one, True, 1), ("one's calls x50", one, True, 50), ("50 at one place", together, True, 1),
             ("50 batched", grid, True, 1), ("50 a call each", grid, False, 1)]
    rows = {c[0]: [] for c in cases}
    passes.GL.glDrawElementsInstanced = timed
    try:
        with OffscreenRenderer(W, H) as r:
            for k in range(args.rounds + 2):
                for name, scene, on, n in cases:
                    r.batch_objects, copies[0], spent[0] = on, n, 0.0
                    c0, t0 = time.process_time(), time.perf_counter()
                    r.draw(scene)
                    t1 = time.perf_counter()
                    r.finish()
                    t2 = time.perf_counter()
                    r.read()
                    t3 = time.perf_counter()
                    if k >= 2:                     # after two warm-up rounds
                        rows[name].append(((t3 - t0) * 1e3, (t1 - t0 - spent[0]) * 1e3, spent[0] * 1e3,
                                           (t2 - t1) * 1e3, (t3 - t2) * 1e3, (time.process_time() - c0) * 1e3))
    finally:
        passes.GL.glDrawElementsInstanced = real
    print(ms.load())
    for name, values in rows.items():
        m = [statistics.median(c) for c in zip(*values)]
        print(f"{name:16s} total {m[0]:7.2f} | outside the calls {m[1]:6.2f}  in the calls {m[2]:6.2f}  "
              f"final wait {m[3]:6.2f}  read {m[4]:5.2f} | CPU {m[5]:7.2f} ms")
    print(ms.load())
    return 0


if __name__ == "__main__":
    sys.exit(main())
