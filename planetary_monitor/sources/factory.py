"""The one dispatch on the source kind: a table of the kinds, each with its opener and its
mapping from the sensor node's flat parameters.

:func:`make_source` opens a source of a kind from its own keywords;
:func:`source_from_params` opens the source that a ``{parameter name: value}`` dict of the
sensor node names (``source``, ``file_path``, ``daq_device`` ...; the table is
``SENSOR_PARAMS`` of ``planetary_monitor/nodes/param_tables.py``). Both look the kind up in
one table, :data:`SOURCE_TABLE`; a new kind is one :class:`SourceKind` row there (and its
parameters in the node's table). ROS-free: the node only turns the error into its fatal line.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

from planetary_monitor.errors import GearSetError, ProfileError
from planetary_monitor.gearbox.gearset import GearSet, load_gearset
from planetary_monitor.gearbox.kinematics import kinematics
from planetary_monitor.sources.base import SampleSource, SourceError
from planetary_monitor.sources.daq import DAQ_DEVICES, DaqSource, FakeDaq, SoundDeviceDaq
from planetary_monitor.sources.files import FileSource
from planetary_monitor.sources.rig_parts import RigConditions, SpeedProfile, parse_faults

__all__ = [
    'SourceKind',
    'SOURCE_TABLE',
    'SOURCE_KINDS',
    'make_source',
    'source_from_params',
    'fake_daq_tones',
]

#: Harmonics of the mesh frequency the fake DAQ generates: ``(order, amplitude [m/s^2])``.
FAKE_DAQ_HARMONICS = ((1, 1.0), (2, 0.5), (3, 0.25))


# --------------------------------------------------------------------------- the openers
def _open_virtual_rig(**params: Any) -> SampleSource:
    try:
        from planetary_monitor.sources.virtual_rig import VirtualRig  # noqa: PLC0415 - lazy
    except ImportError as exc:
        raise SourceError(
            f'the virtual rig (planetary_monitor.sources.virtual_rig) is not available: {exc}'
        ) from None
    return VirtualRig(**params)


#: The DAQ drivers by name (the names of ``DAQ_DEVICES``).
_DAQ_DEVICE_CLASSES = {'fake': FakeDaq, 'sounddevice': SoundDeviceDaq}


def _open_daq(
    device: Any = 'fake', speed_rpm: float = 0.0, timeout_s: float = 1.0, **params: Any
) -> SampleSource:
    if isinstance(device, str):
        cls = _DAQ_DEVICE_CLASSES.get(device)
        if cls is None:
            raise SourceError(
                f'unknown DAQ device {device!r} (expected one of {", ".join(DAQ_DEVICES)})'
            )
        device = cls(speed_rpm=speed_rpm, **params) if cls is FakeDaq else cls(**params)
    return DaqSource(device, speed_rpm=speed_rpm, timeout_s=timeout_s)


# --------------------------------------------------------------------------- parameters
def _gearset(values: Mapping[str, Any]) -> GearSet:
    try:
        return load_gearset(values['gearset'], tuple(values.get('gearset_overrides', ())))
    except GearSetError as exc:
        raise SourceError(f"invalid parameter 'gearset': {exc}") from None


def _checked_strings(values: Mapping[str, Any], parsers) -> None:
    """Parse the strings before the source is built, so that the error names the parameter."""
    for name, parse in parsers:
        try:
            parse(values[name])
        except ValueError as exc:
            raise ProfileError(f"invalid parameter '{name}': {exc}") from None


def _virtual_rig_keywords(values: Mapping[str, Any], gearset: GearSet | None) -> dict:
    gearset = gearset if gearset is not None else _gearset(values)
    _checked_strings(
        values,
        (
            ('profile', SpeedProfile.parse),
            ('fault', parse_faults),
            ('rig_conditions', RigConditions.parse),
        ),
    )
    return {
        'gearset': gearset,
        'profile': values['profile'],
        'sample_rate_hz': values['sample_rate_hz'],
        'channels': values['channels'],
        'noise_m_s2': values['noise_m_s2'],
        'fault': values['fault'],
        'seed': values['seed'],
        'conditions': values['rig_conditions'],
    }


def _file_keywords(values: Mapping[str, Any], gearset: GearSet | None) -> dict:
    return {
        'path': values['file_path'],
        'sample_rate_hz': values['file_sample_rate_hz'],
        'speed_rpm': values['file_speed_rpm'],
        'channels': values['file_channels'],
        'loop': values['file_loop'],
        'scale': values['file_scale'],
        'variable': values['file_variable'],
    }


def fake_daq_tones(
    gearset: GearSet, speed_rpm: float, sample_rate_hz: float
) -> tuple[tuple[float, float], ...]:
    """The tones of the fake DAQ: the first mesh harmonics below the Nyquist frequency.

    ``f_k = k f_m`` for the orders and amplitudes of :data:`FAKE_DAQ_HARMONICS`, with
    ``f_m`` the mesh frequency of ``gearset`` at ``speed_rpm`` (``gearbox.kinematics``);
    a tone at or above ``sample_rate_hz / 2`` is left out.

    Parameters
    ----------
    gearset : GearSet
        The gear set whose mesh frequency is used.
    speed_rpm : float
        Input speed [rpm]; 0 or less gives no tone.
    sample_rate_hz : float
        Sampling rate of the DAQ [Hz].

    Returns
    -------
    tuple of (float, float)
        ``((frequency_hz, amplitude_m_s2), ...)``.
    """
    if speed_rpm <= 0:
        return ()
    f_m = kinematics(gearset, speed_rpm).mesh_hz
    return tuple((k * f_m, a) for k, a in FAKE_DAQ_HARMONICS if k * f_m < sample_rate_hz / 2)


def _daq_keywords(values: Mapping[str, Any], gearset: GearSet | None) -> dict:
    common = {
        'device': values['daq_device'],
        'speed_rpm': values['daq_speed_rpm'],
        'timeout_s': values['daq_timeout_s'],
        'channels': values['channels'],
        'sample_rate_hz': values['sample_rate_hz'],
    }
    if values['daq_device'] != 'fake':
        return {**common, 'device_name': values['daq_device_name'], 'scale': values['daq_scale']}
    gearset = gearset if gearset is not None else _gearset(values)
    rpm = values['daq_fake_rpm'] or values['daq_speed_rpm']
    return {
        **common,
        'tones': fake_daq_tones(gearset, rpm, values['sample_rate_hz']),
        'noise_m_s2': values['noise_m_s2'],
        'seed': values['seed'],
    }


# --------------------------------------------------------------------------- the table
@dataclass(frozen=True)
class SourceKind:
    """One kind of source: how it opens and how the node's parameters map onto it.

    Attributes
    ----------
    name : str
        The kind, the value of the sensor node's ``source`` parameter.
    open : callable
        ``open(**keywords) -> SampleSource``.
    keywords : callable
        ``keywords(values, gearset) -> dict``: the keywords of ``open`` from the node's flat
        parameter values (``gearset`` is the already loaded gear set or None; the kinds that
        need one load it from the ``gearset`` parameters). Raises an error naming the
        parameter for a value that cannot be used.
    """

    name: str
    open: Callable[..., SampleSource]
    keywords: Callable[[Mapping[str, Any], GearSet | None], dict]


SOURCE_TABLE: dict[str, SourceKind] = {
    kind.name: kind
    for kind in (
        SourceKind('virtual_rig', _open_virtual_rig, _virtual_rig_keywords),
        SourceKind('file', FileSource, _file_keywords),
        SourceKind('daq', _open_daq, _daq_keywords),
    )
}
"""Every kind of source by name: the one dispatch on the kind."""

SOURCE_KINDS = tuple(SOURCE_TABLE)
"""The names of the kinds, in the order the docs list them."""


def _kind(name: str) -> SourceKind:
    try:
        return SOURCE_TABLE[name]
    except (KeyError, TypeError):
        raise SourceError(
            f'unknown source {name!r} (expected one of {", ".join(SOURCE_KINDS)})'
        ) from None


def make_source(kind: str, **params: Any) -> SampleSource:
    """Open a source of a kind from its own keywords.

    Parameters
    ----------
    kind : str
        One of :data:`SOURCE_KINDS`: ``virtual_rig`` (the keywords of
        :class:`~planetary_monitor.sources.virtual_rig.VirtualRig`), ``file`` (those of
        :class:`~planetary_monitor.sources.files.FileSource`) or ``daq`` (``device``:
        ``'fake'``, ``'sounddevice'`` or a :class:`~planetary_monitor.sources.daq.DaqDevice`
        object, ``speed_rpm``, ``timeout_s``; every other keyword goes to the device's
        constructor).
    **params
        The keywords of that kind.

    Returns
    -------
    SampleSource
        The opened source.

    Raises
    ------
    SourceError
        Unknown kind or device, or the source's own error.
    """
    return _kind(kind).open(**params)


def source_from_params(values: Mapping[str, Any], gearset: GearSet | None = None) -> SampleSource:
    """Open the source that the sensor node's parameter values name.

    Parameters
    ----------
    values : mapping
        ``{parameter name: value}`` with the sensor node's parameters (``source`` and the
        parameters of that kind: ``profile``, ``fault``, ``file_path``, ``daq_device`` ...;
        ``gearset`` and ``gearset_overrides`` for the virtual rig and the fake DAQ).
    gearset : GearSet, optional
        The gear set, when the caller has loaded it already (else it is loaded from the
        ``gearset`` parameters when the kind needs it).

    Returns
    -------
    SampleSource
        The source of the kind ``values['source']``, open.

    Raises
    ------
    SourceError
        ``invalid parameter 'gearset': ...`` for a gear set that cannot be loaded;
        ``unknown source ...`` for an unknown kind; ``source KIND: ...`` when the source
        cannot be opened (a missing file, a bad DAQ device ...).
    ProfileError
        ``invalid parameter 'NAME': ...`` for a speed profile, fault or rig conditions
        string that cannot be parsed (checked before anything is opened).
    """
    kind = _kind(values['source'])
    keywords = kind.keywords(values, gearset)
    try:
        return kind.open(**keywords)
    except (SourceError, ValueError, TypeError) as exc:  # GearSetError/ProfileError too
        raise SourceError(f'source {kind.name}: {exc}') from None
