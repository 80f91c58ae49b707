"""The real SpectraQuest pair, held out (as benchmarks/detection_eval.py evaluates it).

The bundled bags hold the whole recordings (data/gfd/). With the rig's own configuration
from the bags (gear set, windows of 16 input-shaft revolutions) and every threshold at its
default, the pipeline learns its baseline on the first windows of the healthy recording;
the healthy windows that share no sample with those must not be alarmed, and the
broken-tooth recording must be, against the frozen baseline. Channels a1 and a2: the two on
which the broken tooth shows; on a3 and a4 only the held-out healthy windows are checked
(the benchmark reports that they do not see the broken tooth). The channels are
declared uncalibrated in the bags' description (``severity_calibrated`` false): vibration
severity's ISO 20816 zones need a calibrated acceleration on a true time base, and the
recordings' units and sampling rate are not documented, so it is not evaluated (OK, its
alarm never fires). On a2 the sideband check alarms as well, unlocalised: the sideband
bands rose about 8 dB over the baseline's together with the floor between the lines, so no
member's comb stands out of it.
"""

from __future__ import annotations

import functools
from pathlib import Path

import pytest

from planetary_monitor.io.bag_io import open_bag
from planetary_monitor.monitoring.baseline import Baseline
from planetary_monitor.monitoring.config import PipelineConfig, short_name
from planetary_monitor.monitoring.offline import analyze_bag
from planetary_monitor.status import Level

BAGS = Path(__file__).resolve().parents[2] / 'bags'
CHECKS = (
    'sideband fault',
    'gear condition',
    'mesh family',
    'vibration level',
    'vibration severity',
)


def _alarmed(window) -> bool:
    levels = {short_name(s.name): s.level for s in window.statuses}
    return any(levels.get(n) in (Level.WARN, Level.ERROR) for n in CHECKS)


def _compared(window) -> bool:
    levels = {short_name(s.name): s for s in window.statuses}
    return 'baseline_rms' in levels['vibration level'].values_dict()


@functools.cache
def _analysed(channel: str):
    """(config, healthy windows, broken-tooth windows) of one channel."""
    with open_bag(BAGS / 'gfd_healthy') as reader:
        description = reader.description()
    config = PipelineConfig(**{**dict(description.pipeline), 'channel': channel})
    gearset = description.gearset()
    opts = dict(keep_signal=False, keep_spectra=False)
    healthy = analyze_bag(BAGS / 'gfd_healthy', gearset, config, **opts)
    frozen = Baseline.from_dict(healthy.baseline.to_dict())
    broken = analyze_bag(BAGS / 'gfd_broken_tooth', gearset, config, frozen, **opts)
    return config, healthy.windows, broken.windows


@pytest.fixture(scope='module', params=['a1', 'a2'])
def pair(request):
    config, healthy, broken = _analysed(request.param)
    # the rig's configuration is its window length and its channels declared uncalibrated:
    # every threshold is the default
    assert config == PipelineConfig(
        window_revs=16.0, severity_calibrated=False, channel=request.param
    )
    return config, healthy, broken


def test_the_held_out_healthy_windows_are_not_alarmed(pair):
    config, healthy, _ = pair
    learning = [w for w in healthy if not _compared(w)]
    assert len(learning) == config.baseline_windows
    held_out = [w for w in healthy if w.start_s >= max(w.end_s for w in learning)]
    assert len(held_out) >= 30  # 8.9 s of recording, 0.69 s windows every 0.17 s
    assert all(_compared(w) for w in held_out)
    assert [w.start_s for w in held_out if _alarmed(w)] == []
    severity = [{short_name(s.name): s for s in w.statuses}['vibration severity'] for w in healthy]
    assert all(s.values_dict()['evaluated'] == 'no: channel not calibrated' for s in severity)


@pytest.mark.parametrize('channel', ['a3', 'a4'])
def test_a3_and_a4_learn_on_stationary_windows_and_hold_the_rest_out(channel):
    # The stationarity gate pauses a few windows (a level step over 1 dB between a window's
    # halves), during learning or after it: a window paused after the learning is held out,
    # and the baseline is complete after the first baseline_windows stationary windows.
    config, healthy, _ = _analysed(channel)
    first = min(w.start_s for w in healthy if _compared(w))
    learning = [w for w in healthy if w.start_s < first and w.window.steady]
    assert len(learning) == config.baseline_windows
    held_out = [w for w in healthy if w.start_s >= max(w.end_s for w in learning)]
    assert len(held_out) >= 30
    paused = [w for w in held_out if not _compared(w)]
    assert len(paused) < 0.1 * len(held_out)
    assert all(not w.window.steady for w in paused)
    assert [w.start_s for w in held_out if _alarmed(w)] == []


def test_the_broken_tooth_is_alarmed(pair):
    config, _, broken = pair
    # (a few windows are not compared: the stationarity rule sees their level step)
    # a level is raised once it held in alarm_k of the last alarm_n windows
    judged = broken[config.alarm_k - 1 :]
    assert len(judged) >= 30
    assert sum(map(_alarmed, judged)) >= 0.9 * len(judged)


def test_the_sideband_check_alarms_unlocalised_on_a2():
    config, _, broken = _analysed('a2')
    judged = broken[config.alarm_k - 1 :]
    sideband = [{short_name(s.name): s for s in w.statuses}['sideband fault'] for w in judged]
    alarmed = [s for s in sideband if s.level in (Level.WARN, Level.ERROR)]
    assert len(alarmed) >= 0.9 * len(judged)
    assert {s.values_dict()['likely_member'] for s in alarmed} == {'unlocalised'}
    values = alarmed[-1].values_dict()
    for member in ('pinion', 'gear'):  # risen over the baseline, not out of the floor
        assert float(values[f'{member}_rise_db']) > config.sideband_warn_db
        assert float(values[f'{member}_line_rise_db']) < config.sideband_warn_db
