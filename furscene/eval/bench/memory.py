"""Peak resident memory of rendering one mesh, at each stage, in a fresh process per mesh.

A process's peak only grows, so the benchmark's own rows cannot say what
one mesh costs; :func:`measure_memory` runs ``python -m
furscene.eval.bench.memory MESH W H N`` and reads the child's peak after each
stage: imports, GL context, ``load_mesh`` (parsing, normals, tangents), the
first frame (upload and draw) and read-back. ``buffer_mb`` is what the GPU
buffers need: 52 bytes a vertex for the shells' attributes, 12 a face for
the indices.
"""
from __future__ import annotations

import json
import os
import resource
import subprocess
import sys
from typing import Optional

__all__ = ["measure_memory", "SHELL_VERTEX_BYTES"]

SHELL_VERTEX_BYTES = 4 * (3 + 3 + 4 + 2 + 1)
"""float32 position, normal, tangent (xyzw), uv and curvature: the shells' vertex buffer."""


def _peak_mb() -> float:
    """This process's peak RSS: VmHWM (per address space, so it starts afresh at exec) where /proc has it.

    Linux carries ``ru_maxrss`` across ``execve``: a child started by a big process reports the
    parent's peak from its first line (the quick bench's 1.1 GB for every mesh).
    """
    try:
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0   # kB on Linux, bytes on macOS


def measure_memory(mesh: str, width: int, height: int, layers: int, timeout: float = 600.0) -> dict:
    """``{"mesh", "faces", "vertices", "buffer_mb", "peak_mb": {stage: MB}}`` or ``{"mesh", "error"}``."""
    cmd = [sys.executable, "-m", "furscene.eval.bench.memory", mesh, str(width), str(height), str(layers)]
    try:
        done = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=os.environ.copy())
    except subprocess.TimeoutExpired:
        return {"mesh": mesh, "error": f"timed out after {timeout:g} s"}
    if done.returncode != 0:
        tail = " ".join((done.stderr or "").strip().splitlines()[-1:]) or f"exit status {done.returncode}"
        return {"mesh": mesh, "error": tail}
    return json.loads(done.stdout.strip().splitlines()[-1])


def _child(mesh_key: str, width: int, height: int, layers: int) -> dict:
    peak = {"start": _peak_mb()}
    from ...fur.params import FurParams
    from ...render.scene import default_scene
    from ..renderers import make_renderer
    from .plans import load_mesh
    peak["imports"] = _peak_mb()
    r = make_renderer(width, height)
    peak["context"] = _peak_mb()
    mesh = load_mesh(mesh_key)
    peak["load"] = _peak_mb()
    scene, _ = default_scene(mesh, FurParams(layers=layers), width, height)
    r.draw(scene, 0.0)
    r.finish()
    peak["draw"] = _peak_mb()
    r.read()
    peak["read"] = _peak_mb()
    r.delete()
    return {"mesh": mesh_key, "faces": mesh.n_faces, "vertices": mesh.n_vertices, "layers": layers,
            "width": width, "height": height,
            "buffer_mb": (mesh.n_vertices * SHELL_VERTEX_BYTES + mesh.n_faces * 12) / 2 ** 20,
            "peak_mb": {k: round(v, 1) for k, v in peak.items()}}


def main(argv: Optional[list] = None) -> int:
    import warnings

    argv = sys.argv[1:] if argv is None else argv
    warnings.simplefilter("ignore")   # the parent reads one JSON line
    mesh, w, h, n = argv[0], int(argv[1]), int(argv[2]), int(argv[3])
    print(json.dumps(_child(mesh, w, h, n)))
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
