#!/usr/bin/env python3
"""Soak benchmark: the three nodes as separate processes for M minutes, with injected faults.

    source scripts/env.sh && python benchmarks/soak.py --minutes 10

Starts ``sensor_node`` (virtual rig, 25.6 kS/s x 3 channels in 0.1 s blocks, 1500 rpm),
``simulator_node`` and ``spectral_comparison_node`` as separate processes on a ROS domain of
their own (from the pid), and in this process a listener on ``gearbox/vibration`` and
``/diagnostics``. After a warm-up (numba compilation, discovery) it alternates, every
``--fault-period`` seconds, two injected faults:

- **sensor kill**: the sensor process is SIGKILLed and restarted ``--down-s`` later;
- **malformed burst**: this process publishes ``--burst`` malformed blocks (wrong layouts,
  bad headers, NaN stamps) on ``gearbox/vibration`` at 100 Hz.

An *injected gap* runs from the fault to ``window_s + 3 s`` after the sensor's first block
after the restart (kill), or after the burst's last message (burst). Printed:

- lost blocks outside the injected gaps, as the comparison node reports them in its data
  quality (``missing_blocks`` + ``lost_messages`` of every window reported outside the gaps),
  and, as an independent check, sequence gaps seen by this listener within each sensor run;
- the RSS slope of each node [MB/min] (least squares over ``/proc/<pid>/status`` VmRSS
  samples every 2 s after the warm-up; for the sensor, its longest run);
- diagnostics latency: receive time minus the ``window_end_s`` of the data-quality status,
  p50 / p99 / max, outside the injected gaps;
- per fault: how long the inputs took to come back to OK.

The last line is machine-readable:
``lost_blocks N rss_slope_mb_per_min S latency_p99_s L`` (S: the largest slope of the three
nodes). Goals at 10 minutes (issue 14): N = 0, S < 1, L < 2.5.
"""

from __future__ import annotations

import argparse
import math
import os
import signal
import statistics
import subprocess
import sys
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

WINDOW_S = 4.0
SENSOR_ARGS = [
    '-p',
    'source:=virtual_rig',
    '-p',
    'sample_rate_hz:=25600.0',
    '-p',
    'channels:=[accel_x,accel_y,accel_z]',
    '-p',
    'block_rate_hz:=10.0',
    '-p',
    'profile:=constant:1500',
]


def rss_mb(pid: int) -> float | None:
    try:
        for line in Path(f'/proc/{pid}/status').read_text().splitlines():
            if line.startswith('VmRSS:'):
                return int(line.split()[1]) / 1024.0
    except OSError:
        return None
    return None


def slope_per_min(samples: list[tuple[float, float]]) -> float:
    """Least-squares slope of (t [s], rss [MB]) in MB/min (nan for < 3 samples)."""
    if len(samples) < 3:
        return math.nan
    ts = [t for t, _ in samples]
    ys = [y for _, y in samples]
    mt, my = statistics.fmean(ts), statistics.fmean(ys)
    den = sum((t - mt) ** 2 for t in ts)
    return 60.0 * sum((t - mt) * (y - my) for t, y in zip(ts, ys)) / den if den else math.nan


def percentile(values: list[float], q: float) -> float:
    if not values:
        return math.nan
    values = sorted(values)
    return values[min(len(values) - 1, max(0, math.ceil(q * len(values)) - 1))]


class Node:
    """One node process, restartable, with its RSS samples per run."""

    def __init__(self, name: str, args: list[str], env: dict[str, str], logdir: Path):
        self.name, self.args, self.env, self.logdir = name, args, env, logdir
        self.runs: list[list[tuple[float, float]]] = []
        self.proc: subprocess.Popen | None = None
        self.started_at = 0.0

    def start(self) -> None:
        log = open(self.logdir / f'{self.name}.{len(self.runs)}.log', 'w')
        self.proc = subprocess.Popen(
            [
                sys.executable,
                '-m',
                f'planetary_monitor.nodes.{self.name}',
                '--ros-args',
                *self.args,
            ],
            env=self.env,
            stdout=log,
            stderr=subprocess.STDOUT,
        )
        log.close()
        self.runs.append([])
        self.started_at = time.monotonic()

    def sample(self, now: float, warm_s: float) -> None:
        if self.proc is not None and self.proc.poll() is None and now - self.started_at > warm_s:
            value = rss_mb(self.proc.pid)
            if value is not None:
                self.runs[-1].append((now, value))

    def kill(self) -> None:
        if self.proc is not None and self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait(10)

    def stop(self) -> int | None:
        if self.proc is None:
            return None
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGINT)
            try:
                self.proc.wait(10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(10)
        return self.proc.returncode

    def slope(self) -> float:
        longest = max(self.runs, key=len, default=[])
        return slope_per_min(longest)


def malformed_messages(types, n: int):
    """``n`` Float64MultiArray messages that break the block convention in varied ways."""
    import array

    msgs = []
    for k in range(n):
        dims = [
            types.MultiArrayDimension(label='accel_x,accel_y,accel_z', size=3, stride=30),
            types.MultiArrayDimension(label='sample', size=10, stride=10),
        ]
        data = [time.time(), 25600.0, float(k), 157.0] + [0.0] * 30
        kind = k % 5
        if kind == 0:
            dims = dims[:1]
        elif kind == 1:
            data = data[:-3]
        elif kind == 2:
            data[0] = math.nan
        elif kind == 3:
            dims[1] = types.MultiArrayDimension(label='samples', size=10, stride=10)
        else:
            data[2] = -1.5
        msg = types.Float64MultiArray(
            layout=types.MultiArrayLayout(dim=dims, data_offset=4 if kind != 4 else 4)
        )
        msg.data = array.array('d', data)
        msgs.append(msg)
    return msgs


def main() -> int:  # noqa: C901 - one linear script
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--minutes', type=float, default=10.0, help='measured time [min]')
    ap.add_argument(
        '--warmup',
        type=float,
        default=60.0,
        help='seconds before measuring (numba compilation, discovery, DDS history allocation)',
    )
    ap.add_argument('--fault-period', type=float, default=60.0, help='seconds between faults')
    ap.add_argument('--down-s', type=float, default=3.0, help='sensor down time per kill [s]')
    ap.add_argument('--burst', type=int, default=50, help='malformed blocks per burst')
    ap.add_argument('--logdir', default=None, help='node logs here (default: a temp dir)')
    args = ap.parse_args()
    measured = 60.0 * args.minutes
    period = min(args.fault_period, measured / 2.0)

    import tempfile

    logdir = Path(args.logdir or tempfile.mkdtemp(prefix='soak_'))
    logdir.mkdir(parents=True, exist_ok=True)
    domain = str(os.getpid() % 90 + 110)
    env = dict(os.environ, ROS_DOMAIN_ID=domain, PYTHONUNBUFFERED='1')
    env.pop('ROS_LOCALHOST_ONLY', None)
    env.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    os.environ.update(ROS_DOMAIN_ID=domain)
    os.environ.pop('ROS_LOCALHOST_ONLY', None)
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    nodes = {
        'sensor_node': Node('sensor_node', SENSOR_ARGS, env, logdir),
        'simulator_node': Node('simulator_node', ['-p', 'sample_rate_hz:=25600.0'], env, logdir),
        'spectral_comparison_node': Node(
            'spectral_comparison_node',
            ['-p', f'window_s:={WINDOW_S}', '-p', 'overlap:=0.75', '-p', 'publish_rate_hz:=1.0'],
            env,
            logdir,
        ),
    }
    for node in nodes.values():
        node.start()

    import rclpy
    from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor

    from planetary_monitor.errors import WireFormatError
    from planetary_monitor.io.wire_format import (
        from_diagnostic_array,
        from_multiarray,
        rclpy_types,
    )
    from planetary_monitor.nodes.qos import BLOCK_QOS, DIAGNOSTICS_QOS

    types = rclpy_types()
    rclpy.init()
    listener = rclpy.create_node('soak_listener')
    lock = threading.Lock()
    state = {
        'runs': [[]],  # listener: sensor sequences per sensor run
        'first_block_at': None,  # receive time of the first block after a restart
        'diag': [],  # (receive wall time, receive monotonic, values of data quality)
        'inputs': [],  # (monotonic, input vibration level, input prediction level)
        'malformed_seen': 0,
    }

    def on_block(msg):
        try:
            block = from_multiarray(msg)
        except WireFormatError:
            with lock:
                state['malformed_seen'] += 1
            return
        with lock:
            run = state['runs'][-1]
            if run and block.sequence < run[-1]:
                state['runs'].append([])  # a new sensor run (sequence restarted)
                run = state['runs'][-1]
            if not run and state['first_block_at'] is None:
                state['first_block_at'] = time.monotonic()
            run.append(block.sequence)

    def on_diag(msg):
        wall, mono = time.time(), time.monotonic()
        _, statuses = from_diagnostic_array(msg)
        by_name = {s.name.split(': ', 1)[-1]: s for s in statuses}
        with lock:
            dq = by_name.get('data quality')
            if dq is not None:
                state['diag'].append((wall, mono, dq.values_dict(), int(dq.level)))
            vib, pred = by_name.get('input vibration'), by_name.get('input prediction')
            if vib is not None and pred is not None:
                state['inputs'].append((mono, int(vib.level), int(pred.level)))

    listener.create_subscription(types.Float64MultiArray, 'gearbox/vibration', on_block, BLOCK_QOS)
    listener.create_subscription(types.DiagnosticArray, '/diagnostics', on_diag, DIAGNOSTICS_QOS)
    bad_pub = listener.create_publisher(types.Float64MultiArray, 'gearbox/vibration', BLOCK_QOS)
    executor = SingleThreadedExecutor()
    executor.add_node(listener)

    def spin_listener() -> None:
        try:
            executor.spin()
        except ExternalShutdownException:
            pass  # rclpy.try_shutdown() at the end

    spin = threading.Thread(target=spin_listener, daemon=True)
    spin.start()

    gaps: list[list[float]] = []  # [start, end] monotonic, end filled in later
    faults: list[tuple[str, float]] = []
    recoveries: list[str] = []
    t0 = time.monotonic()
    start_measure = t0 + args.warmup
    end_measure = start_measure + measured
    next_fault = start_measure + period / 4.0
    kind = 'kill'
    try:
        while time.monotonic() < end_measure:
            now = time.monotonic()
            for node in nodes.values():
                node.sample(now, warm_s=args.warmup)
            for name, node in nodes.items():
                if node.proc.poll() is not None and not (
                    name == 'sensor_node' and faults and faults[-1][0] == 'kill-pending'
                ):
                    print(f'{name} exited with {node.proc.returncode}; logs in {logdir}')
                    return 1
            if now >= next_fault and now < end_measure - 15.0:
                if kind == 'kill':
                    nodes['sensor_node'].kill()
                    faults.append(('kill-pending', now))
                    gaps.append([now, math.inf])
                    time.sleep(args.down_s)
                    with lock:
                        state['first_block_at'] = None
                    nodes['sensor_node'].start()
                    faults[-1] = ('kill', now)
                    kind = 'burst'
                else:
                    gaps.append([now, math.inf])
                    for msg in malformed_messages(types, args.burst):
                        bad_pub.publish(msg)
                        time.sleep(0.01)
                    gaps[-1][1] = time.monotonic() + WINDOW_S + 3.0
                    faults.append(('burst', now))
                    kind = 'kill'
                next_fault += period
            with lock:
                if gaps and math.isinf(gaps[-1][1]) and state['first_block_at'] is not None:
                    gaps[-1][1] = state['first_block_at'] + WINDOW_S + 3.0
            time.sleep(0.5)
        # Let the last window's diagnostics arrive.
        time.sleep(2.0)
    finally:
        codes = {name: node.stop() for name, node in nodes.items()}
        rclpy.try_shutdown()
        spin.join(timeout=5.0)
        executor.shutdown()
        listener.destroy_node()

    def in_gap(mono: float) -> bool:
        return any(a <= mono <= b for a, b in gaps)

    with lock:
        diag = [d for d in state['diag'] if start_measure <= d[1] <= end_measure + 2.0]
        runs = [r for r in state['runs'] if r]
        inputs = list(state['inputs'])
    outside = [d for d in diag if not in_gap(d[1])]
    lost_node = sum(
        int(float(v.get('missing_blocks', 0))) + int(float(v.get('lost_messages', 0)))
        for _, _, v, _ in outside
    )
    inside_lost = sum(
        int(float(v.get('missing_blocks', 0))) + int(float(v.get('lost_messages', 0)))
        for _, mono, v, _ in diag
        if in_gap(mono)
    )
    lost_listener = sum((r[-1] - r[0] + 1) - len(set(r)) for r in runs)
    latencies = [
        wall - float(v['window_end_s']) for wall, mono, v, _ in outside if 'window_end_s' in v
    ]
    for name, at in faults:
        bad = next((m for m, vib, pred in inputs if m >= at and (vib or pred)), None)
        if bad is None or bad > at + args.down_s + 15.0:
            recoveries.append(f'{name} at +{at - start_measure:.0f} s: inputs stayed OK')
            continue
        ok = next((m for m, vib, pred in inputs if m > bad and not vib and not pred), None)
        recoveries.append(
            f'{name} at +{at - start_measure:.0f} s: an input left OK after {bad - at:.1f} s, '
            + (f'all OK again after {ok - at:.1f} s' if ok else 'NOT OK again before the end')
        )
    slopes = {name: node.slope() for name, node in nodes.items()}
    worst = max((s for s in slopes.values() if not math.isnan(s)), default=math.nan)
    print(
        f'soak: {args.minutes:g} min measured after {args.warmup:g} s warm-up; '
        f'{len(faults)} faults every {period:g} s; node logs in {logdir}'
    )
    print(f'node exit codes (SIGINT at the end): {codes}')
    for line in recoveries:
        print(f'fault {line}')
    print(
        f'diagnostics: {len(diag)} data-quality reports, {len(outside)} outside injected gaps; '
        f'the listener saw {state["malformed_seen"]} malformed blocks and {len(runs)} sensor runs'
    )
    print(
        f'lost blocks outside injected gaps: {lost_node} (comparison node data quality); '
        f'{inside_lost} inside them; listener sequence gaps within sensor runs: {lost_listener}'
    )
    for name, s in slopes.items():
        longest = max(nodes[name].runs, key=len, default=[])
        first = longest[0][1] if longest else math.nan
        last = longest[-1][1] if longest else math.nan
        print(f'rss {name}: slope {s:+.3f} MB/min ({first:.0f} -> {last:.0f} MB)')
    print(
        f'diagnostics latency after the window end: p50 {percentile(latencies, 0.5):.2f} s, '
        f'p99 {percentile(latencies, 0.99):.2f} s, max {max(latencies, default=math.nan):.2f} s '
        f'({len(latencies)} reports)'
    )
    print(
        f'lost_blocks {lost_node} rss_slope_mb_per_min {worst:.3f} '
        f'latency_p99_s {percentile(latencies, 0.99):.3f}'
    )
    return 0


if __name__ == '__main__':
    sys.exit(main())
