"""The submitting thread's share of a frame: vertex invocations and the draw calls' CPU time.

    LP_NUM_THREADS=0 PYTHONPATH=. python3 docs/measure_submit.py [MESH] [FRAMES]

The CLI's default scene of MESH (default ``sphere``) at 640x480. Prints one JSON line: the frame's
vertex-stage invocations (``GL_VERTEX_SHADER_INVOCATIONS``, a pipeline-statistics query: llvmpipe
shades a draw's vertices in short runs, so a vertex shared by two runs counts twice), the vertices the
fur draws hold (layers x vertices), and the CPU time (``time.process_time``) spent inside
``glDrawElementsInstanced`` (llvmpipe's vertex stage, clipping, triangle setup and binning, on the calling
thread) and inside ``glReadPixels`` (the rasterisation; with ``LP_NUM_THREADS=0`` it runs there too), ms
a frame over FRAMES frames after two warm-up frames. Runs in older trees too (4f1e546: its scene is
built from ``load_mesh``). Used in docs/look.md (Frame cost: the submitting thread).
"""
from __future__ import annotations

import ctypes
import json
import os
import sys
import time

GL_VERTEX_SHADER_INVOCATIONS = 0x82F0


def _scene(name, w, h):
    from furscene.fur.params import FurParams
    from furscene.render.scene import default_scene
    try:
        from furscene.app.cli import load_posable
        from furscene.eval.renderers import make_renderer
        mesh, _ = load_posable(name, None)
        renderer = make_renderer(w, h)
    except ImportError:          # an older tree
        from furscene.eval.lod import default_lod
        from furscene.geometry.loading import load_mesh
        from furscene.render.renderer import OffscreenRenderer
        mesh = load_mesh(name)
        renderer = OffscreenRenderer(w, h, lod=default_lod())
    scene, fur = default_scene(mesh, FurParams(), w, h, bg_color=(0, 0, 0, 0))
    return renderer, scene, fur


def main(argv):
    from OpenGL import GL

    name = argv[0] if argv else "sphere"
    frames = int(argv[1]) if len(argv) > 1 else 5
    renderer, scene, fur = _scene(name, 640, 480)
    with renderer as r:
        r.render_rgba(scene, time=0.0)
        r.render_rgba(scene, time=1 / 30)
        query = GL.glGenQueries(1)
        query = int(query[0]) if hasattr(query, "__len__") else int(query)
        GL.glBeginQuery(GL_VERTEX_SHADER_INVOCATIONS, query)
        r.render_rgba(scene, time=2 / 30)
        if hasattr(r, "activate"):
            r.activate()
        GL.glEndQuery(GL_VERTEX_SHADER_INVOCATIONS)
        out = GL.GLuint(0)
        GL.glGetQueryObjectuiv(query, GL.GL_QUERY_RESULT, ctypes.byref(out))
        spent = {"glDrawElementsInstanced": 0.0, "glReadPixels": 0.0}
        for fn in spent:
            original = getattr(GL, fn)

            def timed(*args, _f=original, _n=fn, **kw):
                t = time.process_time()
                try:
                    return _f(*args, **kw)
                finally:
                    spent[_n] += time.process_time() - t
            setattr(GL, fn, timed)
        for k in range(frames):
            r.render_rgba(scene, time=(3 + k) / 30)
    print(json.dumps({"mesh": name, "vertex_invocations": int(out.value),
                      "layer_vertices": int(fur.n_layers * fur.mesh_data.n_vertices),
                      "draw_cpu_ms": round(spent["glDrawElementsInstanced"] * 1e3 / frames, 1),
                      "raster_cpu_ms": round(spent["glReadPixels"] * 1e3 / frames, 1),
                      "load": round(os.getloadavg()[0], 2)}))


if __name__ == "__main__":
    main(sys.argv[1:])
