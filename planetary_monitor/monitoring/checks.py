"""The checks of the monitoring pipeline: small named objects, composed in tuples (ROS-free).

In the manner of ros/diagnostics' ``diagnostic_updater`` (``DiagnosticTask``,
``FrequencyStatus``, ``TimeStampStatus``), each check is an object with a ``name`` (its short
name: the published status is ``[<namespace>/]planetary_monitor: <name>``, see
:func:`~planetary_monitor.monitoring.config.check_name`) and a method
``run(subject, config) -> CheckStatus``. Two kinds exist:

- *window checks* run on every analysis window: ``run(window, config)`` reads a frozen
  :class:`~planetary_monitor.monitoring.window.Window` and nothing else;
- *input checks* run at every publication: ``run(inputs, config)`` reads the arrival times of
  the inputs (:class:`InputTimes`) at the publication time.

:data:`WINDOW_CHECKS` and :data:`INPUT_CHECKS` are the default compositions, in publication
order. A new check is one more class here and one more entry in a tuple.

The checks
----------
``speed consistency``
    The measured mesh frequency against f_m from the speed input: the scale ``1 + e`` of the
    whole harmonic family ``h f_m`` (h = 1..n_harmonics) that best fits the spectrum (largest
    sum of log amplitudes over ``|e| <= speed_search_fraction``), refined on the nearest peak.
    WARN above ``speed_tolerance`` relative deviation or when no mesh peak is found, ERROR
    above 3 x ``speed_tolerance``.
``mesh family``
    The lines of the predicted spectrum (k f_m and the fractional 0.25/0.5/0.75 f_m lines
    the model predicts above ``predicted_line_fraction`` of its strongest line; only f_m when
    no prediction is fresh) must stand ``min_snr_db`` above the noise floor: WARN when a
    harmonic is missing, ERROR when f_m is. Against the baseline, the share of each mesh
    harmonic in the window energy: WARN/ERROR when one changes by ``sideband_warn_db`` /
    ``sideband_error_db``.
``sideband fault``
    For each member m (sun, planet, ring) the energy of the sideband lines
    ``h f_m +- j f_fault,m`` against the baseline, line by line; WARN above
    ``sideband_warn_db``, ERROR above ``sideband_error_db``; the member whose lines rose most
    is named (see :class:`SidebandFault`).
``gear condition``
    The time-synchronous averages of the sun, each planet (McFadden's planet separation) and
    the ring (one planet pass): FM4 and the difference-signal moments against the baseline
    (NA4, NB4 reported); WARN/ERROR above ``gear_warn_db`` /
    ``gear_error_db``; the member is named when its average holds ``localisation_margin_db``
    more of the added energy than the others', or leads in energy and in FM4 rise by
    ``fm4_margin_db``; "unlocalised" when neither holds or another member's FM4 rose more
    (see :class:`GearCondition`).
``vibration severity``
    ISO 20816 velocity RMS (mm/s, 10-1000 Hz) in zones A-D; C is a WARN, D an ERROR (see
    :class:`VibrationSeverity`).
``vibration level``
    Window RMS against the baseline RMS: ``20 log10(rms / rms_0)``; WARN/ERROR above
    ``level_warn_db`` / ``level_error_db``.
``data quality``
    Non-finite samples, samples beyond
    :data:`~planetary_monitor.dsp.data_quality.MAX_SAMPLE_MAGNITUDE` in magnitude (out of
    range, graded as non-finite ones), clipping, dead channels, lost, duplicate or reordered
    blocks, sample-rate changes, timestamp jumps, publisher restarts, rejected (malformed)
    messages, implausible speeds, windows that could not be analysed, since the previous
    window: ERROR for lost or corrupt data, WARN for clipping.
``input vibration``, ``input speed``, ``input prediction``
    One :class:`Freshness` check per input: STALE after ``stale_after_s`` without a message on
    the receiver's clock, else OK with the age.

While a speed bin of the baseline is learning (or the window is not quasi-steady) the
baseline comparisons report OK with the reason; a window that is not analysed spectrally
(no or too low a speed: STALE; too few finite samples: ERROR) reports ``not evaluated`` in the
four spectral checks.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

from planetary_monitor.docstrings import fill_doc
from planetary_monitor.dsp import indicators, severity
from planetary_monitor.dsp.data_quality import ContinuityCounts, out_of_range_text
from planetary_monitor.dsp.gear_indicators import noise_corrected_m4
from planetary_monitor.monitoring.baseline import BaselineError
from planetary_monitor.monitoring.config import PipelineConfig, check_name
from planetary_monitor.monitoring.window import (
    LATTICE_RING_REST,
    LATTICE_SUN_COMB,
    QualityCounts,
    Window,
)
from planetary_monitor.status import CheckStatus, Level

__all__ = [
    'Check',
    'SpeedConsistency',
    'MeshFamily',
    'SidebandFault',
    'GearCondition',
    'VibrationLevel',
    'VibrationSeverity',
    'DataQuality',
    'Freshness',
    'InputTimes',
    'Localisation',
    'CombEvidence',
    'decide_member',
    'shaft_average_verdict',
    'difference_rise_db',
    'localise',
    'LATTICE_ORDER',
    'WINDOW_CHECKS',
    'INPUT_CHECKS',
    'db',
    'graded',
]


def db(ratio: float) -> float:
    """``10 log10(ratio)`` [dB] of a power ratio; ``-inf`` for a ratio <= 0.

    Parameters
    ----------
    ratio : float
        A ratio of powers (mean squares, energies).
    """
    return 10.0 * math.log10(ratio) if ratio > 0 else -math.inf


#: numpydoc entries that several methods of the checks share (see
#: :func:`~planetary_monitor.docstrings.fill_doc`).
_DOC = {
    'deviation_parameters': """\
window : Window
    An analysed window.
reference : Mapping[str, float]
    The baseline's reference indicators of its speed bin.""",
    'status': """\
status : CheckStatus
    A status this check returned.""",
    'config': """\
config : PipelineConfig
    The pipeline's parameters.""",
    'config_hysteresis': """\
config : PipelineConfig
    ``hysteresis_db``.""",
    'statistic': """\
name : str
    A statistic of :meth:`deviations`.""",
    'graded_x': """\
graded_x : Mapping
    ``{statistic: (x, warn, error)}`` [dB] (:meth:`limits`).""",
}
_RANK_OF = {Level.OK: 0, Level.WARN: 1, Level.ERROR: 2}
#: The value a baseline check adds when its window was not compared (learning, not
#: stationary): its alarm then holds its state (:meth:`Check.paused`).
PAUSED = {'comparison': 'paused'}


def graded(value: float, warn: float, error: float) -> Level:
    """OK below ``warn``, WARN below ``error``, else ERROR.

    Parameters
    ----------
    value : float
        The graded value (e.g. a rise in dB).
    warn, error : float
        Its WARN and ERROR thresholds (same units).
    """
    return Level.OK if value < warn else (Level.WARN if value < error else Level.ERROR)


class Check:
    """Base of the checks: a ``name`` and ``run(subject, config) -> CheckStatus``.

    ``persistent`` checks report a condition: the pipeline publishes their level through an
    :class:`~planetary_monitor.monitoring.alarms.Alarm` (raised on persistence, cleared with
    hysteresis), for which :meth:`severity_db` and :meth:`thresholds_db` give the graded value
    and its limits (None for a check not graded in dB).

    A check that compares a window with the baseline declares its statistics in
    :meth:`deviations` (dB against the reference); the baseline learns their spread
    ``(mu, sigma)`` on its own learning windows, and :meth:`limits` turns a statistic into
    its excess over ``mu`` and its WARN/ERROR limits ``max(floor, z sigma)``.
    """

    name: str = ''
    persistent: bool = False

    def deviations(self, window: Window, reference: Mapping[str, float]) -> dict[str, float]:
        """The statistics this check compares, of ``window`` against ``reference`` [dB].

        Parameters
        ----------
        window : Window
            An analysed window (its indicators, lines, kinematics).
        reference : Mapping[str, float]
            The baseline's reference indicators of the window's speed bin.

        Returns
        -------
        dict
            ``{statistic: deviation_db}``; empty for a check that compares nothing.
        """
        return {}

    @staticmethod
    @fill_doc(_DOC)
    def paused(status: CheckStatus) -> bool:
        """Whether ``status`` is of a window that was not compared with the baseline
        (``comparison = paused``: learning, or the operating condition changing): its alarm
        neither counts it nor clears on it.

        Parameters
        ----------
        {status}
        """
        return status.values_dict().get('comparison') == 'paused'

    @fill_doc(_DOC)
    def severity_db(self, status: CheckStatus) -> float | None:
        """The graded value of ``status`` (``graded_db``: the excess of its leading statistic
        over the baseline's ``mu``) [dB], or None when it was not graded in dB.

        Parameters
        ----------
        {status}
        """
        value = status.values_dict().get('graded_db')
        return None if value is None else float(value)

    @fill_doc(_DOC)
    def thresholds_db(
        self, status: CheckStatus, config: PipelineConfig
    ) -> tuple[float, float] | None:
        """``(warn, error)`` limits of :meth:`severity_db` in ``status`` [dB], or None.

        Parameters
        ----------
        {status}
        config : PipelineConfig
            The pipeline's parameters (unused: the limits are in the status).
        """
        v = status.values_dict()
        if 'warn_limit_db' not in v or 'error_limit_db' not in v:
            return None
        return float(v['warn_limit_db']), float(v['error_limit_db'])

    @staticmethod
    def limits(
        name: str,
        deviation_db: float,
        window: Window,
        config: PipelineConfig,
        floors: tuple[float, float],
        two_sided: bool = False,
    ) -> tuple[float, float, float]:
        """A statistic's excess and limits: ``(x, warn, error)`` [dB].

        With the learned spread ``(mu, sigma)`` of statistic ``name`` in the window's bin
        (``(0, 0)`` when unknown), ``x = d - mu`` (``|d - mu|`` when ``two_sided``),
        ``warn = max(floor_warn, warn_z sigma)`` and
        ``error = max(floor_error, error_z sigma, warn)``.

        Parameters
        ----------
        name : str
            The statistic (a key of :meth:`deviations`).
        deviation_db : float
            Its deviation ``d`` in this window [dB].
        window : Window
            The window (its ``baseline_spread``).
        config : PipelineConfig
            ``warn_z``, ``error_z``.
        floors : tuple of float
            ``(floor_warn, floor_error)`` [dB]: the check's own ``*_warn_db``, ``*_error_db``.
        two_sided : bool, optional
            A change either way counts.
        """
        mu, sigma = window.baseline_spread.get(name, (0.0, 0.0))
        x = deviation_db - mu
        if two_sided:
            x = abs(x)
        warn = max(floors[0], config.warn_z * sigma)
        error = max(floors[1], config.error_z * sigma, warn)
        return x, warn, error

    @fill_doc(_DOC)
    def statistic_hysteresis_db(self, name: str, config: PipelineConfig) -> float:
        """How far under its threshold statistic ``name`` must fall for a window to count as
        below an active level [dB]: ``config.hysteresis_db`` (a check whose statistics
        differ in scale gives each its own).

        Parameters
        ----------
        {statistic}
        {config_hysteresis}
        """
        return config.hysteresis_db

    @fill_doc(_DOC)
    def hysteresis_db(self, status: CheckStatus, config: PipelineConfig) -> float:
        """The hysteresis of the statistic that leads ``status`` (``graded_statistic``,
        :meth:`statistic_hysteresis_db`) [dB].

        Parameters
        ----------
        {status}
        {config_hysteresis}
        """
        return self.statistic_hysteresis_db(
            str(status.values_dict().get('graded_statistic', '')), config
        )

    @fill_doc(_DOC)
    def clear_margins(
        self, graded_x: Mapping[str, tuple[float, float, float]], config: PipelineConfig
    ) -> dict[str, float]:
        """Status values for :meth:`below` when the statistics differ in hysteresis: per
        level L (WARN, ERROR) ``clear_margin_<l>_db = max_s (x_s - limit_L,s + h_s)``, ``h_s``
        :meth:`statistic_hysteresis_db` [dB]; negative when every statistic lies under its
        limit by its own hysteresis.

        Parameters
        ----------
        {graded_x}
        config : PipelineConfig
            ``hysteresis_db`` and what :meth:`statistic_hysteresis_db` reads.
        """
        h = {n: self.statistic_hysteresis_db(n, config) for n in graded_x}
        return {
            key: max(x[0] - x[1 + i] + h[n] for n, x in graded_x.items())
            for i, key in enumerate(_CLEAR_MARGIN)
        }

    @fill_doc(_DOC)
    def below(self, status: CheckStatus, level: int, config: PipelineConfig) -> bool:
        """Whether the window of ``status`` lies below an active alarm level (1 WARN,
        2 ERROR) by the hysteresis: with :meth:`clear_margins` in the status, when every
        statistic lies under its limit by its own hysteresis; else when
        ``x < threshold_level - hysteresis_db``, ``x`` :meth:`severity_db` (the leading
        statistic; the others lie further under theirs); True for a check not graded in dB
        (its raw level decides).

        Parameters
        ----------
        status : CheckStatus
            A status this check returned, whose raw level is under ``level``.
        level : int
            The active level's rank (1 WARN, 2 ERROR).
        {config_hysteresis}
        """
        v = status.values_dict()
        if _CLEAR_MARGIN[level - 1] in v:
            return float(v[_CLEAR_MARGIN[level - 1]]) < 0
        severity = self.severity_db(status)
        thresholds = self.thresholds_db(status, config)
        if severity is None or thresholds is None:
            return True
        return severity < thresholds[level - 1] - self.hysteresis_db(status, config)

    @staticmethod
    @fill_doc(_DOC)
    def grade(graded_x: Mapping[str, tuple[float, float, float]]) -> tuple[Level, str]:
        """The level of a set of statistics ``{name: (x, warn, error)}`` (the worst of
        ``graded(x, warn, error)``) and the leading statistic: the one furthest over (or
        closest to) its WARN limit, ``argmax (x - warn)``.

        Parameters
        ----------
        {graded_x}
        """
        top = max(graded_x, key=lambda n: graded_x[n][0] - graded_x[n][1])
        level = max((graded(*graded_x[n]) for n in graded_x), key=_RANK_OF.get)
        return level, top

    @staticmethod
    def graded_values(graded: Mapping[str, tuple[float, float, float]], top: str) -> dict:
        """The status values of the leading statistic: ``graded_statistic``, ``graded_db``,
        ``warn_limit_db``, ``error_limit_db``.

        Parameters
        ----------
        graded : Mapping
            ``{statistic: (x, warn, error)}`` [dB] (:meth:`limits`).
        top : str
            The leading statistic (:meth:`grade`).
        """
        x, warn, error = graded[top]
        return {
            'graded_statistic': top,
            'graded_db': x,
            'warn_limit_db': warn,
            'error_limit_db': error,
        }

    @fill_doc(_DOC)
    def run(self, subject, config: PipelineConfig) -> CheckStatus:  # pragma: no cover
        """Decide one status.

        Parameters
        ----------
        subject : Window or InputTimes
            What the check reads: the analysis window (window checks) or the inputs'
            arrival times (input checks).
        {config}
        """
        raise NotImplementedError

    def status(
        self, config: PipelineConfig, level: Level, message: str, values: Mapping | None = None
    ) -> CheckStatus:
        """A status of this check, named and attributed from ``config``.

        Parameters
        ----------
        config : PipelineConfig
            ``namespace`` (the name) and ``hardware_id``.
        level : Level
            The status level.
        message : str
            One line for the operator.
        values : Mapping, optional
            Key/values of the evidence.
        """
        return CheckStatus.make(
            check_name(self.name, config.namespace), level, message, config.hardware_id, values
        )

    def __repr__(self) -> str:
        return f'{type(self).__name__}({self.name!r})'


class SpectralCheck(Check):
    """A window check that needs the spectrum: ``not evaluated`` when the window has none."""

    persistent = True

    @fill_doc(_DOC)
    def run(self, window: Window, config: PipelineConfig) -> CheckStatus:
        """``not evaluated`` (at the window's ``skipped_level``) when the window has no
        spectrum, else :meth:`evaluate`.

        Parameters
        ----------
        window : Window
            The analysis window.
        {config}
        """
        if window.spectrum is None:
            return self.status(
                config, window.skipped_level, f'not evaluated: {window.skipped}', {}
            )
        return self.evaluate(window, config)

    @fill_doc(_DOC)
    def evaluate(self, window: Window, config: PipelineConfig) -> CheckStatus:  # pragma: no cover
        """Decide the status of a window that has a spectrum (see the class docstring).

        Parameters
        ----------
        window : Window
            The analysis window (spectrum, kinematics, indicators, baseline entry).
        {config}
        """
        raise NotImplementedError


class SpeedConsistency(SpectralCheck):
    """Measured mesh frequency against f_m from the speed input (see the module docstring).

    The measured f_m is ``f_m (1 + e*)`` with
    ``e* = argmax_e sum_h log(A(h f_m (1 + e)) + floor)`` over ``|e| <= speed_search_fraction``
    (step a quarter bin at the highest harmonic, ``floor`` the median amplitude; every
    frequency searched below ``top``, 0.98 times the spectrum's last: e at most
    ``top / f_m - 1``, and a harmonic h > 1 is fitted when ``h f_m (1 + e)`` stays below
    ``top``; a mesh above the spectrum is a WARN, not a search), refined by
    :func:`~planetary_monitor.dsp.indicators.peak_near` within 2 bins; a fixed-offset sideband
    cannot win this fit the way it can win a plain search for the largest peak near f_m.
    """

    name = 'speed consistency'

    def evaluate(self, window: Window, config: PipelineConfig) -> CheckStatus:
        c = config
        spec = window.spectrum
        f_m = window.mesh
        unit = 'order' if window.axis == 'order' else 'Hz'
        values = {
            'expected_mesh': f_m,
            'unit': unit,
            'expected_mesh_hz': window.kinematics.mesh_hz,
            'threshold_relative': c.speed_tolerance,
        }
        x = spec.frequency_hz
        amp = np.asarray(spec.amplitude)
        top = x[-1] * 0.98
        if f_m * (1 - c.speed_search_fraction) >= top:
            # the search grid would span frequencies the spectrum does not hold, in steps
            # of a quarter bin: unbounded work for nothing to find
            return self.status(
                c,
                Level.WARN,
                f'f_m = {f_m:.4g} {unit} lies above the spectrum (top {x[-1]:.4g} {unit}): '
                'the sample rate cannot resolve the mesh',
                values,
            )
        # The one bound of the search: every frequency h f_m (1 + e) searched lies below
        # ``top`` (to half a grid step). The grid of e stops where the fundamental reaches
        # the top (when f_m lies within the search fraction of it), so the fundamental is
        # always searched; a higher harmonic is when its whole range fits.
        e_hi = min(c.speed_search_fraction, top / f_m - 1)
        harmonics = [1] + [h for h in range(2, c.n_harmonics + 1) if h * f_m * (1 + e_hi) < top]
        step = spec.resolution_hz / (4 * max(harmonics) * f_m)
        eps = np.arange(-c.speed_search_fraction, e_hi + step / 2, step)
        floor = max(float(np.median(amp)), 1e-300)
        score = sum(np.log(np.interp(h * f_m * (1 + eps), x, amp) + floor) for h in harmonics)
        best = float(eps[int(np.argmax(score))])
        p = indicators.peak_near(
            spec, f_m * (1 + best), tolerance=2 * spec.resolution_hz, min_snr_db=c.min_snr_db
        )
        if not p.found:
            return self.status(
                c,
                Level.WARN,
                f'no mesh peak within ±{100 * c.speed_search_fraction:.0f} % '
                f'of f_m = {f_m:.4g} {unit}',
                values,
            )
        dev = (p.frequency - f_m) / f_m
        values.update(
            measured_mesh=p.frequency,
            deviation_relative=dev,
            amplitude=p.amplitude,
            snr_db=p.snr_db,
        )
        level = (
            Level.OK
            if abs(dev) <= c.speed_tolerance
            else (Level.WARN if abs(dev) <= 3 * c.speed_tolerance else Level.ERROR)
        )
        msg = (
            f'measured f_m {p.frequency:.4g} {unit} vs {f_m:.4g} {unit} from the speed input '
            f'({100 * dev:+.2f} %)'
        )
        return self.status(c, level, msg, values)


class MeshFamily(SpectralCheck):
    """Presence of the mesh line family, and each mesh harmonic's share against the baseline.

    The family is the predicted one when a prediction for this speed is fresh (its speed within
    ``max(2 %, 10 rpm)`` of the window's): every predicted line (k f_m and the fractional
    0.25/0.5/0.75 f_m lines above ``predicted_line_fraction`` of its strongest) that should
    stand out of the measured noise floor, i.e. whose expected level, the measured fundamental
    times the predicted amplitude ratio times o^2 (deflection to acceleration), is at least
    ``min_snr_db + 6`` dB above the floor. A line that should be there and is not is a WARN; a
    missing f_m is an ERROR. Without a fresh prediction only f_m is required (which harmonics
    a transfer path lets through is not known without one; the baseline comparison still
    watches every harmonic: ``10 log10(share / share_0)`` beyond ``sideband_warn_db`` /
    ``sideband_error_db`` is a WARN / ERROR).
    """

    name = 'mesh family'

    @fill_doc(_DOC)
    def deviations(self, window: Window, reference: Mapping[str, float]) -> dict[str, float]:
        """Statistics ``mesh_h<h>``: ``10 log10(share_h / share_h,0)`` per mesh harmonic.

        Parameters
        ----------
        {deviation_parameters}
        """
        ind = window.indicators
        return {
            key: db(value / reference[key])
            for key, value in ind.items()
            if key.startswith('mesh_h') and reference.get(key, 0) > 0 and value > 0
        }

    def evaluate(self, window: Window, config: PipelineConfig) -> CheckStatus:
        c = config
        spec = window.spectrum
        f_m = window.mesh
        speed_rpm = window.speed_rpm
        nyquist = spec.frequency_hz[-1]
        pred = window.prediction
        fresh = pred is not None and abs(pred.speed_rpm - speed_rpm) <= max(0.02 * speed_rpm, 10.0)
        orders = pred.orders if fresh else (1.0,)
        orders = tuple(o for o in orders if o * f_m < nyquist * 0.98) or (1.0,)
        tol = max(3 * spec.resolution_hz, 0.5 * c.speed_tolerance * f_m)
        fundamental = indicators.peak_near(spec, f_m, tolerance=tol, min_snr_db=c.min_snr_db)
        required = []
        for o in orders:
            if o == 1.0 or not fresh:
                required.append(o)
                continue
            ratio = pred.amplitude_m.get(o, 0.0) / max(pred.amplitude_m.get(1.0, math.inf), 1e-300)
            floor = indicators.noise_floor(spec, o * f_m)
            if fundamental.found and floor > 0:
                expected_db = 20 * math.log10(
                    max(fundamental.amplitude * ratio * o**2, 1e-300) / floor
                )
                if expected_db >= c.min_snr_db + 6.0:
                    required.append(o)
        lines = [(f'{o:g} f_m', o * f_m) for o in required]
        matches = indicators.match_lines(spec, lines, tolerance=tol, min_snr_db=c.min_snr_db)
        missing = [m.label for m in matches if not m.matched]
        values = {
            'source': 'prediction' if fresh else 'kinematics',
            'lines': len(lines),
            'matched': len(lines) - len(missing),
            'min_snr_db': c.min_snr_db,
            'warn_db': c.sideband_warn_db,
            'error_db': c.sideband_error_db,
        }
        for m in matches:
            values[f'{m.label} expected'] = m.expected
            values[f'{m.label} measured'] = m.measured
            values[f'{m.label} snr_db'] = m.snr_db
        if fresh:
            values['predicted_amplitude_f_m_m'] = pred.amplitude_m.get(1.0, math.nan)
        src = 'predicted' if fresh else 'kinematic (no fresh prediction)'
        base = window.baseline
        changes = self.deviations(window, base) if base is not None else {}
        for key, change in changes.items():
            values[f'{key[5:]} change_db'] = change
        if missing:
            level = Level.ERROR if '1 f_m' in missing else Level.WARN
            return self.status(c, level, f'{src} lines missing: {", ".join(missing)}', values)
        if changes:
            floors = (c.sideband_warn_db, c.sideband_error_db)
            graded_x = {
                key: self.limits(key, d, window, c, floors, two_sided=True)
                for key, d in changes.items()
            }
            level, key = self.grade(graded_x)
            values.update(self.graded_values(graded_x, key))
            if level != Level.OK:
                return self.status(
                    c,
                    level,
                    f'mesh harmonic {key[6:]} f_m {changes[key]:+.1f} dB against baseline '
                    f'(share of the window energy; WARN limit {graded_x[key][1]:.1f} dB)',
                    values,
                )
        present = ', '.join(label for label, _ in lines)
        return self.status(c, Level.OK, f'{src} mesh lines present: {present}', values)


class SidebandFault(SpectralCheck):
    """Sideband energy against the baseline, line by line (``r_i = 10 log10(E_i / B_i)``).

    - Level: the largest, over the members, of ``10 log10(mean_i E_i / B_i)`` over the
      member's lines (sensitive to a single risen line, averaged against noise).
    - Line ratios: the level's ``E_i / B_i`` is measured no lower than the baseline's noise
      floor around line i; the naming's no lower than the window's floor either, so that a
      line counts as evidence of its member's comb only as far as it stands out of the
      floor between the lines (:meth:`_ratios`).
    - Member: a local tooth fault feeds a comb on all its member's lines, so each member is
      scored by the median naming r_i over its *exclusive* lines (lines no other member
      has; all its lines if it has none). The member named is the best-scored one with
      exclusive lines, unless a member without exclusive lines (a fault frequency that is a
      multiple of another's, like the sun's 60 Hz against the ring's 15 Hz for Z_s = 18,
      Z_r = 72, N = 3) scores ``sideband_warn_db`` more: its lines then stand out of the
      finer comb. If no median passes the WARN threshold, the member with the largest mean
      naming ratio (``<m>_line_rise_db``) is the candidate; if that does not pass WARN
      either, the lines rose with the floor between them and the status says
      ``unlocalised``.
    - Localisation margin: the member is named only when its evidence (the median score, or
      the mean naming ratio when no median passes WARN) leads that of every other member with
      exclusive lines by ``localisation_margin_db``; otherwise the status says ``unlocalised``
      (``likely_member = 'unlocalised'``): a fault is there, the sidebands do not say where.
    """

    name = 'sideband fault'

    @fill_doc(_DOC)
    def deviations(self, window: Window, reference: Mapping[str, float]) -> dict[str, float]:
        """Per member m, ``10 log10(mean_i E_i / B_i)`` over its lines (statistic
        ``sideband <m>``; the level's ratios of :meth:`_ratios`).

        Parameters
        ----------
        {deviation_parameters}
        """
        ratio = self._ratios(window, reference)
        return {
            f'sideband {m}': db(float(np.mean(ratio[mask])))
            for m, mask in window.lines.member.items()
        }

    @staticmethod
    def _ratios(
        window: Window, reference: Mapping[str, float], window_floor: bool = False
    ) -> np.ndarray:
        """The level's ratios of :meth:`_line_ratios` (with ``window_floor``, the naming's)."""
        return SidebandFault._line_ratios(window, reference)[1 if window_floor else 0]

    @staticmethod
    def _line_ratios(
        window: Window, reference: Mapping[str, float]
    ) -> tuple[np.ndarray, np.ndarray]:
        """``max(E_i, N_i) / max(B_i, N_i)`` of every sideband line i of the window: its
        energy against the baseline's, both measured no lower than the baseline's noise
        floor ``N_i`` (``sideband_noise{i}`` of the baseline; 0 where an older baseline
        lacks it), so that a line that sinks into the noise of the baseline is not a ratio
        of two noise fluctuations. The floor is the baseline's alone: a tooth fault raises
        the floor of the window it is in along with its lines (a broken tooth's impacts
        are broadband), so the window's own floor would let the fault mask itself.

        Returns (level's ratios, naming's ratios): the naming's with ``N_i =
        max(N_i,window, N_i,baseline)``, a line counting only as far as it stands out of the
        floor of both, the evidence of a member's own comb (a rise of the lines together
        with the floor between them is no comb). The lines are read once for both."""
        ind = window.indicators
        n_lines = window.lines.offsets.size
        now = np.array([ind[f'sideband_line{i}'] for i in range(n_lines)])
        ref = np.array([reference.get(f'sideband_line{i}', math.nan) for i in range(n_lines)])
        if not np.all(np.isfinite(ref)):
            raise BaselineError("the baseline does not hold this gear set's sideband lines")
        base_floor = np.array([reference.get(f'sideband_noise{i}', 0.0) for i in range(n_lines)])
        window_floor = np.array([ind.get(f'sideband_noise{i}', 0.0) for i in range(n_lines)])
        tiny = 1e-30
        level, naming = (
            (np.maximum(now, noise) + tiny) / (np.maximum(ref, noise) + tiny)
            for noise in (
                np.where(np.isfinite(n), n, 0.0)
                for n in (base_floor, np.maximum(base_floor, window_floor))
            )
        )
        return level, naming

    def evaluate(self, window: Window, config: PipelineConfig) -> CheckStatus:
        c = config
        k = window.kinematics
        ind = window.indicators
        members = tuple(k.fault_hz)
        values = {f'{m}_share': ind[f'sideband_{m}'] for m in members}
        values.update(warn_db=c.sideband_warn_db, error_db=c.sideband_error_db)
        base = window.baseline
        if base is None:
            return self.status(c, Level.OK, window.baseline_note, {**values, **PAUSED})
        member = window.lines.member
        ratio, line = self._line_ratios(window, base)  # the level's, the naming's evidence
        r_db = 10.0 * np.log10(line)
        count = np.sum([member[m] for m in members], axis=0)
        rise, line_rise, score, has_exclusive = {}, {}, {}, {}
        for m in members:
            mask = member[m]
            rise[m] = db(float(np.mean(ratio[mask])))
            line_rise[m] = db(float(np.mean(line[mask])))
            exclusive = mask & (count == 1)
            has_exclusive[m] = bool(exclusive.any())
            score[m] = float(np.median(r_db[exclusive if has_exclusive[m] else mask]))
            values[f'{m}_rise_db'] = rise[m]
            values[f'{m}_line_rise_db'] = line_rise[m]
            values[f'{m}_median_rise_db'] = score[m]
            values[f'{m}_fault_hz'] = k.fault_hz[m]
        top_member = max(members, key=lambda m: rise[m])
        top = rise[top_member]
        floors = (c.sideband_warn_db, c.sideband_error_db)
        graded_x = {
            f'sideband {m}': self.limits(f'sideband {m}', rise[m], window, c, floors)
            for m in members
        }
        level, top_stat = self.grade(graded_x)
        values.update(self.graded_values(graded_x, top_stat))
        if level == Level.OK:
            values['likely_member'] = 'none'
            return self.status(
                c,
                Level.OK,
                f'sidebands within their limits (largest: {top_member} {top:+.1f} dB; '
                f'WARN limit {graded_x[top_stat][1]:.1f} dB)',
                values,
            )
        loc = localise(window, c)
        if loc is not None:
            values.update(_lattice_values(loc))
            return _lattice_status(
                self, c, level, loc, values, 'fault', f'sidebands up to {top:+.1f} dB'
            )
        values['localisation'] = 'sideband lines'
        owners = [m for m in members if has_exclusive[m]] or list(members)
        worst = max(owners, key=lambda m: score[m])
        for m in members:
            if not has_exclusive[m] and score[m] >= score[worst] + c.sideband_warn_db:
                worst = m
        if score[worst] < c.sideband_warn_db:
            worst = max(members, key=lambda m: line_rise[m])
        evidence = score if score[worst] >= c.sideband_warn_db else line_rise
        if evidence[worst] < c.sideband_warn_db:
            values['likely_member'] = 'unlocalised'
            return self.status(
                c,
                level,
                f'gear fault suspected, unlocalised: sidebands up to {top:+.1f} dB over '
                f"baseline, risen with the floor between them (no member's lines stand "
                f'{c.sideband_warn_db:g} dB out of it: {worst} {evidence[worst]:+.1f} dB)',
                values,
            )
        # rivals: members whose evidence is independent of the named one's -- those with
        # exclusive lines (a member without any shares all its lines, so its score rises
        # with the named one's; it is named only by the rule above)
        rivals = [m for m in owners if m != worst] if has_exclusive[worst] else list(owners)
        rivals = [m for m in rivals if m != worst]
        lead = evidence[worst] - max((evidence[m] for m in rivals), default=-math.inf)
        values['localisation_lead_db'] = lead
        values['localisation_margin_db'] = c.localisation_margin_db
        if lead < c.localisation_margin_db:
            values['likely_member'] = 'unlocalised'
            return self.status(
                c,
                level,
                f'gear fault suspected, unlocalised: sidebands up to {top:+.1f} dB over '
                f'baseline, no member leads by {c.localisation_margin_db:g} dB '
                f'({worst} leads by {lead:.1f} dB)',
                values,
            )
        values['likely_member'] = worst
        return self.status(
            c,
            level,
            f'{worst} fault suspected: sidebands at ±j·{k.fault_hz[worst]:.4g} Hz around the mesh '
            f'harmonics {score[worst]:+.1f} dB (median), up to {top:+.1f} dB over baseline',
            values,
        )


class VibrationLevel(SpectralCheck):
    """Window RMS against the baseline RMS: ``rise = 20 log10(rms / rms_0)`` [dB], graded as
    ``rise - mu`` against ``max(level_warn_db, warn_z sigma)`` /
    ``max(level_error_db, error_z sigma)`` (:meth:`Check.limits`)."""

    name = 'vibration level'

    @fill_doc(_DOC)
    def deviations(self, window: Window, reference: Mapping[str, float]) -> dict[str, float]:
        """Statistic ``rms``: ``20 log10(rms / rms_0)``.

        Parameters
        ----------
        {deviation_parameters}
        """
        rms_value, rms_0 = window.indicators.get('rms'), reference.get('rms')
        if rms_value is None or not rms_0 or rms_0 <= 0 or rms_value <= 0:
            return {}
        return {'rms': db((rms_value / rms_0) ** 2)}

    def evaluate(self, window: Window, config: PipelineConfig) -> CheckStatus:
        c = config
        rms_value = window.indicators['rms']
        base = window.baseline
        values = {'rms': rms_value, 'warn_db': c.level_warn_db, 'error_db': c.level_error_db}
        if base is None:
            return self.status(
                c, Level.OK, f'RMS {rms_value:.4g}; {window.baseline_note}', {**values, **PAUSED}
            )
        rise = db((rms_value / base['rms']) ** 2) if base['rms'] > 0 else math.inf
        floors = (c.level_warn_db, c.level_error_db)
        graded_x = {'rms': self.limits('rms', rise, window, c, floors)}
        level, top = self.grade(graded_x)
        values.update(baseline_rms=base['rms'], rise_db=rise, **self.graded_values(graded_x, top))
        return self.status(
            c,
            level,
            f'RMS {rms_value:.4g}, {rise:+.1f} dB against baseline {base["rms"]:.4g} '
            f'(WARN limit {graded_x["rms"][1]:.1f} dB)',
            values,
        )


class GearCondition(SpectralCheck):
    """Time-synchronous-average indicators of each shaft against the healthy baseline.

    For each average of the window (``sun``, ``planet1..N``, ``ring``: see
    :func:`~planetary_monitor.monitoring.window.condition_indicators`), with the baseline's
    medians (subscript 0):

    - ``NA4 = m4(r) / m2(r)_0^2`` of the residual ``r`` (Zakrajsek et al. 1993, the healthy
      baseline variance as the reference: NA4*), ``NB4`` likewise on the mesh-band envelope,
      and FM4 (Stewart 1977), reported for every shaft;
    - the evidence of a shaft is the larger of ``10 log10(FM4 / FM4_0)`` and the
      energy-equivalent rise of the fourth moment of the *difference* signal ``d``,
      ``5 log10(m4(d) / m4(d)_0)`` (equal to the energy rise ``10 log10(m2 / m2_0)`` when the
      waveform keeps its shape, more when it turns impulsive), with the white noise left
      in the averages taken out of both moments (:func:`difference_rise_db`). The
      difference signal drops the regular meshing pattern -- mesh harmonics and their
      first-order sidebands, which in the ring (planet-pass) average are the planet-pass
      modulation itself -- so a shaft with strong regular modulation is not made to look
      quiet by it.

    Level: the largest evidence against ``gear_warn_db`` / ``gear_error_db``.

    Localisation compares *absolute* excess energies, not rises: a fault that recurs every
    P mesh cycles adds its energy E to the difference signal of its own average and only a
    fraction (about gcd(P, T) / P for an average of period T) to the others', while a
    relative rise is largest wherever the baseline is quietest. A member's excess is the
    residual's ``m2(r) - m2(r)_0`` of its shaft (the largest over the planets; the residual
    keeps all of the fault's signature, the regular part cancels against the baseline). The
    averages' impulsiveness is the second piece of evidence: a local tooth fault raises the
    FM4 of its own shaft's average, which holds it once per period at full amplitude, more
    than the other averages' (on a fixed-axis pair each averages whole ``lcm(Z_1, Z_2)``
    periods, where the fault spreads over several places at a fraction of its amplitude).
    With ``E`` the lead of the member with the largest excess (``10 log10(excess / next
    excess)``) and ``K`` the lead of its shaft's FM4 rise over the largest of the other
    members' [dB], the rule is :func:`shaft_average_verdict`: the member is named when
    ``E >= localisation_margin_db`` or when ``E > 0`` and ``K >= m_K``, and is *not* named
    (``unlocalised``, the evidence disagrees) when ``K <= -m_K``, with
    ``m_K = max(fm4_margin_db, warn_z sqrt(sigma_1^2 + sigma_2^2))`` from the learned
    spreads of the two FM4 rises.
    """

    name = 'gear condition'

    @fill_doc(_DOC)
    def deviations(self, window: Window, reference: Mapping[str, float]) -> dict[str, float]:
        """Per shaft s with a baseline average: ``gear <s> difference``
        (:func:`difference_rise_db`: ``5 log10(m4(d) / m4(d)_0)`` without the noise) and
        ``gear <s> fm4`` (``10 log10(FM4 / FM4_0)``).

        Parameters
        ----------
        {deviation_parameters}
        """
        ind = window.indicators
        out = {}
        for s in sorted({key.split('_')[1] for key in ind if key.startswith('tsa_')}):
            out.update(_shaft_rises(ind, reference, s)[1])
        out.update(_lattice_rises(ind, reference))
        return out

    @fill_doc(_DOC)
    def statistic_hysteresis_db(self, name: str, config: PipelineConfig) -> float:
        """``lattice_hysteresis_db`` for the planet-pass lattice's rise (its healthy spread is
        a tenth of the averages'), ``hysteresis_db`` for the others [dB].

        Parameters
        ----------
        {statistic}
        config : PipelineConfig
            ``hysteresis_db``, ``lattice_hysteresis_db``.
        """
        return config.lattice_hysteresis_db if name == LATTICE_RING else config.hysteresis_db

    def evaluate(self, window: Window, config: PipelineConfig) -> CheckStatus:
        c = config
        ind = window.indicators
        shafts = sorted(
            {key.split('_')[1] for key in ind if key.startswith('tsa_') and key.endswith('_fm0')}
        )
        values: dict = {'warn_db': c.gear_warn_db, 'error_db': c.gear_error_db}
        if not shafts:
            return self.status(
                c, Level.OK, 'no synchronous average (too few revolutions in the window)', values
            )
        for s in shafts:
            values[f'{s}_fm0'] = ind[f'tsa_{s}_fm0']
            values[f'{s}_fm4'] = ind[f'tsa_{s}_fm4']
        base = window.baseline
        if base is None:
            return self.status(c, Level.OK, window.baseline_note, {**values, **PAUSED})
        if not any(key.startswith('tsa_') for key in base):
            return self.status(
                c, Level.OK, 'the baseline holds no synchronous-average indicators', values
            )
        evidence: dict[str, float] = {}
        excess: dict[str, float] = {}
        changes: dict[str, float] = {}  # the deviations of the shafts with evidence
        fm4_rises: dict[str, float] = {}  # the finite FM4 rises, by shaft
        for s in shafts:
            if any(
                f'tsa_{s}_{moment}' not in base
                for moment in ('residual_m2', 'difference_m4', 'envelope_m2', 'fm4')
            ):
                continue
            r2_0, e2_0 = base[f'tsa_{s}_residual_m2'], base[f'tsa_{s}_envelope_m2']
            na4 = ind[f'tsa_{s}_residual_m4'] / r2_0**2 if r2_0 > 0 else math.nan
            nb4 = ind[f'tsa_{s}_envelope_m4'] / e2_0**2 if e2_0 > 0 else math.nan
            rises, shaft_changes = _shaft_rises(ind, base, s)
            values.update(
                {
                    f'{s}_na4': na4,
                    f'{s}_nb4': nb4,
                    f'{s}_difference_rise_db': rises['difference'],
                    f'{s}_fm4_rise_db': rises['fm4'],
                }
            )
            if math.isfinite(rises['fm4']):
                fm4_rises[s] = rises['fm4']
            finite = [v for v in rises.values() if math.isfinite(v)]
            if finite:
                evidence[s] = max(finite)
                excess[s] = ind[f'tsa_{s}_residual_m2'] - r2_0
                changes.update(shaft_changes)
        if not evidence:
            return self.status(c, Level.OK, 'no shaft average in the baseline', values)
        top_shaft = max(evidence, key=evidence.get)
        top = evidence[top_shaft]
        changes.update(_lattice_rises(ind, base))
        gear_floors = (c.gear_warn_db, c.gear_error_db)  # the averages' and the sun comb's
        floors = {LATTICE_RING: (c.lattice_warn_db, c.lattice_error_db)}
        graded_x = {
            name: self.limits(name, d, window, c, floors.get(name, gear_floors))
            for name, d in changes.items()
        }
        if not graded_x:
            return self.status(c, Level.OK, 'no shaft average in the baseline', values)
        by_member: dict[str, tuple[float, str]] = {}
        for s, e in excess.items():
            member = _member_of(s)
            if member not in by_member or e > by_member[member][0]:
                by_member[member] = (e, s)
        worst = max(by_member, key=lambda m: by_member[m][0])
        best, shaft = by_member[worst]
        runner_up = max((e for m, (e, _) in by_member.items() if m != worst), default=0.0)
        lead = db(best / runner_up) if runner_up > 0 else (math.inf if best > 0 else -math.inf)
        fm4_lead, fm4_margin = _fm4_lead(fm4_rises, window, c, shaft, worst)
        named, reason = shaft_average_verdict(lead, c.localisation_margin_db, fm4_lead, fm4_margin)
        level, top_stat = self.grade(graded_x)
        values.update(self.graded_values(graded_x, top_stat))
        values.update(self.clear_margins(graded_x, c))
        values.update(
            top_rise_db=top,
            localisation_lead_db=lead,
            localisation_margin_db=c.localisation_margin_db,
            fm4_lead_db=fm4_lead,
            fm4_margin_db=fm4_margin,
            energy_member=worst if lead >= c.localisation_margin_db else 'unlocalised',
        )
        loc = localise(window, c)
        if loc is not None:
            values.update(_lattice_values(loc))
        if level == Level.OK:
            values['likely_member'] = 'none'
            return self.status(
                c,
                Level.OK,
                f'shaft averages within their limits (largest: {top_shaft} {top:+.1f} dB; '
                f'{top_stat} {graded_x[top_stat][0]:+.1f} dB, WARN limit '
                f'{graded_x[top_stat][1]:.1f} dB)',
                values,
            )
        if loc is not None:
            lead_x = graded_x[top_stat][0]
            evidence_text = (
                f'{top_stat} {lead_x:+.1f} dB'
                if top_stat in LATTICE_STATISTICS
                else f'{top_shaft} average {top:+.1f} dB'
            )
            return _lattice_status(self, c, level, loc, values, 'damage', evidence_text)
        values['localisation'] = 'shaft averages'
        if not named:
            values['likely_member'] = 'unlocalised'
            why = (
                f'the {shaft} average holds {lead:.1f} dB more of the added energy but '
                f"another member's FM4 rose {-fm4_lead:.1f} dB more (>= {fm4_margin:.2g} dB)"
                if reason == 'disagree'
                else f'no member holds {c.localisation_margin_db:g} dB more of the added '
                f'energy than the others, nor leads them in FM4 rise by {fm4_margin:.2g} dB'
            )
            return self.status(
                c,
                level,
                f'gear damage suspected, unlocalised: {top_shaft} average {top:+.1f} dB over '
                f'baseline; {why}',
                values,
            )
        values['likely_member'] = worst
        values['shaft'] = shaft
        how = f'{shaft} average holds {lead:.1f} dB more of the added energy than any other member'
        if reason == 'fm4':
            how += f', and its FM4 rose {fm4_lead:.1f} dB more (>= {fm4_margin:.2g} dB)'
        return self.status(
            c,
            level,
            f'{worst} damage suspected ({how}); averages up to {top:+.1f} dB over baseline',
            values,
        )


def shaft_average_verdict(
    energy_lead_db: float, energy_margin_db: float, fm4_lead_db: float, fm4_margin_db: float
) -> tuple[bool, str]:
    """Whether the gear condition names the member with the largest added energy in its
    shaft average, from that lead and its shaft's lead in FM4 rise.

    With ``E`` = ``energy_lead_db``, ``K`` = ``fm4_lead_db``, ``m_E``, ``m_K`` the margins:

    - ``K <= -m_K``: not named (``'disagree'``): another member's FM4 rose more;
    - ``E >= m_E``: named (``'energy'``);
    - ``E > 0`` and ``K >= m_K``: named (``'fm4'``): both point to it, the impulsiveness
      by its margin;
    - otherwise not named (``'weak'``).

    A ``K`` that is not finite (no FM4 rise of a shaft) leaves the energy rule alone.

    Parameters
    ----------
    energy_lead_db : float
        ``10 log10(excess / next excess)`` of the member's residual energy added over the
        baseline [dB] (``inf`` when no other member gained energy, ``-inf`` when none did).
    energy_margin_db : float
        ``m_E`` (``localisation_margin_db``) [dB].
    fm4_lead_db : float
        Its shaft's ``10 log10(FM4 / FM4_0)`` less the largest of the other members' [dB].
    fm4_margin_db : float
        ``m_K`` [dB] (> 0).

    Returns
    -------
    tuple of (bool, str)
        ``(named, reason)``, ``reason`` one of ``'energy'``, ``'fm4'``, ``'disagree'``,
        ``'weak'``.
    """
    fm4_known = math.isfinite(fm4_lead_db)
    if fm4_known and fm4_lead_db <= -fm4_margin_db:
        return False, 'disagree'
    if energy_lead_db >= energy_margin_db:
        return True, 'energy'
    if fm4_known and energy_lead_db > 0 and fm4_lead_db >= fm4_margin_db:
        return True, 'fm4'
    return False, 'weak'


def _fm4_lead(
    rises: Mapping[str, float], window: Window, config: PipelineConfig, shaft: str, member: str
) -> tuple[float, float]:
    """``(K, m_K)`` [dB] of :class:`GearCondition`'s localisation: the FM4 rise of ``shaft``
    (of ``member``) less the largest FM4 rise of another member's shaft (``rises``: the
    finite FM4 rises by shaft; NaN when either is missing), and
    ``max(fm4_margin_db, warn_z sqrt(sigma_shaft^2 + sigma_rival^2))`` from the learned
    spreads of the two ``gear <s> fm4`` statistics."""
    rivals = [s for s in rises if _member_of(s) != member]
    if shaft not in rises or not rivals:
        return math.nan, config.fm4_margin_db
    rival = max(rivals, key=rises.get)
    spread = window.baseline_spread
    sigma = math.hypot(*(spread.get(f'gear {s} fm4', (0.0, 0.0))[1] for s in (shaft, rival)))
    return rises[shaft] - rises[rival], max(config.fm4_margin_db, config.warn_z * sigma)


def _member_of(shaft: str) -> str:
    """The member of a shaft average (``'planet2'`` -> ``'planet'``)."""
    return 'planet' if shaft.startswith('planet') else shaft


def _shaft_rises(
    ind: Mapping[str, float], ref: Mapping[str, float], shaft: str
) -> tuple[dict[str, float], dict[str, float]]:
    """One shaft average's rises over the reference [dB], as :class:`GearCondition` reports
    them (``difference``: :func:`difference_rise_db`; ``fm4``: ``10 log10(FM4 / FM4_0)``, NaN
    without FM4_0) and as it grades them (its deviations ``gear <shaft> difference`` where
    finite, ``gear <shaft> fm4`` where both FM4 are positive)."""
    fm4, fm4_0 = ind.get(f'tsa_{shaft}_fm4', 0.0), ref.get(f'tsa_{shaft}_fm4', 0.0)
    rises = {
        'difference': difference_rise_db(ind, ref, shaft),
        'fm4': db(fm4 / fm4_0) if fm4_0 > 0 else math.nan,
    }
    graded = {}
    if math.isfinite(rises['difference']):
        graded[f'gear {shaft} difference'] = rises['difference']
    if fm4_0 > 0 and fm4 > 0:
        graded[f'gear {shaft} fm4'] = rises['fm4']
    return rises, graded


def _lattice_rises(ind: Mapping[str, float], ref: Mapping[str, float]) -> dict[str, float]:
    """The planet-pass lattice's statistics' rises ``10 log10(now / ref)`` [dB] over the
    reference, by deviation name, where both are positive."""
    out = {}
    for name, key in LATTICE_STATISTICS.items():
        now, before = ind.get(key, 0.0), ref.get(key, 0.0)
        if now > 0 and before > 0:
            out[name] = db(now / before)
    return out


def difference_rise_db(ind: Mapping[str, float], ref: Mapping[str, float], shaft: str) -> float:
    """The energy-equivalent rise of the fourth moment of a shaft average's difference
    signal against the baseline, the white noise left in the averages taken out [dB]:

        rise = 5 log10( max(m4', F) / max(m4'_0, F) ),    F = 3 sigma_max^4,

    with ``m4'`` the fourth moment without the noise
    (:func:`~planetary_monitor.dsp.gear_indicators.noise_corrected_m4` of
    ``difference_m2``, ``difference_m4`` and the average's ``noise_m2``, sigma^2), for the
    window and (subscript 0) the baseline, and ``sigma_max^2`` the larger of their noise
    levels: a difference signal at or under the noise's own fourth moment ``3 sigma^4`` is
    not measurable, so that a change of the sensor's noise floor alone (or of the
    machinery's broadband noise) does not read as gear damage. Without ``noise_m2`` in the
    window or the baseline (an older baseline) it is ``5 log10(m4 / m4_0)``.

    Parameters
    ----------
    ind, ref : Mapping[str, float]
        The window's indicators and the baseline's reference (``tsa_<shaft>_...``).
    shaft : str
        ``'sun'``, ``'planet1'`` .., ``'ring'``.

    Returns
    -------
    float
        The rise [dB]; NaN when the window or the baseline lacks the moments.
    """
    key = f'tsa_{shaft}_difference'
    m2, m4 = ind.get(f'{key}_m2', math.nan), ind.get(f'{key}_m4', math.nan)
    m2_0, m4_0 = ref.get(f'{key}_m2', math.nan), ref.get(f'{key}_m4', math.nan)
    if not (m4 > 0 and m4_0 > 0):
        return math.nan
    n, n_0 = ind.get(f'tsa_{shaft}_noise_m2', math.nan), ref.get(f'tsa_{shaft}_noise_m2', math.nan)
    if not (n > 0 and n_0 > 0 and math.isfinite(m2) and math.isfinite(m2_0)):
        return 0.5 * db(m4 / m4_0)
    floor = 3.0 * max(n, n_0) ** 2
    now = max(noise_corrected_m4(m2, m4, n), floor)
    before = max(noise_corrected_m4(m2_0, m4_0, n_0), floor)
    return 0.5 * db(now / before)


class VibrationSeverity(SpectralCheck):
    """ISO 20816 vibration severity: the velocity RMS over ``severity_f_lo_hz`` ..
    ``severity_f_hi_hz`` of the acceleration channel, in mm/s, sorted into zones A-D
    (:mod:`~planetary_monitor.dsp.severity`). Boundaries: ``severity_ab/bc/cd_mm_s`` when
    given, else the ISO 20816-3 table for ``severity_group`` and ``severity_foundation``.

    - ERROR (ISO "TRIP"): zone D, whatever the baseline (damage likely).
    - WARN (ISO "ALARM"): as ISO 20816-1 (6.5) recommends once the machine's own normal is
      known, a velocity ``v >= v_0 + severity_alarm_fraction x BC`` over the baseline's
      velocity ``v_0`` (BC the B/C boundary; the standard suggests 25 % of it), in a
      stationary window compared with the baseline; without a baseline (a bin still
      learning, ``severity_alarm_fraction = 0``) zone C. A window whose operating condition
      changes (a ramp, a level step) is judged by zone D only: the zones describe steady
      operation.

    The zone is always in the message and the values (``zone``), and a baseline that itself
    lies in zone C or D is said so: its boundaries may not fit the machine (ISO 20816-3
    covers 15 kW - 50 MW; gear units have their own part, ISO 20816-9), and a machine
    commissioned rough is not made to look smooth by its baseline.

    With ``severity_calibrated`` False (the channel's units or sample rate are not known, so
    its velocity is not in mm/s) the check is not evaluated: OK, whatever the velocity (its
    alarm never fires), saying so in the message and in the value ``evaluated``
    (``'no: channel not calibrated'``), with the velocity RMS still reported as a value."""

    name = 'vibration severity'

    def evaluate(self, window: Window, config: PipelineConfig) -> CheckStatus:
        c = config
        if not c.severity_calibrated:
            return self._uncalibrated(window, c)
        if c.severity_ab_mm_s > 0:
            bounds = severity.ZoneBoundaries(
                c.severity_ab_mm_s, c.severity_bc_mm_s, c.severity_cd_mm_s, 'given'
            )
        else:
            bounds = severity.zone_boundaries(c.severity_group, c.severity_foundation)
        values = {
            'zone_ab_mm_s': bounds.ab_mm_s,
            'zone_bc_mm_s': bounds.bc_mm_s,
            'zone_cd_mm_s': bounds.cd_mm_s,
            'boundaries': bounds.source,
            'band_hz': f'{c.severity_f_lo_hz:g}-{c.severity_f_hi_hz:g}',
        }
        v = window.indicators.get('velocity_rms_mm_s')
        if v is None:
            return self.status(
                c,
                Level.STALE,
                f'not evaluated: the window ({window.sample_rate_hz:g} Hz, '
                f'{window.end_s - window.start_s:.3g} s) cannot resolve '
                f'{c.severity_f_lo_hz:g}-{c.severity_f_hi_hz:g} Hz',
                values,
            )
        z = severity.zone(v, bounds)
        values.update(velocity_rms_mm_s=v, zone=z)
        meaning = {
            'A': 'as newly commissioned',
            'B': 'acceptable for long-term operation',
            'C': 'restricted operation: plan remedial action',
            'D': 'damage likely: act now',
        }[z]
        text = (
            f'velocity {v:.3g} mm/s RMS ({values["band_hz"]} Hz): zone {z}, {meaning} '
            f'({bounds.source})'
        )
        base = window.baseline
        v_0 = base.get('velocity_rms_mm_s') if base is not None else None
        if z == 'D':
            level = Level.ERROR
        elif v_0 is not None and c.severity_alarm_fraction > 0:
            alarm = v_0 + c.severity_alarm_fraction * bounds.bc_mm_s
            values.update(baseline_velocity_mm_s=v_0, alarm_mm_s=alarm)
            level = Level.WARN if v >= alarm else Level.OK
            text += f'; ALARM at {alarm:.3g} mm/s (baseline {v_0:.3g} mm/s'
            z_0 = severity.zone(v_0, bounds)
            if z_0 in ('C', 'D'):
                text += f', itself in zone {z_0}: check the zone boundaries for this machine'
            text += ')'
        elif not window.steady:
            level = Level.OK
            text += f'; zone C not judged: {window.baseline_note}' if z == 'C' else ''
        else:
            level = Level.WARN if z == 'C' else Level.OK
        return self.status(c, level, text, values)

    def _uncalibrated(self, window: Window, c: PipelineConfig) -> CheckStatus:
        """OK, not evaluated: the channel is declared uncalibrated (``severity_calibrated``)."""
        band = f'{c.severity_f_lo_hz:g}-{c.severity_f_hi_hz:g}'
        values = {'evaluated': 'no: channel not calibrated', 'band_hz': band}
        text = (
            'not evaluated: the channel is declared uncalibrated (severity_calibrated false; '
            'ISO 20816 needs an acceleration in m/s^2 on a true time base)'
        )
        v = window.indicators.get('velocity_rms_mm_s')
        if v is not None:
            values['velocity_rms_mm_s'] = v
            text += f'; velocity RMS {v:.3g} ({band} Hz, mm/s only if the channel is m/s^2)'
        return self.status(c, Level.OK, text, values)


class DataQuality(Check):
    """Data quality of the vibration input since the previous window.

    Its values also carry the analysed window's span (``window_start_s``, ``window_end_s``:
    sample stamps, full precision), which tells an integrator what data the window statuses
    describe.
    """

    name = 'data quality'

    def run(self, window: Window, config: PipelineConfig) -> CheckStatus:
        """The data-quality status of a window (see the class docstring).

        Parameters
        ----------
        window : Window
            The analysis window (its data-quality counts and span).
        config : PipelineConfig
            ``clip_warn_fraction``, ``nonfinite_error_fraction``.
        """
        c = config
        q = window.quality
        counts = q.continuity
        problems, warnings = [], []
        n = max(q.samples, 1)
        if q.nonfinite and q.nonfinite / n > c.nonfinite_error_fraction:
            problems.append(f'{q.nonfinite} non-finite samples')
        out_of_range = sum(k for _, k in q.out_of_range)
        if out_of_range and out_of_range / n > c.nonfinite_error_fraction:
            problems += [
                f'{name}: {out_of_range_text(k)} (out of range)' for name, k in q.out_of_range
            ]
        problems += _continuity_texts(counts)
        if q.rejected:
            problems.append(f'{q.rejected} malformed messages rejected (last: {q.last_rejected})')
        if q.implausible:
            problems.append(_implausible_text(q))
        if q.lost:
            problems.append(_lost_text(q))
        if q.failed_windows:
            problems.append(
                f'{q.failed_windows} windows not analysable, dropped (last: {q.last_failure})'
            )
        if q.unanalysed_s:
            problems.append(_unanalysed_text(q))
        if q.dead_channels:
            problems.append(f'dead channels: {", ".join(sorted(q.dead_channels))}')
        clip_fraction = q.clipped / n
        if clip_fraction > c.clip_warn_fraction:
            warnings.append(f'{100 * clip_fraction:.3g} % samples clipped')
        problems += q.events
        values = {
            'nonfinite_samples': q.nonfinite,
            'clip_fraction': clip_fraction,
            **_continuity_values(counts),
            'rejected_messages': q.rejected,
            'samples': q.samples,
            'last_rejected': q.last_rejected,
            'window_start_s': f'{window.start_s:.6f}',
            'window_end_s': f'{window.end_s:.6f}',
        }
        if q.implausible:
            values.update(implausible_readings=q.implausible, last_implausible=q.last_implausible)
        if out_of_range:
            values.update(out_of_range_samples=out_of_range)
        if q.lost:
            values.update(lost_messages=q.lost, last_lost=q.last_lost)
        if q.failed_windows:
            values.update(failed_windows=q.failed_windows, last_failure=q.last_failure)
        if q.unanalysed_s:
            values.update(unanalysed_s=q.unanalysed_s)
        if problems:
            return self.status(c, Level.ERROR, '; '.join(problems + warnings), values)
        if warnings:
            return self.status(c, Level.WARN, '; '.join(warnings), values)
        return self.status(c, Level.OK, 'no data-quality problems', values)

    @fill_doc(_DOC)
    def interim(self, q: QualityCounts, config: PipelineConfig) -> CheckStatus:
        """Rejected messages and readings, and discontinuities of the stream, reported at
        once, not only when the next window completes (a stream of nothing but malformed
        blocks or implausible speeds completes none, nor does one that ends after a gap).

        Parameters
        ----------
        q : QualityCounts
            The counts since the last window.
        {config}
        """
        parts = []
        values = {'rejected_messages': q.rejected, 'last_rejected': q.last_rejected}
        if q.rejected:
            parts.append(
                f'{q.rejected} malformed messages rejected since the last window '
                f'(last: {q.last_rejected})'
            )
        if q.implausible:
            parts.append(_implausible_text(q))
            values.update(implausible_readings=q.implausible, last_implausible=q.last_implausible)
        if q.lost:
            parts.append(_lost_text(q))
            values.update(lost_messages=q.lost, last_lost=q.last_lost)
        continuity = _continuity_texts(q.continuity)
        if continuity or q.unanalysed_s or q.events:
            parts += [f'{text} since the last window' for text in continuity]
            values.update(_continuity_values(q.continuity))
        if q.unanalysed_s:
            parts.append(_unanalysed_text(q))
            values.update(unanalysed_s=q.unanalysed_s)
        parts += q.events
        return self.status(config, Level.ERROR, '; '.join(parts), values)


def _continuity_texts(counts: ContinuityCounts) -> list[str]:
    """The data-quality problems among the block-continuity counts, one text each."""
    texts = []
    if counts.missing_blocks:
        texts.append(f'{counts.missing_blocks} blocks lost')
    if counts.rate_changes:
        texts.append(f'{counts.rate_changes} sample-rate changes')
    if counts.duplicates or counts.out_of_order:
        texts.append(f'{counts.duplicates + counts.out_of_order} duplicate/out-of-order blocks')
    if counts.retransmissions:
        texts.append(
            f'{counts.duplicate_samples} duplicate samples of {counts.retransmissions} '
            'retransmitted blocks dropped'
        )
    if counts.time_discontinuities:
        texts.append(f'{counts.time_discontinuities} timestamp jumps')
    if counts.restarts:
        texts.append(f'{counts.restarts} sequence restarts')
    return texts


def _continuity_values(counts: ContinuityCounts) -> dict[str, int]:
    return {
        'missing_blocks': counts.missing_blocks,
        'rate_changes': counts.rate_changes,
        'duplicates': counts.duplicates + counts.out_of_order,
        'retransmissions': counts.retransmissions,
        'duplicate_samples': counts.duplicate_samples,
        'time_jumps': counts.time_discontinuities,
        'restarts': counts.restarts,
    }


def _unanalysed_text(q: QualityCounts) -> str:
    return f'{q.unanalysed_s:.6g} s of buffered samples not analysed (the buffer restarted)'


def _lost_text(q: QualityCounts) -> str:
    return f'{q.lost} messages lost before analysis (last: {q.last_lost})'


def _implausible_text(q: QualityCounts) -> str:
    return f'{q.implausible} implausible readings rejected (last: {q.last_implausible})'


#: Members in the order of their fault lattices, finest first (for a fixed ring: the
#: planet's lines hold the sun's, the sun's hold the ring's; :func:`~planetary_monitor.dsp.
#: tsa.fault_lattice`).
LATTICE_ORDER = ('planet', 'sun', 'ring')
#: Status keys of :meth:`Check.clear_margins` (read by :meth:`Check.below`): per alarm
#: level, the largest over the graded statistics of ``x - threshold + hysteresis`` [dB]
#: (negative: every one lies under its threshold by its own hysteresis).
_CLEAR_MARGIN = ('clear_margin_warn_db', 'clear_margin_error_db')
#: The gear condition's fault-lattice statistics (:meth:`GearCondition.deviations`: rise of
#: the window's ``tsa_lattice_<name>`` over the baseline's): the coarsest lattice (for a fixed
#: ring the planet-pass lattice, on which every member's fault puts energy; graded from
#: ``lattice_warn_db``), and the sun's fault comb on it (graded from ``gear_warn_db``).
LATTICE_RING = 'lattice ring'
LATTICE_COMB = 'lattice sun comb'
LATTICE_STATISTICS = MappingProxyType(
    {LATTICE_RING: 'tsa_lattice_ring', LATTICE_COMB: LATTICE_SUN_COMB}
)


@dataclass(frozen=True)
class Localisation:
    """Which member a window's fault evidence points to (:func:`localise`).

    Attributes
    ----------
    member : str
        ``'sun'``, ``'planet'``, ``'ring'`` or ``'unlocalised'``.
    rise_db : Mapping[str, float]
        Per member, ``10 log10(G / G_0)`` [dB]: the rise of the (winsorised) mean synchronous
        line power over noise on its own fault lines (``G``,
        :func:`~planetary_monitor.dsp.tsa.lattice_powers`) against the baseline's (``G_0``).
    reason : str
        One sentence saying why (for the status message).
    comb : CombEvidence or None
        The split of the coarsest lattice by a finer member's comb, when the window and
        its baseline hold it.
    """

    member: str
    rise_db: Mapping[str, float]
    reason: str
    comb: CombEvidence | None = None


@dataclass(frozen=True)
class CombEvidence:
    """The split of the coarsest fault lattice by a finer member's unmodulated fault comb
    lying on it (:meth:`~planetary_monitor.dsp.tsa.FaultLattice.comb_bins`): for a fixed
    ring with ``Z_r / Z_s`` whole, the sun's comb ``N / Z_s`` lies on the ring lattice
    ``N / Z_r``, and a sun fault that the planet paths modulate little puts its energy
    there, on lines a ring fault raises too.

    Attributes
    ----------
    member : str
        The member whose comb it is (``'sun'``).
    rise_db : float
        ``10 log10(G_comb / G_comb,0)`` [dB]: the rise of the comb's mean line power over
        noise against the baseline.
    excess : float
        ``G_comb - G_comb,0``: the comb's added power per line [in units of the local noise].
    rest_excess : float
        ``G_rest - G_rest,0``: the same on the coarsest lattice's other lines.
    """

    member: str
    rise_db: float
    excess: float
    rest_excess: float


def decide_member(
    rise_db: Mapping[str, float],
    margin_db: float,
    order: tuple[str, ...] = LATTICE_ORDER,
    comb: CombEvidence | None = None,
) -> tuple[str, str]:
    """The localisation rule on the fault-lattice evidence (nested hypotheses).

    A local tooth fault of member m puts its energy only on m's lattice of mesh orders, and
    the lattices are nested (``order``, finest first: planet, sun, ring for a fixed ring;
    :func:`~planetary_monitor.dsp.tsa.fault_lattice`); the coarsest one also holds the
    healthy meshing. Hypothesis m predicts a rise on its own lines (those on no coarser
    lattice) and on the coarser lattices, none on a finer member's own lines; a fault
    spread over its lattice raises its own lines and those of the coarser non-coarsest
    members about equally. Walking from the finest lattice, with ``m`` a member and ``c``
    the next coarser one:

    - when the larger of ``rise_m`` and ``rise_c`` (``c`` not the coarsest) reaches
      ``margin_db``, there is energy off the coarser lattices: m is named when
      ``rise_m >= rise_c / 2`` (closer to m's prediction, equal rises, than to c's, none
      on m's lines), else the walk goes on with ``c``;
    - the last non-coarsest member is named when its rise reaches ``margin_db``;
    - otherwise the added energy lies on the coarsest lattice only (for a fixed ring: the
      planet-pass lattice). With ``comb`` evidence, that lattice is split by the finer
      member's unmodulated comb on it: a fault of the coarsest member adds about the same
      power per line to both parts, one of the comb's member adds it to its comb only; the
      comb's member is named when its comb rose by ``margin_db`` and the rest of the
      lattice gained less than half the comb's excess per line
      (``rest_excess < excess / 2``). Otherwise the coarsest member is named by exclusion.

    Parameters
    ----------
    rise_db : Mapping[str, float]
        Rise of each member's own-line power against the baseline [dB].
    margin_db : float
        Rise that counts as evidence [dB] (``lattice_margin_db``).
    order : tuple of str
        The members, finest lattice first.
    comb : CombEvidence, optional
        The split of the coarsest lattice (None: not available).

    Returns
    -------
    tuple of str
        ``(member, reason)``; ``member`` is ``'unlocalised'`` when the evidence of a finer
        member is missing (not a finite number).
    """
    finer = order[:-1]
    missing = [m for m in finer if not math.isfinite(rise_db.get(m, math.nan))]
    if missing:
        return 'unlocalised', f'no lattice evidence for {", ".join(missing)}'
    for i, m in enumerate(finer):
        coarser = order[i + 1]
        r = rise_db[m]
        if coarser in finer:
            rc = rise_db[coarser]
            if max(r, rc) >= margin_db and r >= rc / 2:
                return m, (
                    f'its own fault lines rose {r:+.1f} dB ({coarser} lines {rc:+.1f} dB), '
                    f'where no {" or ".join(order[i + 1 :])} fault puts energy'
                )
        elif r >= margin_db:
            return m, (
                f'its own fault lines rose {r:+.1f} dB (>= {margin_db:g} dB), '
                f'where no {" or ".join(order[i + 1 :])} fault puts energy'
            )
    coarsest = order[-1]
    seen = ', '.join(f'{m} {rise_db[m]:+.1f} dB' for m in finer)
    if (
        comb is not None
        and math.isfinite(comb.rise_db)
        and comb.rise_db >= margin_db
        and comb.rest_excess < comb.excess / 2
    ):
        return comb.member, (
            f'its fault comb on the {coarsest} lattice rose {comb.rise_db:+.1f} dB '
            f'({comb.excess:.1f} x noise per line), the other {coarsest} lines '
            f'{comb.rest_excess:+.1f} x noise (own lines of {seen})'
        )
    return coarsest, (
        f'the added energy lies on the {coarsest} lattice only (own lines of {seen}, '
        f'all < {margin_db:g} dB)'
    )


def localise(window: Window, config: PipelineConfig) -> Localisation | None:
    """The fault-lattice localisation of a window against its baseline, or None when the
    window or its baseline holds no lattice evidence (not a planetary set, fewer than two
    common fault periods in the window, a baseline without it).

    The evidence (:func:`~planetary_monitor.monitoring.window.condition_indicators`,
    ``tsa_lattice_{member}``) is the winsorised mean synchronous line power over the local
    noise on each member's own fault lines (:func:`~planetary_monitor.dsp.tsa.
    lattice_powers`); the rule is :func:`decide_member` with ``config.lattice_margin_db``.

    Parameters
    ----------
    window : Window
        The analysed window (its indicators and baseline entry).
    config : PipelineConfig
        ``lattice_margin_db``.
    """
    ind, base = window.indicators, window.baseline
    if base is None:
        return None
    rise = {}
    for m in LATTICE_ORDER:
        now, ref = ind.get(f'tsa_lattice_{m}'), base.get(f'tsa_lattice_{m}')
        if now is None or ref is None or not ref > 0:
            return None
        rise[m] = db(now / ref)
    comb = _comb_evidence(ind, base)
    member, reason = decide_member(rise, config.lattice_margin_db, comb=comb)
    return Localisation(member, MappingProxyType(rise), reason, comb)


def _comb_evidence(ind: Mapping[str, float], base: Mapping[str, float]) -> CombEvidence | None:
    """The :class:`CombEvidence` of a window (``tsa_lattice_sun_comb`` and
    ``tsa_lattice_ring_rest`` in the window and its baseline), or None (a baseline learned
    before the split, a set whose sun comb is not on the ring lattice)."""
    comb = ind.get(LATTICE_SUN_COMB), base.get(LATTICE_SUN_COMB)
    rest = ind.get(LATTICE_RING_REST), base.get(LATTICE_RING_REST)
    if None in comb or None in rest or not comb[1] > 0:
        return None
    return CombEvidence('sun', db(comb[0] / comb[1]), comb[0] - comb[1], rest[0] - rest[1])


def _lattice_status(
    check: Check,
    config: PipelineConfig,
    level: Level,
    loc: Localisation,
    values: dict,
    what: str,
    evidence: str,
) -> CheckStatus:
    """The alarmed status of a check whose member the fault lattices named: ``'<member>
    <what> suspected (<reason>); <evidence> over baseline'`` (``'gear <what> suspected,
    unlocalised ...'`` without a member)."""
    values['likely_member'] = loc.member
    values['localisation'] = 'fault lattice'
    if loc.member == 'unlocalised':
        message = f'gear {what} suspected, unlocalised ({loc.reason}): {evidence} over baseline'
    else:
        message = f'{loc.member} {what} suspected ({loc.reason}); {evidence} over baseline'
    return check.status(config, level, message, values)


def _lattice_values(loc: Localisation) -> dict:
    out = {f'{m}_lattice_rise_db': loc.rise_db[m] for m in LATTICE_ORDER}
    if loc.comb is not None:
        out.update(
            {
                f'{loc.comb.member}_comb_rise_db': loc.comb.rise_db,
                f'{loc.comb.member}_comb_excess': loc.comb.excess,
                f'{LATTICE_ORDER[-1]}_rest_excess': loc.comb.rest_excess,
            }
        )
    return out


@dataclass(frozen=True)
class InputTimes:
    """What the input checks read.

    Attributes
    ----------
    now_s : float
        The publication time (receiver's clock) [s].
    last_seen : Mapping[str, float or None]
        Each input's last arrival (receiver's clock) [s]; None when nothing has arrived.
    """

    now_s: float
    last_seen: Mapping[str, float | None]


class Freshness(Check):
    """Freshness of one input, like diagnostic_updater's ``TimeStampStatus``: STALE after
    ``stale_after_s`` without a message (age on the receiver's clock; a stamp ahead of the
    clock counts as fresh), else OK with the age.

    Parameters
    ----------
    key : str
        The input: ``'vibration'``, ``'speed'`` or ``'prediction'`` (the check is named
        ``input <key>``).
    """

    def __init__(self, key: str):
        self.key = key
        self.name = f'input {key}'

    def run(self, inputs: InputTimes, config: PipelineConfig) -> CheckStatus:
        """STALE or OK with the input's age.

        Parameters
        ----------
        inputs : InputTimes
            The publication time and the inputs' last arrivals.
        config : PipelineConfig
            ``stale_after_s``.
        """
        c = config
        seen = inputs.last_seen.get(self.key)
        if seen is None:
            return self.status(
                c,
                Level.STALE,
                f'no {self.key} message received',
                {'stale_after_s': c.stale_after_s},
            )
        age = max(0.0, inputs.now_s - seen)
        values = {'age_s': age, 'stale_after_s': c.stale_after_s}
        if age > c.stale_after_s:
            return self.status(c, Level.STALE, f'last {self.key} message {age:.1f} s ago', values)
        return self.status(c, Level.OK, f'{self.key} fresh ({age:.2f} s)', values)


#: The window checks, in publication order.
WINDOW_CHECKS: tuple[Check, ...] = (
    SpeedConsistency(),
    MeshFamily(),
    SidebandFault(),
    GearCondition(),
    VibrationLevel(),
    VibrationSeverity(),
    DataQuality(),
)
#: The input checks, in publication order.
INPUT_CHECKS: tuple[Freshness, ...] = (
    Freshness('vibration'),
    Freshness('speed'),
    Freshness('prediction'),
)
