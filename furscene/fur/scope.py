"""Which pattern or draw path each fur parameter acts on: one table, read by the CLI and the viewer.

Most of :class:`~furscene.fur.params.FurParams` acts everywhere; the fields of
:data:`SCOPES` act only with one pattern, draw path, silhouette or switch
(``frequency`` shapes the report's function and the polygon's hairs, not the
strands). The table is made from the schema's entries (each
:class:`~furscene.fur.schema.Param` names its scope). :func:`inert` says, for
the fields a user set, which of them cannot act with the rest of the
parameters, so a command or a key can say so in one line instead of doing
nothing. The table is data only: the shaders are the authority, and
tests/test_option_scope.py renders each entry both ways to check it.
"""
from __future__ import annotations

from typing import Dict, Iterable, List, Tuple

from .schema import SCHEMA, Scope

__all__ = ["Scope", "SCOPES", "inert", "scope_note"]

SCOPES: Dict[str, Scope] = {p.name: p.scope for p in SCHEMA if p.scope is not None}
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
