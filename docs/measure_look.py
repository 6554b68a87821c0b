"""The default look against its converged reference: rims, a grazing and a head-on close-up, the lattice.

    PYTHONPATH=<checkout> python3 docs/measure_look.py [--views band,grazing,headon] [--out look.json]
        [--layers N] [--save DIR] [--from DIR]

Run it once per checkout (main's and a branch's) in the same session and compare the ratios: every
number is the checkout's *default* look (no option given, wind off so frames are comparable) against
the 256-layer, 4 x 4 supersampled converged reference of that same look
(:func:`furscene.eval.reference.converged_reference`), composited over black.

- ``band``: silhouette-band FLIP (pixels within 3 px of the reference's outline), 320 x 240, on the
  sphere and the Stanford bunny (``/work/shared/meshes/stanford-bunny.obj``, skipped if missing);
- ``grazing``: a furry box's top face seen at 15 degrees above it, close, 640 x 480, FLIP of the frame;
- ``headon``: the sphere seen head-on from close (the centre fills the frame), 640 x 480, FLIP, and the
  lattice's axis-aligned spectral peak over the centre 256 x 256 (``furscene.eval.spectrum.axis_peak``:
  an axis's luminance energy at a spectral radius over the radial average around it, the largest over
  radii and both axes: about 1 to 5 for hairs placed at random; a lattice's pitch stands far above).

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


def _spectrum_measure():
    """The lattice measure of this script's own checkout (pure numpy, so it measures any checkout's frames,
    including one older than the measure): furscene.eval.spectrum.axis_peak."""
    import importlib.util

    path = Path(__file__).resolve().parents[1] / "furscene" / "eval" / "spectrum.py"
    spec = importlib.util.spec_from_file_location("_look_spectrum", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod.axis_peak


axis_peak = _spectrum_measure()
CROP = 128
"""The head-on close-up's spectrum is taken over its centre 2 CROP x 2 CROP pixels (the equator's cells
stay nearly square there)."""


def _rounded(d):
    return {k: round(v, 2) if isinstance(v, float) else v for k, v in d.items()}


def _grazing_scene(params, w, h):
    scene, _ = default_scene(_box(), params, w, h)
    top = np.array([0.0, 0.3, 0.0])
    a = math.radians(15.0)
    eye = top + 0.9 * np.array([0.0, math.sin(a), math.cos(a)])
    scene.set_pose(scene.main_camera_node, look_at(eye, top + np.array([0.0, 0.0, -0.4])))
    _near(scene)
    return scene


def _headon_scene(params, w, h):
    scene, _ = default_scene(furscene.load_mesh("sphere"), params, w, h)
    scene.set_pose(scene.main_camera_node, look_at((0.0, 0.0, 1.6), (0.0, 0.0, 0.0)))
    _near(scene)
    return scene


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--views", default="band,grazing,headon")
    ap.add_argument("--out", default=None)
    ap.add_argument("--save", default=None, metavar="DIR",
                    help="also write each view's frame and reference as VIEW_MESH_{img,ref}.npy there")
    ap.add_argument("--layers", type=int, default=None,
                    help="the frames' layer count, at every view (default: the default's, with its grazing boost); "
                         "the references do not depend on it")
    ap.add_argument("--from", dest="source", default=None, metavar="DIR",
                    help="measure the frames --save wrote there instead of rendering (e.g. a new measure "
                         "on an old checkout's frames)")
    args = ap.parse_args(argv)
    views = args.views.split(",")
    rows = []

    def pair(tag, build, w, h):
        """(reference, frame) of view ``tag``: rendered from ``build()`` (and kept with --save), or read."""
        if args.source:
            d = Path(args.source)
            return np.load(d / f"{tag}_ref.npy"), np.load(d / f"{tag}_img.npy")
        ref, img = _render_pair(build(), w, h)
        if args.save:
            Path(args.save).mkdir(parents=True, exist_ok=True)
            np.save(Path(args.save) / f"{tag}_ref.npy", ref)
            np.save(Path(args.save) / f"{tag}_img.npy", img)
        return ref, img

    def emit(row):
        row["package"] = args.source or str(Path(furscene.__file__).resolve().parents[1])
        rows.append(row)
        print(json.dumps(row), flush=True)

    # --layers N: N layers at any view (no grazing boost), as the command line's --layers
    params = furscene.FurParams(wind=False) if args.layers is None else furscene.FurParams(
        wind=False, layers=args.layers, grazing_boost=1.0)
    if "band" in views:
        w, h = 320, 240
        for name in ("sphere", "bunny"):
            src = SHARED / "stanford-bunny.obj" if name == "bunny" else name
            if name == "bunny" and not src.exists() and not args.source:
                continue
            t0 = time.time()
            ref, img = pair(f"band_{name}", lambda: default_scene(furscene.load_mesh(src), params, w, h)[0], w, h)
            e = errors(ref, img, silhouette_band(ref[..., 3], width=3))
            emit({"view": "band", "mesh": name, "size": f"{w}x{h}", "flip_band": round(e["flip_band"], 4),
                  "flip": round(e["flip"], 4), "seconds": round(time.time() - t0, 1)})
    if "grazing" in views:
        w, h = 640, 480
        t0 = time.time()
        ref, img = pair("grazing_box", lambda: _grazing_scene(params, w, h), w, h)
        e = errors(ref, img)
        emit({"view": "grazing", "mesh": "box top, 15 deg", "size": f"{w}x{h}", "flip": round(e["flip"], 4),
              "seconds": round(time.time() - t0, 1)})
    if "headon" in views:
        w, h = 640, 480
        t0 = time.time()
        ref, img = pair("headon_sphere", lambda: _headon_scene(params, w, h), w, h)
        e = errors(ref, img)

        def centre(a):
            return a[h // 2 - CROP:h // 2 + CROP, w // 2 - CROP:w // 2 + CROP]

        emit({"view": "headon", "mesh": "sphere, close", "size": f"{w}x{h}", "flip": round(e["flip"], 4),
              "axis_peak": _rounded(axis_peak(centre(img))), "axis_peak_reference": _rounded(axis_peak(centre(ref))),
              "seconds": round(time.time() - t0, 1)})
    if args.out:
        Path(args.out).write_text(json.dumps(rows, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
