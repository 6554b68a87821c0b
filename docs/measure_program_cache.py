"""Fur programs held and process RSS while one renderer draws many shader variants.

``PYTHONPATH=. python docs/measure_program_cache.py [CAPACITY] [VARIANTS]``: 300 parameter sets
by default, each a distinct combination of the switches that are shader defines (pattern, wind,
aa, gravity, silhouette, tilt mode, shading, clumping, noise, comb map, springs, draw path, lights),
in a seeded random order; prints one JSON line every 50. CAPACITY replaces
``FurProgramCache.CAPACITY`` (1000000000: no bound, the behaviour before the bound).
"""
import itertools
import json
import random
import sys

import numpy as np
import pyrender

from furscene import FurParams, OffscreenRenderer, load_mesh
from furscene.render._pyrender import FurProgramCache
from furscene.render.scene import default_scene

if len(sys.argv) > 1:
    FurProgramCache.CAPACITY = int(sys.argv[1])
n_variants = int(sys.argv[2]) if len(sys.argv) > 2 else 300


def rss_mb() -> float:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * 4096 / 2 ** 20


combos = list(itertools.product(("strands", "report"), (True, False), (True, False), (0.0, 1.0),
                                ("none", "fins", "polygon"), ("analytic", "derivatives"),
                                ("auto", "blinn-phong"), (True, False), (None, "comb"), (0.0, 200.0),
                                ("instanced", "march"), (1, 2, 3)))
random.Random(0).shuffle(combos)
mesh = load_mesh("sphere")
comb = np.full((4, 4, 3), (0.9, 0.5, 0.5))
r = OffscreenRenderer(64, 48)
print(json.dumps({"capacity": r.program_cache.capacity, "rss_mb": round(rss_mb(), 1)}), flush=True)
for k, (pattern, wind, aa, gravity, sil, tilt, shading, noise, cm, stiff, draw, lights) in \
        enumerate(combos[:n_variants]):
    params = FurParams(layers=4, pattern=pattern, wind=wind, aa=aa, gravity=gravity, silhouette=sil,
                       tilt_mode=tilt, shading=shading, noise=noise, comb_map=comb if cm else None,
                       stiffness=stiff, draw=draw)
    scene, _ = default_scene(mesh, params, 64, 48)
    for _ in range(lights - 1):
        scene.add(pyrender.DirectionalLight(color=np.ones(3), intensity=1.0), pose=np.eye(4))
    r.render_rgba(scene)
    if (k + 1) % 50 == 0:
        print(json.dumps({"variants": k + 1, "compiles": r.program_cache.compiles,
                          "fur_programs": r.program_cache.fur_program_count(),
                          "rss_mb": round(rss_mb(), 1)}), flush=True)
r.delete()
