"""``python -m vmv.cli``: the ``vmv`` command."""

from vmv.cli import main

raise SystemExit(main())
