"""Sample sources of the sensor node (ROS-free): file formats, looping, errors, DAQ, streaming."""

from __future__ import annotations

import math
import sys
import types

import numpy as np
import pytest

from planetary_monitor import sources
from planetary_monitor.sources import (
    BlockStreamer,
    DaqError,
    DaqSource,
    FakeDaq,
    FileSource,
    PeriodicResponse,
    PeriodicResponseSource,
    SampleSource,
    SourceError,
    make_source,
)

FS = 1000.0


def _signal(n=250, channels=2):
    t = np.arange(n) / FS
    return np.vstack([np.sin(2 * np.pi * 50 * t + i) * (i + 1) for i in range(channels)])


def _read_all(src, n):
    out = []
    while not getattr(src, 'exhausted', False):
        chunk = src.read(n)
        if chunk.samples.shape[1] == 0:
            break
        out.append(chunk.samples)
    return np.hstack(out)


# --------------------------------------------------------------------------- formats
def test_csv_with_header_time_and_speed_columns(tmp_path):
    x = _signal()
    t = np.arange(x.shape[1]) / FS
    path = tmp_path / 'rec.csv'
    rows = ['# recorded on the rig', 'time_s,ring_x,ring_y,speed_rpm']
    rows += [f'{ti:.6f},{float(a)!r},{float(b)!r},1500' for ti, a, b in zip(t, x[0], x[1])]
    path.write_text('\n'.join(rows) + '\n')
    src = FileSource(path, loop=False)
    assert isinstance(src, SampleSource)
    assert src.channels == ('ring_x', 'ring_y')
    assert src.sample_rate_hz == pytest.approx(FS, rel=1e-6)
    chunk = src.read(100)
    assert chunk.speed_rad_s == pytest.approx(1500 * 2 * math.pi / 60)
    np.testing.assert_allclose(chunk.samples, x[:, :100])


def test_csv_without_header_needs_a_rate_and_takes_names(tmp_path):
    x = _signal(channels=3)
    path = tmp_path / 'plain.txt'
    np.savetxt(path, x.T)  # whitespace separated
    with pytest.raises(SourceError, match=r'plain\.txt.*no sample rate.*file_sample_rate_hz'):
        FileSource(path)
    src = FileSource(path, sample_rate_hz=FS, channels=['a', 'b', 'c'], speed_rpm=1200.0)
    assert src.channels == ('a', 'b', 'c')
    chunk = src.read(250)
    np.testing.assert_allclose(chunk.samples, x)
    assert chunk.speed_rad_s == pytest.approx(1200 * 2 * math.pi / 60)
    src2 = FileSource(path, sample_rate_hz=FS)
    assert src2.channels == ('ch0', 'ch1', 'ch2')
    assert math.isnan(src2.read(10).speed_rad_s)


def test_npy_either_orientation(tmp_path):
    x = _signal(channels=3)
    for name, arr in (('cs.npy', x), ('sc.npy', x.T), ('one.npy', x[0])):
        np.save(tmp_path / name, arr)
        src = FileSource(tmp_path / name, sample_rate_hz=FS, loop=False)
        want = x if arr.ndim == 2 else x[:1]
        np.testing.assert_allclose(_read_all(src, 64), want)


def test_wav_int16_scaled_and_rate_from_file(tmp_path):
    from scipy.io import wavfile

    x = _signal(channels=2) / 2.5
    pcm = np.round(x.T * 32767).astype(np.int16)
    path = tmp_path / 'rec.wav'
    wavfile.write(path, 8000, pcm)
    src = FileSource(path, scale=9.81, loop=False)
    assert src.sample_rate_hz == 8000.0
    assert src.channels == ('ch0', 'ch1')
    got = _read_all(src, 100)
    np.testing.assert_allclose(got, pcm.T / 32768.0 * 9.81)
    # a given rate overrides the file's
    assert FileSource(path, sample_rate_hz=FS).sample_rate_hz == FS


def test_wav_float32(tmp_path):
    from scipy.io import wavfile

    x = _signal(channels=1).astype(np.float32)
    wavfile.write(tmp_path / 'f.wav', 1000, x[0])
    np.testing.assert_allclose(
        _read_all(FileSource(tmp_path / 'f.wav', loop=False), 50), x, rtol=1e-6
    )


def test_mat_variable_and_rate(tmp_path):
    from scipy.io import savemat

    x = _signal(channels=2)
    savemat(tmp_path / 'one.mat', {'accel': x.T, 'fs': FS})
    src = FileSource(tmp_path / 'one.mat', loop=False)
    assert src.sample_rate_hz == FS
    np.testing.assert_allclose(_read_all(src, 100), x)
    savemat(tmp_path / 'two.mat', {'accel': x.T, 'other': x, 'fs': FS})
    with pytest.raises(
        SourceError, match=r'two\.mat: several arrays .*accel, other.*file_variable'
    ):
        FileSource(tmp_path / 'two.mat')
    src = FileSource(tmp_path / 'two.mat', variable='other', loop=False)
    np.testing.assert_allclose(_read_all(src, 100), x)
    with pytest.raises(SourceError, match=r"no numeric array 'nope'"):
        FileSource(tmp_path / 'two.mat', variable='nope')


# --------------------------------------------------------------------------- loop
def test_loop_wraps_and_no_loop_ends_with_a_short_chunk(tmp_path):
    x = _signal(n=250, channels=1)
    np.save(tmp_path / 'x.npy', x)
    looped = FileSource(tmp_path / 'x.npy', sample_rate_hz=FS, loop=True)
    got = np.hstack([looped.read(100).samples for _ in range(6)])  # 600 samples of 250
    np.testing.assert_allclose(got, np.tile(x, 3)[:, :600])
    assert not looped.exhausted
    once = FileSource(tmp_path / 'x.npy', sample_rate_hz=FS, loop=False)
    sizes = []
    while not once.exhausted:
        sizes.append(once.read(100).samples.shape[1])
    assert sizes == [100, 100, 50]
    assert once.read(100).samples.shape == (1, 0)


# --------------------------------------------------------------------------- errors
@pytest.mark.parametrize(
    'name, content, pattern',
    [
        ('missing.csv', None, r'missing\.csv: no such file'),
        ('data.xyz', b'1,2\n', r"data\.xyz: unknown file format '\.xyz'"),
        ('empty.csv', b'# nothing\n', r'empty\.csv: the file holds no samples'),
        ('ragged.csv', b'a,b\n1,2\n3\n', r'ragged\.csv: line 3: 1 values, expected 2'),
        ('text.csv', b'a,b\n1,2\n3,x\n', r"text\.csv: line 3: not a number in '3,x'"),
        ('bad.wav', b'RIFF not really a wave file', r'bad\.wav: cannot read WAV file'),
        ('bad.mat', b'garbage' * 40, r'bad\.mat: '),
        ('bad.npy', b'not numpy', r'bad\.npy: not an NPY file'),
        (
            'jitter.csv',
            b't,x\n0,1\n0.001,2\n0.003,3\n',
            r"jitter\.csv: column 't' is not uniformly",
        ),
    ],
)
def test_bad_files_name_the_file_and_the_problem(tmp_path, name, content, pattern):
    path = tmp_path / name
    if content is not None:
        path.write_bytes(content)
    with pytest.raises(SourceError, match=pattern):
        FileSource(path, sample_rate_hz=FS)


def test_channel_count_mismatch_and_bad_names(tmp_path):
    np.save(tmp_path / 'x.npy', _signal(channels=2))
    with pytest.raises(SourceError, match=r'x\.npy: 3 channel names given .* file has 2'):
        FileSource(tmp_path / 'x.npy', sample_rate_hz=FS, channels=['a', 'b', 'c'])
    with pytest.raises(SourceError, match=r"bad channel name ' b'"):
        FileSource(tmp_path / 'x.npy', sample_rate_hz=FS, channels=['a', ' b'])
    with pytest.raises(SourceError, match='no file given'):
        FileSource('', sample_rate_hz=FS)


def test_make_source_kinds(tmp_path):
    np.save(tmp_path / 'x.npy', _signal())
    assert isinstance(make_source('file', path=tmp_path / 'x.npy', sample_rate_hz=FS), FileSource)
    daq = make_source(
        'daq', device='fake', speed_rpm=1500.0, channels=['a'], sample_rate_hz=FS, realtime=False
    )
    assert isinstance(daq, DaqSource) and daq.channels == ('a',)
    with pytest.raises(
        SourceError, match=r"unknown source 'bogus' \(expected one of virtual_rig, file, daq\)"
    ):
        make_source('bogus')
    with pytest.raises(SourceError, match="unknown DAQ device 'nidaq'"):
        make_source('daq', device='nidaq')


# --------------------------------------------------------------------------- DAQ
class FakeClock:
    def __init__(self):
        self.t = 100.0

    def __call__(self):
        return self.t


def test_fake_daq_is_paced_by_its_clock_and_continuous():
    clock = FakeClock()
    dev = FakeDaq(
        channels=('x', 'y'),
        sample_rate_hz=FS,
        tones=((50.0, 2.0),),
        noise_m_s2=0.0,
        speed_rpm=1500.0,
        clock=clock,
    )
    assert isinstance(dev, sources.DaqDevice)
    src = DaqSource(dev)
    assert src.available() == 0
    clock.t += 0.25
    assert src.available() == 250
    a = src.read(100).samples
    b = src.read(150)
    assert src.available() == 0
    t = np.arange(250) / FS
    np.testing.assert_allclose(
        np.hstack([a, b.samples])[0], 2.0 * np.sin(2 * np.pi * 50 * t), atol=1e-12
    )
    assert b.speed_rad_s == pytest.approx(1500 * 2 * math.pi / 60)
    with pytest.raises(DaqError, match='timeout'):
        src.timeout_s = 0.01
        src.read(100)  # the fake clock does not advance
    src.close()


def test_fake_daq_disconnect_raises_daq_error():
    dev = FakeDaq(channels=('x',), sample_rate_hz=FS, fail_after_samples=150, realtime=False)
    src = DaqSource(dev)
    src.read(100)
    with pytest.raises(DaqError, match='disconnected after 100 samples'):
        src.read(100)


def test_sounddevice_missing_is_a_clear_error(monkeypatch):
    monkeypatch.setitem(sys.modules, 'sounddevice', None)  # import fails
    with pytest.raises(DaqError, match='optional package sounddevice'):
        make_source('daq', device='sounddevice', channels=['a'], sample_rate_hz=FS)


def test_sounddevice_source_with_a_stub_module(monkeypatch):
    """The sounddevice driver against a stand-in for the package (PortAudio thread = test)."""
    streams = []

    class InputStream:
        def __init__(self, samplerate, channels, dtype, device, callback):
            self.kw = dict(samplerate=samplerate, channels=channels, dtype=dtype, device=device)
            self.callback = callback
            self.started = self.closed = False
            streams.append(self)

        def start(self):
            self.started = True

        def stop(self):
            self.started = False

        def close(self):
            self.closed = True

    monkeypatch.setitem(sys.modules, 'sounddevice', types.SimpleNamespace(InputStream=InputStream))
    src = make_source(
        'daq',
        device='sounddevice',
        channels=['l', 'r'],
        sample_rate_hz=FS,
        device_name='2',
        scale=10.0,
        speed_rpm=900.0,
    )
    stream = streams[0]
    assert not stream.started  # started at the first use
    assert src.available() == 0
    assert stream.started and stream.kw == dict(
        samplerate=FS, channels=2, dtype='float32', device=2
    )
    frames = np.arange(60, dtype=np.float32).reshape(30, 2) / 100
    stream.callback(frames[:20], 20, None, None)
    stream.callback(frames[20:], 10, None, None)
    assert src.available() == 30
    a = src.read(25)
    np.testing.assert_allclose(a.samples, frames[:25].T * 10.0, rtol=1e-6)
    assert a.speed_rad_s == pytest.approx(900 * 2 * math.pi / 60)
    assert src.available() == 5
    src.timeout_s = 0.01
    with pytest.raises(DaqError, match='timeout'):
        src.read(10)
    src.close()
    assert stream.closed


# --------------------------------------------------------------------------- streaming
def test_block_streamer_clock_paced_is_gap_free_and_drift_free(tmp_path):
    np.save(tmp_path / 'x.npy', _signal(n=1000, channels=2))
    src = FileSource(tmp_path / 'x.npy', sample_rate_hz=FS, loop=True)
    st = BlockStreamer(src, block_size=100)
    st.start(10.0)
    blocks = []
    now = 10.0
    for _ in range(37):
        now += 0.0333  # a timer at ~30 Hz with blocks at 10 Hz
        blocks += st.poll(now)
    assert len(blocks) == int((now - 10.0) * FS) // 100
    for k, b in enumerate(blocks):
        assert b.sequence == k
        assert b.stamp_s == 10.0 + k * 0.1 or abs(b.stamp_s - (10.0 + k * 0.1)) < 1e-9
        assert b.n_samples == 100 and b.sample_rate_hz == FS
        assert b.end_stamp_s <= now + 1e-9
    for a, b in zip(blocks, blocks[1:]):
        assert abs(b.stamp_s - a.end_stamp_s) < 1e-9


def test_block_streamer_bursts_then_reanchors_after_a_long_stall():
    dev = FakeDaq(channels=('x',), sample_rate_hz=FS, realtime=False)
    src = sources.DaqSource(dev)
    del dev  # realtime=False: always available -> burst limit applies
    st = BlockStreamer(src, block_size=100, max_burst=4)
    st.start(0.0)
    assert len(st.poll(100.0)) == 4  # paced sources: only the burst limit

    class Clocked:
        channels, sample_rate_hz = ('x',), FS

        def read(self, n):
            return sources.SourceChunk(np.zeros((1, n)), math.nan)

        def close(self):
            pass

    st = BlockStreamer(Clocked(), block_size=100, max_burst=10, max_lag_s=2.0)
    st.start(0.0)
    assert len(st.poll(0.55)) == 5
    assert st.jumps == 0
    blocks = st.poll(60.0)  # stalled for a minute
    assert st.jumps == 1 and len(blocks) == 1
    assert blocks[0].end_stamp_s == pytest.approx(60.0)
    blocks = st.poll(5.0)  # the clock went back (a bag replayed again)
    assert st.jumps == 2 and len(blocks) == 1
    assert blocks[0].end_stamp_s == pytest.approx(5.0)
    assert [b.sequence for b in st.poll(5.25)] == [blocks[0].sequence + 1, blocks[0].sequence + 2]


def test_block_streamer_ends_with_the_file(tmp_path):
    np.save(tmp_path / 'x.npy', _signal(n=250, channels=1))
    st = BlockStreamer(FileSource(tmp_path / 'x.npy', sample_rate_hz=FS, loop=False), 100)
    st.start(0.0)
    blocks = st.poll(0.3)
    assert [b.n_samples for b in blocks] == [100, 100, 50]
    assert st.exhausted and st.poll(0.5) == []


def test_periodic_response_source_is_continuous_in_phase():
    s = np.arange(64) / 64
    x = np.vstack([np.cos(2 * np.pi * s), 0.5 * np.sin(2 * np.pi * 3 * s) + 0.1])
    r = PeriodicResponse(('a', 'b'), x, 1.0, 37.0, 5.0)
    fs = 1000.0
    src = PeriodicResponseSource(fs, r)
    got = np.hstack([src.read(n).samples for n in (7, 100, 33)])
    t = np.arange(140) / fs
    np.testing.assert_allclose(got[0], np.cos(2 * np.pi * 37.0 * t), atol=1e-12)
    np.testing.assert_allclose(got[1], 0.5 * np.sin(2 * np.pi * 111.0 * t) + 0.1, atol=1e-12)
    # a new response continues from the same mesh phase
    r2 = PeriodicResponse(('a', 'b'), 2 * x, 1.0, 37.0, 5.0)
    src.set_response(r2)
    nxt = src.read(10).samples
    t2 = np.arange(140, 150) / fs
    np.testing.assert_allclose(nxt[0], 2 * np.cos(2 * np.pi * 37.0 * t2), atol=1e-12)
    # harmonics above Nyquist are dropped, not aliased
    hi = PeriodicResponseSource(100.0, PeriodicResponse(('a', 'b'), x, 1.0, 37.0, 5.0))
    np.testing.assert_allclose(hi.read(50).samples[1], 0.1, atol=1e-12)
