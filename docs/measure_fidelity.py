"""Measure how true the fur is to the asset (docs/fidelity.md).

    PYTHONPATH=. python docs/measure_fidelity.py

Prints, for the stand-in assets of tests/asset_builders.py: the fur's mean displayed luminance over
pyrender's plain render of the same GLB under the same light and camera, and their hue gap (where the
asset's chroma is over 0.1), with the defaults, white tints and no shadow; the yellow share of a maroon
cap's fur (specks); the hairs per chart of a character-like atlas and the uv/solid hair count on a
textured cube; the fringe around a thin leg in units of its radius; the pixels --preset report covers
beyond the fur's reach on the teapot. Run with an older checkout on PYTHONPATH for the "before"
column (the parts it lacks are skipped).
"""
from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

import furscene  # noqa: E402
from furscene.fur.params import FurParams  # noqa: E402


class _GL:
    """The tests' renderer fixture, standing alone."""

    def __init__(self):
        object.__setattr__(self, "r", furscene.OffscreenRenderer(64, 48, msaa=0, color_format="rgba32f"))

    def __getattr__(self, name):
        return getattr(self.r, name)

    def __setattr__(self, name, value):
        setattr(self.r, name, value)


def main():
    import test_fidelity as tf
    gl = _GL()
    tmp = Path(tempfile.mkdtemp())
    print("colour: luminance ratio fur / plain, hue gap in degrees")
    for name, make in tf.ASSETS.items():
        for label, kw in (("defaults", {}), ("white tints", {"base_color": (1, 1, 1), "tip_color": (1, 1, 1)}),
                          ("no shadow", {"shadow": 0.0})):
            plain, furry = tf.plain_and_furry(gl, make(), FurParams(**kw), tmp / "a.glb")
            gap = tf._hue_gap(plain, furry) if np.ptp(plain) > 0.1 else float("nan")
            print(f"  {name:22s} {label:12s} {tf._luminance(furry) / tf._luminance(plain):.3f}  {gap:5.1f}")
    from asset_builders import bottle_like
    from furscene.render.scene import add_fur
    bottle_like(cap_only=True).export(tmp / "cap.glb")
    mesh = furscene.load_mesh(str(tmp / "cap.glb"))
    gl.resize(200, 200)
    for label, kw in (("blinn-phong, no wind", {"shading": "blinn-phong", "wind": False}), ("defaults", {})):
        share = [tf._yellow_share(gl.render_rgba(tf._scene(lambda s: add_fur(s, mesh, FurParams(**kw)), eye)))
                 for eye in ((0.0, 0.3, 1.2), (0.8, 0.8, 0.6), (0.0, 1.2, 0.2))]
        print(f"specks: yellow share of the maroon cap's fur ({label}): max {max(share):.2e}")
    try:
        import test_chart_spacing as tc
        from asset_builders import character_like
        m = furscene.load_mesh(character_like())
        if hasattr(m, "fur_uvs"):
            for label, uv in (("own UVs", m.uvs), ("fur UVs", m.fur_uvs)):
                f = tc._chart_frequency(m, uv, FurParams())
                print(f"charts: character-like atlas, {label}: hair frequency max/min over charts {f.max() / f.min():.2f}")
    except ImportError:
        pass
    from asset_builders import checker_box
    from diagnostics import layer_only
    checker_box(subdiv=2).export(tmp / "cube.glb")
    cube = furscene.load_mesh(str(tmp / "cube.glb"))
    gl.resize(192, 192)
    hairs = {}
    from scipy import ndimage
    for space in ("uv", "solid"):
        params = FurParams(fur_space=space, wind=False, layers=8, color_from="params")
        with layer_only(gl, 3):
            img = gl.render_rgba(tf._scene(lambda s: add_fur(s, cube, params), eye=(0.0, 0.0, 2.2)))
        hairs[space] = ndimage.label(img[56:136, 56:136, 3] > 0.3)[1]
    print(f"uv / solid on a textured cube: hairs resolved {hairs}")
    try:
        import test_hair_scale as th
        from asset_builders import sphere_with_rod
        rod = furscene.load_mesh(sphere_with_rod(rod_radius=0.04))
        for ls in (False, True):
            fringe, per_unit = th._fringe_px(gl, rod, FurParams(wind=False, local_scale=ls))
            print(f"fringe around a leg of radius 0.04 (local_scale={ls}): {fringe / (0.04 * per_unit):.2f} radii")
    except (ImportError, furscene.fur.params.ParameterError):
        pass
    from scipy import ndimage as nd
    from furscene.app.options import PRESETS
    from furscene.render.scene import default_scene
    preset = {k: v for k, v in PRESETS["report"].items() if k != "blur"}
    size = 160
    gl.resize(size, size)
    scene, fur = default_scene(furscene.load_mesh("teapot"), FurParams(**preset), size, size)
    img = gl.render_rgba(scene)
    length = fur.params.length
    fur.params = fur.params.replace(length=0.0)
    skin = gl.render_rgba(scene)[..., 3] > 0.5
    reach = int(np.ceil(length * 0.5 * np.count_nonzero(skin.any(axis=0)) * 1.5)) + 2
    stray = (img[..., 3] > 0.05) & ~nd.binary_dilation(skin, iterations=reach)
    print(f"--preset report on the teapot: {int(stray.sum())} pixels covered beyond the fur's reach ({size}^2 image)")


if __name__ == "__main__":
    main()
