"""The window's clear under the frame's copy, A/B in one window: the viewer's blit (clear, then copy) against
the copy alone, 15 moving frames each, interleaved 6 times (the cheapest rung, 640x480, frame + swap).

    PYTHONPATH=. xvfb-run -a python3 docs/measure_drag_clear.py sphere
"""
import statistics, sys, time
from furscene.app.adaptive import LADDER
from furscene.app.viewer import Viewer
from furscene.fur.params import FurParams
v = Viewer(sys.argv[1], FurParams(), 640, 480)
from pyglet.window import mouse
import furscene.app.window as W
with_clear = W.blit   # the viewer's blit: clear, then copy


def copy_only(GL, src, window_size, image_size, shown_size=None):
    """The copy alone, without the window's clear (the variant tried and reverted)."""
    (w, h), (rw, rh) = window_size, image_size
    sw, sh = image_size if shown_size is None else shown_size
    GL.glBindFramebuffer(GL.GL_DRAW_FRAMEBUFFER, 0)
    GL.glViewport(0, 0, w, h)
    W.copy(GL, src, 0, (rw, rh), (sw, sh))
    GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, 0)


v.draw_frame(full=True)
now = [0.0]; v.adaptive.clock = lambda: now[0]
def frame():
    v.controls.on_mouse_drag(300, 240, 4, 0, mouse.LEFT, 0)
    v.adaptive.controller.level = len(LADDER) - 1
    v.draw_frame(); v.window.flip(); v.window.dispatch_events()
res = {"clear": [], "copy_only": []}
for _ in range(5): frame()
for rnd in range(6):
    for name, b in (("clear", with_clear), ("copy_only", copy_only)):
        W.blit = b
        for _ in range(3): frame()
        for _ in range(15):
            t0 = time.perf_counter(); frame(); res[name].append((time.perf_counter() - t0) * 1e3)
import os
print({k: round(statistics.median(x), 2) for k, x in res.items()}, "load", os.getloadavg()[0])
