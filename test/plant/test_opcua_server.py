"""The OPC UA server of the diagnostics, with a real asyncua client over loopback: browse,
read, subscribe to a data change when a fault appears, read-only; and the security rules (a
client without credentials is refused on a non-loopback endpoint)."""

from __future__ import annotations

import asyncio
import socket
from datetime import UTC, datetime

import pytest
from asyncua import Client, ua
from asyncua.crypto.cert_gen import setup_self_signed_certificate
from asyncua.crypto.security_policies import SecurityPolicyBasic256Sha256
from cryptography.x509.oid import ExtendedKeyUsageOID

from planetary_monitor.plant.opcua_server import (
    NAMESPACE_URI,
    DiagnosticsServer,
    OpcUaError,
    OpcUaSettings,
    resolve_security,
)
from planetary_monitor.status import CheckStatus

SIDEBAND = 'rig2/planetary_monitor: sideband fault'


def _free_port(host: str) -> int:
    with socket.socket() as s:
        s.bind((host, 0))
        return s.getsockname()[1]


def _status(level, message, rise_db, hardware_id='rig2', name=SIDEBAND):
    return CheckStatus.make(
        name, level, message, hardware_id, {'sun_rise_db': rise_db, 'likely_member': 'sun'}
    )


@pytest.fixture
def local_server():
    endpoint = f'opc.tcp://127.0.0.1:{_free_port("127.0.0.1")}/planetary_monitor/'
    server = DiagnosticsServer(OpcUaSettings(endpoint=endpoint))
    server.start()
    yield server
    server.stop()


def test_browse_read_subscribe_and_read_only(local_server):
    healthy = [
        _status('OK', 'no sideband rise', 0.4),
        CheckStatus.make(
            'rig2/planetary_monitor: vibration level',
            'OK',
            'RMS ok',
            'rig2',
            {'rms': 0.65, 'rise_db': 0.2},
        ),
    ]
    local_server.publish(healthy, 1_740_000_000.0).result(10)

    async def scenario():
        async with Client(local_server.endpoint, timeout=10) as client:
            ns = await client.get_namespace_index(NAMESPACE_URI)
            gearboxes = await client.nodes.objects.get_child([f'{ns}:Gearboxes'])
            names = [(await n.read_browse_name()).Name for n in await gearboxes.get_children()]
            assert names == ['rig2']
            rig2 = await gearboxes.get_child([f'{ns}:rig2'])
            checks = sorted([(await n.read_browse_name()).Name for n in await rig2.get_children()])
            assert checks == ['sideband fault', 'vibration level']
            sideband = await rig2.get_child([f'{ns}:sideband fault'])
            variables = {
                (await n.read_browse_name()).Name: n for n in await sideband.get_children()
            }
            assert set(variables) == {'Level', 'Message', 'Since', 'sun_rise_db'}  # text: no
            level = variables['Level']
            assert await level.read_value() == 0
            assert await level.read_data_type_as_variant_type() == ua.VariantType.Int32
            assert await variables['Message'].read_value() == 'no sideband rise'
            assert await variables['sun_rise_db'].read_value() == pytest.approx(0.4)
            since = await variables['Since'].read_value()
            assert since.replace(tzinfo=UTC) == datetime.fromtimestamp(1_740_000_000.0, tz=UTC)
            # read-only for clients
            with pytest.raises(ua.UaStatusCodeError):
                await level.write_value(ua.Variant(2, ua.VariantType.Int32))
            # a fault appears: the subscribed Level changes to ERROR
            changes: asyncio.Queue = asyncio.Queue()

            class Handler:
                def datachange_notification(self, node, value, data):
                    changes.put_nowait(value)

            sub = await client.create_subscription(50, Handler())
            await sub.subscribe_data_change(level)
            assert await asyncio.wait_for(changes.get(), 10) == 0  # the initial value
            local_server.publish([_status('ERROR', 'sun fault suspected', 26.0)], 1_740_000_060.0)
            assert await asyncio.wait_for(changes.get(), 10) == 2
            assert await variables['Message'].read_value() == 'sun fault suspected'
            assert await variables['sun_rise_db'].read_value() == pytest.approx(26.0)
            since = await variables['Since'].read_value()
            assert since.replace(tzinfo=UTC).timestamp() == 1_740_000_060.0
            # a new gearbox appears live, under its own hardware_id
            local_server.publish(
                [_status('OK', 'fine', 0.1, 'rig1', 'rig1/planetary_monitor: sideband fault')]
            ).result(10)
            names = sorted(
                [(await n.read_browse_name()).Name for n in await gearboxes.get_children()]
            )
            assert names == ['rig1', 'rig2']
            node = client.get_node(ua.NodeId('Gearboxes/rig1/sideband fault/Level', ns))
            assert await node.read_value() == 0
            await sub.delete()

    asyncio.run(scenario())


@pytest.fixture(scope='module')
def certificates(tmp_path_factory):
    folder = tmp_path_factory.mktemp('pki')

    async def make():
        for who, use in (
            ('server', ExtendedKeyUsageOID.SERVER_AUTH),
            ('client', ExtendedKeyUsageOID.CLIENT_AUTH),
        ):
            await setup_self_signed_certificate(
                folder / f'{who}_key.pem',
                folder / f'{who}_cert.der',
                f'urn:planetary_monitor:{who}',
                'localhost',
                [use],
                {'commonName': f'planetary_monitor test {who}'},
            )

    asyncio.run(make())
    return folder


def test_security_rules():
    # loopback: anonymous, no security
    sec = resolve_security(OpcUaSettings(endpoint='opc.tcp://127.0.0.1:4840/x/'))
    assert sec.anonymous and sec.policies == (ua.SecurityPolicyType.NoSecurity,)
    # any other address, the default 0.0.0.0 and other 127.x included: credentials needed
    for host in ('0.0.0.0', '127.0.0.2', '10.1.2.3'):
        with pytest.raises(OpcUaError, match='not the loopback address 127.0.0.1'):
            resolve_security(OpcUaSettings(endpoint=f'opc.tcp://{host}:4840/x/'))
    opened = resolve_security(
        OpcUaSettings(endpoint='opc.tcp://0.0.0.0:4840/x/', allow_anonymous=True)
    )
    assert opened.anonymous and 'allow_anonymous' in opened.summary
    with pytest.raises(OpcUaError, match='together'):
        resolve_security(OpcUaSettings(endpoint='opc.tcp://0.0.0.0:4840/x/', user='u'))
    with pytest.raises(OpcUaError, match='expected opc.tcp'):
        resolve_security(OpcUaSettings(endpoint='http://127.0.0.1:4840/'))


def test_non_loopback_endpoint_refuses_clients_without_credentials(certificates):
    """127.0.0.2 is not the loopback endpoint 127.0.0.1 (module docstring): the server
    offers Basic256Sha256 sign-and-encrypt only and needs the user and password."""
    host = '127.0.0.2'
    endpoint = f'opc.tcp://{host}:{_free_port(host)}/planetary_monitor/'
    server = DiagnosticsServer(
        OpcUaSettings(
            endpoint=endpoint,
            certificate=str(certificates / 'server_cert.der'),
            private_key=str(certificates / 'server_key.pem'),
            user='scada',
            password='s3cret-Pa55',
        )
    )
    assert not server.security.anonymous
    server.start()
    server.publish([_status('WARN', 'rising', 7.0)]).result(10)

    async def secure_client(user=None, password=None):
        client = Client(endpoint, timeout=10)
        client.application_uri = 'urn:planetary_monitor:client'
        await client.set_security(
            SecurityPolicyBasic256Sha256,
            str(certificates / 'client_cert.der'),
            str(certificates / 'client_key.pem'),
            server_certificate=str(certificates / 'server_cert.der'),
            mode=ua.MessageSecurityMode.SignAndEncrypt,
        )
        if user:
            client.set_user(user)
            client.set_password(password)
        return client

    async def scenario():
        # no security, anonymous: refused
        with pytest.raises(Exception) as refused:
            async with Client(endpoint, timeout=10) as client:
                await client.nodes.objects.get_children()
        assert not isinstance(refused.value, AssertionError)
        # secured channel but anonymous, or a wrong password: refused
        for user, password in ((None, None), ('scada', 'wrong')):
            client = await secure_client(user, password)
            with pytest.raises(Exception) as refused:
                async with client:
                    await client.nodes.objects.get_children()
            assert not isinstance(refused.value, AssertionError)
        # secured, with the account: reads the status
        client = await secure_client('scada', 's3cret-Pa55')
        async with client:
            ns = await client.get_namespace_index(NAMESPACE_URI)
            level = client.get_node(ua.NodeId('Gearboxes/rig2/sideband fault/Level', ns))
            assert await level.read_value() == 1

    try:
        asyncio.run(scenario())
    finally:
        server.stop()


def test_a_port_in_use_is_one_clear_error():
    with socket.socket() as s:
        s.bind(('127.0.0.1', 0))
        s.listen()
        port = s.getsockname()[1]
        server = DiagnosticsServer(
            OpcUaSettings(endpoint=f'opc.tcp://127.0.0.1:{port}/planetary_monitor/')
        )
        with pytest.raises(OpcUaError, match='cannot start the server'):
            server.start()
