"""``python -m dualspin``: the same as the ``dualspin`` command."""

from .cli import main

raise SystemExit(main())
