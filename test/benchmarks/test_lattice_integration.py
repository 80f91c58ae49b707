"""The statistics of ``benchmarks/detection_eval.py --lattice-integration`` (no rig run)."""

from __future__ import annotations

import argparse
import math

import numpy as np
import pytest
from benchmark_modules import load_benchmark

de = load_benchmark('detection_eval')


def _windows(t0: float, t1: float) -> np.ndarray:
    """Window end times every 1 s in ``[t0, t1]`` (4 s windows, 75 % overlap)."""
    return np.arange(t0, t1 + 0.5, 1.0)


def test_span_means_slide_and_cut_at_the_stop():
    ends = _windows(1.0, 20.0)
    rises = np.column_stack([ends, np.full(ends.size, 2.0), np.full(ends.size, np.nan)])
    rises[[2, 7], 1] = np.nan  # windows without lattice evidence add nothing
    spans, means = de.span_means(ends, rises, 0.0, 20.0, length_s=10.0, stride_s=5.0, min_s=5.0)
    np.testing.assert_allclose(spans, [[0, 10], [5, 15], [10, 20], [15, 20]])
    np.testing.assert_allclose(means[:, 0], [5.5, 10.5, 15.5, 18.0])
    np.testing.assert_allclose(means[:, 1], 2.0)
    assert np.isnan(means[:, 2]).all()


def test_span_means_one_span_after_the_onset():
    ends = _windows(5.0, 45.0)
    rises = np.where(ends > 15.0, 1.0, -3.0)[:, None]
    spans, means = de.span_means(ends, rises, 15.0, 45.0, 30.0, 30.0, 30.0)
    np.testing.assert_allclose(spans, [[15.0, 45.0]])
    np.testing.assert_allclose(means, [[1.0]])


def test_span_means_drop_empty_spans_and_reject_bad_lengths():
    ends = np.array([2.0, 3.0, 24.0])
    spans, _ = de.span_means(ends, np.zeros((3, 1)), 0.0, 30.0, 10.0, 10.0, 10.0)
    np.testing.assert_allclose(spans, [[0, 10], [20, 30]])
    with pytest.raises(ValueError, match='min_s'):
        de.span_means(ends, np.zeros((3, 1)), 0.0, 30.0, 10.0, 5.0, 20.0)


def test_max_over_members_and_spread():
    rises = np.array([[1.0, np.nan, -2.0], [np.nan, np.nan, np.nan], [-1.0, -0.5, np.nan]])
    np.testing.assert_allclose(de.max_over_members(rises), [1.0, -0.5])
    assert de.spread(np.arange(101.0)) == (50.0, 99.0, 100.0)
    assert all(math.isnan(v) for v in de.spread([np.nan]))


def _result(case, detected, ends, rises):
    return {'case': case, 'detected': detected, 'ends': ends, 'rises': rises}


def test_summary_counts_misses_above_the_healthy_maximum():
    healthy = de.Case(0, '', 0.0, 1500.0, 20.0, 'steady')
    ends = _windows(4.0, 45.0)
    rng = np.random.default_rng(0)
    quiet = rng.normal(0.0, 0.2, (ends.size, 3))
    loud = quiet.copy()
    loud[ends > de.ONSET_S, 1] += 3.0  # a planet fault's lattice after the onset
    faint = quiet.copy()
    faint[ends > de.ONSET_S, 0] -= 1.0  # a sun fault whose lattice does not rise
    results = [
        _result(healthy, False, ends, quiet),
        _result(de.Case(1, 'planet', 0.2, 1500.0, 10.0, 'steady'), False, ends, loud),
        _result(de.Case(2, 'sun', 0.1, 1500.0, 10.0, 'ramp'), False, ends, faint),
        _result(de.Case(3, 'ring', 0.05, 1500.0, 10.0, 'steady'), False, ends, loud),
    ]
    lines = de.lattice_integration_lines(results)
    rows = [ln.split() for ln in lines if ln[:1].isdigit()]
    assert [r[0] for r in rows] == ['1', '2']  # severity 0.05 is not in the table
    assert float(rows[0][-2]) == pytest.approx(float(rows[0][-1]))  # planet: its own is the max
    assert float(rows[0][-1]) > 2.5
    head = lines[-1].split()
    assert head[0] == 'lattice_integration' and head[-3:] == ['1', 'of', '2']
    assert float(head[4]) < 0.5  # the healthy max of the means: the noise only


@pytest.mark.parametrize(
    'argv, seed_base',
    [
        ([], de.DEV_SEEDS),
        (['--split', 'test'], de.TEST_SEEDS),
        (['--split', 'test', '--seed-base', '3000'], 3000),  # --seed-base overrides --split
    ],
)
def test_the_grid_options_shared_by_the_benchmarks(argv, seed_base):
    ap = argparse.ArgumentParser()
    de.add_grid_arguments(ap)
    args = ap.parse_args(argv)
    assert de.seed_base_of(args) == seed_base
    assert (args.runs_per_cell, args.workers, args.cache) == (4, 2, None)
