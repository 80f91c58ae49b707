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

The node is thin: the source and :class:`~planetary_monitor.sources.BlockStreamer` (ROS-free)
do the work. See docs/nodes.md.
"""

from __future__ import annotations

import math
import sys
from typing import Any

from rclpy.node import Node
from std_msgs.msg import String

from planetary_monitor.errors import GearSetError, WireFormatError
from planetary_monitor.gearbox.kinematics import kinematics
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
from planetary_monitor.sources import (
    BlockStreamer,
    SourceError,
    make_source,
)
from planetary_monitor.sources.rig_parts import RigConditions, SpeedProfile, parse_faults

__all__ = ['SensorNode', 'main']

NODE_NAME = 'sensor_node'


class SensorNode(Node):
    """Vibration and speed publisher over a :class:`~planetary_monitor.sources.SampleSource`."""

    def __init__(self, sample_source=None, *, analysis=None, **kwargs: Any):
        """``sample_source``: an already opened source (tests); else the ``source`` parameter's.
        ``analysis``: ``{'channel', 'pipeline', 'baseline'}`` of the comparison node analysing
        this sensor, for the description (the ``monitor`` process passes it). Other keyword
        arguments go to :class:`rclpy.node.Node` (``parameter_overrides``, ``context``,
        ``namespace`` ...)."""
        super().__init__(kwargs.pop('node_name', NODE_NAME), **kwargs)
        self.source = None
        try:
            self._setup(sample_source, analysis)
        except BaseException:
            self.destroy_node()
            raise

    def _setup(self, source, analysis) -> None:
        self._types = rclpy_types()
        p = params.declare_parameters(self, SENSOR_PARAMS)
        self.params = p
        self.source = source if source is not None else self._open_source(p)
        fs = float(self.source.sample_rate_hz)
        block_size = int(round(fs / p['block_rate_hz']))
        if block_size < 1:
            raise StartupError(
                f"invalid parameter 'block_rate_hz': {p['block_rate_hz']} Hz is "
                f'more than the sample rate {fs:g} Hz',
                self.get_logger().name,
            )
        self.streamer = BlockStreamer(self.source, block_size)
        self._joint = p['input_joint']
        self._pub_block = self.create_publisher(
            self._types.Float64MultiArray, VIBRATION_TOPIC, BLOCK_QOS
        )
        self._pub_speed = self.create_publisher(
            self._types.JointState, INPUT_SPEED_TOPIC, SPEED_QOS
        )
        self._last_speed = math.nan
        self.description = self._describe(p, analysis)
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
            f'source {p["source"]}: {len(self.source.channels)} channel(s) '
            f'({",".join(self.source.channels)}) at {fs:g} Hz, blocks of {block_size} samples '
            f'every {block_size / fs * 1e3:.4g} ms on {self.resolve_topic_name(VIBRATION_TOPIC)}'
        )

    # ------------------------------------------------------------------ set-up
    def _open_source(self, p: dict[str, Any]):
        kind = p['source']
        try:
            if kind == 'virtual_rig':
                gearset = params.load_gearset_param(p, self.get_logger().name)
                self._check_rig_strings(p)
                return make_source(
                    'virtual_rig',
                    gearset=gearset,
                    profile=p['profile'],
                    sample_rate_hz=p['sample_rate_hz'],
                    channels=p['channels'],
                    noise_m_s2=p['noise_m_s2'],
                    fault=p['fault'],
                    seed=p['seed'],
                    conditions=p['rig_conditions'],
                )
            if kind == 'file':
                return make_source(
                    'file',
                    path=p['file_path'],
                    sample_rate_hz=p['file_sample_rate_hz'],
                    speed_rpm=p['file_speed_rpm'],
                    channels=p['file_channels'],
                    loop=p['file_loop'],
                    scale=p['file_scale'],
                    variable=p['file_variable'],
                )
            if p['daq_device'] == 'fake':
                gearset = params.load_gearset_param(p, self.get_logger().name)
                rpm = p['daq_fake_rpm'] or p['daq_speed_rpm']
                tones = ()
                if rpm > 0:
                    f_m = kinematics(gearset, rpm).mesh_hz
                    tones = tuple(
                        (h * f_m, a)
                        for h, a in ((1, 1.0), (2, 0.5), (3, 0.25))
                        if h * f_m < p['sample_rate_hz'] / 2
                    )
                return make_source(
                    'daq',
                    device='fake',
                    speed_rpm=p['daq_speed_rpm'],
                    timeout_s=p['daq_timeout_s'],
                    channels=p['channels'],
                    sample_rate_hz=p['sample_rate_hz'],
                    tones=tones,
                    noise_m_s2=p['noise_m_s2'],
                    seed=p['seed'],
                )
            return make_source(
                'daq',
                device='sounddevice',
                speed_rpm=p['daq_speed_rpm'],
                timeout_s=p['daq_timeout_s'],
                channels=p['channels'],
                sample_rate_hz=p['sample_rate_hz'],
                device_name=p['daq_device_name'],
                scale=p['daq_scale'],
            )
        except StartupError:
            raise
        except (SourceError, ValueError, TypeError) as exc:  # GearSetError/ProfileError too
            raise StartupError(f'source {kind}: {exc}', self.get_logger().name) from None

    def _describe(self, p: dict[str, Any], analysis) -> GearboxDescription:
        try:
            return GearboxDescription.for_gearset(
                p['gearset'],
                p['gearset_overrides'],
                channels=self.source.channels,
                **(analysis or {}),
            )
        except GearSetError as exc:
            raise StartupError(
                f"invalid parameter 'gearset': {exc}", self.get_logger().name
            ) from None

    def _check_rig_strings(self, p: dict[str, Any]) -> None:
        """The profile and fault strings, checked before the rig is built (clear errors)."""
        for name, parse in (
            ('profile', SpeedProfile.parse),
            ('fault', parse_faults),
            ('rig_conditions', RigConditions.parse),
        ):
            try:
                parse(p[name])
            except ValueError as exc:
                raise StartupError(
                    f"invalid parameter '{name}': {exc}", self.get_logger().name
                ) from None

    # ------------------------------------------------------------------ publishing
    def _now_s(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _on_timer(self) -> None:
        now = self._now_s()
        if now <= 0.0:  # use_sim_time before the first /clock message
            return
        jumps = self.streamer.jumps
        try:
            blocks = self.streamer.poll(now)
        except Exception as exc:  # noqa: BLE001 - a failing source must not kill the node
            self.get_logger().error(
                f'source read failed: {type(exc).__name__}: {exc}', throttle_duration_sec=5.0
            )
            return
        if self.streamer.jumps != jumps:
            self.get_logger().warning(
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
            self.get_logger().info(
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
        producer = getattr(self, '_producer', None)
        if producer is not None:
            producer.stop()
        try:
            if self.source is not None:
                self.source.close()
        except Exception as exc:  # noqa: BLE001 - closing must not mask the shutdown
            self.get_logger().warning(f'closing the source failed: {exc}')
        super().destroy_node()


def main(args: list[str] | None = None) -> int:
    """``ros2 run planetary_monitor sensor_node [--ros-args ...]``."""
    return runtime.run_nodes([SensorNode], args=args)


if __name__ == '__main__':
    sys.exit(main())
