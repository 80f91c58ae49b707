"""Sample sources of the sensor node (ROS-free).

A *sample source* delivers multi-channel vibration samples [m/s^2] and, when it knows it,
the input speed [rad/s]. The sensor node cuts what a source delivers into stamped sample
blocks with a :class:`BlockStreamer` and publishes them; nothing here imports rclpy.

Sources (``make_source(kind, **params)``):

* ``virtual_rig`` -- :class:`planetary_monitor.virtual_rig.VirtualRig` (imported lazily),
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
  by the node's clock (the streamer asks for the samples that are due).
"""
from __future__ import annotations

import collections
import math
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, NamedTuple, Protocol, Sequence, runtime_checkable

import numpy as np

from planetary_monitor.wire_format import SampleBlock, WireFormatError, rpm_to_rad_s

__all__ = ['SourceChunk', 'SampleSource', 'SourceError', 'FileSource', 'DaqDevice', 'DaqError',
           'DaqSource', 'FakeDaq', 'SoundDeviceDaq', 'BlockStreamer', 'make_source',
           'SOURCE_KINDS', 'DAQ_DEVICES', 'parse_channels', 'FILE_FORMATS', 'PeriodicResponse',
           'PeriodicResponseSource']

SOURCE_KINDS = ('virtual_rig', 'file', 'daq')
DAQ_DEVICES = ('fake', 'sounddevice')
FILE_FORMATS = ('.csv', '.txt', '.npy', '.npz', '.wav', '.mat')


class SourceChunk(NamedTuple):
    """Samples read from a source.

    Attributes:
        samples: float64 array ``(channels, n)`` [m/s^2]; ``n`` may be smaller than asked
            (0 at the end of a finite source).
        speed_rad_s: input speed during the chunk [rad/s]; NaN if unknown.
    """

    samples: np.ndarray
    speed_rad_s: float


@runtime_checkable
class SampleSource(Protocol):
    """What the sensor node reads samples from (see the module docstring)."""

    channels: tuple[str, ...]
    sample_rate_hz: float

    def read(self, n_samples: int) -> SourceChunk:
        """Return the next ``n_samples`` samples of every channel (contiguous with the last)."""
        ...

    def close(self) -> None:
        """Release files / devices. Reading after close is an error."""
        ...


class SourceError(ValueError):
    """A source cannot be opened or read; the message names the file/device and the problem."""


def parse_channels(names: Sequence[str] | str, what: str = 'channels') -> tuple[str, ...]:
    """Validate channel names (as the wire format requires); a str is split on commas."""
    if isinstance(names, str):
        names = [n for n in names.split(',')] if names else []
    names = tuple(names)
    if not names:
        raise SourceError(f'{what}: at least one channel name is needed')
    for n in names:
        if not n or ',' in n or n != n.strip():
            raise SourceError(f'{what}: bad channel name {n!r} (non-empty, no commas, '
                              f'no leading/trailing spaces)')
    if len(set(names)) != len(names):
        raise SourceError(f'{what}: duplicated channel names in {", ".join(names)}')
    return names


# --------------------------------------------------------------------------- file source
_RATE_NAMES = ('fs', 'Fs', 'FS', 'sample_rate_hz', 'sample_rate', 'sampling_rate', 'sr')
_TIME_COLUMNS = ('time', 'time_s', 't', 'timestamp')
_SPEED_COLUMNS = {'speed_rpm': 2.0 * math.pi / 60.0, 'speed_rad_s': 1.0}


@dataclass
class _Recording:
    samples: np.ndarray          # (C, n)
    sample_rate_hz: float        # 0 = not in the file
    channels: tuple[str, ...]    # () = not in the file
    speed_rad_s: np.ndarray | None = None   # per sample, from a speed column


class FileSource:
    """Replays a recording; the node paces it in real time.

    Formats (by extension):

    * ``.csv`` / ``.txt``: one row per sample, one column per channel; delimiter ``,``,
      ``;``, tab or spaces; ``#`` comment lines; an optional header row names the channels.
      A header column ``time``/``time_s``/``t``/``timestamp`` [s] gives the sample rate
      (uniform spacing required) and is not a channel; a column ``speed_rpm`` or
      ``speed_rad_s`` gives the input speed and is not a channel.
    * ``.npy``: a 1-D array (one channel) or 2-D array; the longer axis is time.
      ``.npz``: as ``.mat``.
    * ``.wav``: ``scipy.io.wavfile``; the sample rate comes from the file; integer PCM is
      scaled to [-1, 1) before ``scale`` is applied (so ``scale`` = sensor full scale).
    * ``.mat``: ``scipy.io.loadmat`` (MATLAB v4-v7.2; save v7.3 files with ``-v7``); the
      array is ``variable`` or the only non-scalar numeric variable; the longer axis is
      time; a scalar variable ``fs``/``Fs``/``sample_rate_hz``/``sample_rate``/
      ``sampling_rate``/``sr`` gives the sample rate.

    Args:
        path: the file.
        sample_rate_hz: sampling rate [Hz]; 0 = from the file (WAV, a MAT rate variable,
            a CSV time column); needed for NPY and plain CSV.
        speed_rpm: constant input speed [rpm] of the recording; 0 = unknown (NaN in the
            block header, no speed message) unless the file has a speed column.
        channels: channel names (their number must match the file); empty = the CSV header
            names, else ``ch0``, ``ch1``, ...
        loop: start again at the end (the wrap is a discontinuity in the signal, not in the
            stamps); else the source is exhausted after the last sample.
        scale: factor applied to the samples (units -> m/s^2).
        variable: the array to use in a MAT/NPZ file ('' = the only candidate).

    Raises:
        SourceError: naming the file and the problem (missing, unknown format, unreadable,
            no samples, wrong channel count, no sample rate ...).
    """

    def __init__(self, path: str | Path, sample_rate_hz: float = 0.0, speed_rpm: float = 0.0,
                 channels: Sequence[str] | str = (), loop: bool = True, scale: float = 1.0,
                 variable: str = ''):
        self.path = Path(path)
        p = str(path)
        if not p:
            raise SourceError('file source: no file given (parameter file_path)')
        if not self.path.is_file():
            raise SourceError(f'{p}: no such file')
        suffix = self.path.suffix.lower()
        if suffix not in FILE_FORMATS:
            raise SourceError(f'{p}: unknown file format {suffix or "(no extension)"!r} '
                              f'(expected one of {", ".join(FILE_FORMATS)})')
        if not (math.isfinite(scale) and scale != 0):
            raise SourceError(f'{p}: scale must be finite and non-zero, got {scale!r}')
        want = parse_channels(channels, f'{p}: channels') if channels else ()
        reader = {'.csv': _read_csv, '.txt': _read_csv, '.npy': _read_npy, '.npz': _read_npz,
                  '.wav': _read_wav, '.mat': _read_mat}[suffix]
        try:
            rec = reader(self.path, variable, len(want))
        except SourceError:
            raise
        except Exception as exc:  # noqa: BLE001 - any reader failure is "cannot read"
            raise SourceError(f'{p}: cannot read {suffix[1:].upper()} file: '
                              f'{type(exc).__name__}: {exc}') from None
        samples = np.ascontiguousarray(rec.samples, dtype=np.float64) * float(scale)
        if samples.ndim != 2 or samples.shape[1] == 0 or samples.shape[0] == 0:
            raise SourceError(f'{p}: the file holds no samples')
        if want and len(want) != samples.shape[0]:
            raise SourceError(f'{p}: {len(want)} channel names given ({", ".join(want)}) but '
                              f'the file has {samples.shape[0]} channel(s)')
        self.channels = want or rec.channels or tuple(f'ch{i}' for i in range(samples.shape[0]))
        if len(self.channels) != samples.shape[0]:
            raise SourceError(f'{p}: header names {len(self.channels)} channels, data has '
                              f'{samples.shape[0]}')
        self.channels = parse_channels(self.channels, f'{p}: channels')
        rate = float(sample_rate_hz) if sample_rate_hz else rec.sample_rate_hz
        if not (math.isfinite(rate) and rate > 0):
            raise SourceError(f'{p}: no sample rate: the {suffix[1:].upper()} file does not give '
                              f'one, set file_sample_rate_hz > 0')
        self.sample_rate_hz = rate
        if not math.isfinite(speed_rpm) or speed_rpm < 0:
            raise SourceError(f'{p}: speed_rpm must be >= 0 (0 = unknown), got {speed_rpm!r}')
        self._speed = rec.speed_rad_s
        self._const_speed = float(rpm_to_rad_s(speed_rpm)) if speed_rpm > 0 else math.nan
        self._samples = samples
        self.loop = bool(loop)
        self._pos = 0
        self.exhausted = False
        self._closed = False

    @property
    def n_samples(self) -> int:
        """Samples per channel in the file."""
        return self._samples.shape[1]

    def read(self, n_samples: int) -> SourceChunk:
        if self._closed:
            raise SourceError(f'{self.path}: read after close')
        n_samples = int(n_samples)
        total = self.n_samples
        if self.loop:
            idx = (self._pos + np.arange(n_samples)) % total
            self._pos = (self._pos + n_samples) % total
        else:
            stop = min(total, self._pos + n_samples)
            idx = np.arange(self._pos, stop)
            self._pos = stop
            self.exhausted = self._pos >= total
        out = self._samples[:, idx]
        if self._speed is not None and idx.size:
            speed = float(np.nanmean(self._speed[idx]))
        else:
            speed = self._const_speed
        return SourceChunk(out, speed)

    def close(self) -> None:
        self._closed = True


def _orient(a: np.ndarray, n_channels: int, time_axis_first: bool | None) -> np.ndarray:
    """(C, n) from a 1-D or 2-D array. ``time_axis_first`` True: rows are samples;
    None: the axis matching ``n_channels`` is channels, else the longer axis is time."""
    a = np.asarray(a)
    if a.ndim == 1:
        return a[np.newaxis, :]
    if a.ndim != 2:
        raise SourceError(f'expected a 1-D or 2-D array, got shape {a.shape}')
    if time_axis_first:
        return a.T
    if n_channels and a.shape[1] == n_channels and a.shape[0] != n_channels:
        return a.T
    if n_channels and a.shape[0] == n_channels:
        return a
    return a.T if a.shape[0] > a.shape[1] else a


def _numeric(a: Any, where: str) -> np.ndarray:
    a = np.asarray(a)
    if a.dtype.kind not in 'fiub':
        raise SourceError(f'{where}: not a numeric array (dtype {a.dtype})')
    return a.astype(np.float64)


def _read_csv(path: Path, variable: str, n_channels: int) -> _Recording:
    text = path.read_text(encoding='utf-8', errors='replace')
    lines = [(i + 1, ln) for i, ln in enumerate(text.splitlines())
             if ln.strip() and not ln.lstrip().startswith('#')]
    if not lines:
        raise SourceError(f'{path}: the file holds no samples')
    first = lines[0][1]
    delim = next((d for d in (',', ';', '\t') if d in first), None)

    def split(line: str) -> list[str]:
        return [c.strip() for c in (line.split(delim) if delim else line.split())]

    header: list[str] | None = None
    try:
        [float(c) for c in split(first)]
    except ValueError:
        header = split(first)
        lines = lines[1:]
    if not lines:
        raise SourceError(f'{path}: the file holds no samples (header only)')
    width = len(header) if header else len(split(lines[0][1]))
    try:  # fast path; the loop below finds and names a bad line
        data = np.loadtxt([ln for _, ln in lines], delimiter=delim, ndmin=2, dtype=np.float64)
        if data.shape[1] == width:
            lines = []
    except ValueError:
        data = None
    if lines:
        data = np.empty((len(lines), width))
    for row, (lineno, line) in enumerate(lines):
        cells = split(line)
        if len(cells) != width:
            raise SourceError(f'{path}: line {lineno}: {len(cells)} values, expected {width}')
        try:
            data[row] = [float(c) for c in cells]
        except ValueError:
            raise SourceError(f'{path}: line {lineno}: not a number in {line.strip()!r}') from None
    rate, speed, keep = 0.0, None, list(range(width))
    names: tuple[str, ...] = ()
    if header:
        lower = [h.lower() for h in header]
        for j, h in enumerate(lower):
            if h in _TIME_COLUMNS:
                rate = _rate_from_times(data[:, j], path, header[j])
                keep.remove(j)
            elif h in _SPEED_COLUMNS:
                speed = data[:, j] * _SPEED_COLUMNS[h]
                keep.remove(j)
        names = tuple(header[j] for j in keep)
        if not keep:
            raise SourceError(f'{path}: no channel columns (only time/speed)')
    return _Recording(data[:, keep].T, rate, names, speed)


def _rate_from_times(t: np.ndarray, path: Path, column: str) -> float:
    if t.size < 2:
        raise SourceError(f'{path}: column {column!r} needs at least 2 samples for a sample rate')
    dt = np.diff(t)
    step = float(np.median(dt))
    if not (step > 0 and np.all(np.abs(dt - step) <= 1e-3 * step + 1e-12)):
        raise SourceError(f'{path}: column {column!r} is not uniformly increasing '
                          f'(samples must be equally spaced)')
    return 1.0 / step


def _read_npy(path: Path, variable: str, n_channels: int) -> _Recording:
    with open(path, 'rb') as fh:
        if fh.read(6) != b'\x93NUMPY':
            raise SourceError(f'{path}: not an NPY file (no NPY header)')
    try:
        a = np.load(path, allow_pickle=False)
    except ValueError as exc:
        raise SourceError(f'{path}: not a plain numeric NPY file ({exc})') from None
    return _Recording(_orient(_numeric(a, str(path)), n_channels, None), 0.0, ())


def _pick_variable(items: dict[str, Any], variable: str, path: Path, what: str
                   ) -> tuple[np.ndarray, float]:
    arrays, rate = {}, 0.0
    for name, value in items.items():
        if name.startswith('__'):
            continue
        a = np.asarray(value)
        if a.dtype.kind not in 'fiu':
            continue
        if a.size == 1 and name in _RATE_NAMES:
            rate = float(a.reshape(-1)[0])
        elif a.size > 1 and a.squeeze().ndim <= 2:
            arrays[name] = a.squeeze()
    if variable:
        if variable not in arrays:
            raise SourceError(f'{path}: no numeric array {variable!r} in the {what} file '
                              f'(arrays: {", ".join(sorted(arrays)) or "none"})')
        return arrays[variable], rate
    if not arrays:
        raise SourceError(f'{path}: no numeric array in the {what} file')
    if len(arrays) > 1:
        raise SourceError(f'{path}: several arrays in the {what} file '
                          f'({", ".join(sorted(arrays))}); choose one with file_variable')
    return next(iter(arrays.values())), rate


def _read_npz(path: Path, variable: str, n_channels: int) -> _Recording:
    with np.load(path, allow_pickle=False) as z:
        items = {k: z[k] for k in z.files}
    a, rate = _pick_variable(items, variable, path, 'NPZ')
    return _Recording(_orient(_numeric(a, str(path)), n_channels, None), rate, ())


def _read_wav(path: Path, variable: str, n_channels: int) -> _Recording:
    from scipy.io import wavfile
    rate, data = wavfile.read(path)
    data = np.asarray(data)
    if data.dtype == np.uint8:
        x = (data.astype(np.float64) - 128.0) / 128.0
    elif data.dtype.kind == 'i':
        x = data.astype(np.float64) / float(2 ** (8 * data.dtype.itemsize - 1))
    else:
        x = data.astype(np.float64)
    return _Recording(_orient(x, n_channels, True), float(rate), ())


def _read_mat(path: Path, variable: str, n_channels: int) -> _Recording:
    from scipy.io import loadmat
    try:
        items = loadmat(path)
    except NotImplementedError:
        raise SourceError(f'{path}: MATLAB v7.3 (HDF5) files are not supported; '
                          f'save with -v7') from None
    except ValueError as exc:
        raise SourceError(f'{path}: not a MAT file ({exc})') from None
    a, rate = _pick_variable(items, variable, path, 'MAT')
    return _Recording(_orient(_numeric(a, str(path)), n_channels, None), rate, ())


# --------------------------------------------------------------------------- DAQ
class DaqError(SourceError):
    """A DAQ device failed (not found, overrun, timeout, disconnected)."""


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
        """The next ``n_samples`` samples, float64 ``(channels, n)`` in m/s^2; blocks up
        to ``timeout_s``; raises :class:`DaqError` on timeout or device failure."""
        ...

    def speed_rad_s(self) -> float:
        """The input speed from the device's tachometer input [rad/s]; NaN if none."""
        ...

    def close(self) -> None:
        """Stop acquiring and release the device."""
        ...


class DaqSource:
    """A :class:`SampleSource` over a :class:`DaqDevice` (paced by the device's clock).

    Args:
        device: the driver (started here).
        speed_rpm: the input speed [rpm] when the device has no tachometer (0 = unknown).
        timeout_s: longest wait for samples in one read.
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
        self._start()
        return int(self.device.available())

    def read(self, n_samples: int) -> SourceChunk:
        self._start()
        x = np.asarray(self.device.read(int(n_samples), self.timeout_s), dtype=np.float64)
        if x.shape != (len(self.channels), int(n_samples)):
            raise DaqError(f'DAQ returned an array of shape {x.shape}, expected '
                           f'{(len(self.channels), int(n_samples))}')
        tacho = self.device.speed_rad_s()
        return SourceChunk(x, tacho if math.isfinite(tacho) else self._speed)

    def close(self) -> None:
        self.device.close()


class FakeDaq:
    """A simulated DAQ device: sums of sine tones plus Gaussian noise, in real time.

    Channel ``i`` carries every tone ``(frequency_hz, amplitude)`` with gain
    ``1 / (1 + 0.25 i)`` and phase offset ``0.7 i`` rad, plus independent noise; the phase is
    continuous across reads. ``available()`` follows ``clock`` (default
    ``time.monotonic``) from :meth:`start`, like hardware; ``read`` waits for samples that
    are not acquired yet unless ``realtime`` is False (then every read returns at once).

    Args:
        channels, sample_rate_hz: as a device.
        tones: ``((frequency_hz, amplitude_m_s2), ...)``.
        noise_m_s2: noise standard deviation.
        speed_rpm: what the simulated tachometer reports (0 = no tachometer: NaN).
        seed: noise seed.
        fail_after_samples: raise :class:`DaqError` once this many samples were read
            (simulates a disconnect; 0 = never).
        clock, realtime: pacing (tests pass a fake clock).
    """

    def __init__(self, channels: Sequence[str] = ('accel_x', 'accel_y', 'accel_z'),
                 sample_rate_hz: float = 25600.0,
                 tones: Sequence[tuple[float, float]] = ((360.0, 1.0),),
                 noise_m_s2: float = 0.05, speed_rpm: float = 0.0, seed: int = 0,
                 fail_after_samples: int = 0, clock: Callable[[], float] = time.monotonic,
                 realtime: bool = True):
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
        self._t_start = self._clock()

    def _acquired(self) -> int:
        if self._t_start is None:
            return 0
        return int(math.floor((self._clock() - self._t_start) * self.sample_rate_hz + 1e-9))

    def available(self) -> int:
        if not self.realtime:
            return 2 ** 31
        return max(0, self._acquired() - self._read)

    def read(self, n_samples: int, timeout_s: float = 1.0) -> np.ndarray:
        if self._closed or self._t_start is None:
            raise DaqError('fake DAQ: not started' if not self._closed else 'fake DAQ: closed')
        if self._fail_after and self._read + n_samples > self._fail_after:
            raise DaqError(f'fake DAQ: device disconnected after {self._read} samples')
        if self.realtime:
            deadline = time.monotonic() + timeout_s
            while self.available() < n_samples:
                missing = (n_samples - self.available()) / self.sample_rate_hz
                if time.monotonic() + missing > deadline + 1e-3:
                    raise DaqError(f'fake DAQ: timeout: {n_samples} samples not acquired '
                                   f'within {timeout_s:g} s')
                time.sleep(min(missing, 0.05))
        t = (self._read + np.arange(n_samples)) / self.sample_rate_hz
        out = np.empty((len(self.channels), n_samples))
        for i in range(len(self.channels)):
            x = np.zeros(n_samples)
            for f, a in self.tones:
                x += a * np.sin(2.0 * math.pi * f * t + 0.7 * i)
            out[i] = x / (1.0 + 0.25 * i)
        if self.noise_m_s2 > 0:
            out += self._rng.normal(0.0, self.noise_m_s2, out.shape)
        self._read += n_samples
        return out

    def speed_rad_s(self) -> float:
        return self._speed

    def close(self) -> None:
        self._closed = True


def _import_sounddevice():
    try:
        import sounddevice  # noqa: PLC0415 - optional dependency, imported lazily
    except (ImportError, OSError) as exc:  # OSError: PortAudio library missing
        raise DaqError(f'DAQ device sounddevice: the optional package sounddevice is not '
                       f'usable ({exc}); install it with pip install sounddevice '
                       f'(needs the PortAudio library)') from None
    return sounddevice


class SoundDeviceDaq:
    """A sound card or USB audio interface as a DAQ, via the optional ``sounddevice``
    package (PortAudio). Samples arrive as float32 in [-1, 1) and are multiplied by
    ``scale`` (the sensor's full scale in m/s^2 per unit).

    Args:
        channels, sample_rate_hz: as a device (the number of input channels opened is
            ``len(channels)``).
        device_name: PortAudio device name or index ('' = the default input).
        scale: m/s^2 per full-scale unit.
        buffer_s: how much unread audio is kept before an overrun is reported.
    """

    def __init__(self, channels: Sequence[str] = ('accel_x',), sample_rate_hz: float = 48000.0,
                 device_name: str | int = '', scale: float = 1.0, buffer_s: float = 5.0):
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
            self._stream = sd.InputStream(samplerate=self.sample_rate_hz,
                                          channels=len(self.channels), dtype='float32',
                                          device=dev, callback=self._callback)
        except Exception as exc:  # noqa: BLE001 - PortAudio errors have their own types
            raise DaqError(f'DAQ device sounddevice {device!r}: cannot open input stream: '
                           f'{exc}') from None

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
        self._stream.start()

    def available(self) -> int:
        with self._cond:
            return self._buffered

    def read(self, n_samples: int, timeout_s: float = 1.0) -> np.ndarray:
        with self._cond:
            if not self._cond.wait_for(lambda: self._buffered >= n_samples or self._error,
                                       timeout=timeout_s):
                raise DaqError(f'sounddevice: timeout: {n_samples} samples not acquired '
                               f'within {timeout_s:g} s')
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
        return math.nan

    def close(self) -> None:
        try:
            self._stream.stop()
        finally:
            self._stream.close()


# --------------------------------------------------------------------------- factory
def make_source(kind: str, **params: Any) -> SampleSource:
    """Open a source by kind.

    * ``virtual_rig``: ``VirtualRig(**params)`` (gearset, profile, sample_rate_hz, channels,
      noise_m_s2, fault, seed);
    * ``file``: ``FileSource(**params)``;
    * ``daq``: ``device`` ('fake', 'sounddevice' or a :class:`DaqDevice` object),
      ``speed_rpm``, ``timeout_s``; every other keyword goes to the device constructor.

    Raises:
        SourceError: unknown kind/device, or the source's own error.
    """
    if kind == 'virtual_rig':
        try:
            from planetary_monitor.virtual_rig import VirtualRig  # noqa: PLC0415 - lazy
        except ImportError as exc:
            raise SourceError(f'the virtual rig (planetary_monitor.virtual_rig) is not '
                              f'available: {exc}') from None
        return VirtualRig(**params)
    if kind == 'file':
        return FileSource(**params)
    if kind == 'daq':
        device = params.pop('device', 'fake')
        speed_rpm = params.pop('speed_rpm', 0.0)
        timeout_s = params.pop('timeout_s', 1.0)
        if isinstance(device, str):
            if device == 'fake':
                device = FakeDaq(speed_rpm=speed_rpm, **params)
            elif device == 'sounddevice':
                device = SoundDeviceDaq(**params)
            else:
                raise SourceError(f'unknown DAQ device {device!r} '
                                  f'(expected one of {", ".join(DAQ_DEVICES)})')
        return DaqSource(device, speed_rpm=speed_rpm, timeout_s=timeout_s)
    raise SourceError(f'unknown source {kind!r} (expected one of {", ".join(SOURCE_KINDS)})')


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
    """

    def __init__(self, source: SampleSource, block_size: int, max_burst: int = 10,
                 max_lag_s: float = 2.0, first_sequence: int = 0):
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
        """Anchor the stream: the first sample is taken at ``t0_s``."""
        self.t0_s = float(t0_s)

    def next_stamp_s(self) -> float:
        return self.t0_s + self.samples_so_far / self.fs

    def poll(self, now_s: float) -> list[SampleBlock]:
        """The blocks that are due at ``now_s`` (see the class docstring).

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
                lost = behind > self.max_lag_s * self.fs + n        # stalled
                ahead = behind < -self.max_lag_s * self.fs          # the clock went back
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
            block = SampleBlock(stamp_s=self.next_stamp_s(), sample_rate_hz=self.fs,
                                sequence=self.sequence, input_speed_rad_s=speed,
                                channels=self.channels, samples=samples)
        except WireFormatError as exc:
            raise SourceError(f'source delivered an invalid block: {exc}') from None
        self.samples_so_far += samples.shape[1]
        self.sequence += 1
        return block


# --------------------------------------------------------------------------- predictions
@dataclass(frozen=True)
class PeriodicResponse:
    """One period of a steady-state periodic response, to be laid on a time axis.

    Attributes:
        channels: channel names (e.g. ``sun_planet_1, ..., ring_planet_1, ...``).
        samples: float64 ``(channels, S)``: S equally spaced samples over one period,
            starting at mesh phase 0 (the end point excluded).
        period_cycles: the period in mesh cycles (1, or more for a subharmonic or a
            fault-modulated response).
        mesh_hz: the mesh frequency [Hz] that maps mesh cycles to time.
        speed_rad_s: the input speed the response was computed for [rad/s].
    """

    channels: tuple[str, ...]
    samples: np.ndarray
    period_cycles: float
    mesh_hz: float
    speed_rad_s: float

    @property
    def period_s(self) -> float:
        return self.period_cycles / self.mesh_hz


class PeriodicResponseSource:
    """A :class:`SampleSource` that tiles a :class:`PeriodicResponse` at ``sample_rate_hz``,
    continuously in phase across reads and across response changes.

    The mesh phase s [cycles] advances by ``mesh_hz / sample_rate_hz`` per sample; sample
    ``j`` is the response at phase ``s_j mod period_cycles``, evaluated by trigonometric
    (Fourier) interpolation of the period, keeping only harmonics below the Nyquist
    frequency (so tiling never aliases). :meth:`set_response` switches to a new response
    (e.g. a new speed) at the next sample without a phase jump.
    """

    def __init__(self, sample_rate_hz: float, response: PeriodicResponse | None = None):
        self.sample_rate_hz = float(sample_rate_hz)
        self.channels: tuple[str, ...] = ()
        self.response: PeriodicResponse | None = None
        self._phase = 0.0
        self._coef = None
        self._orders = None
        if response is not None:
            self.set_response(response)

    def set_response(self, response: PeriodicResponse) -> None:
        x = np.asarray(response.samples, dtype=np.float64)
        if x.ndim != 2 or x.shape[1] < 1:
            raise SourceError(f'a periodic response needs (channels, samples), got {x.shape}')
        if self.channels and tuple(response.channels) != self.channels:
            raise SourceError('the channels of a periodic response cannot change')
        if not (response.mesh_hz > 0 and response.period_cycles > 0):
            raise SourceError('a periodic response needs mesh_hz > 0 and period_cycles > 0')
        self.channels = tuple(response.channels)
        n = x.shape[1]
        coef = np.fft.rfft(x, axis=1) / n
        orders = np.arange(coef.shape[1])          # harmonic k of the period
        freq = orders / response.period_s
        weight = np.where(orders == 0, 1.0, 2.0)
        if n % 2 == 0 and coef.shape[1] > 1:
            weight[-1] = 1.0                        # the Nyquist term of the period is real
        keep = freq < 0.5 * self.sample_rate_hz
        self._coef = coef[:, keep] * weight[keep]
        self._orders = orders[keep]
        if self.response is not None:
            # continue in phase: same fraction of a mesh cycle
            self._phase = self._phase % 1.0
        self.response = response
        self._phase = self._phase % response.period_cycles

    def read(self, n_samples: int) -> SourceChunk:
        r = self.response
        if r is None:
            raise SourceError('no periodic response set yet')
        step = r.mesh_hz / self.sample_rate_hz
        s = self._phase + step * np.arange(int(n_samples))
        self._phase = (self._phase + step * int(n_samples)) % r.period_cycles
        theta = 2.0 * np.pi * np.outer(self._orders, (s % r.period_cycles) / r.period_cycles)
        out = self._coef.real @ np.cos(theta) - self._coef.imag @ np.sin(theta)
        return SourceChunk(out, r.speed_rad_s)

    def close(self) -> None:
        pass
