"""Shared fixtures: the repository root, a colcon-built install of the package."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
PACKAGE_FILES = (
    'package.xml',
    'setup.py',
    'setup.cfg',
    'resource',
    'planetary_monitor',
    'config',
    'launch',
)


def _colcon() -> str:
    exe = Path(sys.executable).with_name('colcon')
    found = str(exe) if exe.exists() else shutil.which('colcon')
    if not found:
        pytest.fail('colcon not found: install colcon-common-extensions (scripts/test does)')
    return found


@pytest.fixture(scope='session')
def repo_root() -> Path:
    return REPO


@pytest.fixture(scope='session')
def colcon_install(tmp_path_factory) -> Path:
    """Build the package with ``colcon build`` in a fresh workspace; returns install/."""
    ws = tmp_path_factory.mktemp('colcon_ws')
    src = ws / 'src' / 'planetary_monitor'
    src.mkdir(parents=True)
    for name in PACKAGE_FILES:
        path = REPO / name
        if path.is_dir():
            shutil.copytree(
                path, src / name, ignore=shutil.ignore_patterns('__pycache__', '*.pyc')
            )
        elif path.exists():
            shutil.copy2(path, src / name)
    env = dict(os.environ)
    env.pop('PYTHONPATH', None)
    proc = subprocess.run(
        [_colcon(), 'build', '--event-handlers', 'console_direct-'],
        cwd=ws,
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )
    if proc.returncode != 0:
        pytest.fail(f'colcon build failed:\n{proc.stdout}\n{proc.stderr}')
    return ws / 'install'
