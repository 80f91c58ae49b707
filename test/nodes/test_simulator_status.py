"""The simulator's own status (issue 14, item 4): a solver fed absurd input is an ERROR on
``planetary_monitor: simulator`` and the node keeps serving the last good prediction (or
none). In process, with an injected ``compute``; the real solver in test_faults.py."""

from __future__ import annotations

import os
import time

import numpy as np
import pytest

os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')

import rclpy  # noqa: E402
from rclpy.context import Context  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402

from planetary_monitor.io.wire_format import (  # noqa: E402
    DIAGNOSTICS_TOPIC,
    INPUT_SPEED_TOPIC,
    PREDICTED_MESH_TOPIC,
    from_diagnostic_array,
    from_multiarray,
    rclpy_types,
    to_joint_state,
)
from planetary_monitor.nodes.qos import BLOCK_QOS, DIAGNOSTICS_QOS, SPEED_QOS  # noqa: E402
from planetary_monitor.sources import PeriodicResponse  # noqa: E402
from planetary_monitor.sources.prediction import mesh_channels  # noqa: E402
from planetary_monitor.status import Level  # noqa: E402
from planetary_monitor.units import rad_s_to_rpm, rpm_to_rad_s  # noqa: E402

DOMAIN_ID = 1 + (os.getpid() + 41) % 100
T = rclpy_types()
NAME = 'planetary_monitor: simulator'


def fake_response(rpm):
    s = np.arange(32) / 32
    samples = np.vstack([2e-5 + 1e-6 * np.cos(2 * np.pi * s) * (1 + i) for i in range(6)])
    return PeriodicResponse(mesh_channels(3), samples, 1.0, 0.24 * rpm, rpm_to_rad_s(rpm))


def compute(model, rpm):
    if rpm > 2000.0:
        raise FloatingPointError(f'the solution diverged at {rpm:g} rpm')
    return fake_response(rpm)


@pytest.fixture
def suite():
    from planetary_monitor.nodes.simulator_node import SimulatorNode

    ctx = Context()
    rclpy.init(context=ctx, domain_id=DOMAIN_ID)
    executor = SingleThreadedExecutor(context=ctx)
    probe = rclpy.create_node('status_probe', context=ctx)
    sim = SimulatorNode(
        compute=compute,
        model=object(),
        context=ctx,
        parameter_overrides=[
            Parameter('sample_rate_hz', value=5120.0),
            Parameter('status_rate_hz', value=5.0),
            Parameter('retry_after_s', value=0.0),
        ],
    )
    for node in (probe, sim):
        executor.add_node(node)
    statuses, blocks = [], []
    probe.create_subscription(
        T.DiagnosticArray,
        DIAGNOSTICS_TOPIC,
        lambda m: statuses.extend(s for s in from_diagnostic_array(m)[1] if s.name == NAME),
        DIAGNOSTICS_QOS,
    )
    probe.create_subscription(
        T.Float64MultiArray,
        PREDICTED_MESH_TOPIC,
        lambda m: blocks.append(from_multiarray(m)),
        BLOCK_QOS,
    )
    speed = probe.create_publisher(T.JointState, INPUT_SPEED_TOPIC, SPEED_QOS)

    def spin_until(condition, timeout=10.0):
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if condition():
                return True
            executor.spin_once(timeout_sec=0.02)
        return condition()

    def send(rad_s):
        speed.publish(to_joint_state(time.time(), rad_s, 'input_shaft', T))

    try:
        yield sim, statuses, blocks, send, spin_until
    finally:
        executor.shutdown()
        sim.destroy_node()
        probe.destroy_node()
        rclpy.try_shutdown(context=ctx)


def served_rpm(block):
    return rad_s_to_rpm(block.input_speed_rad_s)


def test_waiting_then_ok(suite):
    sim, statuses, blocks, send, spin_until = suite
    assert spin_until(lambda: statuses)
    assert (
        statuses[-1].level == Level.STALE and 'waiting for the input speed' in statuses[-1].message
    )
    assert statuses[-1].hardware_id == 'dong2021'
    assert spin_until(lambda: (send(rpm_to_rad_s(1500.0)), blocks)[1])
    assert spin_until(lambda: statuses[-1].level == Level.OK)
    assert 'serving the prediction for 1500 rpm' in statuses[-1].message


@pytest.mark.parametrize('absurd_rad_s', [1e9, -1e9])
def test_implausible_speed_is_an_error_and_the_last_prediction_stays(suite, absurd_rad_s):
    sim, statuses, blocks, send, spin_until = suite
    assert spin_until(
        lambda: (send(rpm_to_rad_s(1500.0)), statuses and statuses[-1].level == Level.OK)[1]
    )
    send(absurd_rad_s)
    assert spin_until(lambda: statuses[-1].level == Level.ERROR)
    message = statuses[-1].message
    assert 'implausible input speed' in message and 'max_speed_rpm 30000' in message
    assert 'serving the prediction for 1500 rpm' in message
    n = len(blocks)
    assert spin_until(lambda: len(blocks) >= n + 5)
    assert all(served_rpm(b) == pytest.approx(1500.0) for b in blocks[n:])


def test_failed_solver_is_an_error_with_the_last_good_prediction(suite):
    sim, statuses, blocks, send, spin_until = suite
    assert spin_until(
        lambda: (send(rpm_to_rad_s(1500.0)), statuses and statuses[-1].level == Level.OK)[1]
    )
    send(rpm_to_rad_s(2500.0))  # plausible, but this solver diverges there
    assert spin_until(lambda: statuses[-1].level == Level.ERROR)
    message = statuses[-1].message
    assert 'steady-state computation failed at 2500 rpm' in message and 'diverged' in message
    assert message.endswith('serving the prediction for 1500 rpm')
    n = len(blocks)
    assert spin_until(lambda: len(blocks) >= n + 5)
    assert all(served_rpm(b) == pytest.approx(1500.0) for b in blocks[n:])


def test_failed_first_solution_serves_none(suite):
    sim, statuses, blocks, send, spin_until = suite
    assert spin_until(
        lambda: (send(rpm_to_rad_s(2500.0)), statuses and statuses[-1].level == Level.ERROR)[1]
    )
    assert statuses[-1].message.endswith('no prediction served')
    assert not blocks
