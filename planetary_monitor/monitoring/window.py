"""One analysis window, computed once and read by every check (ROS-free).

The pipeline cuts the analysed vibration channel into windows and hands each one to
:func:`analyse_window`, which computes everything the checks need, once, into a frozen
:class:`Window`:

1. the input speed over the window: the speed samples (speed topic, else the blocks' header
   speed) interpolated onto the window's samples; ``speed_rpm`` is their mean, ``spread_rpm``
   their range; the window is *steady* (stationary) when ``spread_rpm <=
   baseline_speed_bin_rpm / 2`` and the RMS of its second half is within
   ``stationarity_step_db`` of its first half's (``step_db = 20 log10(rms_2 / rms_1)``: a load
   step, a machine switched on nearby, a sensor knocked); only a steady window is compared
   with the baseline or learned, as a condition-monitoring system acquires under steady
   operating conditions only;
2. the spectrum: a Welch amplitude spectrum in Hz (``averages`` segments, 50 % overlap), or,
   when the relative speed variation ``(max - min) / mean`` exceeds
   ``order_tracking_threshold``, a computed-order-tracking spectrum with the sun (input)
   shaft as reference; every expected line is then in orders of the input shaft
   (``scale = 1 / f_input``, else ``scale = 1``);
3. the kinematics at ``speed_rpm`` (mesh frequency f_m, fault frequencies f_fault,m);
4. the sideband lines (:class:`SidebandLines`, computed once per window) and the line-energy
   indicators (:func:`line_indicators`) as shares of the window's mean square;
5. the baseline entry of the window's speed bin (None while learning or off-steady, with the
   reason) and the learned spread of the checks' statistics in it, the latest prediction
   stamped at or before the window's end, and the data-quality counts since the previous
   window (:class:`QualityCounts`).

A window that cannot be analysed spectrally (no speed, a speed below ``min_speed_rpm``, fewer
than half of its samples finite) has ``spectrum = None`` and says why in ``skipped``. A sample
beyond :data:`~planetary_monitor.dsp.data_quality.MAX_SAMPLE_MAGNITUDE` in magnitude counts as
a non-finite one here: it is zeroed like NaN and inf, and left out of every statistic.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from planetary_monitor.blocks import SampleBlock
from planetary_monitor.dsp import envelope, gear_indicators, indicators, severity, tsa
from planetary_monitor.dsp.data_quality import (
    ContinuityCounts,
    out_of_range_text,
    usable_mask,
)
from planetary_monitor.dsp.spectrum import Spectrum, amplitude_spectrum, order_spectrum
from planetary_monitor.errors import SeverityError, TSAError, WindowError
from planetary_monitor.gearbox.gearset import GearSet
from planetary_monitor.gearbox.kinematics import (
    FRACTIONAL_MESH_ORDERS,
    ParallelKinematics,
    kinematics,
)
from planetary_monitor.monitoring.baseline import Baseline
from planetary_monitor.monitoring.config import PipelineConfig
from planetary_monitor.status import Level
from planetary_monitor.units import rad_s_to_hz, rad_s_to_rpm

__all__ = [
    'Window',
    'Prediction',
    'SidebandLines',
    'QualityCounts',
    'analyse_window',
    'level_step_db',
    'failed_window',
    'sideband_lines',
    'line_indicators',
    'condition_indicators',
    'LATTICE_PREFIX',
    'LATTICE_SUN_COMB',
    'LATTICE_RING_REST',
    'prediction_from_block',
    'prediction_problem',
    'prediction_orders',
]


@dataclass(frozen=True)
class Prediction:
    """The lines of one predicted mesh-deflection block.

    Attributes
    ----------
    speed_rpm : float
        The block's input speed [rpm].
    orders : tuple of float
        The keys of ``amplitude_m``, sorted.
    amplitude_m : Mapping[float, float]
        Order of f_m (0.25, 0.5, 0.75, 1, 2, ...) -> predicted line amplitude [m], for the
        lines above ``predicted_line_fraction`` of the strongest.
    stamp_s : float
        The block's stamp [s].
    """

    speed_rpm: float
    orders: tuple[float, ...]
    amplitude_m: Mapping[float, float]
    stamp_s: float


@dataclass(frozen=True)
class SidebandLines:
    """Sideband offsets common to all members, and which member owns each.

    ``offsets`` (axis units) is the union over the members m of ``j f_fault,m`` (j >= 1, up to
    ``n_sidebands`` times the largest fault frequency, at most f_m / 2), offsets closer than
    3 bins merged; ``member[m]`` is a boolean mask over ``offsets``. The structure depends only
    on the tooth numbers, so line i is the same line at every speed.

    Attributes
    ----------
    offsets : ndarray
        The sideband offsets [axis units].
    member : Mapping[str, ndarray]
        Per member, the boolean mask of its lines over ``offsets``.
    """

    offsets: np.ndarray
    member: Mapping[str, np.ndarray]


@dataclass(frozen=True)
class QualityCounts:
    """Data-quality events of the vibration input since the previous window.

    Attributes
    ----------
    continuity : ContinuityCounts
        Lost, duplicate, reordered blocks, rate changes, timestamp jumps, restarts.
    nonfinite, clipped, samples : int
        Non-finite samples, clipped samples, samples received.
    out_of_range : tuple of (str, int)
        Per channel with any, its finite samples beyond
        :data:`~planetary_monitor.dsp.data_quality.MAX_SAMPLE_MAGNITUDE` in magnitude, by
        channel name.
    rejected : int
        Malformed messages rejected; ``last_rejected`` says why, for the last.
    last_rejected : str
        The last rejection's reason.
    dead_channels : frozenset of str
        Channels without signal.
    events : tuple of str
        Other data-quality events, one sentence each.
    implausible : int
        Readings rejected as implausible (a speed beyond ``max_speed_rpm`` ...).
    last_implausible : str
        The last one.
    failed_windows : int
        Windows dropped because their analysis failed.
    last_failure : str
        The last failure's reason.
    lost : int
        Messages lost before the pipeline (a full inbox).
    last_lost : str
        The last loss.
    unanalysed_s : float
        Buffered samples that no window covered, thrown away when the buffer restarted at a
        discontinuity [s].
    """

    continuity: ContinuityCounts = field(default_factory=ContinuityCounts)
    nonfinite: int = 0
    clipped: int = 0
    samples: int = 0
    rejected: int = 0
    last_rejected: str = ''
    dead_channels: frozenset[str] = frozenset()
    events: tuple[str, ...] = ()
    implausible: int = 0  # readings rejected as implausible (speed beyond max_speed_rpm ...)
    last_implausible: str = ''
    failed_windows: int = 0  # windows dropped because their analysis failed
    last_failure: str = ''
    lost: int = 0  # messages lost before the pipeline (a full inbox)
    last_lost: str = ''
    unanalysed_s: float = 0.0  # buffered, in no window, thrown away at a buffer restart
    out_of_range: tuple[tuple[str, int], ...] = ()  # (channel, samples beyond the limit)


@dataclass(frozen=True)
class Window:
    """One analysis window of the analysed channel: everything the checks read.

    Attributes
    ----------
    start_s, end_s : float
        Span (sample stamps) [s].
    sample_rate_hz : float
        Sample rate [Hz].
    speed_rpm : float
        Mean input speed over the window [rpm]; NaN when unknown.
    spread_rpm : float
        Range (max - min) of the input speed within the window [rpm]; NaN when unknown.
    steady : bool
        ``spread_rpm <= baseline_speed_bin_rpm / 2`` and ``|step_db| <= stationarity_step_db``:
        baseline comparison and learning allowed.
    axis : str
        ``'hz'`` or ``'order'`` (order-tracked spectrum).
    scale : float
        Axis units per Hz of the kinematic frequencies: 1, or ``1 / f_input`` for orders.
    spectrum : Spectrum or None
        Amplitude spectrum of the window; None when it was not analysed (see ``skipped``).
    kinematics : Kinematics or None
        Characteristic frequencies [Hz] at ``speed_rpm``.
    lines : SidebandLines or None
        The sideband lines of this window.
    indicators : Mapping[str, float]
        ``rms`` and the line-energy shares (:func:`line_indicators`).
    baseline : Mapping[str, float] or None
        The healthy baseline entry of this speed bin; None with the reason in
        ``baseline_note``.
    baseline_note : str
        Why ``baseline`` is None ('' when it is not).
    baseline_spread : Mapping[str, tuple of float]
        ``{statistic: (mu, sigma)}`` [dB]: the spread of the checks' statistics over the
        bin's learning windows (:meth:`~planetary_monitor.monitoring.baseline.Baseline.spread`;
        empty when unknown).
    step_db : float
        ``20 log10(rms_2 / rms_1)`` of the window's second half over its first [dB] (NaN when
        not computed).
    prediction : Prediction or None
        The latest prediction stamped at or before ``end_s``.
    quality : QualityCounts
        Data-quality events since the previous window.
    skipped : str
        Why the spectral checks are not evaluated ('' when they are).
    skipped_level : Level
        The level those checks then report: STALE (no or too low a speed, a failed
        analysis) or ERROR (too few finite samples).
    """

    start_s: float
    end_s: float
    sample_rate_hz: float
    speed_rpm: float
    spread_rpm: float
    steady: bool
    axis: str
    scale: float
    spectrum: Spectrum | None
    kinematics: object | None
    lines: SidebandLines | None
    indicators: Mapping[str, float]
    baseline: Mapping[str, float] | None
    baseline_note: str
    prediction: Prediction | None
    quality: QualityCounts
    skipped: str = ''
    skipped_level: Level = Level.STALE
    baseline_spread: Mapping[str, tuple[float, float]] = field(
        default_factory=lambda: MappingProxyType({})
    )
    step_db: float = math.nan

    @property
    def mesh(self) -> float:
        """The mesh frequency f_m in axis units (NaN when not analysed)."""
        return self.kinematics.mesh_hz * self.scale if self.kinematics is not None else math.nan


def prediction_orders(n_harmonics: int) -> tuple[float, ...]:
    """Orders of f_m examined in the prediction: 0.25, 0.5, 0.75, 1, then 2..n.

    Parameters
    ----------
    n_harmonics : int
        Highest mesh harmonic n.
    """
    return tuple(FRACTIONAL_MESH_ORDERS) + tuple(float(h) for h in range(2, n_harmonics + 1))


def prediction_problem(block: SampleBlock) -> str:
    """Why a predicted-mesh block cannot be used, or ``''`` when it can.

    A block holding any sample that is not usable (non-finite, or beyond
    :data:`~planetary_monitor.dsp.data_quality.MAX_SAMPLE_MAGNITUDE` in magnitude: a spectrum
    of it is NaN or overflows) or whose every channel is flat (every sample equal, e.g. all
    zeros: no mesh line at all) is unusable; the text names the problem, e.g.
    ``'predicted-mesh block: 12 samples beyond 1e+30 in magnitude'``.

    Parameters
    ----------
    block : SampleBlock
        Predicted mesh deflections [m], one channel per mesh.

    Returns
    -------
    str
        The problem, or ``''``.
    """
    x = np.asarray(block.samples, dtype=float)
    usable = usable_mask(x)
    nonfinite = int(np.count_nonzero(~np.isfinite(x)))
    beyond = x.size - int(np.count_nonzero(usable)) - nonfinite
    parts = []
    if nonfinite:
        parts.append(f'{nonfinite} non-finite samples')
    if beyond:
        parts.append(out_of_range_text(beyond))
    if not parts and np.all(x == x[:, :1]):
        parts.append('flat (every sample equal), no mesh lines')
    return f'predicted-mesh block: {", ".join(parts)}' if parts else ''


def prediction_from_block(
    block: SampleBlock, gearset: GearSet, config: PipelineConfig
) -> Prediction | None:
    """The predicted lines of a mesh-deflection block (sum over its meshes), or None when the
    block's speed is unknown, below ``min_speed_rpm``, the block is shorter than 16 samples
    or unusable (:func:`prediction_problem`).

    Each line is the :func:`~planetary_monitor.dsp.indicators.peak_near` amplitude [m] of the
    Hann spectrum of the block at order o of f_m (tolerance ``max(2 bins, 0.01 o f_m)``).

    Parameters
    ----------
    block : SampleBlock
        Predicted mesh deflections [m], one channel per mesh; its header speed [rad/s].
    gearset : GearSet
        The gear set (mesh frequency at the block's speed).
    config : PipelineConfig
        ``n_harmonics``, ``predicted_line_fraction``, ``min_speed_rpm``.
    """
    speed = block.input_speed_rad_s
    speed_rpm = float(rad_s_to_rpm(speed)) if math.isfinite(speed) else math.nan
    if not math.isfinite(speed_rpm) or speed_rpm < config.min_speed_rpm or block.n_samples < 16:
        return None
    if prediction_problem(block):
        return None
    x = np.asarray(block.samples, dtype=float)
    x = x - np.mean(x, axis=1, keepdims=True)
    signal = np.sum(x, axis=0)
    k = kinematics(gearset, speed_rpm)
    spec = amplitude_spectrum(signal, block.sample_rate_hz, window='hann', nperseg=block.n_samples)
    lines = {}
    for order in prediction_orders(config.n_harmonics):
        f = order * k.mesh_hz
        if f >= block.sample_rate_hz / 2:
            continue
        p = indicators.peak_near(spec, f, tolerance=max(2 * spec.resolution_hz, 0.01 * f))
        if p.found and math.isfinite(p.amplitude):
            lines[order] = p.amplitude
    if lines:
        strongest = max(lines.values())
        lines = {o: a for o, a in lines.items() if a >= config.predicted_line_fraction * strongest}
    return Prediction(speed_rpm, tuple(sorted(lines)), MappingProxyType(lines), block.stamp_s)


def sideband_lines(k, scale: float, resolution: float, n_sidebands: int) -> SidebandLines:
    """The sideband lines of a window (see :class:`SidebandLines`).

    Parameters
    ----------
    k : Kinematics
        Characteristic frequencies [Hz] (``fault_hz`` per member, ``mesh_hz``).
    scale : float
        Axis units per Hz (1, or ``1 / f_input`` for an order spectrum).
    resolution : float
        Spectral resolution [axis units]; lines closer than 3 of it are merged.
    n_sidebands : int
        Sidebands per side of the member with the largest fault frequency.
    """
    fault = {m: f * scale for m, f in k.fault_hz.items()}
    span = min(n_sidebands * max(fault.values()), 0.5 * k.mesh_hz * scale)
    offsets = {m: np.arange(1, max(1, int(span / s + 1e-9)) + 1) * s for m, s in fault.items()}
    union: list[float] = []
    for f in sorted(np.concatenate(list(offsets.values()))):
        if not union or f - union[-1] > 3 * resolution:
            union.append(float(f))
    lines = np.array(union)
    member = {
        m: np.array([np.min(np.abs(off - u)) <= 3 * resolution for u in lines])
        for m, off in offsets.items()
    }
    return SidebandLines(lines, MappingProxyType(member))


def line_indicators(
    spec: Spectrum,
    mesh: float,
    lines: SidebandLines,
    n_harmonics: int,
    mean_square: float,
    smear: float = 0.0,
) -> dict[str, float]:
    """Line energies as shares of the window's mean square (a pure gain change cancels).

    With ``E(f, hw)`` the mean square in ``f +- hw``
    (:func:`~planetary_monitor.dsp.indicators.line_energies`) and ``ms`` the window's mean
    square:

    - ``mesh_h{h} = E(h f_m, hw_h) / ms`` for the mesh harmonics below 0.95 x Nyquist, with
      ``hw_h = hw_c + smear h f_m`` (``hw_c = 1.5`` bins): a speed that varies by
      ``+- smear`` (relative) within the window spreads line h over ``h f_m (1 +- smear)``,
      and the band holds all of it (speed jitter would otherwise move energy out of a fixed
      band from window to window);
    - ``sideband_line{i} = sum_h [E(h f_m + o_i, hw) + E(h f_m - o_i, hw)] / ms`` for sideband
      line i (offset ``o_i``), with ``hw = min(hw_c, 0.45 x the smallest line gap)``, and
      ``sideband_noise{i}``, the same sum of what the local noise floor puts in those bands
      (:func:`~planetary_monitor.dsp.indicators.noise_energies`): the line's measurability;
    - ``sideband_{m}``: the sum over member m's lines.

    All bands are summed in one vectorised call over the cumulative bin energy.

    Parameters
    ----------
    spec : Spectrum
        The window's amplitude spectrum (Hz or orders).
    mesh : float
        f_m in the spectrum's axis units.
    lines : SidebandLines
        The window's sideband lines.
    n_harmonics : int
        Mesh harmonics h = 1..n_harmonics examined.
    mean_square : float
        The window's mean square [units^2] (the normaliser ``ms``).
    smear : float, optional
        Relative half-range of the speed within the window, ``(max - min) / (2 mean)``, on a
        Hz axis (0 for an order-tracked spectrum, whose lines do not move).
    """
    nyquist = spec.frequency_hz[-1]
    carriers = np.array(
        [h * mesh for h in range(1, n_harmonics + 1) if h * mesh < nyquist * 0.95] or [mesh]
    )
    halfwidth = max(1.5 * spec.resolution_hz, 1e-12)
    norm = mean_square if mean_square > 0 else math.nan
    offsets = lines.offsets
    gaps = np.diff(np.concatenate([[0.0], offsets]))
    hw = float(min(halfwidth, 0.45 * gaps.min()))
    both = np.concatenate(
        [carriers[:, None] + offsets[None, :], carriers[:, None] - offsets[None, :]]
    )
    centres = np.concatenate([carriers, both.ravel()])
    carrier_widths = halfwidth + max(float(smear), 0.0) * carriers
    widths = np.concatenate([carrier_widths, np.full(both.size, hw)])
    energy = indicators.line_energies(spec, centres, widths) / norm
    ind = {f'mesh_h{h}': float(e) for h, e in enumerate(energy[: carriers.size], start=1)}
    e = energy[carriers.size :].reshape(both.shape).sum(axis=0)
    noise = indicators.noise_energies(spec, both.ravel(), hw) / norm
    noise = noise.reshape(both.shape).sum(axis=0)
    for i, value in enumerate(e):
        ind[f'sideband_line{i}'] = float(value)
        ind[f'sideband_noise{i}'] = float(noise[i])
    for m, mask in lines.member.items():
        ind[f'sideband_{m}'] = float(e[mask].sum())
    return ind


#: Prefix of the fault-lattice key/values (``tsa_lattice_<name>`` for each name that
#: :func:`~planetary_monitor.dsp.tsa.lattice_powers` returns).
LATTICE_PREFIX = 'tsa_lattice_'
#: The key/values of the ring lattice's split by the sun's fault comb (fixed names; absent
#: from a window or baseline without the split).
LATTICE_SUN_COMB = LATTICE_PREFIX + tsa.SUN_COMB
LATTICE_RING_REST = LATTICE_PREFIX + tsa.RING_REST


#: Longest window [samples] for which the velocity, envelope and TSA indicators are computed
#: (60 s at 25.6 kHz is 1.5 M samples).
CONDITION_MAX_SAMPLES = 2**21


def condition_indicators(
    x: np.ndarray,
    fs: float,
    speed_rad_s: np.ndarray,
    k,
    gearset: GearSet,
    config: PipelineConfig,
) -> dict[str, float]:
    """The gear condition indicators of a window (signal ``x`` mean-removed, non-finite
    samples zeroed; ``speed_rad_s`` the input speed at each sample).

    - ``kurtosis``, ``crest_factor`` of the raw window (:mod:`~planetary_monitor.dsp.indicators`);
    - ``velocity_rms_mm_s``: ISO 20816 velocity RMS over ``severity_f_lo_hz`` ..
      ``severity_f_hi_hz`` (:func:`~planetary_monitor.dsp.severity.velocity_rms_mm_s`; the
      channel is an acceleration in m/s^2, as on the wire), absent when the sample rate or
      the window cannot resolve the band;
    - ``envelope_{member}``: in the envelope spectrum of the band ``f_m +- B``
      (``B = min(f_m / 2, (n_sidebands + 1) x the largest fault frequency)``), the summed
      amplitude of the first three harmonics of the member's fault frequency over the mean
      envelope (a modulation depth, dimensionless); steady (Hz-axis) windows only;
    - ``tsa_{shaft}_{fm0, fm4, residual_m2, residual_m4, envelope_m2, envelope_m4,
      averages}`` for the shafts ``sun``, ``planet1..N`` and ``ring`` of a planetary set
      (:func:`~planetary_monitor.dsp.gear_indicators.planetary_window_indicators`), the mesh
      phase integrated from the input speed (``tsa_reference = 'speed'``) or tracked on the
      mesh line (``'mesh_line'``, band ``+- N f_c / 2``, the window's first and last
      :func:`~planetary_monitor.dsp.tsa.mesh_line_guard` samples left out); absent when the
      window holds too few revolutions;
    - ``tsa_lattice_{sun, planet, ring}`` (and ``..._lines``, ``tsa_lattice_periods``): the
      synchronous line power of each member's own fault lines over the local noise
      (:func:`~planetary_monitor.dsp.tsa.lattice_powers` over the stage's
      :func:`~planetary_monitor.dsp.tsa.fault_lattice`; the harmonics of the input shaft's
      rotation excluded, where unbalance and misalignment put their lines), the evidence of
      the localisation (:func:`~planetary_monitor.monitoring.checks.localise`); absent when
      the window holds fewer than two common fault periods; where the sun's fault comb
      lies on the ring lattice, also its split :data:`LATTICE_SUN_COMB`
      (``tsa_lattice_sun_comb``) and :data:`LATTICE_RING_REST` (``tsa_lattice_ring_rest``),
      with their ``..._lines``.

    Windows longer than :data:`CONDITION_MAX_SAMPLES` get only the first two (the others'
    filtering and Hilbert transforms would cost seconds and hundreds of MB per window).

    Parameters
    ----------
    x : ndarray
        The window's samples [m/s^2], mean removed, non-finite samples zeroed.
    fs : float
        Sample rate [Hz].
    speed_rad_s : ndarray
        The input speed at each sample [rad/s].
    k : Kinematics
        Characteristic frequencies at the window's speed.
    gearset : GearSet
        The monitored gear set (planet angles).
    config : PipelineConfig
        ``severity_f_lo_hz``, ``severity_f_hi_hz``, ``n_sidebands``,
        ``order_tracking_threshold``, ``tsa_reference``, ``tsa_samples_per_tooth``.
    """
    c = config
    out: dict[str, float] = {
        'kurtosis': float(indicators.kurtosis(x)),
        'crest_factor': float(indicators.crest_factor(x)),
    }
    if x.size > CONDITION_MAX_SAMPLES:
        return out
    try:
        out['velocity_rms_mm_s'] = severity.velocity_rms_mm_s(
            x, fs, c.severity_f_lo_hz, c.severity_f_hi_hz
        )
    except SeverityError:
        pass
    f_m = k.mesh_hz
    top = max(k.fault_hz.values())
    band = min(0.5 * f_m, (c.n_sidebands + 1) * top)
    steady_speed = float(np.ptp(speed_rad_s)) <= c.order_tracking_threshold * float(
        np.mean(speed_rad_s)
    )
    if steady_speed and f_m + band < 0.5 * fs:
        try:
            e = envelope.envelope(x, fs, f_m, band)
            env = envelope.envelope_spectrum(x, fs, f_m, band, env=e)
            e_mean = float(np.mean(e))
            for member, f_fault in k.fault_hz.items():
                amps = [
                    indicators.peak_near(env, h * f_fault).amplitude
                    for h in (1, 2, 3)
                    if h * f_fault < band
                ]
                out[f'envelope_{member}'] = float(np.nansum(amps)) / max(e_mean, 1e-300)
        except TSAError:
            pass
    try:
        x_tsa, phase = _mesh_phase(x, fs, speed_rad_s, k, c)
        # one angular resampling for the shaft averages and the fault lattices
        resampled = tsa.angular_resample(x_tsa, fs, phase, c.tsa_samples_per_tooth)
        if gearset.is_planetary:
            tsa_values = gear_indicators.planetary_window_indicators(
                x_tsa,
                fs,
                phase,
                sun_teeth=k.sun_teeth,
                planet_teeth=k.planet_teeth,
                ring_teeth=k.ring_teeth,
                planet_angles_rad=gearset.planet_angles_rad,
                samples_per_tooth=c.tsa_samples_per_tooth,
                resampled=resampled,
            )
        else:
            tsa_values = gear_indicators.pair_window_indicators(
                x_tsa,
                fs,
                phase,
                pinion_teeth=k.pinion_teeth,
                gear_teeth=k.gear_teeth,
                samples_per_tooth=c.tsa_samples_per_tooth,
                resampled=resampled,
            )
        out.update({f'tsa_{key}': value for key, value in tsa_values.items()})
        if gearset.is_planetary:
            lattice = tsa.fault_lattice(k.sun_teeth, k.planet_teeth, k.ring_teeth, k.n_planets)
            powers = tsa.lattice_powers(
                x_tsa,
                fs,
                phase,
                lattice,
                samples_per_tooth=c.tsa_samples_per_tooth,
                exclude_orders=(1.0 / k.mesh_per_input_rev,),
                resampled=resampled,
            )
            out.update({LATTICE_PREFIX + key: value for key, value in powers.items()})
    except TSAError:
        pass
    return out


def _mesh_phase(
    x: np.ndarray, fs: float, speed_rad_s: np.ndarray, k, config: PipelineConfig
) -> tuple[np.ndarray, np.ndarray]:
    """The samples and their mesh phase [mesh cycles] for the synchronous averages.

    ``tsa_reference = 'speed'``: the phase integrated from the input speed,
    ``phi = (f_m / f_in) * integral f_in dt`` (trapezoidal), all samples. ``'mesh_line'``:
    tracked on the mesh line within ``+- B`` (:func:`~planetary_monitor.dsp.tsa.
    mesh_phase_from_signal`; ``B`` half the planet-pass frequency of a planetary stage,
    half the slower shaft's rate of a fixed-axis pair, so that no fault sideband enters the
    band), the first and last :func:`~planetary_monitor.dsp.tsa.mesh_line_guard` samples
    left out (their tracked phase is extrapolated)."""
    if config.tsa_reference == 'mesh_line':
        if isinstance(k, ParallelKinematics):
            track = 0.5 * min(k.fault_hz.values())
        else:
            track = 0.5 * k.n_planets * k.carrier_hz
        phase = tsa.mesh_phase_from_signal(x, fs, k.mesh_hz, track)
        guard = tsa.mesh_line_guard(fs, track)
        if x.size > 4 * guard:
            return x[guard:-guard], phase[guard:-guard]
        return x, phase
    shaft_hz = rad_s_to_hz(speed_rad_s)
    return x, (
        k.mesh_per_input_rev
        * np.concatenate([[0.0], np.cumsum(0.5 * (shaft_hz[1:] + shaft_hz[:-1]))])
        / fs
    )


def level_step_db(x: np.ndarray, finite: np.ndarray | None = None) -> float:
    """The level step within a window: ``20 log10(rms_2 / rms_1)`` [dB], the RMS of its
    second half over that of its first (finite samples only; NaN when a half has none, or is
    silent).

    Parameters
    ----------
    x : ndarray
        The window's samples, mean removed.
    finite : ndarray of bool, optional
        Which samples are finite (default: all).
    """
    half = x.size // 2
    ok = np.ones(x.size, bool) if finite is None else finite
    first, second = x[:half][ok[:half]], x[half:][ok[half:]]
    if first.size == 0 or second.size == 0:
        return math.nan
    ms1, ms2 = float(np.mean(first**2)), float(np.mean(second**2))
    return 10.0 * math.log10(ms2 / ms1) if ms1 > 0 and ms2 > 0 else math.nan


def failed_window(
    start_s: float, end_s: float, fs: float, reason: str, quality: QualityCounts
) -> Window:
    """The :class:`Window` of a span whose analysis failed: nothing but its span, its
    data-quality counts and the reason (the spectral checks report STALE with it).

    Parameters
    ----------
    start_s, end_s : float
        The span (sample stamps) [s].
    fs : float
        Sample rate [Hz].
    reason : str
        Why the analysis failed.
    quality : QualityCounts
        The data-quality counts of the span.
    """
    return Window(
        start_s=start_s,
        end_s=end_s,
        sample_rate_hz=fs,
        speed_rpm=math.nan,
        spread_rpm=math.nan,
        steady=False,
        axis='hz',
        scale=1.0,
        spectrum=None,
        kinematics=None,
        lines=None,
        indicators=MappingProxyType({}),
        baseline=None,
        baseline_note=reason,
        prediction=None,
        quality=quality,
        skipped=reason,
        skipped_level=Level.STALE,
    )


def _order_grid_points(v_grid: np.ndarray, fs: float, n: int) -> int:
    """Samples of the order-tracking angle grid (see ``order_spectrum``): the lossless angular
    sampling ``2^ceil(log2(fs / min speed))`` per revolution over the window's revolutions."""
    speed_hz = rad_s_to_hz(v_grid)
    spr = 2.0 ** math.ceil(math.log2(fs / float(np.min(speed_hz))))
    return int(float(np.sum(speed_hz)) / fs * spr) + 1


def analyse_window(
    x: np.ndarray,
    start_s: float,
    fs: float,
    profile: tuple[np.ndarray, np.ndarray] | None,
    gearset: GearSet,
    config: PipelineConfig,
    baseline: Baseline,
    prediction: Prediction | None,
    quality: QualityCounts,
) -> Window:
    """Compute the :class:`Window` of samples ``x`` starting at ``start_s`` (see the module
    docstring).

    Parameters
    ----------
    x : ndarray
        The window's samples of the analysed channel (signal units).
    start_s : float
        Stamp of the first sample [s].
    fs : float
        Sample rate [Hz].
    profile : tuple of ndarray or None
        ``(stamps [s], speed [rad/s])`` covering the window, or None (no speed).
    gearset : GearSet
        The monitored gear set.
    config : PipelineConfig
        The pipeline's parameters.
    baseline : Baseline
        The healthy baseline (its entry for the window's speed bin is taken).
    prediction : Prediction or None
        The latest prediction stamped at or before the window's end.
    quality : QualityCounts
        The data-quality counts since the previous window.

    Raises
    ------
    WindowError
        When the order-tracking grid would exceed ``config.max_spectrum_points`` or the
        speed reaches zero within an order-tracked window.
    """
    c = config
    end_s = start_s + x.size / fs
    finite = usable_mask(x)  # finite and within MAX_SAMPLE_MAGNITUDE
    speed_rpm = math.nan
    ind: dict[str, float] = {}
    if profile is not None:
        t, v = profile
        grid = start_s + np.arange(0, x.size, max(1, x.size // 64)) / fs
        speed_rpm = float(rad_s_to_rpm(float(np.mean(np.interp(grid, t, v)))))
    ok_signal = finite.mean() > 0.5
    if ok_signal:
        xf = np.where(finite, x, 0.0) if not finite.all() else x
        xf = xf - np.mean(xf[finite])
        ind['rms'] = float(np.sqrt(np.mean(xf[finite] ** 2)))
    common = dict(start_s=start_s, end_s=end_s, sample_rate_hz=fs, prediction=prediction)
    if not math.isfinite(speed_rpm) or speed_rpm < c.min_speed_rpm or not ok_signal:
        why = (
            'no input speed'
            if not math.isfinite(speed_rpm)
            else f'speed {speed_rpm:.0f} rpm below min_speed_rpm'
            if ok_signal
            else 'too few finite samples'
        )
        return Window(
            **common,
            speed_rpm=speed_rpm,
            spread_rpm=math.nan,
            steady=False,
            axis='hz',
            scale=1.0,
            spectrum=None,
            kinematics=None,
            lines=None,
            indicators=MappingProxyType(ind),
            baseline=None,
            baseline_note=why,
            quality=quality,
            skipped=why,
            skipped_level=Level.STALE if 'speed' in why else Level.ERROR,
        )
    t, v = profile
    v_grid = np.interp(start_s + np.arange(x.size) / fs, t, v)
    variation = (v_grid.max() - v_grid.min()) / max(np.mean(v_grid), 1e-9)
    spread_rpm = float(rad_s_to_rpm(float(v_grid.max() - v_grid.min())))
    step_db = level_step_db(xf, finite)
    unsteady = ''
    if abs(step_db) > c.stationarity_step_db:
        unsteady = (
            f'level step {step_db:+.1f} dB between the halves of the window, more than '
            f'stationarity_step_db {c.stationarity_step_db:g}'
        )
    steady = spread_rpm <= 0.5 * c.baseline_speed_bin_rpm and not unsteady
    k = kinematics(gearset, speed_rpm)
    nperseg = max(16, int(2 * x.size / (c.averages + 1)))
    if variation > c.order_tracking_threshold:
        axis = 'order'
        if np.min(v_grid) <= 0:
            raise WindowError('the input speed reaches zero within an order-tracked window')
        points = _order_grid_points(v_grid, fs, x.size)
        if points > c.max_spectrum_points:
            raise WindowError(
                f'order-tracking grid of {points} samples exceeds max_spectrum_points '
                f'({c.max_spectrum_points}; speed {float(rad_s_to_rpm(v_grid.min())):.4g} to '
                f'{float(rad_s_to_rpm(v_grid.max())):.4g} rpm in the window)'
            )
        revolutions = float(rad_s_to_hz(np.sum(v_grid))) / fs  # input-shaft turns in the window
        spec = order_spectrum(
            xf,
            fs,
            rad_s_to_hz(v_grid),
            window=c.window_function,
            overlap=0.5,
            revs_per_segment=revolutions * nperseg / x.size,
        )
        scale = 1.0 / k.input_hz
    else:
        axis = 'hz'
        spec = amplitude_spectrum(xf, fs, window=c.window_function, nperseg=nperseg, overlap=0.5)
        scale = 1.0
    lines = sideband_lines(k, scale, spec.resolution_hz, c.n_sidebands)
    smear = 0.5 * variation if axis == 'hz' else 0.0
    ind.update(
        line_indicators(spec, k.mesh_hz * scale, lines, c.n_harmonics, ind['rms'] ** 2, smear)
    )
    ind.update(condition_indicators(xf, fs, v_grid, k, gearset, c))
    base, note = baseline.entry(speed_rpm, steady, spread_rpm, unsteady)
    return Window(
        **common,
        speed_rpm=speed_rpm,
        spread_rpm=spread_rpm,
        steady=steady,
        axis=axis,
        scale=scale,
        spectrum=spec,
        kinematics=k,
        lines=lines,
        indicators=MappingProxyType(ind),
        baseline=base,
        baseline_note=note,
        quality=quality,
        baseline_spread=MappingProxyType(dict(baseline.spread(speed_rpm))) if base else {},
        step_db=step_db,
    )
