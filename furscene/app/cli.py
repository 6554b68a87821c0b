"""The ``furscene`` command: ``furscene render MESH -o OUT ...``.

Every user error (bad argument, unreadable mesh, unwritable output) prints
one line ``furscene: error: ...`` on stderr and exits 2, with no traceback
and no output file left behind.
"""
from __future__ import annotations

import argparse
import contextlib
import json
import math
import os
import sys
import warnings
from typing import List, Optional, Sequence

from .._version import __version__
from ..fur.params import ParameterError
from .adaptive import DEFAULT_BUDGET_MS
from .batch import add_batch_parser
from .options import (DEFAULT_SIZE, add_background_option, add_fur_options, add_preset_option, apply_preset,
                      finite, given_options, params_from_args, preset_named, size, warn_inert_options)

__all__ = ["main", "build_parser", "parse_args"]


class CliError(Exception):
    """A user error: printed as one line, exit code 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, no usage dump
        raise CliError(message)


_RENDER_EPILOG = """\
output formats:
  .png   8-bit RGBA (RGB with --background); .npy float32 linear RGBA
  .gif   one animated GIF: one palette for all frames, no dithering, at most 50 fps
  .webp  one animated WebP (keeps the transparent background)
  .mp4   H.264 video; needs the video extra: pip install 'furscene[video]'
  other  with --frames K > 1: a %d pattern, one image per frame (e.g. f_%03d.png)
GIF and MP4 have no partial alpha: without --background they get 0.1,0.12,0.15.
"""

_VIEW_EPILOG = """\
in the window: H shows every key (or run 'furscene view --keys'); drag rotates,
shift-drag or right-drag pans, scroll zooms; V starts and stops recording
(furscene_view_NNN.gif), S saves a screenshot, Space pauses, Q quits.
"""


class _KeysAction(argparse.Action):
    """``--keys``: print the viewer's key table and exit."""

    def __init__(self, option_strings, dest, **kw):
        super().__init__(option_strings, dest, nargs=0, default=argparse.SUPPRESS, **kw)

    def __call__(self, parser, namespace, values, option_string=None):
        from .keys import help_text

        print(help_text())
        parser.exit(0)


def build_parser(preset: Optional[str] = None) -> argparse.ArgumentParser:
    """The command's parser; ``preset`` (a name in options.PRESETS) sets the render command's defaults."""
    p = _Parser(prog="furscene", description="Real-time procedural shell fur for any mesh.")
    p.commands = {}
    p.add_argument("--version", action="version", version=f"furscene {__version__}")
    sub = p.add_subparsers(dest="command", parser_class=_Parser)
    raw = argparse.RawDescriptionHelpFormatter
    r = sub.add_parser("render", help="render a furry mesh headless to an image or an animation",
                       epilog=_RENDER_EPILOG, formatter_class=raw)
    r.add_argument("mesh", help="'sphere', 'teapot', or a mesh file (OBJ, PLY, STL, OFF, GLB/glTF)")
    r.add_argument("-o", "--output", required=True,
                   help="output file: .png (8-bit, straight alpha), .npy (float32 premultiplied linear RGBA), "
                        "or an animation .gif, .webp, .mp4; for several frames as images, a %%d pattern "
                        "(see below)")
    r.add_argument("--force", action="store_true",
                   help="replace an output file even if it is read-only (refused otherwise, as cp would)")
    r.add_argument("--size", type=size, default=DEFAULT_SIZE, metavar="WxH",
                   help="image size in pixels (default 640x480)")
    r.add_argument("--time", type=finite, default=0.0, metavar="SECONDS",
                   help="scene time of the first frame, seconds (default 0); with --animation, its "
                        "animation time")
    add_animation_option(r)
    r.add_argument("--supersample", type=int, default=1, metavar="K",
                   help="render KxK larger and filter down (default 1)")
    r.add_argument("--frames", type=int, default=1, metavar="K",
                   help="render K frames, 1/FPS seconds of scene time apart (default 1)")
    r.add_argument("--fps", type=finite, default=30.0,
                   help="frames per second: the scene time step and the animation file's rate, "
                        "(0, 1000], GIF at most 50 (default 30)")
    r.add_argument("--turntable", type=finite, nargs="?", const=360.0, default=None, metavar="DEGREES",
                   help="orbit the camera DEGREES (default 360: once round) about the object's vertical "
                        "axis over the frames, keeping the framing; the light turns with the camera")
    r.add_argument("--quiet", action="store_true",
                   help="no progress bar (it shows on stderr only when stderr is a terminal)")
    r.add_argument("--stats", action="store_true",
                   help="print one JSON line: median and minimum ms per frame, GL renderer, and the ms "
                        "of each pass (skin, fur, fins, polygon, post, readback; submit and cpu) timed "
                        "on as many extra frames")
    r.add_argument("--msaa", type=int, default=0, help="multisample count: 0 (off, the default), 2, 4, 8 or 16")
    add_background_option(r, "default: transparent; 0.1,0.12,0.15 for GIF and MP4")
    r.add_argument("--target-error", type=finite, default=None, metavar="E",
                   help="pick the fastest calibrated configuration whose predicted FLIP, times the "
                        "calibration's cross-validated margin, stays under E")
    r.add_argument("--budget-ms", type=finite, default=None, metavar="T",
                   help="pick the lowest-error calibrated configuration predicted to fit in T ms")
    add_fur_options(r)
    add_preset_option(r)
    apply_preset(r, preset)
    p.commands["render"] = r
    i = sub.add_parser("info", help="what a mesh file holds and what the fur takes from it")
    i.add_argument("mesh", help="'sphere', 'teapot', or a mesh file (OBJ, PLY, STL, OFF, GLB/glTF)")
    b = sub.add_parser("bench", help="measure frame time against error on this machine")
    b.add_argument("--quick", action="store_true", help="a subset that runs in a few minutes")
    b.add_argument("--out", default="bench-out", metavar="DIR", help="output folder (default bench-out)")
    b.add_argument("--curves", action="store_true",
                   help="only the error curves the automatic quality ships (assets/quality_curves.json), "
                        "keeping the time model it has")
    b.add_argument("--times", action="store_true",
                   help="only frame times of each fur pattern and march slab count, in pairs with the report "
                        "pattern's, fitted against the time model this renderer has (its own, else the shipped)")
    b.add_argument("--tiny", action="store_true", help=argparse.SUPPRESS)
    v = sub.add_parser("view", help="open an interactive window (pyglet) on a furry mesh",
                       epilog=_VIEW_EPILOG, formatter_class=raw)
    v.add_argument("mesh", help="'sphere', 'teapot', or a mesh file (OBJ, PLY, STL, OFF, GLB/glTF)")
    v.add_argument("--keys", action=_KeysAction, help="print the window's keys and exit")
    add_animation_option(v)
    v.add_argument("--size", type=size, default=DEFAULT_SIZE, metavar="WxH",
                   help="window size in pixels (default 640x480)")
    add_background_option(v, "default: black, shown through the transparent render")
    v.add_argument("--screenshot", metavar="PATH", default=None,
                   help="save the last frame shown (.png or .npy) on exit")
    v.add_argument("--record", metavar="PATH", default=None,
                   help="record what the window shows, at its real frame rate, to PATH (.gif, .webp, .mp4) "
                        "until it closes")
    v.add_argument("--quit-after", type=finite, default=None, metavar="SECONDS",
                   help="close after SECONDS of wall-clock time")
    v.add_argument("--headless", action="store_true", help="no display: pyglet's headless EGL window")
    v.add_argument("--budget-ms", type=finite, default=DEFAULT_BUDGET_MS, metavar="MS",
                   help="frame time to keep while you drag, zoom or change a parameter: the viewer measures "
                        "its own frames and lowers render scale and layers (the march, no blur) to fit; full "
                        f"quality again when the input stops; 1..10000 (default {DEFAULT_BUDGET_MS:.1f}: 24 fps)")
    v.add_argument("--no-adaptive", dest="adaptive", action="store_false",
                   help="every frame at full quality, moving or not")
    v.add_argument("--frame-log", metavar="PATH", default=None,
                   help="write one tab-separated line per frame (time, ms, quality) to PATH")
    v.add_argument("--capture-moving", metavar="DIR", default=None,
                   help="save some frames drawn while moving, with their view, to DIR (for dragbench's FLIP)")
    add_fur_options(v)
    add_batch_parser(sub)
    p.commands["view"] = v
    return p


def add_animation_option(p) -> None:
    p.add_argument("--animation", default=None, metavar="NAME",
                   help="play the glTF file's animation NAME (or its index) on the skinned mesh; default: "
                        "the rest pose (a note names the animations the file has)")


def load_posable(source, animation):
    """(AnimatedMesh, animation index or None) for the CLI; a one-line note on stderr names the
    animations of a file rendered in its rest pose; a missing animation is a ParameterError."""
    from ..geometry.gltf_rig import load_animated

    animated = load_animated(source)
    names = animated.animations
    if animation is None:
        if names:
            print(f"furscene: note: {animated.mesh.name} has animations {', '.join(names)}; rendering "
                  "the rest pose (--animation NAME plays one)", file=sys.stderr)
        return animated, None
    if animated.rig is None or not names:
        raise ParameterError(f"--animation {animation}: {animated.mesh.name} has no animations")
    try:
        return animated, animated.rig.animation_index(animation)
    except ValueError as exc:
        raise ParameterError(f"--animation: {exc}") from None


def _check_background(bg) -> None:
    if bg is not None and not all(math.isfinite(c) and 0.0 <= c <= 1.0 for c in bg):
        raise ParameterError(f"background colour must lie in [0, 1], got {bg!r}")


def _render(args) -> int:
    from ..io.animation import check_animation_path, is_animation_path
    from ..io.imageio import check_output_path, frame_paths

    if args.frames < 1:
        raise ParameterError(f"frames must be >= 1, got {args.frames}")
    if args.supersample < 1:
        raise ParameterError(f"supersample must be an integer >= 1, got {args.supersample}")
    if not 0.0 < args.fps <= 1000.0:
        raise ParameterError(f"fps must be in (0, 1000], got {args.fps:g}")
    _check_background(args.background)
    params = params_from_args(args)
    warn_inert_options(params, getattr(args, "given", {}))
    animated = is_animation_path(args.output)
    if animated:
        check_animation_path(args.output, args.fps, args.force)
    else:
        for path in frame_paths(args.output, args.frames):
            check_output_path(path, force=args.force)
    width, height = args.size
    from ..render.renderer import check_size

    check_size(width * args.supersample, height * args.supersample)

    animated, animation = load_posable(args.mesh, args.animation)
    mesh = animated.mesh
    from .info import warn_dropped
    warn_dropped(args.mesh, mesh, params, given=getattr(args, "given", {}))

    from ..eval.renderers import make_renderer
    from ..render.animate import render_animation
    from ..render.scene import default_scene
    bg = (0.0, 0.0, 0.0, 0.0) if args.background is None else (*args.background, 1.0)
    with make_renderer(width, height, msaa=args.msaa, blur=args.blur, blur_radius=args.blur_radius) as renderer:
        if args.target_error is not None or args.budget_ms is not None:
            # after the renderer: its frame times are priced with the calibration of its own GL renderer
            params = _choose(params, mesh, width, height, args, renderer)
        scene, fur = default_scene(animated, params, width, height, bg_color=bg)
        if animation is not None:
            fur.play(animation)      # scene time is the animation time
        result = render_animation(scene, args.output, args.frames, args.fps, turntable=args.turntable,
                                  start_time=args.time, renderer=renderer, supersample=args.supersample,
                                  progress=False if args.quiet else None, force=args.force)
        name = renderer.renderer_name
        breakdown = _pass_breakdown(renderer, scene, args) if args.stats else None
    times_ms: List[float] = result.frame_ms
    if args.stats:
        warm = times_ms[1:] if len(times_ms) > 1 else times_ms
        warm_sorted = sorted(warm)
        mid = len(warm_sorted) // 2
        median = (warm_sorted[mid] if len(warm_sorted) % 2 else
                  0.5 * (warm_sorted[mid - 1] + warm_sorted[mid]))
        print(json.dumps({
            "ms_median": round(median, 3), "ms_min": round(warm_sorted[0], 3),
            "frames": len(times_ms), "first_frame_excluded": len(times_ms) > 1,
            "renderer": name, "width": width, "height": height, "supersample": args.supersample,
            "layers": params.layers, "mesh": mesh.name, "faces": mesh.n_faces,
            "draw": params.draw, "march_slabs": params.march_slabs, "breakdown": breakdown,
        }))
    return 0


def _choose(params, mesh, width: int, height: int, args, renderer):
    """``--target-error`` / ``--budget-ms``: the chosen parameters; an uncalibrated renderer warns in one line."""
    import warnings

    from ..eval import quality
    from ..eval.calibration import UncalibratedWarning

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", UncalibratedWarning)
        failed = True
        try:
            choice = quality.choose_config(params, mesh, width, height, target_error=args.target_error,
                                           budget_ms=args.budget_ms, blur=args.blur, renderer=renderer)
            failed = False
        finally:
            for w in caught:
                if not issubclass(w.category, UncalibratedWarning):
                    warnings.showwarning(w.message, w.category, w.filename, w.lineno)
                elif not failed:   # a refused budget says it in its own one-line error
                    print(f"furscene: warning: {w.message}", file=sys.stderr)
    for note in (choice.note, choice.time_note):
        if note:
            print(f"furscene: note: {note}", file=sys.stderr)
    print(f"furscene: quality: {choice}", file=sys.stderr)
    return choice.params


def _pass_breakdown(renderer, scene, args) -> dict:
    """Median ms per pass over the frames again, timed pass by pass (render.timing).

    Run after the timed frames, so their ms are not those of the timing mode
    (on llvmpipe it finishes the GL after every pass)."""
    from ..render.timing import median_breakdown

    renderer.pass_timing = "auto"
    frames = []
    try:
        for k in range(max(args.frames, 3)):
            renderer.render_rgba(scene, time=args.time + k / args.fps, supersample=args.supersample)
            frames.append(dict(renderer.last_breakdown))
    finally:
        method = renderer.pass_timing
        renderer.pass_timing = None
    out = median_breakdown(frames[1:] if len(frames) > 1 else frames)
    out["method"] = method
    return out


_PACKAGE_DIR = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


@contextlib.contextmanager
def one_line_warnings():
    """Python warnings as one line each, ``furscene: warning: ...``, never with a source line.

    furscene's own say so at once; another library's (a trimesh or NumPy source line) are held
    and yields the list of them: :func:`main` prints them after a command that succeeds and drops
    them when it fails, so a user's mistake gets its one error line alone."""
    held: List[str] = []

    def show(message, category, filename, lineno, file=None, line=None):
        text = " ".join(str(message).split()) or category.__name__
        if os.path.abspath(str(filename)).startswith(_PACKAGE_DIR + os.sep):
            print(f"furscene: warning: {text}", file=sys.stderr)
        elif text not in held:
            held.append(text)

    previous = warnings.showwarning
    warnings.showwarning = show
    try:
        yield held
    finally:
        warnings.showwarning = previous


def parse_args(argv: Optional[Sequence[str]] = None) -> argparse.Namespace:
    """Parse the command line; a ``--preset`` is applied first, as defaults the other options override."""
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = build_parser(preset_named(argv))
    args = parser.parse_args(argv)
    command = parser.commands.get(args.command)
    args.given = given_options(command, args) if command is not None else {}
    return args


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Entry point of the ``furscene`` console command; returns the exit code."""
    with one_line_warnings() as held:
        code = _main(argv)
        if code == 0:
            for text in held:
                print(f"furscene: warning: {text}", file=sys.stderr)
    return code


def _main(argv: Optional[Sequence[str]] = None) -> int:
    try:
        args = parse_args(argv)
        if args.command is None:
            raise CliError("missing command (try 'furscene render sphere -o fur.png')")
        if args.command in ("render", "view", "info"):
            from ..geometry.sources import check_mesh_source
            check_mesh_source(args.mesh)  # a missing file reports before the slow imports
        if args.command == "render":
            return _render(args)
        if args.command == "info":
            from .info import run_info
            return run_info(args)
        if args.command == "bench":
            from ..eval.bench import run_bench
            return run_bench(args)
        if args.command == "view":
            from .viewer import run_view
            return run_view(args)
        if args.command == "batch":
            from .batch import run_batch
            return run_batch(args, build_parser)
        raise CliError(f"unknown command {args.command!r}")
    except (CliError, ValueError) as exc:
        msg = " ".join(str(exc).split()) or type(exc).__name__
        print(f"furscene: error: {msg}", file=sys.stderr)
        return 2
    except OSError as exc:
        print(f"furscene: error: {os_error_line(exc)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("furscene: interrupted", file=sys.stderr)
        return 130


def os_error_line(exc: OSError) -> str:
    """An OSError as a user reads it: ``'PATH': No such file or directory``, no raw ``[Errno N]``."""
    why = (exc.strerror or " ".join(str(exc).split()) or type(exc).__name__)
    if exc.filename is not None:
        return f"'{exc.filename}': {why}"
    return why


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
