"""The diagnostics as an OPC UA server (IEC 62541), for SCADA, historians and CMS (ROS-free).

:class:`DiagnosticsServer` serves, in namespace ``urn:planetary_monitor``::

    Objects/
      Gearboxes/
        <hardware_id>/                 one object per monitored gearbox
          <check>/                     one object per check (short name, e.g. "sideband fault")
            Level     Int32            0 OK, 1 WARN, 2 ERROR, 3 STALE
            Message   String
            Since     DateTime         since when the check has had this level (UTC)
            <key>     Double           one per numeric key/value of the status

A gearbox, check or key that appears later is added live. NodeIds are stable strings
(``ns=<urn:planetary_monitor>;s=Gearboxes/<hardware_id>/<check>/<name>``) that a SCADA tag
list can name. Every variable is read-only for clients (AccessLevel CurrentRead); clients may
browse, read and subscribe.

Security (:func:`resolve_security`): on the loopback endpoint (host ``127.0.0.1``,
``localhost`` or ``::1``), anonymous read-only clients are accepted without security. On any
other address (including other 127.x.y.z addresses and ``0.0.0.0``) the server offers only
the ``Basic256Sha256`` policy in ``SignAndEncrypt`` mode, with the server certificate and
private key given, and accepts only the configured user name and password, unless
``allow_anonymous`` is set explicitly (then an unsecured anonymous endpoint is offered too).
``trusted_certificates``: a folder of client certificates (DER or PEM); when given, a client
may open a secure channel only with a certificate that is one of them (compared byte for byte:
a certificate is trusted itself, not through the CA that issued it); any other is refused
while the channel opens, before a session exists. Unsecured anonymous clients of the loopback
endpoint (or of ``allow_anonymous``) present no certificate and are not affected.

The server runs its own asyncio loop in a thread: :meth:`DiagnosticsServer.start`,
:meth:`DiagnosticsServer.publish` (thread-safe, from any thread, e.g. a ROS callback) and
:meth:`DiagnosticsServer.stop`.
"""

from __future__ import annotations

import asyncio
import dataclasses
import hashlib
import hmac
import ipaddress
import logging
import math
import threading
from collections.abc import Iterable
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from urllib.parse import urlparse

from asyncua import Server, ua
from asyncua.crypto.permission_rules import User, UserRole
from asyncua.crypto.security_policies import SecurityPolicyNone
from asyncua.crypto.validator import CertificateValidator, CertificateValidatorOptions
from cryptography import x509
from cryptography.hazmat.primitives import serialization

from planetary_monitor.errors import OpcUaError
from planetary_monitor.status import CheckStatus, Level

__all__ = [
    'DEFAULT_ENDPOINT',
    'NAMESPACE_URI',
    'OpcUaError',
    'OpcUaSettings',
    'Security',
    'resolve_security',
    'is_local_host',
    'load_trusted_certificates',
    'DiagnosticsServer',
]

DEFAULT_ENDPOINT = 'opc.tcp://0.0.0.0:4840/planetary_monitor/'
NAMESPACE_URI = 'urn:planetary_monitor'
#: Hosts that count as "the loopback endpoint" (anonymous, unsecured access allowed).
LOCAL_HOSTS = ('127.0.0.1', 'localhost', '::1')

_log = logging.getLogger('planetary_monitor.opcua')


@dataclass(frozen=True)
class OpcUaSettings:
    """Configuration of :class:`DiagnosticsServer` (the ``opcua_bridge`` node's parameters).

    Attributes
    ----------
    endpoint : str
        ``opc.tcp://host:port/path``; the host an IP address of this machine or
        ``localhost`` (port 4840 when omitted).
    certificate : str
        Server certificate file (DER or PEM); '' for none.
    private_key : str
        Its private key file (PEM); '' for none.
    user, password : str
        The one account clients log in with on a secured endpoint.
    allow_anonymous : bool
        Accept anonymous unsecured clients on a non-loopback endpoint.
    trusted_certificates : str
        Folder of client certificates allowed to connect ('' = any).
    """

    endpoint: str = DEFAULT_ENDPOINT
    certificate: str = ''
    private_key: str = ''
    user: str = ''
    password: str = ''
    allow_anonymous: bool = False
    trusted_certificates: str = ''


@dataclass(frozen=True)
class Security:
    """What the server offers: the policies, the identity tokens, and why.

    Attributes
    ----------
    policies : tuple of asyncua.ua.SecurityPolicyType
        The security policies of the endpoint.
    tokens : tuple of type
        The accepted identity token classes (anonymous, user name).
    anonymous : bool
        Whether anonymous clients are accepted.
    summary : str
        One line for the log, e.g. ``Basic256Sha256 sign and encrypt, user 'scada'``.
    """

    policies: tuple[ua.SecurityPolicyType, ...]
    tokens: tuple[type, ...]
    anonymous: bool
    summary: str


def is_local_host(host: str) -> bool:
    """True for the loopback endpoint hosts of :data:`LOCAL_HOSTS` (not for 127.0.0.2).

    Parameters
    ----------
    host : str
        A host name or address (case-insensitive).

    Returns
    -------
    bool
        Whether it is ``127.0.0.1``, ``localhost`` or ``::1``.
    """
    return host.lower() in LOCAL_HOSTS


def _host_port(endpoint: str) -> tuple[str, int]:
    url = urlparse(endpoint)
    if url.scheme != 'opc.tcp' or not url.hostname:
        raise OpcUaError(f'endpoint {endpoint!r}: expected opc.tcp://HOST:PORT/PATH')
    try:
        port = url.port or 4840
    except ValueError:
        raise OpcUaError(f'endpoint {endpoint!r}: bad port') from None
    host = url.hostname
    if host != 'localhost':
        try:
            ipaddress.ip_address(host)
        except ValueError:
            raise OpcUaError(
                f'endpoint {endpoint!r}: the host must be an IP address of this machine '
                '(or localhost), e.g. 0.0.0.0 for every interface'
            ) from None
    return host, port


def resolve_security(settings: OpcUaSettings) -> Security:
    """The security the endpoint gets (see the module docstring).

    Parameters
    ----------
    settings : OpcUaSettings
        The endpoint, certificate, key, account and anonymous setting.

    Returns
    -------
    Security
        Policies and tokens to offer.

    Raises
    ------
    OpcUaError
        a non-loopback endpoint without certificate, key, user and password
        and without ``allow_anonymous``; a certificate without its key (or the reverse);
        a user without a password; a certificate, key or trust folder that does not exist;
        an endpoint that is not ``opc.tcp://HOST:PORT/PATH`` with an IP address or
        ``localhost``.
    """
    host, _ = _host_port(settings.endpoint)
    has_cert = bool(settings.certificate or settings.private_key)
    if has_cert and not (settings.certificate and settings.private_key):
        raise OpcUaError('certificate and private_key must be given together')
    if bool(settings.user) != bool(settings.password):
        raise OpcUaError('user and password must be given together')
    for name in ('certificate', 'private_key'):
        path = getattr(settings, name)
        if path and not Path(path).is_file():
            raise OpcUaError(f'{name} {path}: no such file')
    if settings.trusted_certificates and not Path(settings.trusted_certificates).is_dir():
        raise OpcUaError(f'trusted_certificates {settings.trusted_certificates}: no such folder')
    if settings.trusted_certificates and not has_cert:
        raise OpcUaError(
            'trusted_certificates restricts the secure channels: it needs certificate and '
            'private_key (without them the server offers no secure channel)'
        )
    secure = ua.SecurityPolicyType.Basic256Sha256_SignAndEncrypt
    open_ = ua.SecurityPolicyType.NoSecurity
    if is_local_host(host) or settings.allow_anonymous:
        policies = (open_, secure) if has_cert else (open_,)
        tokens = (ua.AnonymousIdentityToken,)
        if settings.user:
            tokens += (ua.UserNameIdentityToken,)
        why = 'loopback endpoint' if is_local_host(host) else 'allow_anonymous is set'
        return Security(policies, tokens, True, f'anonymous read-only access ({why})')
    if not (has_cert and settings.user):
        raise OpcUaError(
            f'endpoint {settings.endpoint} is not the loopback address 127.0.0.1: set '
            'certificate, private_key, user and password (Basic256Sha256, sign and encrypt), '
            'or allow_anonymous:=true to serve anonymous clients without security'
        )
    return Security(
        (secure,),
        (ua.UserNameIdentityToken,),
        False,
        f'Basic256Sha256 sign and encrypt, user {settings.user!r}',
    )


#: File name endings of the certificates :func:`load_trusted_certificates` reads.
CERTIFICATE_SUFFIXES = ('.der', '.cer', '.crt', '.pem')


def load_trusted_certificates(folder: str | Path) -> frozenset[bytes]:
    """The client certificates of a ``trusted_certificates`` folder, as DER bytes.

    Parameters
    ----------
    folder : str or pathlib.Path
        A folder; its files ending in one of :data:`CERTIFICATE_SUFFIXES` are read (not its
        sub-folders), a PEM file may hold several certificates.

    Returns
    -------
    frozenset of bytes
        The DER encoding of every certificate found (empty: no client is trusted).

    Raises
    ------
    OpcUaError
        The folder does not exist, or one of its certificate files is not a certificate.
    """
    folder = Path(folder)
    if not folder.is_dir():
        raise OpcUaError(f'trusted_certificates {folder}: no such folder')
    trusted = set()
    for path in sorted(folder.iterdir()):
        if not path.is_file() or path.suffix.lower() not in CERTIFICATE_SUFFIXES:
            continue
        data = path.read_bytes()
        try:
            if data.lstrip().startswith(b'-----BEGIN'):
                certs = x509.load_pem_x509_certificates(data)
            else:
                certs = [x509.load_der_x509_certificate(data)]
        except ValueError as exc:
            raise OpcUaError(
                f'trusted_certificates: {path} is not a certificate (DER or PEM): '
                + ' '.join(str(exc).split())
            ) from None
        trusted.update(c.public_bytes(serialization.Encoding.DER) for c in certs)
    return frozenset(trusted)


def _describe(der: bytes) -> str:
    """Subject and SHA-1 thumbprint of a DER certificate, for the log."""
    thumbprint = hashlib.sha1(der).hexdigest()  # noqa: S324 - the OPC UA thumbprint, not security
    try:
        subject = x509.load_der_x509_certificate(der).subject.rfc4514_string()
    except ValueError:
        subject = 'unreadable certificate'
    return f'{subject} (SHA-1 thumbprint {thumbprint})'


class _TrustedChannels:
    """A server-side security policy factory of asyncua that opens a secure channel only for
    a client certificate of the trust list (asyncua's own ``certificate_validator`` only sees
    the certificate a client names in CreateSession, after the channel is open, and not at
    all when the client names none)."""

    def __init__(self, factory, trusted: frozenset[bytes]):
        self._factory = factory
        self._trusted = trusted

    def matches(self, uri, mode=None):
        return self._factory.matches(uri, mode)

    def create(self, peer_certificate):
        der = bytes(peer_certificate or b'')
        if der not in self._trusted:
            _log.warning(
                'OPC UA secure channel refused: client certificate %s is not in '
                'trusted_certificates',
                _describe(der) if der else '(none)',
            )
            # asyncua closes the connection on this error while the channel opens
            raise ua.uaerrors.BadUserAccessDenied
        return self._factory.create(peer_certificate)


class _Server(Server):
    """asyncua's server, whose secure channels check the trust list when one is set."""

    trusted: frozenset[bytes] | None = None

    async def _setup_server_nodes(self) -> None:
        await super()._setup_server_nodes()
        if self.trusted is not None:
            self._policies[:] = [
                p if p.cls is SecurityPolicyNone else _TrustedChannels(p, self.trusted)
                for p in self._policies
            ]


class _Users:
    """asyncua user manager: the configured account, and anonymous where allowed; every
    accepted client is a plain user (read, browse, subscribe; the variables are read-only)."""

    def __init__(self, settings: OpcUaSettings, anonymous: bool):
        self._user = settings.user
        self._password = settings.password
        self._anonymous = anonymous

    def get_user(self, iserver, username=None, password=None, certificate=None):
        if username is None and password is None:
            return User(role=UserRole.User, name='anonymous') if self._anonymous else None
        if (
            self._user
            and hmac.compare_digest(str(username), self._user)
            and hmac.compare_digest(str(password or ''), self._password)
        ):
            return User(role=UserRole.User, name=self._user)
        return None


def _short(name: str) -> str:
    return name.split(': ', 1)[1] if ': ' in name else name


def _number(text: str) -> float | None:
    try:
        value = float(text)
    except ValueError:
        return None
    return value


class _Check:
    def __init__(self, node, variables: dict, level: Level, since: datetime):
        self.node = node
        self.variables = variables  # name -> (node, last value)
        self.level = level
        self.since = since


class DiagnosticsServer:
    """The OPC UA server of the diagnostics (see the module docstring).

    Parameters
    ----------
    settings : OpcUaSettings
        Endpoint and security.

    Raises
    ------
    OpcUaError
        For settings :func:`resolve_security` refuses.
    """

    def __init__(self, settings: OpcUaSettings):
        self.settings = settings
        security = resolve_security(settings)
        self._trusted = None
        if settings.trusted_certificates:
            self._trusted = load_trusted_certificates(settings.trusted_certificates)
            security = dataclasses.replace(
                security,
                summary=f'{security.summary}; secure channels only for the '
                f'{len(self._trusted)} client certificate(s) of trusted_certificates',
            )
        self.security = security
        self._loop: asyncio.AbstractEventLoop | None = None
        self._thread: threading.Thread | None = None
        self._server: Server | None = None
        self._ns = 0
        self._root = None
        self._gearboxes: dict[str, object] = {}
        self._checks: dict[tuple[str, str], _Check] = {}
        self._stopped = threading.Event()

    # ------------------------------------------------------------------ lifecycle
    def start(self, timeout: float = 30.0) -> None:
        """Start the server on its own thread; returns when it listens.

        Parameters
        ----------
        timeout : float, optional
            How long to wait for it to listen [s].

        Raises
        ------
        OpcUaError
            it could not start (port in use, bad certificate, ...).
        """
        ready = threading.Event()
        failure: list[str] = []
        self._loop = asyncio.new_event_loop()

        def run():
            asyncio.set_event_loop(self._loop)
            try:
                self._loop.run_until_complete(self._start())
            except Exception as exc:  # noqa: BLE001 - reported as one line to start()
                failure.append(' '.join(str(exc).split()) or type(exc).__name__)
                ready.set()
                self._loop.close()
                return
            ready.set()
            try:
                self._loop.run_forever()
            finally:
                self._loop.run_until_complete(self._server.stop())
                self._loop.close()
                self._stopped.set()

        self._thread = threading.Thread(target=run, name='opcua-server', daemon=True)
        self._thread.start()
        if not ready.wait(timeout):
            raise OpcUaError(f'{self.settings.endpoint}: the server did not start in {timeout} s')
        if failure:
            raise OpcUaError(f'{self.settings.endpoint}: cannot start the server ({failure[0]})')

    async def _start(self) -> None:
        s = self.settings
        server = _Server(user_manager=_Users(s, self.security.anonymous))
        server.trusted = self._trusted
        await server.init()
        server.set_endpoint(s.endpoint)
        server.set_server_name('planetary_monitor diagnostics')
        await server.set_application_uri(f'{NAMESPACE_URI}:server')
        server.set_security_policy(list(self.security.policies))
        server.set_identity_tokens(list(self.security.tokens))
        if s.certificate:
            await server.load_certificate(s.certificate)
            await server.load_private_key(s.private_key)
        if self._trusted is not None:
            # the channel itself is checked against the trust list (_TrustedChannels); the
            # certificate a client names in CreateSession must be in its validity period and
            # carry the client's application URI
            server.set_certificate_validator(
                CertificateValidator(CertificateValidatorOptions.BASIC_VALIDATION)
            )
        self._ns = await server.register_namespace(NAMESPACE_URI)
        self._root = await server.nodes.objects.add_folder(
            ua.NodeId('Gearboxes', self._ns), ua.QualifiedName('Gearboxes', self._ns)
        )
        await server.start()
        self._server = server

    def stop(self, timeout: float = 10.0) -> None:
        """Stop the server and its thread (idempotent).

        Parameters
        ----------
        timeout : float, optional
            How long to wait for the thread to end [s].
        """
        if self._loop is None or self._thread is None:
            return
        if self._loop.is_running():
            self._loop.call_soon_threadsafe(self._loop.stop)
            self._thread.join(timeout)
        self._loop = None

    # ------------------------------------------------------------------ updates
    def publish(self, statuses: Iterable[CheckStatus], stamp_s: float | None = None):
        """Apply a batch of statuses (one ``DiagnosticArray``) from any thread.

        Parameters
        ----------
        statuses : iterable of CheckStatus
            The statuses of one array.
        stamp_s : float, optional
            Their time [s since the epoch] (default now): the ``SourceTimestamp`` of the
            values written and the ``Since`` of a level change.

        Returns
        -------
        concurrent.futures.Future
            Completes once the address space holds them.

        Raises
        ------
        OpcUaError
            If the server is not running.
        """
        if self._loop is None or not self._loop.is_running():
            raise OpcUaError('the OPC UA server is not running')
        stamp = (
            datetime.fromtimestamp(stamp_s, tz=UTC) if stamp_s is not None else datetime.now(UTC)
        )
        return asyncio.run_coroutine_threadsafe(self.apply(list(statuses), stamp), self._loop)

    async def apply(self, statuses: list[CheckStatus], stamp: datetime) -> None:
        """Write the statuses into the address space (a coroutine, on the server's loop).

        Gearboxes, checks and numeric keys seen for the first time are added; a value is
        written only when it changed.

        Parameters
        ----------
        statuses : list of CheckStatus
            The statuses.
        stamp : datetime
            Their time (UTC): ``SourceTimestamp`` and ``Since``.
        """
        for status in statuses:
            await self._apply_one(status, stamp)

    async def _apply_one(self, status: CheckStatus, stamp: datetime) -> None:
        hardware_id = status.hardware_id or status.name.split(': ', 1)[0]
        check = _short(status.name)
        gearbox = self._gearboxes.get(hardware_id)
        if gearbox is None:
            gearbox = await self._root.add_object(
                ua.NodeId(f'Gearboxes/{hardware_id}', self._ns),
                ua.QualifiedName(hardware_id, self._ns),
            )
            self._gearboxes[hardware_id] = gearbox
        key = (hardware_id, check)
        entry = self._checks.get(key)
        if entry is None:
            node = await gearbox.add_object(
                ua.NodeId(f'Gearboxes/{hardware_id}/{check}', self._ns),
                ua.QualifiedName(check, self._ns),
            )
            entry = _Check(node, {}, status.level, stamp)
            self._checks[key] = entry
        elif status.level != entry.level:
            entry.level, entry.since = status.level, stamp
        values = {
            'Level': (int(status.level), ua.VariantType.Int32),
            'Message': (status.message, ua.VariantType.String),
            'Since': (entry.since, ua.VariantType.DateTime),
        }
        for k, text in status.values:
            number = _number(text)
            if number is not None and k not in values:
                values[k] = (number, ua.VariantType.Double)
        for name, (value, vtype) in values.items():
            known = entry.variables.get(name)
            if known is None:
                var = await entry.node.add_variable(
                    ua.NodeId(f'Gearboxes/{hardware_id}/{check}/{name}', self._ns),
                    ua.QualifiedName(name, self._ns),
                    ua.Variant(value, vtype),
                    varianttype=vtype,
                )
                entry.variables[name] = [var, value]
            elif known[1] != value and not (
                isinstance(value, float) and math.isnan(value) and math.isnan(known[1])
            ):
                await known[0].write_value(
                    ua.DataValue(ua.Variant(value, vtype), SourceTimestamp=stamp)
                )
                known[1] = value

    # ------------------------------------------------------------------ introspection
    @property
    def endpoint(self) -> str:
        """The configured endpoint URL."""
        return self.settings.endpoint
