"""What a calibrated error curve is keyed by, and the nearest calibrated key to one never measured.

A key (:func:`config_key`) names everything the benchmark held fixed that
changes the image, so its error against the converged reference: the draw
path (the march's slab count in its name), the fur pattern, the resolved
opacity mode, anti-aliasing, the silhouette fix and the blur. The look's
part of it (:data:`LOOK_FIELDS`) is the user's; a combination never
calibrated is priced with the nearest calibrated one (:func:`nearest_look`,
:func:`nearest_key`) and said so in one line (:func:`note_once`).
"""
from __future__ import annotations

import math
import re
import sys
from typing import Optional, Set, Tuple

from ..fur.params import FurParams

__all__ = ["KEY_FIELDS", "LOOK_FIELDS", "method_name", "base_method", "config_key", "parse_key", "params_key",
           "nearest_look", "nearest_key", "note_once"]

KEY_FIELDS = ("method", "pattern", "opacity", "aa", "silhouette", "blur")
"""What a calibrated configuration is keyed by (:func:`config_key`): the draw path (the march's slabs in
its name, ``furscene-march-s3``), the fur pattern, the resolved opacity mode, anti-aliasing, the
silhouette fix and the blur: each changes the image, so its error."""
LOOK_FIELDS = ("pattern", "opacity", "blur", "slabs")
"""The user's part of a key (what the fur looks like): :func:`candidates` never changes it; it varies
the draw path, N, anti-aliasing and the silhouette fix over what the calibration holds."""
_LOOK_WEIGHTS = {"pattern": 8.0, "opacity": 4.0, "blur": 2.0, "slabs": 1.0}
"""How far apart two looks are (:func:`nearest_look`): the pattern changes the image most, then the
opacity, the blur, the march's slab count."""
_KEY_WEIGHTS = dict(_LOOK_WEIGHTS, method=3.0, silhouette=2.0, aa=1.0)
"""The same over a whole key (:func:`nearest_key`, the level of detail's)."""
_SLABS = re.compile(r"^(furscene-march)-s([0-9]+)$")


def method_name(draw: str, slabs: int = 1) -> str:
    """The method of a key: ``furscene-<draw>``, and ``furscene-march-s<K>`` for the march in K > 1 slabs."""
    return f"furscene-march-s{int(slabs)}" if draw == "march" and int(slabs) > 1 else f"furscene-{draw}"


def base_method(method: str) -> str:
    """The draw path of a method without its slabs (the time model's method)."""
    m = _SLABS.match(method)
    return m.group(1) if m else method


def config_key(method: str, opacity: str, aa: bool, silhouette: str, blur: str, *, pattern: str,
               slabs: int = 1) -> str:
    """The name of a calibrated configuration, e.g. ``furscene-march/strands/volume/aa/none/none``.

    ``slabs`` > 1 (the march's) goes into the method's name, as the benchmark names its rows.
    """
    if slabs != 1 and method == "furscene-march":
        method = method_name("march", slabs)
    return f"{method}/{pattern}/{opacity}/{'aa' if aa else 'no-aa'}/{silhouette}/{blur}"


def parse_key(key: str) -> dict:
    """A key's fields (:data:`KEY_FIELDS`, ``aa`` a bool, plus ``slabs``), or ValueError naming it."""
    parts = key.split("/")
    if len(parts) != len(KEY_FIELDS):
        raise ValueError(f"calibration key {key!r} is not {'/'.join(KEY_FIELDS)}")
    out = dict(zip(KEY_FIELDS, parts))
    out["aa"] = out["aa"] == "aa"
    m = _SLABS.match(out["method"])
    out["slabs"] = int(m.group(2)) if m else 1
    return out


def params_key(params: FurParams, blur: str = "none") -> str:
    """The key of the configuration ``params`` draws with ``blur``."""
    return config_key(method_name(params.draw, params.march_slabs), params.opacity_mode, params.aa,
                      params.silhouette, blur, pattern=params.pattern, slabs=1)


def _distance(a: dict, b: dict, fields) -> float:
    d = 0.0
    for f, w in fields.items():
        if f == "slabs":
            d += w * abs(math.log(a["slabs"] / b["slabs"]))
        elif a[f] != b[f]:
            d += w
    return d


def _describe(fields: dict, names) -> str:
    parts = []
    for f in names:
        v = fields[f]
        if f == "slabs":
            parts.append(f"{v} slab{'s' if v != 1 else ''}")
        elif f == "aa":
            parts.append("aa" if v else "no-aa")
        elif f == "method":
            parts.append(base_method(v))
        else:
            parts.append(f"{f}={v}")
    return " ".join(parts)


def nearest_look(curves: dict, method: str, pattern: str, opacity: str, blur: str,
                 slabs: int = 1) -> Tuple[Optional[dict], Optional[str]]:
    """The calibrated look (:data:`LOOK_FIELDS`) of draw path ``method`` closest to the one asked.

    Returns ``(look, note)``: the asked look and None when it was calibrated; the nearest calibrated
    one and a one-line note naming both when not; ``(None, None)`` when ``method`` has no curve. The
    slabs count for the march only.
    """
    want = {"pattern": pattern, "opacity": opacity, "blur": blur, "slabs": slabs if method == "furscene-march" else 1}
    looks = {}
    for c in curves["curves"]:
        k = parse_key(c["key"])
        if base_method(k["method"]) == method:
            look = {f: k[f] for f in LOOK_FIELDS}
            looks[tuple(look.values())] = look
    if not looks:
        return None, None
    best = min(looks.values(), key=lambda lk: (_distance(want, lk, _LOOK_WEIGHTS), str(tuple(lk.values()))))
    if best == want:
        return want, None
    return best, (f"{method} with {_describe(want, LOOK_FIELDS)} was never calibrated: priced with the nearest "
                  f"calibrated key, {_describe(best, LOOK_FIELDS)}")


def nearest_key(curves: dict, key: str) -> Tuple[Optional[str], Optional[str]]:
    """The calibrated key closest to ``key`` (all of :data:`KEY_FIELDS`), with a one-line note when it is
    not ``key`` itself; ``(None, None)`` when the calibration has no curve."""
    keys = sorted({c["key"] for c in curves["curves"]})
    if key in keys:
        return key, None
    if not keys:
        return None, None
    want = parse_key(key)
    best = min(keys, key=lambda k: (_distance(want, parse_key(k), _KEY_WEIGHTS), k))
    return best, f"{key} was never calibrated: priced with the nearest calibrated key, {best}"


_noted: Set[str] = set()


def note_once(note: Optional[str]) -> None:
    """Print ``furscene: note: <note>`` on stderr, once per distinct note (a per-frame caller says it once)."""
    if note and note not in _noted:
        _noted.add(note)
        print(f"furscene: note: {note}", file=sys.stderr)
