"""The command-line options ``furscene render`` and ``furscene view`` share.

Both commands import this module, and it imports neither, so the CLI and the
viewer never import each other (a contract in ``setup.cfg`` keeps it so).
"""
from __future__ import annotations

import argparse
import math
import sys

from ..fur.params import FurParams
from ..fur.schema import GROUPS, SCHEMA
from ..fur.scope import SCOPES, inert

__all__ = ["size", "color", "finite", "add_fur_options", "add_background_option", "params_from_args",
           "DEFAULT_SIZE", "PRESETS", "add_preset_option", "preset_named", "apply_preset", "given_options",
           "warn_inert_options", "option_help"]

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


_TYPES = {"int": int, "float": finite, "color": color, "vector": _vector, "map": str}


def option_help(param) -> str:
    """An option's help, from its schema entry: what it does, its range and unit, its default and,
    for an option of one pattern or draw path, where it acts."""
    d = param.default
    if param.kind == "bool":
        text = f"switch {'off' if d else 'on'}: {param.help} (default {'on' if d else 'off'})"
    elif param.kind in ("int", "float"):
        text = f"{param.help}; in {param.range_text()}{' ' + param.unit if param.unit else ''} (default {d:g})"
    elif param.kind == "color":
        text = f"{param.help}, each in [0, 1] (default {_rgb(d)})"
    elif param.kind == "vector":
        text = f"{param.help} (default {_rgb(d)})"
    elif param.kind == "map":
        text = f"{param.help} (default: off)"
    else:
        text = f"{param.help} (default {d})"
    where = f" (only with {param.scope.where})" if param.scope is not None else ""
    return (text + where).replace("%", "%%")


def _bool_flags(param):
    """(--x, --no-x) of a switch."""
    on = param.option
    return on, "--no-" + on[2:]


EXPLICIT = "fur_explicit"
"""The namespace attribute listing the fur options given on the command line (sorted destinations),
whatever their value: a given ``--layers 30`` is the user's choice even where 30 is the default."""


class _StoreGiven(argparse.Action):
    """argparse's store, also noting the destination in :data:`EXPLICIT`."""

    def __call__(self, parser, namespace, values, option_string=None):
        setattr(namespace, self.dest, values)
        setattr(namespace, EXPLICIT, tuple(sorted({*getattr(namespace, EXPLICIT, ()), self.dest})))


def add_fur_options(p: argparse.ArgumentParser, schema=SCHEMA) -> None:
    """One argument group per schema group, one option per entry of ``schema`` that has a flag
    (:data:`furscene.fur.schema.SCHEMA`); every option's destination is its FurParams field."""
    groups = {name: p.add_argument_group(name, what) for name, what in GROUPS.items()}
    for param in schema:
        if param.option is None:
            continue
        g = groups[param.group]
        if param.kind == "bool":
            on, off = _bool_flags(param)
            shown, hidden = (off, on) if param.default else (on, off)
            g.add_argument(hidden, dest=param.name, action="store_true" if param.default else "store_false",
                           default=param.default, help=argparse.SUPPRESS)
            g.add_argument(shown, dest=param.name, action="store_false" if param.default else "store_true",
                           default=param.default, help=option_help(param))
        elif param.kind == "choice":
            g.add_argument(param.option, dest=param.name, choices=param.choices, default=param.default,
                           action=_StoreGiven, help=option_help(param))
        else:
            g.add_argument(param.option, dest=param.name, type=_TYPES[param.kind], default=param.default,
                           metavar=param.metavar, action=_StoreGiven, help=option_help(param))
    g = groups["draw"]
    g.add_argument("--blur", choices=("none", "full", "edges"), default="none",
                   help="final blur pass: the whole image (the report's), only the fur fringe at the "
                        "outline (edges), or none (default)")
    g.add_argument("--blur-radius", type=finite, default=None, metavar="PX",
                   help="blur radius in pixels (default: 10 sqrt(height/480) for edges, height/320 for full)")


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


def params_from_args(args, params_class=FurParams) -> FurParams:
    """The :class:`FurParams` the fur options describe (validated there): one field per schema
    entry with a flag; ``args`` may lack options a caller's parser has not (their defaults hold).
    A ``--layers`` given (any value) without ``--grazing-boost`` draws exactly that many layers at
    every view (``grazing_boost`` 1)."""
    values = {p.name: getattr(args, p.name) for p in params_class.SCHEMA
              if p.option is not None and hasattr(args, p.name)}
    explicit = getattr(args, EXPLICIT, ())
    if "layers" in explicit and "grazing_boost" not in explicit and "grazing_boost" in values:
        values["grazing_boost"] = 1.0
    return params_class(**values)
