#!/usr/bin/env python3
"""Does a noise-limited detector reach the faults the pipeline misses?

``coherent_lattice.py`` compares line *powers* with a baseline learned on another run of the
rig; what limits it at high SNR is how much the healthy lines differ between two runs, not
the noise. This benchmark removes the healthy content instead: within one run, where the
shaft angle integrated from the speed input is continuous, it subtracts the complex
synchronous average of a reference record from that of a later record, line by line. What
a healthy machine puts on a line cancels; what is left is the noise of the two averages and
whatever changed, so the statistic's spread under no change follows from the noise alone
and needs no healthy run to set it.

For each member m of the stage (:func:`~planetary_monitor.dsp.tsa.fault_lattice`: its
lattice step gives its period ``p_m`` mesh cycles) the run's first channel is resampled on
the mesh phase integrated from the speed input (16 points per mesh cycle, the pipeline's
resampling) and cut into periods of ``p_m`` cycles aligned on the absolute phase; ``C_k,j``
is the DFT of period k at line j (order ``j / p_m``). Over the periods of a record,

    A_j = mean_k C_k,j,    v_j = sum_k |C_k,j - A_j|^2 / ((K - 1) K),

``v_j`` pooled over the 17 lines around j. With ``R`` the reference record and ``T`` the
record under test,

    z_j = |A_j(T) - A_j(R)|^2 / (v_j(T) + v_j(R)),    Z_m = (sum_j z_j - L) / sqrt(L),

over the L lines of m's lattice within orders 0.25-6 that are neither mesh harmonics nor
harmonics of the input shaft. With no change each ``z_j`` is about exponential with mean 1,
so ``Z_m`` is about standard normal: a fault that adds lines out of the noise raises it by
many units.

The records of every case of the detection evaluation's grid (``detection_eval.make_cases``,
the same rigs and cache): the reference ``REFERENCE_S`` (after the ramp and the load step of
the variants, before the onset) and the record under test ``RECORD_S`` (from just after the
onset to the end of the 30 s that D allows). A healthy run's ``Z_m`` is the spread under no
fault; a faulty case is counted as *reached* when its largest ``Z_m`` exceeds the largest of
every healthy run's, and counted a second time when it exceeds the fixed limit
``Z_LIMIT`` (5) that the noise alone would set. It prints the healthy runs' values, every
faulty case of severity >= 0.1 with whether the pipeline (``detection_eval.run_case``)
detected it, and last

    vector_change healthy_max Z reached K misses_reached M over_z5 K5 misses_over_z5 M5
        of N faults, P misses

(on one line).

``--statistic scan`` (``--scan-cycles W``, default 2) replaces ``Z_m`` by the scan
``S_m`` (:func:`change_scan`): a tooth fault adds its change once per period, within a few
mesh cycles of it, so the whitened change is taken back to a waveform over the period and
``S_m`` is the largest energy in a window of ``W`` mesh cycles sliding round it, as the
standard normal deviate of its probability with no change (the look elsewhere over the
period included; :func:`scan_null`). Its upper tail is standard normal with no change, as
``Z_m``'s is, so ``Z_LIMIT`` means the same; the summary line then starts
``vector_change_scan cycles W``.

The reference is the run's own healthy record, so it is short: the runs are healthy for
15 s, and the ramp and the load step of the variants end at 8 s. Its noise then dominates
the difference (6 s against 29 s). ``--reference`` sets another span; with ``--variant
steady`` (the steady runs only, healthy ones included) it can start at the run's start.

Usage (the rig streams as ``detection_eval.py --cache``)::

    .venv/bin/python benchmarks/vector_change.py --split dev --cache DIR
    .venv/bin/python benchmarks/vector_change.py --variant steady --reference 0.5 14.5 --cache DIR
    .venv/bin/python benchmarks/vector_change.py --split dev --cache DIR --statistic scan
"""

from __future__ import annotations

import argparse
import functools
import math
import sys
from pathlib import Path
from typing import NamedTuple

import numpy as np
from scipy import linalg, optimize, special

sys.path.insert(0, str(Path(__file__).resolve().parent))

import detection_eval as de  # noqa: E402

from planetary_monitor.dsp import tsa  # noqa: E402
from planetary_monitor.gearbox.kinematics import kinematics  # noqa: E402
from planetary_monitor.units import rad_s_to_hz  # noqa: E402

MEMBERS = ('sun', 'planet', 'ring')
#: The reference record and the record under test [s from the first sample fed].
REFERENCE_S = (de.STEP_S + 0.5, de.ONSET_S - 0.5)
RECORD_S = (de.ONSET_S + 0.5, de.ONSET_S + de.WITHIN_S - 0.5)
SAMPLES_PER_TOOTH = 16
POOL_LINES = 17
ORDERS = (0.25, 6.0)
#: A fixed limit on Z, as the noise alone sets it (one-sided 5 sigma of a standard normal).
Z_LIMIT = 5.0
#: The statistics of ``--statistic``: the energy ``Z`` over all lines, the scan ``S``.
STATISTICS = ('energy', 'scan')


def period_spectra(
    x: np.ndarray, sample_rate_hz: float, phase_cycles: np.ndarray, period: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The DFT of every whole period of ``period`` mesh cycles of a record, aligned on the
    absolute phase (each period starts at a multiple of ``period`` cycles).

    Parameters
    ----------
    x : ndarray, shape (n,)
        The record [signal units].
    sample_rate_hz : float
        Sampling rate [Hz].
    phase_cycles : ndarray, shape (n,)
        The mesh phase at each sample [cycles], strictly increasing.
    period : int
        Period length [mesh cycles].

    Returns
    -------
    spectra : ndarray, shape (K, period * SAMPLES_PER_TOOTH // 2 + 1)
        ``C_k,j``: line j is the order ``j / period``.
    start_s, end_s : ndarray, shape (K,)
        When each period starts and ends [s from the record's first sample].
    """
    y, c0 = tsa.angular_resample(x, sample_rate_hz, phase_cycles, SAMPLES_PER_TOOTH)
    q = period * SAMPLES_PER_TOOTH
    i0 = (math.ceil(c0 / period) * period - c0) * SAMPLES_PER_TOOTH
    k = (y.size - i0) // q
    if k < 1:
        raise ValueError(f'period_spectra: the record holds no whole period of {period} cycles')
    t = np.arange(x.size) / sample_rate_hz
    edges = c0 + (i0 + np.arange(k + 1) * q) / SAMPLES_PER_TOOTH
    times = np.interp(edges, phase_cycles, t)
    spectra = np.fft.rfft(y[i0 : i0 + k * q].reshape(k, q), axis=1)
    return spectra, times[:-1], times[1:]


def record_average(spectra: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(A_j, v_j)`` of the periods of one record: their mean and the variance of that mean,
    pooled over ``POOL_LINES`` lines (see the module text).

    Parameters
    ----------
    spectra : ndarray, shape (K, lines)
        The record's period spectra, K >= 2.
    """
    k = spectra.shape[0]
    if k < 2:
        raise ValueError(f'record_average: {k} period(s); the variance needs at least 2')
    mean = spectra.mean(axis=0)
    var = np.sum(np.abs(spectra - mean) ** 2, axis=0) / ((k - 1) * k)
    return mean, np.convolve(var, np.ones(POOL_LINES) / POOL_LINES, mode='same')


def change_z(
    reference: tuple[np.ndarray, np.ndarray], record: tuple[np.ndarray, np.ndarray], lines
) -> float:
    """``Z = (sum_j z_j - L) / sqrt(L)`` over the lines ``lines`` (see the module text).

    Parameters
    ----------
    reference, record : tuple of ndarray
        ``(A_j, v_j)`` of each record (:func:`record_average`).
    lines : ndarray of bool or int
        The lines counted.
    """
    (a0, v0), (a1, v1) = reference, record
    z = (np.abs(a1 - a0) ** 2 / (v0 + v1))[lines]
    if not z.size:
        raise ValueError('change_z: no line to count')
    return float((z.sum() - z.size) / math.sqrt(z.size))


#: Monte-Carlo draws of :func:`scan_null` (their seed is fixed: the calibration is the same
#: on every call), and the upper-tail probability at which it matches ``n_eff`` to them.
SCAN_DRAWS = 2000
SCAN_SEED = 20261224
SCAN_TAIL = 0.05
#: The most negative ``S`` reported (a record that changed less than the noise predicts).
SCAN_FLOOR = -8.0


class ScanNull(NamedTuple):
    """The law of :func:`change_scan`'s local energy ``E(n)`` with no change
    (:func:`scan_null`)."""

    #: The eigenvalues ``lambda_i`` of the window's covariance (``E(n) = sum_i lambda_i X_i``,
    #: ``X_i`` unit exponential) [dimensionless].
    eigenvalues: np.ndarray
    #: Effective number of independent windows over the period at the level ``e_tail``.
    n_eff: float
    #: The level that a fraction ``SCAN_TAIL`` of the Monte-Carlo maxima exceed.
    e_tail: float

    @property
    def mean(self) -> float:
        """``E[E(n)] = sum_i lambda_i`` (the window's length in samples)."""
        return float(self.eigenvalues.sum())

    @property
    def sd(self) -> float:
        """``sd[E(n)] = (sum_i lambda_i^2)^(1/2)``."""
        return float(np.sqrt(np.sum(self.eigenvalues**2)))

    def log_window_tail(self, e: float) -> float:
        """``log P(E(n) > e)`` of one window [natural log of a probability].

        The Lugannani-Rice saddlepoint approximation of the tail of ``sum_i lambda_i X_i``:
        with ``K(t) = -sum_i log(1 - lambda_i t)``, ``K'(t_s) = e``,
        ``w = sign(t_s) (2 (t_s e - K(t_s)))^(1/2)`` and ``u = t_s K''(t_s)^(1/2)``,

            P(E > e) = 1 - Phi(w) + phi(w) (1 / u - 1 / w),

        computed in logs so that it holds far into the tail. At ``e`` within 1e-6 of the
        mean, the normal tail of the mean and ``sd``.

        Parameters
        ----------
        e : float
            The local energy [dimensionless].
        """
        lam = self.eigenvalues
        if abs(e - self.mean) < 1e-6 * self.mean or e <= 0:
            return float(special.log_ndtr((self.mean - e) / self.sd))

        def slope(t):
            return float(np.sum(lam / (1 - lam * t))) - e

        top = 1 / lam.max()
        if e > self.mean:
            t = optimize.brentq(slope, 0.0, top * (1 - 1e-15), xtol=1e-300, rtol=1e-14)
        else:
            lo = -1.0
            while slope(lo) > 0:
                lo *= 2
            t = optimize.brentq(slope, lo, 0.0, xtol=1e-300, rtol=1e-14)
        k = -float(np.sum(np.log1p(-lam * t)))
        w = math.copysign(math.sqrt(max(2 * (t * e - k), 0.0)), t)
        u = t * math.sqrt(float(np.sum(lam**2 / (1 - lam * t) ** 2)))
        if w < 5:
            return math.log(max(float(special.ndtr(-w)) + _phi(w) * (1 / u - 1 / w), 1e-300))
        # 1 - Phi(w) = phi(w) m(w), m the Mills ratio
        mills = math.sqrt(math.pi / 2) * float(special.erfcx(w / math.sqrt(2)))
        return -w * w / 2 - 0.5 * math.log(2 * math.pi) + math.log(mills + 1 / u - 1 / w)

    def log_p(self, e: float) -> float:
        """``log P(max_n E(n) > e) = log(1 - (1 - P(E(n) > e))^n_eff)``.

        Parameters
        ----------
        e : float
            The largest local energy over the period [dimensionless].
        """
        log_g = self.log_window_tail(e)
        n = self.n_eff * math.sqrt(max(e, self.e_tail) / self.e_tail)
        if log_g < -30:  # 1 - (1 - g)^n = n g to 1e-12
            return math.log(n) + log_g
        return math.log(-math.expm1(n * math.log1p(-math.exp(log_g))))


def _phi(w: float) -> float:
    return math.exp(-w * w / 2) / math.sqrt(2 * math.pi)


def scan_lags(lines: np.ndarray) -> np.ndarray:
    """``R(k) = (1/L) sum_{j in lines} exp(2 pi i j k / q)``, k = 0 .. q - 1: the correlation
    ``E[w(n + k) w(n)*]`` of the whitened waveform of :func:`change_scan` with no change
    (``q = 2 (len(lines) - 1)`` samples per period, ``L`` lines counted).

    Parameters
    ----------
    lines : ndarray of bool, shape (q / 2 + 1,)
        The lines counted.
    """
    q = 2 * (lines.size - 1)
    full = np.zeros(q, complex)
    full[: lines.size] = lines
    return np.fft.ifft(full) * q / lines.sum()


def _scan_energy(d: np.ndarray, lines: np.ndarray, window: int) -> np.ndarray:
    """``E(n)`` of every window start n (rows: the line sets ``d``, shape (..., lines.size))."""
    q = 2 * (lines.size - 1)
    full = np.zeros(d.shape[:-1] + (q,), complex)
    full[..., : lines.size] = np.where(lines, d, 0.0)
    w = np.fft.ifft(full, axis=-1) * (q / math.sqrt(lines.sum()))
    p2 = np.abs(w) ** 2
    ext = np.concatenate([p2, p2[..., :window]], axis=-1)
    c = np.concatenate([np.zeros(d.shape[:-1] + (1,)), np.cumsum(ext, axis=-1)], axis=-1)
    return c[..., window : window + q] - c[..., :q]


@functools.lru_cache(maxsize=32)
def _scan_null_cached(mask: bytes, window: int) -> ScanNull:
    lines = np.frombuffer(mask, bool)
    r = scan_lags(lines)[:window]
    lam = np.linalg.eigvalsh(linalg.toeplitz(r, np.conj(r)))
    lam = lam[lam > 1e-9 * lam.max()]
    rng = np.random.default_rng(SCAN_SEED)
    e_max = []
    for n in np.diff(np.linspace(0, SCAN_DRAWS, 11).astype(int)):
        d = rng.standard_normal((n, lines.size)) + 1j * rng.standard_normal((n, lines.size))
        e_max.append(_scan_energy(d / math.sqrt(2), lines, window).max(axis=-1))
    e_tail = float(np.quantile(np.concatenate(e_max), 1 - SCAN_TAIL))
    g = math.exp(ScanNull(lam, 1.0, e_tail).log_window_tail(e_tail))
    return ScanNull(lam, math.log1p(-SCAN_TAIL) / math.log1p(-g), e_tail)


def scan_null(lines: np.ndarray, window: int) -> ScanNull:
    """The law of :func:`change_scan`'s local energy on the lines ``lines`` with no change.

    With no change the whitened differences ``d_j`` are independent circular complex
    Gaussian with ``E|d_j|^2 = 1``, so the waveform ``w(n)`` is circular complex Gaussian with
    ``E[w(a) w(b)*] = R(a - b)`` (:func:`scan_lags`; ``R(0) = 1``). The local energy over
    ``N_w = window`` samples is then, at every n, ``E(n) = sum_i lambda_i X_i`` with
    ``lambda_i`` the eigenvalues of the ``N_w x N_w`` Toeplitz matrix ``R(a - b)`` and ``X_i``
    independent unit exponentials:

        E[E(n)] = sum_i lambda_i = N_w,
        Var[E(n)] = sum_i lambda_i^2 = N_w + 2 sum_{k=1}^{N_w - 1} (N_w - k) |R(k)|^2,

    its tail by the saddlepoint approximation (:meth:`ScanNull.log_window_tail`). The look
    elsewhere: the largest ``E(n)`` over the period's ``q`` window starts is taken as the
    largest of ``n_eff`` independent windows, ``P(max > e) = 1 - (1 - G(e))^n_eff`` with
    ``G`` one window's tail. ``n_eff`` is set by ``M = SCAN_DRAWS`` Monte-Carlo draws of
    that noise on the lines (seed ``SCAN_SEED``): the level ``e*`` that a fraction
    ``SCAN_TAIL`` of their maxima exceed gives ``n_eff = log(1 - SCAN_TAIL) / log(1 -
    G(e*))``. So the law of the maximum is matched to the draws at that tail and carried
    further out by the exact window law; under ``e*`` it is not (there the windows are not
    independent and the maximum lies lower than the model puts it). Computed once per
    line set and window.

    Parameters
    ----------
    lines : ndarray of bool, shape (q / 2 + 1,)
        The lines counted (at least one).
    window : int
        Window length [samples], 1 .. q - 1.
    """
    lines = np.asarray(lines)
    if lines.dtype != bool or lines.ndim != 1 or lines.size < 2:
        raise ValueError('scan_null: lines must be a boolean mask of the period lines')
    if not lines.any():
        raise ValueError('scan_null: no line to count')
    q = 2 * (lines.size - 1)
    if not (isinstance(window, (int, np.integer)) and 1 <= window < q):
        raise ValueError(f'scan_null: window {window!r} must be a whole 1 .. {q - 1} samples')
    return _scan_null_cached(lines.tobytes(), int(window))


def change_scan(
    reference: tuple[np.ndarray, np.ndarray],
    record: tuple[np.ndarray, np.ndarray],
    lines: np.ndarray,
    window_cycles: int = 2,
) -> float:
    """The scan statistic ``S``: the largest local energy of the whitened change over the
    member's period, as the standard normal deviate of its tail with no change.

    On the ``L`` lines counted (``lines``; zero elsewhere) the change is whitened,

        d_j = (A_j(T) - A_j(R)) / sqrt(v_j(T) + v_j(R))    [dimensionless],

    and taken to one period of ``q = 2 (lines.size - 1)`` samples (``SAMPLES_PER_TOOTH`` per
    mesh cycle) as the analytic waveform

        w(n) = L^(-1/2) sum_j d_j exp(2 pi i j n / q),    n = 0 .. q - 1,

    whose ``|w(n)|^2`` is the change's squared envelope at ``n / 16`` mesh cycles into the
    period (in units of its mean with no change). A tooth fault puts its change within a
    few mesh cycles of the period; the energy ``Z`` of :func:`change_z` (from
    ``sum_n |w(n)|^2 = sum_j |d_j|^2``) spreads its test over all of it. Over a window of
    ``N_w = 16 window_cycles`` samples sliding round the period,

        E(n) = sum_{k=0}^{N_w - 1} |w((n + k) mod q)|^2,    e = max_n E(n),
        p = P(max_n E(n) > e | no change),    S = Phi^-1(1 - p),

    ``p`` from :func:`scan_null` (the exact law of one window, an effective number of
    windows matched to Monte-Carlo draws), ``Phi`` the standard normal law. So ``S`` over 5
    has the probability with no change that a standard normal has, as ``Z`` over 5 does; in
    the upper tail ``S`` is standard normal, under its median it lies lower (the draws'
    median ``S`` is about -0.3 for the periods of the benchmark's members). ``S`` is
    floored at ``SCAN_FLOOR``.

    Parameters
    ----------
    reference, record : tuple of ndarray
        ``(A_j, v_j)`` of each record (:func:`record_average`), shape (q / 2 + 1,) each.
    lines : ndarray of bool, shape (q / 2 + 1,)
        The lines counted (:func:`member_lines`).
    window_cycles : int
        The window ``W`` [mesh cycles], at least 1 and under the period.

    Returns
    -------
    float
        ``S`` [standard normal deviate].
    """
    (a0, v0), (a1, v1) = reference, record
    lines = np.asarray(lines)
    if not (isinstance(window_cycles, (int, np.integer)) and window_cycles >= 1):
        raise ValueError(f'change_scan: window_cycles {window_cycles!r} must be a whole >= 1')
    if lines.dtype != bool or lines.shape != np.shape(a0):
        raise ValueError('change_scan: lines must be a boolean mask, one per line of the spectra')
    if not lines.any():
        raise ValueError('change_scan: no line to count')
    window = int(window_cycles) * SAMPLES_PER_TOOTH
    null = scan_null(lines, window)
    d = np.where(lines, (a1 - a0) / np.sqrt(np.where(lines, v0 + v1, 1.0)), 0.0)
    log_p = null.log_p(float(_scan_energy(d, lines, window).max()))
    return max(float(-special.ndtri_exp(min(log_p, -1e-16))), SCAN_FLOOR)


def member_lines(period: int, n_lines: int, mesh_per_rev: float) -> np.ndarray:
    """The lines of a member's lattice counted by :func:`change_z`: orders ``j / period``
    within ``ORDERS``, no mesh harmonic (j a multiple of ``period``) and no harmonic of the
    input shaft (order ``1 / mesh_per_rev``).

    Parameters
    ----------
    period : int
        The member's period [mesh cycles].
    n_lines : int
        Lines of the period spectra.
    mesh_per_rev : float
        Mesh cycles per input-shaft revolution.
    """
    j = np.arange(n_lines)
    order = j / period
    keep = (order >= ORDERS[0]) & (order <= ORDERS[1]) & (j % period != 0)
    shaft = order * mesh_per_rev  # input-shaft harmonic number
    return keep & (np.abs(shaft - np.round(shaft)) * period / mesh_per_rev > 0.5)


def vector_case(
    case: de.Case,
    cache: Path | None = None,
    reference_s: tuple[float, float] = REFERENCE_S,
    statistic: str = 'energy',
    scan_cycles: int = 2,
) -> dict:
    """One case: the pipeline's detection and the statistic of every member (see the module
    text), against the reference record ``reference_s`` [s].

    Parameters
    ----------
    case : detection_eval.Case
        The case.
    cache : Path or None
        The rig-stream cache (``detection_eval.case_streams``).
    reference_s : tuple of float
        The reference record [s].
    statistic : str
        ``'energy'``: ``Z_m`` (:func:`change_z`); ``'scan'``: ``S_m`` (:func:`change_scan`).
    scan_cycles : int
        The scan's window [mesh cycles].
    """
    if statistic not in STATISTICS:
        raise ValueError(f'vector_case: statistic {statistic!r} is none of {STATISTICS}')
    gearset = de.load_gearset('dong2021')
    streams = de.case_streams(case, cache)
    speeds, samples, _ = streams[1]
    detected = de.run_case(case, cache, streams=streams)['detected']
    x = samples[:, 0, :].reshape(-1).astype(float)
    x = x - x.mean()
    stamps = (np.arange(len(speeds)) + 0.5) * de.BLOCK / de.FS
    k = kinematics(gearset, case.speed_rpm)
    mesh_per_rev = k.sun_teeth * k.ring_teeth / (k.sun_teeth + k.ring_teeth)
    phase = tsa.mesh_phase_from_speed(
        np.arange(x.size) / de.FS, stamps, rad_s_to_hz(np.asarray(speeds, float)), mesh_per_rev
    )
    lattice = tsa.fault_lattice(k.sun_teeth, k.planet_teeth, k.ring_teeth, k.n_planets)
    z = {}
    for m in MEMBERS:
        period = lattice.period // lattice.step[m]
        spectra, start, end = period_spectra(x, de.FS, phase, period)

        def record(span, spectra=spectra, start=start, end=end):
            return record_average(spectra[(start >= span[0]) & (end <= span[1])])

        lines = member_lines(period, spectra.shape[1], mesh_per_rev)
        if statistic == 'scan':
            z[m] = change_scan(record(reference_s), record(RECORD_S), lines, scan_cycles)
        else:
            z[m] = change_z(record(reference_s), record(RECORD_S), lines)
    return {'case': case, 'detected': detected, 'z': z}


def vector_lines(
    results: list[dict],
    z_limit: float = Z_LIMIT,
    reference_s: tuple = REFERENCE_S,
    scan_cycles: int | None = None,
) -> list[str]:
    """The report of :func:`vector_case` results; last, the summary line (``vector_change
    ...``, or with ``scan_cycles`` ``vector_change_scan cycles W ...``).

    Parameters
    ----------
    results : list of dict
        :func:`vector_case` of every case (healthy and faulty).
    z_limit : float
        The fixed limit of the second count: a faulty case whose largest ``Z_m`` exceeds it.
    reference_s : tuple of float
        The reference record the results were computed against [s] (for the heading).
    scan_cycles : int or None
        None: the results are the energy ``Z``; else the scan ``S`` of that window [mesh
        cycles] (the headings and the summary line say so).
    """
    healthy = [r for r in results if not r['case'].member]
    faulty = [r for r in results if r['case'].member and r['case'].severity >= 0.1]
    if not healthy or not faulty:
        raise ValueError('vector_lines: needs healthy runs and faulty cases of severity >= 0.1')

    def row(r):
        c = r['case']
        zs = ' '.join(f'{r["z"][m]:<+9.1f}' for m in MEMBERS)
        return f'{c.index:<4} {c.label:<8} {c.severity:<5g} {c.speed_rpm:<6g} {c.snr_db:<6g} ' + (
            f'{c.variant:<10} {zs}'
        )

    top = max(max(r['z'].values()) for r in healthy)
    head = 'case class    sev   rpm    snr_dB variant    ' + ' '.join(f'{m:<9}' for m in MEMBERS)
    name = 'Z' if scan_cycles is None else 'S'
    what = (
        'Z: standard normal with no change'
        if scan_cycles is None
        else f'S: scan over {scan_cycles:g} mesh cycles, its upper tail standard normal with '
        'no change'
    )
    lines = [
        f'vector change of the synchronous averages, reference {reference_s[0]:g}-'
        f'{reference_s[1]:g} s, record {RECORD_S[0]:g}-{RECORD_S[1]:g} s ({what})',
        f'healthy runs ({len(healthy)}), largest {name} {top:+.1f}',
        head,
        *map(row, healthy),
        '',
        f'faulty cases, severity >= 0.1 ({len(faulty)}); reached: largest {name} over the '
        'healthy largest',
        head + ' pipeline reached',
    ]
    reached = missed = over = missed_over = 0
    for r in faulty:
        best = max(r['z'].values())
        hit = best > top
        reached += hit
        missed += hit and not r['detected']
        over += best > z_limit
        missed_over += best > z_limit and not r['detected']
        lines.append(f'{row(r)} {"yes" if r["detected"] else "no":<8} {"yes" if hit else "no"}')
    misses = sum(not r['detected'] for r in faulty)
    label = (
        'vector_change' if scan_cycles is None else f'vector_change_scan cycles {scan_cycles:g}'
    )
    lines.append(
        f'{label} healthy_max {top:.1f} reached {reached} misses_reached {missed} '
        f'over_z{z_limit:g} {over} misses_over_z{z_limit:g} {missed_over} of {len(faulty)} '
        f'faults, {misses} misses'
    )
    return lines


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    de.add_grid_arguments(ap)
    de.add_case_arguments(ap)
    ap.add_argument(
        '--variant', choices=de.VARIANTS, help='only the cases of this variant (healthy too)'
    )
    ap.add_argument(
        '--reference',
        type=float,
        nargs=2,
        default=REFERENCE_S,
        metavar=('START', 'END'),
        help='the reference record [s]; it must end before the onset',
    )
    ap.add_argument(
        '--statistic',
        choices=STATISTICS,
        default='energy',
        help='energy: Z over all lines of each lattice (default); scan: S, the largest local '
        'energy of the whitened change over a window sliding round the period',
    )
    ap.add_argument(
        '--scan-cycles',
        type=int,
        default=2,
        metavar='W',
        help='the scan window [mesh cycles] (default 2; with --statistic scan)',
    )
    args = ap.parse_args(argv)
    if args.scan_cycles < 1:
        ap.error(
            f'--scan-cycles must be a whole number of mesh cycles >= 1, got {args.scan_cycles}'
        )
    if not 0 <= args.reference[0] < args.reference[1] <= de.ONSET_S:
        ap.error(f'--reference must lie within 0-{de.ONSET_S:g} s, got {args.reference}')
    cases = de.grid_cases(args)
    if args.variant:
        cases = [c for c in cases if c.variant == args.variant]
    reference = tuple(args.reference)
    job = functools.partial(
        vector_case,
        cache=args.cache,
        reference_s=reference,
        statistic=args.statistic,
        scan_cycles=args.scan_cycles,
    )
    results = de.map_cases(job, cases, args.workers)
    scan = args.scan_cycles if args.statistic == 'scan' else None
    for line in vector_lines(results, reference_s=reference, scan_cycles=scan):
        print(line)
    return 0


if __name__ == '__main__':
    sys.exit(main())
