"""``simulator_node``: publishes the predicted gear-mesh deflections at the current input speed.

Follows ``gearbox/input_speed`` (JointState, joint ``input_joint``) and publishes
``gearbox/predicted_mesh`` blocks (``std_msgs/Float64MultiArray``, m): one channel per mesh
(``sun_planet_1..N``, ``ring_planet_1..N``), the steady-state periodic response of the
nonlinear model (:func:`planetary_monitor.gearbox.steady_state.steady_state`) laid on the time
axis at ``sample_rate_hz``, continuously in phase across blocks, in blocks at ``publish_rate_hz``,
stamped with the node clock (drift-free, like the sensor node); the block header carries the
speed the response was computed for.

Responses are cached per speed bin (``speed_tolerance_rpm`` wide) and recomputed when the
speed moves more than ``speed_tolerance_rpm`` from the one published. The computation runs
on a worker thread (one worker, a ``concurrent.futures.Future`` polled by the publishing
thread), never on the executor thread; the numba kernels release the GIL. Until the first
response is ready nothing is published.

The blocks are cut and published by a thread of the node's own, ticking at
``publish_rate_hz`` (the streamer decides what is due by the node clock), not by an executor
timer, so the executor callbacks (speed, parameters) stay short: a long callback would hold a
pool thread of the ``monitor`` process's ``MultiThreadedExecutor``, and the other nodes'
callbacks would wait behind it. One lock serialises the speed / parameter callbacks with a
tick (the speed, the cache, the computation and the response source), so a response switch
never falls inside a block read; it is not held while publishing.
"""

from __future__ import annotations

import collections
import concurrent.futures
import math
import queue
import sys
import threading
import time
from collections.abc import Callable
from typing import Any

from rclpy.node import Node

from planetary_monitor.errors import WireFormatError
from planetary_monitor.io.wire_format import (
    DIAGNOSTICS_TOPIC,
    INPUT_SPEED_TOPIC,
    PREDICTED_MESH_TOPIC,
    rclpy_types,
    speed_from_joint_state,
    to_diagnostic_array,
    to_multiarray,
)
from planetary_monitor.monitoring.config import check_name
from planetary_monitor.nodes import params, runtime
from planetary_monitor.nodes._periodic import PeriodicThread
from planetary_monitor.nodes.param_tables import SIMULATOR_PARAMS
from planetary_monitor.nodes.params import StartupError
from planetary_monitor.nodes.qos import (
    BLOCK_QOS,
    DIAGNOSTICS_QOS,
    SPEED_QOS,
    PublisherWatch,
    subscription_event_callbacks,
)
from planetary_monitor.sources import (
    BlockStreamer,
    PeriodicResponse,
    PeriodicResponseSource,
    SourceError,
)
from planetary_monitor.sources.prediction import compute_response
from planetary_monitor.status import CheckStatus, Level
from planetary_monitor.units import rad_s_to_rpm

__all__ = ['SimulatorNode', 'main']

NODE_NAME = 'simulator_node'


class _Worker:
    """One daemon worker thread returning ``concurrent.futures.Future`` objects.

    Like ``ThreadPoolExecutor(max_workers=1)``, but the thread is a daemon: a computation
    still running at shutdown does not hold the process up (the pool's worker would be
    joined at interpreter exit).
    """

    def __init__(self, name: str):
        self._jobs: queue.SimpleQueue = queue.SimpleQueue()
        self._thread = threading.Thread(target=self._run, name=name, daemon=True)
        self._thread.start()

    def submit(self, fn: Callable, *args) -> concurrent.futures.Future:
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
            except BaseException as exc:  # noqa: BLE001 - handed to the node
                future.set_exception(exc)

    def shutdown(self) -> None:
        self._jobs.put(None)


class SimulatorNode(Node):
    """Predicted mesh-deflection publisher (see the module docstring)."""

    def __init__(
        self,
        compute: Callable[[Any, float], PeriodicResponse] | None = None,
        model=None,
        *,
        subscription_events: bool = True,
        **kwargs: Any,
    ):
        """``compute(model, speed_rpm) -> PeriodicResponse`` and ``model`` replace the
        nonlinear model (tests); ``subscription_events=False`` leaves out rclpy's QoS event
        handlers of the speed subscription (the ``monitor`` process; see
        :func:`~planetary_monitor.nodes.qos.subscription_event_callbacks`); other keyword
        arguments go to :class:`rclpy.node.Node`."""
        super().__init__(kwargs.pop('node_name', NODE_NAME), **kwargs)
        self._worker = None
        try:
            self._setup(compute, model, subscription_events)
        except BaseException:
            self.destroy_node()
            raise

    def _setup(self, compute, model, subscription_events: bool) -> None:
        self._types = rclpy_types()
        p = params.declare_parameters(self, SIMULATOR_PARAMS)
        self.params = p
        self.gearset = params.load_gearset_param(p, self.get_logger().name)
        options = {k: p[k] for k in ('samples_per_period', 'transient_periods', 'kept_periods')}
        self._compute = compute or (lambda m, rpm: compute_response(m, rpm, **options))
        if model is None and compute is None:
            try:
                from planetary_monitor.gearbox.model import NonlinearModel  # noqa: PLC0415 - lazy
                from planetary_monitor.gearbox.solvers import warm_up  # noqa: PLC0415 - lazy

                model = NonlinearModel.from_gearset(self.gearset)
                # Compile (or load) the numba kernels now: compiling holds the GIL for seconds
                # and would stall every node of the process if it happened on first use.
                warm_up()
            except ImportError as exc:
                raise StartupError(
                    f'the nonlinear model is not available: {exc}', self.get_logger().name
                ) from None
            except (ValueError, TypeError) as exc:
                raise StartupError(
                    f"invalid parameter 'gearset': the model cannot be built: {exc}",
                    self.get_logger().name,
                ) from None
        self.model = model
        self._tolerance = p['speed_tolerance_rpm']
        self._min_speed = p['min_speed_rpm']
        self._retry_after = p['retry_after_s']
        self._max_speed = p['max_speed_rpm']
        self._last_error: tuple[float, str] | None = None  # (monotonic time, what failed)
        # guards the speed, the bins, the cache, the computation and self.source (above)
        self._lock = threading.Lock()
        self._cache: collections.OrderedDict[int, PeriodicResponse] = collections.OrderedDict()
        self._failed: dict[int, float] = {}
        self._future: concurrent.futures.Future | None = None
        self._future_key: int | None = None
        self._speed_rpm = math.nan
        self._worker = _Worker(f'{self.get_name()}.steady_state')
        self.source = PeriodicResponseSource(p['sample_rate_hz'])
        block = int(round(p['sample_rate_hz'] / p['publish_rate_hz']))
        self._block_size = max(1, block)
        self.streamer: BlockStreamer | None = None
        self.computations = 0
        self._joint = p['input_joint']
        self._pub = self.create_publisher(
            self._types.Float64MultiArray, PREDICTED_MESH_TOPIC, BLOCK_QOS
        )
        self.create_subscription(
            self._types.JointState,
            INPUT_SPEED_TOPIC,
            self._on_speed,
            SPEED_QOS,
            event_callbacks=subscription_event_callbacks(subscription_events),
        )
        # QoS from the ROS graph without the event handlers; other types always (no DDS event)
        self.publisher_watch = PublisherWatch(
            self,
            [(INPUT_SPEED_TOPIC, self._types.JointState, SPEED_QOS)],
            check_qos=not subscription_events,
        )
        params.ParameterHandler(self, SIMULATOR_PARAMS, apply=self._apply_changes)
        self._status_pub = None
        if p['status_rate_hz'] > 0:
            self._status_pub = self.create_publisher(
                self._types.DiagnosticArray, DIAGNOSTICS_TOPIC, DIAGNOSTICS_QOS
            )
            self.create_timer(1.0 / p['status_rate_hz'], self._publish_status)
        self.startup_message = (
            f'predicting mesh deflections of {self.gearset.name!r} on '
            f'{self.resolve_topic_name(PREDICTED_MESH_TOPIC)} at {p["sample_rate_hz"]:g} Hz, '
            f'blocks of {self._block_size}; following {self.resolve_topic_name(INPUT_SPEED_TOPIC)}'
        )
        if p['initial_speed_rpm'] > 0:
            self._speed_rpm = p['initial_speed_rpm']  # requested at the first tick
        # The publishing thread (see the module docstring); stopped and joined by destroy_node.
        self._publishing = PeriodicThread(
            self, 1.0 / p['publish_rate_hz'], self._tick, f'{self.get_name()}.publisher'
        ).start()

    # ------------------------------------------------------------------ parameters
    def _apply_changes(self, changes: dict[str, Any]) -> None:
        with self._lock:
            if 'speed_tolerance_rpm' in changes:
                self._tolerance = changes['speed_tolerance_rpm']
                self._cache.clear()  # the bins changed meaning
                self._failed.clear()
            if 'min_speed_rpm' in changes:
                self._min_speed = changes['min_speed_rpm']
            if 'retry_after_s' in changes:
                self._retry_after = changes['retry_after_s']
            if 'max_speed_rpm' in changes:
                self._max_speed = changes['max_speed_rpm']
            self._request()

    # ------------------------------------------------------------------ speed -> response
    @property
    def response(self) -> PeriodicResponse | None:
        """The response being published."""
        return self.source.response

    def _on_speed(self, msg) -> None:
        try:
            sample = speed_from_joint_state(msg, self._joint)
        except WireFormatError as exc:
            self.get_logger().warning(
                f'rejected a speed message: {exc}', throttle_duration_sec=5.0
            )
            return
        rpm = abs(float(rad_s_to_rpm(sample.speed_rad_s)))
        with self._lock:
            if rpm > self._max_speed:
                # An implausible reading (a sensor or transport fault) must not reach the
                # solver: keep the speed, and the prediction, of before.
                self._error(
                    f'implausible input speed {rpm:.6g} rpm rejected '
                    f'(max_speed_rpm {self._max_speed:g})'
                )
                return
            self._speed_rpm = rpm
            self._request()

    def _key(self, speed_rpm: float) -> int:
        return int(round(speed_rpm / self._tolerance))

    def _request(self) -> None:
        """Switch to / compute the response for the current speed if it moved too far.

        This and :meth:`_collect` / :meth:`_switch` run with ``self._lock`` held."""
        speed = self._speed_rpm
        if not math.isfinite(speed) or speed < self._min_speed:
            return
        current = self.response
        if (
            current is not None
            and abs(rad_s_to_rpm(current.speed_rad_s) - speed) <= self._tolerance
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
        if failed is not None and time.monotonic() - failed < self._retry_after:
            return
        bin_speed = max(key * self._tolerance, self._min_speed)
        self._future_key = key
        self._future = self._worker.submit(self._compute, self.model, bin_speed)
        self.get_logger().info(f'computing the steady-state response at {bin_speed:.6g} rpm')

    def _collect(self) -> None:
        future = self._future
        if future is None or not future.done():
            return
        key, self._future, self._future_key = self._future_key, None, None
        try:
            response = future.result()
        except Exception as exc:  # noqa: BLE001 - a failed computation must not kill the node
            self._failed[key] = time.monotonic()
            self._last_error = (
                time.monotonic(),
                f'steady-state computation failed at {key * self._tolerance:.6g} rpm: '
                f'{type(exc).__name__}: {" ".join(str(exc).split())}',
            )
            self.get_logger().error(
                f'steady-state computation failed at '
                f'{key * self._tolerance:.6g} rpm: {type(exc).__name__}: '
                f'{exc}',
                throttle_duration_sec=10.0,
            )
        else:
            self.computations += 1
            self._cache[key] = response
            while len(self._cache) > self.params['cache_size']:
                self._cache.popitem(last=False)
            self._switch(response)
        self._request()  # the speed may have moved on meanwhile

    def _switch(self, response: PeriodicResponse) -> None:
        try:
            self.source.set_response(response)
        except (SourceError, AttributeError, TypeError, ValueError) as exc:
            self._last_error = (time.monotonic(), f'unusable response: {exc}')
            self.get_logger().error(
                f'unusable response: {type(exc).__name__}: {exc}', throttle_duration_sec=10.0
            )
            return
        self.get_logger().info(
            f'publishing the response for {rad_s_to_rpm(response.speed_rad_s):.6g} rpm'
        )

    # ------------------------------------------------------------------ status
    ERROR_HOLD_S = 10.0
    """A failure keeps the status at ERROR for this long after it happened [s]."""

    def _error(self, text: str) -> None:
        """Record a failure for the status (lock held) and log it (throttled)."""
        self._last_error = (time.monotonic(), text)
        self.get_logger().error(text, throttle_duration_sec=10.0)

    def status(self) -> CheckStatus:
        """The simulator's own status: what it serves, and the last failure if recent.

        ERROR for ``ERROR_HOLD_S`` after a rejected speed, a failed computation or an
        unusable response (the message says which, and which prediction is still served:
        the last good one, or none); otherwise OK while a prediction is served, WARN while
        the first one is computed, STALE while no input speed has come.
        """
        with self._lock:
            response, pending, error = self.response, self._future is not None, self._last_error
            speed = self._speed_rpm
        served = (
            f'serving the prediction for {rad_s_to_rpm(response.speed_rad_s):.6g} rpm'
            if response is not None
            else 'no prediction served'
        )
        values = (
            ('computations', str(self.computations)),
            ('served_speed_rpm', f'{rad_s_to_rpm(response.speed_rad_s):.6g}' if response else ''),
            ('input_speed_rpm', f'{speed:.6g}' if math.isfinite(speed) else ''),
        )
        if error is not None and time.monotonic() - error[0] <= self.ERROR_HOLD_S:
            level, message = Level.ERROR, f'{error[1]}; {served}'
        elif response is not None:
            level, message = Level.OK, served
        elif pending:
            level, message = Level.WARN, f'computing the first prediction ({speed:.6g} rpm)'
        else:
            level, message = Level.STALE, 'no prediction: waiting for the input speed'
        return CheckStatus(
            check_name('simulator', self.get_namespace()),
            level,
            message,
            self.gearset.name,
            values + (('last_error', error[1] if error else ''),),
        )

    def _publish_status(self) -> None:
        stamp = self.get_clock().now().nanoseconds * 1e-9
        if self._status_pub is not None and stamp > 0.0:
            self._status_pub.publish(to_diagnostic_array(stamp, [self.status()], self._types))

    # ------------------------------------------------------------------ publishing
    def _tick(self) -> None:
        """Collect a finished computation and publish the blocks that are due."""
        with self._lock:
            self._collect()
            if self.response is None:
                if self._future is None:
                    self._request()
                return
            now = self.get_clock().now().nanoseconds * 1e-9
            if now <= 0.0:
                return  # use_sim_time before the first /clock message
            if self.streamer is None:
                self.streamer = BlockStreamer(self.source, self._block_size)
            blocks = self.streamer.poll(now)  # reads self.source: not during a switch
        for block in blocks:
            self._pub.publish(to_multiarray(block, self._types))

    def destroy_node(self) -> None:
        publishing = getattr(self, '_publishing', None)
        if publishing is not None:
            publishing.stop()
        if self._worker is not None:
            self._worker.shutdown()
            if self._future is not None:
                self._future.cancel()
        super().destroy_node()


def main(args: list[str] | None = None) -> int:
    """``ros2 run planetary_monitor simulator_node [--ros-args ...]``."""
    return runtime.run_nodes([SimulatorNode], args=args)


if __name__ == '__main__':
    sys.exit(main())
