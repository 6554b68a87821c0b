"""The default flow on an elongated body: the fox's back with gravity alone | with the body's axis.

    python docs/make_flow_figure.py

Writes docs/look/fox_back.png: glTF's fox (../shared/meshes/Fox.glb, rest pose) from its side (the
default scene's camera turned 90 degrees about the vertical, as ``furscene render --turntable`` does), the
back and head cropped 2x: ``lean_body=0`` (the flow along --lean-direction alone: along the spine, where
the normal is along gravity, the hairs stand in a ridge) above, the default (``lean_body`` 0.6: they lie
towards the tail) below.
"""
from pathlib import Path

import numpy as np

import furscene
from furscene.geometry.gltf_rig import load_animated
from furscene.render.animate import turntable_pose
from furscene.render.scene import default_scene

DOCS = Path(__file__).resolve().parent
FOX = DOCS.parent.parent / "shared" / "meshes" / "Fox.glb"
W, H = 1280, 960
BG = (1.0, 1.0, 1.0, 1.0)


def main():
    fox = load_animated(FOX)
    r = furscene.OffscreenRenderer(W, H, msaa=0)
    rows = []
    for share in (0.0, furscene.FurParams().lean_body):
        scene, fur = default_scene(fox, furscene.FurParams(wind=False, lean_body=share), W, H, bg_color=BG)
        cam = scene.main_camera_node
        scene.set_pose(cam, turntable_pose(scene.get_pose(cam), 90.0, fur.mesh_data.center))
        img = r.render_rgba(scene)
        rows.append(np.repeat(np.repeat(img[250:430, 300:780], 2, axis=0), 2, axis=1))
    r.delete()
    furscene.write_image(DOCS / "look" / "fox_back.png", np.concatenate(rows, axis=0), alpha=False)


if __name__ == "__main__":
    main()
