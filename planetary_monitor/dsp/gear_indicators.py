"""Gear condition indicators on a time-synchronous average (ROS-free).

Inputs are one-revolution synchronous averages (:class:`~planetary_monitor.dsp.tsa.
SynchronousAverage`, or a plain array with its tooth count): ``L = Z * M`` points, ``Z``
mesh cycles of ``M`` points. In the FFT ``X[q]`` of the average, bin ``q`` is shaft order
``q``; the mesh harmonics are the bins ``q = h Z`` (h = 1, 2, ...).

Signals (Stewart 1977; Zakrajsek, Townsend & Decker 1993; Samuel & Pines 2005):

- **regular signal**: the mesh harmonics ``q = h Z`` and their first-order sidebands
  ``q = h Z +- 1`` (the shaft order 1 and its harmonics below the first mesh harmonic are
  *not* included: they are shaft-rate content);
- **residual signal** ``r``: the average without DC and the mesh harmonics
  (``X[h Z] := 0``);
- **difference signal** ``d``: the average without DC, the mesh harmonics and their
  first-order sidebands (``X[h Z], X[h Z +- 1] := 0``).

Indicators:

- ``FM0 = PP(a) / sum_h |A_h|`` (Stewart 1977): peak-to-peak of the average over the sum
  of the mesh-harmonic amplitudes ``A_h = 2 |X[h Z]| / L``. 2 for a pure mesh sinusoid;
  grows with a broken tooth (PP up, mesh energy unchanged).
- ``FM4 = L sum (d - dbar)^4 / (sum (d - dbar)^2)^2`` (Stewart 1977): kurtosis of the
  difference signal; 3 for Gaussian d, 1.5 for a sinusoid, large for a local defect.
- ``NA4 = m4(r) / (mean_j m2(r_j))^2`` (Zakrajsek, Townsend & Decker 1993,
  NASA TM-105950): the fourth moment of the current residual over the square of the
  *running mean* of the residual variance of all averages so far in the run. With a
  constant variance NA4 equals the kurtosis of r; as damage spreads the numerator grows
  faster than the averaged denominator. NA4* (Decker, Handschuh & Zakrajsek 1994, NASA
  TM-106553) freezes the denominator at its healthy value: :class:`RunningVariance` with
  ``freeze()``.
- ``NB4 = m4(E) / (mean_j m2(E_j))^2`` (Zakrajsek, Handschuh & Decker 1994, NASA
  TM-106467): the same on the envelope ``E = |x_bp + j H{x_bp}|`` of the average
  band-passed around the mesh frequency (``q`` within ``Z +- band_orders``); a local tooth
  defect modulates the mesh load.

``m_k(x) = (1/L) sum (x - xbar)^k``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from scipy import signal as _signal

from planetary_monitor.docstrings import fill_doc
from planetary_monitor.dsp.tsa import DOC_FRAGMENTS as _TSA_DOC
from planetary_monitor.dsp.tsa import (
    SynchronousAverage,
    TSAError,
    pair_averages,
    planetary_averages,
)

__all__ = [
    'GearIndicators',
    'RunningVariance',
    'mesh_bins',
    'regular_signal',
    'residual_signal',
    'difference_signal',
    'mesh_envelope',
    'fm0',
    'fm4',
    'na4',
    'nb4',
    'gear_indicators',
    'planetary_window_indicators',
    'pair_window_indicators',
    'averages_indicators',
]


def _parts(avg: SynchronousAverage | np.ndarray, teeth: int | None) -> tuple[np.ndarray, int]:
    if isinstance(avg, SynchronousAverage):
        return np.asarray(avg.average, dtype=float), int(avg.teeth)
    if teeth is None:
        raise TSAError('a plain array needs its tooth count (teeth=...)')
    a = np.asarray(avg, dtype=float)
    if a.ndim != 1 or a.size < 4 * teeth:
        raise TSAError(f'need a 1-D average of at least 4 points per tooth ({4 * teeth})')
    return a, int(teeth)


#: numpydoc fragments of the functions that take an average (see
#: :func:`~planetary_monitor.docstrings.fill_doc`).
_DOC = {
    'avg_parameters': """\
Parameters
----------
avg : SynchronousAverage or ndarray
    One-revolution average [signal units], ``L = Z M`` points.
teeth : int, optional
    Z, mesh cycles per revolution; needed for a plain array, taken from a
    :class:`~planetary_monitor.dsp.tsa.SynchronousAverage`.""",
    'avg_raises': """\
Raises
------
TSAError
    For a plain array without ``teeth``, not 1-D, or with fewer than 4 points per tooth.""",
}


def mesh_bins(n_points: int, teeth: int, sidebands: int = 0) -> np.ndarray:
    """FFT bins (shaft orders) of the mesh harmonics ``h Z`` below Nyquist, with their
    sidebands ``h Z +- 1 .. +- sidebands``.

    Parameters
    ----------
    n_points : int
        L, the points of the one-revolution average (bins ``0 .. L // 2``).
    teeth : int
        Z, mesh cycles per revolution.
    sidebands : int, optional
        Sideband orders kept on each side of every harmonic.

    Returns
    -------
    ndarray of int
        The bins ``q`` with ``0 < q <= L // 2``, sorted, unique.
    """
    nyq = n_points // 2
    bins = []
    for h in range(1, nyq // teeth + 1):
        for j in range(-sidebands, sidebands + 1):
            q = h * teeth + j
            if 0 < q <= nyq:
                bins.append(q)
    return np.unique(np.array(bins, dtype=int))


def _filtered(a: np.ndarray, drop: np.ndarray, keep_only: bool = False) -> np.ndarray:
    spec = np.fft.rfft(a)
    if keep_only:
        out = np.zeros_like(spec)
        out[drop] = spec[drop]
    else:
        out = spec.copy()
        out[0] = 0.0
        out[drop] = 0.0
    return np.fft.irfft(out, a.size)


@fill_doc(_DOC)
def regular_signal(avg, teeth: int | None = None) -> np.ndarray:
    """The mesh harmonics and their first-order sidebands of the average [signal units].

    ``g = IFFT(X[q] for q in {h Z, h Z +- 1}, else 0)``.

    {avg_parameters}

    Returns
    -------
    ndarray
        The regular signal, ``L`` points [signal units].

    {avg_raises}
    """
    a, z = _parts(avg, teeth)
    return _filtered(a, mesh_bins(a.size, z, 1), keep_only=True)


@fill_doc(_DOC)
def residual_signal(avg, teeth: int | None = None) -> np.ndarray:
    """The average without DC and the mesh harmonics ``X[h Z]`` [signal units].

    ``r = IFFT(X with X[0] = X[h Z] = 0)``.

    {avg_parameters}

    Returns
    -------
    ndarray
        The residual signal, ``L`` points [signal units].

    {avg_raises}
    """
    a, z = _parts(avg, teeth)
    return _filtered(a, mesh_bins(a.size, z, 0))


@fill_doc(_DOC)
def difference_signal(avg, teeth: int | None = None) -> np.ndarray:
    """The average without DC, mesh harmonics and first-order sidebands [signal units].

    ``d = IFFT(X with X[0] = X[h Z] = X[h Z +- 1] = 0)`` (Stewart 1977).

    {avg_parameters}

    Returns
    -------
    ndarray
        The difference signal, ``L`` points [signal units].

    {avg_raises}
    """
    a, z = _parts(avg, teeth)
    return _filtered(a, mesh_bins(a.size, z, 1))


@fill_doc(_DOC)
def mesh_envelope(avg, teeth: int | None = None, band_orders: int | None = None) -> np.ndarray:
    """Envelope of the average band-passed around the first mesh harmonic.

    Band: shaft orders ``Z - b .. Z + b`` with ``b = band_orders`` (default ``Z // 2``,
    the half-way points to the neighbouring harmonics), ideal (FFT) band-pass; envelope
    ``E = |analytic signal|`` (``scipy.signal.hilbert``) [signal units].

    {avg_parameters}
    band_orders : int, optional
        b, the band's half-width [shaft orders] (default ``Z // 2``).

    Returns
    -------
    ndarray
        The envelope, ``L`` points [signal units].

    {avg_raises}
    """
    a, z = _parts(avg, teeth)
    b = z // 2 if band_orders is None else int(band_orders)
    q = np.arange(max(1, z - b), min(a.size // 2, z + b) + 1)
    band = _filtered(a, q, keep_only=True)
    return np.abs(_signal.hilbert(band))


def _m(x: np.ndarray, k: int) -> float:
    return float(np.mean((x - np.mean(x)) ** k))


def _normalised_kurtosis(x: np.ndarray, variance: float | None = None) -> float:
    m2 = _m(x, 2) if variance is None else float(variance)
    if not m2 > 0:
        return math.nan
    return _m(x, 4) / (m2 * m2)


@fill_doc(_DOC)
def fm0(avg, teeth: int | None = None) -> float:
    """``FM0 = (max a - min a) / sum_h A_h``, ``A_h = 2 |X[h Z]| / L`` (Stewart 1977).

    Dimensionless; 2 for ``a = A cos(2 pi Z theta)``. The Nyquist bin, when it is a mesh
    harmonic, is not doubled.

    {avg_parameters}

    Returns
    -------
    float
        FM0 [-]; NaN when the mesh harmonics carry no amplitude.

    {avg_raises}
    """
    a, z = _parts(avg, teeth)
    spec = np.fft.rfft(a)
    q = mesh_bins(a.size, z, 0)
    amps = 2.0 * np.abs(spec[q]) / a.size
    amps[q == a.size // 2] /= 2.0  # the Nyquist bin is not doubled
    total = float(np.sum(amps))
    return float(np.ptp(a)) / total if total > 0 else math.nan


@fill_doc(_DOC)
def fm4(avg, teeth: int | None = None) -> float:
    """``FM4 = m4(d) / m2(d)^2`` of the difference signal (Stewart 1977).

    ``m_k(d) = (1/L) sum (d - dbar)^k``. Dimensionless; 3 for a Gaussian difference
    signal, 1.5 for a sinusoid, large for a local tooth defect.

    {avg_parameters}

    Returns
    -------
    float
        FM4 [-]; NaN for a zero difference signal.

    {avg_raises}
    """
    return _normalised_kurtosis(difference_signal(avg, teeth))


def na4(residual: np.ndarray, mean_variance: float) -> float:
    """``NA4 = m4(r) / (mean_j m2(r_j))^2`` (Zakrajsek, Townsend & Decker 1993).

    Parameters
    ----------
    residual : ndarray
        The current residual signal (:func:`residual_signal`) [signal units].
    mean_variance : float
        Mean residual variance of the averages of the run so far, the current one
        included (:class:`RunningVariance`) [signal units^2].

    Returns
    -------
    float
        NA4 [-]; NaN when ``mean_variance`` is not > 0.
    """
    return _normalised_kurtosis(np.asarray(residual, dtype=float), mean_variance)


def nb4(envelope: np.ndarray, mean_variance: float) -> float:
    """``NB4 = m4(E) / (mean_j m2(E_j))^2`` on the mesh-band envelope.

    Zakrajsek, Handschuh & Decker 1994 (NASA TM-106467).

    Parameters
    ----------
    envelope : ndarray
        The current mesh-band envelope (:func:`mesh_envelope`) [signal units].
    mean_variance : float
        Mean envelope variance of the averages of the run so far, the current one
        included (:class:`RunningVariance`) [signal units^2].

    Returns
    -------
    float
        NB4 [-]; NaN when ``mean_variance`` is not > 0.
    """
    return _normalised_kurtosis(np.asarray(envelope, dtype=float), mean_variance)


class RunningVariance:
    """The NA4/NB4 denominator: the running mean of a variance over a run.

    ``update(v)`` adds one average's variance and returns the mean so far; after
    ``freeze()`` (end of the healthy learning period) the mean stays at its healthy
    value, which makes NA4 into NA4* (Decker et al. 1994).
    """

    def __init__(self) -> None:
        self.total = 0.0
        self.count = 0
        self.frozen = False

    def update(self, variance: float) -> float:
        """Add one average's variance (unless frozen or not finite); the mean so far.

        Parameters
        ----------
        variance : float
            ``m2`` of the current residual or envelope [signal units^2].

        Returns
        -------
        float
            ``mean_j m2_j`` over the variances added [signal units^2]; NaN before the first.
        """
        if not self.frozen and math.isfinite(variance):
            self.total += float(variance)
            self.count += 1
        return self.mean

    @property
    def mean(self) -> float:
        """The mean of the variances added [signal units^2]; NaN before the first."""
        return self.total / self.count if self.count else math.nan

    def freeze(self) -> None:
        """Stop learning: later :meth:`update` calls leave the mean as it is (NA4*)."""
        self.frozen = True


@dataclass(frozen=True)
class GearIndicators:
    """The indicators of one shaft's average (:func:`gear_indicators`).

    Attributes
    ----------
    shaft : str
        The average's shaft (``'sun'``, ``'planet1'`` .., ``'ring'``).
    fm0, fm4, na4, nb4 : float
        FM0, FM4, NA4, NB4 [-] (:func:`fm0`, :func:`fm4`, :func:`na4`, :func:`nb4`).
    residual_rms : float
        ``sqrt(m2(r))`` of the residual signal [signal units].
    residual_kurtosis : float
        ``m4(r) / m2(r)^2`` [-] (NA4 with the current average's own variance).
    n_averages : float
        Revolutions averaged (:attr:`SynchronousAverage.n_averages`).
    """

    shaft: str
    fm0: float
    fm4: float
    na4: float
    nb4: float
    residual_rms: float
    residual_kurtosis: float
    n_averages: float

    def as_dict(self, prefix: str = '') -> dict[str, float]:
        """The indicators as a flat dict, keys ``{prefix}fm0`` .. ``{prefix}averages``.

        Parameters
        ----------
        prefix : str, optional
            Key prefix (default ``'{shaft}_'``).

        Returns
        -------
        dict of str to float
            ``fm0``, ``fm4``, ``na4``, ``nb4``, ``residual_rms``, ``averages``.
        """
        p = prefix or f'{self.shaft}_'
        return {
            f'{p}fm0': self.fm0,
            f'{p}fm4': self.fm4,
            f'{p}na4': self.na4,
            f'{p}nb4': self.nb4,
            f'{p}residual_rms': self.residual_rms,
            f'{p}averages': self.n_averages,
        }


def gear_indicators(
    avg: SynchronousAverage,
    residual_variance: RunningVariance | None = None,
    envelope_variance: RunningVariance | None = None,
) -> GearIndicators:
    """FM0, FM4, NA4 and NB4 of one average; the running variances are updated.

    Without running variances NA4/NB4 use the current average's own variance (then
    they equal the kurtosis of the residual / envelope).

    Parameters
    ----------
    avg : SynchronousAverage
        One shaft's one-revolution average.
    residual_variance : RunningVariance, optional
        The run's residual variances (NA4's denominator); updated with this average's.
    envelope_variance : RunningVariance, optional
        The run's envelope variances (NB4's denominator); updated with this average's.

    Returns
    -------
    GearIndicators
        The indicators of ``avg``.
    """
    r = residual_signal(avg)
    e = mesh_envelope(avg)
    vr, ve = _m(r, 2), _m(e, 2)
    mr = residual_variance.update(vr) if residual_variance is not None else vr
    me = envelope_variance.update(ve) if envelope_variance is not None else ve
    return GearIndicators(
        shaft=avg.shaft,
        fm0=fm0(avg),
        fm4=fm4(avg),
        na4=na4(r, mr),
        nb4=nb4(e, me),
        residual_rms=math.sqrt(vr),
        residual_kurtosis=_normalised_kurtosis(r),
        n_averages=avg.n_averages,
    )


def _moments(x: np.ndarray) -> tuple[float, float]:
    return _m(x, 2), _m(x, 4)


@fill_doc(_TSA_DOC)
def planetary_window_indicators(
    x: np.ndarray,
    sample_rate_hz: float,
    mesh_phase_cycles: np.ndarray,
    *,
    sun_teeth: int,
    planet_teeth: int,
    ring_teeth: int,
    planet_angles_rad,
    samples_per_tooth: int = 16,
    resampled: tuple[np.ndarray, int] | None = None,
) -> dict[str, float]:
    """Every TSA indicator of one analysis window of a planetary stage, as a flat dict.

    For each average of :func:`~planetary_monitor.dsp.tsa.planetary_averages` (``sun``,
    ``planet1..N``, ``ring``) with key prefix ``{shaft}_``: ``fm0``, ``fm4``, the second and
    fourth central moments of the residual (``residual_m2``/``residual_m4``), of the
    difference signal (``difference_m2``/``difference_m4``) and of the
    mesh-band envelope's ``envelope_m2``/``envelope_m4`` (NA4 and NB4 are
    ``m4 / m2_ref^2`` with ``m2_ref`` the running or baseline mean of ``m2``: see :func:`na4`),
    and ``averages``. Signal units: m2 [u^2], m4 [u^4].

    Parameters
    ----------
    {record}
    sun_teeth, planet_teeth, ring_teeth : int
        Z_s, Z_p, Z_r.
    planet_angles_rad : sequence of float
        The planets' angles on the carrier [rad].
    {samples_per_tooth}
    {resampled}

    Returns
    -------
    dict of str to float
        ``{shaft}_{fm0, fm4, residual_m2, residual_m4, difference_m2, difference_m4,
        envelope_m2, envelope_m4, averages, noise_m2}`` (``noise_m2``: the white noise's
        mean square left in the average, :attr:`~planetary_monitor.dsp.tsa.
        SynchronousAverage.noise_m2`).

    Raises
    ------
    TSAError
        When the window is too short for an average (fewer revolutions than a period).
    """
    avgs = planetary_averages(
        x,
        sample_rate_hz,
        mesh_phase_cycles,
        sun_teeth=sun_teeth,
        planet_teeth=planet_teeth,
        ring_teeth=ring_teeth,
        planet_angles_rad=planet_angles_rad,
        samples_per_tooth=samples_per_tooth,
        resampled=resampled,
    )
    return averages_indicators(avgs)


@fill_doc(_TSA_DOC)
def pair_window_indicators(
    x: np.ndarray,
    sample_rate_hz: float,
    mesh_phase_cycles: np.ndarray,
    *,
    pinion_teeth: int,
    gear_teeth: int,
    samples_per_tooth: int = 16,
    resampled: tuple[np.ndarray, int] | None = None,
) -> dict[str, float]:
    """Every TSA indicator of one analysis window of a fixed-axis gear pair, as a flat dict.

    The :func:`averages_indicators` of the pinion's and the gear's averages
    (:func:`~planetary_monitor.dsp.tsa.pair_averages`), keys ``pinion_*`` and ``gear_*``.

    Parameters
    ----------
    {record}
    pinion_teeth, gear_teeth : int
        Z_1, Z_2.
    {samples_per_tooth}
    {resampled}

    Returns
    -------
    dict of str to float
        ``{pinion, gear}_{fm0, fm4, residual_m2, residual_m4, difference_m2, difference_m4,
        envelope_m2, envelope_m4, averages, noise_m2}``.

    Raises
    ------
    TSAError
        When the window holds less than one turn of either shaft.
    """
    avgs = pair_averages(
        x,
        sample_rate_hz,
        mesh_phase_cycles,
        pinion_teeth=pinion_teeth,
        gear_teeth=gear_teeth,
        samples_per_tooth=samples_per_tooth,
        resampled=resampled,
    )
    return averages_indicators(avgs)


def averages_indicators(avgs: Mapping[str, SynchronousAverage]) -> dict[str, float]:
    """The TSA indicators of each shaft average, as one flat dict.

    For each average with key prefix ``{shaft}_``: ``fm0``, ``fm4`` (of the difference
    signal), the second and fourth central moments of the residual
    (``residual_m2``/``residual_m4``), of the difference signal
    (``difference_m2``/``difference_m4``) and of the mesh-band envelope
    (``envelope_m2``/``envelope_m4``), ``averages`` and ``noise_m2``. Signal units: m2
    [u^2], m4 [u^4].

    Parameters
    ----------
    avgs : Mapping of str to SynchronousAverage
        The averages by shaft (:func:`~planetary_monitor.dsp.tsa.planetary_averages`,
        :func:`~planetary_monitor.dsp.tsa.pair_averages`).

    Returns
    -------
    dict of str to float
        The indicators above for every shaft.
    """
    out: dict[str, float] = {}
    for name, avg in avgs.items():
        r = residual_signal(avg)
        d = difference_signal(avg)
        e = mesh_envelope(avg)
        r2, r4 = _moments(r)
        d2, d4 = _moments(d)
        e2, e4 = _moments(e)
        out.update(
            {
                f'{name}_fm0': fm0(avg),
                f'{name}_fm4': d4 / (d2 * d2) if d2 > 0 else math.nan,
                f'{name}_residual_m2': r2,
                f'{name}_residual_m4': r4,
                f'{name}_difference_m2': d2,
                f'{name}_difference_m4': d4,
                f'{name}_envelope_m2': e2,
                f'{name}_envelope_m4': e4,
                f'{name}_averages': avg.n_averages,
                f'{name}_noise_m2': avg.noise_m2,
            }
        )
    return out


def noise_corrected_m4(m2: float, m4: float, noise_m2: float) -> float:
    """The fourth moment of a signal without the independent zero-mean Gaussian noise of
    variance ``noise_m2`` added to it.

    For ``x = s + n``, ``E x^2 = E s^2 + sigma^2`` and
    ``E x^4 = E s^4 + 6 E s^2 sigma^2 + 3 sigma^4``, so

        m4(s) = m4(x) - 6 (m2(x) - sigma^2) sigma^2 - 3 sigma^4.

    Parameters
    ----------
    m2, m4 : float
        Second and fourth central moments of ``x`` [u^2], [u^4].
    noise_m2 : float
        sigma^2 [u^2] (0 or NaN: no correction).

    Returns
    -------
    float
        m4(s) [u^4]; it may be <= 0 when ``x`` is all noise.
    """
    if not (noise_m2 > 0):
        return m4
    return m4 - 6.0 * (m2 - noise_m2) * noise_m2 - 3.0 * noise_m2**2
