"""``planetary-monitor record``: record the suite's live topics to a rosbag2 bag.

The ROS part is :class:`planetary_monitor.nodes.bag_recorder.BagRecorder`; this module
parses the options, spins the node until Ctrl-C (SIGINT), SIGTERM or ``--duration``, and
always finalises the bag. rclpy is imported only when the command runs. See
``docs/record_replay.md``.
"""

from __future__ import annotations

import argparse
import contextlib
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

from planetary_monitor.commands.common import UserError, positive_float

__all__ = ['add_parser', 'run', 'StopSignals', 'ros_context', 'add_ros_args']

STATUS_INTERVAL_TTY_S = 1.0
STATUS_INTERVAL_S = 5.0


class StopSignals:
    """SIGINT/SIGTERM handlers for a clean stop (a context manager, main thread only).

    The first signal sets :attr:`event` and calls ``on_stop``; a second one raises
    ``KeyboardInterrupt`` (the ``finally`` blocks still run), unless :meth:`shield` is
    active, e.g. while a bag is being finalised. The previous handlers are restored on exit.
    """

    SIGNALS = (signal.SIGINT, signal.SIGTERM)

    def __init__(self, on_stop: Callable[[], None] | None = None) -> None:
        self.event = threading.Event()
        self.received: str | None = None
        self._on_stop = on_stop
        self._shielded = False
        self._previous: dict[int, Any] = {}

    def _handler(self, signum: int, frame: Any) -> None:
        if self.event.is_set() and not self._shielded:
            raise KeyboardInterrupt
        self.received = self.received or signal.Signals(signum).name
        self.event.set()
        if self._on_stop is not None:
            self._on_stop()

    def set_on_stop(self, on_stop: Callable[[], None] | None) -> None:
        self._on_stop = on_stop
        if on_stop is not None and self.event.is_set():
            on_stop()

    @contextlib.contextmanager
    def shield(self) -> Iterator[None]:
        """Further signals are ignored inside this block."""
        self._shielded = True
        try:
            yield
        finally:
            self._shielded = False

    def __enter__(self) -> StopSignals:
        for sig in self.SIGNALS:
            self._previous[sig] = signal.signal(sig, self._handler)
        return self

    def __exit__(self, *exc_info: Any) -> bool:
        for sig, previous in self._previous.items():
            signal.signal(sig, previous)
        return False


@contextlib.contextmanager
def ros_context(ros_args: list[str] | None) -> Iterator[Any]:
    """An initialised rclpy context of its own (no rclpy signal handlers); shut down on exit.

    ``ros_args`` are the words after ``--ros-args`` (remappings, ``-p use_sim_time:=true``,
    ``-r __ns:=/rig1`` ...).
    """
    import rclpy
    from rclpy.signals import SignalHandlerOptions

    args = ['planetary-monitor'] + (['--ros-args', *ros_args] if ros_args else [])
    context = rclpy.Context()
    try:
        rclpy.init(args=args, context=context, signal_handler_options=SignalHandlerOptions.NO)
    except Exception as exc:  # noqa: BLE001 - e.g. malformed --ros-args
        text = ' '.join(str(exc).split())
        if type(exc).__name__ == 'UnknownROSArgsError':
            text = f'unknown ROS arguments after --ros-args: {text}'
        raise UserError(f'cannot initialise ROS: {text}') from None
    try:
        yield context
    finally:
        rclpy.try_shutdown(context=context)


def add_ros_args(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        '--ros-args',
        dest='ros_args',
        nargs=argparse.REMAINDER,
        default=None,
        metavar='ARG',
        help='ROS arguments for the node, to the end of the line '
        '(e.g. --ros-args -r __ns:=/rig1 -p use_sim_time:=true)',
    )


def add_parser(sub) -> None:
    p = sub.add_parser(
        'record',
        help='record live topics to a rosbag2 bag',
        description="Record the node suite's topics (default: gearbox/vibration, "
        'gearbox/predicted_mesh, gearbox/input_speed, /diagnostics) to a rosbag2 '
        'bag, as raw CDR with the receive time as bag time (like ros2 bag record). '
        'Stops on Ctrl-C, SIGTERM or after --duration; the bag is always '
        'finalised.',
    )
    p.add_argument(
        '--out',
        '-o',
        required=True,
        metavar='DIR',
        help='bag directory to create (must not exist)',
    )
    p.add_argument(
        '--storage',
        '-s',
        choices=('mcap', 'sqlite3'),
        default='mcap',
        help='storage format (default mcap, as Jazzy)',
    )
    p.add_argument(
        '--duration',
        '-d',
        type=positive_float,
        default=None,
        metavar='S',
        help='stop after S seconds (default: until Ctrl-C or SIGTERM)',
    )
    p.add_argument(
        '--topics',
        nargs='+',
        default=None,
        metavar='TOPIC',
        help='topics to record instead of the default: a suite topic name, or '
        'NAME:TYPE[:QOS] for others (e.g. /chatter:std_msgs/msg/String, '
        '/scan:sensor_msgs/msg/LaserScan:best_effort)',
    )
    p.add_argument(
        '--overwrite',
        action='store_true',
        help='replace an existing bag at DIR (only if it holds nothing but bag files)',
    )
    p.add_argument(
        '--chunk-s',
        type=positive_float,
        default=1.0,
        metavar='S',
        help='flush period: an MCAP chunk is closed (sqlite3: a commit) every S seconds, so '
        'a killed recording loses at most the last S seconds; `planetary-monitor '
        'bag-recover` rebuilds the rest (default 1)',
    )
    p.add_argument(
        '--optional',
        nargs='+',
        default=[],
        metavar='TOPIC',
        help='recorded topics that may stay empty; any other topic without messages at '
        'the end is an error (exit status 1)',
    )
    p.add_argument('--node-name', default='bag_recorder', help='node name (default bag_recorder)')
    p.add_argument('--quiet', '-q', action='store_true', help='no progress or summary on stderr')
    add_ros_args(p)
    p.set_defaults(func=run)


def _fmt_counts(counts: dict[str, int]) -> str:
    return ', '.join(f'{name} {n}' for name, n in counts.items())


def run(args: argparse.Namespace) -> int:
    out = Path(args.out)
    if (out.exists() or out.is_symlink()) and not args.overwrite:
        raise UserError(
            f'{out}: output path exists already; choose another path or pass --overwrite'
        )
    from planetary_monitor.io.bag_io import BagError
    from planetary_monitor.nodes.bag_recorder import import_message_type, parse_topic_spec

    try:  # topics and types are checked before ROS starts
        specs = None if args.topics is None else [parse_topic_spec(t) for t in args.topics]
        for spec in specs or ():
            import_message_type(spec.msgtype)
    except ValueError as exc:
        raise UserError(str(exc)) from None
    from planetary_monitor.nodes.bag_recorder import DEFAULT_TOPICS

    names = [spec.name for spec in specs] if specs is not None else list(DEFAULT_TOPICS)
    if unknown := [
        t for t in args.optional if t.lstrip('/') not in {n.lstrip('/') for n in names}
    ]:
        raise UserError(
            f'--optional {", ".join(unknown)}: not recorded (recording {", ".join(names)})'
        )

    def say(text: str, end: str = '\n') -> None:
        if not args.quiet:
            print(text, file=sys.stderr, end=end, flush=True)

    tty = not args.quiet and sys.stderr.isatty()
    with StopSignals() as stop, ros_context(args.ros_args) as context:
        from rclpy.executors import SingleThreadedExecutor

        from planetary_monitor.nodes.bag_recorder import BagRecorder

        try:
            recorder = BagRecorder(
                out,
                topics=specs,
                storage=args.storage,
                overwrite=args.overwrite,
                node_name=args.node_name,
                chunk_s=args.chunk_s,
                context=context,
            )
        except (BagError, ValueError) as exc:
            raise UserError(str(exc)) from None
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(recorder)
        counts: dict[str, int] = {}
        start = time.monotonic()
        optional = {recorder.resolve_topic_name(t) for t in args.optional}
        try:
            say(
                f'recording {", ".join(recorder.topics)} to {recorder.path} ({recorder.storage})'
                + (f' for {args.duration:g} s' if args.duration else '')
                + '; Ctrl-C to stop'
            )
            next_status = start + (STATUS_INTERVAL_TTY_S if tty else STATUS_INTERVAL_S)
            while not stop.event.is_set():
                now = time.monotonic()
                if args.duration is not None and now - start >= args.duration:
                    break
                if now >= next_status:
                    line = (
                        f'{now - start:7.1f} s  {recorder.message_count} msgs  '
                        f'({_fmt_counts(recorder.counts())})'
                    )
                    say('\r' + line if tty else line, end='' if tty else '\n')
                    next_status = now + (STATUS_INTERVAL_TTY_S if tty else STATUS_INTERVAL_S)
                timeout = 0.1
                if args.duration is not None:
                    timeout = max(0.0, min(timeout, start + args.duration - now))
                executor.spin_once(timeout_sec=timeout)
        finally:
            with stop.shield():
                elapsed = time.monotonic() - start
                if tty:
                    say('')
                try:
                    counts = recorder.close()
                except BagError as exc:
                    raise UserError(str(exc)) from None
                finally:
                    executor.shutdown(timeout_sec=1.0)
                    recorder.destroy_node()
        why = f' (stopped by {stop.received})' if stop.received else ''
        say(
            f'{recorder.path}: {sum(counts.values())} messages in {elapsed:.1f} s{why}: '
            f'{_fmt_counts(counts)}'
        )
        silent = [name for name, n in counts.items() if n == 0 and name not in optional]
        if silent:
            # An error even with --quiet: a recording without a topic that was asked for
            # is not the recording the user wanted (issue 14, defect 4). The bag is kept.
            print(
                f'planetary-monitor record: error: {recorder.path}: no messages on '
                f'{", ".join(silent)} (no publisher, or a QoS mismatch such as a '
                f'best-effort publisher); pass --optional TOPIC for topics that may be empty',
                file=sys.stderr,
                flush=True,
            )
            return 1
    return 0
