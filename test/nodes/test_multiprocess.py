"""The INSTALLED executables (colcon build) as separate processes over DDS on loopback.

A test subscriber (rclpy in this process) reads ``/diagnostics``. Every run uses its own
``ROS_DOMAIN_ID`` (from the pid) so that parallel runs do not hear each other; children are
always stopped (SIGINT, then kill) and must exit cleanly.
"""

from __future__ import annotations

import asyncio
import math
import os
import signal
import socket
import subprocess
import time

import pytest

os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
os.environ.pop('ROS_LOCALHOST_ONLY', None)

import rclpy  # noqa: E402
from asyncua import Client, ua  # noqa: E402
from rclpy.context import Context  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from ros_install import installed_env  # noqa: E402

from planetary_monitor.io.wire_format import from_diagnostic_array, rclpy_types  # noqa: E402
from planetary_monitor.monitoring.config import CHECK_NAMES  # noqa: E402
from planetary_monitor.nodes.qos import DIAGNOSTICS_QOS  # noqa: E402
from planetary_monitor.plant.opcua_server import NAMESPACE_URI  # noqa: E402
from planetary_monitor.status import Level  # noqa: E402

DOMAIN_ID = 1 + (os.getpid() + 66) % 100
#: Extra time for the children to start: an installed (colcon) copy compiles its numba
#: kernels on first use, which takes long on a loaded machine; a test's own timeout counts
#: from when every child has logged that it started.
STARTUP_ALLOWANCE_S = 180.0
FAST = [
    '-p',
    'sample_rate_hz:=5120.0',
    '-p',
    'window_s:=1.0',
    '-p',
    'overlap:=0.5',
    '-p',
    'publish_rate_hz:=4.0',
]

#: The DAQ source whose mesh tones are for 1600 rpm while it reports 1500 rpm.
SPEED_MISMATCH_DAQ = [
    '-p',
    'source:=daq',
    '-p',
    'daq_speed_rpm:=1500.0',
    '-p',
    'daq_fake_rpm:=1600.0',
]


class Children:
    def __init__(self, install, workdir):
        self.install = install
        self.workdir = workdir
        self.procs: list[tuple[str, subprocess.Popen, object]] = []
        self.env = installed_env(install)
        self.env.pop('ROS_LOCALHOST_ONLY', None)
        self.env.update(
            ROS_DOMAIN_ID=str(DOMAIN_ID),
            ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
            PYTHONUNBUFFERED='1',
        )
        self.config = install / 'planetary_monitor' / 'share' / 'planetary_monitor' / 'config'

    def start(self, exe, *args, name=None):
        """Start an installed executable; ``name`` tells two copies apart (logs, codes)."""
        name = name or exe
        path = self.install / 'planetary_monitor' / 'lib' / 'planetary_monitor' / exe
        log = open(self.workdir / f'{name}.log', 'w')
        cmd = [str(path), '--ros-args', '--params-file', str(self.config / 'monitor.yaml'), *args]
        proc = subprocess.Popen(
            cmd, env=self.env, cwd=self.workdir, stdout=log, stderr=subprocess.STDOUT
        )
        self.procs.append((name, proc, log))
        return proc

    def logs(self):
        return '\n'.join(
            f'--- {exe} (rc {p.poll()}):\n' + (self.workdir / f'{exe}.log').read_text()
            for exe, p, _ in self.procs
        )

    def started(self) -> bool:
        """Every child has logged its start-up line (its nodes are made)."""
        return all(
            '[INFO]' in (self.workdir / f'{name}.log').read_text() for name, _, _ in self.procs
        )

    def assert_running(self):
        dead = [exe for exe, p, _ in self.procs if p.poll() is not None]
        assert not dead, f'{dead} exited early\n{self.logs()}'

    def stop(self):
        """SIGINT every child, then kill what is left; returns {exe: returncode}."""
        for _, proc, _ in self.procs:
            if proc.poll() is None:
                proc.send_signal(signal.SIGINT)
        codes = {}
        deadline = time.monotonic() + 10.0
        for exe, proc, log in self.procs:
            try:
                proc.wait(timeout=max(0.1, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait(timeout=10)
            codes[exe] = proc.returncode
            log.close()
        return codes


@pytest.fixture
def children(colcon_install, tmp_path):
    c = Children(colcon_install, tmp_path)
    try:
        yield c
    finally:
        c.stop()


@pytest.fixture
def diagnostics():
    ctx = Context()
    rclpy.init(context=ctx, domain_id=DOMAIN_ID)
    node = rclpy.create_node('diagnostics_listener', context=ctx)
    executor = SingleThreadedExecutor(context=ctx)
    executor.add_node(node)
    received = []
    node.create_subscription(
        rclpy_types().DiagnosticArray,
        '/diagnostics',
        lambda m: received.append(from_diagnostic_array(m)),
        DIAGNOSTICS_QOS,
    )

    def wait_for(condition, children, timeout, latest=None, history=None):
        """Spin until ``condition(latest(received))``; ``timeout`` counts from the children's
        start-up (see STARTUP_ALLOWANCE_S)."""
        latest = latest or _latest
        end = time.monotonic() + timeout + STARTUP_ALLOWANCE_S
        started = False
        while time.monotonic() < end:
            if not started and children.started():
                started = True
                end = min(end, time.monotonic() + timeout)
            executor.spin_once(timeout_sec=0.1)
            if history is not None:
                history.extend(received[len(history) :])  # every array so far, for the caller
            if received and condition(latest(received)):
                return latest(received)
            children.assert_running()
        pytest.fail(
            f'timed out; last statuses: {_latest(received) if received else None}\n'
            f'{children.logs()}'
        )

    try:
        yield wait_for
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown(context=ctx)


def _latest(received):
    """The newest status of every name (the simulator publishes its own on /diagnostics)."""
    return {s.name: s for _, statuses in received for s in statuses}


def _latest_by_name(received):
    """The newest status of every name, over all publishers' arrays."""
    return {s.name: s for _, statuses in received for s in statuses}


def _levels(latest):
    return {name.split(': ', 1)[1]: s.level for name, s in latest.items()}


def test_three_installed_nodes_report_a_healthy_gearbox(children, diagnostics):
    """The sensor node on its embedded default, the virtual rig (healthy, 1500 rpm)."""
    children.start('simulator_node', *FAST)
    children.start(
        'sensor_node', *FAST, '-p', 'source:=virtual_rig', '-p', 'profile:=constant:1500'
    )
    children.start('spectral_comparison_node', *FAST, '-p', 'hardware_id:=mp_gearbox')
    want = (
        'speed consistency',
        'data quality',
        'input vibration',
        'input speed',
        'input prediction',
    )

    def healthy(statuses):
        family = statuses.get('planetary_monitor: mesh family')
        return (
            all(_levels(statuses).get(c) == Level.OK for c in want)
            and family is not None
            and family.values_dict().get('source') == 'prediction'
        )  # compared with the model

    latest = diagnostics(healthy, children, timeout=45.0)
    assert all(name.startswith('planetary_monitor: ') for name in latest)
    simulator = latest.pop('planetary_monitor: simulator')
    assert simulator.level == Level.OK and simulator.hardware_id == 'dong2021'
    assert len(latest) == len(CHECK_NAMES)
    assert {s.hardware_id for s in latest.values()} == {'mp_gearbox'}
    codes = children.stop()
    assert codes == {'simulator_node': 0, 'sensor_node': 0, 'spectral_comparison_node': 0}, (
        children.logs()
    )
    assert 'Traceback' not in children.logs(), children.logs()  # threads stop cleanly


def test_installed_monitor_flags_a_speed_mismatch(children, diagnostics):
    """`monitor` (all three in one process): the DAQ's mesh tones are for 1600 rpm, the
    reported speed is 1500 rpm: speed consistency is an ERROR."""
    children.start('monitor', *FAST, *SPEED_MISMATCH_DAQ)
    latest = diagnostics(
        lambda st: _levels(st).get('speed consistency') == Level.ERROR, children, timeout=45.0
    )
    levels = _levels(latest)
    assert levels['input vibration'] == Level.OK and levels['input speed'] == Level.OK
    message = latest['planetary_monitor: speed consistency'].message
    assert '+6.6' in message or '+6.7' in message, message
    assert children.stop() == {'monitor': 0}, children.logs()
    assert 'Traceback' not in children.logs(), children.logs()


def test_two_installed_monitors_on_one_graph_are_told_apart(children, diagnostics):
    """Two gearboxes on one domain: `monitor` in /rig1 (healthy) and in /rig2 (a sun-tooth
    fault switched on once the baseline is learned). Every status names its rig
    (``rigN/planetary_monitor: <check>``, hardware_id ``rigN``, from the namespace alone) and
    the fault shows on rig2 only."""
    rig = (*FAST, '-p', 'source:=virtual_rig', '-p', 'profile:=constant:1500')
    children.start('monitor', *rig, '-r', '__ns:=/rig1', name='monitor_rig1')
    children.start(
        'monitor', *rig, '-p', 'fault:=sun:0.5@12', '-r', '__ns:=/rig2', name='monitor_rig2'
    )
    spectral = ('sideband fault', 'vibration level', 'mesh family')
    seen: dict[str, set[Level]] = {}

    def fault_on_rig2(statuses):
        for name, s in statuses.items():
            seen.setdefault(name, set()).add(s.level)
        rig1 = [
            statuses.get(f'rig1/planetary_monitor: {c}') for c in ('input vibration', *spectral)
        ]
        rig2 = [statuses.get(f'rig2/planetary_monitor: {c}') for c in spectral]
        return all(s is not None and s.level == Level.OK for s in rig1) and any(
            s is not None and s.level in (Level.WARN, Level.ERROR) for s in rig2
        )

    latest = diagnostics(fault_on_rig2, children, timeout=90.0, latest=_latest_by_name)
    names = set(latest)
    for rig in ('rig1', 'rig2'):
        checks = {f'{rig}/planetary_monitor: {c}' for c in CHECK_NAMES}
        assert checks <= names, sorted(names)
        assert {latest[n].hardware_id for n in checks} == {rig}  # from the namespace alone
        assert f'{rig}/planetary_monitor: simulator' in names  # the rig's simulator status
    rigs = ('rig1/planetary_monitor: ', 'rig2/planetary_monitor: ')
    strays = sorted(n for n in names if not n.startswith(rigs))
    assert not strays, f'statuses not attributable to a rig: {strays}'
    # the healthy rig never reported what the faulty one did
    for check in spectral:
        assert seen[f'rig1/planetary_monitor: {check}'] <= {Level.OK, Level.STALE}, (
            check,
            seen[f'rig1/planetary_monitor: {check}'],
        )
    assert children.stop() == {'monitor_rig1': 0, 'monitor_rig2': 0}, children.logs()
    assert 'Traceback' not in children.logs(), children.logs()


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(('127.0.0.1', 0))
        return s.getsockname()[1]


def _opcua_snapshot(endpoint: str) -> dict[tuple[str, str], dict[str, object]]:
    """Every check the server holds, as docs/plant.md lays it out:
    ``{(hardware_id, check): {variable name: value}}`` (Objects/Gearboxes/<hw>/<check>/...)."""

    async def read():
        async with Client(endpoint, timeout=10) as client:
            ns = await client.get_namespace_index(NAMESPACE_URI)
            gearboxes = await client.nodes.objects.get_child([f'{ns}:Gearboxes'])
            snapshot = {}
            for gearbox in await gearboxes.get_children():
                hardware_id = (await gearbox.read_browse_name()).Name
                for check in await gearbox.get_children():
                    name = (await check.read_browse_name()).Name
                    variables = await check.get_children()
                    names = [(await v.read_browse_name()).Name for v in variables]
                    values = await client.read_values(variables)  # one Read request
                    snapshot[hardware_id, name] = dict(zip(names, values, strict=True))
                    # the stable NodeIds a SCADA tag list names
                    level = client.get_node(ua.NodeId(f'Gearboxes/{hardware_id}/{name}/Level', ns))
                    assert await level.read_data_type_as_variant_type() == ua.VariantType.Int32
            return snapshot

    return asyncio.run(read())


def _more_arrays(history: list, more: int):
    """A ``wait_for`` condition: ``more`` arrays have arrived beyond those in ``history``."""
    seen = len(history)
    return lambda statuses: len(history) >= seen + more


def _served_as(status) -> dict[str, object]:
    """What the server should hold for a /diagnostics status (Since left out: its own)."""
    served = {'Level': int(status.level), 'Message': status.message}
    for key, text in status.values:
        try:
            served.setdefault(key, float(text))
        except ValueError:
            pass  # text values are not served
    return served


def _same(served: dict, read: dict) -> bool:
    if set(served) != set(read) - {'Since'}:
        return False
    for key, value in served.items():
        got = read[key]
        if isinstance(value, float):
            if not (got == value or (math.isnan(value) and math.isnan(got))):
                return False
        elif got != value:
            return False
    return True


def test_installed_monitor_serves_its_statuses_over_opcua(children, diagnostics):
    """`monitor -p opcua_endpoint:=opc.tcp://127.0.0.1:PORT/planetary_monitor/` (the bridge in
    the one-process monitor, docs/plant.md) on the DAQ with a speed mismatch: an asyncua
    client reads, for every check the monitor publishes on /diagnostics, the Level, Message and
    numeric values of a status that was published (a status is written variable by variable,
    so a read may fall between two windows: it is read again until it matches)."""
    endpoint = f'opc.tcp://127.0.0.1:{_free_port()}/planetary_monitor/'
    children.start(
        'monitor',
        *FAST,
        *SPEED_MISMATCH_DAQ,
        '-p',
        'hardware_id:=mp_opcua',
        '-p',
        f'opcua_endpoint:={endpoint}',
    )
    history: list = []
    latest = diagnostics(
        lambda st: (
            _levels(st).get('speed consistency') == Level.ERROR and len(st) >= len(CHECK_NAMES)
        ),
        children,
        timeout=45.0,
        history=history,
    )
    assert 'anonymous read-only access (loopback endpoint)' in children.logs()
    expected = {(s.hardware_id, name.split(': ', 1)[1]) for name, s in latest.items()}
    assert {('mp_opcua', c) for c in CHECK_NAMES} <= expected, sorted(expected)
    mismatched: dict = {}
    deadline = time.monotonic() + 30.0
    while time.monotonic() < deadline:
        snapshot = _opcua_snapshot(endpoint)
        published: dict[tuple[str, str], list] = {}
        for _, statuses in history:
            for s in statuses:
                published.setdefault((s.hardware_id, s.name.split(': ', 1)[1]), []).append(s)
        mismatched = {  # a check not there yet counts as a mismatch, read again
            key: snapshot.get(key)
            for key in expected
            if key not in snapshot
            or not any(_same(_served_as(s), snapshot[key]) for s in published[key][-20:])
        }
        if not mismatched:
            break
        diagnostics(_more_arrays(history, 3), children, timeout=10.0, history=history)
    assert not mismatched, mismatched
    speed = snapshot['mp_opcua', 'speed consistency']
    assert speed['Level'] == 2 and ('+6.6' in speed['Message'] or '+6.7' in speed['Message'])
    assert snapshot['mp_opcua', 'input vibration']['Level'] == 0
    assert children.stop() == {'monitor': 0}, children.logs()
    assert 'Traceback' not in children.logs(), children.logs()
