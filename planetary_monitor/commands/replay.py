"""``planetary-monitor replay``: publish a rosbag2 bag into live topics, paced by bag time.

The ROS part is :class:`planetary_monitor.nodes.bag_player.BagPlayer`; this module parses
the options, shows a progress bar on stderr and stops cleanly on Ctrl-C/SIGTERM. A
missing, foreign or damaged bag is one error line and exit status 2. See
``docs/record_replay.md``.
"""

from __future__ import annotations

import argparse
import sys

from planetary_monitor.commands.common import UserError, non_negative_float, positive_float
from planetary_monitor.commands.record import StopSignals, add_ros_args, ros_context

__all__ = ['add_parser', 'run']


def add_parser(sub) -> None:
    p = sub.add_parser(
        'replay',
        help='publish a rosbag2 bag into live topics (like ros2 bag play)',
        description='Publish the messages of a rosbag2 bag on their topics, paced by bag '
        'time, with the QoS stored in the bag, so that live nodes run on recorded '
        'data. Message stamps are published as recorded; use --clock and '
        'use_sim_time:=true on the nodes to run them on the recorded time.',
    )
    p.add_argument('bag', metavar='BAG', help='bag directory (or a .mcap/.db3 file)')
    p.add_argument(
        '--rate',
        '-r',
        type=positive_float,
        default=1.0,
        metavar='X',
        help='time scale (default 1; 2 = twice as fast)',
    )
    p.add_argument(
        '--start',
        type=non_negative_float,
        default=0.0,
        metavar='S',
        help='skip the first S seconds of the bag',
    )
    p.add_argument('--loop', '-l', action='store_true', help='repeat until Ctrl-C')
    p.add_argument(
        '--topics',
        nargs='+',
        default=None,
        metavar='TOPIC',
        help='replay only these topics (a relative name matches it in any '
        'namespace; default: all)',
    )
    p.add_argument(
        '--clock',
        type=positive_float,
        nargs='?',
        const=40.0,
        default=None,
        metavar='HZ',
        help='also publish the bag time on /clock (default 40 Hz when given without a value)',
    )
    p.add_argument(
        '--wait',
        type=non_negative_float,
        default=2.0,
        metavar='S',
        help='wait up to S seconds for subscribers to be matched before the first '
        'message (starts as soon as every topic has one; default 2)',
    )
    p.add_argument('--node-name', default='bag_player', help='node name (default bag_player)')
    p.add_argument('--quiet', '-q', action='store_true', help='no progress bar or summary')
    add_ros_args(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from planetary_monitor.io.bag_io import BagError, open_bag

    def say(text: str) -> None:
        if not args.quiet:
            print(text, file=sys.stderr, flush=True)

    from planetary_monitor.nodes.bag_player import BagPlayer, plan_playback

    try:  # the bag and the request are checked before ROS starts
        reader = open_bag(args.bag)
    except BagError as exc:
        raise UserError(str(exc)) from None
    try:
        try:
            plan_playback(reader, args.topics, args.start)
        except (BagError, ValueError) as exc:
            raise UserError(str(exc)) from None
        with StopSignals() as stop, ros_context(args.ros_args) as context:
            try:
                player = BagPlayer(
                    reader,
                    topics=args.topics,
                    rate=args.rate,
                    start_offset_s=args.start,
                    loop=args.loop,
                    clock_hz=args.clock or 0.0,
                    node_name=args.node_name,
                    context=context,
                )
            except (BagError, ValueError) as exc:
                raise UserError(str(exc)) from None
            stop.set_on_stop(player.stop)
            try:
                return _play(player, args, stop, say)
            except BagError as exc:  # damage found while reading
                raise UserError(str(exc)) from None
            finally:
                with stop.shield():
                    player.destroy_node()
    finally:
        reader.close()


def _play(player, args: argparse.Namespace, stop: StopSignals, say) -> int:
    for name, reason in player.skipped_topics.items():
        say(f'warning: not replaying {name}: {reason}')
    for name, warning in player.qos_warnings.items():
        say(f'warning: {name}: {warning}')
    say(
        f'replaying {player.path} ({", ".join(player.topics)}) at rate {args.rate:g}'
        + (f' from {args.start:g} s' if args.start else '')
        + (' in a loop' if args.loop else '')
        + (f', /clock at {args.clock:g} Hz' if args.clock else '')
        + '; Ctrl-C to stop'
    )
    if args.wait > 0 and not player.wait_for_subscribers(args.wait) and not stop.event.is_set():
        missing = [n for n, c in player.subscriber_counts().items() if c == 0]
        say(f'no subscriber after {args.wait:g} s on {", ".join(missing)}; replaying anyway')

    bar = None
    if not args.quiet and sys.stderr.isatty():  # in a log: one line per pass, then the summary
        try:
            from tqdm import tqdm

            bar = tqdm(
                total=player.total,
                unit='msg',
                file=sys.stderr,
                leave=True,
                dynamic_ncols=True,
                desc=player.path.name,
                mininterval=0.1,
            )
        except ImportError:  # pragma: no cover - tqdm is a dependency
            bar = None

    def on_pass(index: int) -> None:
        if bar is not None and index:
            bar.reset(total=player.total)
            bar.set_description(f'{player.path.name} pass {index + 1}')
        elif bar is None and index:
            say(f'{player.path.name}: pass {index + 1}')

    def on_message(msg, published: bool) -> None:
        if bar is not None:
            bar.update(1)

    try:
        published = player.play(on_message=on_message, on_pass=on_pass)
    finally:
        if bar is not None:
            bar.close()
    why = f' (stopped by {stop.received})' if stop.received else ''
    say(
        f'{player.path}: published {published} messages'
        + (f' in {player.passes} passes' if args.loop else '')
        + why
    )
    return 0
