"""Does `--budget-ms` land near its budget? The CLI as a user runs it, the strands and the report's pattern
interleaved, predicted beside measured, with the load average.

    PYTHONPATH=. python3 docs/measure_budget.py --budgets 50,100 --out docs/quality/budget.json

Each run is ``furscene render MESH --budget-ms T --stats --frames K`` (640x480 unless --size); the
predicted ms is the planner's ``furscene: quality:`` line, the measured the ``--stats`` median. The
report's pattern is the control: its time model was fitted on its own rows, so its measured /
predicted is what the machine's load does to any prediction, and the strands' ratio divided by it is
what is left of their pattern's cost.
"""
from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def run_one(mesh: str, budget: float, pattern: str, frames: int, size: str) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        cmd = [sys.executable, "-m", "furscene", "render", mesh, "--budget-ms", f"{budget:g}", "--stats",
               "--frames", str(frames), "--size", size, "-o", str(Path(tmp) / "f_%02d.png")]
        if pattern != "strands":
            cmd += ["--pattern", pattern]
        load = os.getloadavg()[0]
        p = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True,
                           env=dict(os.environ, PYTHONPATH=str(ROOT)))
    if p.returncode != 0:
        return {"mesh": mesh, "budget_ms": budget, "pattern": pattern, "error": p.stderr.strip().splitlines()[-1]}
    chosen = next(line for line in p.stderr.splitlines() if line.startswith("furscene: quality:"))
    predicted = float(re.search(r"predicted ([0-9.]+) ms", chosen).group(1))
    stats = json.loads(next(line for line in p.stdout.splitlines() if line.startswith("{")))
    notes = [line for line in p.stderr.splitlines() if line.startswith("furscene: note:")]
    return {"mesh": mesh, "budget_ms": budget, "pattern": pattern, "chosen": chosen.split(": ", 2)[2],
            "predicted_ms": predicted, "ms_median": stats["ms_median"], "ms_min": stats["ms_min"],
            "frames": frames, "size": size, "notes": notes, "load_average": [load, os.getloadavg()[0]]}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--mesh", default="sphere")
    ap.add_argument("--budgets", default="50,100")
    ap.add_argument("--patterns", default="strands,report")
    ap.add_argument("--frames", type=int, default=6)
    ap.add_argument("--size", default="640x480")
    ap.add_argument("--repeats", type=int, default=1)
    ap.add_argument("--out", default=None)
    args = ap.parse_args(argv)
    rows = []
    for _ in range(args.repeats):
        for budget in (float(b) for b in args.budgets.split(",")):
            for pattern in args.patterns.split(","):   # interleaved: each pair shares the load
                r = run_one(args.mesh, budget, pattern, args.frames, args.size)
                rows.append(r)
                print(json.dumps(r), flush=True)
    if args.out:
        Path(args.out).write_text(json.dumps({"command": " ".join(sys.argv), "rows": rows}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
