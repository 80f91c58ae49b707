"""Spectral estimation for vibration signals (ROS-free).

All quantities are SI inside: time in s, frequency in Hz, acceleration in
m/s^2 (or whatever *signal units* the caller feeds in). Spectra are
single-sided and computed with :mod:`scipy.signal` (Welch averaging,
``ShortTimeFFT``); nothing here re-implements what scipy already does.

Spectrum kinds
--------------
``'amplitude'``
    Peak amplitude of a sinusoid, in signal units. A sinusoid
    ``A*sin(2*pi*f0*t)`` with ``f0`` on a bin centre reads ``A`` at that bin
    (exact for any window; off-bin it reads ``A`` times the window's
    scalloping loss, e.g. up to -1.42 dB for Hann, < 0.01 dB for flattop).
    Computed as ``sqrt(2 * P_spectrum)`` where ``P_spectrum`` is
    ``scipy.signal.welch(..., scaling='spectrum')`` (which already doubles
    the non-DC/non-Nyquist bins), i.e. ``A_k = sqrt(2) * |sum_n w_n x_n
    e^{-2 pi i k n / N}| / sum_n w_n``. DC and the Nyquist bin are not
    doubled by welch and are returned as ``sqrt(P)`` (so DC reads ``|mean|``
    when no detrending is applied).
``'psd'``
    Power spectral density, signal units^2/Hz (units^2/order on an order
    axis): ``welch(..., scaling='density')``. Parseval: ``sum(psd) * df``
    equals the (detrended) mean square, i.e. the variance.
``'asd'``
    Amplitude spectral density ``sqrt(psd)``, units/sqrt(Hz).

Averaging is power (RMS) averaging over Welch segments; ``average='median'``
uses scipy's median. For ``kind='psd'``/``'asd'`` scipy's chi-square median
bias correction is kept (calibrated for noise); for ``kind='amplitude'`` it is
undone so that deterministic tones keep reading ``A``.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from scipy import signal
from scipy.integrate import cumulative_trapezoid
from scipy.interpolate import CubicSpline

from planetary_monitor.docstrings import fill_doc

__all__ = [
    'Spectrum',
    'SPECTRUM_KINDS',
    'AXIS_KINDS',
    'amplitude_spectrum',
    'power_spectral_density',
    'amplitude_spectral_density',
    'order_spectrum',
    'spectrogram',
    'default_nperseg',
    'enbw_bins',
]

SPECTRUM_KINDS = ('amplitude', 'asd', 'psd')
AXIS_KINDS = ('hz', 'order')

WindowSpec = str | tuple | np.ndarray


#: numpydoc fragments of the three Welch spectra (:func:`amplitude_spectrum`,
#: :func:`power_spectral_density`, :func:`amplitude_spectral_density`), see
#: :func:`~planetary_monitor.docstrings.fill_doc`.
_DOC = {
    'welch_parameters': """\
Parameters
----------
x : ndarray
    The signal, ``(n,)`` or ``(channels, n)``, finite.
sample_rate_hz : float
    Sampling rate f_s [Hz].
window : str, tuple or ndarray, optional
    Any ``scipy.signal.get_window`` spec ('hann', 'flattop', 'boxcar', ('kaiser', 8),
    ...). Use 'flattop' for accurate amplitudes of off-bin tones, 'hann' for resolution.
nperseg : int, optional
    Segment length [samples] (default :func:`default_nperseg`); the resolution is
    ``sample_rate_hz / nfft``.
overlap : float, optional
    Segment overlap as a fraction of ``nperseg``, in [0, 1).
average : str, optional
    'mean' (RMS averaging) or 'median'.
nfft : int, optional
    FFT length for zero padding (default ``nperseg``).
detrend : str or bool, optional
    Per-segment detrend passed to welch ('constant' removes DC).
""",
}


@dataclass(frozen=True, eq=False)
class Spectrum:
    """Single-sided spectrum on a uniform frequency (or order) axis.

    Attributes
    ----------
    frequency_hz:
        Axis values, shape ``(n_bins,)``. Hz when ``axis == 'hz'``; when
        ``axis == 'order'`` the same field holds orders (cycles per reference
        revolution) -- use the :attr:`x` / :attr:`orders` aliases for clarity.
    amplitude:
        Spectral values, shape ``(n_bins,)`` or ``(n_channels, n_bins)``;
        units depend on :attr:`kind` (see module docstring).
    kind:
        ``'amplitude'`` | ``'asd'`` | ``'psd'``.
    resolution_hz:
        Bin spacing ``fs / nfft`` in axis units (Hz, or orders when
        ``axis == 'order'``).
    n_averages:
        Number of Welch segments averaged.
    window:
        Window description (as passed to ``scipy.signal.get_window``).
    axis:
        ``'hz'`` or ``'order'``.
    enbw_bins:
        Equivalent noise bandwidth of the window in bins,
        ``N * sum(w^2) / sum(w)^2`` (1.0 boxcar, 1.5 Hann, ~3.77 flattop).
        Used to convert amplitude spectra to mean-square per bin.
    reference_hz:
        Reference shaft frequency used for an order axis (``None`` for a
        computed-order-tracking spectrum with a varying reference, or on a Hz
        axis).
    nperseg, nfft:
        Segment and FFT lengths (samples) of the estimate, if known; used by
        :func:`planetary_monitor.dsp.indicators.peak_near` for window-aware
        interpolation of off-bin tones.

    The arrays are stored as read-only copies; the object is immutable.
    """

    frequency_hz: np.ndarray
    amplitude: np.ndarray
    kind: str
    resolution_hz: float
    n_averages: int
    window: str
    axis: str = 'hz'
    enbw_bins: float = 1.0
    reference_hz: float | None = None
    nperseg: int | None = None
    nfft: int | None = None

    def __post_init__(self) -> None:
        f = np.array(self.frequency_hz, dtype=float)
        a = np.array(self.amplitude, dtype=float)
        if f.ndim != 1:
            raise ValueError('frequency_hz must be 1-D')
        if a.ndim not in (1, 2) or a.shape[-1] != f.shape[0]:
            raise ValueError(f'amplitude shape {a.shape} incompatible with {f.shape[0]} bins')
        if self.kind not in SPECTRUM_KINDS:
            raise ValueError(f'kind must be one of {SPECTRUM_KINDS}, got {self.kind!r}')
        if self.axis not in AXIS_KINDS:
            raise ValueError(f'axis must be one of {AXIS_KINDS}, got {self.axis!r}')
        if not (self.resolution_hz > 0):
            raise ValueError('resolution_hz must be > 0')
        f.setflags(write=False)
        a.setflags(write=False)
        object.__setattr__(self, 'frequency_hz', f)
        object.__setattr__(self, 'amplitude', a)
        object.__setattr__(self, 'resolution_hz', float(self.resolution_hz))
        object.__setattr__(self, 'enbw_bins', float(self.enbw_bins))
        object.__setattr__(self, 'window', str(self.window))

    # ------------------------------------------------------------------ axis
    @property
    def x(self) -> np.ndarray:
        """Axis values in axis units (Hz or orders)."""
        return self.frequency_hz

    @property
    def orders(self) -> np.ndarray:
        """Order axis (only valid when ``axis == 'order'``)."""
        if self.axis != 'order':
            raise ValueError('spectrum is on a Hz axis; use to_orders(reference_hz)')
        return self.frequency_hz

    @property
    def resolution(self) -> float:
        """Bin spacing in axis units (alias of :attr:`resolution_hz`)."""
        return self.resolution_hz

    @property
    def n_bins(self) -> int:
        return int(self.frequency_hz.shape[0])

    @property
    def n_channels(self) -> int:
        """1 for a 1-D spectrum, else the leading dimension."""
        return 1 if self.amplitude.ndim == 1 else int(self.amplitude.shape[0])

    # ------------------------------------------------------------ transforms
    def band(self, f_lo: float, f_hi: float) -> Spectrum:
        """Bins with ``f_lo <= x <= f_hi`` (axis units, inclusive).

        Parameters
        ----------
        f_lo, f_hi : float
            Band edges in axis units (Hz or orders), ``f_lo <= f_hi``.

        Returns
        -------
        Spectrum
            The bins of the band.
        """
        if f_hi < f_lo:
            raise ValueError('f_hi must be >= f_lo')
        mask = (self.frequency_hz >= f_lo) & (self.frequency_hz <= f_hi)
        return replace(
            self, frequency_hz=self.frequency_hz[mask], amplitude=self.amplitude[..., mask]
        )

    def channel(self, index: int) -> Spectrum:
        """1-D spectrum of one channel of a multi-channel spectrum.

        Parameters
        ----------
        index : int
            The channel (0 or -1 for a single-channel spectrum).

        Returns
        -------
        Spectrum
            That channel's spectrum.
        """
        if self.amplitude.ndim == 1:
            if index not in (0, -1):
                raise IndexError('single-channel spectrum')
            return self
        return replace(self, amplitude=self.amplitude[index])

    def to_orders(self, reference_hz: float) -> Spectrum:
        """Re-express a Hz-axis spectrum on an order axis.

        ``order = frequency_hz / reference_hz``. Densities are rescaled so
        that integrals are preserved: ``psd_order = psd_hz * reference_hz``
        (units^2/order), ``asd_order = asd_hz * sqrt(reference_hz)``;
        amplitude spectra are unchanged.

        Parameters
        ----------
        reference_hz : float
            The reference (shaft) frequency f_ref [Hz] of order 1.

        Returns
        -------
        Spectrum
            The same spectrum with ``axis='order'``.
        """
        if self.axis != 'hz':
            raise ValueError('spectrum is already on an order axis')
        ref = float(reference_hz)
        if not (ref > 0 and np.isfinite(ref)):
            raise ValueError('reference_hz must be finite and > 0')
        if self.kind == 'psd':
            amp = self.amplitude * ref
        elif self.kind == 'asd':
            amp = self.amplitude * np.sqrt(ref)
        else:
            amp = self.amplitude
        return replace(
            self,
            frequency_hz=self.frequency_hz / ref,
            amplitude=amp,
            resolution_hz=self.resolution_hz / ref,
            axis='order',
            reference_hz=ref,
        )

    def bin_mean_square(self) -> np.ndarray:
        """Mean-square (units^2) attributed to each bin.

        * ``psd``: ``psd * df``
        * ``asd``: ``asd**2 * df``
        * ``amplitude``: ``A**2 / (2 * enbw_bins)`` (a DC bin at x == 0:
          ``A**2 / enbw_bins``), so that summing over the main lobe of a
          sinusoid of amplitude ``A`` gives its mean square ``A**2 / 2``.

        Summing over all bins approximates the signal's mean square
        (Parseval).
        """
        if self.kind == 'psd':
            return self.amplitude * self.resolution_hz
        if self.kind == 'asd':
            return self.amplitude**2 * self.resolution_hz
        factor = np.where(self.frequency_hz == 0.0, 1.0, 0.5) / self.enbw_bins
        return self.amplitude**2 * factor


# ---------------------------------------------------------------------------
# helpers
# ---------------------------------------------------------------------------
def default_nperseg(n_samples: int) -> int:
    """Default Welch segment length for ``n_samples`` samples.

    The largest power of two ``<= n_samples / 4`` (giving about 7 segments at
    50 % overlap), but at least 256 and never more than ``n_samples``.

    Parameters
    ----------
    n_samples : int
        Record length [samples], >= 1.

    Returns
    -------
    int
        Segment length [samples].
    """
    n = int(n_samples)
    if n < 1:
        raise ValueError('need at least one sample')
    if n < 4:
        return n
    p2 = 1 << int(np.floor(np.log2(n / 4.0)))
    return int(min(n, max(256, p2)))


def enbw_bins(window: WindowSpec, nperseg: int) -> float:
    """Equivalent noise bandwidth in bins, ``N sum(w^2) / (sum w)^2``.

    Uses the periodic (DFT-even) window, as ``scipy.signal.welch`` does.

    Parameters
    ----------
    window : str, tuple or ndarray
        Any ``scipy.signal.get_window`` spec, or the window itself.
    nperseg : int
        Window length [samples].

    Returns
    -------
    float
        ENBW [bins] (1.5 for Hann, 1 for the boxcar).
    """
    w = _window_array(window, nperseg)
    return float(nperseg * np.sum(w**2) / np.sum(w) ** 2)


def _window_array(window: WindowSpec, nperseg: int) -> np.ndarray:
    if isinstance(window, np.ndarray):
        if window.shape != (nperseg,):
            raise ValueError('window array length must equal nperseg')
        return window.astype(float)
    return signal.get_window(window, nperseg, fftbins=True)


def _window_name(window: WindowSpec) -> str:
    if isinstance(window, np.ndarray):
        return 'custom'
    return str(window)


def _as_signal(x: np.ndarray) -> np.ndarray:
    arr = np.asarray(x, dtype=float)
    if arr.ndim not in (1, 2):
        raise ValueError('x must be 1-D (samples) or 2-D (channels x samples)')
    if arr.shape[-1] < 2:
        raise ValueError('x needs at least 2 samples')
    if not np.all(np.isfinite(arr)):
        raise ValueError('x contains NaN/inf; screen it with data_quality.assess_samples first')
    return arr


def _median_bias(n: int) -> float:
    """Bias of the median of ``n`` chi^2_2 variates relative to their mean.

    Same expression scipy.signal.welch divides by for ``average='median'``.
    """
    ii_2 = 2 * np.arange(1.0, (n - 1) // 2 + 1)
    return float(1 + np.sum(1.0 / (ii_2 + 1) - 1.0 / ii_2))


def _welch(
    x: np.ndarray,
    sample_rate_hz: float,
    kind: str,
    window: WindowSpec,
    nperseg: int | None,
    overlap: float,
    average: str,
    nfft: int | None,
    detrend: str | bool,
    axis: str,
    reference_hz: float | None = None,
) -> Spectrum:
    if kind not in SPECTRUM_KINDS:
        raise ValueError(f'kind must be one of {SPECTRUM_KINDS}')
    fs = float(sample_rate_hz)
    if not (fs > 0 and np.isfinite(fs)):
        raise ValueError('sample_rate_hz must be finite and > 0')
    if not (0.0 <= overlap < 1.0):
        raise ValueError('overlap must be in [0, 1)')
    if average not in ('mean', 'median'):
        raise ValueError("average must be 'mean' or 'median'")
    n = x.shape[-1]
    seg = default_nperseg(n) if nperseg is None else int(nperseg)
    if not (1 < seg <= n):
        raise ValueError(f'nperseg={seg} must be in (1, n_samples={n}]')
    noverlap = int(round(overlap * seg))
    noverlap = min(noverlap, seg - 1)
    nfft_eff = seg if nfft is None else int(nfft)
    if nfft_eff < seg:
        raise ValueError('nfft must be >= nperseg')
    win = _window_array(window, seg) if isinstance(window, np.ndarray) else window
    scaling = 'density' if kind in ('psd', 'asd') else 'spectrum'
    f, p = signal.welch(
        x,
        fs=fs,
        window=win,
        nperseg=seg,
        noverlap=noverlap,
        nfft=nfft_eff,
        detrend=detrend,
        return_onesided=True,
        scaling=scaling,
        axis=-1,
        average=average,
    )
    step = seg - noverlap
    n_avg = (n - seg) // step + 1
    if kind == 'psd':
        values = p
    elif kind == 'asd':
        values = np.sqrt(p)
    else:
        if average == 'median' and n_avg > 1:
            p = p * _median_bias(n_avg)  # undo noise calibration for tones
        doubled = np.full(f.shape, 2.0)
        doubled[0] = 1.0
        if nfft_eff % 2 == 0:
            doubled[-1] = 1.0
        values = np.sqrt(p * doubled)
    return Spectrum(
        frequency_hz=f,
        amplitude=values,
        kind=kind,
        resolution_hz=fs / nfft_eff,
        n_averages=int(n_avg),
        window=_window_name(window),
        axis=axis,
        enbw_bins=enbw_bins(window, seg),
        reference_hz=reference_hz,
        nperseg=seg,
        nfft=nfft_eff,
    )


# ---------------------------------------------------------------------------
# public spectra
# ---------------------------------------------------------------------------
@fill_doc(_DOC)
def amplitude_spectrum(
    x: np.ndarray,
    sample_rate_hz: float,
    window: WindowSpec = 'hann',
    nperseg: int | None = None,
    overlap: float = 0.5,
    average: str = 'mean',
    *,
    nfft: int | None = None,
    detrend: str | bool = 'constant',
) -> Spectrum:
    """Averaged single-sided peak-amplitude spectrum (signal units).

    ``A_k = sqrt(2 * P_k)`` with ``P_k`` from ``scipy.signal.welch(...,
    scaling='spectrum')``; a sinusoid of amplitude ``A`` centred on a bin
    reads ``A``. ``x`` is 1-D ``(n,)`` or 2-D ``(channels, n)``; the result's
    ``amplitude`` is ``(bins,)`` or ``(channels, bins)``.

    {welch_parameters}

    Returns
    -------
    Spectrum
        ``kind='amplitude'``, ``axis='hz'``.

    Raises
    ------
    ValueError
        For non-finite input or bad segment parameters.
    """
    arr = _as_signal(x)
    return _welch(
        arr, sample_rate_hz, 'amplitude', window, nperseg, overlap, average, nfft, detrend, 'hz'
    )


@fill_doc(_DOC)
def power_spectral_density(
    x: np.ndarray,
    sample_rate_hz: float,
    window: WindowSpec = 'hann',
    nperseg: int | None = None,
    overlap: float = 0.5,
    average: str = 'mean',
    *,
    nfft: int | None = None,
    detrend: str | bool = 'constant',
) -> Spectrum:
    """Welch PSD, units^2/Hz (``scaling='density'``).

    ``PSD_k = 2 |sum_n w_n x_n e^{-2 pi i k n / N}|^2 / (fs sum_n w_n^2)``
    averaged over segments, so ``sum(PSD) * df ~= var(x)`` (Parseval).
    Same parameters and shapes as :func:`amplitude_spectrum`.

    {welch_parameters}

    Returns
    -------
    Spectrum
        ``kind='psd'`` [units^2/Hz].
    """
    arr = _as_signal(x)
    return _welch(
        arr, sample_rate_hz, 'psd', window, nperseg, overlap, average, nfft, detrend, 'hz'
    )


@fill_doc(_DOC)
def amplitude_spectral_density(
    x: np.ndarray,
    sample_rate_hz: float,
    window: WindowSpec = 'hann',
    nperseg: int | None = None,
    overlap: float = 0.5,
    average: str = 'mean',
    *,
    nfft: int | None = None,
    detrend: str | bool = 'constant',
) -> Spectrum:
    """ASD = ``sqrt(PSD)``, units/sqrt(Hz). See :func:`power_spectral_density`.

    {welch_parameters}

    Returns
    -------
    Spectrum
        ``kind='asd'`` [units/sqrt(Hz)].
    """
    arr = _as_signal(x)
    return _welch(
        arr, sample_rate_hz, 'asd', window, nperseg, overlap, average, nfft, detrend, 'hz'
    )


def _speed_on_grid(
    speed_hz: float | np.ndarray,
    times_s: np.ndarray | None,
    t: np.ndarray,
) -> np.ndarray:
    if np.ndim(speed_hz) == 0:
        speed = np.full(t.shape, float(speed_hz))
    else:
        sp = np.asarray(speed_hz, dtype=float)
        if sp.ndim != 1:
            raise ValueError('speed_hz must be a scalar or 1-D array')
        if times_s is None:
            if sp.shape[0] != t.shape[0]:
                raise ValueError('speed_hz without times_s must have one value per sample')
            speed = sp
        else:
            ts = np.asarray(times_s, dtype=float)
            if ts.shape != sp.shape:
                raise ValueError('times_s and speed_hz must have the same shape')
            if ts.shape[0] < 1 or np.any(np.diff(ts) <= 0):
                raise ValueError('times_s must be strictly increasing')
            speed = np.interp(t, ts, sp)  # held constant outside [ts0, ts-1]
    if not np.all(np.isfinite(speed)) or np.any(speed <= 0):
        raise ValueError('reference speed must be finite and > 0 over the record')
    return speed


def order_spectrum(
    x: np.ndarray,
    sample_rate_hz: float,
    speed_hz: float | np.ndarray,
    times_s: np.ndarray | None = None,
    *,
    samples_per_rev: int | None = None,
    revs_per_segment: float | None = None,
    overlap: float = 0.5,
    window: WindowSpec = 'hann',
    kind: str = 'amplitude',
    average: str = 'mean',
    max_order: float | None = None,
    start_time_s: float = 0.0,
    antialias: bool = True,
    detrend: str | bool = 'constant',
) -> Spectrum:
    """Computed order tracking: resample uniformly in shaft angle, then Welch.

    Steps:

    1. Sample times ``t_n = start_time_s + n / fs``. The reference speed
       (rev/s = Hz) is a constant, one value per sample, or a profile
       ``(times_s, speed_hz)`` linearly interpolated onto ``t_n`` (held
       constant outside its span). It must be > 0.
    2. Shaft angle in revolutions ``theta(t) = integral speed dt``
       (``scipy.integrate.cumulative_trapezoid``).
    3. Anti-aliasing: the angular sampling corresponds, at time ``t``, to
       ``samples_per_rev * speed(t)`` samples/s. If its minimum over the
       record is below ``fs``, the signal is low-passed (Butterworth order
       10, zero-phase ``sosfiltfilt``) at ``0.7 * samples_per_rev *
       min(speed) / 2`` Hz before resampling. Orders whose frequency stays
       below that cutoff at all speeds are unaffected.
    4. Times of uniform angles ``theta_k = k / samples_per_rev`` by inverting
       ``theta(t)`` (``np.interp``), signal values there by a cubic spline.
    5. Welch spectrum of the angle-domain signal with "sample rate"
       ``samples_per_rev``, so the axis is in orders (cycles per reference
       revolution); resolution ``1 / revs_per_segment`` orders.

    Parameters
    ----------
    x : ndarray
        The signal, ``(n,)`` or ``(channels, n)``, finite.
    sample_rate_hz : float
        Sampling rate f_s [Hz].
    speed_hz : float or ndarray
        Reference shaft speed [rev/s = Hz], > 0: a constant, one value per sample, or a
        profile sampled at ``times_s``.
    times_s : ndarray, optional
        Times [s] of a ``speed_hz`` profile, strictly increasing.
    samples_per_rev : int, optional
        Angular sampling; default the smallest power of two with
        ``samples_per_rev * min(speed) >= fs`` (no information lost, no filtering needed)
        or, if ``max_order`` is given and this is smaller, the smallest power of two
        ``>= 4 * max_order * max(speed) / min(speed)`` (keeps ``max_order`` well inside the
        filter passband).
    revs_per_segment : float, optional
        Welch segment length [revolutions] (default :func:`default_nperseg` applied to the
        resampled length).
    overlap : float, optional
        Segment overlap as a fraction, in [0, 1).
    window : str, tuple or ndarray, optional
        Any ``scipy.signal.get_window`` spec.
    kind : str, optional
        'amplitude' (signal units), 'asd' (units/sqrt(order)) or 'psd' (units^2/order).
    average : str, optional
        'mean' or 'median'.
    max_order : float, optional
        Truncate the returned axis to orders <= max_order.
    start_time_s : float, optional
        Time of the first sample [s] (the clock of ``times_s``).
    antialias : bool, optional
        Low-pass before resampling when the angular sampling is below f_s (step 3).
    detrend : str or bool, optional
        Per-segment detrend passed to welch.

    Returns
    -------
    Spectrum
        ``axis='order'``; ``reference_hz`` is the speed for a constant ``speed_hz``, else
        None.
    """
    arr = _as_signal(x)
    fs = float(sample_rate_hz)
    if not (fs > 0 and np.isfinite(fs)):
        raise ValueError('sample_rate_hz must be finite and > 0')
    n = arr.shape[-1]
    t = float(start_time_s) + np.arange(n) / fs
    speed = _speed_on_grid(speed_hz, times_s, t)
    theta_rev = cumulative_trapezoid(speed, t, initial=0.0)

    min_speed = float(np.min(speed))
    max_speed = float(np.max(speed))
    if samples_per_rev is None:
        # lossless: angular sample rate >= fs everywhere (no filtering needed)
        spr = int(2 ** int(np.ceil(np.log2(fs / min_speed))))
        if max_order is not None:
            # enough for max_order at max speed to sit at <= 0.7 x the
            # anti-alias cutoff (0.35 * spr * min_speed)
            need = 4.0 * float(max_order) * max_speed / min_speed
            spr = min(spr, int(2 ** int(np.ceil(np.log2(max(need, 4.0))))))
    else:
        spr = int(samples_per_rev)
    if spr < 4:
        raise ValueError('samples_per_rev must be >= 4')

    sig = arr
    angular_rate_min_hz = spr * min_speed
    if antialias and angular_rate_min_hz < fs:
        cutoff_hz = 0.7 * angular_rate_min_hz / 2.0
        sos = signal.butter(10, cutoff_hz, btype='lowpass', fs=fs, output='sos')
        sig = signal.sosfiltfilt(sos, sig, axis=-1)

    n_theta = int(np.floor(theta_rev[-1] * spr)) + 1
    if n_theta < 8:
        raise ValueError('record covers too few shaft revolutions')
    theta_k = np.arange(n_theta) / spr
    t_k = np.interp(theta_k, theta_rev, t)
    resampled = CubicSpline(t, sig, axis=-1)(t_k)

    # A segment can be at most the resampled record (rounding of the revolutions can ask for
    # one sample more).
    nperseg = (
        None if revs_per_segment is None else min(int(round(revs_per_segment * spr)), n_theta)
    )
    ref = min_speed if np.ndim(speed_hz) == 0 else None
    spec = _welch(
        resampled,
        float(spr),
        kind,
        window,
        nperseg,
        overlap,
        average,
        None,
        detrend,
        'order',
        reference_hz=ref,
    )
    if max_order is not None:
        spec = spec.band(0.0, float(max_order))
    return spec


def spectrogram(
    x: np.ndarray,
    sample_rate_hz: float,
    nperseg: int = 256,
    overlap: float = 0.5,
    window: WindowSpec = 'hann',
    *,
    kind: str = 'amplitude',
    detrend: str | None = 'constant',
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Short-time spectrum via ``scipy.signal.ShortTimeFFT``.

    Only segments lying entirely inside the record are returned (no edge
    padding). Returns ``(times_s, frequency_hz, values)`` where ``times_s``
    are segment centres relative to the first sample, and ``values`` has
    shape ``(bins, segments)`` (1-D input) or ``(channels, bins, segments)``.

    ``kind='amplitude'``: peak amplitude per segment, same calibration as
    :func:`amplitude_spectrum` (``2 |X_k| / sum w`` except DC/Nyquist).
    ``kind='psd'``: units^2/Hz (``ShortTimeFFT`` 'psd' scaling, one-sided
    doubled).

    Parameters
    ----------
    x : ndarray
        The signal, ``(n,)`` or ``(channels, n)``, finite.
    sample_rate_hz : float
        Sampling rate f_s [Hz].
    nperseg : int, optional
        Segment length [samples], in (1, n].
    overlap : float, optional
        Segment overlap as a fraction, in [0, 1).
    window : str, tuple or ndarray, optional
        Any ``scipy.signal.get_window`` spec.
    kind : str, optional
        'amplitude' or 'psd'.
    detrend : str, optional
        Per-segment detrend ('constant' removes DC; None: none).

    Returns
    -------
    tuple of ndarray
        ``(times_s, frequency_hz, values)``.
    """
    arr = _as_signal(x)
    fs = float(sample_rate_hz)
    n = arr.shape[-1]
    seg = int(nperseg)
    if not (1 < seg <= n):
        raise ValueError(f'nperseg={seg} must be in (1, n_samples={n}]')
    if not (0.0 <= overlap < 1.0):
        raise ValueError('overlap must be in [0, 1)')
    noverlap = min(int(round(overlap * seg)), seg - 1)
    win = _window_array(window, seg)
    hop = seg - noverlap
    if kind == 'amplitude':
        sft = signal.ShortTimeFFT(win, hop, fs, fft_mode='onesided', scale_to='magnitude')
    elif kind == 'psd':
        sft = signal.ShortTimeFFT(win, hop, fs, fft_mode='onesided2X', scale_to='psd')
    else:
        raise ValueError("kind must be 'amplitude' or 'psd'")
    # slice p covers samples [p*hop - m_mid, p*hop - m_mid + seg); keep the
    # slices lying entirely inside [0, n).
    m_mid = sft.m_num_mid
    p0 = -(-m_mid // hop)
    p1 = (n - seg + m_mid) // hop + 1
    if p1 <= p0:
        raise ValueError('record too short for one full segment on the hop grid')
    stft = sft.stft_detrend(arr, detrend, p0=p0, p1=p1, axis=-1)
    freqs = sft.f
    if kind == 'amplitude':
        factor = np.full(freqs.shape, 2.0)
        factor[0] = 1.0
        if seg % 2 == 0:
            factor[-1] = 1.0
        values = np.abs(stft) * factor[:, None]
    else:
        values = np.abs(stft) ** 2
    times = sft.t(n, p0, p1)
    return times, freqs, values
