"""Where a moving frame's time goes, part by part, in a real window (no profiler).

    PYTHONPATH=. xvfb-run -a python3 docs/measure_drag_segments.py [sphere]

A viewer window (640x480, default fur) draws moving frames at the cheapest rung
(1/4 res, 4 layers, march) after synthetic drag events on a fake input clock; then
each part of a frame is timed alone, the median of 30-100 calls, each ended by a
``glFinish`` where it gives the GL work (llvmpipe: the GPU's work is CPU work too):
the whole frame and its buffer swap, the GL state the renderer saves and restores
(``glstate.snapshot`` + restore), the renderer's draw without and with its GL work,
the stretch to the window, the HUD. Then the renderer's own per-pass times
(``pass_timing = "finish"``). cProfile inflates PyOpenGL's Python wrappers call by
call, so these, not a profile, say what a part costs. The machine is shared: give
the load average beside the figures (printed).
"""
import os
import statistics
import sys
import time

from furscene.app.adaptive import LADDER
from furscene.app.viewer import Viewer
from furscene.fur.params import FurParams

v = Viewer(sys.argv[1] if len(sys.argv) > 1 else "sphere", FurParams(), 640, 480)
from OpenGL import GL  # noqa: E402  (after the viewer bound PyOpenGL to the window system)
from pyglet.window import mouse  # noqa: E402

from furscene.render import glstate  # noqa: E402

v.draw_frame(full=True)
now = [0.0]
v.adaptive.clock = lambda: now[0]


def frame():
    v.controls.on_mouse_drag(300, 240, 4, 0, mouse.LEFT, 0)
    v.adaptive.controller.level = len(LADDER) - 1
    v.draw_frame()
    v.window.flip()


def med(f, n=30):
    ts = []
    for _ in range(n):
        t0 = time.perf_counter()
        f()
        ts.append((time.perf_counter() - t0) * 1e3)
    return round(statistics.median(ts), 2)


def finished(f):
    def g():
        f()
        GL.glFinish()
    return g


for _ in range(5):
    frame()
size = (v.renderer.width, v.renderer.height)
print("load", os.getloadavg()[0], v.adaptive.status(v.params))
print("frame + swap", med(frame))
print("state snapshot + restore", med(lambda: glstate._restore(glstate.snapshot()), 100))
print("renderer.draw, no finish", med(lambda: v.renderer.draw(v.scene, time=v.time)))
print("renderer.draw + finish", med(finished(lambda: v.renderer.draw(v.scene, time=v.time))))
print("stretch to the window + finish",
      med(finished(lambda: v.presenter.show(v.renderer.framebuffer, size, v.full_size, v.full_size))))
print("HUD (moving) + finish", med(finished(lambda: v._overlay.draw(GL, v.status_text(), False, moving=True))))
print("frame + swap", med(frame))
v.renderer.pass_timing = "finish"
rows = []
for _ in range(10):
    frame()
    rows.append(dict(v.renderer.last_breakdown))
print("passes (median ms)", {k: round(statistics.median(r[k] for r in rows), 2) for k in rows[0]
                             if isinstance(rows[0][k], (int, float))})
print("load", os.getloadavg()[0])
v.close()
