"""The condition-indicator trend: one record per analysis window (ROS-free).

The comparison node publishes :func:`trend_status` of every window on ``gearbox/indicators``
(a ``diagnostic_msgs/DiagnosticArray`` with one status, see docs/wire_format.md), and
``analyze-bag`` tabulates and plots the same records, so a trend seen live and one computed
offline are the same numbers.

The record is a :class:`~planetary_monitor.status.CheckStatus` named
``[<namespace>/]planetary_monitor: indicators`` (level OK; the message gives the window span)
whose values are, in this order (:data:`TREND_KEYS` for the window-level ones, then per
shaft):

- ``window_start_s``, ``window_end_s`` (sample stamps), ``speed_rpm``;
- ``rms`` [signal units], ``kurtosis``, ``crest_factor``, ``velocity_rms_mm_s`` [mm/s];
- ``envelope_sun``, ``envelope_planet``, ``envelope_ring``: envelope-spectrum modulation
  depth at each member's fault frequency;
- per shaft ``s`` in ``sun``, ``planet1..N``, ``ring`` (``pinion``, ``gear`` on a fixed-axis
  pair): ``s_fm0``, ``s_fm4``, and, once the
  baseline is learned, ``s_na4`` and ``s_nb4`` (normalised by the baseline's residual and
  envelope variances: NA4*, NB4*);
- once the baseline is learned, on a planetary set, the gear condition's fault-lattice
  rises over the baseline [dB] (:data:`LATTICE_TREND_KEYS`): each member's own lines and
  the sun's comb on the planet-pass lattice, which the gear condition grades.

A key is left out when the window does not have it (e.g. no synchronous average at a very
low speed). Values are numbers, so PlotJuggler's diagnostic parser plots each as a series.
"""

from __future__ import annotations

import math

from planetary_monitor.monitoring.config import PipelineConfig, check_name
from planetary_monitor.status import CheckStatus, Level

__all__ = ['TREND_NAME', 'TREND_KEYS', 'LATTICE_TREND_KEYS', 'trend_values', 'trend_status']

TREND_NAME = 'indicators'
#: Window-level keys of the trend record, in order.
TREND_KEYS = (
    'rms',
    'kurtosis',
    'crest_factor',
    'velocity_rms_mm_s',
    'envelope_sun',
    'envelope_planet',
    'envelope_ring',
)
_SHAFT_KEYS = ('fm0', 'fm4')
#: The gear condition's fault-lattice rises in the trend record [dB], last, in this order:
#: first the finer members' own lines (planet, sun: the localisation evidence), then the two
#: statistics the gear condition grades (``lattice ring``, ``lattice sun comb``).
LATTICE_TREND_KEYS = (
    'planet_lattice_rise_db',
    'sun_lattice_rise_db',
    'ring_lattice_rise_db',
    'sun_comb_rise_db',
)


def trend_values(result) -> dict[str, float]:
    """The trend record of one analysis window, as an ordered dict of numbers.

    Parameters
    ----------
    result : WindowResult
        One analysed window (:class:`~planetary_monitor.monitoring.pipeline.WindowResult`).

    Returns
    -------
    dict of str to float
        ``window_start_s``, ``window_end_s`` [s], ``speed_rpm`` [rev/min], the window
        indicators of ``TREND_KEYS``, and per shaft of the time-synchronous average its
        ``fm0``, ``fm4`` and (from the gear-condition status) ``na4``, ``nb4`` (see the
        module docstring).
    """
    ind = result.indicators
    out: dict[str, float] = {
        'window_start_s': float(result.start_s),
        'window_end_s': float(result.end_s),
        'speed_rpm': float(result.speed_rpm),
    }
    for key in TREND_KEYS:
        if key in ind:
            out[key] = float(ind[key])
    shafts = sorted(
        {k.split('_')[1] for k in ind if k.startswith('tsa_') and k.endswith('_fm0')},
        key=lambda s: (s != 'sun', s == 'ring', s),
    )
    gear = {}
    for s in result.statuses:
        if s.name.endswith(check_name('gear condition')):
            gear = s.values_dict()
    for shaft in shafts:
        for key in _SHAFT_KEYS:
            out[f'{shaft}_{key}'] = float(ind[f'tsa_{shaft}_{key}'])
        for key in ('na4', 'nb4'):
            value = gear.get(f'{shaft}_{key}')
            if value is not None:
                out[f'{shaft}_{key}'] = float(value)
    for key in LATTICE_TREND_KEYS:
        value = gear.get(key)
        if value is not None:
            out[key] = float(value)
    return out


def trend_status(result, config: PipelineConfig) -> CheckStatus:
    """The trend record of a window as the status published on ``gearbox/indicators``.

    Parameters
    ----------
    result : WindowResult
        One analysed window.
    config : PipelineConfig
        The pipeline's parameters (its ``namespace`` and ``hardware_id`` name the status).

    Returns
    -------
    CheckStatus
        Level OK, the window span and speed as message, :func:`trend_values` as key/values
        (the window stamps to the microsecond, the other numbers to six significant digits).
    """
    values: dict[str, object] = dict(trend_values(result))
    for key in ('window_start_s', 'window_end_s'):
        # stamps on the ROS clock (~1.8e9 s) need more than format_value's six digits
        values[key] = f'{values[key]:.6f}'
    span = f'{result.start_s:.3f}-{result.end_s:.3f} s'
    speed = '' if math.isnan(result.speed_rpm) else f' at {result.speed_rpm:.0f} rpm'
    return CheckStatus.make(
        check_name(TREND_NAME, config.namespace),
        Level.OK,
        f'window {span}{speed}',
        config.hardware_id,
        values,
    )
