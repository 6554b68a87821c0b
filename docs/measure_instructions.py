"""Count the instructions of one frame (callgrind), a frame cost the machine's load does not change.

    LP_NUM_THREADS=0 PYTHONPATH=. valgrind --tool=callgrind --instr-atstart=no \\
        --callgrind-out-file=/tmp/cg.%p python3 docs/measure_instructions.py teapot 160x120 1

valgrind prints "Collected : N", the instructions of the frames asked for (after one frame to warm up:
the shaders compiled, the caches filled). The CLI's default scene (``furscene render MESH``) at WxH;
``key=value`` arguments (JSON values) set FurParams fields. ``LP_NUM_THREADS=0`` makes llvmpipe
rasterise in the counted thread. Instrumentation is switched on and off around the frames with
``callgrind_control``, so the import and the shader compilation (minutes under valgrind) are not
counted. Run with the interpreter itself (not a shell wrapper such as pyenv's shim: valgrind would count
the shell). Used in docs/fidelity.md (Cost).
"""
from __future__ import annotations

import json
import os
import subprocess
import sys


def main(argv):
    from furscene.app.cli import load_posable
    from furscene.eval.renderers import make_renderer
    from furscene.fur.params import FurParams
    from furscene.render.scene import default_scene

    mesh, size, frames = argv[0], argv[1], int(argv[2])
    kw = {k: json.loads(v) for k, v in (a.split("=", 1) for a in argv[3:])}
    w, h = map(int, size.split("x"))
    animated, _ = load_posable(mesh, None)
    with make_renderer(w, h) as r:
        scene, _ = default_scene(animated, FurParams(**kw), w, h, bg_color=(0, 0, 0, 0))
        r.render_rgba(scene, time=0.0)
        subprocess.run(["callgrind_control", "-i", "on", str(os.getpid())], check=True, capture_output=True)
        for k in range(frames):
            r.render_rgba(scene, time=k / 30.0)
        subprocess.run(["callgrind_control", "-i", "off", str(os.getpid())], check=True, capture_output=True)


if __name__ == "__main__":
    main(sys.argv[1:])
