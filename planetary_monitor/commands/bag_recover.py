"""``planetary-monitor bag-recover``: rebuild a readable bag from a killed recording.

See :mod:`planetary_monitor.io.bag_recovery` and ``docs/record_replay.md``.
"""

from __future__ import annotations

import argparse
import sys

from planetary_monitor.commands.common import UserError
from planetary_monitor.io.bag_io import BagError
from planetary_monitor.io.bag_recovery import recover_bag

__all__ = ['add_parser', 'run']


def add_parser(sub) -> None:
    p = sub.add_parser(
        'bag-recover',
        help='rebuild a bag (index, summary, metadata.yaml) left by a killed recording',
        description='Rebuild a readable rosbag2 bag from what a killed or crashed recording '
        'left: every complete MCAP chunk or committed SQLite3 row is kept (a recording '
        'made with `record` loses at most its last --chunk-s seconds). The damaged '
        'storage file is kept as <name>.damaged unless --discard-damaged. A bag that is '
        'complete already is left unchanged.',
    )
    p.add_argument('bag', metavar='BAG', help='bag directory of the killed recording')
    p.add_argument(
        '--discard-damaged',
        action='store_true',
        help='delete the damaged storage file once the rebuilt bag has been verified',
    )
    p.add_argument('--quiet', '-q', action='store_true', help='print nothing on success')
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    try:
        report = recover_bag(args.bag, keep_damaged=not args.discard_damaged)
    except BagError as exc:
        raise UserError(str(exc)) from None
    if not args.quiet:
        print(report.summary(), file=sys.stderr)
    return 0
