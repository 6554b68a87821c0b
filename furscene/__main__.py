"""``python -m furscene``: the same as the ``furscene`` command."""
from .app.entry import main

raise SystemExit(main())
