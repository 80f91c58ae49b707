"""The project's error classes, in one place.

Every error the project raises on bad input derives from :class:`PlanetaryMonitorError`;
the command line turns it into its one-line message (``planetary-monitor CMD: error: ...``,
exit status 2). Each class also derives from the built-in class it refines (``ValueError``
for bad values), so callers that catch those keep working.
"""

from __future__ import annotations

__all__ = ['PlanetaryMonitorError', 'WireFormatError']


class PlanetaryMonitorError(Exception):
    """Base class of every error planetary_monitor raises on bad input or data."""


class WireFormatError(PlanetaryMonitorError, ValueError):
    """A message or value breaches the planetary_monitor wire-format convention."""
