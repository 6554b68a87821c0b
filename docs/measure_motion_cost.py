"""Frame time with each issue-15 feature on vs off, same run, interleaved rounds (ratios only).

    PYTHONPATH=. python docs/measure_motion_cost.py sphere instanced   # or: sphere march
"""
import time, statistics, sys
import numpy as np
from furscene import FurParams, OffscreenRenderer, load_mesh
from furscene.render.scene import default_scene
mesh = load_mesh(sys.argv[1] if len(sys.argv) > 1 else "sphere")
n = mesh.n_vertices
cfgs = {
    "off": {},
    "gravity": dict(gravity=2.0),
    "comb": dict(comb_map=np.tile([1.0, 0.0], (n, 1))),
    "length+density maps": dict(length_map=np.linspace(0, 1, n), density_map=np.linspace(1, 0, n)),
    "motion": dict(stiffness=150.0),
}
draw = sys.argv[2] if len(sys.argv) > 2 else "instanced"
times = {k: [] for k in cfgs}
with OffscreenRenderer(640, 480) as r:
    scenes = {k: default_scene(mesh, FurParams(draw=draw, **v), 640, 480) for k, v in cfgs.items()}
    for k, (s, f) in scenes.items():
        r.render_rgba(s, time=0.0); r.finish()
    for rnd in range(6):
        for k, (s, f) in scenes.items():
            for j in range(3):
                M = np.eye(4); M[0, 3] = 0.01 * ((rnd * 3 + j) % 7)
                s.set_pose(f, M)
                t0 = time.perf_counter(); r.draw(s, time=(rnd * 3 + j + 1) / 30.0); r.finish()
                times[k].append((time.perf_counter() - t0) * 1e3)
base = statistics.median(times["off"])
for k, v in times.items():
    m = statistics.median(v)
    print(f"{draw:9s} {k:20s} median {m:7.1f} ms  ratio {m / base:.3f}")
