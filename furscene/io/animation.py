"""Animated files: GIF and WebP through Pillow, MP4 through the optional ``imageio-ffmpeg``.

Frames go in as the renderer gives them (display-encoded float RGBA, top row
first), each with how long it is shown; :meth:`AnimationWriter.close` writes
one file. Everything goes to a temporary file beside the target that is
renamed onto it only when complete, so an interrupted render (Ctrl-C) never
leaves a partial file under the target's name. No GL here.

* GIF: one 256-colour palette for the whole animation, chosen from a sample of
  its frames, and no dithering, so the fur's hairs do not crawl from frame to
  frame; delays are whole 1/100 s, kept on the true clock by carrying the
  rounding over (30 fps plays 3, 4, 3 cs). No partial alpha: opaque frames only.
* WebP: animated, lossy at :data:`WEBP_QUALITY`, alpha kept if asked.
* MP4: H.264, yuv420p (what every player takes), constant frame rate; frames of
  other lengths (the viewer's real frame times) are repeated or dropped to
  that rate. Odd sizes are padded by one edge row/column (yuv420p needs even).
"""
from __future__ import annotations

import math
import os
import tempfile
from pathlib import Path
from typing import List, Optional, Sequence, Tuple

import numpy as np

from .imageio import check_output_path, straight_from_premultiplied, to_uint8

__all__ = ["ANIMATION_EXTENSIONS", "GIF_MAX_FPS", "PALETTE_SAMPLE", "WEBP_QUALITY", "MP4_CRF",
           "VIDEO_EXTRA_HINT", "is_animation_path", "keeps_alpha", "check_animation_path",
           "AnimationWriter", "open_animation", "TimedRecorder", "read_animation", "gif_delays"]

ANIMATION_EXTENSIONS = (".gif", ".webp", ".mp4")
GIF_MAX_FPS = 50.0
"""GIF delays are whole 1/100 s and browsers slow any delay under 2/100 s down to 1/10 s."""
PALETTE_SAMPLE = 16
"""Frames, evenly spaced, the GIF palette is chosen from."""
WEBP_QUALITY = 90
MP4_CRF = 18
"""x264 constant rate factor: 18 is visually lossless for most content."""
VIDEO_EXTRA_HINT = "pip install 'furscene[video]'"

_MAX_TEMP_STEM = 80


def is_animation_path(path) -> bool:
    """Whether ``path`` names one animated file (by its extension)."""
    return Path(os.fspath(path)).suffix.lower() in ANIMATION_EXTENSIONS


def keeps_alpha(path) -> bool:
    """Whether the format of ``path`` stores partial transparency (WebP does; GIF and MP4 do not)."""
    return Path(os.fspath(path)).suffix.lower() == ".webp"


def _ffmpeg():
    try:
        import imageio_ffmpeg
    except ImportError:
        raise ValueError(f"writing .mp4 needs imageio-ffmpeg, which is not installed: {VIDEO_EXTRA_HINT}") \
            from None
    return imageio_ffmpeg


def check_animation_path(path, fps: float) -> Path:
    """Validate an animation's target and frame rate before any frame is rendered.

    Raises ValueError naming the problem: the extension, the folder, a rate
    outside (0, 1000] (GIF: (0, 50]), or ``.mp4`` without imageio-ffmpeg.
    """
    target = check_output_path(path, allowed=ANIMATION_EXTENSIONS)
    if isinstance(fps, bool) or not isinstance(fps, (int, float, np.integer, np.floating)) \
            or not math.isfinite(fps) or not 0.0 < fps <= 1000.0:
        raise ValueError(f"fps must be a number in (0, 1000], got {fps!r}")
    ext = target.suffix.lower()
    if ext == ".gif" and fps > GIF_MAX_FPS:
        raise ValueError(f"GIF plays at most {GIF_MAX_FPS:g} fps (its delays are whole 1/100 s), got fps {fps:g}:"
                         " use a lower --fps, .webp or .mp4")
    if ext == ".mp4":
        _ffmpeg()
    return target


MAX_GIF_DELAY_CS = 65535
"""Longest GIF frame delay, 1/100 s (a 16-bit field)."""
MAX_WEBP_DELAY_MS = 2 ** 24 - 1
"""Longest WebP frame duration, ms (a 24-bit field)."""


def gif_delays(durations: Sequence[float]) -> Tuple[List[int], List[int]]:
    """GIF frame delays in 1/100 s for frames shown ``durations`` seconds.

    Frame starts are rounded on the running clock, so rounding never adds up;
    a frame that would start within 2/100 s of the last one kept is dropped
    (the one before it is shown longer). Returns (kept frame indices, delays).
    """
    starts = np.concatenate([[0.0], np.cumsum(durations)])
    kept, stamps = [0], [0]
    for k in range(1, len(durations)):
        cs = int(round(starts[k] * 100.0))
        if cs - stamps[-1] >= 2:
            kept.append(k)
            stamps.append(cs)
    end = max(int(round(starts[-1] * 100.0)), stamps[-1] + 2)
    # a GIF delay is 16 bits of 1/100 s: a longer frame (a viewer recording left
    # still for minutes) is shown for the longest delay the format holds
    delays = [min(b - a, MAX_GIF_DELAY_CS) for a, b in zip(stamps, stamps[1:] + [end])]
    return kept, delays


def _ms_delays(durations: Sequence[float]) -> List[int]:
    """Whole-millisecond delays on the running clock (WebP)."""
    ends = np.rint(np.cumsum(durations) * 1000.0).astype(np.int64)
    return [min(max(int(d), 1), MAX_WEBP_DELAY_MS) for d in np.diff(np.concatenate([[0], ends]))]


class _TempTarget:
    """A temporary file beside ``target``, renamed onto it by :meth:`commit`, removed by :meth:`abort`."""

    def __init__(self, target: Path):
        self.target = target
        fd, name = tempfile.mkstemp(dir=target.parent, prefix="." + target.name[:_MAX_TEMP_STEM] + ".",
                                    suffix=".tmp")
        os.close(fd)
        self.path = Path(name)

    def commit(self) -> Path:
        with open(self.path, "rb+") as f:
            os.fsync(f.fileno())
        mask = os.umask(0o022)
        os.umask(mask)
        try:  # mkstemp makes 0600; give what open() would
            os.chmod(self.path, 0o666 & ~mask)
        except OSError:
            pass
        os.replace(self.path, self.target)
        return self.target

    def abort(self) -> None:
        try:
            os.unlink(self.path)
        except OSError:
            pass


class AnimationWriter:
    """Frames in, one animated file out: ``append`` each frame, then ``close`` (or ``abort``).

    As a context manager it closes on success and aborts on any exception,
    KeyboardInterrupt included: the target is then untouched.
    """

    def __init__(self, path, fps: float = 30.0, *, alpha: bool = False):
        self.target = check_animation_path(path, fps)
        self.format = self.target.suffix.lower()[1:]
        if alpha and not keeps_alpha(self.target):
            raise ValueError(f"cannot write '{self.target}' with transparency: {self.format.upper()} has no "
                             "partial alpha (render on an opaque background, or write .webp)")
        self.fps = float(fps)
        self.alpha = bool(alpha)
        self.frames = 0
        self.size: Optional[Tuple[int, int]] = None
        self._buffered: List[np.ndarray] = []
        self._durations: List[float] = []
        self._video = None
        self._video_frames = 0
        self._clock = 0.0
        self._last: Optional[np.ndarray] = None
        self._tmp = _TempTarget(self.target)
        self._done = False

    # -- frames -------------------------------------------------------------
    def append(self, rgba, duration: Optional[float] = None) -> None:
        """Add one frame (H, W, 4) display-encoded float RGBA, shown ``duration`` s (default 1/fps)."""
        if self._done:
            raise ValueError(f"animation '{self.target}' is already closed")
        x = np.asarray(rgba)
        if x.ndim != 3 or x.shape[2] != 4 or not np.issubdtype(x.dtype, np.floating):
            raise ValueError(f"an animation frame must be a float (H, W, 4) RGBA array, got {x.dtype} {x.shape}")
        duration = 1.0 / self.fps if duration is None else float(duration)
        if not (math.isfinite(duration) and duration > 0.0):
            raise ValueError(f"frame duration must be a positive number of seconds, got {duration!r}")
        size = (x.shape[1], x.shape[0])
        if self.size is None:
            self.size = size
        elif size != self.size:
            raise ValueError(f"frame {self.frames} is {size[0]}x{size[1]}, the animation is "
                             f"{self.size[0]}x{self.size[1]}")
        x = np.nan_to_num(x, nan=0.0, posinf=1.0, neginf=0.0)
        # frames are premultiplied (the renderer's blend); a file with alpha
        # stores straight colour, as write_image's PNGs do
        pixels = to_uint8(straight_from_premultiplied(x)) if self.alpha else to_uint8(x)[..., :3]
        if self.format == "mp4":
            self._send_video(pixels, duration)
        else:
            self._buffered.append(np.ascontiguousarray(pixels))
            self._durations.append(duration)
        self.frames += 1

    def _send_video(self, rgb: np.ndarray, duration: float) -> None:
        h, w = rgb.shape[:2]
        if self._video is None:
            ffmpeg = _ffmpeg()
            self._video = ffmpeg.write_frames(
                str(self._tmp.path), (w + w % 2, h + h % 2), pix_fmt_in="rgb24", pix_fmt_out="yuv420p",
                fps=self.fps, quality=None, macro_block_size=1, ffmpeg_log_level="error",
                output_params=["-crf", str(MP4_CRF), "-preset", "medium", "-movflags", "+faststart",
                               "-f", "mp4"])
            self._video.send(None)
        if w % 2 or h % 2:
            rgb = np.pad(rgb, ((0, h % 2), (0, w % 2), (0, 0)), mode="edge")
        start, self._clock = self._clock, self._clock + duration
        # output frame j (at j / fps) shows the input frame covering that instant
        n = math.ceil(self._clock * self.fps - 1e-6) - math.ceil(start * self.fps - 1e-6)
        data = np.ascontiguousarray(rgb)
        for _ in range(n):
            self._video.send(data)
        self._video_frames += n
        self._last = data

    # -- finish -------------------------------------------------------------
    def close(self) -> Path:
        """Write the file and rename it onto the target; returns the target."""
        if self._done:
            return self.target
        try:
            if self.frames == 0:
                raise ValueError(f"animation '{self.target}' has no frames")
            if self.format == "mp4":
                if self._video_frames == 0:
                    self._video.send(self._last)
                self._video.close()
                self._video = None
            elif self.format == "gif":
                self._write_gif()
            else:
                self._write_webp()
            self._done = True
            return self._tmp.commit()
        except BaseException:
            self.abort()
            raise

    def abort(self) -> None:
        """Drop everything; the target is left as it was."""
        self._done = True
        self._buffered.clear()
        if self._video is not None:
            try:
                self._video.close()
            except Exception:  # ffmpeg may already be gone (Ctrl-C reaches it too)
                pass
            self._video = None
        self._tmp.abort()

    def __enter__(self):
        return self

    def __exit__(self, exc_type, exc, tb):
        if exc_type is None:
            self.close()
        else:
            self.abort()

    def _palette(self):
        from PIL import Image

        n = len(self._buffered)
        picks = np.unique(np.linspace(0, n - 1, min(n, PALETTE_SAMPLE)).round().astype(int))
        h, w = self._buffered[0].shape[:2]
        step = max(1, int(math.sqrt(h * w * len(picks) / 1_000_000)))  # at most ~1 Mpixel sampled
        sample = np.concatenate([self._buffered[k][::step, ::step] for k in picks], axis=0)
        return Image.fromarray(sample).quantize(colors=256, method=Image.Quantize.MEDIANCUT,
                                                dither=Image.Dither.NONE)

    def _write_gif(self) -> None:
        from PIL import Image
        from scipy.spatial import cKDTree

        palette = self._palette()
        colours = np.asarray(palette.getpalette()[:3 * len(palette.getcolors())], np.float64).reshape(-1, 3)
        tree = cKDTree(colours)
        kept, delays = gif_delays(self._durations)
        images = []
        for k in kept:  # each pixel to its exactly nearest palette colour (Pillow's lookup is approximate)
            rgb = self._buffered[k]
            key = rgb.reshape(-1, 3).astype(np.int32) @ np.array([65536, 256, 1], np.int32)
            unique, inverse = np.unique(key, return_inverse=True)   # each colour looked up once
            colour = np.stack([unique >> 16, (unique >> 8) & 255, unique & 255], axis=1).astype(np.float64)
            index = tree.query(colour)[1].astype(np.uint8)[inverse.ravel()]
            im = Image.fromarray(index.reshape(rgb.shape[:2]), mode="P")
            im.putpalette(palette.getpalette())
            images.append(im)
        images[0].save(self._tmp.path, format="GIF", save_all=True, append_images=images[1:],
                       duration=[10 * d for d in delays], loop=0, optimize=False)

    def _write_webp(self) -> None:
        from PIL import Image

        images = [Image.fromarray(p) for p in self._buffered]
        images[0].save(self._tmp.path, format="WEBP", save_all=True, append_images=images[1:],
                       duration=_ms_delays(self._durations), loop=0, quality=WEBP_QUALITY, method=4,
                       lossless=False)


def open_animation(path, fps: float = 30.0, *, alpha: bool = False) -> AnimationWriter:
    """An :class:`AnimationWriter` for ``path`` (.gif, .webp or .mp4)."""
    return AnimationWriter(path, fps, alpha=alpha)


class TimedRecorder:
    """Frames stamped with the clock in, frames with durations out: each frame lasts until the next.

    For recording what a window showed at its real frame rate: call
    :meth:`frame` with each image shown and the time it was shown, then
    :meth:`stop` with the time the recording ended.
    """

    def __init__(self, writer: AnimationWriter):
        self.writer = writer
        self._pending: Optional[Tuple[np.ndarray, float]] = None

    def frame(self, rgba, stamp: float) -> None:
        if self._pending is not None:
            image, t0 = self._pending
            self.writer.append(image, max(stamp - t0, 1e-6))
        self._pending = (np.array(rgba, copy=True), float(stamp))

    def stop(self, stamp: float) -> Path:
        """Write the last frame (shown until ``stamp``) and close the file."""
        if self._pending is not None:
            image, t0 = self._pending
            self._pending = None
            self.writer.append(image, max(stamp - t0, 1.0 / self.writer.fps))
        return self.writer.close()

    def abort(self) -> None:
        self._pending = None
        self.writer.abort()


def read_animation(path) -> Tuple[List[np.ndarray], List[float]]:
    """The frames (uint8 (H, W, 3), or (H, W, 4) for a WebP with alpha) and their durations in s."""
    p = Path(os.fspath(path))
    ext = p.suffix.lower()
    if ext == ".mp4":
        ffmpeg = _ffmpeg()
        reader = ffmpeg.read_frames(str(p))
        meta = next(reader)
        w, h = meta["size"]
        frames = [np.frombuffer(b, np.uint8).reshape(h, w, 3).copy() for b in reader]
        return frames, [1.0 / meta["fps"]] * len(frames)
    if ext not in (".gif", ".webp"):
        raise ValueError(f"cannot read '{p}': unsupported extension '{p.suffix}' (use .gif, .webp or .mp4)")
    from PIL import Image, ImageSequence

    frames, durations = [], []
    with Image.open(p) as im:
        mode = "RGBA" if ext == ".webp" and "A" in im.mode else "RGB"
        for f in ImageSequence.Iterator(im):
            frames.append(np.asarray(f.convert(mode)).copy())
            durations.append(f.info.get("duration", 0) / 1000.0)
    return frames, durations
