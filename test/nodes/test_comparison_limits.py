"""The comparison node under a flood (issue 14): oversized blocks rejected before decoding,
the inbox bounded (oldest dropped, counted as lost under data quality).

The callbacks are called directly (no DDS), so the test decides what the worker sees: it
holds the pipeline lock while the flood comes, as a slow pipeline would.
"""

from __future__ import annotations

import os

import numpy as np
import pytest

os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
os.environ.pop('ROS_LOCALHOST_ONLY', None)

import rclpy  # noqa: E402
from rclpy.context import Context  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402

from planetary_monitor.blocks import SampleBlock  # noqa: E402
from planetary_monitor.io.wire_format import rclpy_types, to_multiarray  # noqa: E402
from planetary_monitor.status import Level  # noqa: E402
from planetary_monitor.units import rpm_to_rad_s  # noqa: E402

T = rclpy_types()


@pytest.fixture
def node():
    from planetary_monitor.nodes.spectral_comparison_node import SpectralComparisonNode

    context = Context()
    rclpy.init(context=context, domain_id=(os.getpid() + 57) % 100 + 110)
    overrides = dict(
        max_block_samples=4096,
        inbox_max_messages=8,
        inbox_max_samples=10**6,
        input_queue_depth=37,
    )
    n = SpectralComparisonNode(
        context=context,
        parameter_overrides=[Parameter(k, value=v) for k, v in overrides.items()],
    )
    try:
        yield n
    finally:
        n.destroy_node()
        rclpy.try_shutdown(context=context)


def block_msg(seq, n=512, channels=('accel_x',)):
    x = np.zeros((len(channels), n))
    return to_multiarray(
        SampleBlock(seq * n / 5120.0, 5120.0, seq, rpm_to_rad_s(1500.0), channels, x), T
    )


def by_name(statuses):
    return {s.name.split(': ', 1)[1]: s for s in statuses}


def test_the_input_subscriptions_keep_input_queue_depth_messages(node):
    # a starved executor thread loses what overflows these queues: their depth is the node's
    # parameter, not the publishers' 20
    depths = {s.topic_name: s.qos_profile.depth for s in node.subscriptions}
    inputs = {t: d for t, d in depths.items() if t.startswith('/gearbox/')}
    assert sorted(inputs) == [
        '/gearbox/input_speed',
        '/gearbox/predicted_mesh',
        '/gearbox/vibration',
    ]
    assert set(inputs.values()) == {37}


def test_a_block_above_max_block_samples_is_rejected_before_decoding(node):
    node._on_vibration(block_msg(0, n=5000))  # 5000 values > 4096
    assert node.feed.wait_idle(5.0)
    assert node.rejected == 1
    dq = by_name(node.pipeline.statuses(0.0))['data quality']
    assert dq.level == Level.ERROR
    assert 'exceeds max_block_samples (4096)' in dq.message


def test_a_full_inbox_drops_the_oldest_and_reports_them_lost(node):
    with node.feed.lock:  # a pipeline busy elsewhere: nothing leaves the inbox
        for seq in range(40):
            node._on_vibration(block_msg(seq))
        assert len(node.feed.inbox) <= 8
    assert node.feed.wait_idle(10.0)
    node._on_timer()
    assert node.lost >= 30
    dq = by_name(node.pipeline.statuses(0.0))['data quality']
    assert dq.level == Level.ERROR
    assert 'messages lost before analysis' in dq.message and 'inbox full' in dq.message


def test_one_implausible_speed_reading_is_rejected_and_the_node_goes_on(node):
    from planetary_monitor.io.wire_format import to_joint_state

    node._on_speed(to_joint_state(1.0, 1e9, 'input_shaft', T))  # the JointState
    for seq in range(3):
        node._on_vibration(block_msg(seq))
    assert node.feed.wait_idle(10.0)
    dq = by_name(node.pipeline.statuses(2.0))['data quality']
    assert dq.level == Level.ERROR
    assert 'implausible readings rejected' in dq.message and 'max_speed_rpm' in dq.message
