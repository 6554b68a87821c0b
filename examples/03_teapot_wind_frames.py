"""03: the teapot's fur in the wind, as a sequence of frames (30 per second of scene time).

    python examples/03_teapot_wind_frames.py [OUT_PATTERN] [FRAMES]

OUT_PATTERN holds a %d-style frame number (default wind_%03d.png).
"""
import sys

import furscene
from furscene.io.imageio import frame_paths

pattern = sys.argv[1] if len(sys.argv) > 1 else "wind_%03d.png"
frames = int(sys.argv[2]) if len(sys.argv) > 2 else 30
paths = frame_paths(pattern, frames)
mesh = furscene.load_mesh("teapot")
params = furscene.FurParams(wind_strength=1.2, wind_speed=1.0, length=0.1)
scene, fur = furscene.default_scene(mesh, params, 480, 360, bg_color=(0.1, 0.12, 0.15, 1.0))
with furscene.OffscreenRenderer(480, 360) as renderer:
    for k, path in enumerate(paths):
        # animation is a pure function of time: frame k shows t = k / 30 s
        furscene.write_image(path, renderer.render_rgba(scene, time=k / 30.0))
print(f"wrote {len(paths)} frames: {paths[0]} .. {paths[-1]}")
