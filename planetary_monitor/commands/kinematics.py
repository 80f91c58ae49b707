"""``planetary-monitor kinematics GEARSET --speed-rpm N [--json]``."""

from __future__ import annotations

from planetary_monitor.commands.common import (
    add_gearset_arguments,
    gearset_from_args,
    non_negative_float,
    print_json,
)
from planetary_monitor.gearbox.kinematics import kinematics


def add_parser(sub) -> None:
    p = sub.add_parser(
        'kinematics',
        help='characteristic frequencies at an input speed',
        description='Sun, carrier, mesh, planet and fault frequencies (Hz) of a '
        'planetary stage, sun input, ring fixed (Eqs. 9-11).',
    )
    add_gearset_arguments(p)
    p.add_argument(
        '--speed-rpm',
        type=non_negative_float,
        required=True,
        metavar='N',
        help='input (sun) speed in rpm',
    )
    p.add_argument('--harmonics', type=int, default=3, help='mesh harmonics to list (default 3)')
    p.add_argument('--sidebands', type=int, default=3, help='sidebands per side (default 3)')
    p.add_argument('--json', action='store_true', help='print one JSON document')
    p.set_defaults(func=run)


def run(args) -> int:
    from planetary_monitor.commands.common import UserError

    if args.harmonics < 1 or args.sidebands < 0:
        raise UserError('--harmonics must be >= 1 and --sidebands >= 0')
    gs = gearset_from_args(args)
    k = kinematics(gs, args.speed_rpm)
    doc = k.to_dict(args.harmonics, args.sidebands)
    doc = {'gearset': gs.name, **doc}
    if args.json:
        print_json(doc)
        return 0
    if doc['kind'] == 'parallel':
        t = doc['teeth']
        print(
            f'{gs.name}: parallel stage Z_1={t["pinion"]} Z_2={t["gear"]}, input shaft: '
            f'{doc["input"]}, '
            f'input {args.speed_rpm:g} rpm'
        )
        rows = [
            ('input shaft', doc['input_hz']),
            ('pinion shaft f_1', doc['pinion_hz']),
            ('gear shaft f_2', doc['gear_hz']),
            ('mesh f_m', doc['mesh_hz']),
            ('pinion tooth fault', doc['fault_hz']['pinion']),
            ('gear tooth fault', doc['fault_hz']['gear']),
        ]
    else:
        t = doc['teeth']
        print(
            f'{gs.name}: Z_s={t["sun"]} Z_p={t["planet"]} Z_r={t["ring"]}, N={doc["n_planets"]}, '
            f'ratio {doc["gear_ratio"]:.4g}:1, input {args.speed_rpm:g} rpm'
        )
        rows = [
            ('sun rotation f_s', doc['sun_hz']),
            ('carrier rotation f_c', doc['carrier_hz']),
            ('mesh f_m', doc['mesh_hz']),
            ('sun relative to carrier', doc['sun_relative_hz']),
            ('planet spin (rel. carrier)', doc['planet_spin_hz']),
            ('planet pass N f_c', doc['planet_pass_hz']),
            ('sun tooth fault', doc['fault_hz']['sun']),
            ('planet tooth fault', doc['fault_hz']['planet']),
            ('ring tooth fault', doc['fault_hz']['ring']),
        ]
    for label, value in rows:
        print(f'  {label:<28s} {value:12.4f} Hz')
    print(
        '  0.25/0.5/0.75/1.0 f_m       '
        + ', '.join(f'{f:.2f}' for f in doc['fractional_mesh_hz'])
        + ' Hz'
    )
    return 0
