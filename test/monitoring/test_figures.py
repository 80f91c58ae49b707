"""Figures render to PNG with labelled axes."""

from __future__ import annotations

import numpy as np
import pytest

from planetary_monitor.dsp.spectrum import amplitude_spectrum, spectrogram
from planetary_monitor.gearbox.gearset import load_gearset
from planetary_monitor.gearbox.kinematics import kinematics
from planetary_monitor.monitoring import figures
from planetary_monitor.status import Level


def test_spectrum_levels_and_spectrogram_figures(tmp_path):
    k = kinematics(load_gearset('dong2021'), 1500)
    fs = 8192.0
    t = np.arange(16384) / fs
    x = np.sin(2 * np.pi * k.mesh_hz * t) + 0.01 * np.random.default_rng(0).standard_normal(t.size)
    spec = amplitude_spectrum(x, fs)
    lines = figures.characteristic_lines(k)
    assert lines['1 f_m'] == 360.0 and lines['0.25 f_m'] == 90.0 and lines['f_sun fault'] == 60.0
    fig, axes = figures.new_figure(3, 1)
    figures.plot_spectrum(axes[0, 0], spec, lines, predicted=spec, max_x=1500)
    assert axes[0, 0].get_xlabel() == 'frequency (Hz)' and 'amplitude' in axes[0, 0].get_ylabel()
    names = ['planetary_monitor: a', 'planetary_monitor: b']
    figures.plot_levels(
        axes[1, 0],
        [0, 1, 2],
        {
            names[0]: [Level.OK, Level.WARN, Level.ERROR],
            names[1]: [Level.STALE, Level.OK, Level.OK],
        },
    )
    assert [tl.get_text() for tl in axes[1, 0].get_yticklabels()] == ['a', 'b']
    ts, fr, val = spectrogram(x, fs, nperseg=1024)
    figures.plot_spectrogram(
        axes[2, 0], ts, fr, val, speed=(ts, np.full(ts.size, 1500.0)), mesh_hz_per_rpm=0.24
    )
    path = figures.save_figure(fig, tmp_path / 'r' / 'report.png')
    data = path.read_bytes()
    assert data[:8] == b'\x89PNG\r\n\x1a\n' and len(data) > 10_000


def test_close_characteristic_lines_are_drawn_but_not_overprinted():
    """Every line is drawn; a label within 1.2 % of the axis span of the previous label is
    left out (the lowest of a cluster keeps its label)."""
    fs = 4096.0
    x = np.sin(2 * np.pi * 360.0 * np.arange(8192) / fs)
    spec = amplitude_spectrum(x, fs)
    fig, axes = figures.new_figure(1, 1)
    ax = axes[0, 0]
    lines = {'1 f_m': 360.0, 'f_m+planet fault': 373.3, 'f_m+ring fault': 365.0, '2 f_m': 720.0}
    figures.plot_spectrum(ax, spec, lines, max_x=1000)
    drawn = sorted(line.get_xdata()[0] for line in ax.get_lines()[1:])
    assert drawn == [360.0, 365.0, 373.3, 720.0]
    assert sorted(t.get_text().strip() for t in ax.texts) == ['1 f_m', '2 f_m', 'f_m+planet fault']


def test_level_series_holds_a_status_until_its_publisher_sends_the_next():
    """/diagnostics interleaves publishers: an array without a check says nothing about it."""
    from planetary_monitor.monitoring.figures import level_series
    from planetary_monitor.status import CheckStatus, Level

    def st(name, level):
        return CheckStatus.make(name, level, '', 'hw', {})

    timeline = [
        (0.0, [st('a', Level.OK)]),
        (0.5, [st('sim', Level.ERROR)]),
        (1.0, [st('a', Level.WARN)]),
        (1.5, [st('sim', Level.OK)]),
    ]
    series = level_series(timeline, ['a', 'sim', 'never'])
    assert series['a'] == [Level.OK, Level.OK, Level.WARN, Level.WARN]
    assert series['sim'] == [Level.STALE, Level.ERROR, Level.ERROR, Level.OK]
    assert series['never'] == [Level.STALE] * 4


@pytest.mark.filterwarnings('error::UserWarning')
def test_a_trend_without_a_finite_value_has_no_legend_and_no_warning():
    """Every window's indicator NaN (a bag of nothing but out-of-range or NaN samples): no
    line, no legend (before: matplotlib's 'No artists with labels found to put in legend')."""
    fig, axes = figures.new_figure(2, 1)
    axes = axes[:, 0]
    figures.plot_trend(axes[0], [1.0, 2.0], {'rms': [np.nan, np.nan]}, ylabel='dB')
    figures.plot_trend(axes[1], [1.0, 2.0], {'rms': [np.nan, 1.0], 'fm4': [np.nan] * 2})
    assert axes[0].get_legend() is None and not axes[0].lines
    labels = [t.get_text() for t in axes[1].get_legend().get_texts()]
    assert labels == ['rms']
    figures.plt.close(fig)
