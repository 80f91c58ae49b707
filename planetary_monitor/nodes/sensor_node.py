"""``sensor_node``: publishes measured vibration blocks and the input speed.

Reads samples from the source named by parameter ``source`` (:mod:`planetary_monitor.sources`:
``virtual_rig``, ``file``, ``daq``) and publishes, from a timer at ``block_rate_hz``,

* ``gearbox/vibration`` (``std_msgs/Float64MultiArray`` sample blocks, m/s^2) of
  ``sample_rate_hz / block_rate_hz`` samples, stamped without drift (first sample at
  ``t0 + samples_so_far / fs``, ``t0`` from the node clock at start), sequence +1 per block;
* ``gearbox/input_speed`` (``sensor_msgs/JointState``, joint ``input_joint``, rad/s) with
  every block (stamp = the block's), and also at ``speed_rate_hz`` if > 0, when the source
  knows the speed;
* ``gearbox/description`` (``std_msgs/String``, latched: ``transient_local``, keep-last 1,
  published once at start, like ``robot_description``): what is monitored, the gear-set file
  (text, name, SHA-256, overrides) and the channels
  (:class:`~planetary_monitor.io.description.GearboxDescription`), so that a recording made
  with ``planetary-monitor record`` carries its gearbox.

The node is thin: :func:`~planetary_monitor.sources.source_from_params` opens the source its
parameters name (the one dispatch on the kind), and the source and
:class:`~planetary_monitor.sources.BlockStreamer` (ROS-free) do the work. See docs/nodes.md.
"""

from __future__ import annotations

import math
import sys
from typing import Any

from rclpy.node import Node
from std_msgs.msg import String

from planetary_monitor.errors import WireFormatError
from planetary_monitor.io.description import DESCRIPTION_TOPIC, GearboxDescription
from planetary_monitor.io.wire_format import (
    INPUT_SPEED_TOPIC,
    VIBRATION_TOPIC,
    rclpy_types,
    to_joint_state,
    to_multiarray,
)
from planetary_monitor.nodes import params, runtime
from planetary_monitor.nodes._periodic import PeriodicThread
from planetary_monitor.nodes.param_tables import SENSOR_PARAMS
from planetary_monitor.nodes.params import StartupError
from planetary_monitor.nodes.qos import BLOCK_QOS, DESCRIPTION_QOS, SPEED_QOS
from planetary_monitor.sources import BlockStreamer, source_from_params

__all__ = ['SensorNode', 'main']

NODE_NAME = 'sensor_node'


class SensorNode(Node):
    """Vibration and speed publisher over a :class:`~planetary_monitor.sources.SampleSource`.

    Parameters
    ----------
    sample_source : SampleSource, optional
        An already opened source (tests); else the one the ``source`` parameter names.
    analysis : dict, optional
        ``{'channel', 'pipeline', 'baseline'}`` of the comparison node analysing this sensor,
        for the description (the ``monitor`` process passes it).
    **kwargs
        For :class:`rclpy.node.Node` (``parameter_overrides``, ``context``, ``namespace`` ...).
    """

    def __init__(self, sample_source=None, *, analysis=None, **kwargs: Any):
        super().__init__(kwargs.pop('node_name', NODE_NAME), **kwargs)
        self.source = None
        try:
            self._setup(sample_source, analysis)
        except BaseException:
            self.destroy_node()
            raise

    def _setup(self, source, analysis) -> None:
        self._types = rclpy_types()
        p = self.params = params.declare_parameters(self, SENSOR_PARAMS)
        if source is None:
            with params.startup_errors(self):  # names the parameter, or the source kind
                source = source_from_params(p)
        self.source = source
        fs = float(source.sample_rate_hz)
        block_size = int(round(fs / p['block_rate_hz']))
        if block_size < 1:
            raise StartupError(
                f"invalid parameter 'block_rate_hz': {p['block_rate_hz']} Hz is "
                f'more than the sample rate {fs:g} Hz',
                self.get_logger().name,
            )
        self.streamer = BlockStreamer(source, block_size)
        self._joint = p['input_joint']
        self._last_speed = math.nan
        T = self._types
        self._pub_block = self.create_publisher(T.Float64MultiArray, VIBRATION_TOPIC, BLOCK_QOS)
        self._pub_speed = self.create_publisher(T.JointState, INPUT_SPEED_TOPIC, SPEED_QOS)
        with params.startup_errors(self, "invalid parameter 'gearset': "):
            self.description = GearboxDescription.for_gearset(
                p['gearset'], p['gearset_overrides'], channels=source.channels, **(analysis or {})
            )
        self._pub_description = self.create_publisher(String, DESCRIPTION_TOPIC, DESCRIPTION_QOS)
        self._pub_description.publish(String(data=self.description.to_yaml()))
        # The source is read and the blocks published by a thread of the node's own, paced at
        # block_rate_hz (the streamer decides what is due by the node clock): reading a source
        # (the virtual rig integrates the model) takes tens of ms (nodes/_periodic.py).
        self._producer = PeriodicThread(
            self, 1.0 / p['block_rate_hz'], self._on_timer, 'sensor_node.source'
        ).start()
        if p['speed_rate_hz'] > 0:
            self._speed_timer = self.create_timer(1.0 / p['speed_rate_hz'], self._on_speed_timer)
        params.ParameterHandler(self, SENSOR_PARAMS)
        self.startup_message = (
            f'source {p["source"]}: {len(source.channels)} channel(s) '
            f'({",".join(source.channels)}) at {fs:g} Hz, blocks of {block_size} samples '
            f'every {block_size / fs * 1e3:.4g} ms on {self.resolve_topic_name(VIBRATION_TOPIC)}'
        )

    def _now_s(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _on_timer(self) -> None:
        now = self._now_s()
        if now <= 0.0:  # use_sim_time before the first /clock message
            return
        log, jumps = self.get_logger(), self.streamer.jumps
        try:
            blocks = self.streamer.poll(now)
        except Exception as exc:  # noqa: BLE001 - a failing source must not kill the node
            log.error(
                f'source read failed: {type(exc).__name__}: {exc}', throttle_duration_sec=5.0
            )
            return
        if self.streamer.jumps != jumps:
            log.warning(
                'the stream was more than 2 s off the clock (a stall, or '
                'the clock jumped); re-anchored: a time jump in the blocks',
                throttle_duration_sec=10.0,
            )
        for block in blocks:
            self._pub_block.publish(to_multiarray(block, self._types))
            if math.isfinite(block.input_speed_rad_s):
                self._last_speed = block.input_speed_rad_s
                # the block's mean speed, stamped at the block's mid-time (docs/wire_format.md)
                self._publish_speed(
                    block.stamp_s + 0.5 * block.duration_s, block.input_speed_rad_s
                )
        if self.streamer.exhausted:
            log.info(
                f'end of the recording after {self.streamer.sequence} blocks; publishing stopped'
            )
            self._producer.request_stop()

    def _on_speed_timer(self) -> None:
        if math.isfinite(self._last_speed):
            self._publish_speed(self._now_s(), self._last_speed)

    def _publish_speed(self, stamp_s: float, speed_rad_s: float) -> None:
        try:
            msg = to_joint_state(stamp_s, speed_rad_s, self._joint, self._types)
        except WireFormatError as exc:
            self.get_logger().warning(f'speed not published: {exc}', throttle_duration_sec=5.0)
            return
        self._pub_speed.publish(msg)

    def destroy_node(self) -> None:
        """Stop the source thread and close the source, then destroy the node."""
        producer = getattr(self, '_producer', None)
        if producer is not None:
            producer.stop()
        try:
            if self.source is not None:
                self.source.close()
        except Exception as exc:  # noqa: BLE001 - closing must not mask the shutdown
            self.get_logger().warning(f'closing the source failed: {exc}')
        super().destroy_node()


main = runtime.node_main('sensor_node', [SensorNode])


if __name__ == '__main__':
    sys.exit(main())
