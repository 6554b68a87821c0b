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
           "AnimationWriter", "open_animation", "TimedRecorder", "read_animation", "gif_delays", "frames_in_file"]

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


def check_animation_path(path, fps: float, force: bool = False) -> Path:
    """Validate an animation's target and frame rate before any frame is rendered.

    Raises ValueError naming the problem: the extension, the folder, a rate
    outside (0, 1000] (GIF: (0, 50]), or ``.mp4`` without imageio-ffmpeg.
    """
    target = check_output_path(path, allowed=ANIMATION_EXTENSIONS, force=force)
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

    def __init__(self, target: Path, force: bool = False):
        self.target = target
        self.force = force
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
        check_output_path(self.target, allowed=ANIMATION_EXTENSIONS, force=self.force)  # made read-only meanwhile?
        os.replace(self.path, self.target)
        return self.target

    def abort(self) -> None:
        try:
            os.unlink(self.path)
        except OSError:
            pass


class _Spool:
    """Frames kept in an anonymous temporary file beside the target, not in memory.

    GIF needs every frame before it writes the first (its one palette is
    chosen from a sample of them), WebP's encoder takes them at the end; a
    list of arrays held 700 MB for 300 frames at 640x480. The file is
    unlinked from the start (``O_TMPFILE`` where the system has it), so it
    goes away with the process however that ends.
    """

    def __init__(self, folder: Path):
        self._file = tempfile.TemporaryFile(dir=folder)
        self.shape: Optional[Tuple[int, ...]] = None
        self.count = 0

    def append(self, pixels: np.ndarray) -> None:
        if self.shape is None:
            self.shape = pixels.shape
        self._file.write(np.ascontiguousarray(pixels, np.uint8).tobytes())
        self.count += 1

    def __getitem__(self, k: int) -> np.ndarray:
        if not 0 <= k < self.count:
            raise IndexError(k)
        n = int(np.prod(self.shape))
        self._file.flush()
        data = os.pread(self._file.fileno(), n, k * n)
        return np.frombuffer(data, np.uint8).reshape(self.shape)

    def close(self) -> None:
        self._file.close()


class _SpooledFrames:
    """Frames ``start..`` of a spool as one multi-frame image for Pillow's WebP writer,
    which takes ``n_frames`` and ``seek`` from it: one frame is decoded at a time."""

    def __init__(self, spool: _Spool, start: int):
        from PIL import Image

        self._spool, self._start, self._image = spool, start, Image
        self.n_frames = spool.count - start
        self._frame = None

    def seek(self, k: int) -> None:
        self._frame = self._image.fromarray(self._spool[self._start + k])

    def tell(self) -> int:
        return 0

    def __getattr__(self, name):
        return getattr(self._frame, name)


class _FfmpegPipe:
    """ffmpeg encoding raw RGB frames from its stdin to H.264 in ``path``, run here so that its
    exit status and its error message are seen (imageio-ffmpeg's ``write_frames`` drops both:
    on a full disk it returned as if the video were whole)."""

    def __init__(self, path: Path, size: Tuple[int, int], fps: float, target: Path):
        import subprocess
        import threading
        from collections import deque
        from fractions import Fraction

        exe = _ffmpeg().get_ffmpeg_exe()
        rate = str(Fraction(fps).limit_denominator())
        self.target = target
        cmd = [exe, "-y", "-f", "rawvideo", "-vcodec", "rawvideo", "-s", f"{size[0]}x{size[1]}",
               "-pix_fmt", "rgb24", "-r", rate, "-i", "-", "-an", "-vcodec", "libx264", "-pix_fmt", "yuv420p",
               "-crf", str(MP4_CRF), "-preset", "medium", "-movflags", "+faststart", "-v", "error",
               "-f", "mp4", str(path)]
        self._proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.DEVNULL,
                                      stderr=subprocess.PIPE, start_new_session=True)
        self._errors = deque(maxlen=20)
        self._reader = threading.Thread(target=self._read_errors, daemon=True)
        self._reader.start()

    def _read_errors(self) -> None:
        for line in self._proc.stderr:
            text = line.decode("utf-8", "replace").strip()
            if text:
                self._errors.append(text)

    def _failure(self, what: str) -> OSError:
        self._reader.join(timeout=5.0)
        said = self._errors[-1] if self._errors else f"exit status {self._proc.returncode}"
        return OSError(f"cannot write '{self.target}': {what} ({said})")

    def send(self, data: np.ndarray) -> None:
        try:
            self._proc.stdin.write(memoryview(data).cast("B"))
        except (BrokenPipeError, OSError):
            self._proc.wait()
            raise self._failure("ffmpeg stopped") from None

    def close(self) -> None:
        try:
            self._proc.stdin.close()
        except OSError:
            pass
        if self._proc.wait() != 0:
            raise self._failure("ffmpeg failed")
        self._reader.join(timeout=5.0)

    def kill(self) -> None:
        if self._proc.poll() is None:
            self._proc.kill()
        self._proc.wait()
        try:
            self._proc.stdin.close()
        except OSError:
            pass


def _check_written(path: Path, fmt: str, frames: int, target: Path) -> None:
    """Raise OSError unless ``path`` holds a whole animation (read back): an MP4 with all its
    ``frames``, a GIF that ends with its trailer, a WebP as long as its RIFF header says."""
    try:
        size = path.stat().st_size
        if size == 0:
            raise ValueError("it is empty")
        if fmt == "mp4":
            found = _ffmpeg().count_frames_and_secs(str(path))[0]
            if found != frames:
                raise ValueError(f"it holds {found} of its {frames} frames")
        else:
            with open(path, "rb") as f:
                head = f.read(12)
                f.seek(-1, os.SEEK_END)
                last = f.read(1)
            if fmt == "gif" and (head[:6] not in (b"GIF87a", b"GIF89a") or last != b";"):
                raise ValueError("it is cut short")
            if fmt == "webp" and (head[:4] != b"RIFF" or int.from_bytes(head[4:8], "little") + 8 != size):
                raise ValueError("it is cut short")
    except Exception as exc:   # whatever the reader raises, the file is unusable
        raise OSError(f"cannot write '{target}': the file written is not whole, the old one is kept "
                      f"({' '.join(str(exc).split())[:200] or type(exc).__name__})") from None


class AnimationWriter:
    """Frames in, one animated file out: ``append`` each frame, then ``close`` (or ``abort``).

    As a context manager it closes on success and aborts on any exception,
    KeyboardInterrupt included: the target is then untouched.
    """

    def __init__(self, path, fps: float = 30.0, *, alpha: bool = False, force: bool = False):
        self.target = check_animation_path(path, fps, force)
        self.force = bool(force)
        self.format = self.target.suffix.lower()[1:]
        if alpha and not keeps_alpha(self.target):
            raise ValueError(f"cannot write '{self.target}' with transparency: {self.format.upper()} has no "
                             "partial alpha (render on an opaque background, or write .webp)")
        self.fps = float(fps)
        self.alpha = bool(alpha)
        self.frames = 0
        self.size: Optional[Tuple[int, int]] = None
        self._durations: List[float] = []
        self._video: Optional[_FfmpegPipe] = None
        self._video_frames = 0
        self._clock = 0.0
        self._last: Optional[np.ndarray] = None
        self._tmp = _TempTarget(self.target, self.force)
        self._spool = None if self.format == "mp4" else _Spool(self.target.parent)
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
        try:
            if self.format == "mp4":
                self._send_video(pixels, duration)
            else:
                self._spool.append(pixels)
                self._durations.append(duration)
        except OSError as exc:   # a full disk, ffmpeg gone: nothing more can be written
            self.abort()
            if str(self.target) in str(exc):
                raise
            raise OSError(exc.errno, f"cannot write '{self.target}': {exc.strerror or exc}") from exc
        self.frames += 1

    def _send_video(self, rgb: np.ndarray, duration: float) -> None:
        h, w = rgb.shape[:2]
        if self._video is None:
            self._video = _FfmpegPipe(self._tmp.path, (w + w % 2, h + h % 2), self.fps, self.target)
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
                    self._video_frames = 1
                self._video.close()
                self._video = None
                written = self._video_frames
            elif self.format == "gif":
                written = self._write_gif()
            else:
                written = self._write_webp()
            # never rename a broken file over a good one: it must read back whole
            _check_written(self._tmp.path, self.format, written, self.target)
            self._done = True
            self._drop_spool()
            return self._tmp.commit()
        except BaseException:
            self.abort()
            raise

    def abort(self) -> None:
        """Drop everything; the target is left as it was."""
        self._done = True
        self._drop_spool()
        if self._video is not None:
            self._video.kill()
            self._video = None
        self._tmp.abort()

    def _drop_spool(self) -> None:
        if self._spool is not None:
            self._spool.close()
            self._spool = None

    def __enter__(self):
        return self

    def __exit__(self, exc_type, exc, tb):
        if exc_type is None:
            self.close()
        else:
            self.abort()

    def _palette(self):
        from PIL import Image

        n = self._spool.count
        picks = np.unique(np.linspace(0, n - 1, min(n, PALETTE_SAMPLE)).round().astype(int))
        h, w = self._spool.shape[:2]
        step = max(1, int(math.sqrt(h * w * len(picks) / 1_000_000)))  # at most ~1 Mpixel sampled
        sample = np.concatenate([self._spool[k][::step, ::step] for k in picks], axis=0)
        palette = Image.fromarray(sample).quantize(colors=256, method=Image.Quantize.MEDIANCUT,
                                                   dither=Image.Dither.NONE)
        # the sample's most frequent colour (a render's background) exactly: median cut gives each box its
        # mean, so a flat background shared a box with the fur's dark edges came out 10 levels off
        key = sample.reshape(-1, 3).astype(np.int32) @ np.array([65536, 256, 1], np.int32)
        unique, counts = np.unique(key, return_counts=True)
        top = int(unique[np.argmax(counts)])
        rgb = np.array([top >> 16, (top >> 8) & 255, top & 255])
        table = palette.getpalette()
        used = len(palette.getcolors())
        colours = np.asarray(table[:3 * used], np.int64).reshape(-1, 3)
        nearest = int(np.argmin(((colours - rgb) ** 2).sum(axis=1)))
        table[3 * nearest:3 * nearest + 3] = rgb.tolist()
        palette.putpalette(table)
        return palette

    def _write_gif(self) -> int:
        """Stream the GIF to the temporary file, one frame in memory at a time; returns the frames written."""
        from PIL import GifImagePlugin, Image
        from scipy.spatial import cKDTree

        palette = self._palette()
        colours = np.asarray(palette.getpalette()[:3 * len(palette.getcolors())], np.float64).reshape(-1, 3)
        tree = cKDTree(colours)
        table = palette.getpalette()
        kept, delays = gif_delays(self._durations)
        with open(self._tmp.path, "wb") as f:
            for n, (k, delay) in enumerate(zip(kept, delays)):
                # each pixel to its exactly nearest palette colour (Pillow's lookup is approximate)
                rgb = self._spool[k]
                key = rgb.reshape(-1, 3).astype(np.int32) @ np.array([65536, 256, 1], np.int32)
                unique, inverse = np.unique(key, return_inverse=True)   # each colour looked up once
                colour = np.stack([unique >> 16, (unique >> 8) & 255, unique & 255], axis=1).astype(np.float64)
                index = tree.query(colour)[1].astype(np.uint8)[inverse.ravel()]
                im = Image.fromarray(index.reshape(rgb.shape[:2]), mode="P")
                im.putpalette(table)
                if n == 0:   # the header: size, the one global palette, loop for ever
                    for piece in GifImagePlugin.getheader(im, table, {"loop": 0})[0]:
                        f.write(piece)
                for piece in GifImagePlugin.getdata(im, (0, 0), duration=10 * delay, loop=0):
                    f.write(piece)
            f.write(b";")
        return len(kept)

    def _write_webp(self) -> int:
        from PIL import Image

        first = Image.fromarray(self._spool[0])
        rest = [_SpooledFrames(self._spool, 1)] if self._spool.count > 1 else []
        first.save(self._tmp.path, format="WEBP", save_all=True, append_images=rest,
                   duration=_ms_delays(self._durations), loop=0, quality=WEBP_QUALITY, method=4,
                   lossless=False)
        return self._spool.count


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


def frames_in_file(path) -> int:
    """How many frames an animated file holds (an encoder merges repeated frames, and a GIF those
    under 2/100 s apart, so this can be fewer than were appended)."""
    p = Path(os.fspath(path))
    if p.suffix.lower() == ".mp4":
        return int(_ffmpeg().count_frames_and_secs(str(p))[0])
    from PIL import Image

    with Image.open(p) as im:
        return int(getattr(im, "n_frames", 1))
