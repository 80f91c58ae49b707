"""opcua_bridge in process: /diagnostics in, the OPC UA address space out (real asyncua client
over loopback); a non-loopback endpoint without credentials does not start."""

from __future__ import annotations

import asyncio
import os
import socket
import time

import pytest

os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
os.environ.pop('ROS_LOCALHOST_ONLY', None)

import rclpy  # noqa: E402
from asyncua import Client, ua  # noqa: E402
from asyncua.crypto.cert_gen import setup_self_signed_certificate  # noqa: E402
from cryptography.x509.oid import ExtendedKeyUsageOID  # noqa: E402
from rclpy.context import Context  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402

from planetary_monitor.io.wire_format import (  # noqa: E402
    DIAGNOSTICS_TOPIC,
    rclpy_types,
    to_diagnostic_array,
)
from planetary_monitor.nodes.opcua_bridge import OpcUaBridge  # noqa: E402
from planetary_monitor.nodes.params import StartupError  # noqa: E402
from planetary_monitor.nodes.qos import DIAGNOSTICS_QOS  # noqa: E402
from planetary_monitor.plant.opcua_server import NAMESPACE_URI  # noqa: E402
from planetary_monitor.status import CheckStatus  # noqa: E402

DOMAIN_ID = 1 + (os.getpid() + 37) % 100
T = rclpy_types()


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(('127.0.0.1', 0))
        return s.getsockname()[1]


@pytest.fixture
def context():
    ctx = Context()
    rclpy.init(context=ctx, domain_id=DOMAIN_ID)
    yield ctx
    rclpy.try_shutdown(context=ctx)


def _read_level(endpoint, hardware_id, check):
    async def read():
        async with Client(endpoint, timeout=10) as client:
            ns = await client.get_namespace_index(NAMESPACE_URI)
            node = client.get_node(ua.NodeId(f'Gearboxes/{hardware_id}/{check}/Level', ns))
            return await node.read_value()

    try:
        return asyncio.run(read())
    except ua.UaStatusCodeError:  # not there yet
        return None


def test_bridge_serves_what_diagnostics_carries(context):
    endpoint = f'opc.tcp://127.0.0.1:{_free_port()}/planetary_monitor/'
    bridge = OpcUaBridge(
        context=context, parameter_overrides=[Parameter('endpoint', value=endpoint)]
    )
    probe = rclpy.create_node('probe', context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(bridge)
    executor.add_node(probe)
    pub = probe.create_publisher(T.DiagnosticArray, DIAGNOSTICS_TOPIC, DIAGNOSTICS_QOS)
    try:
        assert 'anonymous read-only access (loopback endpoint)' in bridge.startup_message
        for level, expected in (('OK', 0), ('ERROR', 2)):
            status = CheckStatus.make(
                'rig2/planetary_monitor: sideband fault', level, 'x', 'rig2', {'sun_rise_db': 1}
            )
            msg = to_diagnostic_array(time.time(), [status], T)
            deadline = time.monotonic() + 20
            got = None
            while time.monotonic() < deadline and got != expected:
                pub.publish(msg)
                executor.spin_once(timeout_sec=0.1)
                got = _read_level(endpoint, 'rig2', 'sideband fault')
            assert got == expected, level
    finally:
        executor.shutdown()
        probe.destroy_node()
        bridge.destroy_node()


def test_default_endpoint_without_credentials_does_not_start(context):
    with pytest.raises(StartupError, match='not the loopback address 127.0.0.1'):
        OpcUaBridge(context=context)


def test_bridge_passes_its_trust_list_to_the_server(context, tmp_path):
    """``trusted_certificates`` reaches the server (the count in the start-up line); a trust
    folder holding a file that is no certificate is one start-up error naming it."""
    trusted = tmp_path / 'trusted'
    trusted.mkdir()

    async def make():
        for who, use, folder in (
            ('server', ExtendedKeyUsageOID.SERVER_AUTH, tmp_path),
            ('scada', ExtendedKeyUsageOID.CLIENT_AUTH, trusted),
        ):
            await setup_self_signed_certificate(
                tmp_path / f'{who}_key.pem',
                folder / f'{who}_cert.der',
                f'urn:planetary_monitor:{who}',
                'localhost',
                [use],
                {'commonName': who},
            )

    asyncio.run(make())
    overrides = [
        Parameter('endpoint', value=f'opc.tcp://127.0.0.1:{_free_port()}/planetary_monitor/'),
        Parameter('certificate', value=str(tmp_path / 'server_cert.der')),
        Parameter('private_key', value=str(tmp_path / 'server_key.pem')),
        Parameter('trusted_certificates', value=str(trusted)),
    ]
    bridge = OpcUaBridge(context=context, parameter_overrides=overrides)
    try:
        assert 'the 1 client certificate(s) of trusted_certificates' in bridge.startup_message
    finally:
        bridge.destroy_node()
    (trusted / 'notes.pem').write_text('ask IT for the historian certificate\n')
    with pytest.raises(StartupError, match=r'notes\.pem is not a certificate'):
        OpcUaBridge(context=context, parameter_overrides=overrides)
