"""The report's silhouette polygon only where it fits: a sphere-like mesh; fins elsewhere."""
from __future__ import annotations

import numpy as np
import pytest
import trimesh

from furscene import load_mesh
from furscene.fur.params import FurParams
from furscene.geometry.shape import sphere_like


@pytest.mark.parametrize("make, want", [
    (lambda: load_mesh("sphere"), True),
    (lambda: load_mesh(trimesh.creation.icosphere(subdivisions=1)), True),
    (lambda: load_mesh("teapot"), False),
    (lambda: load_mesh(trimesh.creation.box()), False),          # round corners, flat faces
    (lambda: load_mesh(trimesh.creation.capsule(height=1.0, radius=0.5)), False),
])
def test_only_round_convex_meshes_are_sphere_like(make, want):
    mesh = make()
    assert sphere_like(mesh.positions, mesh.faces) is want
    assert mesh.sphere_like is want


def test_a_mesh_that_is_not_sphere_like_gets_fins_for_the_polygon():
    from furscene.render.scene import FurNode
    assert FurNode(load_mesh("sphere"), FurParams(silhouette="polygon")).silhouette == "polygon"
    assert FurNode(load_mesh("teapot"), FurParams(silhouette="polygon")).silhouette == "fins"
    assert FurNode(load_mesh("teapot"), FurParams(silhouette="none")).silhouette == "none"


def test_the_report_preset_on_the_teapot_covers_nothing_beyond_the_furs_reach(gl):
    from scipy import ndimage

    from furscene.app.options import PRESETS
    from furscene.render.scene import default_scene
    preset = {k: v for k, v in PRESETS["report"].items() if k != "blur"}
    mesh = load_mesh("teapot")
    PRESET_LENGTH = FurParams(**preset).length
    size = 160
    gl.resize(size, size)
    scene, fur = default_scene(mesh, FurParams(**preset), size, size)
    img = gl.render_rgba(scene)
    fur.params = fur.params.replace(length=0.0)     # the skin alone, same framing
    skin = gl.render_rgba(scene)[..., 3] > 0.5
    # the fur's reach on screen: its length over the mesh's radius, of the framed radius in pixels
    # (default_scene frames the fur's bounding sphere), plus 2 pixels of edge filtering
    framed_px = 0.5 * np.count_nonzero(skin.any(axis=0))
    reach = int(np.ceil(PRESET_LENGTH * framed_px * 1.5)) + 2
    near = ndimage.binary_dilation(skin, iterations=reach)
    stray = (img[..., 3] > 0.05) & ~near
    # measured: the polygon's ring at the bounding sphere left 1134 pixels (4 % of the image) covered far
    # from the teapot; with fins nothing
    assert stray.sum() == 0, int(stray.sum())
