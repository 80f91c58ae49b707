"""Sample blocks and speed samples: the data units every layer passes around (ROS-free).

A :class:`SampleBlock` is what the sensor publishes (vibration, m/s^2) and the simulator
publishes (predicted mesh deflection, m); :class:`SpeedSample` is one input-speed reading.
The wire format (:mod:`planetary_monitor.io.wire_format`) encodes and decodes them.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from planetary_monitor.errors import WireFormatError

__all__ = [
    'MAX_SEQUENCE',
    'SampleBlock',
    'SpeedSample',
    'integer',
    'real',
    'validate_channel_names',
]

MAX_SEQUENCE = 2**53 - 1
"""Largest block sequence number (exactly representable in a float64)."""


def integer(value: Any, what: str) -> int:
    """Return ``value`` as int if it is an integer (not bool), else raise.

    Parameters
    ----------
    value : object
        The value to check.
    what : str
        Its name, for the error message.

    Returns
    -------
    int
        ``value`` as an int.

    Raises
    ------
    WireFormatError
        If ``value`` is not an integer (a bool is not).
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise WireFormatError(f'{what} must be an integer, got {value!r}')
    return int(value)


def real(value: Any, what: str) -> float:
    """Return ``value`` as float if it is a real number (not bool), else raise.

    Parameters
    ----------
    value : object
        The value to check.
    what : str
        Its name, for the error message.

    Returns
    -------
    float
        ``value`` as a float.

    Raises
    ------
    WireFormatError
        If ``value`` is not a real number (a bool is not).
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise WireFormatError(f'{what} must be a real number, got {value!r}')
    return float(value)


def validate_channel_names(names: tuple[str, ...]) -> None:
    """Check channel names: at least one, non-empty, no commas or edge whitespace, unique.

    Parameters
    ----------
    names : tuple of str
        The channel names of a block.

    Raises
    ------
    WireFormatError
        Naming the first name that breaks a rule.
    """
    if not names:
        raise WireFormatError('a sample block needs at least one channel')
    for index, name in enumerate(names):
        if not isinstance(name, str):
            raise WireFormatError(f'channel name #{index} must be a str, got {name!r}')
        if not name:
            raise WireFormatError(f'channel name #{index} is empty')
        if ',' in name:
            raise WireFormatError(f'channel name {name!r} contains a comma')
        if name != name.strip():
            raise WireFormatError(f'channel name {name!r} has leading/trailing whitespace')
    if len(set(names)) != len(names):
        duplicated = sorted({name for name in names if names.count(name) > 1})
        raise WireFormatError(f'duplicated channel name(s): {", ".join(duplicated)}')


# --------------------------------------------------------------------------- sample blocks


@dataclass(frozen=True, eq=False)
class SampleBlock:
    """A block of equally spaced multi-channel samples (vibration or predicted mesh).

    Attributes
    ----------
    stamp_s
        time of the first sample [s], finite and >= 0.
    sample_rate_hz
        sampling rate [Hz], finite and > 0.
    sequence
        block counter, integer in ``[0, 2**53)`` (exact in float64).
    input_speed_rad_s
        input shaft speed during the block [rad/s];
        NaN means unknown (infinities are rejected).
    channels
        channel names; non-empty, unique, no commas, no
        leading/trailing whitespace.
    samples
        float64 array of shape ``(len(channels), n_samples)``,
        ``n_samples >= 1``, in the topic's unit (m/s^2 for vibration, m
        for predicted mesh).  The constructor stores a read-only copy.
        NaN/inf samples are allowed (data quality is judged downstream).

    Equality compares all fields, treating NaN as equal to NaN.

    Raises
    ------
    WireFormatError
        on any invalid field.
    """

    stamp_s: float
    sample_rate_hz: float
    sequence: int
    input_speed_rad_s: float
    channels: tuple[str, ...]
    samples: np.ndarray

    def __post_init__(self) -> None:
        stamp = real(self.stamp_s, 'stamp_s')
        if not math.isfinite(stamp) or stamp < 0.0:
            raise WireFormatError(f'stamp_s must be finite and >= 0 s, got {stamp!r}')
        rate = real(self.sample_rate_hz, 'sample_rate_hz')
        if not (math.isfinite(rate) and rate > 0.0):
            raise WireFormatError(f'sample_rate_hz must be finite and > 0 Hz, got {rate!r}')
        sequence = integer(self.sequence, 'sequence')
        if not 0 <= sequence <= MAX_SEQUENCE:
            raise WireFormatError(f'sequence must be in [0, 2**53), got {sequence}')
        speed = real(self.input_speed_rad_s, 'input_speed_rad_s')
        if math.isinf(speed):
            raise WireFormatError(f'input_speed_rad_s must be finite or NaN, got {speed!r}')
        if isinstance(self.channels, str):
            raise WireFormatError('channels must be a sequence of names, not a single str')
        channels = tuple(self.channels)
        validate_channel_names(channels)
        try:
            samples = np.array(self.samples, dtype=np.float64, order='C', copy=True)
        except (TypeError, ValueError) as exc:
            raise WireFormatError(f'samples are not a float64 array: {exc}') from None
        if samples.ndim != 2 or samples.shape[0] != len(channels) or samples.shape[1] < 1:
            raise WireFormatError(
                f'samples must have shape ({len(channels)} channels, >= 1 samples), '
                f'got {samples.shape}'
            )
        samples.setflags(write=False)
        for name, value in (
            ('stamp_s', stamp),
            ('sample_rate_hz', rate),
            ('sequence', sequence),
            ('input_speed_rad_s', speed),
            ('channels', channels),
            ('samples', samples),
        ):
            object.__setattr__(self, name, value)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, SampleBlock):
            return NotImplemented
        return (
            self.stamp_s == other.stamp_s
            and self.sample_rate_hz == other.sample_rate_hz
            and self.sequence == other.sequence
            and (
                self.input_speed_rad_s == other.input_speed_rad_s
                or (math.isnan(self.input_speed_rad_s) and math.isnan(other.input_speed_rad_s))
            )
            and self.channels == other.channels
            and np.array_equal(self.samples, other.samples, equal_nan=True)
        )

    __hash__ = None  # type: ignore[assignment]  # holds an array; not hashable

    @property
    def n_channels(self) -> int:
        """Number of channels."""
        return self.samples.shape[0]

    @property
    def n_samples(self) -> int:
        """Number of samples per channel."""
        return self.samples.shape[1]

    @property
    def duration_s(self) -> float:
        """Time covered by the block [s]: ``n_samples / sample_rate_hz``."""
        return self.n_samples / self.sample_rate_hz

    @property
    def end_stamp_s(self) -> float:
        """End of the covered interval [s]: ``stamp_s + duration_s``.

        This is one sample period after the last sample, i.e. the expected
        ``stamp_s`` of the next contiguous block.
        """
        return self.stamp_s + self.duration_s

    def times_s(self) -> np.ndarray:
        """Time of every sample [s], shape ``(n_samples,)``."""
        return self.stamp_s + np.arange(self.n_samples) / self.sample_rate_hz

    def channel(self, name: str) -> np.ndarray:
        """Samples of channel ``name`` (read-only view, shape ``(n_samples,)``).

        Parameters
        ----------
        name : str
            The channel.

        Raises
        ------
        KeyError
            if there is no such channel.
        """
        try:
            index = self.channels.index(name)
        except ValueError:
            raise KeyError(
                f'no channel {name!r} in block (channels: {", ".join(self.channels)})'
            ) from None
        return self.samples[index]


# --------------------------------------------------------------------------- input speed


class SpeedSample(NamedTuple):
    """One input speed reading.

    Attributes
    ----------
    stamp_s : float
        Time of the reading [s].
    speed_rad_s : float
        Input-shaft speed omega [rad/s] (NaN: unknown).
    """

    stamp_s: float
    speed_rad_s: float
