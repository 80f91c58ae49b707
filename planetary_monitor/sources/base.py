"""Sample sources of the sensor node (ROS-free).

A *sample source* delivers multi-channel vibration samples [m/s^2] and, when it knows it,
the input speed [rad/s]. The sensor node cuts what a source delivers into stamped sample
blocks with a :class:`BlockStreamer` and publishes them; nothing here imports rclpy.

Sources (``make_source(kind, **params)``):

* ``virtual_rig`` -- :class:`planetary_monitor.sources.virtual_rig.VirtualRig` (imported lazily),
  the simulated test rig;
* ``file`` -- :class:`FileSource`, a recording (CSV, NPY/NPZ, WAV, MAT) replayed in real
  time, looped or once;
* ``daq`` -- :class:`DaqSource` over a :class:`DaqDevice` (the interface DAQ hardware
  drivers implement): :class:`FakeDaq` (synthetic tones, for tests and demos) or
  :class:`SoundDeviceDaq` (a sound card / USB audio interface through the optional
  ``sounddevice`` package).

The :class:`SampleSource` protocol::

    channels: tuple[str, ...]            # channel names, fixed for the source's life
    sample_rate_hz: float                # fixed sampling rate
    read(n_samples) -> SourceChunk       # the next n samples, contiguous with the last read
    close() -> None

and two optional attributes a source may have:

* ``exhausted: bool`` -- True once a finite source (a file played once) has no more
  samples; its last chunk may be shorter than asked;
* ``available() -> int`` -- present on sources paced by hardware (a DAQ): the number of
  samples per channel that can be read now without blocking. Sources without it are paced
  by the node's clock (the streamer asks for the samples that are due)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple, Protocol, runtime_checkable

import numpy as np

from planetary_monitor.errors import SourceError

__all__ = ['SourceChunk', 'SampleSource', 'SourceError', 'parse_channels']


class SourceChunk(NamedTuple):
    """Samples read from a source.

    Attributes
    ----------
    samples
        float64 array ``(channels, n)`` [m/s^2]; ``n`` may be smaller than asked
        (0 at the end of a finite source).
    speed_rad_s
        input speed during the chunk [rad/s]; NaN if unknown.
    """

    samples: np.ndarray
    speed_rad_s: float


@runtime_checkable
class SampleSource(Protocol):
    """What the sensor node reads samples from (see the module docstring)."""

    channels: tuple[str, ...]
    sample_rate_hz: float

    def read(self, n_samples: int) -> SourceChunk:
        """Return the next samples of every channel (contiguous with the last read).

        Parameters
        ----------
        n_samples : int
            Samples per channel to read.

        Returns
        -------
        SourceChunk
            (channels, n_samples) samples [m/s^2] and the input speed [rad/s].
        """
        ...

    def close(self) -> None:
        """Release files / devices. Reading after close is an error."""
        ...


def parse_channels(names: Sequence[str] | str, what: str = 'channels') -> tuple[str, ...]:
    """Validate channel names (as the wire format requires).

    Parameters
    ----------
    names : sequence of str or str
        The names; a str is split on commas.
    what : str, optional
        What the names are, for the error message.

    Returns
    -------
    tuple of str
        The names.

    Raises
    ------
    SourceError
        For no name, an empty one, one with a comma or edge whitespace, or a duplicate.
    """
    if isinstance(names, str):
        names = [n for n in names.split(',')] if names else []
    names = tuple(names)
    if not names:
        raise SourceError(f'{what}: at least one channel name is needed')
    for n in names:
        if not n or ',' in n or n != n.strip():
            raise SourceError(
                f'{what}: bad channel name {n!r} (non-empty, no commas, '
                f'no leading/trailing spaces)'
            )
    if len(set(names)) != len(names):
        raise SourceError(f'{what}: duplicated channel names in {", ".join(names)}')
    return names
