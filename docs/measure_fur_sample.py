"""Image check of a change to the fur sample: render a set of looks before and after, and FLIP them.

    python3 docs/measure_fur_sample.py render OUT_DIR    # with the furscene of the current directory
    python3 docs/measure_fur_sample.py compare NEW_DIR REF_DIR
    python3 docs/measure_fur_sample.py pair DIR A B      # two looks of one render, e.g. march vs shells

``render`` runs ``python3 -m furscene render ... --size 320x240 -o NAME.npy`` for every look of
:data:`LOOKS` (a render of the other checkout: run it from there, with this script's path); the real
meshes come from ``../shared/meshes`` (or FURSCENE_SHARED_MESHES). ``compare`` prints each look's
FLIP (furscene.eval.metrics.flip_error) and largest channel difference; the .npy (premultiplied linear
RGBA) are composited over black and display-encoded first. docs/fur_sample.md holds the figures.
"""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np

LOOKS = {
    "default": "sphere", "report": "sphere --pattern report", "march": "sphere --draw march",
    "preset": "sphere --preset report", "report_march": "sphere --pattern report --draw march",
    "report_aa": "sphere --pattern report --aa", "report_aa_march": "sphere --pattern report --aa --draw march",
    "report_aa_march_slabs": "sphere --pattern report --aa --draw march --march-slabs 6",
    "solid": "sphere --fur-space solid", "solid_march": "sphere --fur-space solid --draw march",
    "solid_report": "sphere --fur-space solid --pattern report",
    "solid_report_march": "sphere --fur-space solid --pattern report --draw march",
    "solid_report_aa": "sphere --fur-space solid --pattern report --aa",
    "solid_report_aa_march": "sphere --fur-space solid --pattern report --aa --draw march",
    "report_deriv": "sphere --pattern report --tilt-mode derivatives",
    "report_volume": "sphere --pattern report --opacity volume",
    "report_volume_march": "sphere --pattern report --opacity volume --draw march",
    "fins": "sphere --silhouette fins", "report_fins": "sphere --pattern report --silhouette fins --aa",
    "maps": "sphere --length-map RAMP --density-map RAMP2",
    "maps_march": "sphere --length-map RAMP --density-map RAMP2 --draw march",
    "report_maps": "sphere --pattern report --length-map RAMP --density-map RAMP2",
    "report_maps_march": "sphere --pattern report --length-map RAMP --density-map RAMP2 --draw march",
    "undercoat": "sphere --undercoat 2", "undercoat_march": "sphere --undercoat 2 --draw march",
    "gravity": "sphere --gravity 0.5", "gravity_march": "sphere --gravity 0.5 --draw march",
    "report_blinn_strands": "sphere --shading blinn-phong",
    "teapot": "teapot", "teapot_report": "teapot --pattern report", "teapot_march": "teapot --draw march",
    "spot": "MESHES/spot.obj", "spot_march": "MESHES/spot.obj --draw march",
    "spot_report": "MESHES/spot.obj --pattern report --aa",
    "spot_report_march": "MESHES/spot.obj --pattern report --aa --draw march",
    "fox": "MESHES/Fox.glb", "fox_march": "MESHES/Fox.glb --draw march",
    "bunny_report": "MESHES/stanford-bunny.obj --pattern report",
}


def _meshes() -> Path:
    env = os.environ.get("FURSCENE_SHARED_MESHES")
    return Path(env) if env else Path(__file__).resolve().parents[2] / "shared" / "meshes"


def _ramps(out: Path):
    from PIL import Image

    y, x = np.mgrid[0:64, 0:128]
    a, b = out / "ramp.png", out / "ramp2.png"
    Image.fromarray(((0.3 + 0.7 * x / 127.0) * 255).astype(np.uint8)).save(a)
    Image.fromarray(((0.2 + 0.8 * y / 63.0) * 255).astype(np.uint8)).save(b)
    return a, b


def render(out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    ramp, ramp2 = _ramps(out)
    env = {**os.environ, "PYTHONPATH": os.getcwd()}
    for name, args in LOOKS.items():
        args = args.replace("RAMP2", str(ramp2)).replace("RAMP", str(ramp)).replace("MESHES", str(_meshes()))
        cmd = [sys.executable, "-m", "furscene", "render", *args.split(), "--size", "320x240", "--quiet",
               "--force", "-o", str(out / f"{name}.npy")]
        r = subprocess.run(cmd, env=env, capture_output=True, text=True)
        print(name, "ok" if r.returncode == 0 else "FAILED: " + r.stderr.strip().splitlines()[-1], flush=True)


def _display(path: Path) -> np.ndarray:
    return np.clip(np.load(path)[..., :3], 0.0, 1.0) ** (1.0 / 2.2)


def compare(new: Path, ref: Path) -> None:
    from furscene.eval.metrics import flip_error

    for name in LOOKS:
        a, b = new / f"{name}.npy", ref / f"{name}.npy"
        if not (a.exists() and b.exists()):
            print(f"{name:24s} missing")
            continue
        d = np.abs(np.load(a).astype(float) - np.load(b).astype(float))
        print(f"{name:24s} FLIP {flip_error(_display(b), _display(a))[0]:.6f}  max|d| {d.max():.2e}")


def pair(d: Path, a: str, b: str) -> None:
    from furscene.eval.metrics import flip_error, rmse

    A, B = _display(d / f"{a}.npy"), _display(d / f"{b}.npy")
    print(f"{a} vs {b}: FLIP {flip_error(B, A)[0]:.5f}  RMSE {rmse(B, A):.5f}")


if __name__ == "__main__":
    what, *rest = sys.argv[1:] or ["help"]
    if what == "render" and len(rest) == 1:
        render(Path(rest[0]))
    elif what == "compare" and len(rest) == 2:
        compare(Path(rest[0]), Path(rest[1]))
    elif what == "pair" and len(rest) == 3:
        pair(Path(rest[0]), rest[1], rest[2])
    else:
        sys.exit(__doc__)
