"""The monitoring pipeline: sample blocks and speeds in, diagnostic statuses out (ROS-free).

One :class:`MonitoringPipeline` object is what the live ``spectral_comparison_node`` runs
and what ``planetary-monitor analyze-bag`` runs offline: both feed it decoded messages in
arrival order (:meth:`~MonitoringPipeline.add_speed`, :meth:`~MonitoringPipeline.add_vibration`,
:meth:`~MonitoringPipeline.add_predicted`, :meth:`~MonitoringPipeline.reject`) and read
statuses with :meth:`~MonitoringPipeline.statuses`. Everything except input staleness is
decided from the data alone (sample stamps, never a wall clock), so the same input gives
the same per-window results live and offline.

The pipeline buffers, windows and runs checks; it decides nothing itself:

1. it buffers the analysed vibration channel (``channel``) and tracks data quality (block
   continuity, non-finite, out-of-range, clipped and dead samples, rejected messages);
2. it cuts analysis windows ``window_s`` long (or ``window_revs`` input-shaft revolutions),
   advanced by ``window_s (1 - overlap)``; a window never spans a discontinuity (blocks
   lost, a rate change, a block not starting where the previous one ended, whatever its
   sequence number: the buffer restarts). A window is analysed only
   ``input_delay_s`` of data after its end, and takes the speed samples and the prediction by
   their stamps, so live (separate subscriptions) and offline (bag order) see the same inputs;
3. it builds one frozen :class:`~planetary_monitor.monitoring.window.Window` per analysis
   window (:func:`~planetary_monitor.monitoring.window.analyse_window`: speed, spectrum,
   kinematics, line energies, baseline entry, prediction, data-quality counts);
4. it runs the window checks (:data:`~planetary_monitor.monitoring.checks.WINDOW_CHECKS`) on
   it, publishing the condition checks' levels through their alarms
   (:mod:`~planetary_monitor.monitoring.alarms`: raised when a level holds in ``alarm_k`` of
   the last ``alarm_n`` windows, cleared after ``clear_windows`` windows below it by
   ``hysteresis_db``), and the input checks
   (:data:`~planetary_monitor.monitoring.checks.INPUT_CHECKS`, one freshness check per input)
   at every :meth:`~MonitoringPipeline.statuses` call;
5. it learns the healthy baseline from the window when the window is quasi-steady, its data
   quality is not ERROR and its speed consistency is OK.

Staleness (``input vibration``, ``input speed``, ``input prediction``) is judged at the
time given to :meth:`~MonitoringPipeline.statuses`: STALE after ``stale_after_s``
without a message, measured on the receiver's clock (``received_s`` of the ``add_*``
calls: the node clock live, the bag's receive time offline; the message stamp if not given).

The healthy baseline (:class:`~planetary_monitor.monitoring.baseline.Baseline`) is learned per
speed bin (``baseline_speed_bin_rpm`` wide) over the first ``baseline_windows`` windows in that
bin, or loaded from a file; while a bin is learning, the baseline checks report OK with
"learning baseline". Windows with data-quality errors are never learned.
"""

from __future__ import annotations

import dataclasses
import math
from collections import deque
from dataclasses import dataclass

import numpy as np

from planetary_monitor.blocks import SampleBlock
from planetary_monitor.dsp.data_quality import BlockContinuityTracker, assess_samples
from planetary_monitor.dsp.spectrum import Spectrum
from planetary_monitor.gearbox.gearset import GearSet
from planetary_monitor.monitoring.alarms import Alarm
from planetary_monitor.monitoring.baseline import Baseline, BaselineError
from planetary_monitor.monitoring.checks import (
    INPUT_CHECKS,
    WINDOW_CHECKS,
    Check,
    DataQuality,
    Freshness,
    InputTimes,
)
from planetary_monitor.monitoring.config import (
    CHECK_NAMES,
    PREFIX,
    PipelineConfig,
    check_name,
)
from planetary_monitor.monitoring.window import (
    Prediction,
    QualityCounts,
    Window,
    analyse_window,
    failed_window,
    prediction_from_block,
    prediction_problem,
)
from planetary_monitor.status import CheckStatus, Level
from planetary_monitor.units import rad_s_to_hz, rad_s_to_rpm

__all__ = [
    'PipelineConfig',
    'MonitoringPipeline',
    'WindowResult',
    'Baseline',
    'BaselineError',
    'CHECK_NAMES',
    'check_name',
]


@dataclass(frozen=True)
class WindowResult:
    """One analysis window: its time span, speed, spectrum, the window checks' statuses,
    and the :class:`~planetary_monitor.monitoring.window.Window` they were computed from.

    Attributes
    ----------
    start_s, end_s : float
        The window's span (sample stamps) [s].
    speed_rpm : float
        Its mean input speed [rpm]; NaN when unknown.
    axis : str
        ``'hz'`` or ``'order'`` (order-tracked spectrum).
    spectrum : Spectrum or None
        Its amplitude spectrum; None when not analysed.
    statuses : tuple of CheckStatus
        The window checks' published statuses (through the alarms), in publication order.
    indicators : dict
        The window's indicators (``rms``, line shares, condition indicators).
    window : Window or None
        The analysed window the statuses were computed from.
    raw_statuses : tuple of CheckStatus
        The window checks' own statuses, before the alarm semantics.
    """

    start_s: float
    end_s: float
    speed_rpm: float  # NaN when unknown
    axis: str  # 'hz' or 'order'
    spectrum: Spectrum | None
    statuses: tuple[CheckStatus, ...]
    indicators: dict
    window: Window | None = None
    raw_statuses: tuple[CheckStatus, ...] = ()  # before the alarm semantics

    def level(self, short_name: str) -> Level:
        """Level of a window check in this window.

        Parameters
        ----------
        short_name : str
            The check's short name, e.g. ``'sideband fault'``.

        Raises
        ------
        KeyError
            When no status of that check is in the window.
        """
        for s in self.statuses:
            if s.name.endswith(PREFIX + short_name):
                return s.level
        raise KeyError(short_name)


class MonitoringPipeline:
    """Buffers and windows the inputs and runs the checks; see the module docstring.

    Parameters
    ----------
    gearset : GearSet
        The monitored gear set (kinematics).
    config : PipelineConfig, optional
        Parameters (defaults if None).
    baseline : Baseline, optional
        A healthy baseline (e.g. :meth:`Baseline.load`); learned on line if None.
    window_checks, input_checks : tuple of checks, optional
        The checks run per window and per publication (default
        :data:`~planetary_monitor.monitoring.checks.WINDOW_CHECKS`,
        :data:`~planetary_monitor.monitoring.checks.INPUT_CHECKS`).
    """

    def __init__(
        self,
        gearset: GearSet,
        config: PipelineConfig | None = None,
        baseline: Baseline | None = None,
        *,
        window_checks: tuple[Check, ...] = WINDOW_CHECKS,
        input_checks: tuple[Freshness, ...] = INPUT_CHECKS,
    ):
        self.gearset = gearset
        self.config = config or PipelineConfig()
        c = self.config
        if (
            baseline is not None
            and baseline.gearset_name
            and baseline.gearset_name != gearset.name
        ):
            raise BaselineError(
                f'the baseline was learned on gear set {baseline.gearset_name!r}, '
                f'not {gearset.name!r}'
            )
        self.baseline = baseline or Baseline(
            c.baseline_speed_bin_rpm, c.baseline_windows, gearset.name
        )
        self.window_checks = tuple(window_checks)
        self.input_checks = tuple(input_checks)
        self._alarms = {
            i: Alarm(check)
            for i, check in enumerate(self.window_checks)
            if getattr(check, 'persistent', False)
        }
        self._quality_check = next(
            (ch for ch in self.window_checks if isinstance(ch, DataQuality)), DataQuality()
        )
        self._speeds: deque[tuple[float, float]] = deque(maxlen=4096)  # (stamp_s, rad/s)
        self._buffer: list[np.ndarray] = []
        # (mid-block stamp_s, header rad/s, end of the block in samples since the buffer began)
        self._buffer_header_speed: list[tuple[float, float, int]] = []
        self._buffer_n = 0
        self._buffer_hopped = 0  # samples hopped off the buffer since it began
        self._buffer_covered = 0  # its leading samples already in an analysed window
        self._buffer_start_s: float | None = None
        self._fs: float | None = None
        self._channel_index: int | None = None
        self._channels: tuple[str, ...] | None = None
        self._tracker = BlockContinuityTracker(
            rate_tolerance=c.sample_rate_tolerance,
            stamp_tolerance_s=c.stamp_tolerance_s,
            max_reorder=c.max_reorder,
        )
        self._reset_quality()
        self._predictions: deque[Prediction] = deque(maxlen=64)  # by stamp; see _prediction_for
        self._last_seen: dict[str, float | None] = {
            'vibration': None,
            'speed': None,
            'prediction': None,
        }
        self._latest: dict[str, CheckStatus] = {}
        self.windows: list[WindowResult] = []
        self.keep_windows = 0  # 0 = keep none (live); analyze-bag keeps all (-1)

    # ----------------------------------------------------------------- inputs
    def add_speed(
        self, stamp_s: float, speed_rad_s: float, *, received_s: float | None = None
    ) -> None:
        """An input-speed sample.

        Parameters
        ----------
        stamp_s : float
            Its stamp [s].
        speed_rad_s : float
            Input-shaft speed [rad/s]; non-finite or beyond ``max_speed_rpm``: rejected
            (data quality).
        received_s : float, optional
            The receiver's clock at arrival [s] (staleness is judged on it; default the stamp).
        """
        if not math.isfinite(speed_rad_s) or not math.isfinite(stamp_s):
            self.reject(stamp_s, f'non-finite input speed {speed_rad_s!r}')
            return
        if not self._plausible_speed(speed_rad_s, 'input speed'):
            return
        self._speeds.append((float(stamp_s), float(speed_rad_s)))
        self._last_seen['speed'] = stamp_s if received_s is None else received_s

    def reject(self, stamp_s: float | None, reason: str) -> None:
        """A message that broke the wire format: counted under data quality.

        Parameters
        ----------
        stamp_s : float or None
            When it arrived [s] (unused; kept for the callers' symmetry).
        reason : str
            The codec's reason (shown as ``last: ...``).
        """
        self._rejected += 1
        self._last_rejected = reason

    def count_lost(self, what: str, n: int = 1) -> None:
        """Messages lost before they reached the pipeline (reported under data quality).

        Parameters
        ----------
        what : str
            Which and why (e.g. ``'inbox full, oldest dropped: 3 on /gearbox/vibration'``).
        n : int, optional
            How many.
        """
        self._lost += int(n)
        self._last_lost = what

    def _plausible_speed(self, speed_rad_s: float, what: str) -> bool:
        """False (and a data-quality event) for a speed beyond ``max_speed_rpm``."""
        rpm = float(rad_s_to_rpm(speed_rad_s))
        if abs(rpm) <= self.config.max_speed_rpm:
            return True
        self._implausible += 1
        self._last_implausible = (
            f'{what} {rpm:.4g} rpm beyond max_speed_rpm {self.config.max_speed_rpm:g}'
        )
        return False

    def _event(self, text: str) -> None:
        """A data-quality event; repeats are counted, at most 16 distinct texts are kept."""
        if text in self._events or len(self._events) < 16:
            self._events[text] = self._events.get(text, 0) + 1
        else:
            self._events['other events'] = self._events.get('other events', 0) + 1

    def add_predicted(self, block: SampleBlock, *, received_s: float | None = None) -> None:
        """A predicted mesh-deflection block: its spectral lines become the family.

        A block that cannot be used (:func:`~planetary_monitor.monitoring.window.
        prediction_problem`: non-finite samples, samples out of range, every channel flat) is
        refused like an implausible speed, counted under data quality with the problem named;
        the previous prediction stays in use.

        Parameters
        ----------
        block : SampleBlock
            Predicted mesh deflections [m]; its header speed [rad/s].
        received_s : float, optional
            The receiver's clock at arrival [s] (default the block's end stamp).
        """
        self._last_seen['prediction'] = block.end_stamp_s if received_s is None else received_s
        speed = block.input_speed_rad_s
        if math.isfinite(speed) and not self._plausible_speed(speed, 'predicted-mesh speed'):
            return
        problem = prediction_problem(block)
        if problem:
            self._implausible += 1
            self._last_implausible = problem
            return
        entry = prediction_from_block(block, self.gearset, self.config)
        if entry is None:
            return
        self._predictions.append(entry)
        if len(self._predictions) > 1 and self._predictions[-2].stamp_s > block.stamp_s:
            self._predictions = deque(
                sorted(self._predictions, key=lambda e: e.stamp_s),
                maxlen=self._predictions.maxlen,
            )

    def _prediction_for(self, end_s: float) -> Prediction | None:
        """The latest prediction stamped at or before ``end_s``: chosen by stamp, not by
        arrival, so the choice does not depend on how topics interleave."""
        chosen = None
        for entry in self._predictions:
            if entry.stamp_s <= end_s:
                chosen = entry
        return chosen

    def add_vibration(
        self, block: SampleBlock, *, received_s: float | None = None
    ) -> list[WindowResult]:
        """A measured vibration block.

        Parameters
        ----------
        block : SampleBlock
            Measured vibration (signal units, e.g. m/s^2).
        received_s : float, optional
            The receiver's clock at arrival [s] (default the block's end stamp).

        Returns
        -------
        list of WindowResult
            The windows this block completed (analysed or dropped), in order.
        """
        c = self.config
        self._last_seen['vibration'] = block.end_stamp_s if received_s is None else received_s
        status = self._tracker.update(
            block.sequence, block.stamp_s, block.sample_rate_hz, block.n_samples
        )
        if c.stamp_tolerance_s >= 0.5 * block.duration_s:
            self._event(
                f'stamp_tolerance_s {c.stamp_tolerance_s:g} s is not under half the block '
                f'duration {block.duration_s:g} s: repeated, lost and next blocks cannot be '
                'told apart by their stamps'
            )
        if self._channels != block.channels:
            if self._channels is not None:
                self._event('channel set changed')
            self._channels = block.channels
            if c.channel and c.channel not in block.channels:
                self._event(
                    f'channel {c.channel!r} not in the block ({", ".join(block.channels)})'
                )
                self._channel_index = None
            else:
                self._channel_index = block.channels.index(c.channel) if c.channel else 0
            self._reset_buffer()
        if status.sequence_status in ('duplicate', 'out_of_order'):
            return []  # counted by the tracker, not analysed twice
        if status.duplicate_samples:
            # a retransmission extending past the stream's end: the samples received before
            # are dropped (counted by the tracker), its tail continues the stream
            k = status.duplicate_samples
            block = dataclasses.replace(
                block,
                stamp_s=block.stamp_s + k / block.sample_rate_hz,
                samples=block.samples[:, k:],
            )
        if status.sequence_status == 'gap' or status.rate_changed or status.time_discontinuity:
            # A window never spans a discontinuity. A restart of the publisher's counter
            # whose block starts where the last one ended has lost no samples, nor has a rate
            # within the tracker's tolerance of the last: counted (the restart), and the
            # buffer goes on.
            self._reset_buffer()
        self._fs = block.sample_rate_hz
        q = assess_samples(block.samples, full_scale=c.full_scale or None)
        self._nonfinite += int(np.sum(q.nan_counts) + np.sum(q.inf_counts))
        for ch in q.channels:
            if ch.n_out_of_range:
                name = block.channels[ch.index]
                self._out_of_range[name] = self._out_of_range.get(name, 0) + ch.n_out_of_range
        self._clipped += int(sum(ch.n_clipped for ch in q.channels))
        self._samples_seen += block.samples.size
        for i in q.dead_channels:
            self._dead.add(block.channels[i])
        if self._channel_index is None:
            return []
        x = np.asarray(block.samples[self._channel_index], dtype=float)
        if self._buffer_start_s is None:
            self._buffer_start_s = block.stamp_s
        header_speed = block.input_speed_rad_s
        if math.isfinite(header_speed) and not self._plausible_speed(
            header_speed, 'block header speed'
        ):
            header_speed = math.nan
        self._buffer.append(x)
        self._buffer_n += x.size
        self._buffer_header_speed.append(
            (
                block.stamp_s + 0.5 * block.duration_s,
                header_speed,
                self._buffer_hopped + self._buffer_n,
            )
        )
        out = []
        n_win = self._window_samples()
        hop = max(1, int(round(n_win * (1.0 - c.overlap))))
        lag = int(round(c.input_delay_s * self._fs))
        if n_win + lag > c.max_spectrum_points:
            # Never buffer what cannot be analysed (an absurd sample rate or window).
            self._implausible += 1
            self._last_implausible = (
                f'window of {n_win} samples at {self._fs:.6g} Hz exceeds max_spectrum_points '
                f'({c.max_spectrum_points}): data not analysed'
            )
            self._reset_buffer()
            return out
        while self._buffer_n >= n_win + lag:
            data = np.concatenate(self._buffer)
            start = self._buffer_start_s
            quality = self._take_quality()
            try:
                result = self._analyse(data[:n_win], start, self._fs, quality)
            except Exception as exc:  # noqa: BLE001 - any failure drops this window only
                result = self._failed(data[:n_win], start, self._fs, quality, exc)
            out.append(result)
            rest = data[hop:]
            self._buffer = [rest]
            self._buffer_n = rest.size
            self._buffer_start_s = start + hop / self._fs
            self._buffer_hopped += hop
            self._buffer_covered = max(0, n_win - hop)
            self._prune_header_speeds()
        return out

    def _prune_header_speeds(self) -> None:
        """Keep the block-header speeds a buffered or later sample can need: those of the
        blocks with samples still in the buffer and, before them, the last finite one (the
        left end of the interpolation at the buffer's first sample); none stamped more than
        1 s before that sample. So they never outnumber the buffered samples by more than one."""
        floor = self._buffer_start_s - 1.0
        kept = [e for e in self._buffer_header_speed if e[0] >= floor]
        held = [e for e in kept if e[2] > self._buffer_hopped]
        gone = [e for e in kept if e[2] <= self._buffer_hopped and math.isfinite(e[1])]
        self._buffer_header_speed = gone[-1:] + held

    def _window_samples(self) -> int:
        """Window length [samples]: window_revs at the latest known speed, else window_s."""
        c = self.config
        if c.window_revs > 0:
            speed = self._speeds[-1][1] if self._speeds else math.nan
            if not math.isfinite(speed) and self._buffer_header_speed:
                speed = self._buffer_header_speed[-1][1]
            if math.isfinite(speed) and speed > 0:
                seconds = min(c.window_revs / rad_s_to_hz(speed), c.max_window_s)
                return max(16, int(round(seconds * self._fs)))
        return max(16, int(round(c.window_s * self._fs)))

    def _reset_buffer(self) -> None:
        """Restart the buffer; what no window covered yet is counted as not analysed."""
        if self._buffer_n > self._buffer_covered:
            self._unanalysed_s += (self._buffer_n - self._buffer_covered) / self._fs
        self._buffer, self._buffer_n, self._buffer_start_s = [], 0, None
        self._buffer_header_speed, self._buffer_hopped = [], 0
        self._buffer_covered = 0  # leading samples already in an analysed window

    def _event_texts(self) -> tuple[str, ...]:
        return tuple(f'{e} (x{n})' if n > 1 else e for e, n in self._events.items())

    def _reset_quality(self) -> None:
        self._events: dict[str, int] = {}
        self._rejected = 0
        self._last_rejected = ''
        self._implausible = 0
        self._last_implausible = ''
        self._lost = 0
        self._last_lost = ''
        self._unanalysed_s = 0.0
        self._nonfinite = 0
        self._out_of_range: dict[str, int] = {}  # channel: samples beyond MAX_SAMPLE_MAGNITUDE
        self._clipped = 0
        self._samples_seen = 0
        self._dead: set[str] = set()

    def _take_quality(self) -> QualityCounts:
        """The data-quality counts since the previous window (and restart them)."""
        q = QualityCounts(
            continuity=self._tracker.reset_window(),
            nonfinite=self._nonfinite,
            out_of_range=tuple(sorted(self._out_of_range.items())),
            clipped=self._clipped,
            samples=self._samples_seen,
            rejected=self._rejected,
            last_rejected=self._last_rejected,
            dead_channels=frozenset(self._dead),
            events=self._event_texts(),
            implausible=self._implausible,
            last_implausible=self._last_implausible,
            lost=self._lost,
            last_lost=self._last_lost,
            unanalysed_s=self._unanalysed_s,
        )
        self._reset_quality()
        return q

    # ----------------------------------------------------------------- analysis
    def _speed_profile(self, start_s: float, end_s: float) -> tuple[np.ndarray, np.ndarray] | None:
        """(times, rad/s) covering the window, from the speed topic or the block headers."""
        c = self.config
        pts = [(t, v) for t, v in self._speeds if start_s - c.stale_after_s <= t <= end_s + 0.5]
        if not pts:
            pts = [(t, v) for t, v, _ in self._buffer_header_speed if math.isfinite(v)]
        if not pts:
            return None
        t, v = np.array(pts).T
        return t, v

    def _analyse(
        self, x: np.ndarray, start_s: float, fs: float, quality: QualityCounts
    ) -> WindowResult:
        """Build the window, run the window checks, learn; keep the latest statuses."""
        c = self.config
        end_s = start_s + x.size / fs
        window = analyse_window(
            x,
            start_s,
            fs,
            self._speed_profile(start_s, end_s),
            self.gearset,
            c,
            self.baseline,
            self._prediction_for(end_s),
            quality,
        )
        raw = self.run_checks(window)
        levels = {check.name: s.level for check, s in zip(self.window_checks, raw)}
        learn = (
            window.spectrum is not None
            and window.steady
            and levels.get('data quality', Level.OK) < Level.ERROR
            and levels.get('speed consistency', Level.OK) == Level.OK
        )
        if learn:
            self.baseline.learn(
                window.speed_rpm,
                dict(window.indicators),
                lambda reference, w=window: self._deviations(w, reference),
            )
        return self.publish(window, raw)

    def run_checks(self, window: Window) -> tuple[CheckStatus, ...]:
        """The window checks' raw statuses of one analysed window (before the alarms).

        Parameters
        ----------
        window : Window
            An analysed window (:func:`~planetary_monitor.monitoring.window.analyse_window`),
            e.g. one kept from an earlier run (``WindowResult.window``).

        Returns
        -------
        tuple of CheckStatus
            One raw status per window check, in publication order.
        """
        return tuple(self._run(check, window) for check in self.window_checks)

    def judge(self, window: Window) -> WindowResult:
        """Run the window checks on a kept window and publish them through this pipeline's
        alarms, without learning: re-scoring recorded windows under other check or alarm
        parameters (``benchmarks/detection_sweep.py``) without re-analysing them.

        Parameters
        ----------
        window : Window
            An analysed window; the baseline entry it holds is used as it is.

        Returns
        -------
        WindowResult
            As the pipeline would have published it (the alarms advance by one window).
        """
        return self.publish(window, self.run_checks(window))

    def _deviations(self, window: Window, reference) -> dict[str, float]:
        """The window checks' statistics of ``window`` against ``reference`` [dB] (what the
        baseline learns the spread of); a check that fails to compute them adds none."""
        out: dict[str, float] = {}
        for check in self.window_checks:
            try:
                out.update(check.deviations(window, reference))
            except Exception:  # noqa: BLE001, S112 - as in _run: one check must not stop others
                continue
        return out

    def _run(self, check: Check, window: Window) -> CheckStatus:
        """One check on one window; a check that fails goes STALE with the reason."""
        try:
            return check.run(window, self.config)
        except Exception as exc:  # noqa: BLE001 - one failing check must not stop the others
            return check.status(
                self.config,
                Level.STALE,
                f'not evaluated: the check failed ({type(exc).__name__}: {exc})',
                {},
            )

    def _failed(
        self, x: np.ndarray, start_s: float, fs: float, quality: QualityCounts, exc: Exception
    ) -> WindowResult:
        """A window whose analysis failed: dropped (never retried) and counted; the spectral
        checks go STALE with the reason, data quality reports the dropped window."""
        reason = f'{type(exc).__name__}: {exc}'
        end_s = start_s + x.size / fs
        quality = dataclasses.replace(
            quality,
            failed_windows=quality.failed_windows + 1,
            last_failure=f'{start_s:.3f}-{end_s:.3f} s: {reason}',
        )
        window = failed_window(start_s, end_s, fs, f'analysis failed ({reason})', quality)
        return self.publish(window, self.run_checks(window))

    def publish(self, window: Window, raw: tuple[CheckStatus, ...]) -> WindowResult:
        """Publish a window: its raw statuses through the alarms, kept as the latest.

        Parameters
        ----------
        window : Window
            The window.
        raw : tuple of CheckStatus
            Its raw statuses (:meth:`run_checks`), one per window check.

        Returns
        -------
        WindowResult
            The window with its published (alarm-filtered) and raw statuses.
        """
        start_s, end_s = window.start_s, window.end_s
        statuses = tuple(
            self._alarms[i].update(s, start_s, end_s, self.config) if i in self._alarms else s
            for i, s in enumerate(raw)
        )
        for s in statuses:
            self._latest[s.name] = s
        result = WindowResult(
            start_s,
            end_s,
            window.speed_rpm,
            window.axis,
            window.spectrum,
            statuses,
            dict(window.indicators),
            window,
            raw,
        )
        if self.keep_windows:
            self.windows.append(result)
        return result

    # ----------------------------------------------------------------- outputs
    def statuses(self, now_s: float) -> list[CheckStatus]:
        """The latest status of every check, in publication order.

        Parameters
        ----------
        now_s : float
            The receiver's clock [s]: input staleness is judged at it.

        Returns
        -------
        list of CheckStatus
            The window checks' latest (alarm-filtered) statuses, then the input checks';
            ``data quality`` is the events since the last window instead when there are any
            (rejected, implausible or lost messages, discontinuities of the stream:
            :meth:`DataQuality.interim <planetary_monitor.monitoring.checks.DataQuality.interim>`).
        """
        c = self.config
        out = []
        for check in self.window_checks:
            name = check_name(check.name, c.namespace)
            s = self._latest.get(name)
            if check is self._quality_check and self._quality_pending():
                s = check.interim(self._pending_quality(), c)
            elif s is None:
                s = check.status(c, Level.STALE, 'no analysis window yet', {})
            out.append(s)
        inputs = InputTimes(now_s, dict(self._last_seen))
        out.extend(check.run(inputs, c) for check in self.input_checks)
        return out

    def _quality_pending(self) -> bool:
        """Data-quality events since the last window that are published at once: rejected,
        implausible or lost messages, discontinuities of the stream, other events."""
        return bool(
            self._rejected
            or self._implausible
            or self._lost
            or self._unanalysed_s
            or self._events
            or not self._tracker.window.ok
        )

    def _pending_quality(self) -> QualityCounts:
        return QualityCounts(
            continuity=self._tracker.window.copy(),
            rejected=self._rejected,
            last_rejected=self._last_rejected,
            implausible=self._implausible,
            last_implausible=self._last_implausible,
            lost=self._lost,
            last_lost=self._last_lost,
            events=self._event_texts(),
            unanalysed_s=self._unanalysed_s,
        )

    def last_input_s(self) -> float | None:
        """The latest arrival of any input on the receiver's clock [s] (None before the
        first message)."""
        seen = [v for v in self._last_seen.values() if v is not None]
        return max(seen) if seen else None
