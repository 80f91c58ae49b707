"""The monitoring pipeline: sample blocks and speeds in, diagnostic statuses out (ROS-free).

One :class:`MonitoringPipeline` object is what the live ``spectral_comparison_node`` runs
and what ``planetary-monitor analyze-bag`` runs offline: both feed it decoded messages in
arrival order (:meth:`~MonitoringPipeline.add_speed`, :meth:`~MonitoringPipeline.add_vibration`,
:meth:`~MonitoringPipeline.add_predicted`, :meth:`~MonitoringPipeline.reject`) and read
statuses with :meth:`~MonitoringPipeline.statuses`. Everything except input staleness is
decided from the data alone (sample stamps, never a wall clock), so the same input gives
the same per-window results live and offline.

Per analysis window (``window_s`` long, advanced by ``window_s (1 - overlap)``) of the
analysed vibration channel:

1. the input speed over the window (speed topic, else the blocks' header speed);
2. a spectrum: Welch amplitude spectrum in Hz, or, when the speed varies by more than
   ``order_tracking_threshold`` (relative) within the window, a computed-order-tracking
   spectrum with the sun (input) shaft as reference; all expected lines are then
   expressed in orders of the input shaft;
3. the checks (one :class:`~planetary_monitor.status.CheckStatus` each, name prefix
   ``planetary_monitor: ``):

   - ``speed consistency``: the measured mesh frequency (largest peak within
     ``± speed_search_fraction`` of the expected f_m) against f_m from the speed input;
     WARN above ``speed_tolerance`` relative deviation, ERROR above 3×;
   - ``mesh family``: the lines of the predicted spectrum (k f_m and fractional
     0.25/0.5/0.75 f_m lines that the model predicts above ``predicted_line_fraction`` of
     its strongest line; the kinematic k f_m family when no prediction is fresh) must stand
     ``min_snr_db`` above the measured noise floor: WARN when a harmonic is missing,
     ERROR when f_m itself is;
   - ``sideband fault``: for each member m (sun, planet, ring) the sideband energy at
     k f_m ± j f_fault,m (j = 1..n_sidebands, k = 1..n_harmonics) relative to the energy
     of the mesh harmonics, compared in dB with the healthy baseline; the member with
     the largest rise is named; WARN above ``sideband_warn_db``, ERROR above
     ``sideband_error_db``;
   - ``vibration level``: window RMS against the baseline RMS, WARN/ERROR above
     ``level_warn_db``/``level_error_db``;
   - ``data quality``: NaN/inf samples, clipping, dead channels, sequence gaps,
     duplicates, sample-rate changes, timestamp jumps and rejected (malformed) messages
     since the previous window; ERROR for lost or corrupt data, WARN for clipping.

Topics interleave differently live (separate subscriptions) and offline (bag order): a
window is analysed only ``input_delay_s`` of data after its end, and it takes the speed
samples and the prediction by their stamps, so both see the same inputs.

Staleness (``input vibration``, ``input speed``, ``input prediction``) is judged at the
time given to :meth:`~MonitoringPipeline.statuses`: STALE after ``stale_after_s``
without a message, measured on the receiver's clock (``received_s`` of the ``add_*``
calls: the node clock live, the bag's receive time offline; the message stamp if not given).

The healthy baseline is learned per speed bin (``baseline_speed_bin_rpm`` wide) over the
first ``baseline_windows`` windows in that bin, or loaded from a file
(:meth:`Baseline.load`); while a bin is learning, the baseline checks report OK with
"learning baseline". Windows with data-quality errors are never learned.
"""

from __future__ import annotations

import json
import math
from collections import deque
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

import numpy as np

from planetary_monitor.blocks import SampleBlock
from planetary_monitor.dsp import indicators
from planetary_monitor.dsp.data_quality import BlockContinuityTracker, assess_samples
from planetary_monitor.dsp.spectrum import Spectrum, amplitude_spectrum, order_spectrum
from planetary_monitor.errors import BaselineError
from planetary_monitor.gearbox.gearset import GearSet
from planetary_monitor.gearbox.kinematics import FRACTIONAL_MESH_ORDERS, kinematics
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

PREFIX = 'planetary_monitor: '
#: Check names (without the prefix), in publication order.
CHECK_NAMES = (
    'speed consistency',
    'mesh family',
    'sideband fault',
    'vibration level',
    'data quality',
    'input vibration',
    'input speed',
    'input prediction',
)
WINDOW_CHECKS = CHECK_NAMES[:5]


def check_name(short: str) -> str:
    return PREFIX + short


def _db(ratio: float) -> float:
    return 10.0 * math.log10(ratio) if ratio > 0 else -math.inf


@dataclass(frozen=True)
class PipelineConfig:
    """Parameters of the pipeline (the node's parameters of the same names)."""

    hardware_id: str = 'planetary_gearbox'
    channel: str = ''  # analysed vibration channel; '' = the first
    window_s: float = 4.0  # analysis window length [s]
    window_revs: float = 0.0  # window length in input-shaft revolutions (0 = use window_s)
    overlap: float = 0.75  # overlap of successive windows (0 <= overlap < 1)
    window_function: str = 'hann'
    averages: int = 3  # Welch segments per window (50 % overlap)
    n_harmonics: int = 3  # mesh harmonics examined
    n_sidebands: int = 3  # sidebands per side and harmonic
    speed_tolerance: float = 0.02  # relative f_m deviation for WARN (ERROR at 3x)
    speed_search_fraction: float = 0.1  # search band for the measured f_m (relative)
    order_tracking_threshold: float = 0.01  # relative speed variation that switches to orders
    min_snr_db: float = 6.0  # a line is present this far above the floor
    predicted_line_fraction: float = 0.05  # predicted lines weaker than this are ignored
    sideband_warn_db: float = 6.0
    sideband_error_db: float = 12.0
    level_warn_db: float = 6.0
    level_error_db: float = 12.0
    baseline_windows: int = 8
    baseline_speed_bin_rpm: float = 100.0
    stale_after_s: float = 3.0
    full_scale: float = 0.0  # sensor full scale (same units); 0 = unknown
    clip_warn_fraction: float = 1e-4
    nonfinite_error_fraction: float = 0.0  # any NaN/inf above this fraction is an ERROR
    min_speed_rpm: float = 60.0  # below this the spectral checks are not run
    input_delay_s: float = 0.5  # a window is analysed once this much more data has come,
    #                                        so speed and prediction messages up to its end are in

    def __post_init__(self):
        problems = []
        positive = (
            'window_s',
            'speed_tolerance',
            'speed_search_fraction',
            'order_tracking_threshold',
            'baseline_speed_bin_rpm',
            'stale_after_s',
            'predicted_line_fraction',
        )
        for name in positive:
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                problems.append(f'{name} must be > 0 (got {v!r})')
        if not 0.0 <= self.overlap < 1.0:
            problems.append(f'overlap must be within [0, 1) (got {self.overlap!r})')
        for name in ('averages', 'n_harmonics', 'n_sidebands', 'baseline_windows'):
            v = getattr(self, name)
            if not isinstance(v, int) or v < 1:
                problems.append(f'{name} must be an integer >= 1 (got {v!r})')
        if self.sideband_error_db < self.sideband_warn_db:
            problems.append('sideband_error_db must be >= sideband_warn_db')
        if self.level_error_db < self.level_warn_db:
            problems.append('level_error_db must be >= level_warn_db')
        for name in (
            'input_delay_s',
            'window_revs',
            'full_scale',
            'clip_warn_fraction',
            'nonfinite_error_fraction',
            'min_speed_rpm',
            'min_snr_db',
        ):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                problems.append(f'{name} must be >= 0 (got {v!r})')
        if problems:
            raise ValueError('; '.join(problems))

    @classmethod
    def field_names(cls) -> tuple[str, ...]:
        return tuple(f.name for f in fields(cls))


# --------------------------------------------------------------------------- baseline
_BASELINE_KEYS = ('rms',)


@dataclass
class _BinStats:
    samples: list = field(default_factory=list)  # per learned window: dict of indicators
    learned: bool = False
    median: dict = field(default_factory=dict)


class Baseline:
    """Healthy reference per speed bin: median RMS and sideband ratios per member."""

    VERSION = 1

    def __init__(self, bin_rpm: float, windows: int, gearset_name: str = '', frozen: bool = False):
        self.bin_rpm = float(bin_rpm)
        self.windows = int(windows)
        self.gearset_name = gearset_name
        self.frozen = frozen  # a loaded baseline is not extended
        self.bins: dict[int, _BinStats] = {}

    def bin_of(self, speed_rpm: float) -> int:
        return int(round(speed_rpm / self.bin_rpm))

    def lookup(self, speed_rpm: float) -> dict | None:
        """The learned medians for this speed's bin (None while learning / unknown)."""
        b = self.bins.get(self.bin_of(speed_rpm))
        return b.median if b is not None and b.learned else None

    def progress(self, speed_rpm: float) -> int:
        b = self.bins.get(self.bin_of(speed_rpm))
        return len(b.samples) if b is not None else 0

    def learn(self, speed_rpm: float, values: dict) -> None:
        if self.frozen:
            return
        b = self.bins.setdefault(self.bin_of(speed_rpm), _BinStats())
        if b.learned:
            return
        b.samples.append(
            {
                k: float(v)
                for k, v in values.items()
                if k in _BASELINE_KEYS or k.startswith(('sideband_', 'mesh_h'))
            }
        )
        if len(b.samples) >= self.windows:
            keys = b.samples[0].keys()
            b.median = {k: float(np.median([s[k] for s in b.samples])) for k in keys}
            b.learned = True

    def to_dict(self) -> dict:
        return {
            'format': 'planetary_monitor.baseline',
            'version': self.VERSION,
            'gearset': self.gearset_name,
            'bin_rpm': self.bin_rpm,
            'windows': self.windows,
            'bins': [
                {'speed_rpm': k * self.bin_rpm, **b.median}
                for k, b in sorted(self.bins.items())
                if b.learned
            ],
        }

    def save(self, path: str | Path) -> None:
        if not any(b.learned for b in self.bins.values()):
            raise BaselineError(
                f'{path}: no speed bin has a complete baseline '
                f'({self.windows} healthy windows needed per bin)'
            )
        Path(path).write_text(json.dumps(self.to_dict(), indent=2) + '\n')

    @classmethod
    def from_dict(cls, doc: Any, source: str = '<baseline>') -> Baseline:
        if not isinstance(doc, dict) or doc.get('format') != 'planetary_monitor.baseline':
            raise BaselineError(f'{source}: not a planetary_monitor baseline file')
        if doc.get('version') != cls.VERSION:
            raise BaselineError(f'{source}: unsupported baseline version {doc.get("version")!r}')
        try:
            base = cls(
                float(doc['bin_rpm']),
                int(doc['windows']),
                str(doc.get('gearset', '')),
                frozen=True,
            )
            for entry in doc['bins']:
                median = {k: float(v) for k, v in entry.items() if k != 'speed_rpm'}
                if 'rms' not in median:
                    raise KeyError('rms')
                stats = _BinStats(learned=True, median=median)
                base.bins[base.bin_of(float(entry['speed_rpm']))] = stats
        except (KeyError, TypeError, ValueError) as exc:
            raise BaselineError(f'{source}: malformed baseline ({exc})') from None
        if not base.bins:
            raise BaselineError(f'{source}: the baseline has no speed bins')
        return base

    @classmethod
    def load(cls, path: str | Path) -> Baseline:
        try:
            doc = json.loads(Path(path).read_text())
        except OSError as exc:
            raise BaselineError(f'{path}: cannot read ({exc.strerror})') from None
        except json.JSONDecodeError as exc:
            raise BaselineError(f'{path}: not JSON ({exc})') from None
        return cls.from_dict(doc, str(path))


# --------------------------------------------------------------------------- results
@dataclass(frozen=True)
class WindowResult:
    """One analysis window: its time span, speed, spectra and the window checks."""

    start_s: float
    end_s: float
    speed_rpm: float  # NaN when unknown
    axis: str  # 'hz' or 'order'
    spectrum: Spectrum | None
    statuses: tuple[CheckStatus, ...]
    indicators: dict

    def level(self, short_name: str) -> Level:
        for s in self.statuses:
            if s.name == check_name(short_name):
                return s.level
        raise KeyError(short_name)


# --------------------------------------------------------------------------- pipeline
class MonitoringPipeline:
    """Window in, statuses out. See the module docstring."""

    def __init__(
        self,
        gearset: GearSet,
        config: PipelineConfig | None = None,
        baseline: Baseline | None = None,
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
        self._speeds: deque[tuple[float, float]] = deque(maxlen=4096)  # (stamp_s, rad/s)
        self._buffer: list[np.ndarray] = []
        self._buffer_header_speed: list[tuple[float, float]] = []
        self._buffer_n = 0
        self._buffer_start_s: float | None = None
        self._fs: float | None = None
        self._channel_index: int | None = None
        self._channels: tuple[str, ...] | None = None
        self._tracker = BlockContinuityTracker()
        self._last_end_s: float | None = None
        self._steady = False  # speed spread of the window being analysed (see _analyse)
        self._spread_rpm = math.nan
        self._quality_events: list[str] = []
        self._rejected = 0
        self._last_rejected = ''
        self._nonfinite = 0
        self._clipped = 0
        self._samples_seen = 0
        self._dead: set[str] = set()
        self._predictions: deque[dict] = deque(maxlen=64)  # by stamp; see _prediction_for
        self._last_seen = {'vibration': None, 'speed': None, 'prediction': None}
        self._latest: dict[str, CheckStatus] = {}
        self.windows: list[WindowResult] = []
        self.keep_windows = 0  # 0 = keep none (live); analyze-bag keeps all (-1)

    # ----------------------------------------------------------------- inputs
    def add_speed(
        self, stamp_s: float, speed_rad_s: float, *, received_s: float | None = None
    ) -> None:
        """An input-speed sample (rad/s) at ``stamp_s``; ``received_s`` is the receiver's
        clock at arrival (staleness is judged on it; default: the stamp)."""
        if not math.isfinite(speed_rad_s) or not math.isfinite(stamp_s):
            self.reject(stamp_s, f'non-finite input speed {speed_rad_s!r}')
            return
        self._speeds.append((float(stamp_s), float(speed_rad_s)))
        self._last_seen['speed'] = stamp_s if received_s is None else received_s

    def reject(self, stamp_s: float | None, reason: str) -> None:
        """A message that broke the wire format: counted under data quality."""
        self._rejected += 1
        self._last_rejected = reason

    def add_predicted(self, block: SampleBlock, *, received_s: float | None = None) -> None:
        """A predicted mesh-deflection block (m): its spectral lines become the family."""
        self._last_seen['prediction'] = block.end_stamp_s if received_s is None else received_s
        x = np.asarray(block.samples, dtype=float)
        x = x - np.mean(x, axis=1, keepdims=True)
        signal = np.sum(x, axis=0)
        speed_rpm = (
            rad_s_to_rpm(block.input_speed_rad_s)
            if math.isfinite(block.input_speed_rad_s)
            else math.nan
        )
        if (
            not math.isfinite(speed_rpm)
            or speed_rpm < self.config.min_speed_rpm
            or block.n_samples < 16
        ):
            return
        k = kinematics(self.gearset, speed_rpm)
        spec = amplitude_spectrum(
            signal, block.sample_rate_hz, window='hann', nperseg=block.n_samples
        )
        lines = {}
        for order in _fractional_orders(self.config.n_harmonics):
            f = order * k.mesh_hz
            if f >= block.sample_rate_hz / 2:
                continue
            p = indicators.peak_near(spec, f, tolerance=max(2 * spec.resolution_hz, 0.01 * f))
            if p.found and math.isfinite(p.amplitude):
                lines[order] = p.amplitude
        if lines:
            strongest = max(lines.values())
            lines = {
                o: a
                for o, a in lines.items()
                if a >= self.config.predicted_line_fraction * strongest
            }
        entry = {
            'speed_rpm': speed_rpm,
            'orders': tuple(sorted(lines)),
            'amplitude_m': lines,
            'stamp_s': block.stamp_s,
        }
        self._predictions.append(entry)
        if len(self._predictions) > 1 and self._predictions[-2]['stamp_s'] > block.stamp_s:
            self._predictions = deque(
                sorted(self._predictions, key=lambda e: e['stamp_s']),
                maxlen=self._predictions.maxlen,
            )

    def _prediction_for(self, end_s: float) -> dict | None:
        """The latest prediction stamped at or before ``end_s``: chosen by stamp, not by
        arrival, so the choice does not depend on how topics interleave."""
        chosen = None
        for entry in self._predictions:
            if entry['stamp_s'] <= end_s:
                chosen = entry
        return chosen

    def add_vibration(
        self, block: SampleBlock, *, received_s: float | None = None
    ) -> list[WindowResult]:
        """A measured vibration block; returns the windows it completed."""
        c = self.config
        self._last_seen['vibration'] = block.end_stamp_s if received_s is None else received_s
        status = self._tracker.update(
            block.sequence, block.stamp_s, block.sample_rate_hz, block.n_samples
        )
        if self._channels != block.channels:
            if self._channels is not None:
                self._quality_events.append('channel set changed')
            self._channels = block.channels
            if c.channel and c.channel not in block.channels:
                self._quality_events.append(
                    f'channel {c.channel!r} not in the block ({", ".join(block.channels)})'
                )
                self._channel_index = None
            else:
                self._channel_index = block.channels.index(c.channel) if c.channel else 0
            self._reset_buffer()
        if (
            status.sequence_status in ('duplicate', 'out_of_order')
            and self._last_end_s is not None
            and block.stamp_s >= self._last_end_s - 1e-3
        ):
            # Sequence went back while time went on: the publisher restarted.
            self._quality_events.append(f'sequence restarted at {block.sequence}')
            self._tracker.reset()
            status = self._tracker.update(
                block.sequence, block.stamp_s, block.sample_rate_hz, block.n_samples
            )
        if status.sequence_status in ('duplicate', 'out_of_order'):
            return []  # counted by the tracker, not analysed twice
        self._last_end_s = block.end_stamp_s
        if (
            status.sequence_status in ('gap', 'restart')
            or status.rate_changed
            or status.time_discontinuity
            or (self._fs is not None and block.sample_rate_hz != self._fs)
        ):
            self._reset_buffer()  # a window never spans a discontinuity
        self._fs = block.sample_rate_hz
        q = assess_samples(block.samples, full_scale=c.full_scale or None)
        nonfinite = int(np.sum(q.nan_counts) + np.sum(q.inf_counts))
        self._nonfinite += nonfinite
        self._clipped += int(sum(ch.n_clipped for ch in q.channels))
        self._samples_seen += block.samples.size
        for i in q.dead_channels:
            self._dead.add(block.channels[i])
        if self._channel_index is None:
            return []
        x = np.asarray(block.samples[self._channel_index], dtype=float)
        if self._buffer_start_s is None:
            self._buffer_start_s = block.stamp_s
        self._buffer.append(x)
        self._buffer_header_speed.append(
            (block.stamp_s + 0.5 * block.duration_s, block.input_speed_rad_s)
        )
        self._buffer_n += x.size
        out = []
        n_win = self._window_samples()
        hop = max(1, int(round(n_win * (1.0 - c.overlap))))
        lag = int(round(c.input_delay_s * self._fs))
        while self._buffer_n >= n_win + lag:
            data = np.concatenate(self._buffer)
            window = data[:n_win]
            start = self._buffer_start_s
            result = self._analyse(window, start, self._fs)
            out.append(result)
            rest = data[hop:]
            self._buffer = [rest]
            self._buffer_n = rest.size
            self._buffer_start_s = start + hop / self._fs
            self._buffer_header_speed = [
                (t, v) for t, v in self._buffer_header_speed if t >= self._buffer_start_s - 1.0
            ]
        return out

    def _window_samples(self) -> int:
        """Window length [samples]: window_revs at the latest known speed, else window_s."""
        c = self.config
        if c.window_revs > 0:
            speed = self._speeds[-1][1] if self._speeds else math.nan
            if not math.isfinite(speed) and self._buffer_header_speed:
                speed = self._buffer_header_speed[-1][1]
            if math.isfinite(speed) and speed > 0:
                return max(16, int(round(c.window_revs / rad_s_to_hz(speed) * self._fs)))
        return max(16, int(round(c.window_s * self._fs)))

    def _reset_buffer(self) -> None:
        self._buffer, self._buffer_n, self._buffer_start_s = [], 0, None
        self._buffer_header_speed = []

    # ----------------------------------------------------------------- analysis
    def _speed_profile(self, start_s: float, end_s: float) -> tuple[np.ndarray, np.ndarray] | None:
        """(times, rad/s) covering the window, from the speed topic or the block headers."""
        c = self.config
        pts = [(t, v) for t, v in self._speeds if start_s - c.stale_after_s <= t <= end_s + 0.5]
        if not pts:
            pts = [(t, v) for t, v in self._buffer_header_speed if math.isfinite(v)]
        if not pts:
            return None
        t, v = np.array(pts).T
        return t, v

    def _analyse(self, x: np.ndarray, start_s: float, fs: float) -> WindowResult:
        c = self.config
        end_s = start_s + x.size / fs
        profile = self._speed_profile(start_s, end_s)
        statuses: dict[str, CheckStatus] = {}
        quality = self._quality_status(start_s, end_s)
        statuses['data quality'] = quality
        finite = np.isfinite(x)
        speed_rpm = math.nan
        spec = None
        axis = 'hz'
        ind: dict[str, float] = {}
        if profile is not None:
            t, v = profile
            grid = start_s + np.arange(0, x.size, max(1, x.size // 64)) / fs
            v_grid = np.interp(grid, t, v)
            speed_rpm = float(rad_s_to_rpm(np.mean(v_grid)))
        ok_signal = finite.mean() > 0.5
        if ok_signal:
            xf = np.where(finite, x, 0.0) if not finite.all() else x
            xf = xf - np.mean(xf[finite])
            ind['rms'] = float(np.sqrt(np.mean(xf[finite] ** 2)))
        if not math.isfinite(speed_rpm) or speed_rpm < c.min_speed_rpm or not ok_signal:
            why = (
                'no input speed'
                if not math.isfinite(speed_rpm)
                else f'speed {speed_rpm:.0f} rpm below min_speed_rpm'
                if ok_signal
                else 'too few finite samples'
            )
            for name in ('speed consistency', 'mesh family', 'sideband fault', 'vibration level'):
                statuses[name] = self._status(
                    name,
                    Level.STALE if 'speed' in why else Level.ERROR,
                    f'not evaluated: {why}',
                    {},
                )
            return self._finish(start_s, end_s, speed_rpm, axis, None, statuses, ind, learn=False)
        t, v = profile
        v_grid = np.interp(start_s + np.arange(x.size) / fs, t, v)
        variation = (v_grid.max() - v_grid.min()) / max(np.mean(v_grid), 1e-9)
        # Baseline comparisons (and learning) only for a quasi-steady window: its speed spread
        # within half a baseline speed bin. A window across a speed step or on a ramp mixes
        # operating points that no single-speed baseline describes.
        self._spread_rpm = float(rad_s_to_rpm(v_grid.max() - v_grid.min()))
        self._steady = self._spread_rpm <= 0.5 * c.baseline_speed_bin_rpm
        k = kinematics(self.gearset, speed_rpm)
        nperseg = max(16, int(2 * x.size / (c.averages + 1)))
        if variation > c.order_tracking_threshold:
            axis = 'order'
            revolutions = (
                float(rad_s_to_hz(np.sum(v_grid))) / fs
            )  # input-shaft turns in the window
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
            spec = amplitude_spectrum(
                xf, fs, window=c.window_function, nperseg=nperseg, overlap=0.5
            )
            scale = 1.0
        f_m = k.mesh_hz * scale
        nyquist = spec.frequency_hz[-1]
        statuses['speed consistency'] = self._speed_check(spec, f_m, k.mesh_hz, axis)
        ind.update(self._spectral_indicators(spec, k, scale, nyquist, ind['rms'] ** 2))
        statuses['mesh family'] = self._family_check(
            spec, f_m, speed_rpm, axis, nyquist, ind, end_s
        )
        statuses['sideband fault'] = self._sideband_check(
            k, ind, speed_rpm, scale, spec.resolution_hz
        )
        statuses['vibration level'] = self._level_check(ind['rms'], speed_rpm)
        learn = (
            quality.level < Level.ERROR
            and statuses['speed consistency'].level == Level.OK
            and self._steady
        )
        return self._finish(start_s, end_s, speed_rpm, axis, spec, statuses, ind, learn)

    def _baseline_for(self, speed_rpm: float) -> tuple[dict | None, str]:
        """The baseline medians for this window, or None and why not."""
        if not self._steady:
            return None, (
                f'speed changing ({self._spread_rpm:.0f} rpm spread in the window): '
                f'baseline comparison paused'
            )
        base = self.baseline.lookup(speed_rpm)
        if base is not None:
            return base, ''
        if self.baseline.frozen:
            return None, f'no baseline for {speed_rpm:.0f} rpm in the baseline file'
        return None, (
            f'learning baseline at {speed_rpm:.0f} rpm '
            f'({self.baseline.progress(speed_rpm)}/{self.config.baseline_windows} windows)'
        )

    def _finish(self, start_s, end_s, speed_rpm, axis, spec, statuses, ind, learn) -> WindowResult:
        if learn and 'rms' in ind and any(key.startswith('sideband_') for key in ind):
            self.baseline.learn(speed_rpm, ind)
        ordered = tuple(statuses[n] for n in WINDOW_CHECKS)
        for s in ordered:
            self._latest[s.name] = s
        result = WindowResult(start_s, end_s, speed_rpm, axis, spec, ordered, ind)
        if self.keep_windows:
            self.windows.append(result)
        return result

    def _status(self, short: str, level: Level, message: str, values: dict) -> CheckStatus:
        return CheckStatus.make(check_name(short), level, message, self.config.hardware_id, values)

    def _speed_check(self, spec: Spectrum, f_m: float, mesh_hz: float, axis: str) -> CheckStatus:
        """Measured mesh frequency against f_m from the speed input. The measured f_m is
        the scale (1 + e) of the whole harmonic family k f_m (k = 1..n_harmonics) that best
        fits the spectrum (largest sum of log amplitudes over |e| <= speed_search_fraction),
        refined on the strongest harmonic; a fixed-offset sideband cannot win this fit the
        way it can win a plain search for the largest peak near f_m."""
        c = self.config
        unit = 'order' if axis == 'order' else 'Hz'
        values = {
            'expected_mesh': f_m,
            'unit': unit,
            'expected_mesh_hz': mesh_hz,
            'threshold_relative': c.speed_tolerance,
        }
        x = spec.frequency_hz
        amp = np.asarray(spec.amplitude)
        top = x[-1] * 0.98
        harmonics = [
            h for h in range(1, c.n_harmonics + 1) if h * f_m * (1 + c.speed_search_fraction) < top
        ] or [1]
        step = spec.resolution_hz / (4 * max(harmonics) * f_m)
        eps = np.arange(-c.speed_search_fraction, c.speed_search_fraction + step / 2, step)
        floor = max(float(np.median(amp)), 1e-300)
        score = sum(np.log(np.interp(h * f_m * (1 + eps), x, amp) + floor) for h in harmonics)
        best = float(eps[int(np.argmax(score))])
        p = indicators.peak_near(
            spec, f_m * (1 + best), tolerance=2 * spec.resolution_hz, min_snr_db=c.min_snr_db
        )
        if not p.found:
            return self._status(
                'speed consistency',
                Level.WARN,
                f'no mesh peak within ±{100 * c.speed_search_fraction:.0f} % of f_m = {f_m:.4g} {unit}',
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
        return self._status('speed consistency', level, msg, values)

    def _family_check(
        self,
        spec: Spectrum,
        f_m: float,
        speed_rpm: float,
        axis: str,
        nyquist: float,
        ind: dict,
        end_s: float,
    ) -> CheckStatus:
        """Presence of the mesh line family, and the change of each mesh harmonic's share of
        the window energy against the baseline.

        The family is the predicted one when a prediction for this speed is fresh: every line
        the model predicts (k f_m and the fractional 0.25/0.5/0.75 f_m lines above
        ``predicted_line_fraction`` of its strongest line) that should stand out of the
        measured noise floor: its expected level, the measured fundamental times the
        predicted amplitude ratio times k^2 (deflection to acceleration), at least
        ``min_snr_db`` + 6 dB above the floor. A line that should be there and is not is a
        WARN; a missing f_m is an ERROR. Without a fresh prediction only f_m is required
        (which harmonics a transfer path lets through is not known without one; the
        baseline comparison below still watches every harmonic).
        """
        c = self.config
        pred = self._prediction_for(end_s)
        fresh = pred is not None and abs(pred['speed_rpm'] - speed_rpm) <= max(
            0.02 * speed_rpm, 10.0
        )
        orders = pred['orders'] if fresh else (1.0,)
        orders = tuple(o for o in orders if o * f_m < nyquist * 0.98) or (1.0,)
        tol = max(3 * spec.resolution_hz, 0.5 * c.speed_tolerance * f_m)
        fundamental = indicators.peak_near(spec, f_m, tolerance=tol, min_snr_db=c.min_snr_db)
        required = []
        for o in orders:
            if o == 1.0 or not fresh:
                required.append(o)
                continue
            ratio = pred['amplitude_m'].get(o, 0.0) / max(
                pred['amplitude_m'].get(1.0, math.inf), 1e-300
            )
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
            values['predicted_amplitude_f_m_m'] = pred['amplitude_m'].get(1.0, math.nan)
        src = 'predicted' if fresh else 'kinematic (no fresh prediction)'
        # harmonic shares against the baseline (a harmonic may grow or collapse)
        base, _ = self._baseline_for(speed_rpm)
        changes = {}
        if base is not None:
            for key, value in ind.items():
                if key.startswith('mesh_h') and key in base and base[key] > 0 and value > 0:
                    changes[key] = _db(value / base[key])
                    values[f'{key[5:]} change_db'] = changes[key]
        if missing:
            level = Level.ERROR if '1 f_m' in missing else Level.WARN
            return self._status(
                'mesh family', level, f'{src} lines missing: {", ".join(missing)}', values
            )
        if changes:
            key = max(changes, key=lambda k: abs(changes[k]))
            top = abs(changes[key])
            if top >= c.sideband_warn_db:
                level = Level.WARN if top < c.sideband_error_db else Level.ERROR
                return self._status(
                    'mesh family',
                    level,
                    f'mesh harmonic {key[6:]} f_m {changes[key]:+.1f} dB against baseline '
                    f'(share of the window energy)',
                    values,
                )
        present = ', '.join(label for label, _ in lines)
        return self._status(
            'mesh family', Level.OK, f'{src} mesh lines present: {present}', values
        )

    def _sideband_lines(
        self, k, scale: float, resolution: float
    ) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        """The union of every member's sideband offsets j f_fault,m (j >= 1, up to a span
        common to all members: ``n_sidebands`` x the largest fault frequency, at most f_m / 2),
        offsets closer than 3 bins merged; and, per member, the boolean membership of each
        line. The line structure depends only on the tooth numbers, so line i means the same
        line at every speed."""
        c = self.config
        fault = {m: f * scale for m, f in k.fault_hz.items()}
        span = min(c.n_sidebands * max(fault.values()), 0.5 * k.mesh_hz * scale)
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
        return lines, member

    def _spectral_indicators(
        self, spec: Spectrum, k, scale: float, nyquist: float, mean_square: float
    ) -> dict:
        """Line energies as shares of the window's mean square (a pure gain change cancels):
        ``mesh_h{h}`` for the mesh harmonic h f_m, ``sideband_line{i}`` for sideband line i
        (:meth:`_sideband_lines`) summed over both sides of every mesh harmonic, and
        ``sideband_{m}`` the total over member m's lines."""
        c = self.config
        f_m = k.mesh_hz * scale
        carriers = np.array(
            [h * f_m for h in range(1, c.n_harmonics + 1) if h * f_m < nyquist * 0.95] or [f_m]
        )
        halfwidth = max(1.5 * spec.resolution_hz, 1e-12)
        norm = mean_square if mean_square > 0 else math.nan
        cum = np.concatenate([[0.0], np.cumsum(spec.bin_mean_square())])
        x = spec.frequency_hz

        def energy(freqs: np.ndarray, hw: float) -> np.ndarray:
            lo = np.searchsorted(x, freqs - hw, side='left')
            hi = np.searchsorted(x, freqs + hw, side='right')
            return (cum[hi] - cum[lo]) / norm

        ind = {f'mesh_h{h}': float(e) for h, e in enumerate(energy(carriers, halfwidth), start=1)}
        lines, member = self._sideband_lines(k, scale, spec.resolution_hz)
        gaps = np.diff(np.concatenate([[0.0], lines]))
        hw = float(min(halfwidth, 0.45 * gaps.min()))
        both = np.concatenate(
            [carriers[:, None] + lines[None, :], carriers[:, None] - lines[None, :]]
        )
        e = energy(both.ravel(), hw).reshape(both.shape).sum(axis=0)
        for i, value in enumerate(e):
            ind[f'sideband_line{i}'] = float(value)
        for m, mask in member.items():
            ind[f'sideband_{m}'] = float(e[mask].sum())
        return ind

    def _sideband_check(
        self, k, ind: dict, speed_rpm: float, scale: float = 1.0, resolution: float = 1.0
    ) -> CheckStatus:
        """Sideband energy against the baseline, line by line (r_i = 10 log10(E_i / B_i)).

        - Level: the largest, over the members, of 10 log10(mean of E_i / B_i) over the
          member's lines (sensitive to a single risen line, averaged against noise).
        - Member: a local tooth fault feeds a comb on all its member's lines, so each member
          is scored by the median r_i over its *exclusive* lines (lines no other member has;
          all its lines if it has none). The member named is the best-scored one with
          exclusive lines, unless a member without exclusive lines (a fault frequency that is
          a multiple of another's, like the sun's 60 Hz against the ring's 15 Hz for Z_s = 18,
          Z_r = 72, N = 3) scores ``sideband_warn_db`` more: its lines then stand out of the
          finer comb. If no median passes the WARN threshold, the member with the largest
          level term is named.
        """
        c = self.config
        members = tuple(k.fault_hz)
        values = {f'{m}_share': ind[f'sideband_{m}'] for m in members}
        values.update(warn_db=c.sideband_warn_db, error_db=c.sideband_error_db)
        base, why = self._baseline_for(speed_rpm)
        if base is None:
            return self._status('sideband fault', Level.OK, why, values)
        lines, member = self._sideband_lines(k, scale, resolution)
        now = np.array([ind[f'sideband_line{i}'] for i in range(lines.size)])
        ref = np.array([base.get(f'sideband_line{i}', math.nan) for i in range(lines.size)])
        if not np.all(np.isfinite(ref)):
            raise BaselineError("the baseline does not hold this gear set's sideband lines")
        tiny = 1e-30
        ratio = (now + tiny) / (ref + tiny)
        r_db = 10.0 * np.log10(ratio)
        count = np.sum([member[m] for m in members], axis=0)
        rise, score, has_exclusive = {}, {}, {}
        for m in members:
            mask = member[m]
            rise[m] = _db(float(np.mean(ratio[mask])))
            exclusive = mask & (count == 1)
            has_exclusive[m] = bool(exclusive.any())
            score[m] = float(np.median(r_db[exclusive if has_exclusive[m] else mask]))
            values[f'{m}_rise_db'] = rise[m]
            values[f'{m}_median_rise_db'] = score[m]
            values[f'{m}_fault_hz'] = k.fault_hz[m]
        top_member = max(members, key=lambda m: rise[m])
        top = rise[top_member]
        level = (
            Level.OK
            if top < c.sideband_warn_db
            else (Level.WARN if top < c.sideband_error_db else Level.ERROR)
        )
        if level == Level.OK:
            values['likely_member'] = 'none'
            return self._status(
                'sideband fault',
                Level.OK,
                f'sidebands within {c.sideband_warn_db:g} dB of baseline '
                f'(largest: {top_member} {top:+.1f} dB)',
                values,
            )
        owners = [m for m in members if has_exclusive[m]] or list(members)
        worst = max(owners, key=lambda m: score[m])
        for m in members:
            if not has_exclusive[m] and score[m] >= score[worst] + c.sideband_warn_db:
                worst = m
        if score[worst] < c.sideband_warn_db:
            worst = top_member
        values['likely_member'] = worst
        return self._status(
            'sideband fault',
            level,
            f'{worst} fault suspected: sidebands at ±j·{k.fault_hz[worst]:.4g} Hz around the mesh '
            f'harmonics {score[worst]:+.1f} dB (median), up to {top:+.1f} dB over baseline',
            values,
        )

    def _level_check(self, rms_value: float, speed_rpm: float) -> CheckStatus:
        c = self.config
        base, why = self._baseline_for(speed_rpm)
        values = {'rms': rms_value, 'warn_db': c.level_warn_db, 'error_db': c.level_error_db}
        if base is None:
            return self._status('vibration level', Level.OK, f'RMS {rms_value:.4g}; {why}', values)
        rise = _db((rms_value / base['rms']) ** 2) if base['rms'] > 0 else math.inf
        values.update(baseline_rms=base['rms'], rise_db=rise)
        level = (
            Level.OK
            if rise < c.level_warn_db
            else (Level.WARN if rise < c.level_error_db else Level.ERROR)
        )
        return self._status(
            'vibration level',
            level,
            f'RMS {rms_value:.4g}, {rise:+.1f} dB against baseline {base["rms"]:.4g}',
            values,
        )

    def _quality_status(self, start_s: float, end_s: float) -> CheckStatus:
        """Data quality since the previous window; its values also carry the analysed
        window's span (``window_start_s``, ``window_end_s``: sample stamps), which tells an
        integrator what data the window statuses describe."""
        c = self.config
        counts = self._tracker.reset_window()
        problems, warnings = [], []
        n = max(self._samples_seen, 1)
        frac_nonfinite = self._nonfinite / n
        if self._nonfinite and frac_nonfinite > c.nonfinite_error_fraction:
            problems.append(f'{self._nonfinite} non-finite samples')
        if counts.missing_blocks:
            problems.append(f'{counts.missing_blocks} blocks lost')
        if counts.rate_changes:
            problems.append(f'{counts.rate_changes} sample-rate changes')
        if counts.duplicates or counts.out_of_order:
            problems.append(
                f'{counts.duplicates + counts.out_of_order} duplicate/out-of-order blocks'
            )
        if counts.time_discontinuities:
            problems.append(f'{counts.time_discontinuities} timestamp jumps')
        if counts.restarts:
            problems.append(f'{counts.restarts} sequence restarts')
        if self._rejected:
            problems.append(
                f'{self._rejected} malformed messages rejected (last: {self._last_rejected})'
            )
        if self._dead:
            problems.append(f'dead channels: {", ".join(sorted(self._dead))}')
        clip_fraction = self._clipped / n
        if clip_fraction > c.clip_warn_fraction:
            warnings.append(f'{100 * clip_fraction:.3g} % samples clipped')
        problems += self._quality_events
        values = {
            'nonfinite_samples': self._nonfinite,
            'clip_fraction': clip_fraction,
            'missing_blocks': counts.missing_blocks,
            'rate_changes': counts.rate_changes,
            'duplicates': counts.duplicates + counts.out_of_order,
            'time_jumps': counts.time_discontinuities,
            'rejected_messages': self._rejected,
            'samples': self._samples_seen,
            'last_rejected': self._last_rejected,
            'window_start_s': f'{start_s:.6f}',
            'window_end_s': f'{end_s:.6f}',
        }  # stamps: full precision
        self._nonfinite = self._clipped = self._samples_seen = self._rejected = 0
        self._dead = set()
        self._quality_events = []
        if problems:
            return self._status(
                'data quality', Level.ERROR, '; '.join(problems + warnings), values
            )
        if warnings:
            return self._status('data quality', Level.WARN, '; '.join(warnings), values)
        return self._status('data quality', Level.OK, 'no data-quality problems', values)

    # ----------------------------------------------------------------- outputs
    def statuses(self, now_s: float) -> list[CheckStatus]:
        """The latest status of every check, with input staleness judged at ``now_s``."""
        c = self.config
        out = []
        for short in WINDOW_CHECKS:
            s = self._latest.get(check_name(short))
            if short == 'data quality' and self._rejected:
                # Rejections are reported at once, not only when the next window completes
                # (a stream of nothing but malformed blocks never completes one).
                s = self._status(
                    short,
                    Level.ERROR,
                    f'{self._rejected} malformed messages rejected since the last window '
                    f'(last: {self._last_rejected})',
                    {'rejected_messages': self._rejected, 'last_rejected': self._last_rejected},
                )
            elif s is None:
                s = self._status(short, Level.STALE, 'no analysis window yet', {})
            out.append(s)
        for short, key in (
            ('input vibration', 'vibration'),
            ('input speed', 'speed'),
            ('input prediction', 'prediction'),
        ):
            seen = self._last_seen[key]
            if seen is None:
                out.append(
                    self._status(
                        short,
                        Level.STALE,
                        f'no {key} message received',
                        {'stale_after_s': c.stale_after_s},
                    )
                )
                continue
            age = max(0.0, now_s - seen)  # a stamp ahead of the clock counts as fresh
            values = {'age_s': age, 'stale_after_s': c.stale_after_s}
            if age > c.stale_after_s:
                out.append(
                    self._status(short, Level.STALE, f'last {key} message {age:.1f} s ago', values)
                )
            else:
                out.append(self._status(short, Level.OK, f'{key} fresh ({age:.2f} s)', values))
        return out

    def last_input_s(self) -> float | None:
        seen = [v for v in self._last_seen.values() if v is not None]
        return max(seen) if seen else None


def _fractional_orders(n_harmonics: int) -> tuple[float, ...]:
    """Orders of f_m examined in the prediction: 0.25, 0.5, 0.75, 1, then 2..n."""
    return tuple(FRACTIONAL_MESH_ORDERS) + tuple(float(h) for h in range(2, n_harmonics + 1))
