"""``python -m roughnav`` is the ``roughnav`` command."""

from roughnav.cli import main

raise SystemExit(main())
