"""The spectral-comparison node's core besides the pipeline (ROS-free).

- :func:`rig_identity`: a node namespace -> the status-name prefix and default hardware id
  that tell several gearboxes on one graph apart;
- :func:`config_from_params`: the node's flat parameter values -> the pipeline's
  :class:`~planetary_monitor.monitoring.config.PipelineConfig`;
- :func:`changed_config`: a run-time parameter change applied to a config (validated);
- :func:`analysis_description`: what the node adds to the gearbox description;
- :class:`LevelChanges`: the status level changes worth a log line.

Every field of :class:`PipelineConfig` but :data:`NODE_SET_FIELDS` is a parameter of the
node (``COMPARISON_PARAMS`` of ``planetary_monitor/nodes/param_tables.py``).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable, Mapping
from typing import Any

from planetary_monitor.io.description import non_default_fields
from planetary_monitor.monitoring.baseline import Baseline
from planetary_monitor.monitoring.config import PipelineConfig
from planetary_monitor.status import CheckStatus, Level

__all__ = [
    'DEFAULT_HARDWARE_ID',
    'NODE_SET_FIELDS',
    'CONFIG_PARAMS',
    'rig_identity',
    'config_from_params',
    'changed_config',
    'analysis_description',
    'LevelChanges',
]

DEFAULT_HARDWARE_ID = 'planetary_gearbox'
"""``hardware_id`` of a gearbox monitored at the root namespace."""

NODE_SET_FIELDS = frozenset({'namespace'})
"""PipelineConfig fields the node sets itself, not parameters: ``namespace`` is the node's."""

CONFIG_PARAMS = frozenset(PipelineConfig.field_names()) - NODE_SET_FIELDS
"""The node parameters that are PipelineConfig fields."""

_IDENTITY_FIELDS = frozenset({'namespace', 'hardware_id'})


def rig_identity(namespace: str) -> tuple[str, str]:
    """The identity of the gearbox a node in ``namespace`` monitors.

    Parameters
    ----------
    namespace : str
        The node's namespace (``/rig2``; ``/`` at the root).

    Returns
    -------
    tuple of str
        (namespace for the status names, default ``hardware_id``): ``/rig2`` ->
        ``('rig2', 'rig2')``; the root namespace -> ``('', 'planetary_gearbox')``.
    """
    ns = namespace.strip('/')
    return ns, ns or DEFAULT_HARDWARE_ID


def config_from_params(
    values: Mapping[str, Any], namespace: str, hardware_id_given: bool = True
) -> PipelineConfig:
    """The pipeline configuration of the node's parameter values.

    Parameters
    ----------
    values : mapping
        ``{parameter name: value}``, with every name of :data:`CONFIG_PARAMS` (other names
        are ignored).
    namespace : str
        The node's namespace: the prefix of the status names, and the ``hardware_id`` when
        none is given (:func:`rig_identity`).
    hardware_id_given : bool, optional
        Whether ``hardware_id`` was set explicitly (a parameter override); when not, or when
        it is ``''``, the namespace's default is used.

    Returns
    -------
    PipelineConfig
        The validated configuration.

    Raises
    ------
    PipelineConfigError
        The values do not make sense together (the message lists each problem).
    """
    fields = {k: values[k] for k in CONFIG_PARAMS}
    status_namespace, default_hardware_id = rig_identity(namespace)
    if not fields['hardware_id'] or not hardware_id_given:
        fields['hardware_id'] = default_hardware_id  # several rigs: the namespace
    fields['namespace'] = status_namespace  # status names 'rig2/planetary_monitor: ...'
    return PipelineConfig(**fields)


def changed_config(config: PipelineConfig, changes: Mapping[str, Any]) -> PipelineConfig:
    """``config`` with the run-time parameter changes that are config fields applied.

    Parameters
    ----------
    config : PipelineConfig
        The configuration in use.
    changes : mapping
        ``{parameter name: new value}`` (the names that are not config fields are ignored).

    Returns
    -------
    PipelineConfig
        The new configuration (``config`` itself when no field changes).

    Raises
    ------
    PipelineConfigError
        The new values do not make sense (the change must be refused).
    """
    fields = {k: v for k, v in changes.items() if k in CONFIG_PARAMS}
    return dataclasses.replace(config, **fields) if fields else config


def analysis_description(
    config: PipelineConfig, baseline: Baseline | None = None
) -> dict[str, Any]:
    """What the comparison node adds to the gearbox description
    (:mod:`planetary_monitor.io.description`).

    Parameters
    ----------
    config : PipelineConfig
        The node's configuration.
    baseline : Baseline, optional
        The baseline given to the node (``baseline_file``); a learned one is not described.

    Returns
    -------
    dict
        ``channel`` (the analysed channel), ``pipeline`` (the monitoring parameters that
        differ from the defaults, identity and channel left out) and, with a baseline,
        ``baseline`` (:meth:`Baseline.to_dict`).
    """
    changed = non_default_fields(config)
    out: dict[str, Any] = {
        'channel': config.channel,
        'pipeline': {k: v for k, v in changed.items() if k not in _IDENTITY_FIELDS | {'channel'}},
    }
    if baseline is not None:
        out['baseline'] = baseline.to_dict()
    return out


class LevelChanges:
    """The level changes of the statuses worth a log line.

    A status's first level is not news when it is OK or STALE (the node just started); every
    later change is.
    """

    def __init__(self):
        self._levels: dict[str, Level] = {}

    def __call__(self, statuses: Iterable[CheckStatus]) -> list[tuple[Level, str]]:
        """The changes since the last call.

        Parameters
        ----------
        statuses : iterable of CheckStatus
            The statuses just published.

        Returns
        -------
        list of (Level, str)
            ``(new level, 'NAME: LEVEL: message')`` per status whose level changed.
        """
        out = []
        for s in statuses:
            old = self._levels.get(s.name)
            if old == s.level:
                continue
            self._levels[s.name] = s.level
            if old is None and s.level in (Level.OK, Level.STALE):
                continue
            out.append((s.level, f'{s.name}: {s.level.name}: {s.message}'))
        return out
