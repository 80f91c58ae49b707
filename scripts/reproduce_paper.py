#!/usr/bin/env python3
"""Reproduce Sect. 4 of the seed paper: the same as ``planetary-monitor reproduce`` (the
package's planetary_monitor.reproduction does the work), kept for old command lines.

    python scripts/reproduce_paper.py --out docs [--quick] [--render-only] [--quiet]
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from planetary_monitor.cli import main  # noqa: E402

if __name__ == '__main__':
    sys.exit(main(['reproduce', *sys.argv[1:]]))
