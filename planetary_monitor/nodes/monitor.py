"""``monitor``: the simulator, sensor and spectral-comparison nodes in one process.

The three nodes (names ``simulator_node``, ``sensor_node``, ``spectral_comparison_node``)
spin on one ``MultiThreadedExecutor``; each node's callbacks stay in its own mutually
exclusive (default) callback group, so a node never runs two of its callbacks at once,
while the nodes run in parallel. Parameters are given per node as usual::

    ros2 run planetary_monitor monitor --ros-args \\
        --params-file install/planetary_monitor/share/planetary_monitor/config/monitor.yaml

(``-p name:=value`` applies to every node of the process that declares ``name``.) A bad
start-up value of any node gives one fatal log line and exit status 2.
"""
from __future__ import annotations

import sys

from planetary_monitor.nodes import _params

__all__ = ['main', 'NODE_FACTORIES']


def _simulator():
    from planetary_monitor.nodes.simulator_node import SimulatorNode
    return SimulatorNode()


def _sensor():
    from planetary_monitor.nodes.sensor_node import SensorNode
    return SensorNode()


def _comparison():
    from planetary_monitor.nodes.spectral_comparison_node import SpectralComparisonNode
    return SpectralComparisonNode()


NODE_FACTORIES = (_simulator, _sensor, _comparison)


def main(args: list[str] | None = None) -> int:
    """``ros2 run planetary_monitor monitor [--ros-args ...]``."""
    return _params.run_nodes(NODE_FACTORIES, args=args, multithreaded=True)


if __name__ == '__main__':
    sys.exit(main())
