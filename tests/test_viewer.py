"""The interactive viewer: a real pyglet window under Xvfb, driven by real events.

The test process is bound to EGL (tests/conftest.py), and a window needs
PyOpenGL and pyglet bound to GLX before they load, so every window runs in a
subprocess: one driver script (below) opens a :class:`furscene.app.viewer.Viewer`,
dispatches mouse, key and resize events through pyglet's event machinery and
saves what it saw; the tests here check those results against
``furscene render`` run in this process. Without a display (no DISPLAY and no
Xvfb binary) the window tests skip.
"""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from furscene.app import cli
from furscene.io.imageio import read_image

ROOT = Path(__file__).resolve().parents[1]
SIZE = (160, 120)
TIME = 0.7


# ---------------------------------------------------------------- display
@pytest.fixture(scope="session")
def display():
    """A DISPLAY for windows: the one set, or an Xvfb started on a free display number."""
    if os.environ.get("DISPLAY"):
        yield os.environ["DISPLAY"]
        return
    xvfb = shutil.which("Xvfb")
    if xvfb is None:
        pytest.skip("no display: DISPLAY is unset and Xvfb is not installed (apt-get install xvfb)")
    read_fd, write_fd = os.pipe()
    # -displayfd: Xvfb picks a free display number and writes it when ready
    proc = subprocess.Popen([xvfb, "-displayfd", str(write_fd), "-screen", "0", "1280x1024x24",
                             "-nolisten", "tcp"], pass_fds=(write_fd,),
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    os.close(write_fd)
    try:
        with os.fdopen(read_fd) as f:
            number = f.readline().strip()
        if not number:
            pytest.skip("Xvfb did not start")
        yield f":{number}"
    finally:
        proc.terminate()
        proc.wait(timeout=10)


def _env(display: str | None) -> dict:
    env = dict(os.environ)
    # the window's process picks its own GL platform (GLX); conftest's EGL
    # choice must not leak into it
    env.pop("PYOPENGL_PLATFORM", None)
    env.pop("FURSCENE_HEADLESS", None)
    env.pop("DISPLAY", None)
    if display is not None:
        env["DISPLAY"] = display
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), env.get("PYTHONPATH", "")])
    return env


def _run(args, display, timeout=60, **kw):
    return subprocess.run([sys.executable, *args], check=False, env=_env(display), cwd=ROOT,
                          capture_output=True, text=True, timeout=timeout, **kw)


def _render_png(tmp_path, name, *args) -> np.ndarray:
    """``furscene render teapot`` in this process (EGL), as the viewer's PNGs are written."""
    out = tmp_path / f"{name}.png"
    assert cli.main(["render", "teapot", "-o", str(out), *args]) == 0
    return read_image(out)


def _match(a: np.ndarray, b: np.ndarray) -> None:
    # Same FurRenderer, same shaders, same driver (llvmpipe under GLX in the
    # window, under EGL here): the images are expected bit-identical; one
    # 8-bit step of slack covers a driver that rounds the float16 target's
    # conversion differently on the two platforms, and nothing more.
    assert a.shape == b.shape
    diff = np.abs(a.astype(np.float64) - b.astype(np.float64))
    assert diff.max() <= 1.0 / 255.0 + 1e-6, f"max abs difference {diff.max():.4f}"
    assert diff.mean() <= 1e-3, f"mean abs difference {diff.mean():.5f}"


# ---------------------------------------------------------------- driver
DRIVER = textwrap.dedent(r'''
    import json, sys, time
    from pathlib import Path
    import numpy as np
    from furscene.app.viewer import KEY_BINDINGS, Viewer
    from furscene.fur.params import FurParams

    out = Path(sys.argv[1])
    # every frame at full quality: these tests compare frames with furscene render's
    # (the adaptive path has its own, tests/test_adaptive.py); the report's pattern: the
    # viewer's keys change its frequency, tilt and aa
    v = Viewer("teapot", FurParams(pattern="report"), 160, 120, screenshot_dir=out, adaptive=False)
    import pyglet
    from pyglet.window import key, mouse
    win = v.window
    arrays, info = {}, {}
    info["unresolved_keys"] = [b.key for b in KEY_BINDINGS if not hasattr(key, b.key)]

    def frame(name=None, window=False):
        win.dispatch_events()
        v.draw_frame()
        img = v.shown_image()
        if name:
            arrays[name] = img
            if window:
                arrays[name + "_window"] = v.read_window()
        win.flip()
        return img

    def send(event, *args):
        # pyglet queues an event dispatched outside its event loop; this
        # runs the queue, as the loop would
        win.dispatch_event(event, *args)
        win.dispatch_pending_events()

    def press(symbol, modifiers=0):
        send("on_key_press", symbol, modifiers)

    def compiles():
        return v.renderer.program_cache.compiles

    v.time = 0.7
    frame("home", window=True)
    info["overlay_rows"] = v.overlay_height
    v.capture.save_image(out / "home.png")
    info["size"] = [v.renderer.width, v.renderer.height, *win.get_framebuffer_size()]
    # bare skin (no fur length, untilted normals), for the furriness check
    v.set_params(length=0.0, tilt=0.0)
    frame("bare")
    v.set_params(length=FurParams().length, tilt=FurParams().tilt)

    # time: the real clock advances t; paused, it does not; wind off, t does not matter
    c0 = compiles()
    frame("t0")
    time.sleep(0.15); pyglet.clock.tick()
    frame("t1")
    info["dt_running"] = v.time - 0.7
    press(key.SPACE)
    t_paused = v.time
    frame("p0")
    time.sleep(0.15); pyglet.clock.tick()
    frame("p1")
    info["dt_paused"] = v.time - t_paused
    press(key.SPACE)
    press(key.W)
    info["wind_after_w"] = v.params.wind
    frame("w0")
    c1 = compiles()
    t_before = v.time
    time.sleep(0.15); pyglet.clock.tick()
    frame("w1")
    frame()
    c2 = compiles()
    info["dt_windless"] = v.time - t_before
    press(key.W)
    frame()
    info["compiles"] = [c0, c1, c2, compiles()]

    # uniforms: frequency, length, colours, wind strength; none may compile
    v.time = 0.7
    c = compiles()
    for name, sym in (("freq", key.RIGHT), ("long", key.BRACKETRIGHT), ("colour", key.C),
                      ("strong", key.PERIOD)):
        press(sym)
        frame(name)
    info["uniform_compiles"] = compiles() - c
    info["after_uniform_keys"] = [v.params.frequency, v.params.length, list(v.params.base_color),
                                  v.params.wind_strength, v.controls.color_preset]
    press(key.LEFT); press(key.BRACKETLEFT); press(key.COMMA)
    for _ in range(4):
        press(key.C)  # back to the first preset
    info["restored"] = v.params == FurParams(pattern="report")
    frame("restored")

    # silhouette mode, anti-aliasing: switches; blur: the post pass, in a pyglet Framebuffer
    c = compiles()
    press(key.F)
    info["silhouette"] = v.params.silhouette
    frame("fins")
    frame()
    info["fins_compiles"] = compiles() - c
    press(key.F); press(key.F)
    info["silhouette_back"] = v.params.silhouette
    press(key.A)
    info["aa"] = v.params.aa
    frame("no_aa")
    press(key.A)
    v.blur.radius = 3.0      # a visible full blur at this size (the default, 1 px, only softens)
    press(key.B)
    frame("blur_full", window=True)
    info["blur"] = [v.blur.mode, type(v.presenter.post[0]).__name__ if v.presenter.post else None]
    press(key.B)
    frame("blur_edges")
    info["blur_edges"] = v.blur.mode
    press(key.B)
    info["blur_off"] = [v.blur.mode, v.post_pass is None]
    frame("blur_off")

    # layers
    press(key.UP)
    info["layers_up"] = [v.params.layers, v.fur.n_layers]
    frame("layers_up")
    press(key.DOWN); press(key.DOWN)
    info["layers_down"] = [v.params.layers, v.fur.n_layers]
    press(key.UP)

    # mouse: a drag rotates, R resets, shift-drag and right-drag pan, scroll zooms
    send("on_mouse_press", 80, 60, mouse.LEFT, 0)
    send("on_mouse_drag", 100, 60, 20, 0, mouse.LEFT, 0)
    send("on_mouse_release", 100, 60, mouse.LEFT, 0)
    frame("rotated")
    press(key.R)
    frame("reset")
    send("on_mouse_drag", 100, 60, 20, 0, mouse.LEFT, key.MOD_SHIFT)
    frame("pan_shift")
    press(key.R)
    send("on_mouse_drag", 100, 60, 20, 0, mouse.RIGHT, 0)
    frame("pan_right")
    press(key.R)
    send("on_mouse_scroll", 80, 60, 0, 3)
    frame("zoomed")
    press(key.R)

    # help overlay on and off (window pixels, overlay included)
    frame("help_before", window=True)
    press(key.H)
    frame("help_on", window=True)
    press(key.H)
    frame("help_off", window=True)

    # the post-pass hook (where the blur goes) shows what it draws
    from OpenGL import GL
    def red(renderer, target):
        GL.glClearColor(1.0, 0.0, 0.0, 1.0)
        GL.glClear(GL.GL_COLOR_BUFFER_BIT)
    v.post_pass = red
    frame("post", window=True)
    v.post_pass = None

    # adaptive quality, one moving frame: the window shows the reduced-scale frame
    # stretched, as shown_image reads it back (tests/test_adaptive.py has the rest)
    v.adaptive.enabled, clock = True, v.adaptive.clock
    v.adaptive.clock = lambda: 0.0
    v.adaptive.note_input()
    v.adaptive.controller.level = 3
    frame("moving", window=True)
    info["moving"] = [v.status_text().splitlines()[0], v.renderer.width, v.renderer.height]
    v.adaptive.enabled, v.adaptive.clock = False, clock
    frame()

    # screenshot key
    press(key.S)
    info["screenshots"] = sorted(p.name for p in out.glob("furscene_view_*.png"))

    # resize: the framebuffer follows the window, the image is not stretched
    # (Mesa resizes a GLX drawable's buffers at the swap after the resize,
    # so the first frame at a new size is drawn before the one read)
    win.set_size(200, 100)
    frame()
    frame("wide", window=True)
    info["wide_size"] = [v.renderer.width, v.renderer.height, *win.get_framebuffer_size()]
    v.capture.save_image(out / "wide.png")
    win.set_size(120, 160)
    frame()
    frame("tall", window=True)
    info["tall_size"] = [v.renderer.width, v.renderer.height, *win.get_framebuffer_size()]

    for _ in range(4):
        frame()
    info["frame_times"] = [v.renderer.stats.frames, len(v.frame_stats.times_ms), v.frame_stats.frame_time_ms,
                           float(np.median(list(v.frame_stats.times_ms)))]
    press(key.ESCAPE)
    info["closed"] = v.closed
    np.savez(out / "arrays.npz", **arrays)
    (out / "info.json").write_text(json.dumps(info))
''')


@pytest.fixture(scope="module")
def driven(display, tmp_path_factory):
    out = tmp_path_factory.mktemp("viewer")
    script = out / "driver.py"
    script.write_text(DRIVER)
    proc = _run([str(script), str(out)], display)
    assert proc.returncode == 0, proc.stderr[-4000:]
    info = json.loads((out / "info.json").read_text())
    with np.load(out / "arrays.npz") as data:
        arrays = {k: data[k] for k in data.files}
    return out, info, arrays


def _changed(a, b) -> float:
    return float(np.abs(a.astype(np.float64) - b.astype(np.float64)).mean())


def _changed_pixels(a, b) -> float:
    """Fraction of pixels that changed by more than one 8-bit step."""
    return float((np.abs(a.astype(np.float64) - b).max(-1) > 1.0 / 255.0).mean())


def _detail(img: np.ndarray) -> float:
    """Mean absolute Laplacian of the luminance over the object: hair is high-frequency."""
    lum = img[..., :3].mean(-1)
    lap = np.abs(4 * lum[1:-1, 1:-1] - lum[:-2, 1:-1] - lum[2:, 1:-1] - lum[1:-1, :-2] - lum[1:-1, 2:])
    mask = img[..., 3] > 0.5
    for axis in (0, 1):  # erode by 2 pixels: the silhouette's edge is not hair
        for shift in (-2, -1, 1, 2):
            mask = mask & np.roll(mask, shift, axis)
    return float(lap[mask[1:-1, 1:-1]].mean())


# ---------------------------------------------------------------- window tests
def test_window_opens_and_shows_fur(driven):
    _, info, a = driven
    assert info["size"] == [160, 120, 160, 120]
    home = a["home"]
    coverage = (home[..., 3] > 0.5).mean()
    assert 0.1 < coverage < 0.9, coverage
    # hair: several times the pixel-to-pixel detail of the bare skin
    assert _detail(home) > 3.0 * _detail(a["bare"]), (_detail(home), _detail(a["bare"]))


def test_window_shows_the_renderers_image(driven):
    _, info, a = driven
    win = a["home_window"].astype(np.float64)
    img = a["home"]
    # the window has no alpha: the blit shows the RGB over black; the
    # overlay's rows are left out. One step: float16 -> unorm8 rounding.
    expect = np.round(np.clip(img[..., :3], 0, 1) * 255)
    assert 30 < info["overlay_rows"] < 80
    assert np.abs(win - expect)[info["overlay_rows"]:].max() <= 1.0


def test_screenshot_matches_furscene_render(driven, tmp_path):
    out, _, _ = driven
    ref = _render_png(tmp_path, "ref", "--size", "160x120", "--time", str(TIME), "--pattern", "report")
    _match(read_image(out / "home.png"), ref)


def test_time_animates_and_pauses(driven):
    _, info, a = driven
    assert info["dt_running"] >= 0.14
    assert _changed(a["t0"], a["t1"]) > 1e-3  # wind on, time moved: the fur moved
    assert info["dt_paused"] == 0.0
    np.testing.assert_array_equal(a["p0"], a["p1"])
    assert info["wind_after_w"] is False
    assert info["dt_windless"] >= 0.14  # time runs, but without wind nothing moves
    np.testing.assert_array_equal(a["w0"], a["w1"])


def test_switch_rebuilds_once_and_uniforms_never(driven):
    _, info, a = driven
    c0, c1, c2, c3 = info["compiles"]
    assert 1 <= c1 - c0 <= 2  # wind off: the skin's and the shells' program, once
    assert c2 == c1  # not again on later frames
    assert c3 == c2  # wind back on: the programs are cached
    assert info["uniform_compiles"] == 0
    freq, length, _, strength, preset = info["after_uniform_keys"]
    assert freq == pytest.approx(300 * 1.1) and length == pytest.approx(0.08 * 1.15)
    assert preset == "fox" and strength == pytest.approx(0.9)
    assert info["restored"]
    for before, after in (("home", "freq"), ("freq", "long"), ("long", "colour"), ("colour", "strong")):
        assert _changed_pixels(a[before], a[after]) > 0.01, after
    np.testing.assert_array_equal(a["restored"], a["home"])


def test_silhouette_aa_and_blur_keys(driven):
    _, info, a = driven
    assert info["silhouette"] == "fins" and info["silhouette_back"] == "none"
    assert 1 <= info["fins_compiles"] <= 3  # the fins' program and the shells' variant, once
    assert _changed_pixels(a["home"], a["fins"]) > 0.005
    from furscene.fur.params import FurParams

    assert info["aa"] is (not FurParams().aa) and _changed_pixels(a["home"], a["no_aa"]) > 0.01
    assert info["blur"] == ["full", "Framebuffer"] and info["blur_edges"] == "edges"
    assert info["blur_off"] == [None, True]
    # a full blur smooths the hair: far less pixel-to-pixel detail
    assert _detail(a["blur_full"]) < 0.5 * _detail(a["home"])
    expect = np.round(np.clip(a["blur_full"][..., :3], 0, 1) * 255)
    assert np.abs(a["blur_full_window"] - expect)[info["overlay_rows"]:].max() <= 1.0
    assert _changed_pixels(a["home"], a["blur_edges"]) > 0.005
    np.testing.assert_array_equal(a["blur_off"], a["home"])


def test_keys_change_layer_count(driven):
    _, info, a = driven
    assert info["unresolved_keys"] == []
    assert info["layers_up"] == [32, 32]
    assert info["layers_down"] == [28, 28]
    assert _changed(a["home"], a["layers_up"]) > 1e-4


def test_mouse_rotates_pans_zooms_and_reset_restores(driven):
    _, _, a = driven
    home = a["home"]
    assert _changed(home, a["rotated"]) > 5e-3
    np.testing.assert_array_equal(a["reset"], home)

    def centroid_x(img):
        _, xs = np.nonzero(img[..., 3] > 0.5)
        return xs.mean()

    # a 20-pixel pan to the right carries the object about 20 pixels right
    for name in ("pan_shift", "pan_right"):
        assert 15 < centroid_x(a[name]) - centroid_x(home) < 25, name
    assert (a["zoomed"][..., 3] > 0.5).mean() > 1.3 * (home[..., 3] > 0.5).mean()


def test_help_overlay_appears_and_disappears(driven):
    _, info, a = driven
    rows = info["overlay_rows"]
    before, on, off = (a[f"help_{k}_window"][rows:] for k in ("before", "on", "off"))
    assert (np.abs(on.astype(int) - before).max(-1) > 40).mean() > 0.02
    np.testing.assert_array_equal(off, before)


def test_post_pass_hook_is_shown(driven):
    _, info, a = driven
    win = a["post_window"][info["overlay_rows"]:]
    assert (win == [255, 0, 0]).all(-1).mean() > 0.95
    np.testing.assert_allclose(a["post"], np.broadcast_to([1, 0, 0, 1], a["post"].shape))


def test_moving_frame_is_stretched_to_the_window(driven):
    _, info, a = driven
    status, w, h = info["moving"]
    assert status == "moving: 1/2 res, 12 layers, march, no blur" and (w, h) == (80, 60)
    shown, win = a["moving"], a["moving_window"].astype(np.float64)
    assert shown.shape == (120, 160, 4)
    expect = np.round(np.clip(shown[..., :3], 0, 1) * 255)
    # one step: float16 -> unorm8 rounding, as test_window_shows_the_renderers_image
    assert np.abs(win - expect)[info["overlay_rows"]:].max() <= 1.0
    assert _changed(shown, a["home"]) > 1e-3 and (shown[..., 3] > 0.5).mean() > 0.1


def test_screenshot_key_saves_png(driven):
    out, info, _ = driven
    assert info["screenshots"] == ["furscene_view_001.png"]
    shot = read_image(out / "furscene_view_001.png")
    assert shot.shape == (120, 160, 4)


def test_resize_keeps_image_correct(driven, tmp_path):
    out, info, a = driven
    assert info["wide_size"] == [200, 100, 200, 100]
    assert info["tall_size"] == [120, 160, 120, 160]
    # at an aspect >= 1 the default framing does not depend on the width, so
    # after the resize the viewer must show exactly what render makes at 200x100
    ref = _render_png(tmp_path, "wide", "--size", "200x100", "--time", str(TIME), "--pattern", "report")
    _match(read_image(out / "wide.png"), ref)
    for name in ("wide", "tall"):
        win = a[name + "_window"].astype(np.float64)
        expect = np.round(np.clip(a[name][..., :3], 0, 1) * 255)
        assert win.shape == expect.shape
        assert np.abs(win - expect)[info["overlay_rows"]:].max() <= 1.0, name
    # tall: framing is kept (the camera does not move on a resize), so the
    # image is what the renderer makes from the home pose at the new aspect
    from furscene.geometry.loading import load_mesh
    from furscene.fur.params import FurParams
    from furscene.render.offscreen import OffscreenRenderer
    from furscene.render.scene import default_scene

    mesh = load_mesh("teapot")
    home_scene, _ = default_scene(mesh, FurParams(pattern="report"), *SIZE)
    home = home_scene.main_camera_node
    scene, _ = default_scene(mesh, FurParams(pattern="report"), 120, 160)
    cam = scene.main_camera_node
    scene.set_pose(cam, home_scene.get_pose(home))
    cam.camera.znear, cam.camera.zfar = home.camera.znear, home.camera.zfar
    with OffscreenRenderer(120, 160, msaa=0) as r:
        _match(a["tall"], r.render_rgba(scene, time=TIME))


def test_frame_time_is_median_of_last_frames(driven):
    _, info, _ = driven
    frames, n, shown, median = info["frame_times"]
    assert frames > 30 and n == 30 and shown == pytest.approx(median)
    assert info["closed"] is True


# ---------------------------------------------------------------- command line
def test_view_command_screenshot_and_quit(display, tmp_path):
    shot = tmp_path / "view.png"
    proc = _run(["-m", "furscene.app.cli", "view", "teapot", "--size", "96x72", "--layers", "12", "--no-wind",
                 "--screenshot", str(shot), "--quit-after", "0.5"], display)
    assert proc.returncode == 0, proc.stderr[-4000:]
    assert "frame time" in proc.stdout
    ref = _render_png(tmp_path, "ref", "--size", "96x72", "--layers", "12", "--no-wind")
    _match(read_image(shot), ref)


def test_view_headless_needs_no_display(tmp_path):
    shot = tmp_path / "headless.png"
    proc = _run(["-m", "furscene.app.cli", "view", "teapot", "--size", "64x48", "--layers", "8", "--no-wind",
                 "--headless", "--screenshot", str(shot), "--quit-after", "0.2"], None)
    assert proc.returncode == 0, proc.stderr[-4000:]
    _match(read_image(shot), _render_png(tmp_path, "ref", "--size", "64x48", "--layers", "8", "--no-wind"))


@pytest.mark.parametrize("args,message", [
    ([], "no display to open a window on"),
    (["--headless"], "--headless gets no input events"),
    (["--headless", "--quit-after", "-1"], "quit-after must be"),
    (["--screenshot", "x.jpg"], "unsupported extension"),
    (["--record", "x.avi"], "unsupported extension '.avi' (use .gif, .webp or .mp4)"),
    (["--background", "2,0,0"], "background colour must be R,G,B each in [0, 1]"),
])
def test_view_errors_are_one_line(args, message):
    proc = _run(["-m", "furscene.app.cli", "view", "teapot", *args], None, timeout=30)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0] and lines[0].startswith("furscene: error:")


# ---------------------------------------------------------------- recording
RECORDER = textwrap.dedent(r'''
    import json, sys, time
    from pathlib import Path
    from furscene.app.viewer import Viewer
    from furscene.fur.params import FurParams

    out = Path(sys.argv[1])
    v = Viewer("teapot", FurParams(layers=6), 64, 48, headless=True, screenshot_dir=out,
               background=(0.2, 0.3, 0.4))
    from pyglet.window import key  # after the viewer has bound pyglet to EGL
    v.draw_frame()
    v.controls.on_key_press(key.V, 0)
    info = {"recording": v.capture.recording, "path": v.capture.recording_path}
    stamps = []
    for gap in (0.05, 0.25, 0.12):
        v.draw_frame()
        stamps.append(v.frame_stats.stamps[-1])
        time.sleep(gap)
        v.time += 0.3   # the wind moves: frames differ (identical ones are merged by the encoder)
    stopped = time.perf_counter()  # the recording ends at the key (writing the file comes after)
    v.controls.on_key_press(key.V, 0)
    info["stopped"] = not v.capture.recording
    info["intervals"] = [b - a for a, b in zip(stamps, stamps[1:] + [stopped])]
    v.close()
    (out / "info.json").write_text(json.dumps(info))
''')


def test_record_key_writes_what_was_shown_at_the_real_frame_rate(tmp_path):
    from furscene.io.animation import read_animation

    script = tmp_path / "rec.py"
    script.write_text(RECORDER)
    proc = _run([str(script), str(tmp_path)], None)
    assert proc.returncode == 0, proc.stderr[-4000:]
    info = json.loads((tmp_path / "info.json").read_text())
    assert info["recording"] and info["stopped"] and info["path"].endswith("furscene_view_001.gif")
    frames, durations = read_animation(info["path"])
    assert len(frames) == 3 and frames[0].shape == (48, 64, 3)
    # --background, display-encoded 0.2,0.3,0.4; within one level: the GIF's 256-colour palette,
    # quantised over the frame, may round it (the default fur's finer hairs and undercoat: 52, 76, 102)
    assert np.abs(np.array(frames[0][0, 0], int) - (51, 76, 102)).max() <= 1, frames[0][0, 0]
    # each frame lasts until the next was shown (GIF: to the 1/100 s, rounded on the running clock)
    assert np.cumsum(durations) == pytest.approx(np.cumsum(info["intervals"]), abs=0.0051)
    assert "recorded 3 frames" in proc.stdout


def test_view_command_records_until_it_quits(tmp_path):
    from furscene.io.animation import read_animation

    import time

    rec = tmp_path / "v.webp"
    started = time.perf_counter()
    proc = _run(["-m", "furscene.app.cli", "view", "teapot", "--size", "64x48", "--layers", "6",
                 "--headless", "--record", str(rec), "--quit-after", "2.0"], None)   # 0.6 s held 1 frame at load 5+
    ran = time.perf_counter() - started
    assert proc.returncode == 0, proc.stderr[-4000:]
    frames, durations = read_animation(rec)
    n = int(proc.stdout.split("recorded ")[1].split()[0])
    # the encoder merges consecutive identical frames (drawn between two clock ticks): the count
    # said is the file's; the frames last as long as they were shown, so no longer than the process
    # ran (not 2 s: under load the quit timer itself fires late)
    assert 2 <= len(frames) == n and 0.0 < sum(durations) <= ran
    assert [p.name for p in tmp_path.iterdir()] == ["v.webp"]


REPEATS = textwrap.dedent(r'''
    import sys, time
    from pathlib import Path
    from furscene.app.viewer import Viewer
    from furscene.fur.params import FurParams

    out = Path(sys.argv[1])
    v = Viewer("sphere", FurParams(layers=4), 48, 36, headless=True, screenshot_dir=out)
    v.capture.start(out / "r.gif")
    for k in range(6):                   # three pairs of identical frames: the GIF keeps one of each
        v.draw_frame()
        time.sleep(0.05)
        if k % 2:
            v.time += 0.5                # the wind moves: the next pair differs from this one
    v.close()
''')


def test_the_recorded_frame_count_said_is_what_the_file_holds(tmp_path):
    from furscene.io.animation import read_animation

    script = tmp_path / "rep.py"
    script.write_text(REPEATS)
    proc = _run([str(script), str(tmp_path)], None)
    assert proc.returncode == 0, proc.stderr[-4000:]
    frames, _ = read_animation(tmp_path / "r.gif")
    line = next(x for x in proc.stdout.splitlines() if "recorded" in x)
    # whether the encoder merges the repeated frames is its business: the count said is the file's
    assert line.startswith(f"furscene view: recorded {len(frames)} frames to "), line
    assert ("(6 shown" in line) == (len(frames) != 6), line


FRAME_KINDS = textwrap.dedent(r'''
    import json, sys
    from furscene.app.viewer import Viewer
    from furscene.fur.params import FurParams

    v = Viewer("sphere", FurParams(layers=8, wind=False), 64, 48, visible=False)
    v.draw_frame()                             # no input yet: full quality
    v.set_params(length=0.1)                   # input: the next frames are moving ones
    for _ in range(3):
        v.adaptive.note_input()                # still moving, however slow the frames are here
        v.draw_frame()
    info = {"kinds": [len(v.frame_stats.moving_ms), len(v.frame_stats.full_ms)],
            "hud": v.status_text().splitlines()[1]}
    v.close()
    print(json.dumps(info))
''')


def test_the_hud_reports_moving_and_full_quality_frame_times_apart(display, tmp_path):
    script = tmp_path / "kinds.py"
    script.write_text(FRAME_KINDS)
    proc = _run([str(script)], display)
    assert proc.returncode == 0, proc.stderr[-4000:]
    info = json.loads(proc.stdout.strip().splitlines()[-1])
    assert info["kinds"] == [3, 1]
    hud = info["hud"]
    assert "moving " in hud and "full " in hud and "ms/frame" in hud, hud


def test_the_exit_line_names_the_frame_kinds(display):
    proc = _run(["-m", "furscene.app.cli", "view", "sphere", "--size", "64x48", "--layers", "6", "--no-wind",
                 "--quit-after", "0.5"], display)
    assert proc.returncode == 0, proc.stderr[-4000:]
    line = next(x for x in proc.stdout.splitlines() if "frame time" in x)
    assert "full " in line and "ms (" in line and "median ms of the last of each kind" in line, line


IDLE_KEYS = textwrap.dedent(r'''
    import json, sys
    from furscene.app.viewer import Viewer
    from furscene.fur.params import FurParams

    said = {}
    for pattern in ("strands", "report"):
        v = Viewer("sphere", FurParams(layers=4, pattern=pattern), 48, 36, headless=True)
        from pyglet.window import key  # after the viewer has bound pyglet to EGL
        v.draw_frame()
        for name in ("RIGHT", "A", "N"):
            v.controls.on_key_press(getattr(key, name), 0)
            said[f"{pattern} {name}"] = v.capture.message("")
        v.close()
    print(json.dumps(said))
''')


def test_a_key_that_cannot_act_on_the_pattern_says_so(tmp_path):
    script = tmp_path / "idle.py"
    script.write_text(IDLE_KEYS)
    proc = _run([str(script)], None)
    assert proc.returncode == 0, proc.stderr[-4000:]
    said = json.loads(proc.stdout.strip().splitlines()[-1])
    assert said["strands RIGHT"] == ("Right: frequency does nothing with --pattern strands --silhouette none "
                                     "(only with --pattern report or --silhouette polygon)")
    assert said["strands A"].startswith("A: aa does nothing with --pattern strands")
    assert said["strands N"].startswith("N: noise does nothing with --pattern strands")
    assert said["report RIGHT"] == said["report A"] == said["report N"] == ""


# ---------------------------------------------------------------- no window code in headless use
def test_headless_rendering_imports_no_viewer_code(tmp_path):
    # pyrender's own __init__ imports pyrender.viewer, which imports pyglet;
    # that is pyrender's, not furscene's, so it is stubbed out here to see
    # whether anything of furscene imports window code
    code = textwrap.dedent(f'''
        import sys, types
        stub = types.ModuleType("pyrender.viewer"); stub.Viewer = None
        sys.modules["pyrender.viewer"] = stub
        import furscene, furscene.render.renderer, furscene.app.cli
        assert furscene.app.cli.main(["render", "sphere", "-o", {str(tmp_path / "s.png")!r},
                                  "--size", "32x24", "--layers", "4"]) == 0
        bad = sorted(m for m in sys.modules
                     if m.split(".")[0] == "pyglet" or m in ("furscene.app.viewer", "furscene.app.trackball"))
        print(bad)
        sys.exit(1 if bad else 0)
    ''')
    proc = _run(["-c", code], None)
    assert proc.returncode == 0, proc.stdout + proc.stderr[-3000:]


# ---------------------------------------------------------------- the key table (no window)
def test_key_table_binds_only_existing_parameters_and_documents_every_key():
    from furscene.fur.params import FurParams
    from furscene.app.viewer import COLOR_PRESETS, KEY_BINDINGS, MOUSE_HELP, KeyBinding, help_text

    keys = [b.key for b in KEY_BINDINGS]
    assert len(keys) == len(set(keys))
    fields = set(FurParams().as_dict())
    bound = {p for b in KEY_BINDINGS for p in b.params}
    assert bound <= fields
    assert {"layers", "frequency", "length", "wind", "wind_strength", "noise", "base_color"} <= bound
    # a parameter that does not exist cannot be bound
    with pytest.raises(ValueError, match="unknown fur parameter 'blur'"):
        KeyBinding("B", "B", "blur on/off", lambda v: None, ("blur",))
    text = help_text()
    for b in KEY_BINDINGS:
        assert f"{b.label} " in text and b.description in text
    for what, description in MOUSE_HELP:
        assert what in text and description in text
    d = FurParams()
    assert COLOR_PRESETS[0][1:] == (d.base_color, d.tip_color)
    for _, base, tip in COLOR_PRESETS:
        FurParams(base_color=base, tip_color=tip)
