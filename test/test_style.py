"""House style (issue 9): ruff, pinned, clean on the whole repository.

``ruff check .`` and ``ruff format --check .`` with the repository's ruff.toml (line length 99,
single quotes, the rule set and the justified exceptions written there). The ruff that runs is
the one requirements.txt pins, so that every developer and CI judge the same way.
"""

from __future__ import annotations

import re
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]


def _ruff(*args: str, cwd: Path = REPO) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, '-m', 'ruff', *args],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=300,
    )


def _pinned() -> str:
    text = (REPO / 'requirements.txt').read_text()
    m = re.search(r'^ruff==(\S+)$', text, re.M)
    assert m, 'requirements.txt pins no ruff'
    return m.group(1)


def test_ruff_is_the_pinned_version():
    version = _ruff('--version')
    assert version.returncode == 0, version.stderr
    assert version.stdout.split() == ['ruff', _pinned()]
    constraints = (REPO / 'constraints.txt').read_text()
    assert f'ruff=={_pinned()}' in constraints.splitlines()


def test_the_configuration_is_the_house_style():
    cfg = tomllib.loads((REPO / 'ruff.toml').read_text())
    assert cfg['line-length'] == 99
    assert cfg['format']['quote-style'] == 'single'
    for rule in ('E', 'F', 'W', 'I', 'UP', 'B', 'PLC0415'):
        assert rule in cfg['lint']['select']


def test_ruff_check_is_clean():
    run = _ruff('check', '--no-cache', '--output-format', 'concise', '.')
    assert run.returncode == 0, run.stdout[-6000:] + run.stderr[-2000:]


def test_ruff_format_is_clean():
    run = _ruff('format', '--no-cache', '--check', '.')
    assert run.returncode == 0, run.stdout[-6000:] + run.stderr[-2000:]


@pytest.mark.parametrize(
    ('source', 'rule'),
    [
        ('x = "double quotes"\n', None),  # the formatter's, see below
        ('import os\n', 'F401'),
        ('def f():\n    import json\n    return json\n', 'PLC0415'),
        (f'x = {"1" * 100}\n', 'E501'),
    ],
)
def test_the_checks_can_fail(tmp_path, source, rule):
    """With the repository's configuration, a file that breaks the style is found."""
    (tmp_path / 'ruff.toml').write_text((REPO / 'ruff.toml').read_text())
    (tmp_path / 'bad.py').write_text(source)
    if rule is None:
        run = _ruff('format', '--no-cache', '--check', 'bad.py', cwd=tmp_path)
        assert run.returncode == 1
    else:
        run = _ruff('check', '--no-cache', '--output-format', 'concise', 'bad.py', cwd=tmp_path)
        assert run.returncode == 1 and rule in run.stdout, run.stdout
