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

Parameters: the fields of :class:`~planetary_monitor.monitoring.pipeline.PipelineConfig`
(descriptors generated from the dataclass and :data:`PIPELINE_PARAM_DOCS`) plus ``gearset``,
``gearset_overrides``, ``baseline_file``, ``baseline_save_file``, ``input_joint``,
``publish_rate_hz``, ``max_block_samples``, ``inbox_max_messages`` and ``inbox_max_samples``.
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
from scipy.signal import get_window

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
from planetary_monitor.nodes.params import ParamSpec, StartupError, non_negative, positive
from planetary_monitor.nodes.qos import (
    BLOCK_QOS,
    DIAGNOSTICS_QOS,
    SPEED_QOS,
    PublisherWatch,
    subscription_event_callbacks,
)
from planetary_monitor.status import Level

__all__ = ['SpectralComparisonNode', 'PARAMS', 'PIPELINE_PARAM_DOCS', 'pipeline_specs', 'main']

NODE_NAME = 'spectral_comparison_node'


def _window_ok(name: str) -> str | None:
    try:
        get_window(name, 16)
    except (ValueError, TypeError) as exc:
        return f'is not a scipy.signal window ({exc})'
    return None


# name: (meaning, read_only, range, check)
PIPELINE_PARAM_DOCS: dict[str, tuple[str, bool, tuple[float, float] | None, Any]] = {
    'hardware_id': (
        '`hardware_id` of every published DiagnosticStatus (the monitored gearbox); '
        "when not given or '', the node namespace (`rig2` in `/rig2`; `planetary_gearbox` at "
        'the root)',
        True,
        None,
        None,
    ),
    'channel': ("vibration channel analysed ('' = the first of the block)", True, None, None),
    'window_s': ('analysis window length [s]', True, None, positive),
    'window_revs': (
        'analysis window length in input-shaft revolutions (0 = use window_s); '
        'keeps the order resolution constant across speeds',
        True,
        None,
        non_negative,
    ),
    'overlap': ('overlap of successive windows, 0 <= overlap < 1', True, (0.0, 0.99), None),
    'window_function': (
        'spectral window (any scipy.signal.get_window name)',
        True,
        None,
        _window_ok,
    ),
    'averages': ('Welch segments per window (50 % overlap)', True, (1, 1000), None),
    'n_harmonics': ('mesh harmonics examined', True, (1, 100), None),
    'n_sidebands': ('sidebands per side and harmonic', True, (1, 100), None),
    'speed_tolerance': (
        'relative deviation of the measured from the expected mesh frequency '
        'for WARN (ERROR at 3x)',
        False,
        (0.0, 1.0),
        positive,
    ),
    'speed_search_fraction': (
        'search band for the measured mesh frequency, relative to f_m',
        False,
        (0.0, 1.0),
        positive,
    ),
    'order_tracking_threshold': (
        'relative speed variation in a window above which the spectrum is order-tracked',
        False,
        (0.0, 10.0),
        positive,
    ),
    'min_snr_db': (
        'a spectral line is present this far above the noise floor [dB]',
        False,
        (0.0, 200.0),
        None,
    ),
    'predicted_line_fraction': (
        'predicted lines weaker than this fraction of the strongest are ignored',
        False,
        (0.0, 1.0),
        positive,
    ),
    'sideband_warn_db': ('sideband rise over the baseline for WARN [dB]', False, None, None),
    'sideband_error_db': (
        'sideband rise over the baseline for ERROR [dB] (>= warn)',
        False,
        None,
        None,
    ),
    'level_warn_db': ('RMS rise over the baseline for WARN [dB]', False, None, None),
    'level_error_db': ('RMS rise over the baseline for ERROR [dB] (>= warn)', False, None, None),
    'baseline_windows': ('healthy windows learned per speed bin', True, (1, 100000), None),
    'baseline_speed_bin_rpm': ('width of a baseline speed bin [rpm]', True, None, positive),
    'stale_after_s': (
        'an input is STALE after this long without a message [s]',
        False,
        None,
        positive,
    ),
    'full_scale': (
        'sensor full scale for clipping detection [m/s^2]; 0 = unknown',
        False,
        None,
        non_negative,
    ),
    'clip_warn_fraction': (
        'fraction of clipped samples for a data-quality WARN',
        False,
        (0.0, 1.0),
        None,
    ),
    'nonfinite_error_fraction': (
        'fraction of NaN/inf samples tolerated before a data-quality ERROR',
        False,
        (0.0, 1.0),
        None,
    ),
    'min_speed_rpm': (
        'below this input speed the spectral checks are not run [rpm]',
        False,
        None,
        non_negative,
    ),
    'input_delay_s': (
        'a window is analysed once this much more data has arrived, so that speed '
        'and prediction messages up to its end are in [s]',
        True,
        None,
        non_negative,
    ),
    'max_speed_rpm': (
        'input speeds beyond this magnitude are implausible: rejected as data-quality '
        'events, never used [rpm] (default 30000, above any industrial planetary input shaft)',
        False,
        None,
        positive,
    ),
    'max_window_s': (
        'longest analysis window [s] (caps window_revs at low speed)',
        True,
        None,
        positive,
    ),
    'max_spectrum_points': (
        'most samples in an analysis window and in its order-tracking grid; beyond it the '
        'data are not analysed (a data-quality event)',
        True,
        (1024, 2**30),
        None,
    ),
    'alarm_k': (
        'a level (WARN, ERROR) is raised when it holds in alarm_k of the last alarm_n windows',
        True,
        (1, 1000),
        None,
    ),
    'alarm_n': ('windows of the k-of-n persistence rule (>= alarm_k)', True, (1, 1000), None),
    'clear_windows': (
        'an active level clears after this many consecutive windows below it',
        True,
        (1, 1000),
        None,
    ),
    'hysteresis_db': (
        'for the dB-graded checks a window is below a level only this far under its '
        'threshold [dB]',
        False,
        (0.0, 100.0),
        None,
    ),
    'namespace': (  # not a parameter: the node's own namespace (NODE_SET_FIELDS)
        "prefix of the status names: 'rig2' publishes 'rig2/planetary_monitor: <check>' "
        "('' = 'planetary_monitor: <check>')",
        True,
        None,
        None,
    ),
    'gear_warn_db': (
        'gear condition: rise of a shaft average (NA4, FM4, residual energy) over the '
        'baseline for WARN [dB]',
        False,
        None,
        positive,
    ),
    'gear_error_db': ('gear condition: rise for ERROR [dB] (>= warn)', False, None, None),
    'localisation_margin_db': (
        'a member is named only when its evidence leads every other member by this much [dB]; '
        "else the status says 'unlocalised'",
        False,
        (0.0, 100.0),
        None,
    ),
    'tsa_samples_per_tooth': (
        'time-synchronous averages: points per mesh cycle of the angular resampling',
        True,
        (4, 256),
        None,
    ),
    'tsa_reference': (
        "mesh phase of the synchronous averages: 'speed' (integrated input speed) or "
        "'mesh_line' (tracked on the mesh line, when the speed input is only nominal)",
        True,
        None,
        None,
    ),
    'severity_group': (
        'ISO 20816-3 machine group for the vibration-severity zones: 1 (300 kW - 50 MW) or '
        '2 (15 - 300 kW)',
        False,
        (1, 2),
        None,
    ),
    'severity_foundation': (
        "ISO 20816-3 foundation: 'rigid' or 'flexible' (lowest machine-foundation mode below "
        '1.25 x the running frequency)',
        False,
        None,
        None,
    ),
    'severity_ab_mm_s': (
        'explicit zone boundary A/B [mm/s RMS]; 0 = from the ISO 20816-3 table',
        False,
        None,
        non_negative,
    ),
    'severity_bc_mm_s': (
        'explicit zone boundary B/C [mm/s RMS]; 0 = table',
        False,
        None,
        non_negative,
    ),
    'severity_cd_mm_s': (
        'explicit zone boundary C/D [mm/s RMS]; 0 = table',
        False,
        None,
        non_negative,
    ),
    'severity_f_lo_hz': (
        'lower edge of the velocity band [Hz] (ISO 20816-1: 10)',
        False,
        None,
        positive,
    ),
    'severity_f_hi_hz': (
        'upper edge of the velocity band [Hz] (ISO 20816-1: 1000)',
        False,
        None,
        positive,
    ),
}

_TYPES = {'str': str, 'float': float, 'int': int, 'bool': bool}


#: PipelineConfig fields the node sets itself, not parameters: ``namespace`` is the node's.
NODE_SET_FIELDS = frozenset({'namespace'})
#: Identity fields, left out of the description's "pipeline parameters".
_IDENTITY_FIELDS = frozenset({'namespace', 'hardware_id'})


def pipeline_specs() -> tuple[ParamSpec, ...]:
    """One :class:`ParamSpec` per :class:`PipelineConfig` field, in field order (but the
    fields of :data:`NODE_SET_FIELDS`)."""
    specs = []
    for f in dataclasses.fields(PipelineConfig):
        if f.name in NODE_SET_FIELDS:
            continue
        default = f.default
        type_ = _TYPES.get(f.type if isinstance(f.type, str) else getattr(f.type, '__name__', ''))
        if type_ is float:
            default = float(default)
        doc, read_only, rng, check = PIPELINE_PARAM_DOCS.get(
            f.name,
            (
                'pipeline parameter (see planetary_monitor/monitoring/pipeline.py)',
                True,
                None,
                None,
            ),
        )
        specs.append(ParamSpec(f.name, default, doc, read_only=read_only, range=rng, check=check))
    return tuple(specs)


PARAMS: tuple[ParamSpec, ...] = (
    *params.gearset_specs(),
    params.input_joint_spec(),
    ParamSpec(
        'baseline_file',
        '',
        'healthy baseline to compare with (JSON written by '
        "baseline_save_file or `planetary-monitor`); '' = learn it on line",
        read_only=True,
    ),
    ParamSpec(
        'baseline_save_file',
        '',
        "write the learned baseline here at shutdown ('' = do not)",
        read_only=True,
    ),
    ParamSpec(
        'publish_rate_hz',
        1.0,
        '/diagnostics publication rate [Hz]',
        range=(0.01, 100.0),
        read_only=True,
    ),
    ParamSpec(
        'max_block_samples',
        2**20,
        'blocks with more values than this are rejected before decoding (a data-quality '
        'event); 2^20 holds 10 s of 3 channels at 25.6 kS/s',
        range=(16, 2**28),
        read_only=True,
    ),
    ParamSpec(
        'inbox_max_messages',
        1024,
        'messages queued for the pipeline at most; when full the oldest are dropped and '
        'counted as lost under data quality',
        range=(1, 1000000),
        read_only=True,
    ),
    ParamSpec(
        'inbox_max_samples',
        2**22,
        'samples queued for the pipeline at most (bounds its memory: 32 MiB at the default); '
        'when full the oldest messages are dropped and counted as lost',
        range=(16, 2**30),
        read_only=True,
    ),
    *pipeline_specs(),
)

_CONFIG_FIELDS = frozenset(PipelineConfig.field_names()) - NODE_SET_FIELDS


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
        p = params.declare_parameters(self, PARAMS)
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
            self, PARAMS, validate=self._validate_changes, apply=self._apply_changes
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
