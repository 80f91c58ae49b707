"""``BagPlayer``: publish a rosbag2 bag into live topics, paced by bag time (``ros2 bag play``).

A thin rclpy node over :func:`planetary_monitor.io.bag_io.open_bag`: one publisher per
topic, created with the QoS stored in the bag, publishing the stored CDR bytes unchanged
(``Publisher.publish(bytes)`` is rclpy's ``publish_raw``). Messages go out in bag-time
order at ``wall = t0 + (bag_time - bag_start - start_offset) / rate``; the stamps inside
the messages are not rewritten. With ``clock_hz > 0`` the player also publishes the
bag time on ``/clock`` (``rosgraph_msgs/msg/Clock``), so nodes run with
``use_sim_time:=true`` see the recorded time. See ``docs/record_replay.md``.

Programmatic use::

    player = BagPlayer('out/run1', rate=2.0)
    try:
        player.wait_for_subscribers(timeout_s=2.0)
        published = player.play()              # blocks; player.stop() from another thread
    finally:
        player.destroy_node()

The player needs no executor: publishing does not spin.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock

from planetary_monitor.io.bag_io import BagMessage, BagReader, QosProfile, open_bag
from planetary_monitor.nodes.bag_recorder import import_message_type

__all__ = ['BagPlayer', 'PlaybackPlan', 'plan_playback', 'publisher_qos']

NODE_NAME = 'bag_player'
DEFAULT_DEPTH = 10
_NS_PER_S = 1_000_000_000
_MAX_SLEEP_S = 0.05  # stop() is noticed within this time
DEFAULT_LINGER_S = 0.5
CLOCK_TOPIC = '/clock'


def publisher_qos(stored: Iterable[QosProfile]) -> tuple[QoSProfile, str | None]:
    """The QoS to publish a topic with, from the profiles stored in the bag.

    As ``ros2 bag play``: the recorded reliability and durability when all stored profiles
    agree; otherwise (or with none stored) the ROS default, reliable and volatile, with a
    warning text. History is keep-last with the stored depth (10 if the bag has none or
    ``unknown``, as ``ros2 bag record`` stores it).

    Parameters
    ----------
    stored : iterable of QosProfile
        The offered QoS profiles the bag stores for the topic.

    Returns
    -------
    tuple of (QoSProfile, str or None)
        ``(profile, warning or None)``.
    """
    stored = list(stored)
    warning = None
    reliability, durability, depth = 'reliable', 'volatile', DEFAULT_DEPTH
    if stored:
        kinds = {(p.reliability, p.durability) for p in stored}
        if len(kinds) == 1:
            reliability, durability = kinds.pop()
        else:
            warning = (
                f'the bag stores {len(stored)} differing QoS profiles; publishing '
                f'reliable, volatile'
            )
        depths = [p.depth for p in stored if p.history == 'keep_last' and p.depth > 0]
        if depths:
            depth = max(depths)
    if reliability not in ('reliable', 'best_effort'):
        reliability = 'reliable'
    if durability not in ('volatile', 'transient_local'):
        durability = 'volatile'
    profile = QoSProfile(
        history=HistoryPolicy.KEEP_LAST,
        depth=depth,
        reliability=ReliabilityPolicy.BEST_EFFORT
        if reliability == 'best_effort'
        else ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.TRANSIENT_LOCAL
        if durability == 'transient_local'
        else DurabilityPolicy.VOLATILE,
    )
    return profile, warning


@dataclass(frozen=True)
class PlaybackPlan:
    """What :class:`BagPlayer` will publish (from :func:`plan_playback`, no ROS needed).

    Attributes
    ----------
    classes : dict
        Played topic -> rclpy message class.
    qos : dict
        Played topic -> publisher QoS (:func:`publisher_qos`).
    qos_warnings : dict
        Played topic -> the warning of :func:`publisher_qos`, where there is one.
    skipped : dict
        Topic not played -> reason (its type cannot be imported).
    total : int
        Messages of the played topics in one pass (including those before the start).
    start_ns : int
        Bag time where playback starts [ns] (bag start + start offset).
    """

    classes: dict[str, type]
    qos: dict[str, QoSProfile]
    qos_warnings: dict[str, str]
    skipped: dict[str, str]
    total: int
    start_ns: int


def plan_playback(
    reader: BagReader, topics: Iterable[str] | None = None, start_offset_s: float = 0.0
) -> PlaybackPlan:
    """Check a playback request against an open bag and plan it (no rclpy.init needed).

    Parameters
    ----------
    reader : BagReader
        The open bag.
    topics : iterable of str, optional
        Topic names to play (a relative name matches it in any namespace); None for all
        topics whose message type is importable.
    start_offset_s : float, optional
        Skip the first ``start_offset_s`` seconds of the bag [s].

    Returns
    -------
    PlaybackPlan
        What will be published.

    Raises
    ------
    planetary_monitor.io.bag_io.BagError
        A name of ``topics`` matches no topic.
    ValueError
        An explicitly selected topic whose type cannot be imported, nothing to
        play, or ``start_offset_s`` negative or beyond the end of the bag.
    """
    if not 0 <= start_offset_s < float('inf'):
        raise ValueError(f'start offset must be >= 0 s, got {start_offset_s!r}')
    infos = reader.topics()
    if topics is not None:
        topics = [topics] if isinstance(topics, str) else list(topics)
        reader.count(topics)  # BagError naming a topic that is not in the bag
        names = sorted(n for n in infos if any(_matches(p, n) for p in topics))
    else:
        names = sorted(infos)
    classes: dict[str, type] = {}
    qos: dict[str, QoSProfile] = {}
    warnings: dict[str, str] = {}
    skipped: dict[str, str] = {}
    for name in names:
        info = infos[name]
        try:
            classes[name] = import_message_type(info.msgtype)
        except ValueError as exc:
            if topics is not None:
                raise ValueError(f'cannot replay topic {name}: {exc}') from None
            skipped[name] = str(exc)
            continue
        qos[name], warning = publisher_qos(info.qos)
        if warning:
            warnings[name] = warning
    if not classes:
        raise ValueError(
            f'{reader.path}: no topic to replay'
            + (f' (skipped: {"; ".join(skipped.values())})' if skipped else '')
        )
    total = reader.count(list(classes))
    if total == 0:
        raise ValueError(f'{reader.path}: no messages to replay on {", ".join(classes)}')
    start_ns = reader.start_ns + round(float(start_offset_s) * _NS_PER_S)
    if start_ns > reader.end_ns:
        raise ValueError(
            f'{reader.path}: start offset {start_offset_s:g} s is beyond the end '
            f'of the bag (duration {reader.duration_s:.3f} s)'
        )
    return PlaybackPlan(classes, qos, warnings, skipped, total, start_ns)


class BagPlayer(Node):
    """Publish a bag's messages paced by bag time (see module docstring).

    Parameters
    ----------
    bag
        Bag path (directory or ``.mcap``/``.db3``), or an open
        :class:`~planetary_monitor.io.bag_io.BagReader` (then closed by
        :meth:`destroy_node` too).
    topics
        Topic names to play (as :meth:`BagReader.messages`: a relative name
        matches it in any namespace); None for all topics whose message type is
        importable (the others are skipped, see :attr:`skipped_topics`).
    rate
        Time scale, > 0 (2 = twice as fast).
    start_offset_s
        Skip the first ``start_offset_s`` seconds of the bag.
    loop
        Repeat until :meth:`stop`.
    clock_hz
        Publish bag time on ``/clock`` at this rate (0 = no clock).
    node_name
        Node name (default ``bag_player``).
    **node_kwargs
        Passed to :class:`rclpy.node.Node` (``context``, ``namespace`` ...).

    Raises
    ------
    planetary_monitor.io.bag_io.BagError
        Missing, foreign or corrupt bag; a topic of
        ``topics`` not in the bag.
    ValueError
        Bad ``rate``/``start_offset_s``/``clock_hz``, an explicitly selected
        topic whose type cannot be imported, nothing to play, or ``start_offset_s``
        beyond the end of the bag.
    """

    def __init__(
        self,
        bag: Path | str | BagReader,
        topics: Iterable[str] | None = None,
        *,
        rate: float = 1.0,
        start_offset_s: float = 0.0,
        loop: bool = False,
        clock_hz: float = 0.0,
        node_name: str = NODE_NAME,
        **node_kwargs: Any,
    ):
        if not rate > 0 or rate == float('inf'):
            raise ValueError(f'rate must be a positive number, got {rate!r}')
        if not 0 <= clock_hz < float('inf'):
            raise ValueError(f'clock rate must be >= 0 Hz, got {clock_hz!r}')
        reader = bag if isinstance(bag, BagReader) else open_bag(bag)
        try:
            plan = plan_playback(reader, topics, start_offset_s)
        except BaseException:
            reader.close()
            raise
        self.reader = reader
        self.path = reader.path
        self.plan = plan
        self.qos = plan.qos
        """Publisher QoS per topic."""
        self.qos_warnings = plan.qos_warnings
        self.skipped_topics = plan.skipped
        """Topics of the bag not played: name -> reason (type not importable)."""
        self.total = plan.total
        """Messages of the played topics per pass (including those before the start offset)."""
        self.start_ns = plan.start_ns
        self.rate = float(rate)
        self.start_offset_s = float(start_offset_s)
        self.loop = bool(loop)
        self.clock_hz = float(clock_hz)
        self._stop = threading.Event()
        self.published = 0
        self.passes = 0
        super().__init__(node_name, **node_kwargs)
        try:
            self.topic_publishers: dict[str, Any] = {}
            for name, cls in plan.classes.items():
                self.topic_publishers[name] = self.create_publisher(cls, name, plan.qos[name])
            self._clock_pub = None
            if self.clock_hz > 0:
                self._clock_cls = Clock
                self._clock_pub = self.create_publisher(
                    Clock,
                    CLOCK_TOPIC,
                    QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT),
                )
        except BaseException:
            super().destroy_node()
            reader.close()
            raise

    # ------------------------------------------------------------------ playing
    @property
    def topics(self) -> dict[str, str]:
        """Played topics: name -> message type."""
        infos = self.reader.topics()
        return {name: infos[name].msgtype for name in self.topic_publishers}

    def stop(self) -> None:
        """Make :meth:`play` return soon (thread- and signal-handler-safe)."""
        self._stop.set()

    @property
    def stopped(self) -> bool:
        return self._stop.is_set()

    def subscriber_counts(self) -> dict[str, int]:
        """Matched subscriptions per played topic."""
        return {name: pub.get_subscription_count() for name, pub in self.topic_publishers.items()}

    def wait_for_subscribers(self, timeout_s: float) -> bool:
        """Wait until every played topic has a matched subscriber, at most ``timeout_s``.

        DDS discovery takes a moment after the publishers are created; messages published
        before a subscriber is matched are lost for it (volatile durability).

        Parameters
        ----------
        timeout_s : float
            Longest wait [s].

        Returns
        -------
        bool
            True if every topic has a subscriber, False after the timeout (or on stop()).
        """
        deadline = time.monotonic() + max(0.0, timeout_s)
        while True:
            if all(n > 0 for n in self.subscriber_counts().values()):
                return True
            remaining = deadline - time.monotonic()
            if remaining <= 0 or self._stop.wait(min(_MAX_SLEEP_S, remaining)):
                return False

    def play(
        self,
        on_message: Callable[[BagMessage, bool], None] | None = None,
        on_pass: Callable[[int], None] | None = None,
        linger_s: float = DEFAULT_LINGER_S,
    ) -> int:
        """Publish the bag (all passes with ``loop``); returns the messages published.

        Blocks until the end of the bag (or, with ``loop``, until :meth:`stop`).

        Parameters
        ----------
        on_message
            Called after each message read, with the message and whether it
            was published (False for messages before the start offset), e.g. to
            advance a progress bar by one.
        on_pass
            Called with the pass number (0, 1, ...) before each pass.
        linger_s
            At the end, wait up to this long for reliable subscribers to
            acknowledge the last messages (``Publisher.wait_for_all_acked``). Fast DDS
            acknowledges with its periodic heartbeat (3 s), so a full wait is slow; the
            default 0.5 s covers the delivery itself on a local network. The wait
            ends early on :meth:`stop`.

        Raises
        ------
        planetary_monitor.io.bag_io.BagError
            Storage damage found while reading.
        """
        topics = list(self.topic_publishers)
        try:
            while not self._stop.is_set():
                if on_pass is not None:
                    on_pass(self.passes)
                self._play_once(topics, on_message)
                self.passes += 1
                if not self.loop:
                    break
        finally:
            self._flush(linger_s)
        return self.published

    def _play_once(
        self, topics: list[str], on_message: Callable[[BagMessage, bool], None] | None
    ) -> None:
        wall0 = time.monotonic()
        next_clock = wall0
        self._last_clock_ns = -1
        for msg in self.reader.messages(topics):
            if self._stop.is_set():
                return
            if msg.timestamp_ns < self.start_ns:
                if on_message is not None:
                    on_message(msg, False)
                continue
            target = wall0 + (msg.timestamp_ns - self.start_ns) / _NS_PER_S / self.rate
            while True:
                now = time.monotonic()
                if self._clock_pub is not None and now >= next_clock:
                    # bag time now, never past the message it paces
                    self._publish_clock(
                        min(
                            msg.timestamp_ns,
                            self.start_ns + round((now - wall0) * self.rate * _NS_PER_S),
                        )
                    )
                    next_clock = max(next_clock + 1.0 / self.clock_hz, now)
                if now >= target:
                    break
                wake = target if self._clock_pub is None else min(target, next_clock)
                if self._stop.wait(min(_MAX_SLEEP_S, max(0.0, wake - now))):
                    return
            if self._clock_pub is not None:  # the clock has reached the message's time
                self._publish_clock(msg.timestamp_ns)
            self.topic_publishers[msg.topic].publish(msg.raw)
            self.published += 1
            if on_message is not None:
                on_message(msg, True)

    def _publish_clock(self, bag_ns: int) -> None:
        """Publish ``bag_ns`` on /clock unless it is not later than the last one of the pass."""
        if bag_ns <= self._last_clock_ns:
            return
        self._last_clock_ns = bag_ns
        clock = self._clock_cls()
        clock.clock.sec, clock.clock.nanosec = divmod(max(0, bag_ns), _NS_PER_S)
        self._clock_pub.publish(clock)

    def _flush(self, timeout_s: float) -> None:
        """Give reliable subscribers up to ``timeout_s`` to acknowledge the last messages."""
        deadline = time.monotonic() + max(0.0, timeout_s)
        pending = list(self.topic_publishers.values())
        while pending and not self._stop.is_set():
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                return
            step = min(_MAX_SLEEP_S, remaining)
            try:
                if pending[0].wait_for_all_acked(Duration(nanoseconds=int(step * _NS_PER_S))):
                    pending.pop(0)
            except Exception:  # noqa: BLE001 - best effort at the end of playback
                pending.pop(0)

    # ------------------------------------------------------------------ lifetime
    def destroy_node(self) -> None:
        """Destroy the publishers and the node, close the bag."""
        self._stop.set()
        try:
            super().destroy_node()
        finally:
            self.reader.close()

    def __enter__(self) -> BagPlayer:
        return self

    def __exit__(self, *exc_info: Any) -> bool:
        self.destroy_node()
        return False


def _matches(pattern: str, name: str) -> bool:
    """The reader's rule (docs/bags.md): absolute names exactly, relative in any namespace."""
    if pattern.startswith('/'):
        return name == pattern
    return name == '/' + pattern or name == pattern or name.endswith('/' + pattern)
