"""The command-line options ``furscene render`` and ``furscene view`` share.

Both commands import this module, and it imports neither, so the CLI and the
viewer never import each other (a contract in ``setup.cfg`` keeps it so).
"""
from __future__ import annotations

import argparse
import math
import sys

from ..fur.params import FurParams
from ..fur.scope import SCOPES, inert, scope_note

__all__ = ["size", "color", "finite", "add_fur_options", "add_background_option", "params_from_args",
           "DEFAULT_SIZE", "PRESETS", "add_preset_option", "preset_named", "apply_preset", "given_options",
           "warn_inert_options"]

DEFAULT_SIZE = (640, 480)


def size(text: str):
    """argparse type: ``WxH`` in pixels."""
    try:
        w, h = text.lower().split("x")
        w, h = int(w), int(h)
    except ValueError:
        raise argparse.ArgumentTypeError(f"size must look like 640x480, got {text!r}") from None
    if w < 1 or h < 1:
        raise argparse.ArgumentTypeError(f"size must be positive, got {text!r}")
    return w, h


def color(text: str):
    """argparse type: ``R,G,B``, three numbers (the range is checked where it is used)."""
    try:
        vals = [float(v) for v in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"colour must be R,G,B in [0, 1], got {text!r}") from None
    if len(vals) != 3:
        raise argparse.ArgumentTypeError(f"colour must be R,G,B in [0, 1], got {text!r}")
    return tuple(vals)


def _vector(text: str):
    """argparse type: ``X,Y,Z``, three finite numbers (not all zero: checked by FurParams)."""
    try:
        vals = [float(v) for v in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"direction must be X,Y,Z, got {text!r}") from None
    if len(vals) != 3 or not all(math.isfinite(v) for v in vals):
        raise argparse.ArgumentTypeError(f"direction must be three finite numbers X,Y,Z, got {text!r}")
    return tuple(vals)


def finite(text: str) -> float:
    """argparse type: a finite float."""
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(v):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return v


PRESETS = {
    # the report's configuration: its fur function ("pattern", where the parser has the
    # option) and plain shell alpha, 30 layers, wind, noise, the polygon silhouette and the whole-image
    # blur; the draw path is the fastest measured to meet its error bound (FLIP against the converged
    # reference no worse than 30 instanced shells'; docs/NOTES.md, speed)
    "report": {"pattern": "report", "opacity": "report", "layers": 30, "wind": True, "noise": True,
               "silhouette": "polygon", "blur": "full", "draw": "march", "march_slabs": 6},
}
"""Named sets of option values; any option given on the command line overrides the preset's."""


def add_preset_option(p: argparse.ArgumentParser) -> None:
    p.add_argument("--preset", choices=tuple(PRESETS), default=None,
                   help="start from a named configuration; options given beside it override its values "
                        "(report: " + ", ".join(f"{k}={v}" for k, v in PRESETS["report"].items()) + ")")


def preset_named(argv) -> "str | None":
    """The preset ``argv`` asks for (the last ``--preset NAME``), or None; an unknown name is left to argparse."""
    name = None
    argv = list(argv)
    for i, a in enumerate(argv):
        if a == "--":
            break
        if a == "--preset" and i + 1 < len(argv):
            name = argv[i + 1]
        elif a.startswith("--preset="):
            name = a.split("=", 1)[1]
    return name if name in PRESETS else None


def apply_preset(p: argparse.ArgumentParser, name: "str | None") -> None:
    """Make preset ``name``'s values ``p``'s defaults, so every option given explicitly wins over them."""
    if name is None:
        return
    known = {a.dest for a in p._actions}
    p.set_defaults(**{k: v for k, v in PRESETS[name].items() if k in known})


def _rgb(c) -> str:
    return ",".join(f"{v:g}" for v in c)


def add_background_option(p: argparse.ArgumentParser, default_help: str) -> None:
    p.add_argument("--background", type=color, default=None, metavar="R,G,B",
                   help=f"opaque background colour, display-encoded R,G,B each in [0, 1] ({default_help})")


def add_fur_options(p: argparse.ArgumentParser) -> None:
    """The fur group: every option maps to one :class:`FurParams` field; help gives units and ranges."""
    d = FurParams()
    g = p.add_argument_group("fur", "the fur's look; see FurParams for the full model")
    g.add_argument("--layers", type=int, default=d.layers, metavar="N",
                   help=f"number of shells, skin included, 1..1024 (default {d.layers})")
    g.add_argument("--frequency", type=finite, default=d.frequency, metavar="F",
                   help="strand density: angular frequency of the fur pattern sin(F t) per unit of texture "
                        "coordinate, i.e. about F/(2 pi) hairs per UV unit (F/pi around the sphere); "
                        f"> 0 (default {d.frequency:g})")
    g.add_argument("--length", type=finite, default=d.length, metavar="L",
                   help="fur length as a fraction of the mesh's bounding radius, 0..100 "
                        f"(default {d.length:g}: 8%% of the radius)")
    g.add_argument("--softness", type=finite, default=d.softness, metavar="S",
                   help="hair edge softness: a hair's alpha ramps from its edge h to S*h, so 1 is a hard "
                        f"edge and larger is fuzzier; 1..100 (default {d.softness:g})")
    g.add_argument("--seed", type=int, default=d.seed, help=f"noise seed, 0..2^32-1 (default {d.seed})")
    g.add_argument("--no-wind", dest="wind", action="store_false", help="no wind animation")
    g.add_argument("--wind-strength", type=finite, default=d.wind_strength, metavar="RAD",
                   help="tip bend in radians at full gust, >= 0, saturating below 1.4 "
                        f"(default {d.wind_strength:g})")
    g.add_argument("--no-noise", dest="noise", action="store_false", help="no Perlin noise")
    g.add_argument("--tilt", type=finite, default=d.tilt,
                   help=f"how far the shading normal leans along the hair, 0..100 (default {d.tilt:g})")
    g.add_argument("--tilt-mode", choices=("analytic", "derivatives"), default=d.tilt_mode,
                   help="normal tilt from the analytic gradient (default) or the report's dFdx/dFdy")
    g.add_argument("--fur-space", choices=("auto", "uv", "solid"), default=d.fur_space,
                   help="fur over texture coordinates, 3-D (solid) or auto (default): uv where the mesh "
                        "has its own and they size the hairs evenly")
    g.add_argument("--color-from", choices=("mesh", "params"), default=d.color_from,
                   help="fur colour from the mesh's own material where it has one, tinted by "
                        "--base-color/--tip-color (default), or from those two alone (params)")
    g.add_argument("--base-color", type=color, default=d.base_color, metavar="R,G,B",
                   help=f"albedo at the skin, linear, each in [0, 1] (default {_rgb(d.base_color)})")
    g.add_argument("--tip-color", type=color, default=d.tip_color, metavar="R,G,B",
                   help=f"albedo at the tips, linear, each in [0, 1] (default {_rgb(d.tip_color)})")
    g.add_argument("--draw", choices=("instanced", "layers", "march"), default=d.draw,
                   help="shells in one instanced call, one call per layer node, or 'march': one pass "
                        f"over the outer shell walking all layers (default {d.draw})")
    g.add_argument("--march-slabs", type=int, default=d.march_slabs, metavar="K",
                   help="with --draw march: march the layers in K slabs, one shell each (closer to the "
                        f"surface on bumpy or creased meshes, ~10-15 %% more time a slab; default {d.march_slabs})")
    g.add_argument("--opacity", choices=("auto", "report", "volume"), default=d.opacity,
                   help="the report's plain shell alpha, or opacity corrected for the path through each "
                        "layer so images converge as N grows; auto: volume for strands, report for the "
                        f"report's pattern (default {d.opacity})")
    g.add_argument("--double-sided", action="store_true", help="draw back faces too (open meshes)")
    g.add_argument("--silhouette", choices=("none", "fins", "polygon"), default=d.silhouette,
                   help=f"silhouette fix: fins (any mesh), the report's polygon (sphere), none (default {d.silhouette})")
    g.add_argument("--aa", dest="aa", action="store_true", default=d.aa,
                   help="analytic anti-aliasing of the fur function, for hairs below a pixel (default off)")
    g.add_argument("--no-aa", dest="aa", action="store_false", help="no anti-aliasing (the default)")
    # the strand pattern and strand lighting
    g.add_argument("--pattern", choices=("strands", "report"), default=d.pattern,
                   help="tapered hairs of random length and thickness (strands), or the report's "
                        f"|sin(2fs) + sin(ft)| (report) (default {d.pattern})")
    g.add_argument("--shading", choices=("auto", "blinn-phong", "kajiya-kay"), default=d.shading,
                   help="the report's Blinn-Phong, strand lighting (Kajiya-Kay, two shifted highlights), "
                        f"or auto: kajiya-kay for strands (default {d.shading})")
    g.add_argument("--strand-density", type=finite, default=d.strand_density,
                   help="strands: hairs per unit area, in squared bounding radii "
                        f"(default {d.strand_density:g})")
    g.add_argument("--strand-thickness", type=finite, default=d.strand_thickness,
                   help=f"strands: root radius in hair spacings, at most 0.4 (default {d.strand_thickness:g})")
    g.add_argument("--clumping", type=finite, default=d.clumping, metavar="C",
                   help="strands: 0..1, how far the hairs' tips gather into clumps of 3 x 3 hairs "
                        f"(default {d.clumping:g}: off)")
    g.add_argument("--strand-taper", type=finite, default=d.strand_taper, metavar="SHARE",
                   help="strands: share (0, 1] of a hair's length its tip taper takes; 1 is a cone from the "
                        f"root (default {d.strand_taper:g})")
    g.add_argument("--strand-wave", type=finite, default=d.strand_wave, metavar="SPACINGS",
                   help="strands: sideways wave of a hair's axis at its tip, in hair spacings, 0..0.25 "
                        f"(default {d.strand_wave:g})")
    g.add_argument("--undercoat", type=finite, default=d.undercoat_density, metavar="TIMES",
                   help="strands: an undercoat this many times as dense as the guard hairs, 0 for none "
                        f"(default {d.undercoat_density:g})")
    g.add_argument("--undercoat-length", type=finite, default=d.undercoat_length, metavar="SHARE",
                   help=f"strands: the undercoat's length, a share (0, 1] of --length (default {d.undercoat_length:g})")
    g.add_argument("--undercoat-color", type=finite, default=d.undercoat_color, metavar="FACTOR",
                   help=f"strands: the undercoat's colour factor, 0..10 (default {d.undercoat_color:g})")
    g.add_argument("--lean", type=finite, default=d.lean, metavar="DEGREES",
                   help="strands: hairs that lie: the tip angle from the skin's normal, in degrees 0..80, of "
                        "the default flow towards --lean-direction (0: hairs stand up; gravity and the comb "
                        f"map add to it) (default {d.lean:g})")
    g.add_argument("--lean-direction", type=_vector, default=d.lean_direction, metavar="X,Y,Z",
                   help="strands: the flow's direction in the object's own axes (turns with the object); "
                        "the lean fades to none within 30 degrees of it and of its opposite "
                        f"(default {','.join(f'{v:g}' for v in d.lean_direction)}: down the object)")
    m = p.add_argument_group("gravity, maps and motion", "each off by default (and then costs nothing)")
    m.add_argument("--gravity", type=finite, default=d.gravity, metavar="G",
                   help="bend towards world down: tip angle in radians of a strand pointing up, half that "
                        f"for a level one, saturating below 1.4; >= 0 (default {d.gravity:g}: off)")
    first = "an image sampled at the mesh's UVs (its first channel)"
    for name, what, image in (
            ("length", "fraction of --length per point, [0, 1]", first),
            ("density", "coverage of the hairs per point, [0, 1] (0: bald)", first),
            ("comb", "direction the strands lean towards",
             "an image sampled at the mesh's UVs as a flow map (red, green = 2c - 1 along the tangent and "
             "binormal; 0.5, 0.5 is no lean)")):
        attribute = ("a vertex attribute the mesh file carries (2 values a vertex: tangent space, 3: object "
                     "space)" if name == "comb" else "a vertex attribute the mesh file carries")
        m.add_argument(f"--{name}-map", default=None, metavar="IMAGE|ATTRIBUTE",
                       help=f"{what}: {image}, or the name of {attribute} (default: off)")
    m.add_argument("--comb-strength", type=finite, default=d.comb_strength, metavar="RAD",
                   help=f"tip angle of a unit comb direction, >= 0 (default {d.comb_strength:g})")
    m.add_argument("--stiffness", type=finite, default=d.stiffness, metavar="K",
                   help="secondary motion: spring constant (1/s^2) pulling lagging fur back when the object "
                        f"moves or turns; 0..1e4 (default {d.stiffness:g}: off; 100..400 reads as fur)")
    m.add_argument("--damping", type=finite, default=d.damping, metavar="ZETA",
                   help=f"damping ratio of that spring, 0..10, 1 = critical (default {d.damping:g})")
    g.add_argument("--blur", choices=("none", "full", "edges"), default="none",
                   help="final blur pass: the whole image (the report's), only the fur fringe at the "
                        "outline (edges), or none (default)")
    g.add_argument("--blur-radius", type=finite, default=None, metavar="PX",
                   help="blur radius in pixels (default: 10 sqrt(height/480) for edges, height/320 for full)")
    for action in g._group_actions + m._group_actions:   # each option says where it acts (fur/scope.py)
        if action.dest in SCOPES and action.help:
            action.help += scope_note(action.dest)


def given_options(parser: argparse.ArgumentParser, args: argparse.Namespace) -> dict:
    """{dest: option string} of the options of ``parser`` (a command's) whose value is not its
    default: the ones the user gave (a preset's values are defaults)."""
    first = {}
    for action in parser._actions:
        if action.option_strings and action.dest != argparse.SUPPRESS:
            first.setdefault(action.dest, action.default)
    given = {}
    for action in parser._actions:
        dest = action.dest
        if dest not in first or not hasattr(args, dest) or getattr(args, dest) == first[dest]:
            continue
        value = getattr(args, dest)
        # --aa / --no-aa share a destination: name the one whose value it holds
        if action.const is None or action.const == value:
            given.setdefault(dest, next((o for o in action.option_strings if o.startswith("--")),
                                        action.option_strings[0]))
    return given


def warn_inert_options(params: FurParams, given: dict, stream=None) -> list:
    """One line ``furscene: warning: --X does nothing with ...`` per given option that cannot act
    with ``params`` (:mod:`furscene.fur.scope`); returns the lines."""
    stream = sys.stderr if stream is None else stream
    lines = [f"furscene: warning: {given[name]} does nothing with {scope.now(params)}: it acts only with "
             f"{scope.where}" for name, scope in inert(params, [d for d in given if d in SCOPES])]
    for line in lines:
        print(line, file=stream)
    return lines


def params_from_args(args) -> FurParams:
    """The :class:`FurParams` the fur group's options describe (validated there)."""
    return FurParams(layers=args.layers, frequency=args.frequency, length=args.length,
                     softness=args.softness, seed=args.seed, wind=args.wind,
                     wind_strength=args.wind_strength, noise=args.noise, tilt=args.tilt,
                     tilt_mode=args.tilt_mode, fur_space=args.fur_space, base_color=args.base_color,
                     tip_color=args.tip_color, draw=args.draw, march_slabs=args.march_slabs,
                     double_sided=args.double_sided,
                     silhouette=args.silhouette, aa=args.aa, opacity=args.opacity,
                     color_from=args.color_from, pattern=args.pattern, shading=args.shading,
                     strand_density=args.strand_density, strand_thickness=args.strand_thickness,
                     clumping=args.clumping, strand_taper=args.strand_taper, strand_wave=args.strand_wave,
                     undercoat_density=args.undercoat, undercoat_length=args.undercoat_length,
                     undercoat_color=args.undercoat_color, lean=args.lean, lean_direction=args.lean_direction,
                     gravity=args.gravity, length_map=args.length_map,
                     density_map=args.density_map, comb_map=args.comb_map, comb_strength=args.comb_strength,
                     stiffness=args.stiffness, damping=args.damping)
