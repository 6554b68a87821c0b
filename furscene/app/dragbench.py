"""Measure the viewer while a real pointer drags: ``xvfb-run -a python -m furscene.app.dragbench``.

Opens ``furscene view`` (a real window on the display), drives it with
``xdotool`` (X pointer events, as a mouse makes them: button down, moves,
button up), and reads the viewer's ``--frame-log``: the interval between
frames while dragging (median, 90th percentile), the work of a moving frame
(render to blit, the viewer's own clock: CPU and GPU, llvmpipe being both) and
the time from the last pointer move to the end of the first full-quality frame
after it. The adaptive runs also save some frames drawn mid-drag with their
view (``--capture-moving``); afterwards a headless viewer draws the
full-quality frame of each of those views (same camera, object pose and scene
time) and the FLIP between the two is reported: over the whole window
(``flip``) and over the object's pixels (``flip_object``), beside the same two for
the full frame itself at 1/4 resolution stretched back (``copy4_flip``,
``copy4_flip_object``: what resolution alone costs at those views, no render).
Prints one JSON line per run and a summary with the medians over the runs.
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import List, Optional, Sequence

__all__ = ["main", "summarise"]


def _xdo(*args: str) -> str:
    return subprocess.run(["xdotool", *args], check=True, capture_output=True, text=True).stdout.strip()


def _rows(log: Path) -> List[list]:
    rows = []
    for line in log.read_text().splitlines():
        if line.startswith("#") or not line.strip():
            continue
        t, work, interval, kind, w, h, quality = line.split("\t")
        rows.append([float(t), float(work), float(interval) if interval else None, kind,
                     int(w), int(h), quality])
    return rows


def _percentile(xs: Sequence[float], q: float) -> float:
    xs = sorted(xs)
    k = (len(xs) - 1) * q
    lo, hi = int(k), min(int(k) + 1, len(xs) - 1)
    return xs[lo] + (xs[hi] - xs[lo]) * (k - lo)


def summarise(rows: List[list], t_down: float, t_up: float, warm_s: float = 0.3) -> dict:
    """Frame intervals while dragging (after ``warm_s``) and the convergence after ``t_up``: the
    end of the first full-quality frame begun after it."""
    starts = [r for r in rows if t_down + warm_s <= r[0] <= t_up]
    intervals = [(b[0] - a[0]) * 1e3 for a, b in zip(starts, starts[1:])]
    after = [r for r in rows if r[0] + r[1] / 1e3 > t_up]
    converged = next((r for r in after if r[3] == "full" and r[0] >= t_up), None)
    qualities = sorted({f"{r[3]}: {r[6]}" for r in starts})
    return {
        "frames_dragging": len(starts),
        "interval_ms_median": round(statistics.median(intervals), 1) if intervals else None,
        "interval_ms_p90": round(_percentile(intervals, 0.9), 1) if intervals else None,
        "fps_median": round(1e3 / statistics.median(intervals), 1) if intervals else None,
        "work_ms_median": round(statistics.median(r[1] for r in starts), 1) if starts else None,
        "converge_s": None if converged is None else round(converged[0] + converged[1] / 1e3 - t_up, 3),
        "full_frame_ms": None if converged is None else round(converged[1], 1),
        "qualities_dragging": qualities,
    }


def _one_run(args, adaptive: bool, out: Path, k: int) -> dict:
    log = out / f"frames_{'on' if adaptive else 'off'}_{k}.log"
    shots = out / f"moving_{k}"
    cmd = [sys.executable, "-m", "furscene", "view", args.mesh, "--size", args.size, "--frame-log", str(log),
           "--quit-after", "120", *([] if adaptive else ["--no-adaptive"]),
           *(["--capture-moving", str(shots)] if adaptive and not args.no_flip else []), *args.extra]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        wid = _xdo("search", "--sync", "--onlyvisible", "--name", "furscene view")
        wid = wid.split()[0]
        while len(_rows(log) if log.exists() else []) < 3:   # warm: the programs built, a few frames shown
            if proc.poll() is not None:
                raise RuntimeError(f"viewer exited: {proc.stderr.read()[-2000:]}")
            time.sleep(0.1)
        geo = dict(line.split("=") for line in _xdo("getwindowgeometry", "--shell", wid).splitlines())
        x0, y0 = int(geo["X"]) + int(geo["WIDTH"]) // 3, int(geo["Y"]) + int(geo["HEIGHT"]) // 2
        _xdo("mousemove", str(x0), str(y0))
        time.sleep(0.5)
        t_down = time.perf_counter()          # CLOCK_MONOTONIC: the viewer's log uses the same clock
        moves: List[str] = []
        for _ in range(args.moves):           # a steady horizontal drag, one event per period
            moves += ["mousemove_relative", "--", str(args.step), "0", "sleep", f"{args.period:g}"]
        _xdo("mousedown", "1", *moves)
        t_up = time.perf_counter()            # the last move was sent (and one period slept)
        _xdo("mouseup", "1")
        time.sleep(args.after)
        _xdo("key", "--window", wid, "q")
        proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    result = summarise(_rows(log), t_down, t_up - args.period)
    result.update(adaptive=adaptive, run=k, load=os.getloadavg()[0], log=str(log))
    if adaptive and not args.no_flip:
        result.update(_flip(args, sorted(shots.glob("moving_*.npz"))))
    return result


def _flip(args, shots: List[Path]) -> dict:
    """The FLIP of the saved moving frames against the full-quality frames of their views
    (drawn by a headless viewer in a process of its own: this one never binds a GL)."""
    if not shots:
        return {"flip": None, "flip_object": None, "copy4_flip": None, "copy4_flip_object": None, "shots": 0,
                "shot_qualities": [], "shot_flips": []}
    proc = subprocess.run([sys.executable, "-m", "furscene.app.dragbench", "--mesh", args.mesh, "--size", args.size,
                           "--full-quality-of", *map(str, shots), "--", *args.extra],
                          capture_output=True, text=True, timeout=1800)
    if proc.returncode != 0:
        raise RuntimeError(f"full-quality frames failed: {proc.stderr[-2000:]}")
    rows = [json.loads(line) for line in proc.stdout.splitlines() if line.startswith("{")]
    return {"flip": round(statistics.median(r["flip"] for r in rows), 4),
            "flip_object": round(statistics.median(r["flip_object"] for r in rows), 4),
            "copy4_flip": round(statistics.median(r["copy4_flip"] for r in rows), 4),
            "copy4_flip_object": round(statistics.median(r["copy4_flip_object"] for r in rows), 4),
            "shots": len(rows), "shot_qualities": sorted({r["quality"] for r in rows}),
            "shot_flips": [[r["flip"], r["flip_object"]] for r in rows]}


def full_quality_errors(mesh: str, size: str, extra: Sequence[str], shots: Sequence[str]) -> int:
    """``--full-quality-of``: for each saved moving frame, draw the full-quality frame of its view
    in a headless viewer and print one JSON line with their FLIP (whole window, object only)."""
    import numpy as np
    from PIL import Image

    from .cli import build_parser
    from .dragshots import full_quality, load_shot, low_res_copy, moving_error
    from .options import params_from_args
    from .viewer import Viewer, prepare_platform

    prepare_platform(headless=True)
    view_args = build_parser().parse_args(["view", mesh, "--size", size, "--headless", *extra])
    viewer = Viewer(mesh, params_from_args(view_args), *view_args.size, headless=True)
    try:
        for path in shots:
            shot = load_shot(path)
            full = full_quality(viewer, shot)
            if full.shape != shot["image"].shape:
                raise RuntimeError(f"{path}: the shot is {shot['image'].shape}, the full frame {full.shape}")
            Image.fromarray(full).save(Path(path).with_suffix(".full.png"))
            Image.fromarray(shot["image"]).save(Path(path).with_suffix(".png"))
            full = full.astype(np.float32) / 255.0
            err = moving_error(shot["image"].astype(np.float32) / 255.0, full)
            # the same comparison for the full frame itself at 1/4 resolution: resolution alone
            copy = {f"copy4_{k}": e for k, e in moving_error(low_res_copy(full, 4), full).items() if k != "object_share"}
            print(json.dumps({"shot": str(path), "quality": str(shot["quality"]), **err, **copy}), flush=True)
    finally:
        viewer.close()
    return 0


def main(argv: Optional[Sequence[str]] = None) -> int:
    p = argparse.ArgumentParser(prog="python -m furscene.app.dragbench", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--mesh", default="teapot")
    p.add_argument("--size", default="640x480")
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--moves", type=int, default=120, help="pointer moves in the drag (default 120)")
    p.add_argument("--step", type=int, default=4, help="pixels per move (default 4)")
    p.add_argument("--period", type=float, default=0.016, help="seconds between moves (default 0.016)")
    p.add_argument("--after", type=float, default=2.0, help="seconds to watch after the button is released")
    p.add_argument("--out", default=None, help="where the frame logs go (default a temporary folder)")
    p.add_argument("--only", choices=("adaptive", "no-adaptive"), default=None)
    p.add_argument("--no-flip", action="store_true", help="do not save mid-drag frames nor measure their FLIP")
    p.add_argument("--full-quality-of", nargs="+", default=None, metavar="SHOT", help=argparse.SUPPRESS)
    p.add_argument("extra", nargs="*", help="more 'furscene view' options, after --")
    args = p.parse_args(argv)
    if args.full_quality_of:
        return full_quality_errors(args.mesh, args.size, args.extra, args.full_quality_of)
    if not os.environ.get("DISPLAY"):
        p.error("no DISPLAY: run under X or xvfb-run -a")
    if shutil.which("xdotool") is None:
        p.error("xdotool is not installed (apt-get install xdotool)")
    out = Path(args.out or tempfile.mkdtemp(prefix="furscene-drag-"))
    out.mkdir(parents=True, exist_ok=True)
    modes = [m for m in (False, True) if args.only is None or args.only == ("adaptive" if m else "no-adaptive")]
    results = []
    for k in range(args.repeats):             # interleaved: both modes see the same load
        for adaptive in modes:
            r = _one_run(args, adaptive, out, k)
            print(json.dumps(r), flush=True)
            results.append(r)
    for adaptive in modes:
        rs = [r for r in results if r["adaptive"] == adaptive]
        med = {key: statistics.median(r[key] for r in rs if r.get(key) is not None)
               for key in ("interval_ms_median", "interval_ms_p90", "work_ms_median", "converge_s", "flip",
                           "flip_object", "copy4_flip", "copy4_flip_object", "load")
               if any(r.get(key) is not None for r in rs)}
        print(json.dumps({"summary": "adaptive" if adaptive else "no-adaptive", "runs": len(rs),
                          **{k: round(v, 3) for k, v in med.items()}}), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
