"""nodes.qos.with_depth: a copy of a profile that differs from it in its depth alone."""

from __future__ import annotations

import pytest
from rclpy.duration import Duration
from rclpy.qos import (
    DurabilityPolicy,
    HistoryPolicy,
    LivelinessPolicy,
    QoSProfile,
    ReliabilityPolicy,
)

from planetary_monitor.nodes.qos import BLOCK_QOS, DESCRIPTION_QOS, with_depth


def _fields(profile: QoSProfile) -> dict:
    """Every field of an rclpy profile (its slots, so a field rclpy adds is compared too)."""
    return {slot.lstrip('_'): getattr(profile, slot.lstrip('_')) for slot in profile.__slots__}


def _unusual() -> QoSProfile:
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST,
        depth=3,
        reliability=ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL,
        deadline=Duration(seconds=1, nanoseconds=500_000_000),
        lifespan=Duration(seconds=7),
        liveliness=LivelinessPolicy.MANUAL_BY_TOPIC,
        liveliness_lease_duration=Duration(seconds=2),
        avoid_ros_namespace_conventions=True,
    )


@pytest.mark.parametrize('make', [_unusual, lambda: BLOCK_QOS, lambda: DESCRIPTION_QOS])
def test_with_depth_keeps_every_field_but_the_depth(make):
    profile = make()
    before = _fields(profile)
    out = with_depth(profile, 42)
    assert out is not profile and out.depth == 42
    assert _fields(out) == before | {'depth': 42}
    assert _fields(profile) == before  # the profile copied is left as it was


def test_the_unusual_profile_differs_from_the_default_in_every_kept_field():
    """The case above can fail: each field it checks is not rclpy's default."""
    default, unusual = _fields(QoSProfile(depth=3)), _fields(_unusual())
    assert {k for k in default if default[k] != unusual[k]} == set(default) - {'history', 'depth'}
