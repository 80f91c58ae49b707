"""The repository stands alone: no file of it (code, docs, configs, generated JSON, scripts)
cites a path outside it (the sibling shared folder, a build machine's work tree; the
patterns are in OUTSIDE); the data the tests need is in ``data/`` with its provenance."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
OUTSIDE = re.compile(r'\.\./shared|/work/|shared/data')
#: Files that must spell the patterns to look for them.
SCANNERS = {'test/test_self_contained.py', 'test/test_docs.py'}


def _tracked() -> list[Path]:
    try:
        out = subprocess.run(
            ['git', 'ls-files', '-z'], cwd=REPO, capture_output=True, check=True, timeout=30
        ).stdout
        return [REPO / p for p in out.decode().split('\0') if p]
    except (OSError, subprocess.CalledProcessError):  # not a git checkout: the source tree
        skip = {'.git', 'build', 'install', 'log', 'out', '__pycache__', '.pytest_cache'}
        return [
            p
            for p in REPO.rglob('*')
            if p.is_file()
            and not any(part in skip or part.startswith('.venv') for part in p.parts)
        ]


def test_no_file_cites_a_path_outside_the_repository():
    files = _tracked()
    assert len(files) > 50, 'the scan found no files'
    hits = []
    for path in files:
        rel = path.relative_to(REPO).as_posix()
        if rel in SCANNERS or not path.is_file():
            continue
        data = path.read_bytes()
        if b'\0' in data[:4096]:  # binary (bags, figures, gzip data)
            continue
        for n, line in enumerate(data.decode('utf-8', 'replace').splitlines(), 1):
            if OUTSIDE.search(line):
                hits.append(f'{rel}:{n}: {line.strip()[:100]}')
    assert not hits, 'paths outside the repository:\n' + '\n'.join(hits)


def test_the_recordings_the_tests_read_are_in_the_repository():
    for name in ('h30hz0.csv.gz', 'b30hz0.csv.gz'):
        assert (REPO / 'data' / 'gfd' / name).stat().st_size > 1_000_000
    readme = (REPO / 'data' / 'gfd' / 'README.md').read_text()
    assert 'Gearbox Fault Diagnosis Data' in readme and 'Procedia' in readme
