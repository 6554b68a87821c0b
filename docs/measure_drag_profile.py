"""Where a moving frame's time goes: cProfile of 20 frames at the viewer's cheapest rung.

    PYTHONPATH=<checkout> python3 docs/measure_drag_profile.py [teapot]

A headless viewer (640x480, default fur) draws moving frames at the cheapest rung
(1/4 res, 4 layers, march) after synthetic drag events, on a fake input clock
(``Adaptive.clock``), so it never settles; prints the median frame time of 20 frames
and a profile of 20 more, by cumulative time. Run it on two checkouts to compare them
(docs/drag.md: the HUD's relayout and the per-frame FurParams).
"""
import cProfile
import pstats
import statistics
import sys
import time

from furscene.app.adaptive import LADDER
from furscene.app.viewer import Viewer
from furscene.fur.params import FurParams

v = Viewer(sys.argv[1] if len(sys.argv) > 1 else "teapot", FurParams(), 640, 480, headless=True)
from pyglet.window import mouse  # noqa: E402  (after the viewer chose pyglet's headless platform)

v.draw_frame(full=True)
now = [0.0]
v.adaptive.clock = lambda: now[0]


def frame():
    v.controls.on_mouse_drag(300, 240, 4, 0, mouse.LEFT, 0)
    v.adaptive.controller.level = len(LADDER) - 1
    v.draw_frame()


for _ in range(5):
    frame()
ts = []
for _ in range(20):
    t0 = time.perf_counter()
    frame()
    ts.append((time.perf_counter() - t0) * 1e3)
print(v.status_text().splitlines()[0], "median ms", round(statistics.median(ts), 1))
pr = cProfile.Profile()
pr.enable()
for _ in range(20):
    frame()
pr.disable()
pstats.Stats(pr).sort_stats("cumulative").print_stats(25)
