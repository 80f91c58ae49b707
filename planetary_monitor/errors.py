"""The project's error classes, in one place.

Every error the project raises on bad input or data derives from
:class:`PlanetaryMonitorError`; the command line turns any of them into its one-line message
(``planetary-monitor CMD: error: ...``, exit status 2; ``--debug`` shows the traceback) and a
node into its one log line. Each class also derives from the built-in class it refines
(``ValueError`` for bad values), so callers that catch those keep working.

The modules that raise them re-export them where they were always imported from
(``planetary_monitor.gearbox.gearset.GearSetError``, ``planetary_monitor.sources.SourceError``,
``planetary_monitor.io.bag_io.BagError``, ...); this module imports nothing of the project, so
any layer may use it.

======================  =========================================================
class                   raised for
======================  =========================================================
GearSetError            a gear-set file or ``--set`` override that breaks the schema
WireFormatError         a message or value that breaches the wire-format convention
SourceError             a vibration source that cannot be opened or read
DaqError                a DAQ device failure (a :class:`SourceError`)
ProfileError            a speed-profile or fault string that cannot be parsed
BagError                a bag that cannot be opened, read or written as asked
DescriptionError        a gearbox description (``gearbox/description``) that cannot be read
RecordingImportError    a lab recording that cannot be imported into a bag
BaselineError           a healthy-baseline file that cannot be used
PipelineConfigError     monitoring-pipeline parameters that do not make sense together
WindowError             an analysis window that cannot be analysed (its spectrum too large)
AnalysisError           a bad model-analysis request (speed grid, ``--vary``)
StartupError            a node that cannot start with its parameters
TSAError                a signal that no synchronous average can be computed from
SeverityError           bad input to a severity computation (band, boundaries)
DiscoveryError          a fleet path that is missing or holds no bag
BagTaskError            a bag of a fleet run that cannot be analysed
FleetError              a fleet run that cannot proceed (scheduler, workers, output)
ShootingError           no periodic orbit found by shooting (residual history given)
CorrectorError          a continuation corrector step that did not converge
OpcUaError              an OPC UA server that cannot be configured or started
UserError               any other mistake of the user's on the command line
======================  =========================================================
"""

from __future__ import annotations

from pathlib import Path

__all__ = [
    'AnalysisError',
    'BagError',
    'BagTaskError',
    'BaselineError',
    'DaqError',
    'DescriptionError',
    'DiscoveryError',
    'FleetError',
    'GearSetError',
    'OpcUaError',
    'PipelineConfigError',
    'PlanetaryMonitorError',
    'ProfileError',
    'RecordingImportError',
    'SeverityError',
    'SourceError',
    'ShootingError',
    'CorrectorError',
    'StartupError',
    'TSAError',
    'UserError',
    'WindowError',
    'WireFormatError',
]


class PlanetaryMonitorError(Exception):
    """Base class of every error planetary_monitor raises on bad input or data.

    Its message is one line that names the offending file, key, topic or value and the
    problem; nothing else needs to be shown to the user.
    """


class UserError(PlanetaryMonitorError):
    """A mistake of the user's (bad input, option or file): reported as one line."""


class GearSetError(PlanetaryMonitorError, ValueError):
    """A gear-set file (or an override) breaks the schema.

    The message names the file, the dotted key and the reason.

    Parameters
    ----------
    source : str
        The gear-set file or name ('' when not known).
    key : str
        The dotted key at fault ('' for the top level).
    reason : str
        What is wrong with it.
    """

    def __init__(self, source: str, key: str, reason: str):
        self.source, self.key, self.reason = source, key, reason
        where = f'{source}: ' if source else ''
        text = f'{where}{key or "<top level>"}: {reason}' if key else f'{where}{reason}'
        # One line, always (a name or key read from a file may hold line breaks).
        super().__init__(text.replace('\r', '\\r').replace('\n', '\\n'))


class WireFormatError(PlanetaryMonitorError, ValueError):
    """A message or value breaches the planetary_monitor wire-format convention."""


class SourceError(PlanetaryMonitorError, ValueError):
    """A source cannot be opened or read; the message names the file/device and the problem."""


class DaqError(SourceError):
    """A DAQ device failed (not found, overrun, timeout, disconnected)."""


class ProfileError(PlanetaryMonitorError, ValueError):
    """A speed-profile or fault string that cannot be parsed."""


class BagError(PlanetaryMonitorError, ValueError):
    """A bag cannot be opened, read or written as asked.

    The message is one line, ``'<path>: <problem>'``. :attr:`path` and :attr:`problem` hold
    the two parts.

    Parameters
    ----------
    path : Path or str
        The bag (folder or file).
    problem : str
        What went wrong; whitespace runs and line breaks are folded to single spaces.
    """

    def __init__(self, path: Path | str, problem: str) -> None:
        self.path = Path(path)
        self.problem = ' '.join(str(problem).split())
        super().__init__(f'{self.path}: {self.problem}')


class DescriptionError(PlanetaryMonitorError, ValueError):
    """A gearbox description (what a bag or rig says it monitored) that cannot be read."""


class RecordingImportError(PlanetaryMonitorError, ValueError):
    """A recording that cannot be imported (the message names the file and the problem)."""


class BaselineError(PlanetaryMonitorError, ValueError):
    """A baseline file that cannot be used."""


class PipelineConfigError(PlanetaryMonitorError, ValueError):
    """Monitoring-pipeline parameters that do not make sense (the message lists each one)."""


class WindowError(PlanetaryMonitorError, ValueError):
    """An analysis window that cannot be analysed (e.g. its order-tracking grid would exceed
    ``max_spectrum_points``); the pipeline drops the window and reports the reason."""


class AnalysisError(PlanetaryMonitorError, ValueError):
    """A bad analysis request (speed grid, --vary syntax, ...): one line for the user."""


class StartupError(PlanetaryMonitorError):
    """A node cannot start with its parameters; the message is the one log line shown.

    Parameters
    ----------
    message : str
        The one line to log.
    node_name : str, optional
        The node that cannot start.
    """

    def __init__(self, message: str, node_name: str = ''):
        super().__init__(message)
        self.node_name = node_name


class TSAError(PlanetaryMonitorError, ValueError):
    """Input that a synchronous average cannot be computed from."""


class SeverityError(PlanetaryMonitorError, ValueError):
    """Bad input to a severity computation (band, boundaries, record)."""


class DiscoveryError(PlanetaryMonitorError, ValueError):
    """A path given to the fleet analysis is missing or holds no bag."""


class FleetError(PlanetaryMonitorError, RuntimeError):
    """The fleet run itself cannot proceed (no scheduler, no worker, output not writable)."""


class BagTaskError(PlanetaryMonitorError, ValueError):
    """A bag of the fleet that could not be analysed (one line: the bag and the problem).

    Constructed from the message alone, so that it crosses process boundaries (pickling)
    unchanged."""


class ShootingError(PlanetaryMonitorError, RuntimeError):
    """The shooting Newton iteration found no periodic orbit (the message says where, with
    the residual history)."""


class CorrectorError(ShootingError):
    """A continuation corrector step did not converge (the step is retried smaller; the
    branch ends, with the reason recorded, when it cannot be)."""


class OpcUaError(PlanetaryMonitorError, ValueError):
    """The OPC UA server cannot be configured or started (one line, naming the problem)."""
