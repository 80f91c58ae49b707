"""The environment of a colcon install, for tests that run its executables.

A helper module (not a conftest): sub-folders have conftest modules of their own, so
``from conftest import ...`` would pick up whichever one was imported first.
"""

from __future__ import annotations

import os
from pathlib import Path


def installed_env(install: Path) -> dict[str, str]:
    """Environment of a shell that sourced install/setup.bash (without needing bash)."""
    env = dict(os.environ)
    site = next((install / 'planetary_monitor' / 'lib').glob('python3*/site-packages'))
    env['PYTHONPATH'] = str(site)
    env['AMENT_PREFIX_PATH'] = os.pathsep.join(
        filter(None, [str(install / 'planetary_monitor'), env.get('AMENT_PREFIX_PATH', '')])
    )
    env.pop('PLANETARY_MONITOR_CONFIG', None)
    return env
