"""Re-measure a part of the shipped error curves and merge it into them.

When a change alters one mesh's or one pattern's images (the strands' spacing following the local hair
scale changed the teapot's strands, not the sphere's), only those rows of ``furscene bench --curves``
are stale. This runs ``plan_curves(meshes, patterns)``, replaces those rows (same group, method, mesh,
size, N and options) and their references in ``docs/quality/bench.json``, notes the run there, and
rebuilds ``assets/quality_curves.json`` from the merged rows with the shipped time model kept
(``quality.build_curves(..., time_from=shipped)``: mesh factors and the margin are recomputed).

    PYTHONPATH=. python3 docs/remeasure_curves.py --meshes teapot --patterns strands --out /tmp/curves-teapot

``--no-merge`` measures and prints each row's FLIP beside the stored one without changing anything
(a control: rows a change should have left alone).
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

BENCH = ROOT / "docs" / "quality" / "bench.json"
ASSET = ROOT / "assets" / "quality_curves.json"


def _identity(row: dict) -> str:
    return json.dumps([row.get("group"), row.get("method"), row.get("mesh"), row.get("width"), row.get("height"),
                       row.get("layers"), row.get("options")], sort_keys=True)


def merge(old: dict, new: dict, note: str) -> dict:
    """``old``'s rows and references with ``new``'s in place of the same ones (and any new ones added)."""
    fresh = {_identity(r): r for r in new["rows"]}
    rows = [fresh.pop(_identity(r), r) for r in old["rows"]]
    rows += list(fresh.values())
    refs = dict(old.get("references", {}), **new.get("references", {}))
    return dict(old, rows=rows, references=refs, notes=list(old.get("notes", [])) + [note])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--meshes", default="teapot", help="comma-separated plan meshes (default teapot)")
    ap.add_argument("--patterns", default="strands", help="comma-separated patterns, or 'all' (default strands)")
    ap.add_argument("--sizes", default="all", help="comma-separated WxH of the plan's sizes, or 'all'")
    ap.add_argument("--default-look", action="store_true",
                    help="only the rows of each pattern's own ('auto') opacity")
    ap.add_argument("--out", required=True, help="folder for this run's bench.json")
    ap.add_argument("--no-merge", action="store_true", help="only print the new FLIP beside the stored one")
    ap.add_argument("--convergence", action="store_true", help="also the references' convergence checks")
    args = ap.parse_args(argv)

    from furscene.eval import quality
    from furscene.eval.bench import runner
    from furscene.eval.bench.plans import plan_curves

    patterns = None if args.patterns == "all" else tuple(args.patterns.split(","))
    plan = plan_curves(tuple(args.meshes.split(",")), patterns, convergence=args.convergence)
    if args.sizes != "all":
        sizes = {tuple(int(v) for v in s.split("x")) for s in args.sizes.split(",")}
        plan.rows = [c for c in plan.rows if (c.width, c.height) in sizes]
    if args.default_look:
        plan.rows = [c for c in plan.rows if c.params.opacity == "auto"]
    load0 = os.getloadavg()
    result = runner.run(plan, args.out, echo=lambda s: None)
    old = json.loads(BENCH.read_text())
    stored = {_identity(r): r for r in old["rows"]}
    for r in result["rows"]:
        s = stored.get(_identity(r))
        before = f"{s['flip']:.4f}" if s and s.get("flip") is not None else "-"
        print(f"{r['mesh']} {r['width']}x{r['height']} {r['method']} {r['options'].get('pattern')} "
              f"{r['options'].get('opacity')} {r['options'].get('silhouette')} {r['options'].get('blur')} "
              f"N={r['layers']}: FLIP {before} -> {r['flip']:.4f}")
    if args.no_merge:
        return 0
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True,
                            text=True).stdout.strip()
    note = (f"re-measured by docs/remeasure_curves.py --meshes {args.meshes} --patterns {args.patterns} "
            f"--sizes {args.sizes}{' --default-look' if args.default_look else ''} on {commit}: {len(result['rows'])} rows, {result['seconds']:.0f} s, load "
            f"average {load0[0]:.1f} at the start, {result['machine']['load_average_end'][0]:.1f} at the end")
    merged = merge(old, result, note)
    BENCH.write_text(json.dumps(merged, indent=1))
    shipped = quality.load_curves(ASSET)
    doc = quality.build_curves(merged, time_from=shipped)
    ASSET.write_text(json.dumps(doc, indent=1))
    print(note)
    print(f"mesh factors: { {m: round(f['factor'], 3) for m, f in doc['mesh_factors'].items()} }, "
          f"margin {doc['error_margin']['factor']:.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
