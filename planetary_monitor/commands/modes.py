"""``planetary-monitor modes GEARSET [--json]``: linear modal analysis."""

from __future__ import annotations

from planetary_monitor.commands.common import add_gearset_arguments, gearset_from_args, print_json


def add_parser(sub) -> None:
    p = sub.add_parser(
        'modes',
        help='natural frequencies and mode types (linear model)',
        description='Natural frequencies of the mean-stiffness linear model, each '
        'mode classified rotational / translational / planet with its '
        'multiplicity (Lin & Parker 1999).',
    )
    add_gearset_arguments(p)
    p.add_argument('--json', action='store_true', help='print one JSON document')
    p.set_defaults(func=run)


def run(args) -> int:
    from planetary_monitor.gearbox.modal import modal_analysis

    gs = gearset_from_args(args)
    if not gs.is_planetary:
        from planetary_monitor.commands.common import UserError

        raise UserError(
            f'{gs.name} is a {gs.kind} stage: the modal model covers planetary sets only'
        )
    result = modal_analysis(gs)
    doc = result.to_dict()
    if args.json:
        print_json(doc)
        return 0
    print(f'{gs.name}: {doc["dof"]} DOF, ring {"fixed" if doc["ring_fixed"] else "elastic"}')
    print(f'  {"frequency (Hz)":>14s}  {"type":<13s} multiplicity')
    for m in doc['modes']:
        print(f'  {m["frequency_hz"]:14.2f}  {m["type"]:<13s} {m["multiplicity"]}')
    return 0
