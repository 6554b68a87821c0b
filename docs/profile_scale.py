"""Profile (cProfile) the many-objects frames of docs/measure_scale.py: where a frame's time goes.

    python3 docs/profile_scale.py [lod|all|off|one|empty] [--frames N] [--no-geometry] [--per-object] [--top K]

``lod``: the 50 furry icospheres on screen with ``opacity='volume', lod_error=0.02``; ``all``: the
same with every layer; ``off``: 50 behind the camera; ``one``: one of them alone; ``empty``: no object.
``--no-geometry`` replaces the fur's draw calls by no-ops (the renderer's own work); ``--per-object`` draws
each object with its own calls (``batch_objects`` off). Prints the frame's
ms, the load average, and the functions by cumulative and by own time.
"""
from __future__ import annotations

import argparse
import contextlib
import cProfile
import os
import pstats
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import measure_scale as ms  # noqa: E402
from furscene import OffscreenRenderer  # noqa: E402
from furscene.fur.params import FurParams  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scene", choices=("lod", "all", "off", "one", "empty"), default="lod", nargs="?")
    ap.add_argument("--frames", type=int, default=10)
    ap.add_argument("--no-geometry", action="store_true")
    ap.add_argument("--per-object", action="store_true", help="a draw each object (batch_objects off)")
    ap.add_argument("--top", type=int, default=30)
    args = ap.parse_args(argv)
    W, H = 160, 120
    lod = FurParams(opacity="volume", lod_error=0.02)
    with OffscreenRenderer(W, H) as r:
        r.batch_objects = not args.per_object
        scene = {"lod": lambda: ms.grid_scene(50, lod, True, W, H),
                 "all": lambda: ms.grid_scene(50, FurParams(), True, W, H),
                 "off": lambda: ms.grid_scene(50, FurParams(), False, W, H),
                 "one": lambda: ms.single_scene(lod, W, H),
                 "empty": lambda: ms.grid_scene(0, FurParams(), True, W, H)}[args.scene]()
        with ms.no_geometry() if args.no_geometry else contextlib.nullcontext():
            r.render_rgba(scene)
            r.render_rgba(scene)           # warm: programs, buffers, caches
            profile = cProfile.Profile()
            t0 = time.perf_counter()
            profile.enable()
            for _ in range(args.frames):
                r.render_rgba(scene)
            profile.disable()
            ms_frame = (time.perf_counter() - t0) * 1e3 / args.frames
    print(f"{args.scene}{' no-geometry' if args.no_geometry else ''}{' per-object' if args.per_object else ''}: {ms_frame:.1f} ms a frame under the "
          f"profiler, {ms.load()}")
    stats = pstats.Stats(profile)
    stats.sort_stats("cumulative").print_stats(args.top)
    stats.sort_stats("tottime").print_stats(args.top)
    return 0


if __name__ == "__main__":
    sys.exit(main())
