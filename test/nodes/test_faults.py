"""Fault tests of the running suite (issue 14, item 4): the three nodes as separate
processes (``python -m planetary_monitor.nodes.<node>``) on a ROS domain of this module.

- each node killed and restarted: the comparison node reports that input STALE, then OK
  again, and nobody else is restarted (their pids stay);
- a slow consumer on the vibration topic: the sensor's memory stays bounded, the suite OK;
- foreign publishers with the wrong type or an incompatible QoS on every subscribed topic:
  reported once by each subscribing node, the suite stays OK;
- the simulator fed an absurd input speed: ERROR on its own status, it keeps serving the
  last good prediction.

One suite serves the whole module (starting it costs numba compilations); every test begins
by waiting until it is healthy. Waits are generous (two shared cores) and bounded.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
os.environ.pop('ROS_LOCALHOST_ONLY', None)

import rclpy  # noqa: E402
from rclpy.context import Context  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.qos import QoSProfile, ReliabilityPolicy  # noqa: E402

from planetary_monitor.io.wire_format import (  # noqa: E402
    INPUT_SPEED_TOPIC,
    PREDICTED_MESH_TOPIC,
    VIBRATION_TOPIC,
    from_diagnostic_array,
    from_multiarray,
    rclpy_types,
    to_joint_state,
)
from planetary_monitor.nodes.qos import BLOCK_QOS, DIAGNOSTICS_QOS, SPEED_QOS  # noqa: E402
from planetary_monitor.status import Level  # noqa: E402
from planetary_monitor.units import rad_s_to_rpm  # noqa: E402

DOMAIN_ID = 1 + (os.getpid() + 83) % 100
T = rclpy_types()
STARTUP_S = 120.0  # numba compilation on a loaded machine
INPUTS = ('input vibration', 'input speed', 'input prediction')
NODE_ARGS = {
    'sensor_node': ['-p', 'sample_rate_hz:=5120.0', '-p', 'profile:=constant:1500'],
    'simulator_node': ['-p', 'sample_rate_hz:=5120.0', '-p', 'publish_rate_hz:=10.0'],
    'spectral_comparison_node': [
        '-p', 'window_s:=1.0', '-p', 'overlap:=0.5', '-p', 'publish_rate_hz:=4.0',
        '-p', 'hardware_id:=fault_box',
    ],
}  # fmt: skip


class Suite:
    """The three node processes (restartable) and a listener in this process."""

    def __init__(self, workdir: Path):
        self.workdir = workdir
        self.env = dict(os.environ, ROS_DOMAIN_ID=str(DOMAIN_ID), PYTHONUNBUFFERED='1')
        self.procs: dict[str, subprocess.Popen] = {}
        self.runs: dict[str, int] = {}
        self.ctx = Context()
        rclpy.init(context=self.ctx, domain_id=DOMAIN_ID)
        self.node = rclpy.create_node('fault_probe', context=self.ctx)
        self.executor = SingleThreadedExecutor(context=self.ctx)
        self.executor.add_node(self.node)
        self.latest: dict[str, object] = {}  # short name -> newest CheckStatus
        self.received_at: dict[str, float] = {}
        self.node.create_subscription(
            T.DiagnosticArray, '/diagnostics', self._on_diag, DIAGNOSTICS_QOS
        )

    def _on_diag(self, msg) -> None:
        now = time.monotonic()
        for status in from_diagnostic_array(msg)[1]:
            short = status.name.split(': ', 1)[-1]
            self.latest[short] = status
            self.received_at[short] = now

    def start(self, name: str) -> None:
        run = self.runs.get(name, 0)
        self.runs[name] = run + 1
        log = open(self.workdir / f'{name}.{run}.log', 'w')
        self.procs[name] = subprocess.Popen(
            [sys.executable, '-m', f'planetary_monitor.nodes.{name}', '--ros-args',
             *NODE_ARGS[name]],
            env=self.env,
            stdout=log,
            stderr=subprocess.STDOUT,
        )  # fmt: skip
        log.close()

    def log(self, name: str) -> str:
        return (self.workdir / f'{name}.{self.runs[name] - 1}.log').read_text()

    def logs(self) -> str:
        return '\n'.join(f'--- {n}:\n{self.log(n)[-3000:]}' for n in self.procs)

    def spin(self, seconds: float) -> None:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.executor.spin_once(timeout_sec=0.05)

    def wait(self, condition, timeout: float, what: str) -> None:
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            self.executor.spin_once(timeout_sec=0.05)
            if condition():
                return
        levels = {
            k: (getattr(v, 'level', None), getattr(v, 'message', ''))
            for k, v in self.latest.items()
        }
        pytest.fail(
            f'timed out after {timeout} s waiting for {what}; last: {levels}\n{self.logs()}'
        )

    def level(self, short: str):
        status = self.latest.get(short)
        return None if status is None else status.level

    def fresh(self, short: str, within_s: float = 2.0) -> bool:
        return time.monotonic() - self.received_at.get(short, -1e9) <= within_s

    def healthy(self) -> bool:
        return all(self.level(c) == Level.OK and self.fresh(c) for c in INPUTS) and (
            self.level('simulator') == Level.OK
        )

    def wait_healthy(self, timeout: float = STARTUP_S) -> None:
        self.wait(self.healthy, timeout, 'every input OK')

    def pids(self) -> dict[str, int]:
        return {name: proc.pid for name, proc in self.procs.items()}

    def kill(self, name: str) -> None:
        self.procs[name].kill()
        self.procs[name].wait(10)

    def close(self) -> None:
        for proc in self.procs.values():
            if proc.poll() is None:
                proc.send_signal(signal.SIGINT)
        for proc in self.procs.values():
            try:
                proc.wait(10)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait(10)
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.ctx)


@pytest.fixture(scope='module')
def suite(tmp_path_factory):
    s = Suite(tmp_path_factory.mktemp('faults'))
    try:
        for name in NODE_ARGS:
            s.start(name)
        yield s
    finally:
        s.close()


def rss_mb(pid: int) -> float:
    for line in Path(f'/proc/{pid}/status').read_text().splitlines():
        if line.startswith('VmRSS:'):
            return int(line.split()[1]) / 1024.0
    raise AssertionError('no VmRSS')


# --------------------------------------------------------------------------- foreign publishers


# Wrong-type publishers run in a process of their own: one DDS participant cannot hold two
# types on one topic.
WRONG_TYPE_PUBLISHER = """
import sys, time, rclpy
from std_msgs.msg import String
rclpy.init()
node = rclpy.create_node('foreign_string_publisher')
pubs = [node.create_publisher(String, topic, 10) for topic in sys.argv[1:]]
end = time.monotonic() + 20.0
while time.monotonic() < end:
    for pub in pubs:
        pub.publish(String(data='not a block'))
    time.sleep(0.2)
"""


def test_foreign_publishers_are_reported_once_and_change_nothing(suite):
    suite.wait_healthy()
    pids = suite.pids()
    topics = (VIBRATION_TOPIC, PREDICTED_MESH_TOPIC, INPUT_SPEED_TOPIC)
    wrong_type = subprocess.Popen(
        [sys.executable, '-c', WRONG_TYPE_PUBLISHER, *topics],
        env=suite.env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    best_effort = QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT)
    wrong_qos = [
        suite.node.create_publisher(msg_type, topic, best_effort)
        for topic, msg_type in zip(
            topics, (T.Float64MultiArray, T.Float64MultiArray, T.JointState)
        )
    ]
    try:
        end = time.monotonic() + 16.0  # three PublisherWatch periods
        while time.monotonic() < end:
            suite.spin(0.5)
            assert suite.healthy(), suite.latest  # the suite is not disturbed meanwhile
        assert suite.pids() == pids
        comparison = suite.log('spectral_comparison_node')
        simulator = suite.log('simulator_node')
        # rclpy's event handler names the QoS mismatch; the node's PublisherWatch the type
        # (checked every 5 s on the ROS graph): each once, however long the publisher stays.
        wrong = 'on /{} publishes std_msgs/msg/String, expected {}'
        for topic, expected in zip(
            topics, ('std_msgs/msg/Float64MultiArray',) * 2 + ('sensor_msgs/msg/JointState',)
        ):
            assert comparison.count(f"topic '{topic}', offering incompatible QoS") == 1, comparison
            assert comparison.count(wrong.format(topic, expected)) == 1, comparison
        speed = INPUT_SPEED_TOPIC
        assert simulator.count(f"topic '{speed}', offering incompatible QoS") == 1, simulator
        assert simulator.count(wrong.format(speed, 'sensor_msgs/msg/JointState')) == 1, simulator
    finally:
        wrong_type.kill()
        wrong_type.wait(10)
        for pub in wrong_qos:
            suite.node.destroy_publisher(pub)


# --------------------------------------------------------------------------- slow consumer


def test_slow_consumer_keeps_memory_bounded(suite):
    suite.wait_healthy()
    received = []

    def slow(msg):
        received.append(from_multiarray(msg).sequence)
        time.sleep(0.5)  # 5x slower than the 10 blocks/s on the topic

    sub = suite.node.create_subscription(T.Float64MultiArray, VIBRATION_TOPIC, slow, BLOCK_QOS)
    try:
        suite.spin(5.0)
        before = {n: rss_mb(p) for n, p in suite.pids().items()}
        end = time.monotonic() + 30.0
        while time.monotonic() < end:
            suite.spin(1.0)
            assert suite.healthy(), suite.latest
        after = {n: rss_mb(p) for n, p in suite.pids().items()}
    finally:
        suite.node.destroy_subscription(sub)
    assert len(received) >= 20  # it did consume, slowly
    # keep-last 20 on both ends bounds what waits for the slow reader: a few MB at most
    growth = {n: after[n] - before[n] for n in after}
    assert all(g < 25.0 for g in growth.values()), growth
    data_quality = suite.latest['data quality']
    assert int(float(data_quality.values_dict().get('missing_blocks', 0))) == 0


# --------------------------------------------------------------------------- absurd solver input


def test_simulator_fed_an_absurd_speed_reports_error_and_keeps_serving(suite):
    suite.wait_healthy()
    served = []
    sub = suite.node.create_subscription(
        T.Float64MultiArray,
        PREDICTED_MESH_TOPIC,
        lambda m: served.append(rad_s_to_rpm(from_multiarray(m).input_speed_rad_s)),
        BLOCK_QOS,
    )
    pub = suite.node.create_publisher(T.JointState, INPUT_SPEED_TOPIC, SPEED_QOS)
    try:
        suite.wait(lambda: pub.get_subscription_count() >= 2, 20.0, 'speed subscribers')
        for _ in range(3):
            pub.publish(to_joint_state(time.time(), 1e9, 'input_shaft', T))
            suite.spin(0.2)
        suite.wait(lambda: suite.level('simulator') == Level.ERROR, 20.0, 'simulator status ERROR')
        message = suite.latest['simulator'].message
        assert 'implausible input speed' in message
        assert 'serving the prediction for 1500 rpm' in message
        n = len(served)
        suite.spin(3.0)
        assert len(served) > n and all(abs(rpm - 1500.0) < 11.0 for rpm in served[n:])
        assert suite.procs['simulator_node'].poll() is None
        suite.wait(lambda: suite.level('simulator') == Level.OK, 30.0, 'simulator OK again')
    finally:
        suite.node.destroy_subscription(sub)
        suite.node.destroy_publisher(pub)


# --------------------------------------------------------------------------- kill and restart


@pytest.mark.parametrize(
    'victim, check',
    [
        ('sensor_node', 'input vibration'),
        ('simulator_node', 'input prediction'),
        ('spectral_comparison_node', None),
    ],
)
def test_killed_node_goes_stale_and_recovers_without_restarting_the_others(suite, victim, check):
    suite.wait_healthy()
    others = {n: p for n, p in suite.pids().items() if n != victim}
    suite.kill(victim)
    if check is not None:
        suite.wait(lambda: suite.level(check) == Level.STALE, 20.0, f'{check} STALE')
    else:  # the comparison node itself: its diagnostics stop
        suite.spin(3.0)
        assert not suite.fresh('input vibration', within_s=2.0)
    suite.start(victim)
    suite.wait_healthy()
    assert {n: p for n, p in suite.pids().items() if n != victim} == others
    assert all(suite.procs[n].poll() is None for n in others)
