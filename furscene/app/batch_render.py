"""The worker side of ``furscene batch``: render one job's views and write its files.

Whatever runs it (a local spawn process, a Ray worker, a Dask worker) keeps
one renderer per process (per thread, for a GL context is current in one
thread) across jobs, resized to each job; meshes are kept for the next job
that names the same file. Each file is written atomically, so a job stopped
half-way leaves whole files or none. :func:`render_job` never raises for a
bad job: it returns its one-line error.
"""
from __future__ import annotations

import io
import json
import math
import threading
import time
from collections import OrderedDict
import numpy as np

from ..io.imageio import write_bytes_atomic, write_image

__all__ = ["render_job", "camera_record", "release_renderers"]

_LOCAL = threading.local()
_MESHES_KEPT = 2


def _cache():
    if not hasattr(_LOCAL, "renderers"):
        _LOCAL.renderers = {}
        _LOCAL.meshes = OrderedDict()
    return _LOCAL


def _renderer(args):
    """This thread's renderer for ``args`` (one per multisample count), set to its size and blur."""
    from ..eval.renderers import make_renderer

    cache = _cache()
    width, height = args["size"]
    r = cache.renderers.get(args["msaa"])
    if r is None:
        r = make_renderer(width, height, msaa=args["msaa"], blur=args["blur"], blur_radius=args["blur_radius"])
        cache.renderers[args["msaa"]] = r
    r.resize(width, height)
    r.blur = args["blur"]
    r.blur_radius = args["blur_radius"]
    return r


def release_renderers() -> None:
    """Delete this thread's renderers (a worker calls it before it ends; the process ending does it too)."""
    cache = _cache()
    for r in cache.renderers.values():
        r.delete()
    cache.renderers.clear()
    cache.meshes.clear()


def _mesh(source: str, meta: dict):
    from ..geometry.loading import load_mesh

    cache = _cache()
    key = (source, meta.get("size"), meta.get("mtime_ns"))
    mesh = cache.meshes.get(key)
    if mesh is None:
        mesh = load_mesh(source)
        cache.meshes[key] = mesh
        while len(cache.meshes) > _MESHES_KEPT:
            cache.meshes.popitem(last=False)
    else:
        cache.meshes.move_to_end(key)
    return mesh


def camera_record(scene, width: int, height: int) -> dict:
    """The main camera's intrinsics (pixels) and pose, for the ``camera`` output."""
    node = scene.main_camera_node
    cam = node.camera
    pose = np.asarray(scene.get_pose(node), float)
    yfov = float(cam.yfov)
    f = 0.5 * height / math.tan(0.5 * yfov)
    return {
        "width": width, "height": height, "yfov": yfov, "znear": float(cam.znear),
        "zfar": None if cam.zfar is None else float(cam.zfar),
        "fx": f, "fy": f, "cx": 0.5 * width, "cy": 0.5 * height,
        "K": [[f, 0.0, 0.5 * width], [0.0, f, 0.5 * height], [0.0, 0.0, 1.0]],
        "camera_to_world": pose.tolist(),
        "world_to_camera": np.linalg.inv(pose).tolist(),
        "convention": "OpenGL camera (looks along -Z, +Y up); pixel (0, 0) is the top-left corner; "
                      "depth is the distance along the view axis, 0 where nothing was drawn",
    }


def _npy_bytes(array: np.ndarray) -> bytes:
    buf = io.BytesIO()
    np.save(buf, array, allow_pickle=False)
    return buf.getvalue()


def _png_gray_bytes(values: np.ndarray) -> bytes:
    from PIL import Image

    buf = io.BytesIO()
    Image.fromarray(np.ascontiguousarray(values), mode="L").save(buf, format="PNG")
    return buf.getvalue()


def _one_line(exc: BaseException) -> str:
    msg = " ".join(str(exc).split())
    if isinstance(exc, (ValueError, OSError)) and msg:
        return msg
    return f"{type(exc).__name__}: {msg}" if msg else type(exc).__name__


def _render(job: dict, timings: dict) -> int:
    from ..render.animate import turntable_pose
    from ..render.scene import default_scene
    from .options import params_from_args
    import argparse

    args = job["args"]
    ns = argparse.Namespace(**args)
    params = params_from_args(ns)
    mesh = _mesh(job["mesh"], job.get("meta", {}))
    renderer = _renderer(args)
    width, height = args["size"]
    ss = args["supersample"]
    bg = (0.0, 0.0, 0.0, 0.0) if args["background"] is None else (*args["background"], 1.0)
    scene, fur = default_scene(mesh, params, width, height, bg_color=bg)
    # as the render command's turntable: the camera and the light orbit the object's vertical axis
    moving = [scene.main_camera_node, *scene.light_nodes]
    start = [np.array(scene.get_pose(n), float) for n in moving]
    center = mesh.center
    views = job["views"]
    images = 0
    for k, files in enumerate(job["files"]):
        degrees = 360.0 * k / views
        for node, pose in zip(moving, start):
            scene.set_pose(node, turntable_pose(pose, degrees, center) if k else pose)
        t0 = time.perf_counter()
        image = renderer.render_rgba(scene, time=args["time"], supersample=ss)
        timings["render_ms"] += (time.perf_counter() - t0) * 1e3
        images += 1
        if "rgba" in files:
            write_image(files["rgba"], image, alpha=args["background"] is None)
        if "depth" in files:
            if ss != 1:      # the supersampled frame is gone: the depth of the same view at the output size
                renderer.draw(scene, time=args["time"])
            write_bytes_atomic(files["depth"], _npy_bytes(renderer.read_depth(scene).astype(np.float32)))
        if "mask" in files:
            alpha = image[..., 3]
            if args["background"] is not None:   # opaque: the coverage of the same view over nothing
                scene.bg_color = (0.0, 0.0, 0.0, 0.0)
                alpha = renderer.render_rgba(scene, time=args["time"], supersample=ss)[..., 3]
                scene.bg_color = bg
            coverage = np.rint(np.clip(np.nan_to_num(alpha), 0.0, 1.0) * 255.0).astype(np.uint8)
            write_bytes_atomic(files["mask"], _png_gray_bytes(coverage))
        if "camera" in files:
            text = json.dumps(camera_record(scene, width, height), indent=1) + "\n"
            write_bytes_atomic(files["camera"], text.encode())
    return images


def render_job(job: dict) -> dict:
    """Render ``job`` (a :class:`furscene.app.batch_manifest.Job` as a dict) and write its files.

    Returns ``{"key", "hash", "line", "ok", "error", "images", "cold", "render_ms", "ms", "cpu_ms"}``:
    ``render_ms`` the renderer's own time for the views (``render_rgba``), ``ms`` the whole job (mesh,
    scene, views, files), ``cpu_ms`` the CPU time the process spent on it (all its threads: with a
    software GL, the render's too), ``cold`` whether it started this thread's renderer.
    """
    t0, c0 = time.perf_counter(), time.process_time()
    timings = {"render_ms": 0.0}
    # cold: this job starts the thread's renderer (GL context, shaders): its ms are start-up, not per item
    cold = job["args"]["msaa"] not in _cache().renderers
    out = {"key": job["key"], "hash": job["hash"], "line": job["line"], "ok": False, "error": None,
           "images": 0, "cold": cold}
    try:
        out["images"] = _render(job, timings)
        out["ok"] = True
    except Exception as exc:  # noqa: BLE001  (a bad item is recorded, the batch goes on)
        out["error"] = _one_line(exc)
    out["render_ms"] = timings["render_ms"]
    out["ms"] = (time.perf_counter() - t0) * 1e3
    out["cpu_ms"] = (time.process_time() - c0) * 1e3    # every thread of this process (llvmpipe's too)
    return out

