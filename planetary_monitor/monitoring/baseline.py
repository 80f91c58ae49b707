"""The healthy baseline: median indicators per speed bin, learned on line or loaded (ROS-free).

A :class:`Baseline` holds, per speed bin of ``bin_rpm`` (bin ``round(speed / bin_rpm)``), the
median over ``windows`` healthy analysis windows of the indicators the baseline checks compare
with: ``rms`` (window RMS, signal units), ``mesh_h<h>`` (share of the window mean square in
mesh harmonic h) and ``sideband_*`` (shares in the sideband lines). It is learned by the
pipeline from the first quasi-steady, good-quality windows in each bin, or loaded from a JSON
file written by :meth:`Baseline.save` (a loaded baseline is frozen: never extended).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from planetary_monitor.errors import BaselineError

__all__ = ['Baseline', 'BaselineError']

_BASELINE_KEYS = ('rms', 'kurtosis', 'crest_factor', 'velocity_rms_mm_s')
#: Indicator families learned: line-energy shares, envelope modulation depths, TSA indicators.
_BASELINE_PREFIXES = ('sideband_', 'mesh_h', 'envelope_', 'tsa_')


@dataclass
class _BinStats:
    samples: list = field(default_factory=list)  # per learned window: dict of indicators
    learned: bool = False
    median: dict = field(default_factory=dict)


class Baseline:
    """Healthy reference per speed bin: median RMS and line-energy shares.

    Parameters
    ----------
    bin_rpm : float
        Width of a speed bin [rpm].
    windows : int
        Healthy windows learned per bin before its medians are used.
    gearset_name : str
        The gear set it was learned on (checked against the pipeline's).
    frozen : bool
        A frozen (loaded) baseline is never extended.
    """

    VERSION = 1

    def __init__(self, bin_rpm: float, windows: int, gearset_name: str = '', frozen: bool = False):
        self.bin_rpm = float(bin_rpm)
        self.windows = int(windows)
        self.gearset_name = gearset_name
        self.frozen = frozen  # a loaded baseline is not extended
        self.bins: dict[int, _BinStats] = {}

    def bin_of(self, speed_rpm: float) -> int:
        """Index of the bin of ``speed_rpm`` [rpm]: ``round(speed_rpm / bin_rpm)``."""
        return int(round(speed_rpm / self.bin_rpm))

    def _home(self, speed_rpm: float, learned: bool) -> int:
        """The bin a speed belongs to: its own, unless its own bin has no entry (learned, or
        started when ``learned`` is False) and the neighbouring bin on its side has one and
        lies within 0.75 bin widths -- so a machine whose speed jitters across a bin edge
        learns and finds one bin instead of half-filling two."""
        own = self.bin_of(speed_rpm)

        def usable(i: int) -> bool:
            b = self.bins.get(i)
            return b is not None and (b.learned or (not learned and bool(b.samples)))

        if usable(own):
            return own
        side = own + (1 if speed_rpm > own * self.bin_rpm else -1)
        if usable(side) and abs(speed_rpm - side * self.bin_rpm) <= 0.75 * self.bin_rpm:
            return side
        return own

    def lookup(self, speed_rpm: float) -> dict | None:
        """The learned medians for this speed's bin (None while learning / unknown)."""
        b = self.bins.get(self._home(speed_rpm, learned=True))
        return b.median if b is not None and b.learned else None

    def progress(self, speed_rpm: float) -> int:
        """Windows learned so far in the bin of ``speed_rpm``."""
        b = self.bins.get(self._home(speed_rpm, learned=False))
        return len(b.samples) if b is not None else 0

    def entry(self, speed_rpm: float, steady: bool, spread_rpm: float) -> tuple[dict | None, str]:
        """The baseline medians a window at ``speed_rpm`` is compared with, or None and why.

        Only a quasi-steady window (``steady``: its speed spread ``spread_rpm`` within half a
        bin) is compared: a window across a speed step or on a ramp mixes operating points
        that no single-speed baseline describes.
        """
        if not steady:
            return None, (
                f'speed changing ({spread_rpm:.0f} rpm spread in the window): '
                f'baseline comparison paused'
            )
        base = self.lookup(speed_rpm)
        if base is not None:
            return base, ''
        if self.frozen:
            return None, f'no baseline for {speed_rpm:.0f} rpm in the baseline file'
        return None, (
            f'learning baseline at {speed_rpm:.0f} rpm '
            f'({self.progress(speed_rpm)}/{self.windows} windows)'
        )

    def learn(self, speed_rpm: float, values: dict) -> None:
        """Add one healthy window's indicators to its bin (until the bin is complete)."""
        if self.frozen:
            return
        home = self._home(speed_rpm, learned=False)
        b = self.bins.setdefault(home, _BinStats())
        if b.learned:
            return
        b.samples.append(
            {
                k: float(v)
                for k, v in values.items()
                if k in _BASELINE_KEYS or k.startswith(_BASELINE_PREFIXES)
            }
        )
        if len(b.samples) >= self.windows:
            keys = set.intersection(*(set(s) for s in b.samples))  # in every learned window
            b.median = {k: float(np.median([s[k] for s in b.samples])) for k in keys}
            b.learned = True

    def to_dict(self) -> dict:
        return {
            'format': 'planetary_monitor.baseline',
            'version': self.VERSION,
            'gearset': self.gearset_name,
            'bin_rpm': self.bin_rpm,
            'windows': self.windows,
            'bins': [
                {'speed_rpm': k * self.bin_rpm, **b.median}
                for k, b in sorted(self.bins.items())
                if b.learned
            ],
        }

    def save(self, path: str | Path) -> None:
        """Write the learned bins as JSON; :class:`BaselineError` if no bin is complete."""
        if not any(b.learned for b in self.bins.values()):
            raise BaselineError(
                f'{path}: no speed bin has a complete baseline '
                f'({self.windows} healthy windows needed per bin)'
            )
        Path(path).write_text(json.dumps(self.to_dict(), indent=2) + '\n')

    @classmethod
    def from_dict(cls, doc: Any, source: str = '<baseline>') -> Baseline:
        if not isinstance(doc, dict) or doc.get('format') != 'planetary_monitor.baseline':
            raise BaselineError(f'{source}: not a planetary_monitor baseline file')
        if doc.get('version') != cls.VERSION:
            raise BaselineError(f'{source}: unsupported baseline version {doc.get("version")!r}')
        try:
            base = cls(
                float(doc['bin_rpm']),
                int(doc['windows']),
                str(doc.get('gearset', '')),
                frozen=True,
            )
            for entry in doc['bins']:
                median = {k: float(v) for k, v in entry.items() if k != 'speed_rpm'}
                if 'rms' not in median:
                    raise KeyError('rms')
                stats = _BinStats(learned=True, median=median)
                base.bins[base.bin_of(float(entry['speed_rpm']))] = stats
        except (KeyError, TypeError, ValueError) as exc:
            raise BaselineError(f'{source}: malformed baseline ({exc})') from None
        if not base.bins:
            raise BaselineError(f'{source}: the baseline has no speed bins')
        return base

    @classmethod
    def load(cls, path: str | Path) -> Baseline:
        """Read a baseline file (:class:`BaselineError` naming the file if it cannot be used)."""
        try:
            doc = json.loads(Path(path).read_text())
        except OSError as exc:
            raise BaselineError(f'{path}: cannot read ({exc.strerror})') from None
        except json.JSONDecodeError as exc:
            raise BaselineError(f'{path}: not JSON ({exc})') from None
        return cls.from_dict(doc, str(path))
