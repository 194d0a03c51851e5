"""``python -m gearsym``: the same as the ``gearsym`` console script."""

from .cli import main

raise SystemExit(main())
