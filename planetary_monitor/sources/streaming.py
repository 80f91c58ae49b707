"""Cutting a sample source into stamped sample blocks (ROS-free)."""

from __future__ import annotations

import math

import numpy as np

from planetary_monitor.blocks import SampleBlock
from planetary_monitor.errors import WireFormatError
from planetary_monitor.sources.base import SampleSource, SourceError

__all__ = ['BlockStreamer']


# --------------------------------------------------------------------------- streaming
class BlockStreamer:
    """Cuts a source into contiguous, drift-free stamped :class:`SampleBlock` objects.

    The stamp of a block's first sample is ``t0_s + samples_so_far / sample_rate_hz``, so
    blocks are gap-free by construction and never drift against the clock that set
    ``t0_s``. :meth:`poll` is called from a timer with the current time:

    * clock-paced sources (no ``available()``): every block whose last sample is due
      (``t0 + (samples_so_far + block_size) / fs <= now``) is read and returned, at most
      ``max_burst`` per call; if the stream falls more than ``max_lag_s`` behind (a stalled
      process) or runs more than ``max_lag_s`` ahead (the clock went back, e.g. a replayed
      bag restarting under ``use_sim_time``), it is re-anchored at ``now`` (a time jump the
      receiver sees) and :attr:`jumps` counts it;
    * hardware-paced sources: every full block the device has acquired, at most
      ``max_burst`` per call.

    A finite source's last block may be shorter; afterwards :attr:`exhausted` is True.
    Sequence numbers start at ``first_sequence`` and increase by one per block.

    Parameters
    ----------
    source : SampleSource
        The source (clock- or hardware-paced).
    block_size : int
        Samples per block (>= 1).
    max_burst : int, optional
        Blocks returned by one :meth:`poll` at most.
    max_lag_s : float, optional
        How far [s] a clock-paced stream may fall behind or run ahead of the clock before it
        is re-anchored.
    first_sequence : int, optional
        Sequence number of the first block.
    """

    def __init__(
        self,
        source: SampleSource,
        block_size: int,
        max_burst: int = 10,
        max_lag_s: float = 2.0,
        first_sequence: int = 0,
    ):
        if block_size < 1:
            raise ValueError(f'block_size must be >= 1, got {block_size}')
        self.source = source
        self.block_size = int(block_size)
        self.fs = float(source.sample_rate_hz)
        self.channels = tuple(source.channels)
        self.max_burst = int(max_burst)
        self.max_lag_s = float(max_lag_s)
        self.sequence = int(first_sequence)
        self.samples_so_far = 0
        self.t0_s: float | None = None
        self.jumps = 0
        self.exhausted = False
        self._paced = callable(getattr(source, 'available', None))

    def start(self, t0_s: float) -> None:
        """Anchor the stream: the first sample is taken at ``t0_s``.

        Parameters
        ----------
        t0_s : float
            Time of the first sample [s] (the clock :meth:`poll` is given).
        """
        self.t0_s = float(t0_s)

    def next_stamp_s(self) -> float:
        """Stamp [s] of the next block's first sample: t0 + samples so far / f_s."""
        return self.t0_s + self.samples_so_far / self.fs

    def poll(self, now_s: float) -> list[SampleBlock]:
        """The blocks that are due at ``now_s`` (see the class docstring).

        Parameters
        ----------
        now_s : float
            The current time of the clock that paces the stream [s].

        Returns
        -------
        list of SampleBlock
            The due blocks, oldest first (at most ``max_burst``).

        Without :meth:`start`, the first call anchors the stream: a clock-paced source so
        that its first block ends at ``now_s`` (published at once), a hardware-paced one so
        that the samples already buffered by the device end at ``now_s``.
        """
        if self.t0_s is None:
            backlog = self.source.available() if self._paced else self.block_size
            self.start(max(0.0, now_s - backlog / self.fs))
        out: list[SampleBlock] = []
        n = self.block_size
        while len(out) < self.max_burst and not self.exhausted:
            if self._paced:
                if self.source.available() < n:
                    break
            else:
                due = (now_s - self.t0_s) * self.fs
                behind = due - self.samples_so_far
                lost = behind > self.max_lag_s * self.fs + n  # stalled
                ahead = behind < -self.max_lag_s * self.fs  # the clock went back
                if (lost or ahead) and not out:
                    self.t0_s = now_s - (self.samples_so_far + n) / self.fs
                    self.jumps += 1
                    due = self.samples_so_far + n
                if self.samples_so_far + n > due + 1e-6:
                    break
            block = self._next_block()
            if block is None:
                break
            out.append(block)
        return out

    def _next_block(self) -> SampleBlock | None:
        chunk = self.source.read(self.block_size)
        samples = np.asarray(chunk.samples, dtype=np.float64)
        if getattr(self.source, 'exhausted', False):
            self.exhausted = True
        if samples.ndim != 2 or samples.shape[1] == 0:
            self.exhausted = True if samples.size == 0 else self.exhausted
            return None
        speed = float(chunk.speed_rad_s)
        if math.isinf(speed):
            speed = math.nan
        try:
            block = SampleBlock(
                stamp_s=self.next_stamp_s(),
                sample_rate_hz=self.fs,
                sequence=self.sequence,
                input_speed_rad_s=speed,
                channels=self.channels,
                samples=samples,
            )
        except WireFormatError as exc:
            raise SourceError(f'source delivered an invalid block: {exc}') from None
        self.samples_so_far += samples.shape[1]
        self.sequence += 1
        return block
