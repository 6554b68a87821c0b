"""What the benchmark measures: :class:`Config` (one row) and :class:`Plan` (the rows, the references' settings).

:func:`plan_quick`, :func:`plan_full` and :func:`plan_tiny` are the plans
``furscene bench`` runs; :func:`load_mesh` resolves a plan's mesh keys.
"""
from __future__ import annotations

import dataclasses
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import List, Optional, Sequence, Tuple

from ...fur.params import FurParams
from ...fur.schema import PARAMS
from ..reference import REFERENCE_LAYERS, REFERENCE_SUPERSAMPLE

__all__ = ["Config", "Plan", "plan_quick", "plan_full", "plan_tiny", "plan_curves", "plan_times", "load_mesh", "BUNNY_PATH", "LAYERS",
           "NAIVE", "NAIVE_FIXED", "NAIVE_METHODS", "SILHOUETTES", "BLURS", "REFERENCE_LAYERS", "REFERENCE_SUPERSAMPLE"]


def _bunny_path() -> Path:
    if os.environ.get("FURSCENE_SHARED_MESHES"):
        return Path(os.environ["FURSCENE_SHARED_MESHES"]) / "stanford-bunny.obj"
    # beside a source checkout (run from it, or imported from it); an
    # installed package's own location says nothing about the checkout
    candidates = [Path(__file__).resolve().parents[3], Path.cwd().resolve().parent, Path.cwd().resolve()]
    paths = [c / "shared" / "meshes" / "stanford-bunny.obj" for c in candidates]
    return next((p for p in paths if p.is_file()), paths[0])


BUNNY_PATH = _bunny_path()
"""Where the Stanford bunny is looked for: $FURSCENE_SHARED_MESHES, else ../shared/meshes beside the
checkout or the current folder (absent in a user's clone: its rows are skipped)."""
LAYERS = (4, 8, 16, 30, 64, 128)
NAIVE = "naive-pyrender"
"""The naive baseline, ``layout='nodes'``: one node per layer, drawn in an undefined order."""
NAIVE_FIXED = "naive-pyrender-primitives"
"""The naive baseline, ``layout='primitives'``: the layers in one mesh, drawn inside out (the fair one)."""
NAIVE_METHODS = (NAIVE, NAIVE_FIXED)
SILHOUETTES = PARAMS["silhouette"].choices
BLURS = ("none", "full", "edges")


# ------------------------------------------------------------------ configurations
@dataclass(frozen=True)
class Config:
    """One benchmarked configuration.

    Parameters
    ----------
    group : str
        What the row is for: 'layers', 'options', 'groundtruth', 'naive', 'naive-compare',
        'report', 'lod', 'strands', 'scaling-layers', 'scaling-resolution',
        'scaling-triangles', 'overhead', 'floor' (the skin alone: the cheapest frame).
    mesh : str
        'sphere', 'teapot', 'bunny', or 'uv_sphere:SEGMENTS:RINGS'.
    width, height : int
    params : FurParams
    blur : {'none', 'full', 'edges'}
    blur_radius : float, optional
        Pixels (3 sigma); None: the renderer's default for the mode and size.
    naive : bool
        The naive-pyrender baseline instead of furscene.
    naive_layout : {'nodes', 'primitives'}
        The baseline's layout (:data:`NAIVE`, :data:`NAIVE_FIXED`).
    references : tuple of str
        'converged' (same opacity), 'converged-both' (both opacity modes),
        'groundtruth' (the sphere's CPU references); empty: timing only.
    look_away : bool
        Turn the camera away from the object (per-frame overhead).
    frames : int
        Timed frames after the warm-up frame.
    objects : int
        Copies of the mesh in one scene (:func:`.scale.multi_object_scene`, the same pixels in all);
        1: the mesh alone, framed as usual.
    """

    group: str
    mesh: str
    width: int
    height: int
    params: FurParams = field(default_factory=FurParams)
    blur: str = "none"
    blur_radius: Optional[float] = None
    naive: bool = False
    naive_layout: str = "nodes"
    references: Tuple[str, ...] = ("converged",)
    look_away: bool = False
    frames: int = 5
    objects: int = 1

    def __post_init__(self):
        if self.blur not in BLURS:
            raise ValueError(f"blur must be one of {', '.join(BLURS)}, got {self.blur!r}")
        if self.naive_layout not in ("nodes", "primitives"):
            raise ValueError(f"naive_layout must be 'nodes' or 'primitives', got {self.naive_layout!r}")
        if self.objects < 1:
            raise ValueError(f"objects must be >= 1, got {self.objects}")
        if self.frames < 1:
            raise ValueError(f"frames must be >= 1, got {self.frames}")

    @property
    def method(self) -> str:
        if self.naive:
            return NAIVE_FIXED if self.naive_layout == "primitives" else NAIVE
        if self.params.draw == "march" and self.params.march_slabs > 1:
            # its own method: the calibrated march curves and time model stay the one-slab march's
            return f"furscene-march-s{self.params.march_slabs}"
        return f"furscene-{self.params.draw}"

    @property
    def options(self) -> dict:
        """Non-default fur parameters (but layers and draw, which have their columns) and the blur."""
        default = FurParams()
        out = {k: v for k, v in self.params.as_dict().items()
               if k not in ("layers", "draw") and v != getattr(default, k)}
        # the quality curves key on these: always present
        out.update(opacity=self.params.opacity_mode, aa=self.params.aa, silhouette=self.params.silhouette,
                   blur=self.blur, pattern=self.params.pattern)
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in out.items()}

    def label(self) -> str:
        m = (f"naive-{self.naive_layout}" if self.naive else self.params.draw)
        if not self.naive and self.params.draw == "march" and self.params.march_slabs > 1:
            m += f"/{self.params.march_slabs} slabs"
        extra = [self.params.opacity_mode]
        if self.params.silhouette != "none":
            extra.append(self.params.silhouette)
        if self.blur != "none":
            extra.append(f"blur={self.blur}")
        if not self.params.aa:
            extra.append("no-aa")
        if self.params.pattern != "report":
            extra.append(self.params.pattern)
        where = f"{self.objects} x {self.mesh}" if self.objects > 1 else self.mesh
        return f"{where} {self.width}x{self.height} {m} N={self.params.layers} {' '.join(extra)}"


@dataclass
class Plan:
    """What :func:`run` measures.

    ``rows`` are measured against references; ``scaling`` and
    ``overhead`` are timing only; ``memory`` names the meshes whose peak
    resident memory is measured, each in its own process, at
    ``memory_size`` with ``memory_layers`` (:mod:`.memory`). ``groundtruth_spp`` and
    ``groundtruth_steps`` are the CPU ground truth's rays per pixel and
    volume steps.
    """

    name: str
    rows: List[Config]
    scaling: List[Config] = field(default_factory=list)
    overhead: List[Config] = field(default_factory=list)
    memory: List[str] = field(default_factory=list)
    memory_size: Tuple[int, int] = (640, 480)
    memory_layers: int = 30
    reference_layers: int = REFERENCE_LAYERS
    reference_supersample: int = REFERENCE_SUPERSAMPLE
    convergence: bool = True
    groundtruth_spp: int = 1
    groundtruth_steps: int = 256
    notes: List[str] = field(default_factory=list)
    breakdown: bool = True
    """Time each row pass by pass too (``row['breakdown']``); off where only the error is wanted."""


def _fp(**kw) -> FurParams:
    # the plans were calibrated with anti-aliasing on as the base
    # configuration (the no-aa rows switch it off); FurParams' own default
    # is off since the 640x480 measurement in docs/edges.json
    kw.setdefault("aa", True)
    # and on the report's function (FurParams' default is the strand pattern):
    # the strand pattern has rows of its own, _strand_rows
    kw.setdefault("pattern", "report")
    # and each row's layers are the layers drawn (the curves and times are per layer count)
    kw.setdefault("grazing_boost", 1.0)
    return FurParams(**kw)


def _strand_rows(meshes, size, layers, opacities=("volume", "report")) -> List[Config]:
    """The strand pattern's error against its own converged reference, instanced, march and the
    march in 3 slabs."""
    return [Config("strands", mesh, *size, _fp(layers=n, draw=draw, opacity=opacity, pattern="strands",
                                               march_slabs=slabs))
            for mesh in meshes for draw, slabs in (("instanced", 1), ("march", 1), ("march", 3))
            for opacity in opacities for n in layers]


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


SCALE_MESH = "uv_sphere:16:8"
"""The small object of the scale rows (224 triangles: the per-object cost, not its vertices)."""


def _scale_objects(counts, layers_list, draws, size, frames) -> List[Config]:
    """Frame time against the number of furry objects covering the same pixels (group 'scale-objects')."""
    return [Config("scale-objects", SCALE_MESH, *size, _fp(layers=n, draw=draw), references=(), frames=frames,
                   objects=k)
            for draw in draws for n in layers_list for k in counts]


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


def _naive_rows(size, layers) -> List[Config]:
    """The naive baseline in both layouts, against both opacity modes' converged references, and
    furscene's cheapest frame at that size (the skin alone, no fur: group 'floor'), which bounds the
    speed-up any fur could reach against them."""
    return [Config("naive", "sphere", *size, _fp(layers=n), naive=True, naive_layout=layout,
                   references=("converged-both",))
            for n in layers for layout in ("nodes", "primitives")] + [
        Config("floor", "sphere", *size, _fp(layers=1), references=())]


def _report_rows(size, references) -> List[Config]:
    """The report's configuration: sphere, 30 layers, wind, noise, a silhouette fix, blur on.

    As the report: no anti-aliasing. Every silhouette fix and blur with 30
    layers, the march in one and in 6 slabs (``--preset report``'s), and the march with 32 and 40
    layers (fins, full blur): its time grows slowly with N, so this shows what a few more of its
    layers buy.
    """
    rows = [Config("report", "sphere", *size, _fp(layers=30, draw=draw, silhouette=sil, aa=False,
                                                  march_slabs=slabs), blur=blur, references=references)
            for draw, slabs in (("instanced", 1), ("march", 1), ("march", 6))
            for sil in ("polygon", "fins") for blur in ("full", "edges")]
    rows += [Config("report", "sphere", *size, _fp(layers=n, draw="march", silhouette="fins", aa=False),
                    blur="full", references=references) for n in (32, 40)]
    return rows


def plan_quick() -> Plan:
    """A subset that runs in minutes on 2 llvmpipe cores (timings: docs/NOTES.md, eval).

    Error rows at 160x120 (sphere and teapot; the bunny only at N = 16):
    instanced and march, both opacity modes, N = 4, 8, 16, 30, 64; options
    one at a time at N = 16 (fins, polygon, full and edge blur, no aa);
    naive-pyrender in both layouts at N = 8, 16, 30, and at 640x480 at N = 8
    and 30 beside furscene's rows there (instanced and march, both opacity
    modes, N = 4, 8, 16, 30: group 'naive-compare'); the CPU ground truth at 160x120 (volume,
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
    rows += _naive_rows(S, (8, 16, 30))
    # at the report's size too: the speed-up a user's quick run shows, against rows of the same size
    rows += _naive_rows((640, 480), (8, 30))
    for draw in ("instanced", "march"):
        for opacity in ("volume", "report"):
            for n in (4, 8, 16, 30):
                rows.append(Config("naive-compare", "sphere", 640, 480, _fp(layers=n, draw=draw, opacity=opacity),
                                   frames=3))
    for draw in ("instanced", "march"):
        for n in Ns:
            rows.append(Config("lod", "sphere", 80, 60, _fp(layers=n, draw=draw, opacity="volume")))
    rows += _strand_rows(["sphere"], S, Ns, opacities=("volume",))
    rows += [c for c in _report_rows(S, ("converged",)) if c.params.silhouette == "polygon"]
    rows += [c for c in _report_rows((640, 480), ()) if c.params.silhouette == "polygon" and c.blur == "full"]
    scaling = _scaling(S, (1, 4, 16, 64, 256), ((320, 240), (640, 480), (1280, 720)),
                       ((32, 16), (100, 50), (316, 158)), 8, 8, S, frames=3)
    scaling += _scale_objects((1, 10, 100), (8, 64), ("instanced",), (640, 480), frames=3)
    overhead = _overhead((1, 16, 64, 256), ["uv_sphere:8:4"], frames=5)
    notes.append("quick: error rows at 160x120; the report's configuration timed at 640x480, its error "
                 "measured at 160x120; scaling with 3 timed frames")
    memory = meshes + bmeshes + ["uv_sphere:316:158"]
    return Plan("quick", rows, scaling, overhead, memory=memory, notes=notes)


def plan_full() -> Plan:
    """The full benchmark (about half an hour on 2 llvmpipe cores).

    At 640x480: sphere, teapot and bunny; instanced and march; N = 4, 8, 16,
    30, 64, 128; both opacity modes with default options; with
    ``opacity='volume'`` every combination of silhouette (polygon on the
    sphere only), blur and aa, at every N on the sphere and at N = 8, 30, 64
    on the teapot and the bunny; draw='layers' on the sphere. The sphere
    against the CPU ground truth at 320x240 with 2x2 rays per pixel.
    naive-pyrender in both layouts at N = 8, 16, 30. Level-of-detail curves at 80x60 and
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
    rows += _naive_rows(M, (8, 16, 30))
    for size in ((80, 60), (160, 120)):
        for draw in ("instanced", "march"):
            for n in LAYERS:
                rows.append(Config("lod", "sphere", *size, _fp(layers=n, draw=draw, opacity="volume")))
    rows += _strand_rows(meshes, M, LAYERS)
    rows += _report_rows(M, ("converged",))
    scaling = _scaling((640, 480), (1, 2, 4, 8, 16, 32, 64, 128, 256),
                       ((320, 240), (640, 480), (960, 720), (1280, 960), (1920, 1080)),
                       ((32, 16), (72, 36), (100, 50), (224, 112), (316, 158), (708, 354), (1000, 501)),
                       30, 8, (320, 240), frames=5)
    scaling += _scale_objects((1, 10, 100), (8, 30, 64), ("instanced", "march"), (640, 480), frames=5)
    overhead = _overhead((1, 4, 16, 64, 256), ["uv_sphere:8:4", "sphere"], frames=5)
    memory = meshes + ["uv_sphere:316:158", "uv_sphere:1000:501"]
    return Plan("full", rows, scaling, overhead, memory=memory, groundtruth_spp=4, notes=notes)


def _curve_rows(mesh: str, size, layers, sphere: bool, default_look_only: bool = False) -> List[Config]:
    """The error curves of one mesh at one size, the configurations :func:`furscene.eval.quality.candidates`
    chooses among for the strand default and the report's pattern (group 'curves', one timed frame).

    Strands (their own 'auto' opacity, volume): instanced and the one-slab march, no silhouette fix
    and fins (and the polygon on the sphere); the march in 3 slabs; each blur; the report's opacity;
    all with aa off (the analytic anti-aliasing is the report function's: strands filter their own,
    aa on draws the same image). The report's pattern (its 'auto' opacity, report): instanced and
    march, aa off and on. ``default_look_only``: the strands with their own opacity only.
    """
    def cfg(pattern, draw="instanced", aa=False, sil="none", blur="none", slabs=1, opacity="auto"):
        return [Config("curves", mesh, *size, _fp(layers=n, draw=draw, aa=aa, silhouette=sil, pattern=pattern,
                                                 march_slabs=slabs, opacity=opacity), blur=blur, frames=1)
                for n in layers]

    sils = ("none", "fins", "polygon") if sphere else ("none", "fins")
    rows: List[Config] = []
    for draw in ("instanced", "march"):
        for sil in sils:
            rows += cfg("strands", draw, sil=sil)
        for blur in ("full", "edges"):
            rows += cfg("strands", draw, blur=blur)
        if not default_look_only:
            rows += cfg("strands", draw, opacity="report")
    rows += cfg("strands", "march", slabs=3)
    for aa in (False, True) if not default_look_only else ():
        for draw in ("instanced", "march"):
            rows += cfg("report", draw, aa)
    return rows


def plan_curves(meshes: Sequence[str] = ("sphere", "teapot"), patterns: Optional[Sequence[str]] = None,
                convergence: bool = True) -> Plan:
    """The error curves shipped in ``assets/quality_curves.json`` (``furscene bench --curves``).

    ``meshes`` and ``patterns`` (None: both) select a part of them, e.g. the rows a change to one mesh's
    images made stale (``docs/remeasure_curves.py``); ``convergence`` off skips the references'
    convergence checks.

    :func:`_curve_rows` on the sphere and the teapot at 160x120 and, for the strands with their own
    opacity (the default look), at 320x240 (the cross-validated margin steps between them), N = 4, 8,
    16, 30, 64: 260 rows and 8 references, about half an hour at load average 10 to 15 on 2 cores
    (docs/quality.md). Larger sizes use the 320x240 curves (a smaller object's error is the larger);
    640x480 is left out: each of its 256-layer, 4x4-supersampled references takes about a quarter
    of an hour here. Each row is drawn once for its image: the frame times of this plan are not a
    time model (the calibration keeps the time model it starts from,
    :func:`furscene.eval.quality.build_curves`).
    """
    Ns = (4, 8, 16, 30, 64)
    rows: List[Config] = []
    for size in ((160, 120), (320, 240)):
        for mesh in meshes:
            rows += _curve_rows(mesh, size, Ns, sphere=mesh == "sphere", default_look_only=size[0] > 160)
    if patterns is not None:
        rows = [c for c in rows if c.params.pattern in patterns]
    return Plan("curves", rows, breakdown=False, convergence=convergence,
                notes=["curves: error curves only (one frame per row); the time model is the calibration's "
                       "it started from"])


TIME_PATTERNS = (("report", "auto"), ("strands", "auto"))
"""The looks :func:`plan_times` times in pairs: each pattern with its own ('auto') opacity."""


def plan_times(sizes=((160, 120), (320, 240), (640, 480)), layers=(4, 8, 16, 30, 64),
               meshes=("sphere", "teapot"), draws=(("instanced", 1), ("march", 1), ("march", 3), ("march", 6)),
               frames: int = 5) -> Plan:
    """Frame times of each pattern and slab count (``furscene bench --times``), timed in pairs.

    For every mesh, size, N and draw path (the march in 1, 3 and 6 slabs), the report's pattern and
    the strands are timed one right after the other (:data:`TIME_PATTERNS`, anti-aliasing off, the
    default), so each pair shares the machine's load: the ratio of the two is what
    :func:`furscene.eval.timemodel.fit_time_keys` fits a pattern's and slab count's cost from, against
    the calibration's fitted time model (kept as it is). No references (timing only); the march in K
    slabs only at N >= K.
    """
    rows: List[Config] = []
    for mesh in meshes:
        for size in sizes:
            for n in layers:
                for draw, slabs in draws:
                    if slabs > n:
                        continue
                    for pattern, opacity in TIME_PATTERNS:
                        rows.append(Config("times", mesh, *size, _fp(layers=n, draw=draw, march_slabs=slabs,
                                                                     pattern=pattern, opacity=opacity, aa=False),
                                           references=(), frames=frames))
    return Plan("times", rows, breakdown=False,
                notes=["times: frame times only, each pattern's row right after the report's at the same mesh, "
                       "size, N and draw path; the error curves and the time model are the calibration's it "
                       "started from"])


def plan_tiny() -> Plan:
    """Two configurations at 64x48 and cheap references: the smoke test's plan."""
    S = (64, 48)
    rows = [Config("layers", "sphere", *S, _fp(layers=4, draw="instanced", opacity="volume"),
                   references=("converged", "groundtruth")),
            Config("layers", "sphere", *S, _fp(layers=4, draw="march", opacity="volume"), blur="full")]
    rows += [dataclasses.replace(c, frames=2) for c in _naive_rows(S, (2,))]
    scaling = [Config("scaling-layers", "sphere", *S, _fp(layers=n, draw="march"), references=(), frames=2)
               for n in (2, 4)]
    scaling += _scale_objects((1, 3), (2, 4), ("instanced",), S, frames=2)
    overhead = [Config("overhead", "uv_sphere:8:4", *S, _fp(layers=n), references=(), look_away=away, frames=2)
                for away in (True, False) for n in (2, 8)]
    return Plan("tiny", rows, scaling, overhead, memory=["uv_sphere:8:4"], memory_size=S, memory_layers=4,
                reference_layers=16, reference_supersample=2,
                groundtruth_steps=32, notes=["tiny: smoke-test plan, references 16 layers x ss2"])



def load_mesh(key: str):
    """A plan's mesh by its key: 'sphere', 'teapot', 'bunny' or 'uv_sphere:SEGMENTS:RINGS'."""
    from ...geometry.loading import load_mesh as _load
    from ...geometry.primitives import uv_sphere

    if key.startswith("uv_sphere:"):
        _, s, r = key.split(":")
        return uv_sphere(1.0, int(s), int(r))
    return _load(str(BUNNY_PATH) if key == "bunny" else key)

