"""CSV and JSON export of the gear-model analyses (:mod:`planetary_monitor.gearbox.analyses`):
the files the ``simulate``, ``sweep``, ``study`` and ``bifurcation`` subcommands write.
Computing stays in analyses; this module only lays results out as rows and documents.
"""

from __future__ import annotations

import csv
from collections.abc import Iterable, Sequence
from pathlib import Path

import numpy as np

from planetary_monitor.gearbox.analyses import (
    MESHES,
    BifurcationResult,
    StudyResult,
    TimeResponse,
    meshes_of,
    model_info,
)
from planetary_monitor.gearbox.sweep import SweepResult

__all__ = [
    'write_csv',
    'sweep_document',
    'sweep_header',
    'sweep_rows',
    'SWEEP_HEADER',
    'STUDY_HEADER',
    'study_header',
    'study_rows',
    'BIFURCATION_HEADER',
    'bifurcation_rows',
    'time_response_header',
    'time_response_rows',
    'write_time_response_csv',
]


def write_csv(path: str | Path, header: Sequence[str], rows: Iterable[Sequence]) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open('w', newline='') as fh:
        w = csv.writer(fh)
        w.writerow(header)
        for r in rows:
            w.writerow(
                ['' if v is None else (f'{v:.10g}' if isinstance(v, float) else v) for v in r]
            )
    return path


def sweep_document(result: SweepResult, model, speeds_rpm=None) -> dict:
    """The CLI JSON of a sweep: SweepResult.to_dict() (points, jumps, impact_regions,
    settings) plus the model identity and the speed grid."""
    doc = result.to_dict()
    out = {
        **model_info(model),
        'planet': int(doc['settings'].get('planet', 0)) + 1,
        'points': doc['points'],
        'jumps': doc['jumps'],
        'impact_regions': doc['impact_regions'],
        'settings': doc['settings'],
    }
    if speeds_rpm is not None:
        out['speeds_rpm'] = [float(s) for s in speeds_rpm]
    return out


def sweep_header(meshes: Sequence[str] = MESHES) -> list[str]:
    """CSV header of :func:`sweep_rows` for the given mesh groups."""
    return ['speed_rpm', 'direction', 'period'] + [
        f'{m}_{k}' for m in meshes for k in ('max', 'min', 'impact')
    ]


SWEEP_HEADER = sweep_header()


def sweep_rows(result: SweepResult, prefix: Sequence = ()):
    """CSV rows (see :func:`sweep_header`): up branch then down branch, ascending speed."""
    for d in ('up', 'down'):
        for p in result.branch(d):
            yield [*prefix, float(p.speed_rpm), d, p.period] + [
                p.meshes[m][k] for m in p.meshes for k in ('max', 'min', 'impact')
            ]


STUDY_HEADER = ['case', 'label'] + SWEEP_HEADER


BIFURCATION_HEADER = ['speed_rpm', 'direction', 'period', 'mesh', 'X_poincare']


def study_header(study: StudyResult) -> list[str]:
    """CSV header of :func:`study_rows`: case index and label, then the sweep columns."""
    return ['case', 'label'] + sweep_header(meshes_of(study.models[0]))


def study_rows(study: StudyResult):
    """One :func:`sweep_rows` block per case, prefixed with (case index, label)."""
    for i, (c, r) in enumerate(zip(study.cases, study.results)):
        yield from sweep_rows(r, (i, c.label))


def bifurcation_rows(result: BifurcationResult):
    """(speed_rpm, direction, period, mesh, X_poincare), one row per Poincare point."""
    for p in result.points:
        for m in p.meshes:
            for x in p.poincare[m]:
                yield [p.speed_rpm, p.direction, p.period, m, float(x)]


def time_response_header(resp: TimeResponse) -> list[str]:
    """time_s, phase_cycles, then X and dX/dtau of every planet's meshes."""
    cols = ['time_s', 'phase_cycles']
    for m in meshes_of(resp.model):
        for i in range(len(resp.model.mesh_groups[m])):
            cols += [f'{m}{i + 1}_X', f'{m}{i + 1}_dX_dtau']
    return cols


def time_response_rows(resp: TimeResponse):
    """Rows of :func:`time_response_header`: X = (delta - e) / b_c and dX/dtau =
    (delta' - e') / (b_c omega_n) of every planet's meshes over the kept window."""
    st = resp.steady
    model = resp.model
    b_c = model.length_scale_m
    sp = model.springs(st.q, st.v, st.phase_cycles, resp.speed_rpm)
    cols = [st.time_s, st.phase_cycles]
    for m in meshes_of(model):
        for j in model.mesh_groups[m]:
            cols += [sp['x'][j] / b_c, sp['xdot'][j] / (b_c * model.omega_n)]
    return zip(*[np.asarray(c, dtype=float).tolist() for c in cols])


def write_time_response_csv(resp: TimeResponse, path: str | Path) -> Path:
    """``simulate.csv``: :func:`time_response_rows` under :func:`time_response_header`."""
    return write_csv(path, time_response_header(resp), time_response_rows(resp))
