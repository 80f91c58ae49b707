"""``opcua_bridge``: ``/diagnostics`` served as OPC UA for plant systems (SCADA, historian, CMS).

Subscribes to ``/diagnostics`` (``diagnostic_msgs/DiagnosticArray``, every node's statuses) and
writes each status into the OPC UA server of
:mod:`planetary_monitor.plant.opcua_server` (``Objects/Gearboxes/<hardware_id>/<check>/``:
``Level``, ``Message``, ``Since``, a Double per numeric key/value; namespace
``urn:planetary_monitor``). The endpoint's security follows the address: anonymous read-only
on ``127.0.0.1``; elsewhere Basic256Sha256 sign-and-encrypt with ``certificate``,
``private_key``, ``user`` and ``password``, unless ``allow_anonymous:=true`` (docs/plant.md).
A configuration that breaks these rules is one fatal line and exit status 2.

Also inside ``monitor`` when its ``opcua_endpoint`` parameter is set.
"""

from __future__ import annotations

import sys

from rclpy.node import Node

from planetary_monitor.errors import WireFormatError
from planetary_monitor.io.wire_format import DIAGNOSTICS_TOPIC, from_diagnostic_array, rclpy_types
from planetary_monitor.nodes import params, runtime
from planetary_monitor.nodes.param_tables import bridge_specs
from planetary_monitor.nodes.params import StartupError
from planetary_monitor.nodes.qos import DIAGNOSTICS_QOS
from planetary_monitor.plant.opcua_server import (
    DEFAULT_ENDPOINT,
    DiagnosticsServer,
    OpcUaError,
    OpcUaSettings,
)

__all__ = ['OpcUaBridge', 'main']

NODE_NAME = 'opcua_bridge'


class OpcUaBridge(Node):
    """``/diagnostics`` -> :class:`~planetary_monitor.plant.opcua_server.DiagnosticsServer`.

    Parameters
    ----------
    endpoint_param : str, optional
        Name of the endpoint parameter (in ``monitor``: ``opcua_endpoint``).
    default : str, optional
        Its default (in ``monitor``: ``''``, no server).
    **kwargs
        For :class:`rclpy.node.Node`.
    """

    def __init__(
        self, endpoint_param: str = 'endpoint', default: str = DEFAULT_ENDPOINT, **kwargs
    ):
        super().__init__(kwargs.pop('node_name', NODE_NAME), **kwargs)
        p = params.declare_parameters(self, bridge_specs(endpoint_param, default))
        self.server = None
        self.startup_message = ''
        if not p[endpoint_param]:
            return
        settings = OpcUaSettings(
            endpoint=p[endpoint_param],
            **{k: p[k] for k in ('certificate', 'private_key', 'user', 'password')},
            allow_anonymous=p['allow_anonymous'],
            trusted_certificates=p['trusted_certificates'],
        )
        try:
            self.server = DiagnosticsServer(settings)
            self.server.start()
        except OpcUaError as exc:
            raise StartupError(str(exc), self.get_logger().name) from None
        types = rclpy_types()
        self.create_subscription(
            types.DiagnosticArray, DIAGNOSTICS_TOPIC, self._on_diagnostics, DIAGNOSTICS_QOS
        )
        self.startup_message = (
            f'OPC UA server on {settings.endpoint} ({self.server.security.summary}), '
            f'serving {DIAGNOSTICS_TOPIC}'
        )

    @property
    def active(self) -> bool:
        return self.server is not None

    def _on_diagnostics(self, msg) -> None:
        try:
            stamp, statuses = from_diagnostic_array(msg)
        except WireFormatError as exc:
            self.get_logger().warning(
                f'{DIAGNOSTICS_TOPIC}: message ignored ({exc})', throttle_duration_sec=10.0
            )
            return
        self.server.publish(statuses, stamp)

    def destroy_node(self):
        if self.server is not None:
            self.server.stop()
        return super().destroy_node()


main = runtime.node_main('opcua_bridge', [OpcUaBridge])


if __name__ == '__main__':
    sys.exit(main())
