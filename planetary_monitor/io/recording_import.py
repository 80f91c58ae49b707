"""Turning lab recordings into bags in the wire format (ROS-free).

:func:`import_recording` reads a recording with :class:`~planetary_monitor.sources.FileSource`
(CSV, NPY/NPZ, WAV, MAT; gzip-compressed files ``*.csv.gz`` etc. too), cuts it into
consecutive sample blocks and writes them, with the input speed where known, to a rosbag2
bag (``bag_io``), exactly as ``sensor_node`` publishes them.

Speed: a constant ``speed_rpm``; or a column of the file (``speed_column``, in rpm) that
is then not a channel; or, for recordings whose sample rate and speed are both unknown, a
*nominal* sample rate together with the input-shaft frequency as a fraction of the sample
rate (``reference_cycles_per_sample``, read off the spectrum). The speed is then nominal
too, but every frequency scales alike, so the analysis in orders (multiples of the input
shaft frequency) is exact; Hz reported for such a bag are nominal Hz.

``description``: what was monitored (:class:`~planetary_monitor.io.description.GearboxDescription`:
the gear set, the analysed channel, non-default monitoring parameters), stored in the bag
so that ``analyze-bag BAG`` needs nothing else; its channel list is the recording's.
"""

from __future__ import annotations

import dataclasses
import gzip
import math
import shutil
import tempfile
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from planetary_monitor.blocks import SampleBlock
from planetary_monitor.errors import RecordingImportError
from planetary_monitor.io.bag_io import BagWriter
from planetary_monitor.io.description import GearboxDescription
from planetary_monitor.io.wire_format import INPUT_SPEED_TOPIC, VIBRATION_TOPIC
from planetary_monitor.sources import FILE_FORMATS, FileSource, SourceError, parse_channels
from planetary_monitor.units import hz_to_rpm, rad_s_to_rpm, rpm_to_rad_s

__all__ = ['RecordingImportError', 'ImportSummary', 'import_recording', 'FORMATS']

FORMATS = ('csv', 'npy', 'npz', 'wav', 'mat')


@dataclass(frozen=True)
class ImportSummary:
    """What :func:`import_recording` wrote.

    Attributes
    ----------
    bag : str
        The bag (folder).
    channels : tuple of str
        The channels of the vibration blocks.
    sample_rate_hz : float
        Sample rate f_s [Hz] (nominal when the recording's is unknown).
    samples : int
        Samples per channel.
    blocks : int
        ``gearbox/vibration`` blocks written.
    speed_rpm : float
        Mean input speed [rev/min]; NaN if unknown.
    duration_s : float
        Length of the recording [s].
    """

    bag: str
    channels: tuple[str, ...]
    sample_rate_hz: float
    samples: int
    blocks: int
    speed_rpm: float  # mean input speed, NaN if unknown
    duration_s: float


def _materialise(path: Path, fmt: str | None, tmp: Path) -> Path:
    """A path with the extension FileSource expects: decompress ``.gz``, or copy a file whose
    extension does not match ``fmt``."""
    suffixes = [s.lower() for s in path.suffixes]
    gz = bool(suffixes) and suffixes[-1] == '.gz'
    inner = suffixes[-2] if gz and len(suffixes) > 1 else (suffixes[-1] if suffixes else '')
    want = f'.{fmt}' if fmt else inner
    if want not in FILE_FORMATS:
        raise RecordingImportError(
            f'{path}: cannot tell the format from the name; give --format ({", ".join(FORMATS)})'
        )
    if not gz and inner == want:
        return path
    target = tmp / (path.name.split('.')[0] + want)
    try:
        if gz:
            with gzip.open(path, 'rb') as src, target.open('wb') as dst:
                shutil.copyfileobj(src, dst)
        else:
            shutil.copyfile(path, target)
    except (OSError, EOFError, gzip.BadGzipFile) as exc:
        raise RecordingImportError(f'{path}: cannot read: {exc}') from None
    return target


def import_recording(
    path: str | Path,
    out: str | Path,
    *,
    fmt: str | None = None,
    sample_rate_hz: float = 0.0,
    speed_rpm: float = 0.0,
    speed_column: str = '',
    reference_cycles_per_sample: float = 0.0,
    channels: Sequence[str] | str = (),
    block_s: float = 0.1,
    start_s: float = 0.0,
    scale: float = 1.0,
    storage: str = 'mcap',
    overwrite: bool = False,
    variable: str = '',
    joint: str = 'input_shaft',
    progress: Callable | None = None,
    description: GearboxDescription | None = None,
) -> ImportSummary:
    """Import one recording into a bag (see the module docstring).

    Parameters
    ----------
    path : str or Path
        The recording (CSV, NPY/NPZ, WAV, MAT; also gzip-compressed, ``*.csv.gz``).
    out : str or Path
        The bag to write (a folder).
    fmt : str, optional
        The format (one of :data:`FORMATS`); default: from the file name.
    sample_rate_hz : float, optional
        Sample rate f_s [Hz]; 0 = from the file where it holds one (WAV, MAT, NPZ).
    speed_rpm : float, optional
        Constant input-shaft speed n [rev/min]; 0 = unknown.
    speed_column : str, optional
        A column of the file with the input speed [rev/min] (then not a channel).
    reference_cycles_per_sample : float, optional
        Input-shaft frequency as a fraction X of the sample rate (0 < X < 0.5): the speed is
        then n = 60 X f_s [rev/min] (nominal when f_s is nominal).
    channels : sequence of str or str, optional
        Channel names (or one comma-separated string); default: the file's.
    block_s : float, optional
        Length of one ``gearbox/vibration`` block [s].
    start_s : float, optional
        Time stamp of the first sample [s].
    scale : float, optional
        Factor applied to the samples (file units -> m/s^2).
    storage : str, optional
        Bag storage, ``'mcap'`` or ``'sqlite3'``.
    overwrite : bool, optional
        Replace an existing bag at ``out``.
    variable : str, optional
        The array to use in a MAT/NPZ file ('' = the only candidate).
    joint : str, optional
        Joint name of the ``gearbox/input_speed`` messages.
    progress : callable, optional
        Wraps the iterable of blocks (e.g. a tqdm bar).
    description : GearboxDescription, optional
        What was monitored, stored in the bag (its channel list becomes the recording's).

    Returns
    -------
    ImportSummary
        The bag, channels, sample rate [Hz], samples, blocks, mean speed [rev/min] (NaN if
        unknown) and duration [s].

    Raises
    ------
    RecordingImportError
        The file, its format, an option or a combination of options cannot be used.
    """
    path = Path(path)
    if fmt is not None and fmt not in FORMATS:
        raise RecordingImportError(f'{path}: unknown format {fmt!r} (one of {", ".join(FORMATS)})')
    if not path.is_file():
        raise RecordingImportError(f'{path}: no such file')
    if sum(bool(x) for x in (speed_rpm, speed_column, reference_cycles_per_sample)) > 1:
        raise RecordingImportError(
            'give only one of --speed-rpm, --speed-column, --reference-cycles-per-sample'
        )
    if not (block_s > 0 and math.isfinite(block_s)):
        raise RecordingImportError(f'block length must be > 0 s, got {block_s!r}')
    if reference_cycles_per_sample and not 0 < reference_cycles_per_sample < 0.5:
        raise RecordingImportError(
            'reference cycles per sample must be within (0, 0.5), got '
            f'{reference_cycles_per_sample!r}'
        )
    with tempfile.TemporaryDirectory(prefix='pm-import-') as tmp:
        real = _materialise(path, fmt, Path(tmp))
        try:
            want = parse_channels(channels, f'{path}: channels') if channels else ()
            src = FileSource(
                real,
                sample_rate_hz=sample_rate_hz,
                speed_rpm=speed_rpm,
                loop=False,
                scale=scale,
                variable=variable,
                channels=() if speed_column else want,
            )
        except SourceError as exc:
            raise RecordingImportError(str(exc).replace(str(real), str(path))) from None
        samples = src.read(src.n_samples).samples
        names = list(src.channels)
        per_sample_speed = src._speed
        if speed_column:
            if speed_column not in names:
                raise RecordingImportError(
                    f'{path}: no column {speed_column!r} (columns: {", ".join(names)})'
                )
            j = names.index(speed_column)
            per_sample_speed = samples[j] / scale * rpm_to_rad_s(1.0)
            samples = np.delete(samples, j, axis=0)
            names.pop(j)
            if want:
                if len(want) != len(names):
                    raise RecordingImportError(
                        f'{path}: {len(want)} channel names for {len(names)} channels'
                    )
                names = list(want)
        fs = src.sample_rate_hz
        if reference_cycles_per_sample:
            speed_rpm = hz_to_rpm(reference_cycles_per_sample * fs)
        const_speed = float(rpm_to_rad_s(speed_rpm)) if speed_rpm else math.nan
    if description is not None:
        if description.channel and description.channel not in names:
            raise RecordingImportError(
                f'{path}: analysed channel {description.channel!r} is not one of the '
                f"recording's channels ({', '.join(names)})"
            )
        description = dataclasses.replace(description, channels=tuple(names))
    n_total = samples.shape[1]
    n_block = max(1, int(round(block_s * fs)))
    n_blocks = -(-n_total // n_block)
    speeds = []
    with BagWriter(out, storage=storage, overwrite=overwrite) as writer:
        if description is not None:  # first, as a latched topic's message is
            writer.write_description(description, int(round(start_s * 1e9)))
        blocks = range(n_blocks)
        if progress is not None:
            blocks = progress(blocks)
        for i in blocks:
            a, b = i * n_block, min(n_total, (i + 1) * n_block)
            stamp = start_s + a / fs
            if per_sample_speed is not None:
                speed = float(np.nanmean(per_sample_speed[a:b]))
            else:
                speed = const_speed
            block = SampleBlock(stamp, fs, i, speed, tuple(names), samples[:, a:b])
            if math.isfinite(speed):
                writer.write_speed(
                    INPUT_SPEED_TOPIC, stamp + 0.5 * (b - a) / fs, speed, joint
                )  # mid-block
                speeds.append(speed)
            writer.write_block(VIBRATION_TOPIC, block)
    mean_rpm = float(rad_s_to_rpm(np.mean(speeds))) if speeds else math.nan
    return ImportSummary(str(out), tuple(names), fs, n_total, n_blocks, mean_rpm, n_total / fs)
