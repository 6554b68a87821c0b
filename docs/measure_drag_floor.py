"""How far the full-quality frame itself moves under tiny changes: the floor of any frame reuse.

    PYTHONPATH=. python3 docs/measure_drag_floor.py [--mesh sphere] [--size 640x480]

The full-quality frame F of a view against (FLIP over the object's pixels, and over
the whole window): the full frame after a rotating drag of 0.5 and 5 pixels, as
drawn and reprojected back (numpy: each pixel of the new view, by its depth, to
where it was in F, bilinear; background pixels at the object's centre depth) --
what a temporal reuse (reprojection of past frames) gives at best; F with the
jittered heights off, with 60 layers, and one frame (1/24 s) later in the wind.
"""
from __future__ import annotations

import argparse
import json
import os

import numpy as np


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--mesh", default="sphere")
    ap.add_argument("--size", default="640x480")
    args = ap.parse_args()
    W, H = (int(v) for v in args.size.split("x"))
    from furscene.app.dragshots import moving_error
    from furscene.app.trackball import Trackball
    from furscene.fur.params import FurParams
    from furscene.geometry.loading import load_mesh
    from furscene.render.offscreen import OffscreenRenderer
    from furscene.render.scene import default_scene

    mesh = load_mesh(args.mesh)
    scene, fur = default_scene(mesh, FurParams(), W, H)
    node = scene.main_camera_node
    cam = node.camera
    ball = Trackball(scene.get_pose(node), mesh.center, (W, H), cam.yfov)
    T = 0.5

    with OffscreenRenderer(W, H, msaa=0) as r:
        def draw(pose, t=T):
            scene.set_pose(node, pose)
            img = np.clip(r.render_rgba(scene, time=t)[..., :3], 0, 1)
            return img, r.read_depth(scene)

        def reproject(img, pose_old, depth, pose_new):
            # pixel centres of the new view -> eye space (by depth) -> world -> the old view's pixels
            ys, xs = np.mgrid[0:H, 0:W].astype(np.float64)
            c_new = np.linalg.inv(pose_new) @ np.append(mesh.center, 1.0)
            z = np.where(depth > 0, depth, -c_new[2])
            th = np.tan(cam.yfov / 2)
            p = np.stack([((xs + 0.5) / W * 2 - 1) * th * (W / H) * z, (1 - (ys + 0.5) / H * 2) * th * z, -z,
                          np.ones_like(z)], -1)
            q = p @ (np.linalg.inv(pose_old) @ pose_new).T
            u = (q[..., 0] / (-q[..., 2]) / (th * W / H) + 1) / 2 * W - 0.5
            v = (1 - q[..., 1] / (-q[..., 2]) / th) / 2 * H - 0.5
            x0, y0 = np.floor(u).astype(int), np.floor(v).astype(int)
            fx, fy = (u - x0)[..., None], (v - y0)[..., None]
            g = lambda yy, xx: img[np.clip(yy, 0, H - 1), np.clip(xx, 0, W - 1)]
            return (g(y0, x0) * (1 - fx) + g(y0, x0 + 1) * fx) * (1 - fy) + \
                   (g(y0 + 1, x0) * (1 - fx) + g(y0 + 1, x0 + 1) * fx) * fy

        ball.rotate(0.4 * W, H / 2, 0.5 * W, H / 2)
        pose0 = ball.pose.copy()
        F, _ = draw(pose0)
        rows = []
        for px in (0.5, 5.0):
            ball.pose = pose0.copy()
            ball.rotate(0.5 * W, H / 2, 0.5 * W + px, H / 2)
            G, depth = draw(ball.pose)
            rows.append((f"rotated {px} px, as drawn", moving_error(F, G)))
            rows.append((f"rotated {px} px, F reprojected", moving_error(reproject(F, pose0, depth, ball.pose), G)))
        for name, change in (("jittered heights off", dict(jitter_layers=False)), ("60 layers", dict(layers=60))):
            fur.params = FurParams(**change)
            rows.append((name, moving_error(draw(pose0)[0], F)))
        fur.params = FurParams()
        rows.append(("1/24 s later (wind)", moving_error(draw(pose0, T + 1 / 24)[0], F)))
    for name, err in rows:
        print(json.dumps({"mesh": args.mesh, "against the full frame": name, **err, "load": os.getloadavg()[0]}))


if __name__ == "__main__":
    main()
