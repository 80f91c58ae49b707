"""Data-quality checks for blocks of vibration samples (ROS-free).

Independent of the message codec: inputs are plain numbers and numpy arrays.

* :func:`assess_samples` -- per-channel non-finite and out-of-range counts,
  clipping and dead (flat-line) channels for one ``(channels, n)`` block.
* :data:`MAX_SAMPLE_MAGNITUDE` and :func:`usable_mask` -- the largest magnitude of a
  usable sample; beyond it a finite sample is out of range, treated as a non-finite one.
* :class:`BlockContinuityTracker` -- sequence gaps, duplicates, reordering,
  sample-rate changes and timestamp discontinuities across a stream of
  blocks. Deterministic: uses only the values it is fed, never a clock.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

__all__ = [
    'MAX_SAMPLE_MAGNITUDE',
    'out_of_range_text',
    'usable_mask',
    'ChannelQuality',
    'SampleQuality',
    'assess_samples',
    'BlockStatus',
    'ContinuityCounts',
    'BlockContinuityTracker',
]


# ---------------------------------------------------------------------------
# per-block sample checks
# ---------------------------------------------------------------------------
#: The largest magnitude of a usable sample, in the samples' unit (whatever it is: the
#: pipeline does not know the channel's unit). A finite sample beyond it is *out of range*
#: (a DAQ driver with a wrong scale, a corrupt file) and is treated as a non-finite one:
#: counted, left out of every statistic, and a window of mostly such samples is not
#: analysed. 1e30 is fixed, not derived from the window, for two reasons. It is far above
#: any real sensor in any unit: a 1e5 g shock in nm/s^2 is 1e15, the largest 64-bit ADC
#: count 9.2e18; and it is below the largest finite float32 (3.4e38), so a float32 DAQ's
#: garbage extremes are caught too. And it is far below where the analysis' float64
#: arithmetic fails: the highest power the indicators take is the fourth (kurtosis, FM4:
#: ``N sum x^4 / (sum x^2)^2``), which at 1e30 over the largest window
#: (``max_spectrum_points``, 2^22 samples) is at most ``1e120 N^2`` ~ 2e133, far from the
#: float64 limit 1.8e308 (measured before this limit existed: a healthy signal times 1e70
#: ran through the pipeline without a numpy warning, times 1e80 with overflows).
MAX_SAMPLE_MAGNITUDE = 1e30


def out_of_range_text(count: int) -> str:
    """The data-quality text of ``count`` samples beyond :data:`MAX_SAMPLE_MAGNITUDE`, e.g.
    ``'12 samples beyond 1e+30 in magnitude'``.

    Parameters
    ----------
    count : int
        The samples out of range.

    Returns
    -------
    str
        The text.
    """
    return f'{count} samples beyond {MAX_SAMPLE_MAGNITUDE:g} in magnitude'


def usable_mask(x: np.ndarray) -> np.ndarray:
    """Which samples are usable: finite and at most :data:`MAX_SAMPLE_MAGNITUDE` in
    magnitude.

    Parameters
    ----------
    x : ndarray
        Samples, any shape.

    Returns
    -------
    ndarray of bool
        True where the sample is usable, same shape as ``x``.
    """
    return np.abs(np.asarray(x, dtype=float)) <= MAX_SAMPLE_MAGNITUDE


@dataclass(frozen=True)
class ChannelQuality:
    """Quality of one channel of a block.

    ``n_out_of_range`` counts finite samples beyond :data:`MAX_SAMPLE_MAGNITUDE` in
    magnitude; like NaN and inf they are left out of everything below, and ``n_finite``
    counts the usable samples (finite and in range): ``n_samples = n_nan + n_inf +
    n_out_of_range + n_finite``. ``n_clipped`` counts samples judged clipped (see
    :func:`assess_samples` for the method); ``clip_fraction = n_clipped / n_finite``.
    ``flat_line`` is True for a dead channel: standard deviation of the finite samples
    ``<= flat_std_threshold`` (0 by default), or no finite samples at all.
    ``std`` is over finite samples (NaN if none); ``minimum``/``maximum``
    likewise.

    Attributes
    ----------
    index : int
        The channel's index in the block.
    n_samples, n_nan, n_inf, n_finite, n_clipped : int
        Counts of samples: all, NaN, +-inf, usable (finite and in range), judged clipped.
    clip_fraction : float
        ``n_clipped / n_finite``.
    clipped : bool
        ``clip_fraction`` at or above the threshold.
    flat_line : bool
        A dead channel.
    std, minimum, maximum : float
        Over the finite samples, in the samples' unit (NaN if none).
    n_out_of_range : int
        Finite samples beyond :data:`MAX_SAMPLE_MAGNITUDE` in magnitude.
    """

    index: int
    n_samples: int
    n_nan: int
    n_inf: int
    n_finite: int
    n_clipped: int
    clip_fraction: float
    clipped: bool
    flat_line: bool
    std: float
    minimum: float
    maximum: float
    n_out_of_range: int = 0

    @property
    def n_nonfinite(self) -> int:
        return self.n_nan + self.n_inf

    @property
    def ok(self) -> bool:
        return (
            self.n_nonfinite == 0
            and self.n_out_of_range == 0
            and not self.clipped
            and not self.flat_line
        )


@dataclass(frozen=True)
class SampleQuality:
    """Result of :func:`assess_samples` for one block.

    Attributes
    ----------
    channels : tuple of ChannelQuality
        One per channel.
    clip_method : str
        ``'full_scale'`` when a full scale was given, else ``'flat_top'``.
    full_scale : float or None
        The full scale used [sample units].
    """

    channels: tuple[ChannelQuality, ...]
    clip_method: str
    full_scale: float | None

    @property
    def n_channels(self) -> int:
        return len(self.channels)

    @property
    def nan_counts(self) -> np.ndarray:
        return np.array([c.n_nan for c in self.channels], dtype=int)

    @property
    def inf_counts(self) -> np.ndarray:
        return np.array([c.n_inf for c in self.channels], dtype=int)

    @property
    def out_of_range_counts(self) -> np.ndarray:
        return np.array([c.n_out_of_range for c in self.channels], dtype=int)

    @property
    def clip_fractions(self) -> np.ndarray:
        return np.array([c.clip_fraction for c in self.channels], dtype=float)

    @property
    def nonfinite_channels(self) -> tuple[int, ...]:
        return tuple(c.index for c in self.channels if c.n_nonfinite > 0)

    @property
    def out_of_range_channels(self) -> tuple[int, ...]:
        return tuple(c.index for c in self.channels if c.n_out_of_range > 0)

    @property
    def clipped_channels(self) -> tuple[int, ...]:
        return tuple(c.index for c in self.channels if c.clipped)

    @property
    def dead_channels(self) -> tuple[int, ...]:
        return tuple(c.index for c in self.channels if c.flat_line)

    @property
    def ok(self) -> bool:
        """True when no channel has non-finite or out-of-range samples, clipping or a flat
        line."""
        return all(c.ok for c in self.channels)

    def summary(self) -> str:
        """One-line human-readable summary."""
        if self.ok:
            return f'ok ({self.n_channels} channels)'
        parts = []
        if self.nonfinite_channels:
            parts.append(
                'non-finite in ch '
                + ','.join(f'{c.index}({c.n_nonfinite})' for c in self.channels if c.n_nonfinite)
            )
        if self.out_of_range_channels:
            parts.append(
                f'beyond {MAX_SAMPLE_MAGNITUDE:g} in magnitude in ch '
                + ','.join(
                    f'{c.index}({c.n_out_of_range})' for c in self.channels if c.n_out_of_range
                )
            )
        if self.clipped_channels:
            parts.append(
                f'clipping ({self.clip_method}) in ch '
                + ','.join(
                    f'{c.index}({100 * c.clip_fraction:.2g}%)' for c in self.channels if c.clipped
                )
            )
        if self.dead_channels:
            parts.append('flat-line ch ' + ','.join(str(i) for i in self.dead_channels))
        return '; '.join(parts)


def _flat_top_counts(x: np.ndarray, finite: np.ndarray, min_run: int) -> np.ndarray:
    """Per channel, number of samples in runs of >= ``min_run`` consecutive
    samples equal to the channel's finite maximum or minimum."""
    hi = np.max(np.where(finite, x, -np.inf), axis=1, keepdims=True)
    lo = np.min(np.where(finite, x, np.inf), axis=1, keepdims=True)
    counts = np.zeros(x.shape[0], dtype=int)
    for at_extreme in ((x == hi) & finite, (x == lo) & finite):
        padded = np.pad(at_extreme.astype(np.int8), ((0, 0), (1, 1)))
        edges = np.diff(padded, axis=1)
        rows_s, starts = np.nonzero(edges == 1)
        rows_e, ends = np.nonzero(edges == -1)
        # starts/ends come out row-major, so they pair up one-to-one
        lengths = ends - starts
        long_runs = lengths >= min_run
        counts += np.bincount(
            rows_s[long_runs], weights=lengths[long_runs], minlength=x.shape[0]
        ).astype(int)
    return counts


def assess_samples(
    samples: np.ndarray,
    full_scale: float | None = None,
    clip_fraction_threshold: float = 1e-3,
    *,
    clip_margin: float = 1e-3,
    flat_top_min_run: int = 5,
    flat_std_threshold: float = 0.0,
) -> SampleQuality:
    """Check one block of samples, shape ``(channels, n)`` (1-D = 1 channel).

    Per channel:

    * ``n_nan``, ``n_inf``: counts of NaN and +-inf samples; ``n_out_of_range``: finite
      samples beyond :data:`MAX_SAMPLE_MAGNITUDE` in magnitude. Everything below is over
      the other, usable samples (called finite), so that no arithmetic overflows.
    * Clipping, ``clip_fraction = n_clipped / n_finite``; ``clipped`` when
      ``clip_fraction >= clip_fraction_threshold`` (and ``n_clipped > 0``).

      - ``full_scale`` known (``'full_scale'``): ``n_clipped`` = finite
        samples with ``|x| >= (1 - clip_margin) * full_scale``.
      - otherwise (``'flat_top'`` heuristic): samples in runs of
        ``>= flat_top_min_run`` consecutive identical values equal to the
        channel's maximum or minimum. Not applied to flat-line channels.
        Coarsely quantised slow signals can trigger it; raise
        ``flat_top_min_run`` for those.
    * ``flat_line`` (dead channel): ``std <= flat_std_threshold`` over the
      finite samples, or no finite samples.

    Parameters
    ----------
    samples : ndarray
        ``(channels, n)`` (1-D: one channel).
    full_scale : float, optional
        The sensor's full scale [sample units]; None: the flat-top heuristic.
    clip_fraction_threshold : float, optional
        Fraction of clipped samples at which a channel is ``clipped``.
    clip_margin : float, optional
        Relative margin below full scale counted as clipped.
    flat_top_min_run : int, optional
        Shortest run of identical extreme values counted as clipped (heuristic).
    flat_std_threshold : float, optional
        Standard deviation at or below which a channel is a flat line [sample units].

    Returns
    -------
    SampleQuality
        Per-channel counts and flags.
    """
    x = np.asarray(samples, dtype=float)
    if x.ndim == 1:
        x = x[None, :]
    if x.ndim != 2:
        raise ValueError('samples must be 1-D or 2-D (channels x n)')
    n_ch, n = x.shape
    nan_mask = np.isnan(x)
    inf_mask = np.isinf(x)
    finite = usable_mask(x)  # finite and in range: the samples the statistics are over
    n_nan = nan_mask.sum(axis=1)
    n_inf = inf_mask.sum(axis=1)
    n_fin = finite.sum(axis=1)
    n_out = n - n_fin - n_nan - n_inf  # finite but beyond MAX_SAMPLE_MAGNITUDE

    xz = np.where(finite, x, 0.0)
    with np.errstate(divide='ignore', invalid='ignore'):
        mean = xz.sum(axis=1) / n_fin
        var = np.where(finite, (xz - mean[:, None]) ** 2, 0.0).sum(axis=1) / n_fin
    std = np.sqrt(var)
    mins = np.where(n_fin > 0, np.min(np.where(finite, x, np.inf), axis=1), np.nan)
    maxs = np.where(n_fin > 0, np.max(np.where(finite, x, -np.inf), axis=1), np.nan)
    flat = (n_fin == 0) | ~(std > flat_std_threshold)

    if full_scale is not None:
        fs_val = float(full_scale)
        if not (fs_val > 0):
            raise ValueError('full_scale must be > 0')
        level = (1.0 - float(clip_margin)) * fs_val
        n_clip = (finite & (np.abs(xz) >= level)).sum(axis=1)
        method = 'full_scale'
    else:
        n_clip = np.where(flat, 0, _flat_top_counts(x, finite, int(flat_top_min_run)))
        method = 'flat_top'
    with np.errstate(divide='ignore', invalid='ignore'):
        frac = np.where(n_fin > 0, n_clip / np.maximum(n_fin, 1), 0.0)
    clipped = (n_clip > 0) & (frac >= clip_fraction_threshold)

    channels = tuple(
        ChannelQuality(
            index=i,
            n_samples=int(n),
            n_nan=int(n_nan[i]),
            n_inf=int(n_inf[i]),
            n_finite=int(n_fin[i]),
            n_clipped=int(n_clip[i]),
            clip_fraction=float(frac[i]),
            clipped=bool(clipped[i]),
            flat_line=bool(flat[i]),
            std=float(std[i]),
            minimum=float(mins[i]),
            maximum=float(maxs[i]),
            n_out_of_range=int(n_out[i]),
        )
        for i in range(n_ch)
    )
    return SampleQuality(
        channels=channels,
        clip_method=method,
        full_scale=None if full_scale is None else float(full_scale),
    )


# ---------------------------------------------------------------------------
# stream continuity
# ---------------------------------------------------------------------------
@dataclass(frozen=True)
class BlockStatus:
    """Classification of one block passed to :meth:`BlockContinuityTracker.update`.

    ``sequence_status``: ``'first'`` | ``'ok'`` | ``'gap'`` | ``'duplicate'``
    | ``'out_of_order'`` | ``'restart'`` | ``'retransmission'``. ``missing_blocks`` > 0
    only for ``'gap'``; ``duplicate_samples`` > 0 only for ``'retransmission'``: the
    block's leading samples already received, to drop (its stamp then is ``stamp_s +
    duplicate_samples / sample_rate_hz``, the tail's). ``stamp_error_s = stamp_s -
    expected_stamp_s`` (of the tail for a retransmission; NaN when not checked: first
    block, duplicates, out-of-order).

    Attributes
    ----------
    sequence : int
        The block's sequence number (reduced modulo ``sequence_modulus``).
    sequence_status : str
        As above.
    missing_blocks : int
        Blocks missing before this one.
    rate_changed : bool
        The sample rate changed.
    time_discontinuity : bool
        The stamp is off the expected one by more than the tolerance.
    expected_stamp_s, stamp_error_s : float
        The expected stamp and the error [s] (NaN when not checked).
    duplicate_samples : int
        Leading samples of a retransmission already received (0 otherwise).
    """

    sequence: int
    sequence_status: str
    missing_blocks: int
    rate_changed: bool
    time_discontinuity: bool
    expected_stamp_s: float
    stamp_error_s: float
    duplicate_samples: int = 0

    @property
    def ok(self) -> bool:
        return (
            self.sequence_status in ('first', 'ok')
            and not self.rate_changed
            and not self.time_discontinuity
        )


@dataclass
class ContinuityCounts:
    """Event counters (see :class:`BlockContinuityTracker`).

    Attributes
    ----------
    blocks, samples : int
        Blocks and samples seen.
    gaps, missing_blocks : int
        Gaps in the sequence, and the blocks they miss.
    duplicates, out_of_order, restarts : int
        Duplicate, late and restarting blocks.
    retransmissions, duplicate_samples : int
        Blocks with a number already received whose samples extend past the end of the
        stream (their new samples kept), and their leading samples already received (dropped).
    rate_changes, time_discontinuities : int
        Sample-rate changes and timestamp jumps.
    """

    blocks: int = 0
    samples: int = 0
    gaps: int = 0
    missing_blocks: int = 0
    duplicates: int = 0
    retransmissions: int = 0
    duplicate_samples: int = 0
    out_of_order: int = 0
    restarts: int = 0
    rate_changes: int = 0
    time_discontinuities: int = 0

    @property
    def ok(self) -> bool:
        return (
            self.gaps == 0
            and self.duplicates == 0
            and self.retransmissions == 0
            and self.out_of_order == 0
            and self.restarts == 0
            and self.rate_changes == 0
            and self.time_discontinuities == 0
        )

    def copy(self) -> ContinuityCounts:
        """An independent copy of the counters."""
        return ContinuityCounts(**{f.name: getattr(self, f.name) for f in fields(self)})


class BlockContinuityTracker:
    """Track continuity of a stream of sample blocks, fed in arrival order.

    For each block call :meth:`update` with ``(sequence, stamp_s,
    sample_rate_hz, n_samples)``; ``stamp_s`` is the time of the block's
    first sample. Let ``last`` be the highest sequence accepted so far:

    * ``sequence == last + 1``: ok.
    * ``sequence > last + 1``: gap; ``missing_blocks += sequence - last - 1``.
    * ``last - max_reorder <= sequence <= last`` and already received:
      duplicate; but a retransmission when it starts at the stamp that number came with
      (within ``stamp_tolerance_s``: the same block sent again) and its samples extend more
      than ``stamp_tolerance_s`` past the end of the last in-sequence block (``stamp_s +
      n_samples / sample_rate_hz > end_prev + stamp_tolerance_s``, ``end_prev`` below):
      its leading ``duplicate_samples = round((end_prev - stamp_s) * sample_rate_hz)``
      samples were received, the rest continue the stream as an in-sequence block
      (``last`` unchanged). Within the tolerance of the end the extension cannot be told
      from the stamps' jitter: the same block again, a duplicate.
    * ``last - max_reorder <= sequence < last``, not received before: out of
      order (a late block; earlier ``missing_blocks`` are not decremented).
    * ``sequence < last - max_reorder``: restart of the publisher; the
      tracker resynchronises on it (history of received sequences cleared).
    * ``sequence <= last`` (a repeated or late number) while the time went on:
      ``stamp_s >= end_prev - stamp_tolerance_s``, where ``end_prev = stamp_prev
      + n_prev / fs_prev`` is the end of the last in-sequence block. A duplicate
      or late block starts before that end; this one does not, so its
      publisher's counter restarted: a restart too.

    With ``sequence_modulus`` (e.g. ``2**32``) differences are taken modulo
    it, so counter wrap-around is not a restart.

    Only in-sequence blocks (ok / gap / first / restart, and the tail of a
    retransmission) advance the timing reference, and each (but the first) is checked
    against the previous one:

    * sample-rate change: ``|fs - fs_prev| / fs_prev > rate_tolerance``.
    * timestamp: ``expected = stamp_prev + (1 + missing) * n_prev / fs_prev``
      (missing blocks assumed the same length as the previous one; ``missing =
      0`` for a restart: the time should go on); a discontinuity is ``|stamp_s -
      expected| > stamp_tolerance_s``, ahead (samples lost) or behind (samples
      overlapping).

    Counts accumulate in :attr:`window` (since the last :meth:`reset_window`)
    and :attr:`total` (since construction or :meth:`reset`).

    Parameters
    ----------
    rate_tolerance : float, optional
        Relative sample-rate change counted as a change.
    stamp_tolerance_s : float, optional
        Timestamp error counted as a discontinuity [s].
    max_reorder : int, optional
        How far back [blocks] a sequence number is a late or duplicate block rather than a
        restart.
    sequence_modulus : int, optional
        Wrap-around of the publisher's counter (None: it does not wrap).
    """

    def __init__(
        self,
        *,
        rate_tolerance: float = 1e-4,
        stamp_tolerance_s: float = 1e-3,
        max_reorder: int = 64,
        sequence_modulus: int | None = None,
    ) -> None:
        if rate_tolerance < 0 or stamp_tolerance_s < 0:
            raise ValueError('tolerances must be >= 0')
        if max_reorder < 0:
            raise ValueError('max_reorder must be >= 0')
        self.rate_tolerance = float(rate_tolerance)
        self.stamp_tolerance_s = float(stamp_tolerance_s)
        self.max_reorder = int(max_reorder)
        self.sequence_modulus = None if sequence_modulus is None else int(sequence_modulus)
        self.reset()

    # ------------------------------------------------------------- state
    def reset(self) -> None:
        """Forget all state and zero both window and total counts."""
        self._last_seq: int | None = None
        self._last_stamp_s = float('nan')
        self._last_rate_hz = float('nan')
        self._last_n = 0
        # the last 2 (max_reorder + 1) numbers received, oldest first: the stamp each came with
        self._seen_stamps: dict[int, float] = {}
        self.window = ContinuityCounts()
        self.total = ContinuityCounts()

    def reset_window(self) -> ContinuityCounts:
        """Zero the window counters; returns the counts of the closed window."""
        closed = self.window
        self.window = ContinuityCounts()
        return closed

    @property
    def last_sequence(self) -> int | None:
        return self._last_seq

    @property
    def sample_rate_hz(self) -> float:
        """Sample rate of the last in-sequence block (NaN before the first)."""
        return self._last_rate_hz

    # ------------------------------------------------------------ update
    def _bump(self, name: str, amount: int = 1) -> None:
        setattr(self.window, name, getattr(self.window, name) + amount)
        setattr(self.total, name, getattr(self.total, name) + amount)

    def _remember(self, seq: int, stamp: float) -> None:
        if len(self._seen_stamps) == 2 * (self.max_reorder + 1):
            del self._seen_stamps[next(iter(self._seen_stamps))]  # the oldest
        self._seen_stamps[seq] = stamp

    def _delta(self, seq: int) -> int:
        d = seq - self._last_seq
        m = self.sequence_modulus
        if m is not None:
            d = (d + m // 2) % m - m // 2
        return d

    def _norm(self, seq: int) -> int:
        return seq % self.sequence_modulus if self.sequence_modulus else seq

    def update(
        self, sequence: int, stamp_s: float, sample_rate_hz: float, n_samples: int
    ) -> BlockStatus:
        """Register one block and classify it (see the class docstring).

        Parameters
        ----------
        sequence : int
            The block's sequence number.
        stamp_s : float
            Time of its first sample [s].
        sample_rate_hz : float
            Its sample rate [Hz].
        n_samples : int
            Its samples per channel.

        Returns
        -------
        BlockStatus
            How the block continues the stream.
        """
        seq = self._norm(int(sequence))
        stamp = float(stamp_s)
        rate = float(sample_rate_hz)
        n = int(n_samples)
        self._bump('blocks')
        self._bump('samples', n)
        nan = float('nan')

        if self._last_seq is None:
            self._accept(seq, stamp, rate, n)
            return BlockStatus(seq, 'first', 0, False, False, nan, nan)

        delta = self._delta(seq)
        missing = duplicate = 0
        if delta < -self.max_reorder or (delta < 1 and self._time_went_on(stamp)):
            status = 'restart'
            self._bump('restarts')
            self._seen_stamps.clear()
        elif delta < 1 and seq in self._seen_stamps:
            received = self._received_samples(seq, stamp, rate, n)
            if received is None:
                self._bump('duplicates')
                return BlockStatus(seq, 'duplicate', 0, False, False, nan, nan)
            # a retransmission: its tail continues the stream, the highest number stays
            status, duplicate = 'retransmission', received
            self._bump('retransmissions')
            self._bump('duplicate_samples', duplicate)
            stamp, n = stamp + duplicate / rate, n - duplicate
        elif delta < 1:
            self._bump('out_of_order')
            self._remember(seq, stamp)
            return BlockStatus(seq, 'out_of_order', 0, False, False, nan, nan)
        else:
            missing = delta - 1
            status = 'gap' if missing else 'ok'
            if missing:
                self._bump('gaps')
                self._bump('missing_blocks', missing)

        rate_changed = bool(
            abs(rate - self._last_rate_hz) > self.rate_tolerance * abs(self._last_rate_hz)
        )
        if rate_changed:
            self._bump('rate_changes')
        if self._last_rate_hz > 0:
            expected = self._last_stamp_s + (1 + missing) * self._last_n / self._last_rate_hz
            err = stamp - expected
            discontinuity = bool(not abs(err) <= self.stamp_tolerance_s)
        else:
            expected, err, discontinuity = nan, nan, False
        if discontinuity:
            self._bump('time_discontinuities')
        self._accept(self._last_seq if status == 'retransmission' else seq, stamp, rate, n)
        return BlockStatus(
            seq, status, missing, rate_changed, discontinuity, expected, err, duplicate
        )

    def _received_samples(self, seq: int, stamp: float, rate: float, n: int) -> int | None:
        """For a block with a number already received: how many of its leading samples were
        received (by stamp and rate, against the end of the last in-sequence block) when it
        starts at the stamp that number came with (within the stamp tolerance) and its samples
        extend more than the stamp tolerance past that end; None otherwise (a duplicate)."""
        if not (self._last_rate_hz > 0 and rate > 0):
            return None
        if not abs(stamp - self._seen_stamps[seq]) <= self.stamp_tolerance_s:
            return None
        end = self._last_stamp_s + self._last_n / self._last_rate_hz
        if not stamp + n / rate > end + self.stamp_tolerance_s:
            return None
        received = min(max(int(round((end - stamp) * rate)), 0), n)
        return received if received < n else None

    def _time_went_on(self, stamp: float) -> bool:
        """True when ``stamp`` is not before the end of the last in-sequence block (within
        the stamp tolerance): a block with a repeated or late sequence number that does not
        overlap the stream already received."""
        if not self._last_rate_hz > 0:
            return False
        end = self._last_stamp_s + self._last_n / self._last_rate_hz
        return stamp >= end - self.stamp_tolerance_s

    def _accept(self, seq: int, stamp: float, rate: float, n: int) -> None:
        self._last_seq = seq
        self._last_stamp_s = stamp
        self._last_rate_hz = rate
        self._last_n = n
        if seq not in self._seen_stamps:
            self._remember(seq, stamp)
