"""``python -m planetary_monitor``: the planetary-monitor command line."""

from planetary_monitor.cli import main

raise SystemExit(main())
