"""The quality-curves document: its format, reading and checking it (format 1 upgraded), the shipped copy.

:func:`furscene.eval.quality.build_curves` writes it; the quality planner
(:mod:`furscene.eval.quality`) and the per-renderer calibration cache
(:mod:`furscene.eval.calibration`) both read it through this module.
"""
from __future__ import annotations

import json
from pathlib import Path
from typing import Optional

from .curvekeys import KEY_FIELDS, parse_key

__all__ = ["CURVES_FILE", "FORMAT", "load_curves", "default_curves"]

CURVES_FILE = "quality_curves.json"
"""Name of the calibration file (in ``assets/`` and in ``furscene bench``'s output folder)."""
FORMAT = 2
"""Version of the calibration document (1: keys without the pattern, all the report's; read as such)."""


def load_curves(path) -> dict:
    """Read and check a calibration document."""
    path = Path(path)
    try:
        doc = json.loads(path.read_text())
    except OSError as exc:
        raise ValueError(f"cannot read quality curves {str(path)!r}: {exc.strerror or exc}") from None
    except json.JSONDecodeError as exc:
        raise ValueError(f"quality curves {str(path)!r} are not JSON: {exc}") from None
    return _check_curves(doc, str(path))


def _upgrade(doc: dict) -> dict:
    """A format-1 document as format 2: its keys had no pattern, and were all the report's."""
    curves = []
    for c in doc.get("curves", []):
        parts = str(c.get("key", "")).split("/")
        if len(parts) == len(KEY_FIELDS) - 1:
            parts.insert(1, "report")
        curves.append(dict(c, key="/".join(parts)))
    return dict(doc, format=FORMAT, curves=curves)


def _check_curves(doc, where: str = "curves") -> dict:
    if isinstance(doc, dict) and doc.get("format") == 1:
        doc = _upgrade(doc)
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        got = doc.get("format") if isinstance(doc, dict) else type(doc).__name__
        raise ValueError(f"{where}: expected a quality-curves document of format {FORMAT}, got {got!r}")
    for name in ("time_model", "curves"):
        if name not in doc:
            raise ValueError(f"{where}: missing {name!r}")
    for c in doc["curves"]:
        try:
            parse_key(c["key"])
        except ValueError as exc:
            raise ValueError(f"{where}: {exc}") from None
        if len(c["layers"]) != len(c["object_error"]):
            raise ValueError(f"{where}: curve {c.get('key')!r} has {len(c['layers'])} layer counts "
                             f"but {len(c['object_error'])} errors")
    return doc


_DEFAULT: Optional[dict] = None


def default_curves() -> dict:
    """The calibration shipped in ``assets/quality_curves.json`` (read once)."""
    global _DEFAULT
    if _DEFAULT is None:
        from ..io.resources import asset_dir

        path = asset_dir() / CURVES_FILE
        if not path.is_file():
            raise ValueError(f"no quality calibration at {path}: run 'furscene bench' and copy "
                             f"its {CURVES_FILE} there")
        _DEFAULT = load_curves(path)
    return _DEFAULT
