"""``planetary-monitor sweep GEARSET [--from A --to B --step S] [--direction up|down|both]
[--json] [--out DIR]``.

Speed sweep with continuation (Fig. 5 of the seed paper): X_max and X_min of the
sun-planet and ring-planet mesh deflections vs input speed, jumps and impact regions.
``--json`` prints one object (``points``, ``jumps``, ``impact_regions``, ``settings`` and
the model identity); ``--out DIR`` writes ``sweep.csv``, ``sweep.json`` and ``sweep.png``.

This module also holds the options and helpers the other analysis subcommands
(``simulate``, ``study``, ``bifurcation``) share.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

from planetary_monitor.commands.common import (
    UserError,
    add_gearset_arguments,
    gearset_from_args,
    json_text,
    non_negative_int,
    positive_float,
    positive_int,
    print_json,
)
from planetary_monitor.gearbox.gearset import DYNAMIC_KINDS

DEFAULT_FROM, DEFAULT_TO, DEFAULT_STEP = 500.0, 12000.0, 100.0


# --------------------------------------------------------------------------- shared helpers
def add_model_arguments(p, transient: int = 150, kept: int = 50) -> None:
    """GEARSET, --set, --convention, --planet, --transient-periods, --kept-periods, --json,
    --out, --progress."""
    add_gearset_arguments(p)
    p.add_argument(
        '--convention',
        choices=('physical', 'paper'),
        default=None,
        help="mesh-frequency convention: 'physical' w_m = 2 pi f_m, 'paper' w_m = f_m "
        "(default: the gear set's excitation.convention)",
    )
    add_planet_argument(p)
    p.add_argument(
        '--transient-periods',
        type=non_negative_int,
        default=transient,
        metavar='P',
        help=f'excitation periods discarded before the steady state (default {transient})',
    )
    p.add_argument(
        '--kept-periods',
        type=positive_int,
        default=kept,
        metavar='P',
        help=f'excitation periods analysed in the steady state (default {kept})',
    )
    add_output_arguments(p)


def add_planet_argument(p) -> None:
    """--planet I (1-based, default 1), the planet whose meshes are reported."""
    p.add_argument(
        '--planet',
        type=positive_int,
        default=1,
        metavar='I',
        help='planet whose meshes are reported, 1..N (default 1)',
    )


def add_output_arguments(p) -> None:
    """--json, --out DIR and --progress of the model commands."""
    p.add_argument('--json', action='store_true', help='print one JSON document on stdout')
    p.add_argument('--out', metavar='DIR', help='write CSV, JSON and PNG files to DIR')
    p.add_argument(
        '--progress',
        action='store_true',
        help='show a progress bar on stderr even when it is not a terminal',
    )


def add_speed_arguments(
    p, start=DEFAULT_FROM, stop=DEFAULT_TO, step=DEFAULT_STEP, direction='both'
) -> None:
    p.add_argument(
        '--from',
        dest='speed_from',
        type=positive_float,
        default=start,
        metavar='RPM',
        help=f'first speed (default {start:g} rpm)',
    )
    p.add_argument(
        '--to',
        dest='speed_to',
        type=positive_float,
        default=stop,
        metavar='RPM',
        help=f'last speed, included (default {stop:g} rpm)',
    )
    p.add_argument(
        '--step',
        dest='speed_step',
        type=positive_float,
        default=step,
        metavar='RPM',
        help=f'speed step (default {step:g} rpm)',
    )
    p.add_argument(
        '--direction',
        choices=('up', 'down', 'both'),
        default=direction,
        help=f'continuation direction (default {direction})',
    )


def speeds_from_args(args):
    from planetary_monitor.gearbox.analyses import AnalysisError, speed_grid

    try:
        return speed_grid(args.speed_from, args.speed_to, args.speed_step)
    except AnalysisError as exc:
        raise UserError(str(exc)) from None


def dynamic_gearset(args):
    """The gear set of GEARSET/--set, checked to have a dynamic model (kinds planetary,
    mesh_oscillators, oscillator) and the --planet it is asked about."""
    gs = gearset_from_args(args)
    if gs.kind not in DYNAMIC_KINDS:
        raise UserError(
            f'{gs.name} is a {gs.kind} stage: the dynamic model needs a gear set of kind '
            + ', '.join(DYNAMIC_KINDS)
        )
    n = gs.n_planets if gs.is_planetary else 1
    if not 1 <= args.planet <= n:
        raise UserError(f'--planet {args.planet}: the gear set has planets 1..{n}')
    return gs


def model_from_args(args, gs=None):
    from planetary_monitor.gearbox.model import build_model

    gs = gs if gs is not None else dynamic_gearset(args)
    return build_model(gs, convention=args.convention)


def progress_bar(args, total: int, desc: str):
    """tqdm on stderr: shown when stderr is a terminal or with --progress."""
    from tqdm import tqdm

    enabled = bool(getattr(args, 'progress', False)) or sys.stderr.isatty()
    return tqdm(
        total=total,
        desc=desc,
        unit='pt',
        file=sys.stderr,
        disable=not enabled,
        dynamic_ncols=True,
        leave=False,
    )


def out_dir(args) -> Path | None:
    if not args.out:
        return None
    path = Path(args.out)
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise UserError(f'--out {args.out}: cannot create the folder: {exc.strerror}') from None
    return path


def write_json(path: Path, doc) -> Path:
    path.write_text(json_text(doc))
    return path


def finish(args, doc: dict, files: dict, text_lines) -> int:
    """Write the JSON file (if --out), then print JSON or the text summary."""
    out = out_dir(args)
    if out is not None and 'json' in files:
        doc['files'] = {k: str(v) for k, v in files.items()}
        write_json(files['json'], doc)
    if args.json:
        print_json(doc)
    else:
        for line in text_lines():
            print(line)
        if files:
            print('wrote ' + ', '.join(str(v) for v in files.values()))
    return 0


# --------------------------------------------------------------------------- sweep
def add_parser(sub) -> None:
    p = sub.add_parser(
        'sweep',
        help='X_max / X_min vs speed with jumps and impact regions (Fig. 5)',
        description='Continuation speed sweep of the nonlinear model: the maximum and minimum '
        'relative mesh deflection X = (delta - e)/b_c of the sun-planet and ring-planet '
        'meshes vs input speed, up and/or down, with jumps and impact regions '
        '(none / single_sided / double_sided). --out writes sweep.csv, sweep.json '
        'and sweep.png.',
    )
    add_model_arguments(p)
    add_speed_arguments(p)
    p.set_defaults(func=run)


def run_over_speeds(args, label: str, compute):
    """The common part of the speed-range commands: speeds, model and output folder from
    the arguments, then ``compute(model, speeds, direction, transient, kept, planet0,
    progress=...)`` under a progress bar. Returns (speeds, model, out, result, elapsed_s)."""
    speeds = speeds_from_args(args)
    model = model_from_args(args)
    out = out_dir(args)
    n = len(speeds) * (2 if args.direction == 'both' else 1)
    t0 = time.perf_counter()
    with progress_bar(args, n, label) as bar:
        result = compute(
            model,
            speeds,
            args.direction,
            args.transient_periods,
            args.kept_periods,
            args.planet - 1,
            progress=bar.update,
        )
    return speeds, model, out, result, time.perf_counter() - t0


def run(args) -> int:
    from planetary_monitor.gearbox.analyses import run_sweep
    from planetary_monitor.gearbox.export import (
        sweep_document,
        sweep_header,
        sweep_rows,
        write_csv,
    )
    from planetary_monitor.gearbox.plots import plot_sweep
    from planetary_monitor.plotting import save_figure

    speeds, model, out, result, elapsed = run_over_speeds(args, 'sweep', run_sweep)
    doc = sweep_document(result, model, speeds)
    doc['elapsed_s'] = elapsed
    files = {}
    if out is not None:
        header = sweep_header(model.mesh_groups)
        files['csv'] = write_csv(out / 'sweep.csv', header, sweep_rows(result))
        files['png'] = save_figure(plot_sweep(result, model), out / 'sweep.png')
        files['json'] = out / 'sweep.json'

    def text():
        yield (
            f'{doc["gearset"]} ({doc["convention"]} convention): {len(speeds)} speeds '
            f'{speeds[0]:g}-{speeds[-1]:g} rpm, {args.direction}, planet {args.planet}, '
            f'{doc["elapsed_s"]:.1f} s'
        )
        yield f'  {"rpm":>8s} {"dir":<4s} {"period":>6s}  ' + '  '.join(
            f'{m + " max":>15s} {"min":>7s} {"impact":<12s}' for m in model.mesh_groups
        )
        for p in doc['points']:
            per = '-' if p['period'] is None else str(p['period'])
            yield f'  {p["speed_rpm"]:8.1f} {p["direction"]:<4s} {per:>6s}  ' + '  '.join(
                f'{p["meshes"][m]["max"]:15.4f} {p["meshes"][m]["min"]:7.4f} '
                f'{p["meshes"][m]["impact"]:<12s}'
                for m in p['meshes']
            )
        yield 'jumps: ' + (
            ', '.join(
                f'{j["mesh"]} {j["direction"]} at {j["speed_rpm"]:g} rpm' for j in doc['jumps']
            )
            or 'none'
        )
        yield 'impact regions: ' + (
            ', '.join(
                f'{r["mesh"]} {r["direction"]} {r["impact"]} {r["start_rpm"]:g}-'
                f'{r["end_rpm"]:g} rpm'
                for r in doc['impact_regions']
            )
            or 'none'
        )

    return finish(args, doc, files, text)
