"""What every task of a fleet run shares (ROS-free, light: no pyarrow, no Dask)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

__all__ = ['DEFAULT_GEARSET', 'FleetSettings']

#: Gear set of a bag that carries none (as ``analyze-bag BAG`` without GEARSET).
DEFAULT_GEARSET = 'dong2021'


@dataclass(frozen=True)
class FleetSettings:
    """What every task of one fleet run shares (pickled to the workers).

    Attributes
    ----------
    gearset
        gear set (bundled name or file) replacing the one each bag carries, as
        ``analyze-bag BAG GEARSET``; None: the bag's, else :data:`DEFAULT_GEARSET`.
    overrides
        ``--set key=value`` gear-set overrides.
    params
        pipeline parameters (``--param``), typed, applied over the bag's own.
    baseline
        a baseline file applied to every bag (``--baseline``).
    baselines
        a folder of baseline files, ``<hardware_id>.json`` or, failing that,
        ``<gear set name>.json`` per bag (``--baselines``); a bag with neither uses the
        baseline stored in it, else learns one as ``analyze-bag`` does.
    joint
        joint name of the input speed.
    figures
        write each bag's figures and report.
    """

    gearset: str | None = None
    overrides: tuple[str, ...] = ()
    params: tuple[tuple[str, Any], ...] = ()
    baseline: str | None = None
    baselines: str | None = None
    joint: str = 'input_shaft'
    figures: bool = True
