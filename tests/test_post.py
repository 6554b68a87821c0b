"""The blur pass (furscene.render.post) against numpy, and against the converged fur.

- 'full' equals scipy's separable gaussian_filter1d (mode='nearest'), in
  linear light and in display space; a constant image stays constant;
  radius 0 is the identity, bit for bit;
- 'edges' equals its numpy model, leaves every object pixel and every pixel
  out of reach of the outline bit-identical, and changes the fringe;
- a NaN or inf texel never spreads, and nothing comes out non-finite;
- on a furry sphere, against the converged reference
  (:func:`furscene.eval.reference.converged_reference`), edge blur beats full blur over the whole image and
  lowers the silhouette-band error.

``python tests/test_post.py`` prints the FLIP table and the frame time of
each mode at 640x480 (20 applications each, glFinish).
"""
from __future__ import annotations

import os
import sys
import time
from pathlib import Path

os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
if __name__ == "__main__":  # run as a script from anywhere: the checkout's package
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402
import pytest  # noqa: E402
from scipy import ndimage  # noqa: E402

import furscene.render._gl_platform  # noqa: E402,F401
from OpenGL import GL  # noqa: E402

from furscene.io.imageio import display_from_linear, linear_from_display  # noqa: E402
from furscene.render.post import BlurPass, MAX_RADIUS, blur_taps, edge_profile, gaussian_weights  # noqa: E402

W, H = 64, 48


# ---------------------------------------------------------------- GL helpers
class Images:
    """Source colour + depth textures and an RGBA32F target, in the current context."""

    def __init__(self, color: np.ndarray, depth: np.ndarray | None = None):
        self.h, self.w = color.shape[:2]
        if depth is None:
            depth = np.ones((self.h, self.w), np.float32)
        self.color = self._texture(GL.GL_RGBA32F, GL.GL_RGBA, color)
        self.depth = self._texture(GL.GL_DEPTH_COMPONENT24, GL.GL_DEPTH_COMPONENT, depth)
        self.target = self._texture(GL.GL_RGBA32F, GL.GL_RGBA, None)
        self.fbo = GL.glGenFramebuffers(1)
        GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, self.fbo)
        GL.glFramebufferTexture2D(GL.GL_FRAMEBUFFER, GL.GL_COLOR_ATTACHMENT0, GL.GL_TEXTURE_2D,
                                  self.target, 0)
        assert GL.glCheckFramebufferStatus(GL.GL_FRAMEBUFFER) == GL.GL_FRAMEBUFFER_COMPLETE
        GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, 0)

    def _texture(self, internal, fmt, data):
        tid = GL.glGenTextures(1)
        GL.glBindTexture(GL.GL_TEXTURE_2D, tid)
        if data is not None:  # top row first -> GL's bottom row first
            data = np.ascontiguousarray(np.asarray(data, np.float32)[::-1])
        GL.glTexImage2D(GL.GL_TEXTURE_2D, 0, internal, self.w, self.h, 0, fmt, GL.GL_FLOAT, data)
        for p in (GL.GL_TEXTURE_MIN_FILTER, GL.GL_TEXTURE_MAG_FILTER):
            GL.glTexParameteri(GL.GL_TEXTURE_2D, p, GL.GL_NEAREST)
        GL.glBindTexture(GL.GL_TEXTURE_2D, 0)
        return tid

    def run(self, blur: BlurPass, mode: str, radius: float, **kw) -> np.ndarray:
        blur.apply(self.color, self.depth, self.w, self.h, mode, radius, self.fbo, **kw)
        return read_fbo(self.fbo, self.w, self.h)

    def delete(self):
        GL.glDeleteFramebuffers(1, [self.fbo])
        GL.glDeleteTextures([self.color, self.depth, self.target])


def read_fbo(fbo: int, w: int, h: int) -> np.ndarray:
    GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, fbo)
    GL.glPixelStorei(GL.GL_PACK_ALIGNMENT, 1)
    buf = GL.glReadPixels(0, 0, w, h, GL.GL_RGBA, GL.GL_FLOAT)
    GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, 0)
    return np.frombuffer(buf, np.float32).reshape(h, w, 4)[::-1].copy()


@pytest.fixture
def ctx(gl):
    gl.activate()
    made = []

    def images(color, depth=None):
        im = Images(color, depth)
        made.append(im)
        return im

    blur = BlurPass(gl.program_cache)
    yield blur, images
    for im in made:
        im.delete()
    blur.delete()


# ---------------------------------------------------------------- numpy models
def _shift(a: np.ndarray, k: int, axis: int) -> np.ndarray:
    """a at index i + k along axis, clamped to the edge."""
    n = a.shape[axis]
    return np.take(a, np.clip(np.arange(n) + k, 0, n - 1), axis=axis)


def scipy_blur(img: np.ndarray, radius: float, linear: bool) -> np.ndarray:
    x = linear_from_display(img.astype(np.float64)) if linear else img.astype(np.float64)
    s = radius / 3.0
    for axis in (1, 0):
        x = ndimage.gaussian_filter1d(x, s, axis=axis, mode="nearest", truncate=3.0)
    return display_from_linear(x) if linear else x


def model_first_axis(img: np.ndarray, radius: float, linear: bool) -> np.ndarray:
    """The pass along x: non-finite texels left out, weights renormalised."""
    w = gaussian_weights(radius)
    ok = np.isfinite(img).all(-1, keepdims=True)
    x = np.where(ok, img, 0.0).astype(np.float64)
    if linear:
        x = linear_from_display(x)
    acc, wsum = np.zeros_like(x), np.zeros(ok.shape)
    for k in range(-(len(w) - 1), len(w)):
        acc += w[abs(k)] * _shift(x * ok, k, 1)
        wsum += w[abs(k)] * _shift(ok, k, 1)
    return np.where(wsum > 0, acc / np.maximum(wsum, 1e-300), 0.0)


def model_full(img: np.ndarray, radius: float, linear: bool) -> np.ndarray:
    x = model_first_axis(img, radius, linear)
    x = ndimage.gaussian_filter1d(x, radius / 3.0, axis=0, mode="nearest", truncate=3.0)
    return display_from_linear(x) if linear else x


def model_edges(img, depth, radius, linear, background=(0, 0, 0, 0)):
    """furscene.render.post's 'edges' mode in numpy: (output, weight w)."""
    taps = blur_taps(radius)
    bg = depth >= 1.0
    outline = np.zeros_like(bg)
    for axis in (0, 1):
        for k in (-1, 1):
            outline |= bg != _shift(bg, k, axis)
    g = edge_profile(taps)
    m = np.zeros(bg.shape)
    for k in range(-taps, taps + 1):
        m = np.maximum(m, _shift(outline.astype(float), k, 1) * g[abs(k)])
    m2 = np.zeros(bg.shape)
    for k in range(-taps, taps + 1):
        m2 = np.maximum(m2, _shift(m, k, 0) * g[abs(k)])
    w = (m2 * bg)[..., None]
    blurred = ndimage.gaussian_filter1d(model_first_axis(img, radius, linear), radius / 3.0, axis=0,
                                        mode="nearest", truncate=3.0)
    sharp = np.where(np.isfinite(img).all(-1, keepdims=True), img, 0.0).astype(np.float64)
    B = np.asarray(background, np.float64)
    if linear:
        out = display_from_linear(fringe(linear_from_display(sharp), blurred, w, linear_from_display(B)))
    else:
        out = fringe(sharp, blurred, w, B)
    return np.where(w > 0, out, sharp), w[..., 0]


def fringe(s, b, w, B):
    """The shader's fringe(): (..., 4) colours, (..., 1) weight, (4,) background."""
    if B[3] < 1.0:
        a_s = np.clip((s[..., 3:] - B[3]) / (1 - B[3]), 0, 1)
        a_b = np.clip((b[..., 3:] - B[3]) / (1 - B[3]), 0, 1)
        P = s[..., :3] - (1 - a_s) * B[:3] + w * (b[..., :3] - (1 - a_b) * B[:3])
        a = a_s + w * a_b
        k = np.maximum(a, 1.0)
        P, a = P / k, a / k
        return np.concatenate([P + (1 - a) * B[:3], a + (1 - a) * B[3]], -1)
    return np.clip(s + w * (b - B), np.minimum(s, b), np.maximum(s, b))


def square_scene(seed: int = 0):
    """A textured square object (alpha 1, depth 0.5) on transparent black; it touches the right border."""
    rng = np.random.default_rng(seed)
    img = np.zeros((H, W, 4), np.float32)
    depth = np.ones((H, W), np.float32)
    img[12:36, 30:] = 1.0
    img[12:36, 30:, :3] = rng.uniform(0.2, 1.0, (24, W - 30, 3))
    depth[12:36, 30:] = 0.5
    return img, depth


# ---------------------------------------------------------------- pure numpy
def test_weights_match_scipy_kernel():
    for radius in (0.4, 1.0, 3.0, 7.5, MAX_RADIUS):
        w = gaussian_weights(radius)
        assert w[0] + 2 * w[1:].sum() == pytest.approx(1.0, abs=1e-12)
        impulse = np.zeros(2 * MAX_RADIUS + 3)
        impulse[MAX_RADIUS + 1] = 1.0
        s = ndimage.gaussian_filter1d(impulse, max(radius / 3.0, 1e-9), truncate=3.0)
        np.testing.assert_allclose(s[MAX_RADIUS + 1:MAX_RADIUS + 2 + blur_taps(radius)], w, atol=1e-12)
    assert blur_taps(0) == 0 and blur_taps(0.49) == 0 and blur_taps(3) == 3


@pytest.mark.parametrize("bad", [-1.0, MAX_RADIUS + 1, float("nan"), float("inf"), "3", True, None])
def test_bad_radius_raises(bad):
    with pytest.raises(ValueError, match="radius"):
        gaussian_weights(bad)


# ---------------------------------------------------------------- GL: full
@pytest.mark.parametrize("linear", [True, False])
@pytest.mark.parametrize("radius", [3.0, 7.5])
def test_full_matches_scipy(gl, ctx, linear, radius):
    blur, images = ctx
    blur.linear_light = linear
    img, depth = square_scene()
    out = images(img, depth).run(blur, "full", radius)
    np.testing.assert_allclose(out, scipy_blur(img, radius, linear), atol=1e-3)


def test_white_square_full_blur(gl, ctx):
    blur, images = ctx
    img = np.zeros((H, W, 4), np.float32)
    img[16:32, 20:44] = 1.0
    out = images(img).run(blur, "full", 6.0)
    np.testing.assert_allclose(out, scipy_blur(img, 6.0, True), atol=1e-3)
    # the step lies between columns 19 and 20: by symmetry their linear
    # values sum to 1; alpha is blurred as it is, colour in linear light
    assert out[24, 19, 3] + out[24, 20, 3] == pytest.approx(1.0, abs=1e-5)
    lin = linear_from_display(out[24, 19:21, :3].astype(np.float64))
    np.testing.assert_allclose(lin.sum(0), 1.0, atol=1e-5)
    assert out[24, 19, 0] > out[24, 19, 3] + 0.1  # display-encoded: brighter than linear


def test_constant_image_stays_constant(gl, ctx):
    blur, images = ctx
    c = np.array([0.3, 0.55, 0.8, 1.0], np.float32)
    img = np.broadcast_to(c, (H, W, 4)).copy()
    _, depth = square_scene()
    im = images(img, depth)
    # 'edges' over either fringe formula: opaque (c) and transparent background
    for mode, background in (("full", (0, 0, 0, 0)), ("edges", tuple(c)), ("edges", (0, 0, 0, 0))):
        out = im.run(blur, mode, 9.0, background=background)
        # float32 weight sums and the pow() decode/encode round trip: ~1e-7
        np.testing.assert_allclose(out, img, atol=2e-6, err_msg=f"{mode} {background}")


@pytest.mark.parametrize("mode", ["full", "edges"])
def test_radius_zero_is_identity(gl, ctx, mode):
    blur, images = ctx
    img, depth = square_scene(3)
    img[..., 3] = np.random.default_rng(1).uniform(0, 1, (H, W))
    out = images(img, depth).run(blur, mode, 0.0)
    np.testing.assert_array_equal(out, img)


# ---------------------------------------------------------------- GL: edges
def test_edges_matches_model(gl, ctx):
    blur, images = ctx
    img, depth = square_scene(2)
    radius = 5.0
    out = images(img, depth).run(blur, "edges", radius)
    expected, w = model_edges(img, depth, radius, linear=True)
    np.testing.assert_allclose(out, expected, atol=1e-3)
    # the fringe outside the outline gets the blurred object added
    assert np.all(out[12:36, 29, 3] > 0.2), out[12:36, 29, 3]
    assert np.all(out[11, 31:-1, 3] > 0.2) and np.all(out[36, 31:-1, 3] > 0.2)


def test_edges_leaves_object_and_far_pixels_identical(gl, ctx):
    blur, images = ctx
    img, depth = square_scene(4)
    img[:, :20] = np.random.default_rng(5).uniform(0, 1, (H, 20, 4))  # background texture too
    radius = 4.0
    out = images(img, depth).run(blur, "edges", radius)
    bg = depth >= 1.0
    outline = ndimage.binary_dilation(bg, iterations=1) & ndimage.binary_dilation(~bg, iterations=1)
    reach = ndimage.binary_dilation(outline, structure=np.ones((3, 3)), iterations=blur_taps(radius))
    keep = ~bg | ~reach
    assert keep.sum() > 0.7 * keep.size
    np.testing.assert_array_equal(out[keep], img[keep])
    assert (np.abs(out - img).max(-1) > 0.01)[~keep].mean() > 0.5


def test_opaque_background_gets_fur_added_not_background(gl, ctx):
    blur, images = ctx
    B = (0.1, 0.2, 0.4, 1.0)
    img, depth = square_scene(6)
    img[depth >= 1.0] = B
    out = images(img, depth).run(blur, "edges", 4.0, background=B)
    np.testing.assert_allclose(out, model_edges(img, depth, 4.0, True, B)[0], atol=1e-3)
    assert np.all(out[..., 3] == 1.0)
    far = np.zeros((H, W), bool)
    far[:, :20] = True
    np.testing.assert_array_equal(out[far], img[far])


# ---------------------------------------------------------------- GL: NaN
@pytest.mark.parametrize("mode", ["full", "edges"])
def test_nan_does_not_spread(gl, ctx, mode):
    blur, images = ctx
    img, depth = square_scene(7)
    bad = img.copy()
    bad[20, 40] = np.nan
    bad[30, 33, 1] = np.inf
    bad[13, 5, 0] = np.nan  # in the background, far from the object
    radius = 5.0
    out = images(bad, depth).run(blur, mode, radius)
    assert np.isfinite(out).all()
    expected = model_full(bad, radius, True) if mode == "full" else model_edges(bad, depth, radius, True)[0]
    np.testing.assert_allclose(out, expected, atol=1e-3)
    if mode == "edges":
        # a NaN pixel out of the blur's reach comes out 0, its neighbours untouched
        np.testing.assert_array_equal(out[13, 5], 0.0)
        np.testing.assert_array_equal(out[12:15, 3:8][[0, 2]], img[12:15, 3:8][[0, 2]])


# ---------------------------------------------------------------- GL: objects
def test_bad_arguments_raise(gl, ctx):
    blur, images = ctx
    im = images(*square_scene())
    with pytest.raises(ValueError, match="mode"):
        im.run(blur, "gauss", 3.0)
    with pytest.raises(ValueError, match="radius"):
        im.run(blur, "full", -2.0)
    with pytest.raises(ValueError, match="width"):
        blur.apply(im.color, im.depth, 0, H, "full", 3.0, im.fbo)
    with pytest.raises(ValueError, match="background"):
        im.run(blur, "edges", 3.0, background=(0, 0, 0))
    with pytest.raises(ValueError, match="gamma"):
        BlurPass(None, gamma=0.0)


def test_resize_reallocates_and_delete_frees(gl, ctx):
    blur, images = ctx
    assert blur.size is None and blur._tmp is None  # nothing made before use
    im = images(*square_scene())
    im.run(blur, "full", 3.0)
    assert blur._edges is None  # 'edges' textures only when that mode runs
    tmp = blur._tmp[0]
    small = images(np.zeros((24, 32, 4), np.float32))
    small.run(blur, "edges", 3.0)
    assert blur.size == (32, 24) and not GL.glIsTexture(tmp)
    names = [blur._tmp[0], *blur._edges[:2]]
    assert all(GL.glIsTexture(t) for t in names)
    compiles = gl.program_cache.compiles
    small.run(blur, "edges", 3.0)
    assert gl.program_cache.compiles == compiles  # programs are cached
    blur.delete()
    assert not any(GL.glIsTexture(t) for t in names)


# ---------------------------------------------------------------- furry sphere
def silhouette_band(reference: np.ndarray, width: int = 3) -> np.ndarray:
    """Pixels within ``width`` px of the outline of the reference's alpha > 0.5."""
    inside = reference[..., 3] > 0.5
    grown = ndimage.binary_dilation(inside, iterations=width)
    return grown & ~ndimage.binary_erosion(inside, iterations=width)


def fur_errors(mesh="sphere", w=160, h=120, layers=30, radius=4.0, msaa=0, bg_color=(0.0, 0.0, 0.0, 0.0),
               **fur):
    """FLIP of none / full / edges against the converged reference.

    The reference is the same scene's :func:`furscene.eval.reference.converged_reference`.
    msaa 0 by default: the fur is shaded once per pixel either way, and
    the test runs in half the time (msaa 4 measured within 0.003 of it).

    Returns
    -------
    errors : dict of mode -> (whole-image FLIP, silhouette-band FLIP)
    images : dict of mode -> (h, w, 4) float32
    """
    from furscene.geometry.loading import load_mesh
    from furscene.eval.metrics import flip_error
    from furscene.eval.reference import converged_reference
    from furscene.fur.params import FurParams
    from furscene.geometry.primitives import uv_sphere
    from furscene.render.offscreen import OffscreenRenderer
    from furscene.render.scene import default_scene

    params = FurParams(**fur)
    mesh = uv_sphere() if mesh == "sphere" else load_mesh(mesh)
    with OffscreenRenderer(w, h, msaa=msaa, color_format="rgba32f") as r:
        scene, node = default_scene(mesh, params, w, h)
        band = silhouette_band(converged_reference(r, scene))  # the outline needs alpha
        if bg_color[3] > 0.0:
            scene.bg_color = np.asarray(bg_color, np.float64)
        reference = converged_reference(r, scene)
        node.params = params.replace(layers=layers)
        images = {"none": r.render_rgba(scene)}
        target = Images(np.zeros((h, w, 4), np.float32))
        blur = BlurPass(r.program_cache)
        for mode in ("full", "edges"):
            blur.apply(r.color_texture, r.depth_texture, w, h, mode, radius, target.fbo,
                       background=scene.bg_color)
            images[mode] = read_fbo(target.fbo, w, h)
        blur.delete()
        target.delete()
    errors = {m: (flip_error(reference, im)[0], flip_error(reference, im, band)[0])
              for m, im in images.items()}
    return errors, images


def test_edge_blur_beats_full_blur_on_the_sphere():
    errors, images = fur_errors(radius=5.0)
    (none, none_band), (full, full_band), (edges, edges_band) = (errors[m] for m in ("none", "full", "edges"))
    assert edges < full, errors       # the criterion: whole-image FLIP
    assert edges < none, errors
    assert edges_band < full_band, errors
    # measured 0.44 -> 0.31; the margin leaves room for changes to the fur shaders
    assert edges_band < 0.9 * none_band, errors
    # the object itself (the skin, which writes depth) is never touched;
    # fringe pixels beyond it may hold hard hairs of alpha 1 and are the
    # pass's to fill
    from scipy.ndimage import binary_erosion

    covered = binary_erosion(images["none"][..., 3] >= 1.0, iterations=2)
    assert (images["edges"][covered] == images["none"][covered]).mean() > 0.99


# ---------------------------------------------------------------- measurement
def time_modes(w=640, h=480, radius=5.0, repeats=20, linear_light=True):
    """Milliseconds per application of each mode on a rendered furry sphere (glFinish each)."""
    from furscene.fur.params import FurParams
    from furscene.geometry.primitives import uv_sphere
    from furscene.render.offscreen import OffscreenRenderer
    from furscene.render.scene import default_scene

    out = {}
    with OffscreenRenderer(w, h, color_format="rgba16f") as r:
        scene, _ = default_scene(uv_sphere(), FurParams(), w, h)
        t0 = time.perf_counter()
        for _ in range(5):
            r.render_rgba(scene)
        GL.glFinish()
        out["render"] = (time.perf_counter() - t0) / 5 * 1e3
        target = Images(np.zeros((h, w, 4), np.float32))
        blur = BlurPass(r.program_cache, linear_light=linear_light)
        for mode in ("full", "edges"):
            blur.apply(r.color_texture, r.depth_texture, w, h, mode, radius, target.fbo)
            GL.glFinish()
            t0 = time.perf_counter()
            for _ in range(repeats):
                blur.apply(r.color_texture, r.depth_texture, w, h, mode, radius, target.fbo)
                GL.glFinish()
            out[mode] = (time.perf_counter() - t0) / repeats * 1e3
        blur.delete()
        target.delete()
    return out


if __name__ == "__main__":
    bunny = Path(__file__).resolve().parents[2] / "shared" / "meshes" / "stanford-bunny.obj"
    for mesh in ["sphere", "teapot"] + ([str(bunny)] if bunny.is_file() else []):
        for bg in ((0.0, 0.0, 0.0, 0.0), (0.1, 0.15, 0.3, 1.0)):
            for radius in (3.0, 5.0, 7.0):
                errors, _ = fur_errors(mesh, radius=radius, bg_color=bg)
                print(f"{Path(mesh).stem} bg {bg} radius {radius}: "
                      + ", ".join(f"{m} {a:.4f} / band {b:.4f}" for m, (a, b) in errors.items()), flush=True)
    for linear in (True, False):
        for radius in (5.0, 20.0):
            ms = time_modes(radius=radius, linear_light=linear)
            print(f"640x480 {'linear' if linear else 'display'} light, radius {radius}, ms:",
                  {k: round(v, 2) for k, v in ms.items()}, flush=True)
