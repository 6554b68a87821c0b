"""Measure ``furscene batch``: its overhead per item, a rerun against the first run, engines' bytes.

    python3 docs/measure_batch.py [--size 320x240] [--n 12] [--layers 32] [--engines]

In one run, on the same items (the sphere and the teapot, alternating, a
seed each):

1. in this process, item by item, the plain way (``default_scene`` +
   ``render_rgba`` + ``write_image``, renderer and meshes kept) against the
   batch worker's own ``render_job`` (the same renderer kept by its cache),
   alternating which goes first, ``--rounds`` times: the median ratio is the
   worker's cost per item against the plain render's; beside it the parent's
   cost per item: the manifest's parse and a job's round trip to a spawn
   worker (timed with a worker that renders nothing);
2. ``furscene batch --workers 1`` on the items (a subprocess, wall clock), then
   the same command again (everything skipped): the rerun against the first;
3. the same items on ``--workers 2``.

With ``--engines`` the items also run with ``--engine ray`` and ``--engine
dask`` (local clusters) and every PNG is compared with the local run's bytes.
Prints one JSON object; ``uptime`` before and after.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def uptime() -> str:
    return subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()


def items(n: int, size: str, layers: int):
    return [{"mesh": "sphere" if k % 2 == 0 else "teapot", "out": f"i{k:04d}.png", "size": size,
             "layers": layers, "seed": k} for k in range(n)]


def interleaved(its, out_dir: Path, rounds: int):
    """Each item rendered the plain way and by the batch worker's own code (render_job), in this process,
    alternating which goes first: ms of the whole item, per path."""
    from dataclasses import asdict

    from furscene.app.batch_manifest import ManifestParser
    from furscene.app.batch_render import release_renderers, render_job
    from furscene.app.cli import build_parser
    from furscene.eval.renderers import make_renderer
    from furscene.fur.params import FurParams
    from furscene.geometry.loading import load_mesh
    from furscene.io.imageio import write_image
    from furscene.render.scene import default_scene

    parser = ManifestParser(build_parser, out_dir / "m.jsonl", out_dir / "job")
    (out_dir / "job").mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    jobs = [asdict(parser.parse(json.dumps(it), k + 1)) for k, it in enumerate(its)]
    parse_ms = (time.perf_counter() - t0) * 1e3 / len(its)
    w, h = (int(v) for v in its[0]["size"].split("x"))
    meshes = {}
    plain, job_ms, job_render = [], [], []
    with make_renderer(w, h) as r:
        def run_plain(it):
            t0 = time.perf_counter()
            mesh = meshes.get(it["mesh"]) or meshes.setdefault(it["mesh"], load_mesh(it["mesh"]))
            scene, _ = default_scene(mesh, FurParams(layers=it["layers"], seed=it["seed"]), w, h)
            write_image(out_dir / it["out"], r.render_rgba(scene))
            return (time.perf_counter() - t0) * 1e3

        run_plain(its[0]), run_plain(its[1])       # warm: context, shaders, meshes
        render_job(jobs[0]), render_job(jobs[1])
        for rnd in range(rounds):
            for it, job in zip(its, jobs):
                if rnd % 2:
                    res = render_job(job)
                    p = run_plain(it)
                else:
                    p = run_plain(it)
                    res = render_job(job)
                assert res["ok"], res["error"]
                plain.append(p)
                job_ms.append(res["ms"])
                job_render.append(res["render_ms"])
    release_renderers()
    med = lambda xs: sorted(xs)[len(xs) // 2]  # noqa: E731
    return {"items": len(plain), "plain_ms_median": round(med(plain), 2), "batch_job_ms_median": round(med(job_ms), 2),
            "batch_job_render_ms_median": round(med(job_render), 2),
            "batch_over_plain_median_of_ratios": round(med([j / p for j, p in zip(job_ms, plain)]), 4),
            "manifest_parse_ms_per_item": round(parse_ms, 3)}


def batch(manifest: Path, out: Path, engine: str = "local", workers: int = 1):
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    t0 = time.perf_counter()
    p = subprocess.run([sys.executable, "-m", "furscene", "batch", str(manifest), "--out", str(out), "--workers",
                        str(workers), "--engine", engine, "--quiet"], env=env, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if p.returncode != 0:
        raise SystemExit(f"batch failed: {p.stderr.strip()}")
    run = json.loads((out / "batch.json").read_text())["run"]
    return wall, run


def _echo(job):
    return {"key": job["key"], "hash": job["hash"], "line": job["line"], "ok": True, "error": None, "images": 1,
            "cold": False, "render_ms": 0.0, "ms": 0.0}


def ipc_round_trip(its, out_dir: Path):
    """ms per job sent to a spawn worker and its result back (a worker that renders nothing), two in flight
    as the batch keeps them."""
    import concurrent.futures as cf
    import multiprocessing
    from dataclasses import asdict

    from furscene.app.batch_manifest import ManifestParser
    from furscene.app.cli import build_parser

    parser = ManifestParser(build_parser, out_dir / "m.jsonl", out_dir / "ipc")
    (out_dir / "ipc").mkdir(parents=True, exist_ok=True)
    jobs = [asdict(parser.parse(json.dumps(it), k + 1)) for k, it in enumerate(its)] * 10
    with cf.ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn")) as pool:
        pool.submit(_echo, jobs[0]).result()
        t0 = time.perf_counter()
        pending = set()
        for job in jobs:
            pending.add(pool.submit(_echo, job))
            if len(pending) >= 2:
                done, pending = cf.wait(pending, return_when=cf.FIRST_COMPLETED)
        cf.wait(pending)
        return (time.perf_counter() - t0) * 1e3 / len(jobs)


def parts(size: str, layers: int):
    """Where a warm item's time goes, per mesh (medians of 6): the scene, ``render_rgba`` (wall and this
    process's CPU time) and the PNG; then the renderer's own pass breakdown (its ``submit`` and ``cpu``
    are the CPU side a GPU would not take away)."""
    from furscene.eval.renderers import make_renderer
    from furscene.fur.params import FurParams
    from furscene.geometry.loading import load_mesh
    from furscene.io.imageio import write_image
    from furscene.render.scene import default_scene

    w, h = (int(v) for v in size.split("x"))
    med = lambda xs: round(sorted(xs)[len(xs) // 2], 2)  # noqa: E731
    out = {}
    with tempfile.TemporaryDirectory() as tmp, make_renderer(w, h) as r:
        for name in ("sphere", "teapot"):
            mesh = load_mesh(name)
            sc, rd, rc, wr, br = [], [], [], [], []
            for k in range(8):
                t0 = time.perf_counter()
                scene, _ = default_scene(mesh, FurParams(layers=layers, seed=k), w, h)
                t1, c1 = time.perf_counter(), time.process_time()
                img = r.render_rgba(scene)
                t2, c2 = time.perf_counter(), time.process_time()
                write_image(Path(tmp) / "p.png", img)
                t3 = time.perf_counter()
                if k >= 2:
                    sc.append((t1 - t0) * 1e3), rd.append((t2 - t1) * 1e3), rc.append((c2 - c1) * 1e3)
                    wr.append((t3 - t2) * 1e3)
            r.pass_timing = "auto"
            for k in range(4):
                r.render_rgba(scene)
                br.append(dict(r.last_breakdown))
            r.pass_timing = None
            keys = [k for k, v in br[-1].items() if isinstance(v, (int, float))]
            out[name] = {"scene_ms": med(sc), "render_rgba_ms": med(rd), "render_rgba_cpu_ms": med(rc),
                         "write_png_ms": med(wr), "breakdown_ms": {k: med([b[k] for b in br[1:]]) for k in keys}}
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--size", default="320x240")
    ap.add_argument("--n", type=int, default=12)
    ap.add_argument("--layers", type=int, default=32)
    ap.add_argument("--engines", action="store_true")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--rerun-only", action="store_true",
                    help="only the first run and three reruns (their median) of the batch, wall clock")
    a = ap.parse_args()
    res = {"size": a.size, "items": 2 * a.n, "layers": a.layers, "uptime_before": uptime()}
    its = items(2 * a.n, a.size, a.layers)
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        if a.rerun_only:
            manifest = tmp / "m.jsonl"
            manifest.write_text("".join(json.dumps(i) + "\n" for i in its))
            t_first, _ = batch(manifest, tmp / "one")
            reruns = [batch(manifest, tmp / "one")[0] for _ in range(3)]
            t_rerun = sorted(reruns)[1]
            res.update({"first_run_wall_s": round(t_first, 3), "rerun_wall_s": [round(t, 3) for t in reruns],
                        "rerun_over_first_run": round(t_rerun / t_first, 4), "uptime_after": uptime()})
            print(json.dumps(res, indent=1))
            return
        same = interleaved(its, tmp / "inproc", a.rounds)
        ipc = ipc_round_trip(its, tmp)
        manifest = tmp / "m.jsonl"
        manifest.write_text("".join(json.dumps(i) + "\n" for i in its))
        t_first, run_first = batch(manifest, tmp / "one")
        t_rerun, run_rerun = batch(manifest, tmp / "one")
        plain = same["plain_ms_median"]
        res.update({
            "same_process": same,
            "ipc_ms_per_item": round(ipc, 3),
            # the worker's own code against the plain render, plus what the parent spends per item
            # (parse, and the round trip to the worker, counted as if it did not overlap the render)
            "overhead_per_item": round(same["batch_over_plain_median_of_ratios"] - 1.0
                                       + (same["manifest_parse_ms_per_item"] + ipc) / plain, 4),
            "first_run": {"wall_s": round(t_first, 3), **{k: run_first[k] for k in (
                "images_per_s", "ms_per_image", "render_ms_per_image", "warm_job_ms_per_image",
                "warm_render_ms_per_image", "warm_cpu_ms_per_image")}},
            "rerun": {"wall_s": round(t_rerun, 3), "skipped": run_rerun["skipped"]},
            "rerun_over_first_run": round(t_rerun / t_first, 4),
        })
        t_two, run_two = batch(manifest, tmp / "two", workers=2)
        res["two_workers"] = {"wall_s": round(t_two, 3), "images_per_s": run_two["images_per_s"],
                              "ms_per_image": run_two["ms_per_image"],
                              "warm_cpu_ms_per_image": run_two["warm_cpu_ms_per_image"]}
        res["parts"] = parts(a.size, a.layers)
        if a.engines:
            ref = {p.relative_to(tmp / "one"): p.read_bytes() for p in (tmp / "one").glob("*.png")}
            for engine in ("ray", "dask"):
                t_e, run_e = batch(manifest, tmp / engine, engine=engine, workers=2)
                same_bytes = sum((tmp / engine / rel).read_bytes() == data for rel, data in ref.items())
                res[engine] = {"wall_s": round(t_e, 3), "images_per_s": run_e["images_per_s"],
                               "warm_cpu_ms_per_image": run_e["warm_cpu_ms_per_image"],
                               "identical_pngs": f"{same_bytes}/{len(ref)}"}
    res["uptime_after"] = uptime()
    print(json.dumps(res, indent=1))


if __name__ == "__main__":
    main()
