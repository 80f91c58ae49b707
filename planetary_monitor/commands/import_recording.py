"""``planetary-monitor import FILE --format … --sample-rate HZ … [--gearset NAME] --out BAG``.

With ``--gearset`` (and ``--set``, ``--param``), the bag carries its gearbox description, so
``analyze-bag BAG`` analyses it with that gear set and those parameters, nothing else given.
"""

from __future__ import annotations

import sys

from planetary_monitor.commands.analyze_bag import pipeline_config
from planetary_monitor.commands.common import (
    UserError,
    add_overrides_argument,
    add_param_argument,
    non_negative_float,
    positive_float,
)
from planetary_monitor.errors import GearSetError
from planetary_monitor.gearbox.gearset import load_gearset
from planetary_monitor.io.bag_io import BagError
from planetary_monitor.io.description import GearboxDescription, non_default_fields
from planetary_monitor.io.recording_import import FORMATS, RecordingImportError, import_recording
from planetary_monitor.monitoring.pipeline import Baseline, BaselineError


def add_parser(sub) -> None:
    p = sub.add_parser(
        'import',
        help='turn a lab recording into a bag in the wire format',
        description='Reads a CSV, NPY/NPZ, WAV or MAT recording (also gzip-compressed) and '
        'writes its samples as gearbox/vibration blocks, with the input speed on '
        'gearbox/input_speed where known, to a rosbag2 bag. When the sample rate '
        'is unknown, give a nominal --sample-rate and the input-shaft frequency '
        'as --reference-cycles-per-sample: the analysis in orders is then exact.',
    )
    p.add_argument('file', metavar='FILE')
    p.add_argument('--format', choices=FORMATS, help='file format (default: from the extension)')
    p.add_argument(
        '--sample-rate',
        type=non_negative_float,
        default=0.0,
        metavar='HZ',
        help='sample rate [Hz] (0 or omitted: from the file, where it carries one)',
    )
    speed = p.add_mutually_exclusive_group()
    speed.add_argument(
        '--speed-rpm', type=positive_float, default=0.0, metavar='N', help='constant input speed'
    )
    speed.add_argument(
        '--speed-column', default='', metavar='C', help='column holding the input speed in rpm'
    )
    speed.add_argument(
        '--reference-cycles-per-sample',
        type=positive_float,
        default=0.0,
        metavar='X',
        help='input-shaft frequency / sample rate (speed = X * sample rate * 60 rpm)',
    )
    p.add_argument(
        '--channels', default='', help='channel names, comma-separated (default: from the file)'
    )
    p.add_argument(
        '--block-s', type=positive_float, default=0.1, help='block length [s] (default 0.1)'
    )
    p.add_argument('--scale', type=float, default=1.0, help='factor to m/s^2 (default 1)')
    p.add_argument('--variable', default='', help='array name in a MAT/NPZ file')
    p.add_argument(
        '--gearset',
        metavar='NAME',
        help='the gearbox recorded (gear-set file or bundled name), stored in the bag',
    )
    add_overrides_argument(p, 'override a gear-set value (repeatable; stored with the gear set)')
    add_param_argument(
        p,
        'a monitoring parameter to store with the gear set (repeatable), '
        'e.g. --param window_revs=16 --param channel=a1',
    )
    p.add_argument(
        '--baseline',
        metavar='FILE',
        help='a healthy baseline of this gearbox (analyze-bag --save-baseline) to store with '
        'the gear set: analyze-bag then compares with it',
    )
    p.add_argument('--storage', choices=('mcap', 'sqlite3'), default='mcap')
    p.add_argument('--overwrite', action='store_true', help='replace an existing bag')
    p.add_argument('--out', required=True, metavar='BAG', help='output bag directory')
    p.set_defaults(func=run)


def _description(args) -> GearboxDescription | None:
    if args.gearset is None:
        if args.overrides or args.params or args.baseline:
            raise UserError(
                '--set, --param and --baseline describe the gear set: give --gearset too'
            )
        return None
    baseline = None
    if args.baseline:
        try:
            baseline = Baseline.load(args.baseline).to_dict()
        except BaselineError as exc:
            raise UserError(str(exc)) from None
    try:
        gs = load_gearset(args.gearset, args.overrides)
    except GearSetError as exc:
        raise UserError(str(exc)) from None
    config = pipeline_config(args.params)
    changed = non_default_fields(config)
    channel = changed.pop('channel', '')
    changed.pop('hardware_id', None)
    return GearboxDescription.for_loaded(gs, channel=channel, pipeline=changed, baseline=baseline)


def run(args) -> int:
    description = _description(args)
    try:
        summary = import_recording(
            args.file,
            args.out,
            fmt=args.format,
            sample_rate_hz=args.sample_rate,
            speed_rpm=args.speed_rpm,
            speed_column=args.speed_column,
            reference_cycles_per_sample=args.reference_cycles_per_sample,
            channels=args.channels,
            block_s=args.block_s,
            scale=args.scale,
            storage=args.storage,
            overwrite=args.overwrite,
            variable=args.variable,
            description=description,
        )
    except (RecordingImportError, BagError) as exc:
        raise UserError(str(exc)) from None
    speed = (
        f'{summary.speed_rpm:.1f} rpm'
        if summary.speed_rpm == summary.speed_rpm
        else 'speed unknown'
    )
    print(
        f'{summary.bag}: {summary.blocks} blocks, {len(summary.channels)} channels '
        f'({", ".join(summary.channels)}), {summary.samples} samples at '
        f'{summary.sample_rate_hz:g} Hz '
        f'({summary.duration_s:.2f} s), {speed}',
        file=sys.stderr,
    )
    return 0
