"""Which pattern or draw path each fur parameter acts on: one table, read by the CLI and the viewer.

Most of :class:`~furscene.fur.params.FurParams` acts everywhere; the fields of
:data:`SCOPES` act only with one pattern, draw path, silhouette or switch
(``frequency`` shapes the report's function and the polygon's hairs, not the
strands). :func:`inert` says, for the fields a user set, which of them cannot
act with the rest of the parameters, so a command or a key can say so in one
line instead of doing nothing. The table is data only: the shaders are the
authority, and tests/test_option_scope.py renders each entry both ways to
check it.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Dict, Iterable, List, Tuple

__all__ = ["Scope", "SCOPES", "inert", "scope_note"]


@dataclass(frozen=True)
class Scope:
    """Where a parameter acts: ``acts(params)`` is True there; ``where`` says it for the help,
    ``now(params)`` what the parameters have instead."""

    where: str
    acts: Callable[[object], bool]
    now: Callable[[object], str]


def _choice(field: str, *values: str, flag: str = "") -> Scope:
    flag = flag or "--" + field.replace("_", "-")
    where = " or ".join(f"{flag} {v}" for v in values)
    return Scope(where, lambda p: getattr(p, field) in values, lambda p: f"{flag} {getattr(p, field)}")


_REPORT = _choice("pattern", "report")
_STRANDS = _choice("pattern", "strands")
_MARCH = _choice("draw", "march")
_KAJIYA_KAY = _choice("hair_shading", "kajiya-kay", flag="--shading")
_WIND = Scope("wind on", lambda p: bool(p.wind), lambda p: "--no-wind")

SCOPES: Dict[str, Scope] = {
    # the report's fur function |sin(2 f s) + sin(f t)| and its knobs
    "frequency": Scope("--pattern report or --silhouette polygon",
                       lambda p: p.pattern == "report" or p.silhouette == "polygon",
                       lambda p: f"--pattern {p.pattern} --silhouette {p.silhouette}"),
    "noise": _REPORT,
    "noise_jitter": _REPORT,
    "noise_frequency_variation": _REPORT,
    "aa": _REPORT,
    "tilt": _REPORT,
    "tilt_mode": _REPORT,
    # the strand pattern's own
    "strand_density": _STRANDS,
    "strand_thickness": _STRANDS,
    "strand_thickness_variation": _STRANDS,
    "strand_length_variation": _STRANDS,
    "clumping": _STRANDS,
    # draw paths, silhouettes, lighting, switches
    "march_slabs": _MARCH,
    "march_min_cos": _MARCH,
    "fin_fade": _choice("silhouette", "fins"),
    "highlight_shift": _KAJIYA_KAY,
    "highlight2_shift": _KAJIYA_KAY,
    "specular2": _KAJIYA_KAY,
    "shininess2": _KAJIYA_KAY,
    "wind_strength": _WIND,
    "wind_speed": _WIND,
    "wind_wavenumber": _WIND,
    "wind_direction": _WIND,
    "comb_strength": Scope("--comb-map", lambda p: p.comb_map is not None, lambda p: "no --comb-map"),
    "damping": Scope("--stiffness > 0", lambda p: p.stiffness > 0.0, lambda p: "--stiffness 0"),
}
"""Field name -> where it acts; a field not listed acts with every pattern and draw path."""


def inert(params, fields: Iterable[str]) -> List[Tuple[str, Scope]]:
    """The ``(field, scope)`` of each of ``fields`` that cannot act with ``params``, in order."""
    out = []
    for name in fields:
        scope = SCOPES.get(name)
        if scope is not None and not scope.acts(params) and all(name != n for n, _ in out):
            out.append((name, scope))
    return out


def scope_note(field: str) -> str:
    """``' (only with --pattern report)'`` for a field of :data:`SCOPES`, ``''`` for one that acts everywhere."""
    scope = SCOPES.get(field)
    return f" (only with {scope.where})" if scope is not None else ""
