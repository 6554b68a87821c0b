"""The viewer's adaptive quality: the controller (fake frame times), the rungs, and a viewer
driven by synthetic events reaching exactly ``furscene render``'s pixels once the input stops.

The viewer runs in a subprocess with pyglet's headless (EGL) window, as in
tests/test_viewer.py's recording test; its clock for input is injected, so
"the input stopped" is a step of the fake clock, not a sleep. No timing is
asserted: the frame rate is a benchmark (``python -m furscene.app.dragbench``).
"""
from __future__ import annotations

import json
import textwrap

import numpy as np
import pytest

from furscene.app.adaptive import (DEFAULT_BUDGET_MS, FULL, LADDER, MEMORY_S, UP_FRAMES, Adaptive,
                                   FrameController, Quality, check_budget)
from furscene.fur.params import FurParams, ParameterError

from test_viewer import _run, display  # noqa: F401  (the Xvfb fixture)


# ---------------------------------------------------------------- the controller
def test_first_drag_starts_mid_ladder():
    from furscene.app.adaptive import FIRST_LEVEL

    assert FrameController().level == FIRST_LEVEL == 3 and LADDER[FIRST_LEVEL].scale == 0.5


def test_controller_steps_down_when_frames_are_slow():
    c = FrameController(40.0, levels=7, level=1)
    assert c.observe(45.0, None, now=0.0) == 1          # one late frame (a shared machine) is not a trend
    assert c.observe(30.0, 45.0, now=0.1) == 2          # two: one rung cheaper (the interval counts)
    assert c.observe(45.0, None, now=0.2) == 2
    assert c.observe(20.0, 25.0, now=0.3) == 2          # in time again: the count restarts
    assert c.observe(45.0, None, now=0.4) == 2
    assert c.observe(100.0, None, now=0.5) == 4         # over twice the budget: two rungs, at once
    c.observe(500.0, None, now=0.6)
    assert c.observe(500.0, None, now=0.7) == 6         # the cheapest rung is the floor


def test_controller_steps_up_when_frames_are_fast():
    c = FrameController(40.0, levels=6, level=4)
    for k in range(UP_FRAMES - 1):
        assert c.observe(10.0, 16.7, now=k) == 4        # one fast frame is not a trend
    assert c.observe(10.0, 16.7, now=UP_FRAMES) == 3
    c.observe(30.0, 30.0, now=10.0)                     # under budget but not well under: stays,
    for k in range(UP_FRAMES - 1):                      # and restarts the count
        c.observe(10.0, None, now=11.0 + k)
    assert c.level == 3
    for k in range(10 * UP_FRAMES):
        c.observe(5.0, None, now=20.0 + k)
    assert c.level == 0                                 # all the way up to full quality


def test_controller_does_not_retry_a_rung_just_measured_over_budget():
    c = FrameController(40.0, levels=6, level=2)
    c.observe(90.0, None, now=0.0)                      # rung 2 is too slow: down to 4
    assert c.level == 4
    for k in range(UP_FRAMES):
        c.observe(10.0, None, now=0.05 + 0.01 * k)      # rung 3 was not measured: tried
    assert c.level == 3
    for k in range(2 * UP_FRAMES):
        c.observe(10.0, None, now=0.1 + 0.01 * k)       # fast, but rung 2 was over budget just now
    assert c.level == 3
    for k in range(UP_FRAMES):
        c.observe(10.0, None, now=MEMORY_S + 0.5 + k)   # later (the load may have changed): tried again
    assert c.level == 2


def test_still_full_quality_frames_over_budget_keep_moving_frames_off_full_quality():
    now = [0.0]
    a = Adaptive(40.0, clock=lambda: now[0])
    assert a.begin_frame() is FULL
    assert a.end_frame(0.0, 0.4) == (pytest.approx(400.0), None)   # a full frame, still: 10x the budget
    a.controller.level = 1
    a.note_input()
    for k in range(3 * UP_FRAMES):
        now[0] += 0.01
        assert a.begin_frame() is LADDER[1]
        work, interval = a.end_frame(1.0 + 0.01 * k, 1.005 + 0.01 * k)   # 5 ms each, every 10 ms
        assert work == pytest.approx(5.0) and (interval is None) == (k == 0)
    assert a.controller.level == 1                      # fast, but full quality was just too slow


def test_adaptive_is_moving_only_until_the_input_settles():
    now = [100.0]
    a = Adaptive(40.0, settle_s=0.25, clock=lambda: now[0])
    assert not a.moving and a.begin_frame() is FULL and a.status(FurParams()) == "full quality"
    a.note_input()
    assert a.moving and not a.begin_frame().full
    assert a.status(FurParams()).startswith("moving: ")
    level = a.controller.level
    assert a.begin_frame(full=True) is FULL             # a screenshot asks for full quality:
    a.end_frame(0.0, 0.5)                               # its 500 ms are not a moving frame's
    assert a.controller.level == level and a.status(FurParams()) == "full quality"
    now[0] += 0.26
    assert not a.moving and a.begin_frame() is FULL
    off = Adaptive(40.0, enabled=False, clock=lambda: now[0])
    off.note_input()
    assert not off.moving and off.begin_frame() is FULL
    assert off.status(FurParams()) == "full quality (adaptive off)"


def test_refinement_shows_full_resolution_then_full_quality():
    now = [0.0]
    a = Adaptive(40.0, settle_s=0.25, refine_s=0.1, clock=lambda: now[0])
    a.controller.level = 4
    user = FurParams()
    a.note_input()
    now[0] += 0.05
    assert a.begin_frame() is LADDER[4] and a.kind == "moving"
    a.end_frame(0.0, 0.01)
    now[0] += 0.07                                      # 0.12 s after the input: the preview
    assert a.begin_frame() is LADDER[1] and a.kind == "refine"
    assert a.status(user) == "refining: full res, 16 layers, march, no blur"
    a.end_frame(1.0, 1.2)                               # 200 ms, far over budget: not the controller's
    assert a.controller.level == 4
    now[0] += 0.2                                       # 0.32 s: full quality
    assert a.begin_frame() is FULL and a.kind == "full" and a.status(user) == "full quality"
    a.end_frame(2.0, 2.3)                               # a full frame: 300 ms
    # the preview measured at 200 ms, two thirds of a full frame: not drawn again
    a.note_input()
    now[0] += 0.12
    assert a.begin_frame() is LADDER[4] and a.kind == "moving"
    # moving frames already at full resolution: no preview either
    a.controller.level = 1
    a._cost.clear()
    now[0] += 0.01
    assert a.begin_frame() is LADDER[1] and a.kind == "moving"


def test_rungs_change_only_what_they_say():
    user = FurParams(layers=30, draw="instanced", silhouette="fins")
    assert FULL.params(user) is user and FULL.size(640, 480) == (640, 480)
    q = Quality(0.5, 12, True, False)
    p = q.params(user)
    assert (p.layers, p.draw) == (12, "march")
    # nothing else changed, but for the grazing boost: a rung's layers are what its times priced
    assert p.grazing_boost == 1.0 and p.replace(layers=30, draw="instanced", grazing_boost=user.grazing_boost) == user
    assert q.size(640, 480) == (320, 240) and Quality(0.25).size(3, 3) == (1, 1)
    assert q.label(user) == "1/2 res, 12 layers, march, no blur"
    assert Quality(1 / 3, 8, True, False).label(user).startswith("1/3 res, 8 layers")
    assert q.params(FurParams(layers=6)).layers == 6             # never more layers than asked for
    # a moving rung marches in one slab, the march's cheapest, whatever the user's slabs
    assert q.params(FurParams(draw="march", march_slabs=3)).march_slabs == 1
    assert FULL.params(FurParams(draw="march", march_slabs=3)).march_slabs == 3
    # the ladder goes from full quality down, each rung no dearer than the one before: a smaller
    # scale, or at the same scale the march after the shells (cheaper at every layer count), or
    # fewer layers on the same path
    assert LADDER[0] is FULL
    for a, b in zip(LADDER[1:], LADDER[2:]):
        assert b.scale < a.scale or (b.scale == a.scale and (
            (b.march and not a.march) or (b.march == a.march and b.max_layers < a.max_layers))), (a, b)


def test_the_dearest_moving_rung_draws_the_users_own_path_at_half_resolution():
    # at the bench's mid-drag views the march departs from the shells' look on the teapot at any
    # resolution (docs/drag.md); the dearest moving rung keeps the user's draw path and jitter
    user = FurParams(layers=30, draw="instanced")
    moving = [q for q in LADDER[2:] if not q.march]
    assert moving and moving[0] is LADDER[2] and LADDER[2].scale == 0.5
    p = LADDER[2].params(user)
    assert (p.layers, p.draw, p.jitter_layers) == (8, "instanced", True)
    assert LADDER[2].label(user) == "1/2 res, 8 layers, instanced, no blur"
    assert all(q.march for q in LADDER[3:])                        # the cheaper rungs march


@pytest.mark.parametrize("bad", [0, 0.5, -1.0, float("nan"), float("inf"), 20000.0, True, "40"])
def test_budget_is_validated(bad):
    with pytest.raises(ParameterError, match=r"budget-ms must be a frame time in milliseconds in \[1, 10000\]"):
        check_budget(bad)
    assert check_budget(DEFAULT_BUDGET_MS) == pytest.approx(1000.0 / 24.0)


@pytest.mark.parametrize("args,message", [
    (["--budget-ms", "0"], "budget-ms must be a frame time in milliseconds in [1, 10000], got 0.0"),
    (["--budget-ms", "-5"], "budget-ms must be a frame time in milliseconds in [1, 10000], got -5.0"),
    (["--budget-ms", "1e9"], "budget-ms must be a frame time in milliseconds in [1, 10000], got 1000000000.0"),
    (["--budget-ms", "nan"], "argument --budget-ms: expected a finite number, got 'nan'"),
    (["--frame-log", "/nonexistent-dir/f.log"], "cannot write --frame-log /nonexistent-dir/f.log"),
    (["--capture-moving", "/etc/passwd"], "capture-moving must be a folder, got the file /etc/passwd"),
])
def test_view_budget_and_frame_log_errors_are_one_line(args, message):
    proc = _run(["-m", "furscene.app.cli", "view", "teapot", "--headless", "--quit-after", "0", *args],
                None, timeout=30)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("furscene: error:") and message in lines[0], proc.stderr


# ---------------------------------------------------------------- a viewer, synthetic events
DRIVER = textwrap.dedent(r'''
    import json, sys
    from pathlib import Path
    import numpy as np
    from furscene.app.viewer import Viewer
    from furscene.fur.params import FurParams

    out, adaptive = Path(sys.argv[1]), sys.argv[2] == "on"
    now = [1000.0]
    # a 1 ms budget: every moving frame is over it, so the controller must step down
    v = Viewer("teapot", FurParams(layers=16, wind=False), 160, 120, headless=True, adaptive=adaptive,
               budget_ms=1.0, frame_log=out / "frames.log")
    v.adaptive.clock = lambda: now[0]
    from pyglet.window import mouse
    info = {"frames": []}

    def frame():
        v.draw_frame()
        info["frames"].append({"status": v.status_text().splitlines()[0], "size": [v.renderer.width,
                               v.renderer.height], "layers": v.fur.params.layers, "draw": v.fur.params.draw,
                               "user_layers": v.params.layers, "shown": list(v.shown_image().shape)})

    v.time = 0.4
    frame()                                   # still: full quality
    x = 80
    for _ in range(6):                        # a drag: each event is input
        now[0] += 0.03
        v.controls.on_mouse_drag(x + 5, 60, 5, 0, mouse.LEFT, 0)
        x += 5
        frame()
    now[0] += 0.05
    v.set_params(frequency=330.0)             # a parameter change is input too
    frame()
    moving_shot = out / "moving_shot.npy"
    v.capture.save_image(moving_shot)                 # saved while moving: redrawn at full quality
    now[0] += 1.0                             # the input stopped
    frame()
    final = v.shown_image()
    cam = v.camera
    info.update(pose=v.scene.get_pose(v.camera_node).tolist(), znear=cam.znear, zfar=cam.zfar,
                yfov=cam.yfov, aspect=cam.aspectRatio, time=v.time, frequency=v.params.frequency)
    np.save(out / "final_raw.npy", final)
    # the blur: skipped while moving, back at full quality
    v.cycle_blur()
    passes = [v.blur.blur_pass.passes]
    v.controls.on_mouse_scroll(80, 60, 0, 1)          # a zoom is input
    frame()
    passes.append(v.blur.blur_pass.passes)
    now[0] += 1.0
    frame()
    passes.append(v.blur.blur_pass.passes)
    info["blur_passes"] = passes
    v.close()
    (out / "info.json").write_text(json.dumps(info))
''')


def _drive(tmp_path, adaptive: str):
    script = tmp_path / "drive.py"
    script.write_text(DRIVER)
    proc = _run([str(script), str(tmp_path), adaptive], None, timeout=120)
    assert proc.returncode == 0, proc.stderr[-4000:]
    return json.loads((tmp_path / "info.json").read_text()), np.load(tmp_path / "final_raw.npy")


def _reference(info) -> np.ndarray:
    """What OffscreenRenderer.render_rgba draws from the viewer's camera, params and time."""
    from furscene.geometry.loading import load_mesh
    from furscene.render.offscreen import OffscreenRenderer
    from furscene.render.scene import default_scene

    params = FurParams(layers=16, wind=False, frequency=info["frequency"])
    scene, _ = default_scene(load_mesh("teapot"), params, 160, 120)
    node = scene.main_camera_node
    scene.set_pose(node, np.array(info["pose"]))
    node.camera.znear, node.camera.zfar = info["znear"], info["zfar"]
    assert node.camera.yfov == info["yfov"] and node.camera.aspectRatio == info["aspect"]
    with OffscreenRenderer(160, 120, msaa=0) as r:
        return r.render_rgba(scene, time=info["time"])


def test_adaptive_viewer_moves_cheaply_then_reaches_full_quality(tmp_path):
    info, final = _drive(tmp_path, "on")
    *frames, zoomed, refined = info["frames"]
    assert frames[0]["status"] == "full quality" and frames[0]["size"] == [160, 120]
    moving = frames[1:-1]
    assert all(f["status"].startswith("moving: ") for f in moving), [f["status"] for f in moving]
    # over budget every frame: the controller went down the ladder, to a smaller render
    assert moving[-1]["size"][0] < 160 and moving[-1]["layers"] < 16 and moving[-1]["draw"] == "march"
    assert all(f["user_layers"] == 16 for f in frames)            # the user's parameters are kept
    assert all(f["shown"] == [120, 160, 4] for f in frames)       # shown at the window's size
    assert zoomed["status"].endswith("no blur") and refined["status"] == "full quality"
    before, moving_blur, still_blur = info["blur_passes"]
    assert moving_blur == before and still_blur > moving_blur     # no blur while moving, blur when still
    last = frames[-1]
    assert last["status"] == "full quality" and last["size"] == [160, 120]
    assert (last["layers"], last["draw"]) == (16, "instanced")
    ref = _reference(info)
    # the same renderer, shaders and EGL driver in both processes: the same pixels
    np.testing.assert_array_equal(final, ref)
    # a screenshot taken while moving is redrawn at full quality: the converged image (same
    # camera, parameters and time)
    # camera, parameters and time); .npy holds premultiplied linear RGBA: the same conversion
    from furscene.io.imageio import write_image

    write_image(tmp_path / "final.npy", final)
    np.testing.assert_array_equal(np.load(tmp_path / "moving_shot.npy"), np.load(tmp_path / "final.npy"))
    log = (tmp_path / "frames.log").read_text().splitlines()
    assert log[0].startswith("# furscene view frame log: adaptive on, budget 1.0 ms")
    rows = [line.split("\t") for line in log[2:]]
    assert len(rows) >= len(frames) and rows[-1][3:] == ["full", "160", "120", "full quality"]
    assert any(r[3] == "moving" and r[-1] != "full quality" for r in rows)


def test_no_adaptive_viewer_always_renders_full_quality(tmp_path):
    info, final = _drive(tmp_path, "off")
    assert info["blur_passes"][1] > info["blur_passes"][0]          # the blur runs on every frame
    for f in info["frames"]:
        assert f["status"] == "full quality (adaptive off)", f
        assert f["size"] == [160, 120] and (f["layers"], f["draw"]) == (16, "instanced")
    np.testing.assert_array_equal(final, _reference(info))
    log = (tmp_path / "frames.log").read_text().splitlines()
    assert log[0].startswith("# furscene view frame log: adaptive off")
    assert all(line.split("\t")[3] == "full" for line in log[2:])


def test_view_command_no_adaptive_flag_reaches_the_viewer(tmp_path):
    log = tmp_path / "f.log"
    proc = _run(["-m", "furscene.app.cli", "view", "teapot", "--size", "64x48", "--layers", "4", "--no-wind",
                 "--headless", "--quit-after", "0.3", "--no-adaptive", "--budget-ms", "20",
                 "--frame-log", str(log)], None, timeout=60)
    assert proc.returncode == 0, proc.stderr[-4000:]
    assert log.read_text().startswith("# furscene view frame log: adaptive off, budget 20.0 ms")


# ---------------------------------------------------------------- the drag benchmark
def test_dragbench_summary_reads_the_frame_log():
    from furscene.app.dragbench import summarise

    # while dragging: 45 intervals of 20 ms and 5 of 50 ms; then a 300 ms full-quality frame
    starts = 10.0 + np.concatenate([[0.0], np.cumsum([0.02] * 45 + [0.05] * 5)])
    rows = [[float(t), 15.0, None, "moving", 320, 240, "1/2 res, 12 layers, march, no blur"] for t in starts]
    rows.append([11.25, 300.0, None, "full", 640, 480, "full quality"])
    s = summarise(rows, t_down=9.7, t_up=11.2, warm_s=0.3)
    assert s["frames_dragging"] == 51
    assert s["interval_ms_median"] == pytest.approx(20.0)
    assert s["interval_ms_p90"] == pytest.approx(23.0)   # linear between the 45th and 46th of 50
    assert s["converge_s"] == pytest.approx(0.35)        # 11.25 + 0.3 - 11.2
    assert s["qualities_dragging"] == ["moving: 1/2 res, 12 layers, march, no blur"]
    assert summarise(rows[:-1], 9.7, 11.2)["converge_s"] is None


def test_real_pointer_drag_moves_cheaply_and_converges(display, tmp_path):
    # real X pointer events (xdotool) into a real window; no timing asserted, only what was shown
    import shutil

    if shutil.which("xdotool") is None:
        pytest.skip("xdotool is not installed (apt-get install xdotool)")
    # 240 moves (4 s) and 4 s watched after: a drag that begins while a full frame is being
    # drawn waits for it (1.5-2 s at 320x240 under load 23), so at load 15 a 40-move drag was over
    # after one moving frame and at load 23 a 1.5-s watch could end before the first full frame
    proc = _run(["-m", "furscene.app.dragbench", "--repeats", "1", "--only", "adaptive", "--moves", "240",
                 "--after", "4", "--out", str(tmp_path), "--", "--layers", "12", "--no-wind",
                 "--size", "320x240"], display, timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
    run = json.loads(proc.stdout.splitlines()[0])
    assert run["frames_dragging"] >= 3, run
    assert all(q.startswith("moving: ") for q in run["qualities_dragging"]), run
    assert run["converge_s"] is not None, run             # a full-quality frame came after the drag
    # the frames saved mid-drag were compared with the full-quality frames of their views
    assert run["shots"] == len(run["shot_flips"]) == len(list((tmp_path / "moving_0").glob("*.full.png")))
    assert all(0.0 < whole <= 1.0 and 0.0 < obj <= 1.0 for whole, obj in run["shot_flips"]), run


# ---------------------------------------------------------------- a moving frame and its view
SHOT_DRIVER = textwrap.dedent(r'''
    import json, sys
    from pathlib import Path
    import numpy as np
    import furscene.app.adaptive as adaptive
    from furscene.app.dragshots import EVERY, MovingCapture, full_quality, load_shot
    from furscene.app.viewer import Viewer
    from furscene.fur.params import FurParams

    out = Path(sys.argv[1])
    # every rung draws full quality: a saved moving frame must then be, bit for bit, the
    # full-quality frame another viewer draws from the view saved with it
    adaptive.LADDER = tuple(adaptive.Quality(1.0, None, False, True) for _ in adaptive.LADDER)
    params = FurParams(layers=6)                  # the wind on: the scene time must be kept
    v = Viewer("teapot", params, 96, 72, headless=True)
    v.presenter.after_show = MovingCapture(out, v)
    from pyglet.window import mouse               # after the viewer chose pyglet's headless platform
    now = [100.0]
    v.adaptive.clock = lambda: now[0]
    x = 30
    for k in range(2 * EVERY):
        if k == EVERY // 2:
            v.controls.toggle_turn_object()                # the object turns too: its pose is saved
        now[0] += 0.03
        v.time += 0.04
        v.controls.on_mouse_drag(x + 3, 36, 3, 1, mouse.LEFT, 0)
        x += 3
        v.draw_frame()
        assert v.adaptive.kind == "moving"
    shots = sorted(out.glob("moving_*.npz"))
    other = Viewer("teapot", params, 96, 72, headless=True)
    info = {"shots": len(shots), "diff": [], "moved": []}
    for path in shots:
        shot = load_shot(path)
        full = full_quality(other, shot)
        info["diff"].append(int(np.abs(full.astype(int) - shot["image"].astype(int)).max()))
    # and the home view differs from them: the comparison can tell views apart
    home = other.read_window()
    other.trackball.reset()
    other.draw_frame(full=True)
    info["moved"].append(int(np.abs(other.read_window().astype(int) - full.astype(int)).max()))
    other.close()
    v.close()
    print(json.dumps(info))
''')


def test_a_moving_frame_saved_mid_drag_is_redrawn_from_its_own_view(tmp_path):
    # dragbench's FLIP compares a moving frame with the full-quality frame "of the same view":
    # camera pose and clip planes, the object's pose and the scene time all travel with the shot
    script = tmp_path / "shots.py"
    script.write_text(SHOT_DRIVER)
    proc = _run([str(script), str(tmp_path / "shots")], None, timeout=300)
    assert proc.returncode == 0, proc.stderr[-4000:]
    info = json.loads(proc.stdout.strip().splitlines()[-1])
    assert info["shots"] == 2, info
    assert info["diff"] == [0, 0], info
    assert info["moved"][0] > 32, info


def test_a_low_resolution_copy_keeps_averages_and_loses_only_detail_finer_than_its_blocks():
    # dragbench's reference point: the full frame at 1/k resolution, stretched back as the window
    # stretches a reduced frame (bilinear between pixel centres)
    from furscene.app.dragshots import box_down, low_res_copy, stretch

    checker = (np.indices((48, 64)).sum(axis=0) % 2).astype(np.float32)[..., None].repeat(3, axis=-1)
    assert np.allclose(box_down(checker, 4), 0.5) and np.allclose(low_res_copy(checker, 4), 0.5)
    ramp = np.tile(np.arange(64, dtype=np.float32)[None, :, None], (48, 1, 3))
    copy = low_res_copy(ramp, 4)
    assert np.allclose(copy[:, 4:-4], ramp[:, 4:-4])             # a linear ramp survives inside
    assert copy[:, 0].max() == pytest.approx(1.5)                  # the edge holds its block's mean
    assert stretch(np.ones((3, 4, 1)), 12, 16).shape == (12, 16, 1)
    with pytest.raises(ParameterError, match="has no 4x4 block"):
        box_down(np.zeros((3, 3, 3)), 4)


def test_moving_frames_make_their_rungs_parameters_once_not_for_every_hud_line(monkeypatch):
    # FurParams.replace validates every field (ms a frame on llvmpipe): the HUD's quality words and
    # the frame log, asked every frame, use the parameters the rung keeps, not new ones
    made = []
    real = FurParams.replace
    monkeypatch.setattr(FurParams, "replace", lambda self, **kw: made.append(kw) or real(self, **kw))
    now = [100.0]
    a = Adaptive(clock=lambda: now[0])
    user = FurParams(layers=30)
    a.controller.level = len(LADDER) - 1
    for _ in range(10):
        a.note_input()
        a.begin_frame()
        a.shown_params(user)
        a.status(user), a.label(user)
    assert a.kind == "moving" and len(made) == 1            # the rung's, once
    assert a.status(user) == "moving: " + LADDER[-1].label(user) and a.label(user) == LADDER[-1].label(user)
