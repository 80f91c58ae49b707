"""``planetary-monitor continuation GEARSET --from A --to B [--period-k K] [--json] [--out DIR]``.

(and ``[--compare-sweep]``). Periodic orbits traced by pseudo-arclength continuation in
speed (rpm for gear sets of kind planetary and mesh_oscillators, Omega for kind
oscillator): shooting on the Poincare map with the monodromy matrix, Floquet stability,
saddle-node, period-doubling, Neimark-Sacker and grazing bifurcations, branch switching to
the period-2k branch (docs/continuation.md). ``--json`` prints ``{"branches": [{"period",
"points": [{"speed", "stable", "floquet_max_abs", "meshes": {mesh: {"max", "min",
"impact"}}}], "end"}], "bifurcations": [{"type", "speed", "mesh"}], "settings"}``;
``--out DIR`` writes ``continuation.csv``, ``continuation.json`` and ``continuation.png``
(with ``--compare-sweep``, the brute-force up/down sweep overlaid, and ``sweep.csv``).
"""

from __future__ import annotations

import time

import numpy as np

from planetary_monitor.commands.common import (
    UserError,
    add_gearset_arguments,
    non_negative_int,
    positive_float,
    positive_int,
)
from planetary_monitor.commands.sweep import (
    add_output_arguments,
    add_planet_argument,
    finish,
    model_from_args,
    out_dir,
    progress_bar,
)
from planetary_monitor.gearbox.arclength import ContinuationSettings, continue_orbits, speed_unit
from planetary_monitor.gearbox.export import sweep_header, sweep_rows, write_csv
from planetary_monitor.gearbox.orbit_plots import plot_continuation
from planetary_monitor.gearbox.shooting import ShootingError
from planetary_monitor.gearbox.sweep import sweep
from planetary_monitor.plotting import save_figure


def add_parser(sub) -> None:
    p = sub.add_parser(
        'continuation',
        help='periodic orbits, stable and unstable, and their bifurcations vs speed',
        description='Pseudo-arclength continuation of the periodic orbits of the nonlinear '
        'model in speed (rpm; Omega for an oscillator): shooting with the monodromy '
        'matrix, Floquet stability, saddle-node / period-doubling / Neimark-Sacker / grazing '
        'bifurcations located to --speed-tol, branch switching at period doubling. --out '
        'writes continuation.csv, continuation.json and continuation.png.',
    )
    add_gearset_arguments(p)
    p.add_argument(
        '--from',
        dest='speed_from',
        type=positive_float,
        required=True,
        metavar='A',
        help='first speed (rpm, or Omega for an oscillator)',
    )
    p.add_argument(
        '--to',
        dest='speed_to',
        type=positive_float,
        required=True,
        metavar='B',
        help='last speed (rpm, or Omega for an oscillator)',
    )
    p.add_argument(
        '--period-k',
        type=positive_int,
        default=1,
        metavar='K',
        help='period of the traced orbits in excitation periods (default 1)',
    )
    p.add_argument(
        '--convention',
        choices=('physical', 'paper'),
        default=None,
        help="mesh-frequency convention (default: the gear set's)",
    )
    add_planet_argument(p)
    p.add_argument(
        '--steps-per-period',
        type=positive_int,
        default=64,
        metavar='N',
        help='TR-BDF2 steps per excitation period (default 64, as the sweep)',
    )
    p.add_argument(
        '--speed-tol',
        type=positive_float,
        default=None,
        metavar='D',
        help='location tolerance of bifurcations in speed (default 0.1 rpm, 1e-4 for Omega)',
    )
    p.add_argument(
        '--max-points',
        type=positive_int,
        default=2000,
        metavar='N',
        help='points per branch at most (default 2000)',
    )
    p.add_argument(
        '--max-period-k',
        type=positive_int,
        default=8,
        metavar='K',
        help='no branch switching beyond this period (default 8)',
    )
    p.add_argument(
        '--no-event-location',
        action='store_true',
        help='do not split steps at dead-zone crossings (the sweep map exactly; use it when '
        'bearings touch their edge every period and the located map makes tiny steps)',
    )
    p.add_argument(
        '--no-branch-switching',
        action='store_true',
        help='do not follow the period-2k branches at period doublings',
    )
    p.add_argument(
        '--transient-periods',
        type=non_negative_int,
        default=450,
        metavar='P',
        help='periods from the static equilibrium before the first shooting (default 450)',
    )
    p.add_argument(
        '--compare-sweep',
        action='store_true',
        help='also run the brute-force up/down sweep and overlay it (--out)',
    )
    p.add_argument(
        '--sweep-step',
        type=positive_float,
        default=None,
        metavar='S',
        help='speed step of --compare-sweep (default 50 rpm, or (B-A)/100)',
    )
    add_output_arguments(p)
    p.set_defaults(func=run)


def run(args) -> int:
    if not args.speed_to > args.speed_from:
        raise UserError(f'--to ({args.speed_to:g}) must be above --from ({args.speed_from:g})')
    model = model_from_args(args)
    unit = speed_unit(model)
    settings = ContinuationSettings(
        period_k=args.period_k,
        steps_per_period=args.steps_per_period,
        speed_tol=args.speed_tol,
        max_points=args.max_points,
        max_period_k=max(args.max_period_k, args.period_k),
        branch_switching=not args.no_branch_switching,
        transient_periods=args.transient_periods,
        events=not args.no_event_location,
    )
    out = out_dir(args)
    t0 = time.perf_counter()
    with progress_bar(args, None, 'continuation') as bar:
        try:
            result = continue_orbits(
                model,
                args.speed_from,
                args.speed_to,
                period_k=args.period_k,
                settings=settings,
                planet=args.planet - 1,
                progress=bar.update,
            )
        except ShootingError as exc:
            raise UserError(f'no periodic orbit to start from: {exc}') from None
    elapsed = time.perf_counter() - t0
    sw = None
    if args.compare_sweep:
        step = args.sweep_step or (
            50.0 if unit == 'rpm' else (args.speed_to - args.speed_from) / 100
        )
        speeds = np.arange(args.speed_from, args.speed_to + 0.5 * step, step)
        sw = sweep(
            model, speeds, 'both', planet=args.planet - 1, steps_per_period=args.steps_per_period
        )
    doc = result.to_dict()
    doc['settings'].update(
        gearset=model.gearset.name if getattr(model, 'gearset', None) is not None else None,
        kind=getattr(getattr(model, 'gearset', None), 'kind', None),
        convention=getattr(model, 'convention', None),
        planet=args.planet,
        elapsed_s=elapsed,
    )
    files = {}
    if out is not None:
        files['csv'] = write_csv(out / 'continuation.csv', result.header(), result.rows())
        if sw is not None:
            files['sweep_csv'] = write_csv(
                out / 'sweep.csv', sweep_header(model.mesh_groups), sweep_rows(sw)
            )
        files['png'] = save_figure(plot_continuation(result, sw), out / 'continuation.png')
        files['json'] = out / 'continuation.json'

    def text():
        st = doc['settings']
        yield (
            f'{st["gearset"]} ({st["kind"]}): period-{args.period_k} orbits from '
            f'{args.speed_from:g} to {args.speed_to:g} {unit}, {elapsed:.1f} s, '
            f'{result.counters["map_evaluations"]} map evaluations'
        )
        for i, b in enumerate(doc['branches']):
            pts = b['points']
            n_st = sum(p['stable'] for p in pts)
            sp = [p['speed'] for p in pts]
            yield (
                f'  branch {i}: period {b["period"]}, {len(pts)} points '
                f'({n_st} stable), {min(sp):.6g}-{max(sp):.6g} {unit}; {b["end"]}'
            )
        yield 'bifurcations:' + ('' if result.bifurcations else ' none')
        for b in result.bifurcations:
            yield (
                f'  {b.type:<16s} {b.speed:12.6g} {unit}  {b.mesh or "-":<12s} '
                f'branch {b.branch}; {b.detail}'
            )

    return finish(args, doc, files, text)
