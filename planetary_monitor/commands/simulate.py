"""``planetary-monitor simulate GEARSET --speed-rpm N [--out DIR] [--json]``.

Steady-state response at one speed (Figs. 3-4 and 15a-17a of the seed paper): time history
and phase portrait of the sun-planet and ring-planet relative mesh deflections (with the
Poincare points), their amplitude spectra, the period, X_max / X_min and contact class
per mesh and the spectral lines at 0.25, 0.5, 0.75 and 1.0 x the mesh excitation
frequency. ``--out DIR`` writes ``simulate.csv`` (time history of every planet's meshes),
``simulate.json`` and ``simulate.png``.
"""

from __future__ import annotations

import time

from planetary_monitor.commands.common import positive_float, positive_int
from planetary_monitor.commands.sweep import add_model_arguments, finish, model_from_args, out_dir


def add_parser(sub) -> None:
    p = sub.add_parser(
        'simulate',
        help='steady-state time history, phase portrait and spectrum at one speed',
        description='Steady-state response of the nonlinear model at one input speed: time '
        'history, phase portrait and amplitude spectrum of the sun-planet and '
        'ring-planet relative mesh deflections, period and contact class, spectral '
        'lines at 0.25/0.5/0.75/1.0 f_m. --out writes simulate.csv, simulate.json '
        'and simulate.png.',
    )
    add_model_arguments(p, transient=300, kept=128)
    p.add_argument(
        '--speed-rpm',
        type=positive_float,
        required=True,
        metavar='N',
        help='input (sun) speed in rpm',
    )
    p.add_argument(
        '--samples-per-period',
        type=positive_int,
        default=64,
        metavar='K',
        help='samples per excitation period in the time history (default 64)',
    )
    p.add_argument(
        '--show-periods',
        type=positive_int,
        default=12,
        metavar='P',
        help='excitation periods shown in the time-history panels (default 12)',
    )
    p.set_defaults(func=run)


def run(args) -> int:
    from planetary_monitor.gearbox.analyses import time_response
    from planetary_monitor.gearbox.export import write_time_response_csv
    from planetary_monitor.gearbox.plots import plot_time_response
    from planetary_monitor.plotting import save_figure

    model = model_from_args(args)
    out = out_dir(args)
    t0 = time.perf_counter()
    resp = time_response(
        model,
        args.speed_rpm,
        args.transient_periods,
        args.kept_periods,
        args.samples_per_period,
        args.planet - 1,
    )
    doc = resp.summary()
    doc['elapsed_s'] = time.perf_counter() - t0
    files = {}
    if out is not None:
        files['csv'] = write_time_response_csv(resp, out / 'simulate.csv')
        files['png'] = save_figure(
            plot_time_response(resp, args.show_periods), out / 'simulate.png'
        )
        files['json'] = out / 'simulate.json'

    def text():
        per = doc['period']
        yield (
            f'{doc["gearset"]} at {args.speed_rpm:g} rpm ({doc["convention"]} convention): f_m = '
            f'{doc["mesh_hz"]:.2f} Hz, simulated excitation {doc["excitation_hz"]:.2f} Hz, '
            f'period {per if per is not None else "none (not periodic)"}'
        )
        for m in doc['meshes']:
            s = doc['meshes'][m]
            yield (
                f'  {m:<12s} X_max {s["max"]:8.4f}  X_min {s["min"]:8.4f}  impact '
                f'{s["impact"]:<12s} '
                f'(b/b_c = {s["backlash_over_bc"]:g})'
            )
            yield '    lines: ' + ', '.join(
                f'{p["fraction"]:g} f_exc {"present" if p["present"] else "absent"} '
                f'({p["frequency_hz"]:.1f} Hz, {p["level_db_re_fexc"]:.0f} dB)'
                for p in doc['spectral_peaks'][m]
            )

    return finish(args, doc, files, text)
