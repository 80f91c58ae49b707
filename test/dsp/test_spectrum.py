"""Tests for planetary_monitor.dsp.spectrum against analytic signals."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from planetary_monitor.dsp.spectrum import (
    Spectrum,
    amplitude_spectral_density,
    amplitude_spectrum,
    default_nperseg,
    enbw_bins,
    order_spectrum,
    power_spectral_density,
    spectrogram,
)

FS = 10_000.0
N = 40_000
T = np.arange(N) / FS
NPERSEG = 4000  # 2.5 Hz bins


def tone(amplitude: float, frequency_hz: float, phase: float = 0.3) -> np.ndarray:
    return amplitude * np.sin(2 * np.pi * frequency_hz * T + phase)


# --------------------------------------------------------------- amplitude
@pytest.mark.parametrize('window', ['hann', 'flattop', 'boxcar', ('kaiser', 8.0)])
def test_on_bin_sinusoid_reads_its_amplitude(window):
    # 1250 Hz is bin 500 exactly: every window reads A within 1e-7 relative
    # (the residue is leakage from the negative-frequency image).
    spec = amplitude_spectrum(tone(2.0, 1250.0) + 0.5, FS, window=window, nperseg=NPERSEG)
    k = int(np.argmax(spec.amplitude))
    assert spec.frequency_hz[k] == pytest.approx(1250.0, abs=1e-9)
    assert spec.amplitude[k] == pytest.approx(2.0, rel=1e-7)
    assert spec.amplitude[0] < 1e-6  # DC removed by the default 'constant' detrend
    assert spec.kind == 'amplitude' and spec.axis == 'hz'
    assert spec.resolution_hz == pytest.approx(2.5)
    assert spec.n_averages == (N - NPERSEG) // (NPERSEG // 2) + 1 == 19


def test_dc_reads_mean_without_detrend():
    spec = amplitude_spectrum(tone(1.0, 1250.0) + 0.75, FS, nperseg=NPERSEG, detrend=False)
    assert spec.amplitude[0] == pytest.approx(0.75, rel=1e-9)


def test_off_bin_scalloping_flattop_vs_hann():
    # half a bin off: flattop scalloping < 0.02 dB (0.25 %), Hann ~ -1.42 dB
    f0 = 1250.0 + 1.25
    hann = amplitude_spectrum(tone(1.0, f0), FS, window='hann', nperseg=NPERSEG)
    flat = amplitude_spectrum(tone(1.0, f0), FS, window='flattop', nperseg=NPERSEG)
    assert flat.amplitude.max() == pytest.approx(1.0, rel=2.5e-3)
    assert 20 * np.log10(hann.amplitude.max()) == pytest.approx(-1.42, abs=0.02)


def test_two_dimensional_input_is_per_channel():
    x = np.stack([tone(1.0, 500.0), tone(3.0, 2000.0), np.zeros(N)])
    spec = amplitude_spectrum(x, FS, nperseg=NPERSEG)
    assert spec.amplitude.shape == (3, NPERSEG // 2 + 1)
    assert spec.n_channels == 3
    k500 = np.argmin(np.abs(spec.frequency_hz - 500.0))
    k2000 = np.argmin(np.abs(spec.frequency_hz - 2000.0))
    assert spec.amplitude[0, k500] == pytest.approx(1.0, rel=1e-9)
    assert spec.amplitude[1, k2000] == pytest.approx(3.0, rel=1e-9)
    assert np.all(spec.amplitude[2] == 0.0)
    one = spec.channel(1)
    assert one.amplitude.ndim == 1 and one.amplitude[k2000] == pytest.approx(3.0, rel=1e-9)
    # identical to the 1-D computation
    single = amplitude_spectrum(x[1], FS, nperseg=NPERSEG)
    np.testing.assert_allclose(single.amplitude, spec.amplitude[1], rtol=1e-12, atol=1e-15)


def test_median_average_keeps_tone_amplitude():
    spec = amplitude_spectrum(tone(1.5, 1250.0), FS, nperseg=NPERSEG, average='median')
    assert spec.amplitude.max() == pytest.approx(1.5, rel=1e-9)


def test_zero_padding_changes_bin_spacing_only():
    spec = amplitude_spectrum(tone(1.0, 1250.0), FS, nperseg=NPERSEG, nfft=2 * NPERSEG)
    assert spec.resolution_hz == pytest.approx(1.25)
    assert spec.amplitude.max() == pytest.approx(1.0, rel=1e-9)


def test_default_nperseg_gives_about_seven_averages():
    assert default_nperseg(40_000) == 8192
    assert default_nperseg(1000) == 256
    assert default_nperseg(100) == 100
    spec = amplitude_spectrum(np.random.default_rng(0).standard_normal(65_536), FS)
    assert spec.n_averages == 7


def test_nonfinite_input_rejected():
    x = tone(1.0, 100.0)
    x[10] = np.nan
    with pytest.raises(ValueError, match='NaN'):
        amplitude_spectrum(x, FS)


# --------------------------------------------------------- PSD / Parseval
@pytest.mark.parametrize('window', ['hann', 'flattop', 'boxcar'])
def test_parseval_psd_integral_equals_variance(window):
    rng = np.random.default_rng(42)
    x = 0.7 * rng.standard_normal(N) + tone(0.5, 1234.5)
    psd = power_spectral_density(x, FS, window=window, nperseg=2048)
    assert psd.kind == 'psd'
    # Welch/Parseval: within 2 % of the variance for this record length
    assert np.sum(psd.amplitude) * psd.resolution_hz == pytest.approx(np.var(x), rel=0.02)
    asd = amplitude_spectral_density(x, FS, window=window, nperseg=2048)
    np.testing.assert_allclose(asd.amplitude**2, psd.amplitude, rtol=1e-12)
    # bin_mean_square agrees between kinds and with the variance
    amp = amplitude_spectrum(x, FS, window=window, nperseg=2048)
    assert np.sum(amp.bin_mean_square()) == pytest.approx(np.var(x), rel=0.02)


def test_white_noise_psd_level():
    rng = np.random.default_rng(1)
    sigma = 2.0
    psd = power_spectral_density(sigma * rng.standard_normal(200_000), FS, nperseg=1024)
    # white noise: PSD = sigma^2 / (fs/2) one-sided; mean over bins within 1 %
    assert np.mean(psd.amplitude[1:-1]) == pytest.approx(sigma**2 / (FS / 2), rel=0.01)


def test_enbw_values():
    assert enbw_bins('boxcar', 1024) == pytest.approx(1.0)
    assert enbw_bins('hann', 1024) == pytest.approx(1.5)
    assert enbw_bins('flattop', 1024) == pytest.approx(3.77, abs=0.01)


# -------------------------------------------------------- Spectrum object
def test_band_and_to_orders():
    psd = power_spectral_density(np.random.default_rng(3).standard_normal(N), FS, nperseg=1000)
    band = psd.band(100.0, 200.0)
    assert band.frequency_hz[0] >= 100.0 and band.frequency_hz[-1] <= 200.0
    assert band.frequency_hz.size == 11  # 10 Hz bins, inclusive ends
    ref = 25.0
    orders = psd.to_orders(ref)
    assert orders.axis == 'order' and orders.reference_hz == ref
    np.testing.assert_allclose(orders.orders, psd.frequency_hz / ref)
    assert orders.resolution_hz == pytest.approx(psd.resolution_hz / ref)
    # integral (mean square) is preserved by the density rescaling
    assert np.sum(orders.amplitude) * orders.resolution == pytest.approx(
        np.sum(psd.amplitude) * psd.resolution_hz, rel=1e-12
    )
    with pytest.raises(ValueError):
        orders.to_orders(ref)
    with pytest.raises(ValueError):
        _ = psd.orders


def test_spectrum_is_immutable_and_validated():
    spec = amplitude_spectrum(tone(1.0, 100.0), FS, nperseg=1000)
    with pytest.raises(ValueError):
        spec.amplitude[0] = 1.0
    with pytest.raises(AttributeError):
        spec.kind = 'psd'  # type: ignore[misc]
    with pytest.raises(ValueError):
        Spectrum(np.arange(3.0), np.ones(4), 'amplitude', 1.0, 1, 'hann')
    with pytest.raises(ValueError):
        Spectrum(np.arange(3.0), np.ones(3), 'power', 1.0, 1, 'hann')


@settings(max_examples=25, deadline=None)
@given(
    amplitude=st.floats(0.01, 100.0),
    bin_index=st.integers(5, 495),
    phase=st.floats(0.0, 2 * np.pi),
)
def test_property_on_bin_amplitude(amplitude, bin_index, phase):
    fs, nper = 1000.0, 1000
    t = np.arange(4000) / fs
    x = amplitude * np.cos(2 * np.pi * bin_index * t + phase)
    spec = amplitude_spectrum(x, fs, nperseg=nper)
    assert spec.amplitude[bin_index] == pytest.approx(amplitude, rel=1e-8)
    assert int(np.argmax(spec.amplitude)) == bin_index


# ---------------------------------------------------------- order tracking
FS_OT = 8192.0
T_OT = np.arange(int(4.0 * FS_OT)) / FS_OT
SPEED_HZ = 10.0 + 2.5 * T_OT  # shaft ramps 10 -> 20 Hz in 4 s
ANGLE_REV = 10.0 * T_OT + 1.25 * T_OT**2
CHIRP = np.sin(2 * np.pi * 32.0 * ANGLE_REV)  # 32x shaft: 320 -> 640 Hz


def test_order_tracking_sharp_peak_at_order_32():
    plain = amplitude_spectrum(CHIRP, FS_OT, nperseg=4096)
    # smeared over 320 Hz: no bin gets more than ~12 % of the amplitude
    assert plain.amplitude.max() < 0.2
    spec = order_spectrum(CHIRP, FS_OT, SPEED_HZ, max_order=64)
    assert spec.axis == 'order'
    k = int(np.argmax(spec.amplitude))
    assert spec.orders[k] == pytest.approx(32.0, abs=spec.resolution / 2)
    assert spec.amplitude[k] == pytest.approx(1.0, rel=1e-3)
    assert spec.orders[-1] <= 64.0
    # energy concentrated: everything beyond +-1 order from 32 is < 1e-3
    far = np.abs(spec.orders - 32.0) > 1.0
    assert spec.amplitude[far].max() < 1e-3


def test_order_tracking_with_sparse_speed_profile():
    # tacho-derived speed at 10 Hz, linearly interpolated
    t_tach = np.linspace(0.0, 4.0, 41)
    spec = order_spectrum(
        CHIRP, FS_OT, 10.0 + 2.5 * t_tach, t_tach, revs_per_segment=8, max_order=64
    )
    assert spec.resolution == pytest.approx(1 / 8)
    k = int(np.argmax(spec.amplitude))
    assert spec.orders[k] == pytest.approx(32.0, abs=1e-9)
    assert spec.amplitude[k] == pytest.approx(1.0, rel=1e-3)


def test_order_tracking_antialias_with_coarse_angular_sampling():
    # 64 samples/rev at >= 10 Hz shaft = 640 samples/s < fs: the 1500 Hz tone
    # would alias; the anti-alias filter (cutoff 0.35*64*10 = 224 Hz) removes it
    x = np.sin(2 * np.pi * 4.0 * ANGLE_REV) + np.sin(2 * np.pi * 1500.0 * T_OT)
    spec = order_spectrum(x, FS_OT, SPEED_HZ, samples_per_rev=64, revs_per_segment=8)
    k = int(np.argmax(spec.amplitude))
    assert spec.orders[k] == pytest.approx(4.0, abs=1e-9)
    assert spec.amplitude[k] == pytest.approx(1.0, rel=2e-3)
    others = np.abs(spec.orders - 4.0) > 1.0
    assert spec.amplitude[others].max() < 1e-2
    # without the filter the 1500 Hz tone folds into the order axis
    raw = order_spectrum(
        x, FS_OT, SPEED_HZ, samples_per_rev=64, revs_per_segment=8, antialias=False
    )
    assert raw.amplitude[others].max() > 5 * spec.amplitude[others].max()


def test_constant_speed_order_spectrum_matches_hz_spectrum():
    ref = 25.0
    x = tone(0.8, 12.0 * ref, phase=0.0)
    spec = order_spectrum(x, FS, ref, revs_per_segment=16)
    assert spec.reference_hz == ref
    k = int(np.argmax(spec.amplitude))
    assert spec.orders[k] == pytest.approx(12.0)
    assert spec.amplitude[k] == pytest.approx(0.8, rel=1e-3)
    hz = amplitude_spectrum(x, FS, nperseg=int(16 * FS / ref)).to_orders(ref)
    assert hz.orders[int(np.argmax(hz.amplitude))] == pytest.approx(12.0)


def test_order_spectrum_rejects_nonpositive_speed():
    with pytest.raises(ValueError):
        order_spectrum(CHIRP, FS_OT, SPEED_HZ - 15.0)


# --------------------------------------------------------------- spectrogram
def test_spectrogram_tracks_frequency_step_and_amplitude():
    x = np.where(T < 2.0, tone(1.0, 500.0), tone(2.0, 1500.0))
    times, freqs, amp = spectrogram(x, FS, nperseg=1000, overlap=0.5)
    assert amp.shape == (freqs.size, times.size)
    assert freqs[1] - freqs[0] == pytest.approx(10.0)
    # segment centres, fully inside the record
    assert times[0] == pytest.approx(0.05) and times[-1] <= T[-1] - 0.05 + 1 / FS
    assert times.size == (N - 1000) // 500 + 1
    peak_f = freqs[np.argmax(amp, axis=0)]
    early, late = times < 1.9, times > 2.1
    assert np.all(peak_f[early] == 500.0) and np.all(peak_f[late] == 1500.0)
    np.testing.assert_allclose(amp.max(axis=0)[early], 1.0, rtol=1e-9)
    np.testing.assert_allclose(amp.max(axis=0)[late], 2.0, rtol=1e-9)


def test_spectrogram_psd_and_two_channels():
    rng = np.random.default_rng(5)
    x = rng.standard_normal((2, N))
    times, freqs, psd = spectrogram(x, FS, nperseg=1024, overlap=0.5, kind='psd')
    assert psd.shape == (2, freqs.size, times.size)
    # Parseval per segment, averaged over segments: within 2 % of the variance
    ms = np.sum(psd, axis=1).mean(axis=-1) * (freqs[1] - freqs[0])
    np.testing.assert_allclose(ms, np.var(x, axis=-1), rtol=0.02)
