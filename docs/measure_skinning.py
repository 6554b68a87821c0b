"""The skinning targets on the glTF fox (docs/skinning.md): silhouette IoU against plain pyrender,
the rest-pose fur domain, skinned vs static frame time, replacing a 10k-vertex mesh's positions.

    PYTHONPATH=. python3 docs/measure_skinning.py [path/to/Fox.glb] > docs/skinning.json
"""
import json
import math
import statistics
import sys
import time

import numpy as np

from furscene import FurParams, OffscreenRenderer, load_animated, load_mesh
from furscene.render.scene import default_scene, look_at

FOX = sys.argv[1] if len(sys.argv) > 1 else "../shared/meshes/Fox.glb"
W, H = 320, 240
out = {}
fox = load_animated(FOX)
mesh, rig = fox.mesh, fox.rig
side = mesh.center + 2.6 * mesh.radius * np.array([1.0, 0.25, 0.35]) / np.linalg.norm([1.0, 0.25, 0.35])


def side_camera(scene):
    scene.set_pose(scene.main_camera_node, look_at(side, mesh.center))


# -- 1. silhouette IoU: the furry node's skin (one layer) vs numpy skinning drawn by plain pyrender
import pyrender  # noqa: E402
import trimesh   # noqa: E402

iou = {}
IW, IH = 640, 480
with OffscreenRenderer(IW, IH) as r:
    scene, fur = default_scene(fox, FurParams(layers=1, wind=False), IW, IH)
    side_camera(scene)
    cam = scene.main_camera_node
    plain = pyrender.OffscreenRenderer(IW, IH)
    for a in [None] + list(rig.animations):   # None: the rest pose, the two renderers' own agreement
        vals = []
        for u in ((0.0,) if a is None else (0.1, 0.35, 0.6, 0.85)):
            t = 0.0 if a is None else u * a.duration
            if a is None:
                fur.stop()
            else:
                fur.play(a.name)
            ours = r.render_rgba(scene, time=t)[..., 3] > 0.5
            p, _ = rig.skin(rig.pose(None if a is None else a.name, t), mesh.positions)
            ref_scene = pyrender.Scene()
            ref_scene.add(pyrender.Mesh.from_trimesh(trimesh.Trimesh(p, mesh.faces, process=False)))
            ref_scene.add(cam.camera, pose=scene.get_pose(cam))
            _, depth = plain.render(ref_scene)
            ref = depth > 0
            vals.append(float((ours & ref).sum() / max((ours | ref).sum(), 1)))
        iou["rest" if a is None else a.name] = [round(v, 4) for v in vals]
    plain.delete()
out["silhouette_iou"] = iou

# -- 2. rest-pose domain: bend only the legs; the unmoved parts' pixels (solid fur)
local, _ = rig.local_transforms(None, 0.0)
legs = [i for i, n in enumerate(rig.names) if "Leg" in n or "Foot" in n]
for i in legs:
    if "Leg01" in rig.names[i]:
        c, s = math.cos(0.5), math.sin(0.5)
        R = np.eye(4)
        R[:2, :2] = [[c, -s], [s, c]]
        local[i] = local[i] @ R
world = rig.world_transforms(local)
from furscene.geometry.rig import Pose  # noqa: E402
bent, bent_n = rig.skin(Pose(world[rig.palette_nodes] @ rig.palette_bind), mesh.positions, mesh.normals)
moved = np.linalg.norm(bent - mesh.positions, axis=1) > 1e-6 * mesh.radius
params = FurParams(fur_space="solid", wind=False, layers=24)
with OffscreenRenderer(W, H) as r:
    scene, fur = default_scene(mesh, params, W, H)
    side_camera(scene)
    rest_img = r.render_rgba(scene)
    fur.set_positions(bent, bent_n)
    bent_img = r.render_rgba(scene)
    # the old way: a new mesh of the bent positions
    old_mesh = load_mesh(trimesh.Trimesh(bent, mesh.faces, process=False))
    scene2, fur2 = default_scene(old_mesh, params, W, H)
    scene2.set_pose(scene2.main_camera_node, scene.get_pose(scene.main_camera_node))
    scene2.main_camera_node.camera = scene.main_camera_node.camera
    old_img = r.render_rgba(scene2)
    # where the moved triangles (and their fur) are, in either pose: plain pyrender, dilated by the fur
    plain = pyrender.OffscreenRenderer(W, H)
    faces = mesh.faces[moved[mesh.faces].any(axis=1)]
    mask = np.zeros((H, W), bool)
    for pos in (mesh.positions, bent):
        s = pyrender.Scene()
        s.add(pyrender.Mesh.from_trimesh(trimesh.Trimesh(pos, faces, process=False)))
        s.add(scene.main_camera_node.camera, pose=scene.get_pose(scene.main_camera_node))
        mask |= plain.render(s)[1] > 0
    plain.delete()
    from scipy.ndimage import binary_dilation
    fur_px = int(math.ceil(params.length * mesh.radius / (2.6 * mesh.radius) * H / (2 * math.tan(math.radians(20)))))
    mask = binary_dilation(mask, iterations=fur_px + 2)
    unmoved = ((rest_img[..., 3] > 0.05) | (bent_img[..., 3] > 0.05)) & ~mask

    def changed(img):
        return float(((np.abs(img - rest_img).max(axis=2) > 0.02) & unmoved).sum() / unmoved.sum())

    out["rest_domain"] = {"unmoved_pixels": int(unmoved.sum()), "changed_rest_pose_domain": round(changed(bent_img), 4),
                          "changed_mesh_rebuilt": round(changed(old_img), 4), "moved_vertices": int(moved.sum())}

# -- 3. skinned vs static frame time, same renderer, interleaved
with OffscreenRenderer(640, 480) as r:
    s_static, f_static = default_scene(fox, FurParams(), 640, 480)
    s_skin, f_skin = default_scene(fox, FurParams(), 640, 480)
    f_skin.play("Walk")
    times = {"static": [], "skinned": []}
    for s in (s_static, s_skin):
        r.render_rgba(s, time=0.0)
        r.finish()
    for k in range(10):
        for name, s in (("static", s_static), ("skinned", s_skin)):
            for j in range(3):
                t0 = time.perf_counter()
                r.draw(s, time=(3 * k + j + 1) / 30.0)
                r.finish()
                times[name].append((time.perf_counter() - t0) * 1e3)
    med = {k: statistics.median(v) for k, v in times.items()}
    out["frame_ms_640x480_median"] = {k: round(v, 2) for k, v in med.items()}
    out["frame_ms_640x480_min"] = {k: round(min(v), 2) for k, v in times.items()}
    out["skinned_over_static_median"] = round(med["skinned"] / med["static"], 3)
    out["skinned_over_static_min"] = round(min(times["skinned"]) / min(times["static"]), 3)

# -- 4. replacing the positions of a 10k-vertex mesh (set_positions, and the upload in the next draw)
from furscene.geometry.primitives import uv_sphere  # noqa: E402
sphere = uv_sphere(segments=99, rings=99)
with OffscreenRenderer(64, 48) as r:
    scene, fur = default_scene(sphere, FurParams(layers=2), 64, 48)
    rng = np.random.default_rng(0)
    base = sphere.positions
    set_ms, set_n_ms, set_n_cpu, frame_ms = [], [], [], []
    r.render_rgba(scene)
    for k in range(20):
        p = base * (1.0 + 0.01 * rng.standard_normal((len(base), 1)))
        t0 = time.perf_counter()
        fur.set_positions(p, sphere.normals)
        set_ms.append((time.perf_counter() - t0) * 1e3)
        t0 = time.perf_counter()
        c0 = time.process_time()
        fur.set_positions(p)
        set_n_ms.append((time.perf_counter() - t0) * 1e3)
        set_n_cpu.append((time.process_time() - c0) * 1e3)   # this process's CPU: less hit by a shared machine
        t0 = time.perf_counter()
        r.draw(scene, time=k / 30.0)
        r.finish()
        frame_ms.append((time.perf_counter() - t0) * 1e3)
    out["replace_positions"] = {"vertices": sphere.n_vertices,
                                "set_positions_with_normals_ms_median_min": [round(statistics.median(set_ms), 3),
                                                                             round(min(set_ms), 3)],
                                "set_positions_normals_recomputed_ms_median_min": [
                                    round(statistics.median(set_n_ms), 3), round(min(set_n_ms), 3)],
                                "set_positions_normals_recomputed_cpu_ms_median_min": [
                                    round(statistics.median(set_n_cpu), 3), round(min(set_n_cpu), 3)],
                                "next_frame_64x48_ms_median": round(statistics.median(frame_ms), 3)}
import os  # noqa: E402
out["load_average"] = [round(x, 2) for x in os.getloadavg()]
print(json.dumps(out, indent=1))
