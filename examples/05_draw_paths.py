"""05: the same furry teapot drawn three ways, with the time each frame takes here.

30 instanced shells (the default), the one-pass march, and the march in 3
slabs (one shell each, every fragment marching the layers down to the next
slab). On bumpy or creased meshes the sliced march is the closer of the two
marches to the shells' image (docs/NOTES.md, march slabs); the numbers printed
are this machine's.

    python examples/05_draw_paths.py [OUT_PREFIX]      # writes OUT_PREFIX-shells.png, -march.png, -slabs3.png
"""
import sys
import time

import furscene
from furscene.render.scene import default_scene

prefix = sys.argv[1] if len(sys.argv) > 1 else "teapot"
W, H = 640, 480
mesh = furscene.load_mesh("teapot")
ways = {"shells": furscene.FurParams(),
        "march": furscene.FurParams(draw="march"),
        "slabs3": furscene.FurParams(draw="march", march_slabs=3)}

with furscene.OffscreenRenderer(W, H) as renderer:
    for name, params in ways.items():
        scene, _ = default_scene(mesh, params, W, H, bg_color=(0.12, 0.12, 0.14, 1.0))
        image = renderer.render_rgba(scene, time=0.0)     # the first frame also builds the programs
        times = []
        for _ in range(5):
            t0 = time.perf_counter()
            renderer.draw(scene, 0.0)
            renderer.finish()
            times.append((time.perf_counter() - t0) * 1e3)
        furscene.write_image(f"{prefix}-{name}.png", image)
        print(f"{name:7s} {sorted(times)[2]:7.1f} ms a frame (median of 5)  -> {prefix}-{name}.png")
