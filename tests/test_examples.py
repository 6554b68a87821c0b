"""The numbered examples run headless, as a user runs them, and make what they say."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from furscene.io.imageio import read_image

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def run_example(name, *args, cwd):
    env = {"PYOPENGL_PLATFORM": "egl", "PATH": "/usr/bin:/bin",
           "PYTHONPATH": str(EXAMPLES.parent)}
    import os

    env = {**os.environ, **env}
    proc = subprocess.run([sys.executable, str(EXAMPLES / name), *map(str, args)], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    return proc


def furry(img: np.ndarray) -> bool:
    """Hairs, not a smooth shape: strong pixel-to-pixel detail inside the object.

    The object is where the image differs from its corner (background)
    colour; a smoothly shaded mesh has neighbour differences near 0.003 at
    this size, the fur's hairs far above 0.01.
    """
    from scipy.ndimage import binary_erosion

    rgb = img[..., :3]
    obj = (np.abs(rgb - rgb[0, 0]).max(axis=2) > 0.02) & (img[..., 3] > 0.5)
    obj = binary_erosion(obj, iterations=3)
    lum = rgb.mean(axis=2)
    detail = np.abs(lum[:, 1:] - lum[:, :-1])[obj[:, 1:]]
    return obj.sum() > 200 and float(np.median(detail)) > 0.01


def test_01_sphere_png(tmp_path):
    run_example("01_sphere_png.py", tmp_path / "s.png", cwd=tmp_path)
    img = read_image(tmp_path / "s.png")
    assert img.shape == (480, 640, 4) and furry(img)


def test_02_scripted_scene(tmp_path):
    run_example("02_scripted_scene.py", tmp_path / "scene.png", cwd=tmp_path)
    img = read_image(tmp_path / "scene.png")
    assert img.shape == (480, 640, 4)
    sky = img[5, 320, :3]
    assert np.allclose(sky, img[5, 10, :3], atol=1e-6)    # plain background
    # the sphere, and the teapot's body: its whole box (210:360, 370:630) is mostly floor now that the
    # handle and spout have shorter hair (the asset's local scale): median detail 0.013 -> 0.0065 there,
    # while the body measures 0.046 before and after
    assert furry(img[100:330, 40:290]) and furry(img[230:350, 420:600])


def test_03_teapot_wind_frames(tmp_path):
    run_example("03_teapot_wind_frames.py", tmp_path / "w_%02d.png", 3, cwd=tmp_path)
    frames = [read_image(tmp_path / f"w_{k:02d}.png") for k in range(3)]
    assert all(furry(f) for f in frames)
    assert np.abs(frames[0] - frames[2]).mean() > 1e-3     # the wind moves the fur


def test_06_deforming_mesh(tmp_path):
    run_example("06_deforming_mesh.py", tmp_path / "d_%02d.png", 4, cwd=tmp_path)
    frames = [read_image(tmp_path / f"d_{k:02d}.png") for k in range(4)]
    assert all(furry(f) for f in frames)
    assert np.abs(frames[0] - frames[2]).mean() > 1e-3     # the surface moves


def test_06_deforming_mesh_plays_a_gltf_animation(tmp_path):
    from rig_builders import bending_cylinder

    glb = bending_cylinder(tmp_path / "c.glb")
    run_example("06_deforming_mesh.py", tmp_path / "g_%02d.png", 3, glb, "BendLinear", cwd=tmp_path)
    frames = [read_image(tmp_path / f"g_{k:02d}.png") for k in range(3)]
    assert np.abs(frames[0] - frames[2]).mean() > 1e-3     # the elbow bends


def test_furry_check_rejects_a_smooth_mesh(gl):
    """Control: the check above can fail (a bare, untilted skin is not furry)."""
    from furscene.geometry.loading import load_mesh
    from furscene.fur.params import FurParams
    from furscene.render.scene import default_scene

    gl.resize(160, 120)
    # the report's skin untilted (the strand pattern's skin shows its roots' rounded normals)
    scene, _ = default_scene(load_mesh("sphere"), FurParams(pattern="report", layers=1, tilt=0.0), 160, 120,
                             bg_color=(0.1, 0.12, 0.15, 1.0))
    assert not furry(gl.render_rgba(scene))
    scene, _ = default_scene(load_mesh("sphere"), FurParams(), 160, 120, bg_color=(0.1, 0.12, 0.15, 1.0))
    assert furry(gl.render_rgba(scene))


def test_05_draw_paths(tmp_path):
    proc = run_example("05_draw_paths.py", tmp_path / "t", cwd=tmp_path)
    images = {k: read_image(tmp_path / f"t-{k}.png") for k in ("shells", "march", "slabs3")}
    assert all(img.shape == (480, 640, 4) and furry(img) for img in images.values())
    assert [line.split()[0] for line in proc.stdout.splitlines()] == ["shells", "march", "slabs3"]
    # the three paths draw the same fur, not the same pixels
    assert np.abs(images["march"] - images["slabs3"]).mean() > 1e-3
    assert np.abs(images["shells"] - images["slabs3"]).mean() < 0.05
