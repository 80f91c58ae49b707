"""analyze-bag: the live pipeline over a bag, outputs and exit status."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from gear_signals import BlockStream, gear_signal

from planetary_monitor.blocks import SampleBlock
from planetary_monitor.gearbox.gearset import load_gearset
from planetary_monitor.io.bag_io import BagWriter
from planetary_monitor.io.wire_format import (
    INPUT_SPEED_TOPIC,
    PREDICTED_MESH_TOPIC,
    VIBRATION_TOPIC,
)
from planetary_monitor.monitoring.offline import analyze_bag, write_outputs
from planetary_monitor.monitoring.pipeline import PipelineConfig
from planetary_monitor.status import Level
from planetary_monitor.units import rpm_to_rad_s

RPM = 1500.0


def make_bag(
    path, seconds=14, fault_after=None, member='sun', nan_at=None, scale_after=None, predicted=None
):
    """A bag of a 1500 rpm gear signal; ``scale_after``: the vibration times 1e200 from that
    time on; ``predicted``: the samples of one predicted-mesh block (8192 Hz) at 0.5 s."""
    gs = load_gearset('dong2021')
    stream = BlockStream(block_s=0.25)
    rng = np.random.default_rng(11)
    with BagWriter(path) as w:
        if predicted is not None:
            block = SampleBlock(
                0.5, 8192.0, 0, float(rpm_to_rad_s(RPM)), ('sun_planet_1',), predicted
            )
            w.write_block(PREDICTED_MESH_TOPIC, block, receive_time_ns=int(1.5e9))
        for _ in range(int(seconds / 0.25)):
            fault = member if fault_after is not None and stream.t0 >= fault_after else None

            def fn(t, fault=fault):
                x = gear_signal(gs, t, RPM, fault=fault, fault_depth=0.4, rng=rng)
                if nan_at is not None and t[0] <= nan_at < t[-1]:
                    x[:50] = np.nan
                if scale_after is not None and t[0] >= scale_after:
                    x = 1e200 * x
                return x

            block = stream.next(fn, RPM)
            w.write_speed(INPUT_SPEED_TOPIC, block.stamp_s + 1.0, float(rpm_to_rad_s(RPM)))
            w.write_block(
                VIBRATION_TOPIC, block, receive_time_ns=int((block.end_stamp_s + 1.0) * 1e9)
            )
    return path


CONFIG = PipelineConfig(baseline_windows=4)


def test_healthy_bag_is_ok(tmp_path):
    bag = make_bag(tmp_path / 'healthy')
    res = analyze_bag(bag, load_gearset('dong2021'), CONFIG)
    assert len(res.windows) >= 8
    doc = res.to_json()
    by = {c['name']: c for c in doc['checks']}
    for name in (
        'speed consistency',
        'mesh family',
        'sideband fault',
        'vibration level',
        'data quality',
        'input vibration',
        'input speed',
    ):
        assert by[f'planetary_monitor: {name}']['worst_level'] == 'OK', name
    assert by['planetary_monitor: input prediction']['evaluated'] is False
    assert res.worst_level() == Level.OK
    paths = write_outputs(res, tmp_path / 'out')
    for key in (
        'timeline_json',
        'timeline_csv',
        'levels_png',
        'spectrum_png',
        'spectrogram_png',
        'report',
    ):
        assert paths[key].is_file() and paths[key].stat().st_size > 0, key
    timeline = json.loads(paths['timeline_json'].read_text())
    assert timeline['summary']['windows'] == len(res.windows)
    assert 'Worst level: **OK**' in paths['report'].read_text()


def test_cli_on_a_fault_bag_gives_json_and_exit_status(tmp_path):
    bag = make_bag(tmp_path / 'fault', seconds=20, fault_after=10.0, member='ring')
    proc = subprocess.run(
        [
            sys.executable,
            '-m',
            'planetary_monitor',
            'analyze-bag',
            str(bag),
            'dong2021',
            '--json',
            '--param',
            'baseline_windows=4',
            '--out',
            str(tmp_path / 'o'),
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    doc = json.loads(proc.stdout)
    by = {c['name']: c for c in doc['checks']}
    side = by['planetary_monitor: sideband fault']
    assert side['worst_level'] in ('WARN', 'ERROR')
    assert side['levels'][0] == 'OK' and len(side['levels']) == doc['windows']
    assert proc.returncode == (12 if doc['worst_level'] == 'ERROR' else 10)
    msgs = json.loads((tmp_path / 'o' / 'diagnostics.json').read_text())['windows']
    gear = [s for w in msgs for s in w['statuses'] if s['name'].endswith('gear condition')]
    assert any(s['level'] in ('WARN', 'ERROR') for s in gear)  # (localisation: test_virtual_rig)


def test_data_quality_fault_is_reported_and_the_rest_analysed(tmp_path):
    bag = make_bag(tmp_path / 'nan', nan_at=6.1)
    res = analyze_bag(bag, load_gearset('dong2021'), CONFIG)
    dq = res.levels('planetary_monitor: data quality')
    assert Level.ERROR in dq and dq[-1] == Level.OK
    assert set(res.levels('planetary_monitor: speed consistency')) == {Level.OK}


@pytest.mark.filterwarnings('error::RuntimeWarning', 'error::UserWarning')
def test_a_bag_of_absurd_samples_is_reported_without_a_numpy_warning(tmp_path):
    """Vibration times 1e200 from 6 s and a predicted-mesh block of NaN: analyze-bag and its
    report and figures run with no numpy (or matplotlib) warning and name both (before, the
    prediction raised ValueError out of analyze_bag: the command stopped with a traceback;
    a trend panel of nothing but NaN warned of a legend without labels)."""
    bag = make_bag(tmp_path / 'absurd', 12, scale_after=6.0, predicted=np.full((1, 4096), np.nan))
    res = analyze_bag(bag, load_gearset('dong2021'), CONFIG)
    dq = [s for w in res.windows for s in w.statuses if s.name.endswith('data quality')]
    assert dq[0].level == Level.ERROR
    assert 'predicted-mesh block: 4096 non-finite samples' in dq[0].message
    assert dq[-1].level == Level.ERROR and 'out of range' in dq[-1].message
    assert res.windows[-1].spectrum is None  # nothing but out-of-range samples
    paths = write_outputs(res, tmp_path / 'out')
    report = paths['report'].read_text()
    assert 'Worst level: **ERROR**' in report
    assert 'samples beyond 1e+30 in magnitude (out of range)' in report
    for key in ('levels_png', 'spectrum_png', 'spectrogram_png'):
        assert paths[key].stat().st_size > 0, key


def test_baseline_files_round_trip(tmp_path):
    healthy = make_bag(tmp_path / 'h')
    faulty = make_bag(tmp_path / 'f', seconds=10, fault_after=0.0, member='planet')
    base = tmp_path / 'base.json'
    cmd = [sys.executable, '-m', 'planetary_monitor', 'analyze-bag']
    p1 = subprocess.run(
        cmd + [str(healthy), '--param', 'baseline_windows=4', '--save-baseline', str(base)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert p1.returncode == 0, p1.stderr
    p2 = subprocess.run(
        cmd + [str(faulty), '--baseline', str(base), '--json'],
        capture_output=True,
        text=True,
        timeout=120,
    )
    doc = json.loads(p2.stdout)
    side = {c['name']: c for c in doc['checks']}['planetary_monitor: sideband fault']
    # Faulty from the first window: the alarm is raised once it holds in alarm_k windows.
    k = PipelineConfig().alarm_k
    assert len(side['levels']) > k
    assert all(lv in ('WARN', 'ERROR') for lv in side['levels'][k - 1 :])


def _truncated(path):
    make_bag(path, seconds=4)
    mcap = next(path.glob('*.mcap'))
    data = mcap.read_bytes()
    mcap.write_bytes(data[: len(data) // 2])
    return path


def _foreign(path):
    from planetary_monitor.io.bag_io import BagWriter

    with BagWriter(path) as w:
        w.add_topic('/chatter', 'std_msgs/msg/String')
    return path


@pytest.mark.parametrize(
    'make, message',
    [
        (_truncated, ''),
        (_foreign, 'gearbox/vibration'),
        (lambda p: p, 'no such'),
        (lambda p: (p.mkdir(), p)[1], ''),
        (lambda p: (p.write_text('garbage'), p)[1], ''),
    ],
)
def test_bad_bags_give_one_line_and_exit_2(tmp_path, make, message):
    path = make(tmp_path / 'bad')
    proc = subprocess.run(
        [sys.executable, '-m', 'planetary_monitor', 'analyze-bag', str(path)],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert proc.returncode == 2
    assert (
        proc.stderr.count('\n') == 1
        and 'analyze-bag: error:' in proc.stderr
        and str(path) in proc.stderr
    )
    assert message in proc.stderr
    assert 'Traceback' not in proc.stderr


def test_bad_param_is_one_line():
    bag = Path(__file__).resolve().parents[2] / 'bags' / 'healthy_1500rpm'
    cmd = [sys.executable, '-m', 'planetary_monitor', 'analyze-bag', str(bag)]
    proc = subprocess.run(
        cmd + ['--param', 'window_s=-1'], capture_output=True, text=True, timeout=60
    )
    assert proc.returncode == 2 and 'window_s must be > 0' in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1, proc.stderr
