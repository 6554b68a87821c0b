"""The ``furscene`` command's entry point: a rerun of a finished batch is answered with the standard
library alone (:func:`furscene.app.batch.quick_rerun`: no numpy, GL or pyrender import), every
other command line by the CLI (:func:`furscene.app.cli.main`)."""
from __future__ import annotations

import sys
from typing import Optional, Sequence

__all__ = ["main"]


def main(argv: Optional[Sequence[str]] = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv[:1] == ["batch"]:
        from .batch import quick_rerun

        try:
            code = quick_rerun(argv[1:])
        except KeyboardInterrupt:
            print("furscene: interrupted", file=sys.stderr)
            return 130
        if code is not None:
            return code
    from .cli import main as cli_main

    return cli_main(argv)
