"""Subcommands of ``planetary-monitor``, one module each (``add_parser``, ``run``)."""

#: Module names under planetary_monitor.commands, in help order.
COMMANDS = [
    'demo',
    'kinematics',
    'modes',
    'analyze_bag',
    'analyze_fleet',
    'import_recording',
    'record',
    'bag_recover',
    'replay',
    'simulate',
    'sweep',
    'study',
    'bifurcation',
    'continuation',
    'reproduce',
]
