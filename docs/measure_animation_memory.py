"""Peak memory of writing an animation: N frames of W x H into a GIF or WebP (no GL).

    python docs/measure_animation_memory.py [--frames 300] [--size 640x480] [--format gif]

Each format runs in a fresh Python process (so the peak is its own); frames
are made from smooth colour and noise that moves, about as compressible as
fur. Prints one JSON line per format: the peak RSS (``ru_maxrss``) before the
writer is made, after it, and the seconds taken. Run it with PYTHONPATH set to
the checkout to measure.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile

_CHILD = r"""
import json, resource, sys, time
import numpy as np
from furscene.io.animation import AnimationWriter
frames, w, h, path = int(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3]), sys.argv[4]
rng = np.random.default_rng(0)
y, x = np.mgrid[0:h, 0:w] / max(w, h)
base = np.stack([x, y, 0.5 * (x + y), np.ones_like(x)], axis=2).astype(np.float32)
noise = rng.random((h, w + frames), np.float32)
peak = lambda: resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
before = peak()
t0 = time.perf_counter()
writer = AnimationWriter(path, 30)
for k in range(frames):
    img = base.copy()
    img[..., :3] *= 0.6 + 0.4 * noise[:, k:k + w, None]
    writer.append(img)
writer.close()
print(json.dumps({"format": path.rsplit(".", 1)[1], "frames": frames, "size": f"{w}x{h}",
                  "peak_rss_mb_before": round(before, 1), "peak_rss_mb": round(peak(), 1),
                  "seconds": round(time.perf_counter() - t0, 2), "file_mb": round(__import__("os").path.getsize(path) / 1e6, 2)}))
"""


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=300)
    ap.add_argument("--size", default="640x480")
    ap.add_argument("--format", action="append", choices=["gif", "webp", "mp4"])
    args = ap.parse_args(argv)
    w, h = (int(v) for v in args.size.lower().split("x"))
    with tempfile.TemporaryDirectory() as d:
        for fmt in args.format or ["gif", "webp"]:
            p = subprocess.run([sys.executable, "-c", _CHILD, str(args.frames), str(w), str(h),
                                os.path.join(d, f"a.{fmt}")], capture_output=True, text=True, check=False)
            print(p.stdout.strip() or p.stderr.strip()[-500:])
    return 0


if __name__ == "__main__":
    sys.exit(main())
