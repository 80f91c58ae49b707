"""The healthy baseline: reference indicators and their spread per speed bin (ROS-free).

A :class:`Baseline` holds, per speed bin of ``bin_rpm`` (bin ``round(speed / bin_rpm)``):

- the *reference*: the median over ``windows`` healthy analysis windows of the indicators the
  baseline checks compare with: ``rms`` (window RMS, signal units), ``mesh_h<h>`` (share of
  the window mean square in mesh harmonic h), ``sideband_*`` (shares in the sideband lines),
  ``envelope_*``, ``tsa_*`` (synchronous-average indicators), ``kurtosis``, ``crest_factor``,
  ``velocity_rms_mm_s``;
- the *spread* of every statistic the checks compare (:meth:`Baseline.spread`): each check
  declares its statistics as deviations in dB of a window from the reference
  (``Check.deviations``, e.g. ``20 log10(rms / rms_0)``); when a bin completes, those
  deviations are evaluated on each of the bin's own learning windows against the bin's
  reference, and their mean ``mu`` and sample standard deviation ``sigma`` [dB] are kept
  (Welford's running update, :class:`Welford`). A check's limits are then
  ``mu + max(floor, z sigma)`` (docs/alarms.md).

It is learned by the pipeline from the first stationary, good-quality windows in each bin, or
loaded from a JSON file written by :meth:`Baseline.save` (a loaded baseline is frozen: never
extended). Files of version 1 hold no spread: their checks use the floors alone.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from planetary_monitor.errors import BaselineError

__all__ = ['Baseline', 'BaselineError', 'Welford']

_BASELINE_KEYS = ('rms', 'kurtosis', 'crest_factor', 'velocity_rms_mm_s')
#: Indicator families learned: line-energy shares, envelope modulation depths, TSA indicators.
_BASELINE_PREFIXES = ('sideband_', 'mesh_h', 'envelope_', 'tsa_')


#: ``deviations(reference) -> {statistic: dB}`` of one learned window (see :meth:`Baseline.learn`).
Deviations = Callable[[Mapping[str, float]], Mapping[str, float]]


class Welford:
    """Running mean and variance (Welford 1962): for each new value ``x``,
    ``n += 1; d = x - mean; mean += d / n; m2 += d (x - mean)``; the sample variance is
    ``m2 / (n - 1)``. Non-finite values are not counted."""

    def __init__(self):
        self.n = 0
        self.mean = 0.0
        self._m2 = 0.0

    def add(self, x: float) -> None:
        """Count one value.

        Parameters
        ----------
        x : float
            The value (ignored when not finite).
        """
        if not math.isfinite(x):
            return
        self.n += 1
        d = x - self.mean
        self.mean += d / self.n
        self._m2 += d * (x - self.mean)

    @property
    def sd(self) -> float:
        """The sample standard deviation (0 for fewer than two values)."""
        return math.sqrt(self._m2 / (self.n - 1)) if self.n > 1 else 0.0


@dataclass
class _BinStats:
    samples: list = field(default_factory=list)  # per learned window: dict of indicators
    learned: bool = False
    median: dict = field(default_factory=dict)
    deviations: list = field(default_factory=list)  # per learned window: Deviations or None
    spread: dict = field(default_factory=dict)  # statistic -> (mean, sd) [dB]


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

    VERSION = 2

    def __init__(self, bin_rpm: float, windows: int, gearset_name: str = '', frozen: bool = False):
        self.bin_rpm = float(bin_rpm)
        self.windows = int(windows)
        self.gearset_name = gearset_name
        self.frozen = frozen  # a loaded baseline is not extended
        self.bins: dict[int, _BinStats] = {}

    def bin_of(self, speed_rpm: float) -> int:
        """Index of the bin of a speed: ``round(speed_rpm / bin_rpm)``.

        Parameters
        ----------
        speed_rpm : float
            Input speed [rpm].
        """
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
        """The learned reference (medians) of a speed's bin.

        Parameters
        ----------
        speed_rpm : float
            Input speed [rpm].

        Returns
        -------
        dict or None
            ``{indicator: median}``; None while the bin is learning or for an unknown speed.
        """
        b = self.bins.get(self._home(speed_rpm, learned=True))
        return b.median if b is not None and b.learned else None

    def spread(self, speed_rpm: float) -> Mapping[str, tuple[float, float]]:
        """The learned spread of the checks' statistics in this speed's bin:
        ``{statistic: (mu, sigma)}`` [dB] (empty while learning, for an unknown speed or a
        version-1 file).

        Parameters
        ----------
        speed_rpm : float
            Input speed [rpm].
        """
        b = self.bins.get(self._home(speed_rpm, learned=True))
        return b.spread if b is not None and b.learned else {}

    def progress(self, speed_rpm: float) -> int:
        """Windows learned so far in the bin of a speed.

        Parameters
        ----------
        speed_rpm : float
            Input speed [rpm].
        """
        b = self.bins.get(self._home(speed_rpm, learned=False))
        return len(b.samples) if b is not None else 0

    def entry(
        self, speed_rpm: float, steady: bool, spread_rpm: float, unsteady: str = ''
    ) -> tuple[dict | None, str]:
        """The baseline medians a window at ``speed_rpm`` is compared with, or None and why.

        Only a stationary window is compared: a window across a speed step, on a ramp or
        across a level step mixes operating points that no single baseline describes.

        Parameters
        ----------
        speed_rpm : float
            The window's mean input speed [rpm].
        steady : bool
            Whether the window is stationary (its speed spread within half a bin and no
            level step: see :mod:`~planetary_monitor.monitoring.window`).
        spread_rpm : float
            The window's speed spread [rpm] (for the reason).
        unsteady : str, optional
            Why the window is not stationary, when it is not for another reason than its
            speed spread.

        Returns
        -------
        tuple
            ``(medians, '')``, or ``(None, reason)``.
        """
        if not steady:
            return None, (
                f'operating condition changing ({unsteady}): baseline comparison paused'
                if unsteady
                else f'speed changing ({spread_rpm:.0f} rpm spread in the window): '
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

    def learn(self, speed_rpm: float, values: dict, deviations: Deviations | None = None) -> None:
        """Add one healthy window's indicators to its bin (until the bin is complete).

        Parameters
        ----------
        speed_rpm : float
            The window's mean input speed [rpm].
        values : dict
            Its indicators (those of the learned families are kept).
        deviations : callable, optional
            ``deviations(reference) -> {statistic: dB}``: the checks' statistics of this
            window against a reference. When the bin completes, each learned window's
            deviations against the bin's reference give the spread (:meth:`spread`):
            ``mu = mean``, ``sigma = sqrt(sum (d - mu)^2 / (n - 1))`` per statistic.
        """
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
        b.deviations.append(deviations)
        if len(b.samples) >= self.windows:
            # the indicators of every learned window, in sorted order: the reference (and the
            # file written from it) does not depend on the string hash seed
            keys = sorted(set.intersection(*(set(s) for s in b.samples)))
            b.median = {k: float(np.median([s[k] for s in b.samples])) for k in keys}
            stats: dict[str, Welford] = {}
            for fn in b.deviations:
                if fn is None:
                    continue
                for name, value in fn(b.median).items():
                    stats.setdefault(name, Welford()).add(float(value))
            b.spread = {name: (w.mean, w.sd) for name, w in stats.items() if w.n}
            b.deviations = []  # the windows they hold are no longer needed
            b.learned = True

    def to_dict(self) -> dict:
        """The learned bins as a JSON-ready document (what :meth:`save` writes): format,
        version, gear set, ``bin_rpm``, ``windows`` and per bin its speed [rpm], reference
        indicators and ``spread_db`` (``{statistic: [mu, sigma]}`` [dB])."""
        return {
            'format': 'planetary_monitor.baseline',
            'version': self.VERSION,
            'gearset': self.gearset_name,
            'bin_rpm': self.bin_rpm,
            'windows': self.windows,
            'bins': [
                {
                    'speed_rpm': k * self.bin_rpm,
                    **dict(sorted(b.median.items())),
                    'spread_db': {n: [mu, sd] for n, (mu, sd) in sorted(b.spread.items())},
                }
                for k, b in sorted(self.bins.items())
                if b.learned
            ],
        }

    def save(self, path: str | Path) -> None:
        """Write the learned bins as JSON (:meth:`to_dict`).

        Parameters
        ----------
        path : str or Path
            The file written.

        Raises
        ------
        BaselineError
            If no bin is complete.
        """
        if not any(b.learned for b in self.bins.values()):
            raise BaselineError(
                f'{path}: no speed bin has a complete baseline '
                f'({self.windows} healthy windows needed per bin)'
            )
        Path(path).write_text(json.dumps(self.to_dict(), indent=2) + '\n')

    @classmethod
    def from_dict(cls, doc: Any, source: str = '<baseline>') -> Baseline:
        """A frozen baseline from a document of :meth:`to_dict` (version 1 or 2; version 1
        holds no spread).

        Parameters
        ----------
        doc : object
            The parsed document.
        source : str, optional
            Its name in error messages (the file).

        Raises
        ------
        BaselineError
            Naming ``source`` and the problem, for anything but a usable baseline.
        """
        if not isinstance(doc, dict) or doc.get('format') != 'planetary_monitor.baseline':
            raise BaselineError(f'{source}: not a planetary_monitor baseline file')
        if doc.get('version') not in (1, cls.VERSION):
            raise BaselineError(f'{source}: unsupported baseline version {doc.get("version")!r}')
        try:
            base = cls(
                float(doc['bin_rpm']),
                int(doc['windows']),
                str(doc.get('gearset', '')),
                frozen=True,
            )
            for entry in doc['bins']:
                median = {
                    k: float(v) for k, v in entry.items() if k not in ('speed_rpm', 'spread_db')
                }
                if 'rms' not in median:
                    raise KeyError('rms')
                spread = {
                    str(n): (float(mu), float(sd))
                    for n, (mu, sd) in dict(entry.get('spread_db', {})).items()
                }
                stats = _BinStats(learned=True, median=median, spread=spread)
                base.bins[base.bin_of(float(entry['speed_rpm']))] = stats
        except (KeyError, TypeError, ValueError) as exc:
            raise BaselineError(f'{source}: malformed baseline ({exc})') from None
        if not base.bins:
            raise BaselineError(f'{source}: the baseline has no speed bins')
        return base

    @classmethod
    def load(cls, path: str | Path) -> Baseline:
        """Read a baseline file written by :meth:`save`.

        Parameters
        ----------
        path : str or Path
            The file.

        Raises
        ------
        BaselineError
            Naming the file, if it cannot be read or used.
        """
        try:
            doc = json.loads(Path(path).read_text())
        except OSError as exc:
            raise BaselineError(f'{path}: cannot read ({exc.strerror})') from None
        except json.JSONDecodeError as exc:
            raise BaselineError(f'{path}: not JSON ({exc})') from None
        return cls.from_dict(doc, str(path))
