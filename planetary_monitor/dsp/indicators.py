"""Condition indicators and spectral line matching (ROS-free).

Spectral functions take a 1-D :class:`~planetary_monitor.dsp.spectrum.Spectrum`
(use ``Spectrum.channel(i)`` for multi-channel spectra) and plain expected
frequencies in the spectrum's axis units (Hz, or orders for an order
spectrum), so this module does not depend on the gear model.

Conventions
-----------
* Tolerances/halfwidths are absolute, in axis units.
* Default peak search tolerance: ``max(3 * resolution, rel_tolerance * |f|)``
  (``rel_tolerance`` defaults to 0).
* Default line halfwidth ("main lobe") for energy and noise-floor exclusion:
  ``(1.5 * enbw_bins + 1) * resolution`` -- 3.25 bins Hann, 2.5 bins boxcar,
  ~6.7 bins flattop.
* SNR / prominence is in dB of *power*: ``20 log10(peak / floor)`` for
  amplitude and ASD spectra, ``10 log10(peak / floor)`` for PSD.
* Time-domain indicators ignore non-finite samples (NaN, +-inf): they are
  computed on the finite samples only, and return NaN when there are none
  (kurtosis: fewer than 2 finite samples or zero variance).
"""

from __future__ import annotations

import ast
import warnings
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy import interpolate, ndimage, optimize, signal, stats

from planetary_monitor.docstrings import fill_doc
from planetary_monitor.dsp.spectrum import Spectrum

__all__ = [
    'Peak',
    'LineMatch',
    'default_tolerance',
    'default_halfwidth',
    'peak_near',
    'noise_floor',
    'match_lines',
    'line_energies',
    'noise_energies',
    'rms',
    'peak',
    'peak_to_peak',
    'crest_factor',
    'kurtosis',
]


# ---------------------------------------------------------------------------
# results
# ---------------------------------------------------------------------------
@dataclass(frozen=True)
class Peak:
    """Result of :func:`peak_near` (axis units; amplitude in spectrum units).

    ``frequency``/``amplitude`` are interpolated from the three bins around
    the maximum (window-aware, see ``_interpolate``; exact for an isolated
    stationary tone); ``bin_frequency``/``bin_amplitude`` are the raw
    maximum bin. ``found`` is True when the search window holds a
    local maximum (not a slope running into the window edge) whose SNR over
    the local median floor is ``>= min_snr_db``.

    Attributes
    ----------
    target : float
        The frequency searched around [axis units: Hz, or orders].
    tolerance : float
        Half-width of the search window [axis units].
    frequency : float
        Interpolated peak frequency [axis units]; NaN when no bin is in the window.
    amplitude : float
        Interpolated peak value [spectrum units: signal units, units/sqrt(Hz) or
        units^2/Hz].
    index : int
        Bin of the maximum, -1 when no bin is in the window.
    bin_frequency : float
        Frequency of that bin [axis units].
    bin_amplitude : float
        Value of that bin [spectrum units].
    floor : float
        Local noise floor, :func:`noise_floor` around the bin [spectrum units].
    snr_db : float
        Peak over floor [dB of power]; inf on a zero floor, NaN when undefined.
    found : bool
        A local maximum with ``snr_db >= min_snr_db``.
    """

    target: float
    tolerance: float
    frequency: float
    amplitude: float
    index: int
    bin_frequency: float
    bin_amplitude: float
    floor: float
    snr_db: float
    found: bool


@dataclass(frozen=True)
class LineMatch:
    """One expected line vs. the spectrum (see :func:`match_lines`).

    ``deviation = measured - expected`` (signed, axis units),
    ``relative_deviation = deviation / expected``.

    Attributes
    ----------
    label : str
        The line's name (e.g. ``'mesh_h1'``).
    expected : float
        Expected frequency [axis units: Hz, or orders].
    measured : float
        Interpolated frequency of the largest bin in the search window [axis units];
        NaN when the window is outside the spectrum.
    deviation : float
        ``measured - expected`` [axis units].
    relative_deviation : float
        ``deviation / expected`` [-]; NaN for ``expected == 0``.
    amplitude : float
        Interpolated peak value [spectrum units].
    snr_db : float
        Peak over the local median floor [dB of power].
    matched : bool
        A local maximum in the window with ``snr_db >= min_snr_db``.
    """

    label: str
    expected: float
    measured: float
    deviation: float
    relative_deviation: float
    amplitude: float
    snr_db: float
    matched: bool


# ---------------------------------------------------------------------------
# helpers
# ---------------------------------------------------------------------------
def _check_1d(spectrum: Spectrum) -> None:
    if spectrum.amplitude.ndim != 1:
        raise ValueError('multi-channel spectrum: select one channel with spectrum.channel(i)')


def _db(ratio: float | np.ndarray, kind: str) -> float | np.ndarray:
    factor = 10.0 if kind == 'psd' else 20.0
    with np.errstate(divide='ignore', invalid='ignore'):
        return factor * np.log10(ratio)


def default_tolerance(spectrum: Spectrum, frequency: float, rel_tolerance: float = 0.0) -> float:
    """Default peak-search half-width, ``max(3 * df, rel_tolerance * |f|)``.

    Parameters
    ----------
    spectrum : Spectrum
        The spectrum searched; ``df`` is its ``resolution_hz`` [axis units].
    frequency : float
        The frequency ``f`` searched around [axis units: Hz, or orders].
    rel_tolerance : float, optional
        Tolerance as a fraction of ``|f|`` [-]; 0 (the default) gives three bins.

    Returns
    -------
    float
        The half-width [axis units].
    """
    return float(max(3.0 * spectrum.resolution_hz, rel_tolerance * abs(float(frequency))))


def default_halfwidth(spectrum: Spectrum) -> float:
    """Main-lobe half-width of a line, ``(1.5 * ENBW + 1) * df``.

    ``ENBW`` is the window's equivalent noise bandwidth in bins (1.5 for Hann, so 3.25
    bins; 1.0 boxcar, 2.5 bins; ~3.77 flattop, ~6.7 bins) and ``df`` the bin spacing.

    Parameters
    ----------
    spectrum : Spectrum
        The spectrum (its ``enbw_bins`` and ``resolution_hz``).

    Returns
    -------
    float
        The half-width [axis units: Hz, or orders].
    """
    return float((1.5 * spectrum.enbw_bins + 1.0) * spectrum.resolution_hz)


def _log_parabolic(values: np.ndarray, k: int) -> tuple[float, float]:
    """Quadratic interpolation on log values of bins k-1, k, k+1.

    With ``a, b, c = log(v[k-1]), log(v[k]), log(v[k+1])``:
    ``p = 0.5 (a - c) / (a - 2b + c)`` (bins, clipped to +-0.5),
    ``peak = exp(b - 0.25 (a - c) p)``. Returns ``(p, peak)``; falls back
    to ``(0, v[k])`` at the edges, for zero neighbours or a non-maximum.
    """
    n = values.shape[0]
    b = values[k]
    if k <= 0 or k >= n - 1 or b <= 0:
        return 0.0, float(b)
    nb = values[k - 1 : k + 2]
    if np.any(nb <= 0):
        return 0.0, float(b)
    la, lb, lc = np.log(nb)
    denom = la - 2.0 * lb + lc
    if denom >= 0:
        return 0.0, float(b)
    p = float(np.clip(0.5 * (la - lc) / denom, -0.5, 0.5))
    return p, float(np.exp(lb - 0.25 * (la - lc) * p))


@lru_cache(maxsize=32)
def _window_for(window: str, nperseg: int) -> np.ndarray | None:
    """Rebuild the (periodic) analysis window from its stored description."""
    try:
        spec = ast.literal_eval(window)
    except (ValueError, SyntaxError):
        spec = window
    try:
        w = signal.get_window(spec, nperseg, fftbins=True)
    except (ValueError, TypeError):
        return None
    w.setflags(write=False)
    return w


_KERNEL_OVERSAMPLE = 64


#: Window length used to tabulate the kernel. In units of bins the kernel of an N-point
#: window converges as N grows (the difference is O(1/N^2)); tabulating at most this many
#: points keeps the FFT small and its length a power of two whatever nperseg is.
_KERNEL_MAX_POINTS = 2048


@lru_cache(maxsize=16)
def _kernel_table(window: str, nperseg: int) -> interpolate.CubicSpline | None:
    """``W(d)`` tabulated once per window shape: the zero-padded FFT of the window
    (``_KERNEL_OVERSAMPLE`` points per bin, ``|d| <= 2`` bins), cubic-spline interpolated."""
    n = nperseg if nperseg <= _KERNEL_MAX_POINTS else _KERNEL_MAX_POINTS
    w = _window_for(window, n)
    if w is None:
        return None
    n_points = 2 * _KERNEL_OVERSAMPLE + 2
    values = np.abs(np.fft.rfft(w, _KERNEL_OVERSAMPLE * n)[:n_points]) / np.sum(w)
    return interpolate.CubicSpline(np.arange(n_points) / _KERNEL_OVERSAMPLE, values)


def _kernel_key(nperseg: int) -> int:
    """Cache key of the table for an nperseg (all long windows share one table)."""
    return nperseg if nperseg <= _KERNEL_MAX_POINTS else _KERNEL_MAX_POINTS


def _kernel(table: interpolate.CubicSpline, d: np.ndarray) -> np.ndarray:
    """``W(d) = |sum_n w_n exp(-2 pi i d n / N)| / sum_n w_n`` (d in N-bins, even in d)."""
    return table(np.abs(d))


def _window_aware(
    mag: np.ndarray, k: int, w: interpolate.CubicSpline, nperseg: int, nfft: int
) -> tuple[float, float]:
    """Offset ``u`` (FFT bins, ``|u| <= 0.5``) and amplitude of a tone at
    bin ``k + u`` from the three bins around the peak.

    For a tone at ``k + u`` the bins read ``A W(s(1+u)), A W(s u),
    A W(s(1-u))`` with ``s = nperseg / nfft``; ``u`` solves
    ``(W(s(1-u)) - W(s(1+u))) / W(s u) = (v[k+1] - v[k-1]) / v[k]``
    (``scipy.optimize.brentq``) and ``A = v[k] / W(s u)``. Exact for an
    isolated stationary tone (up to leakage from other components).
    """
    s = nperseg / nfft
    target = (mag[k + 1] - mag[k - 1]) / mag[k]

    def rho(u: float) -> float:
        w0, wp, wm = _kernel(w, s * np.array([u, 1.0 - u, 1.0 + u]))
        return (wp - wm) / w0 - target

    lo, hi = rho(-0.5), rho(0.5)
    if lo >= 0:
        u = -0.5
    elif hi <= 0:
        u = 0.5
    else:
        u = optimize.brentq(rho, -0.5, 0.5, xtol=1e-12)
    return u, float(mag[k] / _kernel(w, np.array([s * u]))[0])


def _interpolate(spectrum: Spectrum, k: int) -> tuple[float, float]:
    """Refined ``(frequency offset in axis units, peak value)`` around bin k.

    Window-aware (:func:`_window_aware`) when the spectrum records
    ``nperseg``/``nfft`` and a ``scipy.signal.get_window`` window. PSD values
    are square-rooted for the fit and squared back. Otherwise (custom window)
    :func:`_log_parabolic`.
    """
    vals = spectrum.amplitude
    psd = spectrum.kind == 'psd'
    mag = np.sqrt(np.maximum(vals, 0.0)) if psd else vals
    n = mag.shape[0]
    w = None
    if spectrum.nperseg and spectrum.nfft and spectrum.window != 'custom':
        w = _kernel_table(spectrum.window, _kernel_key(int(spectrum.nperseg)))
    if w is None or k <= 0 or k >= n - 1 or mag[k] <= 0:
        p, a = _log_parabolic(mag, k)
    else:
        p, a = _window_aware(mag, k, w, int(spectrum.nperseg), int(spectrum.nfft))
    return p * spectrum.resolution_hz, (a * a if psd else a)


# ---------------------------------------------------------------------------
# spectral indicators
# ---------------------------------------------------------------------------
def noise_floor(
    spectrum: Spectrum,
    frequency: float,
    halfwidth: float | None = None,
    exclude: float | None = None,
) -> float:
    """Robust local noise floor: median of the bins with
    ``exclude < |x - frequency| <= halfwidth``.

    Defaults: ``halfwidth = 25 * resolution``, ``exclude =``
    :func:`default_halfwidth` (the line's own main lobe). Median of the
    spectrum values in their own units (amplitude, ASD or PSD). Returns NaN
    if no bin qualifies.

    Parameters
    ----------
    spectrum : Spectrum
        A 1-D spectrum (amplitude, ASD or PSD; Hz or order axis).
    frequency : float
        Centre of the neighbourhood [axis units: Hz, or orders].
    halfwidth : float, optional
        Outer half-width of the neighbourhood [axis units] (default 25 bins).
    exclude : float, optional
        Inner half-width left out, the line itself [axis units] (default
        :func:`default_halfwidth`).

    Returns
    -------
    float
        The median [spectrum units], NaN when no bin qualifies.

    Raises
    ------
    ValueError
        For a multi-channel spectrum.
    """
    _check_1d(spectrum)
    hw = 25.0 * spectrum.resolution_hz if halfwidth is None else float(halfwidth)
    ex = default_halfwidth(spectrum) if exclude is None else float(exclude)
    dist = np.abs(spectrum.frequency_hz - float(frequency))
    sel = (dist <= hw) & (dist > ex)
    if not np.any(sel):
        return float('nan')
    return float(np.median(spectrum.amplitude[sel]))


def peak_near(
    spectrum: Spectrum,
    frequency: float,
    tolerance: float | None = None,
    *,
    rel_tolerance: float = 0.0,
    min_snr_db: float = 0.0,
    floor_halfwidth: float | None = None,
) -> Peak:
    """Largest bin within ``frequency +- tolerance``, refined by interpolation.

    Tolerance default :func:`default_tolerance`. SNR (dB of power) is the
    interpolated peak over :func:`noise_floor` around the found bin,
    ``20 log10(peak / floor)`` for amplitude and ASD spectra, ``10 log10(peak / floor)``
    for a PSD. If no bin lies in the window, returns ``found=False`` with NaN values and
    ``index=-1``.

    The interpolation is window-aware when the spectrum records its window and segment
    length: for a tone at bin ``k + u`` the three bins read ``A W(s(1 + u))``,
    ``A W(s u)``, ``A W(s(1 - u))`` with ``W`` the window's normalised kernel and
    ``s = nperseg / nfft``; ``u`` solves the ratio equation of those bins and
    ``A = v_k / W(s u)`` (exact for an isolated stationary tone). Otherwise it is the
    quadratic fit on the log values (Gaussian interpolation, Gasior & Gonzalez, CERN
    AB-Note-2004-021).

    Parameters
    ----------
    spectrum : Spectrum
        A 1-D spectrum (amplitude, ASD or PSD; Hz or order axis).
    frequency : float
        The expected frequency [axis units: Hz, or orders].
    tolerance : float, optional
        Search half-width [axis units] (default :func:`default_tolerance`).
    rel_tolerance : float, optional
        With the default tolerance: its fraction of ``|frequency|`` [-].
    min_snr_db : float, optional
        SNR the peak needs to count as ``found`` [dB of power].
    floor_halfwidth : float, optional
        Outer half-width of the noise-floor neighbourhood [axis units] (default 25 bins).

    Returns
    -------
    Peak
        The peak, its floor and SNR.

    Raises
    ------
    ValueError
        For a multi-channel spectrum.
    """
    _check_1d(spectrum)
    f0 = float(frequency)
    tol = default_tolerance(spectrum, f0, rel_tolerance) if tolerance is None else float(tolerance)
    fx = spectrum.frequency_hz
    vals = spectrum.amplitude
    idx = np.flatnonzero(np.abs(fx - f0) <= tol)
    if idx.size == 0:
        nan = float('nan')
        return Peak(f0, tol, nan, nan, -1, nan, nan, nan, nan, False)
    k = int(idx[np.argmax(vals[idx])])
    left = vals[k - 1] if k > 0 else -np.inf
    right = vals[k + 1] if k < vals.shape[0] - 1 else -np.inf
    local_max = bool(vals[k] >= left and vals[k] >= right and vals[k] > 0)
    if local_max:
        df, amp = _interpolate(spectrum, k)
    else:  # a slope into the window edge: report the raw bin
        df, amp = 0.0, float(vals[k])
    floor = noise_floor(spectrum, fx[k], floor_halfwidth)
    if floor > 0:
        snr = float(_db(amp / floor, spectrum.kind))
    elif floor == 0 and amp > 0:
        snr = float('inf')
    else:
        snr = float('nan')
    found = bool(local_max and snr >= min_snr_db)  # NaN SNR -> False
    return Peak(
        target=f0,
        tolerance=tol,
        frequency=float(fx[k] + df),
        amplitude=amp,
        index=k,
        bin_frequency=float(fx[k]),
        bin_amplitude=float(vals[k]),
        floor=floor,
        snr_db=snr,
        found=found,
    )


def _expected_items(
    expected: Mapping[str, float] | Iterable[tuple[str, float]],
) -> list[tuple[str, float]]:
    items = expected.items() if isinstance(expected, Mapping) else expected
    return [(str(label), float(freq)) for label, freq in items]


def match_lines(
    spectrum: Spectrum,
    expected: Mapping[str, float] | Sequence[tuple[str, float]],
    tolerance: float | None = None,
    min_snr_db: float = 6.0,
    *,
    rel_tolerance: float = 0.0,
) -> list[LineMatch]:
    """Match expected lines ``(label, frequency)`` against spectral peaks.

    For each line, :func:`peak_near` with the given (or default) tolerance;
    ``matched`` requires a local maximum in the window with SNR
    ``>= min_snr_db`` (dB of power over the local median floor). Unmatched
    lines still report what was measured in their window (NaN if the window
    is outside the spectrum).

    Parameters
    ----------
    spectrum : Spectrum
        A 1-D spectrum (amplitude, ASD or PSD; Hz or order axis).
    expected : mapping or sequence of (str, float)
        The lines, label -> expected frequency [axis units: Hz, or orders].
    tolerance : float, optional
        Search half-width [axis units] (default :func:`default_tolerance` per line).
    min_snr_db : float, optional
        SNR a line needs to be ``matched`` [dB of power].
    rel_tolerance : float, optional
        With the default tolerance: its fraction of each line's frequency [-].

    Returns
    -------
    list of LineMatch
        One per expected line, in their order.

    Raises
    ------
    ValueError
        For a multi-channel spectrum.
    """
    out = []
    for label, f in _expected_items(expected):
        p = peak_near(spectrum, f, tolerance, rel_tolerance=rel_tolerance, min_snr_db=min_snr_db)
        dev = p.frequency - f
        rel = dev / f if f != 0 else float('nan')
        out.append(
            LineMatch(
                label=label,
                expected=f,
                measured=p.frequency,
                deviation=float(dev),
                relative_deviation=float(rel),
                amplitude=p.amplitude,
                snr_db=p.snr_db,
                matched=p.found,
            )
        )
    return out


#: numpydoc fragment of the band sums (see :func:`~planetary_monitor.docstrings.fill_doc`).
_BANDS_DOC = {
    'bands': """\
spectrum : Spectrum
    A 1-D spectrum (amplitude, ASD or PSD; Hz or orders).
centres : float or array_like
    Band centres [axis units].
halfwidth : float or array_like, optional
    Band halfwidths [axis units], one or one per centre; default
    :func:`default_halfwidth`.""",
}


@fill_doc(_BANDS_DOC)
def line_energies(
    spectrum: Spectrum,
    centres: float | Sequence[float] | np.ndarray,
    halfwidth: float | Sequence[float] | np.ndarray | None = None,
) -> np.ndarray:
    """Mean square (units^2) in each band ``centre +- halfwidth``, one value per centre.

    Every band is summed on its own (overlapping bands each count their shared bins),
    vectorised over any number of centres: with the cumulative bin mean square
    ``C_k = sum_{i<k} e_i`` (``e_i`` = :meth:`Spectrum.bin_mean_square`: ``A_i^2 / (2 ENBW)``
    for an amplitude spectrum, ``PSD_i df`` for a PSD, ``ASD_i^2 df`` for an ASD), band
    ``[f - hw, f + hw]`` (closed) gets ``C[hi] - C[lo]``, ``lo``/``hi`` found by
    ``searchsorted``, so ``m`` centres cost ``O(n + m log n)`` for ``n`` bins. A sinusoid
    of amplitude ``A`` inside a band contributes ``A^2 / 2``. ``halfwidth`` (axis units) is
    one value or one per centre (broadcast against ``centres``); default
    :func:`default_halfwidth`.

    Parameters
    ----------
    {bands}

    Returns
    -------
    ndarray
        Mean square per band [units^2], of the broadcast shape of ``centres`` and
        ``halfwidth``.
    """
    _check_1d(spectrum)
    return _band_sums(spectrum, spectrum.bin_mean_square(), centres, halfwidth)


def _band_sums(spectrum: Spectrum, per_bin: np.ndarray, centres, halfwidth) -> np.ndarray:
    """``sum per_bin`` over the bins of each band ``[f - hw, f + hw]`` (closed), from the
    cumulative sum and ``searchsorted`` (:func:`line_energies`, :func:`noise_energies`)."""
    hw = default_halfwidth(spectrum) if halfwidth is None else np.asarray(halfwidth, float)
    f = np.asarray(centres, dtype=float)
    x = spectrum.frequency_hz
    cum = np.concatenate([[0.0], np.cumsum(per_bin)])
    lo = np.searchsorted(x, f - hw, side='left')
    hi = np.searchsorted(x, f + hw, side='right')
    return cum[hi] - cum[lo]


@fill_doc(_BANDS_DOC)
def noise_energies(
    spectrum: Spectrum,
    centres: float | Sequence[float] | np.ndarray,
    halfwidth: float | Sequence[float] | np.ndarray | None = None,
    neighbourhood_bins: int = 25,
) -> np.ndarray:
    """Mean square (units^2) the local noise floor puts in each band ``centre +- halfwidth``.

    The floor of bin k is the median of the bin mean squares ``e_i``
    (:meth:`Spectrum.bin_mean_square`) over ``|i - k| <= neighbourhood_bins``,

        n_k = median(e_{k-K} .. e_{k+K}),    K = neighbourhood_bins,

    robust against the lines in the neighbourhood as long as they hold fewer than half of
    its bins; band ``[f - hw, f + hw]`` gets ``sum n_k`` over its bins, the same bins
    :func:`line_energies` sums (so that ``line_energies / noise_energies`` is about 1 where
    a band holds noise only: a little more, the mean of a chi-square over its median). A
    line whose band energy is near this value is not measurable above the noise.

    Parameters
    ----------
    {bands}
    neighbourhood_bins : int, optional
        Half-width K of the running median [bins] (default 25).

    Returns
    -------
    ndarray
        Noise mean square per band [units^2], of the broadcast shape of ``centres`` and
        ``halfwidth``.

    Raises
    ------
    ValueError
        For a multi-channel spectrum or ``neighbourhood_bins < 1``.
    """
    _check_1d(spectrum)
    if int(neighbourhood_bins) < 1:
        raise ValueError(f'neighbourhood_bins must be >= 1 (got {neighbourhood_bins!r})')
    floor = ndimage.median_filter(
        spectrum.bin_mean_square(), size=2 * int(neighbourhood_bins) + 1, mode='nearest'
    )
    return _band_sums(spectrum, floor, centres, halfwidth)


# ---------------------------------------------------------------------------
# time-domain indicators (NaN/inf ignored)
# ---------------------------------------------------------------------------
#: numpydoc fragment of the time-domain indicators (see
#: :func:`~planetary_monitor.docstrings.fill_doc`).
_DOC = {
    'samples': """\
Parameters
----------
x : array_like
    Samples [signal units], ``(n,)`` or ``(..., n)``.""",
}


def _finite_parts(x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    arr = np.asarray(x, dtype=float)
    finite = np.isfinite(arr)
    return arr, finite, np.sum(finite, axis=-1)


@fill_doc(_DOC)
def rms(x: np.ndarray) -> float | np.ndarray:
    """Root mean square over the last axis, ``sqrt(sum_n x_n^2 / N)``.

    No mean removal; the sum runs over the ``N`` finite samples only.

    {samples}

    Returns
    -------
    float or ndarray
        The RMS [signal units], one per row; NaN where no sample is finite.
    """
    arr, finite, n = _finite_parts(x)
    s = np.sum(np.where(finite, arr, 0.0) ** 2, axis=-1)
    with np.errstate(divide='ignore', invalid='ignore'):
        out = np.sqrt(s / n)
    return out[()] if np.ndim(out) == 0 else out


@fill_doc(_DOC)
def peak(x: np.ndarray) -> float | np.ndarray:
    """Peak value ``max_n |x_n|`` over the last axis, finite samples only.

    {samples}

    Returns
    -------
    float or ndarray
        The peak [signal units], one per row; NaN where no sample is finite.
    """
    arr, finite, n = _finite_parts(x)
    m = np.max(np.where(finite, np.abs(arr), -np.inf), axis=-1, initial=-np.inf)
    out = np.where(n > 0, m, np.nan)
    return out[()] if np.ndim(out) == 0 else out


@fill_doc(_DOC)
def peak_to_peak(x: np.ndarray) -> float | np.ndarray:
    """Peak-to-peak value ``max_n x_n - min_n x_n`` over the last axis, finite samples only.

    {samples}

    Returns
    -------
    float or ndarray
        The peak-to-peak value [signal units], one per row; NaN where no sample is finite.
    """
    arr, finite, n = _finite_parts(x)
    hi = np.max(np.where(finite, arr, -np.inf), axis=-1, initial=-np.inf)
    lo = np.min(np.where(finite, arr, np.inf), axis=-1, initial=np.inf)
    out = np.where(n > 0, hi - lo, np.nan)
    return out[()] if np.ndim(out) == 0 else out


@fill_doc(_DOC)
def crest_factor(x: np.ndarray) -> float | np.ndarray:
    """Crest factor ``CF = max_n |x_n| / sqrt(sum_n x_n^2 / N)``, :func:`peak` over :func:`rms`.

    sqrt(2) for a sinusoid, about 4 for Gaussian noise over 10^4 samples; impacts of a local
    gear or bearing fault raise it. Finite samples only.

    {samples}

    Returns
    -------
    float or ndarray
        The crest factor [-], one per row; NaN where the RMS is 0 or no sample is finite.
    """
    p = np.asarray(peak(x))
    r = np.asarray(rms(x))
    with np.errstate(divide='ignore', invalid='ignore'):
        out = np.where(r > 0, p / r, np.nan)
    return out[()] if np.ndim(out) == 0 else out


@fill_doc(_DOC)
def kurtosis(x: np.ndarray) -> float | np.ndarray:
    """Pearson kurtosis ``K = m4 / m2^2`` over the last axis.

    ``m_r = sum_n (x_n - xbar)^r / N`` over the finite samples (biased moments:
    ``scipy.stats.kurtosis(fisher=False, bias=True)``). 3 for Gaussian noise, 1.5 for a
    sinusoid; impulsive content raises it.

    {samples}

    Returns
    -------
    float or ndarray
        The kurtosis [-], one per row; NaN with fewer than 2 finite samples or zero
        variance.
    """
    arr = np.asarray(x, dtype=float)
    arr = np.where(np.isfinite(arr), arr, np.nan)
    with warnings.catch_warnings():
        warnings.simplefilter('ignore')  # small-sample / zero-variance warnings
        with np.errstate(all='ignore'):
            k = stats.kurtosis(arr, axis=-1, fisher=False, bias=True, nan_policy='omit')
            var = np.nanvar(arr, axis=-1)
    k = np.asarray(np.ma.filled(k, np.nan), dtype=float)
    k = np.where(np.asarray(var) > 0, k, np.nan)  # zero variance / empty -> NaN
    return k[()] if np.ndim(k) == 0 else k
