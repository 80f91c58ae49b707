"""In-process rclpy tests of the nodes: inputs published, outputs and levels checked.

Each test gets its own rclpy context on a domain id unique to this test run, one
SingleThreadedExecutor, and a probe node for publishers/subscribers; everything is destroyed
after the test.
"""

from __future__ import annotations

import os
import sys
import threading
import time
import types

import numpy as np
import pytest

os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
os.environ.pop('ROS_LOCALHOST_ONLY', None)

import rclpy  # noqa: E402
from rclpy.context import Context  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402

from planetary_monitor.blocks import SampleBlock
from planetary_monitor.gearbox.gearset import load_gearset  # noqa: E402
from planetary_monitor.gearbox.kinematics import kinematics  # noqa: E402
from planetary_monitor.io.wire_format import (
    INDICATORS_TOPIC,
    INPUT_SPEED_TOPIC,
    PREDICTED_MESH_TOPIC,
    VIBRATION_TOPIC,
    from_diagnostic_array,
    from_multiarray,
    rclpy_types,
    speed_from_joint_state,
    to_joint_state,
    to_multiarray,
)
from planetary_monitor.monitoring.config import CHECK_NAMES, PipelineConfig
from planetary_monitor.nodes.qos import BLOCK_QOS, DIAGNOSTICS_QOS, SPEED_QOS  # noqa: E402
from planetary_monitor.sources import FakeDaq, PeriodicResponse  # noqa: E402
from planetary_monitor.status import Level  # noqa: E402
from planetary_monitor.units import rad_s_to_rpm, rpm_to_rad_s

DOMAIN_ID = 1 + os.getpid() % 100
T = rclpy_types()
FS = 5120.0
N = 512  # 0.1 s blocks
RPM = 1500.0
F_M = kinematics(load_gearset('dong2021'), RPM).mesh_hz  # 360 Hz


class Ros:
    """One rclpy context with an executor, a probe node and cleanup."""

    def __init__(self):
        self.context = Context()
        rclpy.init(context=self.context, domain_id=DOMAIN_ID)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.nodes = []
        self.probe = self.add(rclpy.create_node('probe', context=self.context))

    def add(self, node):
        self.nodes.append(node)
        self.executor.add_node(node)
        return node

    def spin(self, seconds):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.executor.spin_once(timeout_sec=0.02)

    def spin_until(self, condition, timeout=10.0, what='condition'):
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if condition():
                return
            self.executor.spin_once(timeout_sec=0.02)
        if not condition():
            pytest.fail(f'timed out after {timeout} s waiting for {what}')

    def now(self):
        return self.probe.get_clock().now().nanoseconds * 1e-9

    def collect(self, msg_type, topic, qos, decode=lambda m: m):
        out = []
        self.probe.create_subscription(msg_type, topic, lambda m: out.append(decode(m)), qos)
        return out

    def close(self):
        self.executor.shutdown()
        for node in reversed(self.nodes):
            node.destroy_node()
        rclpy.try_shutdown(context=self.context)


@pytest.fixture
def ros():
    r = Ros()
    try:
        yield r
    finally:
        r.close()


def params(**values):
    return [Parameter(k, value=v) for k, v in values.items()]


# --------------------------------------------------------------------------- comparison node
def _comparison(ros, **extra):
    from planetary_monitor.nodes.spectral_comparison_node import SpectralComparisonNode

    values = dict(window_s=1.0, overlap=0.5, publish_rate_hz=10.0, hardware_id='test_box')
    values.update(extra)
    return ros.add(
        SpectralComparisonNode(context=ros.context, parameter_overrides=params(**values))
    )


def _tone_blocks(start_s, count, mesh_hz, seq0=0, speed_rpm=RPM, rng=None):
    rng = rng or np.random.default_rng(1)
    out = []
    for k in range(count):
        t = start_s + ((seq0 + k) * N + np.arange(N)) / FS
        x = (
            np.sin(2 * np.pi * mesh_hz * t)
            + 0.5 * np.sin(2 * np.pi * 2 * mesh_hz * t)
            + 0.25 * np.sin(2 * np.pi * 3 * mesh_hz * t)
        )
        samples = np.vstack([x, 0.8 * x, 0.6 * x]) + 0.05 * rng.normal(size=(3, N))
        out.append(
            SampleBlock(
                start_s + (seq0 + k) * N / FS,
                FS,
                seq0 + k,
                rpm_to_rad_s(speed_rpm),
                ('accel_x', 'accel_y', 'accel_z'),
                samples,
            )
        )
    return out


class Feeder:
    """Publishes vibration blocks and speeds stamped a little behind the clock."""

    def __init__(self, ros, speed_rpm=RPM, mesh_hz=F_M):
        self.ros = ros
        self.speed_rpm, self.mesh_hz = speed_rpm, mesh_hz
        self.vib = ros.probe.create_publisher(T.Float64MultiArray, VIBRATION_TOPIC, BLOCK_QOS)
        self.speed = ros.probe.create_publisher(T.JointState, INPUT_SPEED_TOPIC, SPEED_QOS)
        self.t0 = ros.now() - 2.0
        self.seq = 0
        self.rng = np.random.default_rng(7)

    def feed(self, seconds, every=None):
        """Publish ``seconds`` of data (spinning between blocks); ``every(k)`` may replace one."""
        for _ in range(int(round(seconds * FS / N))):
            block = _tone_blocks(self.t0, 1, self.mesh_hz, self.seq, self.speed_rpm, self.rng)[0]
            msg = to_multiarray(block, T)
            if every is not None:
                msg = every(self.seq, msg)
            self.vib.publish(msg)
            self.speed.publish(
                to_joint_state(block.stamp_s, rpm_to_rad_s(self.speed_rpm), 'input_shaft', T)
            )
            self.seq += 1
            self.ros.spin(0.01)


def _latest(diags):
    """The newest status of every name (the simulator publishes its own on /diagnostics)."""
    return {s.name.split(': ', 1)[1]: s for _, statuses in diags for s in statuses}


def _wait_level(ros, diags, check, level, timeout=10.0):
    ros.spin_until(
        lambda: _latest(diags).get(check) is not None and _latest(diags)[check].level == level,
        timeout,
        f'{check} = {level.name}; last: {_latest(diags).get(check)}',
    )
    return _latest(diags)


def test_comparison_speed_consistency_ok_with_a_consistent_mesh_tone(ros):
    node = _comparison(ros)
    diags = ros.collect(T.DiagnosticArray, '/diagnostics', DIAGNOSTICS_QOS, from_diagnostic_array)
    feeder = Feeder(ros)
    feeder.feed(2.0)
    latest = _wait_level(ros, diags, 'speed consistency', Level.OK)
    feeder.feed(0.3)
    latest = _latest(diags)
    assert [s.name for s in diags[-1][1]] == [
        f'planetary_monitor: {c}'
        for c in (
            'speed consistency',
            'mesh family',
            'sideband fault',
            'gear condition',
            'vibration level',
            'vibration severity',
            'data quality',
            'input vibration',
            'input speed',
            'input prediction',
        )
    ]
    assert all(s.hardware_id == 'test_box' for s in diags[-1][1])
    assert latest['data quality'].level == Level.OK, latest['data quality']
    assert latest['input vibration'].level == Level.OK
    assert latest['input speed'].level == Level.OK
    assert latest['input prediction'].level == Level.STALE  # no simulator here
    assert latest['mesh family'].level == Level.OK, latest['mesh family']
    measured = float(latest['speed consistency'].values_dict()['measured_mesh'])
    assert measured == pytest.approx(F_M, rel=0.01)
    assert node.rejected == 0


@pytest.mark.parametrize('factor, level', [(1.04, Level.WARN), (1.08, Level.ERROR)])
def test_comparison_wrong_speed_warns_or_errs(ros, factor, level):
    _comparison(ros)
    diags = ros.collect(T.DiagnosticArray, '/diagnostics', DIAGNOSTICS_QOS, from_diagnostic_array)
    # 3.5 s: windows of 1 s at 0.5 s steps, enough for the k-of-n alarm rule (3 of 5)
    Feeder(ros, speed_rpm=RPM, mesh_hz=F_M * factor).feed(3.5)
    latest = _wait_level(ros, diags, 'speed consistency', level)
    dev = float(latest['speed consistency'].values_dict()['deviation_relative'])
    assert dev == pytest.approx(factor - 1.0, abs=0.005)


def test_comparison_malformed_messages_are_data_quality_errors_and_the_node_lives(ros):
    node = _comparison(ros)
    diags = ros.collect(T.DiagnosticArray, '/diagnostics', DIAGNOSTICS_QOS, from_diagnostic_array)
    feeder = Feeder(ros)

    def break_one(seq, msg):
        if seq == 12:
            msg.layout.data_offset = 0
        return msg

    bad_speed = T.JointState(name=['other_joint'], velocity=[1.0])
    feeder.speed.publish(bad_speed)
    feeder.feed(2.5, every=break_one)
    latest = _wait_level(ros, diags, 'data quality', Level.ERROR)
    message = latest['data quality'].message
    assert 'malformed' in message or 'rejected' in message, message
    assert node.rejected == 2
    # alive: diagnostics keep coming and good data clear the error
    n = len(diags)
    feeder.feed(2.5)
    assert len(diags) > n
    _wait_level(ros, diags, 'data quality', Level.OK)


def test_comparison_without_inputs_is_stale(ros):
    _comparison(ros)
    diags = ros.collect(T.DiagnosticArray, '/diagnostics', DIAGNOSTICS_QOS, from_diagnostic_array)
    ros.spin_until(lambda: len(diags) >= 2, 5.0, 'diagnostics')
    stamp, statuses = diags[-1]
    assert stamp == pytest.approx(ros.now(), abs=2.0)
    assert len(statuses) == len(CHECK_NAMES)
    assert all(s.level == Level.STALE for s in statuses), statuses


def test_comparison_thresholds_change_at_run_time(ros):
    node = _comparison(ros)
    ok = node.set_parameters(params(speed_tolerance=0.05, min_snr_db=3.0))
    assert all(r.successful for r in ok)
    assert node.pipeline.config.speed_tolerance == 0.05
    assert node.pipeline.config.min_snr_db == 3.0
    bad = node.set_parameters(params(sideband_error_db=1.0))[0]
    assert not bad.successful
    assert 'sideband_error_db must be >= sideband_warn_db' in bad.reason
    default = PipelineConfig().sideband_error_db  # the rejected change left the default
    assert node.pipeline.config.sideband_error_db == default
    assert node.get_parameter('sideband_error_db').value == default
    ro = node.set_parameters(params(window_s=2.0))[0]
    assert not ro.successful and 'read-only' in ro.reason
    out = node.set_parameters(params(speed_tolerance=2.0))[0]
    assert not out.successful and 'speed_tolerance' in out.reason


def test_comparison_saves_and_loads_a_baseline(ros, tmp_path):
    path = tmp_path / 'baseline.json'
    node = _comparison(ros, baseline_windows=2, baseline_save_file=str(path))
    diags = ros.collect(T.DiagnosticArray, '/diagnostics', DIAGNOSTICS_QOS, from_diagnostic_array)
    Feeder(ros).feed(2.5)

    def learned():
        status = _latest(diags).get('vibration level')
        return status is not None and 'against baseline' in status.message

    ros.spin_until(learned, 5.0, 'a learned baseline')
    node.destroy_node()
    ros.nodes.remove(node)
    assert path.is_file()
    loaded = _comparison(ros, baseline_file=str(path))
    assert loaded.pipeline.baseline.frozen
    assert loaded.pipeline.baseline.lookup(RPM) is not None


def _tone_reference():
    """What the indicators of ``_tone_blocks`` must be, from their definitions.

    The analysed channel is ``x = sin(w t) + 0.5 sin(2 w t) + 0.25 sin(3 w t) + n``, w the
    mesh frequency, n white Gaussian with sigma 0.05; its mesh cycle on a dense grid gives the
    deterministic part's moments, peak and peak-to-peak.
    """
    sigma = 0.05
    phase = np.linspace(0.0, 2 * np.pi, 200_001)
    s = np.sin(phase) + 0.5 * np.sin(2 * phase) + 0.25 * np.sin(3 * phase)
    s2, s4 = np.mean(s**2), np.mean(s**4)
    m2 = s2 + sigma**2  # independent noise adds its moments
    m4 = s4 + 6 * s2 * sigma**2 + 3 * sigma**4
    # ISO 20816 velocity, 10-1000 Hz: the lines at f_m and 2 f_m (3 f_m = 1080 Hz is out of
    # band) as A / (2 pi f sqrt 2), plus the white noise's PSD sigma^2 / (fs / 2) over 1/(2 pi f)^2
    lines = sum((a / (2 * np.pi * h * F_M)) ** 2 / 2 for h, a in ((1, 1.0), (2, 0.5)))
    noise = sigma**2 / (FS / 2) / (2 * np.pi) ** 2 * (1 / 10.0 - 1 / 1000.0)
    return {
        'sigma': sigma,
        'rms': float(np.sqrt(m2)),
        'kurtosis': float(m4 / m2**2),
        'crest_factor': float(np.max(np.abs(s)) / np.sqrt(s2)),
        'velocity_rms_mm_s': float(1000 * np.sqrt(lines + noise)),
        # FM0 = PP / sum of the mesh-harmonic amplitudes (1 + 0.5 + 0.25) of the average; on
        # the average's grid of 16 points per mesh cycle the peaks may fall between points
        'fm0_high': float(np.ptp(s) / 1.75),
        'fm0_low': min(
            float(np.ptp(np.sin(g) + 0.5 * np.sin(2 * g) + 0.25 * np.sin(3 * g)) / 1.75)
            for g in (2 * np.pi * (np.arange(16) + o) / 16 for o in np.linspace(0, 1, 101))
        ),
    }


def test_comparison_publishes_one_indicator_record_per_window(ros):
    """``gearbox/indicators`` (docs/wire_format.md): one DiagnosticArray per analysis window,
    the documented keys in their order, values that follow from the indicators' definitions
    on a known signal: three mesh harmonics in white noise at a constant speed."""
    window_s, overlap, learn = 1.0, 0.5, 4
    node = _comparison(ros, baseline_windows=learn)
    decode = from_diagnostic_array
    trend = ros.collect(T.DiagnosticArray, INDICATORS_TOPIC, DIAGNOSTICS_QOS, decode)
    feeder = Feeder(ros)
    seconds = 5.0
    feeder.feed(seconds)
    assert node.feed.wait_idle(10.0)
    # windows of n samples every hop, each analysed once input_delay_s more data has come
    n, hop = int(window_s * FS), int(window_s * (1 - overlap) * FS)
    lag = int(node.pipeline.config.input_delay_s * FS)
    expected = (int(seconds * FS) - n - lag) // hop + 1
    ros.spin_until(lambda: len(trend) >= expected, 10.0, f'{expected} indicator records')
    ros.spin(0.5)
    assert len(trend) == expected  # once per window: none missing, none twice
    shafts = ('sun', 'planet1', 'planet2', 'planet3', 'ring')  # dong2021: three planets
    window_keys = ['window_start_s', 'window_end_s', 'speed_rpm', 'rms', 'kurtosis']
    window_keys += ['crest_factor', 'velocity_rms_mm_s']
    window_keys += ['envelope_sun', 'envelope_planet', 'envelope_ring']
    ref = _tone_reference()
    starts, fm4s, na4s = [], [], []
    for i, (stamp, statuses) in enumerate(trend):
        assert len(statuses) == 1
        status = statuses[0]
        assert status.name == 'planetary_monitor: indicators'
        assert status.level == Level.OK and status.hardware_id == 'test_box'
        v = {k: float(x) for k, x in status.values}
        compared = i >= learn  # NA4/NB4 need the learned baseline's variances
        per_shaft = ('fm0', 'fm4', 'na4', 'nb4') if compared else ('fm0', 'fm4')
        assert list(v) == window_keys + [f'{s}_{k}' for s in shafts for k in per_shaft]
        assert stamp == pytest.approx(v['window_end_s'], abs=1e-6)
        assert v['window_end_s'] - v['window_start_s'] == pytest.approx(window_s, abs=1e-6)
        assert f'{v["window_start_s"]:.3f}' in status.message and '1500 rpm' in status.message
        starts.append(v['window_start_s'])
        assert v['speed_rpm'] == pytest.approx(RPM)
        assert v['rms'] == pytest.approx(ref['rms'], rel=0.01)
        assert v['kurtosis'] == pytest.approx(ref['kurtosis'], abs=0.03)
        # the peak: the waveform's, raised by at most a 5-sigma noise sample
        assert ref['crest_factor'] <= v['crest_factor']
        assert v['crest_factor'] <= ref['crest_factor'] + 5 * ref['sigma'] / ref['rms']
        assert v['velocity_rms_mm_s'] == pytest.approx(ref['velocity_rms_mm_s'], rel=0.03)
        for member in ('sun', 'planet', 'ring'):  # no modulation at any fault frequency
            assert 0.0 <= v[f'envelope_{member}'] < 0.05
        for s in shafts:
            # the averaged noise only adds to the peak-to-peak
            assert 0.99 * ref['fm0_low'] < v[f'{s}_fm0'] < 1.12 * ref['fm0_high']
            # the difference signal is the averaged Gaussian noise: FM4 about 3
            assert 1.8 < v[f'{s}_fm4'] < 5.0
            fm4s.append(v[f'{s}_fm4'])
            if compared:
                # NA4: Gaussian residual over its own baseline variance, about 3
                assert 1.5 < v[f'{s}_na4'] < 8.0
                assert v[f'{s}_nb4'] > 0
                na4s.append(v[f'{s}_na4'])
    assert np.diff(starts) == pytest.approx(hop / FS, abs=1e-6)  # consecutive windows
    assert np.mean(fm4s) == pytest.approx(3.0, abs=0.3)
    assert 2.4 < np.median(na4s) < 4.5


# --------------------------------------------------------------------------- sensor node
def _sensor(ros, sample_source=None, **values):
    from planetary_monitor.nodes.sensor_node import SensorNode

    return ros.add(
        SensorNode(
            sample_source=sample_source, context=ros.context, parameter_overrides=params(**values)
        )
    )


def _check_contiguous(blocks, n, fs):
    """Consecutive sequences; each block starts where the previous ended; no drift.
    (Stamps near the epoch are float64 seconds: resolution 2.4e-7 s.)"""
    for k, (a, b) in enumerate(zip(blocks, blocks[1:])):
        assert b.sequence == a.sequence + 1
        assert abs(b.stamp_s - a.end_stamp_s) < 1e-6, (k, a.stamp_s, b.stamp_s)
    first = blocks[0]
    total = 0
    for b in blocks:
        assert abs(b.stamp_s - (first.stamp_s + total / fs)) < 1e-6
        total += b.n_samples
    assert all(b.sample_rate_hz == fs for b in blocks)
    assert all(b.n_samples == n for b in blocks[:-1])


def test_sensor_fake_daq_publishes_gap_free_stamped_blocks_and_speed(ros):
    blocks = ros.collect(T.Float64MultiArray, VIBRATION_TOPIC, BLOCK_QOS, from_multiarray)
    speeds = ros.collect(T.JointState, INPUT_SPEED_TOPIC, SPEED_QOS, speed_from_joint_state)
    before = ros.now()
    _sensor(
        ros,
        source='daq',
        daq_speed_rpm=RPM,
        sample_rate_hz=FS,
        block_rate_hz=10.0,
        channels=['x', 'y'],
    )
    ros.spin_until(lambda: len(blocks) >= 8, 10.0, '8 vibration blocks')
    after = ros.now()
    assert blocks[0].sequence == 0
    _check_contiguous(blocks, N, FS)
    assert blocks[0].channels == ('x', 'y')
    assert before - 0.5 <= blocks[0].stamp_s <= after
    assert blocks[-1].end_stamp_s <= after + 0.2  # not ahead of the clock
    assert all(b.input_speed_rad_s == pytest.approx(rpm_to_rad_s(RPM)) for b in blocks)
    # one speed message per block: the block's mean speed, stamped at the block's mid-time
    by_stamp = {round(s.stamp_s, 6): s.speed_rad_s for s in speeds}
    for b in blocks[: len(speeds)]:
        assert by_stamp[round(b.stamp_s + 0.5 * b.duration_s, 6)] == pytest.approx(
            rpm_to_rad_s(RPM)
        )
    # the fake DAQ's mesh tones are there
    x = np.concatenate([b.samples[0] for b in blocks[:8]])
    spec = np.abs(np.fft.rfft(x * np.hanning(x.size)))
    f = np.fft.rfftfreq(x.size, 1 / FS)
    assert f[np.argmax(spec)] == pytest.approx(F_M, abs=2.0)


def test_sensor_file_source_replays_a_csv_once(ros, tmp_path):
    rng = np.random.default_rng(3)
    data = rng.normal(size=(1234, 3))
    path = tmp_path / 'rec.csv'
    np.savetxt(path, data, delimiter=',', header='ax,ay,az', comments='')
    blocks = ros.collect(T.Float64MultiArray, VIBRATION_TOPIC, BLOCK_QOS, from_multiarray)
    speeds = ros.collect(T.JointState, INPUT_SPEED_TOPIC, SPEED_QOS, speed_from_joint_state)
    node = _sensor(
        ros,
        source='file',
        file_path=str(path),
        file_sample_rate_hz=2000.0,
        file_speed_rpm=1200.0,
        file_loop=False,
        block_rate_hz=20.0,
    )
    ros.spin_until(lambda: node.streamer.exhausted and len(blocks) == 13, 5.0, 'the whole file')
    ros.spin(0.2)
    assert len(blocks) == 13
    _check_contiguous(blocks, 100, 2000.0)
    assert blocks[-1].n_samples == 34
    assert blocks[0].channels == ('ax', 'ay', 'az')
    np.testing.assert_allclose(np.hstack([b.samples for b in blocks]), data.T)
    assert len(speeds) == 13
    assert speeds[0].speed_rad_s == pytest.approx(rpm_to_rad_s(1200.0))


def test_sensor_virtual_rig_gets_its_parameters(ros, monkeypatch):
    """The contract with planetary_monitor.sources.virtual_rig.VirtualRig (a stand-in here)."""
    made = {}

    class VirtualRig:
        def __init__(self, **kwargs):
            made.update(kwargs)
            self.channels = tuple(kwargs['channels'])
            self.sample_rate_hz = kwargs['sample_rate_hz']
            self._daq = FakeDaq(
                self.channels, self.sample_rate_hz, realtime=False, speed_rpm=2000.0
            )
            self._daq.start()

        def read(self, n):
            from planetary_monitor.sources import SourceChunk

            return SourceChunk(self._daq.read(n), self._daq.speed_rad_s())

        def close(self):
            made['closed'] = True

    monkeypatch.setitem(
        sys.modules,
        'planetary_monitor.sources.virtual_rig',
        types.SimpleNamespace(VirtualRig=VirtualRig),
    )
    blocks = ros.collect(T.Float64MultiArray, VIBRATION_TOPIC, BLOCK_QOS, from_multiarray)
    node = _sensor(
        ros,
        source='virtual_rig',
        profile='steps:1500@0,2000@20',
        fault='sun:0.3@20',
        seed=5,
        noise_m_s2=0.2,
        sample_rate_hz=FS,
    )
    ros.spin_until(lambda: len(blocks) >= 3, 5.0, 'rig blocks')
    assert made['gearset'].name == 'dong2021'
    assert {
        k: made[k]
        for k in ('profile', 'sample_rate_hz', 'channels', 'noise_m_s2', 'fault', 'seed')
    } == {
        'profile': 'steps:1500@0,2000@20',
        'sample_rate_hz': FS,
        'channels': ('accel_x', 'accel_y', 'accel_z'),
        'noise_m_s2': 0.2,
        'fault': 'sun:0.3@20',
        'seed': 5,
    }
    _check_contiguous(blocks, N, FS)
    assert blocks[0].input_speed_rad_s == pytest.approx(rpm_to_rad_s(2000.0))
    node.destroy_node()
    ros.nodes.remove(node)
    assert made['closed']


def test_sensor_default_source_is_the_virtual_rig(ros):
    blocks = ros.collect(T.Float64MultiArray, VIBRATION_TOPIC, BLOCK_QOS, from_multiarray)
    speeds = ros.collect(T.JointState, INPUT_SPEED_TOPIC, SPEED_QOS, speed_from_joint_state)
    _sensor(ros, sample_rate_hz=FS, profile='constant:1200')
    ros.spin_until(lambda: len(blocks) >= 5 and len(speeds) >= 5, 10.0, 'virtual rig blocks')
    _check_contiguous(blocks, N, FS)
    assert blocks[0].channels == ('accel_x', 'accel_y', 'accel_z')
    assert all(s.speed_rad_s == pytest.approx(rpm_to_rad_s(1200.0)) for s in speeds)
    x = np.concatenate([b.samples[0] for b in blocks[1:5]])
    assert np.all(np.isfinite(x)) and np.std(x) > 0


# --------------------------------------------------------------------------- simulator node
def _fake_response(speed_rpm, n_planets=3):
    s = np.arange(32) / 32
    base = 2e-5 + 1e-6 * np.cos(2 * np.pi * s)
    samples = np.vstack([base * (1 + 0.01 * i) for i in range(2 * n_planets)])
    from planetary_monitor.sources.prediction import mesh_channels

    return PeriodicResponse(
        mesh_channels(n_planets), samples, 1.0, 0.24 * speed_rpm, rpm_to_rad_s(speed_rpm)
    )


def _simulator(ros, compute=None, **values):
    from planetary_monitor.nodes.simulator_node import SimulatorNode

    values.setdefault('sample_rate_hz', FS)
    kwargs = {'compute': compute, 'model': object()} if compute is not None else {}
    return ros.add(
        SimulatorNode(context=ros.context, parameter_overrides=params(**values), **kwargs)
    )


def test_simulator_follows_the_speed_off_the_executor_thread(ros):
    calls = []
    release = threading.Event()

    def compute(model, speed_rpm):
        calls.append((speed_rpm, threading.current_thread().name))
        if len(calls) == 2:
            release.wait(5.0)  # a slow computation
        return _fake_response(speed_rpm)

    node = _simulator(ros, compute, speed_tolerance_rpm=20.0)
    blocks = ros.collect(T.Float64MultiArray, PREDICTED_MESH_TOPIC, BLOCK_QOS, from_multiarray)
    speed = ros.probe.create_publisher(T.JointState, INPUT_SPEED_TOPIC, SPEED_QOS)

    def say(rpm):
        speed.publish(to_joint_state(ros.now(), rpm_to_rad_s(rpm), 'input_shaft', T))

    ros.spin(0.3)
    assert blocks == []  # nothing before a speed
    say(1500.0)
    ros.spin_until(lambda: len(blocks) >= 3, 5.0, 'predicted blocks')
    assert calls[0][0] == pytest.approx(1500.0)
    assert calls[0][1] != threading.current_thread().name
    b = blocks[-1]
    assert b.channels == (
        'sun_planet_1',
        'sun_planet_2',
        'sun_planet_3',
        'ring_planet_1',
        'ring_planet_2',
        'ring_planet_3',
    )
    assert b.input_speed_rad_s == pytest.approx(rpm_to_rad_s(1500.0))
    assert b.n_samples == N and b.sample_rate_hz == FS
    say(1510.0)  # within the tolerance: no recomputation
    ros.spin(0.3)
    assert len(calls) == 1
    say(1600.0)  # a slow computation starts ...
    ros.spin_until(lambda: len(calls) == 2, 5.0, 'the second computation')
    n = len(blocks)
    t = time.monotonic()
    ros.spin(0.6)  # ... and the node keeps publishing
    assert len(blocks) >= n + 3, 'the executor was blocked by the computation'
    assert blocks[-1].input_speed_rad_s == pytest.approx(rpm_to_rad_s(1500.0))
    release.set()
    ros.spin_until(
        lambda: blocks[-1].input_speed_rad_s == pytest.approx(rpm_to_rad_s(1600.0)),
        5.0,
        'the 1600 rpm response',
    )
    assert time.monotonic() - t < 5.0
    _check_contiguous(blocks, N, FS)
    say(1500.0)  # cached: no computation
    ros.spin_until(
        lambda: blocks[-1].input_speed_rad_s == pytest.approx(rpm_to_rad_s(1500.0)),
        5.0,
        'back to 1500 rpm',
    )
    assert len(calls) == 2
    _check_contiguous(blocks, N, FS)
    assert node.predictor.computations == 2


def test_simulator_publishes_the_model_response_at_the_current_speed(ros):
    blocks = ros.collect(T.Float64MultiArray, PREDICTED_MESH_TOPIC, BLOCK_QOS, from_multiarray)
    _simulator(ros, initial_speed_rpm=RPM, publish_rate_hz=5.0)
    ros.spin_until(lambda: len(blocks) >= 3, 20.0, 'predicted blocks from the model')
    b = blocks[-1]
    assert b.input_speed_rad_s == pytest.approx(rpm_to_rad_s(RPM))
    assert len(b.channels) == 6 and b.n_samples == 1024
    assert np.all(np.isfinite(b.samples))
    assert 1e-7 < float(np.mean(b.samples)) < 1e-3  # mesh deflections, m
    _check_contiguous(blocks, 1024, FS)
    x = np.concatenate([blk.samples[0] for blk in blocks[-3:]])
    x = x - x.mean()
    spec = np.abs(np.fft.rfft(x * np.hanning(x.size)))
    f = np.fft.rfftfreq(x.size, 1 / FS)
    assert f[np.argmax(spec)] == pytest.approx(F_M, abs=3.0)  # the mesh frequency


def test_simulator_rejects_a_bad_tolerance_at_run_time(ros):
    node = _simulator(ros, lambda m, rpm: _fake_response(rpm))
    bad = node.set_parameters(params(speed_tolerance_rpm=0.0))[0]
    assert not bad.successful and 'speed_tolerance_rpm must be > 0' in bad.reason
    assert node.set_parameters(params(speed_tolerance_rpm=5.0))[0].successful
    assert node.predictor.tolerance_rpm == 5.0


def _threads_named(name):
    return [t for t in threading.enumerate() if t.name == name]


def test_simulator_publishes_from_its_own_thread_and_stops_on_destroy(ros):
    """The simulator is on no executor here: its blocks come from its own thread, which
    destroy_node stops and joins."""
    from planetary_monitor.nodes.simulator_node import SimulatorNode

    blocks = ros.collect(T.Float64MultiArray, PREDICTED_MESH_TOPIC, BLOCK_QOS, from_multiarray)
    node = SimulatorNode(
        context=ros.context,
        compute=lambda m, rpm: _fake_response(rpm),
        model=object(),
        parameter_overrides=params(sample_rate_hz=FS, initial_speed_rpm=RPM, publish_rate_hz=20.0),
    )
    try:
        ros.spin_until(lambda: len(blocks) >= 6, 5.0, 'blocks of a simulator on no executor')
        _check_contiguous(blocks, N // 2, FS)
        assert blocks[-1].input_speed_rad_s == pytest.approx(rpm_to_rad_s(RPM))
        assert len(_threads_named('simulator_node.publisher')) == 1
    finally:
        node.destroy_node()
    destroyed = ros.now()
    assert _threads_named('simulator_node.publisher') == []
    ros.spin(0.6)  # what was in flight arrives; nothing new
    assert blocks[-1].end_stamp_s <= destroyed + 1e-3, 'a block published after destroy_node'


def test_simulator_speed_changes_never_interleave_with_a_block_read(ros):
    """Speed callbacks switch the response while the publishing thread reads blocks: a
    switch must wait for the read to finish, and every block must be the response of the
    speed in its header."""

    def compute(model, rpm):  # a constant response whose value tells the speed
        r = _fake_response(rpm)
        return PeriodicResponse(
            r.channels,
            np.full_like(r.samples, rpm * 1e-8),
            r.period_cycles,
            r.mesh_hz,
            r.speed_rad_s,
        )

    node = _simulator(ros, compute, speed_tolerance_rpm=20.0, publish_rate_hz=20.0)
    blocks = ros.collect(T.Float64MultiArray, PREDICTED_MESH_TOPIC, BLOCK_QOS, from_multiarray)
    speed = ros.probe.create_publisher(T.JointState, INPUT_SPEED_TOPIC, SPEED_QOS)
    source = node.predictor.source
    state = {'reading': False, 'overlaps': 0, 'switches': 0, 'reads': 0}
    read, set_response = source.read, source.set_response

    def slow_read(n):  # widen the window in which a switch would interleave
        state['reading'] = True
        try:
            time.sleep(0.01)
            state['reads'] += 1
            return read(n)
        finally:
            state['reading'] = False

    def counted_set_response(response):
        state['overlaps'] += state['reading']
        state['switches'] += 1
        set_response(response)

    source.read, source.set_response = slow_read, counted_set_response
    for rpm in (1500.0, 1600.0):  # compute both bins first
        speed.publish(to_joint_state(ros.now(), rpm_to_rad_s(rpm), 'input_shaft', T))
        want = 1 if rpm == 1500.0 else 2
        ros.spin_until(lambda want=want: node.predictor.computations == want, 5.0, f'{rpm} rpm')
    end = time.monotonic() + 2.0
    k = 0
    while time.monotonic() < end:  # switch between the cached bins at ~100 Hz
        k += 1
        rpm = 1500.0 if k % 2 else 1600.0
        speed.publish(to_joint_state(ros.now(), rpm_to_rad_s(rpm), 'input_shaft', T))
        ros.spin(0.01)
    ros.spin(0.3)
    assert state['switches'] >= 20 and state['reads'] >= 10, state  # chances to interleave
    assert state['overlaps'] == 0, state
    assert len(blocks) > 20
    _check_contiguous(blocks, N // 2, FS)
    for b in blocks:
        rpm = float(rad_s_to_rpm(b.input_speed_rad_s))
        np.testing.assert_allclose(b.samples, rpm * 1e-8, rtol=1e-9)


def _subscription_event_handlers(node):
    from rclpy.event_handler import QoSSubscriptionEventType

    return [
        w
        for w in node.waitables
        if isinstance(getattr(w, 'event_type', None), QoSSubscriptionEventType)
    ]


def test_subscriptions_without_qos_event_handlers_on_request(ros):
    """subscription_events=False (the monitor) leaves out rclpy's subscription event
    handlers, which make the MultiThreadedExecutor spin with Fast DDS."""
    from planetary_monitor.nodes.simulator_node import SimulatorNode
    from planetary_monitor.nodes.spectral_comparison_node import SpectralComparisonNode

    def make(cls, **kwargs):
        extra = (
            {
                'compute': lambda m, rpm: _fake_response(rpm),
                'model': object(),
                'parameter_overrides': params(sample_rate_hz=FS),
            }
            if cls is SimulatorNode
            else {}
        )
        return ros.add(
            cls(
                context=ros.context,
                node_name=f'{cls.__name__}_{len(ros.nodes)}',
                **extra,
                **kwargs,
            )
        )

    for cls, subscriptions in ((SimulatorNode, 1), (SpectralComparisonNode, 3)):
        default = make(cls)
        assert len(list(default.subscriptions)) == subscriptions
        assert len(_subscription_event_handlers(default)) >= subscriptions
        bare = make(cls, subscription_events=False)
        assert len(list(bare.subscriptions)) == subscriptions
        assert _subscription_event_handlers(bare) == []


def test_publisher_watch_reports_incompatible_publishers_once(ros):
    """Without the event handlers, PublisherWatch reports from the ROS graph what they
    would have: a best-effort publisher on a reliable block topic (no message would ever
    arrive) and a publisher of the wrong type, once each; a matching publisher is quiet."""
    from rclpy.qos import QoSProfile, ReliabilityPolicy

    from planetary_monitor.nodes.spectral_comparison_node import SpectralComparisonNode

    node = ros.add(SpectralComparisonNode(context=ros.context, subscription_events=False))
    watch = node.publisher_watch
    ros.probe.create_publisher(
        T.Float64MultiArray,
        VIBRATION_TOPIC,
        QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT),
    )
    ros.probe.create_publisher(T.JointState, INPUT_SPEED_TOPIC, SPEED_QOS)  # fine
    # a wrong type on a topic needs another participant (DDS refuses it in the same one)
    other = Context()
    rclpy.init(context=other, domain_id=DOMAIN_ID)
    try:
        foreign = rclpy.create_node('foreign', context=other)
        foreign.create_publisher(T.JointState, PREDICTED_MESH_TOPIC, BLOCK_QOS)

        def seen():
            watch.check()
            return len(watch.warnings) >= 2

        ros.spin_until(seen, 10.0, 'two publisher warnings')
        ros.spin(0.3)
        watch.check()
    finally:
        rclpy.shutdown(context=other)
    assert len(watch.warnings) == 2, watch.warnings
    text = ' | '.join(watch.warnings)
    assert (
        f'/{VIBRATION_TOPIC} offers an incompatible QoS (Best effort publisher and reliable '
        'subscription' in text
    )
    assert (
        f'/{PREDICTED_MESH_TOPIC} publishes sensor_msgs/msg/JointState, expected '
        'std_msgs/msg/Float64MultiArray' in text
    )
    assert 'input_speed' not in text
    # With rclpy's event handlers (they report the QoS mismatch) the watch checks types only.
    with_events = ros.add(SpectralComparisonNode(context=ros.context, node_name='with_events'))
    ros.spin(0.3)
    with_events.publisher_watch.check()
    assert not [w for w in with_events.publisher_watch.warnings if 'incompatible QoS' in w]


def test_monitor_makes_its_nodes_without_subscription_event_handlers(monkeypatch):
    from planetary_monitor.nodes import monitor

    made = {}
    monkeypatch.setattr(monitor, 'SimulatorNode', lambda **kw: made.setdefault('sim', kw))
    monkeypatch.setattr(
        monitor,
        'SpectralComparisonNode',
        lambda **kw: made.setdefault('comparison', kw),
    )
    monitor._simulator()
    monitor._comparison()
    assert made == {
        'sim': {'subscription_events': False},
        'comparison': {'subscription_events': False},
    }


# --------------------------------------------------------------------------- together
def test_three_nodes_in_one_executor_report_ok(ros):
    """Sensor (fake DAQ) + simulator (model) + comparison, as `monitor` runs them."""
    _simulator(ros)
    _sensor(ros, source='daq', daq_speed_rpm=RPM, sample_rate_hz=FS)
    _comparison(ros)
    diags = ros.collect(T.DiagnosticArray, '/diagnostics', DIAGNOSTICS_QOS, from_diagnostic_array)

    def all_ok():
        latest = _latest(diags)
        return latest and all(
            latest[c].level == Level.OK
            for c in (
                'speed consistency',
                'data quality',
                'input vibration',
                'input speed',
                'input prediction',
            )
        )

    ros.spin_until(all_ok, 20.0, f'OK statuses; last {_latest(diags)}')
    assert _latest(diags)['mesh family'].values_dict()['source'] == 'prediction'
