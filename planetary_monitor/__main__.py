"""``python -m planetary_monitor``: the planetary-monitor command line."""
from .cli import main

raise SystemExit(main())
