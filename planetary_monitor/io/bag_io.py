"""ROS-free rosbag2 reading and writing for planetary_monitor topics.

Built on ``rosbags`` (no rclpy, no ROS install needed); the bags are ordinary
rosbag2 bags that ``ros2 bag info`` / ``ros2 bag play`` on a Jazzy install
open, with the QoS profiles stored so that playback offers the recorded QoS.
See ``docs/bags.md`` for the layout and the behaviours decided here.

Writing::

    with BagWriter('out/run1') as bag:                 # mcap, metadata.yaml on close
        bag.write_block(VIBRATION_TOPIC, block)        # bag time = block.stamp_s
        bag.write_speed(INPUT_SPEED_TOPIC, 12.5, 157.08)
        bag.write_diagnostics(DIAGNOSTICS_TOPIC, 12.6, statuses)

Reading::

    with open_bag('out/run1', require=(VIBRATION_TOPIC,)) as bag:
        for topic, t_ns, obj in iter_with_progress(bag.decoded()):
            if isinstance(obj, DecodeError):
                ...                                     # bad message: reported, not raised
"""

from __future__ import annotations

import math
import numbers
import os
import re
import shutil
import sqlite3
import weakref
from collections import Counter
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Generic, NamedTuple, TypeVar

from rosbags.interfaces import (
    Qos,
    QosDurability,
    QosHistory,
    QosLiveliness,
    QosReliability,
    QosTime,
)
from rosbags.rosbag2 import Reader, StoragePlugin, Writer, WriterError
from rosbags.serde import SerdeError
from rosbags.typesys import Stores, get_typestore

from planetary_monitor import __version__
from planetary_monitor.blocks import SampleBlock, SpeedSample
from planetary_monitor.docstrings import fill_doc
from planetary_monitor.errors import BagError, DescriptionError, WireFormatError
from planetary_monitor.io.description import (
    CUSTOM_DATA_KEY,
    DESCRIPTION_TOPIC,
    DESCRIPTION_TYPE,
    GearboxDescription,
)
from planetary_monitor.io.wire_format import (
    DEFAULT_INPUT_JOINT,
    DIAGNOSTIC_ARRAY,
    DIAGNOSTICS_TOPIC,
    FLOAT64_MULTIARRAY,
    INPUT_SPEED_TOPIC,
    JOINT_STATE,
    PREDICTED_MESH_TOPIC,
    VIBRATION_TOPIC,
    encode_cdr,
    from_diagnostic_array,
    from_multiarray,
    rosbags_types,
    speed_from_joint_state,
    to_diagnostic_array,
    to_joint_state,
)
from planetary_monitor.status import CheckStatus

__all__ = [
    'BLOCK_DEPTH',
    'DEFAULT_DEPTH',
    'EXPECTED_TYPES',
    'STORAGES',
    'BagError',
    'BagMessage',
    'BagReader',
    'BagWriter',
    'DecodeError',
    'ROS_DISTRO',
    'QosProfile',
    'SizedIterator',
    'TopicInfo',
    'bag_summary',
    'MCAP_MAGIC',
    'iter_with_progress',
    'open_bag',
    'unfinished_reason',
]

STORAGES = ('mcap', 'sqlite3')
"""Storage plugins :class:`BagWriter` can write (``mcap`` is the default, as in Jazzy)."""

EXPECTED_TYPES: dict[str, str] = {
    VIBRATION_TOPIC: FLOAT64_MULTIARRAY,
    PREDICTED_MESH_TOPIC: FLOAT64_MULTIARRAY,
    INPUT_SPEED_TOPIC: JOINT_STATE,
    DIAGNOSTICS_TOPIC: DIAGNOSTIC_ARRAY,
    DESCRIPTION_TOPIC: DESCRIPTION_TYPE,
}
"""The planetary_monitor topics (as in ``docs/wire_format.md``) and their message types."""

BLOCK_DEPTH = 20
"""Keep-last depth stored for sample-block topics (as ``planetary_monitor.nodes.qos``)."""
DEFAULT_DEPTH = 10
"""Keep-last depth stored for other topics (the ROS system default)."""

_DECODABLE_TYPES = frozenset((FLOAT64_MULTIARRAY, JOINT_STATE, DIAGNOSTIC_ARRAY))
_BAG_VERSION = 9  # rosbag2 metadata version written by Jazzy
ROS_DISTRO = 'jazzy'
"""``ros_distro`` written into metadata.yaml (rosbags writes its own name there)."""
_NS_PER_S = 1_000_000_000


#: numpydoc fragments of the ``BagWriter.write_*`` methods (see
#: :func:`~planetary_monitor.docstrings.fill_doc`).
_DOC = {
    'receive_time_ns': """\
receive_time_ns : int, optional
    Bag time [ns] to store instead (the receive time of a recording).""",
    'write_raises': """\
Raises
------
BagError
    If the writer is closed or the topic has another type.""",
}
_MAX_TIMESTAMP_NS = 2**63 - 1
_STORAGE_SUFFIXES = {'.mcap': 'mcap', '.db3': 'sqlite3'}
# Files a rosbag2 directory may contain; overwrite=True deletes nothing else.
_BAG_FILE_RE = re.compile(
    r'(metadata\.yaml(\.tmp)?|.*\.(mcap|db3)(\.zstd)?|.*\.db3-(shm|wal|journal))'
)
_NAME_RE = re.compile(r'(/[A-Za-z_][A-Za-z0-9_]*)+')
_LISTED_TOPICS = 8

T = TypeVar('T')


# --------------------------------------------------------------------------- errors and records


@dataclass(frozen=True)
class DecodeError:
    """A message in a bag that breaks the wire format (yielded by :meth:`BagReader.decoded`).

    This is a record, **not** an exception: a bad message must not stop an
    analysis.  Data quality is judged downstream; count or show these.

    Attributes
    ----------
    topic : str
        Topic name as stored in the bag.
    timestamp_ns : int
        Bag time of the message [ns].
    msgtype : str
        Message type of the topic.
    reason : str
        One-line description, e.g. the :class:`WireFormatError` text.
    """

    topic: str
    timestamp_ns: int
    msgtype: str
    reason: str


class BagMessage(NamedTuple):
    """One stored message: topic, type, bag time [ns] and the raw CDR bytes.

    Attributes
    ----------
    topic : str
        Topic name as stored (fully qualified).
    msgtype : str
        Message type, e.g. ``'std_msgs/msg/Float64MultiArray'``.
    timestamp_ns : int
        Bag time [ns] (the receive time in a recording).
    raw : bytes
        The CDR-serialized message.
    """

    topic: str
    msgtype: str
    timestamp_ns: int
    raw: bytes


class QosProfile(NamedTuple):
    """The QoS policies of one offered profile stored for a topic.

    ``reliability``: ``'reliable'``/``'best_effort'``; ``durability``:
    ``'volatile'``/``'transient_local'``; ``history``: ``'keep_last'``/
    ``'keep_all'``; other values as rosbag2 spells them (e.g. ``'unknown'``,
    which ``ros2 bag record`` stores for history/depth it cannot discover).

    Attributes
    ----------
    reliability : str
        ``'reliable'``, ``'best_effort'``, ...
    durability : str
        ``'volatile'``, ``'transient_local'``, ...
    history : str
        ``'keep_last'``, ``'keep_all'``, ...
    depth : int
        Keep-last depth [messages] (0 when unknown).
    """

    reliability: str
    durability: str
    history: str
    depth: int


class TopicInfo(NamedTuple):
    """A topic in a bag: message type, message count, offered QoS profiles.

    Attributes
    ----------
    msgtype : str
        Message type.
    count : int
        Messages stored on the topic.
    qos : tuple of QosProfile
        The offered profiles (one per recorded publisher).
    """

    msgtype: str
    count: int
    qos: tuple[QosProfile, ...]


class SizedIterator(Generic[T]):
    """An iterator that knows how many items it will yield (for progress bars).

    ``len()`` is the message count from the bag's metadata (or storage index),
    so ``tqdm(reader.messages())`` shows a total without an extra pass.

    Parameters
    ----------
    iterator : iterator
        The items.
    total : int
        How many it will yield.
    """

    def __init__(self, iterator: Iterator[T], total: int) -> None:
        self._iterator = iterator
        self.total = int(total)

    def __iter__(self) -> SizedIterator[T]:
        return self

    def __next__(self) -> T:
        return next(self._iterator)

    def __len__(self) -> int:
        return self.total

    def __length_hint__(self) -> int:
        return self.total


def iter_with_progress(
    iterable: Iterable[T], desc: str | None = None, *, unit: str = 'msg', **tqdm_kwargs: Any
) -> Iterable[T]:
    """Wrap ``iterable`` in a ``tqdm`` progress bar sized by ``len(iterable)`` if known.

    Falls back to the plain iterable when tqdm is not installed.

    Parameters
    ----------
    iterable : iterable
        The items (a :class:`SizedIterator` gives the bar its total).
    desc : str, optional
        The bar's label.
    unit : str, optional
        The unit shown per item.
    **tqdm_kwargs
        Further ``tqdm`` arguments (e.g. ``disable=True``, ``leave=False``).

    Returns
    -------
    iterable
        The same items, with a progress bar on stderr when tqdm is installed.
    """
    try:
        from tqdm import tqdm  # noqa: PLC0415 - 0.4 s to import; only for a progress bar
    except ImportError:
        return iterable
    total = len(iterable) if hasattr(iterable, '__len__') else None
    return tqdm(iterable, desc=desc, total=total, unit=unit, **tqdm_kwargs)


# --------------------------------------------------------------------------- helpers


def _one_line(text: object) -> str:
    return ' '.join(str(text).split())


def _default_typestore() -> Any:
    return get_typestore(Stores.ROS2_JAZZY)


def _seconds_to_ns(stamp_s: float, what: str) -> int:
    """Convert a stamp [s] to integer ns (sec and fraction separately: exact to ~1 ns)."""
    if isinstance(stamp_s, bool) or not isinstance(stamp_s, numbers.Real):
        raise WireFormatError(f'{what} must be a real number, got {stamp_s!r}')
    stamp = float(stamp_s)
    if not math.isfinite(stamp) or stamp < 0.0:
        raise WireFormatError(f'{what} must be finite and >= 0 s, got {stamp!r}')
    sec = math.floor(stamp)
    return _check_ns(sec * _NS_PER_S + round((stamp - sec) * _NS_PER_S), what)


def _check_ns(value: object, what: str) -> int:
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise ValueError(f'{what} must be an integer number of ns, got {value!r}')
    value = int(value)
    if not 0 <= value <= _MAX_TIMESTAMP_NS:
        raise ValueError(f'{what} must be in [0, 2**63) ns, got {value}')
    return value


def _topic_matches(pattern: str, name: str) -> bool:
    """Whether bag topic ``name`` is ``pattern``.

    An absolute pattern (``/diagnostics``) must equal the name; a relative
    one (``gearbox/vibration``) matches it in any namespace
    (``/gearbox/vibration``, ``/rig1/gearbox/vibration``), as a node would
    resolve it.
    """
    if pattern.startswith('/'):
        return name == pattern
    return name == pattern or name == '/' + pattern or name.endswith('/' + pattern)


def _expected_type(name: str) -> str | None:
    for pattern, msgtype in EXPECTED_TYPES.items():
        if _topic_matches(pattern, name):
            return msgtype
    return None


def _storage_of(path: Path) -> str:
    """``'mcap'``/``'sqlite3'`` from the storage file suffixes of a bag path."""
    files = [path] if path.is_file() else [p for p in path.iterdir() if p.is_file()]
    kinds = set()
    for file in files:
        name = file.name[:-5] if file.name.endswith('.zstd') else file.name
        if (kind := _STORAGE_SUFFIXES.get(Path(name).suffix)) is not None:
            kinds.add(kind)
    return kinds.pop() if len(kinds) == 1 else 'unknown'


def _qos_profile(qos: Any) -> QosProfile:
    return QosProfile(
        reliability=qos.reliability.name.lower(),
        durability=qos.durability.name.lower(),
        history=qos.history.name.lower(),
        depth=int(qos.depth),
    )


def _rosbags_qos(reliability: str, durability: str, depth: int) -> Any:

    reliabilities = {
        'reliable': QosReliability.RELIABLE,
        'best_effort': QosReliability.BEST_EFFORT,
    }
    durabilities = {
        'volatile': QosDurability.VOLATILE,
        'transient_local': QosDurability.TRANSIENT_LOCAL,
    }
    if reliability not in reliabilities:
        raise ValueError(f"qos must be 'reliable' or 'best_effort', got {reliability!r}")
    if durability not in durabilities:
        raise ValueError(f"durability must be 'volatile' or 'transient_local', got {durability!r}")
    if isinstance(depth, bool) or not isinstance(depth, numbers.Integral) or depth < 1:
        raise ValueError(f'depth must be an integer >= 1, got {depth!r}')
    # Durations {0, 0} are RMW_DURATION_UNSPECIFIED: the RMW default (infinite).
    unspecified = QosTime(0, 0)
    return Qos(
        QosHistory.KEEP_LAST,
        int(depth),
        reliabilities[reliability],
        durabilities[durability],
        unspecified,
        unspecified,
        QosLiveliness.AUTOMATIC,
        unspecified,
        False,
    )


def _list_topics(names: Iterable[str], types: dict[str, str]) -> str:
    names = sorted(names)
    shown = [f'{name} [{types[name]}]' for name in names[:_LISTED_TOPICS]]
    if len(names) > _LISTED_TOPICS:
        shown.append(f'... {len(names) - _LISTED_TOPICS} more')
    return ', '.join(shown) if shown else 'none'


# --------------------------------------------------------------------------- writer


def _jazzy_writer(path: Path, plugin: Any) -> Any:
    """A rosbags ``Writer`` whose metadata (metadata.yaml and the copy inside the storage
    file) names the ROS distribution, ``ros_distro: jazzy``, as ``ros2 bag record`` writes it."""

    class JazzyWriter(Writer):
        def close(self) -> None:
            storage = self.storage
            if storage is not None:
                close_storage = storage.close

                def close_with_distro(version: int, metadata: str) -> None:
                    close_storage(version, _with_distro(metadata))

                storage.close = close_with_distro
            super().close()
            text = self.metapath.read_text('utf8')
            fixed = _with_distro(text)
            if fixed != text:
                tmp = self.metapath.with_suffix('.yaml.tmp')
                tmp.write_text(fixed, 'utf8')
                tmp.replace(self.metapath)

    return JazzyWriter(path, version=_BAG_VERSION, storage_plugin=plugin)


def _with_distro(metadata: str) -> str:
    return re.sub(r'(?m)^(\s*)ros_distro: rosbags$', rf'\1ros_distro: {ROS_DISTRO}', metadata)


class _Finisher:
    """Finalises one rosbags writer exactly once (held by ``weakref.finalize``)."""

    def __init__(self, writer: Any, path: Path) -> None:
        self.writer = writer
        self.path = path

    def __call__(self) -> None:
        try:
            self.writer.close()
        except BaseException as exc:
            try:
                self.writer.abort()
            except Exception:  # noqa: BLE001 - best effort, the close error is reported
                pass
            moved = self.path.with_name(self.path.name + '.incomplete')
            try:
                if moved.exists():
                    raise FileExistsError(moved)
                self.path.rename(moved)
                where = f'the incomplete recording was moved to {moved}'
            except OSError:
                where = 'the incomplete recording was left in place'
            raise BagError(
                self.path, f'could not finalise the bag ({type(exc).__name__}: {exc}); {where}'
            ) from exc


class BagWriter:
    """Write a rosbag2 bag of planetary_monitor topics (and raw CDR) without ROS.

    Parameters
    ----------
    path : Path or str
        Bag directory to create (``ros2 bag record -o`` style).  Its
        parents are created.  An existing path is a :class:`BagError`
        unless ``overwrite=True``, which deletes it first -- but only if it
        is a directory holding nothing but bag files (``metadata.yaml``,
        ``*.mcap``, ``*.db3``), so a typo cannot delete unrelated data.
    storage : {'mcap', 'sqlite3'}, optional
        ``'mcap'`` (default; the Jazzy default, one chunked and
        indexed file that Foxglove and ``mcap`` tools also read) or
        ``'sqlite3'`` (the pre-Iron default; rosbags commits it on close).
    typestore : rosbags.typesys.store.Typestore, optional
        Typestore for message definitions and CDR;
        default ``get_typestore(Stores.ROS2_JAZZY)``.
    overwrite : bool, optional
        Replace an existing bag at ``path``.
    namespace : str, optional
        Namespace that relative topic names resolve in (as for a
        node), default ``'/'``: ``gearbox/vibration`` is stored as
        ``/gearbox/vibration``, the fully qualified name that
        ``ros2 bag record`` would store.

    The bag is opened on construction and finalised (index, footer and
    ``metadata.yaml`` written) by :meth:`close`, on leaving the ``with`` block
    (also when it raised, including ``KeyboardInterrupt``), or when the writer
    is garbage-collected or the interpreter exits.  If finalising fails, the
    directory is renamed to ``<path>.incomplete`` and :class:`BagError` is
    raised, so ``path`` never names a bag that cannot be opened.

    Raises
    ------
    BagError
        For an unknown storage, an existing path (without ``overwrite``, or one that is not
        a bag directory), or a bag that cannot be created.
    ValueError
        For a namespace that is not ``'/'`` or an absolute ROS name.
    """

    def __init__(
        self,
        path: Path | str,
        storage: str = 'mcap',
        typestore: Any = None,
        *,
        overwrite: bool = False,
        namespace: str = '/',
    ) -> None:
        self.path = Path(path)
        if not isinstance(storage, str) or storage.lower() not in STORAGES:
            raise BagError(
                self.path, f'unknown storage {storage!r}; expected one of {", ".join(STORAGES)}'
            )
        self.storage = storage.lower()
        self._typestore = typestore if typestore is not None else _default_typestore()
        self._msg_types = rosbags_types(self._typestore)
        if not isinstance(namespace, str) or not (
            namespace == '/' or _NAME_RE.fullmatch(namespace)
        ):
            raise ValueError(f'namespace must be "/" or an absolute ROS name, got {namespace!r}')
        self.namespace = namespace.rstrip('/')
        self._topics: dict[str, tuple[Any, str, QosProfile]] = {}
        self._counts: Counter[str] = Counter()

        if self.path.exists() or self.path.is_symlink():
            if not overwrite:
                raise BagError(
                    self.path,
                    'output path exists already; choose another path or pass overwrite=True',
                )
            self._remove_existing()
        plugin = StoragePlugin.MCAP if self.storage == 'mcap' else StoragePlugin.SQLITE3
        try:
            writer = _jazzy_writer(self.path, plugin)
            writer.set_custom_data('planetary_monitor.version', __version__)
            writer.open()
        except (WriterError, OSError) as exc:
            raise BagError(self.path, f'cannot create bag: {exc}') from exc
        self._writer = writer
        self._finalizer = weakref.finalize(self, _Finisher(writer, self.path))

    def _remove_existing(self) -> None:
        path = self.path
        if path.is_dir() and not path.is_symlink():
            foreign = [
                p.name
                for p in path.iterdir()
                if not (p.is_file() and _BAG_FILE_RE.fullmatch(p.name))
            ]
            if foreign:
                raise BagError(
                    path,
                    f'refusing to overwrite: not a bag directory (contains '
                    f'{", ".join(sorted(foreign)[:5])})',
                )
            shutil.rmtree(path)
        else:
            raise BagError(path, 'refusing to overwrite: exists and is not a directory')

    # ------------------------------------------------------------------ state

    @property
    def closed(self) -> bool:
        """True once the bag was finalised (or finalising failed)."""
        return not self._finalizer.alive

    @property
    def message_count(self) -> int:
        """Messages written so far."""
        return sum(self._counts.values())

    def counts(self) -> dict[str, int]:
        """Messages written so far per (fully qualified) topic."""
        return {name: self._counts[name] for name in self._topics}

    def flush(self) -> None:
        """Make everything written so far survive a crash of this process (SIGKILL).

        mcap: the pending chunk is closed (with its message index) and the file is
        flushed and ``fsync``-ed; sqlite3: the open transaction is committed. A
        recording killed afterwards lacks only its summary/footer and
        ``metadata.yaml``, which ``planetary-monitor bag-recover`` rebuilds
        (:mod:`planetary_monitor.io.bag_recovery`); the messages flushed are all kept.
        Cost: one chunk record (~100 bytes of index per topic) or one commit per call;
        :class:`~planetary_monitor.nodes.bag_recorder.BagRecorder` calls it every
        ``chunk_s`` (1 s).
        """
        self._check_open()
        storage = self._writer.storage
        if self.storage == 'mcap':
            if storage.chunk.bio.tell():
                storage.close_chunk()
            storage.bio.flush()
            os.fsync(storage.bio.fileno())
        else:
            storage.conn.commit()

    def close(self) -> None:
        """Finalise the bag (idempotent: later calls do nothing).

        Raises
        ------
        BagError
            if finalising failed (the directory is renamed to
            ``<path>.incomplete``).
        """
        self._finalizer()

    def __enter__(self) -> BagWriter:
        return self

    def __exit__(self, exc_type: Any, exc: BaseException | None, tb: Any) -> bool:
        if exc is None:
            self.close()
            return False
        try:
            self.close()
        except BagError as err:  # keep the body's exception; it is the root cause
            exc.add_note(f'while handling it, finalising the bag failed: {err}')
        return False

    def _check_open(self) -> None:
        if self.closed:
            raise BagError(self.path, 'bag writer is closed')

    # ------------------------------------------------------------------ topics

    def resolve(self, topic: str) -> str:
        """Fully qualified name under which ``topic`` is stored.

        Parameters
        ----------
        topic : str
            A ROS topic name, absolute or relative to the writer's namespace.

        Returns
        -------
        str
            The absolute name.

        Raises
        ------
        ValueError
            For a name that is not a valid ROS name.
        """
        if not isinstance(topic, str):
            raise ValueError(f'topic name must be a str, got {topic!r}')
        name = topic if topic.startswith('/') else f'{self.namespace}/{topic}'
        if not _NAME_RE.fullmatch(name):
            raise ValueError(
                f'invalid topic name {topic!r}: expected ROS name tokens '
                f'[A-Za-z_][A-Za-z0-9_]* separated by "/"'
            )
        return name

    def add_topic(
        self,
        topic: str,
        msgtype: str,
        qos: str = 'reliable',
        depth: int = DEFAULT_DEPTH,
        *,
        durability: str = 'volatile',
        offered: Sequence[tuple[str, str, int]] | None = None,
    ) -> str:
        """Register a topic with its type and offered QoS (keep-last ``depth``).

        ``offered``: the profiles the topic's publishers offered, as
        ``(reliability, durability, depth)`` (what ``ros2 bag record`` stores, one
        per publisher); when given, stored instead of ``qos``/``durability``/``depth``.
        The stored profile is what ``ros2 bag play`` offers on replay.  The
        typed ``write_*`` helpers register their topic with the node QoS
        (reliable, volatile, keep-last :data:`BLOCK_DEPTH` = 20 for blocks,
        :data:`DEFAULT_DEPTH` = 10 otherwise) if it was not added before.  Adding
        the same topic again with the same settings does nothing.

        Parameters
        ----------
        topic : str
            Topic name (resolved by :meth:`resolve`).
        msgtype : str
            Message type, in the writer's typestore.
        qos : {'reliable', 'best_effort'}, optional
            Offered reliability.
        depth : int, optional
            Offered keep-last depth [messages].
        durability : {'volatile', 'transient_local'}, optional
            Offered durability.
        offered : sequence of (str, str, int), optional
            ``(reliability, durability, depth)`` per recorded publisher; replaces the three
            above.

        Returns
        -------
        str
            The fully qualified topic name stored in the bag.

        Raises
        ------
        BagError
            if the topic was added with another type or QoS, or the
            type is not in the typestore.
        ValueError
            for an invalid name or QoS setting.
        """
        self._check_open()
        name = self.resolve(topic)
        if offered:
            rosbags_profiles = [_rosbags_qos(r, d, n) for r, d, n in offered]
        else:
            rosbags_profiles = [_rosbags_qos(qos, durability, depth)]
        profile = tuple(_qos_profile(q) for q in rosbags_profiles)
        if name in self._topics:
            _, known_type, known_qos = self._topics[name]
            if (known_type, known_qos) != (msgtype, profile):
                raise BagError(
                    self.path,
                    f'topic {name} was already added as {known_type} '
                    f'with {known_qos}; cannot add it as {msgtype} '
                    f'with {profile}',
                )
            return name
        if msgtype not in self._typestore.types:
            raise BagError(
                self.path, f'message type {msgtype!r} of topic {name} is not in the typestore'
            )
        connection = self._writer.add_connection(
            name,
            msgtype,
            typestore=self._typestore,
            serialization_format='cdr',
            offered_qos_profiles=rosbags_profiles,
        )
        self._topics[name] = (connection, msgtype, profile)
        return name

    def _connection(self, topic: str, msgtype: str) -> tuple[str, Any]:
        self._check_open()
        name = self.resolve(topic)
        if name not in self._topics:
            self.add_topic(
                name,
                msgtype,
                depth=BLOCK_DEPTH if msgtype == FLOAT64_MULTIARRAY else DEFAULT_DEPTH,
            )
        connection, known_type, _ = self._topics[name]
        if known_type != msgtype:
            raise BagError(
                self.path,
                f'topic {name} was added as {known_type}, cannot write a {msgtype} to it',
            )
        return name, connection

    def _write(self, name: str, connection: Any, timestamp_ns: int, raw: bytes) -> None:
        self._writer.write(connection, timestamp_ns, raw)
        self._counts[name] += 1

    def _write_stamped(
        self, name: str, connection: Any, msg: Any, msgtype: str, receive_time_ns: int | None
    ) -> None:
        """Serialize and write a message with a ``std_msgs/Header``: bag time is its header
        stamp, or ``receive_time_ns`` (checked) when given."""
        stamp = (
            msg.header.stamp.sec * _NS_PER_S + msg.header.stamp.nanosec
            if receive_time_ns is None
            else _check_ns(receive_time_ns, 'receive_time_ns')
        )
        self._write(name, connection, stamp, bytes(self._typestore.serialize_cdr(msg, msgtype)))

    # ------------------------------------------------------------------ writing

    @fill_doc(_DOC)
    def write_raw(
        self, topic: str, msgtype: str, timestamp_ns: int, raw_cdr: bytes | bytearray | memoryview
    ) -> None:
        """Write serialized CDR as received (e.g. an rclpy ``raw=True`` subscription).

        The bytes are stored unchecked, so a recording keeps exactly what was
        on the wire; malformed messages appear as :class:`DecodeError` when read.

        Parameters
        ----------
        topic : str
            Topic name (registered with the node QoS if new).
        msgtype : str
            The message type of ``raw_cdr``.
        timestamp_ns : int
            Bag time [ns], typically the receive time
            (``node.get_clock().now().nanoseconds``).
        raw_cdr : bytes-like
            The serialized message.

        {write_raises}
        TypeError
            If ``raw_cdr`` is not bytes-like.
        """
        name, connection = self._connection(topic, msgtype)
        stamp = _check_ns(timestamp_ns, 'timestamp_ns')
        if not isinstance(raw_cdr, (bytes, bytearray, memoryview)):
            raise TypeError(f'raw_cdr must be bytes-like, got {type(raw_cdr).__name__}')
        self._write(name, connection, stamp, bytes(raw_cdr))

    @fill_doc(_DOC)
    def write_block(
        self, topic: str, block: SampleBlock, receive_time_ns: int | None = None
    ) -> None:
        """Write a :class:`SampleBlock` as ``std_msgs/msg/Float64MultiArray``.

        Bag time is ``block.stamp_s`` (first sample) unless ``receive_time_ns`` is given.

        Parameters
        ----------
        topic : str
            Topic name, e.g. :data:`~planetary_monitor.io.wire_format.VIBRATION_TOPIC`.
        block : SampleBlock
            The block (m/s^2 for vibration, m for predicted mesh).
        {receive_time_ns}

        {write_raises}
        """
        name, connection = self._connection(topic, FLOAT64_MULTIARRAY)
        stamp = (
            _seconds_to_ns(block.stamp_s, 'block stamp')
            if receive_time_ns is None
            else _check_ns(receive_time_ns, 'receive_time_ns')
        )
        self._write(name, connection, stamp, encode_cdr(block, self._typestore))

    @fill_doc(_DOC)
    def write_speed(
        self,
        topic: str,
        stamp_s: float,
        rad_s: float,
        joint: str = DEFAULT_INPUT_JOINT,
        receive_time_ns: int | None = None,
    ) -> None:
        """Write an input speed [rad/s] as ``sensor_msgs/msg/JointState`` (``velocity``).

        Bag time is ``stamp_s`` (the header stamp) unless ``receive_time_ns`` is given.

        Parameters
        ----------
        topic : str
            Topic name, e.g. :data:`~planetary_monitor.io.wire_format.INPUT_SPEED_TOPIC`.
        stamp_s : float
            ``header.stamp`` [s].
        rad_s : float
            The input shaft speed [rad/s].
        joint : str, optional
            The joint's name (parameter ``input_joint``).
        {receive_time_ns}

        {write_raises}
        WireFormatError
            For a speed that is not finite or an invalid stamp.
        """
        name, connection = self._connection(topic, JOINT_STATE)
        msg = to_joint_state(stamp_s, rad_s, joint, self._msg_types)
        self._write_stamped(name, connection, msg, JOINT_STATE, receive_time_ns)

    @fill_doc(_DOC)
    def write_diagnostics(
        self,
        topic: str,
        stamp_s: float,
        statuses: Iterable[CheckStatus],
        receive_time_ns: int | None = None,
    ) -> None:
        """Write :class:`CheckStatus` results as ``diagnostic_msgs/msg/DiagnosticArray``.

        Bag time is ``stamp_s`` (the header stamp) unless ``receive_time_ns`` is given.

        Parameters
        ----------
        topic : str
            Topic name, e.g. :data:`~planetary_monitor.io.wire_format.DIAGNOSTICS_TOPIC`.
        stamp_s : float
            ``header.stamp`` [s].
        statuses : iterable of CheckStatus
            The statuses of one array.
        {receive_time_ns}

        {write_raises}
        """
        name, connection = self._connection(topic, DIAGNOSTIC_ARRAY)
        msg = to_diagnostic_array(stamp_s, statuses, self._msg_types)
        self._write_stamped(name, connection, msg, DIAGNOSTIC_ARRAY, receive_time_ns)

    def write_description(
        self,
        description: GearboxDescription,
        timestamp_ns: int,
        topic: str = DESCRIPTION_TOPIC,
    ) -> None:
        """Store what was monitored: the :class:`GearboxDescription` as a
        ``std_msgs/msg/String`` on the latched ``gearbox/description`` topic
        (``transient_local``, keep-last 1, as ``sensor_node`` publishes it) and in
        ``metadata.yaml``'s ``custom_data``.

        Parameters
        ----------
        description : GearboxDescription
            What was monitored.
        timestamp_ns : int
            Bag time of the message [ns].
        topic : str, optional
            Topic name.
        """
        name = self.resolve(topic)
        if name not in self._topics:
            self.add_topic(name, DESCRIPTION_TYPE, depth=1, durability='transient_local')
        msg = self._typestore.types[DESCRIPTION_TYPE](data=description.to_yaml())
        raw = bytes(self._typestore.serialize_cdr(msg, DESCRIPTION_TYPE))
        self.write_raw(name, DESCRIPTION_TYPE, timestamp_ns, raw)
        self.set_description_metadata(description)

    def set_description_metadata(self, description: GearboxDescription) -> None:
        """Put the description into ``metadata.yaml``'s ``custom_data`` only.

        Parameters
        ----------
        description : GearboxDescription
            What was monitored.
        """
        self._check_open()
        self._writer.set_custom_data(CUSTOM_DATA_KEY, description.to_yaml())


# --------------------------------------------------------------------------- reader


class BagReader:
    """An open bag (use :func:`open_bag`).  Close it, or use it as a context manager.

    Parameters
    ----------
    reader : rosbags.rosbag2.Reader
        The open rosbags reader.
    path : Path
        The bag's path as given to :func:`open_bag`.
    storage : str
        ``'mcap'``, ``'sqlite3'`` (or ``'unknown'``).
    has_metadata : bool
        Whether the bag was read through its ``metadata.yaml``.
    typestore : rosbags.typesys.store.Typestore
        Typestore used for decoding.
    """

    def __init__(
        self, reader: Any, path: Path, *, storage: str, has_metadata: bool, typestore: Any
    ) -> None:
        self._reader = reader
        self.path = path
        self.storage = storage
        """``'mcap'``, ``'sqlite3'`` (or ``'unknown'``)."""
        self.has_metadata = has_metadata
        """False when read from a storage file without ``metadata.yaml`` (see docs/bags.md)."""
        self._typestore = typestore
        self.decode_errors: Counter[str] = Counter()
        """:class:`DecodeError` count per topic, updated while :meth:`decoded` iterates."""
        self._connections = list(reader.connections)
        self._topics: dict[str, TopicInfo] = {}
        for conn in self._connections:
            qos = tuple(_qos_profile(q) for q in conn.ext.offered_qos_profiles)
            if conn.topic in self._topics:
                known = self._topics[conn.topic]
                self._topics[conn.topic] = known._replace(
                    count=known.count + conn.msgcount, qos=known.qos + qos
                )
            else:
                self._topics[conn.topic] = TopicInfo(conn.msgtype, conn.msgcount, qos)
        self._count = int(reader.message_count)
        self._start_ns = int(reader.start_time) if self._count else None
        self._end_ns = int(reader.end_time) - 1 if self._count else None

    # ------------------------------------------------------------------ metadata

    def topics(self) -> dict[str, TopicInfo]:
        """Topic name (as stored) -> :class:`TopicInfo` (type, message count, QoS)."""
        return dict(self._topics)

    @property
    def message_count(self) -> int:
        """Total number of messages in the bag."""
        return self._count

    @property
    def start_ns(self) -> int | None:
        """Bag time of the first message [ns]; None for a bag without messages."""
        return self._start_ns

    @property
    def end_ns(self) -> int | None:
        """Bag time of the last message [ns]; None for a bag without messages."""
        return self._end_ns

    @property
    def start_s(self) -> float | None:
        """Bag time of the first message [s]; None for a bag without messages."""
        return None if self._start_ns is None else self._start_ns / _NS_PER_S

    @property
    def duration_s(self) -> float:
        """Time from the first to the last message [s] (0 for fewer than two messages)."""
        if self._start_ns is None or self._end_ns is None:
            return 0.0
        return (self._end_ns - self._start_ns) / _NS_PER_S

    def count(self, topics: Iterable[str] | None = None) -> int:
        """Number of messages on the selected topics.

        Parameters
        ----------
        topics : iterable of str, optional
            Topic names as for :meth:`messages` (all if None).

        Returns
        -------
        int
            The messages stored on them.

        Raises
        ------
        BagError
            For a name that matches no topic.
        """
        return sum(c.msgcount for c in self._select(topics))

    def _select(self, topics: Iterable[str] | None, *, decodable: bool = False) -> list[Any]:
        """Connections of the selected topics; unknown names are a :class:`BagError`."""
        if topics is None:
            return [c for c in self._connections if not decodable or c.msgtype in _DECODABLE_TYPES]
        if isinstance(topics, str):
            topics = (topics,)
        selected: list[Any] = []
        types = {name: info.msgtype for name, info in self._topics.items()}
        for pattern in topics:
            matched = [c for c in self._connections if _topic_matches(pattern, c.topic)]
            if not matched:
                raise BagError(
                    self.path,
                    f'no topic {pattern!r} in the bag (topics: {_list_topics(types, types)})',
                )
            if decodable and (bad := [c for c in matched if c.msgtype not in _DECODABLE_TYPES]):
                raise BagError(
                    self.path,
                    f'cannot decode topic {bad[0].topic} of type '
                    f'{bad[0].msgtype}; decoded() supports '
                    f'{", ".join(sorted(_DECODABLE_TYPES))} '
                    f'(use messages() for raw CDR)',
                )
            selected.extend(c for c in matched if c not in selected)
        return selected

    # ------------------------------------------------------------------ messages

    def _raw(self, connections: list[Any]) -> Iterator[tuple[Any, int, bytes]]:
        if not connections:
            return
        source = self._reader.messages(connections=connections)
        while True:
            try:
                connection, timestamp, raw = next(source)
            except StopIteration:
                return
            except Exception as exc:  # noqa: BLE001 - storage damage found while reading
                raise BagError(
                    self.path,
                    f'bag is corrupt or truncated, reading failed: {type(exc).__name__}: {exc}',
                ) from exc
            yield connection, timestamp, raw

    def messages(self, topics: Iterable[str] | None = None) -> SizedIterator[BagMessage]:
        """Raw messages in bag-time order (ties in write order), as :class:`BagMessage`.

        Parameters
        ----------
        topics : iterable of str, optional
            Topic names to read (all if None).  A relative name
            (``gearbox/vibration``) matches it in any namespace; an
            absolute one must match exactly.

        Returns
        -------
        SizedIterator of BagMessage
            The messages; ``len()`` is their count.

        Raises
        ------
        BagError
            now, for a name that matches no topic; while iterating,
            for storage damage.
        """
        connections = self._select(topics)
        iterator = (
            BagMessage(c.topic, c.msgtype, t, bytes(raw)) for c, t, raw in self._raw(connections)
        )
        return SizedIterator(iterator, sum(c.msgcount for c in connections))

    def decoded(
        self, topics: Iterable[str] | None = None, joint: str = DEFAULT_INPUT_JOINT
    ) -> SizedIterator[tuple[str, int, Any]]:
        """Decoded messages in bag-time order as ``(topic, timestamp_ns, obj)``.

        ``obj`` is a :class:`SampleBlock` (``Float64MultiArray``), a
        :class:`SpeedSample` (``JointState``, velocity of ``joint``), a
        ``(stamp_s, [CheckStatus])`` tuple (``DiagnosticArray``), or a
        :class:`DecodeError` for a message that breaks the wire format (also
        counted in :attr:`decode_errors`); nothing is raised for bad messages.

        Parameters
        ----------
        topics : iterable of str, optional
            As for :meth:`messages`; default: every topic of one of
            the three types.  Naming a topic of another type is a
            :class:`BagError`.
        joint : str, optional
            Joint whose velocity is the input speed (``input_joint``).

        Returns
        -------
        SizedIterator of (str, int, object)
            ``(topic, timestamp_ns, obj)``; ``len()`` is the message count.

        Raises
        ------
        BagError
            Now, for a name that matches no topic or a topic of another type; while
            iterating, for storage damage.
        """
        connections = self._select(topics, decodable=True)
        decoders = {
            FLOAT64_MULTIARRAY: self._decode_block,
            JOINT_STATE: self._decode_speed,
            DIAGNOSTIC_ARRAY: self._decode_diagnostics,
        }

        def generate() -> Iterator[tuple[str, int, Any]]:
            for connection, timestamp, raw in self._raw(connections):
                obj = self._decode(decoders[connection.msgtype], connection, timestamp, raw, joint)
                yield connection.topic, timestamp, obj

        return SizedIterator(generate(), sum(c.msgcount for c in connections))

    def _decode(
        self,
        decoder: Callable[[bytes, str], Any],
        connection: Any,
        timestamp: int,
        raw: bytes,
        joint: str,
    ) -> Any:
        try:
            return decoder(raw, joint)
        except WireFormatError as exc:
            reason = str(exc)
        except SerdeError as exc:
            reason = f'invalid CDR for {connection.msgtype}: {exc}'
        except Exception as exc:  # noqa: BLE001 - a bad message must not stop the analysis
            reason = f'{type(exc).__name__}: {exc}'
        self.decode_errors[connection.topic] += 1
        return DecodeError(connection.topic, timestamp, connection.msgtype, _one_line(reason))

    def _deserialize(self, raw: bytes, typename: str) -> Any:
        """``typestore.deserialize_cdr``, ignoring bytes after the end of the message.

        rclpy's ``serialize_message`` (``rmw_serialize`` of rmw_fastrtps)
        returns a buffer of the *estimated* size, which for messages with
        strings (``JointState.name``) is longer than the CDR it holds; ROS
        deserializers ignore the excess but rosbags rejects more than 3
        trailing bytes.  Such recordings are valid, so they are accepted.
        """
        try:
            return self._typestore.deserialize_cdr(raw, typename)
        except SerdeError as exc:
            if 'size mismatch' not in str(exc):
                raise
        msgdef = self._typestore.get_msgdef(typename)
        func = msgdef.deserialize_cdr_le if raw[1] else msgdef.deserialize_cdr_be
        message, _ = func(raw[4:], 0, msgdef.cls, self._typestore)
        return message

    def _decode_block(self, raw: bytes, joint: str) -> SampleBlock:
        return from_multiarray(self._deserialize(raw, FLOAT64_MULTIARRAY))

    def _decode_speed(self, raw: bytes, joint: str) -> SpeedSample:
        return speed_from_joint_state(self._deserialize(raw, JOINT_STATE), joint)

    def _decode_diagnostics(self, raw: bytes, joint: str) -> tuple[float, list[CheckStatus]]:
        return from_diagnostic_array(self._deserialize(raw, DIAGNOSTIC_ARRAY))

    # ------------------------------------------------------------------ lifetime

    def close(self) -> None:
        """Close the bag (idempotent)."""
        if self._reader is not None and self._reader.is_open:
            self._reader.close()

    def __enter__(self) -> BagReader:
        return self

    def __exit__(self, *exc_info: Any) -> bool:
        self.close()
        return False

    @property
    def ros_distro(self) -> str | None:
        """``ros_distro`` of the bag's metadata (None without metadata.yaml)."""
        metadata = getattr(getattr(self._reader, 'storage', None), 'metadata', None)
        return getattr(metadata, 'ros_distro', None)

    def custom_data(self) -> dict[str, str]:
        """``custom_data`` of the bag's metadata (empty without metadata.yaml)."""
        metadata = getattr(getattr(self._reader, 'storage', None), 'metadata', None)
        return dict(getattr(metadata, 'custom', None) or {})

    def description(self) -> GearboxDescription | None:
        """What the bag says it monitored: the first ``gearbox/description`` message (the
        one in the namespace of the vibration topic where there are several), else the copy
        in ``custom_data``; None for a bag that carries neither (older bags, other tools).

        Raises
        ------
        DescriptionError
            the bag carries a description that cannot be read.
        """
        connections = [
            c
            for c in self._connections
            if c.msgtype == DESCRIPTION_TYPE
            and (c.topic == '/' + DESCRIPTION_TOPIC or c.topic.endswith('/' + DESCRIPTION_TOPIC))
        ]
        vibration = [t for t in self._topics if t.endswith('/' + VIBRATION_TOPIC)]
        if vibration and len({c.topic for c in connections}) > 1:
            ns = vibration[0][: -len(VIBRATION_TOPIC)]
            connections = [
                c for c in connections if c.topic == ns + DESCRIPTION_TOPIC
            ] or connections
        for connection, _, raw in self._raw(connections[:1]):
            try:
                text = self._typestore.deserialize_cdr(raw, DESCRIPTION_TYPE).data
            except Exception as exc:  # noqa: BLE001 - a damaged message is reported as such
                raise DescriptionError(
                    f'{self.path}: the {connection.topic} message cannot be decoded ({exc})'
                ) from None
            return GearboxDescription.from_yaml(text, f'{self.path}: {connection.topic}')
        text = self.custom_data().get(CUSTOM_DATA_KEY)
        if text:
            return GearboxDescription.from_yaml(text, f'{self.path}: custom_data')
        return None

    def check_required(self, require: Sequence[str]) -> None:
        """Raise :class:`BagError` unless every required topic is present with messages.

        A required name matches as in :meth:`messages`; a planetary_monitor
        topic (:data:`EXPECTED_TYPES`) must also have its wire-format type.

        Parameters
        ----------
        require : sequence of str
            Topic names that must be present, e.g. ``(VIBRATION_TOPIC,)``.

        Raises
        ------
        BagError
            Naming the missing, empty or mistyped topics and the topics the bag has.
        """
        if isinstance(require, str):
            require = (require,)
        types = {name: info.msgtype for name, info in self._topics.items()}
        missing = [r for r in require if not any(_topic_matches(r, n) for n in types)]
        if missing:
            if not any(_expected_type(name) for name in types):
                problem = 'no planetary_monitor topics'
            else:
                problem = 'missing required topic(s)'
            raise BagError(
                self.path,
                f'{problem}: required {", ".join(missing)}; bag has {_list_topics(types, types)}',
            )
        for pattern in require:
            matched = [n for n in types if _topic_matches(pattern, n)]
            expected = _expected_type(pattern)
            if expected and not [n for n in matched if types[n] == expected]:
                raise BagError(
                    self.path,
                    f'topic {matched[0]} has type {types[matched[0]]}, expected {expected}',
                )
            if not sum(self._topics[n].count for n in matched):
                raise BagError(self.path, f'required topic {", ".join(matched)} has no messages')


def _open_error(path: Path, storage: str, exc: BaseException) -> BagError:
    """Turn a rosbags failure to open ``path`` into one :class:`BagError` line."""
    text = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
    lowered = text.lower()
    if 'yaml' in lowered or 'metadata' in lowered:
        return BagError(path, f'invalid metadata.yaml: {text}')
    if 'files are missing' in lowered:
        return BagError(path, f'storage file listed in metadata.yaml is missing: {text}')
    if storage == 'mcap':
        return BagError(
            path,
            f'corrupt or truncated MCAP file: {text} (if it is a recording that was not '
            f'closed, `planetary-monitor bag-recover {path}` rebuilds it)',
        )
    if storage == 'sqlite3':
        return BagError(path, f'corrupt or truncated SQLite3 file: {text}')
    return BagError(path, f'cannot open bag: {type(exc).__name__}: {text}')


def _check_sqlite_size(file: Path) -> None:
    """Raise :class:`BagError` if a ``.db3`` is shorter than its header says (truncated).

    Reads only the 100-byte SQLite header: the in-header page count is valid
    when "version-valid-for" equals the change counter (SQLite >= 3.7.0).
    Truncation is otherwise found only when the missing pages are read.
    """
    try:
        with file.open('rb') as stream:
            header = stream.read(100)
        size = file.stat().st_size
    except OSError:
        return  # reported by the reader
    if len(header) < 100 or not header.startswith(b'SQLite format 3\x00'):
        return  # not a database at all: the reader reports it
    page_size = int.from_bytes(header[16:18], 'big')
    page_size = 65536 if page_size == 1 else page_size
    pages = int.from_bytes(header[28:32], 'big')
    if header[24:28] == header[92:96] and pages and size < pages * page_size:
        raise BagError(
            file,
            f'truncated SQLite3 file: {size} bytes, header says '
            f'{pages} pages x {page_size} bytes = {pages * page_size}',
        )


MCAP_MAGIC = b'\x89MCAP0\r\n'
"""The 8 bytes an MCAP file starts and (when finished) ends with."""


def unfinished_reason(path: Path | str) -> str | None:
    """Why the bag at ``path`` is an unfinished recording, or None if it is not one.

    An unfinished recording is one whose writer never closed it (killed, crashed): an
    MCAP file that starts as one but has no footer, or a SQLite3 file with a hot
    journal or with no ``metadata.yaml`` and an empty ``metadata`` table (rosbag2 and
    rosbags fill both on close). ``planetary-monitor bag-recover`` rebuilds such a bag
    (:func:`planetary_monitor.io.bag_recovery.recover_bag`). Files that are not
    recordings at all (garbage, another format) are not "unfinished": None.

    Parameters
    ----------
    path : Path or str
        A bag directory or a single ``.mcap``/``.db3`` file.

    Returns
    -------
    str or None
        One line naming the file and what is missing; None for a finished bag, a path
        that does not exist or cannot be read, or a file that is not a recording.
    """
    path = Path(path)
    has_metadata = path.is_dir() and (path / 'metadata.yaml').is_file()
    if path.is_file():
        files, has_metadata = [path], False
    elif path.is_dir():
        files = sorted(p for p in path.iterdir() if p.is_file() and p.suffix in _STORAGE_SUFFIXES)
    else:
        return None
    for file in files:
        try:
            size = file.stat().st_size
            with file.open('rb') as stream:
                head = stream.read(8)
                stream.seek(max(0, size - 8))
                tail = stream.read(8)
        except OSError:
            return None
        if file.suffix == '.mcap':
            if size == 0 and not has_metadata:
                return f'{file.name} is empty (the recorder was killed before its first flush)'
            if head == MCAP_MAGIC and (size < 16 or tail != MCAP_MAGIC):
                return f'{file.name} has no MCAP footer (the recorder was killed or crashed)'
            continue
        journal = file.with_name(file.name + '-journal')
        if journal.is_file() and journal.stat().st_size > 0:
            return f'{file.name} has an uncommitted transaction ({journal.name})'
        if not has_metadata and head == b'SQLite f':
            try:
                conn = sqlite3.connect(f'file:{file}?mode=ro', uri=True)
                try:
                    rows = conn.execute('SELECT count(*) FROM metadata').fetchone()[0]
                finally:
                    conn.close()
            except sqlite3.DatabaseError:
                continue  # no metadata table (rosbag2 before Humble) or not a bag
            if not rows:
                return f'{file.name} was not closed (no metadata row, no metadata.yaml)'
    return None


def open_bag(path: Path | str, require: Sequence[str] = (), typestore: Any = None) -> BagReader:
    """Open a rosbag2 bag for reading.

    Parameters
    ----------
    path : Path or str
        A bag directory, or a single ``.mcap``/``.db3`` storage file.
        A directory without ``metadata.yaml`` but with exactly one storage
        file is read from that file (its own index carries the topics,
        counts and QoS); ``BagReader.has_metadata`` is then False.
    require : sequence of str, optional
        Topics that must be present, of their wire-format type, and
        have at least one message, e.g. ``(VIBRATION_TOPIC,)``.
    typestore : rosbags.typesys.store.Typestore, optional
        Typestore used for decoding (default ROS 2 Jazzy).

    Returns
    -------
    BagReader
        The open bag (close it, or use it in a ``with`` block).

    Raises
    ------
    BagError
        (a ``ValueError``, one line naming the path) if the path is
        missing, an empty directory, not a bag, has corrupt or truncated
        storage or metadata, or lacks a required topic.
    """
    path = Path(path)
    if not path.exists():
        raise BagError(path, 'no such file or directory')
    has_metadata = True
    target = path
    if path.is_dir():
        entries = list(path.iterdir())
        if not entries:
            raise BagError(path, 'empty directory, not a rosbag2 bag')
        if not (path / 'metadata.yaml').is_file():
            has_metadata = False
            storage_files = sorted(
                p for p in entries if p.is_file() and p.suffix in _STORAGE_SUFFIXES
            )
            if not storage_files:
                raise BagError(
                    path, 'not a rosbag2 bag: no metadata.yaml and no .mcap or .db3 file'
                )
            if len(storage_files) > 1:
                raise BagError(
                    path,
                    f'no metadata.yaml and {len(storage_files)} storage files '
                    f'(a split bag?); run `ros2 bag reindex` to rebuild it',
                )
            target = storage_files[0]
    elif path.suffix not in _STORAGE_SUFFIXES:
        raise BagError(path, 'not a bag: expected a rosbag2 directory or a .mcap/.db3 file')
    storage = _storage_of(path)
    if (unfinished := unfinished_reason(path)) is not None:
        raise BagError(
            path,
            f'corrupt or truncated {"MCAP" if storage == "mcap" else "SQLite3"} file: an '
            f'unfinished recording ({unfinished}); run `planetary-monitor bag-recover {path}` '
            f'to rebuild its index and metadata.yaml',
        )
    if storage == 'sqlite3':
        for file in [target] if target.is_file() else sorted(target.glob('*.db3')):
            try:
                _check_sqlite_size(file)
            except BagError as exc:
                raise BagError(path, exc.problem) from None
    try:
        reader = Reader(target)
        reader.open()
    except Exception as exc:  # noqa: BLE001 - every failure to open is reported as BagError
        raise _open_error(path, storage, exc) from exc
    try:
        bag = BagReader(
            reader,
            path,
            storage=storage,
            has_metadata=has_metadata,
            typestore=typestore if typestore is not None else _default_typestore(),
        )
        bag.check_required(require)
    except BaseException:
        reader.close()
        raise
    return bag


def bag_summary(path: Path | str) -> dict[str, Any]:
    """Summarise a bag as a JSON-serialisable dict (for a CLI ``info``).

    Keys: ``path``, ``storage``, ``has_metadata``, ``message_count``,
    ``start_s``, ``end_s``, ``duration_s`` and ``topics`` (name -> ``type``,
    ``count``, ``qos``: list of dicts with ``reliability``, ``durability``,
    ``history``, ``depth``), topics sorted by name.

    Parameters
    ----------
    path : Path or str
        The bag (as for :func:`open_bag`).

    Returns
    -------
    dict
        The summary; times in s.

    Raises
    ------
    BagError
        as :func:`open_bag`.
    """
    with open_bag(path) as bag:
        return {
            'path': str(bag.path),
            'storage': bag.storage,
            'has_metadata': bag.has_metadata,
            'message_count': bag.message_count,
            'start_s': bag.start_s,
            'end_s': None if bag.end_ns is None else bag.end_ns / _NS_PER_S,
            'duration_s': bag.duration_s,
            'topics': {
                name: {
                    'type': info.msgtype,
                    'count': info.count,
                    'qos': [q._asdict() for q in info.qos],
                }
                for name, info in sorted(bag.topics().items())
            },
        }
