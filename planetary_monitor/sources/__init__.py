"""Sample sources of the sensor node (ROS-free): one module per kind of source.

- :mod:`~planetary_monitor.sources.base`: the :class:`SampleSource` protocol, chunks, errors;
- :mod:`~planetary_monitor.sources.files`: recordings (CSV, NPY/NPZ, WAV, MAT);
- :mod:`~planetary_monitor.sources.daq`: DAQ hardware behind the :class:`DaqDevice` interface;
- :mod:`~planetary_monitor.sources.virtual_rig`: the simulated test rig (and ``rig_parts``);
- :mod:`~planetary_monitor.sources.prediction`: the model's periodic response as a source;
- :mod:`~planetary_monitor.sources.streaming`: a source cut into stamped sample blocks;
- :mod:`~planetary_monitor.sources.factory`: the one dispatch on the source kind
  (:func:`make_source` from keywords, :func:`source_from_params` from the sensor node's
  parameters).
"""

from __future__ import annotations

from planetary_monitor.sources.base import SampleSource, SourceChunk, SourceError, parse_channels
from planetary_monitor.sources.daq import (
    DAQ_DEVICES,
    DaqDevice,
    DaqError,
    DaqSource,
    FakeDaq,
    SoundDeviceDaq,
)
from planetary_monitor.sources.factory import (
    SOURCE_KINDS,
    SOURCE_TABLE,
    SourceKind,
    make_source,
    source_from_params,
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
    'source_from_params',
    'SourceKind',
    'SOURCE_TABLE',
    'SOURCE_KINDS',
    'DAQ_DEVICES',
    'parse_channels',
    'FILE_FORMATS',
    'PeriodicResponse',
    'PeriodicResponseSource',
]
