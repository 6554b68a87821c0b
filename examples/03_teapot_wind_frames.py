"""03: the teapot's fur in the wind, as a sequence of frames (30 per second of scene time).

    python examples/03_teapot_wind_frames.py [OUT] [FRAMES]

OUT is a %d-style frame pattern (default wind_%03d.png), or one animated
.gif / .webp / .mp4 file (.mp4 needs ``pip install 'furscene[video]'``).
"""
import sys

import furscene

out = sys.argv[1] if len(sys.argv) > 1 else "wind_%03d.png"
frames = int(sys.argv[2]) if len(sys.argv) > 2 else 30
mesh = furscene.load_mesh("teapot")
params = furscene.FurParams(wind_strength=1.2, wind_speed=1.0, length=0.1)
scene, fur = furscene.default_scene(mesh, params, 480, 360, bg_color=(0.1, 0.12, 0.15, 1.0))
with furscene.OffscreenRenderer(480, 360) as renderer:
    # animation is a pure function of time: frame k shows t = k / fps s
    result = furscene.render_animation(scene, out, frames, fps=30, renderer=renderer)
print(f"wrote {result.frames} frames: {result.paths[0]}" + (f" .. {result.paths[-1]}" if len(result.paths) > 1 else ""))
