"""Print the README's benchmark tables (Markdown) from a bench.json.

    python docs/bench_tables.py docs/bench/bench.json > /tmp/tables.md

Every figure comes from the file: nothing here measures or rounds beyond
the printed precision.
"""
from __future__ import annotations

import json
import sys
from collections import defaultdict

LAYERS = (4, 8, 16, 30, 64, 128)
METHODS = ("furscene-instanced", "furscene-march", "furscene-layers", "naive-pyrender")


def _ok(rows):
    return [r for r in rows if not r.get("error") and r.get("ms_median") is not None]


def _default(r) -> bool:
    # the 'layers' group is the benchmark's base configuration: no
    # silhouette fix, no blur, anti-aliasing on (bench.plans._fp)
    o = r["options"]
    return o.get("silhouette") == "none" and o.get("blur") == "none"


def header(d) -> str:
    m = d["machine"]
    la = lambda v: f"{v[0]:.1f}" if v else "?"
    return (f"Measured by `furscene bench` ({d['plan']} plan, {d.get('seconds', 0) / 60:.0f} min) on "
            f"{d['renderer']}, {m['cpu_count']} CPU cores (load average {la(m.get('load_average_start'))} "
            f"at the start, {la(m.get('load_average_end'))} at the end); wind and noise on, msaa off; "
            f"FLIP = mean FLIP against the converged reference (256 layers, supersample 4, anti-aliasing on, same opacity mode).")


def report_table(d) -> str:
    out = ["**The report's configuration** (sphere, opacity 'report', wind, noise, a silhouette fix, blur):", "",
           "| draw | layers | silhouette | blur | ms (median) | fps | FLIP |", "|---|---:|---|---|---:|---:|---:|"]
    for r in _ok(d["rows"]):
        if r["group"] != "report":
            continue
        o = r["options"]
        flip = f"{r['flip']:.4f}" if r.get("flip") is not None else ""
        out.append(f"| {r['method'].replace('furscene-', '')} | {r['layers']} | {o['silhouette']} | {o['blur']} "
                   f"| {r['ms_median']:.1f} | {r['fps']:.1f} | {flip} |")
    return "\n".join(out)


def mesh_table(d, mesh: str, size=(640, 480)) -> str:
    cells = defaultdict(dict)
    for r in _ok(d["rows"]):
        if r["mesh"] != mesh or (r["width"], r["height"]) != size or r["group"] not in ("layers", "naive"):
            continue
        if r["group"] == "layers" and not _default(r):
            continue
        key = (r["method"], r["options"].get("opacity", "report"))
        flip = r.get("flip")
        if r["group"] == "naive":
            flip = r["errors"].get(r["reference"], {}).get("flip", flip)
        cells[key][r["layers"]] = f"{r['ms_median']:.0f} / {flip:.3f}" if flip is not None else f"{r['ms_median']:.0f}"
    if not cells:
        return ""
    out = [f"**{mesh}, {size[0]}x{size[1]}, base options** (no silhouette fix, no blur, anti-aliasing on; "
           "naive-pyrender has none of these): median ms / FLIP", "",
           "| method | opacity | " + " | ".join(f"N={n}" for n in LAYERS) + " |",
           "|---|---|" + "---:|" * len(LAYERS)]
    for method in METHODS:
        for op in ("volume", "report"):
            if (method, op) in cells:
                row = cells[(method, op)]
                out.append(f"| {method} | {op} | " + " | ".join(row.get(n, "") for n in LAYERS) + " |")
    return "\n".join(out)


def groundtruth_table(d) -> str:
    cells = defaultdict(dict)
    size = None
    for r in _ok(d["rows"]):
        if r["group"] != "groundtruth":
            continue
        size = (r["width"], r["height"])
        for ref, e in r.get("errors", {}).items():
            name = ref.split("/")[0]
            if name == "groundtruth":
                name = "groundtruth-" + ref.split("/")[-1]
            cells[(r["method"], r["options"]["opacity"], name)][r["layers"]] = f"{e['flip']:.3f}"
    if not cells:
        return ""
    out = [f"**Against the CPU ground truth** (sphere, {size[0]}x{size[1]}): FLIP", "",
           "| method | opacity | reference | " + " | ".join(f"N={n}" for n in LAYERS) + " |",
           "|---|---|---|" + "---:|" * len(LAYERS)]
    for key in sorted(cells):
        out.append(f"| {key[0]} | {key[1]} | {key[2]} | " + " | ".join(cells[key].get(n, "") for n in LAYERS) + " |")
    return "\n".join(out)


def naive_lines(d) -> str:
    out = []
    for n in d["summary"]["naive"]:
        text = f"- naive-pyrender N={n['layers']} ({n['size']}): {n['naive_ms']:.0f} ms"
        if "best_ms" in n:
            o = n["best_options"]
            text += (f"; fastest furscene at equal or lower error: {n['best_method']} N={n['best_layers']} "
                     f"({o.get('opacity')}) {n['best_ms']:.1f} ms, FLIP {n['best_flip']:.3f} against "
                     f"{n['naive_flip'][n['best_reference']]:.3f}: **{n['speedup_equal_error']:.1f}x**")
        out.append(text)
    return "\n".join(out)


def naive_table(d) -> str:
    """Speed-up against both naive layouts, size by size and N by N (the README's quick-run table)."""
    by = {}
    for n in d["summary"]["naive"]:
        layout = n.get("layout", "primitives" if n.get("method", "").endswith("primitives") else "nodes")
        by[(n["size"], n["layers"], layout)] = n
    out = ["| size | N | naive fixed order: ms / FLIP | naive nodes: ms / FLIP | fastest furscene at <= the fixed "
           "order's FLIP | speed-up (fixed) | (nodes) | skin alone: ms, ceiling (fixed) |",
           "|---|---:|---:|---:|---|---:|---:|---:|"]
    keys = sorted({(k[0], k[1]) for k in by}, key=lambda k: (int(k[0].split("x")[0]), k[1]))
    for size, layers in keys:
        fixed, nodes = by.get((size, layers, "primitives")), by.get((size, layers, "nodes"))

        def cell(e):
            if e is None:
                return ""
            ref = e.get("best_reference") or next(iter(e["naive_flip"]))
            return f"{e['naive_ms']:.0f} / {e['naive_flip'][ref]:.3f}"

        best = ""
        if fixed is not None and "best_ms" in fixed:
            o = fixed["best_options"]
            slabs = o.get("march_slabs", 1)
            method = fixed["best_method"].replace("furscene-", "")
            best = (f"{method} N={fixed['best_layers']} {o.get('opacity')}{f' {slabs} slabs' if slabs > 1 else ''}, "
                    f"{fixed['best_ms']:.1f} ms, {fixed['best_flip']:.3f}")

        def ratio(e):
            return f"{e['speedup_equal_error']:.1f}x" if e is not None and "speedup_equal_error" in e else ""
        ceiling = (f"{fixed['floor_ms']:.1f} ms, {fixed['speedup_ceiling']:.1f}x"
                   if fixed is not None and "speedup_ceiling" in fixed else "")
        out.append(f"| {size} | {layers} | {cell(fixed)} | {cell(nodes)} | {best} | {ratio(fixed)} | {ratio(nodes)} "
                   f"| {ceiling} |")
    return "\n".join(out) if keys else ""


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 1:
        print("usage: python docs/bench_tables.py BENCH_JSON", file=sys.stderr)
        return 2
    with open(argv[0]) as fh:
        d = json.load(fh)
    parts = [header(d), report_table(d)]
    parts += [mesh_table(d, m) for m in ("sphere", "teapot", "bunny")]
    parts += [groundtruth_table(d), naive_lines(d), naive_table(d)]
    print("\n\n".join(p for p in parts if p))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
