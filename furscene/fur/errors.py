"""The fur room's error type, in a module of its own so that every fur module can raise it.

:mod:`furscene.fur.params` validates with the map readers of
:mod:`furscene.fur.maps`, which raise this error too: defined here, neither
module imports the other back.
"""
from __future__ import annotations

__all__ = ["ParameterError"]


class ParameterError(ValueError):
    """A fur parameter has a bad name, type or value."""
