"""``planetary-monitor demo [--out DIR] [--duration S]``: the main job on its embedded default.

Starts the ``monitor`` executable (simulator, sensor and spectral-comparison nodes in one
process) with the virtual rig over a speed profile with a sun-tooth fault switched on
part-way, records every topic to a bag while it runs, shows progress and each change of
the diagnostics, stops after ``--duration`` seconds of data, prints a summary and writes
the report PNG (measured and predicted spectra with the characteristic frequencies, the
diagnostic levels over time) next to the bag.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time
from datetime import datetime
from pathlib import Path

from planetary_monitor.commands.common import UserError, positive_float

#: 1500 -> 2000 -> 2500 rpm, then back to 1500 rpm, where the healthy baseline is known, with a
#: sun-tooth fault (30 % stiffness loss) switched on at 62 s.
DEFAULT_PROFILE = 'steps:1500@0,2000@20,2500@40,1500@60'
DEFAULT_FAULT = 'sun:0.3@62'
DEFAULT_DURATION_S = 80.0
STARTUP_TIMEOUT_S = 60.0
BLOCK_S = 0.1  # sensor_node's default block length (block_rate_hz 10)


def add_parser(sub) -> None:
    p = sub.add_parser(
        'demo',
        help='run the monitoring suite on the virtual rig (the main job)',
        description='Runs the monitor executable with the virtual rig over a speed profile '
        'with a tooth fault switched on part-way, records all topics to a bag, '
        'shows the diagnostics as they change and writes a PNG report.',
    )
    p.add_argument('--out', metavar='DIR', help='output folder (default out/demo-<date-time>)')
    p.add_argument(
        '--duration',
        type=positive_float,
        default=DEFAULT_DURATION_S,
        metavar='S',
        help=f'seconds of rig data to run (default {DEFAULT_DURATION_S:g}; at most 110)',
    )
    p.add_argument(
        '--profile', default=DEFAULT_PROFILE, help=f'speed profile (default {DEFAULT_PROFILE})'
    )
    p.add_argument(
        '--fault',
        default=DEFAULT_FAULT,
        help=f"fault schedule, '' for none (default {DEFAULT_FAULT})",
    )
    p.add_argument('--gearset', default='dong2021', help='gear set (default dong2021)')
    p.add_argument('--seed', type=int, default=0, help='random seed of the rig (default 0)')
    p.add_argument(
        '--domain-id',
        type=int,
        default=None,
        help="ROS_DOMAIN_ID for the run (default: the environment's, else 0)",
    )
    p.add_argument(
        '--quiet', action='store_true', help='no progress bar (the summary is still printed)'
    )
    p.set_defaults(func=run)


def _check(args) -> None:
    from planetary_monitor.gearbox.gearset import GearSetError, load_gearset
    from planetary_monitor.sources.rig_parts import ProfileError, SpeedProfile, parse_faults

    if args.duration > 110:
        raise UserError(
            '--duration: the demo is bounded to 110 s of data (use the nodes for longer runs)'
        )
    try:
        SpeedProfile.parse(args.profile)
        parse_faults(args.fault)
        load_gearset(args.gearset)
    except (ProfileError, GearSetError) as exc:
        raise UserError(str(exc)) from None


def run(args) -> int:
    _check(args)
    out = Path(args.out or Path('out') / f'demo-{datetime.now().strftime("%Y%m%d-%H%M%S")}')
    bag = out / 'bag'
    if bag.exists():
        raise UserError(f'{bag} exists already: choose another --out')
    out.mkdir(parents=True, exist_ok=True)
    env = dict(os.environ)
    if args.domain_id is not None:
        env['ROS_DOMAIN_ID'] = str(args.domain_id)
    ros = [
        '--ros-args',
        '-p',
        f'gearset:={args.gearset}',
        '-p',
        'source:=virtual_rig',
        '-p',
        f'profile:={args.profile}',
        '-p',
        f"fault:='{args.fault}'",
        '-p',
        f'seed:={args.seed}',
    ]
    log_path = out / 'monitor.log'
    with log_path.open('w') as log:
        monitor = subprocess.Popen(
            [sys.executable, '-m', 'planetary_monitor.nodes.monitor', *ros],
            stdout=log,
            stderr=subprocess.STDOUT,
            env=env,
        )
        try:
            recorded = _watch(args, bag, env, monitor, log_path)
        finally:
            _stop(monitor)
    return _finish(args, out, bag, recorded, monitor.returncode)


def _stop(proc: subprocess.Popen) -> None:
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(timeout=15)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


def _watch(args, bag: Path, env: dict, monitor: subprocess.Popen, log_path: Path) -> dict:
    """Record and display until ``duration`` seconds of vibration data have arrived."""
    if args.domain_id is not None:
        os.environ['ROS_DOMAIN_ID'] = env['ROS_DOMAIN_ID']
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.executors import SingleThreadedExecutor
    from tqdm import tqdm

    from planetary_monitor.commands.record import StopSignals, ros_context
    from planetary_monitor.io.wire_format import from_diagnostic_array
    from planetary_monitor.nodes.bag_recorder import BagRecorder
    from planetary_monitor.nodes.qos import DIAGNOSTICS_QOS

    changes: list[str] = []
    state: dict[str, str] = {}
    first_data = {}
    with ros_context(None) as context, StopSignals() as stop:
        recorder = BagRecorder(bag, context=context, node_name='demo_recorder')
        listener = recorder.create_subscription(
            DiagnosticArray, '/diagnostics', lambda m: _on_diag(m), DIAGNOSTICS_QOS
        )

        def _on_diag(msg):
            stamp, statuses = from_diagnostic_array(msg)
            t = time.monotonic() - first_data['t'] if 't' in first_data else 0.0
            for s in statuses:
                level = s.level.name
                if state.get(s.name) != level:
                    if s.name in state or level != 'OK':
                        changes.append(
                            f'{t:6.1f} s  {s.name[19:]:<18s} {state.get(s.name, "-"):>5s} -> '
                            f'{level:<5s} '
                            f'{s.message}'
                        )
                    state[s.name] = level

        executor = SingleThreadedExecutor(context=context)
        executor.add_node(recorder)
        spinner = threading.Thread(target=executor.spin, daemon=True)
        spinner.start()
        bar = None
        shown = 0
        started = time.monotonic()
        try:
            while not stop.event.is_set():
                if monitor.poll() is not None:
                    raise UserError(
                        f'the monitor exited with status {monitor.returncode}; see {log_path}'
                    )
                counts = recorder.counts()
                if 't' not in first_data:
                    if any(counts.get(t, 0) for t in counts if t.endswith('gearbox/vibration')):
                        first_data['t'] = time.monotonic()
                        bar = (  # a bar on a terminal; in a log only the change lines
                            None
                            if args.quiet or not sys.stderr.isatty()
                            else tqdm(
                                total=args.duration,
                                unit='s',
                                desc='demo',
                                bar_format='{l_bar}{bar}| {n:.0f}/{total:.0f} s {postfix}',
                            )
                        )
                    elif time.monotonic() - started > STARTUP_TIMEOUT_S:
                        raise UserError(
                            f'no vibration data after {STARTUP_TIMEOUT_S:.0f} s; see {log_path}'
                        )
                    time.sleep(0.2)
                    continue
                # progress in seconds of rig data recorded (the sensor publishes 0.1 s blocks)
                elapsed = (
                    sum(n for t, n in recorder.counts().items() if t.endswith('gearbox/vibration'))
                    * BLOCK_S
                )
                while shown < len(changes):
                    (bar.write if bar else print)(changes[shown])
                    shown += 1
                if bar is not None:
                    bar.n = min(elapsed, args.duration)
                    worst = _worst(state)
                    bar.set_postfix_str(f'diagnostics {worst}', refresh=False)
                    bar.refresh()
                if elapsed >= args.duration:
                    break
                time.sleep(0.5)
        finally:
            if bar is not None:
                bar.close()
            executor.shutdown()
            spinner.join(timeout=5)
            counts = recorder.close()
            recorder.destroy_node()
            del listener
    for line in changes[shown:]:
        print(line)
    return counts


def _worst(state: dict[str, str]) -> str:
    order = ['OK', 'WARN', 'STALE', 'ERROR']
    return max(state.values(), key=order.index) if state else '-'


def _finish(args, out: Path, bag: Path, counts: dict, monitor_status) -> int:
    from planetary_monitor.gearbox.gearset import load_gearset
    from planetary_monitor.monitoring.report import load_run, run_report, summarise_diagnostics

    data = load_run(bag)
    png = run_report(bag, load_gearset(args.gearset), out / 'report.png', data=data)
    summary = summarise_diagnostics(data.diagnostics)
    print()
    print(
        f'demo: {args.duration:g} s on the virtual rig, profile {args.profile}, fault '
        f'{args.fault or "none"}'
    )
    print(
        f'  recorded {sum(counts.values())} messages: '
        + ', '.join(f'{t} {n}' for t, n in sorted(counts.items()))
    )
    print(
        f'  {"check":<44s} {"worst":<6s} {"OK":>4s} {"WARN":>5s} {"ERROR":>6s} {"STALE":>6s}  '
        'first problem'
    )
    for name, e in sorted(summary.items()):
        c = e['counts']
        first = f'{e["first_problem_s"]:.0f} s' if e['first_problem_s'] is not None else '-'
        print(
            f'  {name:<44s} {e["worst"].name:<6s} {c["OK"]:>4d} {c["WARN"]:>5d} {c["ERROR"]:>6d} '
            f'{c["STALE"]:>6d}  {first}'
        )
    side = summary.get('planetary_monitor: sideband fault')
    if side:
        print(f'  last sideband-fault message: {side["last_message"]}')
    print(f'  bag:    {bag}')
    print(f'  report: {png}')
    return 0
