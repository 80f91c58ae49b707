"""Sample sources of the sensor node (ROS-free): one module per kind of source.

- :mod:`~planetary_monitor.sources.base`: the :class:`SampleSource` protocol, chunks, errors;
- :mod:`~planetary_monitor.sources.files`: recordings (CSV, NPY/NPZ, WAV, MAT);
- :mod:`~planetary_monitor.sources.daq`: DAQ hardware behind the :class:`DaqDevice` interface;
- :mod:`~planetary_monitor.sources.virtual_rig`: the simulated test rig (and ``rig_parts``);
- :mod:`~planetary_monitor.sources.prediction`: the model's periodic response as a source;
- :mod:`~planetary_monitor.sources.streaming`: a source cut into stamped sample blocks.

:func:`make_source` is the one dispatch on the source kind.
"""

from __future__ import annotations

from typing import Any

from planetary_monitor.sources.base import SampleSource, SourceChunk, SourceError, parse_channels
from planetary_monitor.sources.daq import (
    DAQ_DEVICES,
    DaqDevice,
    DaqError,
    DaqSource,
    FakeDaq,
    SoundDeviceDaq,
)
from planetary_monitor.sources.files import FILE_FORMATS, FileSource
from planetary_monitor.sources.prediction import PeriodicResponse, PeriodicResponseSource
from planetary_monitor.sources.streaming import BlockStreamer

__all__ = [
    'SourceChunk',
    'SampleSource',
    'SourceError',
    'FileSource',
    'DaqDevice',
    'DaqError',
    'DaqSource',
    'FakeDaq',
    'SoundDeviceDaq',
    'BlockStreamer',
    'make_source',
    'SOURCE_KINDS',
    'DAQ_DEVICES',
    'parse_channels',
    'FILE_FORMATS',
    'PeriodicResponse',
    'PeriodicResponseSource',
]

SOURCE_KINDS = ('virtual_rig', 'file', 'daq')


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
            from planetary_monitor.sources.virtual_rig import VirtualRig  # noqa: PLC0415 - lazy
        except ImportError as exc:
            raise SourceError(
                f'the virtual rig (planetary_monitor.sources.virtual_rig) is not available: {exc}'
            ) from None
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
                raise SourceError(
                    f'unknown DAQ device {device!r} (expected one of {", ".join(DAQ_DEVICES)})'
                )
        return DaqSource(device, speed_rpm=speed_rpm, timeout_s=timeout_s)
    raise SourceError(f'unknown source {kind!r} (expected one of {", ".join(SOURCE_KINDS)})')
