"""Rebuild a readable rosbag2 bag from what a killed or crashed recording left on disk.

A recording that is not closed (SIGKILL, power loss, a crash) lacks what is written at
the end: the MCAP summary and footer, the SQLite ``metadata`` row, and ``metadata.yaml``.
:class:`~planetary_monitor.io.bag_io.BagWriter.flush` (called every ``--chunk-s`` by
``record``) makes the messages themselves durable: complete MCAP chunks, committed SQLite
rows. :func:`recover_bag` reads those back, tolerating a torn tail, and writes them into a
new, finalised bag in the same place and storage, with ``metadata.yaml``:

* **mcap**: the file is scanned record by record from its header (no summary is needed);
  every complete chunk (and unchunked message) is kept, a chunk whose checksum or layout
  is wrong is skipped and reported, and the scan stops at the first record that runs past
  the end of the file (the chunk being written when the process died).
* **sqlite3**: SQLite's journal restores the last committed state when the file is opened;
  every committed row is kept, in insertion order.

The damaged storage file is kept next to the new one as ``<name>.damaged`` (pass
``keep_damaged=False`` to delete it once the new bag has been verified), so nothing that
was on disk is lost by recovering. The new bag's ``custom_data`` records the recovery.
Used by ``planetary-monitor bag-recover`` (``docs/record_replay.md``).
"""

from __future__ import annotations

import os
import shutil
import sqlite3
import struct
from collections import Counter
from collections.abc import Iterator
from dataclasses import dataclass, field
from io import BytesIO
from pathlib import Path
from typing import Any

from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.rosbag2.metadata import parse_qos
from rosbags.rosbag2.storage_mcap import decompress, get_qos
from rosbags.typesys import Stores, get_types_from_idl, get_types_from_msg, get_typestore

from planetary_monitor import __version__
from planetary_monitor.io.bag_io import (
    MCAP_MAGIC,
    BagError,
    open_bag,
    unfinished_reason,
)

__all__ = ['RecoveryReport', 'recover_bag']

_DAMAGED_SUFFIX = '.damaged'
_TMP_DIR = '.bag-recover'
_U16 = struct.Struct('<H')
_U32 = struct.Struct('<I')
_U64 = struct.Struct('<Q')


@dataclass
class RecoveryReport:
    """What :func:`recover_bag` did.

    Attributes
    ----------
    path : Path
        The bag directory (now a finalised bag).
    storage : str
        ``'mcap'`` or ``'sqlite3'``.
    counts : dict of str to int
        Messages recovered per topic (topics without messages included).
    start_ns, end_ns : int or None
        Bag time of the first and last recovered message [ns] (None if there are none).
    problems : list of str
        One line per thing that could not be recovered (the torn tail, a bad chunk, a
        message on an undefined channel); empty if everything was kept.
    damaged : Path or None
        Where the original storage file was kept (None if deleted).
    already_complete : bool
        True if the bag was finalised already (nothing was changed).
    """

    path: Path
    storage: str
    counts: dict[str, int] = field(default_factory=dict)
    start_ns: int | None = None
    end_ns: int | None = None
    problems: list[str] = field(default_factory=list)
    damaged: Path | None = None
    already_complete: bool = False

    @property
    def message_count(self) -> int:
        """Messages recovered, all topics."""
        return sum(self.counts.values())

    def summary(self) -> str:
        """One line for the user."""
        if self.already_complete:
            return f'{self.path}: the bag is complete ({self.storage}); nothing to recover'
        span = (
            f' over {(self.end_ns - self.start_ns) / 1e9:.1f} s'
            if self.start_ns is not None and self.end_ns is not None
            else ''
        )
        counts = ', '.join(f'{t} {n}' for t, n in self.counts.items()) or 'no topics'
        lost = f'; not recovered: {"; ".join(self.problems)}' if self.problems else ''
        kept = f'; damaged original kept as {self.damaged.name}' if self.damaged else ''
        return f'{self.path}: recovered {self.message_count} messages{span} ({counts}){lost}{kept}'


@dataclass
class _Channel:
    topic: str
    msgtype: str
    encoding: str
    msgdef_format: str  # 'ros2msg' / 'ros2idl' / ''
    msgdef: str
    qos: list[Any]


# --------------------------------------------------------------------------- mcap scanning


def _read(stream: BytesIO, size: int) -> bytes:
    data = stream.read(size)
    if len(data) != size:
        raise ValueError(f'record ends after {len(data)} of {size} bytes')
    return data


def _string(stream: BytesIO) -> str:
    return _read(stream, _U32.unpack(_read(stream, 4))[0]).decode('utf-8')


def _schema(body: bytes) -> tuple[int, str, str, str]:
    stream = BytesIO(body)
    (schema_id,) = _U16.unpack(_read(stream, 2))
    name = _string(stream)
    encoding = _string(stream)
    data = _read(stream, _U32.unpack(_read(stream, 4))[0]).decode('utf-8')
    return schema_id, name, encoding, data


def _channel(body: bytes, schemas: dict[int, tuple[str, str, str]]) -> tuple[int, _Channel]:
    stream = BytesIO(body)
    channel_id, schema_id = struct.unpack('<HH', _read(stream, 4))
    topic = _string(stream)
    encoding = _string(stream)
    metadata = _read(stream, _U32.unpack(_read(stream, 4))[0])
    name, fmt, msgdef = schemas.get(schema_id, ('', '', ''))
    if not name:
        raise ValueError(f'channel {channel_id} ({topic}) refers to unknown schema {schema_id}')
    return channel_id, _Channel(topic, name, encoding, fmt, msgdef, list(get_qos(metadata)))


def _chunk_records(body: bytes) -> bytes:
    """The decompressed records of a chunk record body (checksum verified)."""
    stream = BytesIO(body)
    _start, _end, size, crc = struct.unpack('<QQQI', _read(stream, 28))
    compression = _string(stream)
    (compressed_size,) = _U64.unpack(_read(stream, 8))
    return decompress(_read(stream, compressed_size), compression, size, crc)


def _scan_mcap(file: Path, problems: list[str]) -> Iterator[tuple[str, Any]]:
    """Yield ``('channel', (id, _Channel))`` and ``('message', (id, t_ns, data))`` events."""
    schemas: dict[int, tuple[str, str, str]] = {}
    size = file.stat().st_size
    with file.open('rb') as stream:
        magic = stream.read(8)
        if not magic:
            problems.append('nothing: the file is empty (killed before its first flush)')
            return
        if magic != MCAP_MAGIC:
            raise BagError(file, 'not an MCAP file (bad magic); it cannot be recovered')

        def records(source: Any, end: int, top: bool) -> Iterator[tuple[int, bytes]]:
            while source.tell() < end:
                start = source.tell()
                head = source.read(9)
                if len(head) < 9 or start + 9 + _U64.unpack(head[1:])[0] > end:
                    if top:
                        problems.append(
                            f'the last {end - start} bytes (a chunk being written when the '
                            f'recording stopped)'
                        )
                    else:
                        problems.append('a chunk with a malformed record')
                    return
                body = source.read(_U64.unpack(head[1:])[0])
                yield head[0], body

        for op, body in records(stream, size, top=True):
            if op == 0x02:  # footer: the file was finished after all
                break
            try:
                if op == 0x06:
                    inner = BytesIO(_chunk_records(body))
                    for op2, body2 in records(inner, len(inner.getvalue()), top=False):
                        yield from _mcap_record(op2, body2, schemas)
                else:
                    yield from _mcap_record(op, body, schemas)
            except (ValueError, UnicodeDecodeError, struct.error) as exc:
                problems.append(
                    f'a damaged record at byte {stream.tell() - len(body) - 9} ({exc})'
                )
            except Exception as exc:  # noqa: BLE001 - rosbags ReaderError: bad checksum etc.
                problems.append(f'a damaged chunk at byte {stream.tell() - len(body) - 9} ({exc})')


def _mcap_record(
    op: int, body: bytes, schemas: dict[int, tuple[str, str, str]]
) -> Iterator[tuple[str, Any]]:
    if op == 0x03:
        schema_id, name, encoding, data = _schema(body)
        schemas[schema_id] = (name, encoding, data)
    elif op == 0x04:
        yield 'channel', _channel(body, schemas)
    elif op == 0x05:
        if len(body) < 22:
            raise ValueError(f'message record of {len(body)} bytes')
        channel_id, _seq, log_time, _pub = struct.unpack('<HIQQ', body[:22])
        yield 'message', (channel_id, log_time, body[22:])


# --------------------------------------------------------------------------- sqlite scanning


def _scan_sqlite(file: Path, problems: list[str]) -> Iterator[tuple[str, Any]]:
    try:
        # A read-write open lets SQLite roll a hot journal back: the last committed state.
        conn = sqlite3.connect(f'file:{file}', uri=True)
        topics = conn.execute(
            'SELECT id, name, type, serialization_format, offered_qos_profiles FROM topics'
        ).fetchall()
        defs = {}
        try:
            for msgtype, encoding, text in conn.execute(
                'SELECT topic_type, encoding, encoded_message_definition FROM message_definitions'
            ):
                defs[msgtype] = (encoding, text)
        except sqlite3.DatabaseError:
            pass  # schema < 4: no definitions stored, the typestore has them
    except sqlite3.DatabaseError as exc:
        raise BagError(
            file, f'not a readable SQLite3 bag ({exc}); it cannot be recovered'
        ) from None
    try:
        for topic_id, name, msgtype, encoding, qos_text in topics:
            fmt, text = defs.get(msgtype, ('', ''))
            try:
                qos = list(parse_qos(qos_text)) if qos_text else []
            except Exception:  # noqa: BLE001 - unparsable QoS: the topic is kept without it
                qos = []
                problems.append(f'the QoS of {name} (unreadable)')
            yield 'channel', (topic_id, _Channel(name, msgtype, encoding, fmt, text, qos))
        last = 0
        while True:
            try:
                rows = conn.execute(
                    'SELECT id, topic_id, timestamp, data FROM messages WHERE id > ? '
                    'ORDER BY id LIMIT 1000',
                    (last,),
                ).fetchall()
            except sqlite3.DatabaseError as exc:
                problems.append(f'messages after row {last} ({exc})')
                return
            if not rows:
                return
            for row_id, topic_id, timestamp, data in rows:
                last = row_id
                yield 'message', (topic_id, int(timestamp), bytes(data))
    finally:
        conn.close()


# --------------------------------------------------------------------------- writing


def _add_connection(writer: Any, channel: _Channel, typestore: Any) -> Any:
    if channel.msgtype not in typestore.types:
        if not channel.msgdef:
            raise BagError(
                writer.path, f'type {channel.msgtype} of {channel.topic} has no definition'
            )
        parse = get_types_from_idl if channel.msgdef_format == 'ros2idl' else get_types_from_msg
        typestore.register(parse(channel.msgdef, channel.msgtype))
    return writer.add_connection(
        channel.topic,
        channel.msgtype,
        typestore=typestore,
        serialization_format=channel.encoding or 'cdr',
        offered_qos_profiles=channel.qos,
    )


def _storage_file(path: Path) -> tuple[Path, str]:
    files = sorted(
        p
        for p in path.iterdir()
        if p.is_file() and p.suffix in ('.mcap', '.db3') and not p.name.endswith(_DAMAGED_SUFFIX)
    )
    if not files:
        raise BagError(path, 'no .mcap or .db3 storage file: nothing to recover')
    if len(files) > 1:
        raise BagError(
            path,
            f'{len(files)} storage files ({", ".join(p.name for p in files)}); '
            f'recover one bag at a time (move the others out)',
        )
    return files[0], 'mcap' if files[0].suffix == '.mcap' else 'sqlite3'


def recover_bag(
    path: Path | str, *, keep_damaged: bool = True, typestore: Any = None
) -> RecoveryReport:
    """Rebuild a finalised bag (index, summary, ``metadata.yaml``) from a killed recording.

    Parameters
    ----------
    path
        the bag directory (a single ``.mcap``/``.db3`` file inside it names it too).
    keep_damaged
        keep the original storage file as ``<name>.damaged``; if False it is
        deleted after the new bag has been reopened and its message count checked.
    typestore
        rosbags typestore (default ROS 2 Jazzy); types it lacks are registered
        from the definitions stored in the bag.

    Returns
    -------
    RecoveryReport
        A :class:`RecoveryReport` (``already_complete`` if the bag needed nothing).

    Raises
    ------
    BagError
        one line, if the path is not a bag, holds several storage files, or
        the storage file is not a recording at all.
    """
    path = Path(path)
    if path.is_file() and path.suffix in ('.mcap', '.db3'):
        path = path.parent
    if not path.is_dir():
        raise BagError(path, 'no such bag directory')
    file, storage = _storage_file(path)
    report = RecoveryReport(path, storage)
    if unfinished_reason(path) is None:
        try:
            with open_bag(path) as bag:  # finished: prove it opens, change nothing
                report.counts = {name: info.count for name, info in bag.topics().items()}
        except BagError:
            pass  # damaged otherwise (cut short, garbage): scan what is there
        else:
            report.already_complete = True
            return report
    typestore = typestore if typestore is not None else get_typestore(Stores.ROS2_JAZZY)
    tmp_root = path / _TMP_DIR
    shutil.rmtree(tmp_root, ignore_errors=True)
    tmp_root.mkdir()
    new_bag = tmp_root / file.stem
    problems: list[str] = []
    counts: Counter[str] = Counter()
    try:
        writer = Writer(
            new_bag,
            version=9,
            storage_plugin=StoragePlugin.MCAP if storage == 'mcap' else StoragePlugin.SQLITE3,
        )
        writer.set_custom_data('planetary_monitor.version', __version__)
        writer.open()
        connections: dict[int, Any] = {}
        topics: list[str] = []
        undefined: Counter[int] = Counter()
        start = end = None
        events = _scan_mcap(file, problems) if storage == 'mcap' else _scan_sqlite(file, problems)
        for kind, item in events:
            if kind == 'channel':
                key, channel = item
                if key not in connections:
                    connections[key] = _add_connection(writer, channel, typestore)
                    if channel.topic not in topics:
                        topics.append(channel.topic)
                continue
            key, stamp, data = item
            connection = connections.get(key)
            if connection is None:
                undefined[key] += 1
                continue
            writer.write(connection, stamp, data)
            counts[connection.topic] += 1
            start = stamp if start is None else min(start, stamp)
            end = stamp if end is None else max(end, stamp)
        problems.extend(
            f'{n} messages on undefined channel {key}' for key, n in sorted(undefined.items())
        )
        writer.set_custom_data(
            'planetary_monitor.recovered',
            f'bag-recover {__version__}: {sum(counts.values())} messages'
            + (f'; lost: {"; ".join(problems)}' if problems else ''),
        )
        writer.close()
        new_file = new_bag / file.name
        with open_bag(new_bag) as check:
            if check.message_count != sum(counts.values()):
                raise BagError(
                    path,
                    f'recovered bag has {check.message_count} messages, '
                    f'{sum(counts.values())} were written; the original is unchanged',
                )
        damaged = file.with_name(file.name + _DAMAGED_SUFFIX)
        for extra in path.iterdir():  # SQLite side files belong to the damaged file
            if extra.name.startswith(file.name + '-'):
                extra.rename(damaged.with_name(damaged.name + extra.name[len(file.name) :]))
        file.rename(damaged)
        os.replace(new_file, file)
        os.replace(new_bag / 'metadata.yaml', path / 'metadata.yaml')
        if not keep_damaged:
            for old in path.glob(damaged.name + '*'):
                old.unlink()
            damaged = None
    finally:
        shutil.rmtree(tmp_root, ignore_errors=True)
    report.counts = {topic: counts[topic] for topic in topics}
    report.start_ns, report.end_ns = start, end
    report.problems = problems
    report.damaged = damaged
    return report
