"""The gearbox description that travels with the data (ROS-free).

What was monitored: the gear-set file (its full text, its name and SHA-256), the overrides
applied to it, the vibration channels, the analysed channel and the monitoring parameters
that differ from their defaults. It is one YAML document, published by ``sensor_node`` as a
``std_msgs/msg/String`` on the latched topic ``gearbox/description`` (``transient_local``,
keep-last 1: a late subscriber such as ``planetary-monitor record`` still gets it, in the
manner of ``robot_description``), and stored in every bag the suite writes, both as that
topic and in ``metadata.yaml``'s ``custom_data`` (``planetary_monitor.gearbox_description``).
``analyze-bag BAG`` reads it back and analyses with the bag's own gear set and parameters.

The document (``format`` names the layout; readers refuse a format they do not know)::

    format: planetary_monitor/gearbox_description/1
    gearset:
      name: spectraquest_gfd          # the file's stem (a bundled name where it is one)
      sha256: 9f2c...                 # of the file text below, UTF-8
      overrides: []                   # dotted.key=value, applied after loading
      text: |                         # the gear-set file, verbatim
        schema_version: 1
        ...
    channels: [a1, a2, a3, a4]        # the vibration channels published
    channel: a1                       # the analysed channel ('' = the first)
    pipeline: {window_revs: 16.0}     # monitoring parameters that differ from the defaults
    baseline: {...}                   # optional: the healthy reference compared with
                                      # (a Baseline.to_dict() document), when one was given

The baseline is what the live comparison node was given as ``baseline_file`` (or what
``import --baseline`` stores): a reference measured on the same gearbox in a known-healthy
state, without which a recording that is faulty from its first second cannot be told from a
healthy one by comparison.
"""

from __future__ import annotations

import dataclasses
import hashlib
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from planetary_monitor.errors import DescriptionError, GearSetError
from planetary_monitor.gearbox.gearset import (
    GearSet,
    apply_overrides,
    gearset_from_dict,
    resolve_gearset_path,
    yaml_load,
)

__all__ = [
    'DESCRIPTION_FORMAT',
    'DESCRIPTION_TOPIC',
    'DESCRIPTION_TYPE',
    'CUSTOM_DATA_KEY',
    'DescriptionError',
    'GearboxDescription',
    'non_default_fields',
]

DESCRIPTION_FORMAT = 'planetary_monitor/gearbox_description/1'
DESCRIPTION_TOPIC = 'gearbox/description'
"""Latched topic of the description (relative: it lives in the rig's namespace)."""
DESCRIPTION_TYPE = 'std_msgs/msg/String'
CUSTOM_DATA_KEY = 'planetary_monitor.gearbox_description'
"""Key of the description in a bag's ``metadata.yaml`` ``custom_data``."""


def sha256_text(text: str) -> str:
    """SHA-256 (hex) of a text, UTF-8 encoded."""
    return hashlib.sha256(text.encode('utf-8')).hexdigest()


def non_default_fields(config: Any) -> dict[str, Any]:
    """``{name: value}`` of a dataclass instance's fields that differ from their defaults.

    Parameters
    ----------
    config : dataclass instance
        E.g. a :class:`~planetary_monitor.monitoring.config.PipelineConfig`.

    Returns
    -------
    dict
        The differing fields (tuples as lists, for YAML and JSON).
    """
    out = {}
    for f in dataclasses.fields(config):
        value = getattr(config, f.name)
        default = f.default
        if default is dataclasses.MISSING and f.default_factory is not dataclasses.MISSING:
            default = f.default_factory()
        if value != default:
            out[f.name] = list(value) if isinstance(value, tuple) else value
    return out


@dataclass(frozen=True)
class GearboxDescription:
    """What was monitored (see the module docstring).

    Attributes
    ----------
    gearset_name : str
        The gear-set file's stem.
    gearset_text : str
        The gear-set file, verbatim.
    overrides : tuple of str
        ``dotted.key=value`` overrides applied after loading.
    channels : tuple of str
        Vibration channel names published (empty: unknown).
    channel : str
        The analysed channel ('' = the first).
    pipeline : mapping
        Monitoring parameters that differ from the defaults.
    baseline : mapping or None
        The healthy reference compared with (``Baseline.to_dict()``), or None.
    """

    gearset_name: str
    gearset_text: str
    overrides: tuple[str, ...] = ()
    channels: tuple[str, ...] = ()
    channel: str = ''
    pipeline: Mapping[str, Any] = field(default_factory=dict)
    baseline: Mapping[str, Any] | None = None

    # ------------------------------------------------------------------ making
    @classmethod
    def for_gearset(
        cls,
        name_or_path: str | Path,
        overrides: Iterable[str] = (),
        *,
        channels: Iterable[str] = (),
        channel: str = '',
        pipeline: Mapping[str, Any] | None = None,
        baseline: Mapping[str, Any] | None = None,
    ) -> GearboxDescription:
        """The description of a gear-set file (a path or a bundled name).

        Parameters
        ----------
        name_or_path : str or Path
            A gear-set YAML path or the name of a bundled one (``config/gearsets``).
        overrides : iterable of str, optional
            ``dotted.key=value`` overrides applied after loading.
        channels : iterable of str, optional
            Vibration channel names published.
        channel : str, optional
            The analysed channel ('' = the first).
        pipeline : mapping, optional
            Monitoring parameters that differ from the defaults
            (:func:`non_default_fields`).
        baseline : mapping, optional
            The healthy reference (``Baseline.to_dict()``).

        Returns
        -------
        GearboxDescription
            The description, the file's text stored verbatim.

        Raises
        ------
        GearSetError
            the file does not exist or cannot be read.
        """
        path = resolve_gearset_path(name_or_path)
        try:
            text = path.read_text(encoding='utf-8')
        except (OSError, UnicodeDecodeError) as exc:
            raise GearSetError(str(path), '', f'cannot read: {exc}') from None
        return cls(
            gearset_name=path.stem,
            gearset_text=text,
            overrides=tuple(overrides),
            channels=tuple(channels),
            channel=channel,
            pipeline=dict(pipeline or {}),
            baseline=None if baseline is None else dict(baseline),
        )

    @classmethod
    def for_loaded(cls, gearset: GearSet, **kwargs: Any) -> GearboxDescription:
        """The description of a gear set loaded from a file (``load_gearset``).

        Parameters
        ----------
        gearset : GearSet
            The loaded gear set (its ``source`` file and ``overrides``).
        **kwargs
            ``channels``, ``channel``, ``pipeline``, ``baseline`` as for
            :meth:`for_gearset`.

        Returns
        -------
        GearboxDescription
            The description.

        Raises
        ------
        GearSetError
            The source file cannot be read any more.
        """
        return cls.for_gearset(gearset.source, gearset.overrides, **kwargs)

    # ------------------------------------------------------------------ properties
    @property
    def gearset_sha256(self) -> str:
        """SHA-256 of :attr:`gearset_text` (hex)."""
        return sha256_text(self.gearset_text)

    @property
    def fingerprint(self) -> str:
        """Identifies the gear set as analysed: file hash plus overrides."""
        if not self.overrides:
            return self.gearset_sha256
        return sha256_text(self.gearset_sha256 + '\n' + '\n'.join(self.overrides))

    def label(self) -> str:
        """``name (sha256 1234abcd[, N overrides])`` for messages."""
        extra = f', {len(self.overrides)} override(s)' if self.overrides else ''
        return f'{self.gearset_name} (sha256 {self.gearset_sha256[:12]}{extra})'

    def gearset(self) -> GearSet:
        """The gear set, rebuilt from the stored text and overrides (no file is read).

        Raises
        ------
        DescriptionError
            the stored text is not a valid gear set.
        """
        source = f'{self.gearset_name} (stored in the bag)'
        try:
            raw = yaml_load(self.gearset_text)
            if not isinstance(raw, dict):
                raise GearSetError(source, '', 'expected a mapping at the top level')
            if self.overrides:
                raw = apply_overrides(raw, self.overrides, source)
            return gearset_from_dict(raw, source, self.overrides)
        except (GearSetError, yaml.YAMLError, ValueError, TypeError) as exc:
            raise DescriptionError(f'the stored gear set is not valid: {exc}') from None

    # ------------------------------------------------------------------ text
    def to_yaml(self) -> str:
        """The YAML document (the ``data`` of the ``std_msgs/String`` message)."""
        doc = {
            'format': DESCRIPTION_FORMAT,
            'gearset': {
                'name': self.gearset_name,
                'sha256': self.gearset_sha256,
                'overrides': list(self.overrides),
                'text': self.gearset_text,
            },
            'channels': list(self.channels),
            'channel': self.channel,
            'pipeline': dict(self.pipeline),
        }
        if self.baseline is not None:
            doc['baseline'] = dict(self.baseline)
        return yaml.dump(doc, Dumper=_Dumper, sort_keys=False, allow_unicode=True, width=99)

    @classmethod
    def from_yaml(cls, text: str, where: str = 'gearbox description') -> GearboxDescription:
        """Parse a document written by :meth:`to_yaml`.

        Parameters
        ----------
        text : str
            The YAML document.
        where : str, optional
            Where it came from, for the error message (e.g. ``'<bag>: custom_data'``).

        Returns
        -------
        GearboxDescription
            The description.

        Raises
        ------
        DescriptionError
            one line naming the problem (not YAML, unknown format, a
            missing key, a gear-set text whose hash does not match).
        """
        try:
            doc = yaml.safe_load(text)
        except yaml.YAMLError as exc:
            raise DescriptionError(f'{where}: not valid YAML ({exc})'.replace('\n', ' ')) from None
        if not isinstance(doc, dict):
            raise DescriptionError(f'{where}: expected a YAML mapping')
        if doc.get('format') != DESCRIPTION_FORMAT:
            raise DescriptionError(
                f'{where}: unknown format {doc.get("format")!r} (expected {DESCRIPTION_FORMAT})'
            )
        gs = doc.get('gearset')
        if not isinstance(gs, dict) or not isinstance(gs.get('text'), str):
            raise DescriptionError(f'{where}: no gearset.text')
        desc = cls(
            gearset_name=str(gs.get('name', '')),
            gearset_text=gs['text'],
            overrides=tuple(str(o) for o in gs.get('overrides') or ()),
            channels=tuple(str(c) for c in doc.get('channels') or ()),
            channel=str(doc.get('channel') or ''),
            pipeline=dict(doc.get('pipeline') or {}),
            baseline=doc.get('baseline'),
        )
        if desc.baseline is not None and not isinstance(desc.baseline, dict):
            raise DescriptionError(f'{where}: baseline is not a mapping')
        if gs.get('sha256') and gs['sha256'] != desc.gearset_sha256:
            raise DescriptionError(
                f'{where}: gearset.sha256 {gs["sha256"][:12]}... does not match the stored '
                f'text ({desc.gearset_sha256[:12]}...): the description was altered'
            )
        return desc


class _Dumper(yaml.SafeDumper):
    """Multi-line strings (the gear-set text) as YAML literal blocks."""


def _str_representer(dumper: yaml.SafeDumper, value: str):
    style = '|' if '\n' in value else None
    return dumper.represent_scalar('tag:yaml.org,2002:str', value, style=style)


_Dumper.add_representer(str, _str_representer)
