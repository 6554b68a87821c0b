"""02: a scripted pyrender scene: two furry objects with different fur, on a plain floor.

The furry objects are ordinary nodes of a pyrender Scene, next to a plain
pyrender mesh, a camera and lights that render exactly as pyrender renders them.

    python examples/02_scripted_scene.py [OUT.png]
"""
import sys

import numpy as np
import pyrender
import trimesh

import furscene
from furscene.render.scene import add_fur, look_at

out = sys.argv[1] if len(sys.argv) > 1 else "scene.png"
W, H = 640, 480
scene = pyrender.Scene(bg_color=(0.55, 0.65, 0.8, 1.0), ambient_light=(0.05, 0.05, 0.05))

# a plain floor, drawn by pyrender's own shader
floor = trimesh.creation.box(extents=(8.0, 0.1, 8.0))
floor_material = pyrender.MetallicRoughnessMaterial(baseColorFactor=(0.35, 0.3, 0.25, 1.0),
                                                    roughnessFactor=0.9)
scene.add(pyrender.Mesh.from_trimesh(floor, material=floor_material),
          pose=np.array([[1, 0, 0, 0], [0, 1, 0, -1.05], [0, 0, 1, 0], [0, 0, 0, 1.0]]))


def pose_at(x, y, z, scale=1.0, yaw=0.0):
    c, s = np.cos(yaw), np.sin(yaw)
    m = np.array([[c, 0, s, 0], [0, 1, 0, 0], [-s, 0, c, 0], [0, 0, 0, 1.0]])
    m[:3, :3] *= scale
    m[:3, 3] = (x, y, z)
    return m


# a short, dense, ginger sphere
add_fur(scene, furscene.load_mesh("sphere"),
        furscene.FurParams(frequency=420.0, length=0.06, base_color=(0.25, 0.1, 0.03),
                           tip_color=(0.95, 0.55, 0.2), wind_strength=0.4),
        pose=pose_at(-1.3, 0.0, 0.0), name="ginger-ball")
# a shaggy grey teapot (Newell's teapot is 6.4 units long, base at y = 0: scale it down)
add_fur(scene, furscene.load_mesh("teapot"),
        furscene.FurParams(frequency=260.0, length=0.1, layers=24, softness=1.6),
        pose=pose_at(1.4, -1.0, 0.2, scale=0.33, yaw=-0.5), name="teapot")

scene.add(pyrender.PerspectiveCamera(yfov=np.radians(40.0)), pose=look_at((0.0, 1.6, 5.5), (0.0, -0.2, 0.0)))
scene.add(pyrender.DirectionalLight(intensity=3.0), pose=look_at((2.0, 4.0, 3.0), (0.0, 0.0, 0.0)))
scene.add(pyrender.PointLight(intensity=6.0, color=(0.9, 0.9, 1.0)), pose=look_at((-3.0, 2.0, 2.0), (0, 0, 0)))

with furscene.OffscreenRenderer(W, H, msaa=4) as renderer:
    image = renderer.render_rgba(scene, time=0.0)
furscene.write_image(out, image)
print(f"wrote {out}")
