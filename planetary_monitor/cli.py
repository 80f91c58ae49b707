"""The ``planetary-monitor`` command line (also ``python -m planetary_monitor``).

Each subcommand lives in a module of :mod:`planetary_monitor.commands` with
``add_parser(subparsers)`` and ``run(args) -> int``. User mistakes (bad gear set, bad
option value, missing file, bad bag) raise a
:class:`~planetary_monitor.errors.PlanetaryMonitorError` and end here as one line on stderr
and exit status 2, without a traceback; ``--debug`` shows the traceback.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from planetary_monitor import __version__
from planetary_monitor.commands import COMMANDS
from planetary_monitor.errors import PlanetaryMonitorError

__all__ = ['main', 'build_parser']


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog='planetary-monitor',
        description=(
            'Planetary gearbox condition monitoring: gear model, analyses and ROS 2 tools.'
        ),
    )
    parser.add_argument('--version', action='version', version=f'%(prog)s {__version__}')
    parser.add_argument('--debug', action='store_true', help='show tracebacks of errors')
    sub = parser.add_subparsers(dest='command', metavar='COMMAND', required=True)
    for name in COMMANDS:
        module = importlib.import_module(f'.commands.{name}', __package__)
        module.add_parser(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except PlanetaryMonitorError as exc:
        if args.debug:
            raise
        print(f'planetary-monitor {args.command}: error: {exc}', file=sys.stderr)
        return 2
    except BrokenPipeError:
        # stdout closed early (e.g. piped into `head`): not an error of ours.
        sys.stderr.close()
        return 0
    except KeyboardInterrupt:
        print(f'planetary-monitor {args.command}: interrupted', file=sys.stderr)
        return 130


if __name__ == '__main__':  # pragma: no cover
    sys.exit(main())
