"""``simulator_node``: publishes the predicted gear-mesh deflections at the current input speed.

Follows ``gearbox/input_speed`` (JointState, joint ``input_joint``) and publishes
``gearbox/predicted_mesh`` blocks (``std_msgs/Float64MultiArray``, m): one channel per mesh
(``sun_planet_1..N``, ``ring_planet_1..N``), the steady-state periodic response of the
nonlinear model (:func:`planetary_monitor.gearbox.steady_state.steady_state`) laid on the time
axis at ``sample_rate_hz``, continuously in phase across blocks, in blocks at ``publish_rate_hz``,
stamped with the node clock (drift-free, like the sensor node); the block header carries the
speed the response was computed for.

The node is the ROS plumbing over :class:`~planetary_monitor.sources.predictor.MeshPredictor`
(ROS-free): responses cached per speed bin (``speed_tolerance_rpm`` wide) and recomputed when
the speed moves more than ``speed_tolerance_rpm`` from the one published, on a worker thread of
the predictor's (the numba kernels release the GIL), never on the executor thread. Until the
first response is ready nothing is published.

The blocks are cut and published by a thread of the node's own, ticking at
``publish_rate_hz`` (the streamer decides what is due by the node clock), not by an executor
timer, so the executor callbacks (speed, parameters) stay short: a long callback would hold a
pool thread of the ``monitor`` process's ``MultiThreadedExecutor``, and the other nodes'
callbacks would wait behind it. The predictor's lock serialises the speed / parameter
callbacks with a tick, so a response switch never falls inside a block read; it is not held
while publishing.
"""

from __future__ import annotations

import sys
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
from planetary_monitor.nodes.qos import (
    BLOCK_QOS,
    DIAGNOSTICS_QOS,
    SPEED_QOS,
    PublisherWatch,
    subscription_event_callbacks,
)
from planetary_monitor.sources.prediction import PeriodicResponse, compute_response
from planetary_monitor.sources.predictor import MeshPredictor, nonlinear_model
from planetary_monitor.units import rad_s_to_rpm

__all__ = ['SimulatorNode', 'main']

NODE_NAME = 'simulator_node'

#: Run-time parameters -> the predictor's settings of the same meaning.
_SETTINGS = {
    'speed_tolerance_rpm': 'tolerance_rpm',
    'min_speed_rpm': 'min_speed_rpm',
    'max_speed_rpm': 'max_speed_rpm',
    'retry_after_s': 'retry_after_s',
}


class SimulatorNode(Node):
    """Predicted mesh-deflection publisher over a
    :class:`~planetary_monitor.sources.predictor.MeshPredictor` (see the module docstring).

    Parameters
    ----------
    compute : callable, optional
        ``compute(model, speed_rpm) -> PeriodicResponse`` in place of the nonlinear model's
        steady state (tests).
    model : object, optional
        What ``compute`` is given (with ``compute``: no model is built).
    subscription_events : bool, optional
        False leaves out rclpy's QoS event handlers of the speed subscription (the
        ``monitor`` process; see
        :func:`~planetary_monitor.nodes.qos.subscription_event_callbacks`).
    **kwargs
        For :class:`rclpy.node.Node` (``parameter_overrides``, ``context``, ``node_name`` ...).
    """

    def __init__(
        self,
        compute: Callable[[Any, float], PeriodicResponse] | None = None,
        model=None,
        *,
        subscription_events: bool = True,
        **kwargs: Any,
    ):
        super().__init__(kwargs.pop('node_name', NODE_NAME), **kwargs)
        self.predictor: MeshPredictor | None = None
        try:
            self._setup(compute, model, subscription_events)
        except BaseException:
            self.destroy_node()
            raise

    def _setup(self, compute, model, subscription_events: bool) -> None:
        self._types = rclpy_types()
        p = self.params = params.declare_parameters(self, SIMULATOR_PARAMS)
        self.gearset = params.load_gearset_param(p, self.get_logger().name)
        if compute is None:
            options = {
                k: p[k] for k in ('samples_per_period', 'transient_periods', 'kept_periods')
            }
            compute = lambda m, rpm: compute_response(m, rpm, **options)  # noqa: E731
            if model is None:
                with params.startup_errors(self):
                    model = nonlinear_model(self.gearset)
        log = self.get_logger()
        self.predictor = MeshPredictor(
            compute,
            model,
            p['sample_rate_hz'],
            round(p['sample_rate_hz'] / p['publish_rate_hz']),
            **{key: p[name] for name, key in _SETTINGS.items()},
            cache_size=p['cache_size'],
            name=self.get_name(),
            log_info=log.info,
            log_error=lambda text: log.error(text, throttle_duration_sec=10.0),
        )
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
        params.ParameterHandler(
            self,
            SIMULATOR_PARAMS,
            apply=lambda changes: self.predictor.configure(
                **{_SETTINGS[k]: v for k, v in changes.items() if k in _SETTINGS}
            ),
        )
        if p['status_rate_hz'] > 0:
            self._status_pub = self.create_publisher(
                self._types.DiagnosticArray, DIAGNOSTICS_TOPIC, DIAGNOSTICS_QOS
            )
            self.create_timer(1.0 / p['status_rate_hz'], self._publish_status)
        self.startup_message = (
            f'predicting mesh deflections of {self.gearset.name!r} on '
            f'{self.resolve_topic_name(PREDICTED_MESH_TOPIC)} at {p["sample_rate_hz"]:g} Hz, '
            f'blocks of {self.predictor.block_size}; following '
            f'{self.resolve_topic_name(INPUT_SPEED_TOPIC)}'
        )
        if p['initial_speed_rpm'] > 0:
            self.predictor.set_speed(p['initial_speed_rpm'])
        # The publishing thread (see the module docstring); stopped and joined by destroy_node.
        self._publishing = PeriodicThread(
            self, 1.0 / p['publish_rate_hz'], self._tick, f'{self.get_name()}.publisher'
        ).start()

    def _now_s(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _on_speed(self, msg) -> None:
        try:
            sample = speed_from_joint_state(msg, self._joint)
        except WireFormatError as exc:
            self.get_logger().warning(
                f'rejected a speed message: {exc}', throttle_duration_sec=5.0
            )
            return
        self.predictor.set_speed(float(rad_s_to_rpm(sample.speed_rad_s)))

    def status(self):
        """The simulator's own status (:meth:`MeshPredictor.status`).

        Returns
        -------
        CheckStatus
            ``[<namespace>/]planetary_monitor: simulator``, ``hardware_id`` the gear set's name.
        """
        return self.predictor.status(
            check_name('simulator', self.get_namespace()), self.gearset.name
        )

    def _publish_status(self) -> None:
        stamp = self._now_s()
        if stamp > 0.0:
            self._status_pub.publish(to_diagnostic_array(stamp, [self.status()], self._types))

    def _tick(self) -> None:
        """Publish the blocks that are due (the predictor collects a finished computation)."""
        for block in self.predictor.poll(self._now_s()):
            self._pub.publish(to_multiarray(block, self._types))

    def destroy_node(self) -> None:
        """Stop the publishing thread and the predictor's worker, then destroy the node."""
        publishing = getattr(self, '_publishing', None)
        if publishing is not None:
            publishing.stop()
        if self.predictor is not None:
            self.predictor.close()
        super().destroy_node()


main = runtime.node_main('simulator_node', [SimulatorNode])


if __name__ == '__main__':
    sys.exit(main())
