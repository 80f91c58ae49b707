"""ROS-free diagnostic status types for planetary_monitor.

:class:`Level` mirrors the ``diagnostic_msgs/msg/DiagnosticStatus`` level
constants and :class:`CheckStatus` is an immutable, ROS-free stand-in for one
``DiagnosticStatus`` entry.  Conversion to and from ROS messages lives in
:mod:`planetary_monitor.io.wire_format`; this module imports neither rclpy nor
any message package.
"""

from __future__ import annotations

import enum
import math
import numbers
from collections.abc import Iterable, Mapping
from dataclasses import dataclass

__all__ = ['Level', 'CheckStatus', 'format_value']


class Level(enum.IntEnum):
    """Diagnostic level with the numeric values of ``diagnostic_msgs/DiagnosticStatus``.

    The integer values (``OK=0, WARN=1, ERROR=2, STALE=3``) are the wire
    values.  They are *not* a severity ranking: for "worst level" purposes
    the ranking is given by :attr:`severity_order`, in which

        ERROR > STALE > WARN > OK

    i.e. a stale (no recent data) check is worse than a warning but not as
    bad as a detected error.  Do not compare levels with ``<``/``max`` on
    their integer values when you mean severity; use :meth:`worst` or
    :attr:`severity_order`.
    """

    OK = 0
    WARN = 1
    ERROR = 2
    STALE = 3

    @property
    def severity_order(self) -> int:
        """Severity rank for aggregation: OK=0 < WARN=1 < STALE=2 < ERROR=3."""
        return _SEVERITY_RANK[self]

    @classmethod
    def parse(cls, value: object) -> Level:
        """Convert a wire or user representation into a :class:`Level`.

        Parameters
        ----------
        value : Level, int, bytes or str
            The level in any of the forms below.

        Accepts a :class:`Level`, an ``int`` (or numpy integer) in 0..3,
        a one-byte ``bytes``/``bytearray`` (rclpy represents the ``byte``
        field ``DiagnosticStatus.level`` as e.g. ``b'\\x00'``), or one of the
        names ``'OK'``, ``'WARN'``, ``'ERROR'``, ``'STALE'`` (case-insensitive,
        surrounding whitespace ignored).

        Raises
        ------
        ValueError
            for anything else (including ``bool``, out-of-range
            integers, multi-byte strings and unknown names).
        """
        if isinstance(value, cls):
            return value
        if isinstance(value, bool):
            raise ValueError(f'invalid diagnostic level {value!r}: bool is not a level')
        if isinstance(value, (bytes, bytearray)):
            if len(value) != 1:
                raise ValueError(
                    f'invalid diagnostic level {bytes(value)!r}: expected exactly one byte'
                )
            value = value[0]
        if isinstance(value, numbers.Integral):
            number = int(value)
            if number in cls._value2member_map_:
                return cls(number)
            raise ValueError(
                f'invalid diagnostic level {number}: expected 0 (OK), 1 (WARN), '
                f'2 (ERROR) or 3 (STALE)'
            )
        if isinstance(value, str):
            member = cls.__members__.get(value.strip().upper())
            if member is not None:
                return member
            raise ValueError(
                f'invalid diagnostic level name {value!r}: expected OK, WARN, ERROR or STALE'
            )
        raise ValueError(
            f'invalid diagnostic level {value!r} of type {type(value).__name__}: '
            f'expected int, one-byte bytes or a level name'
        )

    @classmethod
    def worst(cls, levels: Iterable[object]) -> Level:
        """Return the most severe level by :attr:`severity_order` (ERROR > STALE > WARN > OK).

        Parameters
        ----------
        levels : iterable
            Levels in any form :meth:`parse` accepts; each is converted with it.

        Returns
        -------
        Level
            The most severe; ``Level.OK`` for an empty iterable (nothing reported anything
            wrong).
        """
        return max(
            (cls.parse(level) for level in levels), key=_SEVERITY_RANK.__getitem__, default=cls.OK
        )


_SEVERITY_RANK: dict[Level, int] = {Level.OK: 0, Level.WARN: 1, Level.STALE: 2, Level.ERROR: 3}


def format_value(value: object) -> str:
    """Format a diagnostic value as the string carried in ``KeyValue.value``.

    Parameters
    ----------
    value : object
        The value (a number, bool, str or anything with ``str``).

    Real numbers (Python or numpy floats) use ``f'{v:.6g}'`` (six significant
    digits; ``nan``/``inf``/``-inf`` for non-finite values); booleans become
    ``'True'``/``'False'``; integers use ``str``; strings are kept as they are
    and anything else goes through ``str``.
    """
    if isinstance(value, str):
        return value
    if isinstance(value, bool):
        return str(value)
    if isinstance(value, numbers.Integral):
        return str(int(value))
    if isinstance(value, numbers.Real):
        number = float(value)
        return f'{number:.6g}' if math.isfinite(number) else str(number)
    return str(value)


@dataclass(frozen=True)
class CheckStatus:
    """One diagnostic check result, the ROS-free form of ``DiagnosticStatus``.

    Attributes
    ----------
    name
        check name, e.g. ``'planetary_monitor: speed consistency'``.
    level
        diagnostic :class:`Level` (anything :meth:`Level.parse`
        accepts is converted on construction).
    message
        short human-readable summary.
    hardware_id
        identifier of the monitored hardware (may be empty).
    values
        ordered ``(key, value)`` string pairs; a list of pairs is
        converted to a tuple of tuples on construction.
    """

    name: str
    level: Level
    message: str
    hardware_id: str
    values: tuple[tuple[str, str], ...] = ()

    def __post_init__(self) -> None:
        for field_name in ('name', 'message', 'hardware_id'):
            field_value = getattr(self, field_name)
            if not isinstance(field_value, str):
                raise TypeError(
                    f'CheckStatus.{field_name} must be str, got {type(field_value).__name__}'
                )
        object.__setattr__(self, 'level', Level.parse(self.level))
        pairs = []
        for pair in self.values:
            if isinstance(pair, (str, bytes)) or len(pair) != 2:
                raise TypeError(
                    f'CheckStatus.values entries must be (key, value) pairs, got {pair!r}'
                )
            key, value = pair
            if not isinstance(key, str) or not isinstance(value, str):
                raise TypeError(
                    f'CheckStatus.values key and value must be str, got {pair!r}; '
                    f'use CheckStatus.make() to format numbers'
                )
            pairs.append((key, value))
        object.__setattr__(self, 'values', tuple(pairs))

    @classmethod
    def make(
        cls,
        name: str,
        level: object,
        message: str,
        hardware_id: str = '',
        values: Mapping[str, object] | Iterable[tuple[str, object]] | None = None,
        **kwargs: object,
    ) -> CheckStatus:
        """Build a status, formatting values with :func:`format_value`.

        ``values`` (a mapping or an iterable of ``(key, value)`` pairs, needed
        for keys that are not Python identifiers or that clash with the
        parameter names) come first, in order, followed by the extra keyword
        arguments in call order, e.g.
        ``CheckStatus.make('planetary_monitor: speed', 'WARN', 'drift',
        'gearbox_1', {'speed error [%]': 3.14159265}, samples=2560)`` gives
        ``values == (('speed error [%]', '3.14159'), ('samples', '2560'))``.

        Parameters
        ----------
        name : str
            Check name.
        level : object
            Anything :meth:`Level.parse` accepts.
        message : str
            Short human-readable summary.
        hardware_id : str, optional
            Identifier of the monitored hardware.
        values : mapping or iterable of (str, object), optional
            Key/values, first and in order.
        **kwargs : object
            More key/values, after ``values``, in call order.

        Returns
        -------
        CheckStatus
            The status, every value formatted.
        """
        items = list(values.items() if isinstance(values, Mapping) else (values or ()))
        items.extend(kwargs.items())
        return cls(
            name,
            Level.parse(level),
            message,
            hardware_id,
            tuple((str(key), format_value(value)) for key, value in items),
        )

    def values_dict(self) -> dict[str, str]:
        """Return :attr:`values` as a dict (for duplicated keys the last one wins)."""
        return dict(self.values)
