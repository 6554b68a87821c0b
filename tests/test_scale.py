"""Many furry objects: the Python work of a frame does not grow with the layers.

Counted, not timed: the Python calls (``sys.setprofile``) of one ``draw()`` of
three furry objects are the same at 4 and at 32 layers; the shells are one
instanced call per object whatever N is, so any per-layer loop in Python shows
up here as 28 calls per object.
"""
from __future__ import annotations

import sys

import numpy as np

from furscene.fur.params import FurParams
from furscene.geometry.primitives import uv_sphere


def _calls_per_frame(renderer, scene) -> int:
    for _ in range(2):               # warm: programs, buffers, LOD and uniform caches
        renderer.draw(scene, 0.0)
    count = [0]

    def prof(frame, event, arg):
        if event in ("call", "c_call"):
            count[0] += 1

    sys.setprofile(prof)
    try:
        renderer.draw(scene, 0.0)
    finally:
        sys.setprofile(None)
    renderer.finish()
    return count[0]


def test_python_calls_per_frame_do_not_grow_with_layers(gl):
    from furscene.eval.bench.scale import multi_object_scene

    gl.resize(16, 12)
    mesh = uv_sphere(1.0, 8, 4)
    # pairs on the same side of the undercoat split (render/passes.py undercoat_layers): from
    # UNDERCOAT_SPLIT_MIN_LAYERS layers above the undercoat's reach its shells draw with a second program,
    # one draw more per object whatever the layer count -- a constant, not Python work per layer
    from furscene.render.passes import undercoat_layers
    pairs = ((4, 6), (32, 128))
    for pair in pairs:
        assert len({undercoat_layers(FurParams(layers=n), n) < n for n in pair}) == 1, pair
        counts = {n: _calls_per_frame(gl, multi_object_scene(mesh, FurParams(layers=n), 3, 16, 12)[0])
                  for n in pair}
        assert counts[pair[0]] == counts[pair[1]], counts


def test_multi_object_scene_covers_about_the_same_pixels(gl):
    from furscene.eval.bench.scale import multi_object_scene

    gl.resize(64, 48)
    mesh = uv_sphere()
    covered = {}
    for k in (1, 10, 100):
        scene, nodes = multi_object_scene(mesh, FurParams(layers=4, length=0.0), k, 64, 48)
        assert len(nodes) == k
        gl.draw(scene, 0.0)
        gl.finish()
        covered[k] = float((gl.read()[..., 3] > 0.5).mean())
    # the same total area of disc: pi/4 of the square the objects share (pixel edges make it vary)
    for k, c in covered.items():
        assert 0.5 * covered[1] < c < 1.5 * covered[1], covered
    assert np.isfinite(list(covered.values())).all()
