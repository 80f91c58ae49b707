"""The fleet tables: ``windows.parquet``, ``bags.parquet`` and ``summary.json`` (ROS-free).

``windows.parquet`` has one row per bag x analysis window x check:

========================  ====================================================================
column                    content
========================  ====================================================================
``bag``                   the bag's path as given
``gearbox``               name of the gear set the bag was analysed with
``hardware_id``           ``hardware_id`` of the status (the monitored unit)
``window_start``          window start, UTC timestamp (bag time, microseconds)
``window_end``            window end, UTC timestamp
``speed_rpm``             input speed over the window [rpm] (null when unknown)
``axis``                  ``hz`` (Welch spectrum) or ``order`` (order-tracked spectrum)
``check``                 short check name, e.g. ``sideband fault``
``level``                 ``OK``, ``WARN``, ``ERROR`` or ``STALE``
``message``               the status message
``values``                the status key/values (map of strings, as on ``/diagnostics``)
indicator columns         the window's indicators (float64, e.g. ``rms``, ``sideband_sun``)
========================  ====================================================================

The window checks (speed consistency, mesh family, sideband fault, vibration level, data
quality) come from the window; the input staleness checks (of topics the bag has) from the
1 Hz timeline at the window end, exactly the statuses ``analyze-bag`` takes its verdict
from. Tables are written part by part (one file per bag, merged at the end) so that the
client's memory does not grow with the archive.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq

from planetary_monitor.monitoring.offline import OfflineResult
from planetary_monitor.monitoring.pipeline import CHECK_NAMES

__all__ = [
    'BASE_COLUMNS',
    'short_check',
    'windows_table',
    'merge_parts',
    'bags_table',
    'write_json',
]

_TS = pa.timestamp('us', tz='UTC')
BASE_SCHEMA = pa.schema(
    [
        ('bag', pa.string()),
        ('gearbox', pa.string()),
        ('hardware_id', pa.string()),
        ('window_start', _TS),
        ('window_end', _TS),
        ('speed_rpm', pa.float64()),
        ('axis', pa.string()),
        ('check', pa.string()),
        ('level', pa.string()),
        ('message', pa.string()),
        ('values', pa.map_(pa.string(), pa.string())),
    ]
)
BASE_COLUMNS = tuple(BASE_SCHEMA.names)


def short_check(name: str) -> str:
    """A status name without its node prefix.

    ``'rig2/planetary_monitor: sideband fault'`` -> ``'sideband fault'``.

    Parameters
    ----------
    name : str
        A ``DiagnosticStatus.name``.

    Returns
    -------
    str
        The part after the first ``': '`` (the whole name without one).
    """
    return name.split(': ', 1)[1] if ': ' in name else name


def _us(t_s: float) -> int:
    return int(round(t_s * 1e6))


def _finite(v) -> float | None:
    return float(v) if isinstance(v, (int, float)) and math.isfinite(v) else None


def windows_table(result: OfflineResult, bag: str) -> pa.Table:
    """One row per window x check of one analysed bag (see the module docstring).

    Parameters
    ----------
    result : OfflineResult
        The bag's analysis.
    bag : str
        The bag's path, stored in every row.

    Returns
    -------
    pyarrow.Table
        :data:`BASE_SCHEMA` (times in us since the epoch) plus one float64 column per
        indicator (null where not finite or not computed).
    """
    cols: dict[str, list] = {name: [] for name in BASE_COLUMNS}
    indicator_names: list[str] = []
    for w, _ in result.window_statuses():
        for key in w.indicators:
            if key not in indicator_names and key not in cols:
                indicator_names.append(key)
    ind: dict[str, list] = {k: [] for k in indicator_names}
    for w, statuses in result.window_statuses():
        for s in statuses:
            cols['bag'].append(bag)
            cols['gearbox'].append(result.gearset.name)
            cols['hardware_id'].append(s.hardware_id)
            cols['window_start'].append(_us(w.start_s))
            cols['window_end'].append(_us(w.end_s))
            cols['speed_rpm'].append(_finite(w.speed_rpm))
            cols['axis'].append(w.axis)
            cols['check'].append(short_check(s.name))
            cols['level'].append(s.level.name)
            cols['message'].append(s.message)
            cols['values'].append(list(s.values))
            for k in indicator_names:
                ind[k].append(_finite(w.indicators.get(k)))
    arrays = [pa.array(cols[f.name], type=f.type) for f in BASE_SCHEMA]
    fields = list(BASE_SCHEMA)
    for k in indicator_names:
        arrays.append(pa.array(ind[k], type=pa.float64()))
        fields.append(pa.field(k, pa.float64()))
    return pa.Table.from_arrays(arrays, schema=pa.schema(fields))


def merge_parts(parts: Iterable[Path], out: Path) -> int:
    """Concatenate per-bag Parquet files into ``out`` under one schema.

    Indicator columns a bag lacks are null; one part is read at a time, so memory does not
    grow with the fleet.

    Parameters
    ----------
    parts : iterable of Path
        The per-bag ``windows_table`` files.
    out : Path
        The merged file (zstd-compressed Parquet).

    Returns
    -------
    int
        The rows written.
    """
    parts = list(parts)
    schemas = [pq.read_schema(p) for p in parts]
    if schemas:
        schema = pa.unify_schemas([BASE_SCHEMA, *schemas])
    else:
        schema = BASE_SCHEMA
    rows = 0
    with pq.ParquetWriter(out, schema, compression='zstd') as writer:
        for p in parts:
            table = pq.read_table(p)
            for name in schema.names:
                if name not in table.column_names:
                    table = table.append_column(
                        schema.field(name), pa.nulls(table.num_rows, schema.field(name).type)
                    )
            writer.write_table(table.select(schema.names).cast(schema))
            rows += table.num_rows
    return rows


def bags_table(rows: list[dict]) -> pa.Table:
    """One row per bag: identity, span, worst levels, figures folder, error.

    Parameters
    ----------
    rows : list of dict
        Per bag: ``bag``, ``label``, ``gearbox``, ``hardware_id``, ``start``/``end`` [s],
        ``windows``, ``worst_level``, ``decode_errors``, ``baseline``, ``figures``,
        ``elapsed_s`` [s], ``warning``, ``error`` and ``all_checks`` (check -> worst
        level, None where not evaluated).

    Returns
    -------
    pyarrow.Table
        Those columns (times as timestamps) plus one string column per check.
    """
    fields = [
        ('bag', pa.string()),
        ('label', pa.string()),
        ('gearbox', pa.string()),
        ('hardware_id', pa.string()),
        ('start', _TS),
        ('end', _TS),
        ('windows', pa.int64()),
        ('worst_level', pa.string()),
        ('decode_errors', pa.int64()),
        ('baseline', pa.string()),
        ('figures', pa.string()),
        ('elapsed_s', pa.float64()),
        ('warning', pa.string()),
        ('error', pa.string()),
    ]
    checks = [(name, pa.string()) for name in CHECK_NAMES]
    schema = pa.schema(fields + checks)
    data = {name: [] for name in schema.names}
    for row in rows:
        for name, _ in fields:
            v = row.get(name)
            if name in ('start', 'end') and v is not None:
                v = _us(v)
            data[name].append(v)
        for name in CHECK_NAMES:
            data[name].append(row.get('all_checks', {}).get(name))
    return pa.Table.from_pydict(data, schema=schema)


def write_json(path: Path, document: dict) -> None:
    """Write ``document`` as indented JSON (strict: NaN and inf are an error).

    Parameters
    ----------
    path : Path
        The file to write.
    document : dict
        JSON-serialisable data.

    Raises
    ------
    ValueError
        For a non-finite float in ``document``.
    """
    path.write_text(json.dumps(document, indent=2, allow_nan=False) + '\n')
