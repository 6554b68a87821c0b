"""How frame cost grows with triangles, parts and objects: the ratios of docs/scale.md.

    python3 docs/measure_scale.py [--repeats N] [--json OUT]

Each pair (A against B) is rendered by one renderer at one size, interleaved (A B A B ...), and
the medians compared, so load from other work on the machine shifts both alike; the load average
is printed beside the figures. For every pair it prints the whole frame (draw and read-back), and
for the mesh-size pairs two floors that say where the time goes on a software GL:

* ``skin``: the same mesh with one layer (the skin alone, no fur): what the GL's own vertex and
  raster work for the mesh costs, which no renderer above the GL can remove;
* ``vertex-only``: the same frame with the rasteriser off around the fur's draw calls
  (``GL_RASTERIZER_DISCARD``): the vertex stage alone (shading, clipping of every shell's
  triangles), what a software GL spends on the calling thread per triangle and layer;
* ``no-geometry``: the same frame with the fur's draw calls replaced by no-ops: the Python and
  driver state work the renderer does, which must not grow with triangles.
"""
from __future__ import annotations

import argparse
import contextlib
import json
import os
import statistics
import sys
import tempfile
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import pyrender  # noqa: E402
import trimesh  # noqa: E402

from furscene import OffscreenRenderer  # noqa: E402
from furscene.fur.params import FurParams  # noqa: E402
from furscene.geometry.loading import load_mesh  # noqa: E402
from furscene.render import passes  # noqa: E402
from furscene.render.scene import add_fur, default_light_pose, default_scene, frame_camera  # noqa: E402

BUNNY = "/work/shared/meshes/stanford-bunny.obj"


def icosphere(subdivisions: int):
    return load_mesh(trimesh.creation.icosphere(subdivisions=subdivisions))


def grid_scene(n: int, params: FurParams, on_screen: bool, width: int, height: int):
    """``n`` furry icospheres (1,280 faces each) in a 10-wide grid the camera frames, or behind it."""
    mesh = icosphere(3)
    scene = pyrender.Scene(bg_color=(0.0, 0.0, 0.0, 0.0), ambient_light=(0.0, 0.0, 0.0))
    for i in range(n):
        pose = np.eye(4)
        pose[:3, 3] = [(i % 10 - 4.5) * 2.5, (i // 10 - 2.0) * 2.5, 0.0] if on_screen else [0.0, 0.0, 60.0 + 3 * i]
        add_fur(scene, mesh, params, pose=pose, name=f"ball{i}")
    camera, pose = frame_camera(np.zeros(3), 13.0, width, height, direction=(0.0, 0.0, 1.0))
    scene.add(camera, pose=pose, name="camera")
    scene.add(pyrender.DirectionalLight(color=np.ones(3), intensity=3.0), pose=default_light_pose(), name="light")
    return scene


def single_scene(params: FurParams, width: int, height: int):
    """One furry icosphere framed like the grid's whole (what 'one node' renders at the same size)."""
    scene = grid_scene(0, params, True, width, height)
    add_fur(scene, icosphere(3), params, name="ball")
    return scene


def parts_files(directory: str):
    """A glTF of 100 parts (100 nodes, one icosphere each) and the same geometry merged into one mesh."""
    parts = []
    for i in range(100):
        m = trimesh.creation.icosphere(subdivisions=3, radius=0.45)
        m.apply_translation([(i % 10 - 4.5), (i // 10 - 4.5), 0.3 * np.sin(i)])
        parts.append(m)
    split = os.path.join(directory, "parts100.glb")
    merged = os.path.join(directory, "merged.glb")
    trimesh.Scene({f"part{i}": m for i, m in enumerate(parts)}).export(split)
    trimesh.Scene({"all": trimesh.util.concatenate(parts)}).export(merged)
    return split, merged


@contextlib.contextmanager
def no_geometry():
    """The fur's draw calls as no-ops: what is left of a frame is the renderer's own work."""
    saved = {n: getattr(passes.GL, n) for n in ("glDrawElementsInstanced", "glDrawElements", "glDrawArrays")}
    try:
        for n in saved:
            setattr(passes.GL, n, lambda *a, **k: None)
        yield
    finally:
        for n, f in saved.items():
            setattr(passes.GL, n, f)


@contextlib.contextmanager
def vertex_only():
    """The fur's draw calls with the rasteriser off: what is left is the vertex stage."""
    saved = {n: getattr(passes.GL, n) for n in ("glDrawElementsInstanced", "glDrawElements")}
    GL = passes.GL

    def discarding(draw):
        def call(*args):
            GL.glEnable(GL.GL_RASTERIZER_DISCARD)
            try:
                return draw(*args)
            finally:
                GL.glDisable(GL.GL_RASTERIZER_DISCARD)
        return call

    try:
        for n, f in saved.items():
            setattr(passes.GL, n, discarding(f))
        yield
    finally:
        for n, f in saved.items():
            setattr(passes.GL, n, f)


@contextlib.contextmanager
def repeated_draws(copies: int, mode: dict):
    """Every fur draw call given ``copies`` times over: as ``copies`` calls, or (``mode['instanced']``)
    as one call of ``copies`` times its instances (the same triangles and pixels)."""
    real = passes.GL.glDrawElementsInstanced

    def draw(kind, count, index, offset, instances):
        if mode["instanced"]:
            real(kind, count, index, offset, instances * copies)
        else:
            for _ in range(copies):
                real(kind, count, index, offset, instances)

    passes.GL.glDrawElementsInstanced = draw
    try:
        yield
    finally:
        passes.GL.glDrawElementsInstanced = real


def frame_ms(renderer, scene, cpu=None) -> float:
    """Wall ms of one frame (draw and read back: the read waits for the GL); with a list ``cpu``, the
    process's CPU ms (all its threads: Python and llvmpipe's) appended to it."""
    c0, t0 = time.process_time(), time.perf_counter()
    renderer.render_rgba(scene)
    t1 = time.perf_counter()
    if cpu is not None:
        cpu.append((time.process_time() - c0) * 1e3)
    return (t1 - t0) * 1e3


def pair(renderer, a, b, repeats: int, context=contextlib.nullcontext, seconds: float = 3.0):
    """Median ms of scenes ``a`` and ``b``, interleaved after one warm-up frame each: ``repeats``
    pairs, more while they took under ``seconds`` (up to 300: cheap frames get enough samples for
    a median that load from other work cannot move much)."""
    with context():
        frame_ms(renderer, a), frame_ms(renderer, b)
        ta, tb, ca, cb = [], [], [], []
        t0 = time.perf_counter()
        while len(ta) < repeats or (time.perf_counter() - t0 < seconds and len(ta) < 300):
            ta.append(frame_ms(renderer, a, ca))
            tb.append(frame_ms(renderer, b, cb))
    ma, mb = statistics.median(ta), statistics.median(tb)
    # CPU time: what the frame asked of the machine, less moved by other work's load than wall time
    cpu_a, cpu_b = statistics.mean(ca), statistics.mean(cb)
    return {"a_ms": round(ma, 2), "b_ms": round(mb, 2), "ratio": round(mb / ma, 3), "pairs": len(ta),
            "cpu_a_ms": round(cpu_a, 3), "cpu_b_ms": round(cpu_b, 3), "cpu_ratio": round(cpu_b / cpu_a, 3)}


def batch_pairs(renderer, one, many, repeats: int, seconds: float = 3.0):
    """``pair``'s figures for one -> many with ``batch_objects`` on and off, interleaved as one, many
    batched, one, many a call each (each frame of one after a frame of many, as in ``pair``) so both
    ratios see the same load."""
    ms = {"one": [], "on": [], "off": []}
    cpu = {k: [] for k in ms}

    def frame(which, scene):
        renderer.batch_objects = which != "off"
        ms[which].append(frame_ms(renderer, scene, cpu[which]))

    try:
        for which, scene in (("one", one), ("on", many), ("off", many)):
            renderer.batch_objects = which != "off"
            frame_ms(renderer, scene)                      # warm-up
        t0 = time.perf_counter()
        while len(ms["on"]) < repeats or (time.perf_counter() - t0 < seconds and len(ms["on"]) < 300):
            frame("one", one), frame("on", many), frame("one", one), frame("off", many)
    finally:
        renderer.batch_objects = True
    a, ca = statistics.median(ms["one"]), statistics.mean(cpu["one"])
    out = []
    for which in ("on", "off"):
        b, cb = statistics.median(ms[which]), statistics.mean(cpu[which])
        out.append({"a_ms": round(a, 2), "b_ms": round(b, 2), "ratio": round(b / a, 3), "pairs": len(ms[which]),
                    "cpu_a_ms": round(ca, 3), "cpu_b_ms": round(cb, 3), "cpu_ratio": round(cb / ca, 3)})
    return out


def load() -> str:
    return "load average %.2f %.2f %.2f" % os.getloadavg()


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--json", default=None, help="also write the figures here")
    ap.add_argument("--only", nargs="+", choices=("mesh", "bunny", "parts", "nodes", "offscreen", "drawcost"), default=None,
                    help="only these groups of pairs (default: all)")
    args = ap.parse_args(argv)
    rows = []

    def want(group: str) -> bool:
        return args.only is None or group in args.only

    def report(name, target, result, **extra):
        result = {"pair": name, "target": target, **result, **extra, "load": load()}
        rows.append(result)
        print(f"{name:62s} A {result['a_ms']:9.2f} ms  B {result['b_ms']:9.2f} ms  B/A {result['ratio']:7.3f}"
              f"  CPU B/A {result['cpu_ratio']:7.3f}  (target {target}, {result['pairs']} pairs)  [{result['load']}]",
              flush=True)

    print(load())
    W, H = 320, 240
    with OffscreenRenderer(W, H) as r:
        small, big = icosphere(4), icosphere(7)
        for label, params in (("fur", FurParams()), ("skin", FurParams(layers=1))) if want("mesh") else ():
            sa, _ = default_scene(small, params, W, H)
            sb, _ = default_scene(big, params, W, H)
            report(f"ico 5,120 -> 327,680 faces, 320x240, {label}", "<= 1.5" if label == "fur" else "floor",
                   pair(r, sa, sb, args.repeats))
        if want("mesh"):
            sa, _ = default_scene(small, FurParams(), W, H)
            sb, _ = default_scene(big, FurParams(), W, H)
            report("ico 5,120 -> 327,680 faces, 320x240, vertex-only", "floor",
                   pair(r, sa, sb, args.repeats, vertex_only))
            report("ico 5,120 -> 327,680 faces, 320x240, no-geometry", "<= 1.5",
                   pair(r, sa, sb, args.repeats, no_geometry))
        sphere, bunny = load_mesh("sphere"), load_mesh(BUNNY)
        for label, params in (("fur", FurParams()), ("skin", FurParams(layers=1))) if want("bunny") else ():
            sa, _ = default_scene(sphere, params, W, H)
            sb, _ = default_scene(bunny, params, W, H)
            report(f"sphere {sphere.n_faces:,} -> bunny {bunny.n_faces:,} faces, {label}",
                   "<= 1.5" if label == "fur" else "floor", pair(r, sa, sb, args.repeats))
        if want("bunny"):
            sa, _ = default_scene(sphere, FurParams(), W, H)
            sb, _ = default_scene(bunny, FurParams(), W, H)
            report("sphere -> bunny, no-geometry", "<= 1.5", pair(r, sa, sb, args.repeats, no_geometry))
        if want("parts"):
            with tempfile.TemporaryDirectory() as tmp:
                split, merged = parts_files(tmp)
                t0 = time.perf_counter()
                m_merged = load_mesh(merged)
                t1 = time.perf_counter()
                m_split = load_mesh(split)
                t2 = time.perf_counter()
            sa, _ = default_scene(m_merged, FurParams(), W, H)
            sb, _ = default_scene(m_split, FurParams(), W, H)
            report(f"merged -> 100-part glTF ({m_split.n_faces:,} faces)", "<= 1.5", pair(r, sa, sb, args.repeats),
                   load_ms={"merged": round((t1 - t0) * 1e3, 1), "parts": round((t2 - t1) * 1e3, 1)})
    W, H = 160, 120
    with OffscreenRenderer(W, H) as r:
        for label, params in ((("lod_error=0.02, volume", FurParams(opacity="volume", lod_error=0.02)),
                               ("every layer (no LOD)", FurParams())) if want("nodes") else ()):
            report(f"1 -> 50 furry nodes on screen, 160x120, {label}", "<= 10",
                   pair(r, single_scene(params, W, H), grid_scene(50, params, True, W, H), args.repeats))
        params = FurParams(opacity="volume", lod_error=0.02)
        if want("nodes"):
            report("1 -> 50 furry nodes on screen, 160x120, no-geometry", "(Python)",
                   pair(r, single_scene(params, W, H), grid_scene(50, params, True, W, H), args.repeats, no_geometry))
            batched, each = batch_pairs(r, single_scene(params, W, H), grid_scene(50, params, True, W, H), args.repeats)
            report("1 -> 50 on screen, LOD, interleaved: one call a run", "<= 10", batched)
            report("1 -> 50 on screen, LOD, interleaved: a call each", "<= 10", each)
        if want("drawcost"):
            # one object's skin and shells drawn 50 times over at one place: 50 calls each, or one call
            # of 50 times the instances. The difference is what a call costs beyond its triangles and
            # pixels: the most one instanced draw across 50 objects could save of the GL's part
            one, mode, t_one, t_many = single_scene(params, W, H), {"instanced": True}, [], []
            with repeated_draws(50, mode):
                for k in range(2 * args.repeats + 2):          # interleaved, after a warm-up frame each
                    mode["instanced"] = k % 2 == 0
                    t = frame_ms(r, one)
                    if k >= 2:
                        (t_one if mode["instanced"] else t_many).append(t)
            a, b = statistics.median(t_one), statistics.median(t_many)
            report("one object's draws x50: 1 instanced call -> 50 calls", "(per call)",
                   {"a_ms": round(a, 2), "b_ms": round(b, 2), "ratio": round(b / a, 3), "pairs": len(t_one),
                    "cpu_a_ms": 0.0, "cpu_b_ms": 0.0, "cpu_ratio": float("nan")},
                   per_call_ms=round((b - a) / 98, 4))     # 2 draws (skin, shells) x 49 calls more
        if want("offscreen"):
            report("empty -> 50 furry nodes off screen, 160x120", "<= 1.1",
                   pair(r, grid_scene(0, FurParams(), True, W, H), grid_scene(50, FurParams(), False, W, H),
                        args.repeats, seconds=6.0))
    print(load())
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
