"""06: fur on a moving surface: a glTF animation, or any deformation you compute yourself.

    python examples/06_deforming_mesh.py [OUT] [FRAMES] [MESH.glb [ANIMATION]]

Without a glTF file, a sphere breathes and sways: each frame its vertex positions are
replaced (``FurNode.set_positions``: O(vertices), no rebuild; normals recomputed when not
given). With a skinned glTF file (e.g. glTF's Fox.glb and 'Walk'), its animation plays
(``FurNode.play``): skinned on the GPU. Either way the hairs are placed by the rest pose,
so they stay where they grow. OUT: one animated .gif / .webp / .mp4, or a %d frame pattern.
"""
import sys

import numpy as np

import furscene

out = sys.argv[1] if len(sys.argv) > 1 else "deforming.gif"
frames = int(sys.argv[2]) if len(sys.argv) > 2 else 30
fps = 30.0
if len(sys.argv) > 3:
    animated = furscene.load_animated(sys.argv[3])           # mesh + skin + animations
    scene, fur = furscene.default_scene(animated, furscene.FurParams(wind=False), 320, 240,
                                        bg_color=(0.1, 0.12, 0.15, 1.0))
    fur.play(sys.argv[4] if len(sys.argv) > 4 else 0)        # scene time t shows animation time t
    deform = None
else:
    mesh = furscene.load_mesh("sphere")
    scene, fur = furscene.default_scene(mesh, furscene.FurParams(wind=False, length=0.12), 320, 240,
                                        bg_color=(0.1, 0.12, 0.15, 1.0))
    rest = mesh.positions

    def deform(t):
        # a breathing sway: any per-vertex function of the rest positions (a simulation, a body model)
        y = rest[:, 1:2]
        bulge = 1.0 + 0.12 * np.sin(2 * np.pi * t) * (1.0 - y * y)
        moved = rest * np.hstack([bulge, np.ones_like(y), bulge])
        moved[:, 0] += 0.25 * np.sin(2 * np.pi * t) * (y[:, 0] + 1.0) ** 2 / 4.0
        return moved

with furscene.OffscreenRenderer(320, 240) as renderer:
    # frame k shows scene time k / fps; a deformation sets the positions just before each frame
    before = None if deform is None else (lambda k, t: fur.set_positions(deform(t)))
    result = furscene.render_animation(scene, out, frames, fps=fps, renderer=renderer, before_frame=before)
print(f"wrote {result.frames} frames: {result.paths[0]}")
