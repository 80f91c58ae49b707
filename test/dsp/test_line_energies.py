"""dsp.indicators.line_energies: per-band mean square from the cumulative bin energy."""

from __future__ import annotations

import numpy as np
import pytest

from planetary_monitor.dsp.indicators import line_energies, noise_energies
from planetary_monitor.dsp.spectrum import amplitude_spectrum

FS = 8192.0


def tones(freqs, amps, seconds=4.0):
    t = np.arange(int(seconds * FS)) / FS
    return sum(a * np.sin(2 * np.pi * f * t) for f, a in zip(freqs, amps))


def test_a_sinusoid_gives_a_squared_over_two():
    spec = amplitude_spectrum(tones([360.0, 1080.0], [2.0, 0.5]), FS, window='hann', nperseg=8192)
    e = line_energies(spec, [360.0, 1080.0], 3 * spec.resolution_hz)
    assert e == pytest.approx([2.0**2 / 2, 0.5**2 / 2], rel=1e-3)


def test_it_sums_the_bins_of_each_band_and_broadcasts_halfwidths():
    rng = np.random.default_rng(0)
    x = tones([100.0, 400.0, 900.0], [1.0, 0.3, 0.1]) + 0.01 * rng.standard_normal(int(4 * FS))
    spec = amplitude_spectrum(x, FS, window='hann', nperseg=4096)
    centres = np.array([100.0, 400.0, 900.0])
    widths = np.array([2.0, 5.0, 10.0])
    e = line_energies(spec, centres, widths)
    f, e_bin = spec.frequency_hz, spec.bin_mean_square()
    expected = [np.sum(e_bin[np.abs(f - c) <= w]) for c, w in zip(centres, widths)]
    assert e == pytest.approx(expected, rel=1e-9)
    # the shape of the centres is kept; overlapping bands each count their bins
    grid = line_energies(spec, centres.reshape(3, 1) + np.array([[-1.0, 0.0, 1.0]]), 4.0)
    assert grid.shape == (3, 3)
    assert np.all(grid[:, 1] > 0.9 * np.array([0.5, 0.045, 0.005]))


def test_noise_energies_is_what_the_noise_puts_in_a_band_whatever_the_line_in_it():
    rng = np.random.default_rng(3)
    sigma = 0.01
    x = tones([1000.0], [1.0], seconds=8.0) + sigma * rng.standard_normal(int(8 * FS))
    spec = amplitude_spectrum(x, FS, window='hann', nperseg=8192)  # 1 Hz bins, 3 averages
    hw = 1.5 * spec.resolution_hz
    quiet = np.arange(200.0, 900.0, 10.0)  # bands holding noise only
    ratio = line_energies(spec, quiet, hw) / noise_energies(spec, quiet, hw)
    # a band of noise holds about its floor: a little more on average (mean over median)
    assert 0.9 < np.mean(ratio) < 1.5, np.mean(ratio)
    # white noise of variance sigma^2 puts sigma^2 (2 hw / (FS / 2)) in a band, about
    per_band = sigma**2 * (2 * hw + spec.resolution_hz) / (FS / 2)
    assert np.median(noise_energies(spec, quiet, hw)) == pytest.approx(per_band, rel=0.5)
    # on the line, the floor is still the noise's (the median ignores the line's bins)
    on_line = noise_energies(spec, [1000.0], hw)[0]
    assert on_line == pytest.approx(np.median(noise_energies(spec, quiet, hw)), rel=0.5)
    assert line_energies(spec, [1000.0], hw)[0] > 1e4 * on_line


def test_noise_energies_rejects_an_empty_neighbourhood():
    spec = amplitude_spectrum(tones([100.0], [1.0]), FS, window='hann', nperseg=4096)
    with pytest.raises(ValueError, match='neighbourhood_bins'):
        noise_energies(spec, [100.0], 1.0, neighbourhood_bins=0)
