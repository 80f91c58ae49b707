"""``planetary-monitor record`` / ``replay``: BagRecorder and BagPlayer over live DDS topics.

Every test runs on a ROS domain of its own module (in-process: an rclpy context with that
domain id; subprocesses: ``ROS_DOMAIN_ID``), so other test modules and other users of the
machine do not interfere. All waits are bounded; subprocesses are always killed.
"""

from __future__ import annotations

import os
import signal
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from cli_process import CliProcesses

# Same discovery range as scripts/env.sh, for this process and its subprocesses.
os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')

import rclpy  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.node import Node  # noqa: E402
from rclpy.qos import DurabilityPolicy, QoSProfile  # noqa: E402
from rclpy.signals import SignalHandlerOptions  # noqa: E402

from planetary_monitor.blocks import SampleBlock, SpeedSample
from planetary_monitor.cli import main as cli_main  # noqa: E402
from planetary_monitor.io.bag_io import BagWriter, QosProfile, open_bag  # noqa: E402
from planetary_monitor.io.description import DESCRIPTION_TOPIC, GearboxDescription  # noqa: E402
from planetary_monitor.io.wire_format import (
    DIAGNOSTICS_TOPIC,
    FLOAT64_MULTIARRAY,
    INPUT_SPEED_TOPIC,
    VIBRATION_TOPIC,
    from_multiarray,
    rclpy_types,
    to_diagnostic_array,
    to_joint_state,
    to_multiarray,
)
from planetary_monitor.nodes.bag_player import BagPlayer, publisher_qos  # noqa: E402
from planetary_monitor.nodes.bag_recorder import (  # noqa: E402
    QUEUE_DEPTH,
    BagRecorder,
    parse_topic_spec,
    suite_type,
)
from planetary_monitor.nodes.qos import (  # noqa: E402
    BLOCK_QOS,
    DESCRIPTION_QOS,
    DIAGNOSTICS_QOS,
    SPEED_QOS,
)
from planetary_monitor.status import CheckStatus, Level  # noqa: E402

DOMAIN = (os.getpid() + 101) % 200 + 10  # differs from pid % 200 + 10 of other modules
TYPES = rclpy_types()
NS = 1_000_000_000
_names = iter(range(10_000))


def unique(prefix: str) -> str:
    return f'{prefix}_{os.getpid()}_{next(_names)}'


def make_block(seq: int, stamp_s: float, n_samples: int = 64) -> SampleBlock:
    rng = np.random.default_rng(seq)
    return SampleBlock(
        stamp_s=stamp_s,
        sample_rate_hz=2560.0,
        sequence=seq,
        input_speed_rad_s=157.0 + seq,
        channels=('acc_x', 'acc_y'),
        samples=rng.normal(size=(2, n_samples)),
    )


def statuses(k: int) -> list[CheckStatus]:
    return [
        CheckStatus('planetary_monitor: level', Level.OK, f'fine {k}', 'gb1', (('rms', '1.5'),)),
        CheckStatus('planetary_monitor: sideband', Level.WARN, 'sidebands up', 'gb1'),
    ]


def sub_env() -> dict[str, str]:
    env = dict(os.environ)
    env['ROS_DOMAIN_ID'] = str(DOMAIN)
    env['PYTHONUNBUFFERED'] = '1'
    return env


@pytest.fixture(scope='module')
def ctx():
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=DOMAIN, signal_handler_options=SignalHandlerOptions.NO)
    yield context
    rclpy.try_shutdown(context=context)


@pytest.fixture
def executor(ctx):
    ex = SingleThreadedExecutor(context=ctx)
    nodes = []

    def add(node):
        nodes.append(node)
        ex.add_node(node)
        return node

    ex.add = add
    yield ex
    ex.shutdown(timeout_sec=1.0)
    for node in reversed(nodes):
        node.destroy_node()


def spin_until(ex, condition, timeout_s: float) -> bool:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if condition():
            return True
        ex.spin_once(timeout_sec=0.02)
    return condition()


class SuitePublisher(Node):
    """Publishes blocks, speeds and diagnostics like the node suite."""

    def __init__(self, ctx, namespace: str = ''):
        super().__init__(unique('suite_pub'), context=ctx, namespace=namespace)
        self.vib = self.create_publisher(TYPES.Float64MultiArray, VIBRATION_TOPIC, BLOCK_QOS)
        self.speed = self.create_publisher(TYPES.JointState, INPUT_SPEED_TOPIC, SPEED_QOS)
        self.diag = self.create_publisher(
            TYPES.DiagnosticArray, DIAGNOSTICS_TOPIC, DIAGNOSTICS_QOS
        )
        from std_msgs.msg import String

        self.description = GearboxDescription.for_gearset('dong2021', channels=('acc_x', 'acc_y'))
        # latched, as sensor_node publishes it: sent before any recorder exists
        self.desc = self.create_publisher(String, DESCRIPTION_TOPIC, DESCRIPTION_QOS)
        self.desc.publish(String(data=self.description.to_yaml()))

    def matched(self) -> bool:
        return all(p.get_subscription_count() > 0 for p in (self.vib, self.speed, self.diag))


class BlockListener(Node):
    """Records what arrives on the vibration topic (and /clock) with the times the publisher
    sent each block (the middleware's source timestamp: the player's pacing, whenever this
    process gets to run its callbacks)."""

    def __init__(self, ctx, clock: bool = False):
        super().__init__(unique('listener'), context=ctx)
        self.blocks: list[SampleBlock] = []
        self.times: list[float] = []
        self.speeds: list[float] = []
        self.clock_ns: list[int] = []
        self.create_subscription(
            TYPES.Float64MultiArray, '/' + VIBRATION_TOPIC, self._on_block, BLOCK_QOS
        )
        self.create_subscription(
            TYPES.JointState,
            '/' + INPUT_SPEED_TOPIC,
            lambda m: self.speeds.append(m.velocity[0]),
            SPEED_QOS,
        )
        if clock:
            from rclpy.qos import QoSProfile, ReliabilityPolicy
            from rosgraph_msgs.msg import Clock

            self.create_subscription(
                Clock,
                '/clock',
                lambda m: self.clock_ns.append(m.clock.sec * NS + m.clock.nanosec),
                QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT),
            )

    def _on_block(self, msg, info) -> None:
        self.times.append(info['source_timestamp'] / NS)
        self.blocks.append(from_multiarray(msg))


def write_test_bag(
    path: Path, n: int = 8, dt: float = 0.25, t0: float = 1000.0, storage: str = 'mcap'
) -> list[SampleBlock]:
    blocks = [make_block(k, t0 + k * dt) for k in range(n)]
    with BagWriter(path, storage) as bag:
        for k, block in enumerate(blocks):
            bag.write_block(VIBRATION_TOPIC, block)
            bag.write_speed(INPUT_SPEED_TOPIC, block.stamp_s + 0.01, 100.0 + k)
    return blocks


# --------------------------------------------------------------------------- recording


@pytest.mark.parametrize('storage', ['mcap', 'sqlite3'])
def test_record_in_process_round_trip(ctx, executor, tmp_path, storage):
    pub = executor.add(SuitePublisher(ctx))
    recorder = executor.add(
        BagRecorder(tmp_path / 'rec', storage=storage, context=ctx, node_name=unique('rec'))
    )
    assert recorder.topics == {
        '/gearbox/vibration': FLOAT64_MULTIARRAY,
        '/gearbox/predicted_mesh': FLOAT64_MULTIARRAY,
        '/gearbox/input_speed': 'sensor_msgs/msg/JointState',
        '/diagnostics': 'diagnostic_msgs/msg/DiagnosticArray',
        '/gearbox/description': 'std_msgs/msg/String',
    }
    # its own queues are deep (a held executor loses nothing for 10 s of blocks); the bag
    # stores the topics' profiles (below), not these depths
    depths = {sub.topic_name: sub.qos_profile.depth for sub in recorder.subscriptions}
    assert set(depths) == set(recorder.topics) and set(depths.values()) == {QUEUE_DEPTH}
    assert spin_until(executor, pub.matched, 5.0)
    # the latched description, published before the recorder started, is recorded
    assert spin_until(executor, lambda: recorder.counts()['/gearbox/description'] == 1, 10.0)
    blocks = [make_block(k, 50.0 + 0.1 * k) for k in range(5)]
    for k, block in enumerate(blocks):
        pub.vib.publish(to_multiarray(block, TYPES))
        if k < 3:
            pub.speed.publish(to_joint_state(50.0 + 0.1 * k, 150.0 + k, 'input_shaft', TYPES))
        if k < 2:
            pub.diag.publish(to_diagnostic_array(50.0 + 0.1 * k, statuses(k), TYPES))
    assert spin_until(executor, lambda: recorder.message_count == 11, 10.0), recorder.counts()
    counts = recorder.close()
    assert counts == {
        '/gearbox/vibration': 5,
        '/gearbox/predicted_mesh': 0,
        '/gearbox/input_speed': 3,
        '/diagnostics': 2,
        '/gearbox/description': 1,
    }
    assert recorder.close() == counts  # idempotent

    with open_bag(tmp_path / 'rec', require=(VIBRATION_TOPIC,)) as bag:
        assert bag.storage == storage and bag.has_metadata
        topics = bag.topics()
        assert topics['/gearbox/vibration'].qos == (
            QosProfile('reliable', 'volatile', 'keep_last', 20),
        )
        assert topics['/diagnostics'].qos == (QosProfile('reliable', 'volatile', 'keep_last', 10),)
        assert topics['/gearbox/description'].qos == (
            QosProfile('reliable', 'transient_local', 'keep_last', 1),
        )
        assert bag.description() == pub.description
        assert bag.ros_distro == 'jazzy'
        got = list(bag.decoded())
        assert not bag.decode_errors
    got_blocks = [obj for topic, _, obj in got if topic == '/gearbox/vibration']
    assert got_blocks == blocks
    speeds = [obj for topic, _, obj in got if topic == '/gearbox/input_speed']
    assert speeds == [SpeedSample(pytest.approx(50.0 + 0.1 * k), 150.0 + k) for k in range(3)]
    diags = [obj for topic, _, obj in got if topic == '/diagnostics']
    assert [d[1] for d in diags] == [statuses(0), statuses(1)]
    # bag time is the receive time (now), not the message stamp (50 s)
    stamps = [t for _, t, _ in got]
    assert stamps == sorted(stamps) and stamps[0] > 1e9 * NS


def test_record_namespace_and_extra_topic(ctx, executor, tmp_path):
    from rosbags.typesys import Stores, get_typestore
    from std_msgs.msg import String

    pub = executor.add(SuitePublisher(ctx, namespace='/rig1'))
    # the publisher offers transient_local (compatible with the recorder's volatile
    # subscription): the bag stores what the publisher offered, as ros2 bag record does
    chatter = pub.create_publisher(
        String,
        '/pm_test/chatter',
        QoSProfile(depth=10, durability=DurabilityPolicy.TRANSIENT_LOCAL),
    )
    recorder = executor.add(
        BagRecorder(
            tmp_path / 'ns',
            topics=['gearbox/vibration', '/pm_test/chatter:std_msgs/String'],
            context=ctx,
            namespace='/rig1',
            node_name=unique('rec'),
        )
    )
    assert recorder.topics == {
        '/rig1/gearbox/vibration': FLOAT64_MULTIARRAY,
        '/pm_test/chatter': 'std_msgs/msg/String',
    }
    assert spin_until(
        executor,
        lambda: pub.vib.get_subscription_count() and chatter.get_subscription_count(),
        5.0,
    )
    pub.vib.publish(to_multiarray(make_block(7, 3.0), TYPES))
    chatter.publish(String(data='hello bag'))
    assert spin_until(executor, lambda: recorder.message_count == 2, 10.0)
    recorder.destroy_node()  # closes the bag too
    typestore = get_typestore(Stores.ROS2_JAZZY)
    with open_bag(tmp_path / 'ns') as bag:
        [offered] = bag.topics()['/pm_test/chatter'].qos
        assert (offered.reliability, offered.durability) == ('reliable', 'transient_local')
        msgs = {m.topic: m for m in bag.messages()}
        assert set(msgs) == {'/rig1/gearbox/vibration', '/pm_test/chatter'}
        assert (
            typestore.deserialize_cdr(msgs['/pm_test/chatter'].raw, 'std_msgs/msg/String').data
            == 'hello bag'
        )
        [(_, _, block)] = list(bag.decoded(['gearbox/vibration']))
        assert block == make_block(7, 3.0)


def test_topic_specs():
    assert suite_type('/rig2/gearbox/input_speed') == 'sensor_msgs/msg/JointState'
    assert suite_type('/other') is None
    spec = parse_topic_spec('/scan:sensor_msgs/msg/LaserScan:best_effort,depth=5')
    assert (spec.msgtype, spec.qos.depth, spec.qos.reliability.name) == (
        'sensor_msgs/msg/LaserScan',
        5,
        'BEST_EFFORT',
    )
    assert parse_topic_spec('gearbox/vibration').qos == BLOCK_QOS
    for bad, text in [
        ('/chatter', 'give its type'),
        ('/x:not a type', 'invalid message type'),
        ('gearbox/vibration:std_msgs/msg/String', 'is a planetary_monitor topic'),
        ('/x:std_msgs/msg/String:fast', 'invalid QoS'),
        ('/bad name:std_msgs/msg/String', 'invalid topic name'),
        ('/1x:std_msgs/msg/String', 'invalid topic name'),
    ]:
        with pytest.raises(ValueError, match=text):
            parse_topic_spec(bad)


def test_recorder_constructor_errors_leave_nothing(ctx, tmp_path):
    with pytest.raises(ValueError, match='has no message'):
        BagRecorder(tmp_path / 'a', topics=['/x:std_msgs/msg/NoSuchType'], context=ctx)
    with pytest.raises(ValueError, match='cannot import'):
        BagRecorder(tmp_path / 'a', topics=['/x:no_such_pkg/msg/T'], context=ctx)
    assert not (tmp_path / 'a').exists()
    (tmp_path / 'b').mkdir()
    from planetary_monitor.io.bag_io import BagError

    with pytest.raises(BagError, match='exists already'):
        BagRecorder(tmp_path / 'b', context=ctx, node_name=unique('rec'))


# --------------------------------------------------------------------------- replaying


def _play_in_thread(player: BagPlayer) -> threading.Thread:
    thread = threading.Thread(target=player.play, daemon=True)
    thread.start()
    return thread


def test_player_in_process_start_offset_and_pacing(ctx, executor, tmp_path):
    blocks = write_test_bag(tmp_path / 'bag')
    listener = executor.add(BlockListener(ctx))
    player = BagPlayer(
        tmp_path / 'bag', rate=4.0, start_offset_s=1.0, context=ctx, node_name=unique('player')
    )
    try:
        assert player.qos['/gearbox/vibration'].depth == 20
        assert player.wait_for_subscribers(5.0)
        t0 = time.monotonic()
        thread = _play_in_thread(player)
        assert spin_until(
            executor, lambda: len(listener.blocks) == 4 and not thread.is_alive(), 10.0
        )
        wall = time.monotonic() - t0
    finally:
        player.destroy_node()
    # blocks at 1000.00 .. 1001.75 s; --start 1 s keeps 1001.00 .. 1001.75 (sequences 4..7)
    assert listener.blocks == blocks[4:]
    assert player.published == 8 - 4 + 4  # 4 blocks + 4 speeds
    # 0.75 s of bag time at rate 4 -> 0.19 s; loosely bounded below (no timing flakiness)
    assert wall >= 0.5 * 0.75 / 4
    assert listener.times[-1] - listener.times[0] >= 0.5 * 0.75 / 4


def test_player_loop_and_clock(ctx, executor, tmp_path):
    write_test_bag(tmp_path / 'bag', n=3, dt=0.1)
    listener = executor.add(BlockListener(ctx, clock=True))
    player = BagPlayer(
        tmp_path / 'bag',
        topics=['gearbox/vibration'],
        rate=2.0,
        loop=True,
        clock_hz=50.0,
        context=ctx,
        node_name=unique('player'),
    )
    try:
        assert list(player.topics) == ['/gearbox/vibration']
        assert player.wait_for_subscribers(5.0)
        thread = _play_in_thread(player)
        assert spin_until(executor, lambda: len(listener.blocks) >= 7, 10.0)
        player.stop()
        thread.join(5.0)
        assert not thread.is_alive()
    finally:
        player.destroy_node()
    assert [b.sequence for b in listener.blocks[:7]] == [0, 1, 2, 0, 1, 2, 0]
    assert player.passes >= 2
    # /clock runs in bag time, 1000.0 .. 1000.2 s, and restarts with each pass
    clock = listener.clock_ns
    assert clock and all(1000 * NS <= c <= 1000 * NS + 200_000_000 for c in clock)
    assert clock[0] == 1000 * NS and 1000 * NS + 200_000_000 in clock
    backwards = [k for k in range(1, len(clock)) if clock[k] < clock[k - 1]]
    assert 1 <= len(backwards) <= player.passes


def test_publisher_qos_from_bag():
    qos, warning = publisher_qos([QosProfile('best_effort', 'transient_local', 'keep_last', 5)])
    assert (qos.reliability.name, qos.durability.name, qos.depth, warning) == (
        'BEST_EFFORT',
        'TRANSIENT_LOCAL',
        5,
        None,
    )
    qos, warning = publisher_qos([])
    assert (qos.reliability.name, qos.durability.name, qos.depth) == ('RELIABLE', 'VOLATILE', 10)
    qos, warning = publisher_qos(
        [
            QosProfile('reliable', 'volatile', 'keep_last', 10),
            QosProfile('best_effort', 'volatile', 'unknown', 0),
        ]
    )
    assert qos.reliability.name == 'RELIABLE' and 'differing' in warning


# --------------------------------------------------------------------------- subprocesses


@pytest.fixture
def procs():
    group = CliProcesses(sub_env())
    yield group.start
    group.kill_all()


def test_replay_subprocess_every_block_in_order(ctx, executor, tmp_path, procs):
    blocks = write_test_bag(tmp_path / 'bag')
    listener = executor.add(BlockListener(ctx))
    proc = procs('replay', str(tmp_path / 'bag'), '--rate', '4', '--wait', '10')
    assert spin_until(
        executor,
        lambda: len(listener.blocks) == len(blocks) and proc.popen.poll() is not None,
        30.0,
    ), proc.stderr
    assert proc.wait(10.0) == 0, proc.stderr
    spin_until(executor, lambda: len(listener.speeds) == 8, 1.0)
    assert listener.blocks == blocks
    assert listener.speeds == [100.0 + k for k in range(8)]
    # 1.75 s of bag time at rate 4 = 0.44 s; loosely bounded below
    assert listener.times[-1] - listener.times[0] >= 0.5 * 1.75 / 4
    assert 'published 16 messages' in proc.stderr


@pytest.mark.parametrize('sig, storage', [(signal.SIGINT, 'mcap'), (signal.SIGTERM, 'sqlite3')])
def test_record_subprocess_stopped_by_signal_leaves_a_bag(
    ctx, executor, tmp_path, procs, sig, storage
):
    out = tmp_path / 'rec'
    proc = procs(
        'record',
        '--out',
        str(out),
        '--storage',
        storage,
        '--optional',
        'gearbox/predicted_mesh',
        'gearbox/input_speed',
        '/diagnostics',
    )
    assert proc.wait_line('recording', 20.0), proc.stderr
    pub = executor.add(SuitePublisher(ctx))
    assert spin_until(executor, lambda: pub.vib.get_subscription_count() > 0, 10.0)
    blocks = [make_block(k, 10.0 + k) for k in range(5)]
    for block in blocks:
        pub.vib.publish(to_multiarray(block, TYPES))
        spin_until(executor, lambda: False, 0.05)
    spin_until(executor, lambda: False, 0.5)
    proc.popen.send_signal(sig)
    assert proc.wait(15.0) == 0, proc.stderr
    assert f'stopped by {sig.name}' in proc.stderr
    with open_bag(out) as bag:  # opens: finalised on the signal
        assert bag.storage == storage and bag.has_metadata
        got = [obj for _, _, obj in bag.decoded([VIBRATION_TOPIC])]
    assert 1 <= len(got) <= 5
    assert got == blocks[5 - len(got) :]  # in order (a late match may miss the first)


def test_record_subprocess_duration(tmp_path, procs):
    out = tmp_path / 'rec'
    proc = procs(
        'record',
        '--out',
        str(out),
        '--duration',
        '0.5',
        '--quiet',
        '--topics',
        '/diagnostics',
        '--optional',
        '/diagnostics',
    )
    assert proc.wait(20.0) == 0, proc.stderr
    assert [line for line in proc.lines if '[rcl]' not in line] == []  # rcl may warn on env
    with open_bag(out) as bag:
        assert list(bag.topics()) == ['/diagnostics']


# --------------------------------------------------------------------------- errors


def test_replay_missing_bag_is_one_line_exit_2(tmp_path, procs):
    proc = procs('replay', str(tmp_path / 'nope'))
    assert proc.wait(20.0) == 2
    assert proc.lines == [
        f'planetary-monitor replay: error: {tmp_path / "nope"}: no such file or directory'
    ]


@pytest.mark.parametrize(
    'make, text',
    [
        (lambda p: (p.mkdir(), (p / 'notes.txt').write_text('hi')), 'not a rosbag2 bag'),
        (lambda p: p.write_text('hello'), 'not a bag'),
        (
            lambda p: (p.mkdir(), (p / 'p.mcap').write_bytes(b'\x89MCAP0\r\n' + b'\0' * 20)),
            'corrupt or truncated MCAP',
        ),
    ],
)
def test_replay_foreign_or_truncated_bag(tmp_path, capsys, make, text):
    bag = tmp_path / 'bag'
    make(bag)
    assert cli_main(['replay', str(bag)]) == 2
    err = capsys.readouterr().err
    assert err.count('\n') == 1 and err.startswith('planetary-monitor replay: error: ')
    assert text in err


def test_replay_bad_options(tmp_path, capsys):
    write_test_bag(tmp_path / 'bag', n=2)
    assert cli_main(['replay', str(tmp_path / 'bag'), '--start', '5']) == 2
    assert 'beyond the end of the bag' in capsys.readouterr().err
    assert cli_main(['replay', str(tmp_path / 'bag'), '--topics', '/nope']) == 2
    assert "no topic '/nope'" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        cli_main(['replay', str(tmp_path / 'bag'), '--rate', '0'])


def test_record_existing_dir_exit_2(tmp_path, procs, capsys):
    (tmp_path / 'taken').mkdir()
    proc = procs('record', '--out', str(tmp_path / 'taken'))
    assert proc.wait(20.0) == 2
    assert len(proc.lines) == 1 and 'output path exists already' in proc.lines[0]
    assert cli_main(['record', '--out', str(tmp_path / 'x'), '--topics', '/chatter']) == 2
    err = capsys.readouterr().err
    assert err.count('\n') == 1 and 'give its type as NAME:TYPE' in err
    assert not (tmp_path / 'x').exists()
