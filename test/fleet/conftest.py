"""Fleet-test fixtures: an archive of re-dated bundled bags with bad bags, one fleet run."""

from __future__ import annotations

import contextlib
import io
import json
from pathlib import Path

import pytest

from fleet.fleet_archive import ARCHIVE, DAY, EPOCH, HARDWARE_ID, REPO, shifted_copy
from planetary_monitor import cli
from planetary_monitor.io.bag_io import BagWriter
from planetary_monitor.io.wire_format import INPUT_SPEED_TOPIC


@pytest.fixture(scope='session')
def archive(tmp_path_factory) -> Path:
    """A folder tree as a plant keeps it: rig1/<date>/ bags, one truncated, one not a bag."""
    root = tmp_path_factory.mktemp('archive')
    for name, bundled, day in ARCHIVE:
        folder = root / 'rig1' / name[:7]
        folder.mkdir(parents=True, exist_ok=True)
        shifted_copy(REPO / 'bags' / bundled, folder / name, EPOCH + day * DAY, HARDWARE_ID)
    bad = root / 'rig1' / '2025-03' / '2025-03-04_truncated'
    bad.mkdir()
    good_mcap = next((root / 'rig1' / '2025-03' / '2025-03-01_healthy').glob('*.mcap'))
    (bad / 'truncated.mcap').write_bytes(good_mcap.read_bytes()[:5000])
    (bad / 'metadata.yaml').write_text('rosbag2_bagfile_information: [not, a, mapping\n')
    return root


@pytest.fixture(scope='session')
def speed_only_bag(tmp_path_factory) -> Path:
    """A readable bag without the vibration topic: analyze-bag refuses it."""
    path = tmp_path_factory.mktemp('speed_only') / 'speed_only'
    with BagWriter(path) as writer:
        for i in range(10):
            writer.write_speed(INPUT_SPEED_TOPIC, EPOCH + i * 0.1, 157.0)
    return path


@pytest.fixture(scope='session')
def fleet_run(archive, speed_only_bag, tmp_path_factory):
    """``analyze-fleet ARCHIVE SPEED_ONLY --workers 1 --out DIR --json``, run once:
    (out dir, exit status, the JSON document printed)."""
    out = tmp_path_factory.mktemp('fleet_out')
    buffer = io.StringIO()
    with contextlib.redirect_stdout(buffer):
        status = cli.main(
            [
                'analyze-fleet',
                str(archive),
                str(speed_only_bag),
                '--workers',
                '1',
                '--out',
                str(out),
                '--json',
            ]
        )
    return out, status, json.loads(buffer.getvalue())
