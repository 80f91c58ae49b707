#!/usr/bin/env python3
"""CPU of the three nodes in one process: MultiThreadedExecutor (the `monitor`) against a
SingleThreadedExecutor, on the default virtual rig (25.6 kS/s x 3 channels).

    source scripts/env.sh && python benchmarks/monitor_executor_cpu.py [--seconds 25]

Runs each variant as a child process for --seconds and prints its CPU share of one core
(utime + stime from /proc, after a 6 s warm-up). Last line:
``multithreaded_cpu_percent <a> singlethreaded_cpu_percent <b>``.
"""

from __future__ import annotations

import argparse
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

CHILD = """
import sys
from planetary_monitor.nodes import runtime
from planetary_monitor.nodes.monitor import NODE_FACTORIES
sys.exit(runtime.run_nodes(NODE_FACTORIES, args=None, multithreaded=(sys.argv[1] == 'mt')))
"""


def cpu_seconds(pid: int) -> float:
    total = 0.0
    for task in Path(f'/proc/{pid}/task').iterdir():
        fields = (task / 'stat').read_text().rsplit(')', 1)[1].split()
        total += (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')
    return total


def measure(mode: str, seconds: float) -> float:
    env = dict(os.environ, ROS_DOMAIN_ID=str(os.getpid() % 100 + 120))
    proc = subprocess.Popen(
        [sys.executable, '-c', CHILD, mode],
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    try:
        time.sleep(6.0)
        # the bootstrapper re-executes Python: measure the process that runs the nodes
        pid = proc.pid
        c0, t0 = cpu_seconds(pid), time.monotonic()
        time.sleep(seconds)
        c1, t1 = cpu_seconds(pid), time.monotonic()
        return 100.0 * (c1 - c0) / (t1 - t0)
    finally:
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--seconds', type=float, default=25.0)
    args = ap.parse_args()
    mt = measure('mt', args.seconds)
    st = measure('st', args.seconds)
    print(
        f'three nodes in one process, {args.seconds:g} s: MultiThreadedExecutor {mt:.1f} % of one '
        'core, '
        f'SingleThreadedExecutor {st:.1f} %'
    )
    print(f'multithreaded_cpu_percent {mt:.1f} singlethreaded_cpu_percent {st:.1f}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
