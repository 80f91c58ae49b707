"""import: recordings to wire-format bags, and the real GFD recordings told apart."""

from __future__ import annotations

import gzip
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.io import savemat, wavfile

from planetary_monitor.blocks import SampleBlock, SpeedSample
from planetary_monitor.gearbox.gearset import load_gearset
from planetary_monitor.io.bag_io import open_bag
from planetary_monitor.io.recording_import import RecordingImportError, import_recording
from planetary_monitor.monitoring.offline import analyze_bag
from planetary_monitor.monitoring.pipeline import Baseline, PipelineConfig
from planetary_monitor.status import Level

GFD = Path(__file__).resolve().parents[2] / 'data' / 'gfd'
F0 = 0.0023245  # input-shaft cycles per sample (data/gfd/README.md)


def blocks_of(bag):
    with open_bag(bag) as r:
        items = list(r.decoded())
    return (
        [o for _, _, o in items if isinstance(o, SampleBlock)],
        [o for _, _, o in items if isinstance(o, SpeedSample)],
    )


def test_npy_import_round_trip(tmp_path):
    x = np.random.default_rng(0).standard_normal((2, 2500))
    np.save(tmp_path / 'r.npy', x)
    s = import_recording(
        tmp_path / 'r.npy',
        tmp_path / 'bag',
        sample_rate_hz=1000,
        speed_rpm=1500,
        channels='ax,ay',
        block_s=0.1,
    )
    assert (s.blocks, s.samples, s.channels) == (25, 2500, ('ax', 'ay'))
    blocks, speeds = blocks_of(tmp_path / 'bag')
    assert [b.sequence for b in blocks] == list(range(25))
    assert np.array_equal(np.hstack([b.samples for b in blocks]), x)
    assert blocks[3].stamp_s == pytest.approx(0.3) and blocks[0].channels == ('ax', 'ay')
    assert len(speeds) == 25 and speeds[0].speed_rad_s == pytest.approx(1500 * np.pi / 30)


def test_csv_gz_with_speed_column_and_wav_and_mat(tmp_path):
    rows = ['a,b,speed_col'] + [
        f'{np.sin(i / 5):.6f},{i % 7},{1200 + i / 100:.3f}' for i in range(2000)
    ]
    with gzip.open(tmp_path / 'r.csv.gz', 'wt') as fh:
        fh.write('\n'.join(rows) + '\n')
    s = import_recording(
        tmp_path / 'r.csv.gz', tmp_path / 'b1', sample_rate_hz=2000, speed_column='speed_col'
    )
    assert s.channels == ('a', 'b') and 1200 < s.speed_rpm < 1220
    wavfile.write(tmp_path / 'r.wav', 8000, (np.sin(np.arange(8000) / 3) * 20000).astype(np.int16))
    s = import_recording(tmp_path / 'r.wav', tmp_path / 'b2')
    assert s.sample_rate_hz == 8000 and s.speed_rpm != s.speed_rpm  # speed unknown: NaN
    blocks, speeds = blocks_of(tmp_path / 'b2')
    assert speeds == [] and np.isnan(blocks[0].input_speed_rad_s)
    savemat(tmp_path / 'r.mat', {'vib': np.ones((3, 500)), 'fs': 500.0})
    s = import_recording(tmp_path / 'r.mat', tmp_path / 'b3', speed_rpm=600)
    assert s.sample_rate_hz == 500 and len(s.channels) == 3


@pytest.mark.parametrize(
    'kwargs, message',
    [
        ({}, 'no sample rate'),
        ({'sample_rate_hz': 100, 'speed_column': 'zz'}, "no column 'zz'"),
        (
            {'sample_rate_hz': 100, 'speed_rpm': 10, 'reference_cycles_per_sample': 0.1},
            'only one of',
        ),
        ({'sample_rate_hz': 100, 'fmt': 'xls'}, 'unknown format'),
    ],
)
def test_import_errors_name_the_problem(tmp_path, kwargs, message):
    np.save(tmp_path / 'r.npy', np.zeros(100))
    with pytest.raises(RecordingImportError, match=message):
        import_recording(tmp_path / 'r.npy', tmp_path / 'bag', **kwargs)


def test_cli_import_errors(tmp_path):
    proc = subprocess.run(
        [
            sys.executable,
            '-m',
            'planetary_monitor',
            'import',
            str(tmp_path / 'none.csv'),
            '--sample-rate',
            '10',
            '--out',
            str(tmp_path / 'b'),
        ],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert (
        proc.returncode == 2 and 'no such file' in proc.stderr and 'Traceback' not in proc.stderr
    )


@pytest.fixture(scope='module')
def gfd_bags(tmp_path_factory):
    """The real recordings imported with a nominal rate; the speed from the base line."""
    out = tmp_path_factory.mktemp('gfd')
    bags = {}
    for name, fn in (('healthy', 'h30hz0.csv.gz'), ('broken', 'b30hz0.csv.gz')):
        bags[name] = out / name
        import_recording(
            GFD / fn, bags[name], sample_rate_hz=10000.0, reference_cycles_per_sample=F0
        )
    x = np.loadtxt(gzip.open(GFD / 'h30hz0.csv.gz'), delimiter=',', skiprows=1)
    np.save(out / 'first_half.npy', x[: x.shape[0] // 2].T)
    bags['healthy_first_half'] = out / 'healthy_first_half'
    import_recording(
        out / 'first_half.npy',
        bags['healthy_first_half'],
        sample_rate_hz=10000.0,
        reference_cycles_per_sample=F0,
        channels='a1,a2,a3,a4',
    )
    return bags


GFD_CONFIG = PipelineConfig(
    window_revs=16.0
)  # the defaults otherwise: no threshold tuned to the data


def test_gfd_healthy_and_broken_are_told_apart(gfd_bags, tmp_path):
    gs = load_gearset('spectraquest_gfd')
    healthy = analyze_bag(gfd_bags['healthy'], gs, GFD_CONFIG)
    assert healthy.worst_level() == Level.OK
    path = tmp_path / 'base.json'
    healthy.baseline.save(path)
    broken = analyze_bag(gfd_bags['broken'], gs, GFD_CONFIG, Baseline.load(path))
    assert broken.worst_level() == Level.ERROR
    pairs = list(
        zip(
            broken.levels('planetary_monitor: sideband fault'),
            broken.levels('planetary_monitor: mesh family'),
        )
    )
    flagged = sum(a != Level.OK or b != Level.OK for a, b in pairs)
    assert flagged >= 0.9 * len(pairs)
    assert set(broken.levels('planetary_monitor: speed consistency')) == {Level.OK}
    assert set(broken.levels('planetary_monitor: data quality')) == {Level.OK}


def test_gfd_healthy_checked_against_its_own_first_half_stays_ok(gfd_bags, tmp_path):
    gs = load_gearset('spectraquest_gfd')
    first = analyze_bag(gfd_bags['healthy_first_half'], gs, GFD_CONFIG)
    path = tmp_path / 'half.json'
    first.baseline.save(path)
    whole = analyze_bag(gfd_bags['healthy'], gs, GFD_CONFIG, Baseline.load(path))
    assert len(whole.windows) > 40
    assert whole.worst_level() == Level.OK, json.dumps(whole.to_json()['checks'], indent=1)
