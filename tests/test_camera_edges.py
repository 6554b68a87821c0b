"""Cameras where a user puts them: at the object's very centre, and up close to the fur."""
from __future__ import annotations

import numpy as np
import pytest
import trimesh

from furscene.fur.params import FurParams
from furscene.geometry.loading import load_mesh
from furscene.render.scene import default_scene, look_at

W, H = 48, 36


@pytest.mark.parametrize("silhouette", ["polygon", "fins", "none"])
def test_a_camera_exactly_at_the_centre_renders_a_finite_image(gl, silhouette):
    mesh = load_mesh(trimesh.creation.icosphere(subdivisions=2))     # its centre is exactly 0
    assert np.array_equal(mesh.center, np.zeros(3))
    scene, _ = default_scene(mesh, FurParams(layers=8, silhouette=silhouette), W, H)
    cam = scene.main_camera_node
    scene.set_pose(cam, np.eye(4))
    gl.resize(W, H)
    img = gl.render_rgba(scene)
    assert np.isfinite(img).all()


@pytest.mark.parametrize("distance", [2.0, 1.5, 1.2])
def test_the_default_camera_moved_up_close_still_sees_the_fur(gl, distance):
    mesh = load_mesh("sphere")
    scene, fur = default_scene(mesh, FurParams(layers=8), W, H)
    outer = mesh.radius * (1.0 + fur.params.length)
    assert distance > outer
    scene.set_pose(scene.main_camera_node, look_at(mesh.center + np.array([0.0, 0.0, distance]), mesh.center))
    gl.resize(W, H)
    img = gl.render_rgba(scene)
    # the view is filled by the sphere's front: nothing clipped away by the near plane
    assert (img[..., 3] > 0.5).mean() > 0.9
