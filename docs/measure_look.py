"""The default look against its converged reference: rims, a grazing and a head-on close-up, the lattice.

    PYTHONPATH=<checkout> python3 docs/measure_look.py [--views band,grazing,headon] [--out look.json]

Run it once per checkout (main's and a branch's) in the same session and compare the ratios: every
number is the checkout's *default* look (no option given, wind off so frames are comparable) against
the 256-layer, 4 x 4 supersampled converged reference of that same look
(:func:`furscene.eval.reference.converged_reference`), composited over black.

- ``band``: silhouette-band FLIP (pixels within 3 px of the reference's outline), 320 x 240, on the
  sphere and the Stanford bunny (``/work/shared/meshes/stanford-bunny.obj``, skipped if missing);
- ``grazing``: a furry box's top face seen at 15 degrees above it, close, 640 x 480, FLIP of the frame;
- ``headon``: the sphere seen head-on from close (the centre fills the frame), 640 x 480, FLIP, and the
  lattice's axis-aligned spectral peak: the luminance spectrum's energy on the kx = 0 and ky = 0 lines
  (DC and the lowest 4 frequencies left out) over the mean energy of the lines beside them (1 + -
  noise: no peak; square cell edges of a lattice show as > 1.5).

One JSON line per measurement.
"""
import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

import furscene
from furscene.eval.evaluate import errors, silhouette_band
from furscene.eval.reference import converged_reference
from furscene.render.offscreen import OffscreenRenderer
from furscene.render.scene import default_scene, look_at

SHARED = Path("/work/shared/meshes")


def _box():
    import trimesh

    return furscene.load_mesh(trimesh.creation.box(extents=(2.0, 0.6, 2.0)))


def _near(scene):
    """The framing camera's near plane moved in for a close-up (it was set for the whole object)."""
    cam = scene.main_camera_node.camera
    cam.znear, cam.zfar = 0.02, 20.0


def _render_pair(scene, w, h):
    """The default frame and its converged reference, both (H, W, 4)."""
    with OffscreenRenderer(w, h, msaa=0, color_format="rgba32f") as ref_r:
        ref = converged_reference(ref_r, scene)
    with OffscreenRenderer(w, h, msaa=0, color_format="rgba16f") as r:
        r.render_rgba(scene)                    # warm up (programs compiled)
        img = r.render_rgba(scene)
    return ref, img


def axis_peak(img):
    """Energy on the spectrum's axes (kx = 0 and ky = 0, |k| > 4) over that of the lines beside them."""
    lum = img[..., :3].mean(-1).astype(np.float64)
    lum = lum - lum.mean()
    win = np.outer(np.hanning(lum.shape[0]), np.hanning(lum.shape[1]))
    P = np.abs(np.fft.fftshift(np.fft.fft2(lum * win))) ** 2
    cy, cx = P.shape[0] // 2, P.shape[1] // 2
    ys = np.r_[0:cy - 4, cy + 5:P.shape[0]]
    xs = np.r_[0:cx - 4, cx + 5:P.shape[1]]
    on = P[ys, cx].sum() + P[cy, xs].sum()
    beside = 0.25 * (P[ys, cx - 2].sum() + P[ys, cx + 2].sum() + P[cy - 2, xs].sum() + P[cy + 2, xs].sum())
    return float(on / max(beside, 1e-30))


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--views", default="band,grazing,headon")
    ap.add_argument("--out", default=None)
    ap.add_argument("--save", default=None, metavar="DIR",
                    help="also write each view's frame and reference as VIEW_MESH_{img,ref}.npy there")
    args = ap.parse_args(argv)
    views = args.views.split(",")
    rows = []

    def keep(tag, ref, img):
        if args.save:
            Path(args.save).mkdir(parents=True, exist_ok=True)
            np.save(Path(args.save) / f"{tag}_ref.npy", ref)
            np.save(Path(args.save) / f"{tag}_img.npy", img)

    def emit(row):
        row["package"] = str(Path(furscene.__file__).resolve().parents[1])
        rows.append(row)
        print(json.dumps(row), flush=True)

    params = furscene.FurParams(wind=False)
    if "band" in views:
        w, h = 320, 240
        for name in ("sphere", "bunny"):
            src = SHARED / "stanford-bunny.obj" if name == "bunny" else name
            if name == "bunny" and not src.exists():
                continue
            t0 = time.time()
            scene, _ = default_scene(furscene.load_mesh(src), params, w, h)
            ref, img = _render_pair(scene, w, h)
            keep(f"band_{name}", ref, img)
            e = errors(ref, img, silhouette_band(ref[..., 3], width=3))
            emit({"view": "band", "mesh": name, "size": f"{w}x{h}", "flip_band": round(e["flip_band"], 4),
                  "flip": round(e["flip"], 4), "seconds": round(time.time() - t0, 1)})
    if "grazing" in views:
        w, h = 640, 480
        t0 = time.time()
        mesh = _box()
        scene, _ = default_scene(mesh, params, w, h)
        top = np.array([0.0, 0.3, 0.0])
        a = math.radians(15.0)
        eye = top + 0.9 * np.array([0.0, math.sin(a), math.cos(a)])
        scene.set_pose(scene.main_camera_node, look_at(eye, top + np.array([0.0, 0.0, -0.4])))
        _near(scene)
        ref, img = _render_pair(scene, w, h)
        keep("grazing_box", ref, img)
        e = errors(ref, img)
        emit({"view": "grazing", "mesh": "box top, 15 deg", "size": f"{w}x{h}", "flip": round(e["flip"], 4),
              "seconds": round(time.time() - t0, 1)})
    if "headon" in views:
        w, h = 640, 480
        t0 = time.time()
        mesh = furscene.load_mesh("sphere")
        scene, _ = default_scene(mesh, params, w, h)
        scene.set_pose(scene.main_camera_node, look_at((0.0, 0.0, 1.6), (0.0, 0.0, 0.0)))
        _near(scene)
        ref, img = _render_pair(scene, w, h)
        keep("headon_sphere", ref, img)
        e = errors(ref, img)
        crop = img[h // 2 - 96:h // 2 + 96, w // 2 - 96:w // 2 + 96]
        emit({"view": "headon", "mesh": "sphere, close", "size": f"{w}x{h}", "flip": round(e["flip"], 4),
              "axis_peak": round(axis_peak(crop), 3), "axis_peak_reference": round(axis_peak(
                  ref[h // 2 - 96:h // 2 + 96, w // 2 - 96:w // 2 + 96]), 3),
              "seconds": round(time.time() - t0, 1)})
    if args.out:
        Path(args.out).write_text(json.dumps(rows, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
