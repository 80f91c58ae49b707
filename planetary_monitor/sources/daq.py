"""DAQ hardware as a sample source: the DaqDevice interface, a fake device and a sound-card
driver (ROS-free)."""

from __future__ import annotations

import collections
import math
import threading
import time
from collections.abc import Callable, Sequence
from typing import Any, Protocol, runtime_checkable

import numpy as np

from planetary_monitor.errors import DaqError
from planetary_monitor.sources.base import SourceChunk, parse_channels
from planetary_monitor.units import TWO_PI, rpm_to_rad_s

__all__ = ['DaqDevice', 'DaqError', 'DaqSource', 'FakeDaq', 'SoundDeviceDaq', 'DAQ_DEVICES']

DAQ_DEVICES = ('fake', 'sounddevice')


# --------------------------------------------------------------------------- DAQ
@runtime_checkable
class DaqDevice(Protocol):
    """The interface of a DAQ hardware driver (implemented by :class:`FakeDaq`,
    :class:`SoundDeviceDaq`; a driver for other hardware implements the same).

    The device acquires continuously into its own buffer after :meth:`start`, clocked by
    its own sample clock; :meth:`read` takes samples out of that buffer in order, so
    successive reads are contiguous (an overrun that loses samples raises
    :class:`DaqError`).
    """

    channels: tuple[str, ...]
    sample_rate_hz: float

    def start(self) -> None:
        """Start acquiring."""
        ...

    def available(self) -> int:
        """Samples per channel buffered and readable now without blocking."""
        ...

    def read(self, n_samples: int, timeout_s: float) -> np.ndarray:
        """The next samples out of the device's buffer, waiting for them if need be.

        Parameters
        ----------
        n_samples : int
            Samples per channel.
        timeout_s : float
            Longest wait [s].

        Returns
        -------
        ndarray, shape (channels, n_samples)
            float64 acceleration [m/s^2], contiguous with the previous read.

        Raises
        ------
        DaqError
            On timeout, overrun (samples lost) or device failure.
        """
        ...

    def speed_rad_s(self) -> float:
        """The input speed from the device's tachometer input [rad/s]; NaN if none."""
        ...

    def close(self) -> None:
        """Stop acquiring and release the device."""
        ...


class DaqSource:
    """A :class:`SampleSource` over a :class:`DaqDevice` (paced by the device's clock).

    Parameters
    ----------
    device : DaqDevice
        The driver (started at the first read, so nothing piles up in its buffer while
        the process starts).
    speed_rpm : float, optional
        The input speed [rpm] when the device has no tachometer (0 = unknown: NaN).
    timeout_s : float, optional
        Longest wait for samples in one read [s].
    """

    def __init__(self, device: DaqDevice, speed_rpm: float = 0.0, timeout_s: float = 1.0):
        self.device = device
        self.channels = tuple(device.channels)
        self.sample_rate_hz = float(device.sample_rate_hz)
        self._speed = float(rpm_to_rad_s(speed_rpm)) if speed_rpm > 0 else math.nan
        self.timeout_s = float(timeout_s)
        self._started = False

    def _start(self) -> None:
        # Started at the first use, not at construction: nothing piles up in the device's
        # buffer while the rest of the process starts.
        if not self._started:
            self.device.start()
            self._started = True

    def available(self) -> int:
        """Samples per channel the device holds now (starting it at the first call).

        Returns
        -------
        int
            Samples per channel readable without blocking.
        """
        self._start()
        return int(self.device.available())

    def read(self, n_samples: int) -> SourceChunk:
        """The next samples from the device, with its tachometer speed or the fixed one.

        Parameters
        ----------
        n_samples : int
            Samples per channel.

        Returns
        -------
        SourceChunk
            ``(channels, n_samples)`` [m/s^2] and the input speed [rad/s] (the tachometer's
            when finite, else ``speed_rpm`` converted, else NaN).

        Raises
        ------
        DaqError
            On timeout or device failure, or when the device returns another shape.
        """
        self._start()
        x = np.asarray(self.device.read(int(n_samples), self.timeout_s), dtype=np.float64)
        if x.shape != (len(self.channels), int(n_samples)):
            raise DaqError(
                f'DAQ returned an array of shape {x.shape}, expected '
                f'{(len(self.channels), int(n_samples))}'
            )
        tacho = self.device.speed_rad_s()
        return SourceChunk(x, tacho if math.isfinite(tacho) else self._speed)

    def close(self) -> None:
        """Stop the device and release it."""
        self.device.close()


class FakeDaq:
    """A simulated DAQ device: sums of sine tones plus Gaussian noise, in real time.

    Channel ``i`` carries every tone ``(frequency_hz, amplitude)`` with gain
    ``1 / (1 + 0.25 i)`` and phase offset ``0.7 i`` rad, plus independent noise; the phase is
    continuous across reads. ``available()`` follows ``clock`` (default
    ``time.monotonic``) from :meth:`start`, like hardware; ``read`` waits for samples that
    are not acquired yet unless ``realtime`` is False (then every read returns at once).

    ``x_i(t) = sum_k A_k sin(2 pi f_k t + 0.7 i) / (1 + 0.25 i) + n_i(t)``,
    ``n_i ~ N(0, noise_m_s2^2)``, ``t = k / sample_rate_hz`` from the first sample read.

    Parameters
    ----------
    channels : sequence of str, optional
        Channel names.
    sample_rate_hz : float, optional
        The simulated sample clock [Hz], > 0.
    tones : sequence of (float, float), optional
        ``((frequency_hz [Hz], amplitude [m/s^2]), ...)``.
    noise_m_s2 : float, optional
        Noise standard deviation [m/s^2].
    speed_rpm : float, optional
        What the simulated tachometer reports [rpm] (0 = no tachometer: NaN).
    seed : int, optional
        Noise seed.
    fail_after_samples : int, optional
        Raise :class:`DaqError` once a read would pass this many samples (simulates a
        disconnect; 0 = never).
    clock : callable, optional
        The time source of the acquisition [s] (tests pass a fake clock).
    realtime : bool, optional
        Pace reads by ``clock``; False: every read returns at once.

    Raises
    ------
    SourceError
        For bad channel names.
    DaqError
        For a sample rate that is not finite and > 0.
    """

    def __init__(
        self,
        channels: Sequence[str] = ('accel_x', 'accel_y', 'accel_z'),
        sample_rate_hz: float = 25600.0,
        tones: Sequence[tuple[float, float]] = ((360.0, 1.0),),
        noise_m_s2: float = 0.05,
        speed_rpm: float = 0.0,
        seed: int = 0,
        fail_after_samples: int = 0,
        clock: Callable[[], float] = time.monotonic,
        realtime: bool = True,
    ):
        self.channels = parse_channels(channels, 'fake DAQ channels')
        if not (math.isfinite(sample_rate_hz) and sample_rate_hz > 0):
            raise DaqError(f'fake DAQ: sample_rate_hz must be > 0, got {sample_rate_hz!r}')
        self.sample_rate_hz = float(sample_rate_hz)
        self.tones = tuple((float(f), float(a)) for f, a in tones)
        self.noise_m_s2 = float(noise_m_s2)
        self._speed = float(rpm_to_rad_s(speed_rpm)) if speed_rpm > 0 else math.nan
        self._rng = np.random.default_rng(seed)
        self._fail_after = int(fail_after_samples)
        self._clock = clock
        self.realtime = realtime
        self._t_start: float | None = None
        self._read = 0
        self._closed = False

    def start(self) -> None:
        """Start the simulated acquisition: samples accrue at ``sample_rate_hz`` from now."""
        self._t_start = self._clock()

    def _acquired(self) -> int:
        if self._t_start is None:
            return 0
        return int(math.floor((self._clock() - self._t_start) * self.sample_rate_hz + 1e-9))

    def available(self) -> int:
        """Samples acquired since :meth:`start` and not read yet (unbounded if not realtime).

        Returns
        -------
        int
            Samples per channel.
        """
        if not self.realtime:
            return 2**31
        return max(0, self._acquired() - self._read)

    def read(self, n_samples: int, timeout_s: float = 1.0) -> np.ndarray:
        """The next samples of the tones and noise, waiting until the clock has acquired them.

        Parameters
        ----------
        n_samples : int
            Samples per channel.
        timeout_s : float, optional
            Longest wait [s]; a read that cannot be acquired in time fails at once.

        Returns
        -------
        ndarray, shape (channels, n_samples)
            Acceleration [m/s^2], phase-continuous with the previous read.

        Raises
        ------
        DaqError
            When not started or closed, on timeout, or past ``fail_after_samples``.
        """
        if self._closed or self._t_start is None:
            raise DaqError('fake DAQ: not started' if not self._closed else 'fake DAQ: closed')
        if self._fail_after and self._read + n_samples > self._fail_after:
            raise DaqError(f'fake DAQ: device disconnected after {self._read} samples')
        if self.realtime:
            deadline = time.monotonic() + timeout_s
            while self.available() < n_samples:
                missing = (n_samples - self.available()) / self.sample_rate_hz
                if time.monotonic() + missing > deadline + 1e-3:
                    raise DaqError(
                        f'fake DAQ: timeout: {n_samples} samples not acquired '
                        f'within {timeout_s:g} s'
                    )
                time.sleep(min(missing, 0.05))
        t = (self._read + np.arange(n_samples)) / self.sample_rate_hz
        out = np.empty((len(self.channels), n_samples))
        for i in range(len(self.channels)):
            x = np.zeros(n_samples)
            for f, a in self.tones:
                x += a * np.sin(TWO_PI * f * t + 0.7 * i)
            out[i] = x / (1.0 + 0.25 * i)
        if self.noise_m_s2 > 0:
            out += self._rng.normal(0.0, self.noise_m_s2, out.shape)
        self._read += n_samples
        return out

    def speed_rad_s(self) -> float:
        """The simulated tachometer: ``speed_rpm`` in rad/s, NaN without one."""
        return self._speed

    def close(self) -> None:
        """Stop; later reads raise :class:`DaqError`."""
        self._closed = True


def _import_sounddevice():
    try:
        import sounddevice  # noqa: PLC0415 - optional dependency, imported lazily
    except (ImportError, OSError) as exc:  # OSError: PortAudio library missing
        raise DaqError(
            f'DAQ device sounddevice: the optional package sounddevice is not '
            f'usable ({exc}); install it with pip install sounddevice '
            f'(needs the PortAudio library)'
        ) from None
    return sounddevice


class SoundDeviceDaq:
    """A sound card or USB audio interface as a DAQ, via the optional ``sounddevice``
    package (PortAudio). Samples arrive as float32 in [-1, 1) and are multiplied by
    ``scale`` (the sensor's full scale in m/s^2 per unit).

    Parameters
    ----------
    channels : sequence of str, optional
        Channel names; ``len(channels)`` input channels are opened.
    sample_rate_hz : float, optional
        The sound card's sample rate [Hz].
    device_name : str or int, optional
        PortAudio device name or index ('' = the default input).
    scale : float, optional
        Sensor full scale [m/s^2 per full-scale unit].
    buffer_s : float, optional
        Unread audio kept before an overrun is reported [s].

    Raises
    ------
    DaqError
        When sounddevice or PortAudio is not installed or the stream cannot be opened.
    SourceError
        For bad channel names.
    """

    def __init__(
        self,
        channels: Sequence[str] = ('accel_x',),
        sample_rate_hz: float = 48000.0,
        device_name: str | int = '',
        scale: float = 1.0,
        buffer_s: float = 5.0,
    ):
        sd = _import_sounddevice()
        self.channels = parse_channels(channels, 'sounddevice channels')
        self.sample_rate_hz = float(sample_rate_hz)
        self.scale = float(scale)
        self._chunks: collections.deque[np.ndarray] = collections.deque()
        self._buffered = 0
        self._max = int(buffer_s * self.sample_rate_hz)
        self._cond = threading.Condition()
        self._error: str | None = None
        dev: Any = None
        device = device_name
        if isinstance(device, str) and device.strip():
            dev = int(device) if device.strip().isdigit() else device.strip()
        elif isinstance(device, int):
            dev = device
        try:
            self._stream = sd.InputStream(
                samplerate=self.sample_rate_hz,
                channels=len(self.channels),
                dtype='float32',
                device=dev,
                callback=self._callback,
            )
        except Exception as exc:  # noqa: BLE001 - PortAudio errors have their own types
            raise DaqError(
                f'DAQ device sounddevice {device!r}: cannot open input stream: {exc}'
            ) from None

    def _callback(self, indata, frames, time_info, status) -> None:  # PortAudio thread
        with self._cond:
            if status and getattr(status, 'input_overflow', False):
                self._error = 'input overflow (samples lost)'
            self._chunks.append(np.array(indata, dtype=np.float64).T * self.scale)
            self._buffered += frames
            if self._buffered > self._max:
                self._error = f'overrun: more than {self._max} samples unread'
            self._cond.notify_all()

    def start(self) -> None:
        """Start the PortAudio input stream (its callback fills the buffer)."""
        self._stream.start()

    def available(self) -> int:
        """Samples per channel received from PortAudio and not read yet.

        Returns
        -------
        int
            Samples per channel.
        """
        with self._cond:
            return self._buffered

    def read(self, n_samples: int, timeout_s: float = 1.0) -> np.ndarray:
        """The next audio samples, scaled to m/s^2, waiting for PortAudio to deliver them.

        Parameters
        ----------
        n_samples : int
            Samples per channel.
        timeout_s : float, optional
            Longest wait [s].

        Returns
        -------
        ndarray, shape (channels, n_samples)
            ``scale x`` the float32 samples [m/s^2].

        Raises
        ------
        DaqError
            On timeout, input overflow or buffer overrun (the buffer is then emptied, so
            the next read starts at fresh samples).
        """
        with self._cond:
            if not self._cond.wait_for(
                lambda: self._buffered >= n_samples or self._error, timeout=timeout_s
            ):
                raise DaqError(
                    f'sounddevice: timeout: {n_samples} samples not acquired '
                    f'within {timeout_s:g} s'
                )
            if self._error:
                error, self._error = self._error, None
                self._chunks.clear()
                self._buffered = 0
                raise DaqError(f'sounddevice: {error}')
            parts, need = [], n_samples
            while need:
                chunk = self._chunks[0]
                if chunk.shape[1] <= need:
                    parts.append(self._chunks.popleft())
                    need -= chunk.shape[1]
                else:
                    parts.append(chunk[:, :need])
                    self._chunks[0] = chunk[:, need:]
                    need = 0
            self._buffered -= n_samples
        return np.concatenate(parts, axis=1)

    def speed_rad_s(self) -> float:
        """NaN: a sound card has no tachometer input."""
        return math.nan

    def close(self) -> None:
        """Stop and close the input stream."""
        try:
            self._stream.stop()
        finally:
            self._stream.close()
