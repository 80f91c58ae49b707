"""``planetary-monitor demo``: the main job on its embedded default.

Until the node suite lands this runs the model analysis of the seed paper's gear set:
the characteristic frequencies of Table 3 and the linear modes.
"""
from __future__ import annotations

from ..gearset import load_gearset
from ..kinematics import kinematics
from ..modal import modal_analysis


def add_parser(sub) -> None:
    p = sub.add_parser('demo', help='run the main job on its embedded default',
                       description='Model analysis of the bundled dong2021 gear set.')
    p.add_argument('--gearset', default='dong2021', help='gear set (default dong2021)')
    p.set_defaults(func=run)


def run(args) -> int:
    gs = load_gearset(args.gearset)
    print(f'{gs.name}: {gs.description}')
    print(f"{'speed (rpm)':>12s} {'f_s (Hz)':>10s} {'f_c (Hz)':>10s} {'f_m (Hz)':>10s}")
    for rpm in (1500, 2000, 2500):
        k = kinematics(gs, rpm)
        print(f'{rpm:12d} {k.sun_hz:10.3f} {k.carrier_hz:10.3f} {k.mesh_hz:10.2f}')
    print(modal_analysis(gs).format_table())
    return 0
