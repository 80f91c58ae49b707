"""``planetary-monitor analyze-fleet PATH... --out DIR``: re-analyse many bags on Dask.

Each bag is one task running the ``analyze-bag`` pipeline (see
:mod:`planetary_monitor.fleet`); outputs ``DIR/windows.parquet``, ``DIR/bags.parquet``,
``DIR/summary.json``, ``DIR/index.html`` and ``DIR/bags/<bag>/`` (figures, report). Exit
status: 0 when every bag was analysed, 1 when some failed (listed in ``failed``), 2 for a
bad option or when no bag was found. Dask is imported only when this command runs.
"""

from __future__ import annotations

import sys

from tqdm import tqdm

from planetary_monitor.commands.analyze_bag import pipeline_config
from planetary_monitor.commands.common import (
    UserError,
    add_joint_argument,
    add_overrides_argument,
    add_param_argument,
    positive_int,
    print_json,
)
from planetary_monitor.errors import PlanetaryMonitorError
from planetary_monitor.fleet.discovery import find_bags
from planetary_monitor.fleet.settings import DEFAULT_GEARSET, FleetSettings

__all__ = ['add_parser', 'run']


def add_parser(sub) -> None:
    p = sub.add_parser(
        'analyze-fleet',
        help='re-analyse many bags on Dask (Parquet tables and an HTML report)',
        description='Runs the analyze-bag pipeline over every bag under PATH..., one Dask '
        'task per bag, on a local cluster of worker processes or an existing scheduler, '
        'and writes windows.parquet, bags.parquet, summary.json and index.html in DIR. '
        'Exit status 0 when every bag was analysed, 1 when some failed, 2 for a bad option.',
    )
    p.add_argument('paths', nargs='+', metavar='PATH', help='bags, or folders searched for bags')
    where = p.add_mutually_exclusive_group()
    where.add_argument(
        '--workers',
        type=positive_int,
        metavar='N',
        help='a local cluster of N single-threaded worker processes (default: CPU count)',
    )
    where.add_argument(
        '--scheduler',
        metavar='ADDRESS',
        help='an existing Dask scheduler, e.g. tcp://10.0.0.5:8786 (its workers must import '
        'planetary_monitor and read the bag paths)',
    )
    p.add_argument('--out', required=True, metavar='DIR', help='output folder')
    p.add_argument('--json', action='store_true', help='print the summary as one JSON document')
    base = p.add_mutually_exclusive_group()
    base.add_argument('--baseline', metavar='FILE', help='a healthy baseline for every bag')
    base.add_argument(
        '--baselines',
        metavar='DIR',
        help='baselines per bag: DIR/<hardware_id>.json, else DIR/<gear set>.json '
        '(a bag with neither learns its baseline)',
    )
    add_param_argument(
        p, 'a pipeline parameter for every bag (repeatable), e.g. --param sideband_warn_db=5'
    )
    p.add_argument(
        '--gearset',
        metavar='GEARSET',
        help=f'gear set of bags that carry none (default {DEFAULT_GEARSET})',
    )
    add_overrides_argument(p)
    add_joint_argument(p)
    p.add_argument('--no-figures', action='store_true', help="skip each bag's figures and report")
    p.add_argument('--no-progress', action='store_true', help='no progress bar')
    p.set_defaults(func=run)


def run(args) -> int:
    try:
        bags = find_bags(args.paths)
    except PlanetaryMonitorError as exc:
        raise UserError(str(exc)) from None
    config = pipeline_config(args.params)
    params = tuple((key, getattr(config, key)) for key, _ in args.params)
    settings = FleetSettings(
        gearset=args.gearset,
        overrides=tuple(args.overrides),
        params=params,
        baseline=args.baseline,
        baselines=args.baselines,
        joint=args.joint,
        figures=not args.no_figures,
    )
    bar = None
    if not args.no_progress and sys.stderr.isatty():
        bar = tqdm(total=len(bags), unit='bag', desc='analyze-fleet', file=sys.stderr)

    def on_done(bag: str, error: str | None) -> None:
        if bar is not None:
            bar.update(1)
            if error:
                bar.write(f'failed: {error}', file=sys.stderr)

    # Dask is imported when a fleet run starts, not with the command line (cli imports
    # every command to build its parser).
    from planetary_monitor.fleet.distributed import run_fleet  # noqa: PLC0415

    try:
        run = run_fleet(
            bags,
            settings,
            args.out,
            workers=args.workers,
            scheduler=args.scheduler,
            on_done=on_done,
        )
    except PlanetaryMonitorError as exc:
        raise UserError(str(exc)) from None
    finally:
        if bar is not None:
            bar.close()
    doc = run.document
    if args.json:
        print_json(doc)
    else:
        for b in doc['bags']:
            print(f'{b["bag"]}: {b["gearbox"]}, worst level {b["worst_level"]}')
        for f in doc['failed']:
            print(f'{f["bag"]}: FAILED {f["error"]}')
        print(
            f'{len(doc["bags"])} bags analysed, {len(doc["failed"])} failed, on '
            f'{doc["workers"]} workers in {doc["elapsed_s"]:.1f} s; '
            f'report {run.outputs["report"]}',
            file=sys.stderr,
        )
    return 1 if doc['failed'] else 0
