"""The main job: `planetary-monitor demo` runs the monitor, records a bag and writes a report."""

from __future__ import annotations

import os
import subprocess
import sys

from planetary_monitor.io.bag_io import open_bag


def test_short_demo_run(tmp_path):
    env = dict(os.environ)
    domain = str((os.getpid() + 57) % 200 + 10)
    out = tmp_path / 'demo'
    proc = subprocess.run(
        [
            sys.executable,
            '-m',
            'planetary_monitor',
            'demo',
            '--out',
            str(out),
            '--duration',
            '14',
            '--profile',
            'constant:1500',
            '--fault',
            '',
            '--domain-id',
            domain,
        ],
        capture_output=True,
        text=True,
        timeout=240,
        env=env,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert 'planetary_monitor: sideband fault' in proc.stdout and 'report:' in proc.stdout
    with open_bag(out / 'bag') as reader:
        topics = {t.lstrip('/'): info.count for t, info in reader.topics().items()}
    assert topics['gearbox/vibration'] >= 130 and topics['gearbox/input_speed'] > 0
    assert topics['gearbox/predicted_mesh'] > 0 and topics['diagnostics'] > 0
    # the gearbox travels with the data: the sensor's latched description, recorded
    assert topics['gearbox/description'] == 1
    with open_bag(out / 'bag') as reader:
        description = reader.description()
        assert reader.ros_distro == 'jazzy'
    assert description.gearset_name == 'dong2021' and len(description.channels) == 3
    # a clean console: not a terminal, so no progress bar (no carriage returns), one line
    # per diagnostics change; no deprecation warning from the nodes
    assert '\r' not in proc.stdout + proc.stderr
    log = (out / 'monitor.log').read_text()
    assert 'deprecated' not in log.lower(), log
    png = (out / 'report.png').read_bytes()
    assert png[:8] == b'\x89PNG\r\n\x1a\n'


def test_demo_rejects_bad_options(tmp_path):
    for args, message in (
        (['--profile', 'warp:1'], 'unknown profile kind'),
        (['--duration', '500'], 'bounded'),
        (['--fault', 'moon:1'], 'sun, planet or ring'),
    ):
        proc = subprocess.run(
            [
                sys.executable,
                '-m',
                'planetary_monitor',
                'demo',
                '--out',
                str(tmp_path / 'x'),
                *args,
            ],
            capture_output=True,
            text=True,
            timeout=60,
        )
        assert proc.returncode == 2 and message in proc.stderr and 'Traceback' not in proc.stderr
