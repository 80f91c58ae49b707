"""``monitor``: the simulator, sensor and spectral-comparison nodes in one process.

The three nodes (names ``simulator_node``, ``sensor_node``, ``spectral_comparison_node``)
spin on one ``MultiThreadedExecutor``; each node's callbacks stay in its own mutually
exclusive (default) callback group, so a node never runs two of its callbacks at once,
while the nodes run in parallel.

What costs time runs on threads of the nodes' own (the sensor's source reads, the
simulator's block publishing and steady-state computations, the comparison pipeline); the
executor callbacks only decode, enqueue or switch. The subscriptions are made without
rclpy's QoS event handlers (``subscription_events=False``): with Fast DDS those wake the
executor's wait set while a subscription's message waits for a pool thread, and rclpy's
``MultiThreadedExecutor`` then spins (docs/performance.md, the one-process monitor). What
those handlers would report, a foreign publisher with an incompatible QoS or the wrong
type on a subscribed topic, is reported from the ROS graph by
:class:`~planetary_monitor.nodes.qos.PublisherWatch` every 5 s; a foreign subscriber with an
incompatible QoS is reported by the publishers' own handlers.

Parameters are given per node as usual::

    ros2 run planetary_monitor monitor --ros-args \\
        --params-file install/planetary_monitor/share/planetary_monitor/config/monitor.yaml

(``-p name:=value`` applies to every node of the process that declares ``name``.) A bad
start-up value of any node gives one fatal log line and exit status 2.
"""

from __future__ import annotations

import sys

from planetary_monitor.nodes import runtime
from planetary_monitor.nodes.opcua_bridge import OpcUaBridge
from planetary_monitor.nodes.sensor_node import SensorNode
from planetary_monitor.nodes.simulator_node import SimulatorNode
from planetary_monitor.nodes.spectral_comparison_node import SpectralComparisonNode

__all__ = ['main', 'NODE_FACTORIES']


_made: dict[str, object] = {}


def _simulator():
    return SimulatorNode(subscription_events=False)


def _comparison():
    node = SpectralComparisonNode(subscription_events=False)
    _made['comparison'] = node
    return node


def _sensor():
    """The sensor, whose latched description also names the comparison node's channel and
    its non-default monitoring parameters (the comparison node is made first)."""
    comparison = _made.get('comparison')
    analysis = comparison.analysis_description() if comparison is not None else None
    return SensorNode(analysis=analysis)


def _opcua_bridge():
    """The OPC UA bridge when ``opcua_endpoint`` is set (``-p opcua_endpoint:=...`` or
    ``opcua_bridge: ros__parameters:`` in the params file); otherwise none."""
    node = OpcUaBridge(endpoint_param='opcua_endpoint', default='')
    if node.active:
        return node
    node.destroy_node()
    return None


NODE_FACTORIES = (_simulator, _comparison, _sensor, _opcua_bridge)


main = runtime.node_main('monitor', NODE_FACTORIES, multithreaded=True)


if __name__ == '__main__':
    sys.exit(main())
