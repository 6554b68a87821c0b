"""The README's viewer figure: ``furscene view teapot`` at 640x480, the overlay included.

    xvfb-run -a python docs/make_viewer_figure.py

Opens the viewer in a real window (defaults, the wind paused at t = 0.5 s so the
picture is reproducible), lets it converge to full quality, and saves what the
window's framebuffer holds, HUD included, to docs/viewer.png.
"""
import time
from pathlib import Path

import numpy as np
from PIL import Image

from furscene.app.viewer import Viewer

OUT = Path(__file__).resolve().parent / "viewer.png"


def main():
    v = Viewer("teapot", width=640, height=480)
    try:
        v.time = 0.5
        v.toggle_pause()
        t0 = time.perf_counter()
        while time.perf_counter() - t0 < 3.0:       # past the adaptive refinement (0.25 s)
            v.window.switch_to()
            v.window.dispatch_events()
            v.tick(1.0 / 30.0)
            v.draw_frame()
            rgb = v.read_window()
            v.window.flip()
        Image.fromarray(np.ascontiguousarray(rgb)).save(OUT)
        print(f"wrote {OUT} ({v.status_text().splitlines()[0]})")
    finally:
        v.close()


if __name__ == "__main__":
    main()
