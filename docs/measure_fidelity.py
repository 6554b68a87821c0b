"""Measure how true the fur is to the asset (docs/fidelity.md).

    PYTHONPATH=. python docs/measure_fidelity.py

Prints, for the stand-in assets of tests/asset_builders.py: the fur's mean displayed luminance over
pyrender's plain render of the same GLB under the same light and camera, and their hue gap (where the
asset's chroma is over 0.1), with the defaults, white tints and no shadow; the yellow share of a maroon
cap's fur (specks); the hairs per chart of a character-like atlas and the uv/solid hair count on a
textured cube; the fringe around a thin leg in units of its radius; the pixels --preset report covers
beyond the fur's reach on the teapot; a glowing box's colour ratio with and without its emissive
colour; the hairs per area and the pattern frequency on a thin plank over a thick cube; the seams:
image gradient energy along the teapot's and a flat two-chart sheet's chart boundaries over that nearby
(uv fur, and solid fur as the control), and the hair frequency at the sphere's pole over its
equator's. Run with an older checkout on PYTHONPATH for the "before" column (the parts it lacks are
skipped).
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
    from diagnostics import guard_hairs_resolved
    checker_box(subdiv=2).export(tmp / "cube.glb")
    cube = furscene.load_mesh(str(tmp / "cube.glb"))
    hairs = {space: guard_hairs_resolved(gl, cube, space) for space in ("uv", "solid")}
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

    extras(gl, tmp)


def _shot(gl, mesh, params, eye, target, yfov=35.0, size=400, layer=None, ortho=None):
    import pyrender

    from furscene.render.scene import add_fur, look_at
    scene = pyrender.Scene(bg_color=(0.0, 0.0, 0.0, 0.0), ambient_light=(0.2, 0.2, 0.2))
    add_fur(scene, mesh, params)
    cam = pyrender.OrthographicCamera(xmag=ortho, ymag=ortho, znear=0.01, zfar=50.0) if ortho else \
        pyrender.PerspectiveCamera(yfov=np.radians(yfov), aspectRatio=1.0)
    eye, target = np.asarray(eye, float), np.asarray(target, float)
    scene.add(cam, pose=look_at(eye, target))
    scene.add(pyrender.DirectionalLight(intensity=3.0), pose=look_at(eye + (1.0, 1.5, 0.0), target))
    gl.resize(size, size)
    if layer is None:
        return gl.render_rgba(scene)
    from diagnostics import layer_only
    with layer_only(gl, layer):
        return gl.render_rgba(scene)


def _seam_pixels(mesh, eye, target, yfov, size):
    """Pixels on the chart boundaries (edges between faces of different UV charts) that face the camera."""
    from furscene.geometry.offsets import location_groups
    from furscene.geometry.uvspread import uv_charts
    from furscene.render.scene import look_at
    labels, _ = uv_charts(mesh.positions, mesh.uvs, mesh.faces)
    loc = location_groups(mesh.positions)
    edges = {}
    for fi, tri in enumerate(mesh.faces):
        for a, b in ((0, 1), (1, 2), (2, 0)):
            edges.setdefault(tuple(sorted((loc[tri[a]], loc[tri[b]]))), []).append((fi, tri[a], tri[b]))
    p = mesh.positions
    fn = np.cross(p[mesh.faces[:, 1]] - p[mesh.faces[:, 0]], p[mesh.faces[:, 2]] - p[mesh.faces[:, 0]])
    fn /= np.linalg.norm(fn, axis=1, keepdims=True) + 1e-30
    V = np.linalg.inv(look_at(np.asarray(eye, float), np.asarray(target, float)))
    f = 1.0 / np.tan(np.radians(yfov) / 2)
    out = np.zeros((size, size), bool)
    for lst in edges.values():
        if len(lst) != 2 or labels[lst[0][0]] == labels[lst[1][0]]:
            continue
        (fa, a, b), fb = lst[0], lst[1][0]
        v = np.asarray(eye, float) - (p[a] + p[b]) / 2
        v /= np.linalg.norm(v)
        if fn[fa] @ v < 0.3 or fn[fb] @ v < 0.3:
            continue
        t = np.linspace(0.0, 1.0, 40)[:, None]
        q = (p[a] * (1 - t) + p[b] * t) @ V[:3, :3].T + V[:3, 3]
        xy = np.round(np.stack([(0.5 + 0.5 * f * q[:, 0] / -q[:, 2]) * size,
                                (0.5 - 0.5 * f * q[:, 1] / -q[:, 2]) * size], 1)).astype(int)
        ok = (xy >= 0).all(axis=1) & (xy < size).all(axis=1)
        out[xy[ok, 1], xy[ok, 0]] = True
    return out


def _seam_energy(img, seam):
    """Mean squared luminance gradient (sigma 1 px) within 1.5 px of the seam over that 4-10 px from it."""
    from scipy import ndimage
    lum = img[..., :3] @ np.array([0.2126, 0.7152, 0.0722])
    g = ndimage.gaussian_gradient_magnitude(lum, 1.0) ** 2
    on = ndimage.binary_erosion(img[..., 3] > 0.95, iterations=6)
    d = ndimage.distance_transform_edt(~seam)
    return float(g[on & (d <= 1.5)].mean() / g[on & (d >= 4) & (d <= 10)].mean())


def _frequency(a):
    """Mean spatial frequency of an image's power spectrum (cycles a pixel): the hair pattern's fineness."""
    power = np.abs(np.fft.fft2(a - a.mean())) ** 2
    f = np.fft.fftfreq(a.shape[0])
    fr = np.hypot(*np.meshgrid(f, f))
    return float((power * fr).sum() / max(power.sum(), 1e-30))


def extras(gl, tmp):
    import test_fidelity as tf
    try:
        from asset_builders import emissive_box
        for kw in ({}, {"emissive": "off"}):
            plain, furry = tf.plain_and_furry(gl, emissive_box(), FurParams(**kw), tmp / "glow.glb")
            print(f"glowing box {kw or 'defaults'}: luminance ratio fur / plain "
                  f"{tf._luminance(furry) / tf._luminance(plain):.3f}, hue gap {tf._hue_gap(plain, furry):.1f}")
    except (ImportError, TypeError, furscene.fur.params.ParameterError):
        pass
    try:
        import test_hair_scale as th
        from asset_builders import box_and_plank
        mesh = furscene.load_mesh(box_and_plank(plank_half=0.04))
        p = FurParams(wind=False, lean=0.0, undercoat_density=0.0, jitter_layers=False, layers=16)
        thick = th._hairs_seen_from_above(gl, mesh, p, -1.0, 0.8)
        thin = th._hairs_seen_from_above(gl, mesh, p, 1.0, 0.04)
        print(f"thin plank over thick cube: hairs per area {thin[0]:.0f} / {thick[0]:.0f} = {thin[0] / thick[0]:.2f}, "
              f"pattern frequency ratio {thin[1] / thick[1]:.2f}")
    except (ImportError, AttributeError):
        pass
    from asset_builders import two_chart_sheet
    tp = furscene.load_mesh("teapot")
    sheet = furscene.load_mesh(two_chart_sheet())
    for name, mesh, eye, target in (
            ("teapot front", tp, (0.0, 1.2 * tp.radius, 2.4 * tp.radius), tp.center),
            ("teapot side", tp, (2.4 * tp.radius, 1.0 * tp.radius, 0.3 * tp.radius), tp.center),
            ("two-chart sheet", sheet, (0.0, 0.0, 2.2), (0.0, 0.0, 0.0))):
        seam = _seam_pixels(mesh, eye, target, 35.0, 400)
        e = {sp: _seam_energy(_shot(gl, mesh, FurParams(fur_space=sp, wind=False), eye, target), seam)
             for sp in ("uv", "solid")}
        print(f"seam gradient energy, {name}: uv {e['uv']:.3f}, solid (control) {e['solid']:.3f}")
    sph = furscene.load_mesh("sphere")
    for sp in ("uv", "solid"):
        p = FurParams(fur_space=sp, wind=False, lean=0.0, undercoat_density=0.0, jitter_layers=False, layers=16)
        pole = _shot(gl, sph, p, (0.0, 5.0, 0.001), (0.0, 0.0, 0.0), ortho=0.3, size=256, layer=2)[..., 3]
        side = _shot(gl, sph, p, (0.0, 0.0, 5.0), (0.0, 0.0, 0.0), ortho=0.3, size=256, layer=2)[..., 3]
        print(f"sphere, {sp} fur: hair frequency at the pole over the equator's {_frequency(pole) / _frequency(side):.2f}")


if __name__ == "__main__":
    main()
