"""The viewer's controls: the key table, the colour presets, the help they generate, the status.

Apart from the window so the help (``furscene view --keys``) and tests read it
without opening one. The keys on fur parameters and the HUD's parameter line are made
from the schema (:mod:`furscene.fur.schema`); the others are lines of :data:`KEY_BINDINGS`.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Optional, Tuple

from ..fur.params import ParameterError
from ..fur.schema import SCHEMA
from ..fur.scope import scope_note

__all__ = ["KeyBinding", "KEY_BINDINGS", "MOUSE_HELP", "COLOR_PRESETS", "help_text", "status_text"]

# ---------------------------------------------------------------- controls
@dataclass(frozen=True)
class KeyBinding:
    """One key of the viewer.

    Attributes
    ----------
    key : str
        pyglet key symbol name (``pyglet.window.key.symbol_string``), e.g. ``"UP"``.
    label : str
        The key as the help shows it.
    description : str
        What it does, for the help.
    action : callable
        ``action(viewer)``.
    params : tuple of str
        The :class:`FurParams` fields it changes (checked to exist in ``schema``).
    """

    key: str
    label: str
    description: str
    action: Callable[["Viewer"], None]
    params: Tuple[str, ...] = ()
    schema: tuple = field(default=SCHEMA, repr=False, compare=False)

    def __post_init__(self):
        names = {p.name for p in self.schema}
        missing = [p for p in self.params if p not in names]
        if missing:
            raise ParameterError(f"key {self.label} is bound to unknown fur parameter {missing[0]!r}")


COLOR_PRESETS = (
    # name, base colour (skin), tip colour; linear RGB
    ("grey", (0.32, 0.32, 0.32), (0.78, 0.78, 0.78)),  # the report's; FurParams' default
    ("fox", (0.30, 0.09, 0.02), (0.90, 0.52, 0.22)),
    ("arctic", (0.55, 0.58, 0.62), (0.96, 0.97, 0.99)),
    ("black", (0.02, 0.02, 0.025), (0.22, 0.20, 0.19)),
    ("golden", (0.28, 0.16, 0.05), (0.95, 0.80, 0.45)),
)
"""Colour presets cycled by ``C``: (name, base_color, tip_color)."""


def _add(name: str, delta: float, lo: float, hi: float):
    def action(v: "Viewer") -> None:
        value = getattr(v.params, name) + delta
        v.set_params(**{name: type(delta)(min(max(value, lo), hi))})
    return action, (name,)


def _scale(name: str, factor: float, lo: float, hi: float):
    def action(v: "Viewer") -> None:
        v.set_params(**{name: min(max(getattr(v.params, name) * factor, lo), hi)})
    return action, (name,)


def _toggle(name: str):
    def action(v: "Viewer") -> None:
        v.set_params(**{name: not getattr(v.params, name)})
    return action, (name,)


def _cycle(name: str, choices: tuple, schema=SCHEMA):
    param = next(p for p in schema if p.name == name)
    for c in choices:  # fail at import on a choice the parameter does not take
        param.check(c)

    def action(v: "Viewer") -> None:
        current = getattr(v.params, name)
        k = choices.index(current) + 1 if current in choices else 0
        v.set_params(**{name: choices[k % len(choices)]})
    return action, (name,)


def _binding(param, k, schema) -> KeyBinding:
    """The key ``k`` of schema entry ``param``."""
    if k.op == "toggle":
        made = _toggle(param.name)
    elif k.op == "cycle":
        made = _cycle(param.name, k.values, schema)
    else:
        amount = int(k.amount) if param.kind == "int" else float(k.amount)
        made = (_add if k.op == "add" else _scale)(param.name, amount, k.lo, k.hi)
    return KeyBinding(k.key, k.label, k.description, *made, schema=schema)


def parameter_keys(schema=SCHEMA) -> Tuple[KeyBinding, ...]:
    """The keys the schema's entries name (:attr:`furscene.fur.schema.Param.keys`), in its order."""
    return tuple(_binding(p, k, schema) for p in schema for k in p.keys)


def next_animation(v: "Viewer") -> Optional[str]:
    """Play the mesh's next animation (after the last: the rest pose); its name, or None."""
    names = v.fur.animations
    if not names:
        v.capture.say("no animations in this mesh")
        return None
    current = v.fur.animation
    k = names.index(current) + 1 if current is not None else 0
    if k >= len(names):
        v.fur.stop()
        v.capture.say("rest pose")
        return None
    v.fur.play(k, start=v.time)
    v.capture.say(f"animation {names[k]}")
    return names[k]


def _next_colors(v: "Viewer") -> None:
    v.controls.next_color_preset()


# The parameters' keys come from the schema (their ranges are what stays usable on a software
# renderer, inside FurParams' limits); these are the viewer's own.
KEY_BINDINGS: Tuple[KeyBinding, ...] = parameter_keys() + (
    KeyBinding("B", "B", "blur: off / full / edges", lambda v: v.cycle_blur()),
    KeyBinding("C", "C", "next colour preset", _next_colors, ("base_color", "tip_color")),
    KeyBinding("O", "O", "drag turns the object / orbits the camera (fur lags with --stiffness)",
               lambda v: v.controls.toggle_turn_object()),
    KeyBinding("R", "R", "reset view (and the object's pose)", lambda v: v.controls.reset_view()),
    KeyBinding("S", "S", "screenshot to PNG", lambda v: v.capture.screenshot()),
    KeyBinding("V", "V", "record on/off (to furscene_view_NNN.gif)", lambda v: v.capture.toggle()),
    KeyBinding("SPACE", "Space", "pause / resume time (and the animation)", lambda v: v.toggle_pause()),
    KeyBinding("P", "P", "next glTF animation (after the last: the rest pose)", next_animation),
    KeyBinding("H", "H", "help on/off", lambda v: v.toggle_help()),
    KeyBinding("Q", "Q", "quit", lambda v: v.close()),
    KeyBinding("ESCAPE", "Esc", "quit", lambda v: v.close()),
    # a key on a fur parameter is a Key of its schema entry (furscene.fur.schema)
)
"""Every key of the viewer; the on-screen help lists them in this order."""

MOUSE_HELP = (
    ("drag", "rotate (trackball about the object)"),
    ("shift-drag / right-drag", "pan"),
    ("scroll", "zoom"),
)
"""The mouse controls, as the help lists them."""

def help_text() -> str:
    """The on-screen help: every key of :data:`KEY_BINDINGS` and every mouse control."""
    rows = [(b.label, b.description + (scope_note(b.params[0]) if b.params else ""))
            for b in KEY_BINDINGS] + list(MOUSE_HELP)
    pad = max(len(k) for k, _ in rows)
    return "\n".join(["furscene view: controls"] + [f"{k.ljust(pad)}  {d}" for k, d in rows])


def _frame_times(v: "Viewer") -> str:
    """``moving 20.1  full 456.0 ms/frame``: the reduced and the full-quality frames' median times
    (a kind not drawn yet is left out)."""
    stats = v.frame_stats
    parts = [f"{name} {ms:.1f}" for name, ms in (("moving", stats.moving_frame_ms), ("full", stats.full_frame_ms))
             if ms == ms]
    return ("  ".join(parts) or "-") + " ms/frame"


def hud_fields(params) -> str:
    """The HUD's parameter line: each entry of ``params``' schema with a HUD label that acts with
    ``params`` (``pattern strands  length 0.080 ...``: the strands show no frequency or noise)."""
    on = {True: "on", False: "off"}
    parts = []
    for p in params.SCHEMA:
        if not p.hud or (p.scope is not None and not p.scope.acts(params)):
            continue
        value = getattr(params, p.name)
        parts.append(p.hud.format(on[value] if p.kind == "bool" else value))
    return "  ".join(parts)


def status_text(v: "Viewer") -> str:
    """The HUD's status lines: the quality shown, frame time and fps, the parameters that act."""
    p = v.params
    (w, h), msg = v.full_size, v.capture.message("H: help")
    return (f"{v.adaptive.status(p)}\n"
            f"{_frame_times(v)}  {v.frame_stats.fps:.1f} fps  {w}x{h}  "
            f"t {v.time:.2f}{' paused' if v.paused else ''}  |  {msg}\n"
            f"{hud_fields(p)}\n"
            f"blur {v.blur.mode or 'off'}  "
            f"colours {v.controls.color_preset}  drag {'object' if v.controls.turn_object else 'camera'}"
            + (f"  animation {v.fur.animation or 'rest pose'}" if v.fur.animations else ""))
