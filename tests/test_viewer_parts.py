"""The viewer's parts without a window: what the key table calls on them, frame statistics,
screenshots and recordings, the blur's cycle.

The parts (furscene.app.capture, blur, framestats, controls) hold no GL of their
own, so they are tested here in-process; the window's behaviour through them
is tests/test_viewer.py's, test_adaptive.py's and test_motion.py's.
"""
from __future__ import annotations

import math
import re
import time

import numpy as np
import pytest

from furscene.app.blur import BLUR_CYCLE, BlurControl
from furscene.app.capture import Capture
from furscene.app.controls import Controls
from furscene.app.framestats import FrameStats
from furscene.io.imageio import read_image

PARTS = {"capture": Capture, "blur": BlurControl, "frame_stats": FrameStats, "controls": Controls}


def test_the_key_table_names_only_what_the_parts_have():
    """The key table and the status line call the viewer's parts by their own names (the viewer
    forwards none): each ``v.<part>.<name>`` they use is the part's."""
    import furscene.app.keys as keys

    used = set(re.findall(r"\bv\.(capture|blur|frame_stats|controls)\.(\w+)", _source(keys)))
    assert {part for part, _ in used} == set(PARTS), used      # every part is used by a key or the HUD
    for part, name in sorted(used):
        cls = PARTS[part]
        # a class attribute (method, property) or one the part's __init__ sets
        assert hasattr(cls, name) or re.search(rf"self\.{name}\b\s*[:=]", _source(cls.__init__)), \
            f"keys.py calls v.{part}.{name}, which {cls.__name__} does not have"


def test_the_window_sends_input_to_the_controls():
    from furscene.app.viewer import Viewer

    for event in ("on_key_press", "on_mouse_drag", "on_mouse_scroll"):
        assert callable(getattr(Controls, event)) and not hasattr(Viewer, event), event
    assert "push_handlers(self, self.controls)" in _source(Viewer.__init__)


def _source(obj) -> str:
    import inspect

    return inspect.getsource(obj)


def test_frame_stats_are_the_median_frame_time_and_interval():
    stats = FrameStats(window=3)
    assert math.isnan(stats.frame_time_ms) and math.isnan(stats.fps)
    for work, stamp in ((10.0, 0.0), (30.0, 0.1), (20.0, 0.3), (40.0, 0.35)):
        stats.add(work, stamp)
    assert list(stats.times_ms) == [30.0, 20.0, 40.0]        # the last 3
    assert stats.frame_time_ms == 30.0
    # stamps keep one more than the window: intervals 0.1, 0.2, 0.05 -> median 0.1 s
    assert stats.fps == pytest.approx(10.0)


def test_frame_stats_keep_moving_and_full_quality_frames_apart():
    stats = FrameStats(window=4)
    assert math.isnan(stats.full_frame_ms) and math.isnan(stats.moving_frame_ms)
    assert stats.summary() == "no frames"
    for work, full in ((500.0, True), (20.0, False), (22.0, False), (480.0, True), (24.0, False)):
        stats.add(work, 0.0, full=full)
    assert stats.moving_frame_ms == 22.0 and stats.full_frame_ms == 490.0
    assert stats.summary() == "moving 22.0 ms (3), full 490.0 ms (2)"
    assert stats.frame_time_ms == 23.0           # the last 4 of all kinds together, as before


def test_a_recording_says_the_frames_its_file_holds(tmp_path, capsys):
    import time

    from furscene.io.animation import read_animation

    cap = Capture(tmp_path)
    cap.start(tmp_path / "r.gif")
    t0 = time.perf_counter() - 1.0
    for k, stamp in enumerate((0.0, 0.005, 0.1, 0.105, 0.2, 0.205)):   # pairs 5 ms apart: GIF keeps one
        frame = np.zeros((6, 8, 4), np.float32)
        frame[..., 3] = 1.0
        frame[..., 0] = k / 6
        cap.frame(frame, t0 + stamp)
    cap.stop()
    frames, _ = read_animation(tmp_path / "r.gif")
    line = capsys.readouterr().out.strip()
    assert len(frames) == 3
    assert line.startswith(f"furscene view: recorded 3 frames to {tmp_path / 'r.gif'} (6 shown"), line


def test_capture_screenshot_saves_the_still_frame_to_the_next_free_name(tmp_path):
    frame = np.zeros((6, 8, 4), np.float32)
    frame[..., 0], frame[..., 3] = 1.0, 1.0
    calls = []
    cap = Capture(tmp_path, still=lambda: calls.append(1) or frame)
    (tmp_path / "furscene_view_001.png").write_bytes(b"taken")
    path = cap.screenshot()
    assert path == str(tmp_path / "furscene_view_002.png") and calls == [1]
    img = read_image(path)
    assert img.shape[:2] == (6, 8) and np.allclose(img[..., 0], 1.0) and np.allclose(img[..., 1], 0.0)
    assert cap.message("") == f"saved {path}"
    with pytest.raises(ValueError, match="no frame to save"):
        Capture(tmp_path).save_image(tmp_path / "x.png")


def test_capture_toggle_starts_and_writes_a_recording(tmp_path):
    from furscene.io.animation import read_animation

    cap = Capture(tmp_path)
    cap.toggle()
    assert cap.recording and cap.recording_path == str(tmp_path / "furscene_view_001.gif")
    frame = np.full((4, 4, 4), 0.5, np.float32)
    cap.frame(frame, time.perf_counter())   # the capture's clock: stop() ends the frame now
    cap.toggle()
    assert not cap.recording
    frames, _ = read_animation(tmp_path / "furscene_view_001.gif")
    assert len(frames) == 1 and frames[0].shape[:2] == (4, 4)


def test_blur_cycles_off_full_edges_and_makes_its_pass_once():
    class _Renderer:
        program_cache = None   # BlurPass allocates GL only when applied

    blur = BlurControl(_Renderer(), scene=None)
    modes = [blur.cycle() for _ in range(len(BLUR_CYCLE) + 1)]
    assert modes == ["full", "edges", None, "full"]
    first = blur.blur_pass
    assert first is not None and blur.mode == "full"
    blur.cycle()
    assert blur.blur_pass is first


def test_the_hud_lays_out_its_live_numbers_at_most_every_period_while_moving():
    # pyglet lays a label out again on every text change (as costly as a moving frame's render
    # on llvmpipe): while moving, a change of the live line alone waits for the period
    from types import SimpleNamespace

    from furscene.app.window import STATUS_PERIOD_S, Overlay

    class Label:
        def __init__(self, text, **kw):
            self._text, self.layouts = text, 0
            self.content_height = self.content_width = 10
            self.x = self.y = 0

        @property
        def text(self):
            return self._text

        @text.setter
        def text(self, value):
            self._text, self.layouts = value, self.layouts + 1

    class Shape(SimpleNamespace):
        def __init__(self, *a, **kw):
            super().__init__(x=0, y=0, width=0, height=0)

    batch = SimpleNamespace(draw=lambda: None)
    pyglet = SimpleNamespace(graphics=SimpleNamespace(Batch=lambda: batch), text=SimpleNamespace(Label=Label),
                             shapes=SimpleNamespace(Rectangle=Shape))
    GL = SimpleNamespace(glDisable=lambda *a: None, glBindVertexArray=lambda *a: None,
                         glUseProgram=lambda *a: None, GL_DEPTH_TEST=0, GL_CULL_FACE=0)
    window = SimpleNamespace(get_size=lambda: (640, 480))
    o = Overlay(pyglet, window, "help", "moving: a\n10 ms 1.0 fps\nlayers 30")
    label = o._status
    o.draw(GL, "moving: a\n11 ms 1.1 fps\nlayers 30", False, moving=True, now=10.0)
    assert label.layouts == 1                        # the first change is shown at once
    for k in range(1, 10):                           # frames 10 ms apart: the live line waits
        o.draw(GL, f"moving: a\n{11 + k} ms 1.1 fps\nlayers 30", False, moving=True, now=10.0 + 0.01 * k)
    assert label.layouts == 1 and label.text.split("\n")[1] == "11 ms 1.1 fps"
    o.draw(GL, "moving: b\n30 ms 1.1 fps\nlayers 30", False, moving=True, now=10.1)     # the quality changed
    o.draw(GL, "moving: b\n31 ms 1.1 fps\nlayers 31", False, moving=True, now=10.11)    # a parameter changed
    assert label.layouts == 3 and label.text == "moving: b\n31 ms 1.1 fps\nlayers 31"
    o.draw(GL, "moving: b\n32 ms 1.1 fps\nlayers 31", False, moving=True, now=10.11 + STATUS_PERIOD_S)
    assert label.layouts == 4
    o.draw(GL, "full quality\n600 ms\nlayers 31", False)                   # still frames: every change
    o.draw(GL, "full quality\n601 ms\nlayers 31", False)
    assert label.layouts == 6



def test_the_window_is_cleared_before_every_frame_is_copied_into_it():
    # even under a copy that covers it: without the clear the cheapest moving rung's frame cost
    # 33-35 ms against 18-22 with it in a real window on llvmpipe (docs/drag.md, interleaved bench)
    from furscene.app.window import blit

    calls = []

    class GL:
        GL_DRAW_FRAMEBUFFER = GL_READ_FRAMEBUFFER = GL_FRAMEBUFFER = GL_COLOR_BUFFER_BIT = 1
        GL_DEPTH_BUFFER_BIT = 2
        GL_NEAREST, GL_LINEAR = "nearest", "linear"

        def __getattr__(self, name):
            return lambda *args: calls.append((name, args))

    blit(GL(), 7, (640, 480), (160, 120), (640, 480))      # a 1/4-res moving frame, stretched
    blit(GL(), 7, (640, 480), (640, 480))                  # a full frame, 1:1
    names = [n for n, _ in calls]
    assert names.count("glClear") == 2 and names.count("glBlitFramebuffer") == 2
    assert [a[0] for n, a in calls if n == "glClear"] == [1 | 2, 1 | 2]      # colour and depth
    assert all(names.index("glClear", i) < names.index("glBlitFramebuffer", i)
               for i in (0, names.index("glBlitFramebuffer") + 1))
    assert [a[-1] for n, a in calls if n == "glBlitFramebuffer"] == ["linear", "nearest"]
