"""Alarm semantics: persistence to raise a level, hysteresis to clear it (ROS-free).

A check's level in one window is its *raw* level. What the pipeline publishes for a condition
check (``persistent = True``: speed consistency, mesh family, sideband fault, vibration level)
is the *alarm* level kept by one :class:`Alarm` per check, as condition-monitoring systems do
(raise on persistence, clear with hysteresis):

- **raise**: level L (WARN or ERROR) is raised when the raw level is at least L in ``alarm_k``
  of the last ``alarm_n`` evaluated windows;
- **clear**: an active level L is cleared after ``clear_windows`` consecutive windows *below*
  it: raw level under L and, for checks graded in dB, the graded value at least
  ``hysteresis_db`` under L's threshold (``x < threshold_L - hysteresis_db``; a check whose
  statistics differ in scale gives each its own margin, ``check.below``). The windows of
  the cleared condition are forgotten, and the level falls to the highest one that the
  windows below it still hold in ``alarm_k`` of them (else OK).
- A window that is not evaluated (raw STALE) is published as it is and leaves the alarm
  state untouched; data quality is not filtered (its events are facts, reported at once).
- A window the check did not compare with the baseline (``comparison = paused``: the bin is
  learning, or the operating condition changes within the window) leaves the alarm state
  untouched too: an active level is published as held (``... held, comparison paused: ...``),
  else the raw status as it is.

With ``alarm_k = alarm_n = clear_windows = 1`` and ``hysteresis_db = 0`` the published level is
the raw level.

Every filtered status carries ``raw_level``, ``alarm_windows`` (``count/alarm_n`` windows at
or above the alarm level, or at the raw level while pending), and while a level above OK is
active ``alarm_since_s`` (sample stamp of the start of the first window of the condition) and
``alarm_held_s`` (from then to the end of the current window) [s].
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

from planetary_monitor.monitoring.config import PipelineConfig
from planetary_monitor.status import CheckStatus, Level

__all__ = ['Alarm', 'rank']

_RANK = {Level.OK: 0, Level.WARN: 1, Level.ERROR: 2}
_LEVEL = {v: k for k, v in _RANK.items()}


def rank(level: Level) -> int:
    """Rank of an evaluated level: OK 0, WARN 1, ERROR 2 (STALE has none).

    Parameters
    ----------
    level : Level
        OK, WARN or ERROR.
    """
    return _RANK[level]


@dataclass
class _Entry:
    rank: int
    start_s: float


class Alarm:
    """The alarm state of one check (see the module docstring).

    Parameters
    ----------
    check
        The check whose statuses it filters; its ``below(status, level, config)`` tells a
        window below an active level (:meth:`~planetary_monitor.monitoring.checks.Check.
        below`: the graded value ``hysteresis_db`` under the level's threshold).
    """

    def __init__(self, check):
        self.check = check
        self.history: deque[_Entry] = deque()
        self.active = 0
        self.since_s = math.nan
        self.below = 0

    def _count(self, at_least: int) -> int:
        return sum(1 for e in self.history if e.rank >= at_least)

    def _onset(self, at_least: int) -> float:
        """Start of the first window of the evidence: the earliest window in the history at
        or above ``at_least``."""
        for e in self.history:
            if e.rank >= at_least:
                return e.start_s
        return self.history[-1].start_s

    def _holding(self, k: int) -> int:
        """The highest rank that holds in ``k`` of the windows in the history (0 = OK)."""
        for r in (2, 1):
            if self._count(r) >= k:
                return r
        return 0

    def _below(self, raw: int, status: CheckStatus, config: PipelineConfig) -> bool:
        return raw < self.active and self.check.below(status, self.active, config)

    def update(
        self, status: CheckStatus, start_s: float, end_s: float, config: PipelineConfig
    ) -> CheckStatus:
        """The published status for one window.

        Parameters
        ----------
        status : CheckStatus
            The check's raw status for the window.
        start_s, end_s : float
            The window's span (sample stamps) [s].
        config : PipelineConfig
            ``alarm_k``, ``alarm_n``, ``clear_windows``, ``hysteresis_db``.

        Returns
        -------
        CheckStatus
            The status at the alarm level, with the raw status's values and the alarm keys.
        """
        c = config
        if status.level == Level.STALE:
            return status
        if getattr(self.check, 'paused', None) is not None and self.check.paused(status):
            values = list(status.values) + [
                ('raw_level', status.level.name),
                ('alarm_windows', f'{self._count(max(self.active, 1))}/{c.alarm_n}'),
            ]
            if self.active == 0:
                return CheckStatus(
                    status.name, status.level, status.message, status.hardware_id, tuple(values)
                )
            level = _LEVEL[self.active]
            values += [
                ('alarm_since_s', f'{self.since_s:.6f}'),
                ('alarm_held_s', f'{end_s - self.since_s:.6g}'),
            ]
            message = f'{level.name} held since {self.since_s:.3f} s, comparison paused: '
            message += status.message
            return CheckStatus(status.name, level, message, status.hardware_id, tuple(values))
        raw = rank(status.level)
        while len(self.history) >= c.alarm_n:
            self.history.popleft()
        self.history.append(_Entry(raw, start_s))
        before = self.active
        holding = self._holding(c.alarm_k)
        if holding > self.active:
            self.active = holding
            self.below = 0
        elif self.active > 0:
            self.below = self.below + 1 if self._below(raw, status, c) else 0
            if self.below >= c.clear_windows:
                # Forget the windows of the cleared condition (they must not raise it again)
                # and fall to what the windows below it still hold.
                while len(self.history) > c.clear_windows:
                    self.history.popleft()
                self.active = self._holding(c.alarm_k)
                self.below = 0
        if self.active != before:
            self.since_s = self._onset(self.active) if self.active > 0 else math.nan
        level = _LEVEL[self.active]
        count = self._count(max(self.active, raw)) if max(self.active, raw) else self._count(0)
        values = list(status.values) + [
            ('raw_level', status.level.name),
            ('alarm_windows', f'{count}/{c.alarm_n}'),
        ]
        if self.active > 0:
            values += [
                ('alarm_since_s', f'{self.since_s:.6f}'),
                ('alarm_held_s', f'{end_s - self.since_s:.6g}'),
            ]
        if self.active == raw:
            message = status.message
        elif self.active > raw:
            message = (
                f'{level.name} held since {self.since_s:.3f} s: {status.message} (clears after '
                f'{c.clear_windows} windows below the threshold by '
                f'{self.check.hysteresis_db(status, c):g} dB: '
                f'{self.below}/{c.clear_windows})'
            )
        else:
            message = (
                f'{status.message} ({status.level.name} not yet confirmed: {count} of the last '
                f'{len(self.history)} windows, {c.alarm_k} of {c.alarm_n} raise it)'
            )
        return CheckStatus(status.name, level, message, status.hardware_id, tuple(values))
