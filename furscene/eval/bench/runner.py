"""``furscene bench``: frame time against error, measured on the machine it runs on.

:func:`run` renders each configuration of a :class:`~.plans.Plan` once at
scene time 0 (a warm-up frame: programs compile, buffers upload; its image
is the one measured), then times ``frames`` more frames (draw + finish,
wind advancing at 30 frames per second) with
:func:`furscene.eval.evaluate.time_frames`, and measures the image against
its references:

* ``converged/...``: :func:`furscene.eval.reference.converged_reference` of
  the same scene, with the row's own opacity mode; its convergence is shown
  by the error of half its layers and of half its supersampling against it;
* ``groundtruth-volume/...`` and ``groundtruth-report/...``: the sphere
  ray-traced on the CPU (:func:`furscene.eval.groundtruth.render_sphere_reference`),
  the continuous volume (against which opacity-corrected shells converge)
  and the exact composite of the report's N shells.

It writes ``bench.json`` (schema in :func:`run`), ``pareto.png``,
``scaling.png``, ``convergence.png`` and ``quality_curves.json`` (the
calibration :mod:`furscene.eval.quality` reads; copy it to ``assets/``), and
prints a markdown table. Timings are wall-clock on a machine that may be
shared: ``bench.json`` keeps the load average at the start and the end.
The ``naive-pyrender`` timings include pyrender's read-back of the colour
and depth buffers (its ``OffscreenRenderer.render`` always reads back);
furscene's do not (``overhead.readback_ms`` gives its cost at each size).
"""
from __future__ import annotations

import json
import os
import platform
import statistics
import sys
import time as _time
from pathlib import Path
from typing import Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np

from ...fur.params import FurParams
from ..reference import converged_reference, reference_params
from .plans import Config, Plan, load_mesh, plan_curves, plan_full, plan_quick, plan_times, plan_tiny
from .plots import plot_convergence, plot_pareto, plot_scaling
from .summary import fill_fur_space, format_summary, format_table, overhead_fits, scaling_fits, summarize

__all__ = ["run", "finish", "run_bench", "require_extras"]

EXTRAS = ("matplotlib", "flip_evaluator")
"""What ``furscene bench`` imports beyond the install requirements: the ``bench`` extra."""


class _Progress:
    """``\\r[#####.....] 12/40 label`` on a stream: the one given, else stderr when it is a terminal.
    Into a pipe or a log (stderr not a terminal, no stream given) one plain line per stage instead,
    ``furscene bench: 12/40 label (34 s)``, so a long run is never silent and no carriage returns pile up."""

    def __init__(self, total: int, stream=None, width: int = 30):
        self.total, self.done, self.width = max(int(total), 1), 0, width
        self.lines = None
        if stream is None:
            if getattr(sys.stderr, "isatty", lambda: False)():
                stream = sys.stderr
            else:
                self.lines = sys.stderr
        self.stream = stream
        self.t0 = _time.perf_counter()
        self._last = 0
        self._said = None

    def show(self, label: str) -> None:
        elapsed = _time.perf_counter() - self.t0
        if self.lines is not None:
            if label != self._said:      # a stage's start, once
                self._said = label
                self.lines.write(f"furscene bench: {self.done + 1}/{self.total} {label} ({elapsed:.0f} s)\n")
                self.lines.flush()
            return
        if self.stream is None:
            return
        filled = int(self.width * self.done / self.total)
        text = (f"[{'#' * filled}{'.' * (self.width - filled)}] {self.done}/{self.total} {label}"
                f"  {elapsed:.0f}s")
        pad = max(0, self._last - len(text))
        self._last = len(text)
        self.stream.write("\r" + text + " " * pad)
        self.stream.flush()

    def step(self, label: str) -> None:
        self.done += 1
        if self.lines is None:
            self.show(label)

    def close(self) -> None:
        if self.lines is not None:
            self.lines.write(f"furscene bench: {self.done}/{self.total} done "
                             f"({_time.perf_counter() - self.t0:.0f} s)\n")
            self.lines.flush()
        elif self.stream is not None:
            self.stream.write("\n")
            self.stream.flush()


def output_folder(out) -> Path:
    """``out`` made (with its parents) and writable, or one ValueError line that names why not."""
    path = Path(out)
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        # the first part of the path that exists and is not a folder, where that is the reason
        part = next((q for q in [*reversed(path.parents), path] if q.exists() and not q.is_dir()), None)
        why = f"'{part}' is not a folder" if part is not None else (exc.strerror or str(exc)).lower()
        raise ValueError(f"cannot make the output folder '{out}': {why}") from None
    if not os.access(path, os.W_OK | os.X_OK):
        raise ValueError(f"cannot write into the output folder '{out}': permission denied")
    return path


def _median(xs: Sequence[float]) -> float:
    return float(statistics.median(xs))


class _Runner:
    """Renders a plan's rows and references with two offscreen renderers (rows; rgba32f references)."""

    def __init__(self, plan: Plan, progress: _Progress):
        from ..renderers import make_renderer

        self.plan = plan
        self.progress = progress
        self.meshes: Dict[str, object] = {}
        self.refs: Dict[str, dict] = {}          # name -> record (json)
        self.ref_images: Dict[str, np.ndarray] = {}
        self.ref_bands: Dict[str, np.ndarray] = {}
        self.ref_failures: Dict[str, str] = {}
        self.r = make_renderer(64, 48, msaa=0)
        self.ref_r = make_renderer(64, 48, msaa=0, color_format="rgba32f")
        self.renderer_name = self.r.renderer_name

    def close(self) -> None:
        self.r.delete()
        self.ref_r.delete()

    # -- meshes -----------------------------------------------------------
    def mesh(self, key: str):
        m = self.meshes.get(key)
        if m is None:
            m = self.meshes[key] = load_mesh(key)
        return m

    # -- references -------------------------------------------------------
    def reference_params(self, p: FurParams) -> FurParams:
        return reference_params(p, self.plan.reference_layers)

    def reference_names(self, cfg: Config) -> List[Tuple[str, tuple]]:
        """(name, spec) of every reference a row is measured against; the first is its primary."""
        out = []
        size = f"{cfg.width}x{cfg.height}"
        for kind in cfg.references:
            if kind in ("converged", "converged-both"):
                modes = [cfg.params.opacity_mode] if kind == "converged" else ["report", "volume"]
                if kind == "converged-both":
                    modes.sort(key=lambda m: m != cfg.params.opacity_mode)
                for opacity in modes:
                    p = self.reference_params(cfg.params.replace(opacity=opacity))
                    pattern = "" if p.pattern == "report" else f"/{p.pattern}"   # each pattern its own reference
                    out.append((f"converged/{cfg.mesh}/{size}/{opacity}{pattern}", ("converged", cfg.mesh,
                                                                                     cfg.width, cfg.height, p)))
            elif kind == "groundtruth":
                if cfg.mesh != "sphere":
                    raise ValueError(f"the ground truth is for the sphere only, got mesh {cfg.mesh!r}")
                out.append((f"groundtruth-volume/sphere/{size}",
                            ("groundtruth", "volume", cfg.width, cfg.height, cfg.params.replace(layers=30), None)))
                if cfg.params.opacity_mode == "report":
                    n = cfg.params.layers
                    out.append((f"groundtruth-report/sphere/{size}/N{n}",
                                ("groundtruth", "report", cfg.width, cfg.height, cfg.params, n)))
            else:
                raise ValueError(f"unknown reference kind {kind!r}")
        return out

    def convergence_tasks(self, name: str) -> int:
        return 2 if (self.plan.convergence and name.startswith("converged/")) else 0

    def reference(self, name: str, spec: tuple) -> np.ndarray:
        img = self.ref_images.get(name)
        if img is not None:
            return img
        from ..evaluate import silhouette_band
        from ...render.scene import default_scene

        self.progress.show(f"reference {name}")
        t0 = _time.perf_counter()
        if spec[0] == "converged":
            _, mesh_key, w, h, p = spec
            mesh = self.mesh(mesh_key)
            img = self._converged(mesh, p, w, h, self.plan.reference_supersample)
            rec = {"kind": "converged", "mesh": mesh_key, "width": w, "height": h, "layers": p.layers,
                   "supersample": self.plan.reference_supersample, "opacity": p.opacity_mode, "draw": p.draw,
                   "seconds": _time.perf_counter() - t0}
            self.progress.step(f"reference {name}")
            if self.plan.convergence:
                from ..evaluate import errors

                conv = {}
                half = p.replace(layers=max(1, p.layers // 2))
                self.progress.show(f"convergence {name}: {half.layers} layers")
                conv[f"layers{half.layers}_vs_{p.layers}"] = errors(
                    img, self._converged(mesh, half, w, h, self.plan.reference_supersample))
                self.progress.step(f"convergence {name}")
                ss = max(1, self.plan.reference_supersample // 2)
                self.progress.show(f"convergence {name}: supersample {ss}")
                conv[f"ss{ss}_vs_ss{self.plan.reference_supersample}"] = errors(
                    img, self._converged(mesh, p, w, h, ss))
                self.progress.step(f"convergence {name}")
                rec["convergence"] = conv
        else:
            from ..groundtruth import render_sphere_reference

            _, mode, w, h, p, n = spec
            scene, fur = default_scene(self.mesh("sphere"), p, w, h)
            kw = {"layers": n} if mode == "report" else {}
            img = render_sphere_reference(scene, fur, w, h, time=0.0, mode=mode,
                                          samples_per_pixel=self.plan.groundtruth_spp,
                                          steps=self.plan.groundtruth_steps, **kw)
            rec = {"kind": f"groundtruth-{mode}", "mesh": "sphere", "width": w, "height": h,
                   "layers": n, "samples_per_pixel": self.plan.groundtruth_spp,
                   "steps": self.plan.groundtruth_steps, "seconds": _time.perf_counter() - t0}
            self.progress.step(f"reference {name}")
        self.refs[name] = rec
        self.ref_images[name] = img
        self.ref_bands[name] = silhouette_band(img[..., 3])
        return img

    def _converged(self, mesh, p: FurParams, w: int, h: int, ss: int) -> np.ndarray:
        from ...render.scene import default_scene

        scene, _ = default_scene(mesh, p, w, h)
        self.ref_r.resize(w, h)
        return converged_reference(self.ref_r, scene, 0.0, layers=p.layers, supersample=ss)

    # -- rows ---------------------------------------------------------------
    def measure(self, cfg: Config) -> dict:
        from ...fur.hairscale import spacing_follows_scale
        from ...geometry.meshdata import mesh_fur_space
        from ..quality import covered_pixels, geometry_id, projected_radius_px

        mesh = self.mesh(cfg.mesh)

        row = {"group": cfg.group, "method": cfg.method, "mesh": cfg.mesh, "faces": int(mesh.n_faces),
               "geometry_id": geometry_id(mesh), "fur_space": mesh_fur_space(mesh, cfg.params.fur_space),
               "width": cfg.width, "height": cfg.height, "layers": cfg.params.layers, "options": cfg.options,
               "covered_px": covered_pixels(mesh, cfg.width, cfg.height, cfg.params.length),
               "radius_px": projected_radius_px(mesh, cfg.width, cfg.height, cfg.params.length),
               "hair_spacing": "scale" if spacing_follows_scale(cfg.params, mesh) else "uniform",
               "error": None}
        try:
            img, timing = self._naive(cfg, mesh) if cfg.naive else self._furscene(cfg, mesh)
        except Exception as exc:  # one failing configuration must not lose the others
            row["error"] = f"{type(exc).__name__}: {' '.join(str(exc).split())}"
            return row
        row.update(timing)
        row.update(reference=None, flip=None, rmse=None)
        if cfg.references:
            from ..evaluate import errors

            row["errors"] = {}
            for name, spec in self.reference_names(cfg):
                if name in self.ref_failures:
                    row.setdefault("reference_failures", {})[name] = self.ref_failures[name]
                    continue
                try:
                    ref = self.reference(name, spec)
                except Exception as exc:  # a failed reference leaves the row's other measurements
                    self.ref_failures[name] = f"{type(exc).__name__}: {' '.join(str(exc).split())}"
                    row.setdefault("reference_failures", {})[name] = self.ref_failures[name]
                    continue
                row["errors"][name] = errors(ref, img, self.ref_bands[name])
            first = self.reference_names(cfg)[0][0]
            if first in row["errors"]:
                row.update(reference=first, flip=row["errors"][first]["flip"],
                           rmse=row["errors"][first]["rmse"], flip_band=row["errors"][first]["flip_band"])
        return row

    def _times(self, cfg: Config) -> List[float]:
        return [(k + 1) / 30.0 for k in range(cfg.frames)]

    def _furscene(self, cfg: Config, mesh) -> Tuple[np.ndarray, dict]:
        from ...render.scene import default_scene, look_at

        if cfg.group == "scale-objects":
            from .scale import multi_object_scene
            scene, _ = multi_object_scene(mesh, cfg.params, cfg.objects, cfg.width, cfg.height)
        else:
            scene, _ = default_scene(mesh, cfg.params, cfg.width, cfg.height)
        if cfg.look_away:
            cam = scene.main_camera_node
            eye = scene.get_pose(cam)[:3, 3]
            scene.set_pose(cam, look_at(eye, eye + (eye - mesh.center)))
        r = self.r
        r.activate()
        r.resize(cfg.width, cfg.height)
        # the renderer's own blur pass: draw() runs it, read() returns its output
        r.blur, r.blur_radius = cfg.blur, cfg.blur_radius
        try:
            return self._time_furscene(cfg, scene)
        finally:
            r.blur, r.blur_radius = "none", None

    def _time_furscene(self, cfg: Config, scene) -> Tuple[np.ndarray, dict]:
        from ..evaluate import time_frames

        r = self.r
        radius = None if cfg.blur == "none" else r.effective_blur_radius()

        def frame(t: float) -> None:
            r.draw(scene, t)

        frame(0.0)
        r.finish()
        img = r.read()
        ms = time_frames(frame, self._times(cfg), r.finish)
        out = {"ms": [round(x, 3) for x in ms], "ms_median": _median(ms), "ms_min": float(min(ms)),
               "fps": 1e3 / _median(ms), "draw_calls": r.stats.last_frame_draw_calls}
        if radius is not None:
            out["blur_radius"] = radius
        if self.plan.breakdown:
            out["breakdown"] = self._breakdown(cfg, frame)
        if cfg.group == "scale-objects":
            # the calling thread's CPU time in draw() alone (Python, and the driver's work on this
            # thread), not in finish(): per object, and at two N, whether Python work grows with N
            cpu = []
            for t in self._times(cfg):
                c0 = _time.thread_time()
                frame(t)
                cpu.append((_time.thread_time() - c0) * 1e3)
                r.finish()
            out.update(objects=cfg.objects, draw_thread_cpu_ms_median=_median(cpu),
                       draw_thread_cpu_ms_per_object=_median(cpu) / cfg.objects)
        if cfg.group == "overhead":
            out["look_away"] = cfg.look_away
            # the calling thread's CPU time: Python and driver, not llvmpipe's raster threads
            cpu = []
            for t in self._times(cfg):
                c0 = _time.thread_time()
                frame(t)
                r.finish()
                cpu.append((_time.thread_time() - c0) * 1e3)
            sub = time_frames(frame, self._times(cfg), lambda: None)
            r.finish()
            out.update(thread_cpu_ms_median=_median(cpu), submit_ms_median=_median(sub))
        return img, out

    def _breakdown(self, cfg: Config, frame) -> dict:
        """Median ms per pass (render.timing) over the row's frames again, after its timed ones."""
        from ...render.timing import median_breakdown

        r = self.r
        r.pass_timing = "auto"
        frames = []
        try:
            for t in self._times(cfg)[:3]:
                frame(t)
                r.read()
                frames.append(dict(r.last_breakdown))
        finally:
            method = r.pass_timing
            r.pass_timing = None
        out = median_breakdown(frames)
        out["method"] = method
        return out

    def _naive(self, cfg: Config, mesh) -> Tuple[np.ndarray, dict]:
        from ..baseline import NaiveRenderer, build_naive_scene
        from ..evaluate import time_frames

        t0 = _time.perf_counter()
        scene = build_naive_scene(mesh, cfg.params, cfg.width, cfg.height, layout=cfg.naive_layout)
        build = _time.perf_counter() - t0
        with NaiveRenderer(cfg.width, cfg.height) as nr:
            img = nr.render(scene)
            # pyrender's render reads the image back: it has finished when it returns
            ms = time_frames(lambda t: nr.render(scene), self._times(cfg), lambda: None)
        return img, {"ms": [round(x, 3) for x in ms], "ms_median": _median(ms), "ms_min": float(min(ms)),
                     "fps": 1e3 / _median(ms), "build_s": build, "draw_calls": cfg.params.layers,
                     "layout": cfg.naive_layout, "mesh_nodes": len(scene.mesh_nodes)}

    def readback_ms(self, w: int, h: int) -> float:
        from ...render.scene import default_scene

        scene, _ = default_scene(self.mesh("sphere"), FurParams(layers=2), w, h)
        self.r.activate()
        self.r.resize(w, h)
        self.r.draw(scene, 0.0)
        self.r.finish()
        ts = []
        for _ in range(3):
            t0 = _time.perf_counter()
            self.r.read()
            ts.append((_time.perf_counter() - t0) * 1e3)
        return _median(ts)


def _machine() -> dict:
    try:
        load = list(os.getloadavg())
    except OSError:  # pragma: no cover
        load = None
    import numpy

    return {"cpu_count": os.cpu_count(), "platform": platform.platform(), "processor": platform.processor(),
            "machine": platform.machine(), "python": platform.python_version(), "numpy": numpy.__version__,
            "LP_NUM_THREADS": os.environ.get("LP_NUM_THREADS"), "load_average_start": load}


def run(plan: Plan, out, stream=None, echo: Optional[Callable[[str], None]] = None) -> dict:
    """Measure ``plan`` and write the results into the folder ``out``.

    Writes ``bench.json``, ``quality_curves.json``, ``pareto.png``,
    ``scaling.png`` and ``convergence.png``. ``bench.json`` holds::

        {"plan": name, "renderer": GL renderer name, "machine": {...},
         "notes": [...], "seconds": total,
         "rows": [{"group", "method", "mesh", "faces", "width", "height",
                   "layers", "options", "covered_px", "radius_px",
                   "ms": [...], "ms_median", "ms_min", "fps", "draw_calls",
                   "flip", "rmse", "flip_band", "reference",
                   "errors": {reference: {"flip", "rmse", "flip_band", "rmse_band"}},
                   "error": None or the failure}],
         "references": {name: {"kind", "mesh", "width", "height", ...,
                               "convergence": {...}}},
         "scaling": {"rows": [...], "layers" | "resolution" | "triangles":
                     {method: {"x": [...], "ms": [...], "fit": {"a", "b", "r2"}}}},
         "overhead": {"rows": [...], "fits": {mesh: {method: {"x", "ms",
                      "thread_cpu_ms", "fit", "fit_thread_cpu"}}}, "readback_ms": {...}},
         "memory": [{"mesh", "faces", "vertices", "buffer_mb",
                     "peak_mb": {stage: MB}}],
         "summary": {...}}

    Parameters
    ----------
    plan : Plan
    out : path
        Folder (created if missing).
    stream : file, optional
        Where the progress bar goes (default stderr).
    echo : callable, optional
        Receives the printed table (default: print to stdout).

    Returns
    -------
    dict
        The ``bench.json`` content.
    """
    require_extras()
    out = output_folder(out)
    t_start = _time.perf_counter()
    machine = _machine()
    progress = _Progress(0, stream)
    runner = _Runner(plan, progress)
    refs_needed = {}
    for cfg in plan.rows:
        if cfg.references:
            for name, spec in runner.reference_names(cfg):
                refs_needed[name] = spec
    progress.total = (len(refs_needed) + sum(runner.convergence_tasks(n) for n in refs_needed)
                      + len(plan.rows) + len(plan.scaling) + len(plan.overhead) + len(plan.memory) + 1)
    result = {"plan": plan.name, "renderer": runner.renderer_name, "machine": machine, "notes": list(plan.notes),
              "rows": [], "references": runner.refs,
              "scaling": {"rows": []}, "overhead": {"rows": []}, "memory": []}
    try:
        for cfg in plan.rows:
            progress.show(cfg.label())
            result["rows"].append(runner.measure(cfg))
            progress.step(cfg.label())
            if len(result["rows"]) % 25 == 0:
                _write_json(out / "bench.json", dict(result, partial=True))
        for cfg in plan.scaling:
            progress.show(cfg.label())
            result["scaling"]["rows"].append(runner.measure(cfg))
            progress.step(cfg.label())
            _write_json(out / "bench.json", dict(result, partial=True))
        for cfg in plan.overhead:
            progress.show(cfg.label() + (" (looking away)" if cfg.look_away else ""))
            result["overhead"]["rows"].append(runner.measure(cfg))
            progress.step(cfg.label())
        from .memory import measure_memory
        for key in plan.memory:
            progress.show(f"memory {key} (own process)")
            result["memory"].append(measure_memory(key, *plan.memory_size, plan.memory_layers))
            progress.step(f"memory {key}")
        sizes = sorted({(c.width, c.height) for c in plan.rows + plan.scaling})
        result["overhead"]["readback_ms"] = {f"{w}x{h}": runner.readback_ms(w, h) for w, h in sizes}
        progress.step("read-back")
    except BaseException:
        _write_json(out / "bench.json", dict(result, partial=True))
        raise
    finally:
        runner.close()
        progress.close()
    result["machine"]["load_average_end"] = list(os.getloadavg())
    result["seconds"] = _time.perf_counter() - t_start
    # the measurements are safe on disk before anything is derived from them
    _write_json(out / "bench.json", result)
    return finish(out, echo)


def finish(out, echo: Optional[Callable[[str], None]] = None) -> dict:
    """Derive fits, summary, calibration, figures and the table from ``out/bench.json``.

    :func:`run` ends with it; call it again to redo the derived outputs
    of a finished run without measuring anything.
    """
    from .. import quality

    out = Path(out)
    result = json.loads((out / "bench.json").read_text())
    result.pop("partial", None)
    fill_fur_space(result["rows"] + result["scaling"]["rows"] + result["overhead"]["rows"])
    result["scaling"].update(scaling_fits(result["scaling"]["rows"]))
    result["overhead"]["fits"] = overhead_fits(result["overhead"]["rows"])
    result["summary"] = summarize(result)
    _write_json(out / "bench.json", result)
    # the curves plan draws each row once: its frame times are no time model, the shipped one is kept;
    # the times plan times pairs only: the time keys it fits go into the calibration it started from
    if result.get("plan") == "times":
        from ..calibration import calibration_to_extend

        doc = quality.add_time_keys(calibration_to_extend(result.get("renderer")), result)
    else:
        time_from = quality.default_curves() if result.get("plan") == "curves" else None
        doc = quality.build_curves(result, time_from=time_from)
    _write_json(out / quality.CURVES_FILE, doc)
    plot_pareto(result, out / "pareto.png")
    plot_scaling(result, out / "scaling.png")
    plot_convergence(result, out / "convergence.png")
    (echo or print)(format_table(result) + "\n\n" + format_summary(result))
    return result


def _write_json(path: Path, doc: dict) -> None:
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(json.dumps(doc, indent=1, default=_json_default))
    os.replace(tmp, path)


def _json_default(o):
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    raise TypeError(f"not JSON serialisable: {type(o).__name__}")


def require_extras() -> None:
    """Raise RuntimeError naming the ``bench`` extra when matplotlib or flip-evaluator is missing."""
    import importlib

    missing = []
    for name in EXTRAS:
        try:
            importlib.import_module(name)
        except ImportError:
            missing.append(name)
    if missing:
        names = " and ".join(m.replace("_", "-") for m in missing)
        raise RuntimeError(f"furscene bench needs {names}, not installed: pip install 'furscene[bench]'")


def run_bench(args) -> int:
    """``furscene bench [--quick] [--out DIR]``: the command's body; returns the exit code."""
    try:
        require_extras()
    except RuntimeError as exc:
        print(f"furscene: error: {exc}", file=sys.stderr)
        return 2
    output_folder(args.out)        # a folder that cannot be made says so before the long run
    if getattr(args, "tiny", False):
        plan = plan_tiny()
    elif getattr(args, "curves", False):
        plan = plan_curves()
    elif getattr(args, "times", False):
        plan = plan_times()
    else:
        plan = plan_quick() if args.quick else plan_full()
    run(plan, args.out)
    if plan.name not in ("tiny", "curves"):
        from .. import quality
        from ..calibration import save_calibration

        path = save_calibration(quality.load_curves(Path(args.out) / quality.CURVES_FILE))
        print(f"furscene: frame-time calibration for this GL renderer saved to {path}", file=sys.stderr)
    return 0
