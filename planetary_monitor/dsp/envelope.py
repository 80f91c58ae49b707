"""Envelope (demodulation) spectrum of a band around the mesh frequency (ROS-free).

A local tooth fault modulates the mesh vibration once per contact of the faulty tooth;
band-passing around the mesh frequency and taking the envelope turns that modulation into
lines at the fault frequency and its harmonics (McFadden 1986, "Detecting fatigue cracks in
gears by amplitude and phase demodulation of the meshing vibration", J. Vib. Acoust. 108;
Randall 2011, *Vibration-based Condition Monitoring*, ch. 5).

``E(t) = |x_bp(t) + j H{x_bp}(t)|``, ``x_bp``: the signal band-passed to ``f_c +- B``
(zero-phase Butterworth), ``H``: Hilbert transform; the envelope spectrum is the amplitude
spectrum (:func:`~planetary_monitor.dsp.spectrum.amplitude_spectrum`) of ``E - mean(E)``.
For ``x = A (1 + m cos 2 pi f_a t) cos 2 pi f_c t`` with ``f_a < B`` the envelope is
``A (1 + m cos 2 pi f_a t)``: one line of amplitude ``A m`` at ``f_a``.
"""

from __future__ import annotations

import numpy as np
from scipy import signal

from planetary_monitor.dsp.spectrum import Spectrum, amplitude_spectrum
from planetary_monitor.dsp.tsa import TSAError

__all__ = ['envelope', 'envelope_spectrum']


def envelope(
    x: np.ndarray, sample_rate_hz: float, centre_hz: float, halfwidth_hz: float, order: int = 4
) -> np.ndarray:
    """Envelope of ``x`` in the band ``centre_hz +- halfwidth_hz`` [signal units].

    Parameters
    ----------
    x : ndarray
        Finite 1-D record [signal units].
    sample_rate_hz, centre_hz, halfwidth_hz : float
        Sampling rate and band [Hz]; the band must lie within (0, fs / 2).
    order : int
        Butterworth order of the band-pass (applied forward and backward).
    """
    arr = np.asarray(x, dtype=float)
    fs = float(sample_rate_hz)
    lo, hi = centre_hz - halfwidth_hz, centre_hz + halfwidth_hz
    if not (0 < lo < hi < fs / 2):
        raise TSAError(
            f'envelope: the band {lo:.4g}-{hi:.4g} Hz must lie within (0, {fs / 2:.4g}) Hz'
        )
    if arr.ndim != 1 or arr.size < 64 or not np.all(np.isfinite(arr)):
        raise TSAError('envelope: need a finite 1-D record of at least 64 samples')
    sos = signal.butter(order, [lo, hi], btype='bandpass', fs=fs, output='sos')
    return np.abs(signal.hilbert(signal.sosfiltfilt(sos, arr)))


def envelope_spectrum(
    x: np.ndarray,
    sample_rate_hz: float,
    centre_hz: float,
    halfwidth_hz: float,
    *,
    nperseg: int | None = None,
    window: str = 'hann',
    env: np.ndarray | None = None,
) -> Spectrum:
    """Amplitude spectrum [signal units] of the envelope of the band ``centre +- halfwidth``.

    Lines at ``f < halfwidth_hz`` are the modulation frequencies of the band's content
    (fault frequencies for a mesh band that holds their sidebands). ``nperseg`` defaults
    to the whole record (one segment, finest resolution).

    Parameters
    ----------
    x : ndarray
        The signal, 1-D.
    sample_rate_hz : float
        Sample rate f_s [Hz].
    centre_hz : float
        Centre of the demodulated band [Hz] (e.g. a mesh harmonic).
    halfwidth_hz : float
        Half-width of the band [Hz].
    nperseg : int, optional
        Segment length of the envelope's spectrum [samples]; default the whole record.
    window : str, optional
        Spectral window (any ``scipy.signal.get_window`` name).
    env : ndarray, optional
        ``envelope(x, sample_rate_hz, centre_hz, halfwidth_hz)`` when the caller has it
        already (it is not computed again) [signal units].

    Returns
    -------
    Spectrum
        Amplitude spectrum of the envelope minus its mean [signal units].
    """
    e = envelope(x, sample_rate_hz, centre_hz, halfwidth_hz) if env is None else env
    n = e.size if nperseg is None else int(nperseg)
    return amplitude_spectrum(e - e.mean(), sample_rate_hz, window=window, nperseg=n)
