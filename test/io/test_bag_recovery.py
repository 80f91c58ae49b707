"""Crash-safe bags: ``BagWriter.flush`` makes messages survive a SIGKILL, ``recover_bag``
rebuilds a finalised bag from what a killed writer left (issue 14, defect 3)."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from planetary_monitor.blocks import SampleBlock
from planetary_monitor.errors import PlanetaryMonitorError
from planetary_monitor.io.bag_io import (
    BagError,
    BagWriter,
    open_bag,
    unfinished_reason,
)
from planetary_monitor.io.bag_recovery import recover_bag
from planetary_monitor.io.wire_format import INPUT_SPEED_TOPIC, VIBRATION_TOPIC

STORAGES = ('mcap', 'sqlite3')
SUFFIX = {'mcap': '.mcap', 'sqlite3': '.db3'}

# Writes N blocks and speeds, flushing after FLUSH_AT of them, then dies like SIGKILL
# (os._exit: no finaliser, no atexit, unflushed buffers lost).
KILLED_WRITER = textwrap.dedent(
    """
    import os, sys
    import numpy as np
    from planetary_monitor.blocks import SampleBlock
    from planetary_monitor.io.bag_io import BagWriter
    storage, out, n, flush_at, n_samples = sys.argv[1], sys.argv[2], *map(int, sys.argv[3:6])
    bag = BagWriter(out, storage)
    for k in range(n):
        block = SampleBlock(
            stamp_s=100.0 + 0.1 * k, sample_rate_hz=2560.0, sequence=k,
            input_speed_rad_s=157.0, channels=('acc_x', 'acc_y'),
            samples=np.full((2, n_samples), float(k)),
        )
        bag.write_block('gearbox/vibration', block)
        bag.write_speed('gearbox/input_speed', 100.0 + 0.1 * k, 157.0 + k)
        if k + 1 in (flush_at, flush_at // 2):
            bag.flush()
    os._exit(9)
    """
)


def killed_bag(path, storage, n=40, flush_at=30, n_samples=64):
    """A bag as a writer killed after flushing ``flush_at`` of ``n`` block+speed pairs."""
    subprocess.run(
        [
            sys.executable,
            '-c',
            KILLED_WRITER,
            storage,
            str(path),
            str(n),
            str(flush_at),
            str(n_samples),
        ],
        check=False,
        timeout=60,
    )
    assert path.is_dir() and not (path / 'metadata.yaml').exists()
    return path


def block(k, n_samples=64):
    return SampleBlock(
        stamp_s=100.0 + 0.1 * k,
        sample_rate_hz=2560.0,
        sequence=k,
        input_speed_rad_s=157.0,
        channels=('acc_x', 'acc_y'),
        samples=np.full((2, n_samples), float(k)),
    )


@pytest.mark.parametrize('storage', STORAGES)
def test_killed_bag_is_reported_unfinished_in_one_line(tmp_path, storage):
    path = killed_bag(tmp_path / 'rec', storage)
    assert unfinished_reason(path) is not None
    with pytest.raises(BagError) as info:
        open_bag(path)
    text = str(info.value)
    assert '\n' not in text and 'unfinished recording' in text
    assert f'planetary-monitor bag-recover {path}' in text
    assert isinstance(info.value, PlanetaryMonitorError)


@pytest.mark.parametrize('storage', STORAGES)
def test_recover_keeps_everything_flushed(tmp_path, storage):
    path = killed_bag(tmp_path / 'rec', storage, n=40, flush_at=30)
    report = recover_bag(path)
    assert report.counts == {'/gearbox/vibration': 30, '/gearbox/input_speed': 30}
    assert report.damaged == path / f'rec{SUFFIX[storage]}.damaged' and report.damaged.exists()
    assert 'recovered 60 messages' in report.summary() and '\n' not in report.summary()
    with open_bag(path, require=(VIBRATION_TOPIC, INPUT_SPEED_TOPIC)) as bag:
        assert bag.has_metadata and bag.storage == storage
        got = [obj for _, _, obj in bag.decoded([VIBRATION_TOPIC])]
        speeds = [obj.speed_rad_s for _, _, obj in bag.decoded([INPUT_SPEED_TOPIC])]
        qos = bag.topics()['/gearbox/vibration'].qos
    assert got == [block(k) for k in range(30)]
    assert speeds == [157.0 + k for k in range(30)]
    # The QoS stored by the writer survives (replay offers it again).
    reference = BagWriter(tmp_path / 'ref', storage)
    reference.write_block(VIBRATION_TOPIC, block(0))
    reference.close()
    with open_bag(tmp_path / 'ref') as bag:
        assert bag.topics()['/gearbox/vibration'].qos == qos
    # Idempotent: a second run sees a complete bag and changes nothing.
    again = recover_bag(path)
    assert again.already_complete and 'nothing to recover' in again.summary()


@pytest.mark.parametrize('storage', STORAGES)
def test_recover_can_discard_the_damaged_file(tmp_path, storage):
    path = killed_bag(tmp_path / 'rec', storage, n=10, flush_at=10)
    report = recover_bag(path, keep_damaged=False)
    assert report.damaged is None and report.message_count == 20
    assert sorted(p.name for p in path.iterdir()) == ['metadata.yaml', f'rec{SUFFIX[storage]}']


@pytest.mark.parametrize('storage', STORAGES)
def test_killed_before_the_first_flush_recovers_an_empty_bag(tmp_path, storage):
    path = killed_bag(tmp_path / 'rec', storage, n=5, flush_at=1000)
    report = recover_bag(path)
    assert report.message_count == 0
    with open_bag(path) as bag:
        assert bag.message_count == 0


def test_torn_mcap_tail_keeps_the_complete_chunks(tmp_path):
    # Big blocks: the 1 MiB chunk limit closes several chunks; cut the last one in half.
    path = killed_bag(tmp_path / 'rec', 'mcap', n=40, flush_at=40, n_samples=8192)
    file = path / 'rec.mcap'
    os.truncate(file, file.stat().st_size - 50_000)
    report = recover_bag(path)
    n = report.counts['/gearbox/vibration']
    assert 0 < n < 40 and any('bytes' in p for p in report.problems)
    with open_bag(path) as bag:
        got = [obj for _, _, obj in bag.decoded([VIBRATION_TOPIC])]
    assert got == [block(k, 8192) for k in range(n)]


@pytest.fixture(scope='module')
def killed_mcap_bytes(tmp_path_factory):
    path = killed_bag(tmp_path_factory.mktemp('k') / 'rec', 'mcap', 12, 12, n_samples=20_000)
    return (path / 'rec.mcap').read_bytes()


@settings(
    max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(cut=st.floats(min_value=0.0, max_value=1.0), flip=st.integers(min_value=-1))
def test_recovery_of_any_damage_is_a_prefix_or_a_bag_error(
    tmp_path_factory, killed_mcap_bytes, cut, flip
):
    data = bytearray(killed_mcap_bytes[: int(len(killed_mcap_bytes) * cut)])
    if flip >= 0 and data:
        data[flip % len(data)] ^= 0xFF  # and one damaged byte anywhere
    path = tmp_path_factory.mktemp('torn') / 'rec'
    path.mkdir()
    (path / 'rec.mcap').write_bytes(bytes(data))
    try:
        recover_bag(path)
    except BagError as exc:
        assert '\n' not in str(exc)
        return
    with open_bag(path) as bag:
        got = [obj for _, _, obj in bag.decoded() if isinstance(obj, SampleBlock)]
    # Every block recovered is one that was written, in order (a flipped byte may damage
    # one block's samples or drop a chunk; it never invents or reorders blocks).
    sequences = [b.sequence for b in got]
    assert sequences == sorted(set(sequences))
    intact = [b for b in got if b == block(b.sequence, 20_000)]
    assert len(intact) >= len(got) - 1


def test_finished_bag_is_not_touched(tmp_path):
    with BagWriter(tmp_path / 'ok') as bag:
        bag.write_block(VIBRATION_TOPIC, block(0))
    before = sorted((p.name, p.stat().st_mtime_ns) for p in (tmp_path / 'ok').iterdir())
    report = recover_bag(tmp_path / 'ok')
    assert report.already_complete and report.counts == {'/gearbox/vibration': 1}
    assert sorted((p.name, p.stat().st_mtime_ns) for p in (tmp_path / 'ok').iterdir()) == before


@pytest.mark.parametrize(
    'make, text',
    [
        (lambda p: p.mkdir(), 'nothing to recover'),
        (lambda p: None, 'no such bag directory'),
        (lambda p: (p.mkdir(), (p / 'x.mcap').write_bytes(os.urandom(100))), 'not an MCAP'),
        (lambda p: (p.mkdir(), (p / 'x.db3').write_bytes(os.urandom(5000))), 'SQLite3'),
    ],
)
def test_not_a_recording_is_one_line(tmp_path, make, text):
    path = tmp_path / 'bad'
    make(path)
    with pytest.raises(BagError) as info:
        recover_bag(path)
    assert text in str(info.value) and '\n' not in str(info.value)


def test_flush_is_cheap_and_repeatable(tmp_path):
    bag = BagWriter(tmp_path / 'b')
    bag.flush()  # nothing written yet: the schema-less first chunk is empty
    for k in range(3):
        bag.write_block(VIBRATION_TOPIC, block(k))
        bag.flush()
        bag.flush()
    bag.close()
    with pytest.raises(BagError, match='closed'):
        bag.flush()
    with open_bag(tmp_path / 'b') as reader:
        assert [o for _, _, o in reader.decoded()] == [block(k) for k in range(3)]
