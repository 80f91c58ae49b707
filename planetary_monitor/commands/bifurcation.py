"""``planetary-monitor bifurcation GEARSET [--from A --to B --step S] [--direction up|down|both]``.

Bifurcation diagram: the Poincare points (X once per excitation period, over the kept
window) of the sun-planet and ring-planet meshes vs input speed, with continuation.
``--out DIR`` writes ``bifurcation.csv`` (one row per Poincare point), ``bifurcation.json``
(period and number of distinct Poincare points per speed) and ``bifurcation.png``.
"""

from __future__ import annotations

from planetary_monitor.commands.sweep import (
    add_model_arguments,
    add_speed_arguments,
    finish,
    run_over_speeds,
)


def add_parser(sub) -> None:
    p = sub.add_parser(
        'bifurcation',
        help='Poincare points vs speed',
        description='Bifurcation diagram of the nonlinear model: Poincare points of the relative '
        'mesh deflections vs input speed. --out writes bifurcation.csv, '
        'bifurcation.json and bifurcation.png.',
    )
    add_model_arguments(p, transient=150, kept=64)
    add_speed_arguments(p, direction='up')
    p.set_defaults(func=run)


def run(args) -> int:
    from planetary_monitor.gearbox.analyses import bifurcation
    from planetary_monitor.gearbox.export import BIFURCATION_HEADER, bifurcation_rows, write_csv
    from planetary_monitor.gearbox.plots import plot_bifurcation
    from planetary_monitor.plotting import save_figure

    speeds, model, out, result, elapsed = run_over_speeds(args, 'bifurcation', bifurcation)
    doc = result.to_dict()
    doc['speeds_rpm'] = [float(s) for s in speeds]
    doc['elapsed_s'] = elapsed
    files = {}
    if out is not None:
        files['csv'] = write_csv(
            out / 'bifurcation.csv', BIFURCATION_HEADER, bifurcation_rows(result)
        )
        files['png'] = save_figure(plot_bifurcation(result), out / 'bifurcation.png')
        files['json'] = out / 'bifurcation.json'

    def text():
        yield (
            f'{doc["gearset"]} ({doc["convention"]} convention): {len(speeds)} speeds '
            f'{speeds[0]:g}-{speeds[-1]:g} rpm, {args.direction}, {doc["elapsed_s"]:.1f} s'
        )
        yield f'  {"rpm":>8s} {"dir":<4s} {"period":>6s}  ' + '  '.join(
            f'{m + " distinct":>20s}' for m in model.mesh_groups
        )
        for p in doc['points']:
            per = '-' if p['period'] is None else str(p['period'])
            yield f'  {p["speed_rpm"]:8.1f} {p["direction"]:<4s} {per:>6s}  ' + '  '.join(
                f'{p["meshes"][m]["distinct_poincare_points"]:20d}' for m in p['meshes']
            )

    return finish(args, doc, files, text)
