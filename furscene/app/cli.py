"""The ``furscene`` command: ``furscene render MESH -o OUT ...``.

Every user error (bad argument, unreadable mesh, unwritable output) prints
one line ``furscene: error: ...`` on stderr and exits 2, with no traceback
and no output file left behind.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import time
from typing import List, Optional, Sequence

from .._version import __version__
from ..fur.params import FurParams, ParameterError

__all__ = ["main", "build_parser"]


class CliError(Exception):
    """A user error: printed as one line, exit code 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, no usage dump
        raise CliError(message)


def _size(text: str):
    try:
        w, h = text.lower().split("x")
        w, h = int(w), int(h)
    except ValueError:
        raise argparse.ArgumentTypeError(f"size must look like 640x480, got {text!r}") from None
    if w < 1 or h < 1:
        raise argparse.ArgumentTypeError(f"size must be positive, got {text!r}")
    return w, h


def _color(text: str):
    try:
        vals = [float(v) for v in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"colour must be R,G,B in [0, 1], got {text!r}") from None
    if len(vals) != 3:
        raise argparse.ArgumentTypeError(f"colour must be R,G,B in [0, 1], got {text!r}")
    return tuple(vals)


def _finite(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(v):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return v


def add_fur_options(p: argparse.ArgumentParser) -> None:
    """The fur options shared by ``render`` and ``view``."""
    d = FurParams()
    g = p.add_argument_group("fur")
    g.add_argument("--layers", type=int, default=d.layers, help=f"number of shells N (default {d.layers})")
    g.add_argument("--frequency", type=_finite, default=d.frequency, help=f"strand density f (default {d.frequency:g})")
    g.add_argument("--length", type=_finite, default=d.length,
                   help=f"fur length as a fraction of the mesh's bounding radius (default {d.length:g})")
    g.add_argument("--softness", type=_finite, default=d.softness, help=f"hair edge softness (default {d.softness:g})")
    g.add_argument("--seed", type=int, default=d.seed, help="noise seed (default 0)")
    g.add_argument("--no-wind", dest="wind", action="store_false", help="no wind animation")
    g.add_argument("--wind-strength", type=_finite, default=d.wind_strength,
                   help=f"tip bend in radians at full gust (default {d.wind_strength:g})")
    g.add_argument("--no-noise", dest="noise", action="store_false", help="no Perlin noise")
    g.add_argument("--tilt", type=_finite, default=d.tilt, help=f"normal tilt amount (default {d.tilt:g})")
    g.add_argument("--tilt-mode", choices=("analytic", "derivatives"), default=d.tilt_mode,
                   help="normal tilt from the analytic gradient (default) or the report's dFdx/dFdy")
    g.add_argument("--fur-space", choices=("auto", "uv", "solid"), default=d.fur_space,
                   help="fur over texture coordinates, 3-D (solid) or auto (default)")
    g.add_argument("--base-color", type=_color, default=d.base_color, metavar="R,G,B",
                   help="albedo at the skin, linear, in [0, 1]")
    g.add_argument("--tip-color", type=_color, default=d.tip_color, metavar="R,G,B",
                   help="albedo at the tips, linear, in [0, 1]")
    g.add_argument("--draw", choices=("instanced", "layers", "march"), default=d.draw,
                   help="shells in one instanced call, one call per layer node, or 'march': one pass "
                        f"over the outer shell walking all layers (default {d.draw})")
    g.add_argument("--opacity", choices=("report", "volume"), default=d.opacity,
                   help="the report's plain shell alpha, or opacity corrected for the path through each "
                        f"layer so images converge as N grows (default {d.opacity})")
    g.add_argument("--double-sided", action="store_true", help="draw back faces too (open meshes)")
    g.add_argument("--silhouette", choices=("none", "fins", "polygon"), default=d.silhouette,
                   help=f"silhouette fix: fins (any mesh), the report's polygon (sphere), none (default {d.silhouette})")
    g.add_argument("--aa", dest="aa", action="store_true", default=d.aa,
                   help="analytic anti-aliasing of the fur function, for hairs below a pixel (default off)")
    g.add_argument("--no-aa", dest="aa", action="store_false", help="no anti-aliasing (the default)")
    g.add_argument("--blur", choices=("none", "full", "edges"), default="none",
                   help="final blur pass: the whole image (the report's), only the fur fringe at the "
                        "outline (edges), or none (default)")
    g.add_argument("--blur-radius", type=_finite, default=None, metavar="PX",
                   help="blur radius in pixels (default: 10 sqrt(height/480) for edges, height/320 for full)")


def params_from_args(args) -> FurParams:
    return FurParams(layers=args.layers, frequency=args.frequency, length=args.length,
                     softness=args.softness, seed=args.seed, wind=args.wind,
                     wind_strength=args.wind_strength, noise=args.noise, tilt=args.tilt,
                     tilt_mode=args.tilt_mode, fur_space=args.fur_space, base_color=args.base_color,
                     tip_color=args.tip_color, draw=args.draw, double_sided=args.double_sided,
                     silhouette=args.silhouette, aa=args.aa, opacity=args.opacity)


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="furscene", description="Real-time procedural shell fur for any mesh.")
    p.add_argument("--version", action="version", version=f"furscene {__version__}")
    sub = p.add_subparsers(dest="command", parser_class=_Parser)
    r = sub.add_parser("render", help="render a furry mesh headless to an image")
    r.add_argument("mesh", help="'sphere', 'teapot', or a mesh file (OBJ, PLY, STL, OFF, GLB/glTF)")
    r.add_argument("-o", "--output", required=True,
                   help="output .png (8-bit, straight alpha) or .npy (float32 premultiplied linear RGBA); "
                        "with --frames, a %%d pattern")
    r.add_argument("--size", type=_size, default=(640, 480), metavar="WxH", help="image size (default 640x480)")
    r.add_argument("--time", type=_finite, default=0.0, help="scene time in seconds (default 0)")
    r.add_argument("--supersample", type=int, default=1, metavar="K", help="render KxK larger and filter down")
    r.add_argument("--frames", type=int, default=1, metavar="K",
                   help="render K frames of the wind at 30 frames per second of scene time")
    r.add_argument("--stats", action="store_true",
                   help="print one JSON line: median and minimum ms per frame, GL renderer")
    r.add_argument("--msaa", type=int, default=0, help="multisample count (default 0: off)")
    r.add_argument("--background", type=_color, default=None, metavar="R,G,B",
                   help="opaque background colour (default: transparent)")
    r.add_argument("--target-error", type=_finite, default=None, metavar="E",
                   help="pick the fastest calibrated configuration whose predicted FLIP, times the "
                        "calibration's cross-validated margin, stays under E")
    r.add_argument("--budget-ms", type=_finite, default=None, metavar="T",
                   help="pick the lowest-error calibrated configuration predicted to fit in T ms")
    add_fur_options(r)
    b = sub.add_parser("bench", help="measure frame time against error on this machine")
    b.add_argument("--quick", action="store_true", help="a subset that runs in a few minutes")
    b.add_argument("--out", default="bench-out", metavar="DIR", help="output folder (default bench-out)")
    b.add_argument("--tiny", action="store_true", help=argparse.SUPPRESS)
    v = sub.add_parser("view", help="open an interactive window (pyglet) on a furry mesh")
    v.add_argument("mesh", help="'sphere', 'teapot', or a mesh file (OBJ, PLY, STL, OFF, GLB/glTF)")
    v.add_argument("--size", type=_size, default=(640, 480), metavar="WxH",
                   help="window size (default 640x480)")
    v.add_argument("--screenshot", metavar="PATH", default=None,
                   help="save the last frame shown (.png or .npy) on exit")
    v.add_argument("--quit-after", type=_finite, default=None, metavar="SECONDS", help="close after SECONDS")
    v.add_argument("--headless", action="store_true", help="no display: pyglet's headless EGL window")
    add_fur_options(v)
    return p


def _render(args) -> int:
    from ..io.imageio import check_output_path, frame_paths, write_image

    if args.frames < 1:
        raise ParameterError(f"frames must be >= 1, got {args.frames}")
    if args.supersample < 1:
        raise ParameterError(f"supersample must be an integer >= 1, got {args.supersample}")
    if args.background is not None and not all(math.isfinite(c) and 0.0 <= c <= 1.0 for c in args.background):
        raise ParameterError(f"background colour must lie in [0, 1], got {args.background!r}")
    params = params_from_args(args)
    paths = frame_paths(args.output, args.frames)
    for path in paths:
        check_output_path(path)
    width, height = args.size
    from ..render.renderer import check_size

    check_size(width * args.supersample, height * args.supersample)

    from ..geometry.loading import load_mesh
    mesh = load_mesh(args.mesh)
    if args.target_error is not None or args.budget_ms is not None:
        from ..eval import quality
        choice = quality.choose_config(params, mesh, width, height, target_error=args.target_error,
                                       budget_ms=args.budget_ms)
        params = choice.params
        print(f"furscene: quality: {choice}", file=sys.stderr)

    from ..eval.lod import default_lod
    from ..render.renderer import OffscreenRenderer
    from ..render.scene import default_scene
    bg = (0.0, 0.0, 0.0, 0.0) if args.background is None else (*args.background, 1.0)
    scene, fur = default_scene(mesh, params, width, height, bg_color=bg)
    times_ms: List[float] = []
    with OffscreenRenderer(width, height, msaa=args.msaa, blur=args.blur,
                           blur_radius=args.blur_radius, lod=default_lod()) as renderer:
        for k, path in enumerate(paths):
            t0 = time.perf_counter()
            img = renderer.render_rgba(scene, time=args.time + k / 30.0, supersample=args.supersample)
            times_ms.append((time.perf_counter() - t0) * 1e3)
            write_image(path, img, alpha=args.background is None)
        name = renderer.renderer_name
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
        }))
    return 0


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Entry point of the ``furscene`` console command; returns the exit code."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
        if args.command is None:
            raise CliError("missing command (try 'furscene render sphere -o fur.png')")
        if args.command in ("render", "view"):
            from ..geometry.sources import check_mesh_source
            check_mesh_source(args.mesh)  # a missing file reports before the slow imports
        if args.command == "render":
            return _render(args)
        if args.command == "bench":
            from ..eval.bench import run_bench
            return run_bench(args)
        if args.command == "view":
            from .viewer import run_view
            return run_view(args)
        raise CliError(f"unknown command {args.command!r}")
    except (CliError, ValueError) as exc:
        msg = " ".join(str(exc).split()) or type(exc).__name__
        print(f"furscene: error: {msg}", file=sys.stderr)
        return 2
    except OSError as exc:
        print(f"furscene: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("furscene: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
