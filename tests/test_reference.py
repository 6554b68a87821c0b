"""The one converged reference (furscene.eval.reference) and the one size check (furscene.fur.sizes)."""
from __future__ import annotations

import numpy as np
import pytest

from furscene.eval.reference import REFERENCE_LAYERS, REFERENCE_SUPERSAMPLE, converged_reference
from furscene.fur.params import FurParams, ParameterError
from furscene.geometry.primitives import uv_sphere


def test_converged_reference_is_the_bench_recipe(gl):
    """On a tiny scene, the function's image equals the bench's old recipe, pixel for pixel, and the
    scene's parameters and the renderer's blur come back as they were."""
    from furscene.render.scene import default_scene

    w, h = 32, 24
    gl.resize(w, h)
    row = FurParams(layers=8, draw="march", silhouette="fins", aa=False, opacity="volume", lod_error=0.0)
    # the old recipe (bench.py's reference_params and _converged), written out
    old_scene, _ = default_scene(uv_sphere(), row.replace(layers=256, draw="instanced", silhouette="none",
                                                          aa=True), w, h)
    old = gl.render_rgba(old_scene, 0.0, supersample=4)
    scene, fur = default_scene(uv_sphere(), row, w, h)
    gl.blur = "full"
    try:
        new = converged_reference(gl, scene, 0.0)
        assert gl.blur == "full"
    finally:
        gl.blur = "none"
    assert (REFERENCE_LAYERS, REFERENCE_SUPERSAMPLE) == (256, 4)
    assert new.shape == (h, w, 4) and np.all(np.isfinite(new))
    np.testing.assert_array_equal(new, old)
    assert fur.params == row and fur.n_layers == 8


def test_converged_reference_refuses_what_would_change_it(gl):
    from furscene.render.offscreen import OffscreenRenderer
    from furscene.render.scene import default_scene

    scene, _ = default_scene(uv_sphere(), FurParams(layers=4), 16, 12)
    with OffscreenRenderer(16, 12, msaa=0, color_format="rgba16f") as half:
        with pytest.raises(ValueError, match="needs a renderer with msaa=0 and color_format='rgba32f', "
                                             "got msaa=0, color_format='rgba16f'"):
            converged_reference(half, scene)
    gl.activate()
    import pyrender

    with pytest.raises(ValueError, match="no furry object"):
        converged_reference(gl, pyrender.Scene())


@pytest.mark.parametrize("size, message", [((20000, 10), "width must be <= 16384 \\(the GL limit\\), got 20000"),
                                           ((True, 10), "width must be an integer, got True"),
                                           ((10, 0), "height must be >= 1, got 0")])
def test_one_size_check_everywhere(size, message):
    """The renderer's limits hold for every caller that takes an image size (the copies in the
    quality module and the baseline accepted 20000 pixels wide)."""
    from furscene.eval import quality
    from furscene.eval.baseline import build_naive_scene
    from furscene.fur.sizes import check_size

    sphere = uv_sphere()
    for call in (lambda: check_size(*size), lambda: quality.projected_radius_px(sphere, *size),
                 lambda: quality.covered_pixels(sphere, *size),
                 lambda: build_naive_scene(sphere, FurParams(layers=2), *size)):
        with pytest.raises(ParameterError, match=message):
            call()
