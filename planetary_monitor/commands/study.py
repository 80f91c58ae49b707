"""``planetary-monitor study GEARSET --vary KEY=V1,V2,... [--vary ...] [--from A --to B
--step S]``.

Parameter study (Figs. 6-9 of the seed paper): the speed sweep for several values of one
gear-set parameter, overlaid. KEY is any dotted gear-set key (the ``--set`` mechanism);
``*`` stands for every key of a section, so ``meshes.*.damping_ratio=0.025,0.04,0.1``
varies both meshes together. Repeated ``--vary`` options are applied in lockstep (same
number of values), e.g. three stiffness harmonics at once. Values are YAML; commas inside
brackets do not split (``meshes.*.stiffness_harmonics=[],[{amplitude: 0.1}]``).
``--out DIR`` writes ``study.csv``, ``study.json`` and ``study.png``.
"""

from __future__ import annotations

import time

from planetary_monitor.commands.common import UserError
from planetary_monitor.commands.sweep import (
    add_model_arguments,
    add_speed_arguments,
    dynamic_gearset,
    finish,
    out_dir,
    progress_bar,
    speeds_from_args,
)


def add_parser(sub) -> None:
    p = sub.add_parser(
        'study',
        help='overlaid sweeps for several values of a gear-set parameter (Figs. 6-9)',
        description='Runs the speed sweep for each value of one gear-set parameter and overlays '
        'the X_max / X_min curves. KEY: any dotted gear-set key; "*" expands over a '
        "section's keys (meshes.*.backlash_m); repeated --vary options change in "
        'lockstep. --out writes study.csv, study.json and study.png.',
    )
    add_model_arguments(p)
    add_speed_arguments(p)
    p.add_argument(
        '--vary',
        action='append',
        default=[],
        metavar='KEY=V1,V2,...',
        required=True,
        help='parameter and its values (repeatable: lockstep)',
    )
    p.add_argument(
        '--label',
        dest='labels',
        action='append',
        default=None,
        metavar='TEXT',
        help='legend label of a value, repeated once per value in order (default "KEY = value")',
    )
    p.set_defaults(func=run)


def run(args) -> int:
    from planetary_monitor.gearbox.analyses import (
        AnalysisError,
        parse_vary,
        run_study,
        study_cases,
    )
    from planetary_monitor.gearbox.export import study_header, study_rows, write_csv
    from planetary_monitor.gearbox.gearset import GearSetError
    from planetary_monitor.gearbox.plots import plot_study
    from planetary_monitor.plotting import save_figure

    gs = dynamic_gearset(args)
    speeds = speeds_from_args(args)
    try:
        variations = parse_vary(args.vary, gs)
        labels = args.labels
        cases = study_cases(gs, variations, labels)
    except (AnalysisError, GearSetError) as exc:
        raise UserError(str(exc)) from None
    for c in cases:
        n = c.gearset.n_planets if c.gearset.is_planetary else 1
        if not 1 <= args.planet <= n:
            raise UserError(f'--planet {args.planet}: case {c.label!r} has planets 1..{n}')
    out = out_dir(args)
    n = len(cases) * len(speeds) * (2 if args.direction == 'both' else 1)
    t0 = time.perf_counter()
    with progress_bar(args, n, 'study') as bar:
        study = run_study(
            gs,
            cases,
            variations,
            speeds,
            args.direction,
            args.transient_periods,
            args.kept_periods,
            args.planet - 1,
            args.convention,
            progress=bar.update,
        )
    doc = study.to_dict()
    doc['elapsed_s'] = time.perf_counter() - t0
    files = {}
    if out is not None:
        files['csv'] = write_csv(out / 'study.csv', study_header(study), study_rows(study))
        files['png'] = save_figure(plot_study(study), out / 'study.png')
        files['json'] = out / 'study.json'

    def text():
        yield (
            f'{doc["gearset"]} ({doc["convention"]} convention): {len(cases)} cases x '
            f'{len(speeds)} speeds '
            f'{speeds[0]:g}-{speeds[-1]:g} rpm, {args.direction}, {doc["elapsed_s"]:.1f} s'
        )
        for c in doc['cases']:
            yield f'  {c["label"]}'
            for m, x in c['metrics'].items():
                yield (
                    f'    {m:<12s} jumps {x["n_jumps"]} {x["jump_speeds_rpm"]}, impact '
                    f'{"/".join(x["impact_kinds"])}, max X_max-X_min {x["max_peak_to_peak"]:.4f} '
                    'at '
                    f'{x["max_peak_to_peak_at_rpm"]:g} rpm, mean X {x["mean_level"]:.4f}'
                )

    return finish(args, doc, files, text)
