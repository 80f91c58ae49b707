"""``spectral_comparison_node``: measured against predicted spectra, results on /diagnostics.

Subscribes to ``gearbox/vibration`` (measured blocks), ``gearbox/predicted_mesh``
(predicted mesh-deflection blocks) and ``gearbox/input_speed`` (JointState), feeds a
:class:`~planetary_monitor.monitoring.pipeline.MonitoringPipeline` (which does all the science) and
publishes ``pipeline.statuses(now)`` as a ``diagnostic_msgs/DiagnosticArray`` on
``/diagnostics`` at ``publish_rate_hz``: one status per check, named
``[<namespace>/]planetary_monitor: <check>``, ``hardware_id`` from the parameter of that name
(the checks and their alarm semantics: docs/checks.md); and, for every completed analysis
window, its condition-indicator trend record on ``gearbox/indicators``
(:mod:`~planetary_monitor.monitoring.trend`, docs/wire_format.md).

Data are timed by their message stamps; staleness is judged against the node clock
(``use_sim_time`` works). A message that breaks the wire format, or a block of more than
``max_block_samples`` values (checked before decoding), is rejected: counted by the pipeline
under ``data quality`` and logged as a throttled warning; the node keeps running. The
callbacks only decode and hand the message to a
:class:`~planetary_monitor.monitoring.feed.PipelineFeed` (ROS-free), which runs the pipeline on
a worker thread fed through a bounded inbox (at most ``inbox_max_messages`` messages and
``inbox_max_samples`` samples; when full the oldest are dropped and reported as lost under
``data quality``), so memory stays bounded however fast the messages come.

Parameters (:data:`~planetary_monitor.nodes.param_tables.COMPARISON_PARAMS`): the fields of
:class:`~planetary_monitor.monitoring.pipeline.PipelineConfig` (descriptors generated from the
dataclass and ``PIPELINE_PARAM_DOCS``) plus ``gearset``, ``gearset_overrides``,
``baseline_file``, ``baseline_save_file``, ``input_joint``, ``publish_rate_hz``,
``max_block_samples``, ``input_queue_depth``, ``inbox_max_messages`` and
``inbox_max_samples``. The inputs' subscription queues hold ``input_queue_depth`` messages
each (default 100: 10 s of 0.1 s blocks) for the times the node's executor thread gets no
CPU; what overflows them is lost and reported as lost blocks under ``data quality``.
Thresholds can be changed at run time (``ros2 param set``); the
new :class:`PipelineConfig` is validated first and a bad value is refused with the reason.
The mapping of the parameters onto the configuration, the description and the level-change
log lines are in :mod:`planetary_monitor.monitoring.comparison` (ROS-free).
"""

from __future__ import annotations

import sys
from typing import Any

from rclpy.node import Node

from planetary_monitor.errors import WireFormatError
from planetary_monitor.io.wire_format import (
    DIAGNOSTICS_TOPIC,
    INDICATORS_TOPIC,
    INPUT_SPEED_TOPIC,
    PREDICTED_MESH_TOPIC,
    VIBRATION_TOPIC,
    from_multiarray,
    rclpy_types,
    speed_from_joint_state,
    to_diagnostic_array,
)
from planetary_monitor.monitoring import comparison
from planetary_monitor.monitoring.feed import PipelineFeed
from planetary_monitor.monitoring.pipeline import Baseline, BaselineError, MonitoringPipeline
from planetary_monitor.nodes import params, runtime
from planetary_monitor.nodes.param_tables import COMPARISON_PARAMS
from planetary_monitor.nodes.qos import (
    BLOCK_QOS,
    DIAGNOSTICS_QOS,
    SPEED_QOS,
    PublisherWatch,
    subscription_event_callbacks,
    with_depth,
)
from planetary_monitor.status import Level

__all__ = ['SpectralComparisonNode', 'main']

NODE_NAME = 'spectral_comparison_node'


class SpectralComparisonNode(Node):
    """Thin node over :class:`~planetary_monitor.monitoring.pipeline.MonitoringPipeline`.

    Parameters
    ----------
    subscription_events : bool, optional
        False leaves out rclpy's QoS event handlers of the subscriptions (the ``monitor``
        process; see :func:`~planetary_monitor.nodes.qos.subscription_event_callbacks`).
    **kwargs
        For :class:`rclpy.node.Node` (``parameter_overrides``, ``context``, ``namespace`` ...).
    """

    def __init__(self, *, subscription_events: bool = True, **kwargs: Any):
        super().__init__(kwargs.pop('node_name', NODE_NAME), **kwargs)
        self.pipeline: MonitoringPipeline | None = None
        try:
            self._setup(subscription_events)
        except BaseException:
            self.destroy_node()
            raise

    def _setup(self, subscription_events: bool) -> None:
        T = self._types = rclpy_types()
        p = self.params = params.declare_parameters(self, COMPARISON_PARAMS)
        gearset = params.load_gearset_param(p, self.get_logger().name)
        given = 'hardware_id' in runtime.parameter_overrides(self)
        with params.startup_errors(self, 'invalid parameters: '):
            config = comparison.config_from_params(p, self.get_namespace(), given)
        baseline = None
        if p['baseline_file']:
            with params.startup_errors(self, "invalid parameter 'baseline_file': "):
                baseline = Baseline.load(p['baseline_file'])
        self.pipeline = MonitoringPipeline(gearset, config, baseline)
        # The pipeline runs on a worker thread of its own, fed in arrival order: the
        # subscription callbacks only decode and enqueue, so they never hold the executor
        # (a long callback holds a pool thread of the `monitor` process's
        # MultiThreadedExecutor, and the other nodes' callbacks wait behind it; see
        # planetary_monitor.nodes.monitor).
        self.feed = PipelineFeed(
            self.pipeline,
            p['inbox_max_messages'],
            p['inbox_max_samples'],
            on_trend=self._publish_trend,
            on_reject=self._log_reject,
            on_error=self._log_error,
            clock=self._now_s,
            name='spectral_comparison.pipeline',
        )
        self._max_block_samples = p['max_block_samples']
        self._joint = p['input_joint']
        self._level_changes = comparison.LevelChanges()
        depth = p['input_queue_depth']
        block_qos, speed_qos = with_depth(BLOCK_QOS, depth), with_depth(SPEED_QOS, depth)
        inputs = (
            (T.Float64MultiArray, VIBRATION_TOPIC, block_qos, self._on_vibration),
            (T.Float64MultiArray, PREDICTED_MESH_TOPIC, block_qos, self._on_predicted),
            (T.JointState, INPUT_SPEED_TOPIC, speed_qos, self._on_speed),
        )
        for msg_type, topic, qos, callback in inputs:
            self.create_subscription(
                msg_type,
                topic,
                callback,
                qos,
                event_callbacks=subscription_event_callbacks(subscription_events),
            )
        # Without the event handlers the watch reports what they would have (QoS); with
        # them it still reports publishers of another type (no DDS event for those).
        self.publisher_watch = PublisherWatch(
            self,
            [(topic, msg_type, qos) for msg_type, topic, qos, _ in inputs],
            check_qos=not subscription_events,
        )
        self._pub = self.create_publisher(T.DiagnosticArray, DIAGNOSTICS_TOPIC, DIAGNOSTICS_QOS)
        self._trend_pub = self.create_publisher(
            T.DiagnosticArray, INDICATORS_TOPIC, DIAGNOSTICS_QOS
        )
        self.create_timer(1.0 / p['publish_rate_hz'], self._on_timer)
        params.ParameterHandler(
            self, COMPARISON_PARAMS, validate=self._validate_changes, apply=self._apply_changes
        )
        self.startup_message = (
            f'comparing {self.resolve_topic_name(VIBRATION_TOPIC)} with '
            f'{self.resolve_topic_name(PREDICTED_MESH_TOPIC)} for gear set {gearset.name!r} '
            f'({"baseline " + p["baseline_file"] if p["baseline_file"] else "learning baseline"});'
            f' diagnostics on {DIAGNOSTICS_TOPIC} as {config.hardware_id!r}'
        )

    # ------------------------------------------------------------------ parameters
    def _validate_changes(self, changes: dict[str, Any]) -> str | None:
        try:
            comparison.changed_config(self.pipeline.config, changes)
        except (ValueError, TypeError) as exc:
            return str(exc)
        return None

    def _apply_changes(self, changes: dict[str, Any]) -> None:
        self.feed.reconfigure(comparison.changed_config(self.pipeline.config, changes))

    def analysis_description(self) -> dict[str, Any]:
        """What this node adds to the gearbox description
        (:func:`~planetary_monitor.monitoring.comparison.analysis_description`).

        Returns
        -------
        dict
            The analysed channel, the monitoring parameters that differ from the defaults and
            the baseline given in ``baseline_file``.
        """
        baseline = self.pipeline.baseline if self.params['baseline_file'] else None
        return comparison.analysis_description(self.pipeline.config, baseline)

    @property
    def rejected(self) -> int:
        """Messages rejected so far."""
        return self.feed.rejected

    @property
    def lost(self) -> int:
        """Messages dropped from the full inbox so far."""
        return self.feed.lost

    # ------------------------------------------------------------------ inputs
    def _now_s(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _on_vibration(self, msg) -> None:
        block = self._decode_block(VIBRATION_TOPIC, msg)
        if block is not None:
            self.feed.add_vibration(block, self._now_s())

    def _on_predicted(self, msg) -> None:
        block = self._decode_block(PREDICTED_MESH_TOPIC, msg)
        if block is not None:
            self.feed.add_predicted(block, self._now_s())

    def _decode_block(self, topic: str, msg):
        """The block of a Float64MultiArray, or None (rejected: malformed, or more values
        than ``max_block_samples``, checked before decoding)."""
        n = len(msg.data)
        if n > self._max_block_samples:
            reason = f'block of {n} values exceeds max_block_samples ({self._max_block_samples})'
            self.feed.reject(topic, reason, self._now_s())
            return None
        try:
            return from_multiarray(msg)
        except WireFormatError as exc:
            self.feed.reject(topic, str(exc), self._now_s())
            return None

    def _on_speed(self, msg) -> None:
        try:
            sample = speed_from_joint_state(msg, self._joint)
        except WireFormatError as exc:
            self.feed.reject(INPUT_SPEED_TOPIC, str(exc), self._now_s())
            return
        self.feed.add_speed(sample.stamp_s, sample.speed_rad_s, self._now_s())

    # ------------------------------------------------------------------ output
    def _log_reject(self, topic: str, reason: str) -> None:
        self.get_logger().warning(
            f'rejected a message on {self.resolve_topic_name(topic)}: {reason}',
            throttle_duration_sec=5.0,
        )

    def _log_error(self, topic: str, exc: Exception) -> None:
        self.get_logger().error(
            f'pipeline failed on a {topic} message: {type(exc).__name__}: {exc}',
            throttle_duration_sec=5.0,
        )

    def _publish_trend(self, end_s: float, status) -> None:
        self._trend_pub.publish(to_diagnostic_array(end_s, [status], self._types))

    def _on_timer(self) -> None:
        now = self._now_s()
        statuses = self.feed.statuses(now)
        self._pub.publish(to_diagnostic_array(now, statuses, self._types))
        log = self.get_logger()
        for level, text in self._level_changes(statuses):
            # one call site per severity (rclpy's rule)
            if level == Level.ERROR:
                log.error(text)
            elif level == Level.WARN:
                log.warning(text)
            else:
                log.info(text)

    def destroy_node(self) -> None:
        """Stop the pipeline's thread, save the learned baseline if asked, destroy the node."""
        feed = getattr(self, 'feed', None)
        if feed is not None:
            feed.close()
        path = getattr(self, 'params', {}).get('baseline_save_file')
        if path and self.pipeline is not None:
            try:
                self.pipeline.baseline.save(path)
                self.get_logger().info(f'baseline saved to {path}')
            except (BaselineError, OSError) as exc:
                self.get_logger().warning(f'baseline not saved: {exc}')
        super().destroy_node()


main = runtime.node_main('spectral_comparison_node', [SpectralComparisonNode])


if __name__ == '__main__':
    sys.exit(main())
