"""Load the glTF memory bombs of tests/test_hostile_files.py under a 500 MB address-space cap.

    python docs/measure_gltf_bombs.py [CHECKOUT]     # CHECKOUT: whose furscene loads them (default: this one)

Builds each bomb (a few hundred bytes that declare 1e8..4e8 elements), loads
them all in one fresh process with RLIMIT_AS capped, and prints per file the
time load_mesh took and its one-line answer, then the process's peak RSS.
Pointing CHECKOUT at an older checkout shows what it did with the same files.
"""
from __future__ import annotations

import importlib.util
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def main(argv) -> int:
    sys.path.insert(0, str(ROOT))
    spec = importlib.util.spec_from_file_location("hostile", ROOT / "tests" / "test_hostile_files.py")
    bombs = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bombs)
    root = argv[0] if argv else str(ROOT)
    with tempfile.TemporaryDirectory() as d:
        paths = []
        for name, (data, _) in bombs._bombs().items():
            (Path(d) / name).write_bytes(data)
            paths.append(str(Path(d) / name))
        env = {**os.environ, "PYTHONPATH": root, "OPENBLAS_NUM_THREADS": "1"}
        env.pop("FURSCENE_MAX_FACES", None)
        p = subprocess.run([sys.executable, "-c", bombs._LOADER.format(limit=bombs.MEMORY_LIMIT), *paths],
                           env=env, capture_output=True, text=True, cwd=d, check=False)
        if p.returncode:
            print(p.stderr[-2000:])
            return 1
        for key, got in json.loads(p.stdout.strip().splitlines()[-1]).items():
            if isinstance(got, dict):
                said = got.get("error", f"loaded {got.get('loaded')} faces").split("': ", 1)[-1]
                print(f"{Path(key).name:22s} {got['seconds'] * 1e3:8.2f} ms  {said[:100]}")
            else:
                print(f"{key}: {got:.0f}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
