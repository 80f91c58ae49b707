#!/usr/bin/env python3
"""Benchmark: sensor_node -> spectral_comparison_node across processes over DDS (loopback).

    source scripts/env.sh && python benchmarks/sensor_to_comparison.py [--duration 60]
        [--sample-rate 25600] [--channels accel_x,accel_y,accel_z] [--source virtual_rig|daq]

Runs the two nodes as separate processes (the sensor at 25.6 kS/s x 3 channels in 0.1 s
blocks by default, on the virtual rig), and in this process a subscriber with the suite's
QoS on gearbox/vibration and /diagnostics. Prints:

- blocks published (highest sequence + 1) and lost as seen by this subscriber (sequence
  gaps), and the comparison node's own data-quality verdicts ('blocks lost' counts);
- the comparison node's CPU share of one core (utime + stime from /proc over the run);
- diagnostics latency: receive time of each /diagnostics message minus the end stamp of the
  analysis window it reports (``window_end_s`` of the data-quality status), which includes
  the pipeline's input delay (0.5 s) and the 1 Hz publication period: median, p95, max.

The last line is machine-readable:
``lost_blocks <n> comparison_cpu_percent <p> latency_median_s <m> latency_p95_s <q>``.
"""

from __future__ import annotations

import argparse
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


def cpu_seconds(pid: int) -> float:
    fields = Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--duration', type=float, default=60.0)
    ap.add_argument('--sample-rate', type=float, default=25600.0)
    ap.add_argument('--channels', default='accel_x,accel_y,accel_z')
    ap.add_argument('--source', default='virtual_rig', choices=('virtual_rig', 'daq'))
    ap.add_argument(
        '--warmup',
        type=float,
        default=8.0,
        help='seconds discarded at start (compilation, discovery)',
    )
    args = ap.parse_args()
    domain = str(os.getpid() % 150 + 60)
    env = dict(os.environ, ROS_DOMAIN_ID=domain)
    channels = '[' + ','.join(args.channels.split(',')) + ']'
    sensor_args = [
        '--ros-args',
        '-p',
        f'source:={args.source}',
        '-p',
        f'sample_rate_hz:={args.sample_rate}',
        '-p',
        f'channels:={channels}',
        '-p',
        'profile:=constant:1500',
        '-p',
        'daq_fake_rpm:=1500.0',
        '-p',
        'daq_speed_rpm:=1500.0',
    ]
    procs = {
        'sensor': subprocess.Popen(
            [sys.executable, '-m', 'planetary_monitor.nodes.sensor_node', *sensor_args],
            env=env,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        ),
        'comparison': subprocess.Popen(
            [sys.executable, '-m', 'planetary_monitor.nodes.spectral_comparison_node'],
            env=env,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        ),
    }
    os.environ['ROS_DOMAIN_ID'] = domain
    import rclpy
    from rclpy.executors import SingleThreadedExecutor

    from planetary_monitor.io.wire_format import (
        from_diagnostic_array,
        from_multiarray,
        rclpy_types,
    )
    from planetary_monitor.nodes.qos import BLOCK_QOS, DIAGNOSTICS_QOS

    types = rclpy_types()
    rclpy.init()
    node = rclpy.create_node('benchmark_listener')
    state = {'recording': False, 'seqs': [], 'lat': [], 'dq_lost': 0, 'dq_errors': 0, 'diag': 0}
    lock = threading.Lock()

    def on_block(msg):
        if state['recording']:
            block = from_multiarray(msg)
            with lock:
                state['seqs'].append(block.sequence)

    def on_diag(msg):
        now = time.time()
        _, statuses = from_diagnostic_array(msg)
        for s in statuses:
            if s.name == 'planetary_monitor: data quality' and state['recording']:
                v = s.values_dict()
                if 'window_end_s' in v:
                    with lock:
                        state['lat'].append(now - float(v['window_end_s']))
                        state['diag'] += 1
                        state['dq_lost'] += int(float(v.get('missing_blocks', 0)))
                        state['dq_errors'] += int(s.level == 2)

    node.create_subscription(types.Float64MultiArray, 'gearbox/vibration', on_block, BLOCK_QOS)
    node.create_subscription(types.DiagnosticArray, '/diagnostics', on_diag, DIAGNOSTICS_QOS)
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    spin = threading.Thread(target=executor.spin, daemon=True)
    spin.start()
    try:
        time.sleep(args.warmup)
        for name, p in procs.items():
            if p.poll() is not None:
                print(f'{name} exited early with status {p.returncode}', file=sys.stderr)
                return 1
        cpu0, t0 = cpu_seconds(procs['comparison'].pid), time.monotonic()
        state['recording'] = True
        time.sleep(args.duration)
        state['recording'] = False
        cpu1, t1 = cpu_seconds(procs['comparison'].pid), time.monotonic()
    finally:
        for p in procs.values():
            if p.poll() is None:
                p.send_signal(signal.SIGINT)
        for p in procs.values():
            try:
                p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                p.kill()
        rclpy.try_shutdown()  # wakes the spinning thread, which then returns
        spin.join(timeout=5.0)
        executor.shutdown()
        node.destroy_node()
    seqs = sorted(set(state['seqs']))
    expected = seqs[-1] - seqs[0] + 1 if seqs else 0
    lost = expected - len(seqs)
    cpu = 100.0 * (cpu1 - cpu0) / (t1 - t0)
    lat = sorted(state['lat'])
    med = statistics.median(lat) if lat else float('nan')
    p95 = lat[int(0.95 * (len(lat) - 1))] if lat else float('nan')
    n_ch = len(args.channels.split(','))
    print(
        f'source {args.source}, {args.sample_rate:g} S/s x {n_ch} channels, {args.duration:g} s '
        'measured '
        f'after {args.warmup:g} s warm-up'
    )
    print(
        f'blocks received by the listener: {len(seqs)} of {expected} (sequence '
        f'{seqs[0] if seqs else "-"}..'
        f'{seqs[-1] if seqs else "-"}): lost {lost}'
    )
    print(
        f'comparison node data quality: {state["dq_errors"]} ERROR windows, {state["dq_lost"]} '
        'blocks '
        f'reported lost, {state["diag"]} diagnostics received'
    )
    print(f'comparison node CPU: {cpu:.1f} % of one core')
    print(
        f'diagnostics latency after the window end: median {med:.2f} s, p95 {p95:.2f} s, '
        f'max {lat[-1] if lat else float("nan"):.2f} s'
    )
    print(
        f'lost_blocks {lost + state["dq_lost"]} comparison_cpu_percent {cpu:.1f} latency_median_s '
        f'{med:.3f} '
        f'latency_p95_s {p95:.3f}'
    )
    return 0


if __name__ == '__main__':
    sys.exit(main())
