"""What ``bench.json`` says: least-squares fits, the README's summary figures, the markdown tables.

Pure functions of the measured rows (no rendering): :func:`finish` in
:mod:`.runner` calls them again on a finished run.
"""
from __future__ import annotations

from typing import Dict, List, Optional, Sequence

import numpy as np

from .plans import NAIVE_FIXED, NAIVE_METHODS, load_mesh

__all__ = ["fill_fur_space", "fit_line", "scaling_fits", "overhead_fits", "scale_objects", "summarize",
           "format_table", "format_summary"]


def fill_fur_space(rows: Sequence[dict]) -> None:
    """Rows of runs from before ``fur_space`` was recorded: derived from the mesh (when it loads)."""
    from ...geometry.meshdata import mesh_fur_space

    spaces: Dict[str, Optional[str]] = {}
    for r in rows:
        key = r.get("mesh")
        if "fur_space" in r or not key:
            continue
        if key not in spaces:
            try:
                spaces[key] = mesh_fur_space(load_mesh(key))
            except Exception:  # the bunny absent here: its rows keep the 'uv' default
                spaces[key] = None
        if spaces[key] is not None:
            r["fur_space"] = spaces[key]

def fit_line(x, y) -> dict:
    """Least-squares ``y = a + b x`` with its r^2."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    if len(x) < 2 or np.ptp(x) == 0:
        return {"a": float(np.mean(y)) if len(y) else 0.0, "b": 0.0, "r2": 0.0}
    b, a = np.polyfit(x, y, 1)
    res = y - (a + b * x)
    tot = float(np.sum((y - y.mean()) ** 2))
    return {"a": float(a), "b": float(b), "r2": float(1.0 - np.sum(res ** 2) / tot) if tot > 0 else 1.0}

def scaling_fits(rows: List[dict]) -> dict:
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
            d[method] = {"x": x, "ms": ms, "fit": fit_line(x, ms)}
        if d:
            out[axis] = d
    return out


def overhead_fits(rows: List[dict]) -> dict:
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
                                  "fit": fit_line(x, [r["ms_median"] for r in rs]),
                                  "fit_thread_cpu": fit_line(x, [r["thread_cpu_ms_median"] for r in rs])}
    return fits


def scale_objects(rows: List[dict]) -> dict:
    """Frame time and draw() CPU against the object count, and the CPU slope per layer per object.

    ``{method: {"rows": [{objects, layers, ms_median, cpu_ms, cpu_ms_per_object}],
    "cpu_ms_per_layer_per_object": {objects: slope}}}``; the slope is the least-squares one of the
    draw() CPU time over N at each count, divided by the count (about 0 when no Python work
    grows with the layers).
    """
    out: Dict[str, dict] = {}
    for r in _ok(rows):
        if r.get("group") != "scale-objects":
            continue
        out.setdefault(r["method"], {"rows": []})["rows"].append(
            {"objects": r["objects"], "layers": r["layers"], "ms_median": r["ms_median"],
             "cpu_ms": r["draw_thread_cpu_ms_median"], "cpu_ms_per_object": r["draw_thread_cpu_ms_per_object"]})
    for d in out.values():
        d["rows"].sort(key=lambda e: (e["objects"], e["layers"]))
        slopes = {}
        for k in sorted({e["objects"] for e in d["rows"]}):
            es = [e for e in d["rows"] if e["objects"] == k]
            if len({e["layers"] for e in es}) >= 2:
                slopes[str(k)] = fit_line([e["layers"] for e in es], [e["cpu_ms"] for e in es])["b"] / k
        d["cpu_ms_per_layer_per_object"] = slopes
    return out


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
    for nv in (r for r in rows if r["method"] in NAIVE_METHODS and r.get("errors")):
        same = [r for r in rows if r["method"] not in NAIVE_METHODS and r["mesh"] == nv["mesh"]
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
        entry = {"method": nv["method"], "layout": "primitives" if nv["method"] == NAIVE_FIXED else "nodes",
                 "layers": nv["layers"], "size": f"{nv['width']}x{nv['height']}", "naive_ms": nv["ms_median"],
                 "naive_flip": {k: v["flip"] for k, v in nv["errors"].items()}}
        if best is not None:
            entry.update(best_method=best["method"], best_layers=best["layers"], best_options=best["options"],
                         best_ms=best["ms_median"], best_flip=best["flip"], best_reference=best["reference"],
                         speedup_equal_error=nv["ms_median"] / best["ms_median"])
        entry["speedup_equal_layers"] = {r["method"]: nv["ms_median"] / r["ms_median"] for r in equal_n}
        floor = [r for r in rows if r["group"] == "floor" and (r["width"], r["height"]) == (nv["width"], nv["height"])]
        if floor:
            # no furscene frame is cheaper than the skin alone: the most any fur could gain here
            entry.update(floor_ms=floor[0]["ms_median"], speedup_ceiling=nv["ms_median"] / floor[0]["ms_median"])
        naive.append(entry)
    s["naive"] = naive
    # the figure to quote: against the fixed layout (the nodes layout's order, and so its error, is undefined)
    s["speedup_vs_naive_primitives"] = [
        {"layers": e["layers"], "size": e["size"], "speedup_equal_error": e.get("speedup_equal_error"),
         "speedup_ceiling": e.get("speedup_ceiling")}
        for e in naive if e["layout"] == "primitives"]
    thirty = []
    for r in rows:
        if r["mesh"] == "sphere" and r["layers"] == 30 and r["method"] not in NAIVE_METHODS and _default_opts(r) \
                and r.get("errors"):
            thirty.append({"method": r["method"], "opacity": r["options"]["opacity"],
                           "size": f"{r['width']}x{r['height']}",
                           "errors": {k: {"flip": v["flip"], "rmse": v["rmse"]} for k, v in r["errors"].items()}})
    s["thirty_shells"] = thirty
    s["scale_objects"] = scale_objects(result.get("scaling", {}).get("rows", []))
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
        layout = n.get("layout", "nodes")
        what = "fixed shell order" if layout == "primitives" else "undefined shell order"
        text = f"naive-pyrender ({layout}, {what}) N={n['layers']} {n['size']}: {n['naive_ms']:.1f} ms"
        if "best_ms" in n:
            text += (f"; fastest furscene at equal or lower error: {n['best_method']} N={n['best_layers']} "
                     f"({_opts_text(n['best_options'])}) {n['best_ms']:.1f} ms, FLIP {n['best_flip']:.4f} "
                     f"vs {n['naive_flip'][n['best_reference']]:.4f}: {n['speedup_equal_error']:.1f}x")
        if n["speedup_equal_layers"]:
            text += "; same N: " + ", ".join(f"{k} {v:.1f}x" for k, v in n["speedup_equal_layers"].items())
        lines.append(text)
    quoted = [e for e in s.get("speedup_vs_naive_primitives", []) if e["speedup_equal_error"] is not None]
    if quoted:
        lines.append("speed-up at equal or lower error against naive-pyrender's fixed order (primitives): "
                     + ", ".join(f"N={e['layers']} {e['size']} {e['speedup_equal_error']:.1f}x" for e in quoted))
    for t in s["thirty_shells"]:
        errs = ", ".join(f"{k}: FLIP {v['flip']:.4f}" for k, v in t["errors"].items())
        lines.append(f"30 shells, sphere {t['size']} {t['method']} {t['opacity']}: {errs}")
    if s["overhead_slope_ms_per_layer"]:
        lines.append("per-frame overhead slope (ms per layer): " + ", ".join(
            f"{k} {v:+.4f} (thread CPU {s['overhead_thread_cpu_slope_ms_per_layer'][k]:+.4f})"
            for k, v in s["overhead_slope_ms_per_layer"].items()))
    for method, d in s.get("scale_objects", {}).items():
        lines.append(f"{method}, objects covering the same pixels: " + ", ".join(
            f"{e['objects']} x N={e['layers']} {e['ms_median']:.1f} ms (draw CPU {e['cpu_ms_per_object']:.3f} ms/object)"
            for e in d["rows"]))
        if d["cpu_ms_per_layer_per_object"]:
            lines.append(f"{method}: draw CPU slope per layer per object: " + ", ".join(
                f"{k} objects {v * 1e3:+.2f} us" for k, v in d["cpu_ms_per_layer_per_object"].items()))
    for m in result.get("memory", []):
        if m.get("error"):
            lines.append(f"memory {m['mesh']}: failed: {m['error']}")
            continue
        p = m["peak_mb"]
        lines.append(f"memory {m['mesh']} ({m['faces']} faces, {m['layers']} layers, own process): peak RSS "
                     + ", ".join(f"{k} {v:.0f}" for k, v in p.items() if k != "start")
                     + f" MB; the frame beyond the context {p['read'] - p['context']:.0f} MB, "
                       f"its GPU buffers {m['buffer_mb']:.1f} MB")
    for name, ref in result["references"].items():
        for k, e in ref.get("convergence", {}).items():
            lines.append(f"reference {name}: {k} FLIP {e['flip']:.4f}, RMSE {e['rmse']:.4f}")
    return "\n".join(lines)

