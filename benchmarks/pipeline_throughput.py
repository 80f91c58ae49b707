#!/usr/bin/env python3
"""Throughput of the monitoring pipeline (ROS-free): seconds of vibration analysed per second
of CPU, and the cost of one window, on synthetic gear vibration at 25.6 kS/s x 3 channels.

    source scripts/env.sh && python benchmarks/pipeline_throughput.py [--seconds 60]

Feeds --seconds of 0.1 s blocks (a steady 1500 rpm run, then a 1000 -> 3000 rpm ramp, which
is order-tracked) through one MonitoringPipeline with the default parameters and prints, per
phase, the windows analysed, the CPU time per window and the real-time factor (data seconds per
CPU second). Last line: ``steady_realtime_factor <a> ramp_realtime_factor <b> ms_per_window <c>``.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from planetary_monitor.blocks import SampleBlock  # noqa: E402
from planetary_monitor.gearbox.gearset import load_gearset  # noqa: E402
from planetary_monitor.gearbox.kinematics import kinematics  # noqa: E402
from planetary_monitor.monitoring.pipeline import MonitoringPipeline, PipelineConfig  # noqa: E402
from planetary_monitor.units import rpm_to_rad_s  # noqa: E402

FS = 25600.0
N = 2560


def run(seconds: float, rpm_of) -> tuple[int, float]:
    gs = load_gearset('dong2021')
    pipe = MonitoringPipeline(gs, PipelineConfig())
    rng = np.random.default_rng(0)
    mesh_per_rpm = kinematics(gs, 1.0).mesh_hz
    phase, windows, cpu = 0.0, 0, 0.0
    for seq in range(int(seconds * FS / N)):
        t0 = seq * N / FS
        t = t0 + np.arange(N) / FS
        rpm = rpm_of(t, seconds)
        inst = 2 * np.pi * mesh_per_rpm * rpm
        ph = phase + np.cumsum(inst) / FS
        phase = ph[-1]
        x = np.sin(ph) + 0.3 * np.sin(2 * ph) + 0.05 * rng.standard_normal(N)
        samples = np.vstack([x, 0.8 * x, 0.6 * x])
        block = SampleBlock(t0, FS, seq, float(rpm_to_rad_s(rpm[0])), ('x', 'y', 'z'), samples)
        start = time.process_time()
        pipe.add_speed(t0, float(rpm_to_rad_s(rpm[0])))
        windows += len(pipe.add_vibration(block))
        pipe.statuses(t0)
        cpu += time.process_time() - start
    return windows, cpu


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--seconds', type=float, default=60.0)
    a = parser.parse_args()
    phases = {
        'steady': lambda t, T: np.full(t.shape, 1500.0),
        'ramp': lambda t, T: 1000.0 + 2000.0 * t / T,
    }
    factors, per_window = {}, []
    for name, rpm_of in phases.items():
        windows, cpu = run(a.seconds, rpm_of)
        factors[name] = a.seconds / cpu
        per_window.append(1e3 * cpu / max(windows, 1))
        print(
            f'{name}: {a.seconds:g} s of data, {windows} windows, {cpu:.2f} s CPU, '
            f'{per_window[-1]:.1f} ms per window, real-time factor {factors[name]:.1f}'
        )
    print(
        f'steady_realtime_factor {factors["steady"]:.1f} ramp_realtime_factor '
        f'{factors["ramp"]:.1f} ms_per_window {float(np.mean(per_window)):.1f}'
    )
    return 0


if __name__ == '__main__':
    sys.exit(main())
