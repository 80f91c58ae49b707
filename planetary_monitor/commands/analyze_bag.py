"""``planetary-monitor analyze-bag BAG [GEARSET] [--out DIR] [--json]``: offline analysis
through the pipeline the live comparison node runs.

A bag written by the suite carries its gearbox description (the gear-set file, the analysed
channel and the non-default monitoring parameters; :mod:`planetary_monitor.io.description`):
without GEARSET the analysis uses it (and the healthy baseline stored with it, if any, unless
``--baseline`` is given); a GEARSET that differs from it is used, with a one-line warning.
``--param`` values override the bag's. A bag without a description is analysed with
``dong2021`` and the default parameters, as before.
"""

from __future__ import annotations

import dataclasses
import sys

from planetary_monitor.commands.common import (
    UserError,
    add_joint_argument,
    add_overrides_argument,
    add_param_argument,
    print_json,
)
from planetary_monitor.errors import DescriptionError
from planetary_monitor.gearbox.gearset import GearSetError, load_gearset
from planetary_monitor.io.bag_io import BagError, open_bag
from planetary_monitor.io.description import GearboxDescription
from planetary_monitor.monitoring.offline import (
    EXIT_CODES,
    analyze_bag,
    exit_code_for,
    write_outputs,
)
from planetary_monitor.monitoring.pipeline import Baseline, BaselineError, PipelineConfig

DEFAULT_GEARSET = 'dong2021'


def add_parser(sub) -> None:
    p = sub.add_parser(
        'analyze-bag',
        help='analyse a recorded bag offline',
        description='Runs the monitoring pipeline of spectral_comparison_node over a bag and '
        'writes the diagnostics timeline (JSON, CSV), figures and a report. '
        'Exit status by worst level: '
        + ', '.join(f'{lv.name} {code}' for lv, code in EXIT_CODES.items())
        + '; 2 for a bad bag or option.',
    )
    p.add_argument(
        'bag', metavar='BAG', help='rosbag2 directory (mcap or sqlite3) or a single .mcap/.db3'
    )
    p.add_argument(
        'gearset',
        nargs='?',
        default=None,
        metavar='GEARSET',
        help='gear-set file or bundled name (default: the one stored in the bag, else '
        f'{DEFAULT_GEARSET})',
    )
    add_overrides_argument(p)
    add_param_argument(
        p, 'a pipeline parameter, as the node takes it (repeatable), e.g. --param window_revs=16'
    )
    p.add_argument(
        '--out', metavar='DIR', help='write diagnostics.json/.csv, PNG figures and report.md here'
    )
    p.add_argument(
        '--baseline', metavar='FILE', help='apply a saved healthy baseline instead of learning one'
    )
    p.add_argument(
        '--save-baseline', metavar='FILE', help='save the baseline learned from this bag'
    )
    add_joint_argument(p)
    p.add_argument('--json', action='store_true', help='print one JSON document (checks, windows)')
    p.add_argument('--no-progress', action='store_true', help='no progress bar')
    p.set_defaults(func=run)


def pipeline_config(params, stored=None) -> PipelineConfig:
    fields = {f.name: f for f in dataclasses.fields(PipelineConfig)}
    values = {k: v for k, v in (stored or {}).items() if k in fields}
    for key, text in params:
        kind = type(fields[key].default)
        try:
            if kind is bool:  # bool('false') is True: the words, as ROS parameters spell them
                values[key] = {'true': True, 'false': False}[text.strip().lower()]
            elif kind is int:  # '1e3' is 1000, '8.5' is no integer (not 8)
                number = float(text)
                if not number.is_integer():
                    raise ValueError(text)
                values[key] = int(number)
            else:
                values[key] = text if kind is str else kind(text)
        except (KeyError, ValueError):
            expected = {bool: 'true or false', int: 'an integer'}.get(kind, f'a {kind.__name__}')
            raise UserError(f'--param {key}: expected {expected}, got {text!r}') from None
    try:
        return PipelineConfig(**values)
    except ValueError as exc:
        raise UserError(f'--param: {exc}') from None


def _stored_description(bag) -> GearboxDescription | None:
    try:
        with open_bag(bag) as reader:
            return reader.description()
    except (BagError, DescriptionError) as exc:
        raise UserError(str(exc)) from None


def _gearset_and_config(args):
    """The gear set, pipeline configuration and stored baseline (or None): the command
    line's, else the bag's."""
    pipeline_config(args.params)  # a bad --param is reported before the bag is opened
    stored = _stored_description(args.bag)
    stored_baseline = None
    try:
        if args.gearset is None and stored is not None:
            gs = stored.gearset()
            if args.overrides:
                gs = gs.with_overrides(args.overrides)
        else:
            gs = load_gearset(args.gearset or DEFAULT_GEARSET, args.overrides)
    except (GearSetError, DescriptionError) as exc:
        raise UserError(str(exc)) from None
    pipeline = {}
    if stored is not None:
        pipeline = dict(stored.pipeline)
        if stored.channel:
            pipeline.setdefault('channel', stored.channel)
        if args.gearset is not None:
            given = GearboxDescription.for_loaded(gs)
            if given.fingerprint != stored.fingerprint:
                print(
                    f'analyze-bag: warning: the bag was recorded with gear set {stored.label()}; '
                    f'analysing with {given.label()} as given',
                    file=sys.stderr,
                )
        if stored.baseline is not None and args.gearset is None:
            try:
                stored_baseline = Baseline.from_dict(
                    stored.baseline, f'{args.bag}: the stored baseline'
                )
            except BaselineError as exc:
                raise UserError(str(exc)) from None
    return gs, pipeline_config(args.params, pipeline), stored_baseline


def run(args) -> int:
    gs, config, baseline = _gearset_and_config(args)
    if args.baseline:
        try:
            baseline = Baseline.load(args.baseline)
        except BaselineError as exc:
            raise UserError(str(exc)) from None
    progress = None
    if not args.no_progress and sys.stderr.isatty():
        from tqdm import tqdm

        def progress(it):
            return tqdm(it, total=len(it), unit='msg', desc='analyze-bag', file=sys.stderr)

    try:
        result = analyze_bag(args.bag, gs, config, baseline, joint=args.joint, progress=progress)
    except (BagError, BaselineError) as exc:
        raise UserError(str(exc)) from None
    if args.save_baseline:
        try:
            result.baseline.save(args.save_baseline)
        except BaselineError as exc:
            raise UserError(str(exc)) from None
    if args.out:
        paths = write_outputs(result, args.out)
        if not args.json:
            print(f'wrote {", ".join(str(p) for p in paths.values())}', file=sys.stderr)
    doc = result.to_json()
    if args.json:
        print_json(doc)
    else:
        print(f'{doc["bag"]}: {doc["windows"]} windows, worst level {doc["worst_level"]}')
        for c in doc['checks']:
            note = '' if c['evaluated'] else '  (input not in the bag)'
            print(f'  {c["name"]:<42s} {c["worst_level"]}{note}')
    return exit_code_for(result.worst_level())
