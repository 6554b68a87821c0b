"""``furscene bench``: frame time against error, measured on the machine it runs on.

A benchmark is a :class:`Plan`: lists of :class:`Config` (one configuration
each: mesh, size, fur parameters, blur, or the ``naive-pyrender``
baseline) and the reference settings. :func:`run` renders each
configuration once at scene time 0 (a warm-up frame: programs compile,
buffers upload; its image is the one measured), then times
``frames`` more frames (render + ``glFinish``, wind advancing at 30 frames
per second) with :func:`furscene.eval.evaluate.time_frames`, and measures the
image against its references:

* ``converged/...``: the same scene with 256 layers, ``draw='instanced'``,
  no silhouette fix and no blur, supersampled 4 x 4 and box-filtered in
  linear light, with the row's own opacity mode; its convergence is shown
  by the error of 128 layers and of supersample 2 against it;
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
furscene's do not include a read-back (``overhead.readback_ms`` gives its
cost at each size measured).
"""
from __future__ import annotations

import json
import math
import os
import platform
import statistics
import sys
import time as _time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np

from ..fur.params import FurParams

__all__ = ["Config", "Plan", "plan_quick", "plan_full", "plan_tiny", "run", "finish", "run_bench", "format_table",
           "BUNNY_PATH", "REFERENCE_LAYERS", "REFERENCE_SUPERSAMPLE"]

def _bunny_path() -> Path:
    if os.environ.get("FURSCENE_SHARED_MESHES"):
        return Path(os.environ["FURSCENE_SHARED_MESHES"]) / "stanford-bunny.obj"
    # beside a source checkout (run from it, or imported from it); an
    # installed package's own location says nothing about the checkout
    candidates = [Path(__file__).resolve().parents[2], Path.cwd().resolve().parent, Path.cwd().resolve()]
    paths = [c / "shared" / "meshes" / "stanford-bunny.obj" for c in candidates]
    return next((p for p in paths if p.is_file()), paths[0])


BUNNY_PATH = _bunny_path()
"""Where the Stanford bunny is looked for: $FURSCENE_SHARED_MESHES, else ../shared/meshes beside the
checkout or the current folder (absent in a user's clone: its rows are skipped)."""
REFERENCE_LAYERS = 256
REFERENCE_SUPERSAMPLE = 4
BLUR_RADIUS = 3.0
"""Blur radius (pixels, 3 sigma) when the renderer has no blur of its own to take the default from."""
LAYERS = (4, 8, 16, 30, 64, 128)
NAIVE = "naive-pyrender"
SILHOUETTES = ("none", "fins", "polygon")
BLURS = ("none", "full", "edges")


# ------------------------------------------------------------------ configurations
@dataclass(frozen=True)
class Config:
    """One benchmarked configuration.

    Parameters
    ----------
    group : str
        What the row is for: 'layers', 'options', 'groundtruth', 'naive',
        'report', 'lod', 'scaling-layers', 'scaling-resolution',
        'scaling-triangles', 'overhead'.
    mesh : str
        'sphere', 'teapot', 'bunny', or 'uv_sphere:SEGMENTS:RINGS'.
    width, height : int
    params : FurParams
    blur : {'none', 'full', 'edges'}
    blur_radius : float, optional
        Pixels (3 sigma); None: the renderer's default for the mode and size.
    naive : bool
        The naive-pyrender baseline instead of furscene.
    references : tuple of str
        'converged' (same opacity), 'converged-both' (both opacity modes),
        'groundtruth' (the sphere's CPU references); empty: timing only.
    look_away : bool
        Turn the camera away from the object (per-frame overhead).
    frames : int
        Timed frames after the warm-up frame.
    """

    group: str
    mesh: str
    width: int
    height: int
    params: FurParams = field(default_factory=FurParams)
    blur: str = "none"
    blur_radius: Optional[float] = None
    naive: bool = False
    references: Tuple[str, ...] = ("converged",)
    look_away: bool = False
    frames: int = 5

    def __post_init__(self):
        if self.blur not in BLURS:
            raise ValueError(f"blur must be one of {', '.join(BLURS)}, got {self.blur!r}")
        if self.frames < 1:
            raise ValueError(f"frames must be >= 1, got {self.frames}")

    @property
    def method(self) -> str:
        return NAIVE if self.naive else f"furscene-{self.params.draw}"

    @property
    def options(self) -> dict:
        """Non-default fur parameters (but layers and draw, which have their columns) and the blur."""
        default = FurParams()
        out = {k: v for k, v in self.params.as_dict().items()
               if k not in ("layers", "draw") and v != getattr(default, k)}
        # the quality curves key on these: always present
        out.update(opacity=self.params.opacity, aa=self.params.aa, silhouette=self.params.silhouette,
                   blur=self.blur)
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in out.items()}

    def label(self) -> str:
        m = "naive" if self.naive else self.params.draw
        extra = [self.params.opacity]
        if self.params.silhouette != "none":
            extra.append(self.params.silhouette)
        if self.blur != "none":
            extra.append(f"blur={self.blur}")
        if not self.params.aa:
            extra.append("no-aa")
        return f"{self.mesh} {self.width}x{self.height} {m} N={self.params.layers} {' '.join(extra)}"


@dataclass
class Plan:
    """What :func:`run` measures.

    ``rows`` are measured against references; ``scaling`` and
    ``overhead`` are timing only. ``groundtruth_spp`` and
    ``groundtruth_steps`` are the CPU ground truth's rays per pixel and
    volume steps.
    """

    name: str
    rows: List[Config]
    scaling: List[Config] = field(default_factory=list)
    overhead: List[Config] = field(default_factory=list)
    reference_layers: int = REFERENCE_LAYERS
    reference_supersample: int = REFERENCE_SUPERSAMPLE
    convergence: bool = True
    groundtruth_spp: int = 1
    groundtruth_steps: int = 256
    notes: List[str] = field(default_factory=list)


def _fp(**kw) -> FurParams:
    # the plans were calibrated with anti-aliasing on as the base
    # configuration (the no-aa rows switch it off); FurParams' own default
    # is off since the 640x480 measurement in docs/edges.json
    kw.setdefault("aa", True)
    return FurParams(**kw)


def _bunny_note(meshes: Sequence[str]) -> Tuple[List[str], List[str]]:
    if "bunny" in meshes and not BUNNY_PATH.is_file():
        return [m for m in meshes if m != "bunny"], [f"bunny skipped: {BUNNY_PATH} not found"]
    return list(meshes), []


def _scaling(size_small, layers_list, sizes, segments, layers_res, layers_tri, size_tri, frames) -> List[Config]:
    out = []
    for draw in ("instanced", "march"):
        for n in layers_list:
            out.append(Config("scaling-layers", "sphere", *size_small, _fp(layers=n, draw=draw), references=(),
                              frames=frames))
        for w, h in sizes:
            out.append(Config("scaling-resolution", "sphere", w, h, _fp(layers=layers_res, draw=draw),
                              references=(), frames=frames))
        for s, r in segments:
            out.append(Config("scaling-triangles", f"uv_sphere:{s}:{r}", *size_tri,
                              _fp(layers=layers_tri, draw=draw), references=(), frames=frames))
    return out


def _overhead(layers_list, meshes, frames) -> List[Config]:
    """Frames with the object off-screen (the renderer culls it: nothing of the fur is drawn) and,
    to see the cost of drawing it, in view at 16x12 with the 48-triangle sphere (almost no
    raster work: what remains is Python, driver and vertex submission)."""
    away = [Config("overhead", mesh, 160, 120, _fp(layers=n, draw=draw), references=(), look_away=True,
                   frames=frames)
            for mesh in meshes for draw in ("instanced", "march", "layers") for n in layers_list]
    tiny = [Config("overhead", "uv_sphere:8:4", 16, 12, _fp(layers=n, draw=draw), references=(), frames=frames)
            for draw in ("instanced", "march", "layers") for n in layers_list]
    return away + tiny


def _report_rows(size, references) -> List[Config]:
    """The report's configuration: sphere, 30 layers, wind, noise, a silhouette fix, blur on.

    As the report: no anti-aliasing. Every silhouette fix and blur with 30
    layers, and the march with 32 and 40 layers (fins, full blur): its time
    grows slowly with N, so this shows what a few more of its layers buy.
    """
    rows = [Config("report", "sphere", *size, _fp(layers=30, draw=draw, silhouette=sil, aa=False), blur=blur,
                   references=references)
            for draw in ("instanced", "march") for sil in ("polygon", "fins") for blur in ("full", "edges")]
    rows += [Config("report", "sphere", *size, _fp(layers=n, draw="march", silhouette="fins", aa=False),
                    blur="full", references=references) for n in (32, 40)]
    return rows


def plan_quick() -> Plan:
    """A subset that runs in 1 to 2.5 minutes on 2 llvmpipe cores (70 s at load average 1.4, 133 s at 4-5).

    Error rows at 160x120 (sphere and teapot; the bunny only at N = 16):
    instanced and march, both opacity modes, N = 4, 8, 16, 30, 64; options
    one at a time at N = 16 (fins, polygon, full and edge blur, no aa);
    naive-pyrender at N = 8, 16, 30; the CPU ground truth at 160x120 (volume,
    and the report's shells at N = 8 and 30); level-of-detail curves at 80x60;
    the report's configuration timed at 640x480 (its error at 160x120).
    """
    S = (160, 120)
    Ns = (4, 8, 16, 30, 64)
    meshes, notes = _bunny_note(["sphere", "teapot"])
    rows: List[Config] = []
    for mesh in meshes:
        for draw in ("instanced", "march"):
            for opacity in ("volume", "report"):
                for n in Ns:
                    refs = ("converged", "groundtruth") if mesh == "sphere" else ("converged",)
                    rows.append(Config("layers", mesh, *S, _fp(layers=n, draw=draw, opacity=opacity),
                                       references=refs))
    bmeshes, bnotes = _bunny_note(["bunny"])
    notes += bnotes
    for mesh in bmeshes:
        for draw in ("instanced", "march"):
            rows.append(Config("layers", mesh, *S, _fp(layers=16, draw=draw, opacity="volume")))
    for n in (8, 30):
        rows.append(Config("layers", "sphere", *S, _fp(layers=n, draw="layers", opacity="volume")))
    for draw in ("instanced", "march"):
        base = _fp(layers=16, draw=draw, opacity="volume")
        for p, blur in ((base.replace(silhouette="fins"), "none"), (base.replace(silhouette="polygon"), "none"),
                        (base, "full"), (base, "edges"), (base.replace(aa=False), "none")):
            rows.append(Config("options", "sphere", *S, p, blur=blur))
        rows.append(Config("options", "teapot", *S, base.replace(silhouette="fins")))
    for n in (8, 16, 30):
        rows.append(Config("naive", "sphere", *S, _fp(layers=n), naive=True, references=("converged-both",)))
    for draw in ("instanced", "march"):
        for n in Ns:
            rows.append(Config("lod", "sphere", 80, 60, _fp(layers=n, draw=draw, opacity="volume")))
    rows += [c for c in _report_rows(S, ("converged",)) if c.params.silhouette == "polygon"]
    rows += [c for c in _report_rows((640, 480), ()) if c.params.silhouette == "polygon" and c.blur == "full"]
    scaling = _scaling(S, (1, 4, 16, 64, 256), ((320, 240), (640, 480), (1280, 720)),
                       ((32, 16), (100, 50), (316, 158)), 8, 8, S, frames=3)
    overhead = _overhead((1, 16, 64, 256), ["uv_sphere:8:4"], frames=5)
    notes.append("quick: error rows at 160x120; the report's configuration timed at 640x480, its error "
                 "measured at 160x120; scaling with 3 timed frames")
    return Plan("quick", rows, scaling, overhead, notes=notes)


def plan_full() -> Plan:
    """The full benchmark (31 minutes on 2 llvmpipe cores at load average 5 falling to 2).

    At 640x480: sphere, teapot and bunny; instanced and march; N = 4, 8, 16,
    30, 64, 128; both opacity modes with default options; with
    ``opacity='volume'`` every combination of silhouette (polygon on the
    sphere only), blur and aa, at every N on the sphere and at N = 8, 30, 64
    on the teapot and the bunny; draw='layers' on the sphere. The sphere
    against the CPU ground truth at 320x240 with 2x2 rays per pixel.
    naive-pyrender at N = 8, 16, 30. Level-of-detail curves at 80x60 and
    160x120. Scaling: N = 1..256, 320x240..1920x1080, 1e3..1e6 triangles.
    """
    M = (640, 480)
    meshes, notes = _bunny_note(["sphere", "teapot", "bunny"])
    rows: List[Config] = []
    for mesh in meshes:
        for draw in ("instanced", "march"):
            for opacity in ("volume", "report"):
                for n in LAYERS:
                    rows.append(Config("layers", mesh, *M, _fp(layers=n, draw=draw, opacity=opacity)))
    for n in LAYERS:
        rows.append(Config("layers", "sphere", *M, _fp(layers=n, draw="layers", opacity="volume")))
    for mesh in meshes:
        sils = SILHOUETTES if mesh == "sphere" else ("none", "fins")
        ns = LAYERS if mesh == "sphere" else (8, 30, 64)
        for draw in ("instanced", "march"):
            for n in ns:
                for sil in sils:
                    for blur in BLURS:
                        for aa in (True, False):
                            if sil == "none" and blur == "none" and aa:
                                continue  # the 'layers' row
                            rows.append(Config("options", mesh, *M, _fp(layers=n, draw=draw, opacity="volume",
                                                                        silhouette=sil, aa=aa), blur=blur))
    G = (320, 240)
    for draw in ("instanced", "march"):
        for opacity in ("volume", "report"):
            for n in LAYERS:
                rows.append(Config("groundtruth", "sphere", *G, _fp(layers=n, draw=draw, opacity=opacity),
                                   references=("converged", "groundtruth")))
    for n in (8, 16, 30):
        rows.append(Config("naive", "sphere", *M, _fp(layers=n), naive=True, references=("converged-both",)))
    for size in ((80, 60), (160, 120)):
        for draw in ("instanced", "march"):
            for n in LAYERS:
                rows.append(Config("lod", "sphere", *size, _fp(layers=n, draw=draw, opacity="volume")))
    rows += _report_rows(M, ("converged",))
    scaling = _scaling((640, 480), (1, 2, 4, 8, 16, 32, 64, 128, 256),
                       ((320, 240), (640, 480), (960, 720), (1280, 960), (1920, 1080)),
                       ((32, 16), (72, 36), (100, 50), (224, 112), (316, 158), (708, 354), (1000, 501)),
                       30, 8, (320, 240), frames=5)
    overhead = _overhead((1, 4, 16, 64, 256), ["uv_sphere:8:4", "sphere"], frames=5)
    return Plan("full", rows, scaling, overhead, groundtruth_spp=4, notes=notes)


def plan_tiny() -> Plan:
    """Two configurations at 64x48 and cheap references: the smoke test's plan."""
    S = (64, 48)
    rows = [Config("layers", "sphere", *S, _fp(layers=4, draw="instanced", opacity="volume"),
                   references=("converged", "groundtruth")),
            Config("layers", "sphere", *S, _fp(layers=4, draw="march", opacity="volume"), blur="full")]
    scaling = [Config("scaling-layers", "sphere", *S, _fp(layers=n, draw="march"), references=(), frames=2)
               for n in (2, 4)]
    overhead = [Config("overhead", "uv_sphere:8:4", *S, _fp(layers=n), references=(), look_away=away, frames=2)
                for away in (True, False) for n in (2, 8)]
    return Plan("tiny", rows, scaling, overhead, reference_layers=16, reference_supersample=2,
                groundtruth_steps=32, notes=["tiny: smoke-test plan, references 16 layers x ss2"])


# ------------------------------------------------------------------ progress
class _Progress:
    """``\\r[#####.....] 12/40 label`` on a stream."""

    def __init__(self, total: int, stream=None, width: int = 30):
        self.total, self.done, self.width = max(int(total), 1), 0, width
        self.stream = sys.stderr if stream is None else stream
        self.t0 = _time.perf_counter()
        self._last = 0

    def show(self, label: str) -> None:
        filled = int(self.width * self.done / self.total)
        text = (f"[{'#' * filled}{'.' * (self.width - filled)}] {self.done}/{self.total} {label}"
                f"  {_time.perf_counter() - self.t0:.0f}s")
        pad = max(0, self._last - len(text))
        self._last = len(text)
        self.stream.write("\r" + text + " " * pad)
        self.stream.flush()

    def step(self, label: str) -> None:
        self.done += 1
        self.show(label)

    def close(self) -> None:
        self.stream.write("\n")
        self.stream.flush()


# ------------------------------------------------------------------ the run
class _Blur:
    """The blur of a row: the renderer's own if it has one, else :class:`furscene.render.post.BlurPass`
    applied after the render into a framebuffer of this object's."""

    def __init__(self, renderer):
        self.r = renderer
        self.native = hasattr(renderer, "blur") and hasattr(renderer, "blur_radius")
        self._pass = None
        self._target: Optional[Tuple[int, int, int, int]] = None   # fbo, tex, w, h
        self.mode, self.radius = "none", BLUR_RADIUS

    @property
    def path(self) -> str:
        return "renderer" if self.native else "furscene.render.post.BlurPass after the render"

    def set(self, mode: str, radius: Optional[float]) -> Optional[float]:
        """Switch the blur; returns the radius in pixels it runs with (None when off)."""
        self.mode = mode
        if self.native:
            self.r.blur = mode
            self.r.blur_radius = radius
            if mode == "none":
                return None
            return float(getattr(self.r, "effective_blur_radius", lambda: radius)())
        self.radius = BLUR_RADIUS if radius is None else radius
        return self.radius if mode != "none" else None

    def apply(self, scene) -> None:
        if self.native or self.mode == "none":
            return
        from OpenGL import GL

        from ..render.post import BlurPass

        if self._pass is None:
            self._pass = BlurPass(self.r.program_cache)
        w, h = self.r.width, self.r.height
        if self._target is None or self._target[2:] != (w, h):
            self._free()
            tex = GL.glGenTextures(1)
            GL.glBindTexture(GL.GL_TEXTURE_2D, tex)
            GL.glTexImage2D(GL.GL_TEXTURE_2D, 0, GL.GL_RGBA16F, w, h, 0, GL.GL_RGBA, GL.GL_FLOAT, None)
            for p in (GL.GL_TEXTURE_MIN_FILTER, GL.GL_TEXTURE_MAG_FILTER):
                GL.glTexParameteri(GL.GL_TEXTURE_2D, p, GL.GL_NEAREST)
            GL.glBindTexture(GL.GL_TEXTURE_2D, 0)
            fbo = GL.glGenFramebuffers(1)
            GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, fbo)
            GL.glFramebufferTexture2D(GL.GL_FRAMEBUFFER, GL.GL_COLOR_ATTACHMENT0, GL.GL_TEXTURE_2D, tex, 0)
            GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, 0)
            self._target = (fbo, tex, w, h)
        self._pass.apply(self.r.color_texture, self.r.depth_texture, w, h, self.mode, self.radius,
                         self._target[0], background=scene.bg_color)

    def read(self) -> np.ndarray:
        if self.native or self.mode == "none":
            return self.r.read()
        from OpenGL import GL

        fbo, _, w, h = self._target
        GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, fbo)
        GL.glPixelStorei(GL.GL_PACK_ALIGNMENT, 1)
        buf = GL.glReadPixels(0, 0, w, h, GL.GL_RGBA, GL.GL_FLOAT)
        GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, 0)
        return np.ascontiguousarray(np.frombuffer(buf, np.float32).reshape(h, w, 4)[::-1])

    def _free(self) -> None:
        if self._target is not None:
            from OpenGL import GL

            GL.glDeleteFramebuffers(1, [self._target[0]])
            GL.glDeleteTextures([self._target[1]])
            self._target = None

    def delete(self) -> None:
        self.r.activate()
        self._free()
        if self._pass is not None:
            self._pass.delete()
            self._pass = None


def _load_mesh(key: str):
    """A plan's mesh by its key: 'sphere', 'teapot', 'bunny' or 'uv_sphere:SEGMENTS:RINGS'."""
    from ..geometry.loading import load_mesh
    from ..geometry.primitives import uv_sphere

    if key.startswith("uv_sphere:"):
        _, s, r = key.split(":")
        return uv_sphere(1.0, int(s), int(r))
    return load_mesh(str(BUNNY_PATH) if key == "bunny" else key)


def _fill_fur_space(rows: Sequence[dict]) -> None:
    """Rows of runs from before ``fur_space`` was recorded: derived from the mesh (when it loads)."""
    from ..geometry.meshdata import mesh_fur_space

    spaces: Dict[str, Optional[str]] = {}
    for r in rows:
        key = r.get("mesh")
        if "fur_space" in r or not key:
            continue
        if key not in spaces:
            try:
                spaces[key] = mesh_fur_space(_load_mesh(key))
            except Exception:  # the bunny absent here: its rows keep the 'uv' default
                spaces[key] = None
        if spaces[key] is not None:
            r["fur_space"] = spaces[key]


def _median(xs: Sequence[float]) -> float:
    return float(statistics.median(xs))


def _fit_line(x, y) -> dict:
    """Least-squares ``y = a + b x`` with its r^2."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    if len(x) < 2 or np.ptp(x) == 0:
        return {"a": float(np.mean(y)) if len(y) else 0.0, "b": 0.0, "r2": 0.0}
    b, a = np.polyfit(x, y, 1)
    res = y - (a + b * x)
    tot = float(np.sum((y - y.mean()) ** 2))
    return {"a": float(a), "b": float(b), "r2": float(1.0 - np.sum(res ** 2) / tot) if tot > 0 else 1.0}


class _Runner:
    def __init__(self, plan: Plan, progress: _Progress):
        from ..render.renderer import OffscreenRenderer

        self.plan = plan
        self.progress = progress
        self.meshes: Dict[str, object] = {}
        self.refs: Dict[str, dict] = {}          # name -> record (json)
        self.ref_images: Dict[str, np.ndarray] = {}
        self.ref_bands: Dict[str, np.ndarray] = {}
        self.ref_failures: Dict[str, str] = {}
        from .lod import default_lod

        self.r = OffscreenRenderer(64, 48, msaa=0, lod=default_lod())
        self.ref_r = OffscreenRenderer(64, 48, msaa=0, color_format="rgba32f", lod=default_lod())
        self.blur = _Blur(self.r)
        self.renderer_name = self.r.renderer_name

    def close(self) -> None:
        self.blur.delete()
        self.r.delete()
        self.ref_r.delete()

    # -- meshes -----------------------------------------------------------
    def mesh(self, key: str):
        m = self.meshes.get(key)
        if m is None:
            m = self.meshes[key] = _load_mesh(key)
        return m

    # -- references -------------------------------------------------------
    def reference_params(self, p: FurParams) -> FurParams:
        return p.replace(layers=self.plan.reference_layers, draw="instanced", silhouette="none", aa=True)

    def reference_names(self, cfg: Config) -> List[Tuple[str, tuple]]:
        """(name, spec) of every reference a row is measured against; the first is its primary."""
        out = []
        size = f"{cfg.width}x{cfg.height}"
        for kind in cfg.references:
            if kind in ("converged", "converged-both"):
                modes = [cfg.params.opacity] if kind == "converged" else ["report", "volume"]
                if kind == "converged-both":
                    modes.sort(key=lambda m: m != cfg.params.opacity)
                for opacity in modes:
                    p = self.reference_params(cfg.params.replace(opacity=opacity))
                    out.append((f"converged/{cfg.mesh}/{size}/{opacity}", ("converged", cfg.mesh, cfg.width,
                                                                            cfg.height, p)))
            elif kind == "groundtruth":
                if cfg.mesh != "sphere":
                    raise ValueError(f"the ground truth is for the sphere only, got mesh {cfg.mesh!r}")
                out.append((f"groundtruth-volume/sphere/{size}",
                            ("groundtruth", "volume", cfg.width, cfg.height, cfg.params.replace(layers=30), None)))
                if cfg.params.opacity == "report":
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
        from .evaluate import silhouette_band
        from ..render.scene import default_scene

        self.progress.show(f"reference {name}")
        t0 = _time.perf_counter()
        if spec[0] == "converged":
            _, mesh_key, w, h, p = spec
            mesh = self.mesh(mesh_key)
            img = self._converged(mesh, p, w, h, self.plan.reference_supersample)
            rec = {"kind": "converged", "mesh": mesh_key, "width": w, "height": h, "layers": p.layers,
                   "supersample": self.plan.reference_supersample, "opacity": p.opacity, "draw": p.draw,
                   "seconds": _time.perf_counter() - t0}
            self.progress.step(f"reference {name}")
            if self.plan.convergence:
                from .evaluate import errors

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
            from .groundtruth import render_sphere_reference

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
        from ..render.scene import default_scene

        scene, _ = default_scene(mesh, p, w, h)
        self.ref_r.resize(w, h)
        return self.ref_r.render_rgba(scene, 0.0, supersample=ss)

    # -- rows ---------------------------------------------------------------
    def measure(self, cfg: Config) -> dict:
        from .quality import covered_pixels, projected_radius_px

        mesh = self.mesh(cfg.mesh)
        from .quality import geometry_id

        from ..geometry.meshdata import mesh_fur_space

        row = {"group": cfg.group, "method": cfg.method, "mesh": cfg.mesh, "faces": int(mesh.n_faces),
               "geometry_id": geometry_id(mesh), "fur_space": mesh_fur_space(mesh, cfg.params.fur_space),
               "width": cfg.width, "height": cfg.height, "layers": cfg.params.layers, "options": cfg.options,
               "covered_px": covered_pixels(mesh, cfg.width, cfg.height, cfg.params.length),
               "radius_px": projected_radius_px(mesh, cfg.width, cfg.height, cfg.params.length),
               "error": None}
        try:
            img, timing = self._naive(cfg, mesh) if cfg.naive else self._furscene(cfg, mesh)
        except Exception as exc:  # one failing configuration must not lose the others
            row["error"] = f"{type(exc).__name__}: {' '.join(str(exc).split())}"
            return row
        row.update(timing)
        row.update(reference=None, flip=None, rmse=None)
        if cfg.references:
            from .evaluate import errors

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
        from OpenGL import GL

        from .evaluate import time_frames
        from ..render.renderer import FurRenderer
        from ..render.scene import default_scene, look_at

        scene, _ = default_scene(mesh, cfg.params, cfg.width, cfg.height)
        if cfg.look_away:
            cam = scene.main_camera_node
            eye = scene.get_pose(cam)[:3, 3]
            scene.set_pose(cam, look_at(eye, eye + (eye - mesh.center)))
        r = self.r
        r.activate()
        r.resize(cfg.width, cfg.height)
        radius = self.blur.set(cfg.blur, cfg.blur_radius)

        def frame(t: float) -> None:
            r.draw(scene, t)
            self.blur.apply(scene)

        frame(0.0)
        GL.glFinish()
        img = self.blur.read()
        ms = time_frames(frame, self._times(cfg), GL.glFinish)
        out = {"ms": [round(x, 3) for x in ms], "ms_median": _median(ms), "ms_min": float(min(ms)),
               "fps": 1e3 / _median(ms), "draw_calls": r.stats.last_frame_draw_calls}
        if radius is not None:
            out["blur_radius"] = radius
        if cfg.group == "overhead":
            out["look_away"] = cfg.look_away
            # the calling thread's CPU time: Python and driver, not llvmpipe's raster threads
            cpu = []
            for t in self._times(cfg):
                c0 = _time.thread_time()
                frame(t)
                GL.glFinish()
                cpu.append((_time.thread_time() - c0) * 1e3)
            sub = time_frames(frame, self._times(cfg), lambda: None)
            GL.glFinish()
            out.update(thread_cpu_ms_median=_median(cpu), submit_ms_median=_median(sub))
        self.blur.set("none", None)
        return img, out

    def _naive(self, cfg: Config, mesh) -> Tuple[np.ndarray, dict]:
        from .baseline import NaiveRenderer, build_naive_scene
        from .evaluate import time_frames

        t0 = _time.perf_counter()
        scene = build_naive_scene(mesh, cfg.params, cfg.width, cfg.height)
        build = _time.perf_counter() - t0
        with NaiveRenderer(cfg.width, cfg.height) as nr:
            img = nr.render(scene)
            # pyrender's render reads the image back: it has finished when it returns
            ms = time_frames(lambda t: nr.render(scene), self._times(cfg), lambda: None)
        return img, {"ms": [round(x, 3) for x in ms], "ms_median": _median(ms), "ms_min": float(min(ms)),
                     "fps": 1e3 / _median(ms), "build_s": build, "draw_calls": cfg.params.layers}

    def readback_ms(self, w: int, h: int) -> float:
        from ..render.renderer import FurRenderer
        from ..render.scene import default_scene

        scene, _ = default_scene(self.mesh("sphere"), FurParams(layers=2), w, h)
        self.r.activate()
        self.r.resize(w, h)
        self.r.draw(scene, 0.0)
        from OpenGL import GL

        GL.glFinish()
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
    _require_matplotlib()
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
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
                      + len(plan.rows) + len(plan.scaling) + len(plan.overhead) + 1)
    result = {"plan": plan.name, "renderer": runner.renderer_name, "machine": machine, "notes": list(plan.notes),
              "blur_path": runner.blur.path, "rows": [], "references": runner.refs,
              "scaling": {"rows": []}, "overhead": {"rows": []}}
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
    from . import quality

    out = Path(out)
    result = json.loads((out / "bench.json").read_text())
    result.pop("partial", None)
    _fill_fur_space(result["rows"] + result["scaling"]["rows"] + result["overhead"]["rows"])
    result["scaling"].update(_scaling_fits(result["scaling"]["rows"]))
    result["overhead"]["fits"] = _overhead_fits(result["overhead"]["rows"])
    result["summary"] = summarize(result)
    _write_json(out / "bench.json", result)
    _write_json(out / quality.CURVES_FILE, quality.build_curves(result))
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


def _scaling_fits(rows: List[dict]) -> dict:
    out = {}
    axes = {"scaling-layers": ("layers", lambda r: r["layers"]),
            "scaling-resolution": ("resolution", lambda r: r["width"] * r["height"]),
            "scaling-triangles": ("triangles", lambda r: r["faces"])}
    for group, (axis, getx) in axes.items():
        d = {}
        for method in sorted({r["method"] for r in rows if r["group"] == group}):
            rs = sorted((r for r in rows if r["group"] == group and r["method"] == method and r["error"] is None),
                        key=getx)
            x = [getx(r) for r in rs]
            ms = [r["ms_median"] for r in rs]
            d[method] = {"x": x, "ms": ms, "fit": _fit_line(x, ms)}
        if d:
            out[axis] = d
    return out


def _overhead_fits(rows: List[dict]) -> dict:
    out: Dict[str, dict] = {}
    for r in rows:
        if r["error"] is None:
            where = "off-screen" if r.get("look_away", True) else f"in view {r['width']}x{r['height']}"
            out.setdefault(f"{r['mesh']} {where}", {}).setdefault(r["method"], []).append(r)
    fits = {}
    for mesh, by in out.items():
        fits[mesh] = {}
        for method, rs in by.items():
            rs.sort(key=lambda r: r["layers"])
            x = [r["layers"] for r in rs]
            fits[mesh][method] = {"x": x, "ms": [r["ms_median"] for r in rs],
                                  "thread_cpu_ms": [r["thread_cpu_ms_median"] for r in rs],
                                  "submit_ms": [r["submit_ms_median"] for r in rs],
                                  "draw_calls": [r["draw_calls"] for r in rs],
                                  "fit": _fit_line(x, [r["ms_median"] for r in rs]),
                                  "fit_thread_cpu": _fit_line(x, [r["thread_cpu_ms_median"] for r in rs])}
    return fits


# ------------------------------------------------------------------ summary and table
def _ok(rows):
    return [r for r in rows if r.get("error") is None]


def _default_opts(r: dict) -> bool:
    o = r["options"]
    return o["silhouette"] == "none" and o["blur"] == "none" and o["aa"]


def summarize(result: dict) -> dict:
    """The figures the README quotes: the report's configuration, naive speed-up, 30 shells' error."""
    rows = _ok(result["rows"])
    s: dict = {}
    rep = [r for r in rows if r["group"] == "report"]
    s["report_configuration"] = [
        {"method": r["method"], "size": f"{r['width']}x{r['height']}", "layers": r["layers"],
         "silhouette": r["options"]["silhouette"],
         "blur": r["options"]["blur"], "ms_median": r["ms_median"], "fps": r["fps"], "flip": r.get("flip")}
        for r in rep]
    naive = []
    for nv in (r for r in rows if r["method"] == NAIVE and r.get("errors")):
        same = [r for r in rows if r["method"] != NAIVE and r["mesh"] == nv["mesh"]
                and (r["width"], r["height"]) == (nv["width"], nv["height"]) and r.get("errors")]
        best = None
        for r in same:
            # equal error: against the same reference (the naive row has both opacity modes')
            ref = r["reference"]
            if ref in nv["errors"] and r["flip"] <= nv["errors"][ref]["flip"] \
                    and (best is None or r["ms_median"] < best["ms_median"]):
                best = r
        equal_n = [r for r in same if r["layers"] == nv["layers"] and _default_opts(r)
                   and r["options"]["opacity"] == "report"]
        entry = {"layers": nv["layers"], "size": f"{nv['width']}x{nv['height']}", "naive_ms": nv["ms_median"],
                 "naive_flip": {k: v["flip"] for k, v in nv["errors"].items()}}
        if best is not None:
            entry.update(best_method=best["method"], best_layers=best["layers"], best_options=best["options"],
                         best_ms=best["ms_median"], best_flip=best["flip"], best_reference=best["reference"],
                         speedup_equal_error=nv["ms_median"] / best["ms_median"])
        entry["speedup_equal_layers"] = {r["method"]: nv["ms_median"] / r["ms_median"] for r in equal_n}
        naive.append(entry)
    s["naive"] = naive
    thirty = []
    for r in rows:
        if r["mesh"] == "sphere" and r["layers"] == 30 and r["method"] != NAIVE and _default_opts(r) \
                and r.get("errors"):
            thirty.append({"method": r["method"], "opacity": r["options"]["opacity"],
                           "size": f"{r['width']}x{r['height']}",
                           "errors": {k: {"flip": v["flip"], "rmse": v["rmse"]} for k, v in r["errors"].items()}})
    s["thirty_shells"] = thirty
    ov = result.get("overhead", {}).get("fits", {})
    s["overhead_slope_ms_per_layer"] = {f"{mesh}: {m}": d["fit"]["b"] for mesh, by in ov.items()
                                        for m, d in by.items()}
    s["overhead_ms"] = {f"{mesh}: {m}": {"layers": d["x"], "ms": d["ms"], "draw_calls": d.get("draw_calls")}
                        for mesh, by in ov.items() for m, d in by.items()}
    s["overhead_thread_cpu_slope_ms_per_layer"] = {f"{mesh}: {m}": d["fit_thread_cpu"]["b"]
                                                   for mesh, by in ov.items() for m, d in by.items()}
    return s


def _opts_text(o: dict) -> str:
    parts = [o["opacity"]]
    if o["silhouette"] != "none":
        parts.append(o["silhouette"])
    if o["blur"] != "none":
        parts.append(f"blur {o['blur']}")
    if not o["aa"]:
        parts.append("no aa")
    return ", ".join(parts)


def _num(v, fmt):
    return "-" if v is None else format(v, fmt)


def format_table(result: dict, rows: Optional[List[dict]] = None) -> str:
    """Markdown table of the rows (method, mesh, size, N, options, ms, fps, FLIP, RMSE, reference)."""
    rows = result["rows"] if rows is None else rows
    lines = ["| method | mesh | size | N | options | ms median | ms min | fps | FLIP | RMSE | reference |",
             "|---|---|---|---:|---|---:|---:|---:|---:|---:|---|"]
    for r in rows:
        if r.get("error"):
            lines.append(f"| {r['method']} | {r['mesh']} | {r['width']}x{r['height']} | {r['layers']} | "
                         f"{_opts_text(r['options'])} | failed: {r['error']} | | | | | |")
            continue
        lines.append(f"| {r['method']} | {r['mesh']} | {r['width']}x{r['height']} | {r['layers']} | "
                     f"{_opts_text(r['options'])} | {r['ms_median']:.1f} | {r['ms_min']:.1f} | {r['fps']:.1f} | "
                     f"{_num(r.get('flip'), '.4f')} | {_num(r.get('rmse'), '.4f')} | {r.get('reference') or '-'} |")
    return "\n".join(lines)


def format_summary(result: dict) -> str:
    s = result["summary"]
    m = result["machine"]
    lines = [(f"renderer: {result['renderer']}; {m['cpu_count']} CPUs; load average "
              f"{m['load_average_start']} -> {m.get('load_average_end')}; {result.get('seconds', 0):.0f} s")]
    for r in s["report_configuration"]:
        lines.append(f"report's configuration ({r['method']}, {r['size']}, {r.get('layers', 30)} layers, wind, noise, "
                     f"{r['silhouette']}, blur {r['blur']}): {r['ms_median']:.1f} ms = {r['fps']:.1f} fps"
                     + (f", FLIP {r['flip']:.4f}" if r.get("flip") is not None else ""))
    for n in s["naive"]:
        text = f"naive-pyrender N={n['layers']} {n['size']}: {n['naive_ms']:.1f} ms"
        if "best_ms" in n:
            text += (f"; fastest furscene at equal or lower error: {n['best_method']} N={n['best_layers']} "
                     f"({_opts_text(n['best_options'])}) {n['best_ms']:.1f} ms, FLIP {n['best_flip']:.4f} "
                     f"vs {n['naive_flip'][n['best_reference']]:.4f}: {n['speedup_equal_error']:.1f}x")
        if n["speedup_equal_layers"]:
            text += "; same N: " + ", ".join(f"{k} {v:.1f}x" for k, v in n["speedup_equal_layers"].items())
        lines.append(text)
    for t in s["thirty_shells"]:
        errs = ", ".join(f"{k}: FLIP {v['flip']:.4f}" for k, v in t["errors"].items())
        lines.append(f"30 shells, sphere {t['size']} {t['method']} {t['opacity']}: {errs}")
    if s["overhead_slope_ms_per_layer"]:
        lines.append("per-frame overhead slope (ms per layer): " + ", ".join(
            f"{k} {v:+.4f} (thread CPU {s['overhead_thread_cpu_slope_ms_per_layer'][k]:+.4f})"
            for k, v in s["overhead_slope_ms_per_layer"].items()))
    for name, ref in result["references"].items():
        for k, e in ref.get("convergence", {}).items():
            lines.append(f"reference {name}: {k} FLIP {e['flip']:.4f}, RMSE {e['rmse']:.4f}")
    return "\n".join(lines)


# ------------------------------------------------------------------ figures
_COLORS = {"furscene-instanced": "tab:blue", "furscene-march": "tab:orange", "furscene-layers": "tab:green",
           NAIVE: "tab:red"}


def _require_matplotlib():
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        raise RuntimeError("furscene bench needs matplotlib (pip install 'furscene[bench]')") from None


def _plt():
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    return plt


def pareto_front(points: Sequence[Tuple[float, float]]) -> List[Tuple[float, float]]:
    """The points no other point beats in both time and error, by increasing time."""
    front, best = [], math.inf
    for x, y in sorted(points):
        if y < best:
            front.append((x, y))
            best = y
    return front


def _plain_log_ticks(axis) -> None:
    """Log axis ticks as plain numbers (20, 50, 100k, 1M) at 1, 2, 5 x 10^k,
    or at 10^k on spans over two decades (matplotlib's own minor labels
    overlap)."""
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

    lo, hi = axis.axes.get_xlim() if axis is axis.axes.xaxis else axis.axes.get_ylim()
    wide = lo > 0 and hi / lo > 150.0
    axis.set_major_locator(LogLocator(base=10.0, subs=(1.0,) if wide else (1.0, 2.0, 5.0)))

    def plain(v, _pos):
        for scale, suffix in ((1e6, "M"), (1e3, "k")):
            if v >= scale:
                return f"{v / scale:g}{suffix}"
        return f"{v:g}"

    axis.set_major_formatter(FuncFormatter(plain))
    axis.set_minor_formatter(NullFormatter())


def plot_pareto(result: dict, path: Path) -> None:
    """Frame time (log) against FLIP, one panel per mesh at its most-measured size, Pareto front drawn."""
    plt = _plt()
    rows = [r for r in _ok(result["rows"]) if r.get("flip") is not None]
    panels = []
    for mesh in dict.fromkeys(r["mesh"] for r in rows):
        sizes = [(r["width"], r["height"]) for r in rows if r["mesh"] == mesh]
        size = max(set(sizes), key=lambda s: (sizes.count(s), s[0]))
        panels.append((mesh, size))
    fig, axes = plt.subplots(1, max(1, len(panels)), figsize=(5.5 * max(1, len(panels)), 4.5), squeeze=False)
    for ax, (mesh, size) in zip(axes[0], panels):
        rs = [r for r in rows if r["mesh"] == mesh and (r["width"], r["height"]) == size]
        for method in dict.fromkeys(r["method"] for r in rs):
            for opacity, marker in (("volume", "o"), ("report", "s")):
                sel = [r for r in rs if r["method"] == method and r["options"]["opacity"] == opacity]
                if sel:
                    ax.scatter([r["ms_median"] for r in sel], [r["flip"] for r in sel], s=18, marker=marker,
                               color=_COLORS.get(method, "gray"), alpha=0.75,
                               label=f"{method} ({opacity})")
        front = pareto_front([(r["ms_median"], r["flip"]) for r in rs])
        if front:
            fx, fy = zip(*front)
            ax.step(fx, fy, where="post", color="black", lw=1.0, label="Pareto front")
        ax.set_xscale("log")
        _plain_log_ticks(ax.xaxis)
        ax.set_xlabel("median frame time (ms, log)")
        ax.set_ylabel("mean FLIP vs converged reference")
        ax.set_title(f"{mesh} {size[0]}x{size[1]}")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle(f"furscene bench ({result['plan']}): {result['renderer']}", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_scaling(result: dict, path: Path) -> None:
    """Frame time against N, pixels and triangles, with the least-squares lines."""
    plt = _plt()
    sc = result["scaling"]
    axes_spec = [("layers", "layers N", False), ("resolution", "pixels (width x height)", True),
                 ("triangles", "triangles", True)]
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2))
    for ax, (axis, label, logx) in zip(axes, axes_spec):
        for method, d in sc.get(axis, {}).items():
            if not d["x"]:
                continue
            c = _COLORS.get(method, "gray")
            ax.scatter(d["x"], d["ms"], color=c, s=20, label=method)
            xs = np.geomspace(min(d["x"]), max(d["x"]), 64) if logx else np.linspace(min(d["x"]), max(d["x"]), 64)
            f = d["fit"]
            ax.plot(xs, f["a"] + f["b"] * xs, color=c, lw=1,
                    label=f"fit {f['a']:.1f} + {f['b']:.3g} x (r2 {f['r2']:.2f})")
        if logx:
            ax.set_xscale("log")
            _plain_log_ticks(ax.xaxis)
        ax.set_xlabel(label)
        ax.set_ylabel("median frame time (ms)")
        ax.grid(True, which="both", alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7)
    for ax, group, name in zip(axes, ("scaling-layers", "scaling-resolution", "scaling-triangles"),
                               ("N", "resolution", "triangles")):
        r = next((r for r in sc.get("rows", []) if r["group"] == group), None)
        if r is not None:
            fixed = [] if group == "scaling-resolution" else [f"{r['width']}x{r['height']}"]
            fixed += [] if group == "scaling-layers" else [f"N={r['layers']}"]
            ax.set_title(f"frame time against {name} ({', '.join(fixed)})", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_convergence(result: dict, path: Path) -> None:
    """FLIP against N for both opacity modes: vs the CPU volume, the converged reference, the exact shells.

    All panels use the sphere's rows at the ground truth's size (else its
    most measured size), default options.
    """
    plt = _plt()
    rows = [r for r in _ok(result["rows"]) if r.get("errors") and r["mesh"] == "sphere"
            and r["method"] != NAIVE and _default_opts(r)]
    gt = [r for r in rows if any(k.startswith("groundtruth") for k in r["errors"])]
    sizes = [(r["width"], r["height"]) for r in (gt or rows)]
    size = max(set(sizes), key=sizes.count) if sizes else None
    rows = [r for r in rows if (r["width"], r["height"]) == size]
    panels = [("groundtruth-volume", "vs the CPU volume (ground truth)"),
              ("converged", "vs the converged reference (same opacity)"),
              ("groundtruth-report", "vs the exact N shells of the report (CPU)")]
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2))
    for ax, (prefix, title) in zip(axes, panels):
        for method in dict.fromkeys(r["method"] for r in rows):
            for opacity, ls in (("volume", "-"), ("report", "--")):
                pts = sorted((r["layers"], e["flip"]) for r in rows
                             if r["method"] == method and r["options"]["opacity"] == opacity
                             for k, e in r["errors"].items() if k.startswith(prefix + "/"))
                if pts:
                    ax.plot(*zip(*pts), ls, marker="o", ms=3, color=_COLORS.get(method, "gray"),
                            label=f"{method} {opacity}")
        ax.set_xscale("log", base=2)
        ax.set_xlabel("layers N")
        ax.set_ylabel("mean FLIP")
        ax.set_title(f"{title}" + (f", sphere {size[0]}x{size[1]}" if size else ""), fontsize=9)
        ax.grid(True, which="both", alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


# ------------------------------------------------------------------ command
def run_bench(args) -> int:
    """``furscene bench [--quick] [--out DIR]``: the command's body; returns the exit code."""
    try:
        _require_matplotlib()
    except RuntimeError as exc:
        print(f"furscene: error: {exc}", file=sys.stderr)
        return 2
    if getattr(args, "tiny", False):
        plan = plan_tiny()
    else:
        plan = plan_quick() if args.quick else plan_full()
    run(plan, args.out)
    return 0
