"""A speed that jitters across a baseline bin edge learns and finds one bin."""

from __future__ import annotations

from planetary_monitor.monitoring.baseline import Baseline


def test_jitter_across_a_bin_edge_fills_one_bin():
    base = Baseline(100.0, 4)
    for speed in (1951.0, 1949.0, 1950.5, 1948.0):  # bins 20, 19, 20, 19 by rounding
        base.learn(speed, {'rms': 1.0})
    assert [i for i, b in base.bins.items() if b.learned] == [20]
    assert base.lookup(1949.0) == {'rms': 1.0} and base.lookup(1951.0) == {'rms': 1.0}


def test_a_speed_far_from_any_learned_bin_finds_none():
    base = Baseline(100.0, 1)
    base.learn(2000.0, {'rms': 1.0})
    assert base.lookup(1930.0) == {'rms': 1.0}  # 0.7 bin widths away: the neighbour's
    assert base.lookup(1920.0) is None  # 0.8 bin widths: its own bin, not learned
    assert base.lookup(1800.0) is None
