"""Recorded files as a sample source: CSV, NPY/NPZ, WAV, MAT (ROS-free)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from scipy.io import loadmat, wavfile

from planetary_monitor.sources.base import SourceChunk, SourceError, parse_channels
from planetary_monitor.units import rpm_to_rad_s

__all__ = ['FileSource', 'FILE_FORMATS']

FILE_FORMATS = ('.csv', '.txt', '.npy', '.npz', '.wav', '.mat')
# --------------------------------------------------------------------------- file source
_RATE_NAMES = ('fs', 'Fs', 'FS', 'sample_rate_hz', 'sample_rate', 'sampling_rate', 'sr')
_TIME_COLUMNS = ('time', 'time_s', 't', 'timestamp')
_SPEED_COLUMNS = {'speed_rpm': rpm_to_rad_s(1.0), 'speed_rad_s': 1.0}  # [rad/s] per unit


@dataclass
class _Recording:
    samples: np.ndarray  # (C, n)
    sample_rate_hz: float  # 0 = not in the file
    channels: tuple[str, ...]  # () = not in the file
    speed_rad_s: np.ndarray | None = None  # per sample, from a speed column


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

    Parameters
    ----------
    path
        the file.
    sample_rate_hz
        sampling rate [Hz]; 0 = from the file (WAV, a MAT rate variable,
        a CSV time column); needed for NPY and plain CSV.
    speed_rpm
        constant input speed [rpm] of the recording; 0 = unknown (NaN in the
        block header, no speed message) unless the file has a speed column.
    channels
        channel names (their number must match the file); empty = the CSV header
        names, else ``ch0``, ``ch1``, ...
    loop
        start again at the end (the wrap is a discontinuity in the signal, not in the
        stamps); else the source is exhausted after the last sample.
    scale
        factor applied to the samples (units -> m/s^2).
    variable
        the array to use in a MAT/NPZ file ('' = the only candidate).

    Raises
    ------
    SourceError
        naming the file and the problem (missing, unknown format, unreadable,
        no samples, wrong channel count, no sample rate ...).
    """

    def __init__(
        self,
        path: str | Path,
        sample_rate_hz: float = 0.0,
        speed_rpm: float = 0.0,
        channels: Sequence[str] | str = (),
        loop: bool = True,
        scale: float = 1.0,
        variable: str = '',
    ):
        self.path = Path(path)
        p = str(path)
        if not p:
            raise SourceError('file source: no file given (parameter file_path)')
        if not self.path.is_file():
            raise SourceError(f'{p}: no such file')
        suffix = self.path.suffix.lower()
        if suffix not in FILE_FORMATS:
            raise SourceError(
                f'{p}: unknown file format {suffix or "(no extension)"!r} '
                f'(expected one of {", ".join(FILE_FORMATS)})'
            )
        if not (math.isfinite(scale) and scale != 0):
            raise SourceError(f'{p}: scale must be finite and non-zero, got {scale!r}')
        want = parse_channels(channels, f'{p}: channels') if channels else ()
        reader = {
            '.csv': _read_csv,
            '.txt': _read_csv,
            '.npy': _read_npy,
            '.npz': _read_npz,
            '.wav': _read_wav,
            '.mat': _read_mat,
        }[suffix]
        try:
            rec = reader(self.path, variable, len(want))
        except SourceError:
            raise
        except Exception as exc:  # noqa: BLE001 - any reader failure is "cannot read"
            raise SourceError(
                f'{p}: cannot read {suffix[1:].upper()} file: {type(exc).__name__}: {exc}'
            ) from None
        samples = np.ascontiguousarray(rec.samples, dtype=np.float64) * float(scale)
        if samples.ndim != 2 or samples.shape[1] == 0 or samples.shape[0] == 0:
            raise SourceError(f'{p}: the file holds no samples')
        if want and len(want) != samples.shape[0]:
            raise SourceError(
                f'{p}: {len(want)} channel names given ({", ".join(want)}) but '
                f'the file has {samples.shape[0]} channel(s)'
            )
        self.channels = want or rec.channels or tuple(f'ch{i}' for i in range(samples.shape[0]))
        if len(self.channels) != samples.shape[0]:
            raise SourceError(
                f'{p}: header names {len(self.channels)} channels, data has {samples.shape[0]}'
            )
        self.channels = parse_channels(self.channels, f'{p}: channels')
        rate = float(sample_rate_hz) if sample_rate_hz else rec.sample_rate_hz
        if not (math.isfinite(rate) and rate > 0):
            raise SourceError(
                f'{p}: no sample rate: the {suffix[1:].upper()} file does not give '
                f'one, set file_sample_rate_hz > 0'
            )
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
        """The next samples of the file (from the start again at its end with ``loop``).

        Parameters
        ----------
        n_samples : int
            Samples per channel. Without ``loop`` the last read may return fewer (none at
            the end); :attr:`exhausted` is then True.

        Returns
        -------
        SourceChunk
            Samples (scaled) and the input speed [rad/s]: the mean of the file's speed
            column over the samples, or the constant speed.

        Raises
        ------
        SourceError
            After :meth:`close`.
        """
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
        """Release the samples; reading afterwards raises :class:`SourceError`."""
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
    lines = [
        (i + 1, ln)
        for i, ln in enumerate(text.splitlines())
        if ln.strip() and not ln.lstrip().startswith('#')
    ]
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
        raise SourceError(
            f'{path}: column {column!r} is not uniformly increasing '
            f'(samples must be equally spaced)'
        )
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


def _pick_variable(
    items: dict[str, Any], variable: str, path: Path, what: str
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
            raise SourceError(
                f'{path}: no numeric array {variable!r} in the {what} file '
                f'(arrays: {", ".join(sorted(arrays)) or "none"})'
            )
        return arrays[variable], rate
    if not arrays:
        raise SourceError(f'{path}: no numeric array in the {what} file')
    if len(arrays) > 1:
        raise SourceError(
            f'{path}: several arrays in the {what} file '
            f'({", ".join(sorted(arrays))}); choose one with file_variable'
        )
    return next(iter(arrays.values())), rate


def _read_npz(path: Path, variable: str, n_channels: int) -> _Recording:
    with np.load(path, allow_pickle=False) as z:
        items = {k: z[k] for k in z.files}
    a, rate = _pick_variable(items, variable, path, 'NPZ')
    return _Recording(_orient(_numeric(a, str(path)), n_channels, None), rate, ())


def _read_wav(path: Path, variable: str, n_channels: int) -> _Recording:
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
    try:
        items = loadmat(path)
    except NotImplementedError:
        raise SourceError(
            f'{path}: MATLAB v7.3 (HDF5) files are not supported; save with -v7'
        ) from None
    except ValueError as exc:
        raise SourceError(f'{path}: not a MAT file ({exc})') from None
    a, rate = _pick_variable(items, variable, path, 'MAT')
    return _Recording(_orient(_numeric(a, str(path)), n_channels, None), rate, ())
