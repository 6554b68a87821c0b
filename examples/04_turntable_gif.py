"""04: a turntable of any furry mesh as one animated GIF, the camera once round in the wind.

    python examples/04_turntable_gif.py [MESH] [OUT] [FRAMES]

MESH is 'teapot' (default), 'sphere' or a mesh file; OUT defaults to
turntable.gif (.webp, or .mp4 with ``pip install 'furscene[video]'``, work too).
"""
import sys

import furscene

mesh = furscene.load_mesh(sys.argv[1] if len(sys.argv) > 1 else "teapot")
out = sys.argv[2] if len(sys.argv) > 2 else "turntable.gif"
frames = int(sys.argv[3]) if len(sys.argv) > 3 else 60
scene, fur = furscene.default_scene(mesh, furscene.FurParams(length=0.1), 320, 240)
# the scene's background is transparent: a GIF gets furscene's dark slate behind the fur
result = furscene.render_animation(scene, out, frames, fps=30, turntable=360, size=(320, 240))
print(f"wrote {out}: {result.frames} frames, {result.frames / result.fps:.2f} s")
