"""A clean console: a node started through scripts/env.sh prints no ROS_LOCALHOST_ONLY
deprecation warning (env.sh sets ROS_AUTOMATIC_DISCOVERY_RANGE, Jazzy's setting, and
removes the deprecated variable), while the same start with the deprecated variable shows
why it matters."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
# a start-up error: the node starts rclpy, reports one fatal line and exits 2 at once
NODE = 'python -m planetary_monitor.nodes.sensor_node --ros-args -p gearset:=no_such_gearset'


def _run(script: str, **env_changes):
    env = dict(os.environ)
    env.pop('ROS_AUTOMATIC_DISCOVERY_RANGE', None)
    env.update(env_changes)
    env['ROS_DOMAIN_ID'] = str(1 + (os.getpid() + 91) % 100)
    return subprocess.run(
        ['bash', '-c', script], cwd=REPO, env=env, capture_output=True, text=True, timeout=180
    )


def test_a_node_started_through_env_sh_prints_no_deprecation_warning():
    proc = _run(
        f'source scripts/env.sh && env | grep ^ROS_ | sort; {NODE}', ROS_LOCALHOST_ONLY='1'
    )
    assert proc.returncode == 2, proc.stdout + proc.stderr
    assert 'ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST' in proc.stdout
    assert 'ROS_LOCALHOST_ONLY' not in proc.stdout
    lines = [line for line in proc.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and "invalid parameter 'gearset'" in lines[0], proc.stderr


def test_the_deprecated_variable_would_warn():
    proc = _run(NODE, ROS_LOCALHOST_ONLY='1')
    assert proc.returncode == 2
    assert 'ROS_LOCALHOST_ONLY' in proc.stderr and 'deprecated' in proc.stderr.lower()
