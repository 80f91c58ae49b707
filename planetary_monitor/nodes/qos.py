"""QoS profiles of the planetary_monitor topics (see docs/nodes.md and docs/wire_format.md).

| topic                                   | reliability | history   | depth | durability      |
|-----------------------------------------|-------------|-----------|-------|-----------------|
| ``gearbox/vibration``, ``.../predicted_mesh`` | reliable | keep-last | 20   | volatile        |
| ``gearbox/input_speed``                 | reliable    | keep-last | 10    | volatile        |
| ``/diagnostics``                        | reliable    | keep-last | 10    | volatile        |
| ``gearbox/description``                 | reliable    | keep-last | 1     | transient_local |

Blocks are large (about 60 kB for 3 channels x 2560 samples); they need reliable delivery (a
best-effort publisher, e.g. the ``sensor_data`` profile, does not match these subscriptions)
and a queue that survives a short stall of the receiver (20 blocks = 2 s at 10 blocks/s).
The speed and diagnostics profiles equal the ROS system default (reliable, keep-last 10,
volatile), which is what ``joint_state_broadcaster``, ``diagnostic_updater`` and
``diagnostic_aggregator`` use, so they match in both directions. The gearbox description is
latched like ``robot_description``: published once, kept by the publisher for late joiners
(a transient_local subscription gets it; a volatile one still matches, and gets later ones).

:func:`subscription_event_callbacks` chooses whether a subscription gets rclpy's default QoS
event handlers (the "incompatible QoS / type" warnings); the ``monitor`` process goes without
them (see :mod:`planetary_monitor.nodes.monitor`); :class:`PublisherWatch` then reports
incompatible publishers from the ROS graph instead.
"""

from __future__ import annotations

import copy

from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.qos import (
    DurabilityPolicy,
    HistoryPolicy,
    QoSCompatibility,
    QoSProfile,
    ReliabilityPolicy,
    qos_check_compatible,
)

__all__ = [
    'BLOCK_QOS',
    'SPEED_QOS',
    'DIAGNOSTICS_QOS',
    'DESCRIPTION_QOS',
    'BLOCK_DEPTH',
    'subscription_event_callbacks',
    'with_depth',
    'PublisherWatch',
]

BLOCK_DEPTH = 20


def _profile(
    depth: int,
    durability=DurabilityPolicy.VOLATILE,
    reliability=ReliabilityPolicy.RELIABLE,
    history=HistoryPolicy.KEEP_LAST,
) -> QoSProfile:
    """The one builder of the topics' profiles: reliable keep-last unless told otherwise,
    every other policy rclpy's default."""
    return QoSProfile(
        reliability=reliability,
        history=history,
        depth=int(depth),
        durability=durability,
    )


BLOCK_QOS = _profile(BLOCK_DEPTH)
"""Sample blocks (``gearbox/vibration``, ``gearbox/predicted_mesh``)."""

SPEED_QOS = _profile(10)
"""Input speed (``gearbox/input_speed``, ``sensor_msgs/JointState``)."""

DIAGNOSTICS_QOS = _profile(10)
"""``/diagnostics`` (``diagnostic_msgs/DiagnosticArray``)."""

DESCRIPTION_QOS = _profile(1, DurabilityPolicy.TRANSIENT_LOCAL)
"""``gearbox/description`` (``std_msgs/String``, latched)."""


def with_depth(profile: QoSProfile, depth: int) -> QoSProfile:
    """``profile`` with another keep-last ``depth`` (a subscription's own queue: the depth is
    local to each endpoint and plays no part in QoS compatibility).

    Every other field of ``profile`` is kept: history, reliability, durability, deadline,
    lifespan, liveliness, liveliness lease duration, avoid_ros_namespace_conventions (so a
    subscription asks for the same deadline and liveliness as the profile it was made from).

    Parameters
    ----------
    profile : QoSProfile
        The profile copied; it is not changed.
    depth : int
        The queue depth [messages].

    Returns
    -------
    QoSProfile
        A new profile, equal to ``profile`` but for its depth.
    """
    out = copy.copy(profile)
    out.depth = int(depth)
    return out


def subscription_event_callbacks(enabled: bool):
    """``event_callbacks`` for ``create_subscription``: rclpy's defaults (None) or none at all.

    rclpy's default subscription event handlers (incompatible QoS, incompatible type) are
    waitables in the executor's wait set. With Fast DDS they wake the wait set at once while
    the subscription has an unread message, even when the subscription itself is left out of
    the set because its callback is already queued: on a ``MultiThreadedExecutor`` (callbacks
    queued for a pool thread) the executor loop then spins until a pool thread takes the
    message. Without handlers the executor waits properly; an incompatible publisher is then
    reported by :class:`PublisherWatch` (and on the publisher's side by its own handlers).

    Parameters
    ----------
    enabled : bool
        Whether the subscription gets rclpy's default handlers.

    Returns
    -------
    rclpy.event_handler.SubscriptionEventCallbacks or None
        None (rclpy's defaults) or callbacks without the default handlers.
    """
    if enabled:
        return None
    return SubscriptionEventCallbacks(use_default_callbacks=False)


def message_type_name(msg_type) -> str:
    """'pkg/msg/Type' of a generated rclpy message class (as the ROS graph names it)."""
    return f'{msg_type.__module__.split(".")[0]}/msg/{msg_type.__name__}'


class PublisherWatch:
    """Where a node's subscriptions go without QoS event handlers (the ``monitor``), this
    checks the publishers of its subscribed topics every ``period_s`` on the ROS graph and
    logs one warning per publisher whose QoS is incompatible with the subscription (no
    message would ever arrive from it) or whose message type differs: what rclpy's default
    subscription event handlers would have reported.

    Warnings are also kept in :attr:`warnings` (newest last). A publisher of another type is
    reported by nothing else (Fast DDS raises no incompatible-type event), so every node runs
    a watch.

    Parameters
    ----------
    node : rclpy.node.Node
        The subscribing node (the watch's timer is its).
    subscriptions : iterable of tuple
        ``(topic, message class, subscription QoS)`` of the subscriptions watched.
    period_s : float, optional
        Check period [s].
    check_qos : bool, optional
        False checks the types only: for nodes whose rclpy event handlers report
        incompatible QoS themselves.
    """

    def __init__(self, node, subscriptions, period_s: float = 5.0, *, check_qos: bool = True):
        self._node = node
        self._check_qos = check_qos
        self._subs = [
            (node.resolve_topic_name(topic), message_type_name(msg_type), qos)
            for topic, msg_type, qos in subscriptions
        ]
        self._seen: set[tuple[str, bytes]] = set()
        self.warnings: list[str] = []
        self.timer = node.create_timer(period_s, self.check)

    def check(self) -> None:
        """Warn once about each new incompatible publisher of a watched topic."""
        for topic, type_name, qos in self._subs:
            for info in self._node.get_publishers_info_by_topic(topic):
                key = (topic, bytes(info.endpoint_gid))
                if key in self._seen:
                    continue
                self._seen.add(key)
                if info.topic_type != type_name:
                    problem = f'publishes {info.topic_type}, expected {type_name}'
                elif not self._check_qos:
                    continue
                else:
                    compatible, reason = qos_check_compatible(info.qos_profile, qos)
                    if compatible != QoSCompatibility.ERROR:
                        continue
                    problem = (
                        f'offers an incompatible QoS ({reason.removeprefix("ERROR: ").strip()})'
                    )
                who = f'{info.node_namespace.rstrip("/")}/{info.node_name}'
                msg = f'publisher {who} on {topic} {problem}: no message will be received from it'
                self.warnings.append(msg)
                self._node.get_logger().warning(msg)
