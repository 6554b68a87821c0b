"""``python -m furscene``: the same as the ``furscene`` command."""
from .app.cli import main

raise SystemExit(main())
