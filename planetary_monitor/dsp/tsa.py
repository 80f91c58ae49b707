"""Time-synchronous averaging (TSA) by angular resampling, with planet separation (ROS-free).

Everything here works in the *mesh-phase domain*: the vibration is resampled at equal
increments of the gear-mesh phase (``samples_per_tooth`` points per mesh cycle), so a
tooth-mesh period is always the same number of samples whatever the speed did. In a
planetary stage with the ring fixed every period of interest is a whole number of mesh
cycles:

=================  ===================================  ==================
shaft              one revolution (relative to carrier)  mesh cycles / rev
=================  ===================================  ==================
sun                f_m / Z_s                             Z_s
planet             f_m / Z_p                             Z_p
carrier            f_c = f_m / Z_r                       Z_r
planet pass        N f_c                                 Z_r / N
=================  ===================================  ==================

so the synchronous average of a shaft is the mean of successive blocks of
``teeth * samples_per_tooth`` resampled points (Braun 1975; McFadden 1987, "A revised model
for the extraction of periodic waveforms by time domain averaging", MSSP 1(1) 83-95).
Averaging ``M`` periods keeps the synchronous part and divides the variance of anything
asynchronous by ``M``.

The mesh phase comes from the speed input (:func:`mesh_phase_from_speed`,
``phi_m(t) = integral of f_m(t) dt`` with ``f_m = Z_r Z_s / (Z_s + Z_r) f_s``), or, when
there is no speed input, from the mesh line itself (:func:`mesh_phase_from_signal`: the
unwrapped phase of the analytic signal of a narrow band around f_m).

**Planet separation** (McFadden 1991, "A technique for calculating the time domain averages
of the vibration of the individual planet gears and the sun gear in an epicyclic gearbox",
J. Sound Vib. 144(1) 163-172; McFadden 1994, "Window functions for the calculation of the
time domain averages of the vibration of the individual planet gears and sun gear in an
epicyclic gearbox", J. Vib. Acoust. 116(2) 179-187): a sensor on the
ring hears mostly the planet nearest to it. Each mesh cycle ``k`` is weighted, for planet
``n``, by a window of the angle between that planet and the sensor, and its samples are
added to the slot of the planet tooth in mesh with the ring, ``k mod Z_p`` (one planet
tooth per mesh cycle). The planet-pass instants follow from the carrier phase; without a
once-per-revolution reference it is estimated from the data (:func:`planet_pass_phase`:
the phase of the N-th harmonic of the mesh-cycle energy over a carrier revolution), so the
planets are numbered by passage order from the start of the record.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from fractions import Fraction
from types import MappingProxyType

import numpy as np
from scipy import signal

from planetary_monitor.docstrings import fill_doc
from planetary_monitor.errors import TSAError
from planetary_monitor.units import TWO_PI

__all__ = [
    'TSAError',
    'SynchronousAverage',
    'mesh_phase_from_speed',
    'mesh_line_guard',
    'mesh_phase_from_signal',
    'angular_resample',
    'synchronous_average',
    'white_noise_variance',
    'planet_pass_phase',
    'planet_averages',
    'planetary_averages',
    'pair_averages',
    'FaultLattice',
    'SUN_COMB',
    'RING_REST',
    'fault_lattice',
    'lattice_powers',
    'DOC_FRAGMENTS',
]


#: numpydoc fragments of the functions that take the record's angular resampling, here and
#: in other modules (also
#: :func:`~planetary_monitor.dsp.gear_indicators.planetary_window_indicators` and
#: :func:`~planetary_monitor.dsp.gear_indicators.pair_window_indicators`): fragment
#: name -> its text, read-only; put into a docstring by
#: :func:`~planetary_monitor.docstrings.fill_doc`.
DOC_FRAGMENTS = MappingProxyType(
    {
        'record': """\
x : ndarray, shape (n,)
    The vibration record (an analysis window) [signal units].
sample_rate_hz : float
    Sampling rate f_s [Hz].
mesh_phase_cycles : ndarray, shape (n,)
    The mesh phase at each sample [mesh cycles], increasing
    (:func:`~planetary_monitor.dsp.tsa.mesh_phase_from_speed`,
    :func:`~planetary_monitor.dsp.tsa.mesh_phase_from_signal`).""",
        'samples_per_tooth': """\
samples_per_tooth : int, optional
    Points per mesh cycle of the angle grid.""",
        'resampled': """\
resampled : tuple of (ndarray, int), optional
    The record's :func:`~planetary_monitor.dsp.tsa.angular_resample` at
    ``samples_per_tooth`` points per mesh cycle, ``(y, c0)``, when the caller already has
    it (``x`` and the phase are then not resampled again); default: computed here.""",
    }
)


@dataclass(frozen=True)
class SynchronousAverage:
    """One revolution of a shaft, averaged.

    Attributes
    ----------
    shaft : str
        ``'sun'``, ``'planet1'`` .. ``'planetN'``, ``'ring'`` (one planet pass), or a
        caller's name.
    average : ndarray, shape (teeth * samples_per_tooth,)
        The averaged waveform [signal units], one shaft revolution.
    teeth : int
        Mesh cycles per revolution (the shaft's tooth count, Z_r for the carrier).
    samples_per_tooth : int
        Points per mesh cycle.
    n_averages : float
        Revolutions averaged (for a windowed planet average: the sum of the weights per
        tooth slot divided by the window's peak, i.e. equivalent full passes).
    inverse_count : float
        The share of a white noise's variance the average keeps, ``1 / M`` for plain TSA
        over M revolutions; for a weighted one the mean over its tooth slots of
        ``sum w^2 / (sum w)^2``.
    noise_m2 : float
        Mean square of the record's white noise left in the average,
        ``sigma^2 x inverse_count`` (``sigma^2``: :func:`white_noise_variance` of the
        record), NaN when not estimated.
    """

    shaft: str
    average: np.ndarray
    teeth: int
    samples_per_tooth: int
    n_averages: float
    inverse_count: float = math.nan
    noise_m2: float = math.nan

    @property
    def n_points(self) -> int:
        return int(self.average.size)


# --------------------------------------------------------------------------- phase
def mesh_phase_from_speed(
    t_s: np.ndarray, times_s: np.ndarray, shaft_hz: np.ndarray, mesh_per_rev: float
) -> np.ndarray:
    """Mesh phase [cycles] at the sample times from a shaft-speed record.

    ``phi_m(t) = mesh_per_rev * integral_{t_0}^{t} f_s(tau) dtau`` with ``f_s`` linearly
    interpolated between the speed samples (held outside them) and integrated by the
    trapezoidal rule on the sample grid; ``phi_m(t_0) = 0``.

    Parameters
    ----------
    t_s : ndarray
        Sample times [s], increasing.
    times_s, shaft_hz : ndarray
        Speed record: stamps [s] and shaft rotation frequency [Hz].
    mesh_per_rev : float
        Mesh cycles per shaft revolution (for the sun input of a planetary stage with
        fixed ring: ``Z_s Z_r / (Z_s + Z_r)``).

    Returns
    -------
    ndarray, shape like ``t_s``
        The mesh phase [mesh cycles], 0 at ``t_s[0]``.

    Raises
    ------
    TSAError
        For fewer than two sample times, or a speed that is not finite and > 0.
    """
    t = np.asarray(t_s, dtype=float)
    if t.ndim != 1 or t.size < 2:
        raise TSAError('mesh phase: need at least 2 sample times')
    f = np.interp(t, np.asarray(times_s, dtype=float), np.asarray(shaft_hz, dtype=float))
    if not np.all(np.isfinite(f)) or np.any(f <= 0):
        raise TSAError('mesh phase: the shaft speed must be finite and > 0 over the record')
    dt = np.diff(t)
    phase = np.concatenate([[0.0], np.cumsum(0.5 * (f[1:] + f[:-1]) * dt)])
    return mesh_per_rev * phase


def mesh_line_guard(sample_rate_hz: float, bandwidth_hz: float) -> int:
    """Samples at each end of a record where :func:`mesh_phase_from_signal` extrapolates.

    ``g = ceil(f_s / B)`` for the half-width ``B`` of the band around the mesh line: the
    band-pass rings for about ``1 / B``, so within ``g`` of an end the tracked phase is the
    quadratic fitted inside, which does not follow a speed change there. A synchronous
    average on a tracked phase should leave these samples out.

    Parameters
    ----------
    sample_rate_hz : float
        Sampling rate f_s [Hz].
    bandwidth_hz : float
        Half-width B of the band-pass around the mesh line [Hz], > 0.

    Returns
    -------
    int
        ``g`` [samples].
    """
    return int(math.ceil(float(sample_rate_hz) / float(bandwidth_hz)))


def mesh_phase_from_signal(
    x: np.ndarray, sample_rate_hz: float, mesh_hz: float, bandwidth_hz: float
) -> np.ndarray:
    """Mesh phase [cycles] tracked from the mesh line itself (no speed input).

    The signal is band-passed to ``mesh_hz +- bandwidth_hz`` (4th-order Butterworth,
    zero phase), and ``phi_m(t) = unwrap(arg(x_bp(t) + j H{x_bp}(t))) / (2 pi)`` (H: Hilbert
    transform), shifted to start at 0; filter and transform run on the record extended by
    its odd reflection over ``4 f_s / bandwidth_hz`` samples at each end, so neither the
    filter's ringing nor the transform's wrap-around reaches the record's ends, and over
    the first and last ``g = f_s / bandwidth_hz`` samples (where the reflection still mixes
    in) the phase is the quadratic fitted to the next ``2 g`` samples inside (records of at
    least ``8 g`` samples).
    ``bandwidth_hz`` must hold the speed variation of
    the record and exclude the strongest sidebands (for a planetary stage keep it below
    ``N f_c``, the planet-pass spacing).

    Parameters
    ----------
    x : ndarray, shape (n,)
        The vibration record [signal units], finite, at least 64 samples.
    sample_rate_hz : float
        Sampling rate f_s [Hz].
    mesh_hz : float
        Nominal gear-mesh frequency f_m of the record [Hz].
    bandwidth_hz : float
        Half-width of the band-pass around f_m [Hz].

    Returns
    -------
    ndarray, shape (n,)
        The mesh phase [mesh cycles], 0 at the first sample.

    Raises
    ------
    TSAError
        When the band does not fit in (0, f_s / 2), or the record is too short or not
        finite.
    """
    arr = np.asarray(x, dtype=float)
    fs = float(sample_rate_hz)
    lo, hi = mesh_hz - bandwidth_hz, mesh_hz + bandwidth_hz
    if not (0 < lo < hi < fs / 2):
        raise TSAError(
            f'mesh phase: the band {lo:.4g}-{hi:.4g} Hz must lie within (0, {fs / 2:.4g}) Hz'
        )
    if arr.ndim != 1 or arr.size < 64 or not np.all(np.isfinite(arr)):
        raise TSAError('mesh phase: need a finite 1-D record of at least 64 samples')
    sos = signal.butter(4, [lo, hi], btype='bandpass', fs=fs, output='sos')
    # The narrow band rings for ~1 / bandwidth and the FFT Hilbert transform wraps around:
    # both would corrupt the ends (the phase slipped by whole cycles in the last tenths of
    # a second). Filter and transform the record extended at both ends by its odd
    # reflection (continuous in value and slope), then keep the record's own span.
    pad = min(arr.size - 1, int(math.ceil(4.0 * fs / bandwidth_hz)))
    ext = np.concatenate(
        [2.0 * arr[0] - arr[pad:0:-1], arr, 2.0 * arr[-1] - arr[-2 : -pad - 2 : -1]]
    )
    analytic = signal.hilbert(signal.sosfiltfilt(sos, ext))[pad : pad + arr.size]
    phase = np.unwrap(np.angle(analytic)) / TWO_PI
    # Within ~1 / bandwidth of an end the reflection still mixes in (up to a quarter cycle
    # at the first samples): there the phase is the quadratic fitted to the next two
    # guard lengths inside (exact for a constant speed and a linear ramp).
    guard = mesh_line_guard(fs, bandwidth_hz)
    n = arr.size
    if n >= 8 * guard:
        idx = np.arange(n, dtype=float)
        for fit, fill in (
            (slice(guard, 3 * guard), slice(0, guard)),
            (slice(n - 3 * guard, n - guard), slice(n - guard, n)),
        ):
            poly = np.polynomial.Polynomial.fit(idx[fit], phase[fit], 2)
            phase[fill] = poly(idx[fill])
    return phase - phase[0]


# --------------------------------------------------------------------------- resampling
def angular_resample(
    x: np.ndarray,
    sample_rate_hz: float,
    phase_cycles: np.ndarray,
    samples_per_cycle: int,
) -> tuple[np.ndarray, int]:
    """Resample a signal at equal increments of a phase (computed order tracking).

    The signal is first low-passed (8th-order Butterworth, zero phase) to ``0.4 *
    samples_per_cycle * f_min`` when that is below ``0.45 fs`` (``f_min``: the lowest
    phase rate of the record), so the angle-domain grid does not alias; then evaluated at
    the times where ``phi(t) = k / samples_per_cycle`` for every whole cycle in the record
    (cubic interpolation of the signal, linear inversion of the phase). Only the whole
    cycles between the second and the last-but-one sample are taken, so every grid point is
    interpolated between its neighbours, never extrapolated.

    Parameters
    ----------
    x : ndarray, shape (n,)
        The record [signal units].
    sample_rate_hz : float
        Sampling rate f_s [Hz].
    phase_cycles : ndarray, shape (n,)
        The phase at each sample [cycles], strictly increasing
        (:func:`mesh_phase_from_speed` or :func:`mesh_phase_from_signal`).
    samples_per_cycle : int
        Points per phase cycle on the angle grid (>= 4).

    Returns
    -------
    y : ndarray, shape (n_cycles * samples_per_cycle,)
        Samples at ``phi = c0 + k / samples_per_cycle`` [signal units].
    c0 : int
        The first whole cycle (``ceil(phi[1])``).

    Raises
    ------
    TSAError
        For mismatched shapes, ``samples_per_cycle < 4``, a phase that does not increase,
        a phase that advances half a cycle or more between two samples (the cycle rate at
        or above the Nyquist frequency ``fs / 2``: the record cannot resolve a cycle, and
        the angle grid would hold more than ``samples_per_cycle / 2`` points per sample),
        or less than one whole cycle.
    """
    arr = np.asarray(x, dtype=float)
    phi = np.asarray(phase_cycles, dtype=float)
    if arr.shape != phi.shape or arr.ndim != 1:
        raise TSAError('angular resampling: signal and phase must be 1-D of the same length')
    if samples_per_cycle < 4:
        raise TSAError('angular resampling: samples_per_cycle must be >= 4')
    dphi = np.diff(phi)
    if not np.all(dphi > 0):
        raise TSAError('angular resampling: the phase must increase (speed > 0)')
    fs = float(sample_rate_hz)
    step_max = float(np.max(dphi)) if dphi.size else 0.0
    if step_max >= 0.5:
        raise TSAError(
            f'angular resampling: the phase advances {step_max:.3g} cycles between two '
            f'samples (>= 0.5): the cycle rate {step_max * fs:.6g} Hz is at or above the '
            f'Nyquist frequency {0.5 * fs:.6g} Hz'
        )
    rate_min = float(np.min(dphi)) * fs
    cutoff = 0.4 * samples_per_cycle * rate_min
    if cutoff < 0.45 * fs:
        sos = signal.butter(8, cutoff, fs=fs, output='sos')
        arr = signal.sosfiltfilt(sos, arr)
    # Whole cycles whose every grid point has the four samples Catmull-Rom needs on both
    # sides (phi[1] <= target < phi[-2]): a point before phi[1] or after phi[-2] would be
    # an extrapolation, 2 x0 - 3 x1 + 3 x2 - x3 at the first sample, which multiplies the
    # noise by sqrt(23) ~ 4.8 and put one outlier into every window's averages.
    c0 = int(math.ceil(phi[1])) if phi.size > 3 else 0
    c1 = int(math.floor(phi[-2])) if phi.size > 3 else 0
    n_cycles = c1 - c0
    if n_cycles < 1:
        raise TSAError('angular resampling: the record holds less than one whole cycle')
    targets = c0 + np.arange(n_cycles * samples_per_cycle) / samples_per_cycle
    t_idx = np.interp(targets, phi, np.arange(phi.size, dtype=float))
    # cubic (Catmull-Rom) interpolation of the signal at fractional sample indices
    i = np.clip(np.floor(t_idx).astype(int), 1, arr.size - 3)
    u = t_idx - i
    p0, p1, p2, p3 = arr[i - 1], arr[i], arr[i + 1], arr[i + 2]
    y = p1 + 0.5 * u * (
        p2 - p0 + u * (2 * p0 - 5 * p1 + 4 * p2 - p3 + u * (3 * (p1 - p2) + p3 - p0))
    )
    return y, c0


def synchronous_average(
    y: np.ndarray,
    teeth: int,
    samples_per_tooth: int,
    *,
    first_cycle: int = 0,
    weights: np.ndarray | None = None,
    slot_of_cycle: np.ndarray | None = None,
    shaft: str = '',
    revolutions_multiple: int = 1,
) -> SynchronousAverage:
    """Average mesh-phase samples over revolutions of a ``teeth``-cycle period.

    Plain TSA (no weights): ``a[i] = (1/M) sum_{r=0}^{M-1} y[r L + i]`` over the ``M``
    whole revolutions of ``L = teeth * samples_per_tooth`` points, revolutions counted
    from mesh cycle ``first_cycle`` (a multiple of ``teeth`` aligns revolutions with
    cycle 0). ``M`` is the largest multiple of ``revolutions_multiple`` that fits (all
    the revolutions when fewer than that fit): content of another period ``P`` (e.g. the
    planet pass in a sun average) then cancels exactly when ``revolutions_multiple *
    teeth`` is a multiple of ``P``, instead of leaving ``1/M`` of itself, a residue that
    changes with ``M`` from window to window.

    Weighted, slotted (planet separation): each mesh cycle ``k`` carries a weight
    ``w_k`` and goes to tooth slot ``s_k`` (``0 <= s_k < teeth``); slot ``s`` is
    ``sum_k w_k y_k / sum_k w_k`` over the cycles with ``s_k = s``.

    Parameters
    ----------
    y : ndarray
        Mesh-phase samples (:func:`angular_resample`), ``samples_per_tooth`` per cycle
        [signal units].
    teeth : int
        Mesh cycles per period (the shaft's tooth count).
    samples_per_tooth : int
        Points per mesh cycle in ``y``.
    first_cycle : int, optional
        Mesh-cycle index of the first cycle in ``y`` (the ``c0`` of
        :func:`angular_resample`); plain TSA starts at the next multiple of ``teeth``.
    weights, slot_of_cycle : ndarray, shape (n_cycles,), optional
        Per-cycle weight and tooth slot (both or neither).
    shaft : str, optional
        Name given to the result (and used in error messages).
    revolutions_multiple : int, optional
        Plain TSA: use a multiple of this many revolutions when at least that many fit.

    Returns
    -------
    SynchronousAverage
        ``teeth * samples_per_tooth`` points [signal units].

    Raises
    ------
    TSAError
        When the record holds less than one revolution, or (weighted) a tooth slot gets
        no weight.
    """
    arr = np.asarray(y, dtype=float)
    m = int(samples_per_tooth)
    n_cycles = arr.size // m
    cycles = arr[: n_cycles * m].reshape(n_cycles, m)
    if weights is None:
        offset = (-first_cycle) % teeth
        revs = (n_cycles - offset) // teeth
        if revs < 1:
            raise TSAError(
                f'synchronous average {shaft!r}: the record holds less than one revolution '
                f'({n_cycles} mesh cycles, {teeth} per revolution)'
            )
        q = max(1, int(revolutions_multiple))
        if revs >= q:
            revs -= revs % q
        block = cycles[offset : offset + revs * teeth].reshape(revs, teeth * m)
        return SynchronousAverage(
            shaft, block.mean(axis=0), int(teeth), m, float(revs), 1.0 / revs
        )
    w = np.asarray(weights, dtype=float)[:n_cycles]
    s = np.asarray(slot_of_cycle, dtype=int)[:n_cycles]
    total = np.bincount(s, weights=w, minlength=teeth)
    if np.any(total <= 0):
        raise TSAError(
            f'synchronous average {shaft!r}: some tooth slots were never seen through the '
            f'window (record too short)'
        )
    acc = np.zeros((teeth, m))
    np.add.at(acc, s, w[:, None] * cycles)
    avg = (acc / total[:, None]).reshape(-1)
    peak = float(np.max(w)) if w.size else 1.0
    inverse = float(np.mean(np.bincount(s, weights=w * w, minlength=teeth) / total**2))
    return SynchronousAverage(
        shaft, avg, int(teeth), m, float(np.min(total)) / max(peak, 1e-300), inverse
    )


def white_noise_variance(y: np.ndarray) -> float:
    """Variance per sample of the white part of a record, from the median of its
    periodogram (robust to the lines and bands that hold less than half of the bins).

    For white noise of variance sigma^2 every periodogram bin ``|Y_k|^2`` (k = 1 ..
    n/2 - 1) is exponentially distributed with mean ``n sigma^2``, whose median is
    ``ln 2`` of the mean:

        sigma^2 = median_k |Y_k|^2 / (n ln 2).

    Parameters
    ----------
    y : ndarray
        The record [signal units], e.g. mesh-phase samples (:func:`angular_resample`).

    Returns
    -------
    float
        sigma^2 [signal units^2]; NaN for fewer than 8 samples.
    """
    y = np.asarray(y, dtype=float)
    if y.size < 8:
        return math.nan
    power = np.abs(np.fft.rfft(y - y.mean()))[1 : (y.size - 1) // 2 + 1] ** 2
    return float(np.median(power) / (y.size * math.log(2.0)))


# --------------------------------------------------------------------------- planets
def planet_pass_phase(
    y: np.ndarray, ring_teeth: int, n_planets: int, samples_per_tooth: int, first_cycle: int = 0
) -> float:
    """Carrier phase [rev, in [0, 1/N)] at which a planet passes the sensor, estimated.

    The energy of each mesh cycle, ``e_k = sum of y^2`` over the cycle, is largest when a
    planet is nearest the sensor. Over a carrier revolution (``Z_r`` cycles) the planets
    pass ``N`` times; with ``theta_k = (k + 1/2) / Z_r`` the carrier phase of cycle ``k``
    (counted from mesh cycle 0; ``first_cycle`` is the index of the first cycle in ``y``),
    ``e_k ~ cos(2 pi N (theta_k - theta_0))`` gives the pass phase
    ``theta_0 = -arg(sum_k e_k exp(-2 pi j N theta_k)) / (2 pi N)`` (mod 1 / N).

    Parameters
    ----------
    y : ndarray
        Mesh-phase samples (:func:`angular_resample`) [signal units].
    ring_teeth : int
        Z_r, mesh cycles per carrier revolution.
    n_planets : int
        N, the number of planets.
    samples_per_tooth : int
        Points per mesh cycle in ``y``.
    first_cycle : int, optional
        Mesh-cycle index of the first cycle in ``y``.

    Returns
    -------
    float
        theta_0 [carrier revolutions], in ``[0, 1/N)``.
    """
    m = int(samples_per_tooth)
    n_cycles = np.asarray(y).size // m
    e = np.sum(np.asarray(y, dtype=float)[: n_cycles * m].reshape(n_cycles, m) ** 2, axis=1)
    theta = (first_cycle + np.arange(n_cycles) + 0.5) / ring_teeth
    z = np.sum((e - e.mean()) * np.exp(-1j * TWO_PI * n_planets * theta))
    return float((-np.angle(z) / TWO_PI) % 1.0) / n_planets


def planet_averages(
    y: np.ndarray,
    *,
    planet_teeth: int,
    ring_teeth: int,
    planet_angles_rad: Sequence[float],
    samples_per_tooth: int,
    first_cycle: int = 0,
    pass_phase_rev: float | None = None,
    window_width: float = 1.0,
) -> list[SynchronousAverage]:
    """McFadden's planet separation: one synchronous average per planet.

    Carrier phase at mesh cycle ``k``: ``theta_c(k) = (k + 1/2) / Z_r`` [rev]. Planet ``n``
    (angle ``psi_n`` on the carrier, planets numbered so that planet 1 is the one passing
    at ``pass_phase_rev``) is at the sensor when
    ``theta_c + (psi_n - psi_1) / 2 pi = pass_phase_rev`` (mod 1). Its window is a Hann
    window of the angular distance ``d`` from that point,

        w_n(k) = cos^2(pi d / D)  for |d| < D / 2, else 0,   D = window_width / N [rev],

    (``window_width = 1``: the windows of neighbouring planets just touch, no mesh cycle
    counts for two planets; ``window_width = 2``: they overlap by half and sum to one,
    McFadden 1994), and cycle ``k`` goes to planet tooth slot ``k mod Z_p``.

    Parameters
    ----------
    y : ndarray
        Mesh-phase samples (:func:`angular_resample`) [signal units].
    planet_teeth : int
        Z_p, the period of a planet average [mesh cycles].
    ring_teeth : int
        Z_r, mesh cycles per carrier revolution.
    planet_angles_rad : sequence of float
        psi_n, the planets' angles on the carrier [rad].
    samples_per_tooth : int
        Points per mesh cycle in ``y``.
    first_cycle : int, optional
        Mesh-cycle index of the first cycle in ``y``.
    pass_phase_rev : float, optional
        Carrier phase at which planet 1 passes the sensor [rev] (default
        :func:`planet_pass_phase` of the record).
    window_width : float, optional
        Window length in planet spacings, within (0, 2].

    Returns
    -------
    list of SynchronousAverage
        ``'planet1'`` .. ``'planetN'``, ``Z_p * samples_per_tooth`` points each.

    Raises
    ------
    TSAError
        For no planets, a window width outside (0, 2], or a record too short for every
        tooth slot of a planet to pass through its window.
    """
    n = len(planet_angles_rad)
    if n < 1:
        raise TSAError('planet separation: no planets')
    if not 0 < window_width <= 2:
        raise TSAError('planet separation: window_width must be within (0, 2]')
    m = int(samples_per_tooth)
    n_cycles = np.asarray(y).size // m
    if pass_phase_rev is None:
        pass_phase_rev = planet_pass_phase(y, ring_teeth, n, m, first_cycle)
    k = first_cycle + np.arange(n_cycles)
    theta = (k + 0.5) / ring_teeth
    psi = np.asarray(planet_angles_rad, dtype=float) / TWO_PI
    slots = k % planet_teeth
    width = window_width / n
    out = []
    for i in range(n):
        d = (theta + (psi[i] - psi[0]) - pass_phase_rev + 0.5) % 1.0 - 0.5
        w = np.where(np.abs(d) < width / 2, np.cos(math.pi * d / width) ** 2, 0.0)
        out.append(
            synchronous_average(
                y, planet_teeth, m, weights=w, slot_of_cycle=slots, shaft=f'planet{i + 1}'
            )
        )
    return out


@fill_doc(DOC_FRAGMENTS)
def planetary_averages(
    x: np.ndarray,
    sample_rate_hz: float,
    mesh_phase_cycles: np.ndarray,
    *,
    sun_teeth: int,
    planet_teeth: int,
    ring_teeth: int,
    planet_angles_rad: Sequence[float],
    samples_per_tooth: int = 16,
    window_width: float = 1.0,
    resampled: tuple[np.ndarray, int] | None = None,
) -> dict[str, SynchronousAverage]:
    """Synchronous averages of a planetary stage (ring fixed) from one record.

    ``'sun'`` (period Z_s mesh cycles: one sun turn relative to the carrier),
    ``'planet1'`` .. ``'planetN'`` (:func:`planet_averages`) and ``'ring'`` (period Z_r / N
    mesh cycles, one planet pass: the ring is fixed, so a ring-tooth fault recurs at every
    planet pass with the same transfer path to the sensor; in this average the regular
    planet-pass modulation is the first-order sideband pair of the mesh harmonics; Z_r when
    N does not divide Z_r). Both average a whole number of ``lcm(Z_s, Z_r)``-cycle periods
    where one fits (the sun and the carrier back in the same relative position), so the
    planet-pass modulation does not leak into the sun average, nor the sun's into the
    ring's. The mesh phase must count from a mesh cycle that starts a carrier revolution for the
    carrier and sun averages to line up from window to window; within one record any
    origin works (the indicators do not depend on a circular shift).

    Parameters
    ----------
    {record}
    sun_teeth, planet_teeth, ring_teeth : int
        Z_s, Z_p, Z_r.
    planet_angles_rad : sequence of float
        The planets' angles on the carrier [rad].
    samples_per_tooth : int, optional
        Points per mesh cycle of the angle grid.
    window_width : float, optional
        Planet window length in planet spacings (:func:`planet_averages`).
    {resampled}

    Returns
    -------
    dict of str to SynchronousAverage
        ``'sun'``, ``'planet1'`` .. ``'planetN'``, ``'ring'``, each with its ``noise_m2``
        from the record's :func:`white_noise_variance`.

    Raises
    ------
    TSAError
        When the record is too short or its phase does not increase.
    """
    y, c0 = resampled or angular_resample(x, sample_rate_hz, mesh_phase_cycles, samples_per_tooth)
    # The sun and ring averages span whole periods of lcm(Z_s, Z_r) mesh cycles where they
    # fit: carrier-synchronous content (the planet pass) cancels in the sun average and
    # sun-synchronous content in the ring average (see synchronous_average).
    common = math.lcm(int(sun_teeth), int(ring_teeth))
    out = {
        'sun': synchronous_average(
            y,
            sun_teeth,
            samples_per_tooth,
            first_cycle=c0,
            shaft='sun',
            revolutions_multiple=common // sun_teeth,
        ),
    }
    for avg in planet_averages(
        y,
        planet_teeth=planet_teeth,
        ring_teeth=ring_teeth,
        planet_angles_rad=planet_angles_rad,
        samples_per_tooth=samples_per_tooth,
        first_cycle=c0,
        window_width=window_width,
    ):
        out[avg.shaft] = avg
    n = len(planet_angles_rad)
    period = ring_teeth // n if ring_teeth % n == 0 else ring_teeth
    out['ring'] = synchronous_average(
        y,
        period,
        samples_per_tooth,
        first_cycle=c0,
        shaft='ring',
        revolutions_multiple=math.lcm(period, common) // period,
    )
    sigma2 = white_noise_variance(y)
    return {k: replace(a, noise_m2=sigma2 * a.inverse_count) for k, a in out.items()}


@fill_doc(DOC_FRAGMENTS)
def pair_averages(
    x: np.ndarray,
    sample_rate_hz: float,
    mesh_phase_cycles: np.ndarray,
    *,
    pinion_teeth: int,
    gear_teeth: int,
    samples_per_tooth: int = 16,
    resampled: tuple[np.ndarray, int] | None = None,
) -> dict[str, SynchronousAverage]:
    """Synchronous averages of the two shafts of a fixed-axis gear pair from one record.

    ``'pinion'`` (period Z_1 mesh cycles: one pinion turn) and ``'gear'`` (period Z_2 mesh
    cycles: one gear turn), the plain TSA of each shaft (:func:`synchronous_average`). Both
    average a whole number of ``lcm(Z_1, Z_2)``-cycle periods where one fits (the pair back
    in the same relative position: ``lcm / Z_1`` pinion turns, ``lcm / Z_2`` gear turns), so
    that the other shaft's synchronous content cancels exactly instead of leaving ``1/M`` of
    itself. A local tooth fault recurs once per turn of its own shaft, so it adds to its
    shaft's average in full and spreads over the other's.

    Parameters
    ----------
    {record}
    pinion_teeth, gear_teeth : int
        Z_1, Z_2.
    {samples_per_tooth}
    {resampled}

    Returns
    -------
    dict of str to SynchronousAverage
        ``'pinion'``, ``'gear'``, each with its ``noise_m2`` from the record's
        :func:`white_noise_variance`.

    Raises
    ------
    TSAError
        When the record holds less than one turn of either shaft, or its phase does not
        increase.
    """
    y, c0 = resampled or angular_resample(x, sample_rate_hz, mesh_phase_cycles, samples_per_tooth)
    common = math.lcm(int(pinion_teeth), int(gear_teeth))
    out = {
        shaft: synchronous_average(
            y,
            int(teeth),
            samples_per_tooth,
            first_cycle=c0,
            shaft=shaft,
            revolutions_multiple=common // int(teeth),
        )
        for shaft, teeth in (('pinion', pinion_teeth), ('gear', gear_teeth))
    }
    sigma2 = white_noise_variance(y)
    return {k: replace(a, noise_m2=sigma2 * a.inverse_count) for k, a in out.items()}


# --------------------------------------------------------------------------- fault lattices
def _gcd(a: Fraction, b: Fraction) -> Fraction:
    """Greatest common divisor of two positive rationals (the coarsest common lattice)."""
    return Fraction(
        math.gcd(a.numerator * b.denominator, b.numerator * a.denominator),
        a.denominator * b.denominator,
    )


#: Name of the sun's unmodulated fault comb on the ring lattice
#: (:meth:`FaultLattice.comb_bins`; ``lattice_powers`` keys ``'sun_comb'``, ``'sun_comb_lines'``).
SUN_COMB = 'sun_comb'
#: Name of the ring lattice's lines off the sun's comb (:meth:`FaultLattice.comb_bins`).
RING_REST = 'ring_rest'


@dataclass(frozen=True)
class FaultLattice:
    """The mesh orders at which a local tooth fault of each member of a planetary stage can
    put energy, as lattices of the order ``1 / period`` (orders counted per mesh cycle).

    Attributes
    ----------
    period : int
        Common period P [mesh cycles] of every member's fault signature (for Z_s = 18,
        Z_p = 27, Z_r = 72, N = 3: P = 216, three carrier revolutions).
    step : Mapping[str, int]
        Lattice step of each member in units of ``1 / P``: its fault lines lie at the
        orders ``j step / P``, j = 1, 2, ... (ring 9, sun 3, planet 1 for that set).
    comb : Mapping[str, int]
        Step of each member's *unmodulated* fault comb in units of ``1 / P``: the orders
        at which its faulty tooth meets a mating tooth, before the path to the sensor
        modulates it (sun ``P N / Z_s``, planet ``P / Z_p``, ring ``P N / Z_r``; 36, 8 and
        9 for that set). Empty when not known.
    """

    period: int
    step: Mapping[str, int]
    comb: Mapping[str, int] = field(default_factory=lambda: MappingProxyType({}))

    def own_bins(self, j: np.ndarray) -> dict[str, np.ndarray]:
        """Masks over lattice indices ``j`` (order ``j / P``) of each member's *own* lines:
        those on its lattice and on no coarser member's lattice (a coarser lattice is one
        with a larger step that the member's step divides).

        Parameters
        ----------
        j : ndarray of int
            Lattice indices (orders ``j / period``).
        """
        j = np.asarray(j)
        out = {}
        for m, s in self.step.items():
            mask = j % s == 0
            for other, t in self.step.items():
                if other != m and t > s and t % s == 0:
                    mask &= j % t != 0
            out[m] = mask
        return out

    def comb_bins(self, j: np.ndarray) -> dict[str, np.ndarray]:
        """Masks over lattice indices ``j`` that split the ring lattice (for a fixed ring
        the coarsest one: every other member's step divides it) by the sun's unmodulated
        fault comb, when that comb lies on it.

        The sun's fault comb (:attr:`comb`) is a sub-lattice of the ring's when
        ``Z_r / Z_s`` is whole (for Z_s = 18, Z_r = 72, N = 3 the sun's comb
        ``N / Z_s = 1/6`` lies on the ring's ``1/24``); a sun fault that the path to the
        sensor modulates little puts most of its energy there, on the ring's lines. The
        masks have fixed names: :data:`SUN_COMB` (``'sun_comb'``), the lines of the sun's
        comb, and :data:`RING_REST` (``'ring_rest'``), the ring lattice's other lines; the
        mesh harmonics (``j`` a multiple of P) are in neither. Empty when the sun's comb
        does not lie on the ring lattice, or when another member's comb lies on it too
        (the combs would not be told apart).

        Parameters
        ----------
        j : ndarray of int
            Lattice indices (orders ``j / period``).
        """
        j = np.asarray(j)
        c = self.step.get('ring')
        if c is None or any(c % s or (s == c and m != 'ring') for m, s in self.step.items()):
            return {}  # the ring's is not the one coarsest lattice

        def on_ring(s: int | None) -> bool:
            return s is not None and s > c and s % c == 0

        others = [m for m, s in self.comb.items() if m not in ('sun', 'ring') and on_ring(s)]
        s = self.comb.get('sun')
        if not on_ring(s) or others:
            return {}
        on = (j % c == 0) & (j % self.period != 0)
        comb = on & (j % s == 0)
        return {SUN_COMB: comb, RING_REST: on & ~comb}


def fault_lattice(
    sun_teeth: int, planet_teeth: int, ring_teeth: int, n_planets: int
) -> FaultLattice:
    """The fault lattices of a planetary stage with a fixed ring (see :class:`FaultLattice`).

    With the sensor on the ring, each planet is heard through a path that depends on its
    angle to the sensor (period one carrier revolution, ``Z_r`` mesh cycles: orders
    ``n / Z_r``). A local tooth fault is an event train modulated by that path:

    - **ring**: the faulty tooth is met by a planet every ``Z_r / N`` mesh cycles, always at
      the same place under the sensor: orders ``k N / Z_r`` (the planet-pass lattice, on
      which the healthy planet-pass modulation lies too);
    - **sun**: the faulty tooth meets a planet every ``Z_s / N`` cycles, each time another
      planet at another angle to the sensor: orders ``k N / Z_s + n / Z_r``;
    - **planet**: the faulty tooth meets the sun and the ring once per planet turn
      (``Z_p`` cycles), carried round past the sensor: orders ``k / Z_p + n / Z_r``.

    Each lattice is spanned by the gcd of its generators: ``gcd(N / Z_r)``,
    ``gcd(N / Z_s, 1 / Z_r)``, ``gcd(1 / Z_p, 1 / Z_r)``; ``P`` is the lcm of their
    denominators. For Z_s = 18, Z_p = 27, Z_r = 72, N = 3: steps 1/24, 1/72, 1/216, so the
    ring's lines are a subset of the sun's and the sun's of the planet's, and what tells
    the members apart is the energy *off* the coarser lattices.

    Parameters
    ----------
    sun_teeth, planet_teeth, ring_teeth : int
        Tooth numbers Z_s, Z_p, Z_r.
    n_planets : int
        Number of planets N (equally spaced).
    """
    if min(sun_teeth, planet_teeth, ring_teeth, n_planets) < 1:
        raise TSAError('fault lattice: tooth numbers and planet count must be >= 1')
    c = Fraction(1, ring_teeth)
    spacing = {
        'sun': _gcd(Fraction(n_planets, sun_teeth), c),
        'planet': _gcd(Fraction(1, planet_teeth), c),
        'ring': Fraction(n_planets, ring_teeth),
    }
    period = math.lcm(*(f.denominator for f in spacing.values()))
    comb = {
        'sun': Fraction(n_planets, sun_teeth),
        'planet': Fraction(1, planet_teeth),
        'ring': Fraction(n_planets, ring_teeth),
    }
    return FaultLattice(
        period,
        MappingProxyType({m: int(f * period) for m, f in spacing.items()}),
        MappingProxyType({m: int(f * period) for m, f in comb.items()}),
    )


@fill_doc(DOC_FRAGMENTS)
def lattice_powers(
    x: np.ndarray,
    sample_rate_hz: float,
    mesh_phase_cycles: np.ndarray,
    lattice: FaultLattice,
    *,
    samples_per_tooth: int = 16,
    orders: tuple[float, float] = (0.25, 6.0),
    exclude_orders: Sequence[float] = (),
    cap: float = 30.0,
    resampled: tuple[np.ndarray, int] | None = None,
) -> dict[str, float]:
    """Synchronous line power of each member's own fault lines over the local noise.

    The record is resampled in the mesh-phase domain (:func:`angular_resample`) and cut to
    ``M`` whole periods of ``P = lattice.period`` mesh cycles; its periodogram
    ``X_b = |DFT(y)_b|^2`` has bins at the orders ``b / (M P)``. The *synchronous* bins
    ``b = j M`` hold the P-periodic part (the synchronous average over P cycles, M
    averages); the ``M - 1`` bins between two synchronous bins hold only what is not
    P-periodic (noise, other machinery, smearing). Each synchronous bin is normalised by
    the mean of the non-synchronous bins within one lattice step on either side,

        p_j = X_{jM} / mean(X_b, 0 < |b - jM| < M),

    so ``p_j`` is about 1 for noise, whatever the noise level, gain or transfer path.
    The value of member m is the mean of ``p_j``, each limited to ``cap``, over its own
    lines (:meth:`FaultLattice.own_bins`) within ``orders`` (orders of f_m),

        G_m = mean_j min(p_j, cap),

    a winsorised mean: a local fault raises many lines out of the noise at once and moves
    it, while a line far above the noise for another reason (a healthy asymmetry between
    the planets, a machinery line on a synchronous bin) counts as one line present, not by
    its power, and its fluctuations do not.

    Parameters
    ----------
    {record}
    lattice : FaultLattice
        The stage's fault lattices (:func:`fault_lattice`).
    samples_per_tooth : int
        Points per mesh cycle of the angular resampling (Nyquist ``samples_per_tooth / 2``
        orders).
    orders : tuple of float
        Band of mesh orders examined ``(lo, hi)``; ``hi`` is capped at 0.4
        ``samples_per_tooth`` (the resampling's anti-alias cut-off).
    exclude_orders : sequence of float
        Orders (per mesh cycle) whose harmonics are left out, e.g. the input shaft's
        rotation ``1 / (mesh cycles per revolution)``: unbalance and misalignment put lines
        there whatever the gears' condition.
    cap : float
        Largest ratio a line counts with (30: 15 dB over the noise).
    {resampled}

    Returns
    -------
    dict
        ``{member: G_m}``, ``{member}_lines``: the number of its own lines, and
        ``periods``: M; and, when the sun's fault comb lies on the ring lattice, the same
        mean over the two parts of :meth:`FaultLattice.comb_bins`, under the fixed names
        :data:`SUN_COMB` (``'sun_comb'``) and :data:`RING_REST` (``'ring_rest'``), with
        their ``..._lines``.

    Raises
    ------
    TSAError
        When the record holds fewer than 2 periods of P mesh cycles (no bin between two
        synchronous ones) or the band holds no line of a member.
    """
    if not cap > 1:
        raise TSAError(f'fault lattice: cap must be > 1 (got {cap!r})')
    y, _ = resampled or angular_resample(x, sample_rate_hz, mesh_phase_cycles, samples_per_tooth)
    p = lattice.period
    m = (y.size // samples_per_tooth) // p
    if m < 2:
        raise TSAError(
            f'fault lattice: the record holds {y.size // samples_per_tooth} mesh cycles, '
            f'fewer than 2 periods of {p}'
        )
    y = y[: m * p * samples_per_tooth]
    power = np.abs(np.fft.rfft(y - y.mean())) ** 2
    lo, hi = orders
    hi = min(hi, 0.4 * samples_per_tooth)
    j = np.arange(max(1, math.ceil(lo * p)), math.floor(hi * p) + 1)
    j = j[(j + 1) * m < power.size]
    sync = power[j * m]
    offsets = np.concatenate([np.arange(-m + 1, 0), np.arange(1, m)])
    noise = power[j[:, None] * m + offsets[None, :]].mean(axis=1)
    ratio = sync / np.maximum(noise, 1e-300)
    keep = np.ones(j.size, dtype=bool)
    for order in exclude_orders:
        step = order * p  # harmonics of this order at j = h * step
        near = np.abs(j / step - np.round(j / step)) * step
        keep &= near > 0.5
    out: dict[str, float] = {'periods': float(m)}
    for member, mask in lattice.own_bins(j).items():
        mask = mask & keep
        if not mask.any():
            raise TSAError(f'fault lattice: no {member} line within orders {lo:g}-{hi:g}')
        out[member] = float(np.mean(np.minimum(ratio[mask], cap)))
        out[f'{member}_lines'] = float(mask.sum())
    for name, mask in lattice.comb_bins(j).items():
        mask = mask & keep
        if mask.any():
            out[name] = float(np.mean(np.minimum(ratio[mask], cap)))
            out[f'{name}_lines'] = float(mask.sum())
    return out
