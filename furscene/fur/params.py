"""Fur parameters: one validated, immutable object, its fields generated from the schema.

:class:`FurParams` has one field per entry of :data:`furscene.fur.schema.SCHEMA`
(name, default and type from there), and every field is checked when the
object is made, by the entry's own :meth:`~furscene.fur.schema.Param.check`,
so a bad value fails at the call that introduced it with one line naming the
field and the value (``layers must be >= 1, got 0``). Fields split in two kinds:

* continuous values (frequency, length, colours, wind strength, ...) reach
  the shaders as uniforms: changing them never recompiles anything;
* switches (noise, wind, tilt mode, fur space, ...) change the shader code
  and are emitted as defines by :func:`furscene.render.variant.shader_defines`.
"""
from __future__ import annotations

import dataclasses
import difflib
from typing import Any, Tuple

from .schema import SCHEMA, ParameterError

__all__ = ["FurParams", "ParameterError", "params_class"]


Color = Tuple[float, float, float]
FurMapLike = Any
"""A map: None, an image path, a vertex attribute name or an array (see :mod:`furscene.fur.maps`)."""


class _FurParamsMethods:
    """FurParams' behaviour; its fields come from the schema (see :data:`FurParams`)."""

    __slots__ = ()

    SCHEMA: Tuple = ()
    """The schema entries the fields are made from (:data:`furscene.fur.schema.SCHEMA`)."""

    def __init__(self, **kwargs: Any) -> None:
        names = [p.name for p in self.SCHEMA]
        for key in kwargs:
            if key not in names:
                near = difflib.get_close_matches(key, names, n=1)
                hint = f" (did you mean '{near[0]}'?)" if near else ""
                raise ParameterError(f"unknown fur parameter '{key}'{hint}")
        for p in self.SCHEMA:
            object.__setattr__(self, p.name, _check(p, kwargs.get(p.name, p.default)))

    # -- derived --------------------------------------------------------
    def replace(self, **changes: Any) -> "FurParams":
        """A copy with some fields changed (validated like the constructor)."""
        values = self.as_dict()
        values.update(changes)
        return type(self)(**values)

    @property
    def hair_shading(self) -> str:
        """The resolved shading model: 'blinn-phong' or 'kajiya-kay' ('auto' follows the pattern)."""
        if self.shading != "auto":
            return self.shading
        return "kajiya-kay" if self.pattern == "strands" else "blinn-phong"

    @property
    def opacity_mode(self) -> str:
        """The resolved opacity: 'auto' is 'volume' for strands (one fur volume at any layer count), else 'report'."""
        return self.opacity if self.opacity != "auto" else ("volume" if self.pattern == "strands" else "report")

    def as_dict(self) -> dict:
        """All fields as a plain dict (colours as tuples)."""
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}

    def __repr__(self) -> str:
        changed = [
            f"{f.name}={getattr(self, f.name)!r}"
            for f in dataclasses.fields(self)
            if getattr(self, f.name) != f.default
        ]
        return "FurParams(" + ", ".join(changed) + ")"


def _check(p, value: Any) -> Any:
    if p.kind == "map":
        from .maps import as_fur_map
        return as_fur_map(p.name, value)
    return p.check(value)


def _docstring(schema) -> str:
    lines = ["Parameters of one furry object.", "",
             "Build with keywords, ``FurParams(layers=30, frequency=250.0)``; derive a changed copy",
             "with :meth:`replace`. Unknown names raise :class:`ParameterError`. The fields, from",
             ":data:`furscene.fur.schema.SCHEMA` (range, unit, default; where a field acts only with",
             "one pattern or draw path, that too):", ""]
    for p in schema:
        extra = ", ".join(x for x in (p.range_text(), p.unit, f"default {p.default!r}") if x)
        where = f"; only with {p.scope.where}" if p.scope is not None else ""
        lines.append(f"* ``{p.name}`` ({p.group}): {p.help} ({extra}{where}).")
    return "\n".join(lines)


def params_class(schema=SCHEMA, name: str = "FurParams"):
    """A frozen dataclass with one field per entry of ``schema`` (name, type, default) and
    FurParams' methods; :class:`FurParams` is the one of :data:`~furscene.fur.schema.SCHEMA`."""
    return dataclasses.make_dataclass(
        name, [(p.name, p.annotation, dataclasses.field(default=p.default)) for p in schema],
        bases=(_FurParamsMethods,), frozen=True, init=False, repr=False,
        namespace={"__module__": __name__, "__doc__": _docstring(schema), "SCHEMA": tuple(schema),
                   # kept for readers of the old tables (docs/limits.py): both made from the schema
                   "_CHOICES": {p.name: p.choices for p in schema if p.kind == "choice"},
                   "_LIMITS": {p.name: (p.low, p.high, p.low_inclusive) for p in schema
                               if p.kind in ("int", "float")}})


FurParams = params_class()
