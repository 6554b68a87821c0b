"""The timing goals the unit tests used to assert with a wall clock, measured on this machine.

``PYTHONPATH=. python docs/measure_timing_goals.py``: one JSON line per goal (the time, the
goal, whether it was met) and exit status 1 when one is missed. The tests check the behaviour
behind each goal instead (what is imported, parsed or drawn); a wall clock on a shared CI
machine only measured its load. The goals:

* ``noise``: ``perlin_2d(1024, 128, 0)`` (a 1024 x 1024 noise texture) in under 1 s;
* ``missing_mesh``: ``furscene render`` / ``view`` of a missing file refused in under half the
  time of ``import pyrender`` alone (the CLI checks the path before the slow imports);
* ``layers_1024``: a 64 x 48 frame of a sphere with 1024 layers in under 30 s (one instance per
  layer, no per-layer blow-up);
* ``gltf_bombs``: each of tests/test_hostile_files.py's tiny glTF "bombs" refused in under 5 s
  (from its JSON, under a 500 MB address-space limit).
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))


def _best(fn, repeats=2) -> float:
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def noise():
    from furscene.fur.noise import perlin_2d

    perlin_2d(1024, 128, 0)                       # warm up allocations
    return _best(lambda: perlin_2d(1024, 128, 0)), 1.0


def missing_mesh():
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    run = lambda *argv: subprocess.run([sys.executable, *argv], env=env, capture_output=True,  # noqa: E731
                                       timeout=120, check=False)
    t_import = _best(lambda: run("-c", "import pyrender"))
    with tempfile.TemporaryDirectory() as tmp:
        missing = str(Path(tmp) / "missing.obj")
        t_cli = max(_best(lambda: run("-m", "furscene", "render", missing, "-o", str(Path(tmp) / "x.png"))),
                    _best(lambda: run("-m", "furscene", "view", missing)))
    return t_cli, 0.5 * t_import


def layers_1024():
    from furscene import FurParams, OffscreenRenderer
    from furscene.geometry.primitives import uv_sphere
    from furscene.render.scene import default_scene

    with OffscreenRenderer(64, 48, msaa=0, color_format="rgba32f") as r:
        scene, _ = default_scene(uv_sphere(), FurParams(layers=1024, length=0.3), 64, 48)
        return _best(lambda: r.render_rgba(scene, time=2.0), repeats=1), 30.0


def gltf_bombs():
    import test_hostile_files as th

    with tempfile.TemporaryDirectory() as tmp:
        paths = []
        for name, (data, _) in th._bombs().items():
            (Path(tmp) / name).write_bytes(data)
            paths.append(Path(tmp) / name)
        results = th._load_capped(paths)
    return max(results[str(p)]["seconds"] for p in paths), 5.0


if __name__ == "__main__":
    missed = 0
    for goal in (noise, missing_mesh, layers_1024, gltf_bombs):
        seconds, limit = goal()
        met = seconds < limit
        missed += not met
        print(json.dumps({"goal": goal.__name__, "seconds": round(seconds, 3), "under": round(limit, 3),
                          "met": met, "load_average": round(os.getloadavg()[0], 2)}), flush=True)
    sys.exit(1 if missed else 0)
