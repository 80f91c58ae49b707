"""A baseline file is byte-reproducible: the same bag learns the same bytes whatever the
string hash seed of the Python that learns it (``PYTHONHASHSEED``)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from planetary_monitor.monitoring.baseline import Baseline

REPO = Path(__file__).resolve().parents[2]
BAG = REPO / 'bags' / 'gfd_healthy'

# The child prints hash('baseline') so the test sees that the seeds really took effect (the
# venv's ROS bootstrapper re-executes Python; the environment must reach the final process).
_HASH = "import sys; print(hash('baseline'))"


def _learn(out: Path, seed: str) -> subprocess.Popen:
    env = dict(os.environ, PYTHONHASHSEED=seed)
    cmd = [sys.executable, '-m', 'planetary_monitor', 'analyze-bag', str(BAG)]
    cmd += ['--save-baseline', str(out), '--no-progress']
    return subprocess.Popen(cmd, env=env, cwd=REPO, stdout=subprocess.DEVNULL)


def _hash(seed: str) -> str:
    env = dict(os.environ, PYTHONHASHSEED=seed)
    return subprocess.run(
        [sys.executable, '-c', _HASH], env=env, capture_output=True, text=True, check=True
    ).stdout.strip()


def test_saved_baseline_is_the_same_bytes_under_two_hash_seeds(tmp_path):
    seeds = ('0', '12345')
    assert _hash(seeds[0]) != _hash(seeds[1])  # the seed reaches the learning process
    files = [tmp_path / f'seed{s}.json' for s in seeds]
    procs = [_learn(f, s) for f, s in zip(files, seeds)]
    for proc in procs:
        assert proc.wait(timeout=300) in (0, 1), proc.args  # OK or WARN verdict, no error
    first, second = (f.read_bytes() for f in files)
    assert first == second
    bins = json.loads(first)['bins']
    assert bins and all(
        list(b)[1:-1] == sorted(k for k in b if k not in ('speed_rpm', 'spread_db')) for b in bins
    )
    assert all(list(b['spread_db']) == sorted(b['spread_db']) for b in bins)


def test_to_dict_orders_the_reference_whatever_the_order_learned():
    base = Baseline(100.0, 2)
    base.learn(1500.0, {'rms': 2.0, 'kurtosis': 3.0, 'mesh_h1': 0.1})
    base.learn(1500.0, {'mesh_h1': 0.3, 'kurtosis': 3.2, 'rms': 2.2, 'crest_factor': 4.0})
    (entry,) = base.to_dict()['bins']
    assert list(entry) == ['speed_rpm', 'kurtosis', 'mesh_h1', 'rms', 'spread_db']
    assert entry['rms'] == pytest.approx(2.1)  # the median; crest_factor is not in both
    loaded = Baseline.from_dict(json.loads(json.dumps(base.to_dict())))
    assert loaded.to_dict() == base.to_dict()
