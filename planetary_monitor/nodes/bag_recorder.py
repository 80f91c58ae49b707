"""``BagRecorder``: record live topics to a rosbag2 bag (``ros2 bag record`` without rosbag2).

A thin rclpy node over :class:`planetary_monitor.io.bag_io.BagWriter`: one ``raw=True``
subscription per topic, whose serialized CDR bytes are written unchanged with
:meth:`~planetary_monitor.io.bag_io.BagWriter.write_raw`. Bag time is the **receive time** on
the node clock (``node.get_clock().now()``, so ``use_sim_time`` gives sim time), as
``ros2 bag record`` does; the message stamps stay inside the messages. See
``docs/record_replay.md``.

Programmatic use (e.g. next to the monitor nodes in one executor)::

    rec = BagRecorder('out/run1')                # the suite topics, mcap
    executor.add_node(rec)
    ...                                          # spin
    counts = rec.close()                         # finalise the bag; {topic: messages}
    rec.destroy_node()

``close()`` is idempotent and also called by ``destroy_node()``; the bag is finalised even
if the interpreter exits (``BagWriter`` guarantees), so it always opens.
"""

from __future__ import annotations

import importlib
import re
import shutil
import threading
import time
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosbags.typesys import Stores, get_typestore

from planetary_monitor.io.bag_io import EXPECTED_TYPES, BagError, BagWriter
from planetary_monitor.io.description import DESCRIPTION_TOPIC, DESCRIPTION_TYPE
from planetary_monitor.io.wire_format import (
    DIAGNOSTICS_TOPIC,
    INPUT_SPEED_TOPIC,
    PREDICTED_MESH_TOPIC,
    VIBRATION_TOPIC,
)
from planetary_monitor.nodes.qos import (
    BLOCK_QOS,
    DESCRIPTION_QOS,
    DIAGNOSTICS_QOS,
    SPEED_QOS,
    with_depth,
)

__all__ = [
    'BagRecorder',
    'DEFAULT_TOPICS',
    'TopicSpec',
    'import_message_type',
    'normalize_msgtype',
    'parse_topic_spec',
    'suite_type',
]

NODE_NAME = 'bag_recorder'

DEFAULT_TOPICS: tuple[str, ...] = (
    VIBRATION_TOPIC,
    PREDICTED_MESH_TOPIC,
    INPUT_SPEED_TOPIC,
    DIAGNOSTICS_TOPIC,
    DESCRIPTION_TOPIC,
)
"""Topics recorded by default (relative ones resolve in the recorder's namespace)."""

_TOPIC_RE = re.compile(r'(~/|/)?[A-Za-z_][A-Za-z0-9_]*(/[A-Za-z_][A-Za-z0-9_]*)*')
_TYPE_RE = re.compile(r'[A-Za-z][A-Za-z0-9_]*/(msg/)?[A-Za-z][A-Za-z0-9_]*')
_QOS_WORDS = ('reliable', 'best_effort', 'volatile', 'transient_local')
DEFAULT_EXTRA_DEPTH = 10
DEFAULT_CHUNK_S = 1.0
"""Default flush period [s]: a killed recording loses at most this much (``flush``)."""


def normalize_msgtype(text: str) -> str:
    """``pkg/msg/Type`` from ``pkg/msg/Type`` or ``pkg/Type``.

    Parameters
    ----------
    text : str
        The type name.

    Returns
    -------
    str
        ``pkg/msg/Type``.

    Raises
    ------
    ValueError
        Any other form.
    """
    text = text.strip()
    if not _TYPE_RE.fullmatch(text):
        raise ValueError(
            f'invalid message type {text!r}: expected pkg/msg/Type (e.g. std_msgs/msg/String)'
        )
    pkg, *_, name = text.split('/')
    return f'{pkg}/msg/{name}'


def import_message_type(msgtype: str) -> type:
    """The rclpy message class of ``pkg/msg/Type`` (``importlib`` of ``pkg.msg``).

    Parameters
    ----------
    msgtype : str
        ``pkg/msg/Type`` (or ``pkg/Type``).

    Returns
    -------
    type
        The message class.

    Raises
    ------
    ValueError
        One line, if the name is malformed or the type cannot be imported.
    """
    msgtype = normalize_msgtype(msgtype)
    pkg, _, name = msgtype.split('/')
    try:
        module = importlib.import_module(f'{pkg}.msg')
    except ImportError as exc:
        raise ValueError(
            f'message type {msgtype}: cannot import {pkg}.msg ({exc}); is the '
            f'interface package installed?'
        ) from None
    cls = getattr(module, name, None)
    if not isinstance(cls, type) or not hasattr(cls, '_TYPE_SUPPORT'):
        raise ValueError(f'message type {msgtype}: {pkg}.msg has no message {name!r}')
    return cls


def suite_type(topic: str) -> str | None:
    """The message type of a planetary_monitor topic name (``EXPECTED_TYPES``), else None.

    ``gearbox/vibration``, ``/gearbox/vibration`` and ``/rig1/gearbox/vibration`` all
    name the vibration topic; ``/diagnostics`` must be given as it is.

    Parameters
    ----------
    topic : str
        The topic name.

    Returns
    -------
    str or None
        ``pkg/msg/Type``, or None for a topic of no planetary_monitor node.
    """
    for pattern, msgtype in EXPECTED_TYPES.items():
        if pattern.startswith('/'):
            if topic == pattern:
                return msgtype
        elif topic in (pattern, '/' + pattern) or topic.endswith('/' + pattern):
            return msgtype
    return None


#: The least depth of the recorder's own subscription queues [messages]: what DDS keeps for
#: it while its executor thread is held (a flush to a slow disk, a starved CPU); 100 is 10 s
#: of 0.1 s blocks. The bag stores the topic's profile (``TopicSpec.qos``, or what its
#: publishers offer), not this depth.
QUEUE_DEPTH = 100


def _suite_qos(topic: str) -> QoSProfile:
    """The node-suite profile of a planetary_monitor topic (``nodes/qos.py``)."""
    msgtype = suite_type(topic)
    if msgtype == EXPECTED_TYPES[INPUT_SPEED_TOPIC]:
        return SPEED_QOS
    if msgtype == EXPECTED_TYPES[DIAGNOSTICS_TOPIC]:
        return DIAGNOSTICS_QOS
    if msgtype == DESCRIPTION_TYPE:
        return DESCRIPTION_QOS
    return BLOCK_QOS


@dataclass(frozen=True)
class TopicSpec:
    """One topic to record (its QoS is also stored in the bag).

    Attributes
    ----------
    name : str
        The topic name, as given.
    msgtype : str
        Its type, ``pkg/msg/Type``.
    qos : QoSProfile
        The subscription QoS.
    """

    name: str
    msgtype: str
    qos: QoSProfile


def parse_topic_spec(text: str) -> TopicSpec:
    """``NAME`` (a suite topic), ``NAME:TYPE`` or ``NAME:TYPE:QOS`` -> :class:`TopicSpec`.

    ``QOS`` is a comma-separated list of ``reliable``/``best_effort``,
    ``volatile``/``transient_local`` and ``depth=N``; the default for an extra topic is
    the ROS system default (reliable, volatile, keep-last 10). Suite topics use the
    profiles of :mod:`planetary_monitor.nodes.qos` unless a QoS is given.

    Parameters
    ----------
    text : str
        The spec.

    Returns
    -------
    TopicSpec
        The topic, its type and QoS.

    Raises
    ------
    ValueError
        One line naming the problem.
    """
    if not isinstance(text, str) or not text.strip():
        raise ValueError('empty topic name')
    name, sep, rest = text.strip().partition(':')
    if not name:
        raise ValueError(f'{text!r}: missing topic name')
    if not _TOPIC_RE.fullmatch(name):
        raise ValueError(
            f'invalid topic name {name!r}: expected ROS name tokens '
            f'[A-Za-z_][A-Za-z0-9_]* separated by "/"'
        )
    msgtype_text, _, qos_text = rest.partition(':')
    known = suite_type(name)
    if not sep or not msgtype_text:
        if known is None:
            raise ValueError(
                f'{name!r} is not a planetary_monitor topic; give its type as '
                f'NAME:TYPE (e.g. /chatter:std_msgs/msg/String)'
            )
        msgtype = known
    else:
        msgtype = normalize_msgtype(msgtype_text)
        if known is not None and msgtype != known:
            raise ValueError(f'{name} is a planetary_monitor topic of type {known}, not {msgtype}')
    qos = (
        _suite_qos(name)
        if known is not None
        else QoSProfile(
            depth=DEFAULT_EXTRA_DEPTH,
            reliability=ReliabilityPolicy.RELIABLE,
            durability=DurabilityPolicy.VOLATILE,
        )
    )
    if qos_text:
        qos = _parse_qos(qos_text, qos)
    return TopicSpec(name, msgtype, qos)


def _parse_qos(text: str, base: QoSProfile) -> QoSProfile:
    reliability, durability, depth = base.reliability, base.durability, base.depth
    for word in filter(None, (w.strip() for w in text.split(','))):
        if word == 'reliable':
            reliability = ReliabilityPolicy.RELIABLE
        elif word == 'best_effort':
            reliability = ReliabilityPolicy.BEST_EFFORT
        elif word == 'volatile':
            durability = DurabilityPolicy.VOLATILE
        elif word == 'transient_local':
            durability = DurabilityPolicy.TRANSIENT_LOCAL
        elif word.startswith('depth='):
            try:
                depth = int(word[6:])
            except ValueError:
                depth = 0
            if depth < 1:
                raise ValueError(f'invalid QoS {word!r}: depth must be an integer >= 1')
        else:
            raise ValueError(f'invalid QoS {word!r}: expected {", ".join(_QOS_WORDS)} or depth=N')
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST,
        depth=depth,
        reliability=reliability,
        durability=durability,
    )


def _profile_tuple(qos: QoSProfile, unknown_depth: int = 1) -> tuple[str, str, int]:
    """(reliability, durability, depth) of an rclpy profile, as ``BagWriter`` stores it.

    DDS discovery does not carry a remote publisher's history depth (the graph reports 0);
    ``unknown_depth`` (the recorder's own keep-last depth for the topic) stands in for it.
    """
    reliability = 'best_effort' if qos.reliability == ReliabilityPolicy.BEST_EFFORT else 'reliable'
    durability = (
        'transient_local' if qos.durability == DurabilityPolicy.TRANSIENT_LOCAL else 'volatile'
    )
    depth = int(qos.depth) if int(qos.depth) > 0 else unknown_depth
    return reliability, durability, max(1, depth)


def _as_specs(topics: Iterable[str | TopicSpec] | Mapping[str, str] | None) -> list[TopicSpec]:
    if topics is None:
        return [parse_topic_spec(t) for t in DEFAULT_TOPICS]
    if isinstance(topics, str):
        topics = (topics,)
    if isinstance(topics, Mapping):
        return [parse_topic_spec(f'{name}:{msgtype}') for name, msgtype in topics.items()]
    specs = [t if isinstance(t, TopicSpec) else parse_topic_spec(t) for t in topics]
    if not specs:
        raise ValueError('no topics to record')
    return specs


class BagRecorder(Node):
    """Record topics to a rosbag2 bag via raw subscriptions (see module docstring).

    Parameters
    ----------
    path
        Bag directory to create (must not exist unless ``overwrite``; see
        :class:`~planetary_monitor.io.bag_io.BagWriter`).
    topics
        None for :data:`DEFAULT_TOPICS`; else an iterable of topic specs
        (``'gearbox/vibration'``, ``'/chatter:std_msgs/msg/String'``,
        ``'/scan:sensor_msgs/msg/LaserScan:best_effort'``, or :class:`TopicSpec`),
        or a mapping ``{name: 'pkg/msg/Type'}``. Relative names resolve in the node's
        namespace (and remappings apply), as for any subscription.
    storage
        ``'mcap'`` (default) or ``'sqlite3'``.
    overwrite
        Replace an existing bag at ``path`` (bag files only).
    chunk_s
        Flush period [s] (MCAP chunk closed, SQLite commit; :meth:`flush`);
        None flushes only on close (a crash then loses everything).
    node_name
        Node name (default ``bag_recorder``).
    typestore
        The rosbags type store the messages are encoded with (default: the ROS 2 Jazzy
        store).
    **node_kwargs
        Passed to :class:`rclpy.node.Node` (``namespace``, ``context``,
        ``parameter_overrides``, ``cli_args`` ...).

    Raises
    ------
    ValueError
        For a bad topic spec or a message type that cannot be imported.
    planetary_monitor.io.bag_io.BagError
        If the bag cannot be created (path exists ...)
        or a type is not in the rosbags typestore. Nothing is left on disk then.

    Callbacks may run on any executor thread; writing and :meth:`close` are serialised
    by a lock.
    """

    def __init__(
        self,
        path: Path | str,
        topics: Iterable[str | TopicSpec] | Mapping[str, str] | None = None,
        storage: str = 'mcap',
        *,
        overwrite: bool = False,
        node_name: str = NODE_NAME,
        typestore: Any = None,
        chunk_s: float | None = DEFAULT_CHUNK_S,
        **node_kwargs: Any,
    ):
        if chunk_s is not None and not (isinstance(chunk_s, (int, float)) and chunk_s > 0):
            raise ValueError(f'chunk_s must be a positive number of seconds, got {chunk_s!r}')
        specs = _as_specs(topics)
        classes = {spec.msgtype: import_message_type(spec.msgtype) for spec in specs}
        if typestore is None:
            typestore = get_typestore(Stores.ROS2_JAZZY)
        for spec in specs:
            if spec.msgtype not in typestore.types:
                raise BagError(
                    path,
                    f'message type {spec.msgtype} of topic {spec.name} is not '
                    f'in the rosbags typestore (ROS 2 Jazzy); it cannot be '
                    f'recorded',
                )
        super().__init__(node_name, **node_kwargs)
        self._lock = threading.Lock()
        self._writer: BagWriter | None = None
        self._subscriptions_by_topic: dict[str, Any] = {}
        self._final_counts: dict[str, int] | None = None
        try:
            resolved: dict[str, TopicSpec] = {}
            for spec in specs:
                name = self.resolve_topic_name(spec.name)
                if name in resolved and resolved[name].msgtype != spec.msgtype:
                    raise ValueError(
                        f'topic {name} given twice, as {resolved[name].msgtype} and {spec.msgtype}'
                    )
                resolved.setdefault(name, spec)
            self._specs = resolved
            self._writer = BagWriter(path, storage, typestore, overwrite=overwrite)
            self._registered: set[str] = set()
            self.path = self._writer.path
            self.storage = self._writer.storage
            self.started_monotonic = time.monotonic()
            self.chunk_s = chunk_s
            self.flushes = 0
            self._flush_timer = (
                self.create_timer(float(chunk_s), self.flush) if chunk_s is not None else None
            )
            if chunk_s is not None:
                self._writer.flush()  # topics on disk at once: a crash keeps them
            for name, spec in resolved.items():
                self._subscriptions_by_topic[name] = self.create_subscription(
                    classes[spec.msgtype],
                    name,
                    self._callback(name, spec.msgtype),
                    with_depth(spec.qos, max(int(spec.qos.depth), QUEUE_DEPTH)),
                    raw=True,
                )
        except BaseException:
            self._abandon()
            raise

    # ------------------------------------------------------------------ recording
    def _callback(self, name: str, msgtype: str):
        clock = self.get_clock()

        def on_message(raw: bytes) -> None:
            stamp = clock.now().nanoseconds
            with self._lock:
                if self._writer is None or self._writer.closed:
                    return
                if name not in self._registered:
                    self._register(name, self._publisher_profiles(name))
                self._writer.write_raw(name, msgtype, stamp, raw)

        return on_message

    def flush(self) -> None:
        """Make what was recorded so far survive a crash (``BagWriter.flush``).

        Called every ``chunk_s`` by a node timer, so a SIGKILL loses at most the last
        ``chunk_s`` of messages; ``planetary-monitor bag-recover`` rebuilds the rest.
        """
        with self._lock:
            if self._writer is None or self._writer.closed:
                return
            self._writer.flush()
            self.flushes += 1

    def _publisher_profiles(self, name: str) -> list[tuple[str, str, int]]:
        """The QoS its publishers offer on ``name`` (what ``ros2 bag record`` stores, so
        that a replay offers what the rig offered), from the ROS graph."""
        try:
            infos = self.get_publishers_info_by_topic(name)
        except Exception:  # noqa: BLE001 - the graph is best effort; fall back to ours
            return []
        depth = int(self._specs[name].qos.depth)
        return [_profile_tuple(info.qos_profile, depth) for info in infos]

    def _register(self, name: str, offered: list[tuple[str, str, int]]) -> None:
        """Add the topic to the bag with the publishers' offered QoS (the subscription's
        profile when no publisher is known, e.g. a topic nothing was published on)."""
        spec = self._specs[name]
        self._writer.add_topic(name, spec.msgtype, offered=offered or [_profile_tuple(spec.qos)])
        self._registered.add(name)

    @property
    def topics(self) -> dict[str, str]:
        """Recorded topics: fully qualified name -> message type."""
        return {name: spec.msgtype for name, spec in self._specs.items()}

    def qos(self) -> dict[str, QoSProfile]:
        """Subscription QoS per recorded topic (stored in the bag for a topic on which no
        publisher was seen; otherwise the bag holds the publishers' offered profiles)."""
        return {name: spec.qos for name, spec in self._specs.items()}

    def counts(self) -> dict[str, int]:
        """Messages recorded so far per topic (fully qualified name)."""
        with self._lock:
            if self._final_counts is not None:
                return dict(self._final_counts)
            written = self._writer.counts() if self._writer is not None else {}
            return {name: written.get(name, 0) for name in self._specs}

    @property
    def message_count(self) -> int:
        """Messages recorded so far, all topics."""
        return sum(self.counts().values())

    @property
    def closed(self) -> bool:
        """True once the bag was finalised."""
        return self._writer is None or self._writer.closed

    def elapsed_s(self) -> float:
        """Wall time since the recording started [s]."""
        return time.monotonic() - self.started_monotonic

    def close(self) -> dict[str, int]:
        """Stop recording and finalise the bag (idempotent); returns the counts per topic.

        The subscriptions are destroyed first, so nothing arrives after the bag is closed.

        Raises
        ------
        planetary_monitor.io.bag_io.BagError
            If finalising failed (the directory was
            renamed to ``<path>.incomplete``; ``path`` never holds a broken bag).
        """
        timer, self._flush_timer = getattr(self, '_flush_timer', None), None
        if timer is not None:
            try:
                self.destroy_timer(timer)
            except Exception:  # noqa: BLE001 - the node may be half destroyed already
                pass
        for sub in list(self._subscriptions_by_topic.values()):
            try:
                self.destroy_subscription(sub)
            except Exception:  # noqa: BLE001 - the node may be half destroyed already
                pass
        self._subscriptions_by_topic.clear()
        with self._lock:
            if self._final_counts is None and self._writer is not None:
                if not self._writer.closed:
                    for name in self._specs:
                        if name not in self._registered:
                            self._register(name, [])
                written = self._writer.counts()
                self._final_counts = {name: written.get(name, 0) for name in self._specs}
                self._writer.close()
            return dict(self._final_counts or {})

    def _abandon(self) -> None:
        """Constructor failed: remove the (empty) bag created here and destroy the node."""
        if self._writer is not None:
            try:
                self._writer.close()
            except BagError:
                pass
            shutil.rmtree(self._writer.path, ignore_errors=True)
        try:
            super().destroy_node()
        except Exception:  # noqa: BLE001
            pass

    def destroy_node(self) -> None:
        """Close the bag (see :meth:`close`), then destroy the node."""
        try:
            self.close()
        finally:
            super().destroy_node()

    def __enter__(self) -> BagRecorder:
        return self

    def __exit__(self, *exc_info: Any) -> bool:
        self.destroy_node()
        return False
