#!/bin/bash
# CPU seconds (user + sys) and wall clock of a rerun of a done batch, interleaved, mean of 5:
# the interpreter alone, the full path (the CLI: imports, every line parsed) and the entry point's
# rerun (furscene batch: the standard library alone). Run it on a batch that is done:
#     docs/measure_rerun_cpu.sh MANIFEST.jsonl OUT_DIR
set -e
cd "$(dirname "$0")/.."
export PYTHONPATH="$PWD"
M="$1"; O="$2"
uptime
for i in 1 2 3 4 5; do
  /usr/bin/time -f "interpreter %U %S %e" python3 -c pass
  /usr/bin/time -f "full-path %U %S %e" python3 -m furscene.app.cli batch "$M" --out "$O" --workers 1 --quiet
  /usr/bin/time -f "rerun %U %S %e" python3 -m furscene batch "$M" --out "$O" --workers 1 --quiet
done 2>&1 | awk '{cpu[$1] += $2 + $3; wall[$1] += $4; n[$1]++}
  END {for (k in n) printf "%-12s cpu %.3f s  wall %.3f s  (mean of %d)\n", k, cpu[k] / n[k], wall[k] / n[k], n[k]}'
uptime
