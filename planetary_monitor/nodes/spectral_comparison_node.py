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
callbacks only decode and enqueue; the pipeline runs on a worker thread fed through a
:class:`~planetary_monitor.nodes.inbox.BoundedInbox` (at most ``inbox_max_messages`` messages
and ``inbox_max_samples`` samples; when full the oldest are dropped and reported as lost under
``data quality``), so memory stays bounded however fast the messages come.

Parameters (:data:`~planetary_monitor.nodes.param_tables.COMPARISON_PARAMS`): the fields of
:class:`~planetary_monitor.monitoring.pipeline.PipelineConfig` (descriptors generated from the
dataclass and ``PIPELINE_PARAM_DOCS``) plus ``gearset``, ``gearset_overrides``,
``baseline_file``, ``baseline_save_file``, ``input_joint``, ``publish_rate_hz``,
``max_block_samples``, ``inbox_max_messages`` and ``inbox_max_samples``.
Thresholds can be changed at run time (``ros2 param set``); the
new :class:`PipelineConfig` is validated first and a bad value is refused with the reason.
"""

from __future__ import annotations

import dataclasses
import sys
import threading
import time
from typing import Any

from rclpy.node import Node

from planetary_monitor.errors import WireFormatError
from planetary_monitor.io.description import non_default_fields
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
from planetary_monitor.monitoring.pipeline import (
    Baseline,
    BaselineError,
    MonitoringPipeline,
    PipelineConfig,
)
from planetary_monitor.monitoring.trend import trend_status
from planetary_monitor.nodes import params, runtime
from planetary_monitor.nodes.inbox import BoundedInbox
from planetary_monitor.nodes.param_tables import COMPARISON_PARAMS, NODE_SET_FIELDS
from planetary_monitor.nodes.params import StartupError
from planetary_monitor.nodes.qos import (
    BLOCK_QOS,
    DIAGNOSTICS_QOS,
    SPEED_QOS,
    PublisherWatch,
    subscription_event_callbacks,
)
from planetary_monitor.status import Level

__all__ = ['SpectralComparisonNode', 'main']

NODE_NAME = 'spectral_comparison_node'

_CONFIG_FIELDS = frozenset(PipelineConfig.field_names()) - NODE_SET_FIELDS
#: Identity fields, left out of the description's "pipeline parameters".
_IDENTITY_FIELDS = frozenset({'namespace', 'hardware_id'})


class SpectralComparisonNode(Node):
    """Thin node over :class:`~planetary_monitor.monitoring.pipeline.MonitoringPipeline`."""

    def __init__(self, *, subscription_events: bool = True, **kwargs: Any):
        """``subscription_events=False`` leaves out rclpy's QoS event handlers of the
        subscriptions (the ``monitor`` process; see
        :func:`~planetary_monitor.nodes.qos.subscription_event_callbacks`); other keyword
        arguments go to :class:`rclpy.node.Node`."""
        super().__init__(kwargs.pop('node_name', NODE_NAME), **kwargs)
        self.pipeline: MonitoringPipeline | None = None
        try:
            self._setup(subscription_events)
        except BaseException:
            self.destroy_node()
            raise

    def _setup(self, subscription_events: bool) -> None:
        self._types = rclpy_types()
        p = params.declare_parameters(self, COMPARISON_PARAMS)
        self.params = p
        gearset = params.load_gearset_param(p, self.get_logger().name)
        fields = {k: p[k] for k in _CONFIG_FIELDS}
        namespace, default_hardware_id = params.rig_identity(self.get_namespace())
        if not p['hardware_id'] or 'hardware_id' not in runtime.parameter_overrides(self):
            fields['hardware_id'] = default_hardware_id  # several rigs: the namespace
        fields['namespace'] = namespace  # status names 'rig2/planetary_monitor: ...'
        try:
            config = PipelineConfig(**fields)
        except (ValueError, TypeError) as exc:
            raise StartupError(f'invalid parameters: {exc}', self.get_logger().name) from None
        baseline = None
        if p['baseline_file']:
            try:
                baseline = Baseline.load(p['baseline_file'])
            except BaselineError as exc:
                raise StartupError(
                    f"invalid parameter 'baseline_file': {exc}", self.get_logger().name
                ) from None
        self.pipeline = MonitoringPipeline(gearset, config, baseline)
        # The pipeline runs on a worker thread of its own, fed in arrival order: the
        # subscription callbacks only decode and enqueue, so they never hold the executor
        # (a long callback holds a pool thread of the `monitor` process's
        # MultiThreadedExecutor, and the other nodes' callbacks wait behind it; see
        # planetary_monitor.nodes.monitor). The lock guards the pipeline between the worker
        # and the timer.
        self._lock = threading.Lock()
        self._inbox = BoundedInbox(p['inbox_max_messages'], p['inbox_max_samples'])
        self._max_block_samples = p['max_block_samples']
        self._worker = threading.Thread(
            target=self._work, name='spectral_comparison.pipeline', daemon=True
        )
        self._worker.start()
        self._joint = p['input_joint']
        self._levels: dict[str, Level] = {}
        self.rejected = 0
        self.lost = 0
        events = subscription_events
        self.create_subscription(
            self._types.Float64MultiArray,
            VIBRATION_TOPIC,
            self._on_vibration,
            BLOCK_QOS,
            event_callbacks=subscription_event_callbacks(events),
        )
        self.create_subscription(
            self._types.Float64MultiArray,
            PREDICTED_MESH_TOPIC,
            self._on_predicted,
            BLOCK_QOS,
            event_callbacks=subscription_event_callbacks(events),
        )
        self.create_subscription(
            self._types.JointState,
            INPUT_SPEED_TOPIC,
            self._on_speed,
            SPEED_QOS,
            event_callbacks=subscription_event_callbacks(events),
        )
        # Without the event handlers the watch reports what they would have (QoS); with
        # them it still reports publishers of another type (no DDS event for those).
        self.publisher_watch = PublisherWatch(
            self,
            [
                (VIBRATION_TOPIC, self._types.Float64MultiArray, BLOCK_QOS),
                (PREDICTED_MESH_TOPIC, self._types.Float64MultiArray, BLOCK_QOS),
                (INPUT_SPEED_TOPIC, self._types.JointState, SPEED_QOS),
            ],
            check_qos=not events,
        )
        self._pub = self.create_publisher(
            self._types.DiagnosticArray, DIAGNOSTICS_TOPIC, DIAGNOSTICS_QOS
        )
        self._trend_pub = self.create_publisher(
            self._types.DiagnosticArray, INDICATORS_TOPIC, DIAGNOSTICS_QOS
        )
        self.create_timer(1.0 / p['publish_rate_hz'], self._on_timer)
        params.ParameterHandler(
            self, COMPARISON_PARAMS, validate=self._validate_changes, apply=self._apply_changes
        )
        self.startup_message = (
            f'comparing {self.resolve_topic_name(VIBRATION_TOPIC)} with '
            f'{self.resolve_topic_name(PREDICTED_MESH_TOPIC)} for gear set {gearset.name!r} '
            f'({"baseline " + p["baseline_file"] if p["baseline_file"] else "learning baseline"});'
            ' '
            f'diagnostics on {DIAGNOSTICS_TOPIC} as {config.hardware_id!r}'
        )

    # ------------------------------------------------------------------ parameters
    def _validate_changes(self, changes: dict[str, Any]) -> str | None:
        fields = {k: v for k, v in changes.items() if k in _CONFIG_FIELDS}
        if fields:
            try:
                dataclasses.replace(self.pipeline.config, **fields)
            except (ValueError, TypeError) as exc:
                return str(exc)
        return None

    def _apply_changes(self, changes: dict[str, Any]) -> None:
        fields = {k: v for k, v in changes.items() if k in _CONFIG_FIELDS}
        if fields:
            # Safe: the pipeline reads self.config at every call; the fields that shape its
            # state (window, baseline bins ...) are read-only.
            with self._lock:
                self.pipeline.config = dataclasses.replace(self.pipeline.config, **fields)

    def analysis_description(self) -> dict[str, Any]:
        """What this node adds to the gearbox description
        (:mod:`planetary_monitor.io.description`): the analysed channel, the monitoring
        parameters that differ from the defaults and the baseline given in ``baseline_file``."""
        config = self.pipeline.config
        changed = non_default_fields(config)
        out = {
            'channel': config.channel,
            'pipeline': {
                k: v for k, v in changed.items() if k not in _IDENTITY_FIELDS | {'channel'}
            },
        }
        if self.params['baseline_file']:
            out['baseline'] = self.pipeline.baseline.to_dict()
        return out

    # ------------------------------------------------------------------ inputs
    def _now_s(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _reject(self, topic: str, reason: str) -> None:
        self.rejected += 1
        self._inbox.put(
            topic, (topic, self.pipeline.reject, (self._now_s(), f'{topic}: {reason}'), None)
        )
        self.get_logger().warning(
            f'rejected a message on {self.resolve_topic_name(topic)}: {reason}',
            throttle_duration_sec=5.0,
        )

    def _decode_block(self, topic: str, msg):
        """The block of a Float64MultiArray, or None (rejected: malformed, or more values
        than ``max_block_samples``, checked before decoding)."""
        n = len(msg.data)
        if n > self._max_block_samples:
            self._reject(
                topic, f'block of {n} values exceeds max_block_samples ({self._max_block_samples})'
            )
            return None
        try:
            return from_multiarray(msg)
        except WireFormatError as exc:
            self._reject(topic, str(exc))
            return None

    def _on_vibration(self, msg) -> None:
        block = self._decode_block(VIBRATION_TOPIC, msg)
        if block is not None:
            self._inbox.put(
                VIBRATION_TOPIC,
                (VIBRATION_TOPIC, self.pipeline.add_vibration, (block,), self._now_s()),
                block.samples.size,
            )

    def _on_predicted(self, msg) -> None:
        block = self._decode_block(PREDICTED_MESH_TOPIC, msg)
        if block is not None:
            self._inbox.put(
                PREDICTED_MESH_TOPIC,
                (PREDICTED_MESH_TOPIC, self.pipeline.add_predicted, (block,), self._now_s()),
                block.samples.size,
            )

    def _on_speed(self, msg) -> None:
        try:
            sample = speed_from_joint_state(msg, self._joint)
        except WireFormatError as exc:
            self._reject(INPUT_SPEED_TOPIC, str(exc))
            return
        self._inbox.put(
            INPUT_SPEED_TOPIC,
            (
                INPUT_SPEED_TOPIC,
                self.pipeline.add_speed,
                (sample.stamp_s, sample.speed_rad_s),
                self._now_s(),
            ),
        )

    def _work(self) -> None:
        """The pipeline's thread: messages in arrival order, until None."""
        while True:
            item = self._inbox.get()
            if item is None:
                return
            topic, call, args, received_s = item
            with self._lock:
                self._report_lost()
                if received_s is None:
                    self._guard(topic, call, *args)
                else:
                    self._guard(topic, call, *args, received_s=received_s)
            self._inbox.task_done()

    def _report_lost(self) -> None:
        """Messages dropped from the full inbox go to the pipeline's data quality (lock held)."""
        lost = self._inbox.take_lost()
        if lost:
            self.lost += sum(lost.values())
            what = ', '.join(f'{n} on {topic}' for topic, n in sorted(lost.items()))
            self.pipeline.count_lost(f'inbox full, oldest dropped: {what}', sum(lost.values()))

    def wait_idle(self, timeout_s: float = 10.0) -> bool:
        """Wait until every message received so far has been through the pipeline."""
        deadline = time.monotonic() + timeout_s
        while self._inbox.unfinished:
            if time.monotonic() > deadline:
                return False
            time.sleep(0.01)
        return True

    def _guard(self, topic: str, call, *args, **kwargs) -> None:
        """The pipeline must not take the node down: an exception is logged and counted.
        Staleness is judged on the node clock at arrival (``received_s``), so replayed
        recordings with old stamps are fresh while they flow."""
        try:
            result = call(*args, **kwargs)
            if topic == VIBRATION_TOPIC and result:
                for window in result:  # one trend record per completed window
                    status = trend_status(window, self.pipeline.config)
                    self._trend_pub.publish(
                        to_diagnostic_array(window.end_s, [status], self._types)
                    )
        except Exception as exc:  # noqa: BLE001
            self.get_logger().error(
                f'pipeline failed on a {topic} message: {type(exc).__name__}: {exc}',
                throttle_duration_sec=5.0,
            )
            self._reject(topic, f'not analysable ({type(exc).__name__}: {exc})')

    # ------------------------------------------------------------------ output
    def _on_timer(self) -> None:
        now = self._now_s()
        with self._lock:
            self._report_lost()
            statuses = self.pipeline.statuses(now)
        self._pub.publish(to_diagnostic_array(now, statuses, self._types))
        self._log_changes(statuses)

    def _log_changes(self, statuses) -> None:
        log = self.get_logger()
        for s in statuses:
            old = self._levels.get(s.name)
            if old == s.level:
                continue
            self._levels[s.name] = s.level
            if old is None and s.level in (Level.OK, Level.STALE):
                continue
            text = f'{s.name}: {s.level.name}: {s.message}'
            if s.level == Level.ERROR:
                log.error(text)
            elif s.level == Level.WARN:
                log.warning(text)
            else:
                log.info(text)

    def destroy_node(self) -> None:
        worker = getattr(self, '_worker', None)
        if worker is not None and worker.is_alive():
            self._inbox.put('', None, 0)
            worker.join(timeout=30.0)
        path = getattr(self, 'params', {}).get('baseline_save_file')
        if path and self.pipeline is not None:
            try:
                self.pipeline.baseline.save(path)
                self.get_logger().info(f'baseline saved to {path}')
            except (BaselineError, OSError) as exc:
                self.get_logger().warning(f'baseline not saved: {exc}')
        super().destroy_node()


def main(args: list[str] | None = None) -> int:
    """``ros2 run planetary_monitor spectral_comparison_node [--ros-args ...]``."""
    return runtime.run_nodes([SpectralComparisonNode], args=args)


if __name__ == '__main__':
    sys.exit(main())
