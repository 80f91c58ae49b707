"""End-to-end tests from the bundled bags (bags/, written by scripts/make_bags.py).

The bags are also checked as ROS tools see them, with the independent MCAP reader (``mcap`` +
``mcap-ros2-support``, not rosbags): every message decodes from the schema stored in the file,
counts and times agree with metadata.yaml, stamps are real epoch times at the bags' fixed date,
``/diagnostics`` and the latched gearbox description are there, and ``analyze-bag BAG`` with
nothing but the bag gives each bag's verdict.

Each bag goes through `analyze-bag` (offline) and through the live spectral_comparison_node
(in process, the bag replayed over DDS by BagPlayer, held back while the node is behind:
``ConsumerPacing``); both run the same pipeline, and the per-window diagnostics must be
identical. Expected levels per bag are the scenario's truth
(healthy: all OK; a tooth fault: the sideband check flags the right member after onset;
data-quality faults: ERROR in data quality, the rest still analysed), never tuned outputs.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
import yaml

from planetary_monitor.cli import main as cli_main
from planetary_monitor.gearbox.gearset import load_gearset
from planetary_monitor.io.bag_io import open_bag
from planetary_monitor.io.bundled_bags import BUNDLED_START_S
from planetary_monitor.monitoring.offline import analyze_bag
from planetary_monitor.monitoring.pipeline import Baseline, PipelineConfig
from planetary_monitor.status import Level

BAGS = Path(__file__).resolve().parents[2] / 'bags'
WINDOW_CHECKS = (
    'speed consistency',
    'mesh family',
    'sideband fault',
    'vibration level',
    'data quality',
)
FAULT_ONSET_S = 12.0

RIG_BAGS = {
    'healthy_1500rpm': None,
    'healthy_2000rpm': None,
    'healthy_2500rpm': None,
    'ramp_1000_3000rpm': None,
    'sun_fault_1500rpm': 'sun',
    'planet_fault_1500rpm': 'planet',
    'ring_fault_1500rpm': 'ring',
    'data_quality_1500rpm': 'quality',
}


def name(check):
    return f'planetary_monitor: {check}'


def assert_expected(bag: str, windows):
    """The scenario's truth, window by window."""
    kind = RIG_BAGS[bag]
    assert len(windows) >= 12
    for w in windows:
        levels = {s.name: s for s in w.statuses}
        if kind is None:
            for check in WINDOW_CHECKS:
                assert levels[name(check)].level == Level.OK, (
                    bag,
                    w.start_s,
                    levels[name(check)].message,
                )
        elif kind == 'quality':
            for check in WINDOW_CHECKS[:4]:
                assert levels[name(check)].level == Level.OK, (
                    bag,
                    w.start_s,
                    levels[name(check)].message,
                )
        else:
            side = levels[name('sideband fault')]
            start_s, end_s = w.start_s - BUNDLED_START_S, w.end_s - BUNDLED_START_S
            if end_s <= FAULT_ONSET_S:
                assert side.level == Level.OK, (bag, w.start_s, side.message)
            elif start_s >= FAULT_ONSET_S:
                assert side.level in (Level.WARN, Level.ERROR), (bag, w.start_s, side.message)
                assert side.values_dict()['likely_member'] == kind, side.message
                gear = levels[name('gear condition')]
                if gear.level in (Level.WARN, Level.ERROR):
                    assert gear.values_dict()['likely_member'] == kind, gear.message
            for check in ('speed consistency', 'data quality'):
                assert levels[name(check)].level == Level.OK
    if kind == 'quality':
        dq = [{s.name: s for s in w.statuses}[name('data quality')] for w in windows]
        messages = ' | '.join(s.message for s in dq if s.level == Level.ERROR)
        assert (
            'non-finite samples' in messages
            and 'blocks lost' in messages
            and 'sample-rate change' in messages
        )
        assert dq[-1].level == Level.OK


@pytest.mark.parametrize('bag', sorted(RIG_BAGS))
def test_bundled_rig_bag_offline(bag):
    result = analyze_bag(BAGS / bag, load_gearset('dong2021'), PipelineConfig())
    assert_expected(bag, result.windows)
    worst = result.worst_level()
    assert worst == (Level.OK if RIG_BAGS[bag] is None else Level.ERROR)


def test_analyze_bag_cli_on_a_bundled_bag(tmp_path):
    proc = subprocess.run(
        [
            sys.executable,
            '-m',
            'planetary_monitor',
            'analyze-bag',
            str(BAGS / 'sun_fault_1500rpm'),
            '--json',
            '--out',
            str(tmp_path),
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    doc = json.loads(proc.stdout)
    assert proc.returncode == 12 and doc['worst_level'] == 'ERROR'
    side = {c['name']: c for c in doc['checks']}[name('sideband fault')]
    assert side['worst_level'] == 'ERROR' and side['levels'][0] == 'OK'
    assert (tmp_path / 'report.md').is_file() and (tmp_path / 'spectrogram.png').is_file()


def test_real_recordings_told_apart_from_bundled_bags(tmp_path):
    gs = load_gearset('spectraquest_gfd')
    cfg = PipelineConfig(window_revs=16.0)
    healthy = analyze_bag(BAGS / 'gfd_healthy', gs, cfg)
    assert healthy.worst_level() == Level.OK
    healthy.baseline.save(tmp_path / 'b.json')
    broken = analyze_bag(BAGS / 'gfd_broken_tooth', gs, cfg, Baseline.load(tmp_path / 'b.json'))
    assert broken.worst_level() == Level.ERROR
    again = analyze_bag(BAGS / 'gfd_healthy', gs, cfg, Baseline.load(tmp_path / 'b.json'))
    assert again.worst_level() == Level.OK


def test_bundled_bags_stay_small():
    size = sum(f.stat().st_size for f in BAGS.rglob('*') if f.is_file())
    assert size < 20 * 2**20


# --------------------------------------------------------------------------- as ROS tools see them
ALL_BAGS = sorted(p.name for p in BAGS.iterdir() if p.is_dir())
#: analyze-bag's exit status with nothing but the bag: the scenario's truth.
VERDICTS = {**{b: 0 if k is None else 12 for b, k in RIG_BAGS.items()}, 'gfd_healthy': 0}
VERDICTS['gfd_broken_tooth'] = 12


def test_every_bundled_bag_has_a_verdict():
    assert sorted(VERDICTS) == ALL_BAGS


@pytest.mark.parametrize('bag', ALL_BAGS)
def test_bundled_bag_read_by_the_independent_mcap_reader(bag):
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    meta = yaml.safe_load((BAGS / bag / 'metadata.yaml').read_text())[
        'rosbag2_bagfile_information'
    ]
    assert meta['ros_distro'] == 'jazzy' and meta['version'] == 9
    [file] = meta['relative_file_paths']
    want = {t['topic_metadata']['name']: t for t in meta['topics_with_message_count']}
    counts: dict[str, int] = {}
    times = []
    decoded = {}
    with open(BAGS / bag / file, 'rb') as fh:
        reader = make_reader(fh, decoder_factories=[DecoderFactory()])
        for _schema, channel, message, ros_msg in reader.iter_decoded_messages():
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
            times.append(message.log_time)
            decoded.setdefault(channel.topic, []).append(ros_msg)
    assert counts == {topic: t['message_count'] for topic, t in want.items()}
    assert sum(counts.values()) == meta['message_count']
    start = meta['starting_time']['nanoseconds_since_epoch']
    assert min(times) == start
    assert max(times) - start in (
        meta['duration']['nanoseconds'],
        meta['duration']['nanoseconds'] - 1,
    )
    # real epoch time at the bundled bags' fixed date, in the bag and in the message stamps
    assert BUNDLED_START_S * 1e9 <= start < (BUNDLED_START_S + 60) * 1e9
    first_block = decoded['/gearbox/vibration'][0]
    assert first_block.data[0] >= BUNDLED_START_S  # the block header's stamp_s
    # the verdicts as the comparison node publishes them
    diagnostics = decoded['/diagnostics']
    assert len(diagnostics) >= 8
    stamp = diagnostics[0].header.stamp
    assert stamp.sec >= BUNDLED_START_S
    assert {s.name for s in diagnostics[-1].status} >= {name(c) for c in WINDOW_CHECKS}
    # the gearbox travels with the data: one latched description
    [description] = decoded['/gearbox/description']
    assert description.data.startswith('format: planetary_monitor/gearbox_description/1')
    qos = want['/gearbox/description']['topic_metadata']['offered_qos_profiles']
    assert 'transient_local' in str(qos)


@pytest.mark.parametrize('bag', ALL_BAGS)
def test_analyze_bag_needs_nothing_but_the_bag(bag, capsys):
    with open_bag(BAGS / bag) as reader:
        description = reader.description()
    expected_gearset = 'spectraquest_gfd' if bag.startswith('gfd_') else 'dong2021'
    assert description.gearset_name == expected_gearset
    assert description.gearset().name == expected_gearset  # rebuilt from the stored text
    assert description.channels  # the channels recorded
    code = cli_main(['analyze-bag', str(BAGS / bag), '--no-progress'])
    out = capsys.readouterr()
    assert code == VERDICTS[bag], out.out + out.err
    assert 'warning' not in out.err


def test_analyze_bag_warns_once_for_a_gearset_other_than_the_bags(capsys):
    code = cli_main(['analyze-bag', str(BAGS / 'gfd_healthy'), 'dong2021', '--no-progress'])
    err = capsys.readouterr().err
    warnings = [line for line in err.splitlines() if 'warning' in line]
    assert len(warnings) == 1 and 'spectraquest_gfd' in warnings[0] and 'dong2021' in warnings[0]
    assert code != 0  # the wrong gear set analysed as given: no longer a healthy verdict


# --------------------------------------------------------------------------- live node
@pytest.fixture(scope='module')
def ros_context():
    import rclpy

    context = rclpy.Context()
    rclpy.init(context=context, domain_id=(os.getpid() + 131) % 200 + 10)
    yield context
    rclpy.try_shutdown(context=context)


class ConsumerPacing:
    """Back-pressure of a replay on the node under test: counts the messages each of the
    node's subscriptions has taken from its queue (its callback ran) and, after each message
    the player publishes, holds the player while that topic has half its subscription depth
    or more published and not yet taken.

    A keep-last subscription overwrites the oldest unread message when its queue is full: a
    fast replay into a node whose executor thread is starved of CPU (2 cores shared by many
    processes) loses blocks that an unloaded machine delivers. Paced so, the replay runs at
    its rate while the node keeps up, and no faster than the node takes messages when it
    does not, so what the test compares (every block, the offline diagnostics) does not
    depend on the machine's load. A queue overrun is still reported by the node as lost
    blocks, and fails the test.
    """

    def __init__(self, node, timeout_s: float = 60.0):
        self.timeout_s = timeout_s
        self._cond = threading.Condition()
        self.taken: dict[str, int] = {}
        self.sent: dict[str, int] = {}
        self.limit: dict[str, int] = {}
        for sub in node.subscriptions:
            topic = sub.topic_name
            self.taken[topic] = self.sent[topic] = 0
            self.limit[topic] = max(1, sub.qos_profile.depth // 2)
            sub.callback = self._counting(topic, sub.callback)

    def _counting(self, topic: str, callback):
        def counted(msg):
            try:
                callback(msg)
            finally:
                with self._cond:
                    self.taken[topic] += 1
                    self._cond.notify_all()

        return counted

    def on_message(self, msg, published: bool) -> None:
        """``BagPlayer.play(on_message=...)``: wait until the node has room for more."""
        if not published or msg.topic not in self.sent:
            return
        with self._cond:
            self.sent[msg.topic] += 1
            ok = self._cond.wait_for(
                lambda: self.sent[msg.topic] - self.taken[msg.topic] < self.limit[msg.topic],
                timeout=self.timeout_s,
            )
        assert ok, (
            f'the node took no message on {msg.topic} for {self.timeout_s:g} s '
            f'({self.taken[msg.topic]} of {self.sent[msg.topic]} taken)'
        )


def replay_through_node(context, bag: Path, params: dict, n_windows: int, rate: float = 6.0):
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.parameter import Parameter

    from planetary_monitor.nodes.bag_player import BagPlayer
    from planetary_monitor.nodes.spectral_comparison_node import SpectralComparisonNode

    node = SpectralComparisonNode(
        context=context,
        node_name='cmp_under_test',
        parameter_overrides=[Parameter(k, value=v) for k, v in params.items()],
    )
    node.pipeline.keep_windows = -1
    pacing = ConsumerPacing(node)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    spinner = threading.Thread(target=executor.spin, daemon=True)
    spinner.start()
    try:
        with open_bag(bag) as reader:  # the node's inputs that the bag holds
            topics = sorted(set(pacing.sent) & set(reader.topics()))
        player = BagPlayer(bag, topics, rate=rate, context=context, node_name='player_under_test')
        try:
            assert player.wait_for_subscribers(30.0), player.subscriber_counts()
            player.play(on_message=pacing.on_message)
        finally:
            player.destroy_node()
        deadline = time.monotonic() + 60.0
        while len(node.pipeline.windows) < n_windows and time.monotonic() < deadline:
            time.sleep(0.1)
        assert node.feed.wait_idle(60.0)
        return list(node.pipeline.windows)
    finally:
        executor.shutdown()
        spinner.join(timeout=5)
        node.destroy_node()


# Replay rates of the bags (bag time / wall time); the replay is paced by the node
# (ConsumerPacing) when the node falls behind, so the rate is an upper bound.
@pytest.mark.parametrize(
    'bag, rate',
    [
        ('healthy_2000rpm', 5.0),
        ('ramp_1000_3000rpm', 1.0),
        ('ring_fault_1500rpm', 5.0),
        ('data_quality_1500rpm', 5.0),
    ],
)
def test_live_node_on_a_replayed_bag_gives_the_offline_diagnostics(ros_context, bag, rate):
    offline = analyze_bag(BAGS / bag, load_gearset('dong2021'), PipelineConfig()).windows
    live = replay_through_node(
        ros_context, BAGS / bag, {'gearset': 'dong2021'}, len(offline), rate=rate
    )
    assert_expected(bag, live)
    assert [(w.start_s, w.statuses) for w in live] == [(w.start_s, w.statuses) for w in offline]


@pytest.mark.parametrize(
    'bag', ['healthy_1500rpm', 'healthy_2500rpm', 'sun_fault_1500rpm', 'planet_fault_1500rpm']
)
def test_live_node_levels_on_the_other_rig_bags(ros_context, bag):
    offline = analyze_bag(BAGS / bag, load_gearset('dong2021'), PipelineConfig()).windows
    live = replay_through_node(
        ros_context, BAGS / bag, {'gearset': 'dong2021'}, len(offline), rate=5.0
    )
    assert_expected(bag, live)
    assert [w.statuses for w in live] == [w.statuses for w in offline]


def test_live_node_tells_the_real_recordings_apart(ros_context, tmp_path):
    gs = load_gearset('spectraquest_gfd')
    cfg = PipelineConfig(window_revs=16.0)
    healthy = analyze_bag(BAGS / 'gfd_healthy', gs, cfg)
    healthy.baseline.save(tmp_path / 'b.json')
    offline = analyze_bag(
        BAGS / 'gfd_broken_tooth', gs, cfg, Baseline.load(tmp_path / 'b.json')
    ).windows
    live = replay_through_node(
        ros_context,
        BAGS / 'gfd_broken_tooth',
        {
            'gearset': 'spectraquest_gfd',
            'window_revs': 16.0,
            'baseline_file': str(tmp_path / 'b.json'),
        },
        len(offline),
        rate=2.0,
    )
    assert [w.statuses for w in live] == [w.statuses for w in offline]
    assert any(s.level == Level.ERROR for w in live for s in w.statuses)
