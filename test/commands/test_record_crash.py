"""``record`` survives SIGKILL (flush every ``--chunk-s``), ``bag-recover`` rebuilds the bag,
``analyze-bag`` names an unfinished bag, and an empty required topic is an error (issue 14,
defects 3 and 4). Subprocesses run on a ROS domain of this module; waits are bounded."""

from __future__ import annotations

import os
import signal
import subprocess
import time

import numpy as np
import pytest
from cli_process import CliProcesses

os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')

import rclpy  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.node import Node  # noqa: E402
from rclpy.signals import SignalHandlerOptions  # noqa: E402

from planetary_monitor.blocks import SampleBlock  # noqa: E402
from planetary_monitor.cli import main as cli_main  # noqa: E402
from planetary_monitor.io.bag_io import BagError, open_bag  # noqa: E402
from planetary_monitor.io.wire_format import (  # noqa: E402
    VIBRATION_TOPIC,
    rclpy_types,
    to_multiarray,
)
from planetary_monitor.nodes.qos import BLOCK_QOS  # noqa: E402

DOMAIN = (os.getpid() + 137) % 200 + 10
TYPES = rclpy_types()
RATE_HZ = 20.0
CHUNK_S = 0.5


def make_block(seq: int) -> SampleBlock:
    return SampleBlock(
        stamp_s=50.0 + seq / RATE_HZ,
        sample_rate_hz=2560.0,
        sequence=seq,
        input_speed_rad_s=157.0,
        channels=('acc_x', 'acc_y', 'acc_z'),
        samples=np.random.default_rng(seq).normal(size=(3, 256)),
    )


@pytest.fixture(scope='module')
def ctx():
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=DOMAIN, signal_handler_options=SignalHandlerOptions.NO)
    yield context
    rclpy.try_shutdown(context=context)


@pytest.fixture
def publisher(ctx):
    node = Node(f'crash_pub_{os.getpid()}', context=ctx)
    pub = node.create_publisher(TYPES.Float64MultiArray, VIBRATION_TOPIC, BLOCK_QOS)
    executor = SingleThreadedExecutor(context=ctx)
    executor.add_node(node)
    yield pub
    executor.shutdown(timeout_sec=1.0)
    node.destroy_node()


@pytest.fixture
def record():
    env = dict(os.environ, ROS_DOMAIN_ID=str(DOMAIN), PYTHONUNBUFFERED='1')
    group = CliProcesses(env, prefix=('record',), stdout=subprocess.DEVNULL)
    yield group.start
    group.kill_all()


def wait_for(condition, timeout_s: float) -> bool:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if condition():
            return True
        time.sleep(0.02)
    return condition()


@pytest.mark.parametrize('storage', ['mcap', 'sqlite3'])
def test_sigkilled_recording_loses_at_most_its_last_chunk(tmp_path, publisher, record, storage):
    out = tmp_path / 'rec'
    proc = record(
        '--out', str(out), '--storage', storage, '--topics', VIBRATION_TOPIC,
        '--chunk-s', str(CHUNK_S), '--quiet',
    )  # fmt: skip
    assert wait_for(lambda: publisher.get_subscription_count() > 0, 20.0), proc.lines
    blocks = [make_block(k) for k in range(int(3.0 * RATE_HZ))]
    for blk in blocks:  # 3 s of blocks; the recorder is killed right after the last one
        publisher.publish(to_multiarray(blk, TYPES))
        time.sleep(1.0 / RATE_HZ)
    proc.popen.send_signal(signal.SIGKILL)
    assert proc.wait(10.0) == -signal.SIGKILL

    # Before recovery: every reader says, in one line, what happened and what to do.
    with pytest.raises(BagError, match='unfinished recording'):
        open_bag(out)
    assert cli_main(['analyze-bag', str(out)]) == 2

    assert cli_main(['bag-recover', str(out)]) == 0
    with open_bag(out, require=(VIBRATION_TOPIC,)) as bag:
        got = [obj for _, _, obj in bag.decoded([VIBRATION_TOPIC])]
    # A prefix of what was published (the first may miss discovery), in order, that lacks
    # at most the last chunk: CHUNK_S of blocks plus one period of timer jitter.
    first = got[0].sequence
    assert got == blocks[first : first + len(got)]
    assert first <= 2
    lost = len(blocks) - (first + len(got))
    assert lost <= 2 * CHUNK_S * RATE_HZ + 2, f'{lost} blocks lost'


def test_analyze_bag_on_unfinished_bag_is_one_line(tmp_path, capsys):
    out = tmp_path / 'bag'
    out.mkdir()
    (out / 'bag.mcap').write_bytes(b'\x89MCAP0\r\n\x01' + b'\x00' * 30)  # header, no footer
    assert cli_main(['analyze-bag', str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count('\n') == 1
    assert 'unfinished recording' in err and f'planetary-monitor bag-recover {out}' in err


def test_empty_required_topic_is_an_error_even_quiet(tmp_path, record):
    # Defect 4 of issue 14: a recording with 0 vibration messages exited 0, silent with -q.
    out = tmp_path / 'rec'
    proc = record('--out', str(out), '--duration', '1', '--quiet', '--topics', VIBRATION_TOPIC)
    assert proc.wait(30.0) == 1
    errors = [line for line in proc.lines if '[rcl]' not in line]
    assert len(errors) == 1, proc.lines
    assert errors[0].startswith('planetary-monitor record: error: ')
    assert 'no messages on /gearbox/vibration' in errors[0]
    with open_bag(out) as bag:  # the bag itself is kept and finalised
        assert bag.topics()['/gearbox/vibration'].count == 0


def test_optional_topic_may_stay_empty(tmp_path, record):
    out = tmp_path / 'rec'
    proc = record(
        '--out', str(out), '--duration', '0.5', '--quiet',
        '--topics', VIBRATION_TOPIC, '--optional', VIBRATION_TOPIC,
    )  # fmt: skip
    assert proc.wait(30.0) == 0, proc.lines


def test_optional_topic_must_be_recorded(tmp_path, capsys):
    rc = cli_main(
        ['record', '--out', str(tmp_path / 'r'), '--duration', '0.2',
         '--topics', VIBRATION_TOPIC, '--optional', '/diagnostics']
    )  # fmt: skip
    assert rc == 2
    err = capsys.readouterr().err
    assert err.count('\n') == 1 and '--optional /diagnostics: not recorded' in err
