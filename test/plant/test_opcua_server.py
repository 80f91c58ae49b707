"""The OPC UA server of the diagnostics, with a real asyncua client over loopback: browse,
read, subscribe to a data change when a fault appears, read-only; and the security rules (a
client without credentials is refused on a non-loopback endpoint, a client certificate not in
``trusted_certificates`` cannot open a secure channel)."""

from __future__ import annotations

import asyncio
import dataclasses
import hashlib
import logging
import socket
from datetime import UTC, datetime

import pytest
from asyncua import Client, ua
from asyncua.crypto.cert_gen import setup_self_signed_certificate
from asyncua.crypto.security_policies import SecurityPolicyBasic256Sha256
from cryptography import x509
from cryptography.hazmat.primitives import serialization
from cryptography.x509.oid import ExtendedKeyUsageOID

from planetary_monitor.plant.opcua_server import (
    NAMESPACE_URI,
    DiagnosticsServer,
    OpcUaError,
    OpcUaSettings,
    load_trusted_certificates,
    resolve_security,
)
from planetary_monitor.status import CheckStatus

SIDEBAND = 'rig2/planetary_monitor: sideband fault'
SIDEBAND_NODE = 'Gearboxes/rig2/sideband fault'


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
            ('intruder', ExtendedKeyUsageOID.CLIENT_AUTH),  # a second, untrusted client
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


def _plant_server(certificates, **settings) -> DiagnosticsServer:
    """A server as on a plant network (docs/plant.md): not the loopback address (127.0.0.2),
    Basic256Sha256 sign-and-encrypt with the server certificate, user ``scada``."""
    host = '127.0.0.2'
    return DiagnosticsServer(
        OpcUaSettings(
            endpoint=f'opc.tcp://{host}:{_free_port(host)}/planetary_monitor/',
            certificate=str(certificates / 'server_cert.der'),
            private_key=str(certificates / 'server_key.pem'),
            user='scada',
            password='s3cret-Pa55',
            **settings,
        )
    )


async def _secure_client(endpoint, certificates, who, user=None, password=None):
    """A Basic256Sha256 SignAndEncrypt client presenting ``<who>_cert.der``."""
    client = Client(endpoint, timeout=10)
    client.application_uri = f'urn:planetary_monitor:{who}'
    await client.set_security(
        SecurityPolicyBasic256Sha256,
        str(certificates / f'{who}_cert.der'),
        str(certificates / f'{who}_key.pem'),
        server_certificate=str(certificates / 'server_cert.der'),
        mode=ua.MessageSecurityMode.SignAndEncrypt,
    )
    if user:
        client.set_user(user)
        client.set_password(password)
    return client


async def _sideband_level(client) -> int:
    """rig2's sideband-fault Level, read by its stable NodeId."""
    ns = await client.get_namespace_index(NAMESPACE_URI)
    return await client.get_node(ua.NodeId(f'{SIDEBAND_NODE}/Level', ns)).read_value()


def test_non_loopback_endpoint_refuses_clients_without_credentials(certificates):
    """127.0.0.2 is not the loopback endpoint 127.0.0.1 (module docstring): the server
    offers Basic256Sha256 sign-and-encrypt only and needs the user and password."""
    server = _plant_server(certificates)
    endpoint = server.endpoint
    assert not server.security.anonymous
    server.start()
    server.publish([_status('WARN', 'rising', 7.0)]).result(10)

    async def secure_client(user=None, password=None):
        return await _secure_client(endpoint, certificates, 'client', user, password)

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
            assert await _sideband_level(client) == 1

    try:
        asyncio.run(scenario())
    finally:
        server.stop()


def test_trusted_certificates_admit_only_the_listed_client(certificates, tmp_path, caplog):
    """With ``trusted_certificates`` holding client certificate A (as PEM, beside a file that
    is no certificate), a client presenting A opens a secure channel and reads; a client
    presenting another certificate B is refused while its channel opens, even with the right
    user and password (the plant-network endpoint, as docs/plant.md configures it)."""
    trusted = tmp_path / 'trusted'
    trusted.mkdir()
    der = (certificates / 'client_cert.der').read_bytes()
    pem = x509.load_der_x509_certificate(der).public_bytes(serialization.Encoding.PEM)
    (trusted / 'scada_client.pem').write_bytes(pem)
    (trusted / 'README.txt').write_text('client certificates of the SCADA gateway\n')
    server = _plant_server(certificates, trusted_certificates=str(trusted))
    endpoint = server.endpoint
    assert 'the 1 client certificate(s) of trusted_certificates' in server.security.summary
    server.start()
    server.publish([_status('ERROR', 'sun fault suspected', 26.0)]).result(10)
    intruder = (certificates / 'intruder_cert.der').read_bytes()
    thumbprint = hashlib.sha1(intruder).hexdigest()  # noqa: S324 - how OPC UA names a cert

    async def scenario():
        client = await _secure_client(endpoint, certificates, 'client', 'scada', 's3cret-Pa55')
        async with client:
            ns = await client.get_namespace_index(NAMESPACE_URI)
            assert await _sideband_level(client) == 2
            message = client.get_node(ua.NodeId(f'{SIDEBAND_NODE}/Message', ns))
            assert await message.read_value() == 'sun fault suspected'
        with caplog.at_level(logging.WARNING, logger='planetary_monitor.opcua'):
            client = await _secure_client(
                endpoint, certificates, 'intruder', 'scada', 's3cret-Pa55'
            )
            with pytest.raises((ConnectionError, ua.UaError, TimeoutError)):
                async with client:
                    await client.nodes.objects.get_children()
        refusals = [r.getMessage() for r in caplog.records if 'refused' in r.getMessage()]
        assert len(refusals) == 1 and thumbprint in refusals[0], refusals
        # the trusted client still gets in after the refusal
        client = await _secure_client(endpoint, certificates, 'client', 'scada', 's3cret-Pa55')
        async with client:
            assert await _sideband_level(client) == 2

    try:
        asyncio.run(scenario())
    finally:
        server.stop()


def test_trusted_certificates_bad_input_is_one_clear_error(certificates, tmp_path):
    folder = tmp_path / 'trusted'
    folder.mkdir()
    (folder / 'broken.der').write_bytes(b'not a certificate')
    settings = OpcUaSettings(
        endpoint='opc.tcp://127.0.0.1:4840/x/',
        certificate=str(certificates / 'server_cert.der'),
        private_key=str(certificates / 'server_key.pem'),
        trusted_certificates=str(folder),
    )
    with pytest.raises(OpcUaError, match=r'broken\.der is not a certificate'):
        DiagnosticsServer(settings)
    with pytest.raises(OpcUaError, match='no such folder'):
        DiagnosticsServer(
            dataclasses.replace(settings, trusted_certificates=str(tmp_path / 'missing'))
        )
    # a trust list without a server certificate would restrict nothing: refused
    with pytest.raises(OpcUaError, match='needs certificate and private_key'):
        resolve_security(
            OpcUaSettings(endpoint='opc.tcp://127.0.0.1:4840/x/', trusted_certificates=str(folder))
        )
    (folder / 'broken.der').unlink()
    assert load_trusted_certificates(folder) == frozenset()  # nobody trusted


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
