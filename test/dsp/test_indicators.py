"""Tests for planetary_monitor.dsp.indicators against analytic signals."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.stats

from planetary_monitor.dsp.indicators import (
    crest_factor,
    default_halfwidth,
    default_tolerance,
    kurtosis,
    line_energies,
    match_lines,
    noise_floor,
    peak,
    peak_near,
    peak_to_peak,
    rms,
)
from planetary_monitor.dsp.spectrum import (
    amplitude_spectrum,
    order_spectrum,
    power_spectral_density,
)

FS = 10_000.0
N = 40_000
T = np.arange(N) / FS
NPERSEG = 4000  # 2.5 Hz bins
DF = FS / NPERSEG


def noise(sigma: float, seed: int = 0) -> np.ndarray:
    return sigma * np.random.default_rng(seed).standard_normal(N)


# ------------------------------------------------------------- peak_near
@pytest.mark.parametrize('window', ['hann', 'flattop', 'boxcar', 'blackmanharris'])
@pytest.mark.parametrize('offset_bins', [0.0, 0.13, 0.31, 0.5, -0.42])
def test_peak_near_interpolates_off_bin_tone(window, offset_bins):
    f0 = 1000.0 + offset_bins * DF
    x = 1.5 * np.sin(2 * np.pi * f0 * T + 1.0)
    spec = amplitude_spectrum(x, FS, window=window, nperseg=NPERSEG)
    p = peak_near(spec, f0 + 2.0)  # search centre 0.8 bin off the truth
    assert p.found
    # window-aware interpolation: frequency within 1e-3 bin, amplitude 1e-4
    assert p.frequency == pytest.approx(f0, abs=1e-3 * DF)
    assert p.amplitude == pytest.approx(1.5, rel=1e-4)
    assert p.bin_frequency == spec.frequency_hz[p.index]
    if window != 'flattop':  # flattop's passband ripple can read above A
        assert p.bin_amplitude <= p.amplitude * (1 + 1e-9)


def test_peak_near_on_psd_recovers_mean_square():
    f0 = 1000.0 + 0.37 * DF
    spec = power_spectral_density(2.0 * np.sin(2 * np.pi * f0 * T), FS, nperseg=NPERSEG)
    p = peak_near(spec, f0)
    assert p.frequency == pytest.approx(f0, abs=1e-3 * DF)
    # PSD peak * ENBW * df = A^2 / 2
    assert p.amplitude * spec.enbw_bins * spec.resolution_hz == pytest.approx(2.0, rel=1e-4)


def test_peak_near_snr_and_floor():
    x = 1.0 * np.sin(2 * np.pi * 1000.0 * T) + noise(0.01)
    spec = amplitude_spectrum(x, FS, nperseg=NPERSEG)
    floor = noise_floor(spec, 1000.0)
    # white noise sigma: welch 'spectrum' power per bin 2 sigma^2 ENBW / N,
    # so the amplitude bin (sqrt(2 P)) has RMS sqrt(4 sigma^2 ENBW / N); with
    # 19 averages the median sits within 10 % of it
    expected_rms = np.sqrt(4 * 0.01**2 * 1.5 / NPERSEG)
    assert floor == pytest.approx(expected_rms, rel=0.1)
    assert noise_floor(spec, 3000.0) == pytest.approx(expected_rms, rel=0.1)
    p = peak_near(spec, 1000.0)
    assert p.found
    assert p.floor == floor
    assert p.snr_db == pytest.approx(20 * np.log10(p.amplitude / p.floor), abs=1e-9)
    assert p.snr_db > 60.0


def test_peak_near_reports_not_found():
    spec = amplitude_spectrum(noise(1.0), FS, nperseg=NPERSEG)
    # outside the spectrum: NaN, index -1
    outside = peak_near(spec, 2 * FS)
    assert not outside.found and outside.index == -1 and np.isnan(outside.amplitude)
    # pure noise: the largest bin in the window is not 10 dB above the floor
    assert not peak_near(spec, 1234.0, min_snr_db=10.0).found
    # slope into a strong line just outside the window is not a peak
    x = np.sin(2 * np.pi * 1000.0 * T)
    spec = amplitude_spectrum(x, FS, nperseg=NPERSEG, window='flattop')
    slope = peak_near(spec, 1000.0 + 6 * DF, tolerance=3 * DF)
    assert not slope.found


def test_default_tolerance_and_halfwidth():
    spec = amplitude_spectrum(noise(1.0), FS, nperseg=NPERSEG)
    assert default_tolerance(spec, 1000.0) == pytest.approx(3 * DF)
    assert default_tolerance(spec, 1000.0, rel_tolerance=0.01) == pytest.approx(10.0)
    assert default_halfwidth(spec) == pytest.approx((1.5 * 1.5 + 1) * DF)


# ------------------------------------------------------------ match_lines
def test_match_lines_finds_lines_and_reports_unmatched():
    x = 0.5 * np.sin(2 * np.pi * 300.0 * T) + 0.2 * np.sin(2 * np.pi * 1201.0 * T) + noise(0.01)
    spec = amplitude_spectrum(x, FS, nperseg=NPERSEG)
    expected = [('shaft_x12', 300.0), ('mesh', 1200.0), ('bearing', 2345.0)]
    result = match_lines(spec, expected, tolerance=5.0, min_snr_db=10.0)
    by = {m.label: m for m in result}
    assert [m.label for m in result] == ['shaft_x12', 'mesh', 'bearing']
    assert by['shaft_x12'].matched and by['mesh'].matched
    assert not by['bearing'].matched
    assert by['shaft_x12'].measured == pytest.approx(300.0, abs=1e-3)
    assert by['shaft_x12'].amplitude == pytest.approx(0.5, rel=1e-3)
    assert by['mesh'].deviation == pytest.approx(1.0, abs=0.01)
    assert by['mesh'].relative_deviation == pytest.approx(1.0 / 1200.0, rel=0.02)
    assert by['mesh'].snr_db > 30.0
    assert by['bearing'].snr_db < 10.0
    # a mapping works the same
    assert [m.matched for m in match_lines(spec, dict(expected), 5.0, 10.0)] == [True, True, False]


def test_match_lines_on_order_spectrum():
    t = np.arange(int(4.0 * 8192)) / 8192.0
    angle = 10.0 * t + 1.25 * t**2
    x = np.sin(2 * np.pi * 32.0 * angle) + 0.1 * np.sin(2 * np.pi * 64.0 * angle)
    spec = order_spectrum(x, 8192.0, 10.0 + 2.5 * t, max_order=100)
    res = match_lines(spec, [('mesh', 32.0), ('2x mesh', 64.0), ('ghost', 47.0)])
    assert [m.matched for m in res] == [True, True, False]
    assert res[1].amplitude == pytest.approx(0.1, rel=1e-3)


# ---------------------------------------------------------------- sidebands
FC, FMOD = 1000.0, 50.0  # carrier, modulation (20 bins spacing)


def am_signal(m: float, amplitude: float = 1.0) -> np.ndarray:
    return amplitude * (1 + m * np.cos(2 * np.pi * FMOD * T)) * np.cos(2 * np.pi * FC * T)


def test_line_energies_of_am_signal():
    # A (1 + m cos(2 pi fm t)) cos(2 pi fc t): carrier A, sidebands A m / 2 at fc +- fm, so
    # mean squares A^2 / 2 and (A m / 2)^2 / 2 each, whatever the window or spectrum kind
    m, a = 0.4, 2.0
    x = am_signal(m, a) + noise(1e-4)
    for spec in (
        amplitude_spectrum(x, FS, nperseg=NPERSEG),
        amplitude_spectrum(x, FS, nperseg=NPERSEG, window='flattop'),
        power_spectral_density(x, FS, nperseg=NPERSEG),
    ):
        carrier, lower, upper = line_energies(spec, [FC, FC - FMOD, FC + FMOD])
        assert carrier == pytest.approx(a**2 / 2, rel=1e-3)
        assert lower + upper == pytest.approx((a * m / 2) ** 2, rel=1e-3)
    clean = amplitude_spectrum(np.cos(2 * np.pi * FC * T), FS, nperseg=NPERSEG)
    assert np.all(line_energies(clean, [FC - FMOD, FC + FMOD]) < 1e-12)


# ------------------------------------------------------ time-domain indicators
def test_time_domain_indicators_sinusoid_and_gaussian():
    x = 3.0 * np.sin(2 * np.pi * 50.0 * T)
    assert rms(x) == pytest.approx(3.0 / np.sqrt(2), rel=1e-9)
    assert peak(x) == pytest.approx(3.0, rel=1e-6)
    assert peak_to_peak(x) == pytest.approx(6.0, rel=1e-6)
    assert crest_factor(x) == pytest.approx(np.sqrt(2), rel=1e-6)
    assert kurtosis(x) == pytest.approx(1.5, rel=1e-6)
    g = np.random.default_rng(7).standard_normal(200_000)
    assert kurtosis(g) == pytest.approx(3.0, abs=0.05)
    assert kurtosis(g) == pytest.approx(scipy.stats.kurtosis(g, fisher=False), rel=1e-12)


def test_time_domain_indicators_ignore_nonfinite_and_work_per_channel():
    rng = np.random.default_rng(8)
    clean = rng.standard_normal((3, 5000))
    dirty = clean.copy()
    dirty[0, 100:200] = np.nan
    dirty[0, 300] = np.inf
    dirty[1] = np.nan
    dirty[2] = 4.0
    finite0 = dirty[0][np.isfinite(dirty[0])]
    r = rms(dirty)
    assert r.shape == (3,)
    assert r[0] == pytest.approx(np.sqrt(np.mean(finite0**2)), rel=1e-12)
    assert np.isnan(r[1]) and r[2] == pytest.approx(4.0)
    p = peak(dirty)
    assert p[0] == pytest.approx(np.max(np.abs(finite0))) and np.isnan(p[1]) and p[2] == 4.0
    assert np.isnan(peak_to_peak(dirty)[1]) and peak_to_peak(dirty)[2] == 0.0
    cf = crest_factor(dirty)
    assert cf[0] == pytest.approx(p[0] / r[0]) and np.isnan(cf[1]) and cf[2] == pytest.approx(1.0)
    k = kurtosis(dirty)
    assert k[0] == pytest.approx(scipy.stats.kurtosis(finite0, fisher=False), rel=1e-12)
    assert np.isnan(k[1]) and np.isnan(k[2])  # no samples / zero variance
    assert isinstance(rms(clean[0]), float)


def test_impulsive_signal_raises_kurtosis_and_crest_factor():
    rng = np.random.default_rng(9)
    base = rng.standard_normal(N)
    impacts = base.copy()
    impacts[::1000] += 15.0  # one impact per 0.1 s
    assert kurtosis(impacts) > 2 * kurtosis(base)
    assert crest_factor(impacts) > 1.5 * crest_factor(base)


def test_multichannel_spectrum_needs_channel_selection():
    spec = amplitude_spectrum(np.stack([np.sin(2 * np.pi * 500.0 * T)] * 2), FS, nperseg=NPERSEG)
    with pytest.raises(ValueError, match='channel'):
        peak_near(spec, 500.0)
    assert peak_near(spec.channel(1), 500.0).amplitude == pytest.approx(1.0, rel=1e-6)
