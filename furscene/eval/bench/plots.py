"""The benchmark's figures: frame time against error (Pareto), scaling, convergence (matplotlib, Agg)."""
from __future__ import annotations

import math
from pathlib import Path
from typing import List, Sequence, Tuple

import numpy as np

from .plans import NAIVE, NAIVE_FIXED, NAIVE_METHODS
from .summary import _default_opts, _ok

__all__ = ["pareto_front", "plot_pareto", "plot_scaling", "plot_convergence"]


_COLORS = {"furscene-instanced": "tab:blue", "furscene-march": "tab:orange", "furscene-layers": "tab:green",
           NAIVE: "tab:red", NAIVE_FIXED: "tab:brown"}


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
            and r["method"] not in NAIVE_METHODS and _default_opts(r)]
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

