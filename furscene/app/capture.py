"""What the viewer saves: screenshots, their file names, the recorder, the HUD's messages.

No GL here: the viewer hands over the frames it shows (float RGBA arrays)
and this writes them, so :class:`furscene.app.viewer.Viewer` stays state,
events and drawing.
"""
from __future__ import annotations

import time as _time
from pathlib import Path
from typing import Callable, Optional, Tuple

__all__ = ["Capture", "RECORD_FPS"]

RECORD_FPS = 30.0
"""Frame rate of an MP4 recording (GIF and WebP keep each frame's own time)."""


class Capture:
    """Screenshots and recordings into ``folder`` (``furscene_view_NNN.png`` / ``.gif``).

    ``still()`` gives the frame a screenshot saves: (H, W, 4) float32 display-encoded
    RGBA, top row first, at full quality (the viewer redraws a moving frame first).
    """

    def __init__(self, folder=".", still: Optional[Callable] = None):
        self.folder = Path(folder)
        self._still = still
        self._recorder = None
        self.recording_path: Optional[str] = None
        self._message: Tuple[str, float] = ("", 0.0)

    def say(self, text: str, seconds: float = 3.0) -> None:
        """Show ``text`` in the HUD for ``seconds``."""
        self._message = (text, _time.perf_counter() + seconds)

    def message(self, default: str) -> str:
        """The HUD's message now: the last one said, while it lasts, else ``default``."""
        return self._message[0] if _time.perf_counter() < self._message[1] else default

    def next_free(self, ext: str) -> Path:
        k = 1
        while (self.folder / f"furscene_view_{k:03d}.{ext}").exists():
            k += 1
        return self.folder / f"furscene_view_{k:03d}.{ext}"

    def saved(self, path) -> str:
        print(f"furscene view: saved {path}")
        self.say(f"saved {path}")
        return str(path)

    # -- screenshots --------------------------------------------------------
    def save_image(self, path) -> str:
        """Write the frame ``still()`` gives (no overlay) to ``path`` (.png or .npy)."""
        from ..io.imageio import write_image

        if self._still is None:
            raise ValueError("this Capture has no frame to save: give Capture(still=...)")
        write_image(path, self._still(), alpha=True)
        return str(path)

    def screenshot(self) -> str:
        """Save the frame as the next free ``furscene_view_NNN.png``, and say so."""
        return self.saved(self.save_image(self.next_free("png")))

    # -- recording ----------------------------------------------------------
    @property
    def recording(self) -> bool:
        return self._recorder is not None

    def start(self, path=None) -> str:
        """Record each frame handed to :meth:`frame` from now on to ``path`` (.gif, .webp,
        .mp4; default the next free ``furscene_view_NNN.gif``)."""
        from ..io.animation import AnimationWriter, TimedRecorder

        self.stop()
        path = self.next_free("gif") if path is None else path
        self._recorder = TimedRecorder(AnimationWriter(path, RECORD_FPS))
        self.recording_path = str(path)
        self.say(f"recording {path}", 2.0)
        return str(path)

    def frame(self, image, stamp: float) -> None:
        """One frame shown at ``stamp`` (perf_counter seconds); ignored when not recording."""
        if self._recorder is not None:
            self._recorder.frame(image, stamp)

    def toggle(self) -> None:
        """Start a recording to the next free name, or write the one in progress."""
        if self.recording:
            self.stop()
        else:
            self.start()

    def stop(self) -> Optional[str]:
        """Write the recording (the last frame lasts until now); returns its path, None if none."""
        rec, self._recorder = self._recorder, None
        if rec is None:
            return None
        path = str(rec.stop(_time.perf_counter()))
        from ..io.animation import frames_in_file

        held, shown = frames_in_file(path), rec.writer.frames
        merged = (f" ({shown} shown: the file merges frames that repeat or come under 20 ms apart)"
                  if held != shown else "")
        print(f"furscene view: recorded {held} frames to {path}{merged}")
        self.say(f"saved {path}")
        return path

    def abort(self) -> None:
        """Drop a recording in progress: no partial file."""
        if self._recorder is not None:
            self._recorder.abort()
            self._recorder = None
