"""Progress bars for long runs: tqdm on stderr when stderr is a terminal, silent otherwise."""
from __future__ import annotations

import sys
from typing import Iterable, Optional

__all__ = ["progress"]


def progress(iterable: Iterable, total: Optional[int] = None, desc: str = "", enabled: Optional[bool] = None,
             unit: str = "frame"):
    """``iterable`` wrapped in a tqdm bar on stderr; ``enabled=None``: only when stderr is a terminal."""
    if enabled is None:
        enabled = bool(getattr(sys.stderr, "isatty", lambda: False)())
    if not enabled:
        return iterable
    from tqdm import tqdm

    return tqdm(iterable, total=total, desc=desc or None, unit=unit, file=sys.stderr, leave=False,
                dynamic_ncols=True)
