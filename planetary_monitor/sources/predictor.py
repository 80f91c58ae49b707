"""The simulator's core (ROS-free): the predicted mesh response that follows the input speed.

A :class:`MeshPredictor` is told the input speed (:meth:`~MeshPredictor.set_speed`) and cuts
the predicted mesh-deflection blocks that are due (:meth:`~MeshPredictor.poll`). Responses
(:class:`~planetary_monitor.sources.prediction.PeriodicResponse`) are cached per speed bin
of ``tolerance_rpm`` and recomputed when the speed moves more than ``tolerance_rpm`` from the
one served. A computation runs on one daemon worker thread, never on the caller's; until the
first response is ready no block is cut. One lock serialises the speed, the settings and the
block reads, so a response switch never falls inside a block read. ``simulator_node`` is the
ROS plumbing over it.
"""

from __future__ import annotations

import collections
import concurrent.futures
import math
import queue
import threading
import time
from collections.abc import Callable
from typing import Any

from planetary_monitor.blocks import SampleBlock
from planetary_monitor.sources.base import SourceError
from planetary_monitor.sources.prediction import PeriodicResponse, PeriodicResponseSource
from planetary_monitor.sources.streaming import BlockStreamer
from planetary_monitor.status import CheckStatus, Level
from planetary_monitor.units import rad_s_to_rpm

__all__ = ['MeshPredictor', 'Worker', 'nonlinear_model']


class Worker:
    """One daemon worker thread returning ``concurrent.futures.Future`` objects.

    Like ``ThreadPoolExecutor(max_workers=1)``, but the thread is a daemon: a computation
    still running at shutdown does not hold the process up (the pool's worker would be
    joined at interpreter exit).

    Parameters
    ----------
    name : str
        The thread's name.
    """

    def __init__(self, name: str):
        self._jobs: queue.SimpleQueue = queue.SimpleQueue()
        self._thread = threading.Thread(target=self._run, name=name, daemon=True)
        self._thread.start()

    def submit(self, fn: Callable, *args) -> concurrent.futures.Future:
        """Run ``fn(*args)`` on the worker.

        Parameters
        ----------
        fn : callable
            The function.
        *args
            Its arguments.

        Returns
        -------
        concurrent.futures.Future
            Its result or exception, when done.
        """
        future: concurrent.futures.Future = concurrent.futures.Future()
        self._jobs.put((future, fn, args))
        return future

    def _run(self) -> None:
        while True:
            item = self._jobs.get()
            if item is None:
                return
            future, fn, args = item
            if not future.set_running_or_notify_cancel():
                continue
            try:
                future.set_result(fn(*args))
            except BaseException as exc:  # noqa: BLE001 - handed to the caller
                future.set_exception(exc)

    def shutdown(self) -> None:
        """Stop the thread after the job it runs (it is not joined)."""
        self._jobs.put(None)


def _quiet(text: str) -> None:
    """The default log: nothing."""


class MeshPredictor:
    """The predicted mesh response at the current input speed, cut into blocks.

    Parameters
    ----------
    compute : callable
        ``compute(model, speed_rpm) -> PeriodicResponse``, run on the worker thread.
    model : object
        Handed to ``compute`` (the nonlinear model).
    sample_rate_hz : float
        Sampling rate of the blocks [Hz].
    block_size : int
        Samples per block.
    tolerance_rpm : float
        Recompute when the speed moves more than this from the served one; the width of the
        cache bins [rpm] (> 0).
    min_speed_rpm : float
        No response is computed below this speed [rpm].
    max_speed_rpm : float
        Speeds above this are implausible: rejected, an ERROR on the status [rpm].
    retry_after_s : float
        A bin whose computation failed is retried after this long [s].
    cache_size : int
        Responses kept (least recently used dropped).
    name : str, optional
        The worker thread's name.
    log_info, log_error : callable, optional
        ``log(text)`` for what the predictor does and what fails (default: nothing).
    """

    ERROR_HOLD_S = 10.0
    """A failure keeps the status at ERROR for this long after it happened [s]."""

    SETTINGS = ('tolerance_rpm', 'min_speed_rpm', 'max_speed_rpm', 'retry_after_s')
    """The settings :meth:`configure` changes at run time."""

    def __init__(
        self,
        compute: Callable[[Any, float], PeriodicResponse],
        model: Any,
        sample_rate_hz: float,
        block_size: int,
        *,
        tolerance_rpm: float,
        min_speed_rpm: float,
        max_speed_rpm: float,
        retry_after_s: float,
        cache_size: int,
        name: str = 'predictor',
        log_info: Callable[[str], None] = _quiet,
        log_error: Callable[[str], None] = _quiet,
    ):
        self._compute = compute
        self.model = model
        self.tolerance_rpm = tolerance_rpm
        self.min_speed_rpm = min_speed_rpm
        self.max_speed_rpm = max_speed_rpm
        self.retry_after_s = retry_after_s
        self.cache_size = cache_size
        self._info, self._log_error = log_info, log_error
        self.computations = 0
        """Responses computed so far."""
        self.source = PeriodicResponseSource(sample_rate_hz)
        """The source the blocks are read from (tiles the served response)."""
        self.block_size = max(1, int(block_size))
        self.streamer: BlockStreamer | None = None
        # guards the speed, the bins, the cache, the computation and self.source
        self._lock = threading.Lock()
        self._cache: collections.OrderedDict[int, PeriodicResponse] = collections.OrderedDict()
        self._failed: dict[int, float] = {}
        self._future: concurrent.futures.Future | None = None
        self._future_key: int | None = None
        self._speed_rpm = math.nan
        self._last_error: tuple[float, str] | None = None  # (monotonic time, what failed)
        self._worker = Worker(f'{name}.steady_state')

    # ------------------------------------------------------------------ inputs
    @property
    def response(self) -> PeriodicResponse | None:
        """The response being served (None before the first)."""
        return self.source.response

    def configure(self, **settings: float) -> None:
        """Change settings at run time (a changed tolerance empties the cache).

        Parameters
        ----------
        **settings
            New values of any of :attr:`SETTINGS`.
        """
        with self._lock:
            for name, value in settings.items():
                if name not in self.SETTINGS:
                    raise TypeError(f'not a run-time setting of the predictor: {name!r}')
                setattr(self, name, value)
            if 'tolerance_rpm' in settings:
                self._cache.clear()  # the bins changed meaning
                self._failed.clear()
            self._request()

    def set_speed(self, speed_rpm: float) -> None:
        """Follow a new input speed; an implausible one is rejected (an ERROR on the status).

        Parameters
        ----------
        speed_rpm : float
            Input speed [rpm] (its magnitude is used).
        """
        rpm = abs(float(speed_rpm))
        with self._lock:
            if rpm > self.max_speed_rpm:
                # An implausible reading (a sensor or transport fault) must not reach the
                # solver: keep the speed, and the prediction, of before.
                self._error(
                    f'implausible input speed {rpm:.6g} rpm rejected '
                    f'(max_speed_rpm {self.max_speed_rpm:g})'
                )
                return
            self._speed_rpm = rpm
            self._request()

    def poll(self, now_s: float) -> list[SampleBlock]:
        """Collect a finished computation and cut the blocks due at ``now_s``.

        Parameters
        ----------
        now_s : float
            The clock [s] (0 or less: no clock yet, nothing is cut).

        Returns
        -------
        list of SampleBlock
            The blocks due, in order (none before the first response).
        """
        with self._lock:
            self._collect()
            if self.response is None:
                if self._future is None:
                    self._request()
                return []
            if now_s <= 0.0:
                return []
            if self.streamer is None:
                self.streamer = BlockStreamer(self.source, self.block_size)
            return self.streamer.poll(now_s)  # reads self.source: not during a switch

    # ------------------------------------------------------------------ speed -> response
    def _key(self, speed_rpm: float) -> int:
        return int(round(speed_rpm / self.tolerance_rpm))

    def _request(self) -> None:
        """Switch to / compute the response for the current speed if it moved too far.

        This and :meth:`_collect` / :meth:`_switch` run with ``self._lock`` held."""
        speed = self._speed_rpm
        if not math.isfinite(speed) or speed < self.min_speed_rpm:
            return
        current = self.response
        if (
            current is not None
            and abs(rad_s_to_rpm(current.speed_rad_s) - speed) <= self.tolerance_rpm
        ):
            return
        key = self._key(speed)
        cached = self._cache.get(key)
        if cached is not None:
            self._cache.move_to_end(key)
            self._switch(cached)
            return
        if self._future is not None:
            return  # one at a time; re-checked when it is done
        failed = self._failed.get(key)
        if failed is not None and time.monotonic() - failed < self.retry_after_s:
            return
        bin_speed = max(key * self.tolerance_rpm, self.min_speed_rpm)
        self._future_key = key
        self._future = self._worker.submit(self._compute, self.model, bin_speed)
        self._info(f'computing the steady-state response at {bin_speed:.6g} rpm')

    def _collect(self) -> None:
        future = self._future
        if future is None or not future.done():
            return
        key, self._future, self._future_key = self._future_key, None, None
        try:
            response = future.result()
        except Exception as exc:  # noqa: BLE001 - a failed computation must not stop it
            self._failed[key] = time.monotonic()
            what = (
                f'steady-state computation failed at {key * self.tolerance_rpm:.6g} rpm: '
                f'{type(exc).__name__}: '
            )
            self._last_error = (time.monotonic(), what + ' '.join(str(exc).split()))
            self._log_error(what + str(exc))
        else:
            self.computations += 1
            self._cache[key] = response
            while len(self._cache) > self.cache_size:
                self._cache.popitem(last=False)
            self._switch(response)
        self._request()  # the speed may have moved on meanwhile

    def _switch(self, response: PeriodicResponse) -> None:
        try:
            self.source.set_response(response)
        except (SourceError, AttributeError, TypeError, ValueError) as exc:
            self._last_error = (time.monotonic(), f'unusable response: {exc}')
            self._log_error(f'unusable response: {type(exc).__name__}: {exc}')
            return
        self._info(f'publishing the response for {rad_s_to_rpm(response.speed_rad_s):.6g} rpm')

    def _error(self, text: str) -> None:
        """Record a failure for the status (lock held) and log it."""
        self._last_error = (time.monotonic(), text)
        self._log_error(text)

    # ------------------------------------------------------------------ status
    def status(self, name: str, hardware_id: str) -> CheckStatus:
        """The predictor's own status: what it serves, and the last failure if recent.

        ERROR for :attr:`ERROR_HOLD_S` after a rejected speed, a failed computation or an
        unusable response (the message says which, and which prediction is still served: the
        last good one, or none); otherwise OK while a prediction is served, WARN while the
        first one is computed, STALE while no input speed has come.

        Parameters
        ----------
        name : str
            The status name (``planetary_monitor: simulator``, with the namespace).
        hardware_id : str
            Its ``hardware_id``.

        Returns
        -------
        CheckStatus
            With the values ``computations``, ``served_speed_rpm``, ``input_speed_rpm`` and
            ``last_error``.
        """
        with self._lock:
            response, pending, error = self.response, self._future is not None, self._last_error
            speed = self._speed_rpm
        served_rpm = f'{rad_s_to_rpm(response.speed_rad_s):.6g}' if response is not None else ''
        served = 'no prediction served'
        if served_rpm:
            served = f'serving the prediction for {served_rpm} rpm'
        values = (
            ('computations', str(self.computations)),
            ('served_speed_rpm', served_rpm),
            ('input_speed_rpm', f'{speed:.6g}' if math.isfinite(speed) else ''),
            ('last_error', error[1] if error else ''),
        )
        if error is not None and time.monotonic() - error[0] <= self.ERROR_HOLD_S:
            level, message = Level.ERROR, f'{error[1]}; {served}'
        elif response is not None:
            level, message = Level.OK, served
        elif pending:
            level, message = Level.WARN, f'computing the first prediction ({speed:.6g} rpm)'
        else:
            level, message = Level.STALE, 'no prediction: waiting for the input speed'
        return CheckStatus(name, level, message, hardware_id, values)

    def close(self) -> None:
        """Stop the worker (a computation in flight is abandoned)."""
        self._worker.shutdown()
        if self._future is not None:
            self._future.cancel()


def nonlinear_model(gearset):
    """The nonlinear model of ``gearset``, with its numba kernels compiled (or loaded).

    Compiling holds the GIL for seconds: done here, at start-up, it does not stall every node
    of the process at the first computation.

    Parameters
    ----------
    gearset : GearSet
        The gear set.

    Returns
    -------
    NonlinearModel
        Its model, for :func:`~planetary_monitor.sources.prediction.compute_response`.

    Raises
    ------
    SourceError
        The model's packages are missing, or ``invalid parameter 'gearset': the model cannot
        be built: ...``.
    """
    try:
        from planetary_monitor.gearbox.model import NonlinearModel  # noqa: PLC0415 - lazy
        from planetary_monitor.gearbox.solvers import warm_up  # noqa: PLC0415 - lazy

        model = NonlinearModel.from_gearset(gearset)
        warm_up()
    except ImportError as exc:
        raise SourceError(f'the nonlinear model is not available: {exc}') from None
    except (ValueError, TypeError) as exc:
        raise SourceError(
            f"invalid parameter 'gearset': the model cannot be built: {exc}"
        ) from None
    return model
