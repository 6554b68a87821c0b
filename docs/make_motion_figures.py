"""The README's figures for issue 15's gravity, comb map and secondary motion.

    PYTHONPATH=. python docs/make_motion_figures.py

Writes docs/motion/gravity.png (the sphere side-on, no gravity | gravity 2.5,
fur length 0.25, no wind), docs/motion/comb.png (no comb | combed round the
vertical axis by a per-vertex array | combed by an image flow map whose
direction turns three times round the sphere) and docs/motion/motion.png
(secondary motion, frames 0, 3, 5, 7, 10, 15 at 30 fps: the sphere slides
right for 5 frames, then holds still; stiffness 150, damping 0.5).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image

from furscene import FurParams, OffscreenRenderer, load_mesh
from furscene.io.imageio import to_uint8
from furscene.render.scene import default_scene, frame_camera

OUT = Path(__file__).resolve().parent / "motion"
BG = (0.93, 0.93, 0.93, 1.0)


def _scene(mesh, params, w, h, length, direction=(0.0, 0.0, 1.0)):
    scene, fur = default_scene(mesh, params, w, h, bg_color=BG)
    _, pose = frame_camera(mesh.center, mesh.radius * (1.0 + length) * 1.15, w, h, direction=direction)
    scene.set_pose(scene.main_camera_node, pose)
    return scene, fur


def _row(images):
    return Image.fromarray(np.hstack([to_uint8(i)[..., :3] for i in images]))


def gravity(r):
    sphere = load_mesh("sphere")
    base = dict(length=0.25, wind=False, layers=40)
    imgs = [r.render_rgba(_scene(sphere, FurParams(gravity=g, **base), 240, 200, 0.25)[0]) for g in (0.0, 2.5)]
    _row(imgs).save(OUT / "gravity.png")


def comb(r):
    sphere = load_mesh("sphere")
    base = dict(length=0.2, wind=False, layers=40)
    around = np.tile([1.0, 0.0], (sphere.n_vertices, 1))            # along +s: round the vertical axis
    u = np.linspace(0.0, 1.0, 64, endpoint=False)[None, :].repeat(32, axis=0)
    a = 2.0 * np.pi * 3.0 * u                                        # a flow map turning 3 times round
    flow = np.stack([0.5 + 0.5 * np.cos(a), 0.5 + 0.5 * np.sin(a), np.zeros_like(a)], axis=-1)
    view = (0.0, 0.6, 1.0)
    imgs = [r.render_rgba(_scene(sphere, FurParams(**p), 240, 200, 0.2, view)[0])
            for p in (base, dict(comb_map=around, comb_strength=1.2, **base),
                      dict(comb_map=flow, comb_strength=1.2, **base))]
    _row(imgs).save(OUT / "comb.png")


def motion(r):
    sphere = load_mesh("sphere")
    params = FurParams(length=0.35, wind=False, layers=30, stiffness=150.0, damping=0.5)
    scene, fur = _scene(sphere, params, 200, 170, 0.35)
    r.motion.reset()
    frames = []
    for k in range(16):
        M = np.eye(4)
        M[0, 3] = 0.08 * min(k, 5) - 0.2
        scene.set_pose(fur, M)
        img = r.render_rgba(scene, time=k / 30.0)
        if k in (0, 3, 5, 7, 10, 15):
            frames.append(img)
    _row(frames).save(OUT / "motion.png")


def main():
    OUT.mkdir(exist_ok=True)
    with OffscreenRenderer(240, 200, msaa=4) as r:
        gravity(r)
        comb(r)
    with OffscreenRenderer(200, 170, msaa=4) as r:
        motion(r)
    for p in sorted(OUT.glob("*.png")):
        print(p.relative_to(OUT.parent.parent))


if __name__ == "__main__":
    main()
